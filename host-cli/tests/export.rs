//! `nartplan export`: the exported missions read back by independent, real
//! readers and every coordinate checked against values computed apart from
//! the program.
//!
//! - `QGC WPL 110` files are loaded with pymavlink's `MAVWPLoader` (from PyPI,
//!   in a virtualenv the test creates under Cargo's target tmp dir);
//! - QGroundControl `.plan` files are parsed as JSON (Python's `json` and
//!   serde_json here);
//! - the expected latitude and longitude of every waypoint are computed in
//!   the Python script with its own formula: the cell centre's east/north
//!   offset in the local tangent plane at the origin, converted through
//!   ECEF back to WGS84 geodetic coordinates (iterative inverse). Over the
//!   3.2 km of environment A this agrees with the program's geodesic to
//!   about a millimetre; the tolerance is 0.05 m.
//!
//! Without PyPI the pymavlink part prints `SKIPPED: ...` and passes, unless
//! the environment variable `CI` is set, when it fails.

use std::path::{Path, PathBuf};
use std::process::Command as Proc;

use assert_cmd::Command;
use serde_json::Value;

const ORIGIN: &str = "38.736946,-9.142685,95.5";
const BASE_ALT: f64 = 30.0;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn nartplan() -> Command {
    Command::cargo_bin("nartplan").unwrap()
}

/// Exports environment A's example plan in `format` into a new directory.
fn export(format: &str, dir: &Path, extra: &[&str]) {
    let ws = workspace();
    nartplan()
        .arg("export")
        .arg(ws.join("examples/env-a.toml"))
        .arg(ws.join("examples/env-a.plan.json"))
        .args(["--origin", ORIGIN, "--format", format, "--base-alt", "30"])
        .args(extra)
        .arg("-o")
        .arg(dir)
        .assert()
        .success();
}

/// A python with pymavlink, or the reason there is none.
fn python_with_pymavlink() -> Result<PathBuf, String> {
    let venv = Path::new(env!("CARGO_TARGET_TMPDIR")).join("venv-export");
    let py = venv.join("bin/python");
    let has = |py: &Path| {
        Proc::new(py)
            .args(["-c", "import pymavlink.mavwp"])
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false)
    };
    if has(&py) {
        return Ok(py);
    }
    let run = |cmd: &mut Proc| -> Result<(), String> {
        let o = cmd.output().map_err(|e| e.to_string())?;
        if o.status.success() {
            Ok(())
        } else {
            let err = String::from_utf8_lossy(&o.stderr);
            Err(err.lines().rev().take(3).collect::<Vec<_>>().join(" | "))
        }
    };
    run(Proc::new("python3").arg("-m").arg("venv").arg(&venv))?;
    run(Proc::new(venv.join("bin/pip")).args([
        "install",
        "--quiet",
        "--disable-pip-version-check",
        "--timeout",
        "60",
        "pymavlink",
    ]))?;
    if has(&py) {
        Ok(py)
    } else {
        Err("pymavlink installed but does not import".into())
    }
}

/// The checking script: argv = plan.json, out dir, format, origin lat, lon, alt, base alt, dz.
const CHECK_PY: &str = r#"
import json, math, os, sys
plan_path, out, fmt = sys.argv[1], sys.argv[2], sys.argv[3]
lat0, lon0, alt0, base, dz = map(float, sys.argv[4:9])

A = 6378137.0
F = 1 / 298.257223563
E2 = F * (2 - F)

def to_ecef(lat, lon, h):
    p, l = math.radians(lat), math.radians(lon)
    n = A / math.sqrt(1 - E2 * math.sin(p) ** 2)
    return ((n + h) * math.cos(p) * math.cos(l), (n + h) * math.cos(p) * math.sin(l),
            (n * (1 - E2) + h) * math.sin(p))

def to_geodetic(x, y, z):
    lon = math.atan2(y, x)
    p = math.hypot(x, y)
    lat = math.atan2(z, p * (1 - E2))
    for _ in range(20):
        n = A / math.sqrt(1 - E2 * math.sin(lat) ** 2)
        h = p / math.cos(lat) - n
        lat = math.atan2(z, p * (1 - E2 * n / (n + h)))
    return math.degrees(lat), math.degrees(lon)

def enu_to_wgs84(e, n):
    x0, y0, z0 = to_ecef(lat0, lon0, 0.0)
    p, l = math.radians(lat0), math.radians(lon0)
    dx = -math.sin(l) * e - math.sin(p) * math.cos(l) * n
    dy = math.cos(l) * e - math.sin(p) * math.sin(l) * n
    dz_ = math.cos(p) * n
    return to_geodetic(x0 + dx, y0 + dy, z0 + dz_)

def err_m(lat, lon, elat, elon):
    r = 6371008.8
    return math.hypot(math.radians(lat - elat) * r,
                      math.radians(lon - elon) * r * math.cos(math.radians(elat)))

