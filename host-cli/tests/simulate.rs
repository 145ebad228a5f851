//! Tests of `nartplan simulate`: the Monte Carlo flights agree with the
//! evaluator where they must (detection probability -> TPOC, with and
//! without a lost UAV; exchanges and merged knowledge exactly the
//! evaluator's without shadowing), a hand-worked 2 x 1 case, and the command
//! line (keys, thread-count independence, exact shard merge, errors, plot).
//!
//! Statistical checks use a tolerance of 4 binomial standard errors
//! `4 sqrt(p (1 - p) / n)` around the exact value (a false failure about
//! once in 16,000 runs; the streams are fixed by the seed, so a run either
//! always passes or always fails).

use std::path::{Path, PathBuf};
use std::process::Output;

use assert_cmd::Command;
use nartplan_cli::mission_file::parse_mission;
use nartplan_cli::sim::stats::Tally;
use nartplan_cli::sim::{Flight, Scratch};
use nartplan_core::{Knowledge, Mission, Plan};
use serde_json::Value;

fn mission(text: &str) -> Box<Mission> {
    parse_mission(text).unwrap().build().unwrap()
}

/// Runs `trials` trials of seed 0 and tallies them.
fn tally(m: &Mission, plan: &Plan, sigma: f64, lose: &[(usize, u16)], trials: u64) -> Tally {
    let flight = Flight::new(m, plan, sigma, lose);
    let mut scratch = Scratch::new();
    let mut t = Tally::default();
    for trial in 0..trials {
        t.add(&flight.run(0, trial, &mut scratch).unwrap());
    }
    t
}

/// `|observed - p| <= 4 sqrt(p (1 - p) / n)`.
fn assert_binomial(what: &str, k: u64, n: u64, p: f64) {
    let obs = k as f64 / n as f64;
    let tol = 4.0 * (p * (1.0 - p) / n as f64).sqrt();
    assert!(
        (obs - p).abs() <= tol,
        "{what}: observed {obs} ({k}/{n}), expected {p} +- {tol}"
    );
}

/// TPOC (a fraction) of `plan` by the core's evaluator.
fn tpoc(m: &Mission, plan: &Plan) -> f64 {
    let mut k = Box::new(Knowledge::new());
    nartplan_core::metrics(m, plan, &mut k, &mut |_| {})
        .unwrap()
        .tpoc as f64
        / 100.0
}

/// A 6 x 6 mission with a clustered map, 3 UAVs (paths crossing, revisits)
/// and a static entity; the radio's range (about 444 m) spans two cells of 200 m.
const SMALL: &str = r#"
[grid]
width = 6
height = 6
cell_m = 200.0
[poc]
kind = "gaussian-mixture"
total = 0.9
components = [{ x = 1.0, y = 1.0, sigma = 1.0, weight = 0.6 }, { x = 4.0, y = 4.0, sigma = 1.5, weight = 0.4 }]
[cooperation]
use_case = "s-ee"
[[agent]]
kind = "uav"
[[agent]]
kind = "uav"
[[agent]]
kind = "uav"
[[agent]]
kind = "static-ee"
cell = [3, 3]
"#;

/// Paths on the 6 x 6 grid (cell = 6 y + x).
fn small_plan() -> Plan {
    Plan::from_slices(&[
        // Along the bottom row and back diagonally up: revisits (1, 1).
        &[0, 1, 2, 3, 4, 5, 10, 15, 14, 7, 0, 1, 7, 8, 9, 10],
        // Up the left column, across the top, down: passes the entity.
        &[6, 12, 18, 24, 30, 31, 32, 33, 27, 21, 20, 14, 8, 7],
        // Around the centre, twice over (4, 4).
        &[21, 28, 29, 22, 15, 14, 20, 27, 28, 29, 22],
    ])
    .unwrap()
}

#[test]
fn detection_probability_converges_to_tpoc() {
    let m = mission(SMALL);
    let plan = small_plan();
    let p = tpoc(&m, &plan);
    let n = 20_000;
    let t = tally(&m, &plan, 0.0, &[], n);
    assert_binomial("detected vs TPOC", t.detected(), n, p);
    // Shadowing changes links, never detections (links draw from their own stream).
    let t6 = tally(&m, &plan, 6.0, &[], 2000);
    let t = tally(&m, &plan, 0.0, &[], 2000);
    assert_eq!(t6.detection, t.detection);
}

