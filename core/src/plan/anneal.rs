//! Simulated annealing, one chain (SPEC section 11).

use crate::capacity::{MAX_AGENTS, MAX_CELLS, MAX_STEPS, MAX_VISITS};
use crate::error::Result;
use crate::evaluate::{Evaluator, IncrementalEvaluator, Objective, PlanChange};
use crate::mission::Mission;
use crate::path::{Path, Plan};
use crate::plan::attraction::{check_rendezvous, initial_plan, meeting_plan, AttractionScratch};
use crate::plan::group::{self, Commitments};
use crate::plan::moves::{self, below, unit, VisitDelta, MOVES};
use crate::plan::stream::jump_by;
use crate::plan::{PlannerConfig, Schedule};
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro128PlusPlus;

/// Entries of the chain's gain table (the gain of a further visit of each of
/// [`MAX_CELLS`] cells, then `pod * (1 - pod)^k` for each visit count below
/// [`MAX_VISITS`], [`moves::fill_gains`]) and steps of its direction tables:
/// none on bare-metal targets and with the `small` capacities (the repair
/// then computes gains and directions as it goes; the same results), whose
/// memory they would grow by about 2 KiB.
const TABLE_CELLS: usize = if cfg!(any(target_os = "none", feature = "small")) {
    0
} else {
    MAX_CELLS + MAX_VISITS
};
/// See [`TABLE_CELLS`].
const TABLE_STEPS: usize = if cfg!(any(target_os = "none", feature = "small")) {
    0
} else {
    MAX_STEPS
};

/// The chains' pseudo-random generator: xoshiro128++ (32-bit operations,
/// fast on a Cortex-M4), seeded with `seed_from_u64(seed)` and advanced by
/// `chain` jumps of 2^64 steps for chain `chain`.
pub type ChainRng = Xoshiro128PlusPlus;

/// The random stream of chain `chain` for `seed`: `seed_from_u64(seed)`
/// advanced by `chain` jumps of 2^64 steps, exactly the stream of `chain`
/// calls of `jump()`, in O(log chain) work: one jump polynomial of 128
/// steps per set bit of `chain` ([`crate::plan::stream`]), so at most 12
/// jumps' work below [`crate::MAX_CHAINS`] instead of `chain` jumps.
pub fn chain_rng(seed: u64, chain: u32) -> ChainRng {
    let r = ChainRng::seed_from_u64(seed);
    if chain == 0 {
        r
    } else {
        jump_by(&r, chain)
    }
}

/// Candidates chain `chain` may evaluate: `floor(B / N)`, plus one for the
/// first `B mod N` chains (unbounded without a budget). With `B < N` the
/// chains from `B` on get 0: they take no part in the run
/// ([`PlannerConfig::active_chains`]).
pub fn chain_budget(cfg: &PlannerConfig, chain: u32) -> u64 {
    match cfg.budget {
        None => u64::MAX,
        Some(b) => {
            let n = cfg.chains.max(1) as u64;
            b / n + u64::from((chain as u64) < b % n)
        }
    }
}

/// Candidates of a chain's budget that pay for one more attraction draw of its
/// start ([`start_draws`]).
pub const CANDIDATES_PER_START_DRAW: u64 = 625;

/// The most attraction draws a chain's start is chosen from ([`start_draws`]).
pub const MAX_START_DRAWS: u64 = 32;

/// Attraction plans chain `chain` of `cfg` draws for its start, one after the
/// other from its stream, starting from the best by score (ties: the earlier
/// draw): 1 without a budget (the paper's start), else
/// `clamp(B_c / 625, 1, 32)` for the chain's budget `B_c` ([`chain_budget`]).
/// A short search depends most on its start: on environment A, 20,000
/// candidates in one chain reach a mean `J` of 0.70 from one draw and 0.72 from
/// 32 (README, "Planning with a budget"). The draws are not candidates of the
/// budget; each costs about as much as 36 candidates there.
pub fn start_draws(cfg: &PlannerConfig, chain: u32) -> u64 {
    match cfg.budget {
        None => 1,
        Some(_) => (chain_budget(cfg, chain) / CANDIDATES_PER_START_DRAW).clamp(1, MAX_START_DRAWS),
    }
}

