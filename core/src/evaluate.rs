//! Exact evaluation of a plan: the objective `J` and every metric of SPEC
//! section 13, with the per-step series (SPEC sections 5, 7, 9 and 13).
//!
//! One step loop (`run`) computes detection gains, links, VoM, CSI and the
//! cooperation reward; the fast objective ([`Evaluator::objective`]) and the
//! full metrics ([`metrics`]) both drive it, the latter with an observer that
//! also merges knowledge. `J` never needs the knowledge tables.

use crate::capacity::{MAX_AGENTS, MAX_CELLS, MAX_STEPS};
use crate::error::Result;
use crate::grid::Cell;
use crate::mission::{AgentKind, Mission, Pair};
use crate::mission::{PAIR_I_EXPLORER, PAIR_I_RELAY, PAIR_J_EXPLORER, PAIR_J_RELAY, PAIR_UAVS};
use crate::path::Plan;
use crate::vom::Vom;
use heapless::Vec;

mod incremental;
use crate::knowledge::Knowledge;
pub use incremental::{IncrementalEvaluator, PlanChange, INCREMENTAL_FROM_AGENTS};

const _: () = assert!(MAX_AGENTS <= 32, "partner sets are u32 bit masks");

/// Cell indices of the per-cell tables are taken modulo [`MAX_CELLS`], a
/// power of two (one `and` instead of a clamp): the cells of a valid plan
/// are below it, so the mask changes nothing there.
pub(crate) const CELL_MASK: usize = MAX_CELLS - 1;
const _: () = assert!(MAX_CELLS.is_power_of_two(), "cells are masked");

/// Whether a plan's evaluation is kept ([`PlanPrefix`]) so that a
/// candidate that changes it from some step on is evaluated from about that
/// step ([`Resume`]): on bare-metal targets, which evaluate every candidate
/// in full, and on hosts with the default capacities (for small teams, which
/// evaluate in full there too). Not with `small` on a host, whose C planner
/// has no room under its 64 KiB bound.
pub(crate) const RESUME: bool = cfg!(target_os = "none") || !cfg!(feature = "small");
/// Entries of [`Evaluator::ran`] and [`IncrementalEvaluator`]'s
/// [`PlanPrefix`]: one with [`RESUME`], else none (the memory of a host's
/// `small` planner unchanged).
pub(crate) const RESUME_ENTRIES: usize = RESUME as usize;

/// What [`run`] tells of its last evaluation for [`PlanPrefix::keep`].
#[derive(Clone, Copy)]
struct LastRun {
    /// The first step evaluated, and the plan's `max_path_len`.
    from: u16,
    len: u16,
    /// Whether the mission has cooperation rewards (1) or not (0).
    reward: u32,
    /// Each agent's lifetime less `from` (its steps evaluated).
    life: [u16; MAX_AGENTS],
    /// The tables of [`Evaluator::best`] whose usable CSIs reset each
    /// agent's `s_i`: of `VoM^ETD` (the one VoM without the role-based
    /// loop) and of `VoM^R`, plus one; 0 for a sequence the evaluation did
    /// not read. (All zeros at first, and no padding, so that a new
    /// evaluator is written in place: with padding the Cortex-M4 build made
    /// it on the stack, 18 KB.)
    resets: [[u8; 2]; MAX_AGENTS],
}

/// Where [`run`] starts a plan's evaluation: at step `from` (of the
/// mission, whose first step is 0), with what the steps before it leave.
/// A candidate whose agents have the same lifetimes as the plan evaluated
/// before and the same cells before `from` has every per-step value before
/// `from` the same (gains, links, VoM, rewards), so the evaluation from there
/// gives the full evaluation's bits: the sums continue from the same partial
/// sums, in step order.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Resume {
    /// The first step evaluated.
    pub from: usize,
    /// `E` and `J` summed over the steps before `from` (in step order).
    pub e: f32,
    pub j: f32,
    /// Each agent's last exchange (absolute steps) before `from`, for
    /// `VoM^ETD` (or the one VoM without the role-based loop) and `VoM^R`.
    pub last_etd: [u16; MAX_AGENTS],
    pub last_relay: [u16; MAX_AGENTS],
}

impl Resume {
    /// The mission's start: step 0, nothing summed, the agents' last
    /// exchanges as the mission gives them (which [`run`] reads there).
    pub(crate) const START: Resume = Resume {
        from: 0,
        e: 0.0,
        j: 0.0,
        last_etd: [0; MAX_AGENTS],
        last_relay: [0; MAX_AGENTS],
    };
}

/// Words of a bit set of steps ([`PlanPrefix`]).
const STEP_WORDS: usize = MAX_STEPS.div_ceil(32);

/// What a plan's evaluation leaves for evaluating a candidate from its
/// first changed step ([`Resume`]): `E` and `J` summed (in step order)
/// over the steps before each step, each agent's exchanges as a bit set of
/// steps for each of its two `s_i` sequences, and the agents' lifetimes
/// (912 B with the `small` capacities; none is kept without [`RESUME`]).
#[derive(Clone)]
pub(crate) struct PlanPrefix {
    /// A plan's evaluation is kept.
    kept: bool,
    life: [u16; MAX_AGENTS],
    len: u16,
    /// `e[s]`, `j[s]`: the sums over the steps before step `s`.
    e: [f32; MAX_STEPS + 1],
    j: [f32; MAX_STEPS + 1],
    exchanges: [[[u32; STEP_WORDS]; 2]; MAX_AGENTS],
}

impl PlanPrefix {
    /// Nothing kept.
    pub(crate) const NONE: PlanPrefix = PlanPrefix {
        kept: false,
        life: [0; MAX_AGENTS],
        len: 0,
        e: [0.0; MAX_STEPS + 1],
        j: [0.0; MAX_STEPS + 1],
        exchanges: [[[0; STEP_WORDS]; 2]; MAX_AGENTS],
    };

    /// Forgets the plan (the next evaluation is a full one).
    pub(crate) fn clear(&mut self) {
        self.kept = false;
    }

    /// Takes the plan of `ev`'s last evaluation: from its first step on
    /// (before it, the plan kept so far holds), or all of it when that was
    /// step 0.
    pub(crate) fn keep(&mut self, ev: &Evaluator) {
        let Some(ran) = ev.ran.first() else {
            return;
        };
        let from = ran.from as usize;
        let len = ran.len as usize;
        if from == 0 {
            self.life = ran.life;
            self.len = ran.len;
            self.kept = true;
        } else if !self.kept {
            return;
        }
        // The sums from `from` on, as pass 4 of [`run`] took them: the same
        // operations in the same order over the products `discount * POC_s`
        // it left in `gain` and the rewards (entry `k` is step `from + k`;
        // the last, the totals).
        let n = len.saturating_sub(from).min(MAX_STEPS);
        let (Some(se), Some(sj)) = (
            self.e.get_mut(from..=from + n),
            self.j.get_mut(from..=from + n),
        ) else {
            return self.clear();
        };
        let (mut e, mut j) = if from == 0 {
            (0.0, 0.0)
        } else {
            (se[0], sj[0])
        };
        let (gain, reward) = (&ev.gain[..n], &ev.reward[..n]);
        let (Some((last_e, se)), Some((last_j, sj))) = (se.split_last_mut(), sj.split_last_mut())
        else {
            return self.clear();
        };
        if ran.reward != 0 {
            for (((&dp, &r), se), sj) in gain.iter().zip(reward).zip(se).zip(sj) {
                (*se, *sj) = (e, j);
                e += dp;
                j += dp * (1.0 + r);
            }
        } else {
            for ((&dp, se), sj) in gain.iter().zip(se).zip(sj) {
                (*se, *sj) = (e, j);
                e += dp;
                j += dp;
            }
        }
        (*last_e, *last_j) = (e, j);
        for (i, x) in self.exchanges.iter_mut().enumerate() {
            for (seq, bits) in x.iter_mut().enumerate() {
                ev.take_exchanges(i, seq, bits);
            }
        }
    }

    /// Where to evaluate a candidate with lifetimes `life` whose cells
    /// before `from` are the kept plan's: from `from`, when the kept plan
    /// has the same lifetimes and `from` is past step 0 (else `None`: in full).
    pub(crate) fn resume(
        &self,
        m: &Mission,
        life: &[u16; MAX_AGENTS],
        from: usize,
    ) -> Option<Resume> {
        if !self.kept || *life != self.life {
            return None;
        }
        let from = from.min(self.len as usize);
        if from == 0 {
            return None;
        }
        let mut at = Resume::START;
        at.from = from;
        for (i, a) in m.start.iter().enumerate().take(MAX_AGENTS) {
            at.last_etd[i] = a.last_etd;
            at.last_relay[i] = a.last_relay;
        }
        (at.e, at.j) = (*self.e.get(from)?, *self.j.get(from)?);
        for (i, x) in self.exchanges.iter().enumerate().take(m.agents.len()) {
            let last = |bits: &[u32; STEP_WORDS]| -> Option<u16> {
                // The last set bit below `from`.
                (0..from.div_ceil(32)).rev().find_map(|w| {
                    let mut b = bits.get(w).copied().unwrap_or(0);
                    if w * 32 + 32 > from {
                        b &= (1u32 << (from - w * 32)) - 1;
                    }
                    (b != 0).then(|| (w * 32 + 31 - b.leading_zeros() as usize) as u16)
                })
            };
            if let Some(s) = last(&x[0]) {
                at.last_etd[i] = m.s0 + s;
            }
            if let Some(s) = last(&x[1]) {
                at.last_relay[i] = m.s0 + s;
            }
        }
        Some(at)
    }
}

/// The objective of a plan and its global-rendezvous penalty.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Objective {
    /// The cooperative objective `J` (penalty excluded).
    pub j: f32,
    /// `E = sum_s e^(-eps_J s) POC_s(s)`: the objective without cooperation.
    pub e: f32,
    /// Global-rendezvous penalty (0 without global rendezvous).
    pub penalty: f32,
    /// Rendezvous steps at which some pair of UAVs in the mission had no usable link.
    pub missed_rendezvous: u16,
}

impl Objective {
    /// What the optimiser maximises: `J - penalty`.
    #[inline]
    pub fn score(&self) -> f32 {
        self.j - self.penalty
    }
}

/// The state of every agent at one step, as the step loop computed it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AgentStep {
    /// In the mission at this step (`s < lifetime`).
    pub active: bool,
    /// Cell occupied (meaningful when active).
    pub cell: Cell,
    /// `VoM_i^ETD(s)` (the single VoM without the role-based loop); NaN when not active.
    pub vom_etd: f32,
    /// `VoM_i^R(s)` (the single VoM without the role-based loop); NaN when not active.
    pub vom_relay: f32,
    /// `CSI_i^ETD(s)`: best CSI to an active explorer; NaN when there is none.
    pub csi_etd: f32,
    /// `CSI_i^R(s)`: best CSI to an active relay; NaN when there is none.
    pub csi_relay: f32,
    /// `CSI_i(s)`: best CSI to any active partner; NaN when there is none.
    pub csi: f32,
    /// Cooperation reward `C_i(s)`.
    pub reward: f32,
    /// Usable partners at this step, as a bit mask of agent indices.
    pub partners: u32,
    /// `EAK_i(s)`, mean detection probability agent `i` knows of (metrics only; NaN in the fast path).
    pub eak: f32,
    /// Reports `Rp_i` so far, this step included.
    pub reports: u32,
}

/// One step of an evaluation, passed to the visitor of [`metrics`].
#[derive(Clone, Copy, Debug)]
pub struct StepRecord<'a> {
    /// Step `s`.
    pub step: u16,
    /// `POC_s(s)`: the summed gains of this step's visits.
    pub poc_gain: f32,
    /// Per agent, in mission order.
    pub agents: &'a [AgentStep],
}

/// Per-step values of every agent (arrays by agent index), as the step loop computed them.
pub(crate) struct StepValues {
    pub active: [bool; MAX_AGENTS],
    pub cell: [Cell; MAX_AGENTS],
    pub vom_etd: [f32; MAX_AGENTS],
    pub vom_relay: [f32; MAX_AGENTS],
    /// Best CSI to an explorer / a relay / anybody; [`NO_LINK`] when there is none.
    pub csi_etd: [f32; MAX_AGENTS],
    pub csi_relay: [f32; MAX_AGENTS],
    pub csi: [f32; MAX_AGENTS],
    pub reward: [f32; MAX_AGENTS],
    pub partners: [u32; MAX_AGENTS],
    pub reports: [u32; MAX_AGENTS],
}

