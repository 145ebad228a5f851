//! `nartplan experiment`: the paper's experiments (SPEC 14, 15) — every use
//! case, the reward ablation or the weight sweep, several trials each, with
//! the mean and sample standard deviation of each metric; and
//! `nartplan experiment merge`, which combines the outputs of `--shard` runs.
//!
//! Trial `t` plans with seed `seed + t`; its chains run one after the other
//! and the trials are spread over the worker threads, so the numbers do not
//! depend on the thread count. Per-trial values pass through the shortest
//! decimal form of their `f32` (as in the JSON) before the statistics, so a
//! merged set of shards gives exactly the statistics of an unsharded run.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{anyhow, bail, Context, Result};
use clap::{Args, Subcommand, ValueEnum};
use nartplan_core::energy::EnergyModel;
use nartplan_core::poc::ENV_B_COMPONENTS;
use nartplan_core::reward::USE_CASES;
use nartplan_core::{AgentKind, AgentSpec, Knowledge, RadioParams, Reward, UseCase};
use serde_json::{json, Map, Value};

use crate::charts::ChartRow;
use crate::cmd::plan::{parameters_json, SearchArgs};
use crate::mission_file::{MissionSpec, PocSpec};
use crate::output::check_target;
use crate::report::{emit, num, Count};
use crate::search::{outcome_name, search, total_candidates};

/// The metrics of a row, in table order: keys of `"mean"` and `"sd"`.
pub const METRICS: [&str; 8] = ["E", "TPOC", "EP", "ETR", "EART", "ETAK", "EIK", "J"];

/// Cells of the static entity in trials 0..5 (then cycling): the centre,
/// then the middle of each edge (SPEC 15).
pub const STATIC_EE_CELLS: [(i32, i32); 5] = [(8, 8), (8, 0), (15, 8), (8, 15), (0, 8)];

/// The experiment's environment (SPEC 15).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Env {
    /// 16 x 16 cells of 200 m, uniform POC totalling 0.648.
    A,
    /// The same grid, a mixture of three Gaussians totalling 0.648.
    B,
}

impl Env {
    /// `"a"` or `"b"`.
    pub fn name(self) -> &'static str {
        match self {
            Env::A => "a",
            Env::B => "b",
        }
    }
    fn from_name(s: &str) -> Option<Env> {
        match s {
            "a" => Some(Env::A),
            "b" => Some(Env::B),
            _ => None,
        }
    }
}

/// Most trials per row (`--trials`). Every trial is a whole plan search
/// whose result is kept for the output, so the runs are bounded: 10,000
/// trials of the seven rows of `--case all` are 70,000 results, about
/// 45 MB of `--json` (some 640 bytes a trial), within the 64 MiB that
/// `experiment merge` reads ([`crate::input::EXPERIMENT_FILE_MAX_BYTES`]).
pub const MAX_TRIALS: u32 = 10_000;

/// `--shard K/N`: trials `t` with `t % N == K - 1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// 1-based shard number.
    pub k: u32,
    /// Number of shards.
    pub n: u32,
}

impl Shard {
    /// Whether trial `t` belongs to this shard.
    pub fn has(&self, t: u32) -> bool {
        t % self.n == self.k - 1
    }
}

/// Whether `t` is a whole number (decimal digits, no sign), however large.
pub fn is_whole(t: &str) -> bool {
    !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit())
}

/// Parses `--shard K/N` (of `experiment` and `simulate`): `1 <= K <= N`,
/// both below 2^32; each error names the rule broken.
pub fn parse_shard(s: &str) -> Result<Shard, String> {
    let bad = || format!("\"{s}\" is not K/N with 1 <= K <= N (e.g. 2/4)");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n) = (k.trim(), n.trim());
    let big = |t: &str| {
        format!(
            "\"{s}\": {t} is more than {}, the largest K and N (N < 2^32)",
            u32::MAX
        )
    };
    let parse = |t: &str| -> Result<u32, String> {
        t.parse()
            .map_err(|_| if is_whole(t) { big(t) } else { bad() })
    };
    let (k, n) = (parse(k)?, parse(n)?);
    if n == 0 || k == 0 || k > n {
        return Err(bad());
    }
    Ok(Shard { k, n })
}

