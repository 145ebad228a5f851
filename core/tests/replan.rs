//! Replanning at a rendezvous (SPEC section 11, issue 5): the past is kept,
//! the new plan is never worse over the rest, budgets and cancellation give
//! valid plans, a lost UAV's area is taken over, an updated POC map is
//! honoured, the remainder mission's offsets are consistent with the whole
//! mission, and the result is deterministic.
//!
//! Expected values are derived independently of the replanner: the remainder
//! mission is checked against evaluations of the whole mission, the inputs at
//! the rendezvous (knowledge, last exchanges, states) are computed here from
//! the metrics of the plan flown so far.

mod common;

use common::build;
use nartplan_core::plan::replan::{
    assemble, prepare, replan, state_at, Rendezvous, ReplanOutcome, ReplanScratch,
};
use nartplan_core::plan::{
    better, chain_candidates, plan, Chain, Outcome, PlannerConfig, Schedule,
};
use nartplan_core::{
    metrics, Bounds, Error, Evaluator, Knowledge, KnownVisits, LastExchange, Mission,
    MissionBuilder, Objective, Param, Plan, RadioParams, Remainder, RestPoc, UavState, UseCase,
};

/// A short schedule so debug-mode tests stay fast: 4 levels of 150 candidates.
const SHORT: Schedule = Schedule {
    t_init: 1.83e-3,
    t_end: 1.5e-3,
    alpha: 0.954,
    per_level: 150,
};

/// The rendezvous step of these tests.
const S0: u16 = 30;

/// Environment A (16 x 16 cells of 200 m, uniform POC 0.648), three UAVs and the use case's entity.
fn env_a(case: UseCase) -> Box<Mission> {
    let mut b = MissionBuilder::new(16, 16, 200.0);
    b.cooperation = case.cooperation();
    if case.distance_only() {
        b.radio = RadioParams::DISTANCE_10M;
    }
    b.uav().unwrap().uav().unwrap().uav().unwrap();
    match case {
        UseCase::StaticEntity => {
            b.static_entity(8, 8).unwrap();
        }
        UseCase::MobileEntity1 | UseCase::MobileEntity2 => {
            b.mobile_entity().unwrap();
        }
        _ => {}
    }
    build(&b).unwrap()
}

/// A quickly optimised plan of `m`.
fn base_plan(m: &Mission, seed: u64) -> Plan {
    let cfg = PlannerConfig {
        schedule: SHORT,
        chains: 2,
        budget: Some(1200),
        seed,
    };
    let mut chain = Box::new(Chain::new());
    let mut best = Plan::new();
    plan(m, &cfg, &mut chain, &mut best, &mut |_| true).unwrap();
    best
}

/// `plan` cut after step `s0` (what has been flown).
fn flown(plan: &Plan, s0: u16) -> Plan {
    let paths: Vec<&[u16]> = plan
        .paths
        .iter()
        .map(|p| &p[..(s0 as usize + 1).min(p.len())])
        .collect();
    Plan::from_slices(&paths).unwrap()
}

/// What the team knows at `s0` if it flew `plan`: the knowledge after the
/// exchanges of step `s0` and every agent's last exchanges, from the metrics of
/// the plan flown so far (SPEC 7, 8: the VoM^ETD reset by any exchange without
/// the role-based loop, by exchanges with explorers in it; VoM^R by exchanges with relays).
fn knowledge_at(m: &Mission, plan: &Plan, s0: u16) -> (Box<Knowledge>, Vec<LastExchange>) {
    let n = m.agents().len();
    let explorers: u32 = (0..n)
        .filter(|&i| m.agents()[i].explorer)
        .map(|i| 1 << i)
        .sum();
    let relays: u32 = (0..n)
        .filter(|&i| m.agents()[i].relay)
        .map(|i| 1 << i)
        .sum();
    let role_based = m.cooperation().role_based;
    let mut last = vec![LastExchange::default(); n];
    let mut k = Box::new(Knowledge::new());
    metrics(m, &flown(plan, s0), &mut k, &mut |r| {
        for (i, a) in r.agents.iter().enumerate() {
            let p = a.partners;
            if p != 0 && (!role_based || p & explorers != 0) {
                last[i].etd = r.step;
            }
            if p != 0 && role_based && p & relays != 0 {
                last[i].relay = r.step;
            }
        }
    })
    .unwrap();
    (k, last)
}

/// Each UAV's state at `s0` if it flew `plan`; UAVs in `lost` are lost.
fn states(m: &Mission, plan: &Plan, s0: u16, lost: &[usize]) -> Vec<UavState> {
    (0..m.n_uavs())
        .map(|u| {
            let mut st = state_at(m, plan, u, s0).unwrap();
            st.flying = !lost.contains(&u);
            st
        })
        .collect()
}

fn cfg(budget: Option<u64>, seed: u64) -> PlannerConfig {
    PlannerConfig {
        schedule: SHORT,
        chains: 3,
        budget,
        seed,
    }
}

/// Everything one replan needs, owned.
struct Case {
    m: Box<Mission>,
    plan: Plan,
    states: Vec<UavState>,
    k: Box<Knowledge>,
    last: Vec<LastExchange>,
    s0: u16,
}

