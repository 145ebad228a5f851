//! The geographic calls of the C API (`nart_planner_set_geo_frame`,
//! `_clear_geo_frame`, `_geo_frame`, `nart_path_waypoints_wgs84`,
//! `nart_path_mission_items`) and its pure helpers (`nart_*_default`,
//! `nart_plan_config_for_budget`, `nart_radio_profile`, `nart_status_str`,
//! `nart_capacity_set`, versions, sizes) under random call sequences:
//! frames with NaN, infinite, limit and just-past-limit values; output
//! buffers short, NULL, misaligned, of huge lengths; grids of any size and
//! cell; missions carried through their messages (the frame with them).
//!
//! After every call: the status is one the header documents for the
//! function, never `NART_PANIC`; the planner's last error agrees with it;
//! outputs are untouched on failure (but the needed length of
//! `NART_BUFFER_TOO_SMALL`). And the values: a frame is accepted exactly
//! when every value is within its documented limit, read back bit for bit
//! after the build (and after the mission went through a message);
//! waypoints are finite latitudes within 90 and longitudes within 180
//! degrees, mission items are those waypoints rounded as documented; the
//! fillers write the documented defaults.
#![no_main]

use core::ffi::{c_char, CStr};
use core::ptr::{null, null_mut};
use libfuzzer_sys::fuzz_target;
use nartplan::*;
use nartplan_fuzz::flight::{Len, Ptr};
use nartplan_fuzz::geo::Op;

// NART_BAD_ALIGNMENT: the header's conventions (any misaligned pointer, the
// planner's included), where a function's own list does not name it.
const SET_FRAME: &[nart_status] = &[
    NART_OK,
    NART_NULL_POINTER,
    NART_BAD_ALIGNMENT,
    NART_INVALID_HANDLE,
    NART_OUT_OF_RANGE,
];
const CLEAR_FRAME: &[nart_status] = &[
    NART_OK,
    NART_NULL_POINTER,
    NART_BAD_ALIGNMENT,
    NART_INVALID_HANDLE,
];
const GET_FRAME: &[nart_status] = &[
    NART_OK,
    NART_NULL_POINTER,
    NART_INVALID_HANDLE,
    NART_BAD_ALIGNMENT,
    NART_WRONG_STATE,
    NART_NOT_FOUND,
];
const GEO_PATH: &[nart_status] = &[
    NART_OK,
    NART_NULL_POINTER,
    NART_INVALID_HANDLE,
    NART_WRONG_STATE,
    NART_OUT_OF_RANGE,
    NART_NOT_FOUND,
    NART_BAD_ALIGNMENT,
    NART_BUFFER_TOO_SMALL,
];
/// `nart_*_default`, `nart_plan_config_for_budget`.
const FILLER: &[nart_status] = &[NART_OK, NART_NULL_POINTER, NART_BAD_ALIGNMENT];
const PROFILE: &[nart_status] = &[
    NART_OK,
    NART_NULL_POINTER,
    NART_BAD_ALIGNMENT,
    NART_NOT_FOUND,
];

const LAT: f64 = 89.5;
const LON: f64 = 180.0;
const ROTATION: f64 = 360.0;
const ALT: f64 = 100_000.0;

fn documented(function: &str, op: &Op, s: nart_status, table: &[nart_status]) {
    assert_ne!(s, NART_PANIC, "{function} ({op:?}): a panic was caught");
    assert!(
        table.contains(&s),
        "{function} ({op:?}): status {s} is not among the documented {table:?}"
    );
}

fn ok(s: nart_status) -> bool {
    nart_status_is_ok(s) == 1
}

fn last_error(p: *const nart_planner) -> Vec<u8> {
    let mut buf = [0u8; NART_ERROR_CAPACITY];
    // SAFETY: `p` is a live planner; the buffer is as long as given.
    let s = unsafe { nart_planner_last_error(p, buf.as_mut_ptr().cast::<c_char>(), buf.len()) };
    assert_eq!(s, NART_OK);
    let n = buf.iter().position(|&b| b == 0).expect("NUL-terminated");
    buf[..n].to_vec()
}