/// Arguments of `nartplan experiment`.
#[derive(Args, Debug)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct ExperimentArgs {
    /// `merge`: combine the JSON outputs of `--shard` runs.
    #[command(subcommand)]
    pub command: Option<ExperimentCommand>,
    /// Environment of SPEC 15.
    #[arg(long, value_enum, required = true)]
    pub env: Option<Env>,
    /// A use case (baseline-a, baseline-b, baseline-c, mug, s-ee, m-ee1, m-ee2),
    /// `all` (the seven), `ablation` (MUG reward variants) or `weights` (M-EE1 w1/w2 sweep).
    #[arg(long, required = true, value_name = "NAME|all|ablation|weights")]
    pub case: Option<String>,
    /// Trials per row, 1 to 10000; trial t uses seed + t (an error if seed + trials - 1
    /// would pass 2^64 - 1).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=MAX_TRIALS as i64))]
    pub trials: u32,
    /// Print JSON (always, with per-trial results, for `--shard`).
    #[arg(long)]
    pub json: bool,
    /// Print CSV, one line per row.
    #[arg(long, conflicts_with_all = ["json", "shard"])]
    pub csv: bool,
    /// Run only trials t with t % N == K - 1 (1-based K) and print JSON for `experiment merge`.
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    pub shard: Option<Shard>,
    /// Also draw the metrics per row as bars with ± sd error bars (SVG).
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Search options (per plan).
    #[command(flatten)]
    pub search: SearchArgs,
}

/// Subcommands of `nartplan experiment`.
#[derive(Subcommand, Debug)]
pub enum ExperimentCommand {
    /// Combine the JSON outputs of `experiment --shard K/N` runs into one table.
    Merge(MergeArgs),
}

/// Arguments of `nartplan experiment merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The shard outputs (JSON).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Print CSV, one line per row.
    #[arg(long, conflicts_with = "json")]
    pub csv: bool,
}

/// One row of an experiment: a use case with its variant.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Row name in the output.
    pub name: String,
    /// The use case.
    pub use_case: UseCase,
    /// Reward variant (SPEC 9).
    pub reward: Reward,
    /// Distance-only 10 m links instead of the radio model.
    pub distance_links: bool,
    /// `(w1, w2)` over the use case's.
    pub weights: Option<(f32, f32)>,
}

impl Row {
    fn of(u: UseCase) -> Row {
        Row {
            name: u.name().to_string(),
            use_case: u,
            reward: Reward::Both,
            distance_links: u.distance_only(),
            weights: None,
        }
    }
}

/// The rows of `--case`.
pub fn rows(case: &str) -> Result<Vec<Row>> {
    Ok(match case {
        "all" => USE_CASES.iter().map(|&u| Row::of(u)).collect(),
        "ablation" => [
            ("reward-none", Reward::None, false),
            ("reward-csi", Reward::Csi, false),
            ("reward-vom", Reward::Vom, false),
            ("reward-both-distance", Reward::Both, true),
            ("reward-both", Reward::Both, false),
        ]
        .iter()
        .map(|&(name, reward, distance_links)| Row {
            name: name.to_string(),
            reward,
            distance_links,
            ..Row::of(UseCase::Mug)
        })
        .collect(),
        "weights" => [(1.0, 0.0), (0.7, 0.3), (0.5, 0.5), (0.3, 0.7), (0.0, 1.0)]
            .iter()
            .map(|&(w1, w2)| Row {
                name: format!("w1={w1},w2={w2}"),
                weights: Some((w1, w2)),
                ..Row::of(UseCase::MobileEntity1)
            })
            .collect(),
        name => match UseCase::from_name(name) {
            Some(u) => vec![Row::of(u)],
            None => {
                let names: Vec<&str> = USE_CASES.iter().map(|u| u.name()).collect();
                bail!(
                    "--case {name}: unknown case: expected all, ablation, weights or one of {}",
                    names.join(", ")
                )
            }
        },
    })
}

/// The mission of `row` in trial `trial` of environment `env`: 3 UAVs with
/// free starts, plus the S-EE or the M-EE the use case needs.
pub fn mission_spec(env: Env, row: &Row, trial: u32) -> MissionSpec {
    let poc = match env {
        Env::A => PocSpec::Uniform { total: 0.648 },
        Env::B => PocSpec::Mixture {
            components: ENV_B_COMPONENTS.to_vec(),
            total: 0.648,
        },
    };
    let mut cooperation = row.use_case.cooperation();
    cooperation.reward = row.reward;
    if let Some((w1, w2)) = row.weights {
        cooperation.w1 = w1;
        cooperation.w2 = w2;
    }
    let uav = AgentSpec {
        kind: AgentKind::Uav,
        cell: None,
    };
    let mut agents = vec![uav; 3];
    match row.use_case {
        UseCase::StaticEntity => agents.push(AgentSpec {
            kind: AgentKind::StaticEntity,
            cell: Some(STATIC_EE_CELLS[trial as usize % STATIC_EE_CELLS.len()]),
        }),
        UseCase::MobileEntity1 | UseCase::MobileEntity2 => agents.push(AgentSpec {
            kind: AgentKind::MobileEntity,
            cell: None,
        }),
        _ => {}
    }
    MissionSpec {
        width: 16,
        height: 16,
        cell_m: 200.0,
        valid: None,
        altitude_step_m: 2.0,
        poc,
        pod: 0.63,
        energy: EnergyModel::PAPER,
        radio: if row.distance_links {
            RadioParams::DISTANCE_10M
        } else {
            RadioParams::PAPER_80211G
        },
        use_case: row.use_case,
        cooperation,
        aoi: Vec::new(),
        agents,
        geo: None,
    }
}

