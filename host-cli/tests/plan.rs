//! End-to-end tests of `nartplan plan` and `nartplan experiment`. Budgets are
//! a few thousand candidates so the debug build stays fast.

use std::path::{Path, PathBuf};
use std::process::Output;

use assert_cmd::Command;
use serde_json::Value;

fn bin() -> Command {
    Command::cargo_bin("nartplan").expect("binary")
}

fn env_a() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/env-a.toml")
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("nartplan-plan-tests");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

fn ok(o: &Output) -> &Output {
    assert!(
        o.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn stdout_json(o: &Output) -> Value {
    serde_json::from_slice(&ok(o).stdout).expect("JSON on stdout")
}

fn fails_with(args: &[&str], needle: &str) {
    let o = run(args);
    assert!(!o.status.success(), "{args:?} succeeded");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(needle),
        "{args:?}: stderr {err:?} lacks {needle:?}"
    );
}

/// Plans env A with a small budget into `name`; returns the file's path.
fn plan_to(name: &str, extra: &[&str]) -> PathBuf {
    let out = scratch(name);
    let mission = env_a();
    let mut args = vec![
        "plan",
        mission.to_str().unwrap(),
        "--budget",
        "3000",
        "--chains",
        "3",
        "--quiet",
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    ok(&run(&args));
    out
}

#[test]
fn plan_is_accepted_by_eval_with_the_same_metrics() {
    let out = plan_to("eval-me.json", &["--seed", "7"]);
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(plan["format"], "nartplan-plan");
    assert_eq!(plan["version"], 1);
    assert_eq!(plan["seed"], 7);
    assert_eq!(plan["parameters"]["chains"], 3);
    assert_eq!(plan["parameters"]["budget"], 3000);
    assert_eq!(plan["parameters"]["schedule"]["per_level"], 2653);
    assert!(plan["parameters"].get("threads").is_none());
    // 3000 candidates is far less than one chain's 95 x 2653.
    assert_eq!(plan["outcome"], "budget-reached");
    assert_eq!(plan["candidates"], 3000);
    assert_eq!(plan["missed_rendezvous"], 0);
    assert!(plan["initial_J"].is_number());
    let uavs = plan["agents"].as_array().unwrap();
    assert_eq!(uavs.len(), 3);

    let eval = stdout_json(&run(&[
        "eval",
        env_a().to_str().unwrap(),
        out.to_str().unwrap(),
        "--json",
    ]));
    // Same numbers, printed the same way (J bit-equal as printed).
    for k in ["J", "E", "TPOC", "EP", "ETR", "EART", "ETAK", "EIK"] {
        assert_eq!(plan["metrics"][k], eval[k], "{k}");
    }
    assert_eq!(plan["metrics"]["lifetimes"], eval["lifetimes"]);
    assert_eq!(plan["metrics"]["energy_used"], eval["energy_used"]);
    // The search keeps its best plan: never worse than the attraction start.
    assert!(eval["J"].as_f64().unwrap() >= plan["initial_J"].as_f64().unwrap());
}

#[test]
fn thread_count_does_not_change_the_plan() {
    let a = plan_to("threads1.json", &["--threads", "1"]);
    let b = plan_to("threads4.json", &["--threads", "4"]);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

#[test]
fn seeds_give_different_plans() {
    let a = plan_to("seed1.json", &["--seed", "1"]);
    let b = plan_to("seed2.json", &["--seed", "2"]);
    let (a, b): (Value, Value) = (
        serde_json::from_slice(&std::fs::read(a).unwrap()).unwrap(),
        serde_json::from_slice(&std::fs::read(b).unwrap()).unwrap(),
    );
    assert_ne!(a["agents"], b["agents"]);
}

#[test]
fn plan_json_on_stdout_and_summary() {
    let mission = env_a();
    let m = mission.to_str().unwrap();
    let v = stdout_json(&run(&[
        "plan", m, "--budget", "500", "--chains", "2", "--json", "--quiet",
    ]));
    assert_eq!(v["format"], "nartplan-plan");
    assert!(v["metrics"]["J"].is_number());
    let o = run(&["plan", m, "--budget", "500", "--chains", "2", "--quiet"]);
    let text = String::from_utf8_lossy(&ok(&o).stdout).into_owned();
    assert!(text.contains("candidates/s"), "{text}");
    assert!(text.contains("budget-reached"), "{text}");
}

#[test]
fn bad_plan_inputs_are_refused() {
    let mission = env_a();
    let m = mission.to_str().unwrap();
    fails_with(&["plan", m, "--chains", "0"], "--chains");
    // The configuration's error names both options with their values.
    fails_with(
        &["plan", m, "--chains", "4097", "--budget", "10"],
        "(--chains 4097, --budget 10): capacity exceeded: 4097 annealing chains requested, at most 4096",
    );
    fails_with(&["plan", m, "--chains", "0"], "(--chains 0, no --budget)");
    fails_with(&["plan", m, "--threads", "0"], "--threads");
    fails_with(
        &["plan", m, "--alpha", "1.5", "--budget", "10"],
        "error: invalid schedule",
    );
    fails_with(
        &["plan", "no-such-mission.toml"],
        "error: cannot read mission file",
    );
}

const METRICS: [&str; 8] = ["E", "TPOC", "EP", "ETR", "EART", "ETAK", "EIK", "J"];

fn experiment(extra: &[&str]) -> Value {
    let mut args = vec![
        "experiment",
        "--env",
        "a",
        "--case",
        "mug",
        "--trials",
        "2",
        "--budget",
        "2000",
        "--chains",
        "3",
        "--quiet",
    ];
    args.extend_from_slice(extra);
    stdout_json(&run(&args))
}

#[test]
fn experiment_json_has_the_formats_keys() {
    let v = experiment(&["--json"]);
    assert_eq!(v["env"], "a");
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 1);
    let r = &rows[0];
    assert_eq!(r["case"], "mug");
    assert_eq!(r["trials"], 2);
    for k in METRICS {
        assert!(r["mean"][k].is_number(), "mean {k}");
        assert!(r["sd"][k].is_number(), "sd {k}");
    }
    // The mean of two trials is their midpoint (up to the f32 rounding of the output).
    let t = r["trial_results"].as_array().unwrap();
    assert_eq!(t.len(), 2);
    assert_eq!(t[0]["seed"], 0);
    assert_eq!(t[1]["seed"], 1);
    for k in METRICS {
        let (a, b) = (t[0][k].as_f64().unwrap(), t[1][k].as_f64().unwrap());
        let mean = r["mean"][k].as_f64().unwrap();
        assert!(
            (mean - (a + b) / 2.0).abs() <= 1e-6 * (1.0 + mean.abs()),
            "{k}"
        );
        // Sample sd of two values: |a - b| / sqrt(2).
        let sd = r["sd"][k].as_f64().unwrap();
        assert!(
            (sd - (a - b).abs() / 2f64.sqrt()).abs() <= 1e-6 * (1.0 + sd),
            "{k}"
        );
    }
}

#[test]
fn merged_shards_equal_the_unsharded_run() {
    let whole = experiment(&["--json"]);
    let s1 = experiment(&["--shard", "1/2"]);
    let s2 = experiment(&["--shard", "2/2"]);
    assert_eq!(s1["shard"], "1/2");
    assert_eq!(s1["rows"][0]["trials"], 1);
    let (p1, p2) = (scratch("shard1.json"), scratch("shard2.json"));
    std::fs::write(&p1, s1.to_string()).unwrap();
    std::fs::write(&p2, s2.to_string()).unwrap();
    let merged = stdout_json(&run(&[
        "experiment",
        "merge",
        p2.to_str().unwrap(),
        p1.to_str().unwrap(),
        "--json",
    ]));
    assert_eq!(merged["rows"], whole["rows"]);
    assert_eq!(merged["rows"][0]["mean"], whole["rows"][0]["mean"]);

    // A missing shard or a shard given twice is refused, naming the file.
    let o = run(&["experiment", "merge", p1.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("trials 1 are in none"));
    let o = run(&[
        "experiment",
        "merge",
        p1.to_str().unwrap(),
        p1.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("shard1.json") && err.contains("also in"),
        "{err}"
    );
    // A shard of another experiment is refused.
    let other = experiment(&["--shard", "2/2", "--seed", "5"]);
    let p3 = scratch("shard-other.json");
    std::fs::write(&p3, other.to_string()).unwrap();
    let o = run(&[
        "experiment",
        "merge",
        p1.to_str().unwrap(),
        p3.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("shard-other.json") && err.contains("seed"),
        "{err}"
    );
}

#[test]
fn experiment_csv_and_table() {
    let o = run(&[
        "experiment",
        "--env",
        "b",
        "--case",
        "s-ee",
        "--trials",
        "1",
        "--budget",
        "300",
        "--chains",
        "2",
        "--csv",
        "--quiet",
    ]);
    let text = String::from_utf8_lossy(&ok(&o).stdout).into_owned();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 2, "{text}");
    assert!(
        lines[0].starts_with("case,trials,E_mean,E_sd,TPOC_mean"),
        "{text}"
    );
    assert!(lines[1].starts_with("\"s-ee\",1,"), "{text}");
    let o = run(&[
        "experiment",
        "--env",
        "a",
        "--case",
        "weights",
        "--trials",
        "1",
        "--budget",
        "100",
        "--chains",
        "1",
        "--quiet",
    ]);
    let text = String::from_utf8_lossy(&ok(&o).stdout).into_owned();
    for name in ["w1=1,w2=0", "w1=0.7,w2=0.3", "w1=0,w2=1"] {
        assert!(text.contains(name), "{text}");
    }
    // One trial has no standard deviation: each of the 10 columns of a row
    // reads mean±n/a, none ±0.
    for row in text.lines().filter(|l| l.trim_start().starts_with("w1=")) {
        assert_eq!(row.matches("±n/a").count(), 10, "{row}");
    }
    assert!(!text.contains("±0."), "{text}");
}

#[test]
fn bad_experiment_inputs_are_refused() {
    let base = ["experiment", "--env", "a", "--budget", "10", "--quiet"];
    let with = |extra: &[&'static str]| {
        let mut v = base.to_vec();
        v.extend_from_slice(extra);
        v
    };
    fails_with(&with(&["--case", "nope"]), "unknown case");
    fails_with(&with(&["--case", "mug", "--shard", "3/2"]), "K/N");
    fails_with(&with(&["--case", "mug", "--shard", "0/2"]), "K/N");
    fails_with(&with(&["--case", "mug", "--chains", "0"]), "--chains");
    fails_with(&with(&["--case", "mug", "--trials", "0"]), "--trials");
    fails_with(&["experiment", "--env", "c", "--case", "mug"], "--env");
    fails_with(&["experiment", "--case", "mug"], "--env");
    fails_with(
        &["experiment", "merge", "no-such-file.json"],
        "error: cannot read experiment output no-such-file.json",
    );
}

/// `plan`, `replan` and `experiment` of env A with the schedule options
/// `schedule` each fail with exactly `want` on stderr and write nothing
/// (their output would be scratch file `name`).
fn schedule_refused(name: &str, schedule: &[&str], want: &str) {
    let (mission, plan) = (env_a(), env_a().with_file_name("env-a.plan.json"));
    let (m, p) = (mission.to_str().unwrap(), plan.to_str().unwrap());
    let out = scratch(name);
    let _ = std::fs::remove_file(&out);
    let o = out.to_str().unwrap();
    for base in [
        vec!["plan", m, "-o", o],
        vec!["replan", m, p, "--at", "30", "-o", o],
        vec!["experiment", "--env", "a", "--case", "mug", "--trials", "1"],
    ] {
        let mut args = base.clone();
        args.extend_from_slice(schedule);
        let r = run(&args);
        assert!(!r.status.success(), "{args:?} succeeded");
        assert_eq!(
            String::from_utf8_lossy(&r.stderr).trim_end(),
            want,
            "{args:?}"
        );
        assert!(!out.exists());
    }
}

/// A schedule whose temperature stops falling above T_end is named by what
/// the user gave, not as more than the 1,000,000-level cap. By hand: a
/// subnormal f32 is m 2^-149; times 0.954 it rounds to m again once
/// m 0.046 < 1/2, so from 1e-40 it stops at m = 10, 1.4e-44, and never
/// falls below 1e-45 (1 2^-149).
#[test]
fn a_temperature_that_stops_falling_is_named() {
    let mission = env_a();
    let m = mission.to_str().unwrap();
    let subnormal = "error: invalid schedule: --t-init 1e-40 is below the smallest normal f32, \
        1.1754944e-38, where the temperature T_init * alpha^k (repeated f32 multiplication) has \
        too few digits: with the default --alpha 0.954 it stops falling at 1.4e-44, which times \
        alpha rounds back to 1.4e-44, so it never falls below --t-end 1e-45; give a --t-end above \
        1.4e-44, or temperatures of at least 1.1754944e-38";
    let schedule = ["--t-init", "1e-40", "--t-end", "1e-45", "--budget", "100"];
    schedule_refused("never-stuck.json", &schedule, subnormal);
    let out = scratch("never-stuck.json");
    let o = out.to_str().unwrap();
    // A normal T_init whose temperature falls into the subnormals.
    let r = run(&[
        "plan", m, "--t-init", "0.001", "--t-end", "1e-45", "--alpha", "0.954", "-o", o,
    ]);
    assert_eq!(
        String::from_utf8_lossy(&r.stderr).trim_end(),
        "error: invalid schedule: the temperature T_init * alpha^k (repeated f32 multiplication) \
         from --t-init 0.001 with --alpha 0.954 falls below the smallest normal f32, 1.1754944e-38, \
         where it has too few digits, and stops falling at 1.4e-44, which times alpha rounds back \
         to 1.4e-44, so it never falls below --t-end 1e-45; give a --t-end above 1.4e-44"
    );
    // T_end just above where it stops (11 2^-149 = 1.5e-44) plans.
    ok(&run(&[
        "plan", m, "--t-init", "1e-40", "--t-end", "1.5e-44", "--budget", "100", "-q", "-o", o,
    ]));
    let _ = std::fs::remove_file(&out);
}

/// A `--t-init` below the default T_end (2.11e-5, the paper's) names the
/// default `--t-end`, the `--t-init` as written and what to give instead,
/// in `plan`, `replan` and `experiment` alike; with only `--t-end` given
/// above the default T_init (1.83e-3) the roles turn, and with both given
/// both are named as written.
#[test]
fn a_t_end_above_t_init_names_the_options() {
    let cases: [(&[&str], &str); 3] = [
        (
            &["--t-init", "1e-40"],
            "error: invalid schedule: the default --t-end 2.11e-5 is above --t-init 1e-40, and \
             T_end must be in (0, T_init]: give a --t-end of at most 1e-40 (or a --t-init of at \
             least 2.11e-5)",
        ),
        (
            &["--t-end", "0.01"],
            "error: invalid schedule: --t-end 0.01 is above the default --t-init 1.83e-3, and \
             T_end must be in (0, T_init]: give a --t-init of at least 0.01 (or a --t-end of at \
             most 1.83e-3)",
        ),
        (
            &["--t-init", "0.001", "--t-end", "0.002"],
            "error: invalid schedule: --t-end 0.002 is above --t-init 0.001, and T_end must be in \
             (0, T_init]: give a --t-end of at most 0.001 or a --t-init of at least 0.002",
        ),
    ];
    for (schedule, want) in cases {
        schedule_refused("never-t-end.json", schedule, want);
    }
    let mission = env_a();
    let m = mission.to_str().unwrap();
    let out = scratch("never-t-end.json");
    let o = out.to_str().unwrap();
    // What the first message says to give plans: T_end = T_init is allowed.
    ok(&run(&[
        "plan", m, "--t-init", "1e-40", "--t-end", "1e-40", "--budget", "100", "-q", "-o", o,
    ]));
    let _ = std::fs::remove_file(&out);
}

/// A schedule option out of its range is named as given, with its range
/// (SPEC 11: T_init finite and above 0, T_end in (0, T_init], alpha in
/// (0, 1), L_k at least 1), in `plan`, `replan` and `experiment` alike; a
/// negative value after a space reaches that check (and a negative count
/// the option's own parse error), not clap's "unexpected argument".
#[test]
fn a_schedule_option_out_of_range_is_named_with_its_range() {
    let t_end = "is out of range: T_end must be in (0, T_init], with T_init";
    let cases: [(&[&str], String); 7] = [
        (
            &["--t-end", "0"],
            format!("--t-end 0 {t_end} the default --t-init 1.83e-3"),
        ),
        (
            &["--t-end", "-1"],
            format!("--t-end -1 {t_end} the default --t-init 1.83e-3"),
        ),
        (
            &["--t-init", "0.001", "--t-end", "-0.5"],
            format!("--t-end -0.5 {t_end} --t-init 0.001"),
        ),
        (
            &["--t-init", "-1"],
            "--t-init -1 is out of range: T_init must be finite and above 0".into(),
        ),
        (
            &["--t-init", "inf"],
            "--t-init inf is out of range: T_init must be finite and above 0".into(),
        ),
        (
            &["--alpha", "1"],
            "--alpha 1 is out of range: alpha must be in (0, 1)".into(),
        ),
        (
            &["--per-level", "0"],
            "--per-level 0 is out of range: L_k must be at least 1".into(),
        ),
    ];
    for (schedule, want) in cases {
        let want = format!("error: invalid schedule: {want}");
        schedule_refused("never-range.json", schedule, &want);
    }
    let mission = env_a();
    let m = mission.to_str().unwrap();
    let out = scratch("never-range.json");
    let o = out.to_str().unwrap();
    // Counts: their own parse errors, naming the option and the value.
    fails_with(
        &["plan", m, "--per-level", "-3", "-o", o],
        "invalid value '-3' for '--per-level <L>'",
    );
    fails_with(
        &["plan", m, "--budget", "-5", "-o", o],
        "invalid value '-5' for '--budget <CANDIDATES>'",
    );
    assert!(!out.exists());
}

/// Env A with only its lower-left 8 x 8 block valid (64 cells), written to
/// `name`.
fn block_mission(name: &str) -> PathBuf {
    let text = std::fs::read_to_string(env_a()).unwrap();
    let rows: Vec<String> = (0..16)
        .map(|y| {
            // Rows from the top (y = 15) down; '.' valid.
            let valid = 15 - y < 8;
            let row: String = (0..16)
                .map(|x| if valid && x < 8 { '.' } else { '#' })
                .collect();
            format!("  \"{row}\",")
        })
        .collect();
    let grid = format!("[grid]\nvalid = [\n{}\n]", rows.join("\n"));
    let out = scratch(name);
    std::fs::write(&out, text.replacen("[grid]", &grid, 1)).unwrap();
    out
}

#[test]
fn a_budgeted_plan_records_its_temperature_scale() {
    // 64 valid cells: (256 / 64)^(3/2) = 8, with a budget only; 256 cells
    // (env A): no key, the paper's temperatures.
    let m = block_mission("block64.toml");
    let m = m.to_str().unwrap();
    let o = run(&["plan", m, "--budget", "400", "--chains", "1", "--json"]);
    let v = stdout_json(&o);
    assert_eq!(v["parameters"]["temperature_scale"], 8.0);
    let o = run(&["plan", m, "--per-level", "2", "--chains", "1", "--json"]);
    let v = stdout_json(&o);
    assert!(v["parameters"].get("temperature_scale").is_none());
    let o = run(&["plan", m, "--budget", "400", "--chains", "1"]);
    let text = String::from_utf8_lossy(&ok(&o).stdout).to_string();
    assert!(text.contains("temperatures x 8.0000"), "{text}");
    let a = env_a();
    let o = run(&[
        "plan",
        a.to_str().unwrap(),
        "--budget",
        "400",
        "--chains",
        "1",
        "--json",
    ]);
    assert!(stdout_json(&o)["parameters"]
        .get("temperature_scale")
        .is_none());
}

/// Env A as Baseline C (global rendezvous, n_meetings = 4) with `edit`
/// applied to its text, written to `name`.
fn baseline_c(name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(env_a()).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        let key = line.split('=').next().unwrap_or("").trim();
        match key {
            "use_case" => out.push_str("use_case = \"baseline-c\"\n"),
            "w1" | "w2" | "role_based" | "reward" => {}
            _ => {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
    let p = scratch(name);
    std::fs::write(&p, edit(out)).unwrap();
    p
}

/// Audit #8: `plan` and `eval` say when the path horizon (512 steps) drops
/// rendezvous steps of a use case with global rendezvous. Steps are
/// `k T_R`, `T_R = L_nom / (n_meetings + 1)`, `L_nom` the straight moves of
/// the energy budget; with env A's 23.28 units per 200 m move (0.1164 per
/// metre), worked out by hand:
/// - budget 2000: L_nom = floor(85.9) = 85, T_R = 17: 17, 34, 51, 68, all kept, no note;
/// - budget 25000: L_nom = floor(1073.88) = 1073, T_R = 214: 214, 428 kept, 642 and 856 not;
/// - per_metre = 0: L_nom unbounded, none kept.
#[test]
fn rendezvous_steps_past_the_horizon_get_a_note() {
    let plan = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/env-a.plan.json");
    let plan = plan.to_str().unwrap();
    let stderr = |args: &[&str]| {
        let o = run(args);
        String::from_utf8_lossy(&ok(&o).stderr).into_owned()
    };
    let paper = baseline_c("bc-paper.toml", |t| t);
    let e = stderr(&["eval", paper.to_str().unwrap(), plan]);
    assert!(!e.contains("rendezvous"), "{e}");

    let far = baseline_c("bc-25k.toml", |t| {
        t.replace("budget = 2000.0", "budget = 25000.0")
    });
    let far = far.to_str().unwrap();
    let want = [
        "bc-25k.toml",
        "use case baseline-c",
        "L_nom = 1073 moves: T_R = 214",
        "2 of its n_meetings = 4 rendezvous steps remain (214, 428)",
        "the 2 at step 512 or later are dropped",
        "lower energy.budget",
    ];
    for args in [
        vec!["eval", far, plan],
        vec!["plan", far, "--budget", "200", "--chains", "1", "-q"],
    ] {
        let e = stderr(&args);
        for w in want {
            assert!(e.contains(w), "{args:?}: {w:?} not in {e}");
        }
    }
    let free = baseline_c("bc-pm0.toml", |t| {
        t.replace("per_metre = 0.1164", "per_metre = 0.0")
    });
    let free = free.to_str().unwrap();
    for args in [
        vec!["eval", free, plan],
        vec!["plan", free, "--budget", "100", "--chains", "1", "-q"],
    ] {
        let e = stderr(&args);
        for w in [
            "use case baseline-c",
            "energy.per_metre = 0",
            "0 of its n_meetings = 4 rendezvous steps remain;",
            "the 4 at step 512 or later are dropped",
        ] {
            assert!(e.contains(w), "{args:?}: {w:?} not in {e}");
        }
    }
}

/// The benchmark missions of `docs/bench` (the README's issue 12 table)
/// still load and are what their names say: K UAVs on a 32 x 32 grid with
/// 4,000 units each (more than env A's 2,000 is used), and Baseline A's
/// three UAVs.
#[test]
fn the_benchmark_missions_load() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/bench");
    for k in [2usize, 3, 5, 8] {
        let m = dir.join(format!("uavs{k}.toml"));
        let o = run(&["plan", m.to_str().unwrap(), "--budget", "50", "--json"]);
        let p = stdout_json(&o);
        let used = p["metrics"]["energy_used"].as_array().unwrap();
        assert_eq!(used.len(), k, "uavs{k}");
        let most = used.iter().map(|e| e.as_f64().unwrap()).fold(0.0, f64::max);
        assert!(most > 2000.0 && most <= 4000.0, "uavs{k}: {most}");
        // Cells are [x, y], all on the 32 x 32 grid; some past env A's 16 x 16.
        let cells: Vec<(u64, u64)> = p["agents"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|a| a["cells"].as_array().unwrap().clone())
            .map(|c| (c[0].as_u64().unwrap(), c[1].as_u64().unwrap()))
            .collect();
        assert!(cells.iter().all(|&(x, y)| x < 32 && y < 32), "uavs{k}");
        let beyond = cells.iter().any(|&(x, y)| x >= 16 || y >= 16);
        assert!(beyond, "uavs{k}");
    }
    let m = dir.join("baseline-a.toml");
    let p = stdout_json(&run(&[
        "plan",
        m.to_str().unwrap(),
        "--budget",
        "50",
        "--json",
    ]));
    assert_eq!(p["metrics"]["energy_used"].as_array().unwrap().len(), 3);
}
