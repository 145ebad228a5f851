//! Runs the chains of one plan (SPEC 11) on host threads.
//!
//! Each worker thread owns one boxed [`Chain`] (about 430 KiB at the default capacity) and takes chain
//! indices from a shared counter; every chain's result is kept by its index
//! and the winner is picked afterwards with [`better`] in chain order (ties to
//! the lowest index). A chain's result depends only on the mission, the
//! configuration and its index, so the plan does not depend on the number of
//! threads or on how the chains were scheduled.

use std::sync::atomic::{AtomicU32, AtomicU64, Ordering};
use std::sync::Mutex;

use anyhow::{anyhow, Result};
use nartplan_core::plan::{better, chain_candidates, Chain, Outcome, PlannerConfig};
use nartplan_core::{Mission, Objective, Plan};

/// Candidates a chain evaluates between two updates of the progress counter.
const SLICE: u64 = 4096;

/// Stack of every worker thread the CLI spawns (chains, trials), bytes:
/// 32 MiB of address space (only the pages touched are committed). With the
/// default capacities one `Knowledge` table is 1 MiB, an `Evaluator` 270 KiB
/// and a `Mission` 350 KiB; a debug build keeps several copies on the stack,
/// more than the 2 MiB a spawned thread gets by default.
pub const WORKER_STACK_BYTES: usize = 32 << 20;

/// Most worker threads of `--threads` (a host has fewer cores; each thread
/// holds one chain's working memory, about 430 KiB).
pub const MAX_THREADS: usize = 256;

/// Most chains of `--chains` the CLI accepts: each keeps its result (one
/// plan) until the winner is picked, and each costs an attraction start.
pub const MAX_CHAINS: u32 = nartplan_core::capacity::MAX_CHAINS as u32;

/// `--budget`: 0 (like `budget = 0` in the C API) and none both mean no
/// cap, the whole schedule.
pub fn budget_cap(budget: Option<u64>) -> Option<u64> {
    budget.filter(|&b| b != 0)
}

/// `cfg` checked by [`PlannerConfig::validate`] (which bounds the chains by
/// the core's [`MAX_CHAINS`]); errors name `--chains` / `--budget` and the
/// limit. Call it before allocating anything per chain.
pub fn checked_config(cfg: PlannerConfig) -> Result<PlannerConfig> {
    cfg.validate().map_err(|e| {
        anyhow!(
            "invalid planner configuration (--chains {}, --budget): {e}",
            cfg.chains
        )
    })?;
    Ok(cfg)
}

/// What one chain found.
#[derive(Clone, Debug)]
pub struct ChainResult {
    /// The chain's index.
    pub index: u32,
    /// Its best plan.
    pub plan: Plan,
    /// The objective of its best plan.
    pub best: Objective,
    /// The objective of its attraction start.
    pub initial: Objective,
    /// Candidates it evaluated.
    pub evaluated: u64,
    /// Whether its share of the budget ran out before its schedule ended.
    pub stopped_by_budget: bool,
}

/// The result of a planning run: the winning chain and totals over all chains.
#[derive(Clone, Debug)]
pub struct SearchResult {
    /// The winning chain (best objective, ties to the lowest index).
    pub winner: ChainResult,
    /// Candidates evaluated, all chains.
    pub evaluated: u64,
    /// [`Outcome::BudgetReached`] when any chain stopped at its share of the budget.
    pub outcome: Outcome,
}

/// Candidates the run of `cfg` evaluates, all chains: each chain's share of
/// the budget, or the whole schedule without one (the core fits the schedule
/// to it).
pub fn total_candidates(cfg: &PlannerConfig) -> u64 {
    (0..cfg.active_chains())
        .map(|c| chain_candidates(cfg, c))
        .sum()
}