impl Case {
    fn new(uc: UseCase, seed: u64, lost: &[usize]) -> Case {
        Case::with_mission(env_a(uc), seed, lost, S0)
    }
    fn with_mission(m: Box<Mission>, seed: u64, lost: &[usize], s0: u16) -> Case {
        let plan = base_plan(&m, seed);
        let (k, last) = knowledge_at(&m, &plan, s0);
        let states = states(&m, &plan, s0, lost);
        Case {
            m,
            plan,
            states,
            k,
            last,
            s0,
        }
    }
    fn at<'a>(&'a self, poc: Option<&'a [f32]>) -> Rendezvous<'a> {
        Rendezvous {
            plan: &self.plan,
            s0: self.s0,
            states: &self.states,
            visits: KnownVisits::Knowledge {
                knowledge: &self.k,
                agent: 0,
            },
            last_exchange: &self.last,
            poc,
        }
    }
    fn run(
        &self,
        at: &Rendezvous,
        cfg: &PlannerConfig,
        scratch: &mut ReplanScratch,
    ) -> (Plan, ReplanOutcome) {
        let mut chain = Box::new(Chain::new());
        let mut out = Plan::new();
        let o = replan(&self.m, at, cfg, scratch, &mut chain, &mut out, &mut |_| {
            true
        })
        .unwrap();
        (out, o)
    }
}

/// The paths of the flying UAVs of `plan` from `s0` on.
fn rest_of(plan: &Plan, states: &[UavState], s0: u16) -> Plan {
    let paths: Vec<&[u16]> = plan
        .paths
        .iter()
        .zip(states)
        .filter(|(_, st)| st.flying)
        .map(|(p, _)| &p[s0 as usize..])
        .collect();
    Plan::from_slices(&paths).unwrap()
}

/// The replanned plan is valid for the whole mission: adjacent valid cells, and
/// energy within `E0` up to rounding (the past and the rest are summed separately).
fn check_whole_plan(m: &Mission, p: &Plan) {
    assert_eq!(p.paths.len(), m.n_uavs());
    for (u, path) in p.paths.iter().enumerate() {
        assert!(!path.is_empty());
        for w in path.windows(2) {
            assert!(m.grid().adjacent(w[0], w[1]), "uav{u}: not adjacent");
        }
        assert!(path.iter().all(|&c| m.grid().is_valid(c)));
        let e = m.moves().path_energy(m.grid(), path).unwrap();
        let e0 = m.energy().budget;
        assert!(e <= e0 * (1.0 + 1e-6), "uav{u} uses {e} > {e0}");
    }
    m.validate_plan(p)
        .expect("the whole new plan is a valid plan of the mission");
}

fn same_objective(a: &Objective, b: &Objective) -> bool {
    a.j.to_bits() == b.j.to_bits()
        && a.e.to_bits() == b.e.to_bits()
        && a.penalty.to_bits() == b.penalty.to_bits()
        && a.missed_rendezvous == b.missed_rendezvous
}

/// (1) Everything up to `s0` is unchanged; a lost UAV's path ends at `s0`.
#[test]
fn past_is_unchanged() {
    for (uc, lost) in [
        (UseCase::Mug, vec![]),
        (UseCase::MobileEntity2, vec![1]),
        (UseCase::BaselineC, vec![]),
        (UseCase::StaticEntity, vec![2]),
    ] {
        let c = Case::new(uc, 7, &lost);
        let mut scratch = Box::new(ReplanScratch::new());
        let (out, _) = c.run(&c.at(None), &cfg(Some(1500), 1), &mut scratch);
        check_whole_plan(&c.m, &out);
        let s = S0 as usize;
        for (u, (new, old)) in out.paths.iter().zip(&c.plan.paths).enumerate() {
            if lost.contains(&u) {
                assert_eq!(&new[..], &old[..=s], "{uc:?}: lost uav{u} must stop at s0");
            } else {
                assert_eq!(&new[..=s], &old[..=s], "{uc:?}: uav{u}'s past changed");
            }
        }
    }
}

/// (2) Never worse than the current remainder over the rest, over several
/// seeds; the reported objectives are those of fresh evaluations on the remainder mission.
#[test]
fn never_worse_than_the_current_remainder() {
    for uc in [UseCase::Mug, UseCase::MobileEntity2, UseCase::BaselineC] {
        let c = Case::new(uc, 3, &[]);
        let mut scratch = Box::new(ReplanScratch::new());
        for seed in 0..4 {
            let (out, o) = c.run(&c.at(None), &cfg(Some(900), seed), &mut scratch);
            let rm = scratch.mission();
            let mut ev = Box::new(Evaluator::new());
            let current = ev.objective(rm, &rest_of(&c.plan, &c.states, S0));
            let new = ev.objective(rm, &rest_of(&out, &c.states, S0));
            assert!(!o.repaired);
            assert!(same_objective(&current, &o.current), "{uc:?} seed {seed}");
            assert!(same_objective(&new, &o.replanned), "{uc:?} seed {seed}");
            assert!(
                new.score() >= current.score(),
                "{uc:?} seed {seed}: {} < {}",
                new.score(),
                current.score()
            );
        }
    }
}

