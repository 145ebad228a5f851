//! `nartplan plan`: optimise a mission's paths (SPEC 11) and write the plan
//! file of FORMATS.md with its metrics, seed and parameters.

use std::fmt::Write as _;
use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use anyhow::{anyhow, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use nartplan_core::plan::{default_chains, Outcome, PlannerConfig, Schedule, MAX_LEVELS};
use nartplan_core::{Knowledge, Metrics, Param, Plan};
use serde_json::{json, Map, Value};

use crate::cmd::eval;
use crate::mission_file::{load_mission, LoadedMission};
use crate::output::{check_target, is_stdout, write_output};
use crate::plan_file::{plan_file, to_json_text};
use crate::report::{decimal, emit, metrics_json, num, shown_f32, Count};
use crate::search::{
    budget_cap, checked_config, outcome_name, search, threads_or_default, total_candidates,
    SearchResult, MAX_THREADS,
};

/// The annealing options shared by `plan` and `experiment`.
#[derive(Args, Debug, Clone)]
pub struct SearchArgs {
    /// Seed of the random streams (trial t of an experiment uses seed + t).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Independent annealing chains (SPEC 11; paper: 15; 1 to 4096). Default:
    /// 15, or with `--budget B` clamp(B / 500,000, 1, 15), so that each chain
    /// gets enough candidates to cool (README, "Planning with a budget").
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
    /// The temperature schedule.
    #[command(flatten)]
    pub schedule: ScheduleArgs,
    /// No progress bar.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// The temperature schedule's options (`plan`, `experiment`, `replan`):
/// each one not given is the paper's (SPEC 11).
#[derive(Args, Debug, Clone, Default)]
pub struct ScheduleArgs {
    /// Initial temperature T_init, finite and above 0 (default: the paper's 1.83e-3).
    #[arg(long, value_name = "T")]
    pub t_init: Option<f32>,
    /// Final temperature T_end, in (0, T_init] (default: the paper's 2.11e-5).
    #[arg(long, value_name = "T")]
    pub t_end: Option<f32>,
    /// Cooling factor per level, in (0, 1) (default: the paper's 0.954); the
    /// schedule may have at most 1,000,000 levels (T_init * alpha^k >= T_end),
    /// so an alpha close to 1 needs a higher T_end.
    #[arg(long)]
    pub alpha: Option<f32>,
    /// Candidates per temperature level L_k, at least 1 (default: 2653).
    #[arg(long, value_name = "L")]
    pub per_level: Option<u32>,
}

impl ScheduleArgs {
    /// The schedule: the paper's, with the options given over it, checked
    /// (`Schedule::validate`; the error names the options).
    pub fn schedule(&self) -> Result<Schedule> {
        let p = Schedule::PAPER;
        let schedule = Schedule {
            t_init: self.t_init.unwrap_or(p.t_init),
            t_end: self.t_end.unwrap_or(p.t_end),
            alpha: self.alpha.unwrap_or(p.alpha),
            per_level: self.per_level.unwrap_or(p.per_level),
        };
        schedule.validate().map_err(|e| {
            let message = match e {
                // The level cap: with its temperature stuck above T_end (see
                // `stalled_at`) the schedule is not long but endless.
                nartplan_core::Error::ScheduleTooLong { .. } => {
                    stalled_at(&schedule).map(|t| self.stall_message(&schedule, t))
                }
                // T_end above T_init, often the default T_end under a
                // lowered --t-init: named by the options, not as a range.
                nartplan_core::Error::OutOfRange {
                    what: Param::FinalTemperature,
                    ..
                } if schedule.t_end > schedule.t_init => Some(self.t_end_above_message(&schedule)),
                nartplan_core::Error::OutOfRange { what, .. } => {
                    self.out_of_range_message(&schedule, what)
                }
                _ => None,
            };
            match message {
                Some(m) => anyhow!("invalid schedule: {m}"),
                None => anyhow!("invalid schedule (--t-init, --t-end, --alpha, --per-level): {e}"),
            }
        })?;
        Ok(schedule)
    }

    /// Why `schedule`, whose `t_end` is above its `t_init`, is refused:
    /// naming both options as given (or their defaults) and the values
    /// that would do for the one to change (the default's, when only one
    /// was given).
    fn t_end_above_message(&self, schedule: &Schedule) -> String {
        let (end, init) = (schedule.t_end, schedule.t_init);
        let (at_most, at_least) = (
            Self::shown_temperature(self.t_init, init),
            Self::shown_temperature(self.t_end, end),
        );
        let fix = match (self.t_init, self.t_end) {
            (Some(_), None) => format!(
                "give a --t-end of at most {at_most} (or a --t-init of at least {at_least})"
            ),
            (None, Some(_)) => format!(
                "give a --t-init of at least {at_least} (or a --t-end of at most {at_most})"
            ),
            _ => {
                format!("give a --t-end of at most {at_most} or a --t-init of at least {at_least}")
            }
        };
        format!(
            "{} is above {}, and T_end must be in (0, T_init]: {fix}",
            Self::named(
                "--t-end",
                self.t_end,
                Self::shown_temperature(self.t_end, end)
            ),
            Self::named(
                "--t-init",
                self.t_init,
                Self::shown_temperature(self.t_init, init)
            ),
        )
    }

    /// Why option `what` of `schedule` is refused, naming it as given with
    /// its range (the range of `--t-end` with the `--t-init` it ends at);
    /// `None` for a parameter that is not one of the four options.
    fn out_of_range_message(&self, schedule: &Schedule, what: Param) -> Option<String> {
        let message = match what {
            Param::InitialTemperature => format!(
                "{} is out of range: T_init must be finite and above 0",
                Self::named("--t-init", self.t_init, shown_f32(schedule.t_init))
            ),
            Param::FinalTemperature => format!(
                "{} is out of range: T_end must be in (0, T_init], with T_init {}",
                Self::named("--t-end", self.t_end, shown_f32(schedule.t_end)),
                Self::named(
                    "--t-init",
                    self.t_init,
                    Self::shown_temperature(self.t_init, schedule.t_init)
                ),
            ),
            Param::Cooling => format!(
                "{} is out of range: alpha must be in (0, 1)",
                Self::named("--alpha", self.alpha, shown_f32(schedule.alpha))
            ),
            Param::CandidatesPerLevel => format!(
                "{} is out of range: L_k must be at least 1",
                Self::named(
                    "--per-level",
                    self.per_level,
                    schedule.per_level.to_string()
                )
            ),
            _ => return None,
        };
        Some(message)
    }

    /// An option for a message: `--t-init 1e-40` when given, `the default
    /// --t-end 2.11e-5` when not; `value` is its value as shown.
    fn named<T>(flag: &str, given: Option<T>, value: String) -> String {
        match given {
            Some(_) => format!("{flag} {value}"),
            None => format!("the default {flag} {value}"),
        }
    }

    /// A temperature for a message: as the user wrote it when given (its
    /// shortest decimal form, `1e-40`, `0.001`), else as `--help` writes
    /// the default (`2.11e-5`, `1.83e-3`).
    fn shown_temperature(given: Option<f32>, value: f32) -> String {
        match given {
            Some(_) => shown_f32(value),
            None => format!("{:e}", decimal(value)),
        }
    }

    /// Why `schedule`, whose temperature stops falling at `t` above its
    /// `t_end` ([`stalled_at`]), never ends: naming the options as given
    /// (or their defaults), the temperature it stops at and, when it is
    /// subnormal, the smallest normal `f32`.
    fn stall_message(&self, schedule: &Schedule, t: f32) -> String {
        let (t_init, t_end, alpha) = (
            Self::named(
                "--t-init",
                self.t_init,
                Self::shown_temperature(self.t_init, schedule.t_init),
            ),
            Self::named(
                "--t-end",
                self.t_end,
                Self::shown_temperature(self.t_end, schedule.t_end),
            ),
            Self::named("--alpha", self.alpha, shown_f32(schedule.alpha)),
        );
        let (stop, normal) = (shown_f32(t), shown_f32(f32::MIN_POSITIVE));
        let stuck = format!(
            "stops falling at {stop}, which times alpha rounds back to {stop}, \
             so it never falls below {t_end}; give a --t-end above {stop}"
        );
        if schedule.t_init < f32::MIN_POSITIVE {
            format!(
                "{t_init} is below the smallest normal f32, {normal}, where the temperature \
                 T_init * alpha^k (repeated f32 multiplication) has too few digits: with {alpha} it \
                 {stuck}, or temperatures of at least {normal}"
            )
        } else if t < f32::MIN_POSITIVE {
            format!(
                "the temperature T_init * alpha^k (repeated f32 multiplication) from {t_init} \
                 with {alpha} falls below the smallest normal f32, {normal}, where it has too few \
                 digits, and {stuck}"
            )
        } else {
            format!(
                "the temperature T_init * alpha^k (repeated f32 multiplication) from {t_init} \
                 with {alpha} {stuck}"
            )
        }
    }
}

/// Where the temperature of `s` stops falling, if it does before falling
/// below `t_end`: the first `T_init * alpha^k` (repeated multiplication in
/// f32, as [`Schedule::levels`] counts the levels) at least `t_end` that
/// `alpha` leaves unchanged. Below the smallest normal f32 a temperature is
/// a multiple of 2^-149 (1.4e-45), and `m 2^-149 * alpha` rounds back to
/// itself once `m (1 - alpha) < 1/2`: with the paper's alpha of 0.954 at
/// `m = 10`, 1.4e-44. `None` when the temperature falls below `t_end` first
/// or is still falling after [`MAX_LEVELS`] levels (the schedule is then
/// long, not stuck).
fn stalled_at(s: &Schedule) -> Option<f32> {
    let mut t = s.t_init;
    for _ in 0..=MAX_LEVELS {
        if t < s.t_end {
            return None;
        }
        let next = t * s.alpha;
        if next == t {
            return Some(t);
        }
        t = next;
    }
    None
}

impl SearchArgs {
    /// The planner configuration for seed `seed`, checked ([`checked_config`]);
    /// `--budget 0` is no cap.
    pub fn config(&self, seed: u64) -> Result<PlannerConfig> {
        let schedule = self.schedule.schedule()?;
        let budget = budget_cap(self.budget);
        checked_config(PlannerConfig {
            schedule,
            chains: self.chains.unwrap_or_else(|| default_chains(budget)),
            budget,
            seed,
        })
    }

    /// Worker threads to use (at most [`MAX_THREADS`]).
    pub fn threads(&self) -> usize {
        threads_or_default(self.threads)
    }

    /// A progress bar on stderr over `total` candidates, hidden with
    /// `--quiet` or when stderr is not a terminal.
    pub fn progress_bar(&self, total: u64) -> ProgressBar {
        progress_bar(self.quiet, total)
    }
}

/// A progress bar on stderr over `total` candidates, hidden when `quiet` or
/// when stderr is not a terminal.
pub fn progress_bar(quiet: bool, total: u64) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {human_pos}/{human_len} candidates  ETA {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar
}

/// The `"parameters"` object of a plan file: what decides the result
/// (chains, budget, schedule), not the thread count; with
/// `"temperature_scale"` when a budgeted chain's temperatures were scaled to
/// the mission's size (`temperature_scale`, the factor of
/// [`nartplan_core::plan::temperature_scale`]; absent when it is 1).
pub fn parameters_json(cfg: &PlannerConfig, temperature_scale: f32) -> Value {
    let mut p = json!({
        "chains": cfg.chains,
        "budget": cfg.budget,
        "schedule": schedule_json(&cfg.schedule),
    });
    if temperature_scale != 1.0 {
        p["temperature_scale"] = num(temperature_scale);
    }
    p
}

/// A schedule as JSON: `t_init`, `t_end`, `alpha`, `per_level`, `levels`.
pub fn schedule_json(s: &Schedule) -> Value {
    json!({
        "t_init": num(s.t_init),
        "t_end": num(s.t_end),
        "alpha": num(s.alpha),
        "per_level": s.per_level,
        "levels": s.levels(),
    })
}

/// Arguments of `nartplan plan`.
#[derive(Args, Debug)]
pub struct PlanArgs {
    /// The mission file (TOML).
    pub mission: PathBuf,
    /// Write the plan file (JSON) here (`-`: standard output); it is written
    /// whole or not at all, and never over a device, a FIFO, a directory, a read-only file or an input.
    #[arg(short = 'o', long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Print the plan file (JSON) on stdout instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Search options.
    #[command(flatten)]
    pub search: SearchArgs,
}

/// Runs the chains of `cfg` for mission `m` with a progress bar; returns the
/// result and the wall time.
pub fn run_search(
    m: &nartplan_core::Mission,
    cfg: &PlannerConfig,
    args: &SearchArgs,
) -> Result<(SearchResult, Duration)> {
    let bar = args.progress_bar(total_candidates(cfg));
    let done = AtomicU64::new(0);
    let t0 = Instant::now();
    let r = search(m, cfg, args.threads(), &done, &mut || {
        bar.set_position(done.load(Ordering::Relaxed))
    });
    let wall = t0.elapsed();
    bar.finish_and_clear();
    Ok((r?, wall))
}

/// The end of `plan` and `replan`: evaluates `plan` (it came from the
/// planner, so an error is internal), writes its plan file (the FORMATS
/// plan, then `metrics`, `seed`, `parameters`, `outcome` and the keys
/// `extra` makes from the metrics) to `output` if given (a path, `-` for
/// stdout, and the inputs it must not overwrite; [`write_output`]), and
/// prints it with `json`. Returns the metrics table for the summary to
/// extend, or `None` once the JSON is printed.
pub fn write_plan_file(
    lm: &LoadedMission,
    plan: &Plan,
    cfg: &PlannerConfig,
    outcome: Outcome,
    extra: impl FnOnce(&Metrics) -> Map<String, Value>,
    output: Option<(&Path, &[&Path])>,
    json: bool,
) -> Result<Option<String>> {
    let m = &*lm.mission;
    let mut knowledge = Box::new(Knowledge::new());
    let metrics = nartplan_core::metrics(m, plan, &mut knowledge, &mut |_| {})
        .map_err(|e| anyhow!("internal error: the planner returned an invalid plan: {e}"))?;
    let mut keys = Map::new();
    keys.insert("metrics".into(), Value::Object(metrics_json(&metrics)));
    keys.insert("seed".into(), Value::from(cfg.seed));
    let scale = nartplan_core::plan::temperature_scale(m, cfg.budget);
    keys.insert("parameters".into(), parameters_json(cfg, scale));
    keys.insert("outcome".into(), Value::from(outcome_name(outcome)));
    keys.extend(extra(&metrics));
    let text = to_json_text(&plan_file(m, plan, keys));
    let to_stdout = output.is_some_and(|(p, _)| is_stdout(p));
    if let Some((path, inputs)) = output {
        write_output(path, text.as_bytes(), inputs)?;
    }
    if to_stdout {
        // `-o -` is the plan file on stdout, as `--json`: printed once, no summary.
        return Ok(None);
    }
    if json {
        emit(&text)?;
        return Ok(None);
    }
    let shown = output.map_or_else(
        || PathBuf::from("(not saved: give -o FILE)"),
        |(p, _)| p.to_path_buf(),
    );
    Ok(Some(eval::table(lm, &shown, &metrics)))
}

/// Runs `nartplan plan`.
pub fn run(args: &PlanArgs) -> Result<()> {
    if let Some(out) = &args.output {
        check_target(out, &[&args.mission])?;
    }
    let lm = load_mission(&args.mission)?;
    lm.print_rendezvous_note();
    let m = &*lm.mission;
    let cfg = args.search.config(args.search.seed)?;
    let (r, wall) = run_search(m, &cfg, &args.search)?;
    let w = &r.winner;
    let inputs = [args.mission.as_path()];
    let written = write_plan_file(
        &lm,
        &w.plan,
        &cfg,
        r.outcome,
        |metrics| {
            let mut extra = Map::new();
            extra.insert(
                "missed_rendezvous".into(),
                Value::from(metrics.missed_rendezvous),
            );
            extra.insert("initial_J".into(), num(w.initial.j));
            extra.insert("chain".into(), Value::from(w.index));
            extra.insert("candidates".into(), Value::from(r.evaluated));
            extra
        },
        args.output.as_deref().map(|p| (p, &inputs[..])),
        args.json,
    )?;
    let Some(mut o) = written else {
        return Ok(());
    };
    let secs = wall.as_secs_f64();
    let threads = args.search.threads().min(cfg.active_chains() as usize);
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "search   seed {}, {}, budget {}, schedule T {:e} -> {:e}, alpha {}, {} x {} candidates",
        cfg.seed,
        Count(u64::from(cfg.chains), "chain"),
        cfg.budget.map_or("none".to_string(), |b| b.to_string()),
        cfg.schedule.t_init,
        cfg.schedule.t_end,
        cfg.schedule.alpha,
        cfg.schedule.levels(),
        cfg.schedule.per_level
    );
    let scale = nartplan_core::plan::temperature_scale(&lm.mission, cfg.budget);
    if scale != 1.0 {
        let _ = writeln!(
            o,
            "         temperatures x {scale:.4} with the budget ({} valid cells; plan::temperature_scale)",
            lm.mission.grid().n_valid()
        );
    }
    let _ = writeln!(
        o,
        "outcome  {} (best: chain {}, J {:.6} from its attraction start's {:.6}, gain {:+.6})",
        outcome_name(r.outcome),
        w.index,
        w.best.j,
        w.initial.j,
        w.best.j - w.initial.j
    );
    let _ = writeln!(
        o,
        "time     {:.2} s on {} thread{}, {} candidates, {:.0} candidates/s",
        secs,
        threads,
        if threads == 1 { "" } else { "s" },
        r.evaluated,
        if secs > 0.0 {
            r.evaluated as f64 / secs
        } else {
            0.0
        }
    );
    emit(&o)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `m` times 2^-149, the smallest subnormal f32.
    fn sub(m: u32) -> f32 {
        f32::from_bits(m)
    }

    /// Below the smallest normal f32 a temperature is `m 2^-149`; times
    /// alpha it is `round(m alpha)`, the same `m` once `m (1 - alpha) < 1/2`:
    /// alpha 0.954 from any start above stops at m = 10 (11 * 0.954 = 10.49
    /// rounds to 10, 10 * 0.954 = 9.54 back to 10); alpha 0.99 at m = 50
    /// (49.50000048 rounds up); alpha 0.5 never stops (m = 1 falls to 0).
    #[test]
    fn where_the_temperature_stops_falling() {
        let s = |t_init: f32, t_end: f32, alpha: f32| Schedule {
            t_init,
            t_end,
            alpha,
            per_level: 1,
        };
        assert_eq!(stalled_at(&s(1e-40, 1e-45, 0.954)), Some(sub(10)));
        assert_eq!(stalled_at(&s(1e-3, sub(10), 0.954)), Some(sub(10)));
        assert_eq!(stalled_at(&s(1e-3, sub(11), 0.954)), None);
        assert_eq!(stalled_at(&s(1e-40, 1e-44, 0.99)), Some(sub(50)));
        assert_eq!(stalled_at(&s(1e-38, 1e-45, 0.5)), None);
        assert_eq!(stalled_at(&Schedule::PAPER), None);
    }
}
