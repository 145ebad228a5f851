//! The optimiser (SPEC section 11): every plan it returns is valid, the J it
//! reports is the evaluator's, moves keep paths valid, budgets are honoured
//! and results are deterministic.

mod common;

use common::build;
use nartplan_core::plan::anneal::{chain_budget, chain_rng, Chain};
use nartplan_core::plan::attraction::{initial_plan, AttractionScratch};
use nartplan_core::plan::{plan, Outcome, PlannerConfig, Schedule};
use nartplan_core::{
    metrics, AgentKind, Cell, Error, Evaluator, Knowledge, Mission, MissionBuilder, Plan,
    RadioParams, UseCase,
};
use proptest::prelude::*;

/// A short schedule so debug-mode tests stay fast: 4 levels of 150 candidates.
const SHORT: Schedule = Schedule {
    t_init: 1.83e-3,
    t_end: 1.5e-3,
    alpha: 0.954,
    per_level: 150,
};

/// The result SPEC section 11 prescribes for chains run alone: the highest
/// `J - penalty` (the penalty is 0 without global rendezvous), ties to the
/// lowest chain index. Written from the SPEC, not with the planner's own
/// comparison, so the test does not check the planner against itself.
fn best_by_spec(
    mut results: Vec<(u32, nartplan_core::Objective, Plan)>,
) -> (u32, nartplan_core::Objective, Plan) {
    results.sort_by_key(|r| r.0);
    let mut best = 0;
    for (k, r) in results.iter().enumerate() {
        let (score, best_score) = (
            r.1.j - r.1.penalty,
            results[best].1.j - results[best].1.penalty,
        );
        // Strictly greater only: an equal score keeps the earlier (lower) index.
        if score > best_score {
            best = k;
        }
    }
    results.swap_remove(best)
}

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
    let uc = nartplan_core::reward::USE_CASES[s.case % 7];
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

fn check_valid_and_consistent(m: &Mission, p: &Plan, reported: nartplan_core::Objective) {
    m.validate_plan(p)
        .expect("the planner returned an invalid plan");
    let fresh = Evaluator::new().objective(m, p);
    assert_eq!(
        fresh.j.to_bits(),
        reported.j.to_bits(),
        "reported J differs from a fresh evaluation"
    );
    assert_eq!(fresh.penalty.to_bits(), reported.penalty.to_bits());
    assert_eq!(fresh.missed_rendezvous, reported.missed_rendezvous);
    let mut k = Box::new(Knowledge::new());
    let met = metrics(m, p, &mut k, &mut |_| {}).unwrap();
    assert_eq!(met.j.to_bits(), reported.j.to_bits(), "metrics() J differs");
    // Fixed starts are honoured.
    for (u, path) in p.paths.iter().enumerate() {
        let i = m.uav_agent(u).unwrap();
        if let Some(c) = m.agents()[i].cell {
            assert_eq!(path[0], c, "uav{u} left its fixed start");
        }
    }
}