/// (3) The budget is respected and the best-so-far is valid at any stop; a
/// budget of 0 is an error (no budget, `None`, is no cap).
#[test]
fn budget_and_cancellation() {
    let c = Case::new(UseCase::Mug, 5, &[]);
    let mut scratch = Box::new(ReplanScratch::new());

    let mut chain = Box::new(Chain::new());
    let mut out = Plan::new();
    let zero = replan(
        &c.m,
        &c.at(None),
        &cfg(Some(0), 1),
        &mut scratch,
        &mut chain,
        &mut out,
        &mut |_| true,
    );
    assert_eq!(zero.err(), Some(Error::ZeroBudget));

    for budget in [1, 2, 700, 1001] {
        let (out, o) = c.run(&c.at(None), &cfg(Some(budget), 1), &mut scratch);
        assert!(o.candidates <= budget, "{} > {budget}", o.candidates);
        assert_eq!(o.outcome, Outcome::BudgetReached);
        check_whole_plan(&c.m, &out);
        assert!(o.replanned.score() >= o.current.score());
    }

    // Cancelled at the first progress report: still a valid plan, never worse.
    let mut chain = Box::new(Chain::new());
    let mut out = Plan::new();
    let mut calls = 0;
    let o = replan(
        &c.m,
        &c.at(None),
        &cfg(None, 2),
        &mut scratch,
        &mut chain,
        &mut out,
        &mut |_| {
            calls += 1;
            false
        },
    )
    .unwrap();
    assert_eq!(calls, 1);
    assert_eq!(o.outcome, Outcome::Cancelled);
    check_whole_plan(&c.m, &out);
    assert!(o.replanned.score() >= o.current.score());
    let s = S0 as usize;
    for (new, old) in out.paths.iter().zip(&c.plan.paths) {
        assert_eq!(&new[..=s], &old[..=s]);
    }
}

/// (4) A lost UAV's remaining path is dropped and the others take over its
/// area: their new paths cover more of the cells it was going to search (and
/// nobody had searched by `s0`) than their old paths did. The grid (12 x 12),
/// budget (70 straight moves) and rendezvous (step 15) leave the two others
/// about as much energy as the unsearched cells need, so the lost UAV's share
/// is theirs to take: they cover more of it than before, and at least half
/// over the three seeds.
#[test]
fn others_take_over_a_lost_uavs_area() {
    let mut total = (0, 0);
    for seed in [11, 12, 13] {
        let mut b = MissionBuilder::new(12, 12, 200.0);
        b.cooperation = UseCase::Mug.cooperation();
        b.energy.budget = 70.0 * 23.28 + 0.5;
        b.uav().unwrap().uav().unwrap().uav().unwrap();
        let c = Case::with_mission(build(&b).unwrap(), seed, &[2], 15);
        let mut scratch = Box::new(ReplanScratch::new());
        let full = PlannerConfig {
            schedule: Schedule {
                per_level: 60,
                ..Schedule::PAPER
            },
            // One chain, as `default_chains` gives for a budget this small (SPEC 11: the
            // schedule is fitted to the budget, so one chain cools fully).
            chains: 1,
            budget: Some(15_000),
            seed,
        };
        let (out, _) = c.run(&c.at(None), &full, &mut scratch);
        assert_eq!(scratch.mission().n_uavs(), 2, "the lost UAV is left out");
        let s = c.s0 as usize;
        let searched: Vec<u16> = c.plan.paths.iter().flat_map(|p| p[..=s].to_vec()).collect();
        let mut orphaned: Vec<u16> = c.plan.paths[2][s + 1..]
            .iter()
            .copied()
            .filter(|x| !searched.contains(x))
            .collect();
        orphaned.sort_unstable();
        orphaned.dedup();
        assert!(orphaned.len() >= 10, "the lost UAV had work left");
        let covered = |p: &Plan| {
            let cells: Vec<u16> = p.paths[..2]
                .iter()
                .flat_map(|q| q[s + 1..].to_vec())
                .collect();
            orphaned.iter().filter(|x| cells.contains(x)).count()
        };
        let (before, after) = (covered(&c.plan), covered(&out));
        println!(
            "seed {seed}: the others cover {after} of the {} orphaned cells, before {before}",
            orphaned.len()
        );
        assert!(
            after > before,
            "seed {seed}: the others cover {after} of the {} orphaned cells, before {before}",
            orphaned.len()
        );
        total.0 += after;
        total.1 += orphaned.len();
        assert_eq!(&out.paths[2][..], &c.plan.paths[2][..=s]);
    }
    // Half of the orphaned cells over the three seeds, not in each: since the
    // meeting starts, seed 13's plan has the two UAVs meet again and covers 16
    // of its 41 (seeds 11, 12: 25 of 37, 30 of 35).
    assert!(
        2 * total.0 >= total.1,
        "the others cover {} of {} orphaned cells",
        total.0,
        total.1
    );
}

/// Visits by the flying UAVs after `s0` to cells for which `inside` holds.
fn visits_after(p: &Plan, inside: &dyn Fn(u16) -> bool) -> usize {
    p.paths
        .iter()
        .map(|q| q[S0 as usize + 1..].iter().filter(|&&c| inside(c)).count())
        .sum()
}

