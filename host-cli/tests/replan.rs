//! End-to-end tests of `nartplan replan`: the past of every UAV is the input
//! plan's, a lost UAV's path ends at s0, the rest never scores lower, the new
//! plan evaluates (through `nartplan eval`) to the J the file records, the
//! run is deterministic, an updated POC map is taken, and bad inputs fail
//! with messages naming them and write nothing. Budgets are small so the
//! debug build stays fast.

use std::path::{Path, PathBuf};
use std::process::Output;

use assert_cmd::Command;
use serde_json::Value;

fn bin() -> Command {
    Command::cargo_bin("nartplan").expect("binary")
}

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(name)
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("nartplan-replan-tests");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

fn ok(o: Output) -> Output {
    assert!(
        o.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn read_json(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// The cells of agent `name` in a plan file.
fn cells(plan: &Value, name: &str) -> Vec<Value> {
    plan["agents"]
        .as_array()
        .unwrap()
        .iter()
        .find(|a| a["name"] == name)
        .unwrap_or_else(|| panic!("no agent {name}"))["cells"]
        .as_array()
        .unwrap()
        .clone()
}

/// Replans env A's example plan at step 30 into `name` with `extra` options.
fn replan_to(name: &str, extra: &[&str]) -> PathBuf {
    let out = scratch(name);
    let _ = std::fs::remove_file(&out);
    let (mission, plan) = (example("env-a.toml"), example("env-a.plan.json"));
    let mut args = vec![
        "replan",
        mission.to_str().unwrap(),
        plan.to_str().unwrap(),
        "--at",
        "30",
        "--budget",
        "2000",
        "--chains",
        "3",
        "--quiet",
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    ok(run(&args));
    out
}

#[test]
fn past_kept_rest_never_worse_and_the_file_evaluates_to_its_j() {
    let out = replan_to("a.json", &["--seed", "4"]);
    let new = read_json(&out);
    let old = read_json(&example("env-a.plan.json"));
    for u in ["uav0", "uav1", "uav2"] {
        let (a, b) = (cells(&old, u), cells(&new, u));
        assert_eq!(a[..=30], b[..=30], "{u}: steps 0..=30 changed");
    }
    let r = &new["replan"];
    assert_eq!(r["s0"], 30);
    let (before, after) = (
        r["before"]["J"].as_f64().unwrap(),
        r["after"]["J"].as_f64().unwrap(),
    );
    assert!(after >= before, "rest J {after} < {before}");
    assert!(r["candidates"].as_u64().unwrap() <= 2000);
    // `eval` of the new file gives the J the file records.
    let o = ok(run(&[
        "eval",
        example("env-a.toml").to_str().unwrap(),
        out.to_str().unwrap(),
        "--json",
    ]));
    let e: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(e["J"], new["metrics"]["J"]);
}

#[test]
fn deterministic() {
    let a = replan_to("det-1.json", &["--seed", "9"]);
    let b = replan_to("det-2.json", &["--seed", "9"]);
    assert_eq!(std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
}

/// The chains run on worker threads (3 chains of 667, 667 and 666
/// candidates on 2 threads, one of them split between the two workers; with
/// `--threads 4`, three workers of one chain each): the same file as on one.
#[test]
fn thread_count_does_not_change_the_replan() {
    let args = ["--seed", "5", "--lost", "0"];
    let one = replan_to("threads-1.json", &[&args[..], &["--threads", "1"]].concat());
    for t in ["2", "4"] {
        let more = replan_to(
            &format!("threads-{t}.json"),
            &[&args[..], &["--threads", t]].concat(),
        );
        assert_eq!(
            std::fs::read(&one).unwrap(),
            std::fs::read(&more).unwrap(),
            "{t} threads"
        );
    }
    let o = ok(run(&[
        "replan",
        example("env-a.toml").to_str().unwrap(),
        example("env-a.plan.json").to_str().unwrap(),
        "--at",
        "30",
        "--budget",
        "300",
        "--chains",
        "3",
        "--threads",
        "2",
        "--quiet",
    ]));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(text.contains("on 2 threads"), "{text}");
}

#[test]
fn a_lost_uav_stops_at_s0() {
    let out = replan_to("lost.json", &["--lost", "1"]);
    let new = read_json(&out);
    let old = read_json(&example("env-a.plan.json"));
    let lost = cells(&new, "uav1");
    assert_eq!(lost.len(), 31, "steps 0..=30");
    assert_eq!(lost[..], cells(&old, "uav1")[..=30]);
    assert_eq!(new["replan"]["lost"], serde_json::json!([1]));
}

#[test]
fn an_updated_poc_map_is_taken() {
    // The whole probability in the top row (y = 15): a new sighting there.
    let text = std::fs::read_to_string(example("env-a.toml")).unwrap();
    let mut rows = vec![format!("[{}]", vec!["0.01"; 16].join(", "))];
    rows.extend((0..15).map(|_| format!("[{}]", vec!["0.0"; 16].join(", "))));
    let table = format!(
        "[poc]\nkind = \"table\"\nvalues = [{}]\n",
        rows.join(",\n  ")
    );
    let start = text.find("[poc]").unwrap();
    let end = start + text[start..].find("[sensor]").unwrap();
    let updated = scratch("sighting.toml");
    std::fs::write(
        &updated,
        format!("{}{}\n{}", &text[..start], table, &text[end..]),
    )
    .unwrap();
    let out = replan_to("sighting.json", &["--poc", updated.to_str().unwrap()]);
    let new = read_json(&out);
    assert_eq!(
        new["replan"]["poc"].as_str().unwrap(),
        updated.display().to_string()
    );
    // Only the top row has probability: after s0, the rest's E is what the
    // UAVs' visits of the top row gain, so it is positive only if they go there.
    let after_e = new["replan"]["after"]["E"].as_f64().unwrap();
    let top_visits = ["uav0", "uav1", "uav2"]
        .iter()
        .flat_map(|u| cells(&new, u)[31..].to_vec())
        .filter(|c| c[1] == 15)
        .count();
    assert_eq!(
        after_e > 0.0,
        top_visits > 0,
        "E {after_e}, {top_visits} visits"
    );
    assert!(top_visits > 0, "nobody heads for the sighting");
}

/// A UAV whose path ends before s0 has landed: the replan leaves it out (its
/// path as it was, a note naming it) and replans the others.
#[test]
fn a_uav_landed_before_s0_is_left_out() {
    let mut plan = read_json(&example("env-a.plan.json"));
    let uav1 = plan["agents"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|a| a["name"] == "uav1")
        .unwrap();
    uav1["cells"].as_array_mut().unwrap().truncate(25);
    let short = scratch("landed.plan.json");
    std::fs::write(&short, serde_json::to_string(&plan).unwrap()).unwrap();
    let out = scratch("landed-new.json");
    let _ = std::fs::remove_file(&out);
    let o = ok(run(&[
        "replan",
        example("env-a.toml").to_str().unwrap(),
        short.to_str().unwrap(),
        "--at",
        "30",
        "--budget",
        "500",
        "--quiet",
        "-o",
        out.to_str().unwrap(),
    ]));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("uav1's path ends at step 24 (before --at 30)"),
        "{err}"
    );
    let new = read_json(&out);
    assert_eq!(cells(&new, "uav1"), cells(&plan, "uav1"));
    for u in ["uav0", "uav2"] {
        assert_eq!(cells(&new, u)[..=30], cells(&plan, u)[..=30], "{u}");
    }
    assert_eq!(new["replan"]["landed"], serde_json::json!([1]));
    assert_eq!(new["replan"]["lost"], serde_json::json!([]));
}

#[test]
fn bad_inputs_name_the_problem_and_write_nothing() {
    let small = scratch("small.toml");
    let text = std::fs::read_to_string(example("env-a.toml")).unwrap();
    std::fs::write(&small, text.replace("width = 16", "width = 15")).unwrap();
    let coarse = scratch("coarse.toml");
    assert!(text.contains("cell_m = 200.0"));
    std::fs::write(&coarse, text.replace("cell_m = 200.0", "cell_m = 100.0")).unwrap();
    for (extra, needle) in [
        (vec!["--at", "300"], "--at 300: no UAV is still flying"),
        // Past a step counter's range: named against the plan, as 300 is.
        (
            vec!["--at", "100000"],
            "--at 100000: no UAV is still flying then (the plan's longest path has",
        ),
        (
            vec!["--at", "-3"],
            "\"-3\" is not a step: a whole number, 0 or more",
        ),
        (
            vec!["--at", "99999999999999999999"],
            "is past every path: a plan has at most",
        ),
        (vec!["--at", "30", "--lost", "3"], "--lost 3"),
        (
            vec!["--at", "30", "--lost", "0", "--lost", "1", "--lost", "2"],
            "every UAV is lost",
        ),
        (
            vec!["--at", "30", "--poc", small.to_str().unwrap()],
            "15 x 16",
        ),
        // Audit #13: a UAV lost twice, in one flag or two.
        (
            vec!["--at", "30", "--lost", "1", "1"],
            "--lost 1 1: UAV 1 is lost twice",
        ),
        (
            vec!["--at", "30", "--lost", "0", "--lost", "2", "--lost", "0"],
            "--lost 0 2 0: UAV 0 is lost twice",
        ),
        // Audit #14: the same width x height of 100 m cells is another area.
        (
            vec!["--at", "30", "--poc", coarse.to_str().unwrap()],
            "its cells are 100 m, the mission's 200 m",
        ),
        (vec!["--at", "30", "--chains", "0"], "--chains"),
        (vec!["--at", "30", "--alpha", "1.5"], "--alpha"),
        (vec!["--at", "30", "--t-init=-1"], "--t-init"),
    ] {
        let out = scratch("never.json");
        let _ = std::fs::remove_file(&out);
        let (mission, plan) = (example("env-a.toml"), example("env-a.plan.json"));
        let mut args = vec![
            "replan",
            mission.to_str().unwrap(),
            plan.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(&extra);
        let o = run(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{extra:?} succeeded");
        assert!(err.contains(needle), "{extra:?}: {err:?} lacks {needle:?}");
        assert!(!out.exists(), "{extra:?} wrote a file");
    }
}

/// The schedule options are `plan`'s: the replan runs the schedule given
/// (the plan file records it) and the options not given are the paper's.
#[test]
fn the_schedule_options_are_taken() {
    let out = replan_to(
        "hot.json",
        &["--seed", "1", "--t-init", "8e-3", "--per-level", "100"],
    );
    let s = &read_json(&out)["parameters"]["schedule"];
    assert_eq!(s["t_init"].as_f64().unwrap() as f32, 8e-3);
    assert_eq!(s["per_level"], 100);
    assert_eq!(s["t_end"].as_f64().unwrap() as f32, 2.11e-5);
    assert_eq!(s["alpha"].as_f64().unwrap() as f32, 0.954);
    // levels: the smallest k with 8e-3 * 0.954^k < 2.11e-5, worked out
    // from the formula: ln(2.11e-5 / 8e-3) / ln(0.954) = 126.03, so 127.
    assert_eq!(s["levels"], 127);
}

/// Audit #14: when the mission and the `--poc` map both have a `[geo]`
/// frame, the frames must be the same (the error names both); a map
/// without one is taken on its grid alone.
#[test]
fn a_poc_map_elsewhere_on_earth_is_refused() {
    let text = std::fs::read_to_string(example("env-a.toml")).unwrap();
    let with_geo = |name: &str, lat: f64| {
        let p = scratch(name);
        std::fs::write(
            &p,
            format!(
                "{text}\n[geo]\norigin = [{lat:?}, -9.1]\nrotation_deg = 0.0\nhome_alt_m = 50.0\n"
            ),
        )
        .unwrap();
        p
    };
    let mission = with_geo("geo-mission.toml", 38.7);
    let there = with_geo("geo-there.toml", 38.8);
    let same = with_geo("geo-same.toml", 38.7);
    let plan = example("env-a.plan.json");
    let out = scratch("geo-new.json");
    let replan = |poc: &Path| {
        let _ = std::fs::remove_file(&out);
        run(&[
            "replan",
            mission.to_str().unwrap(),
            plan.to_str().unwrap(),
            "--at",
            "30",
            "--budget",
            "200",
            "--chains",
            "1",
            "--quiet",
            "--poc",
            poc.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
    };
    let o = replan(&there);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("[geo] frame is origin [38.8, -9.1], rotation_deg 0, home_alt_m 50")
            && err.contains("the mission's origin [38.7, -9.1], rotation_deg 0, home_alt_m 50"),
        "{err}"
    );
    assert!(!out.exists());
    ok(replan(&same));
    assert!(out.exists());
    // No frame in the map: only its grid is compared.
    ok(replan(&example("env-a.toml")));
}
