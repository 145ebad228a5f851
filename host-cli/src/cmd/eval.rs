//! `nartplan eval`: every metric of SPEC 13 for a plan of a mission.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use clap::Args;
use nartplan_core::{Error as CoreError, Knowledge, Metrics, Mission, Plan, StepRecord};
use serde_json::{Map, Value};

use crate::mission_file::{load_mission, LoadedMission};
use crate::output::{check_distinct, check_target, is_stdout, write_output};
use crate::plan_file::{agent_names, load_plan, plan_file, to_json_text, PlanFile};
use crate::report::{emit, metrics_json, Count};

/// Arguments of `nartplan eval`.
#[derive(Args, Debug)]
pub struct EvalArgs {
    /// The mission file (TOML).
    pub mission: PathBuf,
    /// The plan file (JSON).
    pub plan: PathBuf,
    /// Print the metrics as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write the per-step, per-agent series (VoM, CSI, EAK, reports, partners) as CSV
    /// (`-`: standard output). Never over a device, a FIFO, a read-only file, an input
    /// or the `-o` file.
    #[arg(long, value_name = "FILE")]
    pub series: Option<PathBuf>,
    /// Write the plan back out, every agent at every step, with its `"metrics"`
    /// (`-`: standard output). Never over a device, a FIFO, a read-only file, an input
    /// or the `--series` file.
    #[arg(short = 'o', long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

/// The UAV a core plan error is about, if any.
fn error_uav(e: &CoreError) -> Option<usize> {
    match *e {
        CoreError::EmptyPath { uav }
        | CoreError::NotAdjacent { uav, .. }
        | CoreError::PathCellNotValid { uav, .. }
        | CoreError::WrongStart { uav }
        | CoreError::OverBudget { uav, .. } => Some(uav as usize),
        _ => None,
    }
}

/// The first step at which UAV path `path` exceeds the energy budget.
fn over_budget_step(m: &Mission, path: &[nartplan_core::Cell]) -> Option<usize> {
    let mut e = 0.0f32;
    let mut prev = None;
    for (s, w) in path.windows(2).enumerate() {
        let dir = m.grid().move_direction(w[0], w[1])?;
        e += m.moves().cost(prev, dir);
        prev = Some(dir);
        if e > m.energy().budget {
            return Some(s + 1);
        }
    }
    None
}

/// Explains a core error about a plan: the plan agent's own name and, for a
/// path over budget, the step at which the budget runs out.
pub fn describe_plan_error(e: &CoreError, m: &Mission, file: &PlanFile, plan: &Plan) -> String {
    let mut msg = e.to_string();
    if let Some(u) = error_uav(e) {
        if let CoreError::OverBudget { .. } = e {
            if let Some(s) = plan.paths.get(u).and_then(|p| over_budget_step(m, p)) {
                let _ = write!(msg, " (the budget is exceeded at step {s})");
            }
        }
        let name = file
            .agents
            .iter()
            .filter(|a| a.kind == "uav")
            .nth(u)
            .map(|a| a.name.as_str());
        if let Some(n) = name {
            if n != format!("uav{u}") && !n.is_empty() {
                let _ = write!(msg, " (plan agent \"{n}\")");
            }
        }
    }
    msg
}

/// Evaluates a loaded plan: validation and every metric, and the series
/// when `series` is given (one CSV row per step and agent).
pub fn evaluate(
    lm: &LoadedMission,
    file: &PlanFile,
    plan: &Plan,
    plan_path: &std::path::Path,
    mut series: Option<&mut String>,
) -> Result<Metrics> {
    let m = &*lm.mission;
    let names = agent_names(m);
    let mut knowledge = Box::new(Knowledge::new());
    if let Some(out) = series.as_deref_mut() {
        out.push_str("step,agent,name,active,x,y,poc_gain,vom_etd,vom_relay,csi,csi_etd,csi_relay,reward,eak,reports,partners\n");
    }
    let f = |x: f32| {
        if x.is_finite() {
            format!("{x}")
        } else {
            String::new()
        }
    };
    let mut visit = |r: &StepRecord| {
        let Some(out) = series.as_deref_mut() else {
            return;
        };
        for (i, a) in r.agents.iter().enumerate() {
            let (x, y) = if a.active {
                let (x, y) = m.grid().xy(a.cell);
                (x.to_string(), y.to_string())
            } else {
                (String::new(), String::new())
            };
            let partners: Vec<&str> = (0..r.agents.len())
                .filter(|j| a.partners & (1 << j) != 0)
                .map(|j| names[j].as_str())
                .collect();
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                r.step,
                i,
                names[i],
                a.active as u8,
                x,
                y,
                f(r.poc_gain),
                f(a.vom_etd),
                f(a.vom_relay),
                f(a.csi),
                f(a.csi_etd),
                f(a.csi_relay),
                f(a.reward),
                f(a.eak),
                a.reports,
                partners.join(";")
            );
        }
    };
    nartplan_core::metrics(m, plan, &mut knowledge, &mut visit).map_err(|e| {
        anyhow!(
            "{}: invalid plan: {}",
            plan_path.display(),
            describe_plan_error(&e, m, file, plan)
        )
    })
}

