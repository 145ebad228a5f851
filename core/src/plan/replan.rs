//! Replanning at a rendezvous (SPEC section 11; issue 5): when UAVs meet at
//! step `s0`, optimise the rest of the mission with what they now know.
//!
//! 1. The inputs are checked against the current plan (each flying UAV is at
//!    its plan's cell at `s0`, with its plan's heading).
//! 2. The *remainder mission* is built into the scratch
//!    ([`Mission::remainder_into`]): the lost UAVs left out, every other UAV
//!    starting at its `s0` cell with its heading and remaining energy (capped
//!    at what `E0` leaves after its flown path, so the whole new plan stays
//!    within `E0`: a battery reading above the model's is not spent), the POC
//!    map discounted by the known visits (`POC'(c) = POC(c) (1 - pod)^v(c)`, so
//!    the others take over a lost UAV's unsearched area) or replaced by an
//!    updated map, steps, VoM and discount taken at absolute steps.
//! 3. The current plan's remainder (its paths from `s0` on; a UAV with less
//!    energy than its path needs is cut and re-extended by the battery repair)
//!    is the start of chain 0 (with a budget, the best by score of it and the
//!    meeting starts, [`meeting_steps`]; when that misses a global rendezvous
//!    of the rest, the attraction start that meets them if it scores higher,
//!    so Baselines B and C start every chain meeting them, SPEC section 9);
//!    chains `1..N` start from attraction plans, as in
//!    [`plan`](crate::plan::plan), and the best result wins (ties: the lowest
//!    chain). Chain 0 starts from the current remainder or a start of higher
//!    score, so the new plan is never worse, by the score over the rest of the mission
//!    (`J` minus any rendezvous penalty, on the remainder mission), than the
//!    current remainder. A chain whose share of the budget is 0 does not run
//!    (a budget of 0 itself is an error, [`Error::ZeroBudget`]: `None` is no cap).
//! 4. The new plan is the current plan up to `s0` followed by the new
//!    remainder. A lost UAV's path is the current one up to step `s0` at most
//!    (cut after `s0`: it takes no part in the rest, and its recorded past is
//!    unchanged).
//!
//! A meeting of only some of the flying UAVs is [`crate::plan::group`]'s
//! (SPEC 11a): the same steps, with the non-members' paths frozen, their
//! links with members kept, and every chain started from the current rest.

use crate::capacity::{MAX_AGENTS, MAX_CELLS, MAX_STEPS};
use crate::error::{Error, Item, Result};
use crate::evaluate::Objective;
use crate::mission::{Mission, Remainder, RestPoc};
use crate::path::{Path, Plan};
use crate::plan::anneal::{chain_candidates, chain_rng, temperature_scale, Chain};
use crate::plan::group::{all_uavs, fill};
use crate::plan::moves::{clear_visits, count_visits, repair};
use crate::plan::{better, drive, Outcome, PlannerConfig, Progress};

pub use crate::mission::{KnownVisits, LastExchange, UavState};

/// Meeting starts a budgeted replan's chain 0 chooses from besides the
/// current rest ([`meeting_steps`]).
pub const MEETING_STARTS: usize = 4;

/// The meeting steps of meeting start `k` (1 to [`MEETING_STARTS`]) of the
/// remainder mission `m`, into `out`: `k` meetings evenly spread over the
/// steps the UAVs can still fly, `j * floor(L / (k + 1))` for `j = 1..=k`,
/// with `L = floor(E / c)` the straight moves of the UAV with the least
/// energy `E` left that can still make one (`c`: a straight move's cost);
/// empty when no UAV can move or the spacing is 0.
///
/// A budgeted replan (all flying UAVs in the meeting) starts chain 0 from
/// the best, by score, of the current rest and the [`meeting_plan`]s with
/// these steps (in the order of `k`), so the new plan still never scores
/// below the current rest. A short search rarely brings UAVs that have
/// drifted apart back together; a start in which they meet gives it that
/// for free. Measured on environment A, losing UAV 1 at step 30, 20 seeds,
/// 20,000 candidates: mean `J` over the rest 0.171 from the rest alone (5
/// seeds never meet again), 0.209 with the meeting starts (README,
/// "Replanning with a small budget").
///
/// [`meeting_plan`]: crate::plan::attraction::meeting_plan
pub fn meeting_steps(m: &Mission, k: usize, out: &mut heapless::Vec<u16, MEETING_STARTS>) {
    out.clear();
    let straight = m.moves().straight();
    let life = (0..m.n_uavs())
        .map(|u| m.uav_budget(u) / straight)
        .filter(|&l| l >= 1.0)
        .fold(f32::INFINITY, f32::min);
    if !life.is_finite() || k == 0 || k > MEETING_STARTS {
        return;
    }
    let every = (life as u32).min(u16::MAX as u32) / (k as u32 + 1);
    if every == 0 {
        return;
    }
    for j in 1..=k as u32 {
        let _ = out.push((j * every) as u16);
    }
}

