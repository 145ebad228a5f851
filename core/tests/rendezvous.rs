//! Mandated rendezvous (SPEC section 9, revised): for Baselines B and C every
//! chain starts from a plan that meets every rendezvous, the search keeps
//! meeting plans only, and a mission whose rendezvous cannot be met is
//! reported before the search.

mod common;

use common::{build, distance_radio};
use nartplan_core::plan::anneal::{chain_rng, Chain};
use nartplan_core::plan::attraction::{initial_plan, AttractionScratch};
use nartplan_core::plan::replan::{replan, state_at, ReplanScratch};
use nartplan_core::plan::{plan, PlannerConfig, Rendezvous, ReplanOutcome, Schedule};
use nartplan_core::poc::Gaussian;
use nartplan_core::{
    Error, Evaluator, KnownVisits, LastExchange, Mission, MissionBuilder, Plan, PocSource, UseCase,
};

/// Environment B's POC mixture (`examples/env-b.toml`).
const ENV_B: [Gaussian; 3] = [
    Gaussian {
        x: 4.0,
        y: 4.0,
        sigma: 1.5,
        weight: 0.40,
    },
    Gaussian {
        x: 11.0,
        y: 6.0,
        sigma: 2.0,
        weight: 0.35,
    },
    Gaussian {
        x: 6.0,
        y: 12.0,
        sigma: 1.5,
        weight: 0.25,
    },
];

/// Environment A (uniform) or B (mixture), 16 x 16 cells of 200 m, three free
/// UAVs, Baseline B (distance-only links of 10 m) or C (802.11g).
fn env(b_env: bool, case: UseCase) -> Box<Mission> {
    let mut b = MissionBuilder::new(16, 16, 200.0);
    if b_env {
        b.poc = PocSource::Mixture {
            components: &ENV_B,
            total: 0.648,
        };
    }
    b.cooperation = case.cooperation();
    if case.distance_only() {
        b.radio = distance_radio(10.0);
    }
    b.uav().unwrap().uav().unwrap().uav().unwrap();
    build(&b).unwrap()
}

fn missions() -> Vec<(&'static str, Box<Mission>)> {
    vec![
        ("A/B", env(false, UseCase::BaselineB)),
        ("A/C", env(false, UseCase::BaselineC)),
        ("B/B", env(true, UseCase::BaselineB)),
        ("B/C", env(true, UseCase::BaselineC)),
    ]
}

#[test]
fn rendezvous_steps_are_17_34_51_68() {
    // E0 = 2000, straight move 200 m * 0.1164 = 23.28: L_nom = floor(85.9) = 85,
    // T_R = floor(85 / 5) = 17 (SPEC section 9).
    let m = env(false, UseCase::BaselineB);
    assert_eq!(m.rendezvous_steps(), &[17, 34, 51, 68]);
}

#[test]
fn attraction_starts_meet_every_rendezvous() {
    let mut ev = Box::new(Evaluator::new());
    let mut s = Box::new(AttractionScratch::new());
    for (name, m) in missions() {
        for seed in 0..12u64 {
            let mut rng = chain_rng(seed, 0);
            let mut p = Plan::new();
            initial_plan(&m, &mut rng, &mut p, &mut s);
            m.validate_plan(&p).unwrap();
            let obj = ev.objective(&m, &p);
            assert_eq!(obj.missed_rendezvous, 0, "{name} seed {seed}");
            assert_eq!(obj.penalty, 0.0, "{name} seed {seed}");
            // The UAVs are in the mission at the rendezvous: every path reaches
            // step 68 (85 straight moves of energy), so the meetings are real.
            for (u, path) in p.paths.iter().enumerate() {
                assert!(
                    path.len() > 68,
                    "{name} seed {seed} UAV {u}: {}",
                    path.len()
                );
                for &st in m.rendezvous_steps() {
                    assert_eq!(path[st as usize], p.paths[0][st as usize]);
                }
            }
        }
    }
}

#[test]
fn plans_with_any_budget_meet_every_rendezvous() {
    let mut ev = Box::new(Evaluator::new());
    let mut chain = Box::new(Chain::new());
    for (name, m) in missions() {
        for budget in [1u64, 10, 100, 1000] {
            for seed in [0u64, 3, 7] {
                let cfg = PlannerConfig {
                    chains: 2,
                    budget: Some(budget),
                    seed,
                    ..PlannerConfig::default()
                };
                let mut best = Plan::new();
                let (obj, _) = plan(&m, &cfg, &mut chain, &mut best, &mut |_| true).unwrap();
                m.validate_plan(&best).unwrap();
                assert_eq!(obj.missed_rendezvous, 0, "{name} B {budget} seed {seed}");
                let again = ev.objective(&m, &best);
                assert_eq!(again.missed_rendezvous, 0, "{name} B {budget} seed {seed}");
                assert_eq!(again.j.to_bits(), obj.j.to_bits());
                // Every chain's start meets too.
                for c in 0..cfg.chains {
                    chain.start(&m, &cfg, c).unwrap();
                    assert_eq!(chain.initial_objective().missed_rendezvous, 0);
                }
            }
        }
    }
}

