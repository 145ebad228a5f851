//! The flight API through the C ABI, from Rust (issue 16): two planner
//! instances of one small mission, one flight agent each, meet and agree;
//! the order of the received messages does not matter; a stale delta is not
//! adopted; the statuses of misuse. The bodies run on a thread with a large
//! stack: a flight's in-place start builds its scratch (1.7 MiB at the
//! default capacities) one field at a time on the stack.

use core::ffi::c_void;
use core::mem::MaybeUninit;
use nartplan::*;

/// Memory aligned for `size` bytes of `align`.
fn block(size: usize, align: usize) -> (Vec<u8>, usize) {
    let buf = vec![0u8; size + align];
    let off = buf.as_ptr().align_offset(align);
    (buf, off)
}

/// A built and planned mission: 8 x 8 cells of 100 m, 3 free UAVs, MUG.
unsafe fn planner(buf: &mut (Vec<u8>, usize)) -> *mut nart_planner {
    unsafe {
        let mem = buf.0.as_mut_ptr().add(buf.1) as *mut c_void;
        let mut cfg = MaybeUninit::<nart_mission_config>::uninit();
        assert_eq!(nart_mission_config_default(cfg.as_mut_ptr()), NART_OK);
        let mut cfg = cfg.assume_init();
        cfg.width = 8;
        cfg.height = 8;
        cfg.cell_m = 100.0;
        cfg.cooperation.use_case = NART_USE_CASE_MUG;
        let mut p: *mut nart_planner = core::ptr::null_mut();
        assert_eq!(
            nart_planner_init(mem, nart_planner_size(), &cfg, &mut p),
            NART_OK
        );
        for _ in 0..3 {
            assert_eq!(nart_planner_add_uav(p), NART_OK);
        }
        assert_eq!(nart_planner_build(p), NART_OK);
        let run = config(500, 5);
        assert!(nart_status_is_ok(nart_plan(p, &run, None, core::ptr::null_mut())) != 0);
        p
    }
}

fn config(budget: u64, seed: u64) -> nart_plan_config {
    let mut run = MaybeUninit::<nart_plan_config>::uninit();
    // SAFETY: a writable local.
    assert_eq!(
        unsafe { nart_plan_config_default(run.as_mut_ptr()) },
        NART_OK
    );
    // SAFETY: just initialised.
    let mut run = unsafe { run.assume_init() };
    run.seed = seed;
    run.chains = 2;
    run.budget = budget;
    run
}

unsafe fn flight(buf: &mut (Vec<u8>, usize), p: *mut nart_planner, uav: usize) -> *mut nart_flight {
    unsafe {
        let mem = buf.0.as_mut_ptr().add(buf.1) as *mut c_void;
        let mut f: *mut nart_flight = core::ptr::null_mut();
        assert_eq!(
            nart_flight_init(mem, nart_flight_size(), p, uav, &mut f),
            NART_OK
        );
        f
    }
}

unsafe fn path(f: *const nart_flight, uav: usize) -> Vec<u16> {
    unsafe {
        let mut cells = vec![0u16; NART_MAX_STEPS];
        let mut len = 0usize;
        assert_eq!(
            nart_flight_path_cells(f, uav, cells.as_mut_ptr(), cells.len(), &mut len),
            NART_OK
        );
        cells.truncate(len);
        cells
    }
}

unsafe fn knowledge(f: *const nart_flight) -> Vec<u8> {
    unsafe {
        let mut buf = vec![0u8; NART_KNOWLEDGE_MAX_BYTES];
        let mut n = 0usize;
        assert_eq!(
            nart_flight_knowledge_message(f, buf.as_mut_ptr(), buf.len(), &mut n),
            NART_OK
        );
        buf.truncate(n);
        buf
    }
}

unsafe fn delta(f: *mut nart_flight, peers: &[&[u8]]) -> Vec<u8> {
    unsafe {
        let ptrs: Vec<*const u8> = peers.iter().map(|m| m.as_ptr()).collect();
        let lens: Vec<usize> = peers.iter().map(|m| m.len()).collect();
        let mut buf = vec![0u8; NART_PLAN_DELTA_MAX_BYTES];
        let mut n = 0usize;
        assert_eq!(
            nart_flight_delta_message(
                f,
                ptrs.as_ptr(),
                lens.as_ptr(),
                peers.len(),
                buf.as_mut_ptr(),
                buf.len(),
                &mut n
            ),
            NART_OK
        );
        buf.truncate(n);
        buf
    }
}