/// Whether no valid cell can be occupied at exactly step `step` by every UAV
/// with a fixed start that has the energy for `step` straight moves (SPEC 4:
/// every step is a move to one of the 8 neighbours; a straight move costs
/// `per_metre * cell_m`, the cheapest move). Breadth-first layers by hand.
fn no_common_cell_at(m: &Mission, step: u16) -> bool {
    let g = m.grid();
    let (w, h) = (g.width() as i32, g.height() as i32);
    let straight = m.energy().per_metre * g.cell_m();
    let mut common: Option<Vec<bool>> = None;
    for a in m.agents() {
        let (Some(start), true) = (a.cell, a.kind == AgentKind::Uav) else {
            continue;
        };
        if f32::from(step) * straight > m.energy().budget {
            continue;
        }
        let mut layer = vec![false; g.len()];
        layer[start as usize] = true;
        for _ in 0..step {
            let mut next = vec![false; g.len()];
            for (c, _) in layer.iter().enumerate().filter(|(_, &on)| on) {
                let (x, y) = ((c as i32) % w, (c as i32) / w);
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        let (nx, ny) = (x + dx, y + dy);
                        if (dx, dy) == (0, 0) || nx < 0 || ny < 0 || nx >= w || ny >= h {
                            continue;
                        }
                        let n = (ny * w + nx) as usize;
                        if g.is_valid(n as Cell) {
                            next[n] = true;
                        }
                    }
                }
            }
            layer = next;
        }
        common = Some(match common {
            None => layer,
            Some(c) => c.iter().zip(&layer).map(|(a, b)| *a && *b).collect(),
        });
    }
    common.is_some_and(|c| !c.contains(&true))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Every plan the optimiser returns is valid and its J is the evaluator's,
    /// over free grids, grids with invalid cells, fixed and free starts, every use case.
    #[test]
    fn returned_plans_are_valid(s in setup()) {
        let Some(m) = mission(&s) else { return Ok(()) };
        let cfg = PlannerConfig { schedule: SHORT, chains: 2, budget: Some(700), seed: s.seed };
        let mut chain = Box::new(Chain::new());
        let mut best = Plan::new();
        let (obj, outcome) = match plan(&m, &cfg, &mut chain, &mut best, &mut |_| true) {
            Err(Error::RendezvousUnmeetable { step, uavs: None }) => {
                // Fixed starts too far apart: checked independently (SPEC 9).
                prop_assert!(
                    no_common_cell_at(&m, step),
                    "reported unmeetable at step {}, but the fixed-start UAVs share a cell then",
                    step
                );
                return Ok(());
            }
            r => r.unwrap(),
        };
        prop_assert_eq!(outcome, Outcome::BudgetReached);
        check_valid_and_consistent(&m, &best, obj);
        // The attraction start alone is valid too.
        let mut start = Plan::new();
        initial_plan(&m, &mut chain_rng(s.seed, 0), &mut start, &mut Box::new(AttractionScratch::new()));
        m.validate_plan(&start).expect("invalid attraction start");
    }
}

fn env_a(case: UseCase) -> Box<Mission> {
    let mut b = MissionBuilder::new(16, 16, 200.0);
    b.cooperation = case.cooperation();
    b.uav().unwrap().uav().unwrap().uav().unwrap();
    build(&b).unwrap()
}

#[test]
fn same_seed_same_plan_different_seed_different_plan() {
    let m = env_a(UseCase::Mug);
    let run = |seed| {
        let cfg = PlannerConfig {
            schedule: SHORT,
            chains: 3,
            budget: Some(900),
            seed,
        };
        let mut chain = Box::new(Chain::new());
        let mut best = Plan::new();
        let (obj, _) = plan(&m, &cfg, &mut chain, &mut best, &mut |_| true).unwrap();
        (best, obj.j.to_bits())
    };
    let (a, ja) = run(11);
    let (b, jb) = run(11);
    assert_eq!(a, b);
    assert_eq!(ja, jb);
    let (c, _) = run(12);
    assert_ne!(a, c, "different seeds gave the same plan");
}

#[test]
fn chains_in_any_order_give_the_same_result() {
    // What a host does with threads: run chains independently, in any order, keep the best.
    let m = env_a(UseCase::Mug);
    let cfg = PlannerConfig {
        schedule: SHORT,
        chains: 4,
        budget: Some(1203),
        seed: 5,
    };
    let mut results = Vec::new();
    for c in [3u32, 1, 0, 2] {
        let mut chain = Box::new(Chain::new());
        chain.start(&m, &cfg, c).unwrap();
        while chain.run(&m, 100).state == nartplan_core::plan::anneal::State::Running {}
        assert_eq!(chain.evaluated(), chain_budget(&cfg, c));
        results.push((c, chain.best_objective(), chain.best_plan().clone()));
    }
    let (_, bo, bp) = best_by_spec(results);
    let mut chain = Box::new(Chain::new());
    let mut best = Plan::new();
    let (obj, _) = plan(&m, &cfg, &mut chain, &mut best, &mut |_| true).unwrap();
    assert_eq!(best, bp);
    assert_eq!(obj.j.to_bits(), bo.j.to_bits());
}

#[test]
fn budget_split_floor_plus_remainder() {
    // B = 10 over N = 4 chains: 3, 3, 2, 2 (SPEC section 11).
    let cfg = PlannerConfig {
        budget: Some(10),
        chains: 4,
        ..PlannerConfig::default()
    };
    let per: Vec<u64> = (0..4).map(|c| chain_budget(&cfg, c)).collect();
    assert_eq!(per, vec![3, 3, 2, 2]);
}

#[test]
fn paper_schedule_has_95_levels() {
    // ln(2.11e-5 / 1.83e-3) / ln(0.954) = 94.8: levels k = 0..=94 have T >= T_end.
    assert_eq!(Schedule::PAPER.levels(), 95);
    assert_eq!(Schedule::PAPER.candidates(), 95 * 2653);
}

