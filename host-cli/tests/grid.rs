//! `nartplan grid` (a mission from a map), the frame carried to `export`,
//! flying in step, and repeatable options taking several values.
//!
//! Expected grids are worked out by hand from the WGS84 radii: east of a
//! corner at latitude `phi`, a longitude difference `dlon` spans
//! `N cos(phi) sin(dlon)` metres in the corner's tangent plane
//! (`N = a / sqrt(1 - e^2 sin^2 phi)`), and a latitude difference spans
//! about `M dlat` (`M = a (1 - e^2) / (1 - e^2 sin^2 phi)^1.5`); the boxes
//! below keep every cell edge well away from the area's edges.

use std::path::{Path, PathBuf};
use std::process::Output;

use assert_cmd::Command;
use clap::Parser;
use geographiclib_rs::{Geodesic, InverseGeodesic};
use serde_json::Value;

const A: f64 = 6_378_137.0;
const E2: f64 = 0.006_694_379_990_141_317;

fn bin() -> Command {
    Command::cargo_bin("nartplan").expect("binary")
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

/// A fresh scratch directory of this test binary.
fn scratch_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("grid-tests")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A GeoJSON FeatureCollection of `feats` (each a Feature's JSON) in `dir/name`.
fn feature_collection(dir: &Path, name: &str, feats: &[String]) -> PathBuf {
    write(
        dir,
        name,
        &format!(
            r#"{{"type": "FeatureCollection", "features": [{}]}}"#,
            feats.join(",\n")
        ),
    )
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

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Runs `grid` and parses the mission file it writes.
fn grid(args: &[&str], dir: &Path) -> (PathBuf, toml::Value) {
    let out = dir.join("mission.toml");
    let mut a: Vec<&str> = vec!["grid"];
    a.extend_from_slice(args);
    a.extend_from_slice(&["-o", s(&out)]);
    ok(run(&a));
    let t = toml::Value::Table(toml::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap());
    (out, t)
}

fn size(t: &toml::Value) -> (i64, i64) {
    (
        t["grid"]["width"].as_integer().unwrap(),
        t["grid"]["height"].as_integer().unwrap(),
    )
}

/// `valid` rows, top row first, as written.
fn rows(t: &toml::Value) -> Vec<String> {
    t["grid"]["valid"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r.as_str().unwrap().to_string())
        .collect()
}

/// Is cell (x, y) valid (y = 0 is the bottom row)?
fn valid(t: &toml::Value, x: usize, y: usize) -> bool {
    let r = rows(t);
    r[r.len() - 1 - y].as_bytes()[x] == b'.'
}

fn n_valid(t: &toml::Value) -> usize {
    rows(t).iter().map(|r| r.matches('.').count()).sum()
}

fn origin(t: &toml::Value) -> (f64, f64) {
    let o = t["geo"]["origin"].as_array().unwrap();
    (o[0].as_float().unwrap(), o[1].as_float().unwrap())
}

fn n_radius(phi_deg: f64) -> f64 {
    A / (1.0 - E2 * phi_deg.to_radians().sin().powi(2)).sqrt()
}

fn m_radius(phi_deg: f64) -> f64 {
    A * (1.0 - E2) / (1.0 - E2 * phi_deg.to_radians().sin().powi(2)).powf(1.5)
}

fn polygon_file(dir: &Path, name: &str, rings: &[&[(f64, f64)]]) -> PathBuf {
    let rings: Vec<String> = rings
        .iter()
        .map(|r| {
            let pts: Vec<String> = r
                .iter()
                .map(|(lon, lat)| format!("[{lon}, {lat}]"))
                .collect();
            format!("[{}]", pts.join(", "))
        })
        .collect();
    write(
        dir,
        name,
        &format!(
            r#"{{"type": "Feature", "properties": {{}}, "geometry": {{"type": "Polygon", "coordinates": [{}]}}}}"#,
            rings.join(", ")
        ),
    )
}

fn rect(lon0: f64, lat0: f64, lon1: f64, lat1: f64) -> Vec<(f64, f64)> {
    vec![
        (lon0, lat0),
        (lon1, lat0),
        (lon1, lat1),
        (lon0, lat1),
        (lon0, lat0),
    ]
}

#[test]
fn a_polygon_with_a_hole() {
    // 0.02 x 0.02 degrees at 45 N: N cos 45 sin(0.02 deg) = 1576.9 m east
    // (8 cells of 200 m), M * 0.02 deg = 2222.6 m north (12 cells, the top
    // row's centres at 2300 m outside). The hole spans 630.8..946.1 m east
    // (centres 700, 900: x = 3, 4) and 889.0..1333.6 m north (y = 4, 5, 6).
    let dir = scratch_dir("hole");
    let (_, t) = grid(&[s(&fixture("square_hole.geojson")), "--cell", "200"], &dir);
    let e = n_radius(45.0) * 45f64.to_radians().cos() * 0.02f64.to_radians().sin();
    let n = m_radius(45.0) * 0.02f64.to_radians();
    assert_eq!((e / 200.0).ceil() as i64, 8);
    assert_eq!((n / 200.0).ceil() as i64, 12);
    assert_eq!(size(&t), (8, 12));
    let mut want = vec!["########".to_string()];
    for y in (0..11).rev() {
        want.push(
            if (4..=6).contains(&y) {
                "...##..."
            } else {
                "........"
            }
            .to_string(),
        );
    }
    assert_eq!(rows(&t), want);
    let (lat, lon) = origin(&t);
    assert!(
        (lat - 45.0).abs() < 1e-9 && (lon - 10.0).abs() < 1e-9,
        "{lat} {lon}"
    );
    assert_eq!(t["geo"]["rotation_deg"].as_float(), Some(0.0));
    // Uniform POC of total 1 by default, three UAVs.
    assert_eq!(t["poc"]["kind"].as_str(), Some("uniform"));
    assert_eq!(t["poc"]["total"].as_float(), Some(1.0));
    assert_eq!(t["agent"].as_array().unwrap().len(), 3);
}

#[test]
fn a_multipolygon_and_a_concave_area() {
    let dir = scratch_dir("multi");
    // Two squares of 0.009 degrees on the equator, 0.009 degrees apart:
    // 1001.9 m east each (a * 0.009 deg; 5 centres, 100..900 m), 995.2 m
    // north (M(0) = a (1 - e^2): 5 rows); the whole box is 0.027 deg =
    // 3005.6 m (16 columns), the second square's centres 2100..2900 m.
    let f = write(
        &dir,
        "multi.geojson",
        r#"{"type": "MultiPolygon", "coordinates": [
            [[[0, 0], [0.009, 0], [0.009, 0.009], [0, 0.009], [0, 0]]],
            [[[0.018, 0], [0.027, 0], [0.027, 0.009], [0.018, 0.009], [0.018, 0]]]]}"#,
    );
    let (_, t) = grid(&[s(&f), "--cell", "200", "--uavs", "2"], &dir);
    assert_eq!(size(&t), (16, 5));
    assert_eq!(n_valid(&t), 50);
    for y in 0..5 {
        for x in 0..16 {
            assert_eq!(valid(&t, x, y), x <= 4 || (10..=14).contains(&x), "{x} {y}");
        }
    }
    assert_eq!(t["agent"].as_array().unwrap().len(), 2);

    // An L: 0.0179 deg square (1992.7 m east, 1979.3 m north: 10 x 10)
    // without its upper-right quarter above 0.009 deg (1001.9 m east,
    // 995.2 m north): 100 - 25 cells.
    let l = polygon_file(
        &dir,
        "l.geojson",
        &[&[
            (0.0, 0.0),
            (0.0179, 0.0),
            (0.0179, 0.009),
            (0.009, 0.009),
            (0.009, 0.0179),
            (0.0, 0.0179),
            (0.0, 0.0),
        ]],
    );
    let (_, t) = grid(&[s(&l), "--cell", "200"], &dir);
    assert_eq!(size(&t), (10, 10));
    assert_eq!(n_valid(&t), 75);
    assert!(!valid(&t, 7, 7) && valid(&t, 7, 2) && valid(&t, 2, 7));
}

#[test]
fn far_north_rotation_and_footprint() {
    let dir = scratch_dir("north");
    // 0.05 x 0.012 degrees at 69.6 N, 18.9 E. The corner is the south-west
    // vertex; the box's east side is the south-east vertex at
    // N cos(phi) sin(0.05 deg), its north side the north-east vertex, whose
    // tangent-plane north is -sin(phi0) (p1 cos dlon - p0) + cos(phi0) (z1 - z0)
    // with p = N cos(phi), z = N (1 - e^2) sin(phi).
    let (phi0, phi1, dlon) = (69.6f64, 69.612f64, 0.05f64);
    let f = polygon_file(
        &dir,
        "north.geojson",
        &[&rect(18.9, phi0, 18.9 + dlon, phi1)],
    );
    let footprint = "120,60,25"; // 2 (1 - 0.25) 120 tan 30 = 103.923 m
    let side = 2.0 * 0.75 * 120.0 * 30f64.to_radians().tan();
    let side = side as f32 as f64;
    let (_, t) = grid(&[s(&f), "--footprint", footprint], &dir);
    assert_eq!(
        t["grid"]["cell_m"].as_float().map(|v| v as f32),
        Some(side as f32)
    );
    let (p0, z0) = (
        n_radius(phi0) * phi0.to_radians().cos(),
        n_radius(phi0) * (1.0 - E2) * phi0.to_radians().sin(),
    );
    let (p1, z1) = (
        n_radius(phi1) * phi1.to_radians().cos(),
        n_radius(phi1) * (1.0 - E2) * phi1.to_radians().sin(),
    );
    let east = p0 * dlon.to_radians().sin();
    let north = -phi0.to_radians().sin() * (p1 * dlon.to_radians().cos() - p0)
        + phi0.to_radians().cos() * (z1 - z0);
    assert_eq!(
        size(&t),
        ((east / side).ceil() as i64, (north / side).ceil() as i64)
    );
    let (lat, lon) = origin(&t);
    assert!(
        (lat - phi0).abs() < 1e-9 && (lon - 18.9).abs() < 1e-9,
        "{lat} {lon}"
    );
    assert!(valid(&t, 0, 0));

    // Rotated by 90 degrees the grid's +y points east and +x south: the
    // box turns (width from north-south, height from east-west) and the
    // corner moves to the north-west vertex (within the parallel's bulge of
    // east^2 tan(phi) / (2 N) = 0.35 m there).
    let dir = scratch_dir("north-rot");
    let (_, r) = grid(&[s(&f), "--cell", "200", "--rotation", "90"], &dir);
    assert_eq!(
        size(&r),
        ((north / 200.0).ceil() as i64, (east / 200.0).ceil() as i64)
    );
    let (lat, lon) = origin(&r);
    assert!(
        (lat - phi1).abs() < 1e-5 && (lon - 18.9).abs() < 1e-9,
        "{lat} {lon}"
    );
    assert_eq!(r["geo"]["rotation_deg"].as_float(), Some(90.0));
}

#[test]
fn a_qgroundcontrol_plan_and_its_geofences() {
    // The survey polygon (69.645..69.659 N, 18.92..18.97 E: 1941.2 m x
    // 1561.8 m, 10 x 8 cells) minus its exclusion geofence (557.8..1004.1 m
    // north: y = 3, 4; 776.5..1164.7 m east: x = 4, 5).
    let dir = scratch_dir("plan");
    let (_, t) = grid(&[s(&fixture("survey.plan")), "--cell", "200"], &dir);
    assert_eq!(size(&t), (10, 8));
    for y in 0..8 {
        for x in 0..10 {
            let barred = (3..=4).contains(&y) && (4..=5).contains(&x);
            assert_eq!(valid(&t, x, y), !barred, "{x} {y}");
        }
    }
    // The inclusion geofence alone is an area too.
    let fence = write(
        &dir,
        "fence.plan",
        r#"{"fileType": "Plan", "version": 1, "groundStation": "QGroundControl",
            "mission": {"items": [], "version": 2},
            "geoFence": {"version": 2, "circles": [], "polygons": [
                {"inclusion": true, "version": 1,
                 "polygon": [[0, 0], [0, 0.009], [0.009, 0.009], [0.009, 0]]}]},
            "rallyPoints": {"points": [], "version": 2}}"#,
    );
    let (_, t) = grid(&[s(&fence), "--cell", "200"], &dir);
    assert_eq!(size(&t), (6, 5));
    assert_eq!(n_valid(&t), 25);
}

