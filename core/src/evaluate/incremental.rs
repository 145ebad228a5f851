//! Exact incremental evaluation for the annealing chain (issue 12).
//!
//! [`IncrementalEvaluator`] keeps the per-step tables of one plan (the chain's
//! current plan): positions, visit counts, gains, links, cooperation rewards
//! and the step-ordered prefix sums of `E` and `J`. A candidate that differs
//! from it in a few UAVs from some step on ([`PlanChange`]) is evaluated by
//! recomputing only what depends on the change, into scratch tables; the
//! cache then takes the candidate ([`IncrementalEvaluator::accept`]) or stays
//! ([`IncrementalEvaluator::reject`]), each at a cost proportional to the change.
//!
//! Every value is computed by the same formula, in the same order, as the full
//! evaluation ([`super::run`]): gains step by step with explorers in order, each
//! agent's best CSI as a running `max` over its pairs in the mission's pair
//! order, `C_i(s)` summed over agents in order, `E` and `J` summed in step
//! order. A value is reused only when its inputs are bit for bit the same, so
//! the objective equals a fresh [`Evaluator::objective`] bit for bit.

use super::{fmax, fold_max, lifetimes, Evaluator, Objective, PlanPrefix, NO_LINK, RESUME_ENTRIES};
use crate::capacity::{MAX_AGENTS, MAX_CELLS, MAX_PAIRS, MAX_STEPS, MAX_VISITS};
use crate::grid::Cell;
use crate::mission::{AgentKind, Mission};
use crate::mission::{PAIR_I_EXPLORER, PAIR_I_RELAY, PAIR_J_EXPLORER, PAIR_J_RELAY, PAIR_UAVS};
use crate::path::Plan;
use crate::reward::RewardFactors;

/// Agents from which a mission with cooperation rewards is evaluated
/// incrementally (below, a full evaluation is faster: README, incremental
/// evaluation; callgrind, one chain on a 32 x 32 grid: 1 UAV about 4 % more
/// instructions incrementally, 2 UAVs 26 % fewer).
pub const INCREMENTAL_FROM_AGENTS: usize = 2;

/// On bare-metal targets (the Cortex-M firmware) every candidate is
/// evaluated in full, from its first changed step when it keeps every
/// lifetime ([`super::PlanPrefix`]): measured on the M4 (`tests/firmware`,
/// README, twelfth session), the incremental path takes 36 % more
/// instructions for a 20,000-candidate plan and 33 % more for a replan, and
/// its tables (about 16 KB of RAM) would put the planner over its 64 KiB
/// budget. Both ways give the same bits (`core/src/plan/tests/incremental.rs`),
/// so plans do not change.
const FULL_ONLY: bool = cfg!(target_os = "none");

/// Steps and cells of the cached tables: none where they are never used
/// ([`FULL_ONLY`]: the code that reads them is not reached there), so the
/// bare-metal planner does not carry them.
const CACHE_STEPS: usize = if FULL_ONLY { 0 } else { MAX_STEPS };
const CACHE_CELLS: usize = if FULL_ONLY { 0 } else { MAX_CELLS };
/// Agents and entries of the cached VoM tables
/// ([`IncrementalEvaluator::vom_tab`]): none on bare-metal targets and with
/// the `small` capacities, whose memory they would grow by 1.5 KiB (the
/// rewards then compute each table as they need it; the same values). A
/// table has room for the [`crate::vom::VomCurve::table`] values and the
/// plateau's 1.0 after them ([`padded_table`]).
const VOM_SMALL: bool = FULL_ONLY || cfg!(feature = "small");
const VOM_AGENTS: usize = if VOM_SMALL { 0 } else { MAX_AGENTS };
const VOM_ENTRIES: usize = if VOM_SMALL { 0 } else { MAX_STEPS + 2 };
/// Spare VoM tables ([`IncrementalEvaluator::vom_spare`]) for a candidate's
/// lifetime no agent's slot holds, each kept for the lifetimes of its
/// residue (a power of two: the lifetime masked): a move's new length comes
/// back often, and its table is then read, not built again. None where
/// `vom_tab` has none.
const VOM_SPARES: usize = if VOM_SMALL { 0 } else { 8 };
/// Entries of a VoM table of `vom_tab` or `vom_spare` that hold
/// `VoM(delta)` for every `delta` below it, the plateau's 1.0 included
/// ([`padded_table`] fills them with it after the table's values): 256, so
/// the rewards read a `delta` below it at its low byte, without a bound
/// check or a clamp (1, unused, where there are no tables).
const VOM_FULL: usize = if VOM_SMALL { 1 } else { 256 };
const _: () = assert!(
    VOM_SMALL || VOM_ENTRIES.checked_sub(VOM_FULL).is_some(),
    "the full tables fit the VoM tables"
);
const _: () = assert!(
    VOM_SMALL || VOM_SPARES.is_power_of_two(),
    "a lifetime is masked into the spare tables"
);
/// Agents of the per-agent link lists only the incremental path reads.
const CACHE_AGENTS: usize = if FULL_ONLY { 0 } else { MAX_AGENTS };
/// Entries of the gains' table of `pod * (1 - pod)^k`
/// ([`IncrementalEvaluator::gain_pow`]): one per visit count below
/// [`MAX_VISITS`] (a power of two there, so a count is masked into it), none
/// on bare-metal targets and with the `small` capacities, whose memory it
/// would grow by 1.5 KiB (the gains then read the mission's sensor: the same
/// values).
const GAIN_SMALL: bool = FULL_ONLY || cfg!(feature = "small");
const GAIN_ENTRIES: usize = if GAIN_SMALL { 0 } else { MAX_VISITS };
const _: () = assert!(
    GAIN_SMALL || MAX_VISITS.is_power_of_two(),
    "a visit count is masked into the gains' table"
);

/// Cells of the visit table at the checkpoint step
/// ([`IncrementalEvaluator::visits_mid`]): none on bare-metal targets and
/// with the `small` capacities (whose memory it would grow by 512 B; the
/// visits before a step are then counted from the start or the end only).
const CHECK_CELLS: usize = if GAIN_SMALL { 0 } else { MAX_CELLS };
/// The checkpoint's step, one where there is a checkpoint table (none: no
/// field to carry, as on bare-metal targets).
const CHECK_STEPS: usize = if GAIN_SMALL { 0 } else { 1 };

/// Links from which an agent whose only changed link is a moved UAV's
/// updates its cached best CSIs and partners instead of re-folding them
/// ([`IncrementalEvaluator::update_links_of`]).
const UPDATE_FROM_LINKS: u8 = 4;

/// Runs of steps up to which an agent's links are folded step by step
/// ([`IncrementalEvaluator::fold_links_at`]: no set-up of the vectorised folds).
const SCALAR_STEPS: usize = 4;

/// No step: nothing changed.
const NONE: u16 = u16::MAX;
const _: () = assert!(
    MAX_STEPS < NONE as usize,
    "steps fit a u16 below the marker"
);
const _: () = assert!(MAX_CELLS <= u16::MAX as usize, "cell offsets fit a u16");
const _: () = assert!(
    MAX_VISITS < u16::MAX as usize,
    "visit counts never saturate"
);

const _: () = assert!(
    MAX_CELLS.is_power_of_two(),
    "a cell index is masked into the tables"
);

/// Index of cell `c` into a table of [`MAX_CELLS`] (masked, so no bound
/// check; the identity for every cell of a grid, which has at most
/// `MAX_CELLS`).
#[inline(always)]
fn cell_index(c: Cell) -> usize {
    c as usize & (MAX_CELLS - 1)
}

/// What a move changed in a plan: the UAVs whose paths changed and, for each,
/// the first step (cell index) that may differ, and a run of later steps
/// that are the same in both plans.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PlanChange {
    /// Changed UAVs, a bit mask of UAV indices.
    pub mask: u32,
    /// First changed step of each changed UAV, by UAV index (steps before it
    /// are the same in both plans; a path may also end earlier or later).
    pub first: [u16; MAX_AGENTS],
    /// Steps `same[u].0..same[u].1` (cell indices) of changed UAV `u` are
    /// the same cells in both plans, which both have them: the changed
    /// window of a move that ends before the path does (a replace, a 2-opt)
    /// and the repair's change from its cut on. Empty (`(0, 0)`) unless
    /// [`PlanChange::same_between`] says otherwise.
    pub same: [(u16, u16); MAX_AGENTS],
    /// Steps `moved[u].0..moved[u].1` (cell indices) of changed UAV `u` are
    /// the cells of the plan before the change at `moved[u].2` steps later
    /// (steps `moved[u].0 + moved[u].2..moved[u].1 + moved[u].2` of that
    /// plan, which has them): the rest of a path that a remove, an insert or
    /// a prefix drop shifted, up to the repair's cut. Empty (`(0, 0, 0)`)
    /// unless [`PlanChange::moved_between`] says otherwise.
    pub moved: [(u16, u16, i16); MAX_AGENTS],
}

impl PlanChange {
    /// Nothing changed.
    pub const NONE: PlanChange = PlanChange {
        mask: 0,
        first: [NONE; MAX_AGENTS],
        same: [(0, 0); MAX_AGENTS],
        moved: [(0, 0, 0); MAX_AGENTS],
    };

    /// Every UAV from step 0.
    pub const ALL: PlanChange = PlanChange {
        mask: u32::MAX,
        first: [0; MAX_AGENTS],
        same: [(0, 0); MAX_AGENTS],
        moved: [(0, 0, 0); MAX_AGENTS],
    };

    /// Nothing changed, as [`PlanChange::NONE`] for every use: the other
    /// fields are read only for the UAVs of `mask`, and [`PlanChange::mark`]
    /// sets them for a UAV it adds (so they are left as they are).
    #[inline]
    pub fn clear(&mut self) {
        self.mask = 0;
    }

    /// Marks UAV `u` changed from step `step` on (keeping an earlier mark;
    /// forgetting its runs of equal and of shifted steps).
    #[inline]
    pub fn mark(&mut self, u: usize, step: usize) {
        if u < MAX_AGENTS {
            let s = step.min(NONE as usize - 1) as u16;
            if self.mask & (1 << u) == 0 {
                self.mask |= 1 << u;
                self.first[u] = s;
            } else {
                self.first[u] = self.first[u].min(s);
            }
            self.same[u] = (0, 0);
            self.moved[u] = (0, 0, 0);
        }
    }

    /// Says that steps `lo..hi` of changed UAV `u` are the same cells in
    /// both plans (both paths have them); after the last [`PlanChange::mark`] of `u`.
    #[inline]
    pub fn same_between(&mut self, u: usize, lo: usize, hi: usize) {
        if u < MAX_AGENTS && self.mask & (1 << u) != 0 && lo < hi {
            let lim = NONE as usize - 1;
            self.same[u] = (lo.min(lim) as u16, hi.min(lim) as u16);
        }
    }

    /// Says that steps `lo..hi` of changed UAV `u` are the cells of the plan
    /// before the change at `shift` steps later (steps `lo + shift..hi +
    /// shift` there, which that plan has); after the last
    /// [`PlanChange::mark`] of `u`.
    #[inline]
    pub fn moved_between(&mut self, u: usize, lo: usize, hi: usize, shift: isize) {
        let lim = NONE as usize - 1;
        if u < MAX_AGENTS
            && self.mask & (1 << u) != 0
            && lo < hi
            && hi <= lim
            && lo.checked_add_signed(shift).is_some()
            && i16::try_from(shift).is_ok()
        {
            self.moved[u] = (lo as u16, hi as u16, shift as i16);
        }
    }
}

/// One link of an agent, as seen from the agent.
#[derive(Clone, Copy, Debug, Default)]
struct Link {
    /// The pair's index in `pcsi`.
    pair: u8,
    /// The partner (agent index).
    partner: u8,
    /// The partner counts for this agent's `CSI^ETD` (it is an explorer).
    etd: bool,
    /// The partner counts for this agent's `CSI^R` (it is a relay).
    relay: bool,
}

impl Link {
    /// No link (pair 0, partner 0, no group).
    const NONE: Link = Link {
        pair: 0,
        partner: 0,
        etd: false,
        relay: false,
    };
}

/// The chain's evaluation state: the cached tables of the current plan,
/// with the CSI of every pair at every step for the plan and for the
/// candidate, and an [`Evaluator`] as the candidate's scratch, which holds
/// nothing between candidates and may be lent out (bounded by the
/// capacities: 1,093,560 bytes in all at the default capacity, 29,712 with
/// `small`, on x86-64, of which 16 KiB of spare VoM tables and the 8 KiB
/// visit checkpoint are not carried with `small`; on bare-metal targets,
/// which evaluate in full, only the scratch).
#[derive(Clone)]
pub struct IncrementalEvaluator {
    /// The plan has fewer paths than the mission has UAVs: `J` is 0.
    degenerate: bool,
    /// Candidates are evaluated in full (small teams with rewards: faster).
    full: bool,
    /// Never evaluate in full (tests of the incremental path).
    always_incremental: bool,
    /// Always evaluate in full (tests of the full path's resumed evaluations).
    always_full: bool,
    /// On the full path: the cached plan's evaluation, from which a
    /// candidate is evaluated from its first changed step when it keeps every
    /// lifetime ([`PlanPrefix::resume`]).
    prefix: [PlanPrefix; RESUME_ENTRIES],
    n: usize,
    explorers: u32,
    explorers_at_0: u32,
    /// The explorers' agent indices, in order, and their number.
    explorer_list: [u8; MAX_AGENTS],
    n_explorers: usize,
    relays: u32,
    uavs: u32,
    /// The UAV index of each UAV agent (entities: none), for the lifetimes.
    uav_of: [u8; MAX_AGENTS],
    reward_on: bool,
    /// The mission's CSI table holds no `-0.0`, so CSIs of equal value have
    /// equal bits and an agent's best CSI does not depend on the order of its
    /// links: a link's change may then update the maxima instead of
    /// re-folding them ([`update_max`]).
    update_links: bool,
    /// Links of each agent in the mission's pair order, and their number.
    order: [[Link; MAX_AGENTS]; MAX_AGENTS],
    n_links: [u8; MAX_AGENTS],
    /// Partners of each agent, as a bit mask.
    link_mask: [u32; MAX_AGENTS],
    /// The agents whose explorer partners are their relay partners (bit
    /// mask): their two best CSIs are the same max over the same links, folded
    /// once and kept in one table (the same bits; every UAV in MUG).
    same_groups: u32,
    /// The pairs of each agent's links that count for its `CSI^ETD` (0) and
    /// `CSI^R` (1), in the mission's pair order, and their numbers.
    group_pairs: [[[u8; MAX_AGENTS]; 2]; CACHE_AGENTS],
    n_group_pairs: [[u8; 2]; CACHE_AGENTS],
    /// `links[i][k]`: the link of agent `i` to agent `k`.
    links: [[Link; MAX_AGENTS]; MAX_AGENTS],
    /// The pairs with a link (the mission's pair order): their agents and the
    /// offsets of their levels in the CSI table.
    pair_agents: [[u8; 2]; MAX_PAIRS],
    pair_level: [u32; MAX_PAIRS],
    n_pairs: usize,

