//! Tests of `nartplan simulate --policy replan` (issue 16): UAVs that meet
//! replan, once per new group, and agree; with no meeting the replan policy
//! flies exactly the static trials; the command line (keys, thread-count
//! independence, exact shard merge, a replan budget on environment A); and
//! `--policy static` output unchanged.

use std::path::{Path, PathBuf};
use std::process::Output;

use assert_cmd::Command;
use nartplan_cli::mission_file::parse_mission;
use nartplan_cli::sim::stats::Tally;
use nartplan_cli::sim::{Flight, Scratch};
use nartplan_core::plan::{PlannerConfig, Schedule};
use nartplan_core::{Mission, Plan};
use serde_json::Value;

fn mission(text: &str) -> Box<Mission> {
    parse_mission(text).unwrap().build().unwrap()
}

/// The replan configuration of the command's default rule (one chain).
fn cfg(budget: u64) -> PlannerConfig {
    PlannerConfig {
        schedule: Schedule::PAPER,
        chains: 1,
        budget: Some(budget),
        seed: 0,
    }
}

/// Tallies `trials` trials of seed 0; replanning with `budget` when given.
fn tally(m: &Mission, plan: &Plan, lose: &[(usize, u16)], budget: Option<u64>, n: u64) -> Tally {
    let mut flight = Flight::new(m, plan, 0.0, lose);
    if let Some(b) = budget {
        flight = flight.with_replan(plan, cfg(b));
    }
    let mut scratch = Scratch::new();
    let mut t = Tally::default();
    for trial in 0..n {
        t.add(&flight.run(0, trial, &mut scratch).unwrap());
    }
    t
}

/// 3 x 1 cells of 1000 m: a link only between UAVs in the same cell (the
/// radio reaches about 444 m). The energy budget, 250 units, allows two
/// moves of 1000 m (116.4 each, turns 0.0173 per degree): every path, planned
/// or replanned, has at most 3 cells, so the trial has 3 steps.
const LINE: &str = r#"
[grid]
width = 3
height = 1
cell_m = 1000.0
[poc]
kind = "table"
values = [[0.2, 0.3, 0.2]]
[energy]
budget = 250.0
per_metre = 0.1164
per_degree = 0.0173
[cooperation]
use_case = "mug"
[[agent]]
kind = "uav"
[[agent]]
kind = "uav"
"#;

#[test]
fn two_uavs_that_meet_once_replan_once_and_agree() {
    // UAV 0 flies 0, 1, 2 and UAV 1 flies 2, 1, 0: they meet at step 1 only
    // (cell 1), a new group: one replan. Whatever it gives for step 2 (each
    // UAV moves from cell 1 to cell 0 or 2), either they are apart, or
    // together again: the same group as at step 1, no replan. So exactly one
    // replan in every trial, and 1 or 2 exchanges.
    let m = mission(LINE);
    let plan = Plan::from_slices(&[&[0, 1, 2], &[2, 1, 0]]).unwrap();
    let n = 50;
    let t = tally(&m, &plan, &[], Some(200), n);
    assert_eq!(t.trials, n);
    assert_eq!(t.replans.iter().collect::<Vec<_>>(), vec![(&1, &n)]);
    assert_eq!(t.disagreed, 0);
    assert!(
        t.exchanges.keys().all(|&e| e == 1 || e == 2),
        "{:?}",
        t.exchanges
    );
}

#[test]
fn a_long_contact_replans_at_its_first_step_only() {
    // Both UAVs fly 0, 1, 2: together from step 0 (a new group: one replan).
    // At step 1 both must be in cell 1 (the only neighbour of cell 0): the
    // same group, no replan; at step 2 the same group again or apart. One
    // replan per trial, at least 2 exchanges.
    let m = mission(LINE);
    let plan = Plan::from_slices(&[&[0, 1, 2], &[0, 1, 2]]).unwrap();
    let n = 50;
    let t = tally(&m, &plan, &[], Some(200), n);
    assert_eq!(t.replans.iter().collect::<Vec<_>>(), vec![(&1, &n)]);
    assert_eq!(t.disagreed, 0);
    assert!(
        t.exchanges.keys().all(|&e| e == 2 || e == 3),
        "{:?}",
        t.exchanges
    );
}

#[test]
fn without_a_meeting_the_replan_policy_flies_the_static_trials() {
    // UAV 1 lost at step 1, before the meeting: no meeting, no replan, and
    // the same streams give trial for trial what the static policy gives.
    let m = mission(LINE);
    let plan = Plan::from_slices(&[&[0, 1, 2], &[2, 1, 0]]).unwrap();
    let n = 400;
    let r = tally(&m, &plan, &[(1, 1)], Some(200), n);
    let s = tally(&m, &plan, &[(1, 1)], None, n);
    assert_eq!(r.replans.iter().collect::<Vec<_>>(), vec![(&0, &n)]);
    assert!(r.detected() > 0);
    assert_eq!(
        (r.detection, r.report, r.exchanges),
        (s.detection, s.report, s.exchanges)
    );
}