/// A QGroundControl plan with an optional survey polygon and geofences:
/// polygons `(inclusion, [(lat, lon), ...])`, circles `(inclusion, (lat, lon), radius_m)`.
fn qgc_plan_file(
    dir: &Path,
    name: &str,
    survey: Option<&[(f64, f64)]>,
    polygons: &[(bool, &[(f64, f64)])],
    circles: &[(bool, (f64, f64), f64)],
) -> PathBuf {
    let ring = |r: &[(f64, f64)]| -> Value {
        Value::Array(
            r.iter()
                .map(|&(lat, lon)| serde_json::json!([lat, lon]))
                .collect(),
        )
    };
    let items: Vec<Value> = survey
        .iter()
        .map(|r| {
            serde_json::json!({"type": "ComplexItem", "complexItemType": "survey",
                               "version": 5, "polygon": ring(r)})
        })
        .collect();
    let polys: Vec<Value> = polygons
        .iter()
        .map(|(inc, r)| serde_json::json!({"inclusion": inc, "version": 1, "polygon": ring(r)}))
        .collect();
    let circs: Vec<Value> = circles
        .iter()
        .map(|&(inc, (lat, lon), r)| {
            serde_json::json!({"inclusion": inc, "version": 1,
                               "circle": {"center": [lat, lon], "radius": r}})
        })
        .collect();
    let doc = serde_json::json!({
        "fileType": "Plan", "version": 1, "groundStation": "QGroundControl",
        "mission": {"items": items, "version": 2},
        "geoFence": {"version": 2, "circles": circs, "polygons": polys},
        "rallyPoints": {"points": [], "version": 2}
    });
    write(dir, name, &doc.to_string())
}

/// `(lat, lon)` of the centre of cell `(x, y)` of an unrotated grid with
/// corner `(lat0, lon0)`: `(y + 0.5) cell_m / M` north and
/// `(x + 0.5) cell_m / (N cos lat0)` east (within centimetres over 1 km
/// near the equator, where these tests lie).
fn cell_centre(t: &toml::Value, x: usize, y: usize) -> (f64, f64) {
    let (lat0, lon0) = origin(t);
    let cell = t["grid"]["cell_m"].as_float().unwrap();
    let north = (y as f64 + 0.5) * cell;
    let east = (x as f64 + 0.5) * cell;
    (
        lat0 + (north / m_radius(lat0)).to_degrees(),
        lon0 + (east / (n_radius(lat0) * lat0.to_radians().cos())).to_degrees(),
    )
}

