//! The schedule fitted to the budget (SPEC section 11, revised): candidate `n`
//! of a chain with `B_c` candidates runs at level `floor(n * levels / B_c)`,
//! and the temperature of level `l` is `T_init` times `alpha`, `l` times in
//! order; without a budget `B_c = levels * per_level`, the paper's schedule.

mod common;

use common::build;
use nartplan_core::plan::anneal::{chain_candidates, level_of, level_start, Chain, State};
use nartplan_core::plan::{plan, Outcome, PlannerConfig, Schedule};
use nartplan_core::{Mission, MissionBuilder, Plan, UseCase};

fn env_a() -> Box<Mission> {
    let mut b = MissionBuilder::new(16, 16, 200.0);
    b.cooperation = UseCase::Mug.cooperation();
    b.uav().unwrap().uav().unwrap().uav().unwrap();
    build(&b).unwrap()
}

/// `T_init * alpha * ... * alpha` (`l` multiplications, in order).
fn temperature(s: &Schedule, l: u32) -> f32 {
    let mut t = s.t_init;
    for _ in 0..l {
        t *= s.alpha;
    }
    t
}

#[test]
fn levels_of_small_budgets_by_hand() {
    // 95 levels (the paper's schedule).
    assert_eq!(level_of(0, 95, 1), 0);
    // B_c = 7: floor(n * 95 / 7) = 0, 13.57, 27.14, 40.71, 54.29, 67.86, 81.43.
    let seven: Vec<u32> = (0..7).map(|n| level_of(n, 95, 7)).collect();
    assert_eq!(seven, vec![0, 13, 27, 40, 54, 67, 81]);
    // B_c = 95: one candidate per level.
    for n in 0..95 {
        assert_eq!(level_of(n, 95, 95), n as u32);
    }
    // B_c = 190: two per level.
    assert_eq!(level_of(0, 95, 190), 0);
    assert_eq!(level_of(1, 95, 190), 0);
    assert_eq!(level_of(2, 95, 190), 1);
    assert_eq!(level_of(189, 95, 190), 94);
    // B_c = 1000: 950 / 1000 = 0.95, 1045 / 1000 = 1.045, 47500 / 1000 = 47.5, 94905 / 1000 = 94.9.
    assert_eq!(level_of(10, 95, 1000), 0);
    assert_eq!(level_of(11, 95, 1000), 1);
    assert_eq!(level_of(500, 95, 1000), 47);
    assert_eq!(level_of(999, 95, 1000), 94);
    // The first candidate of a level: ceil(l * B_c / 95).
    assert_eq!(level_start(1, 95, 1000), 11); // 10.53
    assert_eq!(level_start(13, 95, 7), 1); // 0.958
    assert_eq!(level_start(14, 95, 7), 2); // 1.03
    assert_eq!(level_start(1, 95, 190), 2);
}

#[test]
fn no_overflow_up_to_u64_max() {
    let max = u64::MAX;
    // (2^64 - 2) * 95 / (2^64 - 1) = 95 - 95 / (2^64 - 1): level 94.
    assert_eq!(level_of(max - 1, 95, max), 94);
    assert_eq!(level_of(max / 2, 95, max), 47);
    assert_eq!(level_of(0, 95, max), 0);
    // ceil(94 * (2^64 - 1) / 95) fits in u64.
    let s = level_start(94, 95, max);
    assert!(s < max && level_of(s, 95, max) == 94 && level_of(s - 1, 95, max) == 93);
}

#[test]
fn without_a_budget_the_level_is_n_over_per_level() {
    // B_c = levels * per_level gives floor(n / per_level) exactly.
    for (levels, per) in [(95u32, 2653u64), (95, 1), (4, 150), (7, 3)] {
        let b = levels as u64 * per;
        for n in (0..b).step_by(((b / 997) as usize).max(1)) {
            assert_eq!(
                level_of(n, levels, b) as u64,
                n / per,
                "{levels} x {per}, n {n}"
            );
        }
        assert_eq!(level_of(b - 1, levels, b), levels - 1);
    }
    let cfg = PlannerConfig::default();
    assert_eq!(chain_candidates(&cfg, 3), 95 * 2653);
    let cfg = PlannerConfig {
        budget: Some(20_000),
        ..cfg
    };
    assert_eq!(chain_candidates(&cfg, 0), 1334); // 20000 = 15 * 1333 + 5
    assert_eq!(chain_candidates(&cfg, 5), 1333);
}

