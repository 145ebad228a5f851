//! `nartplan simulate`: Monte Carlo flights of a plan ([`crate::sim`]) —
//! detection probability and time, how often and how fast the detection
//! reaches the team (or the entity), exchanges per trial; and
//! `nartplan simulate merge`, which combines `--shard` outputs exactly.

use std::fmt::Write as _;
use std::io::IsTerminal as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

use anyhow::{anyhow, bail, Context, Result};
use clap::{Args, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use nartplan_core::plan::{default_chains, PlannerConfig, Schedule};
use nartplan_core::Plan;
use serde_json::{json, Map, Value};

use crate::cmd::experiment::{is_whole, parse_shard, Shard};
use crate::mission_file::{load_mission, LoadedMission};
use crate::output::check_target;
use crate::plan_file::load_plan;
use crate::report::{emit, Count};
use crate::search::{checked_config, threads_or_default};
use crate::sim::plot::{check_svg_path, curves_svg, Curves};
use crate::sim::stats::Tally;
use crate::sim::{Flight, Scratch};

/// What the UAVs do in flight.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Policy {
    /// Fly the plan as it is.
    Static,
    /// Every UAV flies with its own flight agent; UAVs that meet replan
    /// together (SPEC 11a, [`crate::sim::replan`]).
    Replan,
}

impl Policy {
    fn name(self) -> &'static str {
        match self {
            Policy::Static => "static",
            Policy::Replan => "replan",
        }
    }
}

/// `--lose UAV@STEP`: UAV index (as in the plan's `"uav<index>"`) and step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Loss {
    /// UAV index.
    pub uav: usize,
    /// First step the UAV is out of the mission.
    pub step: u16,
}

fn parse_loss(s: &str) -> Result<Loss, String> {
    let bad = || format!("\"{s}\" is not UAV@STEP (e.g. 1@30: UAV 1 lost from step 30 on)");
    let (u, st) = s.split_once('@').ok_or_else(bad)?;
    let (u, st) = (u.trim(), st.trim());
    let uav = u.parse().map_err(|_| bad())?;
    let step = st.parse().map_err(|_| {
        if is_whole(st) {
            // UAV@STEP, with a step past the largest a step counter holds.
            format!(
                "\"{s}\": step {st} is more than {}, the largest STEP",
                u16::MAX
            )
        } else {
            bad()
        }
    })?;
    Ok(Loss { uav, step })
}

fn parse_sigma(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && (0.0..=100.0).contains(&x) => Ok(x),
        _ => Err(format!(
            "\"{s}\" is not a standard deviation in [0, 100] dB"
        )),
    }
}