#[test]
fn qgroundcontrol_circles_and_inclusion_fences_limit_the_area() {
    // The survey square 0..0.009 N x 0..0.009 E: 1001.9 m east
    // (a sin(0.009 deg)), 995.2 m north (M(0) * 0.009 deg); cells of 100 m
    // make an 11 x 10 grid whose last column (centres at 1050 m) is outside:
    // 100 valid cells.
    let dir = scratch_dir("qgc-fences");
    let sq: &[(f64, f64)] = &[(0.0, 0.0), (0.0, 0.009), (0.009, 0.009), (0.009, 0.0)];
    let alone = qgc_plan_file(&dir, "alone.plan", Some(sq), &[], &[]);
    let (_, t) = grid(&[s(&alone), "--cell", "100"], &dir);
    assert_eq!((size(&t), n_valid(&t)), ((11, 10), 100));

    // An exclusion circle of 230 m around the point 500 m east, 500 m north
    // of the corner: the cell centres (50 + 100 i, 50 + 100 j) within 230 m
    // of it are i, j in 3..=6 (at most 212.1 m; the next ones out are at
    // 254.9 m): 16 no-fly cells, 84 valid.
    let c = (
        (500.0 / m_radius(0.0)).to_degrees(),
        (500.0 / n_radius(0.0)).to_degrees(),
    );
    let excl = qgc_plan_file(&dir, "excl.plan", Some(sq), &[], &[(false, c, 230.0)]);
    let (_, t) = grid(&[s(&excl), "--cell", "100"], &dir);
    assert_eq!(size(&t), (11, 10));
    for y in 0..10 {
        for x in 0..10 {
            let barred = (3..=6).contains(&x) && (3..=6).contains(&y);
            assert_eq!(valid(&t, x, y), !barred, "exclusion circle: cell {x} {y}");
        }
    }
    assert_eq!(n_valid(&t), 84);

    // An inclusion polygon over the survey's west half (0..0.0045 E,
    // 500.9 m): the area is the survey limited to it, a 6 x 10 grid whose
    // last column (centres at 550 m) is outside: 50 valid cells.
    let west: &[(f64, f64)] = &[(0.0, 0.0), (0.0, 0.0045), (0.009, 0.0045), (0.009, 0.0)];
    let incl = qgc_plan_file(&dir, "incl.plan", Some(sq), &[(true, west)], &[]);
    let (_, t) = grid(&[s(&incl), "--cell", "100"], &dir);
    assert_eq!(size(&t), (6, 10));
    for y in 0..10 {
        for x in 0..6 {
            assert_eq!(valid(&t, x, y), x < 5, "inclusion polygon: cell {x} {y}");
        }
    }

    // An inclusion circle of 300 m around the same point, and an exclusion
    // circle of 100 m inside it: a cell is valid exactly when its centre is
    // within 300 m of the point and more than 100 m from it (geodesic
    // distances; centres within 2 m of either circle are not judged).
    let both = qgc_plan_file(
        &dir,
        "both.plan",
        Some(sq),
        &[],
        &[(true, c, 300.0), (false, c, 100.0)],
    );
    let (_, t) = grid(&[s(&both), "--cell", "50"], &dir);
    let (w, h) = size(&t);
    // The grid covers the inclusion circle only: 600 m / 50 m = 12 cells a side.
    assert!(
        (12..=13).contains(&w) && (12..=13).contains(&h),
        "{w} x {h}"
    );
    let g = Geodesic::wgs84();
    let mut judged = 0;
    for y in 0..h as usize {
        for x in 0..w as usize {
            let (lat, lon) = cell_centre(&t, x, y);
            let d: f64 = g.inverse(c.0, c.1, lat, lon);
            if (d - 300.0).abs() < 2.0 || (d - 100.0).abs() < 2.0 {
                continue;
            }
            judged += 1;
            assert_eq!(
                valid(&t, x, y),
                d < 300.0 && d > 100.0,
                "cell {x} {y} at {d:.1} m from the circles' centre"
            );
        }
    }
    assert!(judged > 100, "{judged}");
}

#[test]
fn bad_geofence_circles_are_named() {
    let dir = scratch_dir("qgc-bad-circles");
    let out = dir.join("never.toml");
    let sq: &[(f64, f64)] = &[(0.0, 0.0), (0.0, 0.009), (0.009, 0.009), (0.009, 0.0)];
    let cases: Vec<(Value, &str)> = vec![
        (
            serde_json::json!({"center": [0.004, 0.004], "radius": 0}),
            "radius 0 m",
        ),
        (
            serde_json::json!({"center": [0.004, 0.004], "radius": -5}),
            "radius -5 m",
        ),
        (
            serde_json::json!({"center": [0.004, 0.004], "radius": 2.0e6}),
            "at most",
        ),
        (serde_json::json!({"center": [0.004, 0.004]}), "`radius`"),
        (
            serde_json::json!({"center": [95.0, 0.004], "radius": 50}),
            "latitude 95",
        ),
        (
            serde_json::json!({"center": [0.004], "radius": 50}),
            "`center`",
        ),
        (
            serde_json::json!({"center": [89.9, 0.0], "radius": 50000}),
            "pole",
        ),
    ];
    for (k, (circle, needle)) in cases.into_iter().enumerate() {
        let p = qgc_plan_file(&dir, &format!("c{k}.plan"), Some(sq), &[], &[]);
        let mut doc: Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
        doc["geoFence"]["circles"] =
            serde_json::json!([{"inclusion": false, "version": 1, "circle": circle}]);
        std::fs::write(&p, doc.to_string()).unwrap();
        let o = run(&["grid", s(&p), "--cell", "100", "-o", s(&out)]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{circle} passed");
        assert!(
            err.contains(&format!("c{k}.plan geofence circle 0 (exclusion)"))
                && err.contains(needle),
            "{circle}: {needle:?} not in {err}"
        );
        assert!(!out.exists());
    }
    // A survey outside its only inclusion fence leaves nothing to search.
    let far: &[(f64, f64)] = &[(1.0, 1.0), (1.0, 1.009), (1.009, 1.009), (1.009, 1.0)];
    let p = qgc_plan_file(&dir, "apart.plan", Some(sq), &[(true, far)], &[]);
    let o = run(&["grid", s(&p), "--cell", "100", "-o", s(&out)]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("apart.plan")
            && err.contains("outside every inclusion geofence"),
        "{err}"
    );
}

/// A geofence circle below 1 cm (the smallest cell side) is named as too
/// small, with its radius and the smallest that works, instead of the
/// "self-intersection" its collapsed polygon showed at a few nanometres;
/// 1 cm itself is a circle.
#[test]
fn a_tiny_geofence_circle_is_named_too_small() {
    let dir = scratch_dir("qgc-tiny-circle");
    let out = dir.join("never.toml");
    let sq: &[(f64, f64)] = &[(0.0, 0.0), (0.0, 0.009), (0.009, 0.009), (0.009, 0.0)];
    for (k, (inclusion, centre, radius, kind, shown)) in [
        (false, (45.5, 10.3), 1e-9, "exclusion", "1e-9"),
        (true, (0.004, 0.004), 0.005, "inclusion", "0.005"),
    ]
    .into_iter()
    .enumerate()
    {
        let p = qgc_plan_file(
            &dir,
            &format!("t{k}.plan"),
            Some(sq),
            &[],
            &[(inclusion, centre, radius)],
        );
        let e = fails(&["grid", s(&p), "--cell", "100", "-o", s(&out)]);
        assert_eq!(
            e.trim_end(),
            format!(
                "error: {} geofence circle 0 ({kind}): radius {shown} m is too small: \
                 a geofence circle needs at least 0.01 m, the smallest cell side of any grid \
                 (far below it, at a few nanometres, its 72-vertex polygon collapses in degrees \
                 and crosses itself)",
                p.display()
            )
        );
        assert!(!out.exists());
    }
    // 1 cm around a point of the survey (445 m east, 442 m north of the
    // corner; the nearest cell centre, at 450 m, 450 m, is 9 m away) bars
    // no cell of 100 m.
    let p = qgc_plan_file(
        &dir,
        "cm.plan",
        Some(sq),
        &[],
        &[(false, (0.004, 0.004), 0.01)],
    );
    let (_, t) = grid(&[s(&p), "--cell", "100"], &dir);
    assert_eq!((size(&t), n_valid(&t)), ((11, 10), 100));
}

#[test]
fn an_antimeridian_crossing_is_named() {
    let dir = scratch_dir("antimeridian");
    let out = dir.join("never.toml");
    let gj = polygon_file(
        &dir,
        "am.geojson",
        &[&[
            (179.99, 0.0),
            (-179.99, 0.0),
            (-179.99, 0.01),
            (179.99, 0.01),
            (179.99, 0.0),
        ]],
    );
    let plan = qgc_plan_file(
        &dir,
        "am.plan",
        Some(&[
            (0.0, 179.99),
            (0.0, -179.99),
            (0.01, -179.99),
            (0.01, 179.99),
        ]),
        &[],
        &[],
    );
    for (area, name) in [(&gj, "am.geojson"), (&plan, "am.plan")] {
        let o = run(&["grid", s(area), "--cell", "200", "-o", s(&out)]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{name} passed");
        assert!(
            err.contains(name) && err.contains("antimeridian") && err.contains("179.99 to -179.99"),
            "{name}: {err}"
        );
        assert!(!out.exists());
    }
    // As a no-fly zone too.
    let area = polygon_file(&dir, "a.geojson", &[&rect(0.0, 0.0, 0.0179, 0.0179)]);
    let o = run(&[
        "grid",
        s(&area),
        "--cell",
        "200",
        "--no-fly",
        s(&gj),
        "-o",
        s(&out),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("am.geojson") && err.contains("antimeridian"),
        "{err}"
    );
}

#[test]
fn no_fly_files_several_per_flag_and_poc_points() {
    let dir = scratch_dir("nofly");
    let area = polygon_file(&dir, "a.geojson", &[&rect(0.0, 0.0, 0.0179, 0.0179)]);
    // Two no-fly squares over cells (0, 0) and (9, 9) (centres at 100 m and 1900 m).
    let z1 = polygon_file(&dir, "z1.geojson", &[&rect(0.0, 0.0, 0.0015, 0.0015)]);
    let z2 = polygon_file(&dir, "z2.geojson", &[&rect(0.0165, 0.0165, 0.0179, 0.0179)]);
    let poc = write(
        &dir,
        "poc.geojson",
        r#"{"type": "FeatureCollection", "features": [
            {"type": "Feature", "properties": {"weight": 0.25, "sigma_m": 400},
             "geometry": {"type": "Point", "coordinates": [0, 0]}}]}"#,
    );
    let (_, a) = grid(
        &[
            s(&area),
            "--cell",
            "200",
            "--no-fly",
            s(&z1),
            s(&z2),
            "--poc",
            s(&poc),
            "--total",
            "0.8",
        ],
        &dir,
    );
    let (_, b) = grid(
        &[
            s(&area),
            "--cell",
            "200",
            "--no-fly",
            s(&z1),
            "--no-fly",
            s(&z2),
            "--poc",
            s(&poc),
            "--total",
            "0.8",
        ],
        &dir,
    );
    assert_eq!(rows(&a), rows(&b));
    assert_eq!(n_valid(&a), 98);
    assert!(!valid(&a, 0, 0) && !valid(&a, 9, 9) && valid(&a, 1, 0));
    // A point at the corner itself, sigma 400 m: in cell units (centre of
    // cell (x, y) at index x) x = y = 0 / 200 - 0.5, sigma = 2.
    assert_eq!(a["poc"]["kind"].as_str(), Some("gaussian-mixture"));
    assert_eq!(a["poc"]["total"].as_float(), Some(0.8));
    let c = &a["poc"]["components"][0];
    for (k, want) in [("x", -0.5), ("y", -0.5), ("sigma", 2.0), ("weight", 0.25)] {
        assert!((c[k].as_float().unwrap() - want).abs() < 1e-6, "{k}: {c}");
    }
}

/// A POC file `dir/name` of Point features at [0.009, 0.009] with these properties.
fn poc_points(dir: &Path, name: &str, props: &[&str]) -> PathBuf {
    let feats: Vec<String> = props
        .iter()
        .map(|p| {
            format!(
                r#"{{"type": "Feature", "properties": {{{p}}},
                "geometry": {{"type": "Point", "coordinates": [0.009, 0.009]}}}}"#
            )
        })
        .collect();
    feature_collection(dir, name, &feats)
}