#[test]
fn annealing_improves_on_the_attraction_start() {
    let m = env_a(UseCase::Mug);
    let cfg = PlannerConfig {
        schedule: SHORT,
        chains: 1,
        budget: None,
        seed: 2,
    };
    let mut chain = Box::new(Chain::new());
    chain.start(&m, &cfg, 0).unwrap();
    while chain.run(&m, 1000).state == nartplan_core::plan::anneal::State::Running {}
    assert!(chain.best_objective().score() >= chain.initial_objective().score());
}

#[test]
fn cancel_keeps_a_valid_best_plan() {
    let m = env_a(UseCase::Mug);
    let cfg = PlannerConfig {
        schedule: SHORT,
        chains: 3,
        budget: None,
        seed: 9,
    };
    let mut chain = Box::new(Chain::new());
    let mut best = Plan::new();
    let mut calls = 0;
    let (obj, outcome) = plan(&m, &cfg, &mut chain, &mut best, &mut |_| {
        calls += 1;
        false
    })
    .unwrap();
    assert_eq!(outcome, Outcome::Cancelled);
    assert_eq!(calls, 1);
    check_valid_and_consistent(&m, &best, obj);
}

#[test]
fn global_rendezvous_plans_meet_when_the_budget_allows() {
    // Baseline C: the penalty drives the UAVs together at steps 17, 34, 51, 68.
    let m = env_a(UseCase::BaselineC);
    let cfg = PlannerConfig {
        schedule: Schedule {
            per_level: 2000,
            ..SHORT
        },
        chains: 1,
        budget: None,
        seed: 4,
    };
    let mut chain = Box::new(Chain::new());
    let mut best = Plan::new();
    let (obj, _) = plan(&m, &cfg, &mut chain, &mut best, &mut |_| true).unwrap();
    check_valid_and_consistent(&m, &best, obj);
    assert!(obj.missed_rendezvous <= chain.initial_objective().missed_rendezvous);
}

#[test]
fn bad_configs_are_rejected() {
    let m = env_a(UseCase::Mug);
    let mut chain = Box::new(Chain::new());
    let mut best = Plan::new();
    let bad = [
        PlannerConfig {
            chains: 0,
            ..PlannerConfig::default()
        },
        PlannerConfig {
            schedule: Schedule {
                alpha: 1.0,
                ..Schedule::PAPER
            },
            ..PlannerConfig::default()
        },
        PlannerConfig {
            schedule: Schedule {
                t_init: f32::NAN,
                ..Schedule::PAPER
            },
            ..PlannerConfig::default()
        },
        PlannerConfig {
            schedule: Schedule {
                per_level: 0,
                ..Schedule::PAPER
            },
            ..PlannerConfig::default()
        },
        PlannerConfig {
            schedule: Schedule {
                t_end: 1.0,
                ..Schedule::PAPER
            },
            ..PlannerConfig::default()
        },
    ];
    for cfg in bad {
        assert!(
            plan(&m, &cfg, &mut chain, &mut best, &mut |_| true).is_err(),
            "{cfg:?} accepted"
        );
    }
}

#[test]
fn chain_streams_equal_repeated_jumps() {
    // chain_rng(seed, c) is seed_from_u64(seed) followed by c calls of jump().
    use rand_core::{Rng, SeedableRng};
    use rand_xoshiro::Xoshiro128PlusPlus;
    for seed in [0u64, 7, u64::MAX] {
        let mut looped = Xoshiro128PlusPlus::seed_from_u64(seed);
        let mut wanted = [1000u32, 4095, nartplan_core::MAX_CHAINS as u32 - 1].into_iter();
        let mut next = wanted.next();
        for c in 0..nartplan_core::MAX_CHAINS as u32 {
            if c <= 64 || Some(c) == next {
                let mut a = chain_rng(seed, c);
                let mut b = looped.clone();
                assert_eq!(a, b, "seed {seed}, chain {c}");
                // The same state gives the same stream.
                assert_eq!(a.next_u32(), b.next_u32());
                if Some(c) == next {
                    next = wanted.next();
                }
            }
            looped.jump();
        }
    }
}