/// What replanning starts from: the mission's state at the rendezvous step `s0`.
#[derive(Clone, Copy)]
pub struct Rendezvous<'a> {
    /// The plan flown so far and planned for the rest (valid for the mission).
    pub plan: &'a Plan,
    /// The rendezvous step `s0` (absolute, from the start of the mission).
    pub s0: u16,
    /// Each UAV's state at `s0`, in UAV order.
    pub states: &'a [UavState],
    /// The visits known after the exchanges of step `s0` (SPEC section 5), the
    /// visits of step `s0` included. Unused when `poc` is given.
    pub visits: KnownVisits<'a>,
    /// Each agent's last exchanges (mission order), absolute steps `<= s0`: `s0`
    /// for those who exchange at the rendezvous. A lost UAV's entry is ignored.
    pub last_exchange: &'a [LastExchange],
    /// An updated POC map for the rest of the mission (one value per cell, total
    /// at most 1), used as it is: it is the new prior, already accounting for
    /// what was searched. `None`: the mission's map discounted by `visits`.
    pub poc: Option<&'a [f32]>,
}

/// How a replan ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReplanOutcome {
    /// The objective over the rest of the mission (on the remainder mission) of
    /// the current plan's remainder, repaired if it did not fit (see `repaired`).
    pub current: Objective,
    /// Whether the current remainder had to be repaired to be valid (a UAV with
    /// less energy than its planned path needs: cut, then extended greedily).
    pub repaired: bool,
    /// The objective over the rest of the new plan; its score is at least `current`'s.
    pub replanned: Objective,
    /// Whether the search finished, ran out of budget or was cancelled (the plan is valid in every case).
    pub outcome: Outcome,
    /// Candidates evaluated, all chains together (at most the budget).
    pub candidates: u64,
}

/// Working memory of [`replan`]: the remainder mission and its plans (no heap).
/// The annealing chain is passed separately, so a planner can lend its own.
pub struct ReplanScratch {
    mission: Mission,
    current: Plan,
    best: Plan,
    visits: [u16; MAX_CELLS],
}

impl Default for ReplanScratch {
    fn default() -> Self {
        ReplanScratch::new()
    }
}

impl ReplanScratch {
    /// Fresh scratch (usable in a static).
    #[inline(always)]
    pub const fn new() -> ReplanScratch {
        ReplanScratch {
            mission: Mission::new(),
            current: Plan::new(),
            best: Plan::new(),
            visits: [0; MAX_CELLS],
        }
    }
    /// The remainder mission of the last replan (its step 0 is the rendezvous step).
    pub fn mission(&self) -> &Mission {
        &self.mission
    }
}

/// The state UAV `u` has at step `s0` if it flew `plan` exactly: its cell,
/// the direction of its last move, and `E0` minus the energy of its path up to `s0`
/// (at least 0). `flying` is true.
pub fn state_at(m: &Mission, plan: &Plan, u: usize, s0: u16) -> Result<UavState> {
    let path = plan.paths.get(u).ok_or(Error::PlanAgentMismatch {
        expected: m.n_uavs(),
        got: plan.paths.len(),
    })?;
    let s = s0 as usize;
    let Some(&cell) = path.get(s) else {
        return Err(Error::StepBeyondPath {
            uav: u as u8,
            step: s0,
            len: path.len() as u16,
        });
    };
    let energy = energy_left(m, path, u, s).ok_or(Error::NotAdjacent {
        uav: u as u8,
        step: s0,
    })?;
    Ok(UavState {
        cell,
        heading: heading_at(m, path, s),
        energy,
        flying: true,
    })
}