/// `grid` of the 10 x 10 area of 200 m cells with three fine `--poc`
/// points and a fourth of properties `last`: asserts that it fails with
/// `want` about feature 3 and writes nothing.
fn fourth_poc_point_fails(name: &str, last: &str, want: &str) {
    let dir = scratch_dir(name);
    let area = polygon_file(&dir, "a.geojson", &[&rect(0.0, 0.0, 0.0179, 0.0179)]);
    let out = dir.join("never.toml");
    let fine = r#""weight": 1, "sigma_m": 400"#;
    let poc = poc_points(&dir, "poc.geojson", &[fine, fine, fine, last]);
    let e = fails(&[
        "grid",
        s(&area),
        "--cell",
        "200",
        "--poc",
        s(&poc),
        "-o",
        s(&out),
    ]);
    assert_eq!(
        e.trim_end(),
        format!("error: {} feature 3: {want}", poc.display()),
        "{last}"
    );
    assert!(!out.exists());
}

/// A `--poc` point's `sigma_m` outside the core's 0.001..10000 cells is
/// named as written, in metres: on the 200 m grid that is 0.2 m to 2000 km.
#[test]
fn a_poc_spread_out_of_range_is_named_in_metres() {
    fourth_poc_point_fails(
        "poc-sigma-low",
        r#""weight": 1, "sigma_m": 0.1"#,
        "sigma_m 0.1 m is below 0.2 m (0.001 cells of the 200 m grid): sigma_m must be in 0.2..2000000 m on this grid",
    );
    fourth_poc_point_fails(
        "poc-sigma-high",
        r#""weight": 1, "sigma_m": 3e6"#,
        "sigma_m 3000000 m is above 2000000 m (10000 cells of the 200 m grid): sigma_m must be in 0.2..2000000 m on this grid",
    );
}

/// A `--poc` point the core cannot use is named as written: the file, the
/// feature, its lon/lat and `sigma_m` in metres, or its `weight` and the
/// core's range (0..1e6), not as `poc.components[3]` in cells.
/// By hand: on this 10 x 10 grid of 200 m cells from (0, 0), cell centres lie
/// at 100, 300, ..., 1900 m; [0.009, 0.009] is about 1002 m east and 995 m
/// north, 95 m or more from every centre, so a spread of 0.2 m (0.001 cells,
/// in range) puts exp(-(95 / 0.2)^2 / 2) = 0 on every cell.
#[test]
fn a_poc_point_that_reaches_no_cell_or_weighs_too_much_is_named() {
    fourth_poc_point_fails(
        "poc-reach",
        r#""weight": 1, "sigma_m": 0.2"#,
        "the point at [0.009, 0.009] (lon, lat) with sigma_m 0.2 m contributes nothing to \
         the grid: it is too far from every valid cell centre of the 200 m grid for its \
         sigma_m (the POC is taken at cell centres): give a larger sigma_m, or a point \
         nearer a valid cell",
    );
    fourth_poc_point_fails(
        "poc-weight",
        r#""weight": 1e7, "sigma_m": 400"#,
        "weight 10000000 is above 1000000: weight must be in 0..1000000 \
         (weights are relative: scale every point's down by the same factor)",
    );
    // The core's bounds are closed: a weight of 1e6 makes the mission.
    let dir = scratch_dir("poc-weight-max");
    let area = polygon_file(&dir, "a.geojson", &[&rect(0.0, 0.0, 0.0179, 0.0179)]);
    let poc = poc_points(
        &dir,
        "poc.geojson",
        &[
            r#""weight": 1, "sigma_m": 400"#,
            r#""weight": 1e6, "sigma_m": 400"#,
        ],
    );
    let (_, t) = grid(&[s(&area), "--cell", "200", "--poc", s(&poc)], &dir);
    assert_eq!(t["poc"]["components"][1]["weight"].as_float(), Some(1e6));
}

