//! The C API under random call sequences, in one process: the `extern "C"`
//! functions of nartplan-ffi called through their C signatures with random
//! arguments (NULL and misaligned pointers, short buffers, wrong states,
//! NaN, huge lengths). Every call returns a documented status, and the
//! planner's last error matches it: empty after a success, a text after a
//! failure. No crash, no leak (cargo fuzz builds with ASan).
//!
//! The arrays the fuzzer passes are always as long as the length it gives,
//! or the length is above the documented capacity bound (which the library
//! refuses before reading): a C caller lying about a length is out of scope.
#![no_main]

use arbitrary::Arbitrary;
use core::ffi::c_char;
use core::ptr::{null, null_mut};
use libfuzzer_sys::fuzz_target;
use nartplan::*;

/// A pointer argument: valid, NULL or one byte off its alignment.
#[derive(Arbitrary, Debug, Clone, Copy)]
enum Ptr {
    Valid,
    Null,
    Misaligned,
}

/// A length argument: small (within the buffer), or huge.
#[derive(Arbitrary, Debug, Clone, Copy)]
enum Len {
    Small(u16),
    Huge,
    Max,
}

#[derive(Arbitrary, Debug)]
enum Op {
    Reinit {
        width: u8,
        height: u8,
        use_case: u8,
    },
    ValidMask {
        n: Len,
        ptr: Ptr,
        fill: u8,
    },
    ClearMask,
    PocUniform(f32),
    PocMap {
        n: Len,
        ptr: Ptr,
        value: f32,
        total: f32,
    },
    PocGaussians {
        n: Len,
        ptr: Ptr,
        g: [f32; 4],
        total: f32,
    },
    Weights(f32, f32),
    UseCase(u32),
    RoleBased(u32),
    Reward(u32),
    RadioProfile(u8),
    Radio(Ptr),
    Cooperation(Ptr),
    AddAgent {
        kind: u32,
        has_cell: u32,
        x: i32,
        y: i32,
        ptr: Ptr,
    },
    AddUav,
    AddUavAt(i8, i8),
    AddStatic(i8, i8),
    AddMobile,
    ClearAgents,
    AddAoi(i8, i8),
    ClearAoi,
    Build,
    Plan {
        budget: u16,
        chains: u8,
        seed: u64,
        alpha: f32,
        ptr: Ptr,
    },
    SetPlan {
        cells: Vec<u16>,
        lens: Vec<u8>,
        n_paths: Len,
        ptr: Ptr,
    },
    UavCount(Ptr),
    Objective(Ptr),
    PathCells {
        uav: u8,
        cap: u16,
        buf: Ptr,
        len: Ptr,
    },
    Waypoints {
        uav: u8,
        cap: u16,
        buf: Ptr,
        len: Ptr,
    },
    Evaluate(Ptr),
    EncodeMission {
        compact: u32,
        cap: u16,
        out: Ptr,
        len: Ptr,
    },
    EncodePlan {
        cap: u16,
        out: Ptr,
        len: Ptr,
    },
    EncodeKnowledge {
        agent: u32,
        step: u32,
        etd: u32,
        relay: u32,
        cap: u16,
        out: Ptr,
    },
    /// Loads the last encoded message, perhaps damaged at one byte, perhaps cut.
    Load {
        what: u8,
        flip: Option<(u16, u8)>,
        len: Len,
        agent: u32,
    },
    MessageKind {
        len: Len,
        ptr: Ptr,
    },
    KnowledgeAt(u16),
    UavStateAt {
        uav: u8,
        s0: u16,
        out: Ptr,
    },
    MissionInfo(Ptr),
    AgentKind {
        agent: u8,
        out: Ptr,
    },
    StateFromPosition {
        x: f32,
        y: f32,
        deg: f32,
        energy: f32,
        out: Ptr,
    },
    StateFromCell {
        x: i32,
        y: i32,
        deg: f32,
        energy: f32,
        out: Ptr,
    },
    AllMeet {
        s0: u16,
        n_states: u8,
        n_last: u8,
        n_visits: Len,
        visits: Ptr,
        lost: u8,
    },
    Replan {
        budget: u16,
        knowledge_agent: i32,
        poc: Option<f32>,
    },
    LastError {
        cap: u8,
        ptr: Ptr,
    },
    NullPlanner(u8),
}

