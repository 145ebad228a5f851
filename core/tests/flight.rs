//! The flight loop (core/src/flight.rs; issue 16): flight agents in separate
//! instances that meet, exchange their messages through the wire formats,
//! and replan together compute byte-identical plans; a member that missed a
//! message computes another plan (the digests differ); disjoint simultaneous
//! meetings merge by revisions at a later meeting; a stale revision is never
//! adopted, and an entry that would make the plan invalid gives way to the
//! next best.
//!
//! Expected values are worked out independently: the seed from its
//! documented rule (FNV-1a written here from its definition), the all-member
//! replan from a direct call of `replan` with inputs built here from the plan
//! flown (visit counts, states, last exchanges).

mod common;

use common::build;
use nartplan_core::flight::{meeting_seed, FlightAgent, FlightError, FlightScratch, Received};
use nartplan_core::plan::replan::{replan, state_at, Rendezvous, ReplanScratch};
use nartplan_core::plan::{plan, Chain, PlannerConfig, Schedule, LOSS_GRACE_STEPS};
use nartplan_core::revision::{plan_digest, Revisions};
use nartplan_core::wire::{self, KnowledgeSnapshot, PlanDeltaMessage};
use nartplan_core::{KnownVisits, LastExchange, Mission, MissionBuilder, Plan, UseCase};

/// A short schedule so debug-mode tests stay fast: 4 levels of 150 candidates.
const SHORT: Schedule = Schedule {
    t_init: 1.83e-3,
    t_end: 1.5e-3,
    alpha: 0.954,
    per_level: 150,
};

/// The replan configuration of the meetings (its seed is the meeting's).
const CFG: PlannerConfig = PlannerConfig {
    schedule: SHORT,
    chains: 2,
    budget: Some(1200),
    seed: 999,
};

/// Environment A (16 x 16 cells of 200 m, uniform POC 0.648), `n` UAVs, MUG.
fn env_a(n: usize) -> Box<Mission> {
    let mut b = MissionBuilder::new(16, 16, 200.0);
    b.cooperation = UseCase::Mug.cooperation();
    for _ in 0..n {
        b.uav().unwrap();
    }
    build(&b).unwrap()
}

/// A quickly optimised plan of `m`.
fn base_plan(m: &Mission, seed: u64) -> Plan {
    let cfg = PlannerConfig { seed, ..CFG };
    let mut chain = Box::new(Chain::new());
    let mut best = Plan::new();
    plan(m, &cfg, &mut chain, &mut best, &mut |_| true).unwrap();
    best
}

/// One flight computer: its agent and working memory, in its own boxes.
struct Uav {
    agent: Box<FlightAgent>,
    scratch: Box<FlightScratch>,
    chain: Box<Chain>,
}

fn team(m: &Mission, p: &Plan) -> Vec<Uav> {
    (0..m.n_uavs())
        .map(|u| {
            let mut agent = Box::new(FlightAgent::new());
            agent.start(m, u, p).unwrap();
            Uav {
                agent,
                scratch: Box::new(FlightScratch::new()),
                chain: Box::new(Chain::new()),
            }
        })
        .collect()
}

/// Every UAV observes steps `from..=to`.
fn fly(team: &mut [Uav], from: u16, to: u16) {
    for u in team.iter_mut() {
        for s in from..=to {
            u.agent.observe(s).unwrap();
        }
    }
}

/// What the members sent, decoded: knowledge with revisions, then a delta
/// for the revisions heard. `lost[(i, j)]`: member `j` never got member `i`'s knowledge.
struct Sent {
    knowledge: Box<KnowledgeSnapshot>,
    revisions: Revisions,
    delta: Box<PlanDeltaMessage>,
}

/// The members of `members` meet at `step`: each sends its knowledge and
/// delta through the wire formats; member `j` hears member `i` unless
/// `(i, j)` is in `missed`; then each meets with what it heard and, with
/// `cfg`, replans.
fn meet(
    m: &Mission,
    team: &mut [Uav],
    step: u16,
    members: u32,
    missed: &[(usize, usize)],
    cfg: Option<&PlannerConfig>,
) -> Vec<nartplan_core::flight::Meeting> {
    meet_with(m, team, step, members, missed, cfg, false)
}