#[test]
fn bad_inputs_are_named_and_nothing_is_written() {
    let dir = scratch_dir("bad");
    let out = dir.join("never.toml");
    let area = polygon_file(&dir, "a.geojson", &[&rect(0.0, 0.0, 0.0179, 0.0179)]);
    let point = write(
        &dir,
        "point.geojson",
        r#"{"type": "Point", "coordinates": [0, 0]}"#,
    );
    let bow = polygon_file(
        &dir,
        "bow.geojson",
        &[&[
            (0.0, 0.0),
            (0.01, 0.01),
            (0.01, 0.0),
            (0.0, 0.01),
            (0.0, 0.0),
        ]],
    );
    let cover = polygon_file(&dir, "cover.geojson", &[&rect(-0.001, -0.001, 0.02, 0.02)]);
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec![s(&point), "--cell", "200"],
            vec!["point.geojson", "Point is not a polygon"],
        ),
        (
            vec![s(&bow), "--cell", "200"],
            vec!["bow.geojson", "self-intersection"],
        ),
        (
            vec![s(&area), "--cell", "200", "--no-fly", s(&cover)],
            vec!["a.geojson", "no cell centre", "cover.geojson"],
        ),
        // 1992.7 m / 10 m = 200 x 198 = 39600 cells.
        (
            vec![s(&area), "--cell", "10"],
            vec![
                "a.geojson",
                "200 x 198",
                "39600 cells",
                "capacity of 4096",
                "at least",
            ],
        ),
        (vec![s(&area)], vec!["--cell"]),
        (vec![s(&area), "--cell", "-5"], vec!["cell side"]),
        (
            vec![s(&area), "--footprint", "100,200,10"],
            vec!["field of view"],
        ),
        (
            vec![s(&area), "--cell", "200", "--uavs", "0"],
            vec!["--uavs 0"],
        ),
        // --total is a probability: finite, in (0, 1] (0 holds no target).
        (
            vec![s(&area), "--cell", "200", "--total", "nan"],
            vec!["--total", "(0, 1]", "nan"],
        ),
        (
            vec![s(&area), "--cell", "200", "--total", "1.5"],
            vec!["--total", "(0, 1]"],
        ),
        (
            vec![s(&area), "--cell", "200", "--total", "0"],
            vec!["--total", "(0, 1]"],
        ),
        (
            vec![s(&area), "--cell", "200", "--total", "inf"],
            vec!["--total", "(0, 1]"],
        ),
        (
            vec![s(&area), "--cell", "200", "--rotation", "nan"],
            vec!["--rotation"],
        ),
        (
            vec![s(&area), "--cell", "200", "--home-alt", "inf"],
            vec!["--home-alt"],
        ),
        (vec![s(&area), "--cell", "nan"], vec!["cell side"]),
        (vec![s(&area), "--footprint", "nan,60,10"], vec!["altitude"]),
        (vec![s(&area), "--footprint", "100,60,nan"], vec!["overlap"]),
        // A footprint of 2 * 1e9 * tan(30 deg) = 1.15e9 m: past the 1e6 m a cell may have.
        (
            vec![s(&area), "--footprint", "1e9,60,0"],
            vec!["--footprint", "[0.01, 1000000]"],
        ),
    ];
    for (args, needles) in cases {
        let mut a = vec!["grid"];
        a.extend_from_slice(&args);
        a.extend_from_slice(&["-o", s(&out)]);
        let o = run(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} passed");
        for n in needles {
            assert!(err.contains(n), "{args:?}: {n:?} not in {err}");
        }
        assert!(!out.exists(), "{args:?} wrote a file");
    }
}

/// Every step's planned arrival time of every UAV in a `.plan` export:
/// sums of leg length (geodesic between the waypoints) over leg speed
/// (the last `MAV_CMD_DO_CHANGE_SPEED`).
fn arrival_times(plan_file: &Path) -> Vec<f64> {
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(plan_file).unwrap()).unwrap();
    let g = Geodesic::wgs84();
    let mut t = vec![0.0];
    let mut speed = f64::NAN;
    let mut last: Option<(f64, f64)> = None;
    for it in doc["mission"]["items"].as_array().unwrap() {
        let p = &it["params"];
        match it["command"].as_u64().unwrap() {
            178 => {
                assert_eq!(p[0].as_f64(), Some(1.0), "ground speed");
                speed = p[1].as_f64().unwrap();
            }
            16 => {
                let here = (p[4].as_f64().unwrap(), p[5].as_f64().unwrap());
                if let Some(prev) = last {
                    let d: f64 = g.inverse(prev.0, prev.1, here.0, here.1);
                    t.push(t[t.len() - 1] + d / speed);
                }
                last = Some(here);
            }
            c => panic!("unexpected command {c}"),
        }
    }
    t
}

#[test]
fn the_worked_example_flies_in_step() {
    // The README's flow: map -> mission -> plan -> QGroundControl files.
    let dir = scratch_dir("example");
    let ex = root().join("examples");
    let mission = dir.join("search.toml");
    let plan = dir.join("search.plan.json");
    let out = dir.join("qgc");
    ok(run(&[
        "grid",
        s(&ex.join("search-area.geojson")),
        "--cell",
        "200",
        "--no-fly",
        s(&ex.join("search-nofly.geojson")),
        "--poc",
        s(&ex.join("search-poc.geojson")),
        "-o",
        s(&mission),
    ]));
    ok(run(&[
        "plan",
        s(&mission),
        "--budget",
        "20000",
        "--seed",
        "1",
        "-o",
        s(&plan),
    ]));
    let e: Value =
        serde_json::from_slice(&ok(run(&["eval", s(&mission), s(&plan), "--json"])).stdout)
            .unwrap();
    assert!(e["TPOC"].as_f64().unwrap() > 0.0);
    ok(run(&[
        "export",
        s(&mission),
        s(&plan),
        "--format",
        "qgc",
        "-o",
        s(&out),
        "--cruise-speed",
        "10",
    ]));
    // Every step lasts 200 m / 10 m/s = 20 s: step k is reached at 20 k s
    // by every UAV, diagonal legs flown at 14.142 m/s.
    let mut diagonal = false;
    for u in 0..3 {
        let f = out.join(format!("uav{u}.plan"));
        let doc: Value = serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
        diagonal |= doc["mission"]["items"].as_array().unwrap().iter().any(|i| {
            i["command"] == 178 && (i["params"][1].as_f64().unwrap() - 14.142_135_6).abs() < 1e-6
        });
        for (k, t) in arrival_times(&f).iter().enumerate() {
            assert!((t - 20.0 * k as f64).abs() < 0.01, "uav{u} step {k}: {t} s");
        }
    }
    assert!(diagonal, "the plan has diagonal legs");
    // With --max-speed 12 a diagonal leg (282.84 m) sets the step time:
    // 282.84 / 12 = 23.570 s for every UAV, straight legs at 8.485 m/s.
    let out2 = dir.join("qgc-max");
    ok(run(&[
        "export",
        s(&mission),
        s(&plan),
        "--format",
        "qgc",
        "-o",
        s(&out2),
        "--cruise-speed",
        "10",
        "--max-speed",
        "12",
    ]));
    let step = 200.0 * 2f64.sqrt() / 12.0;
    for u in 0..3 {
        for (k, t) in arrival_times(&out2.join(format!("uav{u}.plan")))
            .iter()
            .enumerate()
        {
            assert!((t - step * k as f64).abs() < 0.01, "uav{u} step {k}: {t} s");
        }
    }
    // The first waypoint is its cell's centre in the mission's frame: the
    // frame's corner is the area's south-west vertex (38.72 N, 9.205 W),
    // and no --origin was needed.
    let p: Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    let c0 = &p["agents"][0]["cells"][0];
    let (x, y) = (c0[0].as_f64().unwrap(), c0[1].as_f64().unwrap());
    let doc: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("uav0.plan")).unwrap()).unwrap();
    assert_eq!(
        doc["mission"]["plannedHomePosition"],
        serde_json::json!([38.72, -9.205, 0.0])
    );
    let w = doc["mission"]["items"][0]["params"].clone();
    let (lat, lon) = (w[4].as_f64().unwrap(), w[5].as_f64().unwrap());
    let north = (lat - 38.72).to_radians() * m_radius(38.72);
    let east = (lon + 9.205).to_radians() * n_radius(38.72) * 38.72f64.to_radians().cos();
    assert!((east - (x + 0.5) * 200.0).abs() < 1.0, "{east} {x}");
    assert!((north - (y + 0.5) * 200.0).abs() < 1.0, "{north} {y}");
    // render names the frame's corner on its metre axes, or counts cells.
    let svg = dir.join("search.svg");
    ok(run(&["render", s(&mission), s(&plan), "-o", s(&svg)]));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.contains("east of the grid corner 38.72000 N, 9.20500 W (m)"),
        "axis"
    );
    ok(run(&[
        "render",
        s(&mission),
        s(&plan),
        "-o",
        s(&svg),
        "--axes",
        "cells",
    ]));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("x (cells)") && text.contains("y (cells)"));
    // A WPL export of the same carries the same speed items (command 178).
    let out3 = dir.join("wpl");
    ok(run(&[
        "export",
        s(&mission),
        s(&plan),
        "--format",
        "wpl",
        "-o",
        s(&out3),
        "--cruise-speed",
        "10",
    ]));
    let wpl = std::fs::read_to_string(out3.join("uav0.waypoints")).unwrap();
    assert!(wpl.lines().any(|l| l.split('\t').nth(3) == Some("178")));
}

