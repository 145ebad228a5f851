//! The geographic frame through the C ABI: environment A placed on Earth,
//! its WGS84 waypoints against geographiclib's direct geodesic (within
//! 0.1 m), its MAVLink mission items against the rounding rule, the frame
//! through a mission message, and every status of the four functions.

use core::ffi::{c_char, c_void};
use core::mem::MaybeUninit;
use geographiclib_rs::{DirectGeodesic, Geodesic, InverseGeodesic};
use nartplan::*;

/// Where environment A is put: Lisbon, rotated 30 degrees, home at 95.5 m.
const LAT: f64 = 38.7369;
const LON: f64 = -9.1427;
const ROT: f64 = 30.0;
const HOME: f64 = 95.5;
const BASE_ALT: f64 = 30.0;

/// Environment A (16 x 16 cells of 200 m, 3 UAVs, MUG) in caller memory
/// `buf`, configured (not built).
unsafe fn env_a(buf: &mut Vec<u8>) -> (*mut nart_planner, nart_mission_config) {
    unsafe {
        let size = nart_planner_size();
        let align = nart_planner_align();
        *buf = vec![0u8; size + align];
        let off = buf.as_ptr().align_offset(align);
        let mem = buf.as_mut_ptr().add(off) as *mut c_void;
        let mut cfg = MaybeUninit::<nart_mission_config>::uninit();
        assert_eq!(nart_mission_config_default(cfg.as_mut_ptr()), NART_OK);
        let mut cfg = cfg.assume_init();
        cfg.width = 16;
        cfg.height = 16;
        cfg.cell_m = 200.0;
        cfg.cooperation.use_case = NART_USE_CASE_MUG;
        let mut p: *mut nart_planner = core::ptr::null_mut();
        assert_eq!(nart_planner_init(mem, size, &cfg, &mut p), NART_OK);
        for _ in 0..3 {
            assert_eq!(nart_planner_add_uav(p), NART_OK);
        }
        (p, cfg)
    }
}

/// Plans with a small budget (the paths' content does not matter here).
unsafe fn plan(p: *mut nart_planner) {
    unsafe {
        let mut run = MaybeUninit::<nart_plan_config>::uninit();
        assert_eq!(nart_plan_config_default(run.as_mut_ptr()), NART_OK);
        let mut run = run.assume_init();
        run.seed = 7;
        run.chains = 1;
        run.budget = 2000;
        let s = nart_plan(p, &run, None, core::ptr::null_mut());
        assert!(s == NART_OK || s == NART_BUDGET_REACHED, "nart_plan: {s}");
    }
}

unsafe fn last_error(p: *const nart_planner) -> String {
    let mut buf = [0 as c_char; NART_ERROR_CAPACITY];
    unsafe {
        assert_eq!(
            nart_planner_last_error(p, buf.as_mut_ptr(), buf.len()),
            NART_OK
        );
        std::ffi::CStr::from_ptr(buf.as_ptr())
            .to_string_lossy()
            .into_owned()
    }
}

unsafe fn cells(p: *const nart_planner, uav: usize) -> Vec<u16> {
    unsafe {
        let mut n = 0usize;
        let mut v = vec![0u16; NART_MAX_STEPS];
        assert_eq!(
            nart_path_cells(p, uav, v.as_mut_ptr(), v.len(), &mut n),
            NART_OK
        );
        v.truncate(n);
        v
    }
}

unsafe fn wgs84(p: *const nart_planner, uav: usize) -> Vec<nart_waypoint_wgs84> {
    unsafe {
        let mut n = 0usize;
        let mut v = vec![nart_waypoint_wgs84::default(); NART_MAX_STEPS];
        assert_eq!(
            nart_path_waypoints_wgs84(p, uav, BASE_ALT, v.as_mut_ptr(), v.len(), &mut n),
            NART_OK
        );
        v.truncate(n);
        v
    }
}

unsafe fn items(p: *const nart_planner, uav: usize) -> Vec<nart_mission_item_int> {
    unsafe {
        let mut n = 0usize;
        let mut v = vec![nart_mission_item_int::default(); NART_MAX_STEPS];
        assert_eq!(
            nart_path_mission_items(p, uav, BASE_ALT, v.as_mut_ptr(), v.len(), &mut n),
            NART_OK
        );
        v.truncate(n);
        v
    }
}