fn agrees(p: *const nart_planner, function: &str, op: &Op, s: nart_status) {
    let e = last_error(p);
    if ok(s) {
        assert!(
            e.is_empty(),
            "{function} ({op:?}): success left {:?}",
            String::from_utf8_lossy(&e)
        );
    } else {
        assert!(
            !e.is_empty(),
            "{function} ({op:?}): failure {s} without a last error"
        );
    }
}

fn ptr<T>(sel: Ptr, p: *mut T) -> *mut T {
    match sel {
        Ptr::Valid => p,
        Ptr::Null => null_mut(),
        Ptr::Misaligned if core::mem::align_of::<T>() > 1 => p.cast::<u8>().wrapping_add(1).cast(),
        Ptr::Misaligned => null_mut(),
    }
}

fn len(sel: Len, exact: usize, max: usize) -> usize {
    match sel {
        Len::Exact => exact,
        Len::Small(n) => n as usize % (max + 1),
        Len::Zero => 0,
        Len::Huge => max + 1 + (1 << 20),
        Len::Max => usize::MAX,
    }
}

/// What the harness knows of the built mission's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Known {
    /// Nothing (a setter or a failed call came since).
    Unknown,
    /// This frame (bits), or none.
    Frame(Option<[u64; 4]>),
}

struct Ctx {
    p: *mut nart_planner,
    uavs: usize,
    /// The frame the next build takes.
    pending: Option<[u64; 4]>,
    built: Known,
    /// Output buffers, over-aligned so that `Misaligned` is one byte in.
    wp: Box<Wp>,
}

#[repr(C, align(16))]
struct Wp {
    w: [nart_waypoint_wgs84; NART_MAX_STEPS + 1],
    m: [nart_mission_item_int; NART_MAX_STEPS + 1],
    needed: [usize; 2],
}

fn mission(width: u32, height: u32, cell_m: f32) -> nart_mission_config {
    let mut c = default_mission();
    c.width = width;
    c.height = height;
    c.cell_m = cell_m;
    c.cooperation.use_case = NART_USE_CASE_MUG;
    c
}

/// A new planner of the grid (the default grid when refused) with `uavs`
/// UAVs, built (when it builds: the second value) and planned.
fn new_planner(width: u32, height: u32, cell_m: f32, uavs: usize) -> (*mut nart_planner, bool) {
    let mut built = false;
    let mut p = null_mut();
    // SAFETY (every call): valid pointers to locals; `p` live after `new`.
    unsafe {
        if nart_planner_new(&mission(width, height, cell_m), &mut p) != NART_OK {
            assert_eq!(nart_planner_new(&mission(6, 6, 200.0), &mut p), NART_OK);
        }
        for _ in 0..uavs {
            assert_eq!(nart_planner_add_uav(p), NART_OK);
        }
        if nart_planner_build(p) == NART_OK {
            built = true;
            let mut run = default_plan_config();
            run.budget = 100;
            run.chains = 1;
            let _ = nart_plan(p, &run, None, null_mut());
        }
    }
    (p, built)
}

fn bits(f: &nart_geo_frame) -> [u64; 4] {
    [
        f.origin_lat_deg.to_bits(),
        f.origin_lon_deg.to_bits(),
        f.rotation_deg.to_bits(),
        f.home_alt_m.to_bits(),
    ]
}

fn within(v: f64, limit: f64) -> bool {
    v.is_finite() && v.abs() <= limit
}

/// MAVLink's degrees * 1e7, rounded half away from zero.
fn e7(deg: f64) -> i32 {
    (deg * 1e7).round() as i32
}

