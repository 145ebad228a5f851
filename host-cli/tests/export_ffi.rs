//! `nartplan export` and the C library's `nart_path_waypoints_wgs84` give the
//! same coordinates for the same mission and plan: environment A with a
//! `[geo]` frame is exported by the CLI (QGroundControl `.plan` files), and
//! the same mission and plan, packed by the CLI into messages, are loaded
//! into a C planner (through the library's Rust face) whose WGS84 waypoints
//! must agree within 1e-9 degrees (and in altitude).

use std::mem::MaybeUninit;
use std::path::{Path, PathBuf};

use assert_cmd::Command;
use nartplan as ffi;
use serde_json::Value;

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples")
}

fn nartplan(args: &[&std::ffi::OsStr]) {
    Command::cargo_bin("nartplan")
        .unwrap()
        .args(args)
        .assert()
        .success();
}

#[test]
fn export_and_the_c_waypoints_agree() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mission = d.join("geo.toml");
    let base = std::fs::read_to_string(examples().join("env-a.toml")).unwrap();
    std::fs::write(
        &mission,
        format!(
            "{base}\n[geo]\norigin = [69.6492, 18.9553]\nrotation_deg = -20.0\nhome_alt_m = 12.0\n"
        ),
    )
    .unwrap();
    let plan = examples().join("env-a.plan.json");
    let (m_bin, p_bin, out) = (d.join("m.bin"), d.join("p.bin"), d.join("out"));
    let os = |s: &str| std::ffi::OsStr::new(s).to_owned();
    nartplan(&[
        &os("pack"),
        mission.as_os_str(),
        &os("-o"),
        m_bin.as_os_str(),
    ]);
    nartplan(&[
        &os("pack"),
        plan.as_os_str(),
        &os("--mission"),
        mission.as_os_str(),
        &os("-o"),
        p_bin.as_os_str(),
    ]);
    nartplan(&[
        &os("export"),
        mission.as_os_str(),
        plan.as_os_str(),
        &os("--format"),
        &os("qgc"),
        &os("--base-alt"),
        &os("30"),
        &os("-o"),
        out.as_os_str(),
    ]);
    let m_msg = std::fs::read(&m_bin).unwrap();
    let p_msg = std::fs::read(&p_bin).unwrap();

    // SAFETY: the planner lives in `mem` for the whole block; every pointer
    // passed is valid for what the C functions document.
    unsafe {
        let size = ffi::nart_planner_size();
        let align = ffi::nart_planner_align();
        let mut buf = vec![0u8; size + align];
        let off = buf.as_ptr().align_offset(align);
        let mem = buf.as_mut_ptr().add(off).cast();
        let mut cfg = MaybeUninit::<ffi::nart_mission_config>::uninit();
        assert_eq!(
            ffi::nart_mission_config_default(cfg.as_mut_ptr()),
            ffi::NART_OK
        );
        let cfg = cfg.assume_init();
        let mut p = std::ptr::null_mut();
        assert_eq!(
            ffi::nart_planner_init(mem, size, &cfg, &mut p),
            ffi::NART_OK
        );
        assert_eq!(
            ffi::nart_planner_load_mission(p, m_msg.as_ptr(), m_msg.len()),
            ffi::NART_OK
        );
        assert_eq!(
            ffi::nart_planner_load_plan(p, p_msg.as_ptr(), p_msg.len()),
            ffi::NART_OK
        );
        let mut uavs = 0usize;
        assert_eq!(ffi::nart_planner_uav_count(p, &mut uavs), ffi::NART_OK);
        assert_eq!(uavs, 3);
        let mut compared = 0;
        for u in 0..uavs {
            let mut w = vec![ffi::nart_waypoint_wgs84::default(); ffi::NART_MAX_STEPS];
            let mut n = 0usize;
            assert_eq!(
                ffi::nart_path_waypoints_wgs84(p, u, 30.0, w.as_mut_ptr(), w.len(), &mut n),
                ffi::NART_OK
            );
            w.truncate(n);
            let doc: Value = serde_json::from_str(
                &std::fs::read_to_string(out.join(format!("uav{u}.plan"))).unwrap(),
            )
            .unwrap();
            let items = doc["mission"]["items"].as_array().unwrap();
            assert_eq!(items.len(), w.len(), "uav{u}");
            for (k, (it, c)) in items.iter().zip(&w).enumerate() {
                let params = it["params"].as_array().unwrap();
                let (lat, lon, alt) = (
                    params[4].as_f64().unwrap(),
                    params[5].as_f64().unwrap(),
                    params[6].as_f64().unwrap(),
                );
                assert!(
                    (lat - c.lat_deg).abs() <= 1e-9 && (lon - c.lon_deg).abs() <= 1e-9,
                    "uav{u} item {k}: export ({lat}, {lon}), C ({}, {})",
                    c.lat_deg,
                    c.lon_deg
                );
                assert_eq!(alt, c.alt_m, "uav{u} item {k}");
                compared += 1;
            }
        }
        assert!(compared > 100);
        assert_eq!(ffi::nart_planner_deinit(p), ffi::NART_OK);
    }
}
