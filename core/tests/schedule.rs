//! The schedule fitted to the budget (SPEC section 11, revised): candidate `n`
//! of a chain with `B_c` candidates runs at level `floor(n * levels / B_c)`,
//! and the temperature of level `l` is `T_init` times `alpha`, `l` times in
//! order; without a budget `B_c = levels * per_level`, the paper's schedule.

mod common;

use common::build;
use nartplan_core::plan::anneal::{
    chain_candidates, level_of, level_start, temperature_scale, Chain, State,
};
use nartplan_core::plan::{plan, Outcome, PlannerConfig, Schedule, MAX_LEVELS};
use nartplan_core::{Error, Mission, MissionBuilder, Plan, UseCase};

fn env_a() -> Box<Mission> {
    let mut b = MissionBuilder::new(16, 16, 200.0);
    b.cooperation = UseCase::Mug.cooperation();
    b.uav().unwrap().uav().unwrap().uav().unwrap();
    build(&b).unwrap()
}

/// `(T_init * scale) * alpha * ... * alpha` (`l` multiplications, in order).
fn temperature(s: &Schedule, l: u32, scale: f32) -> f32 {
    let mut t = s.t_init * scale;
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
/// level and temperature (the schedule's times `scale`); returns the
/// candidates evaluated.
fn walk_levels(m: &Mission, cfg: &PlannerConfig, scale: f32) -> u64 {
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
            temperature(&s, lv, scale).to_bits(),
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
        assert_eq!(walk_levels(&m, &cfg, 1.0), budget);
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
    assert_eq!(walk_levels(&m, &cfg, 1.0), 150);
    // A budget larger than the schedule stretches it: 2 * 150 candidates.
    let cfg = PlannerConfig {
        budget: Some(300),
        ..cfg
    };
    assert_eq!(walk_levels(&m, &cfg, 1.0), 300);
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
fn default_chains_rule() {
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

#[test]
fn start_draws_rule() {
    use nartplan_core::plan::start_draws;
    let cfg = |chains, budget| PlannerConfig {
        chains,
        budget,
        ..Default::default()
    };
    // 1 without a budget; else clamp(B_c / 625, 1, 32) of the chain's share.
    assert_eq!(start_draws(&cfg(15, None), 0), 1);
    assert_eq!(start_draws(&cfg(1, Some(1)), 0), 1);
    assert_eq!(start_draws(&cfg(1, Some(1249)), 0), 1);
    assert_eq!(start_draws(&cfg(1, Some(1250)), 0), 2);
    assert_eq!(start_draws(&cfg(1, Some(20_000)), 0), 32);
    assert_eq!(start_draws(&cfg(1, Some(u64::MAX)), 0), 32);
    // 15 chains of 20,000: 1,334 for chains 0..5, 1,333 for the others: 2 each.
    assert_eq!(start_draws(&cfg(15, Some(20_000)), 0), 2);
    assert_eq!(start_draws(&cfg(15, Some(20_000)), 14), 2);
    // 2 chains of 2,501: 1,251 and 1,250.
    assert_eq!(start_draws(&cfg(2, Some(2_501)), 1), 2);
    assert_eq!(start_draws(&cfg(3, Some(3_749)), 2), 1);
}

/// A budgeted chain starts from the best, by score, of its draws: the
/// attraction plans drawn one after the other from the chain's stream
/// (ties: the earlier), each evaluated here in full.
#[test]
fn a_budgeted_chain_starts_from_its_best_draw() {
    use nartplan_core::plan::anneal::chain_rng;
    use nartplan_core::plan::attraction::{initial_plan, AttractionScratch};
    use nartplan_core::plan::start_draws;
    use nartplan_core::Evaluator;
    let m = env_a();
    let mut scratch = Box::new(AttractionScratch::new());
    let mut eval = Box::new(Evaluator::new());
    let mut chain = Box::new(Chain::new());
    let mut plan = Box::new(Plan::new());
    for (seed, chains, budget) in [
        (1u64, 1u32, 20_000u64),
        (2, 1, 3_000),
        (3, 2, 40_000),
        (4, 1, 100),
    ] {
        let cfg = PlannerConfig {
            chains,
            budget: Some(budget),
            seed,
            ..Default::default()
        };
        for index in 0..chains {
            let draws = start_draws(&cfg, index);
            let mut rng = chain_rng(seed, index);
            let mut best = f32::NEG_INFINITY;
            for _ in 0..draws {
                initial_plan(&m, &mut rng, &mut plan, &mut scratch);
                best = best.max(eval.objective(&m, &plan).score());
            }
            chain.start(&m, &cfg, index).unwrap();
            assert_eq!(
                chain.initial_objective().score().to_bits(),
                best.to_bits(),
                "seed {seed}, chain {index} of {chains}, budget {budget}: {draws} draws"
            );
        }
    }
    // Without a budget the start is the first draw (the paper's).
    let cfg = PlannerConfig {
        seed: 5,
        ..Default::default()
    };
    initial_plan(&m, &mut chain_rng(5, 0), &mut plan, &mut scratch);
    chain.start(&m, &cfg, 0).unwrap();
    assert_eq!(
        chain.initial_objective().score().to_bits(),
        eval.objective(&m, &plan).score().to_bits()
    );
}

/// A 16 x 16 grid of which only the `side` x `side` block in the lower left
/// is valid, 3 UAVs, MUG.
fn block(side: usize) -> Box<Mission> {
    let mut valid = [false; 256];
    for y in 0..side {
        for x in 0..side {
            valid[y * 16 + x] = true;
        }
    }
    let mut b = MissionBuilder::new(16, 16, 200.0);
    b.valid = Some(&valid);
    b.cooperation = UseCase::Mug.cooperation();
    b.uav().unwrap().uav().unwrap().uav().unwrap();
    build(&b).unwrap()
}

#[test]
fn temperature_scale_rule() {
    // (256 / n)^(3/2), 256 / n clamped to [1/16, 4]; 1 without a budget.
    let b = Some(20_000);
    assert_eq!(temperature_scale(&env_a(), b).to_bits(), 1.0f32.to_bits());
    assert_eq!(
        temperature_scale(&env_a(), None).to_bits(),
        1.0f32.to_bits()
    );
    // 64 cells: 4 * sqrt(4) = 8.
    assert_eq!(temperature_scale(&block(8), b), 8.0);
    assert_eq!(temperature_scale(&block(8), None), 1.0);
    // 16 cells: 256 / 16 = 16, clamped to 4: 8.
    assert_eq!(temperature_scale(&block(4), b), 8.0);
    // 144 cells: (16 / 9)^(3/2) = 64 / 27.
    assert!((temperature_scale(&block(12), b) - 64.0 / 27.0).abs() < 1e-6);
}

#[test]
fn a_budgeted_chain_runs_its_temperatures_scaled_to_the_mission() {
    // 64 valid cells: the factor is 8 (by hand, above), every level's
    // temperature is 8 T_init times alpha, level times, and the levels are
    // the schedule's.
    let m = block(8);
    for budget in [7u64, 95, 400] {
        let cfg = PlannerConfig {
            chains: 1,
            budget: Some(budget),
            ..PlannerConfig::default()
        };
        assert_eq!(walk_levels(&m, &cfg, 8.0), budget);
    }
    // Without a budget the paper's temperatures (a short schedule).
    let cfg = PlannerConfig {
        schedule: Schedule {
            t_init: 1.83e-3,
            t_end: 1.5e-3,
            alpha: 0.954,
            per_level: 30,
        },
        chains: 1,
        ..PlannerConfig::default()
    };
    assert_eq!(walk_levels(&m, &cfg, 1.0), 150);
}

/// `T_init * alpha^k` by repeated multiplication in f32 (SPEC 11), `k` times.
fn cooled(t_init: f32, alpha: f32, k: u32) -> f32 {
    (0..k).fold(t_init, |t, _| t * alpha)
}

/// A schedule that needs more than `MAX_LEVELS` levels is an error naming
/// its temperatures, alpha and the cap, not a schedule cut short; `levels`
/// stays total (no panic, at most the cap).
#[test]
fn a_schedule_longer_than_the_cap_is_refused() {
    // alpha = 0.999999 with the paper's temperatures: ln(2.11e-5 / 1.83e-3)
    // / ln(0.999999) = 4.46 million levels.
    let long = Schedule {
        alpha: 0.999_999,
        ..Schedule::PAPER
    };
    let e = long.validate().unwrap_err();
    assert_eq!(
        e,
        Error::ScheduleTooLong {
            t_init: 1.83e-3,
            t_end: 2.11e-5,
            alpha: 0.999_999,
            limit: 1_000_000
        }
    );
    let text = e.to_string();
    for part in [
        "t_init = 0.00183",
        "t_end = 2.11e-5",
        // alpha within 5e-6 of 1 shows as 1 minus the difference: the f32
        // nearest 0.999999 is 1 - 17 / 2^24 = 1 - 1.01328e-6.
        "alpha = 1 - 1.01328e-6",
        "more than 1000000 temperature levels",
    ] {
        assert!(text.contains(part), "{text:?} lacks {part:?}");
    }
    assert_eq!(long.levels(), MAX_LEVELS);
    let cfg = PlannerConfig {
        schedule: long,
        ..PlannerConfig::default()
    };
    assert_eq!(cfg.validate(), Err(e));

    // The largest alpha below 1 (1 - 2^-24): the product can stall in f32;
    // refused all the same, and `levels` ends.
    let stalled = Schedule {
        t_init: 1.0,
        t_end: 0.25,
        alpha: 1.0 - 2f32.powi(-24),
        per_level: 1,
    };
    assert!(matches!(
        stalled.validate(),
        Err(Error::ScheduleTooLong { .. })
    ));
    assert_eq!(stalled.levels(), MAX_LEVELS);
}

/// The cap is exact: with `T_end` the temperature after `MAX_LEVELS - 1`
/// coolings the schedule has `MAX_LEVELS` levels and is accepted; with
/// `T_end` the one after `MAX_LEVELS` coolings it would need one more.
#[test]
fn a_schedule_of_exactly_the_cap_is_accepted() {
    let alpha = 0.99999f32;
    let last = cooled(1.0, alpha, MAX_LEVELS - 1);
    let next = last * alpha;
    assert!(next < last && next > 0.0, "{last} {next}");
    let at_cap = Schedule {
        t_init: 1.0,
        t_end: last,
        alpha,
        per_level: 1,
    };
    assert_eq!(at_cap.validate(), Ok(()));
    assert_eq!(at_cap.levels(), MAX_LEVELS);
    let over = Schedule {
        t_end: next,
        ..at_cap
    };
    assert!(matches!(
        over.validate(),
        Err(Error::ScheduleTooLong {
            limit: 1_000_000,
            ..
        })
    ));
}