/// Sentinel below every CSI (CSI lies in (-1, 1)): no active partner.
pub(crate) const NO_LINK: f32 = -2.0;

/// Everything the step loop tells an observer.
pub(crate) trait Observer {
    /// Whether the observer needs links, VoM and CSI at every step even when `J` does not.
    const LINKS: bool;
    /// Called after the exchanges of step `s` have been decided (before `s_i` updates).
    fn step(&mut self, m: &Mission, s: usize, poc_gain: f32, v: &StepValues);
}

struct NoObserver;
impl Observer for NoObserver {
    const LINKS: bool = false;
    #[inline(always)]
    fn step(&mut self, _: &Mission, _: usize, _: f32, _: &StepValues) {}
}

/// `max(a, b)` for values that are never NaN, without a branch.
#[inline(always)]
fn fmax(a: f32, b: f32) -> f32 {
    if b > a {
        b
    } else {
        a
    }
}

/// `x > NO_LINK` for an `x` that is never NaN (a best CSI), read off its
/// bits: every float above -2.0 has bits below -2.0's (the positive ones
/// and `-0` below `0x8000_0001`, the negative ones ordered by magnitude),
/// every other one at or above them.
#[inline(always)]
fn above_no_link(x: f32) -> bool {
    x.to_bits() < NO_LINK.to_bits()
}

/// `x >= 0.0` for an `x` that is never NaN (a usable link's CSI), read off
/// its bits: exactly the positive floats, `+0` and `-0` (bits up to
/// `0x8000_0000`).
#[inline(always)]
fn usable(x: f32) -> bool {
    x.to_bits() <= 0x8000_0000
}

/// Lifetime of each agent (UAV: its path length; entity: the longest UAV path) and `max_path_len`.
///
/// The paths' lengths are read once, into a table by UAV (0 for a UAV
/// without a path), and the longest found in the same pass.
pub fn lifetimes(m: &Mission, plan: &Plan) -> ([u16; MAX_AGENTS], usize) {
    let mut lens = [0u16; MAX_AGENTS];
    let mut max_len = 0;
    for (l, p) in lens.iter_mut().zip(plan.paths.iter()) {
        let n = p.len().min(MAX_STEPS);
        *l = n as u16;
        max_len = max_len.max(n);
    }
    let mut life = [0u16; MAX_AGENTS];
    for (l, a) in life.iter_mut().zip(m.agents.iter()) {
        *l = match a.kind {
            AgentKind::Uav => lens.get(a.uav as usize).copied().unwrap_or(0),
            _ => max_len as u16,
        };
    }
    (life, max_len)
}

/// Working memory of one evaluation: per-step tables filled pass by pass
/// (about 60 KiB at the default capacity).
#[derive(Clone)]
pub struct Evaluator {
    visits: [u16; MAX_CELLS],
    /// `POC_s(s)`; after an evaluation without observers (with [`RESUME`]),
    /// `discount(s) * POC_s(s)`. Entry `k` is step `from + k` of an
    /// evaluation from step `from` ([`Resume`]).
    gain: [f32; MAX_STEPS],
    /// `sum_i C_i(s)`, entry `k` for step `from + k` as `gain`.
    reward: [f32; MAX_STEPS],
    /// Cell coordinates of each agent at each step, as [`run`] leaves them:
    /// `x` in `xs` and `y * width` in `ys` (the cell is `xs + ys`; the
    /// incremental evaluator keeps its own tables). On the fast path with an
    /// offset table ([`OFFSET_TABLE`]) `xs` holds no coordinates: its first
    /// [`MAX_CELLS`] entries are each cell's position ([`offset_position`])
    /// for the grid `offsets_for`, and `ys` the cells of agents without a
    /// path (entities).
    xs: [[u16; MAX_STEPS]; MAX_AGENTS],
    ys: [[u16; MAX_STEPS]; MAX_AGENTS],
    /// Best CSI of each agent at each step to an explorer (0), a relay (1), anybody (2); [`NO_LINK`] if none.
    best: [[[f32; MAX_STEPS]; 3]; MAX_AGENTS],
    /// Usable partners of each agent at each step (bit mask).
    partners: [[u32; MAX_STEPS]; MAX_AGENTS],
    /// VoM^ETD and VoM^R of each agent at each step (kept for observers only).
    vom: [[[f32; MAX_STEPS]; 2]; MAX_AGENTS],
    /// `C_i(s)` of each agent (kept for observers only).
    reward_i: [[f32; MAX_STEPS]; MAX_AGENTS],
    /// Scratch of one pass: a pair's CSI at each step.
    tmp: [f32; MAX_STEPS + 1],
    /// VoM tables by `delta`, kept for the next evaluation ([`kept_vom_table`]):
    /// a candidate usually keeps most lifetimes, so most tables are reused.
    vom_tables: [VomTable; KEPT_VOM_TABLES],
    /// Reads of the kept VoM tables so far (wrapping; none without kept tables).
    vom_clock: [u32; VOM_CLOCKS],
    /// The cell offset of two positions by their difference ([`fill_offsets`]),
    /// for the grid `offsets_for` (`[width, height]`; `[0, 0]`: none yet).
    offsets: [u16; OFFSET_ENTRIES],
    /// The grid of `offsets` and of the positions in `xs`.
    offsets_for: [u16; OFFSET_KEY],
    /// The last evaluation's shape, for [`PlanPrefix::keep`] (none without [`RESUME`]).
    ran: [LastRun; RESUME_ENTRIES],
}

const _: () = assert!(
    MAX_AGENTS * MAX_STEPS >= MAX_CELLS,
    "xs holds every cell's position"
);

/// Entries of an [`Evaluator`]'s offset table ([`fill_offsets`]): on
/// bare-metal targets only, where reading a pair's cell offset from it
/// instead of computing `|dy * w| + |dx|` saves about 6 of 28 instructions
/// per pair and step of a candidate's links on the Cortex-M4, for 2 KiB of
/// RAM with the `small` capacities (the x86-64 C planner with `small` has
/// no 2 KiB to spare under its 64 KiB bound; hosts keep the arithmetic).
/// Both ways read the same CSI.
const OFFSET_ENTRIES: usize = if OFFSET_TABLE { 4 * MAX_CELLS } else { 0 };
/// Whether an [`Evaluator`] has an offset table ([`OFFSET_ENTRIES`]).
const OFFSET_TABLE: bool = cfg!(target_os = "none");
/// Entries of the offset table's key (none without a table, so that hosts'
/// evaluators keep their size).
const OFFSET_KEY: usize = if OFFSET_TABLE { 2 } else { 0 };
const _: () = assert!(OFFSET_ENTRIES == 0 || OFFSET_ENTRIES.is_power_of_two());

/// The position of cell `(x, y)` of a grid `width` cells wide, for a
/// table of [`fill_offsets`]: `y (2 width - 1) + x`.
#[inline(always)]
fn offset_position(x: u16, y: u16, width: usize) -> u16 {
    (y as usize * (2 * width - 1) + x as usize) as u16
}

/// Fills `table` so that for two cells `(xi, yi)`, `(xj, yj)` of a grid of
/// `width x height` cells, at positions `pi`, `pj` ([`offset_position`]),
/// `table[pi - pj + bias]` is their offset in a level's CSI table,
/// `|yi - yj| width + |xi - xj|`, with `bias` = [`offsets_bias`]. Every
/// difference of two cells' positions plus `bias` is below `(2 height - 1)
/// (2 width - 1) < 4 width height`; the entries from there on are left as
/// they are. Nothing is written when `table` is shorter. [`run`] keeps
/// the table rotated left by `bias` ([`CellMap`]).
fn fill_offsets(table: &mut [u16], width: usize, height: usize) {
    let pw = (2 * width).saturating_sub(1);
    let Some(t) = table.get_mut(..(2 * height).saturating_sub(1) * pw) else {
        return;
    };
    let (y0, x0) = (height.saturating_sub(1), width.saturating_sub(1));
    for (k, o) in t.iter_mut().enumerate() {
        let (dy, dx) = ((k / pw).abs_diff(y0), (k % pw).abs_diff(x0));
        *o = (dy * width + dx) as u16;
    }
}

/// The tables of a [`CellMap`] for a grid of `width x height` cells: the
/// offsets of [`fill_offsets`] rotated left by [`offsets_bias`] (modulo the
/// table's length, a power of two), and `pos[c]` the position of cell `c`
/// ([`offset_position`], cell `c` at `(c mod width, c / width)`) for every
/// cell of the grid that `pos` has room for.
fn fill_cell_map(offsets: &mut [u16], pos: &mut [u16], width: usize, height: usize) {
    fill_offsets(offsets, width, height);
    let bias = offsets_bias(width, height);
    offsets.rotate_left(bias % offsets.len().max(1));
    for (c, p) in pos.iter_mut().enumerate().take(width * height) {
        *p = offset_position((c % width) as u16, (c / width) as u16, width);
    }
}

/// The position difference of a cell to itself in a table of
/// [`fill_offsets`]: `(height - 1) (2 width - 1) + width - 1`.
#[inline]
fn offsets_bias(width: usize, height: usize) -> usize {
    height.saturating_sub(1) * (2 * width).saturating_sub(1) + width.saturating_sub(1)
}

/// VoM tables an [`Evaluator`] keeps between evaluations
/// ([`kept_vom_table`]): one per agent, except in a 64-bit build with the `small` capacities, where the kept
/// tables would take the C planner past `NART_PLANNER_SIZE_MAX` (64 KiB;
/// the Cortex-M4's planner is 51,424 B with them): there each evaluation
/// builds the tables again, with the same values.
const KEPT_VOM_TABLES: usize = if cfg!(all(feature = "small", target_pointer_width = "64")) {
    0
} else {
    MAX_AGENTS
};

/// The clock of the kept VoM tables ([`Evaluator`]'s `vom_clock`): none
/// without kept tables, so that the `small` 64-bit evaluator keeps its size.
const VOM_CLOCKS: usize = if KEPT_VOM_TABLES == 0 { 0 } else { 1 };

/// A VoM table ([`crate::vom::VomCurve::table`]) and what it was built
/// for: `[n_meetings, n T bits, lifetime]` ([`Vom::key`] and the lifetime,
/// steps). The table is a function of its key alone.
#[derive(Clone)]
struct VomTable {
    key: [u32; 3],
    /// When the table was last read ([`Evaluator`]'s `vom_clock`), to find the
    /// least recently read one.
    used: u32,
    len: u16,
    t: [f32; MAX_STEPS + 1],
}

impl VomTable {
    /// No table yet: a key of zeros, which no mission's VoM has
    /// (`n_meetings >= 1`), and zero bytes only, so that the evaluator's
    /// constructor fills the kept tables with one memset ([`Evaluator::new`]).
    const EMPTY: VomTable = VomTable {
        key: [0; 3],
        used: 0,
        len: 0,
        t: [0.0; MAX_STEPS + 1],
    };

    /// Whether the table was built for `key` (word by word: an array
    /// compare is a call of `memcmp` on the Cortex-M4, a byte at a time).
    #[inline(always)]
    fn holds(&self, key: [u32; 3]) -> bool {
        self.key[0] == key[0] && self.key[1] == key[1] && self.key[2] == key[2]
    }
}