#[test]
fn export_needs_a_frame_or_an_origin() {
    let o = run(&[
        "export",
        s(&root().join("examples/env-a.toml")),
        s(&root().join("examples/env-a.plan.json")),
        "--format",
        "qgc",
        "-o",
        s(&scratch_dir("no-frame")),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no [geo] frame") && err.contains("--origin"),
        "{err}"
    );
}

#[test]
fn export_takes_the_rotation_from_the_frame() {
    // Rotation 90: the grid's +y points east and +x south, so the centre of
    // cell (0, 0), grid metres (100, 100), is 100 m east and 100 m south of
    // the corner: 141.42 m at azimuth 135 deg. Cell (1, 0) is (300, 100):
    // 316.23 m at azimuth 180 - atan(100 / 300) = 161.57 deg.
    let dir = scratch_dir("rotated");
    let m = write(
        &dir,
        "m.toml",
        "[grid]\nwidth = 4\nheight = 4\ncell_m = 200.0\n\
         [geo]\norigin = [69.65, 18.95]\nrotation_deg = 90.0\nhome_alt_m = 12.5\n\
         [[agent]]\nkind = \"uav\"\n",
    );
    let p = write(
        &dir,
        "p.json",
        r#"{"format": "nartplan-plan", "version": 1,
            "agents": [{"name": "uav0", "kind": "uav", "cells": [[0, 0], [1, 0]]}]}"#,
    );
    let g = Geodesic::wgs84();
    let check = |out: &Path, lat0: f64, lon0: f64, home_alt: f64| {
        let doc: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("uav0.plan")).unwrap()).unwrap();
        assert_eq!(
            doc["mission"]["plannedHomePosition"],
            serde_json::json!([lat0, lon0, home_alt])
        );
        let items = doc["mission"]["items"].as_array().unwrap();
        for (k, (dist, azi)) in [
            (100f64.hypot(100.0), 135.0),
            (
                300f64.hypot(100.0),
                180.0 - (100f64 / 300.0).atan().to_degrees(),
            ),
        ]
        .iter()
        .enumerate()
        {
            let w = &items[k]["params"];
            let (s12, azi1, _azi2, _a12): (f64, f64, f64, f64) =
                g.inverse(lat0, lon0, w[4].as_f64().unwrap(), w[5].as_f64().unwrap());
            assert!((s12 - dist).abs() < 0.01, "{k}: {s12} m");
            assert!((azi1 - azi).abs() < 1e-4, "{k}: {azi1} deg");
        }
    };
    let out = dir.join("frame");
    ok(run(&[
        "export",
        s(&m),
        s(&p),
        "--format",
        "qgc",
        "-o",
        s(&out),
    ]));
    check(&out, 69.65, 18.95, 12.5);
    // --origin overrides the corner and home, the rotation stays the mission's.
    let out = dir.join("origin");
    ok(run(&[
        "export",
        s(&m),
        s(&p),
        "--format",
        "qgc",
        "-o",
        s(&out),
        "--origin",
        "45.5,-73.5,30",
    ]));
    check(&out, 45.5, -73.5, 30.0);
}

#[derive(Parser, Debug)]
struct Link {
    #[command(flatten)]
    a: nartplan_cli::cmd::link::LinkArgs,
}

#[derive(Parser, Debug)]
struct Replan {
    #[command(flatten)]
    a: nartplan_cli::cmd::replan::ReplanArgs,
}

#[test]
fn repeatable_options_take_several_values() {
    let one = |args: &[&str]| -> Value {
        let mut a = vec!["link", "--radio", "802.11g"];
        a.extend_from_slice(args);
        a.push("--json");
        serde_json::from_slice(&ok(run(&a)).stdout).unwrap()
    };
    let a = one(&["--distance", "10", "20"]);
    let b = one(&["--distance", "10", "--distance", "20"]);
    assert_eq!(a, b);
    let d: Vec<f64> = a["links"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["distance_m"].as_f64().unwrap())
        .collect();
    assert_eq!(d, vec![10.0, 20.0]);
    let l = Link::try_parse_from([
        "t",
        "--radio",
        "x",
        "--distance",
        "1",
        "2",
        "--distance",
        "3",
    ])
    .unwrap();
    assert_eq!(l.a.distances, vec![1.0, 2.0, 3.0]);
    let r = Replan::try_parse_from([
        "t", "m.toml", "p.json", "--at", "3", "--lost", "0", "2", "--lost", "1",
    ])
    .unwrap();
    assert_eq!(r.a.lost, vec![0, 2, 1]);
}

#[test]
fn the_total_is_written_as_given() {
    // `--total 0.8` is an f32; written as its shortest decimal, not as the
    // f64 of the f32 (0.800000011920929).
    let dir = scratch_dir("total");
    let area = polygon_file(&dir, "a.geojson", &[&rect(0.0, 0.0, 0.0179, 0.0179)]);
    let (out, t) = grid(&[s(&area), "--cell", "200", "--total", "0.8"], &dir);
    assert_eq!(t["poc"]["kind"].as_str(), Some("uniform"));
    let text = std::fs::read_to_string(out).unwrap();
    assert!(text.contains("\ntotal = 0.8\n"), "{text}");
}

/// Runs `nartplan args` expecting a failure (an exit code, no panic) and
/// returns its standard error.
#[track_caller]
fn fails(args: &[&str]) -> String {
    let o = run(args);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!o.status.success(), "{args:?} succeeded");
    // An exit code (1, or clap's 2 for a bad option value), not a signal.
    assert!(o.status.code().is_some(), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    err
}

/// A GeoJSON FeatureCollection of one Polygon feature per ring.
fn features_file(dir: &Path, name: &str, rings: &[Vec<(f64, f64)>]) -> PathBuf {
    let feats: Vec<String> = rings
        .iter()
        .map(|r| {
            let pts: Vec<String> = r.iter().map(|(x, y)| format!("[{x}, {y}]")).collect();
            format!(
                r#"{{"type": "Feature", "properties": {{}}, "geometry": {{"type": "Polygon", "coordinates": [[{}]]}}}}"#,
                pts.join(", ")
            )
        })
        .collect();
    feature_collection(dir, name, &feats)
}

/// A closed ring of `n` vertices (`n + 1` positions) on a circle of
/// `r_deg` degrees around `(lon, lat)`.
fn circle_ring(lon: f64, lat: f64, r_deg: f64, n: usize) -> Vec<(f64, f64)> {
    let mut v: Vec<(f64, f64)> = (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            (lon + r_deg * a.cos(), lat + r_deg * a.sin())
        })
        .collect();
    v.push(v[0]);
    v
}

