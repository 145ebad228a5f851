//! Runs the chains of one plan (SPEC 11) on host threads.
//!
//! The chains' candidates are shared out before the run, so that every worker
//! thread evaluates about as many ([`shares`], McNaughton's wrap-around rule):
//! a worker runs its whole chains in index order, and a chain that does not
//! fit one worker's share is split in two, its first candidates run first by
//! the next worker and its last ones run last by this one, which takes the
//! chain's state over ([`Chain`] in a box, sent on a channel; about 1.3 MiB
//! at the default capacity). With 15 chains
//! on 2 threads each worker evaluates 7.5 chains' candidates instead of 8 and
//! 7. Every chain's result is kept by its index and the winner is picked
//! afterwards with [`better`] in chain order (ties to the lowest index). A
//! chain's result depends only on the mission, the configuration and its
//! index (not on how its candidates are split into runs), so the plan does
//! not depend on the number of threads or on how the chains were scheduled.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc;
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
/// holds one chain's working memory, about 1.3 MiB at the default capacity,
/// two while it runs the first part of a split chain).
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
        let budget = match cfg.budget {
            Some(b) => format!("--budget {b}"),
            None => "no --budget".to_string(),
        };
        anyhow!(
            "invalid planner configuration (--chains {}, {budget}): {e}",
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

/// Candidates `from..to` of chain `chain`: a part of one worker's share
/// ([`shares`]). `from == 0` starts the chain; the part that reaches the
/// chain's candidates ends it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Piece {
    /// The chain's index.
    pub chain: u32,
    /// First candidate (0-based, counted in the chain).
    pub from: u64,
    /// One past the last candidate.
    pub to: u64,
}

/// Shares the chains' candidates (`candidates[c]` for chain `c`, each at
/// least 1) out to `threads` workers by McNaughton's wrap-around rule: the
/// chains in index order fill worker 0 up to `cap = max(ceil(total /
/// threads), longest chain)` candidates, then worker 1, and so on. A chain
/// that crosses from worker `w` to `w + 1` is split: its first candidates go
/// first to worker `w + 1` and its last ones last to worker `w`. As no chain
/// is longer than `cap`, worker `w + 1` runs the first part before worker
/// `w` needs it (counted in candidates), and a worker's first piece always
/// starts a chain. Empty shares are left out.
pub fn shares(candidates: &[u64], threads: usize) -> Vec<Vec<Piece>> {
    let threads = threads.max(1) as u64;
    let total: u64 = candidates.iter().sum();
    let longest = candidates.iter().copied().max().unwrap_or(0);
    let cap = total.div_ceil(threads).max(longest).max(1);
    let mut out: Vec<Vec<Piece>> = vec![Vec::new()];
    let mut used = 0u64;
    for (c, &len) in candidates.iter().enumerate() {
        let chain = c as u32;
        if used + len <= cap {
            if let Some(w) = out.last_mut() {
                w.push(Piece {
                    chain,
                    from: 0,
                    to: len,
                });
            }
            used += len;
        } else {
            // Split: the room left here (some, as `used < cap`) takes the
            // chain's last candidates; the next worker starts it.
            let last = cap - used;
            if let Some(w) = out.last_mut() {
                w.push(Piece {
                    chain,
                    from: len - last,
                    to: len,
                });
            }
            out.push(vec![Piece {
                chain,
                from: 0,
                to: len - last,
            }]);
            used = len - last;
        }
        if used == cap {
            out.push(Vec::new());
            used = 0;
        }
    }
    out.retain(|w| !w.is_empty());
    out
}

/// Starts chain `index` of a run in `chain` (a plan's: [`Chain::start`]; a
/// replan's: `ReplanSearch::start_chain`). Called on the worker threads.
pub type StartChain<'a> = dyn Fn(u32, &mut Chain) -> Result<()> + Sync + 'a;

/// Starts chain `index` of `cfg` in `chain`.
fn start_chain(m: &Mission, cfg: &PlannerConfig, index: u32, chain: &mut Chain) -> Result<()> {
    chain
        .start(m, cfg, index)
        .map_err(|e| anyhow!("planner configuration: {e}"))
}