#[test]
fn fixed_starts_meet_half_way() {
    // E0 = 600: L_nom = floor(600 / 23.28) = floor(25.8) = 25, T_R = floor(25 / 5) = 5,
    // rendezvous at 5, 10, 15, 20. UAVs fixed 10 cells apart on row 0 can meet
    // only at (5, 0) at step 5: 5 straight moves each.
    let m = two_fixed(10, 0);
    assert_eq!(m.rendezvous_steps(), &[5, 10, 15, 20]);
    let mut rng = chain_rng(1, 0);
    let mut p = Plan::new();
    let mut s = Box::new(AttractionScratch::new());
    initial_plan(&m, &mut rng, &mut p, &mut s);
    m.validate_plan(&p).unwrap();
    assert_eq!(p.paths[0][5], 5);
    assert_eq!(p.paths[1][5], 5);
    assert_eq!(Evaluator::new().objective(&m, &p).missed_rendezvous, 0);
}

#[test]
fn rendezvous_out_of_reach_are_reported_before_the_search() {
    // As above, but the UAVs are fixed at opposite corners, 15 cells apart:
    // no cell is within 5 moves of both.
    let m = two_fixed(15, 15);
    let mut chain = Box::new(Chain::new());
    let mut best = Plan::new();
    let mut calls = 0;
    let err = plan(
        &m,
        &PlannerConfig::default(),
        &mut chain,
        &mut best,
        &mut |_| {
            calls += 1;
            true
        },
    )
    .unwrap_err();
    assert_eq!(
        err,
        Error::RendezvousUnmeetable {
            step: 5,
            uavs: None
        }
    );
    assert_eq!(calls, 0, "the search ran");
    assert!(err.to_string().contains("step 5"));
}

#[test]
fn a_link_too_short_for_co_located_uavs_is_reported() {
    // Distance-only links of 1.5 m; UAVs 0 and 1 fly 2 m apart in altitude:
    // even in one cell they are out of range.
    let mut b = MissionBuilder::new(16, 16, 200.0);
    b.cooperation = UseCase::BaselineB.cooperation();
    b.radio = distance_radio(1.5);
    b.uav().unwrap().uav().unwrap().uav().unwrap();
    let m = build(&b).unwrap();
    let mut chain = Box::new(Chain::new());
    let err = chain.start(&m, &PlannerConfig::default(), 0).unwrap_err();
    assert_eq!(
        err,
        Error::RendezvousUnmeetable {
            step: 17,
            uavs: Some((0, 1))
        }
    );
    // Without global rendezvous the same radio is no obstacle.
    b.cooperation = UseCase::Mug.cooperation();
    let m = build(&b).unwrap();
    chain.start(&m, &PlannerConfig::default(), 0).unwrap();
}

/// Replans `current` at step `s0` with every UAV flying and meeting there
/// (states from the plan, every UAV's visits of steps `0..=s0` known, last
/// exchanges at `etd`), once per configuration of `cfgs`: for each, the
/// outcome, the new plan (checked by a fresh evaluation to miss no
/// rendezvous) and the remainder mission's rendezvous steps.
/// A replan's inputs at `s0` from `current`: each UAV's state, the visits
/// of steps `0..=s0`, every agent's last exchange with an explorer at `etd`.
fn inputs(
    m: &Mission,
    current: &Plan,
    s0: u16,
    etd: u16,
) -> (Vec<nartplan_core::UavState>, Vec<u16>, Vec<LastExchange>) {
    let states = (0..m.n_uavs())
        .map(|u| state_at(m, current, u, s0).unwrap())
        .collect();
    let mut visits = vec![0u16; m.grid().len()];
    for p in current.paths.iter() {
        for &c in &p[..=(s0 as usize).min(p.len() - 1)] {
            visits[c as usize] += 1;
        }
    }
    let last = vec![LastExchange { etd, relay: 0 }; m.agents().len()];
    (states, visits, last)
}

/// 16 x 16 cells of 200 m, `E0` = 600 (rendezvous at steps 5, 10, 15, 20),
/// Baseline C, one UAV fixed at (0, 0) and one at `(x, y)`.
fn two_fixed(x: i32, y: i32) -> Box<Mission> {
    let mut b = MissionBuilder::new(16, 16, 200.0);
    b.energy.budget = 600.0;
    b.cooperation = UseCase::BaselineC.cooperation();
    b.uav_at(0, 0).unwrap().uav_at(x, y).unwrap();
    build(&b).unwrap()
}

