//! `--policy replan`: every UAV flies with its own on-board
//! [`FlightAgent`] (its own plan copy, revisions and knowledge) and UAVs that
//! meet replan together (SPEC 11a, issue 16).
//!
//! One trial ([`Flight::run`] with a replan configuration) is the static
//! trial of [`crate::sim`] with these differences:
//!
//! - **Positions**: each UAV flies the path ITS agent holds for itself (a
//!   replan changes where it goes, and how long it flies: a replan may
//!   spend energy the plan left unused). The trial runs for
//!   `max(longest path, floor(E0 / (per_metre * cell_m)) + 1)` steps (at
//!   most `MAX_STEPS`): no path can be longer than straight moves allow
//!   with the energy `E0`. External entities still live to the original
//!   plan's longest path. It observes every step it flies
//!   ([`FlightAgent::observe`]). Targets, detections and links are drawn
//!   from the same per-trial streams, in the same order, from the UAVs'
//!   actual positions: a static and a replan trial of the same seed and
//!   number are the same flight until the first replan changes a position.
//! - **Meetings**: a *meeting* is a connected group of two or more flying
//!   UAVs over the step's usable UAV-UAV links (messages are relayed within
//!   the group: every member hears every other member). Each member sends its
//!   knowledge with its revisions ([`FlightAgent::outgoing_knowledge`]), then,
//!   having heard the others' revisions, its plan delta
//!   ([`FlightAgent::outgoing_delta`]); every message is encoded, decoded
//!   with the mission's checks (`decode_knowledge_revised_for`,
//!   `decode_plan_delta_for`), and each member calls [`FlightAgent::meet`]
//!   on its own with what it heard.
//! - **When a meeting replans**: when its group is new: its member set differs
//!   from the group those UAVs were in at the previous step (none, or
//!   another). A long contact of the same UAVs replans at its first step
//!   only; its later steps still exchange knowledge and deltas. Each member
//!   can decide this alone: if one member was in the same group at the
//!   previous step, all were. A replan is counted once per meeting.
//! - **Agreement**: after each meeting the members' [`FlightAgent::digest`]s
//!   are compared; `plans_agree` is true when every meeting of every trial had
//!   equal digests.
//! - **External entities** exchange knowledge as in the static policy, with
//!   their direct partners only, and never replan: an entity's message is
//!   merged by each UAV partner after the UAV's meeting (a second
//!   [`FlightAgent::meet`] at the same step, alone, without a replan), so all
//!   members of a meeting replan from the same inputs; an entity merges its
//!   partners' messages (`decode_knowledge_for`, `merge_into`). All messages
//!   of a step are encoded before any is merged (SPEC 7).
//! - **Reports** travel with the knowledge: within a meeting every member
//!   takes the earliest detection any member knew of before the step; over a
//!   UAV-entity link as in the static policy.

use anyhow::{anyhow, Result};
use nartplan_core::flight::{FlightAgent, FlightScratch, Received};
use nartplan_core::plan::anneal::Chain;
use nartplan_core::plan::PlannerConfig;
use nartplan_core::revision::Revisions;
use nartplan_core::wire::{
    decode_knowledge_for, decode_knowledge_revised_for, decode_plan_delta_for, encode_knowledge,
    merge_into, KnowledgeSnapshot, PlanDeltaMessage, KNOWLEDGE_MAX_BYTES, PLAN_DELTA_MAX_BYTES,
};
use nartplan_core::{AgentKind, Cell, Plan, MAX_AGENTS};

use super::{earliest, trial_rng, unit, Flight, Scratch, TrialResult};

/// The default replan budget of `--policy replan`, candidates: what a
/// 168 MHz Cortex-M4 runs in about 1 s (the firmware test's replan costs
/// about 238 M instructions for 5,000 candidates).
pub const DEFAULT_BUDGET: u64 = 3_500;

/// What the replan policy adds to a trial's result.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReplanResult {
    /// Meetings that replanned.
    pub replans: u32,
    /// Some meeting's members ended with different plan digests.
    pub disagreed: bool,
}

/// One UAV's flight computer: its agent and its own working memory.
struct Onboard {
    agent: Box<FlightAgent>,
    scratch: Box<FlightScratch>,
    chain: Box<Chain>,
}