/// Arguments of `nartplan simulate`.
#[derive(Args, Debug)]
#[command(
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true,
    override_usage = "nartplan simulate <mission.toml> <plan.json> [--trials N] [--seed N] [--policy static|replan] [--lose UAV@STEP ...] [--shadowing-sigma DB] [--budget CANDIDATES] [--threads N] [--shard K/N] [--plot FILE] [--json]\n       nartplan simulate merge <files...>"
)]
pub struct SimulateArgs {
    /// `merge`: combine the JSON outputs of `--shard` runs.
    #[command(subcommand)]
    pub command: Option<SimulateCommand>,
    /// The mission file (TOML).
    #[arg(required = true)]
    pub mission: Option<PathBuf>,
    /// The plan file (JSON), valid for the mission.
    #[arg(required = true)]
    pub plan: Option<PathBuf>,
    /// Flights (trials), 1 to 2^64 - 1; trial t draws from its own random stream
    /// of --seed. The trials are tallied as they are flown: memory does not grow with N.
    #[arg(long, value_name = "N", default_value_t = 1000, value_parser = super::at_least_one)]
    pub trials: u64,
    /// Seed of the trials' random streams.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub seed: u64,
    /// static: fly the plan; replan: every UAV runs its own flight agent and UAVs that meet replan (SPEC 11a).
    #[arg(long, value_name = "static|replan", value_enum, default_value_t = Policy::Static)]
    pub policy: Policy,
    /// UAV lost from step STEP on (no detections, no links), e.g. 1@30. Repeatable, one per UAV.
    #[arg(long, value_name = "UAV@STEP", num_args = 1.., value_parser = parse_loss)]
    pub lose: Vec<Loss>,
    /// Log-normal shadowing of every link, dB (metres of range in distance mode);
    /// 0: the planner's deterministic rule (usable iff csi >= 0).
    #[arg(long, value_name = "DB", default_value_t = 0.0, value_parser = parse_sigma)]
    pub shadowing_sigma: f64,
    /// Candidates of each replan (only with --policy replan; default 3500, about 1 s on a 168 MHz Cortex-M4).
    #[arg(long, value_name = "CANDIDATES", value_parser = super::at_least_one)]
    pub budget: Option<u64>,
    /// Worker threads, 1 to 256 (default: the available parallelism). Does not change the result.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=crate::search::MAX_THREADS as i64))]
    pub threads: Option<u32>,
    /// Run only trials t with t % N == K - 1 (1-based K) and print JSON for `simulate merge`.
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    pub shard: Option<Shard>,
    /// Draw the detection and report curves (cumulative fraction of trials per step) (SVG).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// With --plot: also draw the curves of these `simulate --json` outputs. Repeatable.
    #[arg(long, value_name = "RESULT.json", num_args = 1..)]
    pub compare: Vec<PathBuf>,
    /// With --plot: this run's name in the legend (default: the plan file's name).
    #[arg(long, value_name = "TEXT")]
    pub label: Option<String>,
    /// Print JSON (always, with the histograms, for --shard).
    #[arg(long)]
    pub json: bool,
    /// No progress bar.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// Subcommands of `nartplan simulate`.
#[derive(Subcommand, Debug)]
pub enum SimulateCommand {
    /// Combine the JSON outputs of `simulate --shard K/N` runs into the whole run's result.
    Merge(MergeArgs),
}

/// Arguments of `nartplan simulate merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The shard outputs (JSON), one per shard 1..N.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Reads the mission and the plan, and checks the plan (the one place that
/// reads the command's inputs).
fn load_inputs(mission: &Path, plan: &Path) -> Result<(LoadedMission, Plan)> {
    let lm = load_mission(mission)?;
    let (file, p) = load_plan(plan, &lm.mission)?;
    lm.mission.validate_plan(&p).map_err(|e| {
        anyhow!(
            "{}: invalid plan: {}",
            plan.display(),
            crate::cmd::eval::describe_plan_error(&e, &lm.mission, &file, &p)
        )
    })?;
    Ok((lm, p))
}

/// Reads a JSON result file (the one place that reads them).
fn read_json(path: &Path) -> Result<Value> {
    let text = crate::input::read_text(
        path,
        crate::input::SIMULATE_FILE_MAX_BYTES,
        "simulate result",
    )?;
    crate::input::check_json_tokens(
        &text,
        crate::input::SIMULATE_FILE_MAX_TOKENS,
        &path.display().to_string(),
        "a simulate result",
    )?;
    serde_json::from_str(&text)
        .map_err(|e| crate::input::json_error(&text, &e).context(path.display().to_string()))
}

/// Writes an output file (the one place that writes them); never over one
/// of `inputs`.
fn write_file(path: &Path, text: &str, inputs: &[&Path]) -> Result<()> {
    crate::output::write_output(path, text.as_bytes(), inputs)
}

/// 64-bit FNV-1a of `bytes`, as 16 hex digits: identifies inputs in shard files.
fn fnv1a(bytes: impl IntoIterator<Item = u8>) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// What identifies a run (what shards must share).
#[derive(Clone, Debug, PartialEq)]
struct Header {
    policy: Policy,
    seed: u64,
    sigma: f64,
    lose: Vec<String>,
    mission_id: String,
    plan_id: String,
    steps: u64,
    /// Trials of the whole run.
    trials: u64,
    /// Candidates of each replan (`--policy replan` only).
    budget: Option<u64>,
}

impl Header {
    fn to_json(&self, o: &mut Map<String, Value>) {
        o.insert("seed".into(), Value::from(self.seed));
        o.insert("shadowing_sigma_db".into(), json!(self.sigma));
        o.insert("lose".into(), json!(self.lose));
        o.insert("mission_fnv1a".into(), json!(self.mission_id));
        o.insert("plan_fnv1a".into(), json!(self.plan_id));
        o.insert("steps".into(), Value::from(self.steps));
        if let Some(b) = self.budget {
            o.insert("budget".into(), Value::from(b));
        }
    }

