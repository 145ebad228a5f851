//! Group replanning (SPEC 11a, issue 16 item 1): a meeting of some UAVs
//! replans only their rest; the UAVs not in the meeting keep their whole
//! paths, every later usable member / non-member link of the current plan
//! stays usable, the result is never worse than the current rest, and a
//! meeting of every flying UAV is exactly `replan`.
//!
//! Expected values are derived independently of the planner: links are
//! decided here from the radio model directly (the 3-D distance between cell
//! centres and `LinkModel::usable`), commitments are enumerated here from the
//! plan's cells, objectives are fresh evaluations on the remainder mission.

mod common;

use common::{build, distance_radio};
use nartplan_core::plan::group::{
    commitments, presumed_lost, replan_group, Commitment, Commitments, GroupRendezvous,
    LOSS_GRACE_STEPS,
};
use nartplan_core::plan::replan::{replan, state_at, Rendezvous, ReplanOutcome, ReplanScratch};
use nartplan_core::plan::{plan, Chain, PlannerConfig, Schedule};
use nartplan_core::poc::Gaussian;
use nartplan_core::{
    metrics, Error, Evaluator, Knowledge, KnownVisits, LastExchange, Mission, MissionBuilder,
    Objective, Plan, PocSource, UavState, UseCase,
};

