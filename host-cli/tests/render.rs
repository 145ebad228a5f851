//! `nartplan render`, `plot`: the SVGs are well-formed XML (read with
//! roxmltree) and hold what they must: one path per agent, one marker per
//! exchange, three panels of lines.

use std::path::Path;

use assert_cmd::Command;

/// UAV colours of `charts.rs` (UAV 0, UAV 1) and the exchange colour, as the
/// SVG backend writes them.
const UAV0: &str = "#1F4EB4";
const UAV1: &str = "#1B7837";
const EXCHANGE: &str = "#00B7EB";
const STATIC: &str = "#000000";
const MOBILE: &str = "#8A8A8A";

/// Two UAVs 100 m apart with 150 m distance-only links: side by side for
/// steps 0, 1, 2, then 200 m and 300 m apart. So exactly three exchanges,
/// at steps 0, 1 and 2 (worked out from the geometry, not from the program).
const SIDE_BY_SIDE_MISSION: &str = r#"
[grid]
width = 8
height = 4
cell_m = 100.0
[poc]
kind = "uniform"
total = 0.5
[radio]
mode = "distance"
range_m = 150.0
[cooperation]
use_case = "mug"
[[agent]]
kind = "uav"
[[agent]]
kind = "uav"
"#;

const SIDE_BY_SIDE_PLAN: &str = r#"{"format": "nartplan-plan", "version": 1, "agents": [
  {"name": "uav0", "kind": "uav", "cells": [[0, 0], [1, 0], [2, 0], [3, 0], [4, 0], [5, 0]]},
  {"name": "uav1", "kind": "uav", "cells": [[0, 1], [1, 1], [2, 1], [3, 2], [4, 3], [5, 3]]}
]}"#;

/// Invalid cells, a static and a mobile entity.
const ENTITY_MISSION: &str = r#"
[grid]
width = 6
height = 5
cell_m = 100.0
valid = [
  "......",
  "..#...",
  "..#...",
  "......",
  "......",
]
[poc]
kind = "gaussian-mixture"
total = 0.6
components = [{ x = 4.0, y = 3.0, sigma = 1.5, weight = 1.0 }]
[cooperation]
use_case = "m-ee1"
[[agent]]
kind = "uav"
[[agent]]
kind = "uav"
[[agent]]
kind = "static-ee"
cell = [1, 1]
[[agent]]
kind = "mobile-ee"
"#;

const ENTITY_PLAN: &str = r#"{"format": "nartplan-plan", "version": 1, "agents": [
  {"name": "uav0", "kind": "uav", "cells": [[0, 0], [1, 0], [2, 0], [3, 1], [4, 2], [5, 3], [4, 4]]},
  {"name": "uav1", "kind": "uav", "cells": [[5, 4], [4, 3], [3, 3], [3, 2], [3, 1], [4, 0], [5, 0]]}
]}"#;

fn nartplan() -> Command {
    Command::cargo_bin("nartplan").unwrap()
}

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn attr<'a>(n: &roxmltree::Node<'a, 'a>, k: &str) -> &'a str {
    n.attribute(k).unwrap_or("")
}

/// Elements named `tag` whose attributes include every `(key, value)` of `want`.
fn count(doc: &roxmltree::Document, tag: &str, want: &[(&str, &str)]) -> usize {
    doc.descendants()
        .filter(|n| n.has_tag_name(tag))
        .filter(|n| want.iter().all(|(k, v)| attr(n, k) == *v))
        .count()
}

fn texts(doc: &roxmltree::Document) -> Vec<String> {
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_string())
        .collect()
}

fn parse(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    roxmltree::Document::parse(&text).expect("well-formed SVG");
    text
}