/// `E0` (UAV `u`'s budget in `m`) minus the energy of `path` up to step `s`,
/// at least 0; `None` when two steps of it are not adjacent.
fn energy_left(m: &Mission, path: &[u16], u: usize, s: usize) -> Option<f32> {
    let flown = path.get(..=s).unwrap_or(path);
    let used = m
        .moves()
        .path_energy_from(m.grid(), flown, m.uav_heading(u))?;
    Some((m.uav_budget(u) - used).max(0.0))
}

/// The past (steps before `s0`; a lost UAV's up to `s0`) and the new future
/// (`rest`'s next path, from `s0` on) of one UAV of the replanned plan.
fn pieces<'a>(
    (path, st): (&'a Path, &UavState),
    rest: &mut core::slice::Iter<'a, Path>,
    s0: usize,
) -> (&'a [u16], &'a [u16]) {
    if st.flying {
        let future: &[u16] = rest.next().map_or(&[], |r| r.as_slice());
        (path.get(..s0).unwrap_or(&[]), future)
    } else {
        (path.get(..(s0 + 1).min(path.len())).unwrap_or(&[]), &[])
    }
}

/// Direction of the move into step `s` of `path` (`None` at step 0).
fn heading_at(m: &Mission, path: &[u16], s: usize) -> Option<u8> {
    let prev = *path.get(s.checked_sub(1)?)?;
    m.grid().move_direction(prev, *path.get(s)?)
}

/// Replans the rest of the mission `m` from the rendezvous `at` with the
/// annealing schedule, chains, candidate budget and seed of `cfg` (module
/// docs), using `scratch` and `chain` as working memory. On success the new
/// plan is written to `out`: equal to `at.plan` on steps `0..=s0` for every
/// flying UAV, a lost UAV's path cut after `s0`. `progress` is called every
/// few thousand candidates; returning `false` cancels (the plan is then the best so far).
///
/// The result depends only on the inputs and `cfg` (not on how much memory was
/// reused). Errors name the offending input: a state count that is not the
/// UAV count ([`Error::StateCountMismatch`]), a flying UAV whose path ends
/// before `s0` ([`Error::StepBeyondPath`]), a state cell or heading that is not
/// the plan's at `s0` ([`Error::StateCellMismatch`],
/// [`Error::StateHeadingMismatch`], [`Error::InvalidHeading`]), an energy that
/// is NaN or outside `[0, E0]` ([`Error::OutOfRange`] with
/// [`Param::RemainingEnergy`](crate::Param::RemainingEnergy)), a last exchange
/// after `s0`, a bad POC map, or no UAV flying ([`Error::NoFlyingUav`]).
pub fn replan(
    m: &Mission,
    at: &Rendezvous<'_>,
    cfg: &PlannerConfig,
    scratch: &mut ReplanScratch,
    chain: &mut Chain,
    out: &mut Plan,
    progress: &mut dyn FnMut(Progress) -> bool,
) -> Result<ReplanOutcome> {
    replan_members(m, at, u32::MAX, cfg, scratch, chain, out, progress)
}