plan = json.load(open(plan_path))
cell_m = 200.0
uavs = [a for a in plan["agents"] if a["kind"] == "uav"]
worst = 0.0
count = 0
for i, a in enumerate(uavs):
    want_alt = base + dz * (i + 1)
    want = [enu_to_wgs84((x + 0.5) * cell_m, (y + 0.5) * cell_m) for x, y in a["cells"]]
    if fmt == "wpl":
        from pymavlink import mavwp, mavutil
        wp = mavwp.MAVWPLoader()
        n = wp.load(os.path.join(out, a["name"] + ".waypoints"))
        assert n == len(want) + 1, (n, len(want))
        home = wp.wp(0)
        assert home.command == 16 and home.frame == 0, home
        assert abs(home.x - lat0) < 1e-8 and abs(home.y - lon0) < 1e-8 and abs(home.z - alt0) < 1e-3, home
        got = []
        for k in range(1, n):
            w = wp.wp(k)
            assert w.seq == k, (w.seq, k)
            assert w.command == mavutil.mavlink.MAV_CMD_NAV_WAYPOINT, w
            assert w.frame == mavutil.mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT, w
            assert w.autocontinue == 1 and w.current == 0, w
            got.append((w.x, w.y, w.z))
    else:
        doc = json.load(open(os.path.join(out, a["name"] + ".plan")))
        assert doc["fileType"] == "Plan" and doc["version"] == 1, doc.keys()
        assert doc["geoFence"]["polygons"] == [] and doc["rallyPoints"]["points"] == []
        m = doc["mission"]
        assert m["plannedHomePosition"] == [lat0, lon0, alt0], m["plannedHomePosition"]
        assert "firmwareType" in m and "vehicleType" in m
        items = m["items"]
        assert len(items) == len(want), (len(items), len(want))
        got = []
        for k, it in enumerate(items):
            assert it["type"] == "SimpleItem" and it["command"] == 16 and it["frame"] == 3, it
            assert it["doJumpId"] == k + 1, it
            p = it["params"]
            assert len(p) == 7 and p[:3] == [0, 0, 0] and p[3] is None, p
            got.append((p[4], p[5], p[6]))
    for (glat, glon, galt), (elat, elon) in zip(got, want):
        e = err_m(glat, glon, elat, elon)
        worst = max(worst, e)
        assert e < 0.05, (a["name"], glat, glon, elat, elon, e)
        assert abs(galt - want_alt) < 1e-6, (galt, want_alt)
        count += 1
print("checked %d waypoints of %d UAVs, worst error %.4f m" % (count, len(uavs), worst))
"#;

fn check_with_python(py: &Path, format: &str, dir: &Path) {
    let script = dir.join("check.py");
    std::fs::write(&script, CHECK_PY).unwrap();
    let (lat, rest) = ORIGIN.split_once(',').unwrap();
    let (lon, alt) = rest.split_once(',').unwrap();
    let o = Proc::new(py)
        .arg(&script)
        .arg(workspace().join("examples/env-a.plan.json"))
        .arg(dir)
        .arg(format)
        .args([lat, lon, alt, &BASE_ALT.to_string(), "2.0"])
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "check failed:\n{out}\n{err}");
    println!("{format}: {}", out.trim());
    assert!(out.contains("checked 240 waypoints of 3 UAVs"), "{out}");
}

fn python_or_skip() -> Option<PathBuf> {
    match python_with_pymavlink() {
        Ok(py) => Some(py),
        Err(reason) => {
            println!("SKIPPED: could not install pymavlink: {reason}");
            eprintln!("SKIPPED: could not install pymavlink: {reason}");
            if std::env::var_os("CI").is_some() {
                panic!("pymavlink is needed in CI: {reason}");
            }
            None
        }
    }
}

#[test]
fn waypoint_lists_read_back_with_pymavlink() {
    let dir = tempfile::tempdir().unwrap();
    export("wpl", dir.path(), &[]);
    let first = std::fs::read_to_string(dir.path().join("uav0.waypoints")).unwrap();
    let mut lines = first.lines();
    assert_eq!(lines.next(), Some("QGC WPL 110"));
    let home: Vec<&str> = lines.next().unwrap().split('\t').collect();
    assert_eq!(home.len(), 12);
    assert_eq!(&home[..4], &["0", "1", "0", "16"]);
    for name in ["uav0", "uav1", "uav2"] {
        assert!(dir.path().join(format!("{name}.waypoints")).is_file());
    }
    if let Some(py) = python_or_skip() {
        check_with_python(&py, "wpl", dir.path());
    }
}