/// Runs `nartplan eval`.
pub fn run(args: &EvalArgs) -> Result<()> {
    let inputs: [&Path; 2] = [&args.mission, &args.plan];
    let outputs: Vec<&Path> = args
        .series
        .iter()
        .chain(&args.output)
        .map(|p| p.as_path())
        .collect();
    for out in &outputs {
        check_target(out, &inputs)?;
    }
    let named: Vec<(&str, &Path)> = args
        .series
        .iter()
        .map(|p| ("--series", p.as_path()))
        .chain(args.output.iter().map(|p| ("-o", p.as_path())))
        .collect();
    check_distinct(&named)?;
    let on_stdout = outputs.iter().filter(|p| is_stdout(p)).count();
    if on_stdout > 1 || (on_stdout == 1 && args.json) {
        bail!("only one of --series -, -o - and --json can use standard output");
    }
    let lm = load_mission(&args.mission)?;
    lm.print_rendezvous_note();
    let (file, plan) = load_plan(&args.plan, &lm.mission)?;
    let mut series = args.series.as_ref().map(|_| String::new());
    let metrics = evaluate(&lm, &file, &plan, &args.plan, series.as_mut())?;
    if let (Some(path), Some(text)) = (&args.series, &series) {
        write_output(path, text.as_bytes(), &inputs).context("series file")?;
    }
    let mj = metrics_json(&metrics);
    if let Some(path) = &args.output {
        let mut extra: Map<String, Value> = file.extra.clone();
        extra.insert("metrics".into(), Value::Object(mj.clone()));
        let out = plan_file(&lm.mission, &plan, extra);
        write_output(path, to_json_text(&out).as_bytes(), &inputs).context("plan file")?;
    }
    if on_stdout == 1 {
        // Standard output carries the series or the plan file: no table.
        return Ok(());
    }
    if args.json {
        return emit(&format!(
            "{}\n",
            serde_json::to_string_pretty(&Value::Object(mj))?
        ));
    }
    emit(&table(&lm, &args.plan, &metrics))
}

/// The human-readable metrics table of `eval`.
pub fn table(lm: &LoadedMission, plan_path: &std::path::Path, x: &Metrics) -> String {
    let mut o = String::new();
    let m = &*lm.mission;
    let nv = m.grid().n_valid();
    let _ = writeln!(
        o,
        "mission  {} (use case {}, {}, {}, {})",
        lm.path.display(),
        lm.use_case_name(),
        Count(m.n_uavs() as u64, "UAV"),
        Count(m.agents().len() as u64, "agent"),
        Count(nv as u64, "valid cell")
    );
    let _ = writeln!(o, "plan     {}", plan_path.display());
    let _ = writeln!(o, "J        {:.6}   objective", x.j);
    let _ = writeln!(o, "E        {:.6}   objective without cooperation", x.e);
    let _ = writeln!(
        o,
        "TPOC     {:.3} %   probability the target is found",
        x.tpoc
    );
    let _ = writeln!(
        o,
        "EP       {:.4}   coverage ({} of {nv} valid cells)",
        x.ep,
        (x.ep * nv as f32).round() as u32
    );
    let _ = writeln!(o, "ETR      {}   reports of all explorers", x.etr);
    let _ = writeln!(
        o,
        "EART     {:.3} steps   mean time between reports",
        x.eart
    );
    let _ = writeln!(o, "ETAK     {:.4}   mean knowledge of the agents", x.etak);
    let _ = writeln!(o, "EIK      {:.4}   knowledge every agent shares", x.eik);
    if !m.rendezvous_steps().is_empty() {
        let _ = writeln!(
            o,
            "missed rendezvous  {} of {} (penalty {})",
            x.missed_rendezvous,
            m.rendezvous_steps().len(),
            x.penalty
        );
    }
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "{:<6} {:<10} {:>8} {:>10} {:>8}",
        "agent", "kind", "steps", "energy", "reports"
    );
    let names = agent_names(m);
    for (i, a) in m.agents().iter().enumerate() {
        let (steps, energy) = match a.kind {
            nartplan_core::AgentKind::Uav => (
                x.lifetimes.get(a.uav as usize).copied().unwrap_or(0),
                format!(
                    "{:.2}",
                    x.energy_used.get(a.uav as usize).copied().unwrap_or(0.0)
                ),
            ),
            _ => (
                x.lifetimes.iter().copied().max().unwrap_or(0),
                "-".to_string(),
            ),
        };
        let _ = writeln!(
            o,
            "{:<6} {:<10} {:>8} {:>10} {:>8}",
            names[i],
            a.kind.name(),
            steps,
            energy,
            x.reports.get(i).copied().unwrap_or(0)
        );
    }
    o
}