/// Buffers as long as any length the fuzzer gives within the capacities,
/// over-aligned, so that `Misaligned` is one byte into them.
#[repr(C, align(16))]
struct Bufs {
    bytes: [u8; NART_MESSAGE_MAX_BYTES + 16],
    floats: [f32; NART_MAX_CELLS + 4],
    cells: [u16; NART_MAX_AGENTS * NART_MAX_STEPS + 8],
    words: [usize; NART_MAX_AGENTS + 4],
    gaussians: [nart_gaussian; NART_MAX_GAUSSIANS + 1],
    waypoints: [nart_waypoint; NART_MAX_STEPS + 1],
    states: [nart_uav_state; NART_MAX_AGENTS + 1],
    last: [nart_last_exchange; NART_MAX_AGENTS + 1],
    visits: [u16; NART_MAX_CELLS + 1],
    msg: [u8; NART_MESSAGE_MAX_BYTES],
    msg_len: usize,
    scratch: *mut nart_replan_scratch,
    rv: Option<nart_rendezvous>,
}

fn ptr<T>(sel: Ptr, p: *mut T) -> *mut T {
    match sel {
        Ptr::Valid => p,
        Ptr::Null => null_mut(),
        Ptr::Misaligned if core::mem::align_of::<T>() > 1 => {
            p.cast::<u8>().wrapping_add(1).cast::<T>()
        }
        Ptr::Misaligned => null_mut(),
    }
}

/// A length: `Small` within `max` (the buffer), or a huge one.
fn len(sel: Len, max: usize) -> usize {
    match sel {
        Len::Small(n) => n as usize % (max + 1),
        Len::Huge => max + 1 + (1 << 20),
        Len::Max => usize::MAX,
    }
}

fn documented(s: nart_status) -> bool {
    ALL_STATUSES.contains(&s)
}

/// The planner's last error (a read that must succeed on a live planner).
fn last_error(p: *const nart_planner) -> ([u8; NART_ERROR_CAPACITY], usize) {
    let mut buf = [0u8; NART_ERROR_CAPACITY];
    // SAFETY: `p` is a live planner; `buf` has NART_ERROR_CAPACITY bytes.
    let s = unsafe { nart_planner_last_error(p, buf.as_mut_ptr().cast::<c_char>(), buf.len()) };
    assert_eq!(s, NART_OK, "nart_planner_last_error on a live planner");
    let n = buf.iter().position(|&b| b == 0).expect("NUL-terminated");
    (buf, n)
}

/// The status is documented and the last error agrees with it.
fn checked(p: *const nart_planner, what: &Op, s: nart_status) {
    assert!(documented(s), "{what:?}: undocumented status {s}");
    assert_ne!(s, NART_PANIC, "{what:?}: a panic was caught");
    let (buf, n) = last_error(p);
    if nart_status_is_ok(s) == 1 {
        assert_eq!(
            n,
            0,
            "{what:?}: success {s} left a last error: {:?}",
            &buf[..n]
        );
    } else {
        assert!(n > 0, "{what:?}: failure {s} without a last error");
    }
}

fn new_planner(width: u32, height: u32, use_case: u32) -> *mut nart_planner {
    let mut cfg = default_mission();
    cfg.width = width;
    cfg.height = height;
    cfg.cooperation.use_case = use_case;
    let mut p = null_mut();
    // SAFETY: valid pointers to locals.
    let s = unsafe { nart_planner_new(&cfg, &mut p) };
    if s != NART_OK {
        let mut d = default_mission();
        d.width = 6;
        d.height = 6;
        // SAFETY: as above.
        assert_eq!(unsafe { nart_planner_new(&d, &mut p) }, NART_OK);
    }
    p
}