    // The cached plan.
    life: [u16; MAX_AGENTS],
    max_len: usize,
    cells: [[Cell; CACHE_STEPS]; MAX_AGENTS],
    /// Cell coordinates of each agent at each step: `x` in `xs` and
    /// `y * width` in `ys` (a pair's cell offset is then `|dy * w| + |dx|`,
    /// without a multiply; below `MAX_CELLS`, so a `u16`).
    xs: [[u16; CACHE_STEPS]; MAX_AGENTS],
    ys: [[u16; CACHE_STEPS]; MAX_AGENTS],
    /// Explorers' visits of each cell over the whole plan.
    visits: [u16; CACHE_CELLS],
    /// Explorers' visits of each cell before step `mid[0]` (a checkpoint
    /// near the middle of the plan, [`NONE`]: none; `mid` empty where there
    /// is no checkpoint table), so a candidate's visits before its first
    /// changed step are counted from the nearest of the start, the
    /// checkpoint and the end.
    visits_mid: [u16; CHECK_CELLS],
    mid: [u16; CHECK_STEPS],
    /// Cells of the grid (`width * height`, at most `MAX_CELLS`).
    n_cells: usize,
    gain: [f32; CACHE_STEPS],
    reward: [f32; CACHE_STEPS],
    /// `E` and `J` summed through step `s`.
    e_sum: [f32; CACHE_STEPS],
    j_sum: [f32; CACHE_STEPS],
    /// Best CSI of each agent at each step to an explorer (0) and a relay
    /// (1); only the first for an agent of `same_groups`, whose two are the
    /// same ([`IncrementalEvaluator::groups`]).
    best: [[[f32; CACHE_STEPS]; 2]; MAX_AGENTS],
    partners: [[u32; CACHE_STEPS]; MAX_AGENTS],
    reward_i: [[f32; CACHE_STEPS]; MAX_AGENTS],
    /// CSI of each pair at each step through the longer of its two lives
    /// ([`NO_LINK`] once one of them has ended), of the cached plan (a
    /// pending candidate's changed values are in `n_pcsi`).
    pcsi: [[f32; CACHE_STEPS]; MAX_PAIRS],
    /// `VoM(delta)` below the plateau ([`crate::vom::VomCurve::table`]) of
    /// each agent for the whole lifetime `vom_key[i]` (steps, with `s0`;
    /// [`NONE`]: no table), its first `vom_len[i]` entries: the VoM of the
    /// cached plan's lifetime, kept across candidates.
    vom_tab: [[f32; VOM_ENTRIES]; VOM_AGENTS],
    vom_len: [u16; VOM_AGENTS],
    vom_key: [u16; VOM_AGENTS],
    /// Candidates' VoM tables of lifetimes no slot of `vom_tab` holds
    /// ([`padded_table`]), the one of lifetime `l` in spare `l % VOM_SPARES`
    /// (the lifetime `spare_key` of it, [`NONE`]: none yet; its first
    /// `spare_len` entries); none where `vom_tab` has none.
    vom_spare: [[f32; VOM_ENTRIES]; VOM_SPARES],
    spare_key: [u16; VOM_SPARES],
    spare_len: [u16; VOM_SPARES],
    /// `pod * (1 - pod)^k` of the mission's sensor for every visit count
    /// `k` below [`MAX_VISITS`] (the product [`crate::detection::Sensor::gain`]
    /// takes before the cell's POC, rounded as there: a visit's gain is the
    /// entry times the POC, the same bits with one multiply and no clamp).
    gain_pow: [f32; GAIN_ENTRIES],
    obj: Objective,

    // The candidate.
    pending: bool,
    n_life: [u16; MAX_AGENTS],
    n_max: usize,
    /// First step whose position or presence changed, per agent ([`NONE`]: none).
    pos_from: [u16; MAX_AGENTS],
    /// First step of the scratch links, per agent.
    link_from: [u16; MAX_AGENTS],
    /// First step of the scratch rewards, per agent.
    vom_from: [u16; MAX_AGENTS],
    /// End of the scratch rewards, per agent (from `vom_from`): from there
    /// on the candidate's `C_i(s)` equal the cached plan's bit for bit (the
    /// same lifetime, links and last exchanges; [`NONE`] with `vom_from`).
    vom_to: [u16; MAX_AGENTS],
    changed: u32,
    /// The candidate's CSI of the pairs with a changed agent, steps
    /// `pfrom..pto` of each ([`NONE`]: the pair did not change; before
    /// `pfrom` the candidate's are the cached plan's, in `pcsi`), copied
    /// into `pcsi` by an accept (a reject leaves `pcsi` as it is).
    n_pcsi: [[f32; CACHE_STEPS]; MAX_PAIRS],
    pfrom: [u16; MAX_PAIRS],
    pto: [u16; MAX_PAIRS],
    /// The changed pairs, `n_changed_pairs` of them.
    changed_pairs: [u8; MAX_PAIRS],
    n_changed_pairs: usize,
    /// The scratch holds the candidate's visit table.
    visits_dirty: bool,
    gain_from: usize,
    reward_from: usize,
    sum_from: usize,
    /// The candidate's tables, in an [`Evaluator`]'s memory (free between
    /// candidates): gains `gain`, rewards `reward`, visit counts `visits`,
    /// links `best[i][0..groups(i)]` and `partners`, `C_i(s)` in `reward_i`; the
    /// cached plan's coordinates the candidate overwrote (`pos_from..life`)
    /// in `xs` and `ys` (a reject copies them back, and the cells are
    /// `xs + ys`); `E` and `J` summed through each step in `vom[0][0]` and `vom[0][1]`.
    // Declared after a `usize`, not after an `Objective`: the compiler lays
    // fields out mostly in this order, and the padding at the end of an
    // `Objective` next to the scratch made it build the scratch (17.6 KB
    // on the Cortex-M4) on the stack and copy it into place
    // ([`IncrementalEvaluator::new`]; 2 bytes of padding copied with it).
    scratch: Evaluator,
    n_obj: Objective,
    /// One pair's cell offsets at each step ([`cell_offsets`]).
    offs: [u16; CACHE_STEPS],
}

impl Default for IncrementalEvaluator {
    fn default() -> Self {
        IncrementalEvaluator::new()
    }
}

impl IncrementalEvaluator {
    /// An empty state; call [`IncrementalEvaluator::objective`] first.
    #[inline(always)]
    pub const fn new() -> IncrementalEvaluator {
        IncrementalEvaluator {
            degenerate: true,
            full: false,
            always_incremental: false,
            always_full: false,
            prefix: [PlanPrefix::NONE; RESUME_ENTRIES],
            n: 0,
            explorers: 0,
            explorers_at_0: 0,
            explorer_list: [0; MAX_AGENTS],
            n_explorers: 0,
            relays: 0,
            uavs: 0,
            uav_of: [0; MAX_AGENTS],
            reward_on: false,
            update_links: false,
            order: [[Link::NONE; MAX_AGENTS]; MAX_AGENTS],
            n_links: [0; MAX_AGENTS],
            link_mask: [0; MAX_AGENTS],
            same_groups: 0,
            group_pairs: [[[0; MAX_AGENTS]; 2]; CACHE_AGENTS],
            n_group_pairs: [[0; 2]; CACHE_AGENTS],
            links: [[Link::NONE; MAX_AGENTS]; MAX_AGENTS],
            pair_agents: [[0; 2]; MAX_PAIRS],
            pair_level: [0; MAX_PAIRS],
            n_pairs: 0,
            life: [0; MAX_AGENTS],
            max_len: 0,
            cells: [[0; CACHE_STEPS]; MAX_AGENTS],
            xs: [[0; CACHE_STEPS]; MAX_AGENTS],
            ys: [[0; CACHE_STEPS]; MAX_AGENTS],
            visits: [0; CACHE_CELLS],
            visits_mid: [0; CHECK_CELLS],
            mid: [NONE; CHECK_STEPS],
            n_cells: 0,
            gain: [0.0; CACHE_STEPS],
            reward: [0.0; CACHE_STEPS],
            e_sum: [0.0; CACHE_STEPS],
            j_sum: [0.0; CACHE_STEPS],
            best: [[[NO_LINK; CACHE_STEPS]; 2]; MAX_AGENTS],
            partners: [[0; CACHE_STEPS]; MAX_AGENTS],
            reward_i: [[0.0; CACHE_STEPS]; MAX_AGENTS],
            pcsi: [[NO_LINK; CACHE_STEPS]; MAX_PAIRS],
            vom_tab: [[0.0; VOM_ENTRIES]; VOM_AGENTS],
            vom_len: [0; VOM_AGENTS],
            vom_key: [NONE; VOM_AGENTS],
            vom_spare: [[0.0; VOM_ENTRIES]; VOM_SPARES],
            spare_key: [NONE; VOM_SPARES],
            spare_len: [0; VOM_SPARES],
            gain_pow: [0.0; GAIN_ENTRIES],
            obj: Objective {
                j: 0.0,
                e: 0.0,
                penalty: 0.0,
                missed_rendezvous: 0,
            },
            pending: false,
            n_life: [0; MAX_AGENTS],
            n_max: 0,
            pos_from: [NONE; MAX_AGENTS],
            link_from: [NONE; MAX_AGENTS],
            vom_from: [NONE; MAX_AGENTS],
            vom_to: [NONE; MAX_AGENTS],
            changed: 0,
            n_pcsi: [[NO_LINK; CACHE_STEPS]; MAX_PAIRS],
            pfrom: [NONE; MAX_PAIRS],
            pto: [0; MAX_PAIRS],
            changed_pairs: [0; MAX_PAIRS],
            n_changed_pairs: 0,
            visits_dirty: false,
            gain_from: NONE as usize,
            reward_from: NONE as usize,
            sum_from: NONE as usize,
            n_obj: Objective {
                j: 0.0,
                e: 0.0,
                penalty: 0.0,
                missed_rendezvous: 0,
            },
            scratch: Evaluator::new(),
            offs: [0; CACHE_STEPS],
        }
    }

