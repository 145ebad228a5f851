//! The neighbourhood moves and the battery repair (SPEC section 11) driven
//! as the annealing chain drives them: every path stays valid.
extern crate std;

use std::boxed::Box;
use std::vec;
use std::vec::Vec;

use super::build;
use crate::plan::anneal::chain_rng;
use crate::plan::attraction::{initial_plan, AttractionScratch};
use crate::plan::moves::{self, MOVES};
use crate::{Evaluator, Mission, MissionBuilder, Plan, RadioParams, UseCase};
use proptest::prelude::*;

#[derive(Clone, Debug)]
struct Setup {
    width: u16,
    height: u16,
    holes: Vec<(u16, u16)>,
    case: usize,
    fixed: Vec<Option<(u16, u16)>>,
    budget: f32,
    seed: u64,
}

fn mission(s: &Setup) -> Option<Box<Mission>> {
    let n = s.width as usize * s.height as usize;
    let mut valid = vec![true; n];
    for &(x, y) in &s.holes {
        valid[(y % s.height) as usize * s.width as usize + (x % s.width) as usize] = false;
    }
    // Keep the corners valid (the mobile entity's default AoI) and every fixed start.
    for &(x, y) in &[
        (0, 0),
        (s.width - 1, 0),
        (s.width - 1, s.height - 1),
        (0, s.height - 1),
    ] {
        valid[y as usize * s.width as usize + x as usize] = true;
    }
    for f in s.fixed.iter().flatten() {
        valid[(f.1 % s.height) as usize * s.width as usize + (f.0 % s.width) as usize] = true;
    }
    let uc = crate::reward::USE_CASES[s.case % 7];
    let mut b = MissionBuilder::new(s.width, s.height, 150.0);
    b.valid = Some(&valid);
    b.cooperation = uc.cooperation();
    b.energy.budget = s.budget;
    if uc.distance_only() {
        b.radio = RadioParams::DISTANCE_10M;
    }
    for f in &s.fixed {
        match f {
            Some((x, y)) => b
                .uav_at((x % s.width) as i32, (y % s.height) as i32)
                .unwrap(),
            None => b.uav().unwrap(),
        };
    }
    match uc {
        UseCase::StaticEntity => {
            b.static_entity(0, 0).unwrap();
        }
        UseCase::MobileEntity1 | UseCase::MobileEntity2 => {
            b.mobile_entity().unwrap();
        }
        _ => {}
    }
    // A grid whose holes disconnect the mobile entity's route may be rejected: skip those.
    build(&b).ok()
}

fn setup() -> impl Strategy<Value = Setup> {
    (
        3u16..9,
        3u16..9,
        prop::collection::vec((0u16..9, 0u16..9), 0..8),
        0usize..7,
        prop::collection::vec(prop::option::of((0u16..9, 0u16..9)), 1..4),
        100.0f32..1500.0,
        any::<u64>(),
    )
        .prop_map(|(width, height, holes, case, fixed, budget, seed)| Setup {
            width,
            height,
            holes,
            case,
            fixed,
            budget,
            seed,
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Long random move sequences with repair keep every path valid, and the
    /// objective the chain keeps equals a fresh full evaluation at every step.
    #[test]
    #[cfg_attr(miri, ignore)]
    fn moves_keep_plans_valid(s in setup()) {
        let Some(m) = mission(&s) else { return Ok(()) };
        let mut p = Plan::new();
        let mut rng = chain_rng(s.seed, 3);
        initial_plan(&m, &mut rng, &mut p, &mut Box::new(AttractionScratch::new()));
        let mut visits = Box::new([0u16; crate::MAX_CELLS]);
        let mut ev = Box::new(Evaluator::new());
        for step in 0..300 {
            let u = moves::below(&mut rng, m.n_uavs());
            let kind = MOVES[moves::below(&mut rng, MOVES.len())];
            let fixed = m.agents()[m.uav_agent(u).unwrap()].cell.is_some();
            let changed = moves::apply(&m, &mut p, u, fixed, kind, &mut rng);
            moves::count_visits(&p, &mut visits);
            for v in 0..m.n_uavs() {
                if changed & (1 << v) != 0 {
                    moves::repair(&m, &mut p, v, &mut visits);
                }
            }
            moves::clear_visits(&p, &mut visits);
            prop_assert!(visits.iter().all(|&v| v == 0), "visit scratch not cleared");
            if let Err(e) = m.validate_plan(&p) {
                panic!("move {kind:?} on uav{u} at step {step} made the plan invalid: {e}");
            }
            let a = ev.objective(&m, &p);
            let b = Evaluator::new().objective(&m, &p);
            prop_assert_eq!(a.j.to_bits(), b.j.to_bits());
        }
    }
}
