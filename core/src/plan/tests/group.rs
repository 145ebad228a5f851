//! The group replan's commitment check: the committed steps by bit set and
//! the steps a move left alone skipped, against a scan of every step.
extern crate std;

use super::build;
use crate::capacity::{MAX_AGENTS, MAX_STEPS};
use crate::evaluate::PlanChange;
use crate::plan::group::{all_uavs, breaks, fill, Commitments};
use crate::{LinkMode, Mission, MissionBuilder, Plan, RadioParams};
use std::boxed::Box;
use std::vec::Vec;

/// A 4 x 3 grid of 200 m cells, three UAVs, links up to 250 m (the same or
/// a straight neighbouring cell).
fn mission() -> Box<Mission> {
    let mut b = MissionBuilder::new(4, 3, 200.0);
    b.radio = RadioParams {
        mode: LinkMode::Distance { range_m: 250.0 },
        ..RadioParams::PAPER_80211G
    };
    b.uav().unwrap().uav().unwrap().uav().unwrap();
    build(&b).unwrap()
}

/// A small deterministic stream (xorshift64).
struct Stream(u64);

impl Stream {
    fn below(&mut self, n: usize) -> usize {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 % n as u64) as usize
    }
}

/// Random cells of the 12 (not 8-adjacent: the check does not look at moves).
fn cells(s: &mut Stream, n: usize) -> Vec<u16> {
    (0..n).map(|_| s.below(12) as u16).collect()
}

/// The check by its definition: every step from each changed UAV's first
/// changed step, with or without commitments.
fn breaks_by_scan(m: &Mission, c: &Commitments, candidate: &Plan, change: &PlanChange) -> bool {
    (0..candidate.paths.len()).any(|u| {
        change.mask & (1 << u) != 0
            && (change.first[u] as usize..MAX_STEPS).any(|t| {
                (0..candidate.paths.len()).any(|v| {
                    c.links[t][u] & (1 << v) != 0
                        && match (candidate.paths[u].get(t), candidate.paths[v].get(t)) {
                            (Some(&a), Some(&b)) => !m.linked(u, v, a, b),
                            _ => true,
                        }
                })
            })
    })
}

#[test]
fn committed_steps_and_breaks_match_a_scan_of_every_step() {
    let m = mission();
    let len = MAX_STEPS.min(200);
    let agent_of: [u8; MAX_AGENTS] = core::array::from_fn(|u| u as u8);
    let mut c = Box::new(Commitments::new());
    let mut s = Stream(0x9e37_79b9_7f4a_7c15);
    let (mut broken, mut kept) = (0, 0);
    // Under Miri 1 round of 20 candidates, every 16th first step.
    let (rounds, candidates, stride) = if cfg!(miri) { (1, 20, 16) } else { (40, 50, 1) };
    for round in 0..rounds {
        let paths: Vec<Vec<u16>> = (0..3).map(|_| cells(&mut s, len)).collect();
        let current = Box::new(Plan::from_slices(&[&paths[0], &paths[1], &paths[2]]).unwrap());
        // Members 0 and 1 (round 0: UAV 0 only), UAV 2 frozen.
        let members = if round == 0 { 0b001 } else { 0b011 };
        fill(&m, &current, 0, members, all_uavs(3), &mut c);
        assert!(!c.is_empty());
        for u in 0..3 {
            // Every start (under Miri every 16th), the last steps of the
            // capacity and past it.
            let ends = [MAX_STEPS - 1, MAX_STEPS, MAX_STEPS + 31, u16::MAX as usize];
            for from in (0..=len + 1).step_by(stride).chain(ends) {
                let by_bits: Vec<usize> = c.steps_from(u, from).collect();
                let by_scan: Vec<usize> =
                    (from..MAX_STEPS).filter(|&t| c.links[t][u] != 0).collect();
                assert_eq!(by_bits, by_scan, "UAV {u} from step {from}");
            }
        }
        assert!(!breaks(&m, &c, &agent_of, &current, &PlanChange::ALL));
        for _ in 0..candidates {
            // Change members from a first step, keeping a window of the
            // current cells (or none), sometimes ending the path early.
            let mut candidate = current.clone();
            let mut change = PlanChange::NONE;
            for (u, path) in paths.iter().enumerate().take(2) {
                if members & (1 << u) == 0 || s.below(3) == 0 {
                    continue;
                }
                let first = s.below(len);
                let (lo, hi) = (
                    first + s.below(len - first),
                    first + s.below(len - first + 1),
                );
                let end = if s.below(4) == 0 {
                    first + s.below(len - first) + 1
                } else {
                    len
                };
                let mut p: Vec<u16> = path[..end].to_vec();
                for (t, cell) in p.iter_mut().enumerate().skip(first) {
                    if !(lo..hi).contains(&t) && s.below(8) == 0 {
                        *cell = s.below(12) as u16;
                    }
                }
                candidate.paths[u] = crate::Path::from_slice(&p).unwrap();
                change.mark(u, first);
                change.same_between(u, lo, hi.min(end));
            }
            let by_scan = breaks_by_scan(&m, &c, &candidate, &change);
            assert_eq!(breaks(&m, &c, &agent_of, &candidate, &change), by_scan);
            if by_scan {
                broken += 1;
            } else {
                kept += 1;
            }
        }
    }
    // Both answers were exercised.
    assert!(
        broken > candidates * rounds / 10 && kept > candidates * rounds / 10,
        "broken {broken}, kept {kept}"
    );
}
