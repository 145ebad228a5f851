//! The core's safety limits through the C ABI: plans and knowledge snapshots
//! carry their mission's identity (a message of mission A is refused by
//! mission B of the same grid and UAV count, `NART_WRONG_MISSION`, and
//! accepted by A); a short input that is not a nartplan message is a bad
//! message, not a truncated one; a chain count above the core's 4096 is an
//! error at once (it used to never return).

use core::ffi::c_void;
use core::mem::MaybeUninit;
use nartplan::*;

/// A planner over a 4 x 3 grid of 100 m cells with 2 UAVs and the given `pod`,
/// built, in caller memory `buf`.
unsafe fn planner(buf: &mut Vec<u8>, pod: f32) -> *mut nart_planner {
    unsafe {
        let size = nart_planner_size();
        let align = nart_planner_align();
        *buf = vec![0u8; size + align];
        let off = buf.as_ptr().align_offset(align);
        let mem = buf.as_mut_ptr().add(off) as *mut c_void;
        let mut cfg = MaybeUninit::<nart_mission_config>::uninit();
        assert_eq!(nart_mission_config_default(cfg.as_mut_ptr()), NART_OK);
        let mut cfg = cfg.assume_init();
        cfg.width = 4;
        cfg.height = 3;
        cfg.cell_m = 100.0;
        cfg.pod = pod;
        let mut p: *mut nart_planner = core::ptr::null_mut();
        assert_eq!(nart_planner_init(mem, size, &cfg, &mut p), NART_OK);
        assert_eq!(nart_planner_add_uav(p), NART_OK);
        assert_eq!(nart_planner_add_uav(p), NART_OK);
        assert_eq!(nart_planner_build(p), NART_OK);
        p
    }
}

#[test]
fn messages_of_another_mission_are_refused() {
    unsafe {
        let (mut ba, mut bb) = (Vec::new(), Vec::new());
        let a = planner(&mut ba, 0.63);
        let b = planner(&mut bb, 0.5);
        let mut run = MaybeUninit::<nart_plan_config>::uninit();
        assert_eq!(nart_plan_config_default(run.as_mut_ptr()), NART_OK);
        let mut run = run.assume_init();
        run.seed = 3;
        run.chains = 2;
        run.budget = 40;
        assert_eq!(
            nart_plan(a, &run, None, core::ptr::null_mut()),
            NART_BUDGET_REACHED
        );

        let mut msg = vec![0u8; NART_MESSAGE_MAX_BYTES];
        let mut len = 0usize;
        assert_eq!(
            nart_planner_encode_plan(a, msg.as_mut_ptr(), msg.len(), &mut len),
            NART_OK
        );
        assert_eq!(
            nart_planner_load_plan(b, msg.as_ptr(), len),
            NART_WRONG_MISSION
        );
        assert_eq!(nart_planner_load_plan(a, msg.as_ptr(), len), NART_OK);

        assert_eq!(
            nart_planner_encode_knowledge(a, 0, 5, 0, 0, msg.as_mut_ptr(), msg.len(), &mut len),
            NART_OK
        );
        assert_eq!(
            nart_planner_merge_knowledge(b, 1, msg.as_ptr(), len),
            NART_WRONG_MISSION
        );
        assert_eq!(
            nart_planner_merge_knowledge(a, 1, msg.as_ptr(), len),
            NART_OK
        );

        assert_eq!(nart_planner_deinit(a), NART_OK);
        assert_eq!(nart_planner_deinit(b), NART_OK);
    }
}

#[test]
fn a_short_input_without_the_magic_is_a_bad_message() {
    let mut kind = 0u32;
    unsafe {
        assert_eq!(
            nart_message_kind(b"XXX".as_ptr(), 3, &mut kind),
            NART_BAD_MESSAGE
        );
        // A prefix of the magic may still become a message: wait for more.
        assert_eq!(
            nart_message_kind(b"NAR".as_ptr(), 3, &mut kind),
            NART_TRUNCATED
        );
    }
}

#[test]
fn chain_counts_above_the_maximum_are_refused() {
    unsafe {
        let mut buf = Vec::new();
        let p = planner(&mut buf, 0.63);
        let mut run = MaybeUninit::<nart_plan_config>::uninit();
        assert_eq!(nart_plan_config_default(run.as_mut_ptr()), NART_OK);
        let mut run = run.assume_init();
        run.budget = 10;
        for chains in [4097, u32::MAX] {
            run.chains = chains;
            assert_eq!(
                nart_plan(p, &run, None, core::ptr::null_mut()),
                NART_CAPACITY_EXCEEDED,
                "{chains} chains"
            );
        }
        // 4096 chains with a budget of 10: only chains 0..10 run.
        run.chains = 4096;
        let mut calls = 0u64;
        unsafe extern "C" fn count(user: *mut c_void, _done: u64, total: u64) -> i32 {
            assert_eq!(total, 10);
            unsafe { *(user as *mut u64) += 1 };
            1
        }
        assert_eq!(
            nart_plan(p, &run, Some(count), &mut calls as *mut u64 as *mut c_void),
            NART_BUDGET_REACHED
        );
        assert!(calls >= 1);
        assert_eq!(nart_planner_deinit(p), NART_OK);
    }
}