/// An `f32` as it reads back from its shortest decimal form in JSON.
fn as_read(x: f32) -> f64 {
    num(x).as_f64().unwrap_or(f64::NAN)
}

/// What one trial gave: its metrics and its search.
#[derive(Clone, Debug, PartialEq)]
pub struct Trial {
    /// Trial number `t` (seed = experiment seed + t).
    pub trial: u32,
    /// Seed used.
    pub seed: u64,
    /// [`METRICS`] of the best plan, in that order.
    pub values: [f64; 8],
    /// `J` of the winning chain's attraction start.
    pub j_initial: f64,
    /// Missed global-rendezvous steps of the best plan.
    pub missed_rendezvous: u64,
    /// Extra per-trial information kept as JSON (outcome, candidates, chain).
    pub info: Map<String, Value>,
}

impl Trial {
    fn to_json(&self) -> Value {
        let mut o = Map::new();
        o.insert("trial".into(), Value::from(self.trial));
        o.insert("seed".into(), Value::from(self.seed));
        for (k, v) in METRICS.iter().zip(self.values) {
            o.insert((*k).into(), f64_json(v));
        }
        o.insert("J_initial".into(), f64_json(self.j_initial));
        o.insert(
            "missed_rendezvous".into(),
            Value::from(self.missed_rendezvous),
        );
        for (k, v) in &self.info {
            o.insert(k.clone(), v.clone());
        }
        Value::Object(o)
    }

    fn from_json(v: &Value) -> Result<Trial> {
        let o = v
            .as_object()
            .ok_or_else(|| anyhow!("a trial result is not an object"))?;
        let int = |k: &str| {
            o.get(k)
                .and_then(Value::as_u64)
                .ok_or_else(|| anyhow!("a trial result has no integer \"{k}\""))
        };
        let float = |k: &str| {
            o.get(k)
                .map(|v| v.as_f64().unwrap_or(f64::NAN))
                .ok_or_else(|| anyhow!("a trial result has no \"{k}\""))
        };
        let mut values = [0.0; 8];
        for (slot, k) in values.iter_mut().zip(METRICS) {
            *slot = float(k)?;
        }
        let known = [
            "trial",
            "seed",
            "J_initial",
            "missed_rendezvous",
            "E",
            "TPOC",
            "EP",
            "ETR",
            "EART",
            "ETAK",
            "EIK",
            "J",
        ];
        let info = o
            .iter()
            .filter(|(k, _)| !known.contains(&k.as_str()))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        Ok(Trial {
            trial: u32::try_from(int("trial")?).map_err(|_| anyhow!("trial number too large"))?,
            seed: int("seed")?,
            values,
            j_initial: float("J_initial")?,
            missed_rendezvous: int("missed_rendezvous")?,
            info,
        })
    }
}

fn f64_json(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

/// Mean and sample standard deviation (n - 1; 0 for one value; NaN for none).
pub fn mean_sd(xs: &[f64]) -> (f64, f64) {
    let n = xs.len();
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mean = xs.iter().sum::<f64>() / n as f64;
    if n == 1 {
        return (mean, 0.0);
    }
    let ss: f64 = xs.iter().map(|x| (x - mean) * (x - mean)).sum();
    (mean, (ss / (n - 1) as f64).sqrt())
}

/// A statistic as a JSON number, rounded to `f32` and its shortest form.
fn stat(x: f64) -> Value {
    num(x as f32)
}

/// Statistics of one row over its trials.
#[derive(Clone, Debug)]
pub struct RowStats {
    /// Row name.
    pub name: String,
    /// The trials, by trial number.
    pub trials: Vec<Trial>,
    /// `(mean, sd)` of each of [`METRICS`].
    pub metrics: [(f64, f64); 8],
    /// `(mean, sd)` of the attraction start's `J`.
    pub j_initial: (f64, f64),
    /// `(mean, sd)` of `J - J_initial`: what simulated annealing gained.
    pub gain: (f64, f64),
    /// Mean missed global-rendezvous steps.
    pub missed_rendezvous: f64,
}

impl RowStats {
    /// Statistics of `trials` (sorted here by trial number).
    pub fn new(name: String, mut trials: Vec<Trial>) -> RowStats {
        trials.sort_by_key(|t| t.trial);
        let col = |f: &dyn Fn(&Trial) -> f64| trials.iter().map(f).collect::<Vec<f64>>();
        let mut metrics = [(0.0, 0.0); 8];
        for (k, slot) in metrics.iter_mut().enumerate() {
            *slot = mean_sd(&col(&|t| t.values[k]));
        }
        let j_initial = mean_sd(&col(&|t| t.j_initial));
        let gain = mean_sd(&col(&|t| t.values[7] - t.j_initial));
        let missed_rendezvous = mean_sd(&col(&|t| t.missed_rendezvous as f64)).0;
        RowStats {
            name,
            trials,
            metrics,
            j_initial,
            gain,
            missed_rendezvous,
        }
    }

    fn to_json(&self) -> Value {
        let pair = |i: usize| {
            let mut o = Map::new();
            for (k, s) in METRICS.iter().zip(&self.metrics) {
                o.insert((*k).into(), stat(if i == 0 { s.0 } else { s.1 }));
            }
            Value::Object(o)
        };
        json!({
            "case": self.name,
            "trials": self.trials.len(),
            "mean": pair(0),
            "sd": pair(1),
            "J_initial": {"mean": stat(self.j_initial.0), "sd": stat(self.j_initial.1)},
            "gain": {"mean": stat(self.gain.0), "sd": stat(self.gain.1)},
            "missed_rendezvous": stat(self.missed_rendezvous),
            "trial_results": self.trials.iter().map(Trial::to_json).collect::<Vec<_>>(),
        })
    }
}

/// Everything that identifies an experiment's results (what shards must share).
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    /// Environment.
    pub env: Env,
    /// `--case` as given.
    pub case: String,
    /// Trials per row, all shards together.
    pub trials: u32,
    /// Seed of trial 0.
    pub seed: u64,
    /// The search parameters (chains, budget, schedule).
    pub parameters: Value,
}

