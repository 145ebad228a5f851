//! Simulated annealing, one chain (SPEC section 11).

use crate::capacity::{MAX_AGENTS, MAX_CELLS};
use crate::error::Result;
use crate::evaluate::{Evaluator, Objective};
use crate::mission::Mission;
use crate::path::{copy_path, Plan};
use crate::plan::attraction::{initial_plan, AttractionScratch};
use crate::plan::moves::{self, below, unit, MOVES};
use crate::plan::stream::jump_by;
use crate::plan::{PlannerConfig, Schedule};
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro128PlusPlus;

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

/// One annealing chain with all its memory inline (about 50 KiB at the default capacity).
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
    in_level: u32,
    budget: u64,
    evaluated: u64,
    fixed_start: [bool; MAX_AGENTS],
    evaluator: Evaluator,
    visits: [u16; MAX_CELLS],
    init: AttractionScratch,
    state: State,
}

impl Default for Chain {
    fn default() -> Self {
        Chain::new()
    }
}

impl Chain {
    /// An idle chain; call [`Chain::start`].
    pub fn new() -> Chain {
        Chain {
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
            in_level: 0,
            budget: 0,
            evaluated: 0,
            fixed_start: [false; MAX_AGENTS],
            evaluator: Evaluator::new(),
            visits: [0; MAX_CELLS],
            init: AttractionScratch::new(),
            state: State::Done,
        }
    }

    /// Starts chain `index` of `cfg` from its attraction plan.
    pub fn start(&mut self, m: &Mission, cfg: &PlannerConfig, index: u32) -> Result<()> {
        cfg.validate()?;
        self.rng = chain_rng(cfg.seed, index);
        initial_plan(m, &mut self.rng, &mut self.current, &mut self.init);
        self.start_from_current(m, &cfg.schedule, chain_budget(cfg, index));
        Ok(())
    }

    /// Starts from `plan` (which must be valid for `m`) instead of an attraction plan.
    pub fn start_from(
        &mut self,
        m: &Mission,
        plan: &Plan,
        schedule: &Schedule,
        rng: ChainRng,
        budget: u64,
    ) {
        self.rng = rng;
        self.current.clone_from(plan);
        self.start_from_current(m, schedule, budget);
    }

    fn start_from_current(&mut self, m: &Mission, schedule: &Schedule, budget: u64) {
        self.candidate.copy_from(&self.current);
        self.best.copy_from(&self.current);
        self.cur = self.evaluator.objective(m, &self.current);
        self.best_obj = self.cur;
        self.initial = self.cur;
        self.schedule = *schedule;
        self.temperature = schedule.t_init;
        self.level = 0;
        self.levels = schedule.levels();
        self.in_level = 0;
        self.budget = budget;
        self.evaluated = 0;
        for u in 0..m.n_uavs().min(MAX_AGENTS) {
            self.fixed_start[u] = m.uav_agent(u).is_some_and(|i| m.agents()[i].cell.is_some());
        }
        self.visits.fill(0);
        self.state = if self.levels == 0 || budget == 0 {
            State::Done
        } else {
            State::Running
        };
    }

    /// Evaluates up to `max` candidates.
    pub fn run(&mut self, m: &Mission, max: u64) -> ChainStatus {
        let mut ran = 0u64;
        let n_uavs = m.n_uavs();
        while ran < max && self.state == State::Running {
            let mut changed = 0u32;
            for _ in 0..8 {
                let u = below(&mut self.rng, n_uavs);
                let kind = MOVES[below(&mut self.rng, MOVES.len())];
                changed = moves::apply(
                    m,
                    &mut self.candidate,
                    u,
                    self.fixed_start[u],
                    kind,
                    &mut self.rng,
                );
                if changed != 0 {
                    break;
                }
            }
            if changed != 0 {
                moves::count_visits(&self.candidate, &mut self.visits);
                for u in 0..n_uavs {
                    if changed & (1 << u) != 0 {
                        moves::repair(m, &mut self.candidate, u, &mut self.visits);
                    }
                }
                moves::clear_visits(&self.candidate, &mut self.visits);
                let obj = self.evaluator.objective(m, &self.candidate);
                let delta = obj.score() - self.cur.score();
                let accept =
                    delta >= 0.0 || unit(&mut self.rng) < libm::expf(delta / self.temperature);
                for u in 0..n_uavs {
                    if changed & (1 << u) != 0 {
                        if accept {
                            copy_path(&mut self.current.paths[u], &self.candidate.paths[u]);
                        } else {
                            copy_path(&mut self.candidate.paths[u], &self.current.paths[u]);
                        }
                    }
                }
                if accept {
                    self.cur = obj;
                    if obj.score() > self.best_obj.score() {
                        self.best.copy_from(&self.current);
                        self.best_obj = obj;
                    }
                }
            }
            ran += 1;
            self.evaluated += 1;
            self.in_level += 1;
            if self.in_level >= self.schedule.per_level {
                self.in_level = 0;
                self.level += 1;
                self.temperature *= self.schedule.alpha;
            }
            if self.level >= self.levels || self.evaluated >= self.budget {
                self.state = State::Done;
            }
        }
        ChainStatus {
            ran,
            state: self.state,
        }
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
    /// 60 KiB `Evaluator` on its stack). The chain re-evaluates from scratch, so
    /// using it leaves the chain's state unchanged.
    pub fn evaluator_mut(&mut self) -> &mut Evaluator {
        &mut self.evaluator
    }

    /// Candidates evaluated so far.
    pub fn evaluated(&self) -> u64 {
        self.evaluated
    }
    /// Whether the chain stopped because its budget ran out before the schedule ended.
    pub fn stopped_by_budget(&self) -> bool {
        self.state == State::Done && self.level < self.levels
    }
}
