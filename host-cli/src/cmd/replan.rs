//! `nartplan replan`: the UAVs meet at step `s0` of a plan; replan the rest
//! of the mission with what they know then (SPEC 11, replanning), as the
//! aircraft would on board, and write the new whole plan.
//!
//! The rendezvous is the one the Cortex-M firmware test simulates: every
//! agent exchanges at `s0`, so each knows every explorer's visits of steps
//! `0..=s0` and its last exchanges are at `s0`; each UAV is where the plan
//! puts it at `s0`, with the plan's heading and `E0` minus its flown energy.
//! `--lost` drops UAVs (the others take over their area), `--poc` replaces
//! the prior by an updated map (an area cleared, a new sighting).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{anyhow, bail, Result};
use clap::Args;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

use nartplan_core::plan::replan::{
    assemble, prepare, state_at, Rendezvous, ReplanScratch, ReplanSearch,
};
use nartplan_core::plan::ReplanOutcome;
use nartplan_core::plan::{Chain, PlannerConfig};
use nartplan_core::{Cell, KnownVisits, LastExchange, Objective, UavState};
use serde_json::{json, Map, Value};

use crate::cmd::eval;
use crate::cmd::plan::{progress_bar, write_plan_file, ScheduleArgs};
use crate::mission_file::load_mission;
use crate::output::check_target;
use crate::plan_file::load_plan;
use crate::report::{emit, num, Count};
use crate::search::{
    budget_cap, checked_config, outcome_name, pick, run_chains_with, threads_or_default,
    total_candidates, MAX_THREADS,
};