/// Runs `chain` until it has evaluated `to` candidates or its search ends,
/// adding the candidates it evaluates to `done` and calling `tick` as it goes.
fn advance(m: &Mission, chain: &mut Chain, to: u64, done: &AtomicU64, tick: &mut dyn FnMut()) {
    while chain.evaluated() < to {
        let status = chain.run(m, SLICE.min(to - chain.evaluated()));
        done.fetch_add(status.ran, Ordering::Relaxed);
        tick();
        if status.state == nartplan_core::plan::anneal::State::Done {
            break;
        }
    }
}

/// What `chain`, chain `index`, found.
fn result_of(index: u32, chain: &Chain) -> ChainResult {
    ChainResult {
        index,
        plan: chain.best_plan().clone(),
        best: chain.best_objective(),
        initial: chain.initial_objective(),
        evaluated: chain.evaluated(),
        stopped_by_budget: chain.stopped_by_budget(),
    }
}

/// Runs chain `index` of `cfg` to its end in `chain`, adding the candidates
/// it evaluates to `done` and calling `tick` as it goes.
fn run_chain(
    m: &Mission,
    start: &StartChain<'_>,
    index: u32,
    chain: &mut Chain,
    done: &AtomicU64,
    tick: &mut dyn FnMut(),
) -> Result<ChainResult> {
    start(index, chain)?;
    advance(m, chain, u64::MAX, done, tick);
    Ok(result_of(index, chain))
}

/// Runs one worker's `share` ([`shares`]): `own` for its whole chains and
/// the last parts it takes over (received on `take`, from the next worker),
/// a fresh box for a first part it hands on (sent on `hand`, to the
/// previous worker). Each chain the worker ends goes into `slots`. Stops
/// early, with nothing more recorded, when `stop` is set.
#[allow(clippy::too_many_arguments)]
fn run_share(
    m: &Mission,
    cfg: &PlannerConfig,
    start: &StartChain<'_>,
    share: &[Piece],
    take: Option<mpsc::Receiver<Box<Chain>>>,
    hand: Option<&mpsc::Sender<Box<Chain>>>,
    slots: &Mutex<&mut Vec<Option<ChainResult>>>,
    done: &AtomicU64,
    stop: &AtomicBool,
) -> Result<()> {
    let mut own = Box::new(Chain::new());
    for p in share {
        if stop.load(Ordering::Relaxed) {
            return Ok(());
        }
        let len = chain_candidates(cfg, p.chain);
        if p.from == 0 && p.to < len {
            // A first part: run in a box of its own, then handed on.
            let mut first = Box::new(Chain::new());
            start(p.chain, &mut first)?;
            advance(m, &mut first, p.to, done, &mut || {});
            let to = hand.ok_or_else(|| anyhow!("internal: no worker takes chain {}", p.chain))?;
            to.send(first)
                .map_err(|_| anyhow!("the worker that ends chain {} stopped", p.chain))?;
            continue;
        }
        let chain: &mut Chain = if p.from == 0 {
            start(p.chain, &mut own)?;
            &mut own
        } else {
            let from = take
                .as_ref()
                .ok_or_else(|| anyhow!("internal: no worker starts chain {}", p.chain))?;
            own = from
                .recv()
                .map_err(|_| anyhow!("the worker that starts chain {} stopped", p.chain))?;
            &mut own
        };
        advance(m, chain, p.to, done, &mut || {});
        let r = result_of(p.chain, chain);
        let mut slots = slots.lock().unwrap_or_else(|e| e.into_inner());
        slots[p.chain as usize] = Some(r);
    }
    Ok(())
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
    pick(run_chains(m, cfg, threads, done, on_tick)?)
}

/// Runs every chain of `cfg` as [`search`] does and returns each chain's
/// result, in chain order.
pub fn run_chains(
    m: &Mission,
    cfg: &PlannerConfig,
    threads: usize,
    done: &AtomicU64,
    on_tick: &mut dyn FnMut(),
) -> Result<Vec<ChainResult>> {
    let cfg = &checked_config(*cfg)?;
    // Only the chains with at least one candidate take part (SPEC 11 budgets,
    // as `plan::plan` runs them).
    let start = |c: u32, chain: &mut Chain| start_chain(m, cfg, c, chain);
    run_chains_with(m, cfg, cfg.active_chains(), &start, threads, done, on_tick)
}