/// (5) An updated POC map is honoured: all the probability in one far corner
/// draws the team there; a cleared area is left alone.
#[test]
fn updated_poc_map_is_honoured() {
    let c = Case::new(UseCase::Mug, 9, &[]);
    let g = c.m.grid();
    let mut scratch = Box::new(ReplanScratch::new());

    // The corner 4 x 4 block farthest from the UAVs' cells at s0.
    let s = S0 as usize;
    let corners = [(0u16, 0u16), (12, 0), (0, 12), (12, 12)];
    let dist = |&(x0, y0): &(u16, u16)| -> u32 {
        c.plan
            .paths
            .iter()
            .map(|p| {
                let (x, y) = g.xy(p[s]);
                (x.abs_diff(x0 + 2) as u32).max(y.abs_diff(y0 + 2) as u32)
            })
            .min()
            .unwrap()
    };
    let &(x0, y0) = corners.iter().max_by_key(|c| dist(c)).unwrap();
    let block = |cell: u16| {
        let (x, y) = g.xy(cell);
        (x0..x0 + 4).contains(&x) && (y0..y0 + 4).contains(&y)
    };
    let map: Vec<f32> = (0..g.len() as u16)
        .map(|cell| if block(cell) { 0.3 / 16.0 } else { 0.0 })
        .collect();
    let (out, o) = c.run(&c.at(Some(&map)), &cfg(Some(3000), 4), &mut scratch);
    let (before, after) = (visits_after(&c.plan, &block), visits_after(&out, &block));
    assert!(
        after >= 8,
        "the block gets {after} visits (before {before})"
    );
    assert!(after > before);
    assert!(o.replanned.j > o.current.j);
    assert!((scratch.mission().poc_total() - 0.3).abs() < 1e-6);

    // Clear the cells the old plan was going to search in the next 20 steps.
    let soon: Vec<u16> = c
        .plan
        .paths
        .iter()
        .flat_map(|p| p[s + 1..(s + 21).min(p.len())].to_vec())
        .collect();
    let cleared = |cell: u16| soon.contains(&cell);
    let mut map = vec![0.0f32; g.len()];
    for (cell, v) in map.iter_mut().enumerate() {
        let seen = c.k.known_visits(0, cell as u16, c.m.agents().len());
        let poc = c.m.poc(cell as u16) * c.m.sensor().miss(seen);
        *v = if cleared(cell as u16) { 0.0 } else { poc };
    }
    let (out, _) = c.run(&c.at(Some(&map)), &cfg(Some(3000), 4), &mut scratch);
    let (before, after) = (
        visits_after(&c.plan, &cleared),
        visits_after(&out, &cleared),
    );
    assert!(
        2 * after < before,
        "cleared cells get {after} visits, {before} before"
    );
}

/// (6) The remainder mission from `s0 = 0` with nothing known, the plan's
/// starts, the full budget and no start visit evaluates every plan exactly as the mission does.
#[test]
fn remainder_from_step_0_is_the_mission() {
    for uc in nartplan_core::reward::USE_CASES {
        let m = env_a(uc);
        let p = base_plan(&m, 21);
        let uavs: Vec<UavState> = p
            .paths
            .iter()
            .map(|q| UavState {
                cell: q[0],
                heading: None,
                energy: m.energy().budget,
                flying: true,
            })
            .collect();
        let last = vec![LastExchange::default(); m.agents().len()];
        let zeros = vec![0u16; m.grid().len()];
        for poc in [
            RestPoc::Discounted(KnownVisits::None),
            RestPoc::Discounted(KnownVisits::Counts(&zeros)),
            RestPoc::Map(m.poc_map()),
        ] {
            let mut rm = Box::new(Mission::new());
            m.remainder_into(
                &Remainder {
                    s0: 0,
                    uavs: &uavs,
                    last_exchange: &last,
                    poc,
                    start_visited: false,
                },
                &mut rm,
            )
            .unwrap();
            let mut ev = Box::new(Evaluator::new());
            let a = ev.objective(&m, &p);
            let b = ev.objective(&rm, &p);
            assert!(same_objective(&a, &b), "{uc:?}: {a:?} != {b:?}");
            rm.validate_plan(&p).unwrap();
        }
    }
}