unsafe fn meet(
    f: *mut nart_flight,
    p: *mut nart_planner,
    step: u16,
    members: u32,
    msgs: &[&[u8]],
    cfg: Option<&nart_plan_config>,
) -> (nart_status, nart_flight_meeting) {
    unsafe {
        let ptrs: Vec<*const u8> = msgs.iter().map(|m| m.as_ptr()).collect();
        let lens: Vec<usize> = msgs.iter().map(|m| m.len()).collect();
        let mut out = nart_flight_meeting::default();
        let s = nart_flight_meet(
            f,
            p,
            step,
            members,
            ptrs.as_ptr(),
            lens.as_ptr(),
            msgs.len(),
            cfg.map_or(core::ptr::null(), |c| c as *const _),
            &mut out,
        );
        (s, out)
    }
}

unsafe fn digest(f: *const nart_flight) -> u64 {
    let mut d = 0u64;
    // SAFETY: forwarded.
    assert_eq!(unsafe { nart_flight_digest(f, &mut d) }, NART_OK);
    d
}

fn big_stack(body: impl FnOnce() + Send + 'static) {
    std::thread::Builder::new()
        .stack_size(64 << 20)
        .spawn(body)
        .unwrap()
        .join()
        .unwrap();
}

#[test]
fn two_instances_meet_and_agree_in_any_message_order() {
    big_stack(|| unsafe {
        let mut pm: Vec<_> = (0..3)
            .map(|_| block(nart_planner_size(), nart_planner_align()))
            .collect();
        let mut fm: Vec<_> = (0..3)
            .map(|_| block(nart_flight_size(), nart_flight_align()))
            .collect();
        let p: Vec<_> = pm.iter_mut().map(|b| planner(b)).collect();
        // Flights 0 and 1 of UAVs 0 and 1; flight 2 is UAV 1 again (on the
        // third planner), given the messages in the other order.
        let f = [
            flight(&mut fm[0], p[0], 0),
            flight(&mut fm[1], p[1], 1),
            flight(&mut fm[2], p[2], 1),
        ];
        let start = digest(f[0]);
        assert!(f.iter().all(|&g| digest(g) == start));
        let before: Vec<Vec<u16>> = (0..3).map(|u| path(f[0], u)).collect();
        let s0 = 6u16;
        for &g in &f {
            for step in 0..=s0 {
                assert_eq!(nart_flight_observe(g, step), NART_OK);
            }
        }
        let k = [knowledge(f[0]), knowledge(f[1])];
        // UAV 1's two flights know and hold the same: same messages.
        assert_eq!(knowledge(f[2]), k[1]);
        let d = [delta(f[0], &[&k[1]]), delta(f[1], &[&k[0]])];
        assert_eq!(delta(f[2], &[&k[0]]), d[1]);
        let cfg = config(300, 99);
        let (s, m0) = meet(f[0], p[0], s0, 0b011, &[&k[1], &d[1]], Some(&cfg));
        assert!(nart_status_is_ok(s) != 0, "{s}");
        let (s, m1) = meet(f[1], p[1], s0, 0b011, &[&k[0], &d[0]], Some(&cfg));
        assert!(nart_status_is_ok(s) != 0, "{s}");
        let (s, m2) = meet(f[2], p[2], s0, 0b011, &[&d[0], &k[0]], Some(&cfg));
        assert!(nart_status_is_ok(s) != 0, "{s}");
        assert_eq!(m0.replanned, 1);
        assert_eq!(m0.seed, m1.seed);
        assert_eq!(m0.digest, m1.digest);
        assert_eq!(m1, m2);
        for u in 0..3 {
            assert_eq!(path(f[0], u), path(f[1], u));
        }
        // Pasts kept, the non-member unchanged; revisions 1, 1, 0.
        for (u, b) in before.iter().enumerate().take(2) {
            assert_eq!(path(f[0], u)[..=s0 as usize], b[..=s0 as usize]);
        }
        assert_eq!(path(f[0], 2), before[2]);
        for (u, want) in [1u32, 1, 0].into_iter().enumerate() {
            let mut r = 9u32;
            assert_eq!(nart_flight_revision(f[0], u, &mut r), NART_OK);
            assert_eq!(r, want);
        }
        // A stale message (UAV 1's knowledge before the meeting said
        // revision 0 everywhere): flight 0 gains nothing from it.
        let again = meet(f[0], p[0], s0, 0b011, &[&k[1], &d[1]], None);
        assert_eq!(again.0, NART_OK);
        assert_eq!(again.1.adopted, 0);
        assert_eq!(digest(f[0]), m0.digest);

        // Misuse: the wrong planner's mission is fine only when it is the same
        // mission; members without the UAV; a meeting at another step.
        assert_eq!(
            meet(f[0], p[0], s0, 0b010, &[], None).0,
            NART_INVALID_ARGUMENT
        );
        assert_eq!(
            meet(f[0], p[0], s0 + 1, 0b001, &[], None).0,
            NART_OUT_OF_RANGE
        );
        assert_eq!(meet(f[0], p[2], s0, 0b001, &[], None).0, NART_OK);
        let cut = &k[1][..k[1].len() - 1];
        assert_eq!(meet(f[0], p[0], s0, 0b011, &[cut], None).0, NART_TRUNCATED);
        for &g in &f {
            assert_eq!(nart_flight_deinit(g), NART_OK);
            assert_eq!(nart_flight_deinit(g), NART_INVALID_HANDLE);
        }
        for &q in &p {
            assert_eq!(nart_planner_deinit(q), NART_OK);
        }
    });
}