/// The JSON output: the FORMATS keys plus the header and per-trial results.
pub fn output_json(h: &Header, shard: Option<Shard>, rows: &[RowStats]) -> Value {
    json!({
        "env": h.env.name(),
        "case": h.case,
        "trials": h.trials,
        "seed": h.seed,
        "parameters": h.parameters,
        "shard": shard.map(|s| format!("{}/{}", s.k, s.n)),
        "rows": rows.iter().map(RowStats::to_json).collect::<Vec<_>>(),
    })
}

/// Significant decimals of each metric in the table.
const DECIMALS: [usize; 8] = [4, 2, 3, 1, 1, 3, 3, 4];

/// `mean±sd` to `d` decimals; `mean±n/a` over fewer than 2 trials, whose
/// sample standard deviation is undefined (the JSON and CSV keep
/// [`mean_sd`]'s 0 there: FORMATS gives `sd` as numbers).
fn pm(s: (f64, f64), d: usize, trials: usize) -> String {
    if trials < 2 {
        format!("{:.d$}±n/a", s.0)
    } else {
        format!("{:.d$}±{:.d$}", s.0, s.1)
    }
}

/// The readable table: one line per row, `mean±sd` of each metric
/// (`mean±n/a` for a row of one trial).
pub fn table(h: &Header, rows: &[RowStats]) -> String {
    let mut o = String::new();
    let p = &h.parameters;
    let _ =
        writeln!(
        o,
        "environment {} ({}), 3 UAVs, case {}, {} (seeds {}..), {}, budget {} candidates per plan",
        h.env.name().to_uppercase(),
        match h.env {
            Env::A => "uniform POC 0.648",
            Env::B => "Gaussian-mixture POC 0.648",
        },
        h.case,
        Count(h.trials.into(), "trial"),
        h.seed,
        match p["chains"].as_u64() {
            Some(n) => Count(n, "chain").to_string(),
            None => format!("{} chains", p["chains"]),
        },
        if p["budget"].is_null() { "unlimited".to_string() } else { p["budget"].to_string() },
    );
    let widths = [16usize, 15, 13, 13, 11, 11, 13, 13, 15, 15, 15];
    let heads = [
        "case",
        "E",
        "TPOC %",
        "EP",
        "ETR",
        "EART",
        "ETAK",
        "EIK",
        "J",
        "J initial",
        "SA gain",
    ];
    let mut line = String::new();
    for (hd, w) in heads.iter().zip(widths) {
        let _ = write!(line, "{hd:>w$} ");
    }
    let _ = writeln!(o, "{}", line.trim_end());
    for r in rows {
        let mut line = format!("{:>16} ", r.name);
        let n = r.trials.len();
        for (k, s) in r.metrics.iter().enumerate() {
            let _ = write!(line, "{:>w$} ", pm(*s, DECIMALS[k], n), w = widths[k + 1]);
        }
        let _ = write!(
            line,
            "{:>15} {:>15}",
            pm(r.j_initial, 4, n),
            pm(r.gain, 4, n)
        );
        let _ = writeln!(o, "{}", line.trim_end());
    }
    let missed: Vec<String> = rows
        .iter()
        .filter(|r| r.missed_rendezvous > 0.0)
        .map(|r| format!("{} {}", r.name, r.missed_rendezvous))
        .collect();
    if !missed.is_empty() {
        let _ = writeln!(o, "mean missed rendezvous: {}", missed.join(", "));
    }
    o
}