/// (6b) Offsets in the middle of the mission: with everything the team
/// knows at `s0` exact (every visit so far, every exchange), each step after
/// `s0` of the remainder has the whole mission's discount, cooperation
/// rewards (bit for bit: the same VoM, CSI and links) and detection gains (up to
/// rounding: `POC (1-pod)^v` times `(1-pod)^k` against `(1-pod)^(v+k)`).
#[test]
fn remainder_steps_match_the_whole_mission() {
    for uc in [
        UseCase::Mug,
        UseCase::MobileEntity1,
        UseCase::MobileEntity2,
        UseCase::BaselineA,
    ] {
        let m = env_a(uc);
        let p = base_plan(&m, 5);
        let s = S0 as usize;
        let mut counts = vec![0u16; m.grid().len()];
        for q in &p.paths {
            for &c in &q[..=s] {
                counts[c as usize] += 1;
            }
        }
        let (_, last) = knowledge_at(&m, &p, S0);
        let uavs = states(&m, &p, S0, &[]);
        let mut rm = Box::new(Mission::new());
        m.remainder_into(
            &Remainder {
                s0: S0,
                uavs: &uavs,
                last_exchange: &last,
                poc: RestPoc::Discounted(KnownVisits::Counts(&counts)),
                start_visited: true,
            },
            &mut rm,
        )
        .unwrap();
        assert_eq!(rm.s0(), S0);
        let rest = rest_of(&p, &uavs, S0);
        rm.validate_plan(&rest).unwrap();

        let collect = |mm: &Mission, pp: &Plan| {
            let mut k = Box::new(Knowledge::new());
            let mut steps = Vec::new();
            metrics(mm, pp, &mut k, &mut |r| {
                let rewards: Vec<u32> = r.agents.iter().map(|a| a.reward.to_bits()).collect();
                steps.push((r.poc_gain, rewards));
            })
            .unwrap();
            steps
        };
        let whole = collect(&m, &p);
        let part = collect(&rm, &rest);
        assert_eq!(part.len() + s, whole.len());
        assert_eq!(part[0].0, 0.0, "{uc:?}: the visits at s0 are known already");
        let mut j_rest = 0.0f64;
        for t in 1..part.len() {
            let (g_whole, r_whole) = &whole[s + t];
            let (g_part, r_part) = &part[t];
            assert_eq!(r_part, r_whole, "{uc:?}: rewards differ at step {}", s + t);
            assert!(
                (g_part - g_whole).abs() <= 1e-5 * g_whole.abs().max(1e-6),
                "{uc:?} step {}: gain {g_part} vs {g_whole}",
                s + t
            );
            assert_eq!(rm.discount(t).to_bits(), m.discount(s + t).to_bits());
            let c: f32 = r_whole.iter().map(|&b| f32::from_bits(b)).sum();
            j_rest += (m.discount(s + t) * g_whole * (1.0 + c)) as f64;
        }
        let j = Evaluator::new().objective(&rm, &rest).j as f64;
        assert!(
            (j - j_rest).abs() <= 1e-4 * j_rest.abs(),
            "{uc:?}: J over the rest {j} vs the whole mission's steps after s0 {j_rest}"
        );
    }
}

/// (7) The same inputs and seed give the same plan, whatever memory is reused.
#[test]
fn deterministic() {
    let c = Case::new(UseCase::MobileEntity2, 13, &[0]);
    let mut s1 = Box::new(ReplanScratch::new());
    let mut s2 = Box::new(ReplanScratch::new());
    let (a, oa) = c.run(&c.at(None), &cfg(Some(1200), 77), &mut s1);
    // Dirty the second scratch first.
    let _ = c.run(&c.at(None), &cfg(Some(300), 5), &mut s2);
    let (b, ob) = c.run(&c.at(None), &cfg(Some(1200), 77), &mut s2);
    assert_eq!(a, b);
    assert!(same_objective(&oa.replanned, &ob.replanned));
    assert_eq!(oa.candidates, ob.candidates);
    let (d, _) = c.run(&c.at(None), &cfg(Some(1200), 78), &mut s2);
    assert_ne!(a, d, "another seed explores differently");
}

/// `replan` in its parts, as a host runs them on threads: `prepare`, then
/// every chain started by `start_chain` on a fresh `Chain` of its own, in
/// reverse order, run to its end; the best by `better` (ties to the lowest
/// chain); `assemble`. The same plan, objectives and counts as `replan`, with
/// and without a budget, with budgets that leave chains out (5 candidates
/// for 7 chains), with lost UAVs and a repaired rest.
#[test]
fn the_parts_on_chains_of_their_own_are_replan() {
    let c = Case::new(UseCase::Mug, 21, &[1]);
    let tired = {
        let mut c = Case::new(UseCase::BaselineA, 4, &[]);
        c.states[2].energy *= 0.5;
        c
    };
    let cases: [(&Case, PlannerConfig); 5] = [
        (&c, cfg(Some(2000), 3)),
        (&c, cfg(None, 8)),
        (
            &c,
            PlannerConfig {
                chains: 7,
                ..cfg(Some(5), 1)
            },
        ),
        (
            &c,
            PlannerConfig {
                chains: 4,
                ..cfg(Some(1003), 2)
            },
        ),
        (&tired, cfg(Some(900), 6)),
    ];
    let mut repaired = 0;
    for (k, (c, cfg)) in cases.iter().enumerate() {
        let at = c.at(None);
        let mut scratch = Box::new(ReplanScratch::new());
        let (want, o) = c.run(&at, cfg, &mut scratch);
        repaired += usize::from(o.repaired);

        let mut scratch = Box::new(ReplanScratch::new());
        let mut lent = Box::new(Chain::new());
        let search = prepare(&c.m, &at, cfg, &mut scratch, &mut lent).unwrap();
        assert_eq!(search.repaired, o.repaired, "case {k}");
        let n = cfg.active_chains();
        let mut results = vec![];
        let mut current = None;
        for i in (0..n).rev() {
            let mut chain = Box::new(Chain::new());
            let rest = search.start_chain(&scratch, cfg, i, &mut chain).unwrap();
            assert_eq!(rest.is_some(), i == 0, "case {k}, chain {i}");
            current = current.or(rest);
            let status = chain.run(scratch.mission(), u64::MAX);
            assert_eq!(status.ran, chain_candidates(cfg, i), "case {k}, chain {i}");
            results.push((
                i,
                chain.best_objective(),
                chain.best_plan().clone(),
                status.ran,
            ));
        }
        results.reverse();
        let mut best = 0;
        for (i, r) in results.iter().enumerate() {
            if better(&r.1, r.0, &results[best].1, results[best].0) {
                best = i;
            }
        }
        let mut got = Plan::new();
        assemble(&at, &results[best].2, &mut got).unwrap();
        assert_eq!(got, want, "case {k}");
        assert!(same_objective(&results[best].1, &o.replanned), "case {k}");
        assert!(same_objective(&current.unwrap(), &o.current), "case {k}");
        let ran: u64 = results.iter().map(|r| r.3).sum();
        assert_eq!(ran, o.candidates, "case {k}");
    }
    assert_eq!(repaired, 1, "the tired UAV's rest is repaired");
}