// ---------------------------------------------------------------------------
// Command line
// ---------------------------------------------------------------------------

fn bin() -> Command {
    Command::cargo_bin("nartplan").expect("binary")
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("nartplan-simulate-replan-tests");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn repo(p: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(p)
        .to_str()
        .unwrap()
        .to_string()
}

fn ok(o: Output) -> String {
    assert!(
        o.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

fn run(args: &[&str]) -> String {
    ok(bin().args(args).output().unwrap())
}

#[test]
fn env_a_replans_agree_threads_and_shards_do_not_matter() {
    let (m, p) = (
        repo("examples/env-a.toml"),
        repo("examples/env-a.plan.json"),
    );
    let common = [
        "simulate",
        m.as_str(),
        p.as_str(),
        "--trials",
        "12",
        "--seed",
        "3",
        "--policy",
        "replan",
        "--budget",
        "300",
        "--shadowing-sigma",
        "6",
        "--lose",
        "1@30",
        "--json",
        "-q",
    ];
    let one = run(&[&common[..], &["--threads", "1"]].concat());
    let two = run(&[&common[..], &["--threads", "2"]].concat());
    assert_eq!(one, two, "thread count changed the result");
    let v: Value = serde_json::from_str(&one).unwrap();
    assert_eq!(v["policy"], "replan");
    assert_eq!(v["budget"], 300);
    assert_eq!(v["plans_agree"], true, "{one}");
    assert_eq!(v["disagreeing_trials"], 0);
    let replans = v["replans"].as_f64().unwrap();
    assert!(replans > 0.0, "env A's MUG plan has meetings: {one}");
    // The mean is the histogram's.
    let h = v["histograms"]["replans"].as_array().unwrap();
    let (sum, cnt) = h.iter().fold((0u64, 0u64), |(s, c), x| {
        let (r, k) = (x[0].as_u64().unwrap(), x[1].as_u64().unwrap());
        (s + r * k, c + k)
    });
    assert_eq!(cnt, 12);
    assert!((replans - sum as f64 / 12.0).abs() < 1e-12);
    // FORMATS keys first, in order.
    let keys: Vec<&String> = v.as_object().unwrap().keys().take(9).collect();
    assert_eq!(
        keys,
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
    // Shards 1/3, 2/3, 3/3 merge into the whole run, byte for byte.
    let mut files = Vec::new();
    for k in 1..=3 {
        let f = scratch(&format!("env-a-shard-{k}.json"));
        let shard = format!("{k}/3");
        std::fs::write(&f, run(&[&common[..], &["--shard", &shard]].concat())).unwrap();
        files.push(f.to_str().unwrap().to_string());
    }
    let merged = run(&[
        "simulate", "merge", &files[0], &files[1], &files[2], "--json",
    ]);
    assert_eq!(merged, one);
    // A shard of another budget is another run.
    let other = scratch("env-a-other-budget.json");
    let common2: Vec<&str> = common
        .iter()
        .map(|&a| if a == "300" { "301" } else { a })
        .collect();
    std::fs::write(&other, run(&[&common2[..], &["--shard", "3/3"]].concat())).unwrap();
    let o = bin()
        .args(["simulate", "merge", &files[0], &files[1]])
        .arg(&other)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("budget"));
    // The table names the replans and the agreement.
    let table = run(&common[..common.len() - 2]);
    assert!(table.contains("replans per trial"), "{table}");
    assert!(table.contains("plans agree             yes"), "{table}");
}

#[test]
fn static_output_is_unchanged() {
    // docs/simulate-study/ holds the study's results as the static policy
    // printed them before the replan policy existed: the same arguments
    // print the same bytes.
    let (m, p) = (
        repo("docs/simulate-study/env-a-mug.toml"),
        repo("docs/simulate-study/env-a-mug.plan.json"),
    );
    let expected =
        std::fs::read_to_string(repo("docs/simulate-study/env-a-mug-s6-lose-1at30.json")).unwrap();
    let got = run(&[
        "simulate",
        &m,
        &p,
        "--trials",
        "10000",
        "--seed",
        "0",
        "--shadowing-sigma",
        "6",
        "--lose",
        "1@30",
        "--quiet",
        "--json",
    ]);
    assert_eq!(got, expected);
}