/// `VoM(delta)` below the plateau for an agent of `lifetime` steps under
/// `vom`, from the kept tables: one built for the same key if there is one
/// (agents of equal lifetimes share it, and a candidate that changes a
/// lifetime and the plan it is compared with keep one table each), else
/// built into the least recently read one. `clock` counts the reads. `None`
/// without kept tables.
#[inline]
fn kept_vom_table<'t>(
    tables: &'t mut [VomTable; KEPT_VOM_TABLES],
    clock: &mut [u32; VOM_CLOCKS],
    vom: &Vom,
    lifetime: u16,
) -> Option<&'t [f32]> {
    let [n, scale] = vom.key();
    let key = [n, scale, lifetime as u32];
    let clock = clock.first_mut()?;
    *clock = clock.wrapping_add(1);
    let now = *clock;
    let k = match tables.iter().position(|t| t.holds(key)) {
        Some(k) => k,
        None => {
            let mut k = 0;
            for (j, t) in tables.iter().enumerate() {
                if now.wrapping_sub(t.used) > now.wrapping_sub(tables[k].used) {
                    k = j;
                }
            }
            let t = tables.get_mut(k)?;
            t.len = vom.curve(lifetime).table(vom, &mut t.t).len() as u16;
            t.key = key;
            k
        }
    };
    let t = tables.get_mut(k)?;
    t.used = now;
    Some(&t.t[..(t.len as usize).min(MAX_STEPS + 1)])
}

impl Default for Evaluator {
    fn default() -> Self {
        Evaluator::new()
    }
}

/// A zeroed table of `N` rows (see [`Evaluator::new`]).
const fn zeros<T: Copy, const M: usize, const N: usize>(zero: T) -> [[T; M]; N] {
    [[zero; M]; N]
}

impl Evaluator {
    /// Fresh scratch. Its tables hold zeros: every evaluation writes each
    /// entry it reads first.
    // The constants below are the point (each is one memset, in place).
    #[allow(clippy::large_const_arrays)]
    #[inline(always)]
    pub const fn new() -> Evaluator {
        // Nested tables are constants, so the compiler fills them with one
        // memset each (a repeat of a repeat is a loop of copies, which makes
        // it build the whole value on the stack before copying it).
        const XS: [[u16; MAX_STEPS]; MAX_AGENTS] = zeros(0);
        const BEST: [[[f32; MAX_STEPS]; 3]; MAX_AGENTS] = zeros([0.0; MAX_STEPS]);
        const PARTNERS: [[u32; MAX_STEPS]; MAX_AGENTS] = zeros(0);
        const VOM: [[[f32; MAX_STEPS]; 2]; MAX_AGENTS] = zeros([0.0; MAX_STEPS]);
        const REWARD_I: [[f32; MAX_STEPS]; MAX_AGENTS] = zeros(0.0);
        const VOM_TABLES: [VomTable; KEPT_VOM_TABLES] = [VomTable::EMPTY; KEPT_VOM_TABLES];
        Evaluator {
            visits: [0; MAX_CELLS],
            gain: [0.0; MAX_STEPS],
            reward: [0.0; MAX_STEPS],
            xs: XS,
            ys: XS,
            best: BEST,
            partners: PARTNERS,
            vom: VOM,
            reward_i: REWARD_I,
            tmp: [0.0; MAX_STEPS + 1],
            vom_tables: VOM_TABLES,
            vom_clock: [0; VOM_CLOCKS],
            offsets: [0; OFFSET_ENTRIES],
            offsets_for: [0; OFFSET_KEY],
            ran: [LastRun {
                from: 0,
                len: 0,
                reward: 0,
                life: [0; MAX_AGENTS],
                resets: [[0; 2]; MAX_AGENTS],
            }; RESUME_ENTRIES],
        }
    }

    /// The objective of `plan`, which should have passed [`Mission::validate_plan`]
    /// (for any other plan the value is meaningless, but computing it is safe).
    pub fn objective(&mut self, m: &Mission, plan: &Plan) -> Objective {
        if plan.paths.len() < m.n_uavs() {
            return Objective::default();
        }
        self.objective_after(m, plan, None)
    }

    /// The objective of [`Evaluator::objective`] for a `plan` whose cells
    /// before step `from` are those of the plan `prefix` kept: evaluated from
    /// `from` on when `plan` also keeps its lifetimes ([`PlanPrefix::resume`],
    /// decided on the lifetimes [`run`] takes anyway), else in full.
    pub(crate) fn objective_after(
        &mut self,
        m: &Mission,
        plan: &Plan,
        resume: Option<(&PlanPrefix, usize)>,
    ) -> Objective {
        if plan.paths.len() < m.n_uavs() {
            return Objective::default();
        }
        run(m, plan, self, &mut NoObserver, resume)
    }

    /// Agent `i`'s exchanges in the last evaluation for sequence `seq` (0:
    /// `VoM^ETD`, or the one VoM without the role-based loop; 1: `VoM^R`)
    /// into the bit set of steps `bits` (bit `s % 32` of word `s / 32` for
    /// step `s`): the bits from the evaluation's first step on are its,
    /// those before are kept.
    fn take_exchanges(&self, i: usize, seq: usize, bits: &mut [u32]) {
        let Some(ran) = self.ran.first() else {
            return;
        };
        let from = ran.from as usize;
        for (w, b) in bits.iter_mut().enumerate().skip(from / 32) {
            let lo = w * 32;
            *b &= if lo >= from {
                0
            } else {
                (1u32 << (from - lo)) - 1
            };
        }
        let (Some(r), Some(&l)) = (ran.resets.get(i), ran.life.get(i)) else {
            return;
        };
        let table = (r[seq & 1] as usize).checked_sub(1);
        let Some(t) = self.best.get(i).and_then(|b| b.get(table?)) else {
            return;
        };
        // A word's bits in a register, written when it is full and at the end.
        let mut acc = 0u32;
        let mut s = from;
        for &c in t[..(l as usize).min(MAX_STEPS)].iter() {
            acc |= (usable(c) as u32) << (s % 32);
            if s % 32 == 31 {
                if let Some(b) = bits.get_mut(s / 32) {
                    *b |= acc;
                }
                acc = 0;
            }
            s += 1;
        }
        if s % 32 != 0 {
            if let Some(b) = bits.get_mut(s / 32) {
                *b |= acc;
            }
        }
    }
}

/// `b[s] = max(b[s], c[s])` for every step of a pair's common lifetime.
#[inline(always)]
fn fold_max(b: &mut [f32], c: &[f32]) {
    for (b, &c) in b.iter_mut().zip(c) {
        *b = fmax(*b, c);
    }
}

/// The detection gains `POC_s(s)` of one step: each explorer whose path
/// reaches step `s`, in agent order, counts its visit (visit order matters).
#[inline(always)]
fn step_gain(m: &Mission, visits: &mut [u16; MAX_CELLS], explorers: &[&[Cell]], s: usize) -> f32 {
    let mut poc_gain = 0.0f32;
    for p in explorers {
        if let Some(&c) = p.get(s) {
            let c = c as usize & CELL_MASK;
            let k = visits[c];
            poc_gain += m.sensor.visit_gain(k, m.poc[c]);
            // At most `MAX_VISITS` visits in all: a count never wraps.
            visits[c] = k.wrapping_add(1);
        }
    }
    poc_gain
}

/// The visits of the explorers (agents of `m`, whose paths are `paths`) at
/// the steps before `from` counted into `visits`, without gains (step 0's
/// where the start is not yet visited, as [`run`] counts it): the counts an
/// evaluation from `from` ([`Resume`]) starts its gains from. A function of
/// its own, out of [`run`]'s registers.
#[inline(never)]
fn count_visits_before(m: &Mission, paths: &[&[Cell]], from: usize, visits: &mut [u16; MAX_CELLS]) {
    for ((a, st), p) in m.agents.iter().zip(m.start.iter()).zip(paths) {
        if !a.explorer {
            continue;
        }
        let before = &p[..from.min(p.len())];
        for &c in before.get(usize::from(st.start_visited)..).unwrap_or(&[]) {
            let c = c as usize & CELL_MASK;
            // At most `MAX_VISITS` visits in all: a count never wraps.
            visits[c] = visits[c].wrapping_add(1);
        }
    }
}

/// One explorer's visit of cell `c` in [`step_gain`]'s order: its gain added
/// to `poc_gain`, the cell's visit count raised.
#[inline(always)]
fn visit(m: &Mission, visits: &mut [u16; MAX_CELLS], c: Cell, poc_gain: f32) -> f32 {
    let c = c as usize & CELL_MASK;
    let k = visits[c];
    // At most `MAX_VISITS` visits in all: a count never wraps.
    visits[c] = k.wrapping_add(1);
    poc_gain + m.sensor.visit_gain(k, m.poc[c])
}

/// [`step_gain`] of steps `1..common` into `gain[1..common]` for the
/// explorers `ex` (in agent order; 1 to 4 of them), whose paths all reach
/// step `common - 1`: the same visits in the same order, one loop over the
/// paths together per number of explorers, without a length test per
/// visit. Returns `false`, having changed nothing, for another number of
/// explorers or when a path or `gain` is shorter than `common`.
fn steady_gains(
    m: &Mission,
    visits: &mut [u16; MAX_CELLS],
    ex: &[&[Cell]],
    common: usize,
    gain: &mut [f32],
) -> bool {
    let steps = 1..common.max(1);
    let Some(gain) = gain.get_mut(steps.clone()) else {
        return false;
    };
    let mut p: [&[Cell]; 4] = [&[]; 4];
    for (q, e) in p.iter_mut().zip(ex) {
        match e.get(steps.clone()) {
            Some(e) => *q = e,
            None => return false,
        }
    }
    let [a, b, c, d] = p;
    let v = visits;
    match ex.len() {
        1 => {
            for (g, &ca) in gain.iter_mut().zip(a) {
                *g = visit(m, v, ca, 0.0);
            }
        }
        2 => {
            for (g, (&ca, &cb)) in gain.iter_mut().zip(a.iter().zip(b)) {
                let x = visit(m, v, ca, 0.0);
                *g = visit(m, v, cb, x);
            }
        }
        3 => {
            for (g, ((&ca, &cb), &cc)) in gain.iter_mut().zip(a.iter().zip(b).zip(c)) {
                let x = visit(m, v, ca, 0.0);
                let x = visit(m, v, cb, x);
                *g = visit(m, v, cc, x);
            }
        }
        4 => {
            let cells = a.iter().zip(b).zip(c.iter().zip(d));
            for (g, ((&ca, &cb), (&cc, &cd))) in gain.iter_mut().zip(cells) {
                let x = visit(m, v, ca, 0.0);
                let x = visit(m, v, cb, x);
                let x = visit(m, v, cc, x);
                *g = visit(m, v, cd, x);
            }
        }
        _ => return false,
    }
    true
}

/// The links of one pair on the fast path of [`run`] (pass 2), when each
/// folds into one table of each agent: at each step `s` of the shortest
/// slice, the CSI at the pair's cell offset `|yi - yj| + |xi - xj|` (`y`
/// times the grid width, as pass 1 leaves them) in the level's table `lv`,
/// folded as `ai[s] = max(ai[s], csi)` and `aj[s] = max(aj[s], csi)`. A
/// function of its own, so that its slices are the loop's only pointers
/// (inside [`run`] they were addressed from the evaluator's base, with
/// spills; about 10 fewer instructions per step on the Cortex-M4).
///
/// `CI` (`CJ`): the agent's table holds nothing yet, and the CSI is written
/// instead of folded (its fold into a table of [`NO_LINK`]: the same values,
/// as no CSI is NaN; [`fold_or_write`]).
#[inline(never)]
fn pair_links<const CI: bool, const CJ: bool>(
    xi: &[u16],
    yi: &[u16],
    xj: &[u16],
    yj: &[u16],
    lv: &[f32; MAX_CELLS],
    ai: &mut [f32],
    aj: &mut [f32],
) {
    let pos = xi.iter().zip(yi).zip(xj.iter().zip(yj));
    for ((((&xi, &yi), (&xj, &yj)), ai), aj) in pos.zip(ai.iter_mut()).zip(aj.iter_mut()) {
        let off = yi.abs_diff(yj) as usize + xi.abs_diff(xj) as usize;
        let c = lv[off & CELL_MASK];
        *ai = fold_or_write::<CI>(*ai, c);
        *aj = fold_or_write::<CJ>(*aj, c);
    }
}

/// A link's CSI `c` folded into a best CSI `b` (`fmax(b, c)`), or, with
/// `WRITE`, written over it: the first link of a table of [`NO_LINK`], where
/// `fmax(NO_LINK, c) = c` for every CSI (never NaN, all in `[-1, 1]`:
/// [`crate::radio::csi_of_margin`]). Saves a load and a compare per step of about half the links
/// of a team of three (the Cortex-M4's FPU has no `max`).
#[inline(always)]
fn fold_or_write<const WRITE: bool>(b: f32, c: f32) -> f32 {
    if WRITE {
        c
    } else {
        fmax(b, c)
    }
}