/// The parts used carelessly do not panic: a chain started on a scratch no
/// `prepare` filled (an empty remainder mission), with another
/// configuration, or past the chains; `assemble` of a rest with too few or
/// too many paths (the missing futures are empty, the extra ones unused).
#[test]
fn the_parts_misused_do_not_panic() {
    let c = Case::new(UseCase::Mug, 2, &[]);
    let at = c.at(None);
    let mut scratch = Box::new(ReplanScratch::new());
    let mut chain = Box::new(Chain::new());
    let search = prepare(&c.m, &at, &cfg(Some(300), 1), &mut scratch, &mut chain).unwrap();
    let fresh = Box::new(ReplanScratch::new());
    for budget in [None, Some(7), Some(300)] {
        for i in [0, 1, 2, 9] {
            let cfg = PlannerConfig {
                chains: 3,
                ..cfg(budget, 5)
            };
            for sc in [&fresh, &scratch] {
                let mut ch = Box::new(Chain::new());
                if search.start_chain(sc, &cfg, i, &mut ch).is_ok() {
                    let _ = ch.run(sc.mission(), 50);
                }
            }
        }
    }
    let mut out = Plan::new();
    let short = Plan::from_slices(&[&[c.plan.paths[0][S0 as usize]][..]]).unwrap();
    assemble(&at, &short, &mut out).unwrap();
    assert_eq!(out.paths.len(), c.m.n_uavs());
    let whole = rest_of(&c.plan, &c.states, S0);
    let mut more = whole.clone();
    more.push_path(&whole.paths[0]).unwrap();
    assemble(&at, &more, &mut out).unwrap();
    let mut want = Plan::new();
    assemble(&at, &whole, &mut want).unwrap();
    assert_eq!(out, want);
}

/// A UAV with less energy than its planned path needs: the current remainder is
/// repaired (cut to the energy left), and the result fits the new budget.
#[test]
fn less_energy_than_planned_repairs_the_remainder() {
    let mut c = Case::new(UseCase::Mug, 17, &[]);
    c.states[1].energy *= 0.5;
    let mut scratch = Box::new(ReplanScratch::new());
    let (out, o) = c.run(&c.at(None), &cfg(Some(600), 3), &mut scratch);
    assert!(o.repaired);
    assert!(o.replanned.score() >= o.current.score());
    let rm = scratch.mission();
    let rest = &out.paths[1][S0 as usize..];
    let e = rm
        .moves()
        .path_energy_from(rm.grid(), rest, c.states[1].heading)
        .unwrap();
    assert!(e <= c.states[1].energy);
    assert!(rest.len() < c.plan.paths[1].len() - S0 as usize);
}

/// A battery reading above the model's (E0 at the rendezvous, more than E0
/// minus the flown energy) is capped: the remainder's budget is what E0
/// leaves, and the whole new plan is valid for the mission.
#[test]
fn more_energy_than_the_model_is_capped_at_e0() {
    let mut c = Case::new(UseCase::Mug, 23, &[]);
    let model: Vec<f32> = c.states.iter().map(|st| st.energy).collect();
    let e0 = c.m.energy().budget;
    for st in c.states.iter_mut() {
        st.energy = e0;
    }
    let mut scratch = Box::new(ReplanScratch::new());
    let (out, o) = c.run(&c.at(None), &cfg(Some(600), 5), &mut scratch);
    assert!(o.replanned.score() >= o.current.score());
    check_whole_plan(&c.m, &out);
    for (u, left) in model.iter().enumerate() {
        // E0 minus the flown path's energy, summed here from the costs.
        let flown = &c.plan.paths[u][..=S0 as usize];
        let used = c.m.moves().path_energy(c.m.grid(), flown).unwrap();
        assert_eq!(scratch.mission().uav_budget(u), e0 - used);
        assert_eq!(*left, e0 - used, "state_at gives the same remaining energy");
    }
}

