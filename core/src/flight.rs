//! The flight agent (issue 16): one UAV's on-board state for meeting
//! teammates in flight, replanning with them and agreeing on the new plan
//! without a ground station (SPEC sections 5, 7 and 11a).
//!
//! A [`FlightAgent`] holds its UAV's index, the mission identity, the current
//! plan with each path's revision ([`crate::revision`]) and, per path, the
//! revision it replaced and the step it changed from (so it can send the
//! change as a delta), its knowledge (its own row of `HC`, as a
//! [`KnowledgeSnapshot`] holds it) and its last exchanges. No heap, a `const`
//! constructor: it can live in a `static`. The working memory of a meeting is
//! a separate [`FlightScratch`] (and the annealing [`Chain`]), which a flight
//! computer can share with its planner.
//!
//! # The loop
//!
//! 1. [`FlightAgent::start`] with the mission and the plan (revision 0 everywhere).
//! 2. After flying step `s`: [`FlightAgent::observe`]`(s)` adds the UAV's own
//!    visit of its cell (SPEC 5: explorers add their own visits; external
//!    entities never explore, so there is nothing of theirs to add).
//! 3. When UAVs meet at step `s0`, each member sends
//!    [`FlightAgent::outgoing_knowledge`] (its knowledge with its revisions) and,
//!    having heard the others' revisions, [`FlightAgent::outgoing_delta`] (the
//!    paths it holds newer than some member does); then each calls
//!    [`FlightAgent::meet`] with what it received.
//!
//! # What a meeting does ([`FlightAgent::meet`])
//!
//! 1. Merges the received knowledge, elementwise max (SPEC 7), and takes
//!    `s0` as its last exchange.
//! 2. Adopts newer paths from the received deltas (as
//!    [`crate::revision::apply_delta`] would, repeated until nothing more
//!    applies); a path that would make the plan invalid for the mission is
//!    not adopted (the next best entry for that UAV is tried instead). Its
//!    own path it never takes from others. The order of the
//!    messages does not matter: when teammates offer one UAV's path at the
//!    same revision with different cells (a conflict: they computed
//!    different plans, e.g. after a lost message), the version that UAV sent
//!    itself wins, else the one with the lowest FNV-1a digest of its cells
//!    (two paths of one digest: the one lower cell by cell); a conflict is
//!    found by comparing the cells, not the digests;
//!    the UAV's own version also replaces a different one held at its
//!    revision, so a split team converges on what the UAV flies.
//! 3. On a replan step, replans with the group
//!    ([`replan_group`]) from inputs every
//!    member derives identically from the merged knowledge and the merged plan:
//!    - the known visits `v(c) = sum over n of HC[n][c]` ([`KnownVisits::Counts`]);
//!    - each UAV's state from the plan ([`state_at`]); a UAV whose path ends
//!      before `s0`, or a non-member presumed lost, is `flying: false`;
//!    - the presumed-lost rule: the group last heard of non-member `v` at step
//!      `h(v) = (sum over c of HC[v][c]) - 1` (each step of its path adds one
//!      visit; 0 when none is known); `v` is presumed lost when, for some
//!      member, [`presumed_lost`] holds
//!      with the commitments of the plan's links between the members and `v`
//!      after `h(v)` and up to `s0`;
//!    - last exchanges: `s0` for the members; for every other agent as the
//!      plan's evaluation gives them (the last step `<= s0` with a usable link,
//!      by the evaluator's rule: any partner, or in the role-based loop an
//!      explorer for `VoM^ETD` and a relay for `VoM^R`);
//!    - the seed ([`meeting_seed`]): the 64-bit FNV-1a hash of the mission
//!      identity (u64), `s0` (u16), the members mask (u32) and each member's
//!      revision in increasing UAV order (u32), all little-endian; the
//!      caller's configuration gives the schedule, chains and budget.
//!
//!    Non-members' paths are kept as the plan has them (a presumed-lost UAV's
//!    too: its loss is an input of this replan only), the members' revisions
//!    advance by one, and each member's path is recorded as changed from step
//!    `s0 + 1` on its previous revision.
//!
//! Members with the same inputs compute byte-identical plans (the planner is
//! deterministic, SPEC 12): that is the agreement. A member that missed a
//! message computes another plan; [`FlightAgent::digest`]
//! ([`plan_digest`]) lets the members compare. When later meetings merge
//! plans, the newer revision of each path wins.

use core::fmt;