/// Audit #10: a home altitude outside export's -500..9,000 m is refused by
/// `grid --home-alt` and, from a mission's `[geo] home_alt_m`, by `export`.
#[test]
fn home_altitudes_outside_exports_limits_are_refused() {
    let dir = scratch_dir("home-alt");
    let area = polygon_file(&dir, "a.geojson", &[&rect(0.0, 0.0, 0.0179, 0.0179)]);
    for alt in ["9000", "-500"] {
        let (_, t) = grid(&[s(&area), "--cell", "200", "--home-alt", alt], &dir);
        assert_eq!(
            t["geo"]["home_alt_m"].as_float(),
            Some(alt.parse::<f64>().unwrap())
        );
    }
    let out = dir.join("never.toml");
    for alt in ["9000.5", "-500.5", "99999", "1e300"] {
        let e = fails(&[
            "grid",
            s(&area),
            "--cell",
            "200",
            &format!("--home-alt={alt}"),
            "-o",
            s(&out),
        ]);
        assert!(
            e.contains("--home-alt")
                && e.contains(&format!("home altitude {alt} m is outside -500..9000 m")),
            "{alt}: {e}"
        );
        assert!(!out.exists());
    }

    let mission = |name: &str, home: f64| {
        write(
            &dir,
            name,
            &format!(
                "[grid]\nwidth = 4\nheight = 4\ncell_m = 200.0\n\
                 [geo]\norigin = [38.7, -9.1]\nhome_alt_m = {home:?}\n\
                 [[agent]]\nkind = \"uav\"\n"
            ),
        )
    };
    let p = write(
        &dir,
        "p.json",
        r#"{"format": "nartplan-plan", "version": 1,
            "agents": [{"name": "uav0", "kind": "uav", "cells": [[0, 0], [1, 0]]}]}"#,
    );
    for home in [99999.0, 9000.5, -500.5] {
        let m = mission("high.toml", home);
        let to = dir.join("high");
        let e = fails(&["export", s(&m), s(&p), "--format", "wpl", "-o", s(&to)]);
        assert!(
            e.contains("high.toml")
                && e.contains("[geo] home_alt_m")
                && e.contains(&format!("home altitude {home} m is outside -500..9000 m")),
            "{home}: {e}"
        );
        assert!(!to.exists(), "{home}: the output directory was made");
        // --origin gives the home altitude: the frame's is not used.
        let to = dir.join("origin");
        ok(run(&[
            "export",
            s(&m),
            s(&p),
            "--format",
            "wpl",
            "--origin",
            "38.7,-9.1,100",
            "-o",
            s(&to),
        ]));
    }
    // At the limit: the home item (line 2) is at 9000 m above mean sea level.
    let m = mission("top.toml", 9000.0);
    let to = dir.join("top");
    ok(run(&[
        "export",
        s(&m),
        s(&p),
        "--format",
        "wpl",
        "-o",
        s(&to),
    ]));
    let wpl = std::fs::read_to_string(to.join("uav0.waypoints")).unwrap();
    let home = wpl.lines().nth(1).unwrap();
    assert_eq!(home.split('\t').nth(10), Some("9000.000"), "{home}");
}

/// Audit #7: `grid` refuses an area whose grid `export` would refuse as
/// too near a pole: the rule `|LAT| + D / 110574 m <= 89.5` at the grid's
/// corner, `D` the corner's distance to the farthest grid corner.
#[test]
fn grid_refuses_a_grid_too_near_a_pole_for_export() {
    let dir = scratch_dir("pole");
    // 1.5 degrees of longitude by 0.02 of latitude. At 89.40..89.47 N the
    // south edge spans N cos(lat) sin(1.5 deg) = 1550..1754 m east
    // (N = 6399594 m near the pole: 2 cells of 1000 m) and the box
    // 0.02 deg x 6399594 m x pi / 180 = 2234 m north, plus a bulge of the
    // parallel of about 20 m (3 cells): 2 x 3 cells, so
    // D = 1000 sqrt(2^2 + 3^2) m and |LAT| <= 89.5 - D / 110574 = 89.46739.
    let bound = 89.5 - 1000.0 * 13f64.sqrt() / 110_574.0;
    let shown = format!("{:.4}", (bound * 1e4).floor() / 1e4);
    assert_eq!(shown, "89.4673");
    // The corner at 89.47 N: below 89.5, but past the bound.
    let near = polygon_file(&dir, "near.geojson", &[&rect(0.0, 89.47, 1.5, 89.49)]);
    let out = dir.join("near.toml");
    let e = fails(&["grid", s(&near), "--cell", "1000", "-o", s(&out)]);
    assert!(
        e.contains("near.geojson")
            && e.contains("too near a pole")
            && e.contains(&format!("|LAT| must be at most {shown} degrees")),
        "{e}"
    );
    assert!(!out.exists());
    // The corner at 89.40 N: within the bound; `export` flies the plan.
    let ok_area = polygon_file(&dir, "ok.geojson", &[&rect(0.0, 89.40, 1.5, 89.42)]);
    let (m, t) = grid(&[s(&ok_area), "--cell", "1000", "--uavs", "1"], &dir);
    assert_eq!(size(&t), (2, 3));
    let plan = dir.join("p.json");
    ok(run(&[
        "plan",
        s(&m),
        "--budget",
        "50",
        "--chains",
        "1",
        "-q",
        "-o",
        s(&plan),
    ]));
    ok(run(&[
        "export",
        s(&m),
        s(&plan),
        "--format",
        "wpl",
        "-o",
        s(&dir.join("wpl")),
    ]));
}

/// Audit #6: a `--poc` file of more point features than a mission's POC
/// may hold (one Gaussian per cell of the core's capacity) is refused,
/// naming the file, the count and the limit; at the limit the mission is
/// written and loads as every other command loads it.
#[test]
fn too_many_poc_points_are_refused() {
    let dir = scratch_dir("poc-many");
    let area = polygon_file(&dir, "a.geojson", &[&rect(0.0, 0.0, 0.0179, 0.0179)]);
    let fine = r#""weight": 1, "sigma_m": 300"#;
    let points = |name: &str, n: usize| poc_points(&dir, name, &vec![fine; n]);
    let limit = nartplan_core::MAX_CELLS;
    let over = points("over.geojson", limit + 1);
    let out = dir.join("never.toml");
    let e = fails(&[
        "grid",
        s(&area),
        "--cell",
        "200",
        "--poc",
        s(&over),
        "-o",
        s(&out),
    ]);
    assert!(
        e.contains("over.geojson")
            && e.contains(&format!("{} point features", limit + 1))
            && e.contains(&format!("more than the {limit}")),
        "{e}"
    );
    assert!(!out.exists());
    let full = points("full.geojson", limit);
    let (m, t) = grid(&[s(&area), "--cell", "200", "--poc", s(&full)], &dir);
    assert_eq!(t["poc"]["components"].as_array().map(Vec::len), Some(limit));
    nartplan_cli::mission_file::load_mission(&m).unwrap();
}