    /// Evaluates `plan` in full and caches it (the chain's current plan from
    /// now on). The value is that of [`Evaluator::objective`].
    pub fn objective(&mut self, m: &Mission, plan: &Plan) -> Objective {
        self.pending = false;
        self.degenerate = plan.paths.len() < m.n_uavs();
        self.obj = Objective::default();
        if self.degenerate {
            return self.obj;
        }
        let n = m.agents.len().min(MAX_AGENTS);
        self.n = n;
        self.reward_on = m.cooperation.has_reward();
        // Measured (README, incremental evaluation): with cooperation rewards,
        // teams of up to 2 agents evaluate faster in full (one tight pass over one pair).
        self.full = FULL_ONLY
            || self.always_full
            || (!self.always_incremental && self.reward_on && n < INCREMENTAL_FROM_AGENTS);
        if let Some(p) = self.prefix.first_mut() {
            p.clear();
        }
        if FULL_ONLY {
            self.obj = self.scratch.objective(m, plan);
            if let Some(p) = self.prefix.first_mut() {
                p.keep(&self.scratch);
            }
            return self.obj;
        }
        self.explorers = 0;
        self.explorers_at_0 = 0;
        self.n_explorers = 0;
        self.relays = 0;
        self.uavs = 0;
        for (i, a) in m.agents.iter().enumerate().take(n) {
            if a.explorer {
                self.explorers |= 1 << i;
                self.explorer_list[self.n_explorers] = i as u8;
                self.n_explorers += 1;
                if !m.start[i].start_visited {
                    self.explorers_at_0 |= 1 << i;
                }
            }
            if a.relay {
                self.relays |= 1 << i;
            }
            if a.kind == AgentKind::Uav {
                self.uavs |= 1 << i;
                self.uav_of[i] = a.uav;
            } else {
                // Entities' cells do not depend on the plan: all steps, once
                // (`CACHE_STEPS` of them, none on bare metal).
                let w = m.grid.width();
                for s in 0..self.cells[i].len() {
                    let c = m.entity_cell(i, s).unwrap_or(0);
                    let (x, y) = m.grid.xy(c);
                    self.cells[i][s] = c;
                    self.xs[i][s] = x;
                    self.ys[i][s] = y * w;
                }
            }
        }
        self.n_links = [0; MAX_AGENTS];
        self.link_mask = [0; MAX_AGENTS];
        self.update_links = no_negative_zero(m);
        self.n_pairs = 0;
        self.n_changed_pairs = 0;
        self.pfrom = [NONE; MAX_PAIRS];
        for p in m.pairs.iter() {
            let (i, j) = (
                (p.i as usize).min(MAX_AGENTS - 2),
                (p.j as usize).min(MAX_AGENTS - 1),
            );
            if i >= j || self.link_mask[i] & (1 << j) != 0 {
                continue;
            }
            let pair = self.n_pairs;
            if pair >= MAX_PAIRS {
                break;
            }
            self.n_pairs += 1;
            self.pair_agents[pair] = [i as u8, j as u8];
            self.pair_level[pair] = p.level_offset;
            self.links[i][j] = Link {
                pair: pair as u8,
                partner: j as u8,
                etd: p.flags & PAIR_J_EXPLORER != 0,
                relay: p.flags & PAIR_J_RELAY != 0,
            };
            self.links[j][i] = Link {
                pair: pair as u8,
                partner: i as u8,
                etd: p.flags & PAIR_I_EXPLORER != 0,
                relay: p.flags & PAIR_I_RELAY != 0,
            };
            self.order[i][self.n_links[i] as usize] = self.links[i][j];
            self.n_links[i] += 1;
            self.order[j][self.n_links[j] as usize] = self.links[j][i];
            self.n_links[j] += 1;
            self.link_mask[i] |= 1 << j;
            self.link_mask[j] |= 1 << i;
        }
        self.same_groups = 0;
        self.n_group_pairs = [[0; 2]; CACHE_AGENTS];
        for i in 0..n {
            let mut masks = [0u32; 2];
            for l in self.order[i][..self.n_links[i] as usize].iter() {
                for (g, counts) in [(0, l.etd), (1, l.relay)] {
                    if counts {
                        masks[g] |= 1 << l.partner;
                        let k = &mut self.n_group_pairs[i][g];
                        self.group_pairs[i][g][*k as usize] = l.pair;
                        *k += 1;
                    }
                }
            }
            if masks[0] == masks[1] {
                self.same_groups |= 1 << i;
            }
        }
        // No VoM table yet (they are the mission's).
        self.vom_key = [NONE; VOM_AGENTS];
        self.spare_key = [NONE; VOM_SPARES];
        // The sensor's gains before the POC (`Sensor::gain`'s first product).
        m.sensor.fill_gain_per_poc(&mut self.gain_pow);
        // An empty cached plan, then the whole plan as its change.
        self.life = [0; MAX_AGENTS];
        self.max_len = 0;
        self.n_cells = m.grid.len().min(MAX_CELLS);
        self.visits.fill(0);
        self.mid = [NONE; CHECK_STEPS];
        self.scratch.visits.fill(0);
        self.propose(m, plan, &PlanChange::ALL);
        self.accept();
        self.obj
    }

    /// Whether candidates of the cached mission are evaluated incrementally
    /// (decided by [`IncrementalEvaluator::objective`]: always without
    /// cooperation rewards, else from [`INCREMENTAL_FROM_AGENTS`] agents on,
    /// where it is faster). Both ways give the same bits.
    pub fn is_incremental(&self) -> bool {
        !self.full
    }

    /// Evaluates incrementally whatever the team (`true`), or as
    /// [`IncrementalEvaluator::is_incremental`] describes (`false`, the
    /// default); takes effect at the next [`IncrementalEvaluator::objective`].
    pub fn set_always_incremental(&mut self, always: bool) {
        self.always_incremental = always;
    }

    /// Evaluates every candidate in full (`true`; from its first changed
    /// step when it keeps every lifetime), or as
    /// [`IncrementalEvaluator::is_incremental`] describes (`false`, the
    /// default); takes effect at the next [`IncrementalEvaluator::objective`].
    /// Both ways give the same bits (for tests of the full path, which
    /// bare-metal targets take).
    pub fn set_always_full(&mut self, always: bool) {
        self.always_full = always;
    }

    /// The objective of the cached plan.
    pub fn current(&self) -> Objective {
        self.obj
    }

    /// The candidate memory (an [`Evaluator`]), which holds nothing between
    /// candidates: lend it to [`super::metrics_with`] while the chain is idle.
    pub fn scratch_mut(&mut self) -> &mut Evaluator {
        &mut self.scratch
    }

    /// The objective of `plan`, which equals the cached plan except in the
    /// UAVs of `change` from their first changed step on. Call
    /// [`IncrementalEvaluator::accept`] or [`IncrementalEvaluator::reject`] next.
    // Agent indices address several per-agent tables at once.
    #[allow(clippy::needless_range_loop)]
    pub fn propose(&mut self, m: &Mission, plan: &Plan, change: &PlanChange) -> Objective {
        if self.pending {
            self.reject(m);
        }
        if self.degenerate || plan.paths.len() < m.n_uavs() {
            self.changed = 0;
            self.n_obj = Objective::default();
            return self.n_obj;
        }
        if FULL_ONLY || self.full {
            // Full evaluation in the scratch, from the first changed step
            // when every lifetime stays; the cache keeps the objective and
            // the sums and exchanges a later candidate resumes from.
            self.changed = 0;
            self.pending = true;
            let mut from = usize::MAX;
            let mut bits = change.mask;
            while bits != 0 {
                let u = bits.trailing_zeros() as usize & (MAX_AGENTS - 1);
                bits &= bits - 1;
                from = from.min(change.first[u] as usize);
            }
            let resume = self.prefix.first().map(|p| (p, from));
            self.n_obj = self.scratch.objective_after(m, plan, resume);
            return self.n_obj;
        }
        self.pending = true;
        let n = self.n;
        let (n_life, n_max) = self.lifetimes_of(plan);
        debug_assert_eq!((n_life, n_max), lifetimes(m, plan));
        self.n_life = n_life;
        self.n_max = n_max;
        let max_len = self.max_len;

        // Agents whose position or presence changes, and from which step.
        let mut changed = 0u32;
        for i in 0..n {
            let (old, new) = (self.life[i], n_life[i]);
            let mut f = NONE;
            let a = &m.agents[i];
            if a.kind == AgentKind::Uav {
                let u = a.uav as usize;
                if u < MAX_AGENTS && change.mask & (1 << u) != 0 {
                    f = change.first[u];
                }
            }
            if old != new {
                f = f.min(old.min(new));
            }
            f = f.min(old.min(new));
            if f < old.max(new) {
                changed |= 1 << i;
            } else {
                f = NONE;
            }
            self.pos_from[i] = f;
        }
        self.changed = changed;
        if changed == 0 {
            self.n_obj = self.obj;
            return self.n_obj;
        }

        // Gains change from the first changed step of an explorer (and wherever
        // the mission gets longer or shorter).
        let mut gain_from = NONE as usize;
        let mut bits = changed & self.explorers;
        while bits != 0 {
            let i = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            gain_from = gain_from.min(self.pos_from[i] as usize);
        }
        if n_max != max_len {
            gain_from = gain_from.min(max_len.min(n_max));
        }
        self.visits_dirty = gain_from < max_len.max(n_max);
        if self.visits_dirty {
            // Visits before `gain_from` (into the scratch: a rejected candidate
            // leaves the table as it was), by whichever passes fewer steps: the
            // steps before it counted into the scratch's table (all zero
            // between evaluations), or the cached plan's visits less its later
            // ones (the same counts).
            // Or the checkpoint's visits and those between it and `gain_from`.
            let near_mid = self.checkpoint().filter(|&mid| {
                gain_from.abs_diff(mid) < gain_from.min(max_len - gain_from.min(max_len))
            });
            if let Some(mid) = near_mid {
                let nc = self.n_cells.min(self.visits_mid.len());
                let v = &mut self.scratch.visits;
                v[..nc].copy_from_slice(&self.visits_mid[..nc]);
                let (ex, ex0) = (self.explorers, self.explorers_at_0);
                if gain_from >= mid {
                    let r = (mid, gain_from);
                    // (Counts stay below `MAX_VISITS`: no wrap.)
                    for_visits(&self.cells, ex, ex0, r, &self.life, |c| {
                        v[c] = v[c].wrapping_add(1)
                    });
                } else {
                    let r = (gain_from, mid);
                    // (A cell of the plan is counted: no wrap.)
                    for_visits(&self.cells, ex, ex0, r, &self.life, |c| {
                        v[c] = v[c].wrapping_sub(1)
                    });
                }
            } else if 2 * gain_from <= max_len {
                visit_before(
                    &mut self.scratch.visits,
                    &self.cells,
                    self.explorers,
                    self.explorers_at_0,
                    gain_from,
                    &self.life,
                );
            } else {
                let nc = self.n_cells;
                self.scratch.visits[..nc].copy_from_slice(&self.visits[..nc]);
                unvisit(
                    &mut self.scratch.visits,
                    &self.cells,
                    self.explorers,
                    self.explorers_at_0,
                    gain_from,
                    &self.life,
                );
            }
        }
        // New positions (the old ones kept for reject and for the old links).
        let mut bits = changed & self.uavs;
        while bits != 0 {
            let i = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let f = self.pos_from[i] as usize;
            let old = self.life[i] as usize;
            if f < old {
                self.scratch.xs[i][f..old].copy_from_slice(&self.xs[i][f..old]);
                self.scratch.ys[i][f..old].copy_from_slice(&self.ys[i][f..old]);
            }
            let path: &[Cell] = plan
                .paths
                .get(m.agents[i].uav as usize)
                .map_or(&[], |p| &p[..]);
            let new = (n_life[i] as usize).min(path.len());
            let w = m.grid.width();
            // Steps `lo..hi` are the cached plan's `sh` steps later (the
            // move's equal or shifted steps, within both lives): copied, or
            // left where they are; the others from their cells.
            let (lo, hi, sh) = self.kept_steps(m, change, i, f, new);
            if sh != 0 {
                let src = lo.wrapping_add_signed(sh)..hi.wrapping_add_signed(sh);
                self.cells[i].copy_within(src.clone(), lo);
                self.xs[i].copy_within(src.clone(), lo);
                self.ys[i].copy_within(src, lo);
            }
            debug_assert_eq!(
                self.cells[i][lo..hi],
                path[lo..hi],
                "agent {i}: steps {lo}..{hi} reported as the cached plan's {sh} later"
            );
            for (a, b) in [(f, lo), (hi, new)] {
                if a >= b {
                    continue;
                }
                let steps = path[a..b].iter().zip(
                    self.cells[i][a..b]
                        .iter_mut()
                        .zip(self.xs[i][a..b].iter_mut().zip(&mut self.ys[i][a..b])),
                );
                for (&c, (cell, (x, yw))) in steps {
                    let (cx, cy) = m.grid.xy(c);
                    (*cell, *x, *yw) = (c, cx, cy * w);
                }
            }
        }
        // Gains, step by step, explorers in order.
        if gain_from < n_max {
            let list = self.explorer_list;
            let explorers = &list[..self.n_explorers];
            let mut from = gain_from;
            if from == 0 {
                // Step 0: only the explorers whose start cell is not visited already.
                self.scratch.gain[0] = self.step_gain(m, 0, self.explorers_at_0);
                from = 1;
            }
            let (cells, visits) = (&self.cells, &mut self.scratch.visits);
            let gain = &mut self.scratch.gain;
            let pow = &self.gain_pow;
            // Every explorer is in the mission up to the shortest life: those
            // steps without a test of each life.
            let all = explorers
                .iter()
                .map(|&i| n_life[i as usize] as usize)
                .min()
                .unwrap_or(0)
                .clamp(from, n_max.max(from));
            // Teams of up to 8 explorers with the explorer loop unrolled.
            let row = |e: u8| &cells[e as usize & (MAX_AGENTS - 1)][from..all];
            let gain_run = &mut gain[from..all];
            match explorers.len() {
                1 => run_gains::<1>(m, pow, explorer_rows(&list, row), visits, gain_run),
                2 => run_gains::<2>(m, pow, explorer_rows(&list, row), visits, gain_run),
                3 => run_gains::<3>(m, pow, explorer_rows(&list, row), visits, gain_run),
                4 => run_gains::<4>(m, pow, explorer_rows(&list, row), visits, gain_run),
                5 => run_gains::<5>(m, pow, explorer_rows(&list, row), visits, gain_run),
                6 => run_gains::<6>(m, pow, explorer_rows(&list, row), visits, gain_run),
                7 => run_gains::<7>(m, pow, explorer_rows(&list, row), visits, gain_run),
                8 => run_gains::<8>(m, pow, explorer_rows(&list, row), visits, gain_run),
                _ => {
                    for s in from..all {
                        let mut poc_gain = 0.0f32;
                        for &i in explorers {
                            let c = cell_index(cells[i as usize][s]);
                            let k = visits[c];
                            poc_gain += visit_gain(m, pow, k, m.poc[c]);
                            // (Counts stay below `MAX_VISITS`: no wrap.)
                            visits[c] = k.wrapping_add(1);
                        }
                        gain[s] = poc_gain;
                    }
                }
            }
            for s in all..n_max {
                let mut poc_gain = 0.0f32;
                for &i in explorers {
                    let i = i as usize;
                    if s < n_life[i] as usize {
                        let c = cell_index(cells[i][s]);
                        let k = visits[c];
                        poc_gain += visit_gain(m, pow, k, m.poc[c]);
                        visits[c] = k.wrapping_add(1);
                    }
                }
                gain[s] = poc_gain;
            }
        }
        self.gain_from = gain_from;

        let mut reward_from = NONE as usize;
        if self.reward_on {
            let same = self.same_steps(m, change);
            let split = self.links_of_candidate(m, same);
            self.rewards_of_candidate(m, &split);
            for i in 0..n {
                reward_from = reward_from.min(self.vom_from[i] as usize);
            }
            if n_max != max_len {
                reward_from = reward_from.min(max_len.min(n_max));
            }
            // `C(s) = sum_i C_i(s)` over the active agents, agent by agent (each
            // step's sum in agent order, from 0 as in the full evaluation).
            if reward_from < n_max {
                let sc = &mut self.scratch;
                let out = &mut sc.reward[reward_from..n_max];
                out.fill(0.0);
                for i in 0..n {
                    let l = (n_life[i] as usize).min(n_max);
                    if l <= reward_from {
                        continue;
                    }
                    let vf = (self.vom_from[i] as usize).clamp(reward_from, l);
                    let vt = (self.vom_to[i] as usize).clamp(vf, l);
                    let (old, new, tail) = (
                        &self.reward_i[i][reward_from..vf],
                        &sc.reward_i[i][vf..vt],
                        &self.reward_i[i][vt..l],
                    );
                    let (out_old, out_new) = out.split_at_mut(vf - reward_from);
                    let (out_new, out_tail) = out_new.split_at_mut(vt - vf);
                    fold_add(out_old, old);
                    fold_add(out_new, new);
                    fold_add(out_tail, tail);
                }
            }
        }
        self.reward_from = reward_from;

        // `E` and `J` in step order, from the first changed term.
        let q = gain_from.min(reward_from).min(n_max);
        self.sum_from = q;
        let (mut e, mut j) = if q == 0 {
            (0.0f32, 0.0f32)
        } else {
            (self.e_sum[q - 1], self.j_sum[q - 1])
        };
        // Two runs of steps: up to the later of the two changes one of the
        // tables is the cached plan's, from there on both are the candidate's.
        let mid = gain_from.max(reward_from).clamp(q, n_max.max(q));
        let sc = &mut self.scratch;
        let [e_out, j_out] = &mut sc.vom[0];
        for (lo, hi) in [(q, mid), (mid, n_max)] {
            if lo >= hi {
                continue;
            }
            let g = if lo >= gain_from {
                &sc.gain[lo..hi]
            } else {
                &self.gain[lo..hi]
            };
            let r = if !self.reward_on {
                None
            } else if lo >= reward_from {
                Some(&sc.reward[lo..hi])
            } else {
                Some(&self.reward[lo..hi])
            };
            let out = (&mut e_out[lo..hi], &mut j_out[lo..hi]);
            (e, j) = sum_steps(e, j, &m.discount[lo..hi], g, r, out);
        }
        let (penalty, missed) = self.penalty(m);
        self.n_obj = Objective {
            j,
            e,
            penalty,
            missed_rendezvous: missed,
        };
        self.n_obj
    }