fuzz_target!(|ops: Vec<Op>| {
    let mut b: Box<Bufs> = Box::new(Bufs {
        bytes: [0; NART_MESSAGE_MAX_BYTES + 16],
        floats: [0.01; NART_MAX_CELLS + 4],
        cells: [0; NART_MAX_AGENTS * NART_MAX_STEPS + 8],
        words: [0; NART_MAX_AGENTS + 4],
        gaussians: [nart_gaussian {
            x: 0.0,
            y: 0.0,
            sigma: 1.0,
            weight: 1.0,
        }; NART_MAX_GAUSSIANS + 1],
        waypoints: [nart_waypoint::default(); NART_MAX_STEPS + 1],
        states: [nart_uav_state::default(); NART_MAX_AGENTS + 1],
        last: [nart_last_exchange::default(); NART_MAX_AGENTS + 1],
        visits: [0; NART_MAX_CELLS + 1],
        msg: [0; NART_MESSAGE_MAX_BYTES],
        msg_len: 0,
        scratch: null_mut(),
        rv: None,
    });
    let mut p = new_planner(6, 6, NART_USE_CASE_MUG);
    let scratch_layout = std::alloc::Layout::from_size_align(
        nart_replan_scratch_size(),
        nart_replan_scratch_align(),
    )
    .expect("scratch layout");
    // SAFETY: a nonzero size.
    let scratch_mem = unsafe { std::alloc::alloc_zeroed(scratch_layout) };
    // SAFETY: memory of the scratch's size and alignment, used for nothing else.
    let s = unsafe {
        nart_replan_scratch_init(scratch_mem.cast(), scratch_layout.size(), &mut b.scratch)
    };
    assert_eq!(s, NART_OK);

    for op in ops.iter().take(64) {
        // SAFETY (every call): `p` is a live planner; every pointer is NULL,
        // misaligned (refused before use) or into `b`'s buffers, with a
        // length within them or above the documented bound.
        let s = unsafe {
            match *op {
                Op::Reinit {
                    width,
                    height,
                    use_case,
                } => {
                    assert_eq!(nart_planner_free(p), NART_OK);
                    b.rv = None;
                    p = new_planner(
                        u32::from(width % 40) + 1,
                        u32::from(height % 40) + 1,
                        u32::from(use_case % 8),
                    );
                    NART_OK
                }
                Op::ValidMask { n, ptr: sel, fill } => {
                    b.bytes.fill(fill % 3);
                    nart_planner_set_valid_mask(
                        p,
                        ptr(sel, b.bytes.as_mut_ptr()),
                        len(n, NART_MAX_CELLS),
                    )
                }
                Op::ClearMask => nart_planner_clear_valid_mask(p),
                Op::PocUniform(t) => nart_planner_set_poc_uniform(p, t),
                Op::PocMap {
                    n,
                    ptr: sel,
                    value,
                    total,
                } => {
                    b.floats.fill(value);
                    nart_planner_set_poc_map(
                        p,
                        ptr(sel, b.floats.as_mut_ptr()),
                        len(n, NART_MAX_CELLS),
                        total,
                    )
                }
                Op::PocGaussians {
                    n,
                    ptr: sel,
                    g,
                    total,
                } => {
                    let c = nart_gaussian {
                        x: g[0],
                        y: g[1],
                        sigma: g[2],
                        weight: g[3],
                    };
                    b.gaussians.fill(c);
                    nart_planner_set_poc_gaussians(
                        p,
                        ptr(sel, b.gaussians.as_mut_ptr()),
                        len(n, NART_MAX_GAUSSIANS),
                        total,
                    )
                }
                Op::Weights(w1, w2) => nart_planner_set_weights(p, w1, w2),
                Op::UseCase(u) => nart_planner_set_use_case(p, u),
                Op::RoleBased(v) => nart_planner_set_role_based(p, v),
                Op::Reward(v) => nart_planner_set_reward(p, v),
                Op::RadioProfile(i) => {
                    let names: [&core::ffi::CStr; 4] = [c"rfd900x", c"lora-sf7", c"none", c""];
                    nart_planner_set_radio_profile(p, names[i as usize % 4].as_ptr())
                }
                Op::Radio(sel) => {
                    let mut r = [default_radio(); 2];
                    nart_planner_set_radio(p, ptr(sel, r.as_mut_ptr()))
                }
                Op::Cooperation(sel) => {
                    let mut c = [default_cooperation(); 2];
                    nart_planner_set_cooperation(p, ptr(sel, c.as_mut_ptr()))
                }
                Op::AddAgent {
                    kind,
                    has_cell,
                    x,
                    y,
                    ptr: sel,
                } => {
                    let mut a = [nart_agent_spec {
                        kind,
                        has_cell,
                        x,
                        y,
                    }; 2];
                    nart_planner_add_agent(p, ptr(sel, a.as_mut_ptr()))
                }
                Op::AddUav => nart_planner_add_uav(p),
                Op::AddUavAt(x, y) => nart_planner_add_uav_at(p, x.into(), y.into()),
                Op::AddStatic(x, y) => nart_planner_add_static_entity(p, x.into(), y.into()),
                Op::AddMobile => nart_planner_add_mobile_entity(p),
                Op::ClearAgents => nart_planner_clear_agents(p),
                Op::AddAoi(x, y) => nart_planner_add_aoi_vertex(p, x.into(), y.into()),
                Op::ClearAoi => nart_planner_clear_aoi(p),
                Op::Build => nart_planner_build(p),
                Op::Plan {
                    budget,
                    chains,
                    seed,
                    alpha,
                    ptr: sel,
                } => {
                    let mut c = [default_plan_config(); 2];
                    c[0].budget = u64::from(budget % 2000) + 1;
                    c[0].chains = u32::from(chains % 3);
                    c[0].seed = seed;
                    if alpha.is_nan() || alpha < 0.5 {
                        c[0].schedule.alpha = alpha;
                    }
                    nart_plan(p, ptr(sel, c.as_mut_ptr()), None, null_mut())
                }
                Op::SetPlan {
                    ref cells,
                    ref lens,
                    n_paths,
                    ptr: sel,
                } => {
                    let n = len(n_paths, NART_MAX_AGENTS).min(lens.len().max(NART_MAX_AGENTS + 1));
                    let mut total = 0usize;
                    for (i, w) in b.words.iter_mut().enumerate() {
                        *w = lens
                            .get(i)
                            .map_or(0, |&l| l as usize % (NART_MAX_STEPS + 2));
                        if i < n.min(NART_MAX_AGENTS) {
                            total += *w;
                        }
                    }
                    for (i, c) in b.cells.iter_mut().enumerate() {
                        *c = cells.get(i % cells.len().max(1)).copied().unwrap_or(0);
                    }
                    let _ = total;
                    nart_set_plan(p, ptr(sel, b.cells.as_mut_ptr()), b.words.as_ptr(), n)
                }
                Op::UavCount(sel) => nart_planner_uav_count(p, ptr(sel, b.words.as_mut_ptr())),
                Op::Objective(sel) => {
                    let mut o = [nart_objective::default(); 2];
                    nart_planner_objective(p, ptr(sel, o.as_mut_ptr()))
                }
                Op::PathCells {
                    uav,
                    cap,
                    buf,
                    len: l,
                } => nart_path_cells(
                    p,
                    uav as usize % (NART_MAX_AGENTS + 2),
                    ptr(buf, b.cells.as_mut_ptr()),
                    cap as usize % (NART_MAX_STEPS + 1),
                    ptr(l, b.words.as_mut_ptr()),
                ),
                Op::Waypoints {
                    uav,
                    cap,
                    buf,
                    len: l,
                } => nart_path_waypoints(
                    p,
                    uav as usize % (NART_MAX_AGENTS + 2),
                    ptr(buf, b.waypoints.as_mut_ptr()),
                    cap as usize % (NART_MAX_STEPS + 1),
                    ptr(l, b.words.as_mut_ptr()),
                ),
                Op::Evaluate(sel) => {
                    let mut m = Box::new([nart_metrics::default(); 2]);
                    nart_evaluate(p, ptr(sel, m.as_mut_ptr()))
                }
                Op::EncodeMission {
                    compact,
                    cap,
                    out,
                    len: l,
                } => {
                    let cap = cap as usize % (NART_MESSAGE_MAX_BYTES + 1);
                    let s = nart_planner_encode_mission(
                        p,
                        compact % 3,
                        ptr(out, b.bytes.as_mut_ptr()),
                        cap,
                        ptr(l, b.words.as_mut_ptr()),
                    );
                    if s == NART_OK {
                        b.msg_len = b.words[0];
                        b.msg[..b.msg_len].copy_from_slice(&b.bytes[..b.msg_len]);
                    }
                    s
                }
                Op::EncodePlan { cap, out, len: l } => {
                    let cap = cap as usize % (NART_MESSAGE_MAX_BYTES + 1);
                    let s = nart_planner_encode_plan(
                        p,
                        ptr(out, b.bytes.as_mut_ptr()),
                        cap,
                        ptr(l, b.words.as_mut_ptr()),
                    );
                    if s == NART_OK {
                        b.msg_len = b.words[0];
                        b.msg[..b.msg_len].copy_from_slice(&b.bytes[..b.msg_len]);
                    }
                    s
                }
                Op::EncodeKnowledge {
                    agent,
                    step,
                    etd,
                    relay,
                    cap,
                    out,
                } => {
                    let cap = cap as usize % (NART_MESSAGE_MAX_BYTES + 1);
                    let s = nart_planner_encode_knowledge(
                        p,
                        agent % 10,
                        step % 300,
                        etd % 300,
                        relay % 300,
                        ptr(out, b.bytes.as_mut_ptr()),
                        cap,
                        b.words.as_mut_ptr(),
                    );
                    if s == NART_OK {
                        b.msg_len = b.words[0];
                        b.msg[..b.msg_len].copy_from_slice(&b.bytes[..b.msg_len]);
                    }
                    s
                }
                Op::Load {
                    what,
                    flip,
                    len: l,
                    agent,
                } => {
                    let mut m = b.msg;
                    if let Some((at, x)) = flip {
                        if b.msg_len > 0 {
                            m[at as usize % b.msg_len] ^= x;
                        }
                    }
                    let n = match l {
                        Len::Small(k) if b.msg_len > 0 => {
                            b.msg_len - (k as usize % b.msg_len.min(8))
                        }
                        Len::Small(_) => 0,
                        other => len(other, NART_MESSAGE_MAX_BYTES),
                    };
                    match what % 3 {
                        0 => nart_planner_load_mission(p, m.as_ptr(), n),
                        1 => nart_planner_load_plan(p, m.as_ptr(), n),
                        _ => nart_planner_merge_knowledge(p, agent % 10, m.as_ptr(), n),
                    }
                }
                Op::MessageKind { len: l, ptr: sel } => {
                    let mut k = [0u32; 2];
                    let n = len(l, b.msg_len);
                    let s = nart_message_kind(b.msg.as_ptr(), n, ptr(sel, k.as_mut_ptr()));
                    assert!(documented(s), "nart_message_kind: {s}");
                    continue; // no planner: no last error to compare
                }
                Op::KnowledgeAt(step) => nart_planner_knowledge_at(p, step),
                Op::UavStateAt { uav, s0, out } => nart_uav_state_at(
                    p,
                    uav as usize % (NART_MAX_AGENTS + 2),
                    s0 % 300,
                    ptr(out, b.states.as_mut_ptr()),
                ),
                Op::MissionInfo(sel) => {
                    let mut i = [nart_mission_info::default(); 2];
                    nart_planner_mission_info(p, ptr(sel, i.as_mut_ptr()))
                }
                Op::AgentKind { agent, out } => {
                    let mut k = [0u32; 2];
                    nart_planner_agent_kind(p, agent as usize % 12, ptr(out, k.as_mut_ptr()))
                }
                Op::StateFromPosition {
                    x,
                    y,
                    deg,
                    energy,
                    out,
                } => nart_uav_state_from_position(
                    p,
                    x,
                    y,
                    deg,
                    energy,
                    ptr(out, b.states.as_mut_ptr()),
                ),
                Op::StateFromCell {
                    x,
                    y,
                    deg,
                    energy,
                    out,
                } => {
                    nart_uav_state_from_cell(p, x, y, deg, energy, ptr(out, b.states.as_mut_ptr()))
                }
                Op::AllMeet {
                    s0,
                    n_states,
                    n_last,
                    n_visits,
                    visits,
                    lost,
                } => {
                    let mut rv = [nart_rendezvous_default_value(); 2];
                    let s = nart_planner_rendezvous_all_meet(
                        p,
                        s0 % 300,
                        b.states.as_mut_ptr(),
                        n_states as usize % (NART_MAX_AGENTS + 1),
                        b.last.as_mut_ptr(),
                        n_last as usize % (NART_MAX_AGENTS + 1),
                        ptr(visits, b.visits.as_mut_ptr()),
                        len(n_visits, NART_MAX_CELLS),
                        rv.as_mut_ptr(),
                    );
                    if s == NART_OK {
                        let n = rv[0].n_states;
                        if n > 0 {
                            b.states[lost as usize % n].flying = u8::from(lost >= 128);
                        }
                        b.rv = Some(rv[0]);
                    }
                    s
                }
                Op::Replan {
                    budget,
                    knowledge_agent,
                    poc,
                } => {
                    let mut rv = b.rv.unwrap_or_else(nart_rendezvous_default_value);
                    rv.knowledge_agent = knowledge_agent % 10;
                    if rv.knowledge_agent >= 0 {
                        rv.visits = null();
                        rv.n_visits = 0;
                    }
                    if let Some(v) = poc {
                        b.floats.fill(v);
                        rv.poc = b.floats.as_ptr();
                        rv.n_poc = rv.n_visits;
                    }
                    let mut c = default_plan_config();
                    c.budget = u64::from(budget % 1000) + 1;
                    c.chains = 1;
                    let mut r = nart_replan_result::default();
                    nart_replan(p, b.scratch, &rv, &c, None, null_mut(), &mut r)
                }
                Op::LastError { cap, ptr: sel } => {
                    let mut t = [0u8; 300];
                    let (before, n) = last_error(p);
                    let s = nart_planner_last_error(
                        p,
                        ptr(sel, t.as_mut_ptr()).cast::<c_char>(),
                        cap as usize,
                    );
                    assert!(documented(s));
                    // It neither sets nor clears the last error.
                    let (after, m) = last_error(p);
                    assert_eq!(&before[..n], &after[..m]);
                    continue;
                }
                Op::NullPlanner(i) => {
                    // Refused before the planner is touched: its last error stays.
                    let (before, n) = last_error(p);
                    let mut k = 0usize;
                    let s = match i % 4 {
                        0 => nart_planner_build(null_mut()),
                        1 => nart_planner_uav_count(null(), &mut k),
                        2 => nart_planner_deinit(p), // a heap planner: refused
                        _ => nart_planner_free(p.cast::<u8>().wrapping_add(16).cast()),
                    };
                    assert!(documented(s) && nart_status_is_ok(s) == 0, "{op:?}: {s}");
                    let (after, m) = last_error(p);
                    if i % 4 != 2 {
                        assert_eq!(&before[..n], &after[..m]);
                    }
                    continue;
                }
            }
        };
        checked(p, op, s);
    }

    // SAFETY: the live scratch and planner of this run, ended once each.
    unsafe {
        assert_eq!(nart_replan_scratch_deinit(b.scratch), NART_OK);
        std::alloc::dealloc(scratch_mem, scratch_layout);
        assert_eq!(nart_planner_free(p), NART_OK);
    }
});

/// `nart_rendezvous_default` as a value.
fn nart_rendezvous_default_value() -> nart_rendezvous {
    let mut rv = core::mem::MaybeUninit::<nart_rendezvous>::uninit();
    // SAFETY: a valid out-pointer; the function fills every field on NART_OK.
    unsafe {
        assert_eq!(nart_rendezvous_default(rv.as_mut_ptr()), NART_OK);
        rv.assume_init()
    }
}