impl Ctx {
    fn run(&mut self, op: &Op) {
        let p = self.p;
        // SAFETY (every call): `p` is the live planner (or NULL / an ended
        // one in `BadPlanner`); other pointers are NULL, misaligned (refused
        // before use) or into `self.wp` and locals, with lengths within them
        // or above the documented bound (refused before use).
        unsafe {
            match *op {
                Op::Reinit {
                    width,
                    height,
                    cell_m,
                    uavs,
                } => {
                    assert_eq!(nart_planner_free(p), NART_OK);
                    self.uavs = 1 + uavs as usize % 3;
                    let (q, built) = new_planner(
                        1 + u32::from(width % 24),
                        1 + u32::from(height % 24),
                        cell_m,
                        self.uavs,
                    );
                    self.p = q;
                    self.pending = None;
                    self.built = if built {
                        Known::Frame(None)
                    } else {
                        Known::Unknown
                    };
                }
                Op::SetFrame {
                    lat,
                    lon,
                    rotation,
                    home,
                } => {
                    let v = [
                        lat.value(LAT),
                        lon.value(LON),
                        rotation.value(ROTATION),
                        home.value(ALT),
                    ];
                    let s = nart_planner_set_geo_frame(p, v[0], v[1], v[2], v[3]);
                    documented("nart_planner_set_geo_frame", op, s, SET_FRAME);
                    agrees(p, "nart_planner_set_geo_frame", op, s);
                    let good = within(v[0], LAT)
                        && within(v[1], LON)
                        && within(v[2], ROTATION)
                        && within(v[3], ALT);
                    assert_eq!(s == NART_OK, good, "nart_planner_set_geo_frame{v:?}: {s}");
                    if s == NART_OK {
                        self.pending = Some(v.map(f64::to_bits));
                    }
                    self.built = Known::Unknown;
                }
                Op::ClearFrame => {
                    let s = nart_planner_clear_geo_frame(p);
                    documented("nart_planner_clear_geo_frame", op, s, CLEAR_FRAME);
                    agrees(p, "nart_planner_clear_geo_frame", op, s);
                    assert_eq!(s, NART_OK);
                    self.pending = None;
                    self.built = Known::Unknown;
                }
                Op::Build => {
                    let s = nart_planner_build(p);
                    agrees(p, "nart_planner_build", op, s);
                    self.built = if s == NART_OK {
                        Known::Frame(self.pending)
                    } else {
                        Known::Unknown
                    };
                }
                Op::Plan { budget, seed } => {
                    let mut run = default_plan_config();
                    run.budget = 1 + u64::from(budget % 500);
                    run.chains = 1;
                    run.seed = u64::from(seed);
                    let s = nart_plan(p, &run, None, null_mut());
                    agrees(p, "nart_plan", op, s);
                }
                Op::Reload(compact) => {
                    let mut m = vec![0u8; NART_MISSION_MAX_BYTES];
                    let mut n = 0usize;
                    let s = nart_planner_encode_mission(
                        p,
                        u32::from(compact),
                        m.as_mut_ptr(),
                        m.len(),
                        &mut n,
                    );
                    agrees(p, "nart_planner_encode_mission", op, s);
                    if s == NART_OK {
                        let s = nart_planner_load_mission(p, m.as_ptr(), n);
                        agrees(p, "nart_planner_load_mission", op, s);
                        // The frame travels with the mission, bit for bit.
                        assert_eq!(s, NART_OK, "a mission's own message loads");
                    } else {
                        self.built = Known::Unknown;
                    }
                }
                Op::GetFrame(out) => {
                    let mut f = [nart_geo_frame::default(); 2];
                    f[0].origin_lat_deg = -1234.5;
                    let s = nart_planner_geo_frame(p, ptr(out, f.as_mut_ptr()));
                    documented("nart_planner_geo_frame", op, s, GET_FRAME);
                    agrees(p, "nart_planner_geo_frame", op, s);
                    if s == NART_OK {
                        if let Known::Frame(k) = self.built {
                            assert_eq!(
                                Some(bits(&f[0])),
                                k,
                                "the frame read back is not the one set"
                            );
                        }
                    } else {
                        assert_eq!(f[0].origin_lat_deg, -1234.5, "*out written on {s}");
                    }
                    if out == Ptr::Valid {
                        match self.built {
                            Known::Frame(None) => assert_eq!(s, NART_NOT_FOUND),
                            Known::Frame(Some(_)) => assert_eq!(s, NART_OK),
                            Known::Unknown => {}
                        }
                    }
                }
                Op::Path {
                    items,
                    uav,
                    base,
                    cap,
                    out,
                    needed,
                } => {
                    let u = uav as usize % (self.uavs + 2);
                    let b = base.value(ALT);
                    let c = len(cap, NART_MAX_STEPS, NART_MAX_STEPS);
                    let wp = &mut *self.wp;
                    wp.w.fill(nart_waypoint_wgs84 {
                        lat_deg: -1234.5,
                        ..Default::default()
                    });
                    wp.m.fill(nart_mission_item_int {
                        x: -12345,
                        ..Default::default()
                    });
                    wp.needed = [usize::MAX; 2];
                    let np = ptr(needed, wp.needed.as_mut_ptr());
                    let (f, s) = if items {
                        let o = ptr(out, wp.m.as_mut_ptr());
                        (
                            "nart_path_mission_items",
                            nart_path_mission_items(p, u, b, o, c, np),
                        )
                    } else {
                        let o = ptr(out, wp.w.as_mut_ptr());
                        (
                            "nart_path_waypoints_wgs84",
                            nart_path_waypoints_wgs84(p, u, b, o, c, np),
                        )
                    };
                    documented(f, op, s, GEO_PATH);
                    agrees(p, f, op, s);
                    let n = wp.needed[0];
                    if !within(b, ALT) && s == NART_OK {
                        panic!("{f}: base altitude {b} accepted");
                    }
                    let untouched_w =
                        |from: usize| wp.w[from..].iter().all(|w| w.lat_deg == -1234.5);
                    let untouched_m = |from: usize| wp.m[from..].iter().all(|m| m.x == -12345);
                    match s {
                        NART_OK => {
                            assert!(n <= c);
                            // The same path as nart_path_cells.
                            let mut cells = [0u16; NART_MAX_STEPS];
                            let mut l = 0usize;
                            assert_eq!(
                                nart_path_cells(p, u, cells.as_mut_ptr(), cells.len(), &mut l),
                                NART_OK
                            );
                            assert_eq!(l, n, "{f}: another length than nart_path_cells");
                            let mut w = vec![nart_waypoint_wgs84::default(); n];
                            let mut wn = 0usize;
                            assert_eq!(
                                nart_path_waypoints_wgs84(p, u, b, w.as_mut_ptr(), n, &mut wn),
                                NART_OK
                            );
                            for (i, w) in w.iter().enumerate() {
                                assert!(
                                    w.lat_deg.is_finite() && w.lat_deg.abs() <= 90.0,
                                    "latitude {}",
                                    w.lat_deg
                                );
                                assert!(
                                    w.lon_deg.is_finite() && w.lon_deg.abs() <= 180.0,
                                    "longitude {}",
                                    w.lon_deg
                                );
                                assert!(w.alt_m.is_finite());
                                if items {
                                    let m = wp.m[i];
                                    assert_eq!(
                                        (m.x, m.y),
                                        (e7(w.lat_deg), e7(w.lon_deg)),
                                        "item {i}"
                                    );
                                    assert_eq!(m.z, w.alt_m as f32);
                                    assert_eq!(usize::from(m.seq), i);
                                    assert_eq!(
                                        (m.command, m.frame),
                                        (
                                            NART_MAV_CMD_NAV_WAYPOINT,
                                            NART_MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
                                        )
                                    );
                                    assert_eq!(
                                        (m.current, m.autocontinue, m.mission_type),
                                        (u8::from(i == 0), 1, 0)
                                    );
                                    assert_eq!((m.param1, m.param2, m.param3), (0.0, 0.0, 0.0));
                                    assert!(m.param4.is_nan());
                                    assert_eq!((m.target_system, m.target_component), (0, 0));
                                } else {
                                    assert_eq!(format!("{w:?}"), format!("{:?}", wp.w[i]));
                                }
                            }
                            assert!(
                                if items {
                                    untouched_m(n)
                                } else {
                                    untouched_w(n)
                                },
                                "{f}: written past the path"
                            );
                        }
                        _ => {
                            assert!(untouched_w(0) && untouched_m(0), "{f}: out written on {s}");
                            if s == NART_BUFFER_TOO_SMALL {
                                assert!(n > c, "{f}: BUFFER_TOO_SMALL with {n} <= {c}");
                            } else {
                                assert_eq!(n, usize::MAX, "{f}: *needed written on {s}");
                            }
                        }
                    }
                    if s == NART_NOT_FOUND {
                        assert!(
                            !matches!(self.built, Known::Frame(Some(_))),
                            "{f}: NOT_FOUND with a frame"
                        );
                    }
                }
                Op::Default { which, out } => self.default(op, which % 6, out),
                Op::ForBudget { budget, out } => {
                    let mut c = [default_plan_config(); 2];
                    c[0].seed = 77;
                    let s = nart_plan_config_for_budget(budget, ptr(out, c.as_mut_ptr()));
                    documented("nart_plan_config_for_budget", op, s, FILLER);
                    if s == NART_OK {
                        let chains = if budget == 0 {
                            15
                        } else {
                            (budget / 500_000).clamp(1, 15) as u32
                        };
                        let want = nart_plan_config {
                            budget,
                            chains,
                            ..default_plan_config()
                        };
                        assert_eq!(format!("{:?}", c[0]), format!("{want:?}"));
                    } else {
                        assert_eq!(c[0].seed, 77, "written on {s}");
                    }
                }
                Op::Profile { name, out } => {
                    let names: [&CStr; 7] = [
                        c"802.11g",
                        c"802.11n-5ghz",
                        c"rfd900x",
                        c"sik-433",
                        c"lora-sf7",
                        c"lora-sf12",
                        c"lora-sf9",
                    ];
                    let n = names.get(name as usize % 8).map_or(null(), |c| c.as_ptr());
                    let mut r = [default_radio(); 2];
                    r[0].tx_power_dbm = -7.0;
                    let s = nart_radio_profile(n, ptr(out, r.as_mut_ptr()));
                    documented("nart_radio_profile", op, s, PROFILE);
                    if s != NART_OK {
                        assert_eq!(r[0].tx_power_dbm, -7.0, "written on {s}");
                    }
                    if out == Ptr::Valid && !n.is_null() {
                        assert_eq!(s == NART_OK, name % 8 < 6, "profile {name}: {s}");
                    }
                }
                Op::StatusStr(st) => {
                    let t = nart_status_str(st);
                    assert!(!t.is_null());
                    let t = CStr::from_ptr(t);
                    assert_eq!(t, status_text(st));
                    let known = ALL_STATUSES.contains(&st);
                    assert_eq!(t == c"unknown status", !known, "status {st}");
                    assert_eq!(nart_status_is_ok(st) == 1, known && st < 100);
                }
                Op::Constants => {
                    let v = CStr::from_ptr(nart_version()).to_str();
                    assert_eq!(v, Ok(NART_VERSION));
                    assert_eq!(
                        NART_VERSION,
                        format!("{NART_VERSION_MAJOR}.{NART_VERSION_MINOR}.{NART_VERSION_PATCH}")
                    );
                    assert_eq!(nart_abi_version(), NART_ABI_VERSION);
                    assert_eq!(nart_capacity_set(), NART_CAPACITY_SET_DEFAULT);
                    for (size, align, smax, amax) in [
                        (
                            nart_planner_size(),
                            nart_planner_align(),
                            NART_PLANNER_SIZE_MAX,
                            NART_PLANNER_ALIGN_MAX,
                        ),
                        (
                            nart_flight_size(),
                            nart_flight_align(),
                            NART_FLIGHT_SIZE_MAX,
                            NART_FLIGHT_ALIGN_MAX,
                        ),
                        (
                            nart_replan_scratch_size(),
                            nart_replan_scratch_align(),
                            NART_REPLAN_SCRATCH_SIZE_MAX,
                            NART_REPLAN_SCRATCH_ALIGN_MAX,
                        ),
                    ] {
                        assert!(size <= smax && align <= amax && align.is_power_of_two());
                    }
                }
                Op::BadPlanner(i) => {
                    // NULL, or one byte off the planner.
                    let q: *mut nart_planner = if i % 2 == 0 {
                        null_mut()
                    } else {
                        p.cast::<u8>().wrapping_add(1).cast()
                    };
                    let mut f = nart_geo_frame::default();
                    let mut n = 0usize;
                    let (name, s, table) = match (i / 2) % 5 {
                        0 => (
                            "nart_planner_set_geo_frame",
                            nart_planner_set_geo_frame(q, 0.0, 0.0, 0.0, 0.0),
                            SET_FRAME,
                        ),
                        1 => (
                            "nart_planner_clear_geo_frame",
                            nart_planner_clear_geo_frame(q),
                            CLEAR_FRAME,
                        ),
                        2 => (
                            "nart_planner_geo_frame",
                            nart_planner_geo_frame(q, &mut f),
                            GET_FRAME,
                        ),
                        3 => (
                            "nart_path_waypoints_wgs84",
                            nart_path_waypoints_wgs84(q, 0, 0.0, null_mut(), 0, &mut n),
                            GEO_PATH,
                        ),
                        _ => (
                            "nart_path_mission_items",
                            nart_path_mission_items(q, 0, 0.0, null_mut(), 0, &mut n),
                            GEO_PATH,
                        ),
                    };
                    assert!(!ok(s), "{name} on a bad planner: {s}");
                    documented(name, op, s, table);
                }
            }
        }
    }