/// Cell offsets on the fast path with an offset table: each cell's
/// position ([`offset_position`]) and the table of [`fill_offsets`] rotated
/// left by its `bias`, so that the offset of cells `ci`, `cj` at positions
/// `pi`, `pj` is at `(pi - pj) mod OFFSET_ENTRIES` (the entry `pi - pj +
/// bias` of the table as filled, which is in it for cells of the grid).
/// `N`: the table's length, a power of two ([`OFFSET_ENTRIES`] in [`run`]).
#[derive(Clone, Copy)]
struct CellMap<'a, const N: usize> {
    pos: &'a [u16; MAX_CELLS],
    offsets: &'a [u16; N],
}

impl<const N: usize> CellMap<'_, N> {
    /// The cell offset `|yi - yj| width + |xi - xj|` of cells `ci` and `cj`.
    #[inline(always)]
    fn offset(self, ci: Cell, cj: Cell) -> usize {
        let (pi, pj) = (
            self.pos[ci as usize & CELL_MASK],
            self.pos[cj as usize & CELL_MASK],
        );
        let d = (pi as usize).wrapping_sub(pj as usize);
        self.offsets
            .get(d & N.wrapping_sub(1))
            .copied()
            .unwrap_or(0) as usize
            & CELL_MASK
    }
}

/// A pair's cells on the fast path with an offset table.
struct PairCells<'a, const N: usize> {
    ci: &'a [Cell],
    cj: &'a [Cell],
    map: CellMap<'a, N>,
}

/// [`pair_links`] with each step's cell offset read from the offset table
/// (the same offsets, for positions of the grid's cells).
#[inline(never)]
fn pair_links_mapped<const CI: bool, const CJ: bool, const N: usize>(
    p: PairCells<'_, N>,
    lv: &[f32; MAX_CELLS],
    ai: &mut [f32],
    aj: &mut [f32],
) {
    let cells = p.ci.iter().zip(p.cj);
    for (((&ci, &cj), ai), aj) in cells.zip(ai.iter_mut()).zip(aj.iter_mut()) {
        let c = lv[p.map.offset(ci, cj)];
        *ai = fold_or_write::<CI>(*ai, c);
        *aj = fold_or_write::<CJ>(*aj, c);
    }
}

/// [`pair_csis`] with each step's cell offset read from the offset table.
#[inline(never)]
fn pair_csis_mapped<const N: usize>(p: PairCells<'_, N>, lv: &[f32; MAX_CELLS], cs: &mut [f32]) {
    for ((&ci, &cj), c) in p.ci.iter().zip(p.cj).zip(cs.iter_mut()) {
        *c = lv[p.map.offset(ci, cj)];
    }
}

/// The CSIs of one pair ([`pair_links`], without the folds) into `cs`, at
/// the steps of the shortest slice.
#[inline(never)]
fn pair_csis(
    xi: &[u16],
    yi: &[u16],
    xj: &[u16],
    yj: &[u16],
    lv: &[f32; MAX_CELLS],
    cs: &mut [f32],
) {
    let pos = xi.iter().zip(yi).zip(xj.iter().zip(yj));
    for (((&xi, &yi), (&xj, &yj)), c) in pos.zip(cs.iter_mut()) {
        let off = yi.abs_diff(yj) as usize + xi.abs_diff(xj) as usize;
        *c = lv[off & CELL_MASK];
    }
}

/// The links of a team of three agents on the fast path of [`run`] (pass
/// 2), when every link folds into table 0 of both agents and the pairs are
/// `(0, 1)`, `(0, 2)`, `(1, 2)` in that order: at each step of the shortest
/// slice, the three CSIs `c01`, `c02`, `c12` (as [`pair_links`] reads them,
/// `lv[k]` the level table of pair `k`), and the best CSIs as the pair
/// loop leaves them, `b0 = fmax(c01, c02)`, `b1 = fmax(c01, c12)`, `b2 =
/// fmax(c02, c12)` (the first link of each table written, the second
/// folded: the same operands in the same order). One loop over the three
/// agents' positions instead of three pair loops: each position is read
/// once a step, no table is read back, and the loop is set up once.
#[inline(never)]
fn team3_links(x: [&[u16]; 3], y: [&[u16]; 3], lv: [&[f32; MAX_CELLS]; 3], b: [&mut [f32]; 3]) {
    let off = |xi: u16, yi: u16, xj: u16, yj: u16| {
        (yi.abs_diff(yj) as usize + xi.abs_diff(xj) as usize) & CELL_MASK
    };
    let [b0, b1, b2] = b;
    let pos = x[0]
        .iter()
        .zip(y[0])
        .zip(x[1].iter().zip(y[1]))
        .zip(x[2].iter().zip(y[2]));
    let out = b0.iter_mut().zip(b1.iter_mut()).zip(b2.iter_mut());
    for ((((&x0, &y0), (&x1, &y1)), (&x2, &y2)), ((o0, o1), o2)) in pos.zip(out) {
        let c01 = lv[0][off(x0, y0, x1, y1)];
        let c02 = lv[1][off(x0, y0, x2, y2)];
        let c12 = lv[2][off(x1, y1, x2, y2)];
        *o0 = fmax(c01, c02);
        *o1 = fmax(c01, c12);
        *o2 = fmax(c02, c12);
    }
}

/// [`team3_links`] with each step's cell offset read from the offset table
/// (the agents' cells `c` mapped by `map`; the same offsets).
#[inline(never)]
fn team3_links_mapped<const N: usize>(
    c: [&[Cell]; 3],
    map: CellMap<'_, N>,
    lv: [&[f32; MAX_CELLS]; 3],
    b: [&mut [f32]; 3],
) {
    let pos = |c: Cell| map.pos[c as usize & CELL_MASK] as usize;
    let off = |pi: usize, pj: usize| {
        let d = pi.wrapping_sub(pj);
        map.offsets.get(d & N.wrapping_sub(1)).copied().unwrap_or(0) as usize & CELL_MASK
    };
    let [b0, b1, b2] = b;
    let cells = c[0].iter().zip(c[1]).zip(c[2]);
    let out = b0.iter_mut().zip(b1.iter_mut()).zip(b2.iter_mut());
    for (((&c0, &c1), &c2), ((o0, o1), o2)) in cells.zip(out) {
        let (p0, p1, p2) = (pos(c0), pos(c1), pos(c2));
        let c01 = lv[0][off(p0, p1)];
        let c02 = lv[1][off(p0, p2)];
        let c12 = lv[2][off(p1, p2)];
        *o0 = fmax(c01, c02);
        *o1 = fmax(c01, c12);
        *o2 = fmax(c02, c12);
    }
}

/// One agent's pass of VoM and cooperation reward on the fast path (no
/// observer): the same values as [`run`]'s general loop, compiled once with
/// and once without the role-based loop (`ROLE`).
struct FastAgent<'t> {
    /// `VoM(delta)` below the plateau ([`crate::vom::VomCurve::table`]; empty
    /// when the ablation drops the VoM factor: every lookup is then 1).
    vt: &'t [f32],
    s0: u16,
    last_etd: u16,
    last_relay: u16,
    w1: f32,
    w2: f32,
    /// CSI is a factor of the terms (else replaced by 1).
    csi_factor: bool,
}

impl FastAgent<'_> {
    /// Adds `C_i(s)` to `reward_sum[s]` at every step of the agent; `be`,
    /// `br`: its best CSI to an explorer, to a relay; `reset`: the best CSI
    /// whose exchange resets `s_i` (to anybody; unused with `ROLE`, where
    /// `be` and `br` reset the two sequences).
    ///
    /// A term whose weight is 0 is left out: `TE` (`w1 != 0`) and `TR`
    /// (`w2 != 0`) say which terms the loop computes. Leaving one out gives
    /// the same bits: the left-out term is `0 * (VoM * CSI)`, a zero
    /// (VoM and CSI are finite), and adding a zero changes no sum here:
    /// `te + tr` then adds it to a finite term (whose `-0`, should it be one,
    /// becomes `+0`), and `reward_sum[s]` is never `-0` (it starts at `+0`
    /// and a sum is `-0` only when both addends are). The one-term loops
    /// have the CSI factor; the ablation without it takes the two-term loop.
    ///
    /// `ONE` (without `ROLE`): `reset` is `be` (every partner of the agent
    /// is an explorer, as in MUG), so the loop reads one table and `reset`
    /// is not read, and `be` ends at its last step with a link (every entry
    /// is above [`NO_LINK`]; the steps after it add no term and reset
    /// nothing). The exchange test compares bits ([`usable`]): the same
    /// answers for CSIs, which are never NaN, in an integer register (the
    /// Cortex-M4's float compares take a move of the flags each).
    #[inline(never)]
    fn reward<const ROLE: bool, const TE: bool, const TR: bool, const ONE: bool>(
        self,
        be: &[f32],
        br: &[f32],
        reset: &[f32],
        reward_sum: &mut [f32],
    ) {
        let vt = self.vt;
        let vom_at = |d: usize| vt.get(d).copied().unwrap_or(1.0);
        // The steps since each last exchange, `now - s_i`, counted along:
        // `s_i <= now` (a remainder mission's last exchanges are at most
        // `s0`, mission validation; later ones are steps of this loop), so
        // the count is the difference at every step, without a subtraction.
        let mut d_etd = self.s0.saturating_sub(self.last_etd) as usize;
        let mut d_relay = self.s0.saturating_sub(self.last_relay) as usize;
        let (w1, w2) = (self.w1, self.w2);
        let csi_factor = self.csi_factor;
        if ONE && !ROLE && TE && !TR {
            let mut step = |ce: f32, r: &mut f32| {
                debug_assert!(above_no_link(ce), "a step of `be` without a link");
                let ve = vom_at(d_etd);
                *r += w1 * (ve * ce);
                d_etd = if usable(ce) { 1 } else { d_etd + 1 };
            };
            // Two steps at a time (one loop test for both), then the last.
            let n = be.len().min(reward_sum.len());
            let (be, reward_sum) = (&be[..n], &mut reward_sum[..n]);
            let mut pairs = be.chunks_exact(2).zip(reward_sum.chunks_exact_mut(2));
            for (c, r) in &mut pairs {
                let [r0, r1] = r else { break };
                step(c[0], r0);
                step(c[1], r1);
            }
            if n % 2 == 1 {
                step(be[n - 1], &mut reward_sum[n - 1]);
            }
            return;
        }
        let steps = be.iter().zip(br).zip(reset).zip(reward_sum.iter_mut());
        for (((&ce, &cr), &ca), r) in steps {
            let (has_etd, has_relay) = (ce > NO_LINK, cr > NO_LINK);
            if TE && TR {
                if has_etd || has_relay {
                    let ve = vom_at(d_etd);
                    let vr = if ROLE { vom_at(d_relay) } else { ve };
                    let (fe, fr) = if csi_factor { (ce, cr) } else { (1.0, 1.0) };
                    let te = if has_etd { w1 * (ve * fe) } else { 0.0 };
                    let tr = if has_relay { w2 * (vr * fr) } else { 0.0 };
                    *r += te + tr;
                }
            } else if TE {
                if has_etd {
                    let ve = vom_at(d_etd);
                    *r += w1 * (ve * ce);
                }
            } else if TR && has_relay {
                let d = if ROLE { d_relay } else { d_etd };
                let vr = vom_at(d);
                *r += w2 * (vr * cr);
            }
            // An exchange at this step: `s_i = now`, one step before the next.
            if ROLE {
                d_etd = if TE && ce >= 0.0 { 1 } else { d_etd + 1 };
                d_relay = if TR && cr >= 0.0 { 1 } else { d_relay + 1 };
            } else {
                d_etd = if ca >= 0.0 { 1 } else { d_etd + 1 };
            }
        }
    }

    /// [`FastAgent::reward`] with the terms of the weights that are not 0
    /// (at least one is: the pass runs only with a reward).
    /// `one`: `reset` is `be` (without `ROLE`; see [`FastAgent::reward`]'s `ONE`).
    #[inline(always)]
    fn reward_of<const ROLE: bool>(
        self,
        be: &[f32],
        br: &[f32],
        reset: &[f32],
        one: bool,
        reward_sum: &mut [f32],
    ) {
        match (self.w1 != 0.0, self.w2 != 0.0, self.csi_factor) {
            (true, false, true) if one && !ROLE => {
                self.reward::<ROLE, true, false, true>(be, br, reset, reward_sum)
            }
            (true, false, true) => {
                self.reward::<ROLE, true, false, false>(be, br, reset, reward_sum)
            }
            (false, true, true) => {
                self.reward::<ROLE, false, true, false>(be, br, reset, reward_sum)
            }
            _ => self.reward::<ROLE, true, true, false>(be, br, reset, reward_sum),
        }
    }
}

