//! The call guards through the C ABI, from Rust (small enough for Miri, which
//! then checks that a refused call touches nothing but the guard words):
//! re-entrant calls from a progress callback, ends twice, double free.

use core::ffi::c_void;
use core::mem::MaybeUninit;
use nartplan::*;

/// A tiny built mission (4 x 3 cells, 2 UAVs) in `buf`.
unsafe fn tiny(buf: &mut Vec<u8>) -> *mut nart_planner {
    unsafe {
        let (size, align) = (nart_planner_size(), nart_planner_align());
        buf.resize(size + align, 0);
        let off = buf.as_ptr().align_offset(align);
        let mem = buf.as_mut_ptr().add(off) as *mut c_void;
        let mut cfg = MaybeUninit::<nart_mission_config>::uninit();
        assert_eq!(nart_mission_config_default(cfg.as_mut_ptr()), NART_OK);
        let mut cfg = cfg.assume_init();
        cfg.width = 4;
        cfg.height = 3;
        cfg.cell_m = 100.0;
        let mut p: *mut nart_planner = core::ptr::null_mut();
        assert_eq!(nart_planner_init(mem, size, &cfg, &mut p), NART_OK);
        assert_eq!(nart_planner_add_uav(p), NART_OK);
        assert_eq!(nart_planner_add_uav_at(p, 3, 2), NART_OK);
        assert_eq!(nart_planner_build(p), NART_OK);
        p
    }
}

fn run_config(budget: u64) -> nart_plan_config {
    let mut run = MaybeUninit::<nart_plan_config>::uninit();
    // SAFETY: a writable local.
    assert_eq!(
        unsafe { nart_plan_config_default(run.as_mut_ptr()) },
        NART_OK
    );
    // SAFETY: just initialised.
    let mut run = unsafe { run.assume_init() };
    run.seed = 3;
    run.chains = 1;
    run.budget = budget;
    run
}

struct Seen {
    p: *mut nart_planner,
    calls: u32,
    statuses: Vec<nart_status>,
    text: String,
}

unsafe extern "C" fn reenter(user: *mut c_void, _done: u64, _total: u64) -> i32 {
    unsafe {
        let seen = &mut *(user as *mut Seen);
        seen.calls += 1;
        let p = seen.p;
        let mut n = 0usize;
        let mut buf = [0 as core::ffi::c_char; NART_ERROR_CAPACITY];
        let run = run_config(10);
        seen.statuses.extend([
            nart_planner_deinit(p),
            nart_planner_build(p),
            nart_plan(p, &run, None, core::ptr::null_mut()),
            nart_planner_add_uav(p),
            nart_planner_uav_count(p, &mut n),
            // The handle's state wins over a bad argument too.
            nart_planner_uav_count(p, core::ptr::null_mut()),
            nart_planner_set_use_case(p, 99),
            nart_planner_last_error(p, buf.as_mut_ptr(), buf.len()),
        ]);
        seen.text = core::ffi::CStr::from_ptr(buf.as_ptr())
            .to_string_lossy()
            .into_owned();
        1
    }
}

#[test]
fn calls_from_the_progress_callback_are_refused() {
    let mut buf = Vec::new();
    unsafe {
        let p = tiny(&mut buf);
        let mut seen = Seen {
            p,
            calls: 0,
            statuses: Vec::new(),
            text: String::new(),
        };
        let run = run_config(60);
        let s = nart_plan(p, &run, Some(reenter), (&mut seen as *mut Seen).cast());
        assert!(s == NART_OK || s == NART_BUDGET_REACHED, "outer plan: {s}");
        assert!(seen.calls > 0, "the callback never ran");
        assert!(
            seen.statuses.iter().all(|&s| s == NART_WRONG_STATE),
            "{:?}",
            seen.statuses
        );
        assert!(seen.text.contains("inside another call"), "{}", seen.text);
        // The outer plan is there and the planner usable.
        let mut n = 0usize;
        assert_eq!(nart_planner_uav_count(p, &mut n), NART_OK);
        assert_eq!(n, 2);
        let mut cells = [0u16; NART_MAX_STEPS];
        let mut len = 0usize;
        assert_eq!(
            nart_path_cells(p, 1, cells.as_mut_ptr(), cells.len(), &mut len),
            NART_OK
        );
        assert!(len >= 1);
        assert_eq!(cells[0], 3 + 2 * 4); // its fixed start (3, 2)
                                         // A per-cell table's count is checked against the grid (4 x 3) first:
                                         // any other count is not width * height, within the capacity or not.
        let poc = [0.05f32; 12];
        assert_eq!(
            nart_planner_set_poc_map(p, poc.as_ptr(), 11, -1.0),
            NART_INVALID_ARGUMENT
        );
        assert_eq!(
            nart_planner_set_poc_map(p, poc.as_ptr(), NART_MAX_CELLS + 1, -1.0),
            NART_INVALID_ARGUMENT
        );
        assert_eq!(nart_planner_set_poc_map(p, poc.as_ptr(), 12, -1.0), NART_OK);
        assert_eq!(nart_planner_deinit(p), NART_OK);
        assert_eq!(nart_planner_deinit(p), NART_INVALID_HANDLE);
        assert_eq!(nart_planner_build(p), NART_INVALID_HANDLE);
        // On the ended planner, bad arguments too get the handle's status.
        assert_eq!(
            nart_planner_uav_count(p, core::ptr::null_mut()),
            NART_INVALID_HANDLE
        );
        assert_eq!(nart_planner_set_use_case(p, 99), NART_INVALID_HANDLE);
        assert_eq!(
            nart_planner_add_agent(p, core::ptr::null()),
            NART_INVALID_HANDLE
        );
    }
}

#[test]
fn heap_planners_are_freed_once() {
    unsafe {
        let mut cfg = MaybeUninit::<nart_mission_config>::uninit();
        assert_eq!(nart_mission_config_default(cfg.as_mut_ptr()), NART_OK);
        let cfg = cfg.assume_init();
        let mut h: *mut nart_planner = core::ptr::null_mut();
        assert_eq!(nart_planner_new(&cfg, &mut h), NART_OK);
        assert_eq!(nart_planner_deinit(h), NART_WRONG_STATE);
        assert_eq!(nart_planner_free(h), NART_OK);
        // Freed: looked up in the registry, the memory not read (Miri checks).
        assert_eq!(nart_planner_free(h), NART_INVALID_HANDLE);
        let mut local = 0u64;
        assert_eq!(
            nart_planner_free((&mut local as *mut u64).cast()),
            NART_INVALID_HANDLE
        );
    }
}