use crate::capacity::{MAX_AGENTS, MAX_CELLS};
use crate::error::Error;
use crate::evaluate::{visit_steps, Evaluator};
use crate::mission::{KnownVisits, LastExchange, Mission, UavState};
use crate::path::{copy_path, Path, Plan};
use crate::plan::anneal::Chain;
use crate::plan::group::{commitments, presumed_lost, replan_group, Commitments, GroupRendezvous};
use crate::plan::replan::{state_at, Rendezvous, ReplanOutcome, ReplanScratch};
use crate::plan::{PlannerConfig, Progress};
use crate::revision::{
    delta_fit, fnv1a, fnv1a_cells, plan_digest, DeltaFit, Merge, PathDelta, Revision, Revisions,
    FNV_OFFSET,
};
use crate::wire::{
    encode_knowledge_revised, encode_plan_delta, KnowledgeSnapshot, PlanDeltaMessage, WireError,
};

/// Why a flight-agent operation failed (nothing was changed).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum FlightError {
    /// [`FlightAgent::start`] has not been called.
    NotStarted,
    /// The mission given is not the one the agent was started with.
    WrongMission {
        /// Identity of the agent's mission.
        expected: u64,
        /// Identity of the mission given.
        found: u64,
    },
    /// Steps are observed in order, each once, and a meeting is at the step
    /// observed last: `step` was given, `expected` was due.
    StepOrder {
        /// The step given.
        step: u16,
        /// The step expected.
        expected: u16,
    },
    /// A meeting at `step` before any step was observed.
    NothingObserved {
        /// The step given.
        step: u16,
    },
    /// `step` is past the end of the UAV's path (`len` cells: steps `0..len`).
    PathEnded {
        /// The step given.
        step: u16,
        /// Cells of the UAV's path.
        len: u16,
    },
    /// The members mask does not contain this agent's UAV, or names a UAV the
    /// mission does not have.
    BadMembers {
        /// The mask given (bit `u` = UAV `u`).
        members: u32,
        /// This agent's UAV.
        uav: u8,
        /// UAVs in the mission.
        n_uavs: u8,
    },
    /// Received message `index` (of the `received` slice) does not fit this
    /// agent's mission or team.
    Received {
        /// Its index in `received`.
        index: u8,
        /// What is wrong with it.
        error: WireError,
    },
    /// The planner refused its inputs or the plan (the error names them).
    Core(Error),
    /// Encoding an outgoing message failed (e.g. the buffer is too small).
    Wire(WireError),
}

impl From<Error> for FlightError {
    fn from(e: Error) -> Self {
        FlightError::Core(e)
    }
}

impl fmt::Display for FlightError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            FlightError::NotStarted => f.write_str("the flight agent has not been started"),
            FlightError::WrongMission { expected, found } => write!(
                f,
                "mission {found:#018x} is not the agent's ({expected:#018x})"
            ),
            FlightError::StepOrder { step, expected } => {
                write!(f, "step {step} given, step {expected} expected")
            }
            FlightError::NothingObserved { step } => write!(
                f,
                "a meeting at step {step}, but no step has been observed yet (a meeting is at the step observed last)"
            ),
            FlightError::PathEnded { step, len } => write!(
                f,
                "step {step} is past the end of the UAV's path ({len} cells, steps 0 to {}): nothing to observe",
                len.saturating_sub(1)
            ),
            FlightError::BadMembers {
                members,
                uav,
                n_uavs,
            } => write!(
                f,
                "members {members:#x} must include uav{uav} and name only the mission's {n_uavs} UAVs"
            ),
            FlightError::Received { index, error } => {
                write!(f, "received message {index}: {error}")
            }
            FlightError::Core(e) => write!(f, "{e}"),
            FlightError::Wire(e) => write!(f, "{e}"),
        }
    }
}

/// What one agent received from one teammate at a meeting.
#[derive(Clone, Copy)]
pub struct Received<'a> {
    /// The teammate's knowledge snapshot (taken at the meeting step, its own
    /// visit of that step included).
    pub knowledge: &'a KnowledgeSnapshot,
    /// The teammate's revision of every path (none from a version-2 snapshot).
    pub revisions: &'a Revisions,
    /// The teammate's plan delta, if it sent one.
    pub delta: Option<&'a PlanDeltaMessage>,
}

/// What a meeting did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Meeting {
    /// Paths adopted from received deltas, entries ignored, conflicts (equal
    /// revisions, different paths), as UAV bit masks.
    pub merge: Merge,
    /// UAVs of which some teammate holds a newer revision than this agent
    /// after the merge (a delta was missing or did not apply): the replan
    /// inputs may differ from the teammates'.
    pub behind: u32,
    /// Non-members presumed lost for the replan (bit per UAV).
    pub presumed_lost: u32,
    /// The replan's seed ([`meeting_seed`]) and outcome, on a replan step.
    pub replan: Option<(u64, ReplanOutcome)>,
    /// [`FlightAgent::digest`] after the meeting.
    pub digest: u64,
}