    /// A run of steps `lo..hi` at which every agent of the candidate is where
    /// it is in the cached plan, after the first changed step of the one
    /// changed agent (a UAV whose move says so, [`PlanChange::same`], within
    /// both its lives); `(0, 0)`: none.
    fn same_steps(&self, m: &Mission, change: &PlanChange) -> (usize, usize) {
        if self.changed.count_ones() != 1 {
            return (0, 0);
        }
        let i = self.changed.trailing_zeros() as usize;
        let a = &m.agents[i];
        let u = a.uav as usize;
        if a.kind != AgentKind::Uav || u >= MAX_AGENTS || change.mask & (1 << u) == 0 {
            return (0, 0);
        }
        let (lo, hi) = change.same[u];
        let lo = (lo as usize).max(self.pos_from[i] as usize);
        let hi = (hi as usize).min(self.life[i].min(self.n_life[i]) as usize);
        if lo < hi {
            (lo, hi)
        } else {
            (0, 0)
        }
    }

    /// The steps `lo..hi` (within `f..new`, `new` the candidate's life) of
    /// changed UAV agent `i` whose cells are the cached plan's at `sh` steps
    /// later, within its life ([`PlanChange::same`] with `sh` 0,
    /// [`PlanChange::moved`]); `(f, f, 0)`: none.
    fn kept_steps(
        &self,
        m: &Mission,
        change: &PlanChange,
        i: usize,
        f: usize,
        new: usize,
    ) -> (usize, usize, isize) {
        let u = m.agents[i].uav as usize;
        let old = self.life[i] as usize;
        let none = (f, f, 0);
        if u >= MAX_AGENTS || change.mask & (1 << u) == 0 {
            return none;
        }
        let (lo, hi, sh) = match (change.same[u], change.moved[u]) {
            ((lo, hi), _) if lo < hi => (lo as usize, hi as usize, 0isize),
            (_, (lo, hi, sh)) if lo < hi => (lo as usize, hi as usize, sh as isize),
            _ => return none,
        };
        // Within `f..new`, the source within the cached life.
        let lo = lo.max(f);
        let hi = hi.min(new).min(old.saturating_add_signed(-sh));
        match lo.checked_add_signed(sh) {
            Some(_) if lo < hi => (lo, hi, sh),
            _ => none,
        }
    }

    /// The best-CSI tables agent `i` keeps in the cache and the scratch: 1
    /// when its explorer and relay partners are the same
    /// ([`IncrementalEvaluator::same_groups`]: its `CSI^R` is its `CSI^ETD`,
    /// read from the first table), else 2 (`CSI^ETD`, `CSI^R`).
    #[inline(always)]
    fn groups(&self, i: usize) -> usize {
        if self.same_groups & (1 << i) != 0 {
            1
        } else {
            2
        }
    }

    /// The step of the checkpoint of the cached plan's visits
    /// ([`IncrementalEvaluator::visits_mid`]), if there is one.
    #[inline(always)]
    fn checkpoint(&self) -> Option<usize> {
        let mid = self
            .mid
            .first()
            .copied()
            .filter(|&m| !GAIN_SMALL && m != NONE);
        mid.map(usize::from)
    }

    /// [`lifetimes`] of `plan` for the cached mission (the same values:
    /// a UAV's path length, an entity's the longest path's; steps), from its
    /// UAV agents' indices.
    #[inline]
    fn lifetimes_of(&self, plan: &Plan) -> ([u16; MAX_AGENTS], usize) {
        let paths = &plan.paths[..];
        let mut life = [0u16; MAX_AGENTS];
        // The UAV agents' paths, and the longest of them.
        let mut longest = 0usize;
        let mut bits = self.uavs;
        while bits != 0 {
            let i = bits.trailing_zeros() as usize & (MAX_AGENTS - 1);
            bits &= bits - 1;
            let p = paths.get(self.uav_of[i] as usize);
            let l = p.map_or(0, |p| p.len().min(MAX_STEPS));
            longest = longest.max(l);
            life[i] = l as u16;
        }
        // With as many paths as UAV agents (one each, the mission's UAVs)
        // the longest path is one of theirs.
        let max_len = if paths.len() == self.uavs.count_ones() as usize {
            longest
        } else {
            plan.max_len().min(MAX_STEPS)
        };
        // Entities: the longest path's.
        let mut bits = !self.uavs & ((1u32 << self.n) - 1);
        while bits != 0 {
            let i = bits.trailing_zeros() as usize & (MAX_AGENTS - 1);
            bits &= bits - 1;
            life[i] = max_len as u16;
        }
        (life, max_len)
    }

    /// The candidate's gain at step `s` of the explorers in `counting`, in
    /// order (their visits counted into the scratch's visit table).
    fn step_gain(&mut self, m: &Mission, s: usize, mut counting: u32) -> f32 {
        let mut poc_gain = 0.0f32;
        while counting != 0 {
            let i = counting.trailing_zeros() as usize;
            counting &= counting - 1;
            if s >= self.n_life[i] as usize {
                continue;
            }
            let c = (self.cells[i][s] as usize).min(MAX_CELLS - 1);
            let k = self.scratch.visits[c];
            poc_gain += visit_gain(m, &self.gain_pow, k, m.poc[c]);
            self.scratch.visits[c] = k.saturating_add(1);
        }
        poc_gain
    }

    /// The candidate becomes the cached plan.
    pub fn accept(&mut self) {
        if !self.pending {
            return;
        }
        self.pending = false;
        if FULL_ONLY || self.full {
            self.obj = self.n_obj;
            if let Some(p) = self.prefix.first_mut() {
                p.keep(&self.scratch);
            }
            return;
        }
        if self.changed == 0 {
            return;
        }
        let n_max = self.n_max;
        if self.gain_from < n_max {
            let r = self.gain_from..n_max;
            self.gain[r.clone()].copy_from_slice(&self.scratch.gain[r]);
        }
        if self.visits_dirty {
            let nc = self.n_cells;
            self.visits[..nc].copy_from_slice(&self.scratch.visits[..nc]);
            // The scratch's visit table is all zero between evaluations.
            self.scratch.visits[..nc].fill(0);
            // The checkpoint where the visits before it changed: by the
            // changed UAVs' visits before it when only UAVs' visits changed
            // (the cached plan's cells from their coordinates in the
            // scratch, the candidate's in `cells`), else anew (the plan's
            // visits less those from it on).
            let old_mid = self.checkpoint();
            let by_uavs = self.changed & self.explorers & !self.uavs == 0;
            let before = |mid: usize| self.gain_from < mid;
            if let Some(mid) = old_mid.filter(|&mid| before(mid) && by_uavs) {
                let v = &mut self.visits_mid;
                let mut bits = self.changed & self.explorers;
                while bits != 0 {
                    let i = bits.trailing_zeros() as usize & (MAX_AGENTS - 1);
                    bits &= bits - 1;
                    // (Step 0 counts only the explorers of `explorers_at_0`.)
                    let z = usize::from(self.explorers_at_0 & (1 << i) == 0);
                    let f = (self.pos_from[i] as usize).max(z);
                    let old = mid.min(self.life[i] as usize);
                    let (xs, ys) = (&self.scratch.xs[i], &self.scratch.ys[i]);
                    if f < old {
                        for (&x, &y) in xs[f..old].iter().zip(&ys[f..old]) {
                            // (A cell of the plan is counted: no wrap.)
                            let c = cell_index(x + y);
                            v[c] = v[c].wrapping_sub(1);
                        }
                    }
                    let new = mid.min(self.n_life[i] as usize);
                    for &c in self.cells[i][f.min(new)..new].iter() {
                        let c = cell_index(c);
                        v[c] = v[c].wrapping_add(1);
                    }
                }
            } else if let (Some(v), true) = (
                self.visits_mid.first_chunk_mut::<MAX_CELLS>(),
                old_mid.is_none_or(before),
            ) {
                let mid = n_max / 2;
                v[..nc].copy_from_slice(&self.visits[..nc]);
                let (ex, ex0) = (self.explorers, self.explorers_at_0);
                unvisit(v, &self.cells, ex, ex0, mid, &self.n_life);
                self.mid.fill(mid as u16);
            }
        }
        if self.reward_from < n_max {
            let r = self.reward_from..n_max;
            self.reward[r.clone()].copy_from_slice(&self.scratch.reward[r]);
        }
        if self.sum_from < n_max {
            let r = self.sum_from..n_max;
            self.e_sum[r.clone()].copy_from_slice(&self.scratch.vom[0][0][r.clone()]);
            self.j_sum[r.clone()].copy_from_slice(&self.scratch.vom[0][1][r]);
        }
        if self.reward_on {
            for &p in self.changed_pairs[..self.n_changed_pairs].iter() {
                let p = p as usize;
                let r = self.pfrom[p] as usize..self.pto[p] as usize;
                self.pcsi[p][r.clone()].copy_from_slice(&self.n_pcsi[p][r]);
                self.pfrom[p] = NONE;
            }
            self.n_changed_pairs = 0;
            for i in 0..self.n {
                let l = self.n_life[i] as usize;
                let lf = self.link_from[i] as usize;
                if lf < l {
                    for g in 0..self.groups(i) {
                        self.best[i][g][lf..l].copy_from_slice(&self.scratch.best[i][g][lf..l]);
                    }
                    self.partners[i][lf..l].copy_from_slice(&self.scratch.partners[i][lf..l]);
                }
                let vf = self.vom_from[i] as usize;
                let vt = (self.vom_to[i] as usize).min(l);
                if vf < vt {
                    self.reward_i[i][vf..vt].copy_from_slice(&self.scratch.reward_i[i][vf..vt]);
                }
            }
        }
        self.life = self.n_life;
        self.max_len = n_max;
        self.obj = self.n_obj;
    }

    /// Forgets the candidate: the cached plan stays (at a cost of a copy of
    /// the changed UAVs' coordinates; the mission `_m` is not needed).
    pub fn reject(&mut self, _m: &Mission) {
        if !self.pending {
            return;
        }
        self.pending = false;
        if FULL_ONLY || self.changed == 0 {
            return;
        }
        // The candidate's pair CSIs were written apart (`n_pcsi`).
        for &p in self.changed_pairs[..self.n_changed_pairs].iter() {
            self.pfrom[p as usize] = NONE;
        }
        self.n_changed_pairs = 0;
        if self.visits_dirty {
            let nc = self.n_cells;
            self.scratch.visits[..nc].fill(0);
        }
        let mut bits = self.changed & self.uavs;
        while bits != 0 {
            let i = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let f = self.pos_from[i] as usize;
            let old = self.life[i] as usize;
            if f < old {
                let (xs, ys) = (&mut self.xs[i][f..old], &mut self.ys[i][f..old]);
                xs.copy_from_slice(&self.scratch.xs[i][f..old]);
                ys.copy_from_slice(&self.scratch.ys[i][f..old]);
                add_cells(&mut self.cells[i][f..old], xs, ys);
            }
        }
    }