/// The bound on a meeting's messages of one kind is `NART_MAX_AGENTS - 1`,
/// not the team's teammates: in a team of three, three copies of one
/// teammate's knowledge message merge (as one), sixteen are
/// `NART_CAPACITY_EXCEEDED` and change nothing (the header said "more
/// messages of a kind than teammates"; the flight fuzz target sends such
/// meetings).
#[test]
fn messages_of_a_kind_are_bounded_by_the_capacity_not_the_team() {
    big_stack(|| unsafe {
        let mut pm = block(nart_planner_size(), nart_planner_align());
        let mut fm: Vec<_> = (0..2)
            .map(|_| block(nart_flight_size(), nart_flight_align()))
            .collect();
        let p = planner(&mut pm);
        let f = [flight(&mut fm[0], p, 0), flight(&mut fm[1], p, 1)];
        for &g in &f {
            assert_eq!(nart_flight_observe(g, 0), NART_OK);
        }
        let k = knowledge(f[1]);
        let (s, _) = meet(f[0], p, 0, 0b011, &[&k, &k, &k], None);
        assert_eq!(s, NART_OK);
        let merged = knowledge(f[0]);
        let before = digest(f[0]);
        let many: Vec<&[u8]> = vec![&k[..]; NART_MAX_AGENTS];
        let (s, _) = meet(f[0], p, 0, 0b011, &many, None);
        assert_eq!(s, NART_CAPACITY_EXCEEDED);
        assert_eq!(knowledge(f[0]), merged);
        assert_eq!(digest(f[0]), before);
        for &g in &f {
            assert_eq!(nart_flight_deinit(g), NART_OK);
        }
        assert_eq!(nart_planner_deinit(p), NART_OK);
    });
}

