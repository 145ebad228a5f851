//! The optimiser (SPEC section 11): attraction start, neighbourhood moves
//! with battery repair, and simulated annealing over independent chains.
//!
//! [`Chain`] is one annealing chain with all its memory inline (no heap);
//! [`plan`] runs chains one after the other (the no_std way) and keeps the
//! best. A host may run the chains of one plan on threads and pick the best
//! with [`better`]: the result depends only on the seed and the chain count.

pub mod anneal;
pub mod attraction;
pub mod group;
pub(crate) mod moves;
pub mod replan;
pub mod stream;
#[cfg(test)]
mod tests;

pub use anneal::{
    chain_budget, chain_candidates, start_draws, temperature_scale, Chain, ChainStatus,
    CANDIDATES_PER_START_DRAW, MAX_START_DRAWS, PAPER_VALID_CELLS,
};
pub use group::{
    commitments, presumed_lost, replan_group, Commitment, Commitments, GroupRendezvous,
    LOSS_GRACE_STEPS,
};
pub use replan::{replan, Rendezvous, ReplanOutcome, ReplanScratch};

use crate::capacity::MAX_CHAINS;
use crate::error::{check_range, Bounds, Error, Item, Param, Result};
use crate::evaluate::Objective;
use crate::mission::Mission;
use crate::path::Plan;

/// The most temperature levels a [`Schedule`] may have (one million:
/// the paper's schedule has 95).
pub const MAX_LEVELS: u32 = 1_000_000;

/// The simulated-annealing temperature schedule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Schedule {
    /// Initial temperature `T_init` (objective units), finite and above 0.
    pub t_init: f32,
    /// Final temperature `T_end`, in `(0, T_init]`: the schedule ends once
    /// `T < T_end`, after at most [`MAX_LEVELS`] levels.
    pub t_end: f32,
    /// Cooling factor per level, in (0, 1).
    pub alpha: f32,
    /// Candidates per temperature level `L_k`, at least 1.
    pub per_level: u32,
}

impl Schedule {
    /// The paper's schedule: `T_init` 1.83e-3, `T_end` 2.11e-5, `alpha` 0.954 (95 levels), `L_k` 2653.
    pub const PAPER: Schedule = Schedule {
        t_init: 1.83e-3,
        t_end: 2.11e-5,
        alpha: 0.954,
        per_level: 2653,
    };

    /// Checks the schedule makes sense: `t_init` finite and greater than 0,
    /// `t_end` in `(0, t_init]`, `alpha` in `(0, 1)`, `per_level` at least 1
    /// ([`Error::OutOfRange`] naming the field), and at most [`MAX_LEVELS`]
    /// temperature levels ([`Error::ScheduleTooLong`]: with `alpha` close
    /// to 1 the temperature falls so slowly that it would still be above
    /// `t_end` after the cap, e.g. `alpha = 0.999999` with the paper's
    /// temperatures needs about 4.5 million levels).
    pub fn validate(&self) -> Result<()> {
        check_range(
            Param::InitialTemperature,
            self.t_init,
            0.0,
            f32::INFINITY,
            Bounds::Open,
        )?;
        check_range(
            Param::FinalTemperature,
            self.t_end,
            0.0,
            self.t_init,
            Bounds::OpenMin,
        )?;
        check_range(Param::Cooling, self.alpha, 0.0, 1.0, Bounds::Open)?;
        if self.per_level == 0 {
            return Err(Error::OutOfRange {
                what: Param::CandidatesPerLevel,
                value: 0.0,
                min: 1.0,
                max: f32::INFINITY,
                bounds: Bounds::Closed,
            });
        }
        if self.count_levels().is_none() {
            return Err(Error::ScheduleTooLong {
                t_init: self.t_init,
                t_end: self.t_end,
                alpha: self.alpha,
                limit: MAX_LEVELS,
            });
        }
        Ok(())
    }

    /// Number of temperature levels: `T_init * alpha^k >= T_end`, computed
    /// by repeated multiplication in f32. Total for any schedule: it counts
    /// at most [`MAX_LEVELS`] (a schedule that needs more is refused by
    /// [`Schedule::validate`]).
    pub fn levels(&self) -> u32 {
        self.count_levels().unwrap_or(MAX_LEVELS)
    }

    /// The levels `levels` counts, or `None` when the temperature is still
    /// at least `T_end` after [`MAX_LEVELS`] of them (NaN never is).
    fn count_levels(&self) -> Option<u32> {
        let mut t = self.t_init;
        let mut n = 0u32;
        while t >= self.t_end {
            if n == MAX_LEVELS {
                return None;
            }
            n += 1;
            t *= self.alpha;
        }
        Some(n)
    }

    /// Candidates of the whole schedule for one chain.
    pub fn candidates(&self) -> u64 {
        self.levels() as u64 * self.per_level as u64
    }
}

/// What the planner is asked to do.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlannerConfig {
    /// Temperature schedule.
    pub schedule: Schedule,
    /// Independent chains `N` (paper: 15), from 1 to [`MAX_CHAINS`].
    pub chains: u32,
    /// Cap on candidates evaluated, all chains together, at least 1 (`None`
    /// = no cap: the whole schedule). With a budget `B < N` only the first
    /// `B` chains run, one candidate each ([`PlannerConfig::active_chains`]).
    pub budget: Option<u64>,
    /// Seed of the random streams.
    pub seed: u64,
}