    fn from_json(v: &Value) -> Result<Header> {
        let not = "not a `simulate --json` output";
        let s = |k: &str| {
            v.get(k)
                .and_then(Value::as_str)
                .map(str::to_string)
                .ok_or_else(|| anyhow!("no \"{k}\" string: {not}"))
        };
        let u = |k: &str| {
            v.get(k)
                .and_then(Value::as_u64)
                .ok_or_else(|| anyhow!("no integer \"{k}\": {not}"))
        };
        let policy = match s("policy")?.as_str() {
            "static" => Policy::Static,
            "replan" => Policy::Replan,
            p => bail!("\"policy\" {p} is not static or replan"),
        };
        let lose = v
            .get("lose")
            .and_then(Value::as_array)
            .ok_or_else(|| anyhow!("no \"lose\" list: {not}"))?
            .iter()
            .map(|x| x.as_str().map(str::to_string))
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| anyhow!("\"lose\" is not a list of strings"))?;
        Ok(Header {
            policy,
            seed: u("seed")?,
            sigma: v
                .get("shadowing_sigma_db")
                .and_then(Value::as_f64)
                .ok_or_else(|| anyhow!("no \"shadowing_sigma_db\": {not}"))?,
            lose,
            mission_id: s("mission_fnv1a")?,
            plan_id: s("plan_fnv1a")?,
            steps: u("steps")?,
            trials: match v.get("run_trials") {
                Some(_) => u("run_trials")?,
                None => u("trials")?,
            },
            budget: match v.get("budget") {
                Some(_) => Some(u("budget")?),
                None => None,
            },
        })
    }
}

/// The JSON result: the FORMATS keys first, then intervals, header and histograms.
fn output_json(h: &Header, shard: Option<Shard>, t: &Tally) -> Value {
    let mut stats = Map::new();
    t.summary(&mut stats);
    let mut o = Map::new();
    o.insert("trials".into(), Value::from(t.trials));
    o.insert("policy".into(), json!(h.policy.name()));
    for k in [
        "detected",
        "detection_step",
        "reported",
        "report_delay",
        "exchanges",
    ] {
        o.insert(k.into(), stats.shift_remove(k).unwrap_or(Value::Null));
    }
    let replan = h.policy == Policy::Replan;
    if replan {
        t.replan_summary(&mut stats);
        for k in ["replans", "plans_agree"] {
            o.insert(k.into(), stats.shift_remove(k).unwrap_or(Value::Null));
        }
    } else {
        o.insert("replans".into(), json!(0.0));
        o.insert("plans_agree".into(), json!(true));
    }
    o.extend(stats);
    h.to_json(&mut o);
    if let Some(s) = shard {
        o.insert("shard".into(), json!(format!("{}/{}", s.k, s.n)));
        o.insert("run_trials".into(), Value::from(h.trials));
    }
    o.insert("histograms".into(), t.histograms_json(replan));
    Value::Object(o)
}

fn pct(x: Option<f64>) -> String {
    x.map_or("-".into(), |x| format!("{:.1} %", 100.0 * x))
}

