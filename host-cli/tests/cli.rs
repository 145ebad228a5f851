//! End-to-end tests of the `nartplan` binary. Expected values are worked out
//! by hand from SPEC formulas (noted at each test), not copied from output.

use std::path::{Path, PathBuf};
use std::process::Output;

use assert_cmd::Command;
use serde_json::Value;

fn bin() -> Command {
    Command::cargo_bin("nartplan").expect("binary")
}

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples")
}

/// A file in this test's scratch directory.
fn scratch(name: &str, text: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("nartplan-cli-tests");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

fn stdout_json(o: &Output) -> Value {
    assert!(
        o.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("JSON on stdout")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn eval_json(mission: &Path, plan: &Path) -> Value {
    stdout_json(&run(&[
        "eval",
        mission.to_str().unwrap(),
        plan.to_str().unwrap(),
        "--json",
    ]))
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

fn plan_json(uavs: &[&[[i64; 2]]]) -> String {
    let agents: Vec<Value> = uavs
        .iter()
        .enumerate()
        .map(|(k, cells)| serde_json::json!({"name": format!("uav{k}"), "kind": "uav", "cells": cells}))
        .collect();
    serde_json::json!({"format": "nartplan-plan", "version": 1, "agents": agents}).to_string()
}

const REQUIRED: [&str; 10] = [
    "J",
    "E",
    "TPOC",
    "EP",
    "ETR",
    "EART",
    "ETAK",
    "EIK",
    "lifetimes",
    "energy_used",
];
const EXTRA: [&str; 3] = ["missed_rendezvous", "penalty", "reports"];

#[test]
fn eval_json_has_the_required_keys() {
    let v = eval_json(
        &examples().join("env-a.toml"),
        &examples().join("env-a.plan.json"),
    );
    let obj = v.as_object().unwrap();
    for k in REQUIRED {
        assert!(obj.contains_key(k), "missing key {k}");
    }
    for k in obj.keys() {
        assert!(
            REQUIRED.contains(&k.as_str()) || EXTRA.contains(&k.as_str()),
            "unexpected key {k}"
        );
    }
    for k in ["J", "E", "TPOC", "EP", "EART", "ETAK", "EIK"] {
        assert!(obj[k].is_number(), "{k} is not a number");
    }
    assert!(obj["ETR"].is_u64());
    assert_eq!(obj["lifetimes"], serde_json::json!([80, 80, 80]));
    // The example's sweeps cover rows 0..14 once each: 240 distinct cells of 256,
    // each visited once with POC 0.648 / 256: TPOC = 240 * 0.63 * 0.648 / 256 = 38.272 %.
    assert!(close(obj["TPOC"].as_f64().unwrap(), 38.272, 1e-3), "{v}");
    assert!(close(obj["EP"].as_f64().unwrap(), 240.0 / 256.0, 1e-6));
    // 79 straight moves (75 along rows, 4 up) and 8 turns of 90 degrees:
    // 79 * 23.28 + 720 * 0.0173 = 1851.576.
    for e in obj["energy_used"].as_array().unwrap() {
        assert!(close(e.as_f64().unwrap(), 1851.576, 1e-2), "{e}");
    }
}

#[test]
fn eval_env_b_table_series_and_output() {
    let series = scratch("env-b.series.csv", "");
    let out = scratch("env-b.out.json", "");
    let o = run(&[
        "eval",
        examples().join("env-b.toml").to_str().unwrap(),
        examples().join("env-b.plan.json").to_str().unwrap(),
        "--series",
        series.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("TPOC"), "{text}");
    let csv = std::fs::read_to_string(&series).unwrap();
    let mut lines = csv.lines();
    assert!(lines.next().unwrap().starts_with("step,agent,name"));
    assert_eq!(lines.count(), 80 * 3);
    // The written plan evaluates to the metrics it carries.
    let written: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let again = eval_json(&examples().join("env-b.toml"), &out);
    assert_eq!(written["metrics"], again);
}

fn bad_plan(name: &str, edit: impl FnOnce(&mut Value)) -> Output {
    let text = std::fs::read_to_string(examples().join("env-a.plan.json")).unwrap();
    let mut v: Value = serde_json::from_str(&text).unwrap();
    edit(&mut v);
    let p = scratch(name, &v.to_string());
    run(&[
        "eval",
        examples().join("env-a.toml").to_str().unwrap(),
        p.to_str().unwrap(),
        "--json",
    ])
}

#[test]
fn non_adjacent_step_is_named() {
    let o = bad_plan("nonadjacent.json", |v| {
        v["agents"][1]["cells"][5] = serde_json::json!([9, 9]);
    });
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.starts_with("error: "), "{e}");
    assert!(e.contains("uav1") && e.contains("step 5"), "{e}");
}

#[test]
fn off_grid_cell_is_named() {
    let o = bad_plan("offgrid.json", |v| {
        v["agents"][2]["cells"][3] = serde_json::json!([16, 10]);
    });
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("uav2") && e.contains("step 3") && e.contains("off"),
        "{e}"
    );
    let o = bad_plan("negative.json", |v| {
        v["agents"][0]["cells"][0] = serde_json::json!([-1, 0]);
    });
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("step 0"), "{}", stderr(&o));
}

#[test]
fn over_budget_is_named_with_its_step() {
    // uav0 ends at (15, 4) heading east after 1851.576 units. Going on up to
    // (15, 5) and west along row 5: step 80 and 81 each cost 23.28 + 90 * 0.0173
    // (1876.413, 1901.250), then 23.28 per step: 1924.53, 1947.81, 1971.09,
    // 1994.37 at step 85, 2017.65 > 2000 at step 86.
    let o = bad_plan("overbudget.json", |v| {
        let cells = v["agents"][0]["cells"].as_array_mut().unwrap();
        for x in (0..16).rev() {
            cells.push(serde_json::json!([x, 5]));
        }
    });
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("uav0") && e.contains("budget"), "{e}");
    assert!(e.contains("step 86"), "{e}");
}

#[test]
fn wrong_number_of_uavs_and_bad_format_are_errors() {
    let o = bad_plan("twouavs.json", |v| {
        v["agents"].as_array_mut().unwrap().pop();
    });
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("2 UAVs"), "{}", stderr(&o));
    let o = bad_plan("format.json", |v| v["format"] = "other".into());
    assert_eq!(o.status.code(), Some(1));
    let p = scratch("broken.json", "{ \"format\": ");
    let o = run(&[
        "eval",
        examples().join("env-a.toml").to_str().unwrap(),
        p.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("broken.json"));
}

/// FORMATS.md's plan file example, verbatim: its mobile entity lists 2 cells
/// of a 3-step mission (its lifetime is the longest UAV path, SPEC 3), the
/// first two of the route SPEC 10 gives it (from the corner (0, 0) to the
/// next corner, (15, 0), along the bottom row); a listing past the mission's
/// steps, or off the route, is an error naming the entity.
#[test]
fn the_formats_example_plan_is_accepted() {
    let m = scratch(
        "formats-m-ee1.toml",
        "[grid]\nwidth = 16\nheight = 16\ncell_m = 200.0\n[poc]\nkind = \"uniform\"\ntotal = 0.648\n\
         [cooperation]\nuse_case = \"m-ee1\"\n[[agent]]\nkind = \"uav\"\n[[agent]]\nkind = \"mobile-ee\"\n",
    );
    let example = r#"{
  "format": "nartplan-plan",
  "version": 1,
  "agents": [
    {"name": "uav0", "kind": "uav", "cells": [[0, 0], [1, 1], [2, 1]]},
    {"name": "mee", "kind": "mobile-ee", "cells": [[0, 0], [1, 0]]}
  ]
}"#;
    let p = scratch("formats-example.plan.json", example);
    let v = eval_json(&m, &p);
    assert_eq!(v["lifetimes"], serde_json::json!([3]));
    let long = scratch(
        "formats-long.plan.json",
        &example.replace("[[0, 0], [1, 0]]", "[[0, 0], [1, 0], [2, 0], [3, 0]]"),
    );
    let o = run(&["eval", m.to_str().unwrap(), long.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("4 cells, the mission lasts 3 steps"),
        "{}",
        stderr(&o)
    );
    let off = scratch(
        "formats-off.plan.json",
        &example.replace("[[0, 0], [1, 0]]", "[[0, 0], [0, 1]]"),
    );
    let o = run(&["eval", m.to_str().unwrap(), off.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("step 1: cell [0, 1] differs"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn extra_plan_keys_are_accepted() {
    let o = bad_plan("extra.json", |v| {
        v["seed"] = 42.into();
        v["parameters"] = serde_json::json!({"chains": 15});
    });
    assert!(o.status.success(), "{}", stderr(&o));
}

const SMALL: &str = "[grid]\nwidth = 3\nheight = 2\ncell_m = 100.0\n[[agent]]\nkind = \"uav\"\n";

#[test]
fn unknown_mission_key_is_named() {
    let plan = scratch("one-cell.json", &plan_json(&[&[[0, 0]]]));
    for (name, text, key) in [
        (
            "unknown-grid.toml",
            SMALL.replace("cell_m", "cell_size_m"),
            "cell_size_m",
        ),
        (
            "unknown-radio.toml",
            format!("{SMALL}[radio]\ntx_pwr_dbm = 20.0\n"),
            "tx_pwr_dbm",
        ),
        (
            "unknown-section.toml",
            format!("{SMALL}[sensors]\npod = 0.5\n"),
            "sensors",
        ),
        (
            "unknown-agent.toml",
            format!("{SMALL}[[agent]]\nkind = \"uav\"\nstart_cell = [0, 0]\n"),
            "start_cell",
        ),
    ] {
        let m = scratch(name, &text);
        let o = run(&["eval", m.to_str().unwrap(), plan.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(1), "{name}");
        let e = stderr(&o);
        assert!(e.contains(key), "{name}: {e}");
        assert!(e.contains(name), "{name}: the file is not named: {e}");
    }
}

#[test]
fn a_free_space_loss_out_of_range_names_its_inputs() {
    // 20 log10(4 pi 1e-9 m / 0.125 m) = -139.95 dB, below a measured loss's -100.
    let m = scratch(
        "tiny-d0.toml",
        &format!("{SMALL}[radio]\nreference_distance_m = 1e-9\n"),
    );
    let plan = scratch("one-cell-d0.json", &plan_json(&[&[[0, 0]]]));
    let o = run(&["eval", m.to_str().unwrap(), plan.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    for want in [
        "tiny-d0.toml",
        "radio.reference_distance_m",
        "radio.frequency_hz",
        "radio.speed_of_light",
        "-139.95",
        "[-100, 400]",
    ] {
        assert!(e.contains(want), "{want}: {e}");
    }
}

#[test]
fn core_errors_name_the_file() {
    let m = scratch("bad-pod.toml", &format!("{SMALL}[sensor]\npod = 1.5\n"));
    let plan = scratch("one-cell-b.json", &plan_json(&[&[[0, 0]]]));
    let o = run(&["eval", m.to_str().unwrap(), plan.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("bad-pod.toml") && e.contains("sensor.pod"),
        "{e}"
    );
}

#[test]
fn link_80211g_range_from_friis() {
    // lambda = 3e8 / 2.4e9 = 0.125 m; PL(1 m) = 20 log10(4 pi / 0.125) = 40.05 dB;
    // range = 10^((20 + 73 - 40.05) / 20) = 444.3 m.
    let v = stdout_json(&run(&[
        "link",
        "--radio",
        "802.11g",
        "--distance",
        "444",
        "--distance",
        "445",
        "--json",
    ]));
    assert!(close(v["range_m"].as_f64().unwrap(), 444.3, 0.1), "{v}");
    let links = v["links"].as_array().unwrap();
    assert_eq!(links.len(), 2);
    assert_eq!(links[0]["distance_m"].as_f64(), Some(444.0));
    assert_eq!(links[0]["usable"], Value::Bool(true));
    assert_eq!(links[1]["usable"], Value::Bool(false));
    // ERP(444 m) = 20 - 40.05 - 20 log10(444) = -72.99 dBm.
    assert!(close(links[0]["erp_dbm"].as_f64().unwrap(), -72.99, 0.01));
    assert!(links[0]["csi"].as_f64().unwrap() >= 0.0);
    assert!(links[1]["csi"].as_f64().unwrap() < 0.0);
}

#[test]
fn link_default_distances_and_listing() {
    let v = stdout_json(&run(&["link", "--radio", "802.11g", "--json"]));
    let links = v["links"].as_array().unwrap();
    assert!(links.len() >= 4);
    assert!(links.iter().any(|l| l["usable"] == Value::Bool(true)));
    assert!(links.iter().any(|l| l["usable"] == Value::Bool(false)));
    let o = run(&["link", "--list"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("802.11g") && text.contains("lora-sf12"),
        "{text}"
    );
    let v = stdout_json(&run(&["profiles", "--json"]));
    assert_eq!(v[0]["name"], "802.11g");
    let o = run(&["link", "--radio", "no-such-radio"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("no-such-radio"));
    let o = run(&["link"]);
    assert_eq!(o.status.code(), Some(2), "clap usage error");
    let o = run(&[
        "link",
        "--radio",
        &examples().join("radio-lora.toml").to_string_lossy(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn radio_field_overrides_profile() {
    // 6 dB more transmit power multiplies the free-space range by 10^(6/20) = 1.9953:
    // 444.3 * 1.9953 = 886.5 m.
    let f = scratch(
        "radio-override.toml",
        "[radio]\nprofile = \"802.11g\"\ntx_power_dbm = 26.0\n",
    );
    let v = stdout_json(&run(&[
        "link",
        "--radio",
        f.to_str().unwrap(),
        "--distance",
        "800",
        "--json",
    ]));
    assert!(close(v["range_m"].as_f64().unwrap(), 886.5, 0.2), "{v}");
    assert_eq!(v["links"][0]["usable"], Value::Bool(true));

    // The same override in a mission: two UAVs 500 m apart (2 m altitude
    // difference) have no link with the profile alone (500 > 444.3 m) and
    // one with the override (500 < 886.5 m): ETR = 0 versus 2.
    let base = "[grid]\nwidth = 2\nheight = 1\ncell_m = 500.0\n[cooperation]\nuse_case = \"baseline-a\"\n[[agent]]\nkind = \"uav\"\n[[agent]]\nkind = \"uav\"\n";
    let plan = scratch("two-apart.json", &plan_json(&[&[[0, 0]], &[[1, 0]]]));
    let plain = scratch(
        "radio-plain-mission.toml",
        &format!("{base}[radio]\nprofile = \"802.11g\"\n"),
    );
    let louder = scratch(
        "radio-override-mission.toml",
        &format!("{base}[radio]\nprofile = \"802.11g\"\ntx_power_dbm = 26.0\n"),
    );
    assert_eq!(eval_json(&plain, &plan)["ETR"], 0);
    assert_eq!(eval_json(&louder, &plan)["ETR"], 2);
}

#[test]
fn baseline_b_uses_distance_only_links() {
    // 6 m cells, UAV altitudes 2 and 4 m: adjacent cells are sqrt(36 + 4) = 6.3 m
    // apart (usable, <= 10 m), cells two apart sqrt(144 + 4) = 12.2 m (not usable
    // at 10 m, usable with the radio model, whose range is 444 m).
    let base = "[grid]\nwidth = 3\nheight = 1\ncell_m = 6.0\n[[agent]]\nkind = \"uav\"\n[[agent]]\nkind = \"uav\"\n";
    let b = scratch(
        "baseline-b.toml",
        &format!("{base}[cooperation]\nuse_case = \"baseline-b\"\n"),
    );
    let b_radio = scratch(
        "baseline-b-radio.toml",
        &format!("{base}[cooperation]\nuse_case = \"baseline-b\"\n[radio]\nmode = \"radio\"\n"),
    );
    let c = scratch(
        "baseline-c.toml",
        &format!("{base}[cooperation]\nuse_case = \"baseline-c\"\n"),
    );
    let near = scratch("near.json", &plan_json(&[&[[0, 0]], &[[1, 0]]]));
    let far = scratch("far.json", &plan_json(&[&[[0, 0]], &[[2, 0]]]));
    assert_eq!(eval_json(&b, &near)["ETR"], 2);
    assert_eq!(eval_json(&b, &far)["ETR"], 0);
    assert_eq!(eval_json(&b_radio, &far)["ETR"], 2);
    assert_eq!(eval_json(&c, &far)["ETR"], 2);

    let v = stdout_json(&run(&[
        "link",
        "--radio",
        b.to_str().unwrap(),
        "--distance",
        "10",
        "--distance",
        "10.5",
        "--json",
    ]));
    assert!(close(v["range_m"].as_f64().unwrap(), 10.0, 1e-4), "{v}");
    assert_eq!(v["links"][0]["usable"], Value::Bool(true));
    assert_eq!(v["links"][1]["usable"], Value::Bool(false));
    assert_eq!(v["links"][0]["erp_dbm"], Value::Null);
}

#[test]
fn valid_and_table_rows_are_top_down() {
    // 3 x 2 grid; rows top-down, so the first row is y = 1:
    //   y = 1:  #    .    .      POC  0.1  0.2  0.3
    //   y = 0:  .    .    .           0.05 0.15 0.2
    // (0, 1) is invalid (its 0.1 is ignored). With pod = 0.5 a one-cell path
    // at (2, 1) finds 0.5 * 0.3 = 15 %, at (2, 0) 0.5 * 0.2 = 10 %,
    // at (0, 0) 0.5 * 0.05 = 2.5 %.
    let m = scratch(
        "rows.toml",
        "[grid]\nwidth = 3\nheight = 2\ncell_m = 200.0\nvalid = [\"#..\", \"...\"]\n\
         [poc]\nkind = \"table\"\nvalues = [[0.1, 0.2, 0.3], [0.05, 0.15, 0.2]]\n\
         [sensor]\npod = 0.5\n[[agent]]\nkind = \"uav\"\n",
    );
    for (cell, tpoc) in [
        ([2, 1], 15.0),
        ([2, 0], 10.0),
        ([0, 0], 2.5),
        ([1, 1], 10.0),
    ] {
        let p = scratch(
            &format!("rows-{}-{}.json", cell[0], cell[1]),
            &plan_json(&[&[cell]]),
        );
        let v = eval_json(&m, &p);
        assert!(
            close(v["TPOC"].as_f64().unwrap(), tpoc, 1e-4),
            "{cell:?}: {v}"
        );
        // One valid cell of 5 visited.
        assert!(close(v["EP"].as_f64().unwrap(), 0.2, 1e-6));
    }
    let p = scratch("rows-invalid.json", &plan_json(&[&[[0, 1]]]));
    let o = run(&["eval", m.to_str().unwrap(), p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("uav0") && e.contains("step 0") && e.contains("not valid"),
        "{e}"
    );
}

#[test]
fn bad_rows_are_named() {
    let plan = scratch("rows-plan.json", &plan_json(&[&[[0, 0]]]));
    for (name, extra, needle) in [
        (
            "rows-short.toml",
            "valid = [\"...\", \"..\"]\n",
            "row 2 (y = 0)",
        ),
        ("rows-count.toml", "valid = [\"...\"]\n", "1 rows"),
        (
            "rows-char.toml",
            "valid = [\"..x\", \"...\"]\n",
            "row 1 (y = 1), column 2",
        ),
    ] {
        let m = scratch(
            name,
            &format!("[grid]\nwidth = 3\nheight = 2\n{extra}[[agent]]\nkind = \"uav\"\n"),
        );
        let o = run(&["eval", m.to_str().unwrap(), plan.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(1), "{name}");
        assert!(stderr(&o).contains(needle), "{name}: {}", stderr(&o));
    }
    let m = scratch(
        "table-short.toml",
        "[grid]\nwidth = 3\nheight = 2\n[poc]\nkind = \"table\"\nvalues = [[0.1, 0.1, 0.1], [0.1, 0.1]]\n[[agent]]\nkind = \"uav\"\n",
    );
    let o = run(&["eval", m.to_str().unwrap(), plan.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("poc.values: row 2 (y = 0)"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn external_entities_in_plans() {
    // A static entity at (1, 0): listed with one cell, or one per step; a wrong cell is named.
    let m = scratch(
        "see.toml",
        "[grid]\nwidth = 3\nheight = 1\n[cooperation]\nuse_case = \"s-ee\"\n\
         [[agent]]\nkind = \"uav\"\n[[agent]]\nkind = \"static-ee\"\ncell = [1, 0]\n",
    );
    let ok1 = scratch(
        "see-one.json",
        r#"{"format": "nartplan-plan", "version": 1, "agents": [
            {"name": "uav0", "kind": "uav", "cells": [[0, 0], [1, 0], [2, 0]]},
            {"name": "gs", "kind": "static-ee", "cells": [[1, 0]]}]}"#,
    );
    let ok3 = scratch(
        "see-all.json",
        r#"{"format": "nartplan-plan", "version": 1, "agents": [
            {"name": "uav0", "kind": "uav", "cells": [[0, 0], [1, 0], [2, 0]]},
            {"name": "gs", "kind": "static-ee", "cells": [[1, 0], [1, 0], [1, 0]]}]}"#,
    );
    let bad = scratch(
        "see-bad.json",
        r#"{"format": "nartplan-plan", "version": 1, "agents": [
            {"name": "uav0", "kind": "uav", "cells": [[0, 0], [1, 0], [2, 0]]},
            {"name": "gs", "kind": "static-ee", "cells": [[1, 0], [1, 0], [2, 0]]}]}"#,
    );
    let missing = scratch("see-missing.json", &plan_json(&[&[[0, 0], [1, 0], [2, 0]]]));
    let a = eval_json(&m, &ok1);
    assert_eq!(a, eval_json(&m, &ok3));
    assert_eq!(a, eval_json(&m, &missing));
    // UAV and entity exchange at every step: 3 reports each.
    assert_eq!(a["reports"], serde_json::json!([3, 3]));
    let o = run(&["eval", m.to_str().unwrap(), bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("\"gs\"") && e.contains("step 2"), "{e}");
}

/// A use case that names a relay entity the mission lacks plans as written,
/// with a note naming the use case. SPEC 9 and 14: S-EE has `w1 = 0` and the
/// static entity as its only relay, so without one every relay term is 0 and
/// `J = E` exactly.
#[test]
fn a_use_case_without_its_entity_gets_a_note() {
    let env_a = std::fs::read_to_string(examples().join("env-a.toml")).unwrap();
    // The example sets w1, w2 and the reward explicitly; the use case alone here.
    let bare: String = env_a
        .lines()
        .filter(|l| !l.starts_with("w1 ") && !l.starts_with("w2 ") && !l.starts_with("role_based "))
        .map(|l| format!("{l}\n"))
        .collect();
    let plan = examples().join("env-a.plan.json");
    let plan = plan.to_str().unwrap();
    for (case, entity) in [
        ("s-ee", "static-ee"),
        ("m-ee1", "mobile-ee"),
        ("m-ee2", "mobile-ee"),
    ] {
        let m = scratch(
            &format!("no-entity-{case}.toml"),
            &bare.replace("use_case = \"mug\"", &format!("use_case = \"{case}\"")),
        );
        let o = run(&["eval", m.to_str().unwrap(), plan, "--json"]);
        let v = stdout_json(&o);
        let err = stderr(&o);
        assert!(
            err.contains("note: ") && err.contains(&format!("\"{case}\"")) && err.contains(entity),
            "{case}: {err}"
        );
        if case == "s-ee" {
            assert_eq!(v["J"], v["E"], "S-EE without an entity: J = E");
        }
    }
    // The example as given (MUG) gets no note.
    let o = run(&[
        "eval",
        examples().join("env-a.toml").to_str().unwrap(),
        plan,
        "--json",
    ]);
    stdout_json(&o);
    assert!(!stderr(&o).contains("note:"), "{}", stderr(&o));
}

/// A `[geo]` value that is not a number is named as such (not as a latitude
/// "at a pole", the range the frame's check would state).
#[test]
fn a_geo_frame_of_nan_is_not_a_place() {
    for (key, text) in [
        ("origin latitude", "origin = [nan, 0.0]"),
        ("origin longitude", "origin = [38.7, inf]"),
        ("rotation_deg", "origin = [38.7, -9.1]\nrotation_deg = nan"),
    ] {
        let m = scratch(
            &format!("geo-nan-{}.toml", key.replace(' ', "-")),
            &format!("[grid]\nwidth = 4\nheight = 4\ncell_m = 100.0\n[geo]\n{text}\n[[agent]]\nkind = \"uav\"\n"),
        );
        let o = run(&["plan", m.to_str().unwrap(), "--budget", "10", "-q"]);
        assert_eq!(o.status.code(), Some(1));
        let e = stderr(&o);
        assert!(
            e.contains(key) && e.contains("must be a finite number"),
            "{e}"
        );
        assert!(!e.contains("pole"), "{e}");
    }
}