/// [`meet`], each member's received messages in reverse order when `reversed`.
fn meet_with(
    m: &Mission,
    team: &mut [Uav],
    step: u16,
    members: u32,
    missed: &[(usize, usize)],
    cfg: Option<&PlannerConfig>,
    reversed: bool,
) -> Vec<nartplan_core::flight::Meeting> {
    let ids: Vec<usize> = (0..team.len())
        .filter(|&u| members & (1 << u) != 0)
        .collect();
    let mut buf = vec![0u8; wire::MAX_MESSAGE_BYTES];
    // Round 1: knowledge with revisions.
    let mut sent: Vec<Sent> = Vec::new();
    for &i in &ids {
        let n = team[i].agent.outgoing_knowledge(&mut buf).unwrap();
        let mut knowledge = Box::new(KnowledgeSnapshot::new());
        let mut revisions = Revisions::new();
        wire::decode_knowledge_revised_for(&buf[..n], m, &mut knowledge, &mut revisions).unwrap();
        sent.push(Sent {
            knowledge,
            revisions,
            delta: Box::new(PlanDeltaMessage::new()),
        });
    }
    // Round 2: each member's delta for the revisions it heard.
    for (a, &i) in ids.iter().enumerate() {
        let heard: Vec<&Revisions> = ids
            .iter()
            .enumerate()
            .filter(|&(b, &j)| b != a && !missed.contains(&(j, i)))
            .map(|(b, _)| &sent[b].revisions)
            .collect();
        let n = team[i].agent.outgoing_delta(&heard, &mut buf).unwrap();
        let mut d = Box::new(PlanDeltaMessage::new());
        wire::decode_plan_delta_for(&buf[..n], m, &mut d).unwrap();
        sent[a].delta = d;
    }
    let mut out = Vec::new();
    for (b, &j) in ids.iter().enumerate() {
        let mut received: Vec<Received> = ids
            .iter()
            .enumerate()
            .filter(|&(a, &i)| a != b && !missed.contains(&(i, j)))
            .map(|(a, _)| Received {
                knowledge: &sent[a].knowledge,
                revisions: &sent[a].revisions,
                delta: Some(&sent[a].delta),
            })
            .collect();
        if reversed {
            received.reverse();
        }
        let u = &mut team[j];
        out.push(
            u.agent
                .meet(
                    m,
                    step,
                    members,
                    &received,
                    cfg,
                    &mut u.scratch,
                    &mut u.chain,
                    &mut |_| true,
                )
                .unwrap(),
        );
    }
    out
}

/// A plan's message bytes (byte-identical plans have identical messages).
fn bytes(p: &Plan, m: &Mission) -> Vec<u8> {
    let mut buf = vec![0u8; wire::PLAN_MAX_BYTES];
    let n = wire::encode_plan(p, m, &mut buf).unwrap();
    buf.truncate(n);
    buf
}