/// Working memory of a meeting's replan (no heap, usable in a `static`):
/// 769,896 bytes at the default capacities on x86-64 (the remainder mission
/// is most of it), 30,376 bytes with the feature `small`. The annealing
/// [`Chain`] comes apart.
pub struct FlightScratch {
    replan: ReplanScratch,
    evaluator: Evaluator,
    commitments: Commitments,
    plan: Plan,
    visits: [u16; MAX_CELLS],
}

impl Default for FlightScratch {
    fn default() -> Self {
        FlightScratch::new()
    }
}

impl FlightScratch {
    /// Fresh scratch.
    #[inline(always)]
    pub const fn new() -> FlightScratch {
        FlightScratch {
            replan: ReplanScratch::new(),
            evaluator: Evaluator::new(),
            commitments: Commitments::new(),
            plan: Plan::new(),
            visits: [0; MAX_CELLS],
        }
    }
}

/// The seed of a meeting's replan: the 64-bit FNV-1a hash of, little-endian,
/// the mission identity (u64), the meeting step `s0` (u16), the members mask
/// (u32) and each member's revision (u32) in increasing UAV order (the
/// revisions held after the meeting's merge, before the replan advances them).
pub fn meeting_seed(mission: u64, s0: u16, members: u32, revs: &Revisions) -> u64 {
    let mut h = fnv1a(FNV_OFFSET, &mission.to_le_bytes());
    h = fnv1a(h, &s0.to_le_bytes());
    h = fnv1a(h, &members.to_le_bytes());
    for u in 0..MAX_AGENTS {
        if members & (1 << u) != 0 {
            h = fnv1a(h, &revs.get(u).to_le_bytes());
        }
    }
    h
}

/// How [`FlightAgent::adopt`] ranks the entries for one UAV: revision, then
/// sent by the UAV itself, then the lower FNV-1a digest ([`cells_digest`]) of
/// the path it makes (bitwise not: higher ranks first). Entries of one rank
/// go by [`outranks`].
type EntryRank = (Revision, bool, u64);

/// Whether entry `a` ranks above entry `b` (each with its [`EntryRank`]) for
/// a UAV whose path held is `held`: the higher rank; at one rank (one
/// digest, so nearly always one path) the path it makes that is lower cell
/// by cell, then the lower `from` and `base`. A total order on the paths
/// and their origin, so a digest that two different paths share (a
/// collision, or one crafted) cannot make the order of the messages decide.
fn outranks(held: &[u16], a: (EntryRank, &PathDelta), b: (EntryRank, &PathDelta)) -> bool {
    fn made<'a>(held: &'a [u16], e: &'a PathDelta) -> impl Iterator<Item = &'a u16> {
        held[..(e.from as usize).min(held.len())]
            .iter()
            .chain(e.cells.iter())
    }
    match a.0.cmp(&b.0) {
        core::cmp::Ordering::Equal => match made(held, a.1).cmp(made(held, b.1)) {
            core::cmp::Ordering::Equal => (a.1.from, a.1.base) < (b.1.from, b.1.base),
            o => o == core::cmp::Ordering::Less,
        },
        o => o == core::cmp::Ordering::Greater,
    }
}

/// The FNV-1a digest (64 bits) of the path `prefix` then `cells` (each cell
/// a u16, little-endian).
fn cells_digest(prefix: &[u16], cells: &[u16]) -> u64 {
    fnv1a_cells(fnv1a_cells(FNV_OFFSET, prefix), cells)
}

/// One UAV's on-board state (module docs): 82,264 bytes at the default
/// capacities on x86-64 (its knowledge row is 64 KiB), 1,920 with `small`.
pub struct FlightAgent {
    started: bool,
    uav: u8,
    agent: u8,
    n_uavs: u8,
    width: u16,
    height: u16,
    mission: u64,
    next_step: u16,
    plan: Plan,
    revs: Revisions,
    /// Per UAV: the revision its path replaced at its last change.
    base: [Revision; MAX_AGENTS],
    /// Per UAV: the first step where its path differs from `base`'s.
    from: [u16; MAX_AGENTS],
    know: KnowledgeSnapshot,
}

impl Default for FlightAgent {
    fn default() -> Self {
        FlightAgent::new()
    }
}

impl FlightAgent {
    /// An agent not yet started, for statics.
    #[inline(always)]
    pub const fn new() -> FlightAgent {
        FlightAgent {
            started: false,
            uav: 0,
            agent: 0,
            n_uavs: 0,
            width: 0,
            height: 0,
            mission: 0,
            next_step: 0,
            plan: Plan::new(),
            revs: Revisions::new(),
            base: [0; MAX_AGENTS],
            from: [0; MAX_AGENTS],
            know: KnowledgeSnapshot::new(),
        }
    }