fn replans_meet(
    m: &Mission,
    current: &Plan,
    s0: u16,
    etd: u16,
    cfgs: &[PlannerConfig],
) -> Vec<(ReplanOutcome, Vec<u16>)> {
    let (states, visits, last) = inputs(m, current, s0, etd);
    let at = Rendezvous {
        plan: current,
        s0,
        states: &states,
        visits: KnownVisits::Counts(&visits),
        last_exchange: &last,
        poc: None,
    };
    let mut scratch = Box::new(ReplanScratch::new());
    let mut chain = Box::new(Chain::new());
    let mut ev = Box::new(Evaluator::new());
    cfgs.iter()
        .map(|cfg| {
            let mut out = Plan::new();
            let o = replan(m, &at, cfg, &mut scratch, &mut chain, &mut out, &mut |_| {
                true
            })
            .unwrap();
            assert_eq!(o.replanned.missed_rendezvous, 0, "{cfg:?}");
            assert_eq!(ev.objective(m, &out).missed_rendezvous, 0, "{cfg:?}");
            assert!(o.replanned.score() >= o.current.score(), "{cfg:?}");
            (o, scratch.mission().rendezvous_steps().to_vec())
        })
        .collect()
}

/// Configurations of `chains` chains with the budgets given (`None`: the
/// paper's levels with 20 candidates each, a short whole schedule).
fn configs(chains: u32, budgets: &[Option<u64>], seed: u64) -> Vec<PlannerConfig> {
    let short = Schedule {
        per_level: 20,
        ..Schedule::PAPER
    };
    budgets
        .iter()
        .map(|&budget| PlannerConfig {
            schedule: short,
            chains,
            budget,
            seed,
        })
        .collect()
}

#[test]
fn a_replan_between_rendezvous_meets_the_rest() {
    // Baseline B on env A, planned then replanned at step 20 (between the
    // rendezvous at 17 and 34): the rest (34, 51, 68 are steps 14, 31, 48 of
    // the remainder) is met by every chain's result, whatever the budget.
    let m = env(false, UseCase::BaselineB);
    let mut chain = Box::new(Chain::new());
    let mut current = Plan::new();
    let cfg = PlannerConfig {
        chains: 2,
        budget: Some(2000),
        seed: 5,
        ..PlannerConfig::default()
    };
    let (obj, _) = plan(&m, &cfg, &mut chain, &mut current, &mut |_| true).unwrap();
    assert_eq!(obj.missed_rendezvous, 0);
    let cfgs: Vec<PlannerConfig> = [(1u64, 1u32), (100, 3), (1000, 4)]
        .iter()
        .map(|&(budget, chains)| PlannerConfig {
            chains,
            budget: Some(budget),
            seed: 2,
            ..PlannerConfig::default()
        })
        .collect();
    for (_, steps) in replans_meet(&m, &current, 20, 17, &cfgs) {
        assert_eq!(steps, [14, 31, 48]);
    }
}

#[test]
fn a_replan_from_a_rest_that_misses_the_rendezvous_meets_them() {
    // A MUG plan of env A flown as Baseline B or C (the same grid and UAVs):
    // its rest after step 10 misses the rendezvous at 17, 34, 51 and 68
    // (steps 7, 24, 41, 58 of the remainder). SPEC 9 asks every chain to
    // start meeting them, chain 0 too (SPEC 11a starts it from the current
    // rest): one chain, any budget or none, meets them all.
    let mug = env(false, UseCase::Mug);
    let mut chain = Box::new(Chain::new());
    let mut current = Plan::new();
    let cfg = PlannerConfig {
        chains: 1,
        budget: Some(2000),
        seed: 1,
        ..PlannerConfig::default()
    };
    plan(&mug, &cfg, &mut chain, &mut current, &mut |_| true).unwrap();
    for case in [UseCase::BaselineB, UseCase::BaselineC] {
        let m = env(false, case);
        let cfgs = configs(1, &[Some(1), Some(1000), None], 3);
        for (o, _) in replans_meet(&m, &current, 10, 10, &cfgs) {
            assert!(
                o.current.missed_rendezvous > 0,
                "{case:?}: the current rest misses a rendezvous"
            );
        }
    }
}