#[test]
fn with_a_lost_uav_it_converges_to_the_cut_plans_tpoc() {
    let m = mission(SMALL);
    let plan = small_plan();
    // UAV 1 lost at step 5: it flew cells 0..5 of its path (steps 0 to 4).
    let mut paths: Vec<Vec<u16>> = plan.paths.iter().map(|p| p.to_vec()).collect();
    paths[1].truncate(5);
    let slices: Vec<&[u16]> = paths.iter().map(|p| p.as_slice()).collect();
    let cut = Plan::from_slices(&slices).unwrap();
    let p_cut = tpoc(&m, &cut);
    assert!(p_cut < tpoc(&m, &plan) - 0.05, "the loss must matter here");
    let n = 20_000;
    let t = tally(&m, &plan, 0.0, &[(1, 5)], n);
    assert_binomial("detected vs TPOC of the cut plan", t.detected(), n, p_cut);
}

#[test]
fn without_shadowing_exchanges_and_knowledge_are_the_evaluators() {
    let m = mission(SMALL);
    let plan = small_plan();
    let mut k = Box::new(Knowledge::new());
    let x = nartplan_core::metrics(&m, &plan, &mut k, &mut |_| {}).unwrap();
    // Every usable link gives both partners a report (SPEC 7).
    let link_steps: u32 = x.reports.iter().sum::<u32>() / 2;
    assert!(link_steps > 5, "the plan must have exchanges");
    let flight = Flight::new(&m, &plan, 0.0, &[]);
    let mut scratch = Scratch::new();
    for trial in 0..200 {
        let r = flight.run(3, trial, &mut scratch).unwrap();
        assert_eq!(r.exchanges, link_steps, "trial {trial}");
        // The knowledge merged through wire messages is the evaluator's (SPEC 5, 7).
        for i in 0..m.agents().len() {
            for n in 0..m.agents().len() {
                assert_eq!(
                    scratch.knowledge().hc[i][n][..36],
                    k.hc[i][n][..36],
                    "trial {trial}, agent {i}, visits of {n}"
                );
            }
        }
    }
}

/// 2 x 1 cells of 1000 m (a link only between agents in the same cell),
/// POC 0.3 and 0.5, pod 0.63, a static entity on cell 1.
const TINY: &str = r#"
[grid]
width = 2
height = 1
cell_m = 1000.0
[poc]
kind = "table"
values = [[0.3, 0.5]]
[cooperation]
use_case = "s-ee"
[[agent]]
kind = "uav"
[[agent]]
kind = "uav"
[[agent]]
kind = "static-ee"
cell = [1, 0]
"#;

#[test]
fn hand_worked_two_cells() {
    // UAV 0 flies 0, 1, 0; UAV 1 flies 0, 1; the entity stays on cell 1 for
    // 3 steps. Links: step 0 the UAVs (cell 0); step 1 all three pairs
    // (cell 1); step 2 none. So 4 exchanges in every trial.
    // Target in cell 0 (a = 0.3): found at step 0 with 1 - q^2 (q = 0.37),
    // reported at step 1 (delay 1); else found at step 2 with q^2 p by
    // UAV 0 alone, never reported. Target in cell 1 (b = 0.5): found at
    // step 1 with 1 - q^2 and reported at once (delay 0).
    let m = mission(TINY);
    let plan = Plan::from_slices(&[&[0, 1, 0], &[0, 1]]).unwrap();
    let (a, b, p) = (0.3f64, 0.5f64, 0.63f32 as f64);
    let q = 1.0 - p;
    let n = 40_000;
    let t = tally(&m, &plan, 0.0, &[], n);
    // detected = a (1 - q^3) + b (1 - q^2) = 0.716354...
    let detected = a * (1.0 - q * q * q) + b * (1.0 - q * q);
    assert_binomial("detected", t.detected(), n, detected);
    assert!((tpoc(&m, &plan) - detected).abs() < 1e-6);
    // reported = (a + b)(1 - q^2) = 0.69048...
    assert_binomial("reported", t.reported(), n, (a + b) * (1.0 - q * q));
    // Of the reported trials, the fraction with delay 1 is a / (a + b) = 0.375.
    let late = t.delay.get(&1).copied().unwrap_or(0);
    assert_binomial("delay 1 | reported", late, t.reported(), a / (a + b));
    assert_eq!(t.delay.keys().copied().collect::<Vec<_>>(), vec![0, 1]);
    // Detection steps: only 0, 1, 2; step 2 with probability a q^2 p = 0.02587...
    assert_eq!(
        t.detection.keys().copied().collect::<Vec<_>>(),
        vec![0, 1, 2]
    );
    assert_binomial("found at step 2", t.detection[&2], n, a * q * q * p);
    assert_eq!(t.exchanges.len(), 1);
    assert_eq!(t.exchanges.get(&4), Some(&n));
    // UAV 1 lost at step 1: step 1 has only UAV 0 - entity; 2 exchanges.
    // A target in cell 0 is then found at step 0 by either UAV, or at step 2.
    let t = tally(&m, &plan, 0.0, &[(1, 1)], 4000);
    assert_eq!(t.exchanges.get(&2), Some(&4000));
    // Huge shadowing: every link is a coin flip (margins are finite), never certain.
    let t = tally(&m, &plan, 100.0, &[], 4000);
    assert!(t.exchanges.len() > 3);
}