#[test]
fn qgc_plans_hold_the_waypoints() {
    let dir = tempfile::tempdir().unwrap();
    export("qgc", dir.path(), &["--firmware", "ardupilot"]);
    // serde_json: the structure QGroundControl expects.
    let doc: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("uav1.plan")).unwrap())
            .unwrap();
    assert_eq!(doc["fileType"], "Plan");
    assert_eq!(doc["version"], 1);
    assert_eq!(doc["mission"]["firmwareType"], 3);
    assert_eq!(doc["mission"]["vehicleType"], 2);
    let items = doc["mission"]["items"].as_array().unwrap();
    assert_eq!(items.len(), 80, "uav1 has 80 steps in the example plan");
    assert_eq!(items[0]["params"][6], 34.0, "UAV 1 flies at 30 + 2 * 2 m");
    // Python's json and the independent coordinates (no pymavlink needed).
    let py = Proc::new("python3").arg("--version").output();
    if py.map(|o| o.status.success()).unwrap_or(false) {
        check_with_python(Path::new("python3"), "qgc", dir.path());
    } else {
        println!("SKIPPED: no python3 for the .plan coordinate check");
        assert!(std::env::var_os("CI").is_none(), "python3 is needed in CI");
    }
}

#[test]
fn origin_at_centre_shifts_by_half_the_grid() {
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    export("qgc", a.path(), &[]);
    export("qgc", b.path(), &["--origin-at", "centre"]);
    let item = |d: &Path| -> (f64, f64) {
        let v: Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("uav0.plan")).unwrap()).unwrap();
        let p = &v["mission"]["items"][0]["params"];
        (p[4].as_f64().unwrap(), p[5].as_f64().unwrap())
    };
    let (la, oa) = item(a.path());
    let (lb, ob) = item(b.path());
    // 1600 m south and west: 1600 / 111 000 degrees of latitude, roughly.
    let dlat_m = (la - lb).to_radians() * 6_371_000.0;
    let dlon_m = (oa - ob).to_radians() * 6_371_000.0 * la.to_radians().cos();
    assert!((dlat_m - 1600.0).abs() < 10.0, "{dlat_m}");
    assert!((dlon_m - 1600.0).abs() < 10.0, "{dlon_m}");
}

#[test]
fn clear_errors() {
    let ws = workspace();
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("not-a-dir");
    std::fs::write(&file, "x").unwrap();
    let base = |c: &mut Command| {
        c.arg("export")
            .arg(ws.join("examples/env-a.toml"))
            .arg(ws.join("examples/env-a.plan.json"));
    };
    let mut c = nartplan();
    base(&mut c);
    c.args(["--origin", ORIGIN, "--format", "wpl", "-o"])
        .arg(&file)
        .assert()
        .failure()
        .stderr(predicates::str::contains("is not a directory"));
    let mut c = nartplan();
    base(&mut c);
    c.args(["--origin", "95,10", "--format", "wpl", "-o"])
        .arg(dir.path())
        .assert()
        .failure()
        .stderr(predicates::str::contains("latitude 95 is outside"));
    let mut c = nartplan();
    base(&mut c);
    c.args(["--origin", "38.7", "--format", "qgc", "-o"])
        .arg(dir.path())
        .assert()
        .failure()
        .stderr(predicates::str::contains("LAT,LON"));
    // Speeds below 0.1 m/s (1e-30 would be written as 0.000000) or above
    // 1000 m/s, each named as given (a tiny one in scientific notation).
    for (opt, v, shown) in [
        ("--cruise-speed", "1e-30", "1e-30"),
        ("--cruise-speed", "0.099", "0.099"),
        ("--cruise-speed", "1001", "1001"),
        ("--cruise-speed", "nan", "NaN"),
        ("--max-speed", "0.05", "0.05"),
    ] {
        let mut c = nartplan();
        base(&mut c);
        c.args(["--origin", ORIGIN, "--format", "wpl", "-o"])
            .arg(dir.path().join("speeds"));
        if opt == "--max-speed" {
            c.args(["--cruise-speed", "10"]);
        }
        c.args([opt, v])
            .assert()
            .failure()
            .stderr(predicates::str::contains(format!("{opt} {shown}:")))
            .stderr(predicates::str::contains("[0.1, 1000]"));
        assert!(!dir.path().join("speeds").exists());
    }
    // The slowest speed: a straight 200 m leg in 2000 s, written as 0.100000.
    let mut c = nartplan();
    base(&mut c);
    c.args([
        "--origin",
        ORIGIN,
        "--format",
        "wpl",
        "--cruise-speed",
        "0.1",
        "-o",
    ])
    .arg(dir.path().join("slow"))
    .assert()
    .success();
    let text = std::fs::read_to_string(dir.path().join("slow/uav0.waypoints")).unwrap();
    let speeds: Vec<f64> = text
        .lines()
        .filter(|l| l.split('\t').nth(3) == Some("178"))
        .map(|l| l.split('\t').nth(5).unwrap().parse().unwrap())
        .collect();
    assert!(!speeds.is_empty());
    for v in speeds {
        // Straight legs at 0.1 m/s, diagonals at sqrt(2) * 0.1.
        assert!(
            (v - 0.1).abs() < 1e-6 || (v - 0.1 * 2f64.sqrt()).abs() < 1e-6,
            "{v}"
        );
    }
}