#[test]
fn map_has_one_path_per_uav_and_one_marker_per_exchange() {
    let dir = tempfile::tempdir().unwrap();
    let m = write(dir.path(), "m.toml", SIDE_BY_SIDE_MISSION);
    let p = write(dir.path(), "p.json", SIDE_BY_SIDE_PLAN);
    let out = dir.path().join("map.svg");
    nartplan()
        .args([
            "render".as_ref(),
            m.as_os_str(),
            p.as_os_str(),
            "-o".as_ref(),
        ])
        .arg(&out)
        .assert()
        .success();
    let text = parse(&out);
    let doc = roxmltree::Document::parse(&text).unwrap();
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    for colour in [UAV0, UAV1] {
        assert_eq!(
            count(
                &doc,
                "polyline",
                &[("stroke", colour), ("stroke-width", "3")]
            ),
            1,
            "one path of {colour}"
        );
        // Start (circle) and end (rect) markers in the agent's colour.
        assert_eq!(count(&doc, "circle", &[("fill", colour)]), 1);
        assert!(
            count(&doc, "rect", &[("fill", colour)]) >= 2,
            "end marker and legend"
        );
        assert!(count(&doc, "polygon", &[("fill", colour)]) >= 1, "arrows");
    }
    // The path of UAV 0 has its six cells.
    let path0 = doc
        .descendants()
        .find(|n| n.has_tag_name("polyline") && attr(n, "stroke") == UAV0)
        .unwrap();
    assert_eq!(attr(&path0, "points").split_whitespace().count(), 6);
    assert_eq!(
        count(&doc, "circle", &[("fill", EXCHANGE), ("r", "5")]),
        3,
        "three exchanges"
    );
    let t = texts(&doc);
    let all = t.join("\n");
    assert!(all.contains("use case MUG"), "{all}");
    assert!(all.contains("J = ") && all.contains("TPOC = ") && all.contains("ETR = 6"));
    // ETR = 6: each of the two explorers reports at each of the three exchanges.
    assert!(all.contains("EART = "));
    assert!(
        t.iter().any(|s| s == "0-2"),
        "the run of exchanges is labelled: {t:?}"
    );
    assert!(
        t.iter().any(|s| s.ends_with(" m") || s.ends_with(" km")),
        "scale bar"
    );
    assert!(t.iter().any(|s| s == "Legend"));
    assert!(t.iter().any(|s| s.contains("POC")), "colour bar");
}

/// Exchanges counted from `eval --series`: pairs of partners per step, each
/// pair once (from the agent with the lower index).
fn exchanges_from_series(csv: &str) -> usize {
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |k: &str| head.iter().position(|h| *h == k).unwrap();
    let (c_agent, c_name, c_partners) = (col("agent"), col("name"), col("partners"));
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    let index = |name: &str| -> usize {
        rows.iter()
            .find(|r| r[c_name] == name)
            .map(|r| r[c_agent].parse().unwrap())
            .unwrap()
    };
    rows.iter()
        .map(|r| {
            let me: usize = r[c_agent].parse().unwrap();
            r[c_partners]
                .split(';')
                .filter(|s| !s.is_empty())
                .filter(|p| index(p) > me)
                .count()
        })
        .sum()
}

#[test]
fn map_with_entities_and_invalid_cells() {
    let dir = tempfile::tempdir().unwrap();
    let m = write(dir.path(), "m.toml", ENTITY_MISSION);
    let p = write(dir.path(), "p.json", ENTITY_PLAN);
    let series = dir.path().join("series.csv");
    nartplan()
        .arg("eval")
        .args([&m, &p])
        .arg("--series")
        .arg(&series)
        .assert()
        .success();
    let expected = exchanges_from_series(&std::fs::read_to_string(&series).unwrap());
    assert!(expected > 0, "the fixture has exchanges");

    let out = dir.path().join("map.svg");
    nartplan()
        .arg("render")
        .args([&m, &p])
        .arg("-o")
        .arg(&out)
        .assert()
        .success();
    let text = parse(&out);
    let doc = roxmltree::Document::parse(&text).unwrap();
    for colour in [UAV0, UAV1] {
        assert_eq!(
            count(
                &doc,
                "polyline",
                &[("stroke", colour), ("stroke-width", "3")]
            ),
            1
        );
    }
    assert_eq!(
        count(&doc, "circle", &[("fill", EXCHANGE), ("r", "5")]),
        expected
    );
    // The static entity's star, the mobile entity's dashed route.
    assert!(
        count(&doc, "polygon", &[("fill", STATIC)]) >= 2,
        "star and legend"
    );
    assert!(
        count(&doc, "polyline", &[("stroke", MOBILE)]) >= 3,
        "dashes"
    );
    // Two invalid cells, each a grey cell with a cross.
    assert_eq!(
        count(&doc, "rect", &[("fill", "#707070")]),
        2 + 1,
        "+ legend"
    );
    assert_eq!(count(&doc, "polyline", &[("stroke", "#B0B0B0")]), 4);
    let all = texts(&doc).join("\n");
    assert!(all.contains("see0") && all.contains("mee0"), "{all}");
}

