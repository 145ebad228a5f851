//! Knowledge-snapshot decoder on arbitrary payloads in a valid envelope of
//! format version 2 and of version 3 (with revisions), and on raw bytes; an
//! accepted snapshot merges without panicking and re-encodes (in its version)
//! to a message that decodes to the same snapshot and revisions.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nartplan_core::revision::Revisions;
use nartplan_core::wire::{self, Kind, KnowledgeSnapshot};
use nartplan_core::Knowledge;
use nartplan_fuzz::{seal, seal_version};

fuzz_target!(|data: &[u8]| {
    let mut s = Box::new(KnowledgeSnapshot::new());
    let mut r = Revisions::new();
    let _ = wire::decode_knowledge(data, &mut s);
    let _ = wire::decode_knowledge_revised(data, &mut s, &mut r);
    let v2 = seal(Kind::Knowledge as u8, data);
    let v3 = seal_version(Kind::Knowledge as u8, wire::KNOWLEDGE_VERSION, data);
    for (version, msg) in [(2u8, v2), (3, v3)] {
        let plain = wire::decode_knowledge(&msg, &mut s).is_ok();
        let revised = wire::decode_knowledge_revised(&msg, &mut s, &mut r).is_ok();
        assert_eq!(plain, revised, "both decoders accept the same messages");
        if !revised {
            continue;
        }
        assert!(r.n <= s.n_agents);
        if version == 2 {
            assert_eq!(r, Revisions::new());
        }
        let mut k = Box::new(Knowledge::new());
        wire::merge_into(&mut k, s.agent as usize, &s).expect("merge of a decoded snapshot");
        for n in 0..s.n_agents as usize {
            for c in 0..s.cells as usize {
                assert_eq!(k.hc[s.agent as usize][n][c], s.count(n, c));
            }
        }
        let mut buf = vec![0u8; wire::KNOWLEDGE_MAX_BYTES];
        let len = if version == 2 {
            wire::encode_knowledge(&s, &mut buf).expect("re-encode")
        } else {
            wire::encode_knowledge_revised(&s, &r, &mut buf).expect("re-encode")
        };
        let mut back = Box::new(KnowledgeSnapshot::new());
        let mut rb = Revisions::new();
        wire::decode_knowledge_revised(&buf[..len], &mut back, &mut rb)
            .expect("decode of a re-encoded snapshot");
        assert_eq!(*back, *s);
        assert_eq!(rb, r);
    }
});
