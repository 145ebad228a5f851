//! The in-flight messages (knowledge snapshots with revisions, plan deltas)
//! through the fragmentation layer over a lossy channel of 255-byte frames:
//! frames dropped, duplicated and reordered, the lacking ones sent again each
//! round, until the receiver has the message, which then decodes to what was sent.

mod common;

use common::{build, knowledge};
use nartplan_core::fragment::{split, Reassembler, Received, MAX_FRAME_BYTES};
use nartplan_core::path::Path;
use nartplan_core::revision::{PathDelta, Revisions};
use nartplan_core::wire::{self, KnowledgeSnapshot, PlanDeltaMessage};
use nartplan_core::{Mission, MissionBuilder, UseCase};

/// splitmix64: the test's own seeded generator.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn shuffle<T>(&mut self, v: &mut [T]) {
        for i in (1..v.len()).rev() {
            v.swap(i, (self.next() % (i as u64 + 1)) as usize);
        }
    }
}

/// Environment A: 16 x 16 cells of 200 m, 3 UAVs, MUG.
fn env_a() -> Box<Mission> {
    let mut b = MissionBuilder::new(16, 16, 200.0);
    b.cooperation = UseCase::Mug.cooperation();
    b.uav().unwrap().uav().unwrap().uav().unwrap();
    build(&b).unwrap()
}

/// Sends `msg` over a channel that drops each frame with probability 0.4,
/// duplicates a surviving one with probability 0.3 and shuffles each round
/// (every round repeats the fragments the receiver lacks); returns the
/// message received and the rounds taken.
fn lossy(msg: &[u8], id: u16, rng: &mut Rng) -> (Vec<u8>, usize) {
    let mut all = Vec::new();
    split(msg, id, MAX_FRAME_BYTES, |f| all.push(f.to_vec())).unwrap();
    let mut r: Box<Reassembler> = Box::new(Reassembler::new());
    let mut got = None;
    for round in 1..=200 {
        let mut air: Vec<&Vec<u8>> = Vec::new();
        for (i, f) in all.iter().enumerate() {
            if r.current_id() == Some(id) && r.has(i) {
                continue;
            }
            if rng.unit() < 0.4 {
                continue;
            }
            air.push(f);
            if rng.unit() < 0.3 {
                air.push(f);
            }
        }
        rng.shuffle(&mut air);
        for f in air {
            match r.push(f).unwrap() {
                Received::Complete(m) => {
                    assert!(got.is_none(), "delivered once");
                    got = Some(m.to_vec());
                }
                Received::Stored { dropped, .. } => assert_eq!(dropped, None),
                Received::Duplicate => {}
            }
        }
        if let Some(m) = got.take() {
            return (m, round);
        }
    }
    panic!("not delivered after 200 rounds");
}

#[test]
fn knowledge_with_revisions_and_plan_deltas_cross_a_lossy_channel() {
    let m = env_a();
    let mut rng = Rng(0x1616);
    let mut k = knowledge();
    for n in 0..3 {
        for c in 0..256 {
            k.hc[1][n][c] = ((n * 5 + c * 3) % 7) as u8;
        }
    }
    let snap = wire::snapshot(&k, m.identity(), 1, 3, 256, 30, 30, 12).unwrap();
    let mut revs = Revisions::initial(3);
    revs.rev[..3].copy_from_slice(&[4, 70_000, 1]);
    let mut buf = vec![0u8; wire::MAX_MESSAGE_BYTES];
    let n = wire::encode_knowledge_revised(&snap, &revs, &mut buf).unwrap();
    // Envelope 14, identity 8, agent 1, agents 1, cells 256 (varint 2), steps
    // 30, 30, 12 (1 each), 768 counts (varint 2) + 768, 3 revisions: count 1,
    // 4 (1), 70,000 (3: below 2^21), 1 (1) = 805 bytes: 4 frames of at most 236 payload bytes.
    assert_eq!(n, 805);
    let mut rounds = Vec::new();
    for id in 0..20u16 {
        let (msg, r) = lossy(&buf[..n], id, &mut rng);
        rounds.push(r);
        let mut back = Box::new(KnowledgeSnapshot::new());
        let mut rb = Revisions::new();
        wire::decode_knowledge_revised_for(&msg, &m, &mut back, &mut rb).unwrap();
        assert_eq!(*back, snap);
        assert_eq!(rb, revs);
    }

    // A delta: UAV 0 from step 30 on (a 56-cell rest), UAV 2 whole (86 cells).
    let mut d = PlanDeltaMessage::new();
    d.mission = m.identity();
    d.width = 16;
    d.height = 16;
    d.n_uavs = 3;
    let rest: Vec<u16> = (0..56).map(|s| 16 * 2 + s % 16).collect();
    let whole: Vec<u16> = (0..86).map(|s| 200 + s % 50).collect();
    for (uav, revision, base, from, cells) in
        [(0u8, 5u32, 4u32, 30u16, &rest), (2, 2, 1, 0, &whole)]
    {
        d.entries
            .push(PathDelta {
                uav,
                revision,
                base,
                from,
                cells: Path::from_slice(cells).unwrap(),
            })
            .unwrap();
    }
    let n = wire::encode_plan_delta(&d, &mut buf).unwrap();
    assert!(n > MAX_FRAME_BYTES, "several frames: {n} bytes");
    for id in 100..120u16 {
        let (msg, r) = lossy(&buf[..n], id, &mut rng);
        rounds.push(r);
        let mut back = Box::new(PlanDeltaMessage::new());
        wire::decode_plan_delta_for(&msg, &m, &mut back).unwrap();
        assert_eq!(*back, d);
    }
    assert!(rounds.iter().any(|&r| r > 1), "the channel lost frames");
}