/// [`replan`] for a meeting of the UAVs of `members` (bit per UAV; the
/// caller has checked that every member is flying). Every flying UAV that is
/// not a member is *frozen* (SPEC 11a, [`crate::plan::group`]): its path is
/// kept whole (its energy for the rest is what its planned rest needs, its
/// path is never repaired), the chains move only members and keep every
/// commitment, and every chain starts from the current rest. With no frozen
/// UAV this is [`replan`], step for step.
#[allow(clippy::too_many_arguments)]
pub(crate) fn replan_members(
    m: &Mission,
    at: &Rendezvous<'_>,
    members: u32,
    cfg: &PlannerConfig,
    scratch: &mut ReplanScratch,
    chain: &mut Chain,
    out: &mut Plan,
    progress: &mut dyn FnMut(Progress) -> bool,
) -> Result<ReplanOutcome> {
    let search = prepare_members(m, at, members, cfg, scratch, chain)?;
    let chains = cfg.active_chains();
    let total: u64 = (0..chains).map(|c| chain_candidates(cfg, c)).sum();
    let mut done = 0u64;
    let mut best: Option<(Objective, u32)> = None;
    let mut current = Objective::default();
    let mut outcome = Outcome::Finished;
    for c in 0..chains {
        if let Some(rest) = search.start_chain(scratch, cfg, c, chain)? {
            current = rest;
        }
        let rm = &scratch.mission;
        if drive(chain, rm, c + 1 == chains, &mut done, total, progress) {
            outcome = Outcome::Cancelled;
        }
        if chain.stopped_by_budget() && outcome == Outcome::Finished {
            outcome = Outcome::BudgetReached;
        }
        let obj = chain.best_objective();
        if best.is_none_or(|(b, ib)| better(&obj, c, &b, ib)) {
            scratch.best.clone_from(chain.best_plan());
            best = Some((obj, c));
        }
        if outcome == Outcome::Cancelled {
            break;
        }
    }
    assemble(at, &scratch.best, out)?;
    Ok(ReplanOutcome {
        current,
        repaired: search.repaired,
        replanned: best.map(|b| b.0).unwrap_or(current),
        outcome,
        candidates: done,
    })
}

/// A replan prepared by [`prepare`]: the remainder mission and the current
/// rest are in the [`ReplanScratch`], and its chains
/// ([`ReplanSearch::start_chain`]) may run on any [`Chain`], one after
/// another or on threads: each chain's result depends only on the inputs,
/// the configuration and its index. [`replan`] is [`prepare`], the chains
/// `0..cfg.active_chains()` (those with a candidate) in order (the best by
/// [`better`], ties to the lowest index: [`ReplanOutcome::replanned`]), then
/// [`assemble`] of the winner's plan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReplanSearch {
    /// The current rest had to be repaired ([`ReplanOutcome::repaired`]).
    pub repaired: bool,
    /// The remainder mission's UAVs that the chains move (bit per UAV).
    rest_members: u32,
    /// Some flying UAVs are frozen (group replanning, SPEC 11a).
    group: bool,
    /// Every chain starts from the current rest: it meets the rest's global
    /// rendezvous, which the attraction start can meet in no cell or area.
    from_rest: bool,
    /// The chains' temperature factor ([`temperature_scale`]).
    scale: f32,
}

impl ReplanSearch {
    /// Starts chain `c` of the replan in `chain`, on the remainder mission
    /// (`scratch.mission()`) to evaluate [`chain_candidates`]`(cfg, c)`
    /// candidates; run it there with [`Chain::run`]. Chain 0 starts from the
    /// current rest (with a budget and no frozen UAV, the best of it and the
    /// meeting starts, [`meeting_steps`]; with no frozen UAV, a rest that
    /// misses a global rendezvous gives way to the start that meets them,
    /// SPEC section 9; when the attraction start can meet them in no cell
    /// or area but the current rest meets them, every chain starts from the
    /// rest) and returns the current rest's
    /// objective ([`ReplanOutcome::current`]); the others start from
    /// attraction plans (group replanning: the current rest, each with its
    /// own stream) and return `None`. `scratch` and `cfg` must be those of
    /// the [`prepare`] that made `self`.
    pub fn start_chain(
        &self,
        scratch: &ReplanScratch,
        cfg: &PlannerConfig,
        c: u32,
        chain: &mut Chain,
    ) -> Result<Option<Objective>> {
        let rm = &scratch.mission;
        let share = chain_candidates(cfg, c);
        let rng = chain_rng(cfg.seed, c);
        if c == 0 && !self.group {
            let rest = &scratch.current;
            let meetings = cfg.budget.is_some();
            let current =
                chain.start_from_rest(rm, rest, meetings, &cfg.schedule, rng, share, self.scale);
            return Ok(Some(current));
        }
        if self.group || self.from_rest {
            // Every chain from the current rest, each with its own stream.
            chain.start_from(rm, &scratch.current, &cfg.schedule, rng, share, self.scale);
            if self.group {
                // The links of the current rest between members and frozen
                // UAVs are commitments, kept by every chain.
                let all = all_uavs(rm.n_uavs());
                fill(
                    rm,
                    &scratch.current,
                    0,
                    self.rest_members,
                    all,
                    chain.commitments_mut(),
                );
                chain.constrain(rm, self.rest_members);
            }
            return Ok((c == 0).then(|| chain.initial_objective()));
        }
        chain.start(rm, cfg, c)?;
        Ok(None)
    }
}