/// A short schedule so debug-mode tests stay fast: 4 levels of 150 candidates.
const SHORT: Schedule = Schedule {
    t_init: 1.83e-3,
    t_end: 1.5e-3,
    alpha: 0.954,
    per_level: 150,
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

/// Environment A (uniform, `examples/env-a.toml`) or B (mixture,
/// `examples/env-b.toml`): 16 x 16 cells of 200 m, `uavs` UAVs, MUG.
fn env(b_env: bool, uavs: usize) -> Box<Mission> {
    let mut b = MissionBuilder::new(16, 16, 200.0);
    if b_env {
        b.poc = PocSource::Mixture {
            components: &ENV_B,
            total: 0.648,
        };
    }
    b.cooperation = UseCase::Mug.cooperation();
    for _ in 0..uavs {
        b.uav().unwrap();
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

fn cfg(budget: Option<u64>, seed: u64) -> PlannerConfig {
    PlannerConfig {
        schedule: SHORT,
        chains: 3,
        budget,
        seed,
    }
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

/// Every agent's last exchanges at `s0` if the team flew `plan` (MUG: any
/// exchange resets `VoM^ETD`), from the metrics of the plan flown so far.
fn last_exchanges(m: &Mission, plan: &Plan, s0: u16) -> Vec<LastExchange> {
    let mut last = vec![LastExchange::default(); m.agents().len()];
    let mut k = Box::new(Knowledge::new());
    metrics(m, &flown(plan, s0), &mut k, &mut |r| {
        for (i, a) in r.agents.iter().enumerate() {
            if a.partners != 0 {
                last[i].etd = r.step;
            }
        }
    })
    .unwrap();
    last
}

/// Whether UAVs `u` and `v` in cells `a` and `b` have a usable link, from the
/// radio model directly: the distance between the cell centres (cells of
/// `cell_m` metres, altitudes `dz (u + 1)` and `dz (v + 1)`) into
/// `LinkModel::usable`.
fn usable(m: &Mission, u: usize, v: usize, a: u16, b: u16) -> bool {
    let (ax, ay) = m.grid().xy(a);
    let (bx, by) = m.grid().xy(b);
    let cell = 200.0f32;
    let dz = m.altitude_step_m() * (u as f32 - v as f32);
    let dx = (ax as f32 - bx as f32) * cell;
    let dy = (ay as f32 - by as f32) * cell;
    m.link().usable((dx * dx + dy * dy + dz * dz).sqrt())
}

/// Every (member, non-member, step > s0) at which `plan` has a usable link
/// between a member and a non-member in `flying`, by step, member, non-member.
fn expected_commitments(
    m: &Mission,
    plan: &Plan,
    s0: u16,
    members: u32,
    flying: u32,
) -> Vec<Commitment> {
    let n = m.n_uavs();
    let len = plan.paths.iter().map(|p| p.len()).max().unwrap();
    let mut out = Vec::new();
    for t in (s0 as usize + 1)..len {
        for u in (0..n).filter(|&u| members & (1 << u) != 0) {
            for v in (0..n).filter(|&v| members & (1 << v) == 0 && flying & (1 << v) != 0) {
                let (pu, pv) = (&plan.paths[u], &plan.paths[v]);
                if t < pu.len() && t < pv.len() && usable(m, u, v, pu[t], pv[t]) {
                    out.push(Commitment {
                        member: u as u8,
                        non_member: v as u8,
                        step: t as u16,
                    });
                }
            }
        }
    }
    out
}

/// Everything one group replan needs, owned.
struct Case {
    m: Box<Mission>,
    plan: Plan,
    states: Vec<UavState>,
    k: Box<Knowledge>,
    last: Vec<LastExchange>,
    s0: u16,
}

impl Case {
    fn new(m: Box<Mission>, seed: u64, s0: u16, lost: &[usize]) -> Case {
        let plan = base_plan(&m, seed);
        Case::with_plan(m, plan, s0, lost)
    }
    fn with_plan(m: Box<Mission>, plan: Plan, s0: u16, lost: &[usize]) -> Case {
        let last = last_exchanges(&m, &plan, s0);
        let mut k = Box::new(Knowledge::new());
        let mut ev = Box::new(Evaluator::new());
        nartplan_core::knowledge_at(&m, &plan, s0, &mut k, &mut ev).unwrap();
        let states = (0..m.n_uavs())
            .map(|u| {
                let mut st = state_at(&m, &plan, u, s0).unwrap();
                st.flying = !lost.contains(&u);
                st
            })
            .collect();
        Case {
            m,
            plan,
            states,
            k,
            last,
            s0,
        }
    }
    fn flying(&self) -> u32 {
        (0..self.states.len())
            .filter(|&u| self.states[u].flying)
            .map(|u| 1 << u)
            .sum()
    }
    fn at(&self) -> Rendezvous<'_> {
        Rendezvous {
            plan: &self.plan,
            s0: self.s0,
            states: &self.states,
            visits: KnownVisits::Knowledge {
                knowledge: &self.k,
                agent: 0,
            },
            last_exchange: &self.last,
            poc: None,
        }
    }
    fn group(
        &self,
        members: u32,
        cfg: &PlannerConfig,
    ) -> (Plan, ReplanOutcome, Box<ReplanScratch>) {
        let mut scratch = Box::new(ReplanScratch::new());
        let mut chain = Box::new(Chain::new());
        let mut out = Plan::new();
        let at = GroupRendezvous {
            rendezvous: self.at(),
            members,
        };
        let o = replan_group(
            &self.m,
            &at,
            cfg,
            &mut scratch,
            &mut chain,
            &mut out,
            &mut |_| true,
        )
        .unwrap();
        (out, o, scratch)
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

fn same_objective(a: &Objective, b: &Objective) -> bool {
    a.j.to_bits() == b.j.to_bits()
        && a.e.to_bits() == b.e.to_bits()
        && a.penalty.to_bits() == b.penalty.to_bits()
        && a.missed_rendezvous == b.missed_rendezvous
}

/// Checks everything SPEC 11a promises of one group replan `out` of `c`:
/// members' pasts unchanged, flying non-members' whole paths unchanged,
/// lost UAVs cut at `s0`, the whole plan valid, every commitment kept (radio
/// model on the new plan's cells), the reported objectives those of fresh
/// evaluations and never worse than the current rest. Returns the number of
/// commitments checked.
fn check_group(c: &Case, members: u32, out: &Plan, o: &ReplanOutcome, rm: &Mission) -> usize {
    let s = c.s0 as usize;
    let flying = c.flying();
    c.m.validate_plan(out).expect("the new plan is valid");
    for (u, (new, old)) in out.paths.iter().zip(&c.plan.paths).enumerate() {
        if flying & (1 << u) == 0 {
            assert_eq!(&new[..], &old[..=s], "lost uav{u} must stop at s0");
        } else if members & (1 << u) != 0 {
            assert_eq!(&new[..=s], &old[..=s], "member uav{u}'s past changed");
        } else {
            assert_eq!(&new[..], &old[..], "non-member uav{u}'s path changed");
        }
    }
    let committed = expected_commitments(&c.m, &c.plan, c.s0, members, flying);
    for k in &committed {
        let (u, v, t) = (k.member as usize, k.non_member as usize, k.step as usize);
        let (pu, pv) = (&out.paths[u], &out.paths[v]);
        assert!(
            t < pu.len() && usable(&c.m, u, v, pu[t], pv[t]),
            "commitment {k:?} broken: uav{u} at {:?}, uav{v} at {}",
            pu.get(t),
            pv[t]
        );
    }
    let mut ev = Box::new(Evaluator::new());
    let current = ev.objective(rm, &rest_of(&c.plan, &c.states, c.s0));
    let new = ev.objective(rm, &rest_of(out, &c.states, c.s0));
    assert!(!o.repaired);
    assert!(same_objective(&current, &o.current));
    assert!(same_objective(&new, &o.replanned));
    assert!(
        new.score() >= current.score(),
        "{} < {}",
        new.score(),
        current.score()
    );
    committed.len()
}

/// `commitments` lists exactly the links enumerated from the plan's cells with
/// the radio model, and nothing at or before `s0`.
#[test]
fn commitments_are_the_plans_member_non_member_links() {
    let mut total = 0;
    for b_env in [false, true] {
        let m = env(b_env, 3);
        let p = base_plan(&m, 11);
        let mut c = Box::new(Commitments::new());
        for s0 in [0u16, 10, 30, 50] {
            for members in [0b001u32, 0b010, 0b011, 0b101, 0b111] {
                commitments(&m, &p, s0, members, &mut c).unwrap();
                let want = expected_commitments(&m, &p, s0, members, 0b111);
                let got: Vec<Commitment> = c.iter().collect();
                assert_eq!(got, want, "env {b_env} s0 {s0} members {members:#b}");
                assert_eq!(c.len(), want.len());
                assert_eq!(c.is_empty(), want.is_empty());
                assert_eq!((c.s0(), c.members()), (s0, members));
                for k in &want {
                    let (u, v) = (k.member as usize, k.non_member as usize);
                    assert!(c.linked(u, v, k.step) && c.linked(v, u, k.step));
                }
                if members == 0b111 {
                    assert!(want.is_empty(), "no non-member: no commitment");
                }
                total += want.len();
            }
        }
    }
    assert!(total > 0, "the plans have member / non-member links");
    let m = env(false, 3);
    let p = base_plan(&m, 11);
    let mut c = Box::new(Commitments::new());
    assert_eq!(
        commitments(&m, &p, 5, 0, &mut c),
        Err(Error::InvalidMember { uav: None, uavs: 3 })
    );
    assert_eq!(
        commitments(&m, &p, 5, 0b1001, &mut c),
        Err(Error::InvalidMember {
            uav: Some(3),
            uavs: 3
        })
    );
}

/// A hand-made plan whose links are known: distance-only links of 250 m on
/// 200 m cells (neighbours, diagonal ones at 283 m excluded; the 2 m
/// altitude steps add under 0.01 m). UAV 0 flies along row 0, UAV 1 along
/// row 1 from step 2 (a straight neighbour below UAV 0 at steps 3..=5 and
/// again at step 8), so the pair is committed at 3, 4, 5 and 8 after a
/// meeting at step 1.
fn hand_made() -> (Box<Mission>, Plan) {
    let mut b = MissionBuilder::new(12, 3, 200.0);
    b.radio = distance_radio(250.0);
    b.uav().unwrap().uav().unwrap();
    let m = build(&b).unwrap();
    // Cell (x, y) = y * 12 + x. UAV 0 at (s, 0) at step s.
    let p0: Vec<u16> = (0..10).collect();
    let xy = [
        (0, 2),
        (1, 2),
        (2, 2),
        (3, 1),
        (4, 1),
        (5, 1),
        (6, 2),
        (7, 2),
        (8, 1),
        (9, 2),
    ];
    let p1: Vec<u16> = xy.iter().map(|&(x, y)| y * 12 + x).collect();
    let p = Plan::from_slices(&[&p0, &p1]).unwrap();
    (m, p)
}

#[test]
fn hand_made_commitments_and_the_loss_rule() {
    let (m, p) = hand_made();
    let mut c = Box::new(Commitments::new());
    commitments(&m, &p, 1, 0b01, &mut c).unwrap();
    let steps: Vec<u16> = c.iter().map(|k| k.step).collect();
    assert_eq!(steps, [3, 4, 5, 8]);
    assert!(c.iter().all(|k| (k.member, k.non_member) == (0, 1)));
    // From the meeting at step 4 on: 5 and 8 only.
    commitments(&m, &p, 4, 0b10, &mut c).unwrap();
    let got: Vec<(u8, u8, u16)> = c.iter().map(|k| (k.member, k.non_member, k.step)).collect();
    assert_eq!(got, [(1, 0, 5), (1, 0, 8)]);

    // The loss rule: LOSS_GRACE_STEPS (3) committed steps without news.
    assert_eq!(LOSS_GRACE_STEPS, 3);
    commitments(&m, &p, 1, 0b01, &mut c).unwrap();
    assert_eq!(c.committed_steps(0, 1, 1, 9), 4);
    // Heard at step 1 (the meeting): steps 3, 4 missed by step 4, 5 by step 5.
    assert!(!presumed_lost(&c, 0, 1, 1, 4));
    assert!(presumed_lost(&c, 0, 1, 1, 5));
    // Heard at step 3: 4 and 5 missed, 8 not yet reached at step 7.
    assert!(!presumed_lost(&c, 0, 1, 3, 7));
    assert!(presumed_lost(&c, 0, 1, 3, 8));
    // Heard at step 4: only 5 and 8 remain; never 3.
    assert!(!presumed_lost(&c, 0, 1, 4, 100));
    // Non-committed steps do not count, whatever the wait.
    assert!(!presumed_lost(&c, 0, 1, 8, 400));
    // Either order of the pair; no commitment with an absent pair.
    assert!(presumed_lost(&c, 1, 0, 1, 5));
    assert!(!presumed_lost(&c, 0, 0, 1, 9));
}

/// The hand-made plan replanned by UAV 0 alone: UAV 1 is frozen, and UAV 0
/// keeps a usable link to it at steps 3, 4, 5 and 8, whatever the search does.
#[test]
fn hand_made_group_replan_keeps_the_links() {
    let (m, p) = hand_made();
    let c = Case::with_plan(m, p, 1, &[]);
    for seed in 0..4 {
        for budget in [1, 5, 400, 3000] {
            let (out, o, scratch) = c.group(0b01, &cfg(Some(budget), seed));
            assert_eq!(check_group(&c, 0b01, &out, &o, scratch.mission()), 4);
            for t in [3usize, 4, 5, 8] {
                // Within 250 m on 200 m cells: the same cell or a straight neighbour.
                let (a, b) = (out.paths[0][t], out.paths[1][t]);
                let (ax, ay) = c.m.grid().xy(a);
                let (bx, by) = c.m.grid().xy(b);
                assert!(ax.abs_diff(bx) + ay.abs_diff(by) <= 1, "step {t}: {a} {b}");
            }
        }
    }
}

/// Members' pasts, non-members' paths, commitments and the score, in env A
/// and env B (MUG), for meetings of one and two of three UAVs and of two of
/// four.
#[test]
fn group_replan_keeps_faith_in_env_a_and_b() {
    let mut kept = 0;
    for b_env in [false, true] {
        for (uavs, member_sets) in [
            (3usize, vec![0b001u32, 0b010, 0b011, 0b110]),
            (4, vec![0b0011, 0b0101, 0b1000]),
        ] {
            let c = Case::new(env(b_env, uavs), 5, 30, &[]);
            for &members in &member_sets {
                let (out, o, scratch) = c.group(members, &cfg(Some(1500), 2));
                kept += check_group(&c, members, &out, &o, scratch.mission());
            }
        }
    }
    assert!(kept > 0, "some commitments were checked");
}

/// A meeting of every flying UAV is `replan`, to the bit (plan and outcome),
/// with or without a lost UAV.
#[test]
fn every_flying_uav_a_member_equals_replan() {
    for (b_env, lost) in [(false, vec![]), (true, vec![]), (false, vec![1usize])] {
        let c = Case::new(env(b_env, 3), 9, 25, &lost);
        for (seed, budget) in [(0u64, Some(900u64)), (3, Some(2)), (1, None)] {
            let cfg = cfg(budget, seed);
            let mut scratch = Box::new(ReplanScratch::new());
            let mut chain = Box::new(Chain::new());
            let mut want = Plan::new();
            let wo = replan(
                &c.m,
                &c.at(),
                &cfg,
                &mut scratch,
                &mut chain,
                &mut want,
                &mut |_| true,
            )
            .unwrap();
            let (got, go, _) = c.group(c.flying(), &cfg);
            assert_eq!(got, want, "env {b_env} lost {lost:?} seed {seed}");
            assert_eq!(go, wo);
        }
    }
}

/// A lost non-member has no commitments: its path is cut at `s0`, the
/// flying non-member keeps its path and its commitments.
#[test]
fn lost_non_member() {
    let c = Case::new(env(false, 3), 5, 30, &[2]);
    for members in [0b001u32, 0b010] {
        let (out, o, scratch) = c.group(members, &cfg(Some(1500), 4));
        check_group(&c, members, &out, &o, scratch.mission());
        assert_eq!(out.paths[2].len(), 31);
    }
}

/// Budgets down to one candidate: valid, faithful and never worse.
#[test]
fn small_budgets() {
    let c = Case::new(env(true, 3), 8, 20, &[]);
    for budget in [1u64, 2, 3, 4, 17, 250] {
        for members in [0b001u32, 0b011] {
            let (out, o, scratch) = c.group(members, &cfg(Some(budget), 1));
            assert!(o.candidates <= budget);
            check_group(&c, members, &out, &o, scratch.mission());
        }
    }
}

/// The same inputs give the same plan, with fresh or reused memory.
#[test]
fn deterministic() {
    let c = Case::new(env(false, 3), 5, 30, &[]);
    let cfg = cfg(Some(1200), 6);
    let (a, oa, _) = c.group(0b101, &cfg);
    let mut scratch = Box::new(ReplanScratch::new());
    let mut chain = Box::new(Chain::new());
    let mut b = Plan::new();
    // Dirty the chain and scratch with another replan first.
    let at = GroupRendezvous {
        rendezvous: c.at(),
        members: 0b010,
    };
    replan_group(
        &c.m,
        &at,
        &cfg,
        &mut scratch,
        &mut chain,
        &mut b,
        &mut |_| true,
    )
    .unwrap();
    let at = GroupRendezvous {
        rendezvous: c.at(),
        members: 0b101,
    };
    let ob = replan_group(
        &c.m,
        &at,
        &cfg,
        &mut scratch,
        &mut chain,
        &mut b,
        &mut |_| true,
    )
    .unwrap();
    assert_eq!(a, b);
    assert_eq!(oa, ob);
}

/// Member masks that name no UAV, a UAV beyond the mission or a lost UAV are rejected.
#[test]
fn bad_members() {
    let c = Case::new(env(false, 3), 5, 30, &[1]);
    let mut scratch = Box::new(ReplanScratch::new());
    let mut chain = Box::new(Chain::new());
    let mut out = Plan::new();
    for (members, uav) in [(0u32, None), (0b1001, Some(3)), (0b011, Some(1))] {
        let at = GroupRendezvous {
            rendezvous: c.at(),
            members,
        };
        let r = replan_group(
            &c.m,
            &at,
            &cfg(Some(10), 0),
            &mut scratch,
            &mut chain,
            &mut out,
            &mut |_| true,
        );
        assert_eq!(r.err(), Some(Error::InvalidMember { uav, uavs: 3 }));
    }
}

/// A mandated-rendezvous use case (Baseline C: every pair of UAVs linked at
/// steps 17, 34, 51, 68) replanned by one UAV: faithful, never worse, and
/// the rendezvous the current rest meets are still met (no penalty).
#[test]
fn mandated_rendezvous() {
    let mut b = MissionBuilder::new(16, 16, 200.0);
    b.cooperation = UseCase::BaselineC.cooperation();
    b.uav().unwrap().uav().unwrap().uav().unwrap();
    let m = build(&b).unwrap();
    assert_eq!(m.rendezvous_steps(), &[17, 34, 51, 68]);
    let c = Case::new(m, 4, 20, &[]);
    for members in [0b001u32, 0b110] {
        let (out, o, scratch) = c.group(members, &cfg(Some(1200), 3));
        check_group(&c, members, &out, &o, scratch.mission());
        if o.current.missed_rendezvous == 0 {
            assert_eq!(o.replanned.missed_rendezvous, 0);
        }
    }
}

/// A non-member's state energy is not used: its owner flies the plan, so a
/// low reading (here 0) neither cuts nor repairs its path. A member whose
/// battery reads less than its rest needs is cut and re-extended (the
/// replan's repair), and the other members' and non-members' rules hold.
#[test]
fn energy_readings() {
    let mut c = Case::new(env(false, 3), 5, 30, &[]);
    c.states[2].energy = 0.0;
    let (out, o, scratch) = c.group(0b011, &cfg(Some(800), 1));
    check_group(&c, 0b011, &out, &o, scratch.mission());

    // Member 0 with a fifth of what E0 leaves it: repaired.
    let left = state_at(&c.m, &c.plan, 0, 30).unwrap().energy;
    c.states[2].energy = state_at(&c.m, &c.plan, 2, 30).unwrap().energy;
    c.states[0].energy = left * 0.2;
    let (out, o, _) = c.group(0b001, &cfg(Some(800), 1));
    assert!(o.repaired);
    assert!(o.replanned.score() >= o.current.score());
    assert_eq!(&out.paths[1][..], &c.plan.paths[1][..]);
    assert_eq!(&out.paths[2][..], &c.plan.paths[2][..]);
    assert_eq!(&out.paths[0][..=30], &c.plan.paths[0][..=30]);
    let e =
        c.m.moves()
            .path_energy_from(
                c.m.grid(),
                &out.paths[0][30..],
                state_at(&c.m, &c.plan, 0, 30).unwrap().heading,
            )
            .unwrap();
    assert!(e <= left * 0.2 * (1.0 + 1e-6), "{e} > {}", left * 0.2);
}