/// The CSV output: a header, then one line per row.
pub fn csv(rows: &[RowStats]) -> String {
    let mut o = String::from("case,trials");
    for k in METRICS {
        let _ = write!(o, ",{k}_mean,{k}_sd");
    }
    o.push_str(",J_initial_mean,J_initial_sd,gain_mean,gain_sd,missed_rendezvous_mean\n");
    let f = |x: f64| stat(x).to_string().replace("null", "");
    for r in rows {
        let _ = write!(o, "\"{}\",{}", r.name, r.trials.len());
        for s in &r.metrics {
            let _ = write!(o, ",{},{}", f(s.0), f(s.1));
        }
        let _ = writeln!(
            o,
            ",{},{},{},{},{}",
            f(r.j_initial.0),
            f(r.j_initial.1),
            f(r.gain.0),
            f(r.gain.1),
            f(r.missed_rendezvous)
        );
    }
    o
}

/// Plans and measures trial `trial` of `row`.
fn run_trial(
    env: Env,
    row: &Row,
    trial: u32,
    args: &ExperimentArgs,
    seed: u64,
    done: &AtomicU64,
) -> Result<Trial> {
    let m = mission_spec(env, row, trial)
        .build()
        .with_context(|| format!("row {}: trial {trial}: invalid mission", row.name))?;
    let cfg = args.search.config(seed)?;
    let r = search(&m, &cfg, 1, done, &mut || {})?;
    let mut knowledge = Box::new(Knowledge::new());
    let x = nartplan_core::metrics(&m, &r.winner.plan, &mut knowledge, &mut |_| {})
        .map_err(|e| anyhow!("internal error: the planner returned an invalid plan: {e}"))?;
    let mut info = Map::new();
    info.insert("outcome".into(), Value::from(outcome_name(r.outcome)));
    info.insert("chain".into(), Value::from(r.winner.index));
    info.insert("candidates".into(), Value::from(r.evaluated));
    if row.use_case == UseCase::StaticEntity {
        let (cx, cy) = STATIC_EE_CELLS[trial as usize % STATIC_EE_CELLS.len()];
        info.insert("static_ee".into(), json!([cx, cy]));
    }
    Ok(Trial {
        trial,
        seed,
        values: [
            as_read(x.e),
            as_read(x.tpoc),
            as_read(x.ep),
            x.etr as f64,
            as_read(x.eart),
            as_read(x.etak),
            as_read(x.eik),
            as_read(x.j),
        ],
        j_initial: as_read(r.winner.initial.j),
        missed_rendezvous: x.missed_rendezvous as u64,
        info,
    })
}