/// Steps 1 to 3 of [`replan`] (module docs): checks the inputs, builds the
/// remainder mission and the current rest into `scratch` (`chain` lends its
/// working memory to check the rest's rendezvous), and returns what its
/// chains start from. The errors are [`replan`]'s.
pub fn prepare(
    m: &Mission,
    at: &Rendezvous<'_>,
    cfg: &PlannerConfig,
    scratch: &mut ReplanScratch,
    chain: &mut Chain,
) -> Result<ReplanSearch> {
    prepare_members(m, at, u32::MAX, cfg, scratch, chain)
}

/// [`prepare`] for a meeting of the UAVs of `members` ([`replan_members`]).
fn prepare_members(
    m: &Mission,
    at: &Rendezvous<'_>,
    members: u32,
    cfg: &PlannerConfig,
    scratch: &mut ReplanScratch,
    chain: &mut Chain,
) -> Result<ReplanSearch> {
    cfg.validate()?;
    m.validate_plan(at.plan)?;
    if at.states.len() != m.n_uavs() {
        return Err(Error::StateCountMismatch {
            expected: m.n_uavs(),
            got: at.states.len(),
        });
    }
    let s0 = at.s0 as usize;
    for (u, (path, st)) in at.plan.paths.iter().zip(at.states).enumerate() {
        if !st.flying {
            continue;
        }
        let uav = u as u8;
        let Some(&cell) = path.get(s0) else {
            return Err(Error::StepBeyondPath {
                uav,
                step: at.s0,
                len: path.len() as u16,
            });
        };
        if st.cell != cell {
            return Err(Error::StateCellMismatch {
                uav,
                step: at.s0,
                plan: cell,
                state: st.cell,
            });
        }
        if let Some(h) = st.heading.filter(|&h| h > 7) {
            return Err(Error::InvalidHeading { uav, heading: h });
        }
        let plan_heading = heading_at(m, path, s0);
        if st.heading != plan_heading {
            return Err(Error::StateHeadingMismatch {
                uav,
                step: at.s0,
                plan: plan_heading,
                state: st.heading,
            });
        }
    }

    // Each flying UAV's remaining energy, capped at what E0 leaves after its
    // flown path, so the whole new plan stays within E0 (up to the rounding
    // `validate_plan` allows): a battery reading above the model's prediction
    // cannot be spent in it. States from `state_at` are at the cap already.
    let lost = UavState {
        cell: 0,
        heading: None,
        energy: 0.0,
        flying: false,
    };
    let mut uavs = [lost; MAX_AGENTS];
    let mut frozen = 0u32;
    for (u, (path, st)) in at
        .plan
        .paths
        .iter()
        .zip(at.states)
        .enumerate()
        .take(MAX_AGENTS)
    {
        uavs[u] = *st;
        if st.flying && members & (1 << u) == 0 {
            // A frozen UAV flies its planned rest: its budget is what that
            // needs (at least the plan's energy left, at most E0), whatever its
            // state says, so it always fits and is never repaired.
            frozen |= 1 << u;
            let left = energy_left(m, path, u, s0).unwrap_or(0.0);
            let rest = path.get(s0..).unwrap_or(&[]);
            let needs = m
                .moves()
                .path_energy_from(m.grid(), rest, heading_at(m, path, s0))
                .unwrap_or(0.0);
            uavs[u].energy = left.max(needs).min(m.uav_budget(u));
        } else if st.flying {
            // `at.plan` is valid, so its paths are adjacent. An energy outside
            // [0, E0] (or NaN) stays, for remainder_into's error.
            let left = energy_left(m, path, u, s0).unwrap_or(0.0);
            if st.energy > left && st.energy <= m.uav_budget(u) {
                uavs[u].energy = left;
            }
        }
    }
    let uavs = &uavs[..at.states.len().min(MAX_AGENTS)];

    // The remainder mission.
    let poc = match at.poc {
        Some(map) => RestPoc::Map(map),
        None => RestPoc::Discounted(at.visits),
    };
    m.remainder_into(
        &Remainder {
            s0: at.s0,
            uavs,
            last_exchange: at.last_exchange,
            poc,
            start_visited: true,
        },
        &mut scratch.mission,
    )?;
    let rm = &scratch.mission;

    // The current plan's remainder, repaired where a member's energy no longer
    // suffices; `rest_frozen`: the frozen UAVs, by remainder index.
    scratch.current.paths.clear();
    let mut rest_frozen = 0u32;
    for (u, (path, st)) in at.plan.paths.iter().zip(at.states).enumerate() {
        if st.flying {
            if frozen & (1 << u) != 0 {
                rest_frozen |= 1 << scratch.current.paths.len();
            }
            scratch.current.push_path(path.get(s0..).unwrap_or(&[]))?;
        }
    }
    let mut repaired = false;
    if rm.validate_plan(&scratch.current).is_err() {
        count_visits(&scratch.current, &mut scratch.visits);
        for u in 0..rm.n_uavs() {
            let fits = scratch.current.paths.get(u).is_some_and(|p| {
                p.len() <= rm.path_capacity()
                    && rm
                        .moves()
                        .path_energy_from(rm.grid(), p, rm.uav_heading(u))
                        .is_some_and(|e| e <= rm.uav_budget(u))
            });
            if !fits && rest_frozen & (1 << u) == 0 {
                repair(rm, &mut scratch.current, u, &mut scratch.visits);
                repaired = true;
            }
        }
        clear_visits(&scratch.current, &mut scratch.visits);
        rm.validate_plan(&scratch.current)?;
    }

    // The rendezvous of the rest: the check asks the UAVs that can fly to a
    // rendezvous to reach one cell or meeting area there. When it fails, no
    // attraction start can be steered to meet them, and every chain starts
    // from the current rest instead: it may meet them (e.g. because the UAVs
    // that cannot get there end their paths before), and if it does not, the
    // search still returns the best plan it finds, never below the rest by
    // score (the penalty counts the misses). A replan in flight cannot refuse
    // to replan: the UAVs fly on either way.
    let from_rest = chain.check_rendezvous(rm).is_err();
    Ok(ReplanSearch {
        repaired,
        rest_members: all_uavs(rm.n_uavs()) & !rest_frozen,
        group: rest_frozen != 0,
        from_rest,
        scale: temperature_scale(rm, cfg.budget),
    })
}