    /// Starts the agent of UAV `uav` of mission `m` (a whole mission, from its
    /// step 0) with `plan` (valid for `m`), every path at revision 0, nothing
    /// known, last exchanges as the mission's start has them. Steps are the
    /// plan's path indices.
    pub fn start(&mut self, m: &Mission, uav: usize, plan: &Plan) -> Result<(), FlightError> {
        m.validate_plan(plan)?;
        let n_uavs = m.n_uavs();
        let agent = m.uav_agent(uav).ok_or(FlightError::BadMembers {
            members: 0,
            uav: uav.min(255) as u8,
            n_uavs: n_uavs as u8,
        })?;
        let (last_etd, last_relay) = m
            .agent_start(agent)
            .map_or((0, 0), |a| (a.last_etd, a.last_relay));
        self.started = true;
        self.uav = uav as u8;
        self.agent = agent as u8;
        self.n_uavs = n_uavs as u8;
        self.width = m.grid().width();
        self.height = m.grid().height();
        self.mission = m.identity();
        self.next_step = 0;
        self.plan.copy_from(plan);
        self.revs = Revisions::initial(n_uavs);
        self.base = [0; MAX_AGENTS];
        self.from = [0; MAX_AGENTS];
        let k = &mut self.know;
        k.mission = self.mission;
        k.agent = agent as u8;
        k.n_agents = m.agents().len() as u8;
        k.cells = m.grid().len() as u16;
        k.step = 0;
        k.last_exchange_etd = last_etd;
        k.last_exchange_relay = last_relay;
        k.counts.fill(0);
        Ok(())
    }

    /// This agent's UAV index.
    pub fn uav(&self) -> usize {
        self.uav as usize
    }
    /// The current plan.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }
    /// The revision of every path of the current plan.
    pub fn revisions(&self) -> &Revisions {
        &self.revs
    }
    /// What this agent knows (its row of `HC`, step, last exchanges).
    pub fn knowledge(&self) -> &KnowledgeSnapshot {
        &self.know
    }
    /// The next step to observe.
    pub fn next_step(&self) -> u16 {
        self.next_step
    }
    /// A digest of the current plan and revisions ([`plan_digest`]): members of
    /// a meeting that computed the same plan have the same digest.
    pub fn digest(&self) -> u64 {
        plan_digest(&self.plan, &self.revs)
    }

    fn check_mission(&self, m: &Mission) -> Result<(), FlightError> {
        if !self.started {
            return Err(FlightError::NotStarted);
        }
        if m.identity() != self.mission {
            return Err(FlightError::WrongMission {
                expected: self.mission,
                found: m.identity(),
            });
        }
        Ok(())
    }

    /// After flying step `step` (steps in order, each once, from 0): the UAV
    /// adds its own visit of its plan's cell at `step` (SPEC 5).
    pub fn observe(&mut self, step: u16) -> Result<(), FlightError> {
        if !self.started {
            return Err(FlightError::NotStarted);
        }
        if step != self.next_step {
            return Err(FlightError::StepOrder {
                step,
                expected: self.next_step,
            });
        }
        let path = &self.plan.paths[self.uav as usize];
        let Some(&cell) = path.get(step as usize) else {
            return Err(FlightError::PathEnded {
                step,
                len: path.len() as u16,
            });
        };
        let cells = self.know.cells as usize;
        let i = self.agent as usize * cells + (cell as usize).min(cells.saturating_sub(1));
        if let Some(c) = self.know.counts.get_mut(i) {
            *c = c.saturating_add(1);
        }
        self.know.step = step;
        self.next_step = step.saturating_add(1);
        Ok(())
    }

    /// The knowledge message to send at a meeting (format version 3: with
    /// this agent's revisions) into `out`; returns its length (at most
    /// [`crate::wire::KNOWLEDGE_MAX_BYTES`]).
    pub fn outgoing_knowledge(&self, out: &mut [u8]) -> Result<usize, FlightError> {
        if !self.started {
            return Err(FlightError::NotStarted);
        }
        encode_knowledge_revised(&self.know, &self.revs, out).map_err(FlightError::Wire)
    }