/// Working memory of the replan policy (one thread's; per UAV about 1.9 MB
/// at the default capacities).
pub struct ReplanScratch {
    uavs: Vec<Onboard>,
    /// Agent `i`'s knowledge message of the step, encoded, and its length.
    out: Vec<Vec<u8>>,
    out_len: Vec<usize>,
    /// Agent `i`'s message decoded (knowledge and revisions), and its delta.
    snaps: Vec<Box<KnowledgeSnapshot>>,
    revs: Vec<Revisions>,
    deltas: Vec<Box<PlanDeltaMessage>>,
    delta_buf: Vec<u8>,
}

impl ReplanScratch {
    fn new(n_uavs: usize) -> ReplanScratch {
        ReplanScratch {
            uavs: (0..n_uavs)
                .map(|_| Onboard {
                    agent: Box::new(FlightAgent::new()),
                    scratch: Box::new(FlightScratch::new()),
                    chain: Box::new(Chain::new()),
                })
                .collect(),
            out: vec![vec![0u8; KNOWLEDGE_MAX_BYTES]; MAX_AGENTS],
            out_len: vec![0; MAX_AGENTS],
            snaps: (0..MAX_AGENTS)
                .map(|_| Box::new(KnowledgeSnapshot::new()))
                .collect(),
            revs: vec![Revisions::new(); MAX_AGENTS],
            deltas: (0..MAX_AGENTS)
                .map(|_| Box::new(PlanDeltaMessage::new()))
                .collect(),
            delta_buf: vec![0u8; PLAN_DELTA_MAX_BYTES],
        }
    }
}

/// Bits of a mask, lowest first.
fn bits(mut x: u32) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        (x != 0).then(|| {
            let b = x.trailing_zeros() as usize;
            x &= x - 1;
            b
        })
    })
}