// ---------------------------------------------------------------------------
// Command line
// ---------------------------------------------------------------------------

fn bin() -> Command {
    Command::cargo_bin("nartplan").expect("binary")
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("nartplan-simulate-tests");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// The small mission and its plan as files.
fn small_files() -> (PathBuf, PathBuf) {
    let m = scratch("small.toml");
    std::fs::write(&m, SMALL).unwrap();
    let p = scratch("small.plan.json");
    let mut agents = Vec::new();
    for (i, path) in small_plan().paths.iter().enumerate() {
        let cells: Vec<[u16; 2]> = path.iter().map(|&c| [c % 6, c / 6]).collect();
        agents.push(serde_json::json!({"name": format!("uav{i}"), "kind": "uav", "cells": cells}));
    }
    let v = serde_json::json!({"format": "nartplan-plan", "version": 1, "agents": agents});
    std::fs::write(&p, v.to_string()).unwrap();
    (m, p)
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

fn ok(o: Output) -> String {
    assert!(
        o.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

#[test]
fn json_keys_threads_and_exact_merge() {
    let (m, p) = small_files();
    let (m, p) = (m.to_str().unwrap(), p.to_str().unwrap());
    let common = [
        "simulate",
        m,
        p,
        "--trials",
        "500",
        "--seed",
        "9",
        "--shadowing-sigma",
        "6",
        "--lose",
        "2@6",
        "--quiet",
        "--json",
    ];
    let one = ok(run(&[&common[..], &["--threads", "1"]].concat()));
    let two = ok(run(&[&common[..], &["--threads", "2"]].concat()));
    assert_eq!(one, two, "the thread count changed the result");
    let v: Value = serde_json::from_str(&one).unwrap();
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    assert_eq!(
        keys[..9],
        [
            "trials",
            "policy",
            "detected",
            "detection_step",
            "reported",
            "report_delay",
            "exchanges",
            "replans",
            "plans_agree"
        ]
    );
    assert_eq!(v["trials"], 500);
    assert_eq!(v["policy"], "static");
    for k in ["mean", "p50", "p90"] {
        assert!(v["detection_step"][k].is_number(), "{k}");
    }
    let (lo, hi) = (
        v["detected_ci95"][0].as_f64().unwrap(),
        v["detected_ci95"][1].as_f64().unwrap(),
    );
    let d = v["detected"].as_f64().unwrap();
    assert!(lo < d && d < hi);
    // Three shards merge into exactly the whole run.
    let mut files = Vec::new();
    for k in 1..=3 {
        let s = ok(run(&[&common[..], &["--shard", &format!("{k}/3")]].concat()));
        let f = scratch(&format!("shard{k}.json"));
        std::fs::write(&f, s).unwrap();
        files.push(f.to_str().unwrap().to_string());
    }
    let mut args = vec!["simulate", "merge", "--json"];
    args.extend(files.iter().map(String::as_str));
    assert_eq!(ok(run(&args)), one);
    // A shard missing or given twice is an error naming it.
    let e = run(&["simulate", "merge", &files[0], &files[1]]);
    assert!(!e.status.success());
    assert!(String::from_utf8_lossy(&e.stderr).contains("3/3"));
    let e = run(&["simulate", "merge", &files[0], &files[0], &files[1]]);
    assert!(String::from_utf8_lossy(&e.stderr).contains("also"));
    // A "shard" present but past the limit is named as such (not as missing).
    let mut huge: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&files[2]).unwrap()).unwrap();
    huge["shard"] = serde_json::json!("1/18446744073709551615");
    let f = scratch("huge-shard.json");
    std::fs::write(&f, huge.to_string()).unwrap();
    let e = run(&["simulate", "merge", f.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&e.stderr);
    assert!(
        !e.status.success()
            && err.contains("\"shard\"")
            && err.contains("more than 4294967295")
            && !err.contains("no \"shard\""),
        "{err}"
    );
    // A shard whose histogram holds a step past the run's is refused, naming
    // the histogram and the run's length (the header's "steps").
    let mut forged: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&files[2]).unwrap()).unwrap();
    let steps = forged["steps"].as_u64().unwrap();
    let det = &mut forged["histograms"]["detection_step"];
    let last = det.as_array().unwrap().len() - 1;
    det[last][0] = serde_json::json!(steps);
    let f = scratch("forged.json");
    std::fs::write(&f, forged.to_string()).unwrap();
    let e = run(&[
        "simulate",
        "merge",
        &files[0],
        &files[1],
        f.to_str().unwrap(),
    ]);
    assert!(!e.status.success());
    let err = String::from_utf8_lossy(&e.stderr);
    assert!(
        err.contains("detection_step") && err.contains(&format!("{steps} steps")),
        "{err}"
    );
    // A shard padded with 40,000 zero-count bins (240 KB, 120,000 tokens: a
    // `[`, a `,` inside and one after each) is refused before it is parsed:
    // parsed, a hostile file of tiny arrays takes gigabytes.
    let mut padded = std::fs::read_to_string(&files[2]).unwrap();
    let at = padded.find("\"detection_step\": [").unwrap() + "\"detection_step\": [".len();
    padded.insert_str(at, &"[0,0],".repeat(40_000));
    let f = scratch("padded.json");
    std::fs::write(&f, padded).unwrap();
    let e = run(&[
        "simulate",
        "merge",
        &files[0],
        &files[1],
        f.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&e.stderr);
    assert!(
        !e.status.success() && err.contains("JSON tokens") && err.contains("more than the 100000"),
        "{err}"
    );
}

#[test]
fn readable_table_and_plot() {
    let (m, p) = small_files();
    let (m, p) = (m.to_str().unwrap(), p.to_str().unwrap());
    let svg = scratch("curves.svg");
    let other = scratch("other.json");
    std::fs::write(
        &other,
        ok(run(&[
            "simulate", m, p, "--trials", "100", "--lose", "0@3", "--json", "--quiet",
        ])),
    )
    .unwrap();
    let out = ok(run(&[
        "simulate",
        m,
        p,
        "--trials",
        "100",
        "--quiet",
        "--plot",
        svg.to_str().unwrap(),
        "--compare",
        other.to_str().unwrap(),
    ]));
    for want in [
        "detected",
        "detection step",
        "reported",
        "report delay",
        "exchanges",
    ] {
        assert!(out.contains(want), "{want} missing in\n{out}");
    }
    let text = std::fs::read_to_string(&svg).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    // Two runs, a detection and a report curve each (plus legend samples).
    let lines = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .count();
    assert!(lines >= 4, "{lines} polylines");
}

#[test]
fn bad_inputs_are_named() {
    let (m, p) = small_files();
    let (m, p) = (m.to_str().unwrap(), p.to_str().unwrap());
    let err = |args: &[&str]| {
        let o = run(args);
        assert!(!o.status.success(), "{args:?} should fail");
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    assert!(err(&["simulate", m, p, "--policy", "replan", "--budget", "0"]).contains("--budget"));
    assert!(err(&["simulate", m, p, "--lose", "3@4"]).contains("--lose 3@4"));
    assert!(err(&["simulate", m, p, "--lose", "x"]).contains("UAV@STEP"));
    // Audit #15: a step or a shard count too large for its counter names
    // the limit: 2^16 - 1 = 65535 steps, 2^32 - 1 = 4294967295 shards.
    let e = err(&["simulate", m, p, "--lose", "1@65536"]);
    assert!(e.contains("step 65536 is more than 65535"), "{e}");
    let e = err(&["simulate", m, p, "--shard", "1/4294967296"]);
    assert!(e.contains("4294967296 is more than 4294967295"), "{e}");
    let e = err(&["simulate", m, p, "--shard", "4294967296/1"]);
    assert!(e.contains("4294967296 is more than 4294967295"), "{e}");
    assert!(err(&["simulate", m, p, "--shard", "3/2"]).contains("1 <= K <= N"));
    assert!(err(&["simulate", m, p, "--shadowing-sigma=-1"]).contains("standard deviation"));
    assert!(err(&["simulate", m, p, "--plot", "a.png"]).contains("only SVG"));
    // Options that would be ignored are errors naming them.
    let e = err(&["simulate", m, p, "--lose", "0@5", "0@7"]);
    assert!(
        e.contains("--lose 0@5 and --lose 0@7") && e.contains("UAV 0 is lost twice"),
        "{e}"
    );
    // One budget for both policies (a script's loop) runs; the static
    // policy says the budget is unused, also with `--quiet` (which only
    // drops the progress bar).
    for quiet in [false, true] {
        let mut a = vec!["simulate", m, p, "--trials", "3", "--budget", "500"];
        if quiet {
            a.push("--quiet");
        }
        let o = run(&a);
        assert!(o.status.success(), "{o:?}");
        let note = String::from_utf8_lossy(&o.stderr);
        assert!(
            note.contains("--budget") && note.contains("--policy static"),
            "quiet {quiet}: {note}"
        );
    }
    let e = err(&["simulate", m, p, "--label", "x"]);
    assert!(e.contains("--label") && e.contains("--plot"), "{e}");
    let e = err(&["simulate", m, p, "--compare", "x.json"]);
    assert!(e.contains("--compare") && e.contains("--plot"), "{e}");
}

/// Peak resident memory of process `pid`, KiB (`VmHWM` of /proc).
fn peak_rss_kib(pid: u32) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap()
}

#[test]
fn memory_does_not_grow_with_the_trials() {
    // 10^10 trials: a list of their numbers alone would be 80 GB. The run
    // tallies as it flies, so after a second it holds what 100 trials hold.
    let (m, p) = small_files();
    for extra in [&[][..], &["--shard", "2/3"][..]] {
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_nartplan"))
            .args(["simulate", m.to_str().unwrap(), p.to_str().unwrap()])
            .args(["--trials", "10000000000", "--threads", "2", "--quiet"])
            .args(extra)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(1500));
        let running = child.try_wait().unwrap().is_none();
        let peak = running.then(|| peak_rss_kib(child.id()));
        let _ = child.kill();
        let _ = child.wait();
        assert!(running, "{extra:?}: simulate stopped early");
        let peak = peak.unwrap();
        assert!(peak < 64 * 1024, "{extra:?}: peak RSS {peak} KiB");
    }
}

#[test]
fn help_gives_the_formats_usage() {
    let out = ok(run(&["simulate", "--help"]));
    assert!(out.contains(
        "nartplan simulate <mission.toml> <plan.json> [--trials N] [--seed N] [--policy static|replan] [--lose UAV@STEP ...] [--shadowing-sigma DB] [--budget CANDIDATES] [--threads N] [--shard K/N] [--plot FILE] [--json]"
    ));
    assert!(out.contains("nartplan simulate merge <files...>"));
    assert!(ok(run(&["--help"])).contains("simulate"));
}

/// Runs `simulate` with `args` and 10^10 trials (hours of flying) and
/// returns its standard error once it has failed. The failure must come
/// before any trial: a run still going after 60 s fails the test.
fn fails_before_flying(args: &[&str]) -> String {
    use std::io::Read as _;
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_nartplan"))
        .arg("simulate")
        .args(args)
        .args(["--trials", "10000000000", "--threads", "1", "--quiet"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let (mut out, mut err) = (String::new(), String::new());
            child
                .stdout
                .take()
                .unwrap()
                .read_to_string(&mut out)
                .unwrap();
            child
                .stderr
                .take()
                .unwrap()
                .read_to_string(&mut err)
                .unwrap();
            assert!(!status.success(), "{args:?} succeeded");
            assert_eq!(status.code(), Some(1), "{args:?}: {err}");
            assert!(out.is_empty(), "{args:?} printed {out}");
            return err;
        }
        if t0.elapsed() > std::time::Duration::from_secs(60) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{args:?}: still flying after 60 s: the check waits for the trials");
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
}

/// Audit #5: the `--plot` target gets every output check and every
/// `--compare` file is read and checked before the first trial flies, so
/// a bad one never throws a run away.
#[test]
fn plot_and_compare_files_are_checked_before_any_trial() {
    let (m, p) = small_files();
    let (m, p) = (m.to_str().unwrap(), p.to_str().unwrap());
    let dir = tempfile::tempdir_in(env!("CARGO_TARGET_TMPDIR")).unwrap();
    let at = |name: &str| dir.path().join(name);
    let sp = |p: &Path| p.to_str().unwrap().to_string();

    // A directory that does not exist.
    let nodir = sp(&at("nodir/c.svg"));
    let e = fails_before_flying(&[m, p, "--plot", &nodir]);
    assert!(e.contains("nodir is not a directory"), "{e}");
    // A read-only file: refused and left as it was.
    let ro = at("ro.svg");
    std::fs::write(&ro, "old").unwrap();
    std::fs::set_permissions(&ro, std::os::unix::fs::PermissionsExt::from_mode(0o444)).unwrap();
    let e = fails_before_flying(&[m, p, "--plot", &sp(&ro)]);
    assert!(e.contains("read-only (mode 0444)"), "{e}");
    assert_eq!(std::fs::read_to_string(&ro).unwrap(), "old");
    // A directory, a device and an input, each under an .svg name.
    let d = at("d.svg");
    std::fs::create_dir(&d).unwrap();
    let e = fails_before_flying(&[m, p, "--plot", &sp(&d)]);
    assert!(e.contains("it is a directory"), "{e}");
    let dev = at("dev.svg");
    std::os::unix::fs::symlink("/dev/null", &dev).unwrap();
    let e = fails_before_flying(&[m, p, "--plot", &sp(&dev)]);
    assert!(e.contains("character device"), "{e}");
    let link = at("plan-link.svg");
    std::os::unix::fs::symlink(p, &link).unwrap();
    let e = fails_before_flying(&[m, p, "--plot", &sp(&link)]);
    assert!(e.contains("same file as the input"), "{e}");
    // A --compare file is an input too.
    let result = at("result.svg");
    std::fs::write(&result, "{}").unwrap();
    let e = fails_before_flying(&[m, p, "--plot", &sp(&result), "--compare", &sp(&result)]);
    assert!(e.contains("same file as the input"), "{e}");
    assert_eq!(std::fs::read_to_string(&result).unwrap(), "{}");

    // --compare files: missing, not a result, a result whose histogram
    // holds a step past its own run's steps.
    let svg = sp(&at("c.svg"));
    let e = fails_before_flying(&[m, p, "--plot", &svg, "--compare", &sp(&at("none.json"))]);
    assert!(e.contains("none.json") && e.contains("cannot read"), "{e}");
    let e = fails_before_flying(&[m, p, "--plot", &svg, "--compare", p]);
    assert!(e.contains("not a `simulate --json` output"), "{e}");
    let mut v: Value = serde_json::from_str(&ok(run(&[
        "simulate", m, p, "--trials", "20", "--json", "--quiet",
    ])))
    .unwrap();
    let steps = v["steps"].as_u64().unwrap();
    // The last bin moved to the run's length, its count kept.
    let det = &mut v["histograms"]["detection_step"];
    let last = det.as_array().unwrap().len() - 1;
    det[last][0] = serde_json::json!(steps);
    let forged = at("forged.json");
    std::fs::write(&forged, v.to_string()).unwrap();
    let e = fails_before_flying(&[m, p, "--plot", &svg, "--compare", &sp(&forged)]);
    assert!(
        e.contains("forged.json")
            && e.contains("detection_step")
            && e.contains(&format!("past the run's {steps} steps")),
        "{e}"
    );
    assert!(!at("c.svg").exists());
}