/// Valid cells of the missions the paper's temperatures were set for
/// (environments A and B, 16 x 16): their budgeted chains keep those
/// temperatures exactly ([`temperature_scale`]).
pub const PAPER_VALID_CELLS: usize = 256;

/// The factor a chain with a budget multiplies its schedule's temperatures by
/// (`T_init` and so every level's, `T_end` too; the levels stay the
/// schedule's): `r^(3/2)` with `r = 256 / n` for a mission of `n` valid cells,
/// `r` clamped to `[1/16, 4]` (so the factor to `[1/64, 8]`); exactly 1 for
/// 256 cells, and 1 without a budget (the paper's search, byte for byte).
///
/// Why: a move changes `J` by about the probability of the cells it visits
/// anew, and that falls with the mission's size (the POC is spread over more
/// cells), so the paper's temperatures, set for 256 cells, accept too much on
/// a larger mission. Measured at 20,000 candidates (README, "Planning with a
/// budget"): 24 x 24, 32 x 32 and `examples/real-size.toml` (858 cells)
/// plan 4-5 % better; 8 x 8 and 12 x 12 about 1 % better.
pub fn temperature_scale(m: &Mission, budget: Option<u64>) -> f32 {
    let n = m.grid().n_valid();
    if budget.is_none() || n == 0 {
        return 1.0;
    }
    let r = (PAPER_VALID_CELLS as f32 / n as f32).clamp(1.0 / 16.0, 4.0);
    r * libm::sqrtf(r)
}

/// Candidates chain `chain` of `cfg` evaluates: its share of the budget
/// ([`chain_budget`]) when there is one, the whole schedule
/// (`levels * per_level`) without. The chain's schedule is fitted to this
/// number (SPEC section 11, [`level_of`]).
pub fn chain_candidates(cfg: &PlannerConfig, chain: u32) -> u64 {
    match cfg.budget {
        None => cfg.schedule.candidates(),
        Some(_) => chain_budget(cfg, chain),
    }
}

/// Temperature level of candidate `n` (0-based) of a chain that evaluates
/// `candidates` candidates over `levels` levels: `floor(n * levels /
/// candidates)`, in u128 (no overflow for any `n`, `candidates` up to
/// `u64::MAX`). 0 when `candidates` is 0. With `candidates = levels *
/// per_level` this is `floor(n / per_level)`, the paper's schedule.
pub fn level_of(n: u64, levels: u32, candidates: u64) -> u32 {
    if candidates == 0 {
        return 0;
    }
    let l = (n as u128 * levels as u128) / candidates as u128;
    l.min(u32::MAX as u128) as u32
}

/// First candidate (0-based) of level `level` in a chain of `candidates`
/// candidates over `levels` levels: the least `n` with
/// `n * levels >= level * candidates`, i.e. `ceil(level * candidates /
/// levels)` (saturating at `u64::MAX`; `u64::MAX` when `levels` is 0).
pub fn level_start(level: u32, levels: u32, candidates: u64) -> u64 {
    if levels == 0 {
        return u64::MAX;
    }
    let num = level as u128 * candidates as u128;
    let n = num.div_ceil(levels as u128);
    n.min(u64::MAX as u128) as u64
}

/// The smallest positive draw of [`moves::unit`] (24 random bits): `2^-24`.
pub(crate) const SMALLEST_DRAW: f32 = 1.0 / 16_777_216.0;

/// An exponent at or below which `e^x` is below [`SMALLEST_DRAW`]: `e^-17`
/// is 4.14e-8, and `libm::expf` is within one unit in the last place of it
/// (the test `no_exponential_below_the_floor_reaches_the_smallest_draw`
/// checks every `f32` from here down to where `expf` is 0).
pub(crate) const METROPOLIS_FLOOR: f32 = -17.0;