/// The readable table.
fn table(h: &Header, t: &Tally) -> String {
    let v = output_json(h, None, t);
    let g = |k: &str| v.get(k).and_then(Value::as_f64);
    let sub = |k: &str, s: &str| {
        let x = v.get(k).and_then(|x| x.get(s));
        match (x.and_then(Value::as_u64), x.and_then(Value::as_f64)) {
            (Some(i), _) => i.to_string(),
            (None, Some(f)) => format!("{f:.1}"),
            _ => "-".into(),
        }
    };
    let ci = |k: &str, scale: f64, unit: &str| match v.get(k).and_then(Value::as_array) {
        Some(a) if a.len() == 2 => format!(
            "[{:.1}, {:.1}]{unit}",
            a[0].as_f64().unwrap_or(f64::NAN) * scale,
            a[1].as_f64().unwrap_or(f64::NAN) * scale
        ),
        _ => String::new(),
    };
    let mut o = String::new();
    let lose = if h.lose.is_empty() {
        "none".to_string()
    } else {
        h.lose.join(", ")
    };
    let _ = writeln!(
        o,
        "{}, policy {}, seed {}, shadowing {} dB, lost: {lose}, {} steps",
        Count(t.trials, "trial"),
        h.policy.name(),
        h.seed,
        h.sigma,
        h.steps
    );
    let _ = writeln!(
        o,
        "detected                {:>8}   95% {}",
        pct(g("detected")),
        ci("detected_ci95", 100.0, " %")
    );
    let _ = writeln!(
        o,
        "detection step          mean {} {}  p50 {}  p90 {}",
        sub("detection_step", "mean"),
        ci("detection_step_mean_ci95", 1.0, ""),
        sub("detection_step", "p50"),
        sub("detection_step", "p90")
    );
    let _ = writeln!(
        o,
        "reported                {:>8}   95% {}",
        pct(g("reported")),
        ci("reported_ci95", 100.0, " %")
    );
    let _ = writeln!(
        o,
        "reported if detected    {:>8}   95% {}",
        pct(g("reported_given_detected")),
        ci("reported_given_detected_ci95", 100.0, " %")
    );
    let _ = writeln!(
        o,
        "report delay, steps     mean {} {}  p90 {}",
        sub("report_delay", "mean"),
        ci("report_delay_mean_ci95", 1.0, ""),
        sub("report_delay", "p90")
    );
    let _ = writeln!(
        o,
        "exchanges per trial     mean {} {}",
        g("exchanges").map_or("-".into(), |x| format!("{x:.2}")),
        ci("exchanges_ci95", 1.0, "")
    );
    if h.policy == Policy::Replan {
        let _ = writeln!(
            o,
            "replans per trial       mean {} {}  ({} candidates each)",
            g("replans").map_or("-".into(), |x| format!("{x:.2}")),
            ci("replans_ci95", 1.0, ""),
            h.budget.unwrap_or(0)
        );
        let _ = writeln!(
            o,
            "plans agree             {}",
            match v.get("disagreeing_trials").and_then(Value::as_u64) {
                Some(0) | None => "yes, at every meeting".to_string(),
                Some(k) => format!("no: members disagreed in {k} trials"),
            }
        );
    }
    o
}

fn progress_bar(quiet: bool, total: u64) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {human_pos}/{human_len} trials  ETA {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar
}

/// The trial numbers a run flies: `count` numbers `first, first + step,
/// ...` (every trial, or those of one `--shard`). Generated as they are
/// flown, never stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TrialSet {
    /// The first trial number.
    pub first: u64,
    /// Between one trial number and the next.
    pub step: u64,
    /// Trials in the set.
    pub count: u64,
}

impl TrialSet {
    /// Trials `t < trials` (with a shard `K/N`: those with `t % N == K - 1`).
    pub fn of(trials: u64, shard: Option<Shard>) -> TrialSet {
        match shard {
            None => TrialSet {
                first: 0,
                step: 1,
                count: trials,
            },
            Some(s) => {
                let (k, n) = (s.k as u64, s.n as u64);
                TrialSet {
                    first: k - 1,
                    step: n,
                    count: trials / n + u64::from(trials % n >= k),
                }
            }
        }
    }

    /// The `i`-th trial number (`i < count`, so it is below the run's trials).
    pub fn nth(&self, i: u64) -> u64 {
        self.first + i * self.step
    }
}