/// A meeting whose replan settings are refused changes nothing: the settings
/// are checked before the merge (before, the knowledge was merged and the
/// teammates' paths adopted, then the error returned).
#[test]
fn refused_replan_settings_leave_the_flight_as_it_was() {
    big_stack(|| unsafe {
        let mut pm = block(nart_planner_size(), nart_planner_align());
        let mut fm: Vec<_> = (0..2)
            .map(|_| block(nart_flight_size(), nart_flight_align()))
            .collect();
        let p = planner(&mut pm);
        let f = [flight(&mut fm[0], p, 0), flight(&mut fm[1], p, 1)];
        for s in 0..=10 {
            for &g in &f {
                assert_eq!(nart_flight_observe(g, s), NART_OK);
            }
        }
        let k = knowledge(f[1]);
        let d = delta(f[1], &[&knowledge(f[0])]);
        let (know0, digest0) = (knowledge(f[0]), digest(f[0]));
        let good = config(200, 3);
        let mut no_chains = good;
        no_chains.chains = 0;
        let mut nan_alpha = good;
        nan_alpha.schedule.alpha = f32::NAN;
        let mut hot_end = good;
        hot_end.schedule.t_end = 2.0 * hot_end.schedule.t_init;
        let mut too_many = good;
        too_many.chains = NART_MAX_CHAINS as u32 + 1;
        for (cfg, want) in [
            (no_chains, NART_OUT_OF_RANGE),
            (nan_alpha, NART_OUT_OF_RANGE),
            (hot_end, NART_OUT_OF_RANGE),
            (too_many, NART_CAPACITY_EXCEEDED),
        ] {
            let (s, _) = meet(f[0], p, 10, 0b011, &[&k, &d], Some(&cfg));
            assert_eq!(s, want);
            assert_eq!(knowledge(f[0]), know0, "the knowledge is not merged");
            assert_eq!(digest(f[0]), digest0, "no path is adopted");
        }
        // The same meeting merge-only does change the flight: the checks
        // above would see a merge.
        let (s, _) = meet(f[0], p, 10, 0b011, &[&k, &d], None);
        assert_eq!(s, NART_OK);
        assert_ne!(knowledge(f[0]), know0);
        for &g in &f {
            assert_eq!(nart_flight_deinit(g), NART_OK);
        }
        assert_eq!(nart_planner_deinit(p), NART_OK);
    });
}

/// The flight's last error text.
unsafe fn flight_error(f: *const nart_flight) -> String {
    let mut buf = [0 as core::ffi::c_char; NART_ERROR_CAPACITY];
    // SAFETY: forwarded; `buf` is writable for its length.
    unsafe {
        assert_eq!(
            nart_flight_last_error(f, buf.as_mut_ptr(), buf.len()),
            NART_OK
        );
        core::ffi::CStr::from_ptr(buf.as_ptr())
            .to_string_lossy()
            .into_owned()
    }
}

#[test]
fn readers_of_one_flight_run_together_and_misuse_is_named() {
    big_stack(|| unsafe {
        let mut pm = block(nart_planner_size(), nart_planner_align());
        let mut fm = block(nart_flight_size(), nart_flight_align());
        let p = planner(&mut pm);
        let f = flight(&mut fm, p, 0);
        // A meeting before any step was observed says so.
        let (s, _) = meet(f, p, 0, 0b011, &[], None);
        assert_eq!(s, NART_OUT_OF_RANGE);
        // (A meeting's refusal is the planner's last error: it takes both.)
        let mut buf = [0 as core::ffi::c_char; NART_ERROR_CAPACITY];
        assert_eq!(
            nart_planner_last_error(p, buf.as_mut_ptr(), buf.len()),
            NART_OK
        );
        let text = core::ffi::CStr::from_ptr(buf.as_ptr()).to_string_lossy();
        assert!(text.contains("no step has been observed yet"), "{text}");
        // Past the end of the UAV's path: the text gives its last step.
        let len = path(f, 0).len() as u16;
        for step in 0..len {
            assert_eq!(nart_flight_observe(f, step), NART_OK);
        }
        assert_eq!(nart_flight_observe(f, len), NART_OUT_OF_RANGE);
        let text = flight_error(f);
        assert!(text.contains(&format!("steps 0 to {}", len - 1)), "{text}");
        // Two threads read the flight at once: the const readers share its
        // guard, so neither is refused.
        let addr = f as usize;
        let readers: Vec<_> = (0..2)
            .map(|t| {
                std::thread::spawn(move || {
                    let f = addr as *const nart_flight;
                    let (mut d, mut r, mut n) = (0u64, 0u32, 0usize);
                    let mut cells = vec![0u16; NART_MAX_STEPS];
                    let mut refused = 0;
                    for _ in 0..20_000 {
                        let s = if t == 0 {
                            nart_flight_digest(f, &mut d)
                        } else {
                            nart_flight_path_cells(f, 1, cells.as_mut_ptr(), cells.len(), &mut n)
                                .max(nart_flight_revision(f, 1, &mut r))
                        };
                        refused += usize::from(s != NART_OK);
                    }
                    refused
                })
            })
            .collect();
        for h in readers {
            assert_eq!(h.join().unwrap(), 0, "a reader was refused");
        }
        // A bad argument on an ended flight gets the handle's status.
        assert_eq!(nart_flight_deinit(f), NART_OK);
        assert_eq!(
            nart_flight_digest(f, core::ptr::null_mut()),
            NART_INVALID_HANDLE
        );
    });
}