/// Where geographiclib puts the centre of cell `c` of a 16-wide grid of
/// 200 m cells: the direct geodesic from the origin, azimuth and distance
/// of the cell centre's east / north (the grid rotated by `ROT` clockwise).
fn geodesic_centre(g: &Geodesic, c: u16) -> (f64, f64) {
    let (cx, cy) = ((c % 16) as f64, (c / 16) as f64);
    let (x, y) = ((cx + 0.5) * 200.0, (cy + 0.5) * 200.0);
    let r = ROT.to_radians();
    let (e, n) = (x * r.cos() + y * r.sin(), -x * r.sin() + y * r.cos());
    let azi = e.atan2(n).to_degrees();
    g.direct(LAT, LON, azi, e.hypot(n))
}

#[test]
fn waypoints_follow_the_direct_geodesic_and_items_the_rounding_rule() {
    let g = Geodesic::wgs84();
    let mut buf = Vec::new();
    unsafe {
        let (p, cfg) = env_a(&mut buf);
        assert_eq!(nart_planner_set_geo_frame(p, LAT, LON, ROT, HOME), NART_OK);
        assert_eq!(nart_planner_build(p), NART_OK);
        let mut f = nart_geo_frame::default();
        assert_eq!(nart_planner_geo_frame(p, &mut f), NART_OK);
        assert_eq!(
            (
                f.origin_lat_deg,
                f.origin_lon_deg,
                f.rotation_deg,
                f.home_alt_m
            ),
            (LAT, LON, ROT, HOME)
        );
        plan(p);
        let mut worst = 0.0f64;
        for u in 0..3 {
            let path = cells(p, u);
            let wps = wgs84(p, u);
            let its = items(p, u);
            assert_eq!((wps.len(), its.len()), (path.len(), path.len()));
            // UAV u flies at dz (u + 1) above the base altitude (SPEC 3).
            let alt = BASE_ALT + f64::from(cfg.altitude_step_m) * (u as f64 + 1.0);
            for (i, ((&c, w), it)) in path.iter().zip(&wps).zip(&its).enumerate() {
                let (lat, lon) = geodesic_centre(&g, c);
                let d: f64 = g.inverse(lat, lon, w.lat_deg, w.lon_deg);
                worst = worst.max(d);
                assert!(
                    d < 0.1,
                    "uav {u} step {i} cell {c}: {d} m from the geodesic"
                );
                assert_eq!(w.alt_m, alt);
                // MISSION_ITEM_INT: degrees * 1e7 rounded half away from zero
                // (std's f64::round), the altitude as float.
                assert_eq!(it.x, (w.lat_deg * 1e7).round() as i32);
                assert_eq!(it.y, (w.lon_deg * 1e7).round() as i32);
                assert!((f64::from(it.x) - w.lat_deg * 1e7).abs() <= 0.5);
                assert!((f64::from(it.y) - w.lon_deg * 1e7).abs() <= 0.5);
                assert_eq!(it.z, alt as f32);
                assert_eq!(usize::from(it.seq), i);
                assert_eq!(it.command, 16, "MAV_CMD_NAV_WAYPOINT");
                assert_eq!(it.frame, 6, "MAV_FRAME_GLOBAL_RELATIVE_ALT_INT");
                assert_eq!(it.current, u8::from(i == 0));
                assert_eq!((it.autocontinue, it.mission_type), (1, 0));
                assert_eq!((it.target_system, it.target_component), (0, 0));
                assert_eq!((it.param1, it.param2, it.param3), (0.0, 0.0, 0.0));
                assert!(it.param4.is_nan());
            }
        }
        println!("largest distance to geographiclib's direct geodesic: {worst:.2e} m");
        assert_eq!(nart_planner_deinit(p), NART_OK);
    }
}

#[test]
fn the_frame_travels_in_the_mission_message() {
    let (mut ba, mut bb) = (Vec::new(), Vec::new());
    unsafe {
        let (a, _) = env_a(&mut ba);
        let (b, _) = env_a(&mut bb);
        // Values with long binary expansions: they must come back bit for bit.
        let (lat, lon, rot, home) = (
            -33.868_820_123_456_7,
            151.209_295_1,
            -12.345_678_9,
            0.1 + 0.2,
        );
        assert_eq!(nart_planner_set_geo_frame(a, lat, lon, rot, home), NART_OK);
        assert_eq!(nart_planner_build(a), NART_OK);
        assert_eq!(nart_planner_build(b), NART_OK);
        let mut f = nart_geo_frame::default();
        assert_eq!(nart_planner_geo_frame(b, &mut f), NART_NOT_FOUND);
        let mut msg = vec![0u8; NART_MISSION_MAX_BYTES];
        let mut len = 0usize;
        for compact in [0, 1] {
            assert_eq!(
                nart_planner_encode_mission(a, compact, msg.as_mut_ptr(), msg.len(), &mut len),
                NART_OK
            );
            assert_eq!(nart_planner_load_mission(b, msg.as_ptr(), len), NART_OK);
            let mut f = nart_geo_frame::default();
            assert_eq!(nart_planner_geo_frame(b, &mut f), NART_OK);
            assert_eq!(
                [
                    f.origin_lat_deg.to_bits(),
                    f.origin_lon_deg.to_bits(),
                    f.rotation_deg.to_bits(),
                    f.home_alt_m.to_bits()
                ],
                [lat.to_bits(), lon.to_bits(), rot.to_bits(), home.to_bits()]
            );
        }
        // Plans made on either give the same waypoints (same mission, same seed).
        plan(a);
        plan(b);
        for u in 0..3 {
            assert_eq!(cells(a, u), cells(b, u));
            assert_eq!(wgs84(a, u), wgs84(b, u));
        }
        assert_eq!(nart_planner_deinit(a), NART_OK);
        assert_eq!(nart_planner_deinit(b), NART_OK);
    }
}