/// The evaluation of SPEC sections 5-9, in passes over per-step tables:
/// detection gains step by step in agent order (visit order matters); the
/// links pair by pair; VoM and cooperation reward agent by agent (each
/// agent's `s_i` is its own sequence); finally `J` and `E` summed in step
/// order. Every sum is taken in the order SPEC states (steps ascending,
/// agents ascending), so the result does not depend on the pass structure.
///
/// Best-CSI groups that are the same max over the same partners are kept
/// once on the fast path: an agent whose explorer partners are also all its
/// relay partners (every UAV in MUG) folds each link into one table and reads
/// it as both `CSI^ETD` and `CSI^R` (the same maxima in the same order, so the
/// same values). Exchanges are read off the best CSIs (a partner is usable iff
/// its CSI is `>= 0`, so some partner of a group is usable iff the group's
/// best CSI is); the partner masks are built for observers only.
///
/// With `resume` (a kept plan and the candidate's first changed step;
/// observers see every step), from where [`PlanPrefix::resume`] says
/// ([`Resume`]): the passes evaluate steps `from..` as their steps `0..`
/// (each agent's lifetime less `from`, the visits before `from` counted
/// first, each `s_i` as the kept plan's), and `E` and `J` continue from the
/// kept sums, so the sums are the full evaluation's in the same order.
// Agent indices address several per-agent tables at once.
#[allow(clippy::needless_range_loop)]
pub(crate) fn run<O: Observer>(
    m: &Mission,
    plan: &Plan,
    ev: &mut Evaluator,
    obs: &mut O,
    resume: Option<(&PlanPrefix, usize)>,
) -> Objective {
    let n = m.agents.len().min(MAX_AGENTS);
    let coop = &m.cooperation;
    let reward_on = coop.has_reward();
    let role_based = coop.role_based;
    let (whole_life, whole_len) = lifetimes(m, plan);
    let whole_len = whole_len.min(MAX_STEPS);
    // From step `from` on (observers see every step): the passes below
    // evaluate the steps `from..` as steps `0..` of their own, each agent's
    // lifetime less `from`, and the sums continue from `at`'s.
    let at = match resume {
        Some((prefix, first)) if !O::LINKS => prefix.resume(m, &whole_life, first),
        _ => None,
    };
    let at = at.unwrap_or(Resume::START);
    let from = at.from.min(whole_len);
    let mut life = [0u16; MAX_AGENTS];
    for (l, &w) in life.iter_mut().zip(&whole_life) {
        *l = w.saturating_sub(from as u16);
    }
    let max_len = whole_len - from;
    if let Some(ran) = ev.ran.first_mut() {
        *ran = LastRun {
            from: from as u16,
            len: whole_len as u16,
            reward: reward_on as u32,
            life,
            resets: [[0; 2]; MAX_AGENTS],
        };
    }
    let w = m.grid.width() as usize;
    let csi_table = &m.csi[..];
    let last_csi = csi_table.len() - 1;
    // Explorers' paths in agent order, and those whose step-0 visit counts
    // (a remainder mission's start visits are already known).
    let mut ex: [&[Cell]; MAX_AGENTS] = [&[]; MAX_AGENTS];
    let mut ex0: [&[Cell]; MAX_AGENTS] = [&[]; MAX_AGENTS];
    let (mut n_ex, mut n_ex0) = (0usize, 0usize);
    let mut paths: [&[Cell]; MAX_AGENTS] = [&[]; MAX_AGENTS];
    // The whole paths, for the visits before `from` and the rendezvous.
    let mut whole: [&[Cell]; MAX_AGENTS] = [&[]; MAX_AGENTS];
    for (i, a) in m.agents.iter().enumerate().take(n) {
        if a.kind == AgentKind::Uav {
            if let Some(p) = plan.paths.get(a.uav as usize) {
                let p = &p[..p.len().min(MAX_STEPS)];
                whole[i] = p;
                paths[i] = &p[from.min(p.len())..];
            }
        }
        // Explorers are UAVs (the mission builder): their cells are their paths'.
        if a.explorer {
            ex[n_ex] = paths[i];
            n_ex += 1;
            // Past step 0 every explorer's visit counts.
            if !m.start[i].start_visited || from > 0 {
                ex0[n_ex0] = paths[i];
                n_ex0 += 1;
            }
        }
    }
    if from > 0 {
        count_visits_before(m, &whole[..n], from, &mut ev.visits);
    }

    // Detection gains, step by step, explorers in order (visit order matters):
    // step 0, then the steps every explorer's path reaches, then the rest.
    if max_len > 0 {
        ev.gain[0] = step_gain(m, &mut ev.visits, &ex0[..n_ex0], 0);
    }
    let ex = &ex[..n_ex];
    let common = ex.iter().map(|p| p.len()).min().unwrap_or(0).min(max_len);
    let steady = steady_gains(m, &mut ev.visits, ex, common, &mut ev.gain);
    for s in if steady { common.max(1) } else { 1 }..max_len {
        ev.gain[s] = step_gain(m, &mut ev.visits, ex, s);
    }
    // The visit counts back to zeros: the whole table when it is small
    // beside the visits (a memset: on the Cortex-M4 about 6 instructions per
    // 16 bytes, against 4 per visit cleared), else the visited cells (those
    // before `from` too).
    let n_visits: usize = ex.iter().map(|p| p.len()).sum::<usize>() + from * ex.len();
    if MAX_CELLS <= 4 * n_visits {
        ev.visits.fill(0);
    } else {
        for (i, a) in m.agents.iter().enumerate().take(n) {
            if a.explorer {
                for &c in whole[i].iter() {
                    ev.visits[c as usize & CELL_MASK] = 0;
                }
            }
        }
    }

    let mut out = Objective::default();
    if reward_on || O::LINKS {
        // Pass 1: positions, agent by agent: x and y * width (a pair's cell
        // offset is then |dy * w| + |dx|, without a multiply). A cell of the
        // grid is `y * width + x`, so `y * width` is the cell less its `x`.
        // On the fast path with an offset table, none: the links read each
        // agent's cells (a path, or an entity's cells in `ys`) and map them
        // to positions and offsets ([`CellMap`]), whose tables are made
        // once per grid (`xs` holds the positions there).
        let mapped = !O::LINKS && OFFSET_TABLE;
        if mapped {
            let hgt = m.grid.height() as usize;
            let key = [w as u16, hgt as u16];
            if !ev.offsets_for.iter().zip(key).all(|(&a, b)| a == b) {
                fill_cell_map(&mut ev.offsets, ev.xs.as_flattened_mut(), w, hgt);
                ev.offsets_for.copy_from_slice(&key[..OFFSET_KEY]);
            }
        } else {
            // `xs` takes coordinates: its positions are gone.
            ev.offsets_for.fill(0);
        }
        for i in 0..n {
            let l = life[i] as usize;
            let (xs, ys) = (&mut ev.xs[i][..l], &mut ev.ys[i][..l]);
            if mapped {
                if paths[i].len() < l {
                    for (s, y) in ys.iter_mut().enumerate() {
                        *y = m.entity_cell(i, from + s).unwrap_or(0);
                    }
                }
            } else if paths[i].len() >= l {
                for ((x, y), &c) in xs.iter_mut().zip(ys.iter_mut()).zip(paths[i]) {
                    let cx = m.grid.xy(c).0;
                    *x = cx;
                    *y = c.wrapping_sub(cx);
                }
            } else {
                for s in 0..l {
                    let c = m.entity_cell(i, from + s).unwrap_or(0);
                    let cx = m.grid.xy(c).0;
                    xs[s] = cx;
                    ys[s] = c.wrapping_sub(cx);
                }
            }
        }

        // On the fast path with an offset table: each agent's cells at its
        // steps, and how the links map them to offsets.
        let mut cells: [&[Cell]; MAX_AGENTS] = [&[]; MAX_AGENTS];
        if mapped {
            for (i, c) in cells.iter_mut().enumerate().take(n) {
                let l = life[i] as usize;
                *c = if paths[i].len() >= l {
                    &paths[i][..l]
                } else {
                    &ev.ys[i][..l]
                };
            }
        }
        let map = CellMap {
            pos: ev
                .xs
                .as_flattened()
                .first_chunk()
                .unwrap_or(&[0; MAX_CELLS]),
            offsets: &ev.offsets,
        };

        // Which best-CSI table each group of agent `i` reads: group 0
        // (explorers) is table 0; group 1 (relays) is table 0 when the relay
        // partners are the explorer partners; group 2 (anybody, for the
        // exchanges without the role-based loop and for observers) is the
        // table of a group with the same partners. Observers get three tables.
        let (mut pe, mut pr, mut pa) = ([0u32; MAX_AGENTS], [0u32; MAX_AGENTS], [0u32; MAX_AGENTS]);
        for p in m.pairs.iter() {
            let (i, j) = (
                (p.i as usize).min(MAX_AGENTS - 2),
                (p.j as usize).min(MAX_AGENTS - 1),
            );
            if i >= j {
                continue;
            }
            let f = p.flags;
            pe[i] |= ((f & PAIR_J_EXPLORER != 0) as u32) << j;
            pr[i] |= ((f & PAIR_J_RELAY != 0) as u32) << j;
            pa[i] |= 1 << j;
            pe[j] |= ((f & PAIR_I_EXPLORER != 0) as u32) << i;
            pr[j] |= ((f & PAIR_I_RELAY != 0) as u32) << i;
            pa[j] |= 1 << i;
        }
        let need_any = O::LINKS || !role_based;
        // The tables of `NO_LINK` each link folds into (bit `t`: table `t`),
        // by agent: on the fast path filled only where a fold first needs
        // them; the first link of a table is written instead of folded
        // ([`fold_or_write`]), and its steps past that link's are filled;
        // tables no link wrote are filled after the links.
        let write_first = !O::LINKS;
        let mut unfilled = [0u8; MAX_AGENTS];
        // Steps up to which a link folds into table 0 of each agent (the
        // longest common lifetime with a partner whose links go there):
        // from there on the table holds `NO_LINK`.
        let mut linked0 = [0u16; MAX_AGENTS];
        let mut slot_r = [1u8; MAX_AGENTS];
        let mut slot_a = [2u8; MAX_AGENTS];
        for i in 0..n {
            if !O::LINKS {
                if pr[i] == pe[i] {
                    slot_r[i] = 0;
                }
                if pa[i] == pe[i] {
                    slot_a[i] = 0;
                } else if pa[i] == pr[i] {
                    slot_a[i] = slot_r[i];
                }
            }
            let l = life[i] as usize;
            // Each table once (the groups often share table 0).
            let (r, a) = (slot_r[i] as usize, slot_a[i] as usize);
            let mut t = 1u8 | 1 << r;
            if need_any && a != 0 && a != r {
                t |= 1 << a;
            }
            if write_first {
                unfilled[i] = t;
            } else {
                for (k, b) in ev.best[i].iter_mut().enumerate() {
                    if t & 1 << k != 0 {
                        b[..l].fill(NO_LINK);
                    }
                }
            }
            if O::LINKS {
                ev.partners[i][..l].fill(0);
            }
        }
        // The tables a link of agent `i` to a partner with flags `explorer`,
        // `relay` folds into, as a bit mask of tables.
        let tables = |i: usize, explorer: bool, relay: bool| -> u32 {
            (explorer as u32) | (relay as u32) << slot_r[i] | (need_any as u32) << slot_a[i]
        };

        // The level's table of a pair as a whole array, read at `off &
        // CELL_MASK`: the offset of two cells of the grid is below `width *
        // height`, so the mask changes nothing there and the read needs no
        // bounds check (a pair's level is below `MAX_LEVELS`: its table is whole).
        let level_table = |p: &Pair| -> &[f32; MAX_CELLS] {
            csi_table
                .get(p.level_offset as usize..)
                .and_then(|l| l.first_chunk())
                .or_else(|| csi_table.first_chunk())
                .unwrap_or(&[NO_LINK; MAX_CELLS])
        };

        // A team of three whose links all fold into table 0 of both agents
        // (every UAV in MUG): the three pairs in one loop over the steps all
        // three agents have ([`team3_links`]), then each agent's later steps
        // folded into `NO_LINK` pair by pair (what the pair loop leaves
        // there: a written link is its fold into `NO_LINK`, the same value);
        // tables 1 and 2 are then filled with the tables no link wrote.
        // (Every link of agent `i` folds into table 0 alone iff all its
        // partners are explorers, `pe == pa`, so that `slot_a` is 0, and its
        // relay partners are all of them or none, so that `slot_r` is 0 or
        // no link goes to table 1.)
        let team3 = !O::LINKS
            && n == 3
            && matches!(&m.pairs[..], [p, q, r]
                if (p.i, p.j, q.i, q.j, r.i, r.j) == (0, 1, 0, 2, 1, 2))
            && (0..3).all(|i| pe[i] == pa[i] && (pr[i] == pe[i] || pr[i] == 0));
        if team3 {
            let common = life[..3].iter().copied().min().unwrap_or(0) as usize;
            let lv = [
                level_table(&m.pairs[0]),
                level_table(&m.pairs[1]),
                level_table(&m.pairs[2]),
            ];
            let [b0, b1, b2, ..] = &mut ev.best;
            let b = [
                &mut b0[0][..common],
                &mut b1[0][..common],
                &mut b2[0][..common],
            ];
            if mapped {
                let c = [
                    &cells[0][..common],
                    &cells[1][..common],
                    &cells[2][..common],
                ];
                team3_links_mapped(c, map, lv, b);
            } else {
                let y = [
                    &ev.ys[0][..common],
                    &ev.ys[1][..common],
                    &ev.ys[2][..common],
                ];
                let x = [
                    &ev.xs[0][..common],
                    &ev.xs[1][..common],
                    &ev.xs[2][..common],
                ];
                team3_links(x, y, lv, b);
            }
            for i in 0..3 {
                ev.best[i][0][common..life[i] as usize].fill(NO_LINK);
                unfilled[i] &= !1;
            }
            for (k, (i, j)) in [(0, 1), (0, 2), (1, 2)].into_iter().enumerate() {
                let len = life[i].min(life[j]) as usize;
                linked0[i] = linked0[i].max(len as u16);
                linked0[j] = linked0[j].max(len as u16);
                for s in common..len {
                    let off = if mapped {
                        map.offset(cells[i][s], cells[j][s])
                    } else {
                        ev.ys[i][s].abs_diff(ev.ys[j][s]) as usize
                            + ev.xs[i][s].abs_diff(ev.xs[j][s]) as usize
                    };
                    let c = lv[k][off & CELL_MASK];
                    ev.best[i][0][s] = fmax(ev.best[i][0][s], c);
                    ev.best[j][0][s] = fmax(ev.best[j][0][s], c);
                }
            }
        }

        // Pass 2: links, pair by pair: each step's CSI is folded into the
        // first table of each agent at once, and into any other from `cs`.
        let pairs: &[Pair] = if team3 { &[] } else { &m.pairs };
        for p in pairs.iter() {
            let (i, j) = (
                (p.i as usize).min(MAX_AGENTS - 2),
                (p.j as usize).min(MAX_AGENTS - 1),
            );
            if i >= j {
                continue;
            }
            let len = life[i].min(life[j]) as usize;
            let level = csi_table.get(p.level_offset as usize..).unwrap_or(&[]);
            let lv = level_table(p);
            let f = p.flags;
            let ti = tables(i, f & PAIR_J_EXPLORER != 0, f & PAIR_J_RELAY != 0);
            let tj = tables(j, f & PAIR_I_EXPLORER != 0, f & PAIR_I_RELAY != 0);
            // A link that folds into no table of an agent (a partner of
            // neither group, without the "anybody" group) goes to its unused table 2.
            let first = |t: u32| {
                if t == 0 {
                    2
                } else {
                    t.trailing_zeros() as usize
                }
            };
            let (fi, fj) = (first(ti), first(tj));
            if ti & 1 != 0 {
                linked0[i] = linked0[i].max(len as u16);
            }
            if tj & 1 != 0 {
                linked0[j] = linked0[j].max(len as u16);
            }
            // The other tables (1 and 2) each CSI folds into, from `cs`.
            let (more_i, more_j) = (ti & !(1 << fi) & 0b110, tj & !(1 << fj) & 0b110);
            let (lo, hi) = ev.best.split_at_mut(j);
            let (bi, bj) = (&mut lo[i], &mut hi[0]);
            let (li, lj) = (life[i] as usize, life[j] as usize);
            // Whether the first tables are written (else each table a fold
            // reads is filled first).
            let simple = more_i | more_j == 0;
            let (wi, wj) = (
                simple && unfilled[i] & 1 << fi != 0,
                simple && unfilled[j] & 1 << fj != 0,
            );
            for (k, b) in bi.iter_mut().enumerate() {
                let folded = (!wi && k == fi) || more_i & 1 << k != 0;
                if folded && unfilled[i] & 1 << k != 0 {
                    b[..li].fill(NO_LINK);
                    unfilled[i] &= !(1 << k);
                }
            }
            for (k, b) in bj.iter_mut().enumerate() {
                let folded = (!wj && k == fj) || more_j & 1 << k != 0;
                if folded && unfilled[j] & 1 << k != 0 {
                    b[..lj].fill(NO_LINK);
                    unfilled[j] &= !(1 << k);
                }
            }
            {
                let (ai, aj) = (&mut bi[fi][..len], &mut bj[fj][..len]);
                let cs = &mut ev.tmp[..len];
                let (xi, yi, xj, yj) = (
                    &ev.xs[i][..len],
                    &ev.ys[i][..len],
                    &ev.xs[j][..len],
                    &ev.ys[j][..len],
                );
                if O::LINKS {
                    let (plo, phi) = ev.partners.split_at_mut(j);
                    let (pi, pj) = (&mut plo[i][..len], &mut phi[0][..len]);
                    for s in 0..len {
                        let off = yi[s].abs_diff(yj[s]) as usize + xi[s].abs_diff(xj[s]) as usize;
                        let csi = level.get(off).copied().unwrap_or(NO_LINK);
                        cs[s] = csi;
                        ai[s] = fmax(ai[s], csi);
                        aj[s] = fmax(aj[s], csi);
                        let usable = (csi >= 0.0) as u32;
                        pi[s] |= usable << j;
                        pj[s] |= usable << i;
                    }
                } else if mapped {
                    let cells = PairCells {
                        ci: &cells[i][..len],
                        cj: &cells[j][..len],
                        map,
                    };
                    if simple {
                        match (wi, wj) {
                            (false, false) => {
                                pair_links_mapped::<false, false, OFFSET_ENTRIES>(cells, lv, ai, aj)
                            }
                            (true, false) => {
                                pair_links_mapped::<true, false, OFFSET_ENTRIES>(cells, lv, ai, aj)
                            }
                            (false, true) => {
                                pair_links_mapped::<false, true, OFFSET_ENTRIES>(cells, lv, ai, aj)
                            }
                            (true, true) => {
                                pair_links_mapped::<true, true, OFFSET_ENTRIES>(cells, lv, ai, aj)
                            }
                        }
                    } else {
                        pair_csis_mapped(cells, lv, cs);
                        for ((ai, aj), &c) in ai.iter_mut().zip(aj.iter_mut()).zip(cs.iter()) {
                            *ai = fmax(*ai, c);
                            *aj = fmax(*aj, c);
                        }
                    }
                } else if simple {
                    // Only the first tables: each step's CSI folded at once.
                    match (wi, wj) {
                        (false, false) => pair_links::<false, false>(xi, yi, xj, yj, lv, ai, aj),
                        (true, false) => pair_links::<true, false>(xi, yi, xj, yj, lv, ai, aj),
                        (false, true) => pair_links::<false, true>(xi, yi, xj, yj, lv, ai, aj),
                        (true, true) => pair_links::<true, true>(xi, yi, xj, yj, lv, ai, aj),
                    }
                } else {
                    // Each step's CSI first (for the other tables too), then
                    // the folds into the first tables.
                    pair_csis(xi, yi, xj, yj, lv, cs);
                    for ((ai, aj), &c) in ai.iter_mut().zip(aj.iter_mut()).zip(cs.iter()) {
                        *ai = fmax(*ai, c);
                        *aj = fmax(*aj, c);
                    }
                }
            }
            for g in 1..3 {
                if more_i & (1 << g) != 0 {
                    fold_max(&mut bi[g][..len], &ev.tmp[..len]);
                }
                if more_j & (1 << g) != 0 {
                    fold_max(&mut bj[g][..len], &ev.tmp[..len]);
                }
            }
            // A written table: `NO_LINK` past the link's steps.
            if wi {
                bi[fi][len..li].fill(NO_LINK);
                unfilled[i] &= !(1 << fi);
            }
            if wj {
                bj[fj][len..lj].fill(NO_LINK);
                unfilled[j] &= !(1 << fj);
            }
        }
        // Tables no link wrote.
        let any_unfilled = unfilled.iter().any(|&u| u != 0);
        for i in (0..n).filter(|_| any_unfilled) {
            let l = life[i] as usize;
            for (k, b) in ev.best[i].iter_mut().enumerate() {
                if unfilled[i] & 1 << k != 0 {
                    b[..l].fill(NO_LINK);
                }
            }
        }

        // Pass 3: VoM (with s_i as before each step's exchanges) and the
        // cooperation reward, agent by agent; the exchanges then reset s_i.
        // Steps and lifetimes are absolute: a remainder mission starts at step s0
        // with each agent's last exchanges and its whole mission's lifetime.
        let (w1, w2) = (coop.w1, coop.w2);
        let factors = coop.reward.factors();
        // Without observers the VoM factor of an ablation that drops it is
        // the table's: empty, so every lookup is 1 (`w * (1 * CSI)`, as `term`).
        let vom_factor_in_table = !O::LINKS && !factors.vom;
        let vom_real = O::LINKS || factors.vom;
        ev.reward[..max_len].fill(0.0);
        // The steps evaluated are the mission's from `from` on.
        let s0 = m.s0 + from as u16;
        for i in 0..n {
            let l = life[i] as usize;
            if !O::LINKS && pa[i] == 0 {
                // No partner: no reward, no exchange.
                continue;
            }
            if let Some(ran) = ev.ran.first_mut() {
                ran.resets[i] = if role_based {
                    [1, slot_r[i] + 1]
                } else {
                    [slot_a[i] + 1, 0]
                };
            }
            // VoM by the steps since the last exchange; 1 past the table.
            let vt: &[f32] = if vom_factor_in_table {
                &[]
            } else {
                // (The whole lifetime, absolute.)
                let lifetime = whole_life[i].saturating_add(m.s0);
                match kept_vom_table(&mut ev.vom_tables, &mut ev.vom_clock, &m.vom, lifetime) {
                    Some(t) => t,
                    None => m.vom.curve(lifetime).table(&m.vom, &mut ev.tmp),
                }
            };
            let vom_at = |d: u16| vt.get(d as usize).copied().unwrap_or(1.0);
            let (mut last_etd, mut last_relay) = if from > 0 {
                (at.last_etd[i], at.last_relay[i])
            } else {
                (m.start[i].last_etd, m.start[i].last_relay)
            };
            let be = &ev.best[i][0][..l];
            let br = &ev.best[i][slot_r[i] as usize][..l];
            // Without the role-based loop `s_i` is one sequence (`last_etd`),
            // reset by an exchange with anybody.
            let reset_etd = if role_based {
                be
            } else {
                &ev.best[i][slot_a[i] as usize][..l]
            };
            let reward_sum = &mut ev.reward[..l];
            if !O::LINKS {
                let a = FastAgent {
                    vt,
                    s0,
                    last_etd,
                    last_relay,
                    w1,
                    w2,
                    csi_factor: factors.csi,
                };
                if role_based {
                    a.reward_of::<true>(be, br, be, false, reward_sum);
                } else {
                    let one = slot_a[i] == 0;
                    // With `one`, only the steps of table 0 with a link
                    // (`be` from there on is `NO_LINK`: no term, no exchange).
                    let be = if one {
                        &be[..(linked0[i] as usize).min(l)]
                    } else {
                        be
                    };
                    a.reward_of::<false>(be, br, reset_etd, one, reward_sum);
                }
                continue;
            }
            for s in 0..l {
                let (ce, cr) = (be[s], br[s]);
                let (has_etd, has_relay) = (ce > NO_LINK, cr > NO_LINK);
                let now = s as u16 + s0;
                if reward_on && (has_etd || has_relay) || O::LINKS {
                    let vom_etd = vom_at(now.saturating_sub(last_etd));
                    let vom_relay = if role_based {
                        vom_at(now.saturating_sub(last_relay))
                    } else {
                        vom_etd
                    };
                    let mut c = 0.0f32;
                    if reward_on {
                        // `RewardFactors::term` with a reward on: `w * (VoM * CSI)`,
                        // a dropped factor replaced by 1.
                        let (ve, vr) = if vom_real && !factors.vom {
                            (1.0, 1.0)
                        } else {
                            (vom_etd, vom_relay)
                        };
                        let (fe, fr) = if factors.csi { (ce, cr) } else { (1.0, 1.0) };
                        let te = if has_etd { w1 * (ve * fe) } else { 0.0 };
                        let tr = if has_relay { w2 * (vr * fr) } else { 0.0 };
                        c = te + tr;
                    }
                    reward_sum[s] += c;
                    if O::LINKS {
                        ev.vom[i][0][s] = vom_etd;
                        ev.vom[i][1][s] = vom_relay;
                        ev.reward_i[i][s] = c;
                    }
                }
                if reset_etd[s] >= 0.0 {
                    last_etd = now;
                }
                if role_based && cr >= 0.0 {
                    last_relay = now;
                }
            }
        }
    }

    // Global rendezvous: every pair of UAVs in the mission must have a usable
    // link (every rendezvous, from the whole paths).
    let lambda = m.miss_penalty * 0.1;
    let (life, paths) = (&whole_life, &whole);
    for &s in m.rendezvous.iter() {
        let s = s as usize;
        if s >= whole_len {
            break;
        }
        let mut missed = false;
        let mut shortfall = 0.0f32;
        for p in m.pairs.iter() {
            let (i, j) = (
                (p.i as usize).min(MAX_AGENTS - 1),
                (p.j as usize).min(MAX_AGENTS - 1),
            );
            if p.flags & PAIR_UAVS == 0 || s >= life[i].min(life[j]) as usize {
                continue;
            }
            let cell = |i: usize| m.grid.xy(paths[i].get(s).copied().unwrap_or(0));
            let ((xi, yi), (xj, yj)) = (cell(i), cell(j));
            let (dx, dy) = (xi.abs_diff(xj), yi.abs_diff(yj));
            let csi =
                csi_table[(p.level_offset as usize + dy as usize * w + dx as usize).min(last_csi)];
            if csi < 0.0 {
                missed = true;
                let margin = m
                    .link
                    .margin(m.offset_distance_m(dx, dy, m.level_diff(i, j)));
                if margin < 0.0 {
                    shortfall -= margin;
                }
            }
        }
        if missed {
            out.missed_rendezvous += 1;
            out.penalty += m.miss_penalty + lambda * shortfall;
        }
    }

    // Pass 4: the objective, in step order, from the sums before `from`.
    // Without observers each step's `discount * POC_s` is left in `gain`
    // ([`PlanPrefix::keep`] takes the sums again from it).
    if from > 0 {
        (out.e, out.j) = (at.e, at.j);
    }
    let keep = RESUME && !O::LINKS;
    let steps = m.discount[from..whole_len]
        .iter()
        .zip(&mut ev.gain[..max_len]);
    if reward_on {
        for ((&d, g), &r) in steps.zip(&ev.reward[..max_len]) {
            let dp = d * *g;
            if keep {
                *g = dp;
            }
            out.e += dp;
            out.j += dp * (1.0 + r);
        }
    } else {
        for (&d, g) in steps {
            let dp = d * *g;
            if keep {
                *g = dp;
            }
            out.e += dp;
            out.j += dp;
        }
    }

    if O::LINKS {
        let mut v = StepValues {
            active: [false; MAX_AGENTS],
            cell: [0; MAX_AGENTS],
            vom_etd: [f32::NAN; MAX_AGENTS],
            vom_relay: [f32::NAN; MAX_AGENTS],
            csi_etd: [NO_LINK; MAX_AGENTS],
            csi_relay: [NO_LINK; MAX_AGENTS],
            csi: [NO_LINK; MAX_AGENTS],
            reward: [0.0; MAX_AGENTS],
            partners: [0; MAX_AGENTS],
            reports: [0; MAX_AGENTS],
        };
        for s in 0..max_len {
            for i in 0..n {
                let active = s < life[i] as usize;
                v.active[i] = active;
                if !active {
                    v.vom_etd[i] = f32::NAN;
                    v.vom_relay[i] = f32::NAN;
                    v.csi_etd[i] = NO_LINK;
                    v.csi_relay[i] = NO_LINK;
                    v.csi[i] = NO_LINK;
                    v.reward[i] = 0.0;
                    v.partners[i] = 0;
                    continue;
                }
                v.cell[i] = (ev.ys[i][s] as usize + ev.xs[i][s] as usize) as Cell;
                v.vom_etd[i] = ev.vom[i][0][s];
                v.vom_relay[i] = ev.vom[i][1][s];
                v.csi_etd[i] = ev.best[i][0][s];
                v.csi_relay[i] = ev.best[i][1][s];
                v.csi[i] = ev.best[i][2][s];
                v.reward[i] = ev.reward_i[i][s];
                v.partners[i] = ev.partners[i][s];
                v.reports[i] += ev.partners[i][s].count_ones();
            }
            obs.step(m, s, ev.gain[s], &v);
        }
    }
    // Every term is bounded for a validated mission (POC, discount, VoM and
    // CSI within [-1, 1], weights within 1e6, finite margins), so the
    // objective and the penalty are finite; the fuzzers check it here.
    debug_assert!(
        out.j.is_finite() && out.penalty.is_finite(),
        "a non-finite objective: {out:?}"
    );
    out
}