    /// The candidate's CSI of every pair with a changed agent, from the pair's
    /// first changed step to the end of the longer life (into `n_pcsi`, the
    /// plan's values staying in `pcsi`; [`NO_LINK`] where one of the two is no longer
    /// active). Each pair's link is computed once, for both of its agents.
    /// At the steps `same` (an empty range or one at which every agent is
    /// where it is in the cached plan, [`IncrementalEvaluator::same_steps`])
    /// the cached plan's CSIs are copied.
    // Steps address the two agents' coordinate tables and the pair's CSIs at once.
    #[allow(clippy::needless_range_loop)]
    fn pairs_of_candidate(&mut self, m: &Mission, same: (usize, usize)) {
        self.n_changed_pairs = 0;
        for p in 0..self.n_pairs {
            let (a, b) = (
                self.pair_agents[p][0] as usize,
                self.pair_agents[p][1] as usize,
            );
            let f = self.pos_from[a].min(self.pos_from[b]) as usize;
            let to = self.n_life[a].max(self.n_life[b]) as usize;
            if f >= to {
                // Unchanged over both lives (or not at all).
                continue;
            }
            self.pfrom[p] = f as u16;
            self.pto[p] = to as u16;
            self.changed_pairs[self.n_changed_pairs] = p as u8;
            self.n_changed_pairs += 1;
            let len = self.n_life[a].min(self.n_life[b]) as usize;
            let off = self.pair_level[p] as usize;
            let level = m.csi.get(off..).unwrap_or(&[]);
            // The level's whole table (every level has one: `level_offset` is
            // `level * cells`), indexed without a bound check.
            let table: Option<&[f32; MAX_CELLS]> = m
                .csi
                .get(off..off.saturating_add(MAX_CELLS))
                .and_then(|t| t.try_into().ok());
            let out = &mut self.n_pcsi[p];
            // The steps `lo..hi` where both agents are where they are in the
            // cached plan (and in the mission in both plans): its CSIs.
            let lo = same.0.clamp(f, len.max(f));
            let hi = same.1.clamp(lo, len.max(lo));
            if lo < hi {
                out[lo..hi].copy_from_slice(&self.pcsi[p][lo..hi]);
            }
            for (f, len) in [(f, lo), (hi, len)] {
                if f >= len {
                    continue;
                }
                if let (true, Some(t)) = (len - f <= SCALAR_STEPS, table) {
                    // A short run: step by step (the same entries).
                    for s in f..len {
                        let (xa, xb) = (self.xs[a][s], self.xs[b][s]);
                        let o = cell_offset(xa, xb, self.ys[a][s], self.ys[b][s]);
                        out[s] = t[o as usize & (MAX_CELLS - 1)];
                    }
                    continue;
                }
                // The cell offsets first (a loop the compiler vectorises),
                // then the table's CSIs at them.
                let offs = &mut self.offs[f..len];
                let (xa, xb) = (&self.xs[a][f..len], &self.xs[b][f..len]);
                let (ya, yb) = (&self.ys[a][f..len], &self.ys[b][f..len]);
                cell_offsets(offs, xa, xb, ya, yb);
                match table {
                    // Offsets are below the grid's cells: masked, the same entries.
                    Some(t) => {
                        // Four steps at a time (one loop's counting for them).
                        let out = &mut out[f..len];
                        let four = out.len() - out.len() % 4;
                        let (quads, rest) = out.split_at_mut(four);
                        let (oq, or) = offs.split_at(four.min(offs.len()));
                        for (c, o) in quads.chunks_exact_mut(4).zip(oq.chunks_exact(4)) {
                            for k in 0..4 {
                                c[k] = t[o[k] as usize & (MAX_CELLS - 1)];
                            }
                        }
                        for (c, &o) in rest.iter_mut().zip(or) {
                            *c = t[o as usize & (MAX_CELLS - 1)];
                        }
                    }
                    None => {
                        for (c, &o) in out[f..len].iter_mut().zip(offs.iter()) {
                            *c = level.get(o as usize).copied().unwrap_or(NO_LINK);
                        }
                    }
                }
            }
            out[f.max(len)..to].fill(NO_LINK);
        }
    }

    /// Links of the candidate for every agent one of whose links changed, into
    /// the scratch (from `link_from`); `vom_from` is where its rewards change.
    ///
    /// An agent's best CSIs and usable partners are folded over its links in
    /// the mission's pair order, link by link over the changed steps (each
    /// step's fold in the same order as the full evaluation's). An agent that
    /// did not change and has one changed link (a move of one UAV: every other
    /// agent) instead updates the cached plan's values with that link
    /// ([`IncrementalEvaluator::update_links_of`]; the same bits).
    ///
    /// At the steps `same` (an empty range or one at which every agent is
    /// where it is in the cached plan, [`IncrementalEvaluator::same_steps`])
    /// the links are the cached plan's, copied. Returns, per agent, where its
    /// links differ in two runs with equal links between (the end of the
    /// first, the start of the second; [`NONE`] twice: one run or none).
    // Agent indices address several per-agent tables at once.
    #[allow(clippy::needless_range_loop)]
    fn links_of_candidate(
        &mut self,
        m: &Mission,
        same: (usize, usize),
    ) -> [(u16, u16); MAX_AGENTS] {
        self.pairs_of_candidate(m, same);
        let mut split = [(NONE, NONE); MAX_AGENTS];
        let changed = self.changed;
        for j in 0..self.n {
            let nl = self.n_life[j] as usize;
            let ol = self.life[j] as usize;
            let mut start = self.pos_from[j] as usize;
            let mut bits = self.link_mask[j] & changed;
            while bits != 0 {
                let k = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                start = start.min(self.pos_from[k] as usize);
            }
            // From `first` on, this agent or one of its partners has changed.
            let first = start.min(nl);
            // Except at `lo..hi`, the cached plan's links.
            let lo = same.0.clamp(first, nl);
            let hi = same.1.clamp(lo, nl);
            let one = self.link_mask[j] & changed;
            // (An agent that did not change keeps its lifetime: `ol == nl`.)
            // Measured (callgrind, chain_speed): folding is cheaper up to 3
            // links (uavs2-uavs4), updating from 4 (uavs5).
            let update = self.update_links
                && self.pos_from[j] == NONE
                && one.count_ones() == 1
                && self.n_links[j] >= UPDATE_FROM_LINKS;
            for k in 0..2 {
                let (f, t) = if k == 0 { (first, lo) } else { (hi, nl) };
                if f >= t {
                    continue;
                }
                if !update && t - f <= SCALAR_STEPS {
                    // A short run (a replace's one step) without the folds' set-up.
                    for s in f..t {
                        self.fold_links_at(j, s);
                    }
                } else if update {
                    self.update_links_of(j, one.trailing_zeros() as usize, f, t);
                } else {
                    self.fold_links_of(j, f, t);
                }
            }
            let groups = self.groups(j);
            let sc = &mut self.scratch;
            if lo < hi {
                for g in 0..groups {
                    sc.best[j][g][lo..hi].copy_from_slice(&self.best[j][g][lo..hi]);
                }
                sc.partners[j][lo..hi].copy_from_slice(&self.partners[j][lo..hi]);
            }
            let sc = &mut self.scratch;
            if ol != nl {
                // A new lifetime changes every VoM: all steps, the unchanged ones copied.
                for g in 0..groups {
                    sc.best[j][g][..first].copy_from_slice(&self.best[j][g][..first]);
                }
                sc.partners[j][..first].copy_from_slice(&self.partners[j][..first]);
                let f = if nl > 0 { 0 } else { NONE };
                self.link_from[j] = f;
                self.vom_from[j] = f;
                self.vom_to[j] = nl as u16;
            } else {
                // Rewards change from the first step whose links differ.
                let (o0, o1, op) = (
                    &self.best[j][0][first..nl],
                    &self.best[j][1][first..nl],
                    &self.partners[j][first..nl],
                );
                let (n0, n1, np) = (
                    &sc.best[j][0][first..nl],
                    &sc.best[j][1][first..nl],
                    &sc.partners[j][first..nl],
                );
                // (Agents with one table for both groups: only the first, `groups`.)
                // The first and the last step whose links differ in each run
                // (indices from `first`).
                let (a, b) = (0..lo - first, hi - first..nl - first);
                let [fa, la, fb, lb] = if self.same_groups & (1 << j) != 0 {
                    diff_runs_one(n0, o0, np, op, a, b)
                } else {
                    let differs = |d: usize| {
                        n0[d].to_bits() != o0[d].to_bits()
                            || n1[d].to_bits() != o1[d].to_bits()
                            || np[d] != op[d]
                    };
                    diff_runs(differs, nl - first, a, b)
                };
                let (diff, last) = (fa.or(fb), lb.or(la));
                if let (Some(la), Some(fb)) = (la, fb) {
                    split[j] = ((first + la + 1) as u16, (first + fb) as u16);
                }
                self.link_from[j] = if first < nl { first as u16 } else { NONE };
                self.vom_from[j] = diff.map_or(NONE, |d| (first + d) as u16);
                self.vom_to[j] = last.map_or(NONE, |d| (first + d + 1) as u16);
            }
        }
        split
    }

    /// [`IncrementalEvaluator::fold_links_of`] at the one step `s` (the same
    /// folds, in the same order).
    #[inline]
    fn fold_links_at(&mut self, j: usize, s: usize) {
        let same = self.same_groups & (1 << j) != 0;
        let (mut b0, mut b1, mut pp) = (NO_LINK, NO_LINK, 0u32);
        for l in self.order[j][..self.n_links[j] as usize].iter() {
            let p = l.pair as usize;
            let c = if s < self.pfrom[p] as usize {
                self.pcsi[p][s]
            } else {
                self.n_pcsi[p][s]
            };
            if l.etd {
                b0 = fmax(b0, c);
            }
            pp |= if c >= 0.0 { 1u32 << l.partner } else { 0 };
            if l.relay && !same {
                b1 = fmax(b1, c);
            }
        }
        let sc = &mut self.scratch;
        sc.best[j][0][s] = b0;
        if !same {
            sc.best[j][1][s] = b1;
        }
        sc.partners[j][s] = pp;
    }

    /// The candidate's best CSIs and usable partners of agent `j` at steps
    /// `first..nl`, folded over all its links (into the scratch).
    #[inline]
    fn fold_links_of(&mut self, j: usize, first: usize, nl: usize) {
        let sc = &mut self.scratch;
        let [b0, b1, _] = &mut sc.best[j];
        let (b0, b1) = (&mut b0[first..nl], &mut b1[first..nl]);
        let pp = &mut sc.partners[j][first..nl];
        let same = self.same_groups & (1 << j) != 0;
        let links = &self.order[j][..self.n_links[j] as usize];
        // The first link sets what it counts for (the fold of `NO_LINK` with
        // a CSI, never below it nor NaN, is that CSI; of 0 with a partner
        // bit, that bit), the others fold.
        let Some((l0, rest)) = links.split_first() else {
            b0.fill(NO_LINK);
            b1.fill(NO_LINK);
            pp.fill(0);
            return;
        };
        // A link's CSIs at all these steps when they are one table's (the
        // cached plan's or the candidate's; a pair changed from `first` on or
        // not at all, as in a move of one UAV).
        let whole = |l: &Link| {
            let p = l.pair as usize;
            match (self.pfrom[p] as usize).clamp(first, nl) {
                pf if pf == first => Some(&self.n_pcsi[p][first..nl]),
                pf if pf == nl => Some(&self.pcsi[p][first..nl]),
                _ => None,
            }
        };
        // One table for both groups, whose first two links count for it,
        // each whole: the two set in one pass (the first's max with the
        // second's, the same fold in the same order).
        let two = match (same, rest.first()) {
            (true, Some(l1)) if l0.etd && l1.etd => whole(l0).zip(whole(l1)),
            _ => None,
        };
        let rest = if let Some((c0, c1)) = two {
            let bits = (1u32 << l0.partner, 1u32 << rest[0].partner);
            set_max2_usable(b0, pp, c0, c1, bits);
            &rest[1..]
        } else {
            let p = l0.pair as usize;
            let pf = (self.pfrom[p] as usize).clamp(first, nl);
            let parts = [
                (&self.pcsi[p][first..pf], 0..pf - first),
                (&self.n_pcsi[p][pf..nl], pf - first..nl - first),
            ];
            let bit = 1u32 << l0.partner;
            for (c, r) in parts {
                if c.is_empty() {
                    continue;
                }
                if l0.etd {
                    set_max_usable(&mut b0[r.clone()], &mut pp[r.clone()], c, bit);
                } else {
                    set_usable(&mut pp[r.clone()], c, bit);
                }
                if l0.relay && !same {
                    b1[r].copy_from_slice(c);
                }
            }
            if !l0.etd {
                b0.fill(NO_LINK);
            }
            if !l0.relay && !same {
                b1.fill(NO_LINK);
            }
            rest
        };
        for l in rest.iter() {
            let p = l.pair as usize;
            // The candidate's CSIs: the cached plan's before the pair's first
            // changed step (all of them if it did not change), then its own.
            let pf = (self.pfrom[p] as usize).clamp(first, nl);
            let parts = [
                (&self.pcsi[p][first..pf], 0..pf - first),
                (&self.n_pcsi[p][pf..nl], pf - first..nl - first),
            ];
            for (c, r) in parts {
                if c.is_empty() {
                    continue;
                }
                // A link that does not count leaves the max as it is (every
                // value is at least `NO_LINK`).
                let bit = 1u32 << l.partner;
                if l.etd {
                    fold_max_usable(&mut b0[r.clone()], &mut pp[r.clone()], c, bit);
                } else {
                    fold_usable(&mut pp[r.clone()], c, bit);
                }
                if l.relay && !same {
                    fold_max(&mut b1[r], c);
                }
            }
        }
    }