/// Flies the trials of `set` of `flight` on `threads` threads and tallies
/// them. Each worker tallies the trials it flies and the tallies are
/// added at the end: a tally is integer counts, so the sum does not depend
/// on which thread flew which trial, and memory does not grow with the
/// number of trials.
pub fn fly(
    flight: &Flight,
    seed: u64,
    set: TrialSet,
    threads: usize,
    bar: &ProgressBar,
) -> Result<Tally> {
    const CHUNK: u64 = 32;
    let next = AtomicU64::new(0);
    let done = AtomicU64::new(0);
    let total: Mutex<Tally> = Mutex::new(Tally::default());
    let failure: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    let threads = (threads as u64).clamp(1, set.count.div_ceil(CHUNK).max(1)) as usize;
    std::thread::scope(|s| -> Result<()> {
        let mut workers = Vec::with_capacity(threads);
        for i in 0..threads {
            let spawned = std::thread::Builder::new()
                .name(format!("trials-{i}"))
                .stack_size(crate::search::WORKER_STACK_BYTES)
                .spawn_scoped(s, || {
                    let mut scratch = Scratch::new();
                    let mut local = Tally::default();
                    'chunks: loop {
                        let start = next.fetch_add(CHUNK, Ordering::Relaxed);
                        if start >= set.count {
                            break;
                        }
                        let end = start.saturating_add(CHUNK).min(set.count);
                        for i in start..end {
                            match flight.run(seed, set.nth(i), &mut scratch) {
                                Ok(r) => local.add(&r),
                                Err(e) => {
                                    *failure.lock().unwrap_or_else(|e| e.into_inner()) = Some(e);
                                    next.store(set.count, Ordering::Relaxed);
                                    break 'chunks;
                                }
                            }
                        }
                        done.fetch_add(end - start, Ordering::Relaxed);
                    }
                    total
                        .lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .merge(&local);
                });
            match spawned {
                Ok(w) => workers.push(w),
                Err(e) => {
                    // Stop the workers already running; the scope joins them.
                    next.store(set.count, Ordering::Relaxed);
                    return Err(anyhow!("cannot start worker thread {i} of {threads}: {e}"));
                }
            }
        }
        while !workers.iter().all(|w| w.is_finished()) {
            bar.set_position(done.load(Ordering::Relaxed));
            std::thread::sleep(std::time::Duration::from_millis(100));
        }
        Ok(())
    })?;
    bar.finish_and_clear();
    if let Some(e) = failure.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(e);
    }
    Ok(total.into_inner().unwrap_or_else(|e| e.into_inner()))
}

/// The curves of a JSON result read back (for `--compare`), its histograms
/// checked against its own run's steps (as `simulate merge` checks them).
fn curves_of(v: &Value, label: String) -> Result<Curves> {
    let h = Header::from_json(v)?;
    let t = Tally::from_histograms_json(
        v.get("histograms")
            .ok_or_else(|| anyhow!("no \"histograms\": not a `simulate --json` output"))?,
    )?;
    t.check_steps(h.steps)?;
    let (detected, reported) = t.curves(h.steps as usize);
    Ok(Curves {
        label,
        detected,
        reported,
    })
}

fn file_label(p: &Path) -> String {
    p.file_stem()
        .map(|s| s.to_string_lossy().trim_end_matches(".plan").to_string())
        .unwrap_or_default()
}

