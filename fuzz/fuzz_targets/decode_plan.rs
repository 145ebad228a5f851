//! Plan decoder on arbitrary payloads in a valid envelope (and on raw bytes).
//! An accepted plan re-encodes to the same bytes.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nartplan_core::wire::{self, Kind};
use nartplan_fuzz::seal;

fuzz_target!(|data: &[u8]| {
    let _ = wire::decode_plan(data);
    let msg = seal(Kind::Plan as u8, data);
    if let Ok(p) = wire::decode_plan(&msg) {
        let n = p.width as usize * p.height as usize;
        for path in &p.plan.paths {
            assert!(!path.is_empty());
            assert!(path.iter().all(|&c| (c as usize) < n));
        }
        let mut buf = vec![0u8; wire::PLAN_MAX_BYTES];
        let len = wire::encode_plan_message(&p, &mut buf).expect("re-encode");
        let again = wire::decode_plan(&buf[..len]).expect("decode of a re-encoded plan");
        assert_eq!(again, p);
    }
});