/// Metropolis acceptance of a worse candidate (SPEC section 11): whether the
/// draw `u` ([`moves::unit`]) is below `e^x`, `x = (J_new - J) / T`. Where
/// `x <= -17` every positive draw is at least `2^-24`, above `e^x`, so the
/// answer is no without computing the exponential; only a draw of 0 needs
/// it. The same answer as `u < libm::expf(x)` for every `u` and `x`: at the
/// cold end of the schedule most worse candidates are there (on
/// environment A the exponential was 2 % of a chain's perf samples; it is
/// now called a quarter as often).
#[inline]
pub(crate) fn metropolis(u: f32, x: f32) -> bool {
    if x <= METROPOLIS_FLOOR && u >= SMALLEST_DRAW {
        return false;
    }
    u < libm::expf(x)
}

/// Whether a chain is still running.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// More candidates to evaluate.
    Running,
    /// The schedule or the chain's budget is spent.
    Done,
}

/// What one call of [`Chain::run`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ChainStatus {
    /// Candidates evaluated in this call.
    pub ran: u64,
    /// State after the call.
    pub state: State,
}

/// One annealing chain with all its memory inline (1,435,208 B on x86-64 at
/// the default capacity, 45,048 B with `small`; most of it the incremental
/// evaluator's cache, which bare-metal targets do not carry; 32 KiB and
/// 1.5 KiB of it are the commitments of a group replan, 64 KiB the repair's
/// gain table (with the sensor's `pod * (1 - pod)^k`) and direction tables,
/// which neither `small` nor bare-metal targets carry).
pub struct Chain {
    current: Plan,
    candidate: Plan,
    best: Plan,
    cur: Objective,
    best_obj: Objective,
    initial: Objective,
    rng: ChainRng,
    schedule: Schedule,
    temperature: f32,
    level: u32,
    levels: u32,
    /// First candidate of level `level + 1` ([`level_start`]).
    next_level_at: u64,
    /// Candidates the chain evaluates; the schedule is fitted to them.
    budget: u64,
    evaluated: u64,
    fixed_start: [bool; MAX_AGENTS],
    /// The current plan's evaluation, cached; candidates are evaluated from it.
    evaluator: IncrementalEvaluator,
    /// Team visit counts of the current plan (all UAVs, all cells), for the repair.
    visits: [u16; MAX_CELLS],
    /// The gain a further visit of each cell would bring with `visits`, then
    /// the sensor's `pod * (1 - pod)^k` ([`moves::fill_gains`]), read by the
    /// repair's extension.
    gains: [f32; TABLE_CELLS],
    /// Direction of each UAV's current path into each of its cells (index
    /// into [`crate::grid::DIRECTIONS`]; from cell 1 on), for the first
    /// `energy_ok[u]` cells: a move that shifts a path tells the repair the
    /// directions it keeps.
    dirs: [[u8; TABLE_STEPS]; MAX_AGENTS],
    /// The candidate's directions from cell `cand_energy_from[u]` on.
    cand_dirs: [[u8; TABLE_STEPS]; MAX_AGENTS],
    /// Energy of each UAV's current path through each cell, units
    /// ([`moves::path_energies`]), for the first `energy_ok[u]` cells: the
    /// repair sums a candidate's energy from its first changed cell on only.
    energy: [[f32; MAX_STEPS]; MAX_AGENTS],
    energy_ok: [u16; MAX_AGENTS],
    /// The candidate's energies from cell `cand_energy_from[u]` on.
    cand_energy: [[f32; MAX_STEPS]; MAX_AGENTS],
    cand_energy_from: [u16; MAX_AGENTS],
    /// The cells the candidate's repair cut off its changed path (a move of
    /// one UAV), to put the visit counts back on a reject.
    cut: Path,
    init: AttractionScratch,
    state: State,
    /// The UAVs the moves may change (bit per UAV; `u32::MAX`: every UAV).
    movable: u32,
    /// Whether `commits` is a constraint of the run (group replanning).
    constrained: bool,
    /// Links a candidate must keep (group replanning, [`Chain::constrain`]).
    commits: Commitments,
    /// Agent index of each UAV, for `commits`.
    agent_of: [u8; MAX_AGENTS],
}

impl Default for Chain {
    fn default() -> Self {
        Chain::new()
    }
}