    /// [`IncrementalEvaluator::fold_links_of`] for an agent `j` that did not
    /// change and whose only changed link is the one to agent `a` (steps
    /// `first..nl`, within the pair's changed steps, whose candidate CSIs are
    /// in `n_pcsi`): the cached plan's best CSIs and partners with that link's
    /// new CSI. A max is updated as `max(old best, new CSI)`, exact unless the
    /// link held the max and fell; those steps are re-folded over all of `j`'s
    /// links. Needs [`IncrementalEvaluator::update_links`] (then the max of a
    /// set of CSIs has the same bits in any order).
    #[inline]
    fn update_links_of(&mut self, j: usize, a: usize, first: usize, nl: usize) {
        let l = self.links[j][a];
        let p = l.pair as usize;
        let (c_old, c_new) = (&self.pcsi[p][first..nl], &self.n_pcsi[p][first..nl]);
        let sc = &mut self.scratch;
        let same = self.same_groups & (1 << j) != 0;
        let bit = 1u32 << a;
        let (new_p, old_p) = (&mut sc.partners[j][first..nl], &self.partners[j][first..nl]);
        if same && l.etd {
            // One table, updated in one pass with the partners (the usual case).
            let (new, old) = (&mut sc.best[j][0][first..nl], &self.best[j][0][first..nl]);
            if update_max_usable(new, old, new_p, old_p, c_old, c_new, bit) > 0 {
                let pairs = &self.group_pairs[j][0][..self.n_group_pairs[j][0] as usize];
                refold_max(new, old, c_old, c_new, &self.pcsi, pairs, p, first);
            }
            return;
        }
        for (g, counts) in [(0, l.etd), (1, l.relay)] {
            if g == 1 && same {
                // One table for both groups (`groups`).
                break;
            }
            let (new, old) = (&mut sc.best[j][g][first..nl], &self.best[j][g][first..nl]);
            if !counts {
                new.copy_from_slice(old);
                continue;
            }
            if update_max(new, old, c_old, c_new) > 0 {
                let pairs = &self.group_pairs[j][g][..self.n_group_pairs[j][g] as usize];
                refold_max(new, old, c_old, c_new, &self.pcsi, pairs, p, first);
            }
        }
        update_usable(new_p, old_p, c_new, bit);
    }

    /// `C_i(s)` of the candidate from `vom_from` on, into the scratch (the
    /// full evaluation's terms; a term without a partner of its kind is 0, so
    /// a step without any partner gets `0 + 0`, the full evaluation's 0).
    /// An agent whose links differ in two runs (`split`, from
    /// [`IncrementalEvaluator::links_of_candidate`]) whose rewards agree
    /// again before the second gets the cached plan's between them, copied.
    // Agent indices address several per-agent tables at once.
    #[allow(clippy::needless_range_loop)]
    fn rewards_of_candidate(&mut self, m: &Mission, split: &[(u16, u16); MAX_AGENTS]) {
        let coop = &m.cooperation;
        let (w1, w2, role_based) = (coop.w1, coop.w2, coop.role_based);
        let factors = coop.reward.factors();
        // The partners that reset each VoM: any partner for the single VoM, the
        // explorers (relays) for the role-based VoM^ETD (VoM^R).
        let (etd_mask, relay_mask) = if role_based {
            (self.explorers, self.relays)
        } else {
            (u32::MAX, 0)
        };
        let masks = [etd_mask, relay_mask];
        let s0 = m.s0;
        for i in 0..self.n {
            let r = self.vom_from[i] as usize;
            let l = self.n_life[i] as usize;
            if r >= l {
                continue;
            }
            let lifetime = self.n_life[i].saturating_add(s0);
            // Exchanges before `r` are the cached plan's: the last of each kind.
            let last = self.last_exchanges(m, i, r, masks);
            // From `t` on the links are the cached plan's; the rewards are too
            // once the last exchanges agree (`sync_to`).
            let t = (self.vom_to[i] as usize).min(l);
            let sync = |r: usize, t: usize, last: [u16; 2]| {
                if t < l {
                    let sc = &self.scratch;
                    sync_to(
                        &sc.partners[i][r..t],
                        &self.partners[i][r..l],
                        masks,
                        last,
                        r,
                        s0,
                    )
                } else {
                    l
                }
            };
            // The runs of steps whose rewards are computed, each with the last
            // exchanges before it: two when the rewards agree again between
            // the runs of changed links (the second's last exchanges are then
            // the cached plan's), else one.
            let (e1, b2) = (split[i].0 as usize, split[i].1 as usize);
            let t1 = if e1 < b2 && b2 < t {
                sync(r, e1, last)
            } else {
                usize::MAX
            };
            let runs = if t1 <= b2 {
                let last2 = self.last_exchanges(m, i, b2, masks);
                let t2 = sync(b2, t, last2);
                let sc = &mut self.scratch;
                sc.reward_i[i][t1..b2].copy_from_slice(&self.reward_i[i][t1..b2]);
                self.vom_to[i] = t2 as u16;
                [(r, t1, last), (b2, t2, last2)]
            } else {
                let t = sync(r, t, last);
                self.vom_to[i] = t as u16;
                [(r, t, last), (t, t, last)]
            };
            let relay = self.groups(i) - 1;
            let sc = &mut self.scratch;
            // `VoM(delta)` below its plateau (1 from there on): the values of
            // `VomCurve::at`, one load each. The table of the cached plan's
            // lifetime is kept in `vom_tab` (built once), any other in its
            // spare of `vom_spare` (built when the spare holds another; each
            // with the plateau's 1.0 after its values), or with `small` built
            // in the scratch's spare table.
            // (A table is the lifetime's, whichever agent's slot holds it.)
            let cached = self.vom_key.get(i) == Some(&lifetime) && lifetime != NONE;
            let keep = self.n_life[i] == self.life[i] && lifetime != NONE;
            let other = match (
                cached || keep || lifetime == NONE,
                self.vom_key.get(..self.n),
            ) {
                (false, Some(keys)) => keys.iter().position(|&k| k == lifetime),
                _ => None,
            };
            // The lifetime's spare (none without spares: the mask of 0 - 1
            // finds no entry).
            let spare = lifetime as usize & VOM_SPARES.wrapping_sub(1);
            let spare_hit = lifetime != NONE && self.spare_key.get(spare) == Some(&lifetime);
            // (`vom_tab`'s and `vom_spare`'s tables end in the plateau's 1.0,
            // which fills them: `full`, their first `VOM_FULL` entries.)
            type Full<'t> = Option<&'t [f32; VOM_FULL]>;
            let (vt, full): (&[f32], Full) = if cached {
                let t = &self.vom_tab[i];
                (&t[..self.vom_len[i] as usize], full_table(t))
            } else if let Some(o) = other {
                let t = &self.vom_tab[o];
                (&t[..self.vom_len[o] as usize], full_table(t))
            } else if spare_hit {
                let t = &self.vom_spare[spare];
                (&t[..self.spare_len[spare] as usize], full_table(t))
            } else {
                let curve = m.vom.curve(lifetime);
                let slot = match self.vom_tab.get_mut(i) {
                    Some(t) if keep => padded_table(&curve, &m.vom, t),
                    _ => None,
                };
                let in_spare = match (slot, self.vom_spare.get_mut(spare)) {
                    (None, Some(t)) if lifetime != NONE => padded_table(&curve, &m.vom, t),
                    _ => None,
                };
                match (slot, in_spare) {
                    (Some(k), _) => {
                        self.vom_key[i] = lifetime;
                        self.vom_len[i] = k as u16;
                        (&self.vom_tab[i][..k], full_table(&self.vom_tab[i]))
                    }
                    (None, Some(k)) => {
                        self.spare_key[spare] = lifetime;
                        self.spare_len[spare] = k as u16;
                        let t = &self.vom_spare[spare];
                        (&t[..k], full_table(t))
                    }
                    (None, None) => (curve.table(&m.vom, &mut sc.tmp), None),
                }
            };
            for (r, t, last) in runs {
                if r >= t {
                    continue;
                }
                let steps = AgentSteps {
                    best_etd: &sc.best[i][0][r..t],
                    // (One table for both groups: `groups`.)
                    best_relay: &sc.best[i][relay][r..t],
                    partners: &sc.partners[i][r..t],
                    vom: vt,
                    full,
                    from: r as u16 + s0,
                    last,
                    masks,
                    role_based,
                    single: AgentSteps::single_term(
                        role_based,
                        self.same_groups & (1 << i) != 0,
                        [w1, w2],
                    ),
                    w: [w1, w2],
                };
                let out = &mut sc.reward_i[i][r..t];
                // The variant's factors fixed per loop (the same term, constants folded).
                let f = |vom, csi| RewardFactors { on: true, vom, csi };
                match (factors.on, factors.vom, factors.csi) {
                    (false, _, _) => steps.rewards(out, |_, _, _| 0.0),
                    (true, true, true) => steps.rewards(out, |w, v, c| f(true, true).term(w, v, c)),
                    (true, true, false) => {
                        steps.rewards(out, |w, v, c| f(true, false).term(w, v, c))
                    }
                    (true, false, true) => {
                        steps.rewards(out, |w, v, c| f(false, true).term(w, v, c))
                    }
                    (true, false, false) => {
                        steps.rewards(out, |w, v, c| f(false, false).term(w, v, c))
                    }
                }
            }
        }
    }

    /// The last exchange of each kind (ETD, relay: the partners of `masks`;
    /// mission steps, `s0` added) of agent `i` before step `r` in the cached
    /// plan (the mission's start values where there is none).
    fn last_exchanges(&self, m: &Mission, i: usize, r: usize, masks: [u32; 2]) -> [u16; 2] {
        let [etd_mask, relay_mask] = masks;
        let s0 = m.s0;
        let (mut last_etd, mut last_relay) = (m.start[i].last_etd, m.start[i].last_relay);
        if relay_mask == 0 {
            // One kind (the single VoM): the last step with such a partner.
            let p = &self.partners[i][..r];
            if let Some(s) = last_with(p, etd_mask) {
                last_etd = s as u16 + s0;
            }
            return [last_etd, last_relay];
        }
        let (mut etd_found, mut relay_found) = (false, false);
        for s in (0..r).rev() {
            let p = self.partners[i][s];
            if !etd_found && p & etd_mask != 0 {
                last_etd = s as u16 + s0;
                etd_found = true;
            }
            if !relay_found && p & relay_mask != 0 {
                last_relay = s as u16 + s0;
                relay_found = true;
            }
            if etd_found && relay_found {
                break;
            }
        }
        [last_etd, last_relay]
    }

    /// The global-rendezvous penalty of the candidate (as the full evaluation computes it).
    fn penalty(&self, m: &Mission) -> (f32, u16) {
        let (mut penalty, mut missed_steps) = (0.0f32, 0u16);
        if m.rendezvous.is_empty() {
            return (penalty, missed_steps);
        }
        let w = m.grid.width().max(1);
        let csi_table = &m.csi[..];
        let last_csi = csi_table.len() - 1;
        let lambda = m.miss_penalty * 0.1;
        for &s in m.rendezvous.iter() {
            let s = s as usize;
            if s >= self.n_max {
                break;
            }
            let mut missed = false;
            let mut shortfall = 0.0f32;
            for p in m.pairs.iter() {
                let (i, j) = (
                    (p.i as usize).min(MAX_AGENTS - 1),
                    (p.j as usize).min(MAX_AGENTS - 1),
                );
                if p.flags & PAIR_UAVS == 0 || s >= self.n_life[i].min(self.n_life[j]) as usize {
                    continue;
                }
                let dyw = self.ys[i][s].abs_diff(self.ys[j][s]);
                let dx = self.xs[i][s].abs_diff(self.xs[j][s]);
                let csi =
                    csi_table[(p.level_offset as usize + dyw as usize + dx as usize).min(last_csi)];
                if csi < 0.0 {
                    missed = true;
                    let dy = dyw / w;
                    let margin = m
                        .link
                        .margin(m.offset_distance_m(dx, dy, m.level_diff(i, j)));
                    if margin < 0.0 {
                        shortfall -= margin;
                    }
                }
            }
            if missed {
                missed_steps += 1;
                penalty += m.miss_penalty + lambda * shortfall;
            }
        }
        (penalty, missed_steps)
    }
}

// The element-wise steps of the folds (with `super::fold_max`), over slices
// passed as arguments (so the compiler knows they do not overlap and
// vectorises them).

/// `partners[s] |= bit` where the link `c[s]` is usable.
#[inline]
fn fold_usable(partners: &mut [u32], c: &[f32], bit: u32) {
    for (p, &c) in partners.iter_mut().zip(c) {
        *p |= if c >= 0.0 { bit } else { 0 };
    }
}

/// `partners[s] = bit` where the link `c[s]` is usable, else 0: [`fold_usable`] of zeros.
#[inline]
fn set_usable(partners: &mut [u32], c: &[f32], bit: u32) {
    for (p, &c) in partners.iter_mut().zip(c) {
        *p = if c >= 0.0 { bit } else { 0 };
    }
}

/// `b = c` and [`set_usable`] in one pass: [`fold_max_usable`] of
/// `NO_LINK` and zeros (a CSI is never below `NO_LINK` nor NaN).
// One index over three slices cut to one length (no bound checks in the loop).
#[allow(clippy::needless_range_loop)]
#[inline]
fn set_max_usable(b: &mut [f32], partners: &mut [u32], c: &[f32], bit: u32) {
    let n = b.len();
    let (partners, c) = (&mut partners[..n], &c[..n]);
    for d in 0..n {
        b[d] = c[d];
        partners[d] = if c[d] >= 0.0 { bit } else { 0 };
    }
}

/// [`set_max_usable`] with the CSIs `c0` of partner `bits.0`, then
/// [`fold_max_usable`] with `c1` of partner `bits.1`, in one pass.
// One index over four slices cut to one length (no bound checks in the loop).
#[allow(clippy::needless_range_loop)]
#[inline]
fn set_max2_usable(b: &mut [f32], partners: &mut [u32], c0: &[f32], c1: &[f32], bits: (u32, u32)) {
    let n = b.len();
    let (partners, c0, c1) = (&mut partners[..n], &c0[..n], &c1[..n]);
    for d in 0..n {
        b[d] = fmax(c0[d], c1[d]);
        let p0 = if c0[d] >= 0.0 { bits.0 } else { 0 };
        partners[d] = p0 | if c1[d] >= 0.0 { bits.1 } else { 0 };
    }
}