/// Bad inputs are rejected with errors naming the input and the limit.
#[test]
fn bad_inputs_get_exact_errors() {
    let c = Case::new(UseCase::Mug, 2, &[]);
    // Runs a replan with the states and rendezvous `f` changed from the good ones.
    fn try_with<'a>(c: &'a Case, f: impl FnOnce(&mut Vec<UavState>) -> Rendezvous<'a>) -> Error {
        let mut states = c.states.clone();
        let at = f(&mut states);
        let at = Rendezvous {
            states: &states,
            ..at
        };
        let mut scratch = Box::new(ReplanScratch::new());
        let mut chain = Box::new(Chain::new());
        let mut out = Plan::new();
        let e = replan(
            &c.m,
            &at,
            &cfg(Some(10), 0),
            &mut scratch,
            &mut chain,
            &mut out,
            &mut |_| true,
        )
        .unwrap_err();
        assert!(out.paths.is_empty(), "out is written only on success");
        e
    }
    // Only uav1 flying, at a step past the end of its path.
    let len1 = c.plan.paths[1].len() as u16;
    assert_eq!(
        try_with(&c, |st| {
            st[0].flying = false;
            st[2].flying = false;
            Rendezvous {
                s0: len1,
                ..c.at(None)
            }
        }),
        Error::StepBeyondPath {
            uav: 1,
            step: len1,
            len: len1
        }
    );
    assert_eq!(
        try_with(&c, |st| {
            st.pop();
            c.at(None)
        }),
        Error::StateCountMismatch {
            expected: 3,
            got: 2
        }
    );
    let cell = c.plan.paths[0][S0 as usize];
    let other = c.plan.paths[0][S0 as usize + 1];
    assert_eq!(
        try_with(&c, |st| {
            st[0].cell = other;
            c.at(None)
        }),
        Error::StateCellMismatch {
            uav: 0,
            step: S0,
            plan: cell,
            state: other
        }
    );
    assert_eq!(
        try_with(&c, |st| {
            st[2].heading = Some(8);
            c.at(None)
        }),
        Error::InvalidHeading { uav: 2, heading: 8 }
    );
    let h = c.states[2].heading;
    let wrong = h.map(|d| (d + 1) % 8);
    assert_eq!(
        try_with(&c, |st| {
            st[2].heading = wrong;
            c.at(None)
        }),
        Error::StateHeadingMismatch {
            uav: 2,
            step: S0,
            plan: h,
            state: wrong
        }
    );
    match try_with(&c, |st| {
        st[1].energy = f32::NAN;
        c.at(None)
    }) {
        Error::OutOfRange {
            what: Param::RemainingEnergy,
            value,
            min,
            max,
            bounds: Bounds::Closed,
        } => {
            assert!(value.is_nan());
            assert_eq!((min, max), (0.0, 2000.0));
        }
        e => panic!("unexpected {e:?}"),
    }
    assert!(matches!(
        try_with(&c, |st| {
            st[1].energy = -1.0;
            c.at(None)
        }),
        Error::OutOfRange {
            what: Param::RemainingEnergy,
            ..
        }
    ));
    assert_eq!(
        try_with(&c, |st| {
            st.iter_mut().for_each(|s| s.flying = false);
            c.at(None)
        }),
        Error::NoFlyingUav
    );
    let late = vec![
        LastExchange {
            etd: S0 + 1,
            relay: 0
        };
        c.m.agents().len()
    ];
    assert_eq!(
        try_with(&c, |_| Rendezvous {
            last_exchange: &late,
            ..c.at(None)
        }),
        Error::ExchangeAfterStart {
            agent: 0,
            step: S0 + 1,
            s0: S0
        }
    );
    assert_eq!(
        try_with(&c, |_| Rendezvous {
            last_exchange: &late[..1],
            ..c.at(None)
        }),
        Error::ExchangeCountMismatch {
            expected: 3,
            got: 1
        }
    );
    let short_map = vec![0.001f32; 10];
    assert_eq!(
        try_with(&c, |_| c.at(Some(&short_map))),
        Error::CellCountMismatch {
            expected: 256,
            got: 10
        }
    );
    let heavy = vec![0.01f32; 256];
    assert!(matches!(
        try_with(&c, |_| c.at(Some(&heavy))),
        Error::PocTotalAboveOne { .. }
    ));
    let mut bad = vec![0.001f32; 256];
    bad[17] = f32::NAN;
    assert!(matches!(
        try_with(&c, |_| c.at(Some(&bad))),
        Error::InvalidPoc { x: 1, y: 1, .. }
    ));
    assert_eq!(
        try_with(&c, |_| Rendezvous {
            visits: KnownVisits::Knowledge {
                knowledge: &c.k,
                agent: 9
            },
            ..c.at(None)
        }),
        Error::NoSuchAgent {
            agent: 9,
            agents: 3
        }
    );
    // The messages name the input.
    let msg = format!(
        "{}",
        Error::StateCellMismatch {
            uav: 0,
            step: 30,
            plan: 5,
            state: 6
        }
    );
    assert_eq!(
        msg,
        "uav0: state cell 6 differs from the plan's cell 5 at step 30"
    );
    let msg = format!(
        "{}",
        Error::StateHeadingMismatch {
            uav: 1,
            step: 3,
            plan: None,
            state: Some(2)
        }
    );
    assert_eq!(
        msg,
        "uav1: state heading 2 differs from the plan's heading none at step 3"
    );
}