impl Chain {
    /// An idle chain; call [`Chain::start`].
    #[inline(always)]
    pub fn new() -> Chain {
        Chain {
            // First: built after the others, LLVM built the commitments in a
            // stack temporary (2.1 KB more stack at `nart_planner_init` on
            // the Cortex-M4); first, they are written in place.
            commits: Commitments::new(),
            current: Plan::new(),
            candidate: Plan::new(),
            best: Plan::new(),
            cur: Objective {
                j: 0.0,
                e: 0.0,
                penalty: 0.0,
                missed_rendezvous: 0,
            },
            best_obj: Objective {
                j: 0.0,
                e: 0.0,
                penalty: 0.0,
                missed_rendezvous: 0,
            },
            initial: Objective {
                j: 0.0,
                e: 0.0,
                penalty: 0.0,
                missed_rendezvous: 0,
            },
            rng: ChainRng::from_seed([1; 16]),
            schedule: Schedule::PAPER,
            temperature: 0.0,
            level: 0,
            levels: 0,
            next_level_at: 0,
            budget: 0,
            evaluated: 0,
            fixed_start: [false; MAX_AGENTS],
            evaluator: IncrementalEvaluator::new(),
            visits: [0; MAX_CELLS],
            gains: [0.0; TABLE_CELLS],
            dirs: [[0; TABLE_STEPS]; MAX_AGENTS],
            cand_dirs: [[0; TABLE_STEPS]; MAX_AGENTS],
            energy: [[0.0; MAX_STEPS]; MAX_AGENTS],
            energy_ok: [0; MAX_AGENTS],
            cand_energy: [[0.0; MAX_STEPS]; MAX_AGENTS],
            cand_energy_from: [0; MAX_AGENTS],
            cut: Path::new(),
            init: AttractionScratch::new(),
            state: State::Done,
            movable: u32::MAX,
            constrained: false,
            agent_of: [0; MAX_AGENTS],
        }
    }

    /// Starts chain `index` of `cfg` from its attraction plan, which meets every
    /// global rendezvous of `m` (SPEC section 9). Errors: a bad `cfg`, or
    /// rendezvous no plan can meet ([`Error::RendezvousUnmeetable`](crate::Error::RendezvousUnmeetable),
    /// see [`Chain::check_rendezvous`]).
    pub fn start(&mut self, m: &Mission, cfg: &PlannerConfig, index: u32) -> Result<()> {
        cfg.validate()?;
        self.check_rendezvous(m)?;
        self.rng = chain_rng(cfg.seed, index);
        initial_plan(m, &mut self.rng, &mut self.current, &mut self.init);
        let draws = start_draws(cfg, index);
        if draws > 1 {
            // The best of the chain's draws (the candidate plan as their memory).
            let mut best = self.evaluator.objective(m, &self.current).score();
            for _ in 1..draws {
                initial_plan(m, &mut self.rng, &mut self.candidate, &mut self.init);
                let score = self.evaluator.objective(m, &self.candidate).score();
                if score > best {
                    best = score;
                    self.current.clone_from(&self.candidate);
                }
            }
        }
        let scale = temperature_scale(m, cfg.budget);
        self.start_from_current(m, &cfg.schedule, chain_candidates(cfg, index), scale);
        Ok(())
    }

    /// Checks that the global rendezvous of `m` can be met at all
    /// ([`crate::plan::attraction::check_rendezvous`]), with
    /// the chain's working memory. Missions without rendezvous pass.
    pub fn check_rendezvous(&mut self, m: &Mission) -> Result<()> {
        check_rendezvous(m, &mut self.init)
    }

    /// Starts from `plan` (which must be valid for `m`) instead of an attraction
    /// plan, to evaluate `budget` candidates: the whole temperature schedule is
    /// fitted to them (SPEC section 11; [`chain_candidates`] gives a chain's
    /// number, `schedule.candidates()` the paper's schedule), its temperatures
    /// times `scale` ([`temperature_scale`]; 1: the schedule's).
    pub fn start_from(
        &mut self,
        m: &Mission,
        plan: &Plan,
        schedule: &Schedule,
        rng: ChainRng,
        budget: u64,
        scale: f32,
    ) {
        self.rng = rng;
        self.current.clone_from(plan);
        self.start_from_current(m, schedule, budget, scale);
    }