/// Runs `nartplan simulate` (and `simulate merge`).
pub fn run(args: &SimulateArgs) -> Result<()> {
    if let Some(SimulateCommand::Merge(m)) = &args.command {
        return merge(m);
    }
    let (mission, plan_path) = match (&args.mission, &args.plan) {
        (Some(m), Some(p)) => (m, p),
        _ => bail!("give the mission file and the plan file"),
    };
    // (Checked here rather than by clap's `requires`, whose message would
    // name only the missing --plot.)
    if args.plot.is_none() {
        if args.label.is_some() {
            bail!(
                "--label names this run in the plot's legend: it applies only with --plot FILE.svg"
            );
        }
        if !args.compare.is_empty() {
            bail!("--compare adds runs to the plot: it applies only with --plot FILE.svg");
        }
    }
    if args.budget.is_some() && args.policy != Policy::Replan {
        // A note, not an error: FORMATS.md lists `--budget` beside
        // `--policy static|replan`, and a script may pass one budget to both.
        let _ = writeln!(
            std::io::stderr(),
            "note: --budget is the candidates of each replan: unused with --policy static, which never replans"
        );
    }
    // Every input: the plot is never written over one of them.
    let mut inputs: Vec<&Path> = vec![mission.as_path(), plan_path.as_path()];
    inputs.extend(args.compare.iter().map(PathBuf::as_path));
    if let Some(p) = &args.plot {
        // The plot target is checked before any trial flies (as `plan -o`
        // and `eval --series` are), so a bad target never throws a run away.
        check_svg_path(p)?;
        check_target(p, &inputs)?;
    }
    let (lm, plan) = load_inputs(mission, plan_path)?;
    // The `--compare` runs are read and checked before any trial flies too.
    let compared = args
        .compare
        .iter()
        .map(|c| {
            let v = read_json(c)?;
            curves_of(&v, file_label(c)).with_context(|| c.display().to_string())
        })
        .collect::<Result<Vec<Curves>>>()?;
    let m = &*lm.mission;
    let n_uavs = m.n_uavs();
    for l in &args.lose {
        if l.uav >= n_uavs {
            bail!(
                "--lose {}@{}: the mission has {n_uavs} UAVs (indices 0 to {})",
                l.uav,
                l.step,
                n_uavs.saturating_sub(1)
            );
        }
    }
    for (i, a) in args.lose.iter().enumerate() {
        if let Some(b) = args.lose[..i].iter().find(|b| b.uav == a.uav) {
            bail!(
                "--lose {}@{} and --lose {}@{}: UAV {} is lost twice; give one step per UAV",
                b.uav,
                b.step,
                a.uav,
                a.step,
                a.uav
            );
        }
    }
    let lose: Vec<(usize, u16)> = args.lose.iter().map(|l| (l.uav, l.step)).collect();
    let budget = (args.policy == Policy::Replan)
        .then(|| args.budget.unwrap_or(crate::sim::replan::DEFAULT_BUDGET));
    let mut flight = Flight::new(m, &plan, args.shadowing_sigma, &lose);
    if let Some(b) = budget {
        let cfg = checked_config(PlannerConfig {
            schedule: Schedule::PAPER,
            chains: default_chains(Some(b)),
            budget: Some(b),
            seed: 0,
        })?;
        flight = flight.with_replan(&plan, cfg);
    }
    let header = Header {
        policy: args.policy,
        seed: args.seed,
        sigma: args.shadowing_sigma,
        lose: args
            .lose
            .iter()
            .map(|l| format!("{}@{}", l.uav, l.step))
            .collect(),
        mission_id: fnv1a(lm.source.bytes()),
        plan_id: fnv1a(
            plan.paths
                .iter()
                .flat_map(|p| p.iter().flat_map(|c| c.to_le_bytes()).chain([0xff, 0xff])),
        ),
        steps: flight.steps() as u64,
        trials: args.trials,
        budget,
    };
    let set = TrialSet::of(args.trials, args.shard);
    let threads = threads_or_default(args.threads);
    let bar = progress_bar(args.quiet, set.count);
    let tally = fly(&flight, args.seed, set, threads, &bar)?;
    if let Some(path) = &args.plot {
        let (detected, reported) = tally.curves(flight.steps());
        let mut runs = vec![Curves {
            label: args.label.clone().unwrap_or_else(|| file_label(plan_path)),
            detected,
            reported,
        }];
        runs.extend(compared);
        let title = format!(
            "{}, shadowing {} dB, lost: {}: detected (solid) and reported (dashed) by each step",
            Count(args.trials, "trial"),
            args.shadowing_sigma,
            if header.lose.is_empty() {
                "none".into()
            } else {
                header.lose.join(", ")
            }
        );
        write_file(path, &curves_svg(&title, &runs)?, &inputs)?;
    }
    if args.json || args.shard.is_some() {
        let v = output_json(&header, args.shard, &tally);
        return emit(&format!("{}\n", serde_json::to_string_pretty(&v)?));
    }
    emit(&table(&header, &tally))
}