/// Runs `nartplan experiment` (and `experiment merge`).
pub fn run(args: &ExperimentArgs) -> Result<()> {
    if let Some(ExperimentCommand::Merge(m)) = &args.command {
        return merge(m);
    }
    let env = args.env.ok_or_else(|| anyhow!("--env is required"))?;
    let case = args
        .case
        .clone()
        .ok_or_else(|| anyhow!("--case is required"))?;
    let rows = rows(&case)?;
    trial_seeds_fit(args.search.seed, args.trials)?;
    let cfg0 = args.search.config(args.search.seed)?;
    if let Some(path) = &args.plot {
        check_target(path, &[])?;
    }
    let header = Header {
        env,
        case,
        trials: args.trials,
        seed: args.search.seed,
        // The paper's environments have 256 valid cells: their temperatures
        // are never scaled (`temperature_scale` 1, no key).
        parameters: parameters_json(&cfg0, 1.0),
    };
    let jobs: Vec<(usize, u32)> = (0..rows.len())
        .flat_map(|r| (0..args.trials).map(move |t| (r, t)))
        .filter(|&(_, t)| args.shard.is_none_or(|s| s.has(t)))
        .collect();

    let bar = args
        .search
        .progress_bar(jobs.len() as u64 * total_candidates(&cfg0));
    let done = AtomicU64::new(0);
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<Trial>>>> =
        Mutex::new((0..jobs.len()).map(|_| None).collect());
    let threads = args.search.threads().clamp(1, jobs.len().max(1));
    let t0 = Instant::now();
    let spawned = std::thread::scope(|s| -> Result<()> {
        let mut workers = Vec::with_capacity(threads);
        for i in 0..threads {
            let worker = std::thread::Builder::new()
                .name(format!("trials-{i}"))
                .stack_size(crate::search::WORKER_STACK_BYTES)
                .spawn_scoped(s, || loop {
                    let j = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&(r, t)) = jobs.get(j) else { break };
                    // Cannot pass u64::MAX: trial_seeds_fit checked seed + trials - 1.
                    let seed = args.search.seed + u64::from(t);
                    let res = run_trial(env, &rows[r], t, args, seed, &done);
                    let failed = res.is_err();
                    results.lock().unwrap_or_else(|e| e.into_inner())[j] = Some(res);
                    if failed {
                        next.store(jobs.len(), Ordering::Relaxed);
                        break;
                    }
                });
            match worker {
                Ok(w) => workers.push(w),
                Err(e) => {
                    // Stop the workers already running; the scope joins them.
                    next.store(jobs.len(), Ordering::Relaxed);
                    return Err(anyhow!("cannot start worker thread {i} of {threads}: {e}"));
                }
            }
        }
        while !workers.iter().all(|w| w.is_finished()) {
            bar.set_position(done.load(Ordering::Relaxed));
            std::thread::sleep(std::time::Duration::from_millis(100));
        }
        Ok(())
    });
    let wall = t0.elapsed();
    bar.finish_and_clear();
    spawned?;

    let mut per_row: Vec<Vec<Trial>> = vec![Vec::new(); rows.len()];
    let results = results.into_inner().unwrap_or_else(|e| e.into_inner());
    for (&(r, _), res) in jobs.iter().zip(results) {
        match res {
            Some(Ok(t)) => per_row[r].push(t),
            Some(Err(e)) => return Err(e),
            None => bail!("a trial did not run (a worker thread failed)"),
        }
    }
    let stats: Vec<RowStats> = rows
        .iter()
        .zip(per_row)
        .map(|(r, t)| RowStats::new(r.name.clone(), t))
        .collect();
    if let Some(path) = &args.plot {
        let bars: Vec<ChartRow> = stats
            .iter()
            .map(|r| ChartRow {
                name: r.name.clone(),
                trials: r.trials.len(),
                values: r.metrics.to_vec(),
            })
            .collect();
        let title = format!(
            "environment {}, --case {}: mean ± sd over {} (TPOC in %, EART in steps)",
            env.name().to_uppercase(),
            header.case,
            Count(args.trials.into(), "trial")
        );
        crate::charts::experiment_chart(path, &title, &METRICS, &bars)?;
    }
    if args.json || args.shard.is_some() {
        let v = output_json(&header, args.shard, &stats);
        return emit(&format!("{}\n", serde_json::to_string_pretty(&v)?));
    }
    if args.csv {
        return emit(&csv(&stats));
    }
    let mut o = table(&header, &stats);
    let _ = writeln!(
        o,
        "wall time {:.1} s on {} ({})",
        wall.as_secs_f64(),
        Count(threads as u64, "thread"),
        Count(jobs.len() as u64, "plan")
    );
    emit(&o)
}

/// Checks that the trial seeds `seed + t`, `t < trials`, do not pass
/// `u64::MAX` (they would wrap to 0, 1, ...): an error naming `--seed` and `--trials`.
pub fn trial_seeds_fit(seed: u64, trials: u32) -> Result<()> {
    let last = u64::from(trials.saturating_sub(1));
    if seed.checked_add(last).is_none() {
        bail!(
            "--seed {seed} with --trials {trials}: the trial seeds seed + t (t < {trials}) would pass \
             2^64 - 1 = {} and wrap; give --seed at most {}",
            u64::MAX,
            u64::MAX - last
        );
    }
    Ok(())
}

/// The header of a shard output read back.
fn header_of(v: &Value) -> Result<Header> {
    let s = |k: &str| {
        v.get(k)
            .and_then(Value::as_str)
            .ok_or_else(|| anyhow!("no \"{k}\" string: not an `experiment --json` output"))
    };
    let u = |k: &str| {
        v.get(k)
            .and_then(Value::as_u64)
            .ok_or_else(|| anyhow!("no integer \"{k}\": not an `experiment --json` output"))
    };
    let env = Env::from_name(s("env")?).ok_or_else(|| anyhow!("\"env\" is not \"a\" or \"b\""))?;
    Ok(Header {
        env,
        case: s("case")?.to_string(),
        trials: u32::try_from(u("trials")?)
            .ok()
            .filter(|t| (1..=MAX_TRIALS).contains(t))
            .ok_or_else(|| {
                anyhow!("\"trials\" must be 1 to {MAX_TRIALS}, as `experiment --trials` allows")
            })?,
        seed: u("seed")?,
        parameters: v
            .get("parameters")
            .cloned()
            .ok_or_else(|| anyhow!("no \"parameters\": not an `experiment --json` output"))?,
    })
}