#[test]
fn statuses() {
    let mut buf = Vec::new();
    unsafe {
        let (p, _) = env_a(&mut buf);
        let null = core::ptr::null_mut::<nart_planner>();
        let mut f = nart_geo_frame::default();
        let mut n = 99usize;
        let mut w = [nart_waypoint_wgs84::default(); 2];
        // NULL planner, NULL out.
        assert_eq!(
            nart_planner_set_geo_frame(null, LAT, LON, 0.0, 0.0),
            NART_NULL_POINTER
        );
        assert_eq!(nart_planner_clear_geo_frame(null), NART_NULL_POINTER);
        assert_eq!(nart_planner_geo_frame(null, &mut f), NART_NULL_POINTER);
        assert_eq!(
            nart_planner_geo_frame(p, core::ptr::null_mut()),
            NART_NULL_POINTER
        );
        // Out-of-range frames are refused, named, and leave the frame as it was.
        for (lat, lon, rot, home, word) in [
            (89.75, 0.0, 0.0, 0.0, "latitude"),
            (f64::NAN, 0.0, 0.0, 0.0, "latitude"),
            (0.0, 180.5, 0.0, 0.0, "longitude"),
            (0.0, 0.0, f64::INFINITY, 0.0, "rotation"),
            (0.0, 0.0, 0.0, 1e6, "home altitude"),
        ] {
            assert_eq!(
                nart_planner_set_geo_frame(p, lat, lon, rot, home),
                NART_OUT_OF_RANGE
            );
            let e = last_error(p);
            assert!(e.contains(word), "{e}");
        }
        // Not built yet.
        assert_eq!(nart_planner_geo_frame(p, &mut f), NART_WRONG_STATE);
        // Built without a frame: none to read, no WGS84 waypoints.
        assert_eq!(nart_planner_build(p), NART_OK);
        assert_eq!(nart_planner_geo_frame(p, &mut f), NART_NOT_FOUND);
        assert_eq!(
            nart_path_waypoints_wgs84(p, 0, 0.0, w.as_mut_ptr(), 2, &mut n),
            NART_WRONG_STATE,
            "no plan yet"
        );
        plan(p);
        assert_eq!(
            nart_path_waypoints_wgs84(p, 0, 0.0, w.as_mut_ptr(), 2, &mut n),
            NART_NOT_FOUND
        );
        let mut it = [nart_mission_item_int::default(); 2];
        assert_eq!(
            nart_path_mission_items(p, 0, 0.0, it.as_mut_ptr(), 2, &mut n),
            NART_NOT_FOUND
        );
        // With a frame (a setter: build and plan again).
        assert_eq!(nart_planner_set_geo_frame(p, LAT, LON, ROT, HOME), NART_OK);
        assert_eq!(
            nart_path_waypoints_wgs84(p, 0, 0.0, w.as_mut_ptr(), 2, &mut n),
            NART_WRONG_STATE
        );
        assert_eq!(nart_planner_build(p), NART_OK);
        plan(p);
        let len = cells(p, 0).len();
        assert!(len > 2);
        // NULL needed; the length asked with NULL, 0; too short a buffer.
        assert_eq!(
            nart_path_waypoints_wgs84(p, 0, 0.0, w.as_mut_ptr(), 2, core::ptr::null_mut()),
            NART_NULL_POINTER
        );
        assert_eq!(
            nart_path_waypoints_wgs84(p, 0, 0.0, core::ptr::null_mut(), 0, &mut n),
            NART_BUFFER_TOO_SMALL
        );
        assert_eq!(n, len);
        n = 0;
        let sentinel = nart_waypoint_wgs84 {
            lat_deg: 7.0,
            lon_deg: 7.0,
            alt_m: 7.0,
        };
        w = [sentinel; 2];
        assert_eq!(
            nart_path_waypoints_wgs84(p, 0, 0.0, w.as_mut_ptr(), 2, &mut n),
            NART_BUFFER_TOO_SMALL
        );
        assert_eq!((n, w), (len, [sentinel; 2]), "buffer untouched");
        n = 0;
        assert_eq!(
            nart_path_mission_items(p, 0, 0.0, it.as_mut_ptr(), 2, &mut n),
            NART_BUFFER_TOO_SMALL
        );
        assert_eq!(n, len);
        // NULL buffer with room claimed.
        assert_eq!(
            nart_path_mission_items(p, 0, 0.0, core::ptr::null_mut(), len, &mut n),
            NART_NULL_POINTER
        );
        // UAV index and base altitude out of range.
        assert_eq!(
            nart_path_waypoints_wgs84(p, 3, 0.0, w.as_mut_ptr(), 2, &mut n),
            NART_OUT_OF_RANGE
        );
        for bad in [f64::NAN, f64::INFINITY, 2e5, -2e5] {
            assert_eq!(
                nart_path_mission_items(p, 0, bad, it.as_mut_ptr(), 2, &mut n),
                NART_OUT_OF_RANGE
            );
        }
        // The frame cleared: the next build has none.
        assert_eq!(nart_planner_clear_geo_frame(p), NART_OK);
        assert_eq!(nart_planner_build(p), NART_OK);
        assert_eq!(nart_planner_geo_frame(p, &mut f), NART_NOT_FOUND);
        assert_eq!(nart_planner_deinit(p), NART_OK);
        // An ended planner.
        assert_eq!(nart_planner_geo_frame(p, &mut f), NART_INVALID_HANDLE);
        assert_eq!(
            nart_path_waypoints_wgs84(p, 0, 0.0, w.as_mut_ptr(), 2, &mut n),
            NART_INVALID_HANDLE
        );
    }
}