/// One step of SPEC sections 5 and 7: every active explorer's own visit
/// of its cell, then the step's simultaneous exchanges.
/// `active[i]`, `cell[i]` and `partners[i]`: agent `i`'s state at the step.
fn record_step(k: &mut Knowledge, m: &Mission, active: &[bool], cell: &[Cell], partners: &[u32]) {
    let n = m.agents.len().min(MAX_AGENTS);
    for (i, a) in m.agents.iter().enumerate().take(n) {
        if active[i] && a.explorer {
            let c = (cell[i] as usize).min(MAX_CELLS - 1);
            k.hc[i][i][c] = k.hc[i][i][c].saturating_add(1);
        }
    }
    k.exchange(&partners[..n], m.grid.len());
}

/// `EAK_i`: mean over valid cells of `P_detect(i, c)`, summed in cell
/// order. The visits agent `i` knows of ([`Knowledge::known_visits`]) are
/// added up row by row over a run of [`EAK_RUN`] cells first (contiguous
/// reads, a loop the compiler vectorises; a sum of integers in any order is
/// the same sum), then each valid cell's probability is added in order.
fn eak(k: &Knowledge, m: &Mission, i: usize) -> f32 {
    let n = m.agents.len().min(MAX_AGENTS);
    let cells = m.grid.len().min(MAX_CELLS);
    let Some(rows) = k.hc.get(i) else {
        return 0.0;
    };
    let mut sum = 0.0f32;
    let mut known = [0u16; EAK_RUN];
    let mut lo = 0;
    while lo < cells {
        let hi = (lo + EAK_RUN).min(cells);
        let run = &mut known[..hi - lo];
        run.fill(0);
        for row in rows.iter().take(n) {
            for (v, &h) in run.iter_mut().zip(&row[lo..hi]) {
                *v += u16::from(h);
            }
        }
        for (c, &v) in (lo..hi).zip(run.iter()) {
            if m.grid.is_valid(c as Cell) {
                sum += m.sensor.p_detect(v);
            }
        }
        lo = hi;
    }
    sum / m.grid.n_valid() as f32
}