/// Runs chain 0 of `cfg` one candidate at a time and checks each candidate's
/// level and temperature; returns the candidates evaluated.
fn walk_levels(m: &Mission, cfg: &PlannerConfig) -> u64 {
    let s = cfg.schedule;
    let levels = s.levels();
    let b = chain_candidates(cfg, 0);
    let mut chain = Box::new(Chain::new());
    chain.start(m, cfg, 0).unwrap();
    let mut n = 0u64;
    while n < b {
        let lv = level_of(n, levels, b);
        assert_eq!(chain.level(), lv, "candidate {n} of {b}");
        assert_eq!(
            chain.temperature().to_bits(),
            temperature(&s, lv).to_bits(),
            "candidate {n} of {b}"
        );
        let st = chain.run(m, 1);
        assert_eq!(st.ran, 1);
        n += 1;
        assert_eq!(st.state == State::Done, n == b);
    }
    chain.evaluated()
}

#[test]
fn chains_run_the_whole_temperature_range_in_their_budget() {
    let m = env_a();
    for budget in [1u64, 7, 95, 190, 400] {
        let cfg = PlannerConfig {
            chains: 1,
            budget: Some(budget),
            ..PlannerConfig::default()
        };
        assert_eq!(walk_levels(&m, &cfg), budget);
    }
    // Without a budget, a short schedule of 4 levels of 30 candidates: the
    // level is floor(n / 30), as the paper's schedule.
    let short = Schedule {
        t_init: 1.83e-3,
        t_end: 1.5e-3,
        alpha: 0.954,
        per_level: 30,
    };
    assert_eq!(short.levels(), 5);
    let cfg = PlannerConfig {
        schedule: short,
        chains: 1,
        budget: None,
        seed: 4,
    };
    assert_eq!(walk_levels(&m, &cfg), 150);
    // A budget larger than the schedule stretches it: 2 * 150 candidates.
    let cfg = PlannerConfig {
        budget: Some(300),
        ..cfg
    };
    assert_eq!(walk_levels(&m, &cfg), 300);
}

#[test]
fn outcomes_and_totals() {
    let m = env_a();
    let short = Schedule {
        t_init: 1.83e-3,
        t_end: 1.5e-3,
        alpha: 0.954,
        per_level: 30,
    };
    let mut chain = Box::new(Chain::new());
    let mut best = Plan::new();
    for (budget, outcome, total) in [
        (None, Outcome::Finished, 2 * 150),
        (Some(101), Outcome::BudgetReached, 101),
        (Some(1000), Outcome::Finished, 1000),
    ] {
        let cfg = PlannerConfig {
            schedule: short,
            chains: 2,
            budget,
            seed: 1,
        };
        let mut last = None;
        let (_, o) = plan(&m, &cfg, &mut chain, &mut best, &mut |p| {
            last = Some(p);
            true
        })
        .unwrap();
        assert_eq!(o, outcome, "budget {budget:?}");
        let p = last.unwrap();
        assert_eq!((p.done, p.total), (total, total), "budget {budget:?}");
    }
}

#[test]
fn replan_default_chains() {
    use nartplan_core::plan::default_chains;
    // clamp(B / 500000, 1, 15); 15 without a budget.
    assert_eq!(default_chains(None), 15);
    assert_eq!(default_chains(Some(0)), 1);
    assert_eq!(default_chains(Some(20_000)), 1);
    assert_eq!(default_chains(Some(999_999)), 1);
    assert_eq!(default_chains(Some(1_000_000)), 2);
    assert_eq!(default_chains(Some(2_000_000)), 4);
    assert_eq!(default_chains(Some(7_500_000)), 15);
    assert_eq!(default_chains(Some(u64::MAX)), 15);
}