/// FNV-1a, 64 bits, from its definition.
fn fnv1a(h: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(h, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

const S0: u16 = 30;

#[test]
fn three_agents_meet_and_compute_the_same_plan_as_a_direct_replan() {
    let m = env_a(3);
    let p = base_plan(&m, 1);
    let mut t = team(&m, &p);
    fly(&mut t, 0, S0);
    let got = meet(&m, &mut t, S0, 0b111, &[], Some(&CFG));
    // Byte-identical plans in three separate instances.
    let ref0 = bytes(t[0].agent.plan(), &m);
    for u in &t {
        assert_eq!(bytes(u.agent.plan(), &m), ref0);
        assert_eq!(u.agent.revisions().as_slice(), &[1, 1, 1]);
    }
    assert!(got.iter().all(|g| g.digest == got[0].digest));
    // The seed: FNV-1a of identity, s0, members, the three revisions (0).
    let mut h = fnv1a(0xcbf2_9ce4_8422_2325, &m.identity().to_le_bytes());
    h = fnv1a(h, &S0.to_le_bytes());
    h = fnv1a(h, &0b111u32.to_le_bytes());
    for _ in 0..3 {
        h = fnv1a(h, &0u32.to_le_bytes());
    }
    assert_eq!(
        meeting_seed(m.identity(), S0, 0b111, &Revisions::initial(3)),
        h
    );
    assert_eq!(got[0].replan.unwrap().0, h);

    // The same replan, from inputs built here: each UAV knows its own visits
    // of steps 0..=S0 and, merged, everybody's: v(c) = visits of c in the
    // paths' steps 0..=S0; states from the plan; every UAV exchanged at S0.
    let mut visits = vec![0u16; 256];
    for path in &p.paths {
        for &c in &path[..=S0 as usize] {
            visits[c as usize] += 1;
        }
    }
    let states: Vec<_> = (0..3).map(|u| state_at(&m, &p, u, S0).unwrap()).collect();
    let last = vec![LastExchange { etd: S0, relay: S0 }; 3];
    let at = Rendezvous {
        plan: &p,
        s0: S0,
        states: &states,
        visits: KnownVisits::Counts(&visits),
        last_exchange: &last,
        poc: None,
    };
    let mut scratch = Box::new(ReplanScratch::new());
    let mut chain = Box::new(Chain::new());
    let mut direct = Plan::new();
    let cfg = PlannerConfig { seed: h, ..CFG };
    replan(
        &m,
        &at,
        &cfg,
        &mut scratch,
        &mut chain,
        &mut direct,
        &mut |_| true,
    )
    .unwrap();
    assert_eq!(bytes(&direct, &m), ref0);
    // The past is unchanged.
    for (new, old) in t[0].agent.plan().paths.iter().zip(&p.paths) {
        assert_eq!(new[..=S0 as usize], old[..=S0 as usize]);
    }
    let mut r1 = Revisions::initial(3);
    r1.rev[..3].copy_from_slice(&[1, 1, 1]);
    assert_eq!(got[0].digest, plan_digest(&direct, &r1));
}

#[test]
fn a_member_that_missed_a_message_is_detected_by_the_digest() {
    let m = env_a(3);
    let p = base_plan(&m, 2);
    let mut t = team(&m, &p);
    fly(&mut t, 0, S0);
    // UAV 2 never heard UAV 0: it merges less knowledge, so its replan's inputs differ.
    let got = meet(&m, &mut t, S0, 0b111, &[(0, 2)], Some(&CFG));
    assert_eq!(got[0].digest, got[1].digest, "0 and 1 heard everything");
    assert_ne!(got[2].digest, got[0].digest, "2 missed UAV 0's knowledge");
    assert_ne!(bytes(t[2].agent.plan(), &m), bytes(t[0].agent.plan(), &m));
    assert_eq!(t[0].agent.digest(), got[0].digest);
}

#[test]
fn two_of_three_meet_and_agree_keeping_the_third_path() {
    let m = env_a(3);
    let p = base_plan(&m, 3);
    let mut t = team(&m, &p);
    fly(&mut t, 0, S0);
    let got = meet(&m, &mut t, S0, 0b011, &[], Some(&CFG));
    assert_eq!(got[0].digest, got[1].digest);
    assert_eq!(bytes(t[0].agent.plan(), &m), bytes(t[1].agent.plan(), &m));
    assert_eq!(t[0].agent.revisions().as_slice(), &[1, 1, 0]);
    // UAV 2's path is the plan's: it was not there.
    assert_eq!(t[0].agent.plan().paths[2], p.paths[2]);
    // Nothing of UAV 2 is known (no exchange before S0), so the group last
    // heard of it at step 0; it is presumed lost when the plan linked UAV 0 or
    // UAV 1 with it at LOSS_GRACE_STEPS steps or more of (0, S0].
    let linked_steps = |u: usize| {
        (1..=S0 as usize)
            .filter(|&s| m.linked(u, 2, p.paths[u][s], p.paths[2][s]))
            .count()
    };
    let lost = (0..2).any(|u| linked_steps(u) >= LOSS_GRACE_STEPS as usize);
    assert_eq!(got[0].presumed_lost, if lost { 0b100 } else { 0 });
    assert_eq!(got[1].presumed_lost, got[0].presumed_lost);
    // UAV 2 itself knows nothing of the meeting.
    assert_eq!(t[2].agent.plan(), &p);
    assert_eq!(t[2].agent.revisions().as_slice(), &[0, 0, 0]);
}

#[test]
fn disjoint_simultaneous_meetings_merge_by_revisions_later() {
    let m = env_a(4);
    let p = base_plan(&m, 4);
    let mut t = team(&m, &p);
    fly(&mut t, 0, S0);
    // Two meetings at the same step in different places: {0, 1} and {2, 3}.
    let a = meet(&m, &mut t, S0, 0b0011, &[], Some(&CFG));
    let b = meet(&m, &mut t, S0, 0b1100, &[], Some(&CFG));
    assert_eq!(a[0].digest, a[1].digest);
    assert_eq!(b[0].digest, b[1].digest);
    assert_eq!(t[1].agent.revisions().as_slice(), &[1, 1, 0, 0]);
    assert_eq!(t[2].agent.revisions().as_slice(), &[0, 0, 1, 1]);
    let path0 = t[0].agent.plan().paths[0].clone();
    let path3 = t[3].agent.plan().paths[3].clone();
    // Later, UAVs 1 and 2 meet: each adopts the other meeting's paths (deltas
    // on revision 0 from step S0 + 1), no conflict, then they replan together.
    let s1 = S0 + 10;
    fly(&mut t, S0 + 1, s1);
    let c = meet(&m, &mut t, s1, 0b0110, &[], Some(&CFG));
    assert_eq!(
        c[0].merge.adopted, 0b1100,
        "UAV 1 takes UAVs 2 and 3's paths"
    );
    assert_eq!(
        c[1].merge.adopted, 0b0011,
        "UAV 2 takes UAVs 0 and 1's paths"
    );
    assert_eq!(c[0].merge.conflicts | c[1].merge.conflicts, 0);
    assert_eq!((c[0].behind, c[1].behind), (0, 0));
    assert_eq!(c[0].digest, c[1].digest);
    assert_eq!(t[1].agent.revisions().as_slice(), &[1, 2, 2, 1]);
    assert_eq!(t[2].agent.revisions().as_slice(), &[1, 2, 2, 1]);
    // The non-members' paths are those of the earlier meetings.
    assert_eq!(t[1].agent.plan().paths[0], path0);
    assert_eq!(t[1].agent.plan().paths[3], path3);
    assert_eq!(bytes(t[1].agent.plan(), &m), bytes(t[2].agent.plan(), &m));
    // The replan's seed was taken on the merged revisions [1, 1, 1, 1].
    let mut merged = Revisions::initial(4);
    merged.rev[..4].copy_from_slice(&[1, 1, 1, 1]);
    assert_eq!(
        c[0].replan.unwrap().0,
        meeting_seed(m.identity(), s1, 0b0110, &merged)
    );
    // UAV 0 later hears UAV 1 (revision 2 of UAV 1, on its base 1): adopted.
    let s2 = s1 + 1;
    fly(&mut t, s2, s2);
    let d = meet(&m, &mut t, s2, 0b0011, &[], None);
    // UAV 1's path (revision 2 on base 1, from s1 + 1), UAV 3's (revision 1 on
    // base 0, as UAV 1 adopted it) as deltas; UAV 2's whole (UAV 0 does not
    // hold its base, revision 1).
    assert_eq!(d[0].merge.adopted, 0b1110);
    assert_eq!(d[1].merge.adopted, 0);
    assert_eq!(d[0].digest, d[1].digest);
    assert_eq!(t[0].agent.plan(), t[1].agent.plan());
}

#[test]
fn the_order_of_the_messages_does_not_matter() {
    let m = env_a(3);
    let p = base_plan(&m, 7);
    let mut a = team(&m, &p);
    let mut b = team(&m, &p);
    fly(&mut a, 0, S0);
    fly(&mut b, 0, S0);
    meet(&m, &mut a, S0, 0b111, &[], Some(&CFG));
    // Team b's members get what they heard in the reverse order.
    meet_with(&m, &mut b, S0, 0b111, &[], Some(&CFG), true);
    for u in 0..3 {
        assert_eq!(bytes(a[u].agent.plan(), &m), bytes(b[u].agent.plan(), &m));
    }
}

#[test]
fn a_stale_revision_is_never_adopted() {
    let m = env_a(3);
    let p = base_plan(&m, 5);
    let mut t = team(&m, &p);
    fly(&mut t, 0, S0);
    meet(&m, &mut t, S0, 0b111, &[], Some(&CFG));
    // The paths at revision 1, as UAV 1 would send them to a UAV at revision 0.
    let mut old = Box::new(PlanDeltaMessage::new());
    t[1].agent.delta_for(&[&Revisions::initial(3)], &mut old);
    assert_eq!(old.entries.len(), 3);
    assert!(old.entries.iter().all(|e| e.revision == 1 && e.base == 0));
    let mut buf = vec![0u8; wire::PLAN_DELTA_MAX_BYTES];
    let n = wire::encode_plan_delta(&old, &mut buf).unwrap();
    let k = t[1].agent.outgoing_knowledge(&mut buf).unwrap();
    eprintln!(
        "meeting at step {S0}: delta of 3 rests {n} B (rest cells {:?}), knowledge {k} B",
        old.entries
            .iter()
            .map(|e| e.cells.len())
            .collect::<Vec<_>>()
    );
    let s1 = S0 + 5;
    fly(&mut t, S0 + 1, s1);
    meet(&m, &mut t, s1, 0b111, &[], Some(&CFG));
    assert_eq!(t[0].agent.revisions().as_slice(), &[2, 2, 2]);
    let before = t[0].agent.plan().clone();
    // UAV 0 hears the old delta (with UAV 1's current knowledge): nothing is adopted.
    let s2 = s1 + 1;
    for u in t.iter_mut() {
        u.agent.observe(s2).unwrap();
    }
    let mut buf = vec![0u8; wire::MAX_MESSAGE_BYTES];
    let n = t[1].agent.outgoing_knowledge(&mut buf).unwrap();
    let mut k = Box::new(KnowledgeSnapshot::new());
    let mut r = Revisions::new();
    wire::decode_knowledge_revised_for(&buf[..n], &m, &mut k, &mut r).unwrap();
    let stale = Received {
        knowledge: &k,
        revisions: &r,
        delta: Some(&old),
    };
    let u = &mut t[0];
    let got = u
        .agent
        .meet(
            &m,
            s2,
            0b011,
            &[stale],
            None,
            &mut u.scratch,
            &mut u.chain,
            &mut |_| true,
        )
        .unwrap();
    assert_eq!(got.merge.adopted, 0);
    // UAV 1 and 2's entries are stale (1 < 2); UAV 0's own is never taken.
    assert_eq!(got.merge.ignored, 0b110);
    assert_eq!(u.agent.plan(), &before);
    assert_eq!(u.agent.revisions().as_slice(), &[2, 2, 2]);
}

#[test]
fn inputs_are_checked_before_anything_changes() {
    let m = env_a(3);
    let p = base_plan(&m, 6);
    let mut t = team(&m, &p);
    let u = &mut t[0];
    assert_eq!(
        u.agent.observe(1),
        Err(FlightError::StepOrder {
            step: 1,
            expected: 0
        })
    );
    u.agent.observe(0).unwrap();
    let mut run = |agent: &mut FlightAgent, step: u16, members: u32, r: &[Received]| {
        agent
            .meet(
                &m,
                step,
                members,
                r,
                None,
                &mut u.scratch,
                &mut u.chain,
                &mut |_| true,
            )
            .map(|_| ())
    };
    assert_eq!(
        run(&mut u.agent, 3, 0b11, &[]),
        Err(FlightError::StepOrder {
            step: 3,
            expected: 0
        })
    );
    assert_eq!(
        run(&mut u.agent, 0, 0b110, &[]),
        Err(FlightError::BadMembers {
            members: 0b110,
            uav: 0,
            n_uavs: 3
        })
    );
    assert_eq!(
        run(&mut u.agent, 0, 0b1001, &[]),
        Err(FlightError::BadMembers {
            members: 0b1001,
            uav: 0,
            n_uavs: 3
        })
    );
    // A snapshot of another mission.
    let mut k = Box::new(KnowledgeSnapshot::new());
    k.mission = 7;
    k.n_agents = 3;
    k.cells = 256;
    let r = Revisions::initial(3);
    let rec = Received {
        knowledge: &k,
        revisions: &r,
        delta: None,
    };
    assert_eq!(
        run(&mut u.agent, 0, 0b11, &[rec]),
        Err(FlightError::Received {
            index: 0,
            error: wire::WireError::WrongMission {
                expected: m.identity(),
                found: 7
            }
        })
    );
    let other = env_a(2);
    let mut fresh = FlightAgent::new();
    assert_eq!(fresh.observe(0), Err(FlightError::NotStarted));
    fresh.start(&m, 1, &p).unwrap();
    let mut buf = [0u8; 8];
    assert!(matches!(
        fresh.outgoing_knowledge(&mut buf),
        Err(FlightError::Wire(wire::WireError::BufferTooSmall { .. }))
    ));
    let mut s = Box::new(FlightScratch::new());
    let mut c = Box::new(Chain::new());
    fresh.observe(0).unwrap();
    assert_eq!(
        fresh
            .meet(&other, 0, 0b10, &[], None, &mut s, &mut c, &mut |_| true)
            .map(|_| ()),
        Err(FlightError::WrongMission {
            expected: m.identity(),
            found: other.identity()
        })
    );
}

/// The agent fits a `static` (const constructor, no heap).
static AGENT: FlightAgent = FlightAgent::new();

#[test]
fn an_agent_can_be_a_static() {
    assert_eq!(AGENT.next_step(), 0);
    assert_eq!(AGENT.revisions(), &Revisions::new());
    eprintln!(
        "FlightAgent {} B, FlightScratch {} B, Chain {} B",
        std::mem::size_of::<FlightAgent>(),
        std::mem::size_of::<FlightScratch>(),
        std::mem::size_of::<Chain>()
    );
}

#[test]
fn a_non_member_is_presumed_lost_by_the_documented_rule() {
    // Meetings of UAVs 0 and 1 at step 50 over several plans: UAV 2 (never
    // heard of: last heard at step 0) is presumed lost exactly when the plan
    // linked it with UAV 0 or 1 at LOSS_GRACE_STEPS or more steps of (0, 50].
    let m = env_a(3);
    let s0 = 50u16;
    let mut seen = [false; 2];
    for seed in 10..22 {
        let p = base_plan(&m, seed);
        if p.paths.iter().any(|q| q.len() <= s0 as usize) {
            continue;
        }
        let mut t = team(&m, &p);
        fly(&mut t, 0, s0);
        let got = meet(&m, &mut t, s0, 0b011, &[], Some(&CFG));
        let linked_steps = |u: usize| {
            (1..=s0 as usize)
                .filter(|&s| m.linked(u, 2, p.paths[u][s], p.paths[2][s]))
                .count()
        };
        let lost = (0..2).any(|u| linked_steps(u) >= LOSS_GRACE_STEPS as usize);
        assert_eq!(
            got[0].presumed_lost,
            if lost { 0b100 } else { 0 },
            "seed {seed}"
        );
        assert_eq!(got[0].digest, got[1].digest, "seed {seed}");
        // The lost UAV's path stays in the shared plan as it was.
        assert_eq!(t[0].agent.plan().paths[2], p.paths[2]);
        seen[lost as usize] = true;
    }
    assert_eq!(seen, [true, true], "both outcomes occur");
}

/// What `sender` sends to an agent holding `to`: its knowledge with
/// revisions (through the wire format) and its delta for `to`.
fn sent_to(m: &Mission, sender: &FlightAgent, to: &Revisions) -> Sent {
    let mut buf = vec![0u8; wire::MAX_MESSAGE_BYTES];
    let n = sender.outgoing_knowledge(&mut buf).unwrap();
    let mut knowledge = Box::new(KnowledgeSnapshot::new());
    let mut revisions = Revisions::new();
    wire::decode_knowledge_revised_for(&buf[..n], m, &mut knowledge, &mut revisions).unwrap();
    let mut delta = Box::new(PlanDeltaMessage::new());
    sender.delta_for(&[to], &mut delta);
    Sent {
        knowledge,
        revisions,
        delta,
    }
}

/// `u` meets at `step` with `members`, hearing `sent` in that order (no replan).
fn hear(
    m: &Mission,
    u: &mut Uav,
    step: u16,
    members: u32,
    sent: &[&Sent],
) -> nartplan_core::flight::Meeting {
    let received: Vec<Received> = sent
        .iter()
        .map(|s| Received {
            knowledge: &s.knowledge,
            revisions: &s.revisions,
            delta: Some(&s.delta),
        })
        .collect();
    u.agent
        .meet(
            m,
            step,
            members,
            &received,
            None,
            &mut u.scratch,
            &mut u.chain,
            &mut |_| true,
        )
        .unwrap()
}

#[test]
fn conflicting_versions_of_a_path_are_reported_and_resolved_in_any_order() {
    // Two teams fly the same plan; in team a UAVs 0 and 1 replan together at
    // S0, in team b UAVs 1 and 2 (without UAV 0): each team now holds its own
    // revision 1 of UAV 1's path (the team split of a lost message).
    let m = env_a(4);
    let p = base_plan(&m, 4);
    let (mut a, mut b, mut c) = (team(&m, &p), team(&m, &p), team(&m, &p));
    for t in [&mut a, &mut b, &mut c] {
        fly(t, 0, S0);
    }
    meet(&m, &mut a, S0, 0b0011, &[], Some(&CFG));
    meet(&m, &mut b, S0, 0b0110, &[], Some(&CFG));
    let (va, vb) = (
        a[0].agent.plan().paths[1].clone(),
        b[2].agent.plan().paths[1].clone(),
    );
    assert_eq!(a[0].agent.revisions().get(1), 1);
    assert_eq!(b[2].agent.revisions().get(1), 1);
    assert_ne!(va, vb, "the two meetings made different paths for UAV 1");
    // The version with the lower FNV-1a digest (of its cells, u16
    // little-endian) wins when neither sender is UAV 1.
    let digest = |p: &nartplan_core::Path| {
        p.iter()
            .fold(0xcbf2_9ce4_8422_2325, |h, c| fnv1a(h, &c.to_le_bytes()))
    };
    let lower = if digest(&va) < digest(&vb) { &va } else { &vb };
    let fresh = Revisions::initial(4);
    let s1 = S0 + 1;
    for t in [&mut a, &mut b, &mut c] {
        fly(t, s1, s1);
    }
    // UAV 3 (holding revision 0 of everything) hears UAV 0 of team a and UAV
    // 2 of team b, in both orders, on two agents of the same state.
    let (from_a0, from_b2) = (
        sent_to(&m, &a[0].agent, &fresh),
        sent_to(&m, &b[2].agent, &fresh),
    );
    let mut twin = team(&m, &p);
    fly(&mut twin, 0, s1);
    let x = hear(&m, &mut c[3], s1, 0b1101, &[&from_a0, &from_b2]);
    let y = hear(&m, &mut twin[3], s1, 0b1101, &[&from_b2, &from_a0]);
    assert_eq!(x, y, "the same meeting, whatever the order of the messages");
    assert_eq!(
        x.merge.conflicts, 0b0010,
        "UAV 1's two versions are a conflict"
    );
    assert_eq!(x.merge.adopted, 0b0111);
    assert_eq!(&c[3].agent.plan().paths[1], lower);
    assert_eq!(c[3].agent.plan(), twin[3].agent.plan());
    // Then UAV 3 hears UAV 1 of team b (the path's owner): its version
    // replaces the one held at the same revision, with the conflict reported.
    let s2 = s1 + 1;
    for t in [&mut a, &mut b, &mut c] {
        fly(t, s2, s2);
    }
    let mut owner = sent_to(&m, &b[1].agent, &fresh);
    let z = hear(&m, &mut c[3], s2, 0b1010, &[&owner]);
    assert_eq!(
        z.merge.conflicts & 0b0010,
        if lower == &vb { 0 } else { 0b0010 }
    );
    assert_eq!(c[3].agent.plan().paths[1], vb);
    assert_eq!(c[3].agent.revisions().get(1), 1);
    // And the owner's version beats another one sent with it at that revision.
    let s3 = s2 + 1;
    for t in [&mut a, &mut b] {
        fly(t, s3, s3);
    }
    fly(&mut twin, s2, s3);
    owner = sent_to(&m, &b[1].agent, &fresh);
    let other = sent_to(&m, &a[0].agent, &fresh);
    let w = hear(&m, &mut twin[3], s3, 0b1011, &[&other, &owner]);
    assert_eq!(w.merge.conflicts & 0b0010, 0b0010);
    assert_eq!(twin[3].agent.plan().paths[1], vb);
}

#[test]
fn an_entry_that_would_make_the_plan_invalid_gives_way_to_the_next_best() {
    // UAVs 0 and 1 replan together at S0: both hold revision 1 of UAV 1's
    // path. UAV 3 (revision 0 of everything) then hears UAV 1's honest delta
    // and UAV 0's, tampered: UAV 1's path at revision 2, jumping 8 cells.
    let m = env_a(4);
    let p = base_plan(&m, 4);
    let mut a = team(&m, &p);
    fly(&mut a, 0, S0);
    meet(&m, &mut a, S0, 0b0011, &[], Some(&CFG));
    let honest_path = a[1].agent.plan().paths[1].clone();
    assert_eq!(a[1].agent.revisions().get(1), 1);
    assert_ne!(honest_path, p.paths[1], "the replan changed UAV 1's path");
    let s1 = S0 + 1;
    fly(&mut a, s1, s1);
    let fresh = Revisions::initial(4);
    let honest = sent_to(&m, &a[1].agent, &fresh);
    let mut tampered = sent_to(&m, &a[0].agent, &fresh);
    let e = tampered
        .delta
        .entries
        .iter_mut()
        .find(|e| e.uav == 1)
        .expect("UAV 0 sends UAV 1's new path");
    e.revision = 2;
    let c0 = e.cells[0];
    e.cells.clear();
    e.cells.extend_from_slice(&[c0, (c0 + 8) % 256]).unwrap();
    // Alone, the tampered entry is not adopted: UAV 1's path stays revision 0.
    let mut alone = team(&m, &p);
    fly(&mut alone, 0, s1);
    let x = hear(&m, &mut alone[3], s1, 0b1011, &[&tampered]);
    assert_eq!(x.merge.adopted & 0b0010, 0);
    assert_eq!(x.merge.ignored & 0b0010, 0b0010);
    assert_eq!(alone[3].agent.plan().paths[1], p.paths[1]);
    assert_eq!(alone[3].agent.revisions().get(1), 0);
    // With the honest delta, in either order, revision 1 is adopted.
    for order in [[&tampered, &honest], [&honest, &tampered]] {
        let mut c = team(&m, &p);
        fly(&mut c, 0, s1);
        let y = hear(&m, &mut c[3], s1, 0b1011, &order);
        assert_eq!(y.merge.adopted & 0b0010, 0b0010);
        assert_eq!(c[3].agent.plan().paths[1], honest_path);
        assert_eq!(c[3].agent.revisions().get(1), 1);
    }
}

#[test]
fn a_meeting_before_any_step_and_a_step_past_the_path_are_named() {
    let m = env_a(2);
    let p = base_plan(&m, 6);
    let mut t = team(&m, &p);
    let u = &mut t[0];
    let got = u.agent.meet(
        &m,
        0,
        0b11,
        &[],
        None,
        &mut u.scratch,
        &mut u.chain,
        &mut |_| true,
    );
    assert_eq!(got.err(), Some(FlightError::NothingObserved { step: 0 }));
    let len = p.paths[0].len() as u16;
    for s in 0..len {
        u.agent.observe(s).unwrap();
    }
    assert_eq!(
        u.agent.observe(len),
        Err(FlightError::PathEnded { step: len, len })
    );
    let text = FlightError::PathEnded { step: len, len }.to_string();
    assert!(text.contains(&format!("steps 0 to {}", len - 1)), "{text}");
}