#[test]
fn rendezvous_links_can_meet_but_no_cell_can_are_met_in_a_meeting_area() {
    // 8 x 3 cells of 200 m, links up to 450 m, UAVs fixed at (0, 1) and
    // (4, 1), 800 m apart, rendezvous at steps 1 to 4: after one move each
    // they can be 400 m apart (a usable link) but never in one cell. Two
    // cells within one cell (dx² + dy² <= 1) of a centre are at most 2
    // cells apart, 400 m: usable; so the start meets step 1 around the
    // centre, and every plan, whatever the budget, misses none.
    let mut b = MissionBuilder::new(8, 3, 200.0);
    b.energy.budget = 120.0;
    b.cooperation = UseCase::BaselineC.cooperation();
    b.radio = distance_radio(450.0);
    b.uav_at(0, 1).unwrap().uav_at(4, 1).unwrap();
    let m = build(&b).unwrap();
    assert_eq!(m.rendezvous_steps(), &[1, 2, 3, 4]);
    let mut chain = Box::new(Chain::new());
    chain.check_rendezvous(&m).unwrap();
    let mut ev = Box::new(Evaluator::new());
    for (budget, chains) in [(1u64, 1u32), (10, 1), (1000, 3)] {
        let cfg = PlannerConfig {
            chains,
            budget: Some(budget),
            seed: 6,
            ..PlannerConfig::default()
        };
        let mut best = Plan::new();
        let (obj, _) = plan(&m, &cfg, &mut chain, &mut best, &mut |_| true).unwrap();
        assert_eq!(obj.missed_rendezvous, 0, "budget {budget}");
        assert_eq!(ev.objective(&m, &best).missed_rendezvous, 0);
        // Both UAVs fly through the last rendezvous.
        assert!(best.paths.iter().all(|p| p.len() > 4), "budget {budget}");
    }
    // With links only up to 350 m (< 400 m) step 1 cannot be met at all.
    b.radio = distance_radio(350.0);
    let m = build(&b).unwrap();
    assert_eq!(
        chain.check_rendezvous(&m),
        Err(Error::RendezvousUnmeetable {
            step: 1,
            uavs: None
        })
    );
}

#[test]
fn a_replan_whose_rest_meets_the_rendezvous_starts_every_chain_from_it() {
    // The UAVs fixed at opposite corners of 16 x 16 cells cannot meet at
    // step 5 (the check refuses the mission, as above), but the current
    // plan's paths end at step 1: at the rendezvous no pair is in the
    // mission (SPEC 9), so the rest meets them, and a replan from it must
    // not be refused: its chains start from it and keep them met.
    let m = two_fixed(15, 15);
    let mut chain = Box::new(Chain::new());
    assert!(chain.check_rendezvous(&m).is_err());
    let cell = |x: u16, y: u16| y * 16 + x;
    let current =
        Plan::from_slices(&[&[cell(0, 0), cell(1, 0)], &[cell(15, 15), cell(14, 15)]]).unwrap();
    let mut ev = Box::new(Evaluator::new());
    assert_eq!(ev.objective(&m, &current).missed_rendezvous, 0);
    let cfgs = configs(3, &[Some(1), Some(300), None], 4);
    for (o, _) in replans_meet(&m, &current, 0, 0, &cfgs) {
        assert_eq!(o.current.missed_rendezvous, 0);
    }
}

#[test]
fn a_replan_whose_rendezvous_cannot_be_met_returns_the_best_it_finds() {
    // The UAVs of the mission above fly on to step 5 apart (the current rest
    // misses the rendezvous at step 5, which no start can meet: 15 cells in
    // 5 steps). A replan in flight cannot refuse to replan: every chain
    // starts from the rest, and the result is never below it by score
    // (SPEC 11a), whatever the budget.
    let m = two_fixed(15, 15);
    let cell = |x: u16, y: u16| y * 16 + x;
    let a: Vec<u16> = (0..7).map(|x| cell(x, 0)).collect();
    let z: Vec<u16> = (0..7).map(|x| cell(15 - x, 15)).collect();
    let current = Plan::from_slices(&[&a, &z]).unwrap();
    let mut ev = Box::new(Evaluator::new());
    let before = ev.objective(&m, &current);
    assert!(
        before.missed_rendezvous > 0,
        "the current plan misses step 5"
    );
    let (states, visits, last) = inputs(&m, &current, 1, 0);
    let at = Rendezvous {
        plan: &current,
        s0: 1,
        states: &states,
        visits: KnownVisits::Counts(&visits),
        last_exchange: &last,
        poc: None,
    };
    let mut scratch = Box::new(ReplanScratch::new());
    let mut chain = Box::new(Chain::new());
    for cfg in configs(2, &[Some(1), Some(500), None], 6) {
        let mut out = Plan::new();
        let o = replan(
            &m,
            &at,
            &cfg,
            &mut scratch,
            &mut chain,
            &mut out,
            &mut |_| true,
        )
        .unwrap_or_else(|e| panic!("{cfg:?}: {e}"));
        assert!(o.replanned.score() >= o.current.score(), "{cfg:?}");
        assert!(
            o.replanned.missed_rendezvous > 0,
            "{cfg:?}: step 5 cannot be met"
        );
        assert_eq!(m.validate_plan(&out).map(|_| ()), Ok(()));
        // The past is kept.
        assert_eq!(&out.paths[0][..2], &a[..2]);
        assert_eq!(&out.paths[1][..2], &z[..2]);
    }
}