/// Runs `nartplan experiment merge`.
pub fn merge(args: &MergeArgs) -> Result<()> {
    let mut header: Option<(Header, Vec<String>, String)> = None;
    // Row name -> trial number -> (trial, file it came from).
    let mut found: Vec<BTreeMap<u32, (Trial, String)>> = Vec::new();
    for path in &args.files {
        let label = path.display().to_string();
        let text = crate::input::read_text(
            path,
            crate::input::EXPERIMENT_FILE_MAX_BYTES,
            "experiment output",
        )?;
        crate::input::check_json_tokens(
            &text,
            crate::input::EXPERIMENT_FILE_MAX_TOKENS,
            &label,
            "an experiment output",
        )?;
        let v: Value = serde_json::from_str(&text)
            .map_err(|e| crate::input::json_error(&text, &e).context(label.clone()))?;
        let h = header_of(&v).with_context(|| label.clone())?;
        let rows = v
            .get("rows")
            .and_then(Value::as_array)
            .ok_or_else(|| anyhow!("{label}: no \"rows\" array"))?;
        let names: Vec<String> = rows
            .iter()
            .map(|r| {
                r.get("case")
                    .and_then(Value::as_str)
                    .unwrap_or("")
                    .to_string()
            })
            .collect();
        match &header {
            None => {
                found = vec![BTreeMap::new(); names.len()];
                header = Some((h.clone(), names.clone(), label.clone()));
            }
            Some((h0, names0, first)) => {
                let what = if h.env != h0.env {
                    Some(format!("env {} vs {}", h.env.name(), h0.env.name()))
                } else if h.case != h0.case {
                    Some(format!("case {} vs {}", h.case, h0.case))
                } else if h.trials != h0.trials {
                    Some(format!("trials {} vs {}", h.trials, h0.trials))
                } else if h.seed != h0.seed {
                    Some(format!("seed {} vs {}", h.seed, h0.seed))
                } else if h.parameters != h0.parameters {
                    Some(format!(
                        "parameters (chains, budget, schedule) {} vs {}",
                        h.parameters, h0.parameters
                    ))
                } else if &names != names0 {
                    Some(format!("rows {names:?} vs {names0:?}"))
                } else {
                    None
                };
                if let Some(w) = what {
                    bail!("{label}: not the same experiment as {first}: {w}");
                }
            }
        }
        let h0 = &header.as_ref().map(|x| x.0.clone()).unwrap_or(h);
        for (ri, r) in rows.iter().enumerate() {
            let trials = r
                .get("trial_results")
                .and_then(Value::as_array)
                .ok_or_else(|| {
                    anyhow!(
                        "{label}: row {}: no \"trial_results\" (run with --json or --shard)",
                        names[ri]
                    )
                })?;
            for tv in trials {
                let t =
                    Trial::from_json(tv).with_context(|| format!("{label}: row {}", names[ri]))?;
                if t.trial >= h0.trials {
                    bail!(
                        "{label}: row {}: trial {} is beyond the experiment's {} trials",
                        names[ri],
                        t.trial,
                        h0.trials
                    );
                }
                let expected = h0.seed.checked_add(u64::from(t.trial));
                if expected != Some(t.seed) {
                    bail!(
                        "{label}: row {}: trial {} has seed {}, expected {}",
                        names[ri],
                        t.trial,
                        t.seed,
                        expected.map_or_else(
                            || "none (seed + trial is past 2^64 - 1)".to_string(),
                            |s| s.to_string()
                        )
                    );
                }
                if let Some((_, other)) = found[ri].get(&t.trial) {
                    bail!(
                        "{label}: row {}: trial {} is also in {other}",
                        names[ri],
                        t.trial
                    );
                }
                found[ri].insert(t.trial, (t, label.clone()));
            }
        }
    }
    let (h, names, _) = header.ok_or_else(|| anyhow!("no files to merge"))?;
    let mut stats = Vec::new();
    for (name, trials) in names.into_iter().zip(found) {
        let missing: Vec<String> = (0..h.trials)
            .filter(|t| !trials.contains_key(t))
            .map(|t| t.to_string())
            .collect();
        if !missing.is_empty() {
            bail!(
                "row {name}: trials {} are in none of the files (a shard is missing?)",
                missing.join(", ")
            );
        }
        stats.push(RowStats::new(
            name,
            trials.into_values().map(|(t, _)| t).collect(),
        ));
    }
    if args.json {
        let v = output_json(&h, None, &stats);
        return emit(&format!("{}\n", serde_json::to_string_pretty(&v)?));
    }
    if args.csv {
        return emit(&csv(&stats));
    }
    emit(&table(&h, &stats))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trial_seeds_must_not_wrap() {
        assert!(trial_seeds_fit(u64::MAX, 1).is_ok());
        assert!(trial_seeds_fit(u64::MAX - 2, 3).is_ok());
        let e = trial_seeds_fit(u64::MAX - 1, 3).unwrap_err().to_string();
        assert!(e.contains("--seed") && e.contains("--trials"), "{e}");
        assert!(e.contains("at most 18446744073709551613"), "{e}");
        assert!(trial_seeds_fit(0, u32::MAX).is_ok());
    }

    #[test]
    fn shards_partition_the_trials() {
        let s = parse_shard("2/4").unwrap();
        let mine: Vec<u32> = (0..10).filter(|&t| s.has(t)).collect();
        assert_eq!(mine, vec![1, 5, 9]);
        for bad in ["0/4", "5/4", "1/0", "2", "a/b", "1/2/3"] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn sample_sd() {
        // 1, 2, 3, 4: mean 2.5, sum of squares 5, sd = sqrt(5 / 3).
        let (m, s) = mean_sd(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(m, 2.5);
        assert!((s - (5.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(mean_sd(&[7.0]), (7.0, 0.0));
    }

    fn trial(t: u32, values: [f64; 8], j_initial: f64) -> Trial {
        Trial {
            trial: t,
            seed: t as u64,
            values,
            j_initial,
            missed_rendezvous: 0,
            info: Map::new(),
        }
    }

    fn header(trials: u32) -> Header {
        Header {
            env: Env::A,
            case: "mug".into(),
            trials,
            seed: 0,
            parameters: json!({"chains": 1, "budget": 200}),
        }
    }

    /// One trial has no sample standard deviation: the table says n/a, not
    /// ±0; two trials keep their sd (|a - b| / sqrt(2)).
    #[test]
    fn one_trial_has_no_sd_in_the_table() {
        let v = [0.25, 33.5, 0.75, 8.0, 32.5, 0.5, 0.25, 0.5];
        let one = RowStats::new("mug".into(), vec![trial(0, v, 0.25)]);
        let text = table(&header(1), &[one]);
        assert!(
            text.lines()
                .next()
                .unwrap()
                .contains("case mug, 1 trial (seeds 0..), 1 chain, budget 200 candidates"),
            "{text}"
        );
        let row = text.lines().nth(2).unwrap();
        assert_eq!(
            row.split_whitespace().collect::<Vec<_>>(),
            [
                "mug",
                "0.2500±n/a",
                "33.50±n/a",
                "0.750±n/a",
                "8.0±n/a",
                "32.5±n/a",
                "0.500±n/a",
                "0.250±n/a",
                "0.5000±n/a",
                "0.2500±n/a",
                "0.2500±n/a"
            ]
        );
        let mut w = v;
        w[0] = 0.75; // E: 0.25 and 0.75, sd 0.5 / sqrt(2) = 0.3536
        let two = RowStats::new("mug".into(), vec![trial(0, v, 0.25), trial(1, w, 0.25)]);
        let text = table(&header(2), &[two]);
        let row: Vec<&str> = text.lines().nth(2).unwrap().split_whitespace().collect();
        assert_eq!(row[1], "0.5000±0.3536");
        assert_eq!(row[2], "33.50±0.00");
        // The CSV keeps the documented number: 0 for one trial.
        let one = RowStats::new("mug".into(), vec![trial(0, v, 0.25)]);
        assert!(csv(&[one])
            .lines()
            .nth(1)
            .unwrap()
            .starts_with("\"mug\",1,0.25,0.0,33.5,0.0,"));
    }

    #[test]
    fn rows_of_each_case() {
        let all: Vec<String> = rows("all").unwrap().into_iter().map(|r| r.name).collect();
        assert_eq!(
            all,
            [
                "baseline-a",
                "baseline-b",
                "baseline-c",
                "mug",
                "s-ee",
                "m-ee1",
                "m-ee2"
            ]
        );
        let w: Vec<String> = rows("weights")
            .unwrap()
            .into_iter()
            .map(|r| r.name)
            .collect();
        assert_eq!(
            w,
            [
                "w1=1,w2=0",
                "w1=0.7,w2=0.3",
                "w1=0.5,w2=0.5",
                "w1=0.3,w2=0.7",
                "w1=0,w2=1"
            ]
        );
        let a = rows("ablation").unwrap();
        assert_eq!(a[3].name, "reward-both-distance");
        assert!(a[3].distance_links && !a[4].distance_links);
        assert!(rows("nope")
            .unwrap_err()
            .to_string()
            .contains("unknown case"));
    }

    #[test]
    fn every_mission_builds() {
        for case in ["all", "ablation", "weights"] {
            for r in rows(case).unwrap() {
                for env in [Env::A, Env::B] {
                    for t in 0..6 {
                        mission_spec(env, &r, t).build().unwrap();
                    }
                }
            }
        }
        let see = &rows("s-ee").unwrap()[0];
        assert_eq!(mission_spec(Env::A, see, 2).agents[3].cell, Some((15, 8)));
        assert_eq!(mission_spec(Env::A, see, 5).agents[3].cell, Some((8, 8)));
    }
}