/// Runs `nartplan simulate merge`.
pub fn merge(args: &MergeArgs) -> Result<()> {
    let mut first: Option<(Header, u32, String)> = None;
    let mut seen: Vec<Option<String>> = Vec::new();
    let mut tally = Tally::default();
    for path in &args.files {
        let label = path.display().to_string();
        let v = read_json(path)?;
        let h = Header::from_json(&v).with_context(|| label.clone())?;
        let shard = match v.get("shard") {
            None => bail!("{label}: no \"shard\": not a `simulate --shard K/N` output"),
            Some(Value::String(s)) => {
                parse_shard(s).map_err(|e| anyhow!("{label}: \"shard\" {e}"))?
            }
            Some(other) => bail!("{label}: \"shard\" is {other}, not a \"K/N\" string"),
        };
        let t = Tally::from_histograms_json(
            v.get("histograms")
                .ok_or_else(|| anyhow!("{label}: no \"histograms\""))?,
        )
        .with_context(|| label.clone())?;
        t.check_steps(h.steps).with_context(|| label.clone())?;
        // Trials t < trials with t mod n = k - 1.
        let expected = TrialSet::of(h.trials, Some(shard)).count;
        if t.trials != expected {
            bail!(
                "{label}: shard {}/{} of {} trials should hold {expected} trials, it holds {}",
                shard.k,
                shard.n,
                h.trials,
                t.trials
            );
        }
        match &first {
            None => {
                seen = vec![None; shard.n as usize];
                first = Some((h.clone(), shard.n, label.clone()));
            }
            Some((h0, n0, f0)) => {
                if &h != h0 || shard.n != *n0 {
                    bail!(
                        "{label}: not the same run as {f0} (mission, plan, trials, seed, policy, budget, shadowing, losses and shard count must agree)"
                    );
                }
            }
        }
        let slot = &mut seen[shard.k as usize - 1];
        if let Some(other) = slot {
            bail!("{label}: shard {}/{} is also {other}", shard.k, shard.n);
        }
        *slot = Some(label);
        tally.merge(&t);
    }
    let (h, n, _) = first.ok_or_else(|| anyhow!("no files to merge"))?;
    let missing: Vec<String> = (1..=n)
        .filter(|k| seen[*k as usize - 1].is_none())
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        bail!("shards {} are missing", missing.join(", "));
    }
    if args.json {
        let v = output_json(&h, None, &tally);
        return emit(&format!("{}\n", serde_json::to_string_pretty(&v)?));
    }
    emit(&table(&h, &tally))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_losses_and_shards() {
        assert_eq!(parse_loss("1@30"), Ok(Loss { uav: 1, step: 30 }));
        for bad in ["1", "a@3", "1@-2", "@4"] {
            assert!(parse_loss(bad).is_err(), "{bad}");
        }
        assert_eq!(parse_shard("2/3"), Ok(Shard { k: 2, n: 3 }));
        // 10 trials in 4 shards: 0 4 8 | 1 5 9 | 2 6 | 3 7.
        let numbers = |s: TrialSet| (0..s.count).map(|i| s.nth(i)).collect::<Vec<_>>();
        let shard = |k, n| Some(Shard { k, n });
        assert_eq!(numbers(TrialSet::of(10, shard(1, 4))), [0, 4, 8]);
        assert_eq!(numbers(TrialSet::of(10, shard(2, 4))), [1, 5, 9]);
        assert_eq!(numbers(TrialSet::of(10, shard(3, 4))), [2, 6]);
        assert_eq!(numbers(TrialSet::of(10, shard(4, 4))), [3, 7]);
        assert_eq!(numbers(TrialSet::of(2, shard(3, 4))), Vec::<u64>::new());
        assert_eq!(numbers(TrialSet::of(3, None)), [0, 1, 2]);
        // The largest run is counted, not listed.
        let all = TrialSet::of(u64::MAX, shard(1, 1));
        assert_eq!(
            (all.count, all.nth(all.count - 1)),
            (u64::MAX, u64::MAX - 1)
        );
        assert!(parse_shard("4/3").is_err());
        assert!(parse_sigma("-1").is_err() && parse_sigma("nan").is_err());
        assert_eq!(parse_sigma("6"), Ok(6.0));
    }
}