/// Audit #4: a map file of more than 20,000 polygon vertices (the closing
/// repeat of a ring's first position not counted) is refused at once,
/// naming the file, the count and the cap, whether it is the area, a
/// `--no-fly` file or a QGroundControl plan.
#[test]
fn map_files_over_the_vertex_cap_are_refused() {
    let dir = scratch_dir("vertices");
    let cap = 20_000;
    let out = dir.join("never.toml");
    let big = features_file(
        &dir,
        "big.geojson",
        &[circle_ring(0.01, 0.01, 0.009, cap + 1)],
    );
    let small = polygon_file(&dir, "small.geojson", &[&rect(0.0, 0.0, 0.0179, 0.0179)]);
    let needles = |e: &str, file: &str, n: usize| {
        assert!(
            e.contains(file)
                && e.contains(&format!("{n} polygon vertices"))
                && e.contains(&format!("more than the {cap}"))
                && e.contains("simplify the outline"),
            "{e}"
        );
    };
    let t0 = std::time::Instant::now();
    let e = fails(&["grid", s(&big), "--cell", "200", "-o", s(&out)]);
    needles(&e, "big.geojson", cap + 1);
    let e = fails(&[
        "grid",
        s(&small),
        "--cell",
        "200",
        "--no-fly",
        s(&big),
        "-o",
        s(&out),
    ]);
    needles(&e, "big.geojson", cap + 1);
    // A QGroundControl survey polygon: [lat, lon] pairs, no closing repeat.
    let ring: Vec<String> = circle_ring(0.01, 0.01, 0.009, cap + 1)[..cap + 1]
        .iter()
        .map(|(lon, lat)| format!("[{lat}, {lon}]"))
        .collect();
    let plan = write(
        &dir,
        "big.plan",
        &format!(
            r#"{{"fileType": "Plan", "version": 1, "mission": {{"items": [
                {{"type": "ComplexItem", "complexItemType": "survey", "polygon": [{}]}}]}},
                "geoFence": {{"circles": [], "polygons": []}}}}"#,
            ring.join(", ")
        ),
    );
    let e = fails(&["grid", s(&plan), "--cell", "200", "-o", s(&out)]);
    needles(&e, "big.plan", cap + 1);
    // Refused before any polygon is checked: the check of one 20,001-vertex
    // polygon alone takes seconds.
    assert!(t0.elapsed().as_secs() < 20, "{:?}", t0.elapsed());
    assert!(!out.exists());
    // The cap is for the whole file: 5000 polygons of 4 vertices (an area
    // square and 4999 small squares inside it) are exactly 20,000 and pass;
    // one square more is 20,004.
    let square = |lon: f64, lat: f64, d: f64| rect(lon, lat, lon + d, lat + d);
    let mut rings = vec![square(0.0, 0.0, 0.0179)];
    rings.extend((0..4999).map(|i| {
        square(
            0.001 + 0.0002 * (i % 70) as f64,
            0.001 + 0.0002 * (i / 70) as f64,
            0.0001,
        )
    }));
    let at_cap = features_file(&dir, "at-cap.geojson", &rings);
    grid(&[s(&at_cap), "--cell", "200"], &dir);
    rings.push(square(0.0155, 0.0155, 0.0001));
    let over = features_file(&dir, "over.geojson", &rings);
    let e = fails(&["grid", s(&over), "--cell", "200", "-o", s(&out)]);
    needles(&e, "over.geojson", cap + 4);
}

/// Audit #11: the capacity error gives a cell side that fits, at most
/// 0.1 % (plus the 0.1 m it is rounded up by) above the smallest that
/// does (README, "From a map to the aircraft"), and not always the
/// smallest itself.
#[test]
fn the_capacity_error_gives_a_side_that_fits() {
    let dir = scratch_dir("capacity");
    let area = root().join("examples/search-area.geojson");
    let out = dir.join("never.toml");
    let e = fails(&["grid", s(&area), "--cell", "1", "-o", s(&out)]);
    let side: f64 = e
        .split("use a cell side of at least ")
        .nth(1)
        .and_then(|r| r.split(" m").next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no side in {e}"));
    grid(&[s(&area), "--cell", &side.to_string()], &dir);
    // The smallest side s* that fits is at least (side - 0.1) / 1.001: a
    // side below that does not fit.
    let below = (side - 0.1) / 1.001 - 0.01;
    let e = fails(&[
        "grid",
        s(&area),
        "--cell",
        &below.to_string(),
        "-o",
        s(&out),
    ]);
    assert!(e.contains("capacity of 4096 cells"), "{e}");
    // Here a side 0.1 m smaller fits too (README's example).
    assert_eq!(side, 41.7);
    grid(&[s(&area), "--cell", "41.6"], &dir);
}

/// The cell side is named as the user wrote it, not as the f32 the mission
/// holds (0.01 is 0.009999999776482582 in f32, 20.1 is 20.100000381469727).
/// By hand: the triangle (0, 0), (0.0001, 0), (0, 0.0001) degrees at the
/// equator spans a sin(0.0001 deg) = 11.132 m east and a (1 - e^2) 0.0001 deg
/// = 11.057 m north. In 1 cm cells that is ceil(1113.2) x ceil(1105.7) =
/// 1114 x 1106 = 1232084 cells; 64 x 64 cells fit from 11.132 / 64 = 0.174 m,
/// which the search (from sqrt(11.132 * 11.057 / 4096) = 0.1734 m, 0.1 % a
/// step) passes at 0.1741 m, rounded up to 0.2 m. One 20.1 m cell has its
/// centre at (10.05, 10.05) m, beyond the hypotenuse (10.05 / 11.132 +
/// 10.05 / 11.057 = 1.81 > 1).
#[test]
fn the_cell_side_is_named_as_given() {
    let dir = scratch_dir("cell-given");
    let tri = polygon_file(
        &dir,
        "tri.geojson",
        &[&[(0.0, 0.0), (0.0001, 0.0), (0.0, 0.0001), (0.0, 0.0)]],
    );
    let out = dir.join("never.toml");
    let e = fails(&["grid", s(&tri), "--cell", "0.01", "-o", s(&out)]);
    assert_eq!(
        e.trim_end(),
        format!(
            "error: {}: the area's bounding box is 11 m x 11 m: cells of 0.01 m make a \
             1114 x 1106 grid of 1232084 cells, more than the capacity of 4096 cells \
             (use a cell side of at least 0.2 m)",
            tri.display()
        )
    );
    let e = fails(&["grid", s(&tri), "--cell", "20.1", "-o", s(&out)]);
    assert_eq!(
        e.trim_end(),
        format!(
            "error: {}: no cell centre of the 1 x 1 grid of 20.1 m cells lies in the area: \
             the mission would have no valid cell",
            tri.display()
        )
    );
    assert!(!out.exists());
    // The mission file's first line names the side as given too: 5.1 m, not
    // its f32 5.099999904632568 (the [grid] table holds the f32, 5.1).
    let made = dir.join("made.toml");
    ok(run(&["grid", s(&tri), "--cell", "5.1", "-o", s(&made)]));
    let text = std::fs::read_to_string(&made).unwrap();
    let first = text.lines().next().unwrap();
    assert!(first.contains(" cells of 5.1 m, "), "{first}");
}

/// Audit #15: a value far out of range is shown as given, in scientific
/// notation when huge or tiny, never as hundreds of digits or as its f32 (0).
#[test]
fn huge_and_tiny_values_are_shown_readably() {
    let dir = scratch_dir("huge");
    let area = polygon_file(&dir, "a.geojson", &[&rect(0.0, 0.0, 0.0179, 0.0179)]);
    let out = dir.join("never.toml");
    let short = |e: &str| assert!(e.len() < 400, "{} bytes: {e}", e.len());
    let e = fails(&["grid", s(&area), "--cell", "1e-300", "-o", s(&out)]);
    assert!(e.contains("1e-300") && e.contains("[0.01, 1000000]"), "{e}");
    assert!(!e.contains(" 0 m"), "{e}");
    // A footprint whose side is far below the core's 0.01 m.
    let e = fails(&["grid", s(&area), "--footprint", "1e-10,60,0", "-o", s(&out)]);
    assert!(e.contains("e-10 m of --footprint"), "{e}");
    let e = fails(&["grid", s(&area), "--cell", "200", "--rotation", "1e300"]);
    assert!(e.contains("--rotation 1e300 must be in -360..360"), "{e}");
    short(&e);
    let far = polygon_file(
        &dir,
        "far.geojson",
        &[&[(0.0, 0.0), (1e300, 0.0), (0.0, 1.0), (0.0, 0.0)]],
    );
    let e = fails(&["grid", s(&far), "--cell", "200", "-o", s(&out)]);
    assert!(e.contains("longitude 1e300 is outside -180..180"), "{e}");
    short(&e);
    let e = fails(&[
        "export",
        s(&root().join("examples/env-a.toml")),
        s(&root().join("examples/env-a.plan.json")),
        "--origin",
        "38.7,-9.1",
        "--base-alt",
        "1e300",
        "--format",
        "wpl",
        "-o",
        s(&dir.join("x")),
    ]);
    assert!(e.contains("--base-alt 1e300 m is outside"), "{e}");
    short(&e);
    assert!(!out.exists());
}