/// Runs chains `0..n` of `cfg` on the mission `m`, each started by `start`
/// and given [`chain_candidates`] of `cfg` (at least one each: `n` at most
/// [`PlannerConfig::active_chains`] of a valid `cfg`), on `threads`
/// worker threads as [`search`] does, and returns each chain's result, in
/// chain order. A replan's chains run here with the replan's `start`.
pub fn run_chains_with(
    m: &Mission,
    cfg: &PlannerConfig,
    n: u32,
    start: &StartChain<'_>,
    threads: usize,
    done: &AtomicU64,
    on_tick: &mut dyn FnMut(),
) -> Result<Vec<ChainResult>> {
    if threads > MAX_THREADS {
        return Err(anyhow!(
            "--threads {threads} is more than the most threads, {MAX_THREADS}"
        ));
    }
    if n == 0 {
        return Ok(Vec::new());
    }
    let active = n;
    let n = active as usize;
    // Never more threads than chains; storage per chain only after the checks.
    let threads = threads.clamp(1, n);
    let mut results: Vec<Option<ChainResult>> = vec![None; n];
    if threads == 1 {
        let mut chain = Box::new(Chain::new());
        for c in 0..active {
            results[c as usize] = Some(run_chain(m, start, c, &mut chain, done, on_tick)?);
        }
    } else {
        let candidates: Vec<u64> = (0..active).map(|c| chain_candidates(cfg, c)).collect();
        let plan = shares(&candidates, threads);
        // Worker w + 1 hands the first part of a split chain to worker w.
        let mut hands: Vec<Option<mpsc::Sender<Box<Chain>>>> = Vec::new();
        let mut takes: Vec<Option<mpsc::Receiver<Box<Chain>>>> = Vec::new();
        for _ in 0..plan.len() {
            let (tx, rx) = mpsc::channel();
            hands.push(Some(tx));
            takes.push(Some(rx));
        }
        let slots = Mutex::new(&mut results);
        let stop = AtomicBool::new(false);
        let failure: Mutex<Option<anyhow::Error>> = Mutex::new(None);
        let spawned = std::thread::scope(|s| -> Result<()> {
            let mut workers = Vec::with_capacity(plan.len());
            for (w, share) in plan.iter().enumerate() {
                let take = takes[w].take();
                let hand = if w > 0 { hands[w - 1].take() } else { None };
                let (slots, stop, failure) = (&slots, &stop, &failure);
                let worker = std::thread::Builder::new()
                    .name(format!("chains-{w}"))
                    .stack_size(WORKER_STACK_BYTES)
                    .spawn_scoped(s, move || {
                        let r =
                            run_share(m, cfg, start, share, take, hand.as_ref(), slots, done, stop);
                        if let Err(e) = r {
                            let mut f = failure.lock().unwrap_or_else(|e| e.into_inner());
                            f.get_or_insert(e);
                            stop.store(true, Ordering::Relaxed);
                        }
                        // Only now may the worker this one hands to see it stop: a
                        // failure is recorded before its partner's "stopped".
                        drop(hand);
                    });
                match worker {
                    Ok(h) => workers.push(h),
                    Err(e) => {
                        // Stop the workers already running; the scope joins them.
                        stop.store(true, Ordering::Relaxed);
                        return Err(anyhow!(
                            "cannot start worker thread {w} of {}: {e}",
                            plan.len()
                        ));
                    }
                }
            }
            // Unused channel ends go, so no worker waits on a partner that never ran.
            drop(hands);
            drop(takes);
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
        if results.iter().any(|r| r.is_none()) {
            return Err(anyhow!("internal: a chain was not run to its end"));
        }
    }
    Ok(results.into_iter().flatten().collect())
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

/// The worker threads of a `--threads` option (`None`: [`default_threads`]),
/// at most [`MAX_THREADS`].
pub fn threads_or_default(threads: Option<u32>) -> usize {
    threads
        .map_or_else(default_threads, |t| t as usize)
        .min(MAX_THREADS)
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

    fn piece(chain: u32, from: u64, to: u64) -> Piece {
        Piece { chain, from, to }
    }

    #[test]
    fn shares_split_the_candidates_evenly() {
        // 15 chains of 10 on 2 workers: 150 candidates, 75 each. Worker 0 runs
        // chains 0-6 (70) and the last 5 of chain 7; worker 1 chain 7's first 5
        // (first of all), then chains 8-14.
        let s = shares(&[10; 15], 2);
        assert_eq!(s.len(), 2);
        let mut w0: Vec<Piece> = (0..7).map(|c| piece(c, 0, 10)).collect();
        w0.push(piece(7, 5, 10));
        let mut w1 = vec![piece(7, 0, 5)];
        w1.extend((8..15).map(|c| piece(c, 0, 10)));
        assert_eq!(s, vec![w0, w1]);
        // [3, 3, 3] on 2: cap ceil(9 / 2) = 5; worker 0: chain 0, the last 2 of
        // chain 1; worker 1: chain 1's first, chain 2 (4 in all).
        assert_eq!(
            shares(&[3, 3, 3], 2),
            vec![
                vec![piece(0, 0, 3), piece(1, 1, 3)],
                vec![piece(1, 0, 1), piece(2, 0, 3)]
            ]
        );
        // Never a share shorter than the longest chain: 3 chains of 10 on 4
        // workers run whole, one per worker, and the fourth has none.
        assert_eq!(
            shares(&[10, 10, 10], 4),
            vec![
                vec![piece(0, 0, 10)],
                vec![piece(1, 0, 10)],
                vec![piece(2, 0, 10)]
            ]
        );
        // An exact fit splits nothing; one worker runs everything in order.
        assert_eq!(
            shares(&[5, 5], 2),
            vec![vec![piece(0, 0, 5)], vec![piece(1, 0, 5)]]
        );
        assert_eq!(
            shares(&[4, 6, 1], 1),
            vec![vec![piece(0, 0, 4), piece(1, 0, 6), piece(2, 0, 1)]]
        );
    }

    #[test]
    fn split_chains_give_the_same_plan_as_one_thread() {
        // 15 chains of 100 or 101 candidates on 2 and 4 workers: chains are split
        // between workers (1523 / 2 and 1523 / 4 are not whole chains).
        let m = mission();
        let c = PlannerConfig {
            chains: 15,
            budget: Some(1523),
            ..cfg()
        };
        let one = run_chains(&m, &c, 1, &AtomicU64::new(0), &mut || {}).unwrap();
        assert_eq!(one.len(), 15);
        for t in [2, 4] {
            let cands: Vec<u64> = (0..15).map(|i| chain_candidates(&c, i)).collect();
            assert!(shares(&cands, t)
                .iter()
                .any(|w| w.iter().any(|p| p.from > 0)));
            let many = run_chains(&m, &c, t, &AtomicU64::new(0), &mut || {}).unwrap();
            assert_eq!(many.len(), 15);
            // Every chain, split or not, the same as on one thread.
            for (a, b) in one.iter().zip(&many) {
                assert_eq!(a.index, b.index);
                assert_eq!(a.plan, b.plan, "chain {}", a.index);
                assert_eq!(a.best.score().to_bits(), b.best.score().to_bits());
                assert_eq!(a.initial.score().to_bits(), b.initial.score().to_bits());
                assert_eq!(a.evaluated, b.evaluated);
                assert_eq!(a.stopped_by_budget, b.stopped_by_budget);
            }
            assert_eq!(many.iter().map(|r| r.evaluated).sum::<u64>(), 1523);
        }
    }

    #[test]
    fn a_chain_that_cannot_start_fails_the_run_with_its_cause() {
        // Baseline B on a distance-only radio of 1.5 m with UAVs 2 m apart in
        // altitude: no rendezvous can be met, so every chain's start fails.
        // On 2 workers (3 chains: one split) the error is that cause, not a
        // worker's partner stopping, and nothing waits forever.
        let mut b = MissionBuilder::new(6, 6, 200.0);
        b.cooperation = nartplan_core::UseCase::BaselineB.cooperation();
        b.radio = nartplan_core::RadioParams {
            mode: nartplan_core::LinkMode::Distance { range_m: 1.5 },
            ..nartplan_core::RadioParams::PAPER_80211G
        };
        b.uav().unwrap().uav().unwrap();
        let mut m = Box::new(Mission::new());
        b.build_into(&mut m).unwrap();
        let c = PlannerConfig {
            chains: 3,
            budget: Some(300),
            ..cfg()
        };
        for t in [1, 2, 3] {
            let e = run_chains(&m, &c, t, &AtomicU64::new(0), &mut || {}).unwrap_err();
            assert!(e.to_string().contains("cannot be met"), "{t} threads: {e}");
        }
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