impl Flight<'_> {
    /// Trial `trial` of seed `seed` under `--policy replan` with replan
    /// configuration `cfg` (module docs).
    // Agent indices address several per-agent tables at once.
    #[allow(clippy::needless_range_loop)]
    pub(super) fn run_replan(
        &self,
        plan: &Plan,
        cfg: &PlannerConfig,
        seed: u64,
        trial: u64,
        scratch: &mut Scratch,
    ) -> Result<TrialResult> {
        let (mut rng, mut link_rng) = trial_rng(seed, trial);
        let m = self.m;
        let n = self.cells.len();
        let n_uavs = m.n_uavs();
        let cells = m.grid().len();
        let r = scratch
            .replan
            .get_or_insert_with(|| Box::new(ReplanScratch::new(n_uavs)));
        let k = &mut *scratch.k;
        // Entities' knowledge lives in `k` (UAVs' in their agents).
        for row in k.hc.iter_mut().take(n) {
            for counts in row.iter_mut().take(n) {
                counts[..cells].fill(0);
            }
        }
        for (u, ob) in r.uavs.iter_mut().enumerate() {
            ob.agent
                .start(m, u, plan)
                .map_err(|e| anyhow!("internal error: starting uav{u}'s agent: {e}"))?;
        }
        // Agent index -> UAV index.
        let uav_of: Vec<Option<usize>> = m
            .agents()
            .iter()
            .map(|a| (a.kind == AgentKind::Uav).then_some(a.uav as usize))
            .collect();
        let mut uav_agents = 0u32;
        for i in 0..n {
            if uav_of[i].is_some() {
                uav_agents |= 1 << i;
            }
        }
        let mut out = TrialResult {
            target: self.draw_target(&mut rng),
            replan: Some(ReplanResult::default()),
            ..TrialResult::default()
        };
        let mut knows: [Option<u16>; MAX_AGENTS] = [None; MAX_AGENTS];
        let mut last = [0u16; MAX_AGENTS];
        // The meeting (UAV mask) each UAV was in at the previous step (0: none).
        let mut prev_group = [0u32; MAX_AGENTS];
        let mut cell = [0 as Cell; MAX_AGENTS];
        let mut active = [false; MAX_AGENTS];
        let mut result = ReplanResult::default();
        for s in 0..self.steps {
            let step = s as u16;
            for i in 0..n {
                active[i] = s < self.active_until[i];
                if let Some(u) = uav_of[i] {
                    let path = &r.uavs[u].agent.plan().paths[u];
                    active[i] = s < self.lost_at[i] && s < path.len();
                    if active[i] {
                        cell[i] = path[s];
                    }
                } else if active[i] {
                    cell[i] = self.cells[i][s];
                }
            }
            for i in 0..n {
                if !active[i] {
                    continue;
                }
                if let Some(u) = uav_of[i] {
                    r.uavs[u]
                        .agent
                        .observe(step)
                        .map_err(|e| anyhow!("internal error: uav{u} at step {s}: {e}"))?;
                }
                if self.explorers & (1 << i) == 0 {
                    continue;
                }
                let c = cell[i];
                if uav_of[i].is_none() {
                    let slot = &mut k.hc[i][i][c as usize];
                    *slot = slot.saturating_add(1);
                }
                if out.target == Some(c) && knows[i].is_none() && unit(&mut rng) < self.pod {
                    knows[i] = Some(step);
                    if out.detection.is_none() {
                        out.detection = Some(step);
                    }
                }
            }
            let mut partners = [0u32; MAX_AGENTS];
            for &(i, j, level) in &self.pairs {
                if !active[i] || !active[j] {
                    continue;
                }
                let (a, b) = (cell[i], cell[j]);
                if self.link_usable(a, b, level, &mut link_rng) {
                    partners[i] |= 1 << j;
                    partners[j] |= 1 << i;
                    out.exchanges += 1;
                }
            }
            // Meetings: connected groups of UAV agents over UAV-UAV links.
            let mut group = [0u32; MAX_AGENTS]; // agent mask of i's meeting
            for i in 0..n {
                if uav_of[i].is_none() || group[i] != 0 || partners[i] & uav_agents == 0 {
                    continue;
                }
                let mut g = 1u32 << i;
                let mut frontier = g;
                while frontier != 0 {
                    let mut next = 0u32;
                    for a in bits(frontier) {
                        next |= partners[a] & uav_agents;
                    }
                    frontier = next & !g;
                    g |= next;
                }
                for a in bits(g) {
                    group[a] = g;
                }
            }
            if partners[..n].iter().any(|&p| p != 0) {
                self.exchange_replan(
                    r,
                    k,
                    cfg,
                    step,
                    &partners[..n],
                    &group[..n],
                    &uav_of,
                    &prev_group,
                    &last[..n],
                    &mut scratch.snap,
                    &mut result,
                )?;
                let before = knows;
                for i in 0..n {
                    let mut heard = partners[i] & !uav_agents;
                    if uav_of[i].is_some() {
                        heard |= group[i] & !(1 << i);
                    } else {
                        heard = partners[i];
                    }
                    for j in bits(heard) {
                        knows[i] = earliest(knows[i], before[j]);
                    }
                    if partners[i] != 0 {
                        last[i] = step;
                    }
                }
            }
            for i in 0..n {
                if let Some(u) = uav_of[i] {
                    prev_group[u] = group[i];
                }
            }
            if out.detection.is_some() && out.report.is_none() && self.reported(&knows) {
                out.report = Some(step);
            }
        }
        out.replan = Some(result);
        Ok(out)
    }

    /// The step's exchanges under the replan policy (module docs): every
    /// message encoded first, then the meetings (`group[i]`: agent mask of
    /// UAV agent `i`'s meeting, 0 for none), then the entities' messages.
    // Agent indices address several per-agent tables at once.
    #[allow(clippy::too_many_arguments, clippy::needless_range_loop)]
    fn exchange_replan(
        &self,
        r: &mut ReplanScratch,
        k: &mut nartplan_core::Knowledge,
        cfg: &PlannerConfig,
        step: u16,
        partners: &[u32],
        group: &[u32],
        uav_of: &[Option<usize>],
        prev_group: &[u32; MAX_AGENTS],
        last: &[u16],
        snap: &mut KnowledgeSnapshot,
        result: &mut ReplanResult,
    ) -> Result<()> {
        let m = self.m;
        let n = partners.len();
        let cells = m.grid().len();
        let uav_mask = |agents: u32| -> u32 {
            bits(agents)
                .filter_map(|a| uav_of[a])
                .fold(0u32, |acc, u| acc | (1 << u))
        };
        // 1. Every message of the step, encoded.
        for i in 0..n {
            if partners[i] == 0 {
                continue;
            }
            let buf = &mut r.out[i];
            r.out_len[i] = match uav_of[i] {
                Some(u) => r.uavs[u]
                    .agent
                    .outgoing_knowledge(buf)
                    .map_err(|e| anyhow!("internal error: uav{u}'s knowledge message: {e}"))?,
                None => {
                    snap.capture(k, m.identity(), i, n, cells, step, last[i], last[i])
                        .map_err(|e| anyhow!("internal error: knowledge of agent {i}: {e}"))?;
                    encode_knowledge(snap, buf).map_err(|e| {
                        anyhow!("internal error: encoding agent {i}'s knowledge: {e}")
                    })?
                }
            };
        }
        // 2. The meetings, in order of their lowest agent.
        for i in 0..n {
            let g = group[i];
            if g == 0 || g.trailing_zeros() as usize != i {
                continue;
            }
            for a in bits(g) {
                decode_knowledge_revised_for(
                    &r.out[a][..r.out_len[a]],
                    m,
                    &mut r.snaps[a],
                    &mut r.revs[a],
                )
                .map_err(|e| anyhow!("internal error: agent {a}'s knowledge message: {e}"))?;
            }
            for a in bits(g) {
                let heard: Vec<&Revisions> = bits(g & !(1 << a)).map(|b| &r.revs[b]).collect();
                let u = uav_of[a].unwrap_or(0);
                let len = r.uavs[u]
                    .agent
                    .outgoing_delta(&heard, &mut r.delta_buf)
                    .map_err(|e| anyhow!("internal error: uav{u}'s plan delta: {e}"))?;
                decode_plan_delta_for(&r.delta_buf[..len], m, &mut r.deltas[a])
                    .map_err(|e| anyhow!("internal error: uav{u}'s plan delta: {e}"))?;
            }
            let members = uav_mask(g);
            // New group: some (then every) member was elsewhere at the previous step.
            let new = bits(members).any(|u| prev_group[u] != g);
            let mut digest = None;
            for a in bits(g) {
                let received: Vec<Received> = bits(g & !(1 << a))
                    .map(|b| Received {
                        knowledge: &r.snaps[b],
                        revisions: &r.revs[b],
                        delta: Some(&r.deltas[b]),
                    })
                    .collect();
                let u = uav_of[a].unwrap_or(0);
                let ob = &mut r.uavs[u];
                let met = ob
                    .agent
                    .meet(
                        m,
                        step,
                        members,
                        &received,
                        new.then_some(cfg),
                        &mut ob.scratch,
                        &mut ob.chain,
                        &mut |_| true,
                    )
                    .map_err(|e| anyhow!("internal error: uav{u}'s meeting at step {step}: {e}"))?;
                match digest {
                    None => digest = Some(met.digest),
                    Some(d) if d != met.digest => result.disagreed = true,
                    Some(_) => {}
                }
            }
            if new {
                result.replans += 1;
            }
        }
        // 3. Entities' messages: merged by their UAV partners (alone, no
        // replan), and every partner's by each entity.
        for i in 0..n {
            let from_entities = partners[i] & !uav_agents_of(uav_of);
            if from_entities == 0 {
                continue;
            }
            if let Some(u) = uav_of[i] {
                for e in bits(from_entities) {
                    decode_knowledge_revised_for(
                        &r.out[e][..r.out_len[e]],
                        m,
                        &mut r.snaps[e],
                        &mut r.revs[e],
                    )
                    .map_err(|err| anyhow!("internal error: agent {e}'s message: {err}"))?;
                }
                let received: Vec<Received> = bits(from_entities)
                    .map(|e| Received {
                        knowledge: &r.snaps[e],
                        revisions: &r.revs[e],
                        delta: None,
                    })
                    .collect();
                let ob = &mut r.uavs[u];
                ob.agent
                    .meet(
                        m,
                        step,
                        1 << u,
                        &received,
                        None,
                        &mut ob.scratch,
                        &mut ob.chain,
                        &mut |_| true,
                    )
                    .map_err(|e| anyhow!("internal error: uav{u} at step {step}: {e}"))?;
            }
        }
        for i in 0..n {
            if uav_of[i].is_some() || partners[i] == 0 {
                continue;
            }
            for j in bits(partners[i]) {
                decode_knowledge_for(&r.out[j][..r.out_len[j]], m, snap)
                    .map_err(|e| anyhow!("internal error: agent {j}'s message: {e}"))?;
                merge_into(k, i, snap)
                    .map_err(|e| anyhow!("internal error: merging agent {j}'s message: {e}"))?;
            }
        }
        Ok(())
    }
}

/// Mask of the agents that are UAVs.
fn uav_agents_of(uav_of: &[Option<usize>]) -> u32 {
    uav_of
        .iter()
        .enumerate()
        .filter(|(_, u)| u.is_some())
        .fold(0u32, |acc, (i, _)| acc | (1 << i))
}