#[test]
fn chain_streams_past_the_maximum_equal_the_generators_own_long_jump() {
    // rand_xoshiro's jump_ce(c, 64) jumps c * 2^64 steps by its own
    // polynomial arithmetic: an independent check for chain numbers whose
    // loop would take too long (every bit of a u32 used).
    use rand_core::SeedableRng;
    use rand_xoshiro::Xoshiro128PlusPlus;
    for c in [4096u32, 65_535, 1 << 31, u32::MAX] {
        let mut want = Xoshiro128PlusPlus::seed_from_u64(3);
        want.jump_ce(u64::from(c), 64);
        assert_eq!(chain_rng(3, c), want, "chain {c}");
    }
}

#[test]
fn chain_count_is_bounded() {
    use nartplan_core::{Error, Item, Param, MAX_CHAINS};
    let over = PlannerConfig {
        chains: MAX_CHAINS as u32 + 1,
        ..PlannerConfig::default()
    };
    assert_eq!(
        over.validate(),
        Err(Error::CapacityExceeded {
            what: Item::Chains,
            limit: 4096,
            requested: 4097
        })
    );
    let huge = PlannerConfig {
        chains: u32::MAX,
        budget: Some(1000),
        ..PlannerConfig::default()
    };
    assert!(matches!(
        huge.validate(),
        Err(Error::CapacityExceeded {
            what: Item::Chains,
            ..
        })
    ));
    let none = PlannerConfig {
        chains: 0,
        ..PlannerConfig::default()
    };
    let e = none.validate().unwrap_err();
    assert!(matches!(
        e,
        Error::OutOfRange {
            what: Param::Chains,
            max: 4096.0,
            ..
        }
    ));
    assert_eq!(
        e.to_string(),
        "chains = 0 is out of range: must be in [1, 4096]"
    );
    let max = PlannerConfig {
        chains: MAX_CHAINS as u32,
        ..PlannerConfig::default()
    };
    assert_eq!(max.validate(), Ok(()));
}

#[test]
fn zero_budget_is_an_error_saying_none_is_no_cap() {
    let cfg = PlannerConfig {
        budget: Some(0),
        ..PlannerConfig::default()
    };
    let e = cfg.validate().unwrap_err();
    assert_eq!(e, nartplan_core::Error::ZeroBudget);
    let text = e.to_string();
    assert!(text.contains("budget") && text.contains("None"), "{text}");
    let m = env_a(UseCase::Mug);
    let mut chain = Box::new(Chain::new());
    let mut best = Plan::new();
    assert_eq!(
        plan(&m, &cfg, &mut chain, &mut best, &mut |_| true).err(),
        Some(nartplan_core::Error::ZeroBudget)
    );
}

#[test]
fn chains_without_candidates_take_no_part() {
    // B = 3 candidates over N = 4096 chains: chains 0, 1, 2 get one candidate
    // each, the others none; only the three run, and the result is the best
    // of those three chains run alone.
    let m = env_a(UseCase::Mug);
    let cfg = PlannerConfig {
        schedule: SHORT,
        chains: nartplan_core::MAX_CHAINS as u32,
        budget: Some(3),
        seed: 5,
    };
    assert_eq!(cfg.active_chains(), 3);
    let mut alone = Vec::new();
    for c in 0..3u32 {
        let mut chain = Box::new(Chain::new());
        chain.start(&m, &cfg, c).unwrap();
        while chain.run(&m, 100).state == nartplan_core::plan::anneal::State::Running {}
        assert_eq!(chain.evaluated(), 1);
        alone.push((c, chain.best_objective(), chain.best_plan().clone()));
    }
    let (_, bo, bp) = best_by_spec(alone);
    let mut chain = Box::new(Chain::new());
    let mut best = Plan::new();
    let mut totals = Vec::new();
    let (obj, outcome) = plan(&m, &cfg, &mut chain, &mut best, &mut |p| {
        totals.push((p.done, p.total));
        true
    })
    .unwrap();
    assert_eq!(outcome, Outcome::BudgetReached);
    assert_eq!(best, bp);
    assert_eq!(obj.j.to_bits(), bo.j.to_bits());
    // One progress call per chain run, the last at 3 of 3 candidates.
    assert_eq!(totals, vec![(1, 3), (2, 3), (3, 3)]);
    // Budgets >= N: every chain runs.
    let all = PlannerConfig {
        chains: 4,
        budget: Some(4),
        ..cfg
    };
    assert_eq!(all.active_chains(), 4);
    let no_cap = PlannerConfig {
        budget: None,
        ..all
    };
    assert_eq!(no_cap.active_chains(), 4);
}