/// A misaligned pointer is `NART_BAD_ALIGNMENT` wherever it is passed (the
/// header's conventions), though the setters' and fillers' own lists name
/// only `NART_NULL_POINTER`: a misaligned planner for the frame's setters
/// (found by fuzz/fuzz_targets/geo.rs), a misaligned out-parameter for the
/// fillers; nothing is written.
#[test]
fn misaligned_pointers_are_bad_alignment() {
    let mut buf = Vec::new();
    unsafe {
        let (p, _) = env_a(&mut buf);
        let off = p.cast::<u8>().wrapping_add(1).cast::<nart_planner>();
        assert_eq!(
            nart_planner_set_geo_frame(off, LAT, LON, ROT, HOME),
            NART_BAD_ALIGNMENT
        );
        assert_eq!(nart_planner_clear_geo_frame(off), NART_BAD_ALIGNMENT);
        // The planner itself was not touched: no frame, no last error.
        assert_eq!(last_error(p), "");
        assert_eq!(nart_planner_build(p), NART_OK);
        let mut f = MaybeUninit::<nart_geo_frame>::uninit();
        assert_eq!(nart_planner_geo_frame(p, f.as_mut_ptr()), NART_NOT_FOUND);

        #[repr(C, align(16))]
        struct Spot([u8; 512]);
        let mut spot = Spot([0xA5; 512]);
        let out = spot.0.as_mut_ptr().wrapping_add(1);
        assert_eq!(nart_mission_config_default(out.cast()), NART_BAD_ALIGNMENT);
        assert_eq!(nart_radio_params_default(out.cast()), NART_BAD_ALIGNMENT);
        assert_eq!(
            nart_cooperation_config_default(out.cast()),
            NART_BAD_ALIGNMENT
        );
        assert_eq!(nart_schedule_default(out.cast()), NART_BAD_ALIGNMENT);
        assert_eq!(nart_plan_config_default(out.cast()), NART_BAD_ALIGNMENT);
        assert_eq!(
            nart_plan_config_for_budget(1000, out.cast()),
            NART_BAD_ALIGNMENT
        );
        assert_eq!(
            nart_radio_profile(c"lora-sf7".as_ptr(), out.cast()),
            NART_BAD_ALIGNMENT
        );
        assert_eq!(nart_rendezvous_default(out.cast()), NART_BAD_ALIGNMENT);
        assert!(
            spot.0.iter().all(|&b| b == 0xA5),
            "written through a misaligned pointer"
        );
        assert_eq!(nart_planner_deinit(p), NART_OK);
    }
}