    /// A `nart_*_default` filler, `which` in 0..6.
    fn default(&mut self, op: &Op, which: u8, out: Ptr) {
        // SAFETY (every call): `out` is NULL, misaligned (refused before
        // use) or a local array of two values.
        unsafe {
            macro_rules! fill {
                ($name:literal, $f:ident, $v:expr, $t:ty) => {{
                    let mut a: [$t; 2] = [core::mem::zeroed(); 2];
                    let blank = format!("{:?}", a[0]);
                    let s = $f(ptr(out, a.as_mut_ptr()));
                    documented($name, op, s, FILLER);
                    if s == NART_OK {
                        assert_eq!(format!("{:?}", a[0]), format!("{:?}", $v), $name);
                    } else {
                        assert_eq!(format!("{:?}", a[0]), blank, "{}: written on {s}", $name);
                    }
                }};
            }
            match which {
                0 => fill!(
                    "nart_mission_config_default",
                    nart_mission_config_default,
                    default_mission(),
                    nart_mission_config
                ),
                1 => fill!(
                    "nart_radio_params_default",
                    nart_radio_params_default,
                    default_radio(),
                    nart_radio_params
                ),
                2 => fill!(
                    "nart_cooperation_config_default",
                    nart_cooperation_config_default,
                    default_cooperation(),
                    nart_cooperation_config
                ),
                3 => fill!(
                    "nart_schedule_default",
                    nart_schedule_default,
                    default_schedule(),
                    nart_schedule
                ),
                4 => fill!(
                    "nart_plan_config_default",
                    nart_plan_config_default,
                    default_plan_config(),
                    nart_plan_config
                ),
                _ => {
                    let mut a = [
                        core::mem::MaybeUninit::<nart_rendezvous>::zeroed(),
                        core::mem::MaybeUninit::zeroed(),
                    ];
                    let s = nart_rendezvous_default(ptr(out, a.as_mut_ptr()).cast());
                    documented("nart_rendezvous_default", op, s, FILLER);
                    if s == NART_OK {
                        let r = a[0].assume_init();
                        assert_eq!(
                            (
                                r.s0,
                                r.n_states,
                                r.n_last_exchange,
                                r.knowledge_agent,
                                r.n_visits,
                                r.n_poc
                            ),
                            (0, 0, 0, -1, 0, 0)
                        );
                        assert!(
                            r.states.is_null()
                                && r.last_exchange.is_null()
                                && r.visits.is_null()
                                && r.poc.is_null()
                        );
                    }
                }
            }
        }
    }
}

fuzz_target!(|ops: Vec<Op>| {
    let mut ctx = Ctx {
        p: new_planner(6, 6, 200.0, 2).0,
        uavs: 2,
        pending: None,
        built: Known::Frame(None),
        wp: Box::new(Wp {
            w: [nart_waypoint_wgs84::default(); NART_MAX_STEPS + 1],
            m: [nart_mission_item_int::default(); NART_MAX_STEPS + 1],
            needed: [0; 2],
        }),
    };
    for op in ops.iter().take(64) {
        ctx.run(op);
    }
    // SAFETY: the live planner of this run, freed once.
    unsafe { assert_eq!(nart_planner_free(ctx.p), NART_OK) };
});