/// Arguments of `nartplan replan`.
#[derive(Args, Debug)]
pub struct ReplanArgs {
    /// The mission file (TOML).
    pub mission: PathBuf,
    /// The current plan (JSON), valid for the mission.
    pub plan: PathBuf,
    /// The rendezvous step s0: everything up to it stays as planned. A UAV
    /// whose path ends before s0 has landed: it is left out of the rest, as a
    /// lost one (with a note).
    /// (Any whole number: one past every path is named against the plan's
    /// longest path; one past 2^64, against the capacity of a plan.)
    #[arg(long, value_name = "S0", value_parser = parse_step)]
    pub at: u64,
    /// A UAV (index, as in the plan's `"uav<index>"`) lost at s0: its path ends
    /// there and the others take over its area. Repeatable, several per
    /// flag: `--lost 0 2`.
    #[arg(long, value_name = "UAV", num_args = 1.., action = clap::ArgAction::Append)]
    pub lost: Vec<usize>,
    /// A mission file on the same grid whose POC map is the updated prior for
    /// the rest (instead of the mission's map discounted by the visits so far).
    #[arg(long, value_name = "MISSION.toml")]
    pub poc: Option<PathBuf>,
    /// Seed of the random streams.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Annealing chains (the first starts from the current plan's rest; 1 to
    /// 4096). Default: the core's rule for the budget, clamp(budget / 500000,
    /// 1, 15); 15 without a budget.
    #[arg(long)]
    pub chains: Option<u32>,
    /// Worker threads, 1 to 256, never more than the chains (default: the
    /// available parallelism). Does not change the result.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_THREADS as i64))]
    pub threads: Option<u32>,
    /// Cap on candidates evaluated, all chains together; 0 means no cap, the
    /// whole schedule, as `budget = 0` in the C API (default: no cap).
    #[arg(long, value_name = "CANDIDATES")]
    pub budget: Option<u64>,
    /// The temperature schedule (as `plan`'s).
    #[command(flatten)]
    pub schedule: ScheduleArgs,
    /// Write the new plan file (JSON) here (`-`: standard output); it is written
    /// whole or not at all, and never over a device, a FIFO, a directory, a read-only file or an input.
    #[arg(short = 'o', long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Print the new plan file (JSON) on stdout instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// No progress bar.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// Parses `--at`: a whole number of steps (past the plan's paths: named
/// against the plan later).
fn parse_step(s: &str) -> Result<u64, String> {
    s.parse::<u64>().map_err(|_| {
        if crate::cmd::experiment::is_whole(s) {
            format!(
                "\"{s}\" is past every path: a plan has at most {} steps",
                nartplan_core::capacity::MAX_STEPS
            )
        } else {
            format!("\"{s}\" is not a step: a whole number, 0 or more")
        }
    })
}

/// `J`, `E` and the penalty of an objective as JSON.
fn objective_json(o: &Objective) -> Value {
    json!({ "J": num(o.j), "E": num(o.e), "penalty": num(o.penalty) })
}

/// A `[geo]` frame as the mission file writes it.
fn frame_text(f: &nartplan_core::geo::GeoFrame) -> String {
    format!(
        "origin [{}, {}], rotation_deg {}, home_alt_m {}",
        f.origin_lat_deg, f.origin_lon_deg, f.rotation_deg, f.home_alt_m
    )
}

/// [`prepare`] with a chain of its own for the check of the rest's
/// rendezvous, gone when it returns (a debug build keeps a `Chain` being
/// boxed on the stack of the function that boxes it, 1.4 MiB; the chains
/// that run are boxed further down).
fn prepared(
    m: &nartplan_core::Mission,
    at: &Rendezvous<'_>,
    cfg: &PlannerConfig,
    scratch: &mut ReplanScratch,
) -> nartplan_core::Result<ReplanSearch> {
    let mut chain = Box::new(Chain::new());
    prepare(m, at, cfg, scratch, &mut chain)
}

/// Runs `nartplan replan`.
pub fn run(args: &ReplanArgs) -> Result<()> {
    let mut inputs: Vec<&std::path::Path> = vec![&args.mission, &args.plan];
    inputs.extend(args.poc.as_deref());
    if let Some(out) = &args.output {
        check_target(out, &inputs)?;
    }
    let lm = load_mission(&args.mission)?;
    let m = &*lm.mission;
    let (file, current) = load_plan(&args.plan, m)?;
    m.validate_plan(&current).map_err(|e| {
        anyhow!(
            "{}: {}",
            args.plan.display(),
            eval::describe_plan_error(&e, m, &file, &current)
        )
    })?;
    let n_uavs = m.n_uavs();
    for &u in &args.lost {
        if u >= n_uavs {
            bail!(
                "--lost {u}: the mission has {n_uavs} UAVs (indices 0 to {})",
                n_uavs - 1
            );
        }
    }
    for (i, &u) in args.lost.iter().enumerate() {
        if args.lost[..i].contains(&u) {
            let given: Vec<String> = args.lost.iter().map(usize::to_string).collect();
            bail!(
                "--lost {}: UAV {u} is lost twice; give each lost UAV once",
                given.join(" ")
            );
        }
    }
    let at = args.at;
    // A UAV whose path ends before s0 has landed (SPEC 13: its lifetime is
    // its path's length): like a lost one it is not in the rest, its path unchanged.
    let landed: Vec<usize> = (0..n_uavs)
        .filter(|&u| current.paths[u].len() as u64 <= at && !args.lost.contains(&u))
        .collect();
    let longest = current.paths.iter().map(|p| p.len()).max().unwrap_or(0);
    let past_every_path = at >= longest as u64;
    if (!landed.is_empty() && (0..n_uavs).all(|u| landed.contains(&u) || args.lost.contains(&u)))
        || past_every_path
    {
        bail!(
            "--at {at}: no UAV is still flying then (the plan's longest path has {longest} cells, steps 0 to {}; lost: {:?})",
            longest.saturating_sub(1),
            args.lost
        );
    }
    // Below the longest path's length, which fits a step.
    let s0 = u16::try_from(at).map_err(|_| anyhow!("--at {at}: past every path"))?;
    for &u in &landed {
        eprintln!(
            "note: uav{u}'s path ends at step {} (before --at {s0}): it has landed and is not in the replan",
            current.paths[u].len().saturating_sub(1)
        );
    }
    let mut states = Vec::with_capacity(n_uavs);
    for u in 0..n_uavs {
        if current.paths[u].len() <= s0 as usize {
            // Landed, or lost after its path ended: not flying, nothing to take over from.
            states.push(UavState {
                cell: current.paths[u].last().copied().unwrap_or(0),
                heading: None,
                energy: 0.0,
                flying: false,
            });
            continue;
        }
        let mut st = state_at(m, &current, u, s0).map_err(|e| anyhow!("--at {s0}: {e}"))?;
        st.flying = !args.lost.contains(&u);
        states.push(st);
    }
    // Everyone meets at s0: each knows every explorer's visits of steps 0..=s0.
    let mut visits = vec![0u16; m.grid().len()];
    for (i, a) in m.agents().iter().enumerate() {
        if !a.explorer {
            continue;
        }
        for s in 0..=s0 as usize {
            let cell: Option<Cell> = match a.kind {
                nartplan_core::AgentKind::Uav => current.paths[a.uav as usize].get(s).copied(),
                _ => m.entity_cell(i, s),
            };
            if let Some(c) = cell {
                visits[c as usize] = visits[c as usize].saturating_add(1);
            }
        }
    }
    let last = vec![LastExchange { etd: s0, relay: s0 }; m.agents().len()];
    let updated = match &args.poc {
        None => None,
        Some(path) => {
            let other = load_mission(path)?;
            let g = other.mission.grid();
            if (g.width(), g.height()) != (m.grid().width(), m.grid().height()) {
                bail!(
                    "--poc {}: its grid is {} x {}, the mission's {} x {}",
                    path.display(),
                    g.width(),
                    g.height(),
                    m.grid().width(),
                    m.grid().height()
                );
            }
            let (side, ours) = (g.cell_m(), m.grid().cell_m());
            if side != ours {
                bail!(
                    "--poc {}: its cells are {side} m, the mission's {ours} m: not the same grid",
                    path.display()
                );
            }
            if let (Some(a), Some(b)) = (other.mission.geo(), m.geo()) {
                if a != b {
                    bail!(
                        "--poc {}: its [geo] frame is {}, the mission's {}: not the same grid",
                        path.display(),
                        frame_text(&a),
                        frame_text(&b)
                    );
                }
            }
            Some(
                (0..g.len())
                    .map(|c| other.mission.poc(c as Cell))
                    .collect::<Vec<f32>>(),
            )
        }
    };
    let at = Rendezvous {
        plan: &current,
        s0,
        states: &states,
        visits: KnownVisits::Counts(&visits),
        last_exchange: &last,
        poc: updated.as_deref(),
    };
    let cfg = checked_config(PlannerConfig {
        schedule: args.schedule.schedule()?,
        chains: args
            .chains
            .unwrap_or_else(|| nartplan_core::plan::default_chains(budget_cap(args.budget))),
        budget: budget_cap(args.budget),
        seed: args.seed,
    })?;
    let mut scratch = Box::new(ReplanScratch::new());
    let mut new_plan = nartplan_core::Plan::new();
    let failed = |e: nartplan_core::Error| anyhow!("cannot replan at step {s0}: {e}");
    // The core's replan (`plan::replan::replan`) in its three parts, its
    // chains on worker threads: the same plan for any number of threads.
    let search = prepared(m, &at, &cfg, &mut scratch).map_err(failed)?;
    let chains = cfg.active_chains();
    let threads = threads_or_default(args.threads).min(chains as usize);
    let bar = progress_bar(args.quiet, total_candidates(&cfg));
    let done = AtomicU64::new(0);
    let current: Mutex<Option<Objective>> = Mutex::new(None);
    let start = |c: u32, chain: &mut Chain| -> Result<()> {
        let rest = search
            .start_chain(&scratch, &cfg, c, chain)
            .map_err(failed)?;
        if let Some(rest) = rest {
            *current.lock().unwrap_or_else(|e| e.into_inner()) = Some(rest);
        }
        Ok(())
    };
    let t0 = std::time::Instant::now();
    let results = run_chains_with(
        scratch.mission(),
        &cfg,
        chains,
        &start,
        threads,
        &done,
        &mut || bar.set_position(done.load(Ordering::Relaxed)),
    );
    let wall = t0.elapsed();
    bar.finish_and_clear();
    let r = pick(results?)?;
    assemble(&at, &r.winner.plan, &mut new_plan).map_err(failed)?;
    let current = current
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
        .ok_or_else(|| anyhow!("internal: chain 0 of the replan did not start"))?;
    let o = ReplanOutcome {
        current,
        repaired: search.repaired,
        replanned: r.winner.best,
        outcome: r.outcome,
        candidates: r.evaluated,
    };
    let written = write_plan_file(
        &lm,
        &new_plan,
        &cfg,
        o.outcome,
        |_| {
            let mut extra = Map::new();
            extra.insert(
                "replan".into(),
                json!({
                    "from": args.plan.display().to_string(),
                    "s0": s0,
                    "lost": args.lost,
                    "landed": landed,
                    "poc": args.poc.as_ref().map(|p| p.display().to_string()),
                    "before": objective_json(&o.current),
                    "after": objective_json(&o.replanned),
                    "repaired": o.repaired,
                    "candidates": o.candidates,
                }),
            );
            extra
        },
        args.output.as_deref().map(|p| (p, &inputs[..])),
        args.json,
    )?;
    let Some(mut out) = written else {
        return Ok(());
    };
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "replan   at step {s0} of {}, lost UAVs {:?}{}, prior {}",
        args.plan.display(),
        args.lost,
        if landed.is_empty() {
            String::new()
        } else {
            format!(", landed {landed:?}")
        },
        args.poc.as_ref().map_or(
            "the mission's map discounted by the visits so far".to_string(),
            |p| format!("the map of {}", p.display())
        )
    );
    let _ = writeln!(
        out,
        "rest     J {:.6} before, {:.6} after ({:+.6}){}",
        o.current.j,
        o.replanned.j,
        o.replanned.j - o.current.j,
        if o.repaired {
            ", the current rest repaired to fit the energy"
        } else {
            ""
        }
    );
    let _ = writeln!(
        out,
        "search   seed {}, {}, {} ({} in {:.2} s on {})",
        cfg.seed,
        Count(u64::from(cfg.chains), "chain"),
        outcome_name(o.outcome),
        Count(o.candidates, "candidate"),
        wall.as_secs_f64(),
        Count(threads as u64, "thread"),
    );
    emit(&out)
}