/// [`fold_max`] of `b` and [`fold_usable`] of `partners` with the same
/// link's CSIs `c`, in one pass.
// One index over three slices cut to one length (no bound checks in the loop).
#[allow(clippy::needless_range_loop)]
#[inline]
fn fold_max_usable(b: &mut [f32], partners: &mut [u32], c: &[f32], bit: u32) {
    let n = b.len();
    let (partners, c) = (&mut partners[..n], &c[..n]);
    for d in 0..n {
        b[d] = fmax(b[d], c[d]);
        partners[d] |= if c[d] >= 0.0 { bit } else { 0 };
    }
}

/// `new[s] = max(old[s], c_new[s])`: the best CSI `old` of a fold in which
/// one link's CSI went from `c_old` to `c_new`, exact at every step except
/// where that link held the max and fell (`c_old == old > c_new`), whose
/// number it returns (those steps need a re-fold).
#[inline]
fn update_max(new: &mut [f32], old: &[f32], c_old: &[f32], c_new: &[f32]) -> usize {
    let mut refold = 0u32;
    for (((b, &ob), &oc), &nc) in new.iter_mut().zip(old).zip(c_old).zip(c_new) {
        *b = fmax(ob, nc);
        refold += (oc == ob) as u32 & (nc < ob) as u32;
    }
    refold as usize
}

/// [`update_max`] and [`update_usable`] in one pass, for a link of partner
/// `bit` that counts for the best CSI `new_b` (the number of steps to re-fold).
#[inline]
fn update_max_usable(
    new_b: &mut [f32],
    old_b: &[f32],
    new_p: &mut [u32],
    old_p: &[u32],
    c_old: &[f32],
    c_new: &[f32],
    bit: u32,
) -> usize {
    let n = new_b.len();
    let (old_b, new_p, old_p, c_old, c_new) = (
        &old_b[..n],
        &mut new_p[..n],
        &old_p[..n],
        &c_old[..n],
        &c_new[..n],
    );
    let mut refold = 0u32;
    for d in 0..n {
        let (ob, oc, nc) = (old_b[d], c_old[d], c_new[d]);
        new_b[d] = fmax(ob, nc);
        refold += (oc == ob) as u32 & (nc < ob) as u32;
        new_p[d] = (old_p[d] & !bit) | if nc >= 0.0 { bit } else { 0 };
    }
    refold as usize
}

/// The steps [`update_max`] left to re-fold (where the changed link held the
/// max `old` and fell), re-folded over `pairs`, the links that count for the
/// max, in the mission's pair order (`pcsi`: the candidate's CSIs, except
/// those of the changed pair `changed`, `c_new`; the slices start at step
/// `first`).
#[allow(clippy::too_many_arguments)]
#[inline]
fn refold_max(
    new: &mut [f32],
    old: &[f32],
    c_old: &[f32],
    c_new: &[f32],
    pcsi: &[[f32; CACHE_STEPS]; MAX_PAIRS],
    pairs: &[u8],
    changed: usize,
    first: usize,
) {
    let steps = new.iter_mut().zip(old).zip(c_old.iter().zip(c_new));
    for (d, ((b, &ob), (&oc, &nc))) in steps.enumerate() {
        if oc == ob && nc < ob {
            let s = first + d;
            let mut m = NO_LINK;
            for &k in pairs.iter() {
                let k = k as usize;
                m = fmax(m, if k == changed { nc } else { pcsi[k][s] });
            }
            *b = m;
        }
    }
}

/// `new[s]` = `old[s]` with partner `bit` usable where its link's CSI `c[s]` is.
#[inline]
fn update_usable(new: &mut [u32], old: &[u32], c: &[f32], bit: u32) {
    for ((p, &o), &c) in new.iter_mut().zip(old).zip(c) {
        *p = (o & !bit) | if c >= 0.0 { bit } else { 0 };
    }
}

/// Whether the CSIs that `m`'s pairs read hold no `-0.0` (then CSIs of equal
/// value have equal bits: `NO_LINK` and every CSI are never NaN).
fn no_negative_zero(m: &Mission) -> bool {
    let cells = m.grid.len();
    let used = m
        .pairs
        .iter()
        .map(|p| p.level_offset as usize + cells)
        .max()
        .unwrap_or(0)
        .min(m.csi.len());
    !m.csi[..used]
        .iter()
        .any(|c| c.to_bits() == (-0.0f32).to_bits())
}

/// `|ya - yb| + |xa - xb|`: the cell offset of two agents at `x` and
/// `y * width` (below `MAX_CELLS`).
#[inline(always)]
fn cell_offset(xa: u16, xb: u16, ya: u16, yb: u16) -> u16 {
    ya.abs_diff(yb) + xa.abs_diff(xb)
}

/// `offs[s]` = the [`cell_offset`] of a pair of agents at step `s`.
#[inline]
fn cell_offsets(offs: &mut [u16], xa: &[u16], xb: &[u16], ya: &[u16], yb: &[u16]) {
    let steps = offs
        .iter_mut()
        .zip(xa.iter().zip(xb))
        .zip(ya.iter().zip(yb));
    for ((o, (&xa, &xb)), (&ya, &yb)) in steps {
        *o = cell_offset(xa, xb, ya, yb);
    }
}

/// The rows `row(e)` of the first `N` explorers `e` of `list` (in order),
/// for [`run_gains`]: an array of their indices mapped (inlined;
/// `core::array::from_fn` of the indices was a call).
#[inline(always)]
fn explorer_rows<'c, const N: usize>(
    list: &[u8; MAX_AGENTS],
    row: impl Fn(u8) -> &'c [Cell],
) -> [&'c [Cell]; N] {
    let ids: [u8; N] = list
        .get(..N)
        .and_then(|l| l.try_into().ok())
        .unwrap_or([0; N]);
    ids.map(row)
}

/// The gains of a run of steps in which every explorer is in the mission:
/// `rows[k]` the cells of the `k`-th explorer at those steps (in agent
/// order), each visit counted into `visits`, each step's gains summed in
/// explorer order (from 0.0) into `gain` (each visit's gain [`visit_gain`]
/// with the table `pow`). A function of its own: its loop keeps its
/// pointers in registers.
#[inline(never)]
fn run_gains<const N: usize>(
    m: &Mission,
    pow: &[f32; GAIN_ENTRIES],
    rows: [&[Cell]; N],
    visits: &mut [u16; MAX_CELLS],
    gain: &mut [f32],
) {
    let n = gain.len();
    let rows = rows.map(|r| &r[..n]);
    // One index over the rows and `gain`, all cut to `n` (no bound checks).
    for s in 0..n {
        let mut poc_gain = 0.0f32;
        for r in rows.iter() {
            let c = cell_index(r[s]);
            let k = visits[c];
            poc_gain += visit_gain(m, pow, k, m.poc[c]);
            // (Counts stay below `MAX_VISITS`: no wrap.)
            visits[c] = k.wrapping_add(1);
        }
        gain[s] = poc_gain;
    }
}

/// The gain of a visit to a cell of prior `poc` already visited `k` times,
/// `k` below [`MAX_VISITS`] (a count of one plan's visits before this one):
/// [`crate::detection::Sensor::gain`] of `m`'s sensor, bit for bit, read from
/// `pow` ([`IncrementalEvaluator::gain_pow`], `pod * (1 - pod)^k`) where it
/// has entries.
#[inline(always)]
fn visit_gain(m: &Mission, pow: &[f32; GAIN_ENTRIES], k: u16, poc: f32) -> f32 {
    if GAIN_SMALL {
        m.sensor.gain(k, poc)
    } else {
        pow[k as usize & (MAX_VISITS - 1)] * poc
    }
}

/// Writes `curve`'s table ([`crate::vom::VomCurve::table`]: `VoM(delta)`
/// below the plateau) into `out` followed by the plateau's 1.0, at least
/// once and up to [`VOM_FULL`] entries in all (so those are `VoM(delta)`
/// of every `delta` below it), and returns the table's length with one
/// 1.0 (`None`: `out` has no room for them, as with `small`).
fn padded_table(
    curve: &crate::vom::VomCurve,
    vom: &crate::vom::Vom,
    out: &mut [f32],
) -> Option<usize> {
    let t = out
        .get_mut(..MAX_STEPS + 1)
        .and_then(|t| <&mut [f32; MAX_STEPS + 1]>::try_from(t).ok())?;
    let k = curve.table(vom, t).len();
    let end = (k + 1).max(VOM_FULL);
    out.get_mut(k..end)?.fill(1.0);
    Some(k + 1)
}

/// The first [`VOM_FULL`] entries of a table of `vom_tab` or
/// `vom_spare` ([`padded_table`]'s: `VoM(delta)` of every `delta` below
/// [`VOM_FULL`]); `None` where tables have fewer entries (none).
#[inline(always)]
fn full_table(t: &[f32; VOM_ENTRIES]) -> Option<&[f32; VOM_FULL]> {
    t.get(..VOM_FULL).and_then(|t| t.try_into().ok())
}

/// `cells[s] = xs[s] + ys[s]`: the cells at `x` and `y * width`.
#[inline]
fn add_cells(cells: &mut [Cell], xs: &[u16], ys: &[u16]) {
    for ((c, &x), &y) in cells.iter_mut().zip(xs).zip(ys) {
        *c = x + y;
    }
}

/// `E` and `J` from `e` and `j` summed in step order over a run of steps
/// (`discount`, `gain` and `reward` of each; without `reward`, no
/// cooperation reward: `J` sums what `E` does), each step's sums into
/// `out`; returns the sums after the last step.
// One index over five slices cut to one length (no bound checks in the loop).
#[allow(clippy::needless_range_loop)]
#[inline]
fn sum_steps(
    mut e: f32,
    mut j: f32,
    discount: &[f32],
    gain: &[f32],
    reward: Option<&[f32]>,
    out: (&mut [f32], &mut [f32]),
) -> (f32, f32) {
    let (e_out, j_out) = out;
    let n = gain.len();
    let (discount, e_out, j_out) = (&discount[..n], &mut e_out[..n], &mut j_out[..n]);
    match reward {
        Some(reward) => {
            let reward = &reward[..n];
            // Four steps at a time: their products first (independent of
            // the sums: one vector), then the sums in step order.
            let four = n - n % 4;
            let quads = discount[..four]
                .chunks_exact(4)
                .zip(gain[..four].chunks_exact(4))
                .zip(reward[..four].chunks_exact(4))
                .zip(
                    e_out[..four]
                        .chunks_exact_mut(4)
                        .zip(j_out[..four].chunks_exact_mut(4)),
                );
            for (((d, g), r), (eo, jo)) in quads {
                let dp = [d[0] * g[0], d[1] * g[1], d[2] * g[2], d[3] * g[3]];
                let w = [
                    dp[0] * (1.0 + r[0]),
                    dp[1] * (1.0 + r[1]),
                    dp[2] * (1.0 + r[2]),
                    dp[3] * (1.0 + r[3]),
                ];
                for k in 0..4 {
                    e += dp[k];
                    j += w[k];
                    eo[k] = e;
                    jo[k] = j;
                }
            }
            for s in four..n {
                let dp = discount[s] * gain[s];
                e += dp;
                j += dp * (1.0 + reward[s]);
                e_out[s] = e;
                j_out[s] = j;
            }
        }
        None => {
            for s in 0..n {
                let dp = discount[s] * gain[s];
                e += dp;
                j += dp;
                e_out[s] = e;
                j_out[s] = j;
            }
        }
    }
    (e, j)
}

/// `acc[s] += c[s]` at each step.
#[inline]
fn fold_add(acc: &mut [f32], c: &[f32]) {
    for (t, &c) in acc.iter_mut().zip(c) {
        *t += c;
    }
}

/// One agent's links over a run of steps of a candidate, for its rewards.
struct AgentSteps<'a> {
    /// Best CSI to an explorer / a relay at each step ([`NO_LINK`]: none).
    best_etd: &'a [f32],
    best_relay: &'a [f32],
    /// Usable partners at each step.
    partners: &'a [u32],
    /// `VoM(delta)` for `delta = 0..vom.len()`, 1 from there on.
    vom: &'a [f32],
    /// The table `vom` starts, filled with the plateau's 1.0 to
    /// [`VOM_FULL`] entries ([`padded_table`]; `None`: `vom` alone).
    full: Option<&'a [f32; VOM_FULL]>,
    /// The mission step of the first entry.
    from: u16,
    /// The last exchange of each kind (ETD, relay) before `from`.
    last: [u16; 2],
    /// The partners whose exchange resets each kind's VoM.
    masks: [u32; 2],
    role_based: bool,
    /// The relay term adds nothing to the explorer term's bits
    /// ([`AgentSteps::single_term`]): only `te` is computed.
    single: bool,
    /// `w1`, `w2`.
    w: [f32; 2],
}