impl Default for PlannerConfig {
    fn default() -> Self {
        PlannerConfig {
            schedule: Schedule::PAPER,
            chains: 15,
            budget: None,
            seed: 0,
        }
    }
}

impl PlannerConfig {
    /// Checks the configuration: the schedule, `1 <= chains <= MAX_CHAINS`
    /// and a budget of at least 1 candidate when one is given.
    pub fn validate(&self) -> Result<()> {
        self.schedule.validate()?;
        if self.chains == 0 {
            return Err(Error::OutOfRange {
                what: Param::Chains,
                value: 0.0,
                min: 1.0,
                max: MAX_CHAINS as f32,
                bounds: Bounds::Closed,
            });
        }
        if self.chains as usize > MAX_CHAINS {
            return Err(Error::CapacityExceeded {
                what: Item::Chains,
                limit: MAX_CHAINS,
                requested: self.chains as usize,
            });
        }
        if self.budget == Some(0) {
            return Err(Error::ZeroBudget);
        }
        Ok(())
    }

    /// Chains that take part in the run: `min(N, B)`. A chain whose share of
    /// the budget is 0 candidates ([`chain_budget`]) is not started (no
    /// attraction start is built for it) and cannot win; these are the chains
    /// `B..N`, so the active ones are `0..active_chains()`. Without a budget,
    /// or with `B >= N`, every chain runs.
    pub fn active_chains(&self) -> u32 {
        match self.budget {
            Some(b) if b < u64::from(self.chains) => b as u32,
            _ => self.chains,
        }
    }
}

/// Candidates per chain of the default chain rule ([`default_chains`]).
pub const CANDIDATES_PER_DEFAULT_CHAIN: u64 = 500_000;

/// The chains a plan or replan uses when the caller does not say (the CLI's
/// `plan`, `experiment` and `replan` without `--chains`): `clamp(B / 500_000,
/// 1, 15)` for a budget of `B` candidates, 15 (the paper's) without a
/// budget. Measured on environment A (README.md, "Planning with a budget"
/// and "Replanning with a small budget"): up to 500,000 candidates one chain
/// with the whole budget does best (a plan of 20,000 candidates: mean `J`
/// 0.716 in 1 chain, 0.695 in 15; of 200,000: 0.778 and 0.747), and a
/// replan's chain 0, which starts from the current plan's rest, even more so.
pub fn default_chains(budget: Option<u64>) -> u32 {
    match budget {
        None => 15,
        Some(b) => (b / CANDIDATES_PER_DEFAULT_CHAIN).clamp(1, 15) as u32,
    }
}

/// How a planning run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Every chain ran its whole schedule.
    Finished,
    /// The candidate budget ran out first; the plan is the best found so far and valid.
    BudgetReached,
    /// The progress callback asked to stop; the plan is the best found so far and valid.
    Cancelled,
}

/// Whether a chain result `(score a, chain ia)` beats `(score b, chain ib)`:
/// higher score, ties to the lower chain index.
pub fn better(a: &Objective, ia: u32, b: &Objective, ib: u32) -> bool {
    let (sa, sb) = (a.score(), b.score());
    sa > sb || (sa == sb && ia < ib)
}

/// Progress of a run: candidates evaluated so far and in all.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// Candidates evaluated so far, all chains.
    pub done: u64,
    /// Candidates the run will evaluate at most.
    pub total: u64,
}

/// Runs every active chain ([`PlannerConfig::active_chains`]: those with at
/// least one candidate of the budget) in turn into `chain` (working memory,
/// reused) and writes the best plan into `best`. `progress` is called every
/// few thousand candidates; returning `false` cancels.
pub fn plan(
    m: &Mission,
    cfg: &PlannerConfig,
    chain: &mut Chain,
    best: &mut Plan,
    progress: &mut dyn FnMut(Progress) -> bool,
) -> Result<(Objective, Outcome)> {
    cfg.validate()?;
    let active = cfg.active_chains();
    let total: u64 = (0..active).map(|c| chain_candidates(cfg, c)).sum();
    let mut done = 0u64;
    let mut best_obj: Option<(Objective, u32)> = None;
    let mut outcome = Outcome::Finished;
    for c in 0..active {
        chain.start(m, cfg, c)?;
        if drive(chain, m, c + 1 == active, &mut done, total, progress) {
            outcome = Outcome::Cancelled;
        }
        if chain.stopped_by_budget() && outcome == Outcome::Finished {
            outcome = Outcome::BudgetReached;
        }
        let obj = chain.best_objective();
        if best_obj.is_none_or(|(b, ib)| better(&obj, c, &b, ib)) {
            best.clone_from(chain.best_plan());
            best_obj = Some((obj, c));
        }
        if outcome == Outcome::Cancelled {
            break;
        }
    }
    Ok((best_obj.map(|b| b.0).unwrap_or_default(), outcome))
}

/// Runs a started chain to its end, calling `progress` every 4096 candidates
/// (`done` counts the candidates of the whole run). Returns whether the run is
/// cancelled: `progress` returned `false` before the chain ended, or when it
/// ended while more chains (`last` false) were to come.
pub(crate) fn drive(
    chain: &mut Chain,
    m: &Mission,
    last: bool,
    done: &mut u64,
    total: u64,
    progress: &mut dyn FnMut(Progress) -> bool,
) -> bool {
    loop {
        let status = chain.run(m, 4096);
        *done += status.ran;
        let go_on = progress(Progress { done: *done, total });
        if status.state == anneal::State::Done {
            return !go_on && !last;
        }
        if !go_on {
            return true;
        }
    }
}