/// Cells of one run of [`eak`] (its counts: 512 B on the stack).
const EAK_RUN: usize = 256;
const _: () = assert!(
    MAX_AGENTS * u8::MAX as usize <= u16::MAX as usize,
    "a cell's known visits fit a u16"
);

/// Merges knowledge step by step (up to `last_step`, inclusive) and, with a
/// visitor, shows it every step with its EAK. One observer type for
/// [`metrics_with`] and [`knowledge_at`], so the step loop is compiled once
/// for both (flash on a microcontroller).
struct KnowledgeObserver<'k, 'v> {
    /// The knowledge the steps' exchanges build (`EAK` of each step), or
    /// none: the steps only, `eak` NaN ([`visit_steps`]).
    k: Option<&'k mut Knowledge>,
    last_step: usize,
    visitor: Option<&'v mut dyn FnMut(&StepRecord)>,
}

impl Observer for KnowledgeObserver<'_, '_> {
    const LINKS: bool = true;
    fn step(&mut self, m: &Mission, s: usize, poc_gain: f32, v: &StepValues) {
        if s > self.last_step {
            return;
        }
        if let Some(k) = self.k.as_deref_mut() {
            record_step(k, m, &v.active, &v.cell, &v.partners);
        }
        let Some(visitor) = self.visitor.as_mut() else {
            return;
        };
        let n = m.agents.len().min(MAX_AGENTS);
        let undefined = |x: f32| if x > NO_LINK { x } else { f32::NAN };
        let mut agents = [AgentStep::default(); MAX_AGENTS];
        for (i, a) in agents.iter_mut().enumerate().take(n) {
            *a = AgentStep {
                active: v.active[i],
                cell: v.cell[i],
                vom_etd: v.vom_etd[i],
                vom_relay: v.vom_relay[i],
                csi_etd: undefined(v.csi_etd[i]),
                csi_relay: undefined(v.csi_relay[i]),
                csi: undefined(v.csi[i]),
                reward: v.reward[i],
                partners: v.partners[i],
                eak: self.k.as_deref().map_or(f32::NAN, |k| eak(k, m, i)),
                reports: v.reports[i],
            };
        }
        visitor(&StepRecord {
            step: s as u16,
            poc_gain,
            agents: &agents[..n],
        });
    }
}

/// Every metric of SPEC section 13 for one plan.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Metrics {
    /// The objective `J` (rendezvous penalty excluded).
    pub j: f32,
    /// `E`: the objective without cooperation.
    pub e: f32,
    /// `TPOC`: probability the target is found, percent.
    pub tpoc: f32,
    /// `EP`: fraction of valid cells visited by explorers.
    pub ep: f32,
    /// `ETR`: reports of all explorers.
    pub etr: u32,
    /// `EART`: mean over explorers of `L_i / Rp_i` (`L_i` without reports), steps.
    pub eart: f32,
    /// `ETAK`: mean over all agents of `EAK_i` at the end of the mission.
    pub etak: f32,
    /// `EIK`: mean over valid cells of the least detection probability any agent knows at the end.
    pub eik: f32,
    /// Global-rendezvous penalty.
    pub penalty: f32,
    /// Missed global-rendezvous steps.
    pub missed_rendezvous: u16,
    /// Lifetime of each UAV, steps (= its path length).
    pub lifetimes: Vec<u16, MAX_AGENTS>,
    /// Energy used by each UAV, units.
    pub energy_used: Vec<f32, MAX_AGENTS>,
    /// Reports `Rp_i` of each agent (mission order).
    pub reports: Vec<u32, MAX_AGENTS>,
}