/// Runs chain `index` of `cfg` to its end in `chain`, adding the candidates
/// it evaluates to `done` and calling `tick` as it goes.
fn run_chain(
    m: &Mission,
    cfg: &PlannerConfig,
    index: u32,
    chain: &mut Chain,
    done: &AtomicU64,
    tick: &mut dyn FnMut(),
) -> Result<ChainResult> {
    chain
        .start(m, cfg, index)
        .map_err(|e| anyhow!("planner configuration: {e}"))?;
    loop {
        let status = chain.run(m, SLICE);
        done.fetch_add(status.ran, Ordering::Relaxed);
        tick();
        if status.state == nartplan_core::plan::anneal::State::Done {
            break;
        }
    }
    Ok(ChainResult {
        index,
        plan: chain.best_plan().clone(),
        best: chain.best_objective(),
        initial: chain.initial_objective(),
        evaluated: chain.evaluated(),
        stopped_by_budget: chain.stopped_by_budget(),
    })
}

/// Runs every chain of `cfg` on `threads` worker threads (1 = on the calling
/// thread) and returns the best. `done` counts the candidates evaluated, for
/// a progress display; `on_tick` is called on the calling thread about ten
/// times a second while the workers run (with `threads` = 1, after every few
/// thousand candidates).
pub fn search(
    m: &Mission,
    cfg: &PlannerConfig,
    threads: usize,
    done: &AtomicU64,
    on_tick: &mut dyn FnMut(),
) -> Result<SearchResult> {
    let cfg = &checked_config(*cfg)?;
    if threads > MAX_THREADS {
        return Err(anyhow!(
            "--threads {threads} is more than the most threads, {MAX_THREADS}"
        ));
    }
    // Only the chains with at least one candidate take part (SPEC 11 budgets,
    // as `plan::plan` runs them).
    let active = cfg.active_chains();
    let n = active as usize;
    // Never more threads than chains; storage per chain only after the checks.
    let threads = threads.clamp(1, n);
    let mut results: Vec<Option<ChainResult>> = vec![None; n];
    if threads == 1 {
        let mut chain = Box::new(Chain::new());
        for c in 0..active {
            results[c as usize] = Some(run_chain(m, cfg, c, &mut chain, done, on_tick)?);
        }
    } else {
        let next = AtomicU32::new(0);
        let slots = Mutex::new(&mut results);
        let failure: Mutex<Option<anyhow::Error>> = Mutex::new(None);
        let spawned = std::thread::scope(|s| -> Result<()> {
            let mut workers = Vec::with_capacity(threads);
            for i in 0..threads {
                let worker = std::thread::Builder::new()
                    .name(format!("chains-{i}"))
                    .stack_size(WORKER_STACK_BYTES)
                    .spawn_scoped(s, || {
                        let mut chain = Box::new(Chain::new());
                        loop {
                            let c = next.fetch_add(1, Ordering::Relaxed);
                            if c >= active {
                                break;
                            }
                            match run_chain(m, cfg, c, &mut chain, done, &mut || {}) {
                                Ok(r) => {
                                    let mut slots = slots.lock().unwrap_or_else(|e| e.into_inner());
                                    slots[c as usize] = Some(r);
                                }
                                Err(e) => {
                                    *failure.lock().unwrap_or_else(|e| e.into_inner()) = Some(e);
                                    // Stop the other workers taking more chains.
                                    next.store(active, Ordering::Relaxed);
                                    break;
                                }
                            }
                        }
                    });
                match worker {
                    Ok(w) => workers.push(w),
                    Err(e) => {
                        // Stop the workers already running; the scope joins them.
                        next.store(active, Ordering::Relaxed);
                        return Err(anyhow!("cannot start worker thread {i} of {threads}: {e}"));
                    }
                }
            }
            while !workers.iter().all(|w| w.is_finished()) {
                on_tick();
                std::thread::sleep(std::time::Duration::from_millis(100));
            }
            Ok(())
        });
        spawned?;
        if let Some(e) = failure.into_inner().unwrap_or_else(|e| e.into_inner()) {
            return Err(e);
        }
    }
    pick(results.into_iter().flatten().collect())
}

/// The winner of chain results given in any order: the best objective by
/// [`better`], ties to the lowest chain index.
pub fn pick(mut results: Vec<ChainResult>) -> Result<SearchResult> {
    results.sort_by_key(|r| r.index);
    let evaluated = results.iter().map(|r| r.evaluated).sum();
    let outcome = if results.iter().any(|r| r.stopped_by_budget) {
        Outcome::BudgetReached
    } else {
        Outcome::Finished
    };
    let mut winner: Option<ChainResult> = None;
    for r in results {
        if winner
            .as_ref()
            .is_none_or(|w| better(&r.best, r.index, &w.best, w.index))
        {
            winner = Some(r);
        }
    }
    Ok(SearchResult {
        winner: winner.ok_or_else(|| anyhow!("no chain ran (a worker thread failed)"))?,
        evaluated,
        outcome,
    })
}