#[test]
fn plot_has_three_panels_of_lines_and_exchange_markers() {
    let dir = tempfile::tempdir().unwrap();
    let m = write(dir.path(), "m.toml", SIDE_BY_SIDE_MISSION);
    let p = write(dir.path(), "p.json", SIDE_BY_SIDE_PLAN);
    let out = dir.path().join("series.svg");
    nartplan()
        .arg("plot")
        .args([&m, &p])
        .arg("-o")
        .arg(&out)
        .assert()
        .success();
    let text = parse(&out);
    let doc = roxmltree::Document::parse(&text).unwrap();
    for colour in [UAV0, UAV1] {
        let lines: Vec<_> = doc
            .descendants()
            .filter(|n| {
                n.has_tag_name("polyline")
                    && attr(n, "stroke") == colour
                    && attr(n, "stroke-width") == "2"
            })
            .collect();
        // VoM, CSI, EAK: every value is defined at all six steps.
        assert_eq!(lines.len(), 3, "{colour}");
        for l in lines {
            assert_eq!(attr(&l, "points").split_whitespace().count(), 6);
        }
    }
    // Exchanges at steps 0, 1, 2: a vertical line in each of the three panels.
    assert_eq!(count(&doc, "polyline", &[("stroke", EXCHANGE)]), 9);
    let all = texts(&doc).join("\n");
    for k in ["VoM", "CSI", "EAK", "step", "uav0", "uav1"] {
        assert!(all.contains(k), "{k} in {all}");
    }
}

#[test]
fn only_svg_is_written_and_errors_are_clear() {
    let dir = tempfile::tempdir().unwrap();
    let m = write(dir.path(), "m.toml", SIDE_BY_SIDE_MISSION);
    let p = write(dir.path(), "p.json", SIDE_BY_SIDE_PLAN);
    nartplan()
        .arg("render")
        .args([&m, &p])
        .arg("-o")
        .arg(dir.path().join("map.png"))
        .assert()
        .failure()
        .stderr(predicates::str::contains("only SVG"));
    nartplan()
        .arg("render")
        .args([&m, &p])
        .arg("-o")
        .arg(dir.path().join("no-such-dir/map.svg"))
        .assert()
        .failure()
        .stderr(predicates::str::contains("not a directory"));
    let bad = write(
        dir.path(),
        "bad.json",
        &SIDE_BY_SIDE_PLAN.replace("[2, 1], [3, 2]", "[2, 1], [5, 2]"),
    );
    nartplan()
        .arg("plot")
        .args([&m, &bad])
        .arg("-o")
        .arg(dir.path().join("s.svg"))
        .assert()
        .failure()
        .stderr(predicates::str::contains("invalid plan"));
    assert!(!dir.path().join("s.svg").exists());
    // `--axes` is the map's: `plot`, whose axes are steps, refuses it
    // (it used to take it and ignore it).
    nartplan()
        .arg("plot")
        .args([&m, &p])
        .args(["--axes", "cells", "-o"])
        .arg(dir.path().join("s.svg"))
        .assert()
        .failure()
        .stderr(predicates::str::contains("--axes"));
    assert!(!dir.path().join("s.svg").exists());
}