    /// Fills `msg` with the paths this agent holds newer than some of `peers`
    /// (the revisions the teammates sent) do: as a delta on the revision it
    /// replaced when every such peer holds that revision, else whole.
    pub fn delta_for(&self, peers: &[&Revisions], msg: &mut PlanDeltaMessage) {
        msg.mission = self.mission;
        msg.width = self.width;
        msg.height = self.height;
        msg.n_uavs = self.n_uavs;
        msg.entries.clear();
        for u in 0..(self.n_uavs as usize).min(MAX_AGENTS) {
            let mine = self.revs.get(u);
            let mut older = peers.iter().filter(|p| p.get(u) < mine).peekable();
            if older.peek().is_none() {
                continue;
            }
            let path = &self.plan.paths[u];
            let on_base = self.from[u] > 0 && older.all(|p| p.get(u) == self.base[u]);
            let from = if on_base {
                (self.from[u] as usize).min(path.len())
            } else {
                0
            };
            let mut cells = Path::new();
            // Fits: a suffix of a path.
            let _ = cells.extend_from_slice(&path[from..]);
            let _ = msg.entries.push(PathDelta {
                uav: u as u8,
                revision: mine,
                base: self.base[u],
                from: from as u16,
                cells,
            });
        }
    }

    /// The plan delta to send at a meeting ([`FlightAgent::delta_for`]) into
    /// `out`; returns its length (at most [`crate::wire::PLAN_DELTA_MAX_BYTES`];
    /// a delta without entries when every peer is up to date). Uses a
    /// [`PlanDeltaMessage`] on the stack (about 17 KiB at the default
    /// capacities); see [`FlightAgent::delta_for`] to pass one in.
    pub fn outgoing_delta(
        &self,
        peers: &[&Revisions],
        out: &mut [u8],
    ) -> Result<usize, FlightError> {
        if !self.started {
            return Err(FlightError::NotStarted);
        }
        let mut msg = PlanDeltaMessage::new();
        self.delta_for(peers, &mut msg);
        encode_plan_delta(&msg, out).map_err(FlightError::Wire)
    }

    /// Checks a teammate's knowledge message (its snapshot `k` and the
    /// revisions it carried) against this agent's mission and team: the
    /// snapshot's own consistency, then the mission identity
    /// ([`WireError::WrongMission`]), the team and grid sizes, the number of
    /// revisions. [`FlightAgent::meet`] checks every received knowledge
    /// message with it; a caller that reads teammates' revisions for
    /// [`FlightAgent::delta_for`] checks them with it first.
    pub fn check_peer(
        &self,
        k: &KnowledgeSnapshot,
        revisions: &Revisions,
    ) -> Result<(), WireError> {
        k.check()?;
        if k.mission != self.mission {
            return Err(WireError::WrongMission {
                expected: self.mission,
                found: k.mission,
            });
        }
        if k.cells != self.know.cells {
            return Err(WireError::GridMismatch {
                got: k.cells as usize,
                expected: self.know.cells as usize,
            });
        }
        if k.n_agents != self.know.n_agents {
            return Err(WireError::TeamMismatch {
                got: k.n_agents as usize,
                expected: self.know.n_agents as usize,
            });
        }
        let n = revisions.n;
        if n != 0 && n != self.n_uavs {
            return Err(WireError::RevisionCountMismatch {
                got: n as usize,
                expected: self.n_uavs as usize,
            });
        }
        Ok(())
    }

    /// Checks received message `r` against this agent's mission and team.
    fn check_received(&self, m: &Mission, r: &Received<'_>) -> Result<(), WireError> {
        self.check_peer(r.knowledge, r.revisions)?;
        if let Some(d) = r.delta {
            d.check()?;
            if d.mission != self.mission {
                return Err(WireError::WrongMission {
                    expected: self.mission,
                    found: d.mission,
                });
            }
            let g = m.grid();
            if (d.width, d.height) != (g.width(), g.height()) {
                return Err(WireError::GridMismatch {
                    got: d.width as usize * d.height as usize,
                    expected: g.len(),
                });
            }
            if d.n_uavs != self.n_uavs {
                return Err(WireError::UavOutOfRange {
                    uav: d.n_uavs,
                    n_uavs: self.n_uavs,
                });
            }
        }
        Ok(())
    }