impl AgentSteps<'_> {
    /// `C_i(s)` at each step into `out`: `term(w, VoM, CSI)` of each kind with
    /// a partner of that kind, summed (0 + 0 without any), as the full evaluation.
    // Not inlined: a loop of its own (inlined into `propose`, measured 4 % more
    // instructions per candidate there).
    #[inline(never)]
    fn rewards(&self, out: &mut [f32], term: impl Fn(f32, f32, f32) -> f32) {
        // The steps since each last exchange (at most one more per step)
        // stay below the full table's entries over the run: read from it at
        // their low byte (`FULL`), counted in usize.
        let n = out.len();
        let fits = self
            .last
            .iter()
            .all(|&l| self.from.wrapping_sub(l) as usize + n < VOM_FULL);
        match self.full {
            Some(full) if fits => self.rewards_of::<true>(full, out, term),
            _ => self.rewards_of::<false>(&[1.0; VOM_FULL], out, term),
        }
    }

    /// [`AgentSteps::rewards`] with the steps since each exchange below
    /// [`VOM_FULL`] and `full`, the whole table (`FULL`), or with `vom`
    /// alone (`full` unread).
    #[inline(always)]
    fn rewards_of<const FULL: bool>(
        &self,
        full: &[f32; VOM_FULL],
        out: &mut [f32],
        term: impl Fn(f32, f32, f32) -> f32,
    ) {
        if self.role_based {
            self.rewards_in::<true, false, false, FULL>(full, out, term);
        } else if self.single && self.w[0] == 1.0 {
            // `1.0 * x == x` for every `x` (never NaN): the weight's product folds away.
            self.rewards_in::<false, true, true, FULL>(full, out, term);
        } else if self.single {
            self.rewards_in::<false, true, false, FULL>(full, out, term);
        } else {
            self.rewards_in::<false, false, false, FULL>(full, out, term);
        }
    }

    /// Whether an agent's relay term `tr` leaves its explorer term `te`
    /// unchanged bit for bit, `te + tr == te`, at every step: without roles
    /// (one VoM for both terms), with the same best CSI for both groups
    /// (`same_group`), `w2 = +0.0` and `w1` without a sign bit. Then
    /// `te = w1 * x` and `tr = +0.0 * x` for the same `x = VoM * CSI` (or
    /// both 0.0 without a link): a nonzero `te` absorbs the zero, and a zero
    /// `te` has the sign of `x`, as `tr` does, so the sum is that zero.
    fn single_term(role_based: bool, same_group: bool, w: [f32; 2]) -> bool {
        !role_based && same_group && w[1].to_bits() == 0 && !w[0].is_sign_negative()
    }

    /// [`AgentSteps::rewards`] with `role_based` fixed (`ROLE`; without
    /// roles, one VoM, reset by any exchange, serves both terms) and, with
    /// `SINGLE` ([`AgentSteps::single_term`]), the explorer term alone, with
    /// `UNIT` its weight `w1 = 1.0`; with `FULL` the steps since each
    /// exchange below [`VOM_FULL`], the VoM read from `full` at their low
    /// byte (the same values as `vom`'s, 1.0 after them).
    #[inline(always)]
    fn rewards_in<const ROLE: bool, const SINGLE: bool, const UNIT: bool, const FULL: bool>(
        &self,
        full: &[f32; VOM_FULL],
        out: &mut [f32],
        term: impl Fn(f32, f32, f32) -> f32,
    ) {
        let vom = self.vom;
        let vom_at = |delta: usize| {
            if FULL {
                // (`full` has 256 entries where it is read: no check.)
                full.get(usize::from(delta as u8)).copied().unwrap_or(1.0)
            } else {
                vom.get(delta).copied().unwrap_or(1.0)
            }
        };
        // One step more (in u16 as the steps are; with `FULL` the run's
        // counts stay below `VOM_FULL`, [`AgentSteps::rewards`]: in usize).
        let next = |delta: usize| {
            if FULL {
                delta + 1
            } else {
                (delta as u16).wrapping_add(1) as usize
            }
        };
        let [last_etd, last_relay] = self.last;
        let [etd_mask, relay_mask] = self.masks;
        let [w1, w2] = self.w;
        let w1 = if UNIT { 1.0 } else { w1 };
        // Steps since the last exchange of each kind (`now - last`, in u16 as
        // the steps are): 1 after a step with an exchange, else one more.
        let mut delta_etd = self.from.wrapping_sub(last_etd) as usize;
        let mut delta_relay = self.from.wrapping_sub(last_relay) as usize;
        let n = out.len();
        let (best_etd, best_relay, partners) = (
            &self.best_etd[..n],
            &self.best_relay[..n],
            &self.partners[..n],
        );
        // One step: its reward, then the steps since each exchange.
        let mut step = |ce: f32, cr: f32, p: u32| -> f32 {
            let vom_etd = vom_at(delta_etd);
            let vom_relay = if ROLE { vom_at(delta_relay) } else { vom_etd };
            // Each term computed, then kept where there is a link (a select,
            // not a branch: the four steps' products are one vector).
            let te = term(w1, vom_etd, ce);
            let te = if ce > NO_LINK { te } else { 0.0 };
            let c = if SINGLE {
                te
            } else {
                let tr = term(w2, vom_relay, cr);
                let tr = if cr > NO_LINK { tr } else { 0.0 };
                te + tr
            };
            delta_etd = if p & etd_mask != 0 {
                1
            } else {
                next(delta_etd)
            };
            if ROLE {
                delta_relay = if p & relay_mask != 0 {
                    1
                } else {
                    next(delta_relay)
                };
            }
            c
        };
        // Four steps at a time (one loop's counting for them), then the rest.
        let four = n - n % 4;
        let (quads, rest) = out.split_at_mut(four);
        let steps = best_etd[..four]
            .chunks_exact(4)
            .zip(best_relay[..four].chunks_exact(4))
            .zip(partners[..four].chunks_exact(4));
        for (o, ((ce, cr), p)) in quads.chunks_exact_mut(4).zip(steps) {
            o[0] = step(ce[0], cr[0], p[0]);
            o[1] = step(ce[1], cr[1], p[1]);
            o[2] = step(ce[2], cr[2], p[2]);
            o[3] = step(ce[3], cr[3], p[3]);
        }
        let steps = best_etd[four..]
            .iter()
            .zip(&best_relay[four..])
            .zip(&partners[four..]);
        for (o, ((&ce, &cr), &p)) in rest.iter_mut().zip(steps) {
            *o = step(ce, cr, p);
        }
    }
}

/// Where an agent's rewards from step `r` on (whose links differ from the
/// cached plan's at steps `r..t` only, `t` = `r + cand.len()`) become the
/// cached plan's again: `C_i(s)` reads the step's links and the last
/// exchange of each kind before it (`masks`: the partners whose exchange
/// resets the ETD and the relay VoM; a kind of mask 0 does not count), so
/// from `t` on it is the cached plan's once both plans' last exchanges of
/// each kind agree: at `t` if they do there, else after the first
/// exchange of that kind from `t` on (the same in both plans). `cand` and
/// `cached` are the two plans' usable partners from step `r` (`cached`
/// through the end of the life), `before` the last exchanges (mission
/// steps, `s0` added) before `r`, the same in both. Returns a step of
/// `t..=r + cached.len()`.
fn sync_to(
    cand: &[u32],
    cached: &[u32],
    masks: [u32; 2],
    before: [u16; 2],
    r: usize,
    s0: u16,
) -> usize {
    let t = cand.len();
    let l = cached.len();
    let mut to = t;
    for k in 0..2 {
        let (mask, before) = (masks[k], before[k]);
        if mask == 0 {
            continue;
        }
        let agree = if t <= l {
            // One search of both: the last exchanges agree iff at the last
            // step with one in either plan both have one (or neither has any).
            let cached = &cached[..t];
            match last_with_either(cand, cached, mask) {
                Some(d) => (cand[d] & mask != 0) == (cached[d] & mask != 0),
                None => true,
            }
        } else {
            let last = |p: &[u32]| last_with(p, mask).map_or(before, |d| (r + d) as u16 + s0);
            last(cand) == last(&cached[..t.min(l)])
        };
        if !agree {
            // Past the next exchange of this kind, or the end of the life.
            let e = cached[t.min(l)..]
                .iter()
                .position(|&p| p & mask != 0)
                .map_or(l, |d| t + d + 1);
            to = to.max(e);
        }
    }
    r + to
}

/// The last index of `p` whose value has a bit of `mask` (as `rposition`),
/// searched eight values at a time (most steps have no exchange).
#[inline]
fn last_with(p: &[u32], mask: u32) -> Option<usize> {
    let (head, rest) = p.split_at(p.len() - p.len() % 8);
    if let Some(d) = rest.iter().rposition(|&x| x & mask != 0) {
        return Some(head.len() + d);
    }
    for (k, c) in head.chunks_exact(8).enumerate().rev() {
        if c.iter().fold(0, |a, &x| a | x) & mask != 0 {
            return c.iter().rposition(|&x| x & mask != 0).map(|d| k * 8 + d);
        }
    }
    None
}

/// The last index of `a` and `b` (of one length; the shorter's) at which
/// either has a bit of `mask`, searched eight values at a time
/// ([`last_with`] of `a[d] | b[d]`; one pass over both, not two).
#[inline]
fn last_with_either(a: &[u32], b: &[u32], mask: u32) -> Option<usize> {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let head = n - n % 8;
    if let Some(d) = (head..n).rev().find(|&d| (a[d] | b[d]) & mask != 0) {
        return Some(d);
    }
    let chunks = a[..head].chunks_exact(8).zip(b[..head].chunks_exact(8));
    for (k, (ca, cb)) in chunks.enumerate().rev() {
        let any = ca.iter().zip(cb).fold(0, |acc, (&x, &y)| acc | x | y);
        if any & mask != 0 {
            return (0..8)
                .rev()
                .find(|&j| (ca[j] | cb[j]) & mask != 0)
                .map(|j| k * 8 + j);
        }
    }
    None
}

/// Calls `f` with the table index of the cell of every explorer's visit of
/// steps `from..to` (explorers living `lives`, at `cells`; at step 0 only
/// those of `explorers_at_0`), explorers in order.
#[inline(always)]
fn for_visits(
    cells: &[[Cell; CACHE_STEPS]; MAX_AGENTS],
    explorers: u32,
    explorers_at_0: u32,
    (from, to): (usize, usize),
    lives: &[u16; MAX_AGENTS],
    mut f: impl FnMut(usize),
) {
    let mut bits = explorers;
    while bits != 0 {
        let i = bits.trailing_zeros() as usize;
        bits &= bits - 1;
        let lo = from.max(usize::from(explorers_at_0 & (1 << i) == 0));
        let hi = to.min(lives[i] as usize);
        for &c in cells[i][lo.min(hi)..hi].iter() {
            f(cell_index(c));
        }
    }
}

/// Counts the visits of steps `..to` (explorers living `lives`, at `cells`;
/// at step 0 only those of `explorers_at_0`) into `visits`: from a table of
/// zeros, the visits [`unvisit`] leaves of a whole plan's from `to` on.
fn visit_before(
    visits: &mut [u16; MAX_CELLS],
    cells: &[[Cell; CACHE_STEPS]; MAX_AGENTS],
    explorers: u32,
    explorers_at_0: u32,
    to: usize,
    lives: &[u16; MAX_AGENTS],
) {
    // (Counts stay below `MAX_VISITS`: no wrap.)
    for_visits(cells, explorers, explorers_at_0, (0, to), lives, |c| {
        visits[c] = visits[c].wrapping_add(1)
    });
}

/// The first and the last index in `a`, and the first and the last in `b`,
/// at which `differs` holds (`None`: nowhere in that range), both ranges
/// within `0..len` (the length of the slices `differs` reads: said, so the
/// compiler drops their bound checks).
#[inline(always)]
fn diff_runs(
    differs: impl Fn(usize) -> bool,
    len: usize,
    a: core::ops::Range<usize>,
    b: core::ops::Range<usize>,
) -> [Option<usize>; 4] {
    let (a, b) = (a.start..a.end.min(len), b.start..b.end.min(len));
    let fa = a.clone().find(|&d| differs(d));
    let la = fa.and_then(|d0| (d0..a.end).rev().find(|&d| differs(d)));
    let fb = b.clone().find(|&d| differs(d));
    let lb = fb.and_then(|d0| (d0..b.end).rev().find(|&d| differs(d)));
    [fa, la, fb, lb]
}

/// [`diff_runs`] of the steps where an agent's one best-CSI table `n0`
/// differs from `o0` (bit for bit) or its partners `np` from `op`: each
/// search over the slices zipped (no bound checks), a step's test one
/// compare of the two differences' bits.
#[inline(always)]
fn diff_runs_one(
    n0: &[f32],
    o0: &[f32],
    np: &[u32],
    op: &[u32],
    a: core::ops::Range<usize>,
    b: core::ops::Range<usize>,
) -> [Option<usize>; 4] {
    let len = n0.len().min(o0.len()).min(np.len()).min(op.len());
    let find = |r: core::ops::Range<usize>, back: bool| {
        let r = r.start.min(len)..r.end.min(len);
        let (n0, o0) = (&n0[r.clone()], &o0[r.clone()]);
        let (np, op) = (&np[r.clone()], &op[r.clone()]);
        let mut steps = n0
            .iter()
            .zip(o0)
            .zip(np.iter().zip(op))
            .map(|((n, o), (p, q))| (n.to_bits() ^ o.to_bits()) | (p ^ q) != 0);
        let d = if back {
            steps.rposition(|x| x)
        } else {
            steps.position(|x| x)
        };
        d.map(|d| r.start + d)
    };
    let fa = find(a.clone(), false);
    let la = fa.and_then(|d0| find(d0..a.end, true));
    let fb = find(b.clone(), false);
    let lb = fb.and_then(|d0| find(d0..b.end, true));
    [fa, la, fb, lb]
}

/// Takes the visits of steps `from..` (explorers living `lives`, at `cells`) out of `visits`.
fn unvisit(
    visits: &mut [u16; MAX_CELLS],
    cells: &[[Cell; CACHE_STEPS]; MAX_AGENTS],
    explorers: u32,
    explorers_at_0: u32,
    from: usize,
    lives: &[u16; MAX_AGENTS],
) {
    // A cell of the plan is counted in `visits`: no wrap.
    for_visits(
        cells,
        explorers,
        explorers_at_0,
        (from, usize::MAX),
        lives,
        |c| visits[c] = visits[c].wrapping_sub(1),
    );
}