/// Step 4 of [`replan`]: the whole new plan into `out`, each flying UAV's
/// path up to step `s0` of `at.plan` followed by its path in `rest` (the
/// winning plan of the remainder mission, flying UAVs in order), a lost
/// UAV's path cut after `s0`. `out` is untouched on an error
/// ([`Error::CapacityExceeded`]: a path longer than the capacity).
pub fn assemble(at: &Rendezvous<'_>, rest: &Plan, out: &mut Plan) -> Result<()> {
    let s0 = at.s0 as usize;
    // The whole plan: the past unchanged, then the new remainder (checked to fit
    // before `out` is touched; the remainder's path capacity guarantees it).
    let mut futures = rest.paths.iter();
    for entry in at.plan.paths.iter().zip(at.states) {
        let (past, future) = pieces(entry, &mut futures, s0);
        if past.len() + future.len() > MAX_STEPS {
            return Err(Error::CapacityExceeded {
                what: Item::PathSteps,
                limit: MAX_STEPS,
                requested: past.len() + future.len(),
            });
        }
    }
    out.paths.clear();
    let mut futures = rest.paths.iter();
    for entry in at.plan.paths.iter().zip(at.states) {
        let (past, future) = pieces(entry, &mut futures, s0);
        let mut p = Path::new();
        let _ = p.extend_from_slice(past);
        let _ = p.extend_from_slice(future);
        let _ = out.paths.push(p);
    }
    Ok(())
}