    /// Adopts what the received deltas offer, until nothing more applies, in
    /// a way that does not depend on the order of `received`. Of the entries
    /// for one UAV that apply to the path held, the best by [`EntryRank`] is
    /// adopted unless it would make the plan invalid (then the next best is
    /// tried, and so on): the
    /// highest revision; at one revision the entry the UAV sent itself (it
    /// flies that path), else the path with the lowest FNV-1a digest (then
    /// [`outranks`]). The
    /// UAV's own entry also replaces a different path held at its revision.
    /// Entries at one revision with different paths are conflicts, whichever
    /// of them is kept.
    fn adopt(&mut self, m: &Mission, received: &[Received<'_>]) -> Merge {
        let mut merge = Merge::default();
        let entries: usize = received
            .iter()
            .map(|r| r.delta.map_or(0, |d| d.entries.len()))
            .sum();
        let mut old = Path::new();
        for _ in 0..=entries {
            let mut changed = false;
            for u in 0..(self.n_uavs as usize).min(MAX_AGENTS) {
                changed |= self.adopt_for(m, received, u, &mut merge, &mut old);
            }
            if !changed {
                break;
            }
        }
        // Entries that were ignored in a pass but adopted later are adopted.
        merge.ignored &= !merge.adopted;
        merge
    }

    /// One pass of [`FlightAgent::adopt`] for UAV `u`'s path (`old`: room for
    /// a copy): whether it adopted an entry.
    fn adopt_for(
        &mut self,
        m: &Mission,
        received: &[Received<'_>],
        u: usize,
        merge: &mut Merge,
        old: &mut Path,
    ) -> bool {
        // The best entry below `ceiling` (the rank of one that made the plan
        // invalid), until one is adopted or none is left: each try lowers
        // the ceiling, so there are at most as many as entries.
        let bit = 1u32 << u;
        let mut ceiling: Option<(EntryRank, &PathDelta)> = None;
        loop {
            let Some((rank, e)) = self.best_entry(m, received, u, merge, ceiling) else {
                return false;
            };
            copy_path(old, &self.plan.paths[u]);
            let path = &mut self.plan.paths[u];
            path.truncate((e.from as usize).min(path.len()));
            if path.extend_from_slice(&e.cells).is_ok() && m.validate_plan(&self.plan).is_ok() {
                self.revs.rev[u] = e.revision;
                merge.adopted |= bit;
                self.base[u] = e.base;
                self.from[u] = e.from;
                return true;
            }
            copy_path(&mut self.plan.paths[u], old);
            merge.ignored |= bit;
            ceiling = Some((rank, e));
        }
    }

    /// The entry for UAV `u`'s path that [`FlightAgent::adopt`] would take,
    /// of those ranked below `ceiling` (all without one; [`outranks`]), with
    /// its rank; notes conflicts and ignored entries in `merge`. A conflict is
    /// an entry at the revision held whose path differs from the path held,
    /// cell by cell.
    fn best_entry<'r>(
        &self,
        m: &Mission,
        received: &[Received<'r>],
        u: usize,
        merge: &mut Merge,
        ceiling: Option<(EntryRank, &'r PathDelta)>,
    ) -> Option<(EntryRank, &'r PathDelta)> {
        let bit = 1u32 << u;
        let owner = m.uav_agent(u);
        let held = self.revs.get(u);
        let path = &self.plan.paths[u];
        let mut best: Option<(EntryRank, &PathDelta)> = None;
        for r in received {
            let Some(d) = r.delta else {
                continue;
            };
            let own = owner == Some(r.knowledge.agent as usize);
            for e in d.entries.iter().filter(|e| e.uav as usize == u) {
                let fit = delta_fit(e, path, held);
                let from = (e.from as usize).min(path.len());
                let digest = cells_digest(&path[..from], &e.cells);
                let differs = fit == DeltaFit::Same && path[from..] != e.cells[..];
                if differs {
                    merge.conflicts |= bit;
                }
                let candidate = match fit {
                    // A UAV's own path changes only in the replans it takes part in.
                    _ if u == self.uav as usize => {
                        if e.revision > held {
                            merge.ignored |= bit;
                        }
                        false
                    }
                    DeltaFit::Adopt => true,
                    DeltaFit::Same => own && differs,
                    DeltaFit::Stale | DeltaFit::NeedsWhole => {
                        merge.ignored |= bit;
                        false
                    }
                };
                let rank = (e.revision, own, !digest);
                if candidate
                    && ceiling.is_none_or(|c| outranks(path, c, (rank, e)))
                    && best.is_none_or(|b| outranks(path, (rank, e), b))
                {
                    best = Some((rank, e));
                }
            }
        }
        best
    }

    /// A meeting at step `step` (the step observed last) of the UAVs in
    /// `members` (bit `u` = UAV `u`, this agent's UAV among them), with what
    /// each teammate sent (`received`, any order): merges the knowledge and
    /// adopts newer paths, then, when `replan` is given, replans with the
    /// group with that configuration (its seed is replaced by
    /// [`meeting_seed`]), `scratch` and `chain` as working memory, `progress`
    /// as in [`crate::plan::plan`] (module docs). Every received message and
    /// the replan's configuration ([`PlannerConfig::validate`]) are checked
    /// before anything changes; on a later error of the replan the merge
    /// stands and the plan is the merged one. Global rendezvous of the rest
    /// that no start can be steered to meet do not stop the replan: its
    /// chains start from the merged plan's rest ([`crate::plan::replan::replan`]).
    #[allow(clippy::too_many_arguments)]
    pub fn meet(
        &mut self,
        m: &Mission,
        step: u16,
        members: u32,
        received: &[Received<'_>],
        replan: Option<&PlannerConfig>,
        scratch: &mut FlightScratch,
        chain: &mut Chain,
        progress: &mut dyn FnMut(Progress) -> bool,
    ) -> Result<Meeting, FlightError> {
        self.check_mission(m)?;
        let Some(observed) = self.next_step.checked_sub(1) else {
            return Err(FlightError::NothingObserved { step });
        };
        if observed != step {
            return Err(FlightError::StepOrder {
                step,
                expected: observed,
            });
        }
        let n_uavs = self.n_uavs as usize;
        let all = if n_uavs >= 32 {
            u32::MAX
        } else {
            (1u32 << n_uavs) - 1
        };
        if members & (1 << self.uav) == 0 || members & !all != 0 {
            return Err(FlightError::BadMembers {
                members,
                uav: self.uav,
                n_uavs: self.n_uavs,
            });
        }
        for (i, r) in received.iter().enumerate() {
            self.check_received(m, r)
                .map_err(|error| FlightError::Received {
                    index: i.min(255) as u8,
                    error,
                })?;
        }
        // The replan's settings too, before anything changes: a refused
        // configuration leaves the agent as it was.
        if let Some(cfg) = replan {
            cfg.validate()?;
        }

        // 1. Knowledge, elementwise max (SPEC 7); the meeting is an exchange.
        let used = self.know.used_counts().len();
        for r in received {
            for (mine, &t) in self.know.counts[..used]
                .iter_mut()
                .zip(r.knowledge.used_counts())
            {
                if t > *mine {
                    *mine = t;
                }
            }
        }
        if !received.is_empty() {
            self.know.last_exchange_etd = step;
            self.know.last_exchange_relay = step;
        }

        // 2. Newer paths.
        let merge = self.adopt(m, received);
        let mut behind = 0u32;
        for r in received {
            for u in 0..n_uavs.min(MAX_AGENTS) {
                if r.revisions.get(u) > self.revs.get(u) {
                    behind |= 1 << u;
                }
            }
        }

        // 3. The group replan.
        let mut lost = 0u32;
        let mut outcome = None;
        if let Some(cfg) = replan {
            let (seed, out, l) = self.replan(m, step, members, cfg, scratch, chain, progress)?;
            lost = l;
            outcome = Some((seed, out));
        }
        Ok(Meeting {
            merge,
            behind,
            presumed_lost: lost,
            replan: outcome,
            digest: self.digest(),
        })
    }

    /// Step 3 of [`FlightAgent::meet`]: returns the seed, the outcome and the
    /// non-members presumed lost.
    #[allow(clippy::too_many_arguments)]
    fn replan(
        &mut self,
        m: &Mission,
        s0: u16,
        members: u32,
        cfg: &PlannerConfig,
        scratch: &mut FlightScratch,
        chain: &mut Chain,
        progress: &mut dyn FnMut(Progress) -> bool,
    ) -> Result<(u64, ReplanOutcome, u32), FlightError> {
        let n_uavs = (self.n_uavs as usize).min(MAX_AGENTS);
        let n_agents = m.agents().len().min(MAX_AGENTS);
        let cells = self.know.cells as usize;

        // Known visits of every cell, by anybody.
        for c in 0..cells.min(MAX_CELLS) {
            scratch.visits[c] = (0..self.know.n_agents as usize)
                .map(|n| self.know.counts[n * cells + c] as u16)
                .sum();
        }

        // States from the plan; the presumed lost and the landed are not flying.
        let idle = UavState {
            cell: 0,
            heading: None,
            energy: 0.0,
            flying: false,
        };
        let mut states = [idle; MAX_AGENTS];
        let mut lost = 0u32;
        for (u, st) in states.iter_mut().enumerate().take(n_uavs) {
            *st = state_at(m, &self.plan, u, s0).unwrap_or(idle);
        }
        for (v, st) in states.iter_mut().enumerate().take(n_uavs) {
            if members & (1 << v) != 0 || !st.flying {
                continue;
            }
            let Some(iv) = m.uav_agent(v) else { continue };
            let known: u32 = self.know.counts[iv * cells..(iv + 1) * cells]
                .iter()
                .map(|&c| c as u32)
                .sum();
            let heard = (known.saturating_sub(1).min(s0 as u32)) as u16;
            commitments(m, &self.plan, heard, members, &mut scratch.commitments)?;
            let gone = (0..n_uavs)
                .filter(|&u| members & (1 << u) != 0)
                .any(|u| presumed_lost(&scratch.commitments, u, v, heard, s0));
            if gone {
                lost |= 1 << v;
                st.flying = false;
            }
        }

        // Last exchanges: the members' at s0, the others' as the plan's evaluation gives.
        let mut lx = [LastExchange::default(); MAX_AGENTS];
        for (i, l) in lx.iter_mut().enumerate().take(n_agents) {
            if let Some(a) = m.agent_start(i) {
                *l = LastExchange {
                    etd: a.last_etd,
                    relay: a.last_relay,
                };
            }
        }
        let coop = *m.cooperation();
        let mut explorers = 0u32;
        let mut relays = 0u32;
        for (i, a) in m.agents().iter().enumerate().take(n_agents) {
            explorers |= u32::from(a.explorer) << i;
            relays |= u32::from(a.relay) << i;
        }
        visit_steps(m, &self.plan, &mut scratch.evaluator, &mut |r| {
            if r.step > s0 {
                return;
            }
            for (i, a) in r.agents.iter().enumerate().take(n_agents) {
                let p = a.partners;
                if !a.active || p == 0 {
                    continue;
                }
                if !coop.role_based || p & explorers != 0 {
                    lx[i].etd = r.step;
                }
                if coop.role_based && p & relays != 0 {
                    lx[i].relay = r.step;
                }
            }
        })?;
        for u in (0..n_uavs).filter(|&u| members & (1 << u) != 0) {
            if let Some(i) = m.uav_agent(u) {
                lx[i] = LastExchange { etd: s0, relay: s0 };
            }
        }

        let seed = meeting_seed(self.mission, s0, members, &self.revs);
        let cfg = PlannerConfig { seed, ..*cfg };
        let at = GroupRendezvous {
            rendezvous: Rendezvous {
                plan: &self.plan,
                s0,
                states: &states[..n_uavs],
                visits: KnownVisits::Counts(&scratch.visits[..cells.min(MAX_CELLS)]),
                last_exchange: &lx[..n_agents],
                poc: None,
            },
            members,
        };
        let out = replan_group(
            m,
            &at,
            &cfg,
            &mut scratch.replan,
            chain,
            &mut scratch.plan,
            progress,
        )?;

        // Non-members keep their paths; members advance.
        for u in (0..n_uavs).filter(|&u| members & (1 << u) == 0) {
            if let (Some(dst), Some(src)) = (scratch.plan.paths.get_mut(u), self.plan.paths.get(u))
            {
                copy_path(dst, src);
            }
        }
        m.validate_plan(&scratch.plan)?;
        for u in (0..n_uavs).filter(|&u| members & (1 << u) != 0) {
            self.base[u] = self.revs.get(u);
            self.from[u] = s0.saturating_add(1);
        }
        self.revs.bump(members);
        self.plan.copy_from(&scratch.plan);
        Ok((seed, out, lost))
    }
}

#[cfg(test)]
mod tests {
    use super::{outranks, EntryRank, PathDelta};
    use crate::path::Path;

    fn entry(revision: u32, base: u32, from: u16, cells: &[u16]) -> PathDelta {
        let mut p = Path::new();
        p.extend_from_slice(cells).unwrap();
        PathDelta {
            uav: 1,
            revision,
            base,
            from,
            cells: p,
        }
    }

    /// Two entries of one rank, as if their paths' digests collided: the
    /// path lower cell by cell wins whichever is offered first, then the
    /// lower `from`; a higher rank wins whatever its cells.
    #[test]
    fn entries_of_one_rank_go_by_their_cells_then_their_origin() {
        let held = [5u16, 6, 7, 8];
        let rank: EntryRank = (2, false, 0x1234);
        // Paths 5 6 1 9 and 5 6 2 0 (both from step 2 of the path held).
        let (a, b) = (entry(2, 1, 2, &[1, 9]), entry(2, 1, 2, &[2, 0]));
        assert!(outranks(&held, (rank, &a), (rank, &b)));
        assert!(!outranks(&held, (rank, &b), (rank, &a)));
        // The prefix counts: 5 6 7 0 (from 3) against 5 6 2 0 (from 2).
        let c = entry(2, 1, 3, &[0]);
        assert!(outranks(&held, (rank, &b), (rank, &c)));
        assert!(!outranks(&held, (rank, &c), (rank, &b)));
        // One path, two origins: the whole path (from 0) wins.
        let (whole, delta) = (entry(2, 0, 0, &[5, 6, 7, 0]), entry(2, 1, 3, &[0]));
        assert!(outranks(&held, (rank, &whole), (rank, &delta)));
        assert!(!outranks(&held, (rank, &delta), (rank, &whole)));
        // The same entry does not outrank itself.
        assert!(!outranks(&held, (rank, &a), (rank, &a)));
        // A higher revision, a UAV's own entry, a lower digest win first.
        for higher in [(3, false, 0x1234), (2, true, 0x1234), (2, false, 0x1235)] {
            assert!(outranks(&held, (higher, &b), (rank, &a)));
            assert!(!outranks(&held, (rank, &a), (higher, &b)));
        }
    }
}