/// The name of an outcome in output files: `"finished"`, `"budget-reached"`, `"cancelled"`.
pub fn outcome_name(o: Outcome) -> &'static str {
    match o {
        Outcome::Finished => "finished",
        Outcome::BudgetReached => "budget-reached",
        Outcome::Cancelled => "cancelled",
    }
}

/// The number of threads to use by default: the host's available parallelism.
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get().min(MAX_THREADS))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nartplan_core::plan::Schedule;
    use nartplan_core::MissionBuilder;

    fn mission() -> Box<Mission> {
        let mut b = MissionBuilder::new(6, 6, 200.0);
        b.uav().unwrap().uav().unwrap();
        let mut m = Box::new(Mission::new());
        b.build_into(&mut m).unwrap();
        m
    }

    fn cfg() -> PlannerConfig {
        PlannerConfig {
            schedule: Schedule {
                per_level: 20,
                ..Schedule::PAPER
            },
            chains: 5,
            budget: Some(1234),
            seed: 3,
        }
    }

    #[test]
    fn threads_do_not_change_the_result() {
        let m = mission();
        let one = search(&m, &cfg(), 1, &AtomicU64::new(0), &mut || {}).unwrap();
        let three = search(&m, &cfg(), 3, &AtomicU64::new(0), &mut || {}).unwrap();
        assert_eq!(one.winner.index, three.winner.index);
        assert_eq!(one.winner.plan, three.winner.plan);
        assert_eq!(one.evaluated, three.evaluated);
        assert_eq!(one.evaluated, 1234);
        assert_eq!(one.outcome, Outcome::BudgetReached);
    }

    #[test]
    fn same_as_the_sequential_core_driver() {
        let m = mission();
        let mut chain = Box::new(Chain::new());
        let mut best = Plan::new();
        let (obj, outcome) =
            nartplan_core::plan::plan(&m, &cfg(), &mut chain, &mut best, &mut |_| true).unwrap();
        let r = search(&m, &cfg(), 2, &AtomicU64::new(0), &mut || {}).unwrap();
        assert_eq!(r.winner.plan, best);
        assert_eq!(r.winner.best.score(), obj.score());
        assert_eq!(r.outcome, outcome);
    }

    #[test]
    fn done_counts_every_candidate() {
        let m = mission();
        let done = AtomicU64::new(0);
        let r = search(&m, &cfg(), 2, &done, &mut || {}).unwrap();
        assert_eq!(done.load(Ordering::Relaxed), r.evaluated);
        assert_eq!(total_candidates(&cfg()), 1234);
    }

    #[test]
    fn limits_are_checked_before_any_chain_runs() {
        let m = mission();
        let huge = PlannerConfig {
            chains: u32::MAX,
            ..cfg()
        };
        let e = search(&m, &huge, 1, &AtomicU64::new(0), &mut || {}).unwrap_err();
        assert!(e.to_string().contains("--chains 4294967295"), "{e}");
        let at = PlannerConfig {
            chains: MAX_CHAINS,
            ..cfg()
        };
        assert!(checked_config(at).is_ok());
        let over = PlannerConfig {
            chains: MAX_CHAINS + 1,
            ..cfg()
        };
        assert!(checked_config(over).is_err());
        let e = search(&m, &cfg(), MAX_THREADS + 1, &AtomicU64::new(0), &mut || {}).unwrap_err();
        assert!(e.to_string().contains("--threads 257"), "{e}");
        assert!(default_threads() <= MAX_THREADS);
    }

    #[test]
    fn budget_zero_is_no_cap() {
        assert_eq!(budget_cap(Some(0)), None);
        assert_eq!(budget_cap(None), None);
        assert_eq!(budget_cap(Some(7)), Some(7));
    }
}