/// Validates `plan`, evaluates it exactly and computes every metric; `visitor`
/// sees each step (VoM, CSI, EAK, exchanges). `knowledge` is working memory
/// (cleared first) and holds the final knowledge on return. Uses about 60 KiB
/// of stack for an [`Evaluator`]; see [`metrics_with`] to pass one in.
pub fn metrics(
    m: &Mission,
    plan: &Plan,
    knowledge: &mut Knowledge,
    visitor: &mut dyn FnMut(&StepRecord),
) -> Result<Metrics> {
    let mut ev = Evaluator::new();
    metrics_with(m, plan, knowledge, &mut ev, visitor)
}

/// Validates `plan` and shows `visitor` each step of its exact evaluation
/// (VoM, CSI, exchanges, as [`metrics_with`] does) without building the
/// knowledge: every `eak` is NaN. For what depends on the links only (the
/// last exchanges of a flight meeting), at a fraction of the cost (the
/// knowledge merges are most of an evaluation's with many agents).
pub fn visit_steps(
    m: &Mission,
    plan: &Plan,
    evaluator: &mut Evaluator,
    visitor: &mut dyn FnMut(&StepRecord),
) -> Result<()> {
    m.validate_plan(plan)?;
    let mut obs = KnowledgeObserver {
        k: None,
        last_step: usize::MAX,
        visitor: Some(visitor),
    };
    run(m, plan, evaluator, &mut obs, None);
    Ok(())
}

/// [`metrics`] with caller-provided evaluation memory (for small stacks).
pub fn metrics_with(
    m: &Mission,
    plan: &Plan,
    knowledge: &mut Knowledge,
    evaluator: &mut Evaluator,
    visitor: &mut dyn FnMut(&StepRecord),
) -> Result<Metrics> {
    let energy = m.validate_plan(plan)?;
    knowledge.clear();
    let mut tpoc = 0.0f32;
    let mut reports = [0u32; MAX_AGENTS];
    let mut wrap = |r: &StepRecord| {
        tpoc += r.poc_gain;
        for (i, a) in r.agents.iter().enumerate() {
            reports[i] = a.reports;
        }
        visitor(r)
    };
    let obj = {
        let mut obs = KnowledgeObserver {
            k: Some(knowledge),
            last_step: usize::MAX,
            visitor: Some(&mut wrap),
        };
        run(m, plan, evaluator, &mut obs, None)
    };
    let n = m.agents.len();
    let (life, _) = lifetimes(m, plan);
    let mut out = Metrics {
        j: obj.j,
        e: obj.e,
        tpoc: tpoc * 100.0,
        penalty: obj.penalty,
        missed_rendezvous: obj.missed_rendezvous,
        energy_used: energy,
        ..Metrics::default()
    };
    // Coverage: a cell is visited iff some explorer's own count is positive.
    let mut visited = 0usize;
    let mut eik = 0.0f32;
    for c in 0..m.grid.len() {
        if !m.grid.is_valid(c as Cell) {
            continue;
        }
        if (0..n).any(|i| m.agents[i].explorer && knowledge.hc[i][i][c] > 0) {
            visited += 1;
        }
        let mut least = f32::INFINITY;
        for i in 0..n {
            least = least.min(m.sensor.p_detect(knowledge.known_visits(i, c as Cell, n)));
        }
        eik += least;
    }
    let nv = m.grid.n_valid() as f32;
    out.ep = visited as f32 / nv;
    out.eik = eik / nv;
    let mut etak = 0.0f32;
    for i in 0..n {
        etak += eak(knowledge, m, i);
    }
    out.etak = etak / n as f32;
    let mut eart = 0.0f32;
    let mut explorers = 0u32;
    for (i, a) in m.agents.iter().enumerate() {
        let _ = out.reports.push(reports[i]);
        if a.explorer {
            explorers += 1;
            out.etr += reports[i];
            let l = life[i] as f32;
            eart += if reports[i] == 0 {
                l
            } else {
                l / reports[i] as f32
            };
            let _ = out.lifetimes.push(life[i]);
        }
    }
    out.eart = eart / explorers.max(1) as f32;
    Ok(out)
}

/// What every agent knows after the exchanges of step `step` when the team
/// flies `plan` (SPEC sections 5 and 7): the knowledge a UAV holds at a
/// rendezvous in the middle of the mission, the input of a replan there
/// ([`crate::plan::replan()`]). Steps count from the mission's first step; a
/// `step` at or past the end gives the end of the plan (what [`metrics`]
/// leaves in its table).
///
/// Validates `plan` first (the error names the problem; `knowledge` is then
/// untouched). `knowledge` is cleared and filled; `evaluator` is working
/// memory, as in [`metrics_with`]. Takes about as long as one exact
/// evaluation.
pub fn knowledge_at(
    m: &Mission,
    plan: &Plan,
    step: u16,
    knowledge: &mut Knowledge,
    evaluator: &mut Evaluator,
) -> Result<()> {
    m.validate_plan(plan)?;
    knowledge.clear();
    let mut obs = KnowledgeObserver {
        k: Some(knowledge),
        last_step: step as usize,
        visitor: None,
    };
    run(m, plan, evaluator, &mut obs, None);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn link_tests_on_bits_agree_with_the_float_compares() {
        // Every kind of float a best-CSI table can hold (NO_LINK, CSIs in
        // [-1, 1], both zeros) and the rest of the line, NaN excepted: the
        // bit compares are `x > -2.0` and `x >= 0.0`.
        let below = |x: f32| f32::from_bits(x.to_bits() + 1); // one ulp further from 0
        let special = [
            NO_LINK,
            below(NO_LINK),
            f32::from_bits(NO_LINK.to_bits() - 1),
            -1.0,
            1.0,
            0.0,
            -0.0,
            f32::from_bits(1),
            f32::from_bits(0x8000_0001),
            f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::MAX,
            f32::MIN,
            0.25,
            -0.25,
            -3.0,
        ];
        let line = (0..2000).map(|k| -2.5 + k as f32 * 0.0025);
        for x in special.into_iter().chain(line) {
            assert_eq!(above_no_link(x), x > NO_LINK, "{x:e}");
            assert_eq!(usable(x), x >= 0.0, "{x:e}");
        }
    }

    /// Grid shapes (width, height) of the offset tables' tests: square,
    /// wide, tall, one row, one column, one cell.
    const GRID_SHAPES: [(usize, usize); 7] = [
        (1, 1),
        (16, 16),
        (5, 3),
        (3, 7),
        (256, 1),
        (1, 256),
        (13, 19),
    ];

    #[test]
    fn cell_map_gives_the_cell_offsets() {
        // The rotated table read at the positions' difference modulo its
        // length, for every pair of cells: |dy| width + |dx|, worked out directly.
        let (mut t, mut pos) = ([u16::MAX; 4 * 256], [u16::MAX; 256]);
        for (w, h) in GRID_SHAPES {
            fill_cell_map(&mut t, &mut pos, w, h);
            for ci in 0..w * h {
                for cj in (0..w * h).step_by(5) {
                    let d = (pos[ci] as usize).wrapping_sub(pos[cj] as usize) & (t.len() - 1);
                    let want = (ci / w).abs_diff(cj / w) * w + (ci % w).abs_diff(cj % w);
                    assert_eq!(t[d] as usize, want, "{w} x {h}: cells {ci}, {cj}");
                }
            }
        }
    }

    #[test]
    fn mapped_links_equal_the_computed_ones() {
        // The kernels with an offset table (bare metal) against those that
        // compute |dy| width + |dx|, on random cells of a few grids: the same
        // CSIs, maxima and writes, bit for bit.
        use rand_core::{Rng, SeedableRng};
        let mut r = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(12);
        let (mut t, mut pos) = ([0u16; 4 * 256], [0u16; MAX_CELLS]);
        let mut lvs = [[0.0f32; MAX_CELLS]; 3];
        for (w, h) in [(16usize, 16usize), (5, 3), (1, 7), (13, 19), (256, 1)] {
            if w * h > MAX_CELLS {
                continue;
            }
            fill_cell_map(&mut t, &mut pos, w, h);
            for lv in lvs.iter_mut() {
                for x in lv.iter_mut() {
                    *x = (r.next_u32() % 2001) as f32 / 1000.0 - 1.0;
                }
                lv[(r.next_u32() % 4) as usize] = -0.0;
            }
            let map = CellMap {
                pos: &pos,
                offsets: &t,
            };
            let len = 40;
            let mut cells = [[0 as Cell; 40]; 3];
            for c in cells.iter_mut().flatten() {
                *c = (r.next_u32() as usize % (w * h)) as Cell;
            }
            let xs = cells.map(|p| p.map(|c| c % w as u16));
            let ys = cells.map(|p| p.map(|c| c - c % w as u16));
            let init = |k: u32| {
                core::array::from_fn::<f32, 40, _>(|s| ((s as u32 * 7 + k) % 5) as f32 * 0.5 - 1.5)
            };
            // Three agents.
            let (mut a, mut b) = ([[0.0f32; 40]; 3], [[0.0f32; 40]; 3]);
            let lv3 = [&lvs[0], &lvs[1], &lvs[2]];
            let [a0, a1, a2] = &mut a;
            team3_links_mapped(
                [&cells[0][..], &cells[1], &cells[2]],
                map,
                lv3,
                [a0, a1, a2],
            );
            let [b0, b1, b2] = &mut b;
            let (x, y) = ([&xs[0][..], &xs[1], &xs[2]], [&ys[0][..], &ys[1], &ys[2]]);
            team3_links(x, y, lv3, [b0, b1, b2]);
            assert_eq!(
                a.map(|v| v.map(f32::to_bits)),
                b.map(|v| v.map(f32::to_bits)),
                "{w} x {h}"
            );
            // One pair, each way of writing and folding, and its CSIs alone.
            let pc = || PairCells {
                ci: &cells[0],
                cj: &cells[1],
                map,
            };
            macro_rules! both {
                ($ci:literal, $cj:literal) => {{
                    let (mut ai, mut aj, mut bi, mut bj) = (init(0), init(1), init(0), init(1));
                    pair_links_mapped::<$ci, $cj, 1024>(pc(), &lvs[0], &mut ai, &mut aj);
                    pair_links::<$ci, $cj>(
                        &xs[0], &ys[0], &xs[1], &ys[1], &lvs[0], &mut bi, &mut bj,
                    );
                    assert_eq!(ai.map(f32::to_bits), bi.map(f32::to_bits), "{w} x {h}");
                    assert_eq!(aj.map(f32::to_bits), bj.map(f32::to_bits), "{w} x {h}");
                }};
            }
            both!(false, false);
            both!(true, false);
            both!(false, true);
            both!(true, true);
            let (mut ca, mut cb) = ([0.0f32; 40], [0.0f32; 40]);
            pair_csis_mapped(pc(), &lvs[2], &mut ca[..len]);
            pair_csis(&xs[0], &ys[0], &xs[1], &ys[1], &lvs[2], &mut cb[..len]);
            assert_eq!(ca.map(f32::to_bits), cb.map(f32::to_bits), "{w} x {h}");
        }
    }

    #[test]
    fn offset_table_gives_the_cell_offsets() {
        // Every pair of cells of a few grid shapes: the table's entry at the
        // positions' difference is |dy| width + |dx|, worked out directly.
        let mut t = [u16::MAX; 4 * 256];
        for (w, h) in GRID_SHAPES {
            t.fill(u16::MAX);
            fill_offsets(&mut t, w, h);
            let bias = offsets_bias(w, h);
            for (xi, yi) in (0..w).flat_map(|x| (0..h).map(move |y| (x, y))) {
                for (xj, yj) in (0..w).flat_map(|x| (0..h).map(move |y| (x, y))).step_by(7) {
                    let pi = offset_position(xi as u16, yi as u16, w) as usize;
                    let pj = offset_position(xj as u16, yj as u16, w) as usize;
                    let want = yi.abs_diff(yj) * w + xi.abs_diff(xj);
                    assert_eq!(
                        t[pi + bias - pj] as usize,
                        want,
                        "{w} x {h}: ({xi}, {yi}) ({xj}, {yj})"
                    );
                }
            }
        }
    }
}