/// Memory of the replanner's state (run with `--nocapture` to see it).
#[test]
fn sizes() {
    let scratch = core::mem::size_of::<ReplanScratch>();
    let mission = core::mem::size_of::<Mission>();
    let chain = core::mem::size_of::<Chain>();
    println!(
        "ReplanScratch: {scratch} bytes ({:.1} KiB); Mission {mission} bytes; Chain {chain} bytes",
        scratch as f64 / 1024.0
    );
    // The remainder mission, two plans and one u16 visit count per cell,
    // besides alignment: nothing else.
    let plan = core::mem::size_of::<nartplan_core::Plan>();
    let visits = 2 * nartplan_core::MAX_CELLS;
    assert!(scratch <= mission + 2 * plan + visits + 64);
}

/// Meeting starts (a budgeted replan's chain 0): the steps of start `k` are
/// `j * floor(L / (k + 1))`, `L` the straight moves of the UAV with the least
/// energy left; worked out by hand for an energy of 10.5 straight moves
/// (`L` = 10) and of 0.5 (no UAV can move: none).
#[test]
fn meeting_steps_rule() {
    use nartplan_core::plan::replan::{meeting_steps, MEETING_STARTS};
    let straight = env_a(UseCase::Mug).moves().straight();
    let with_energy = |moves: f32| {
        let mut b = MissionBuilder::new(16, 16, 200.0);
        b.cooperation = UseCase::Mug.cooperation();
        b.energy.budget = moves * straight;
        for _ in 0..3 {
            b.uav().unwrap();
        }
        build(&b).unwrap()
    };
    let m = with_energy(10.5);
    let mut out = heapless::Vec::new();
    let want: [&[u16]; 4] = [&[5], &[3, 6], &[2, 4, 6], &[2, 4, 6, 8]];
    assert_eq!(MEETING_STARTS, 4);
    for (k, w) in (1..=4).zip(want) {
        meeting_steps(&m, k, &mut out);
        assert_eq!(&out[..], w, "k = {k}");
    }
    meeting_steps(&m, 0, &mut out);
    assert!(out.is_empty());
    meeting_steps(&with_energy(0.5), 1, &mut out);
    assert!(out.is_empty());
}

/// A meeting start puts every UAV that flies that far in one cell at each
/// meeting step, and its paths are valid; checked on the remainder mission
/// of environment A at step 30 with UAV 1 lost.
#[test]
fn meeting_plans_meet() {
    use nartplan_core::plan::attraction::{meeting_plan, AttractionScratch};
    let c = Case::new(UseCase::Mug, 3, &[1]);
    let mut scratch = Box::new(ReplanScratch::new());
    c.run(&c.at(None), &cfg(Some(10), 0), &mut scratch);
    let rm = scratch.mission();
    let mut p = Plan::new();
    let mut s = Box::new(AttractionScratch::new());
    for steps in [&[12u16][..], &[8, 16], &[6, 12, 18]] {
        meeting_plan(
            rm,
            &mut nartplan_core::plan::anneal::chain_rng(1, 0),
            &mut p,
            &mut s,
            steps,
        );
        assert!(rm.validate_plan(&p).is_ok(), "{steps:?}");
        for &st in steps {
            let cells: Vec<u16> = p
                .paths
                .iter()
                .filter_map(|q| q.get(st as usize).copied())
                .collect();
            assert!(
                cells.len() >= 2,
                "{steps:?}: fewer than 2 UAVs at step {st}"
            );
            assert!(
                cells.iter().all(|&x| x == cells[0]),
                "{steps:?}: step {st}: {cells:?}"
            );
        }
    }
}

/// A budgeted replan's chain 0 starts from the best of the current rest and
/// the meeting starts: with one candidate the result scores at least the
/// best of them, each evaluated here in full; losing UAV 1 at step 30 on
/// environment A that is well above the rest (the two UAVs left meet again).
#[test]
fn a_budgeted_replan_starts_from_the_best_meeting_start() {
    use nartplan_core::plan::attraction::{meeting_plan, AttractionScratch};
    use nartplan_core::plan::replan::{meeting_steps, MEETING_STARTS};
    let c = Case::new(UseCase::Mug, 3, &[1]);
    let mut scratch = Box::new(ReplanScratch::new());
    let one = PlannerConfig {
        chains: 1,
        ..cfg(Some(1), 0)
    };
    let (_, o) = c.run(&c.at(None), &one, &mut scratch);
    let rm = scratch.mission();
    let mut ev = Box::new(Evaluator::new());
    let rest = ev.objective(rm, &rest_of(&c.plan, &c.states, S0));
    assert!(same_objective(&rest, &o.current));
    let mut best = rest.score();
    let (mut p, mut s, mut steps) = (
        Plan::new(),
        Box::new(AttractionScratch::new()),
        heapless::Vec::new(),
    );
    for k in 1..=MEETING_STARTS {
        meeting_steps(rm, k, &mut steps);
        meeting_plan(
            rm,
            &mut nartplan_core::plan::anneal::chain_rng(0, 0),
            &mut p,
            &mut s,
            &steps,
        );
        best = best.max(ev.objective(rm, &p).score());
    }
    assert!(
        best > rest.score() + 0.01,
        "no meeting start beats the rest: {best}"
    );
    assert!(
        o.replanned.score() >= best,
        "{} < {best}",
        o.replanned.score()
    );
}
