//! Plan-delta decoder on arbitrary payloads in a valid envelope (and on raw
//! bytes). An accepted delta passes its own checks, re-encodes to a message
//! that decodes to the same delta, and applies to a plan without panicking, every adopted path within
//! capacity and every stale entry ignored.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nartplan_core::path::Plan;
use nartplan_core::revision::{apply_delta, Revisions};
use nartplan_core::wire::{self, Kind, PlanDeltaMessage};
use nartplan_fuzz::seal;

fuzz_target!(|data: &[u8]| {
    let mut d = Box::new(PlanDeltaMessage::new());
    let _ = wire::decode_plan_delta(data, &mut d);
    let msg = seal(Kind::PlanDelta as u8, data);
    if wire::decode_plan_delta(&msg, &mut d).is_ok() {
        d.check().expect("a decoded delta passes its checks");
        let mut buf = vec![0u8; wire::PLAN_DELTA_MAX_BYTES];
        let len = wire::encode_plan_delta(&d, &mut buf).expect("re-encode");
        let mut again = Box::new(PlanDeltaMessage::new());
        wire::decode_plan_delta(&buf[..len], &mut again).expect("decode of a re-encoded delta");
        assert_eq!(*again, *d);
        // Apply to a plan of one-cell paths at revision 1 (with a base-1 path
        // of 3 cells for UAV 0, so deltas from step <= 3 apply there).
        let mut plan = Box::new(Plan::new());
        for u in 0..d.n_uavs as usize {
            let cells: &[u16] = if u == 0 { &[0, 0, 0] } else { &[0] };
            plan.push_path(cells).unwrap();
        }
        let mut revs = Revisions::initial(d.n_uavs as usize);
        revs.rev.iter_mut().for_each(|r| *r = 1);
        let before = revs;
        for e in &d.entries {
            let got = apply_delta(&mut plan, &mut revs, e);
            let bit = 1u32 << e.uav;
            if e.revision <= before.rev[e.uav as usize] {
                assert_eq!(got.adopted & bit, 0, "a stale entry is never adopted");
            }
            if got.adopted & bit != 0 {
                assert_eq!(revs.rev[e.uav as usize], e.revision);
                assert!(!plan.paths[e.uav as usize].is_empty());
            }
        }
    }
});