    /// A replan's chain 0 (without frozen UAVs): starts from `rest` (which
    /// must be valid for `m`), with `meeting_starts` (a budgeted replan) the
    /// best, by score, of it and the meeting starts of `m` (ties: `rest`,
    /// then the earlier start, [`crate::plan::replan::meeting_steps`]); then,
    /// when that misses a global rendezvous of `m`, the start that meets them
    /// if it scores higher ([`Chain::meet_mandated`]); to evaluate `budget`
    /// candidates at the schedule's temperatures times `scale`. Returns the
    /// objective of `rest`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn start_from_rest(
        &mut self,
        m: &Mission,
        rest: &Plan,
        meeting_starts: bool,
        schedule: &Schedule,
        rng: ChainRng,
        budget: u64,
        scale: f32,
    ) -> Objective {
        self.rng = rng;
        self.current.clone_from(rest);
        let rest_obj = self.evaluator.objective(m, &self.current);
        let mut best = rest_obj;
        let mut steps = heapless::Vec::new();
        for k in 1..=crate::plan::replan::MEETING_STARTS {
            if !meeting_starts {
                break;
            }
            crate::plan::replan::meeting_steps(m, k, &mut steps);
            if steps.is_empty() {
                continue;
            }
            meeting_plan(
                m,
                &mut self.rng,
                &mut self.candidate,
                &mut self.init,
                &steps,
            );
            let obj = self.evaluator.objective(m, &self.candidate);
            if obj.score() > best.score() {
                best = obj;
                self.current.clone_from(&self.candidate);
            }
        }
        self.meet_mandated(m, best);
        self.start_from_current(m, schedule, budget, scale);
        rest_obj
    }

    /// When `current` (of objective `obj`) misses a global rendezvous of `m`
    /// (SPEC section 9), replaces it by the attraction start that meets them
    /// ([`initial_plan`]'s rendezvous form) if that scores higher: a replan's
    /// chain 0 starts from a plan that meets every mandated rendezvous even
    /// when the current plan's rest does not (SPEC 9 over SPEC 11a's "from
    /// the current plan's rest"). The remainder mission's start cells are
    /// fixed, so the start draws nothing from the chain's stream.
    fn meet_mandated(&mut self, m: &Mission, obj: Objective) {
        if obj.missed_rendezvous == 0 {
            return;
        }
        initial_plan(m, &mut self.rng, &mut self.candidate, &mut self.init);
        if self.evaluator.objective(m, &self.candidate).score() > obj.score() {
            self.current.clone_from(&self.candidate);
        }
    }

    /// Starts the search from `current`: `budget` candidates, the schedule's
    /// temperatures times `scale` ([`temperature_scale`]).
    fn start_from_current(&mut self, m: &Mission, schedule: &Schedule, budget: u64, scale: f32) {
        self.candidate.copy_from(&self.current);
        self.best.copy_from(&self.current);
        self.cur = self.evaluator.objective(m, &self.current);
        self.best_obj = self.cur;
        self.initial = self.cur;
        self.schedule = *schedule;
        self.temperature = schedule.t_init * scale;
        self.level = 0;
        self.levels = schedule.levels();
        self.next_level_at = level_start(1, self.levels, budget);
        self.budget = budget;
        self.evaluated = 0;
        for u in 0..m.n_uavs().min(MAX_AGENTS) {
            self.fixed_start[u] = m.uav_agent(u).is_some_and(|i| m.agents()[i].cell.is_some());
        }
        self.visits.fill(0);
        moves::count_visits(&self.current, &mut self.visits);
        moves::fill_gains(m, &self.visits, &mut self.gains);
        for u in 0..m.n_uavs().min(MAX_AGENTS) {
            let ok = match self.current.paths.get(u) {
                Some(p) => moves::path_energies(m, p, u, &mut self.energy[u]),
                None => 0,
            };
            self.energy_ok[u] = ok as u16;
            if let Some(p) = self.current.paths.get(u) {
                let grid = m.grid();
                let n = ok.min(p.len()).min(self.dirs[u].len());
                for k in 1..n {
                    self.dirs[u][k] = grid.move_direction(p[k - 1], p[k]).unwrap_or(0);
                }
            }
        }
        self.movable = u32::MAX;
        self.constrained = false;
        self.state = if self.levels == 0 || budget == 0 {
            State::Done
        } else {
            State::Running
        };
    }

    /// The links the next [`Chain::constrain`] makes a constraint (filled by
    /// the group replan; kept across starts).
    pub(crate) fn commitments_mut(&mut self) -> &mut Commitments {
        &mut self.commits
    }

    /// Group replanning (SPEC 11a), after a start: the moves change only the
    /// UAVs of `movable` (at least one; a tail swap with another UAV does not
    /// apply), and a candidate that loses a link of [`Chain::commitments_mut`]
    /// is never accepted. The next start lifts both.
    pub(crate) fn constrain(&mut self, m: &Mission, movable: u32) {
        self.movable = movable;
        self.constrained = true;
        for u in 0..m.n_uavs().min(MAX_AGENTS) {
            self.agent_of[u] = m.uav_agent(u).unwrap_or(0) as u8;
        }
        // `group::breaks` skips the steps where a candidate has the current
        // plan's cells: the current plan must keep every commitment.
        debug_assert!(!group::breaks(
            m,
            &self.commits,
            &self.agent_of,
            &self.current,
            &PlanChange::ALL
        ));
    }

    /// Evaluates up to `max` candidates.
    pub fn run(&mut self, m: &Mission, max: u64) -> ChainStatus {
        let mut ran = 0u64;
        let n_uavs = m.n_uavs();
        // Each candidate's change, cleared for the next (not a new `NONE`:
        // 196 bytes copied per candidate).
        let mut change = PlanChange::NONE;
        while ran < max && self.state == State::Running {
            let mut changed = 0u32;
            change.clear();
            let mut delta = VisitDelta::NONE;
            for _ in 0..8 {
                let u = if self.movable == u32::MAX {
                    below(&mut self.rng, n_uavs)
                } else {
                    let k = below(&mut self.rng, self.movable.count_ones() as usize);
                    group::nth_bit(self.movable, k)
                };
                let kind = MOVES[below(&mut self.rng, MOVES.len())];
                changed = moves::apply_delta(
                    m,
                    &mut self.candidate,
                    u,
                    self.fixed_start[u],
                    kind,
                    &mut self.rng,
                    &mut change,
                    &mut delta,
                );
                if changed & !self.movable != 0 {
                    // A tail swap with a frozen UAV: undone, as a move that did not apply.
                    group::undo(&mut self.candidate, &self.current, &change);
                    (changed, change, delta) = (0, PlanChange::NONE, VisitDelta::NONE);
                }
                if changed != 0 {
                    break;
                }
            }
            if changed != 0 {
                // The team's visits follow the candidate: by the move's own
                // change of one path when it says it, else from each changed step on.
                let one = delta.known && changed == 1 << delta.uav;
                if one {
                    let (lo, hi) = (delta.removed.0 as usize, delta.removed.1 as usize);
                    let cur = &self.current.paths[delta.uav as usize];
                    moves::unvisit_gains(
                        m,
                        cur.get(lo..hi).unwrap_or(&[]),
                        &mut self.visits,
                        &mut self.gains,
                    );
                    if let Some(c) = delta.added {
                        moves::visit_gains(m, &[c], &mut self.visits, &mut self.gains);
                    }
                } else {
                    for u in 0..n_uavs {
                        if changed & (1 << u) != 0 {
                            let f = change.first[u] as usize;
                            let (cur, cand) = (&self.current.paths[u], &self.candidate.paths[u]);
                            moves::unvisit_gains(
                                m,
                                &cur[f.min(cur.len())..],
                                &mut self.visits,
                                &mut self.gains,
                            );
                            moves::visit_gains(
                                m,
                                &cand[f.min(cand.len())..],
                                &mut self.visits,
                                &mut self.gains,
                            );
                        }
                    }
                }
                let mut cut_at = 0usize;
                for u in 0..n_uavs.min(MAX_AGENTS) {
                    if changed & (1 << u) != 0 {
                        let ok = self.energy_ok[u] as usize;
                        let dirs = moves::Directions {
                            known: &self.dirs[u][..ok.min(self.dirs[u].len())],
                            from: if one {
                                delta.dirs_from as usize
                            } else {
                                usize::MAX
                            },
                            shift: delta.shift as isize,
                            out: &mut self.cand_dirs[u],
                        };
                        let (keep, written) = moves::repair_logged(
                            m,
                            &mut self.candidate,
                            u,
                            &mut self.visits,
                            &mut self.gains,
                            change.first[u] as usize,
                            &self.energy[u][..ok],
                            &mut self.cand_energy[u],
                            dirs,
                            if one { Some(&mut self.cut) } else { None },
                        );
                        self.cand_energy_from[u] = written.min(MAX_STEPS) as u16;
                        change.mark(u, keep);
                        if one {
                            // A move's window that ends before the repair's cut:
                            // the cells between are the current plan's.
                            change.same_between(u, delta.same_from as usize, keep);
                            // A shifted rest up to the cut: the current plan's cells, shifted.
                            let shift = delta.shift as isize;
                            change.moved_between(u, delta.moved_from as usize, keep, shift);
                        }
                        cut_at = keep;
                    }
                }
                // A candidate that breaks a commitment is infeasible: never evaluated or accepted.
                let broken = self.constrained
                    && group::breaks(m, &self.commits, &self.agent_of, &self.candidate, &change);
                let obj = if broken {
                    self.cur
                } else {
                    self.evaluator.propose(m, &self.candidate, &change)
                };
                debug_assert!(obj.score().is_finite(), "a non-finite objective: {obj:?}");
                let delta_j = obj.score() - self.cur.score();
                let accept = !broken
                    && (delta_j >= 0.0
                        || metropolis(unit(&mut self.rng), delta_j / self.temperature));
                if !accept && one {
                    // The visits back: the repair's cut in, its extension out, the move undone.
                    let u = delta.uav as usize;
                    let cand = &self.candidate.paths[u];
                    moves::unvisit_gains(
                        m,
                        &cand[cut_at.min(cand.len())..],
                        &mut self.visits,
                        &mut self.gains,
                    );
                    moves::visit_gains(m, &self.cut, &mut self.visits, &mut self.gains);
                    let (lo, hi) = (delta.removed.0 as usize, delta.removed.1 as usize);
                    let cur = &self.current.paths[u];
                    moves::visit_gains(
                        m,
                        cur.get(lo..hi).unwrap_or(&[]),
                        &mut self.visits,
                        &mut self.gains,
                    );
                    if let Some(c) = delta.added {
                        moves::unvisit_gains(m, &[c], &mut self.visits, &mut self.gains);
                    }
                }
                for u in 0..n_uavs {
                    if changed & (1 << u) != 0 {
                        let f = change.first[u] as usize;
                        if accept {
                            moves::copy_suffix(
                                &mut self.current.paths[u],
                                &self.candidate.paths[u],
                                f,
                            );
                            // Every cell of a repaired path passes the cut.
                            let len = self.current.paths[u].len().min(MAX_STEPS);
                            let w = (self.cand_energy_from[u] as usize).min(len);
                            self.energy[u][w..len].copy_from_slice(&self.cand_energy[u][w..len]);
                            self.energy_ok[u] = len as u16;
                            let d = len.min(self.dirs[u].len());
                            if w < d {
                                self.dirs[u][w..d].copy_from_slice(&self.cand_dirs[u][w..d]);
                            }
                        } else {
                            if !one {
                                let (cur, cand) =
                                    (&self.current.paths[u], &self.candidate.paths[u]);
                                moves::unvisit_gains(
                                    m,
                                    &cand[f.min(cand.len())..],
                                    &mut self.visits,
                                    &mut self.gains,
                                );
                                moves::visit_gains(
                                    m,
                                    &cur[f.min(cur.len())..],
                                    &mut self.visits,
                                    &mut self.gains,
                                );
                            }
                            moves::copy_suffix(
                                &mut self.candidate.paths[u],
                                &self.current.paths[u],
                                f,
                            );
                        }
                    }
                }
                if accept {
                    self.evaluator.accept();
                    self.cur = obj;
                    if obj.score() > self.best_obj.score() {
                        self.best.copy_from(&self.current);
                        self.best_obj = obj;
                    }
                } else {
                    self.evaluator.reject(m);
                }
            }
            ran += 1;
            self.evaluated += 1;
            // The schedule fitted to the budget: candidate n runs at level
            // floor(n * levels / budget), whose temperature is T_init times
            // alpha, level times in order (the paper's schedule, bit for bit).
            if self.evaluated >= self.budget {
                self.state = State::Done;
            } else {
                while self.evaluated >= self.next_level_at && self.level + 1 < self.levels {
                    self.level += 1;
                    self.temperature *= self.schedule.alpha;
                    self.next_level_at = level_start(self.level + 1, self.levels, self.budget);
                }
            }
        }
        ChainStatus {
            ran,
            state: self.state,
        }
    }

    /// What of the chain's bookkeeping between candidates disagrees with a
    /// fresh computation from the current plan (`None`: all agree): the
    /// candidate equals the current plan, the team visit counts and the gains
    /// of a further visit, each path's energies through its cells.
    #[cfg(test)]
    pub(crate) fn bookkeeping_error(&self, m: &Mission) -> Option<&'static str> {
        if self.candidate != self.current {
            return Some("candidate differs from the current plan");
        }
        let mut visits = [0u16; MAX_CELLS];
        moves::count_visits(&self.current, &mut visits);
        if visits != self.visits {
            return Some("visit counts");
        }
        let sensor = m.sensor();
        let n = m.grid().len().min(self.gains.len());
        for (c, (&v, g)) in visits[..n].iter().zip(&self.gains[..n]).enumerate() {
            if sensor.gain(v, m.poc(c as crate::grid::Cell)).to_bits() != g.to_bits() {
                return Some("gains");
            }
        }
        let mut e = [0.0f32; MAX_STEPS];
        for (u, p) in self.current.paths.iter().enumerate() {
            let ok = moves::path_energies(m, p, u, &mut e);
            if ok != self.energy_ok[u] as usize {
                return Some("cells passing the cut");
            }
            if e[..ok]
                .iter()
                .zip(&self.energy[u][..ok])
                .any(|(a, b)| a.to_bits() != b.to_bits())
            {
                return Some("energies");
            }
        }
        None
    }

    /// The best plan found so far (always valid).
    pub fn best_plan(&self) -> &Plan {
        &self.best
    }
    /// Its objective.
    pub fn best_objective(&self) -> Objective {
        self.best_obj
    }
    /// The objective of the chain's starting plan.
    pub fn initial_objective(&self) -> Objective {
        self.initial
    }
    /// The chain's evaluation memory, lent out while the chain is idle (e.g. to
    /// [`crate::evaluate::metrics_with`], so a small target needs no second
    /// 60 KiB `Evaluator` on its stack). It is the scratch of candidate
    /// evaluations only (the current plan's cached tables are kept apart), so
    /// using it leaves the chain's state unchanged.
    pub fn evaluator_mut(&mut self) -> &mut Evaluator {
        self.evaluator.scratch_mut()
    }

    /// Candidates evaluated so far.
    pub fn evaluated(&self) -> u64 {
        self.evaluated
    }
    /// Temperature level of the next candidate (0 = `T_init`).
    pub fn level(&self) -> u32 {
        self.level
    }
    /// Temperature of the next candidate (objective units).
    pub fn temperature(&self) -> f32 {
        self.temperature
    }
    /// Whether the chain has ended on a budget smaller than the whole schedule
    /// (`levels * per_level` candidates): it ran the whole temperature range
    /// in fewer candidates than the paper's schedule.
    pub fn stopped_by_budget(&self) -> bool {
        self.state == State::Done && self.budget < self.schedule.candidates()
    }
}
