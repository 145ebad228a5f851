//! The in-flight C API (`nart_flight_*`) under random call sequences: a
//! small mission (6 x 6 cells of 200 m, 2 or 3 UAVs, MUG) planned through
//! the C API with a small budget, one flight agent per UAV plus a twin of
//! UAV 0's, all in caller memory; then arbitrary operations (`Op` in
//! `fuzz/src/flight.rs`): observations at any step, knowledge messages and
//! plan deltas, meetings with genuine, mutated (bit flips, cuts, appended
//! bytes, stale messages, resealed payloads, another mission's, the
//! planner's version-2 snapshots, other kinds) and arbitrary messages, NULL,
//! misaligned and zeroed handles, short and huge lengths and counts, NaN and
//! out-of-range replan configurations, calls after `nart_flight_deinit`,
//! planners without a mission or of another mission.
//!
//! After every call:
//! - the status is one the header documents for the function (the tables
//!   below), never `NART_PANIC`;
//! - the last error (the flight's, or the planner's for `nart_flight_init`
//!   and `nart_flight_meet`) is empty after a success and a text after a
//!   failure; `nart_flight_meet` leaves the flight's own last error alone;
//! - a failed call leaves the flight as it was: digest, every path and its
//!   revision, and the knowledge message (which carries the whole knowledge,
//!   the step and the last exchanges) before and after are equal, and
//!   outputs are untouched (but the needed length of `NART_BUFFER_TOO_SMALL`).
//!   The header's one exception: a meeting whose replan fails keeps its
//!   merge, so then only the merge's effects are allowed (no revision goes
//!   down, a path changes only with a higher revision, the UAV's own path
//!   and revision stay);
//! - the twin, given every call UAV 0's flight gets (same arguments, same
//!   messages, the same planner), returns the same status and outputs and
//!   holds the same state;
//! - a genuine meeting (`Op::MeetAll`: every member's knowledge, then every
//!   member's delta for the others, then every member meets with all of
//!   them) among members that hold no hidden conflict (equal revisions,
//!   equal paths) ends with equal digests (README, "In flight: meetings,
//!   revisions, agreement").
//!
//! The arrays passed are as long as the lengths given, or the length is
//! above the documented bound (refused before reading), as in `c_api`.
#![no_main]

use core::ffi::{c_char, c_void};
use core::ptr::{null, null_mut};
use libfuzzer_sys::fuzz_target;
use nartplan::*;
use nartplan_core::wire::{CRC_BYTES, HEADER_BYTES};
use nartplan_fuzz::flight::{
    Input, Len, Members, Msg, Mutation, Op, Planner, Ptr, Replan, Step, Who,
};
use std::alloc::Layout;
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};
use std::sync::OnceLock;

/// How often the stronger checks ran (printed with `NART_FUZZ_STATS=1`):
/// genuine meetings whose digests were compared, meetings with a busy
/// planner, meetings that failed after their merge.
static AGREED: AtomicUsize = AtomicUsize::new(0);
static BUSY: AtomicUsize = AtomicUsize::new(0);
static KEPT_MERGE: AtomicUsize = AtomicUsize::new(0);

// The statuses each function's documentation lists (include/nartplan.h).
const INIT: &[nart_status] = &[
    NART_OK,
    NART_NULL_POINTER,
    NART_BUFFER_TOO_SMALL,
    NART_BAD_ALIGNMENT,
    NART_INVALID_HANDLE,
    NART_WRONG_STATE,
    NART_OUT_OF_RANGE,
];
const DEINIT: &[nart_status] = &[
    NART_OK,
    NART_NULL_POINTER,
    NART_BAD_ALIGNMENT,
    NART_INVALID_HANDLE,
    NART_WRONG_STATE,
];
const OBSERVE: &[nart_status] = &[
    NART_OK,
    NART_NULL_POINTER,
    NART_BAD_ALIGNMENT,
    NART_INVALID_HANDLE,
    NART_WRONG_STATE,
    NART_OUT_OF_RANGE,
];
const KNOWLEDGE: &[nart_status] = &[
    NART_OK,
    NART_NULL_POINTER,
    NART_BAD_ALIGNMENT,
    NART_INVALID_HANDLE,
    NART_WRONG_STATE,
    NART_BUFFER_TOO_SMALL,
];
const DELTA: &[nart_status] = &[
    NART_OK,
    NART_NULL_POINTER,
    NART_BAD_ALIGNMENT,
    NART_INVALID_HANDLE,
    NART_WRONG_STATE,
    NART_CAPACITY_EXCEEDED,
    NART_TRUNCATED,
    NART_BAD_CRC,
    NART_WRONG_KIND,
    NART_BAD_MESSAGE,
    NART_WRONG_MISSION,
    NART_INVALID_ARGUMENT,
    NART_BUFFER_TOO_SMALL,
];
const MEET: &[nart_status] = &[
    NART_OK,
    NART_BUDGET_REACHED,
    NART_NULL_POINTER,
    NART_BAD_ALIGNMENT,
    NART_INVALID_HANDLE,
    NART_WRONG_STATE,
    NART_WRONG_MISSION,
    NART_OUT_OF_RANGE,
    NART_INVALID_ARGUMENT,
    NART_CAPACITY_EXCEEDED,
    NART_INVALID_MISSION,
    NART_TRUNCATED,
    NART_BAD_CRC,
    NART_WRONG_KIND,
    NART_BAD_MESSAGE,
];
const PATH_CELLS: &[nart_status] = &[
    NART_OK,
    NART_NULL_POINTER,
    NART_BAD_ALIGNMENT,
    NART_INVALID_HANDLE,
    NART_WRONG_STATE,
    NART_OUT_OF_RANGE,
    NART_BUFFER_TOO_SMALL,
];
const DIGEST: &[nart_status] = &[
    NART_OK,
    NART_NULL_POINTER,
    NART_BAD_ALIGNMENT,
    NART_INVALID_HANDLE,
    NART_WRONG_STATE,
];
const REVISION: &[nart_status] = &[
    NART_OK,
    NART_NULL_POINTER,
    NART_BAD_ALIGNMENT,
    NART_INVALID_HANDLE,
    NART_WRONG_STATE,
    NART_OUT_OF_RANGE,
];
const LAST_ERROR: &[nart_status] = &[
    NART_OK,
    NART_NULL_POINTER,
    NART_BAD_ALIGNMENT,
    NART_INVALID_HANDLE,
    NART_WRONG_STATE,
    NART_BUFFER_TOO_SMALL,
];
const MESSAGE_KIND: &[nart_status] = &[
    NART_OK,
    NART_NULL_POINTER,
    NART_BAD_ALIGNMENT,
    NART_TRUNCATED,
    NART_BAD_MESSAGE,
    NART_BAD_CRC,
];
/// The kinds `nart_message_kind` documents.
const KINDS: &[u32] = &[
    NART_MESSAGE_KIND_MISSION,
    NART_MESSAGE_KIND_MISSION_COMPACT,
    NART_MESSAGE_KIND_PLAN,
    NART_MESSAGE_KIND_KNOWLEDGE,
    NART_MESSAGE_KIND_PLAN_DELTA,
];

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

/// The text of a last error read with `read` (which must succeed).
fn text(read: impl FnOnce(*mut c_char, usize) -> nart_status) -> Vec<u8> {
    let mut buf = [0u8; NART_ERROR_CAPACITY];
    let s = read(buf.as_mut_ptr().cast(), buf.len());
    assert_eq!(s, NART_OK, "reading a last error");
    let n = buf.iter().position(|&b| b == 0).expect("NUL-terminated");
    buf[..n].to_vec()
}

fn flight_error(f: *const nart_flight) -> Vec<u8> {
    // SAFETY: `f` is a live flight; the buffer is as long as given.
    text(|b, n| unsafe { nart_flight_last_error(f, b, n) })
}

fn planner_error(p: *const nart_planner) -> Vec<u8> {
    // SAFETY: `p` is a live planner; the buffer is as long as given.
    text(|b, n| unsafe { nart_planner_last_error(p, b, n) })
}

/// The last error agrees with the status.
fn agrees(function: &str, op: &Op, s: nart_status, error: &[u8]) {
    if ok(s) {
        assert!(
            error.is_empty(),
            "{function} ({op:?}): success {s} left a last error {:?}",
            String::from_utf8_lossy(error)
        );
    } else {
        assert!(
            !error.is_empty(),
            "{function} ({op:?}): failure {s} without a last error"
        );
    }
}

/// Everything a flight shows: digest, paths, revisions, knowledge message.
#[derive(Clone, Debug, PartialEq)]
struct Snap {
    digest: u64,
    revs: Vec<u32>,
    paths: Vec<Vec<u16>>,
    knowledge: Vec<u8>,
}

/// Reads a live flight's state (every read must succeed).
fn snap(f: *mut nart_flight, n_uavs: usize) -> Snap {
    // SAFETY (every call): `f` is a live flight; buffers as long as given.
    unsafe {
        let mut digest = 0u64;
        assert_eq!(nart_flight_digest(f, &mut digest), NART_OK);
        let mut revs = Vec::new();
        let mut paths = Vec::new();
        for u in 0..n_uavs {
            let mut r = 0u32;
            assert_eq!(nart_flight_revision(f, u, &mut r), NART_OK);
            revs.push(r);
            let mut cells = vec![0u16; NART_MAX_STEPS];
            let mut len = 0usize;
            assert_eq!(
                nart_flight_path_cells(f, u, cells.as_mut_ptr(), cells.len(), &mut len),
                NART_OK
            );
            cells.truncate(len);
            paths.push(cells);
        }
        let mut k = vec![0u8; NART_KNOWLEDGE_MAX_BYTES];
        let mut n = 0usize;
        assert_eq!(
            nart_flight_knowledge_message(f, k.as_mut_ptr(), k.len(), &mut n),
            NART_OK
        );
        k.truncate(n);
        Snap {
            digest,
            revs,
            paths,
            knowledge: k,
        }
    }
}

/// What a merge may change (a meeting whose replan failed): no revision goes
/// down, a path changes only with a higher revision, the flight's own path
/// and revision stay.
fn merge_only(before: &Snap, after: &Snap, uav: usize, what: &str) {
    assert_eq!(
        before.revs[uav], after.revs[uav],
        "{what}: own revision changed"
    );
    assert_eq!(
        before.paths[uav], after.paths[uav],
        "{what}: own path changed"
    );
    for u in 0..before.revs.len() {
        assert!(
            after.revs[u] >= before.revs[u],
            "{what}: revision of uav{u} went down"
        );
        if after.revs[u] == before.revs[u] {
            assert_eq!(
                before.paths[u], after.paths[u],
                "{what}: path of uav{u} changed at its revision"
            );
        }
    }
}

/// A flight-only call as `Ctx::flight_call` makes it: on the buffers, the
/// flight, and its state before (when live); returns the status and what it wrote.
type FlightCall<'a> =
    dyn FnMut(&mut Bufs, *mut nart_flight, Option<&Snap>) -> (nart_status, Vec<u8>) + 'a;

/// One flight slot: caller memory, the handle, and what the harness knows.
struct Slot {
    /// `nart_flight_size() + 16` bytes aligned to 16.
    mem: *mut u8,
    live: bool,
    /// The UAV it flies.
    uav: usize,
    /// The next step to observe.
    next: u16,
    /// Its knowledge messages and deltas, oldest first (at most 4 each).
    know: Vec<Vec<u8>>,
    delta: Vec<Vec<u8>>,
}

fn flight_layout() -> Layout {
    Layout::from_size_align(nart_flight_size() + 16, 16).expect("flight layout")
}

/// Messages of another mission of the same shape (6 x 6, `n` UAVs, MUG,
/// another cell size): a knowledge message and a delta with an entry.
struct Other {
    knowledge: Vec<u8>,
    delta: Vec<u8>,
}

static OTHER: OnceLock<[Other; 2]> = OnceLock::new();

fn mission_config(cell_m: f32) -> nart_mission_config {
    let mut cfg = default_mission();
    cfg.width = 6;
    cfg.height = 6;
    cfg.cell_m = cell_m;
    cfg.cooperation.use_case = NART_USE_CASE_MUG;
    cfg
}

/// A built planner of `n` UAVs with cells of `cell_m`, planned with `seed`
/// when `plan`.
fn planner(n: usize, cell_m: f32, seed: u64, plan: bool) -> *mut nart_planner {
    let cfg = mission_config(cell_m);
    let mut p = null_mut();
    // SAFETY (every call): valid pointers to locals; `p` live after `new`.
    unsafe {
        assert_eq!(nart_planner_new(&cfg, &mut p), NART_OK);
        for _ in 0..n {
            assert_eq!(nart_planner_add_uav(p), NART_OK);
        }
        assert_eq!(nart_planner_build(p), NART_OK);
        if plan {
            let mut run = default_plan_config();
            run.budget = 300;
            run.chains = 1;
            run.seed = seed;
            assert!(ok(nart_plan(p, &run, None, null_mut())));
        }
    }
    p
}

fn replan_config(r: &Replan) -> nart_plan_config {
    let mut c = default_plan_config();
    c.budget = u64::from(r.budget % 64) + 1;
    c.chains = match r.chains % 8 {
        0 => 0,
        7 => NART_MAX_CHAINS as u32 + 1,
        k => u32::from(k % 2) + 1,
    };
    if let Some(a) = r.alpha {
        if a.is_nan() || a < 0.99 {
            c.schedule.alpha = a;
        }
    }
    if let Some(t) = r.t_init {
        c.schedule.t_init = t;
    }
    c
}

fn other() -> &'static [Other; 2] {
    OTHER.get_or_init(|| {
        [2, 3].map(|n| {
            let p = planner(n, 150.0, 7, true);
            let layout = flight_layout();
            // SAFETY (every call): memory of the flight's layout, used for
            // nothing else; buffers as long as given; ended before freed.
            unsafe {
                let mem = [std::alloc::alloc(layout), std::alloc::alloc(layout)];
                let mut f = [null_mut(); 2];
                for u in 0..2 {
                    let s = nart_flight_init(mem[u].cast(), layout.size(), p, u, &mut f[u]);
                    assert_eq!(s, NART_OK);
                    assert_eq!(nart_flight_observe(f[u], 0), NART_OK);
                }
                let c = replan_config(&Replan {
                    budget: 50,
                    chains: 1,
                    alpha: None,
                    t_init: None,
                });
                let mut mt = nart_flight_meeting::default();
                let s = nart_flight_meet(f[0], p, 0, 1, null(), null(), 0, &c, &mut mt);
                assert!(ok(s));
                let mut knowledge = vec![0u8; NART_KNOWLEDGE_MAX_BYTES];
                let mut kn = 0;
                let s = nart_flight_knowledge_message(
                    f[1],
                    knowledge.as_mut_ptr(),
                    knowledge.len(),
                    &mut kn,
                );
                assert_eq!(s, NART_OK);
                knowledge.truncate(kn);
                let mut delta = vec![0u8; NART_PLAN_DELTA_MAX_BYTES];
                let mut dn = 0;
                let peers = [knowledge.as_ptr()];
                let s = nart_flight_delta_message(
                    f[0],
                    peers.as_ptr(),
                    &kn,
                    1,
                    delta.as_mut_ptr(),
                    delta.len(),
                    &mut dn,
                );
                assert_eq!(s, NART_OK);
                delta.truncate(dn);
                for u in 0..2 {
                    assert_eq!(nart_flight_deinit(f[u]), NART_OK);
                    std::alloc::dealloc(mem[u], layout);
                }
                assert_eq!(nart_planner_free(p), NART_OK);
                Other { knowledge, delta }
            }
        })
    })
}

/// A message as passed: its bytes, or NULL, or a length above the bound.
struct Arg {
    bytes: Vec<u8>,
    null: bool,
    too_long: bool,
}

/// Buffers outputs are written to, over-aligned so that `Misaligned` is one
/// byte into them.
#[repr(C, align(16))]
struct Bufs {
    bytes: [u8; NART_MESSAGE_MAX_BYTES + 16],
    cells: [u16; NART_MAX_STEPS + 8],
    words: [usize; 4],
    u64s: [u64; 2],
    u32s: [u32; 2],
    meeting: [nart_flight_meeting; 2],
    handle: [*mut nart_flight; 2],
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

const SENTINEL: u8 = 0xA5;

struct Ctx {
    n: usize,
    p: *mut nart_planner,
    alt: *mut nart_planner,
    /// The plan the flights started from (cells, lengths), for `nart_set_plan`.
    plan_cells: Vec<u16>,
    plan_lens: Vec<usize>,
    /// `n` slots (slot `i` starts as UAV `i`) and the twin of slot 0 last.
    slots: Vec<Slot>,
    /// The twin has had every call slot 0 had.
    synced: bool,
    zeroed: *mut u8,
    planner_knowledge: Vec<Vec<u8>>,
    plan_msg: Vec<u8>,
    mission_msg: Vec<u8>,
    b: Box<Bufs>,
}

/// Keeps the last 4 of a history.
fn remember(h: &mut Vec<Vec<u8>>, m: Vec<u8>) {
    if h.len() == 4 {
        h.remove(0);
    }
    h.push(m);
}

fn mutate(h: &[Vec<u8>], m: Mutation) -> Vec<u8> {
    let Some(last) = h.last() else {
        return Vec::new();
    };
    let mut v = last.clone();
    let n = v.len();
    match m {
        Mutation::None => {}
        Mutation::Flip { at, xor } => {
            if n > 0 {
                v[at as usize % n] ^= xor;
            }
        }
        Mutation::Cut(k) => v.truncate(n - k as usize % (n + 1)),
        Mutation::Grow(k) => v.extend(std::iter::repeat_n(SENTINEL, k as usize)),
        Mutation::Stale(k) => {
            if h.len() >= 2 {
                v = h[h.len() - 2 - k as usize % (h.len() - 1)].clone();
            }
        }
        Mutation::Reseal { at, xor } => {
            if n > HEADER_BYTES + CRC_BYTES {
                let mut payload = v[HEADER_BYTES..n - CRC_BYTES].to_vec();
                if !payload.is_empty() {
                    let i = at as usize % payload.len();
                    payload[i] ^= xor;
                }
                v = nartplan_fuzz::seal_version(v[5], v[4], &payload);
            }
        }
    }
    v
}

impl Ctx {
    fn msg(&self, m: Msg) -> Arg {
        let slots = self.slots.len();
        let bytes = match m {
            Msg::Knowledge { from, m } => mutate(&self.slots[from as usize % slots].know, m),
            Msg::Delta { from, m } => mutate(&self.slots[from as usize % slots].delta, m),
            Msg::OtherKnowledge => other()[self.n - 2].knowledge.clone(),
            Msg::OtherDelta => other()[self.n - 2].delta.clone(),
            Msg::PlannerKnowledge(a) => {
                self.planner_knowledge[a as usize % self.planner_knowledge.len()].clone()
            }
            Msg::PlanMessage => self.plan_msg.clone(),
            Msg::MissionMessage => self.mission_msg.clone(),
            Msg::Sealed {
                kind,
                version,
                payload,
            } => nartplan_fuzz::seal_version(kind, version, &payload),
            Msg::Bytes(b) => b.to_vec(),
            Msg::Empty | Msg::Null | Msg::TooLong => Vec::new(),
        };
        Arg {
            bytes,
            null: m == Msg::Null,
            too_long: m == Msg::TooLong,
        }
    }

    /// The pointer array and the length array of `args`, padded to
    /// `NART_FLIGHT_MAX_MESSAGES` with empty messages (so that any count up to
    /// the bound reads only what is there).
    fn lists(args: &[Arg]) -> (Vec<*const u8>, Vec<usize>) {
        let empty: &[u8] = &[];
        let mut ptrs = vec![empty.as_ptr(); NART_FLIGHT_MAX_MESSAGES + 1];
        let mut lens = vec![0usize; NART_FLIGHT_MAX_MESSAGES + 2];
        for (i, a) in args.iter().enumerate() {
            ptrs[i] = if a.null { null() } else { a.bytes.as_ptr() };
            lens[i] = if a.too_long {
                NART_MESSAGE_MAX_BYTES + 1
            } else {
                a.bytes.len()
            };
        }
        (ptrs, lens)
    }

    /// The flight pointer of `who` and its slot, if it is one.
    fn handle(&mut self, who: Who) -> (*mut nart_flight, Option<usize>) {
        match who {
            Who::Slot(i) => {
                let i = i as usize % self.n;
                (self.slots[i].mem.cast(), Some(i))
            }
            Who::Null => (null_mut(), None),
            Who::Misaligned(i) => {
                let i = i as usize % self.n;
                (self.slots[i].mem.wrapping_add(1).cast(), None)
            }
            Who::Zeroed => {
                if self.zeroed.is_null() {
                    // SAFETY: a nonzero size.
                    self.zeroed = unsafe { std::alloc::alloc_zeroed(flight_layout()) };
                }
                (self.zeroed.cast(), None)
            }
        }
    }

    fn twin(&self) -> usize {
        self.n
    }

    fn planner(&mut self, sel: Planner) -> *mut nart_planner {
        match sel {
            Planner::Main => self.p,
            Planner::Alt => {
                if self.alt.is_null() {
                    let cfg = mission_config(150.0);
                    // SAFETY: valid pointers to locals.
                    assert_eq!(unsafe { nart_planner_new(&cfg, &mut self.alt) }, NART_OK);
                }
                self.alt
            }
            Planner::Null => null_mut(),
            Planner::Misaligned => self.p.cast::<u8>().wrapping_add(1).cast(),
        }
    }

    /// A call `call` on a flight-only function of flight `who` (mirrored on
    /// the twin when it is slot 0's): status documented, last error agrees,
    /// a failure changes nothing. `call` returns the status and what it
    /// wrote; it checks its own outputs.
    fn flight_call(
        &mut self,
        op: &Op,
        who: Who,
        function: &str,
        table: &[nart_status],
        call: &mut FlightCall<'_>,
    ) -> (nart_status, Vec<u8>, Option<usize>) {
        let (f, slot) = self.handle(who);
        let live = slot.is_some_and(|i| self.slots[i].live);
        let mut once = |ctx: &mut Ctx, f: *mut nart_flight, live: bool| {
            let before = live.then(|| snap(f, ctx.n));
            let (s, out) = call(&mut ctx.b, f, before.as_ref());
            documented(function, op, s, table);
            if live {
                agrees(function, op, s, &flight_error(f));
                let after = snap(f, ctx.n);
                if !ok(s) {
                    assert_eq!(
                        before.as_ref(),
                        Some(&after),
                        "{function} ({op:?}): failure {s} changed the flight"
                    );
                }
                (s, out, Some(after))
            } else {
                assert!(!ok(s), "{function} ({op:?}): {s} without a live flight");
                (s, out, None)
            }
        };
        let (s, out, after) = once(self, f, live);
        if slot == Some(0) && self.synced {
            let t = self.slots[self.twin()].mem.cast();
            let (ts, tout, tafter) = once(self, t, true);
            assert_eq!(
                (s, &out),
                (ts, &tout),
                "{function} ({op:?}): the twin differs"
            );
            assert_eq!(
                after, tafter,
                "{function} ({op:?}): the twin's state differs"
            );
        }
        (s, out, slot)
    }

    fn run(&mut self, op: &Op) {
        // SAFETY (every call below): handles are NULL, misaligned (refused
        // before use), zeroed flight memory, or slots' memory (live flights,
        // or ended ones with their memory left as it was); other pointers
        // are NULL, misaligned or into `self.b`'s buffers and locals with
        // lengths within them or above the documented bounds.
        unsafe {
            match *op {
                Op::Init {
                    slot,
                    mem,
                    len: l,
                    planner,
                    uav,
                    out,
                } => {
                    let i = slot as usize % self.n;
                    if self.slots[i].live {
                        assert_eq!(nart_flight_deinit(self.slots[i].mem.cast()), NART_OK);
                        self.slots[i].live = false;
                        if i == 0 {
                            self.synced = false;
                        }
                    }
                    let m = ptr(mem, self.slots[i].mem);
                    let size = nart_flight_size();
                    let n = len(l, size, size);
                    let p = self.planner(planner);
                    let uav = uav as usize % (self.n + 2);
                    self.b.handle = [null_mut(); 2];
                    let o = ptr(out, self.b.handle.as_mut_ptr());
                    let s = nart_flight_init(m.cast::<c_void>(), n, p, uav, o);
                    documented("nart_flight_init", op, s, INIT);
                    if planner == Planner::Main || (planner == Planner::Alt) {
                        agrees("nart_flight_init", op, s, &planner_error(p));
                    }
                    if s == NART_OK {
                        assert_eq!(self.b.handle[0], m.cast(), "the handle is the memory");
                        let sl = &mut self.slots[i];
                        sl.live = true;
                        sl.uav = uav;
                        sl.next = 0;
                        sl.know.clear();
                        sl.delta.clear();
                        let st = snap(m.cast(), self.n);
                        assert!(
                            st.revs.iter().all(|&r| r == 0),
                            "a new flight at revision 0"
                        );
                    } else {
                        assert!(
                            self.b.handle[0].is_null(),
                            "nart_flight_init wrote its handle on {s}"
                        );
                    }
                }
                Op::Deinit(who) => {
                    let (f, slot) = self.handle(who);
                    let live = slot.is_some_and(|i| self.slots[i].live);
                    let s = nart_flight_deinit(f);
                    documented("nart_flight_deinit", op, s, DEINIT);
                    assert_eq!(s == NART_OK, live, "nart_flight_deinit ({op:?}): {s}");
                    if let (Some(i), true) = (slot, live) {
                        self.slots[i].live = false;
                        if i == 0 {
                            self.synced = false;
                        }
                        // Ended: every call now refuses it.
                        let mut d = 0u64;
                        assert_eq!(nart_flight_digest(f, &mut d), NART_INVALID_HANDLE);
                        let mut t = [0u8; 8];
                        let s = nart_flight_last_error(f, t.as_mut_ptr().cast(), t.len());
                        assert_eq!(s, NART_INVALID_HANDLE);
                        assert_eq!(nart_flight_deinit(f), NART_INVALID_HANDLE);
                    }
                }
                Op::Observe { who, step } => {
                    let (_, slot) = self.handle(who);
                    let next = slot.map_or(0, |i| self.slots[i].next);
                    let st = match step {
                        Step::Due => next,
                        Step::Late => next.wrapping_add(1),
                        Step::Any(s) => s,
                    };
                    let (s, _, slot) = self.flight_call(
                        op,
                        who,
                        "nart_flight_observe",
                        OBSERVE,
                        &mut |_, f, _| (nart_flight_observe(f, st), Vec::new()),
                    );
                    if ok(s) {
                        let i = slot.expect("a live slot");
                        assert_eq!(st, self.slots[i].next, "observed a step out of order");
                        self.slots[i].next += 1;
                        if i == 0 && self.synced {
                            self.slots[self.n].next += 1;
                        }
                    }
                }
                Op::Advance(k) => {
                    for _ in 0..=(k % 8) {
                        for i in 0..self.n {
                            if self.slots[i].live {
                                let o = Op::Observe {
                                    who: Who::Slot(i as u8),
                                    step: Step::Due,
                                };
                                self.run(&o);
                            }
                        }
                    }
                }
                Op::Knowledge {
                    who,
                    cap,
                    buf,
                    written,
                } => {
                    let (s, out, slot) = self.flight_call(
                        op,
                        who,
                        "nart_flight_knowledge_message",
                        KNOWLEDGE,
                        &mut |b, f, before| {
                            let c = len(cap, NART_KNOWLEDGE_MAX_BYTES, NART_KNOWLEDGE_MAX_BYTES);
                            b.bytes.fill(SENTINEL);
                            b.words = [usize::MAX; 4];
                            let s = nart_flight_knowledge_message(
                                f,
                                ptr(buf, b.bytes.as_mut_ptr()),
                                c,
                                ptr(written, b.words.as_mut_ptr()),
                            );
                            outputs(
                                s,
                                c,
                                b.words[0],
                                &b.bytes,
                                before.map(|b| b.knowledge.len()),
                            )
                        },
                    );
                    if s == NART_OK {
                        let i = slot.expect("a live slot");
                        assert_eq!(kind_of(&out), Some(NART_MESSAGE_KIND_KNOWLEDGE));
                        remember(&mut self.slots[i].know, out);
                    }
                }
                Op::Delta {
                    who,
                    peers,
                    n,
                    count,
                    lens,
                    cap,
                    buf,
                    written,
                } => {
                    let k = n as usize % 4;
                    let args: Vec<Arg> = peers[..k].iter().map(|&m| self.msg(m)).collect();
                    let (ptrs, mut lengths) = Ctx::lists(&args);
                    let count = count.map_or(k, |c| len(c, k, NART_FLIGHT_MAX_MESSAGES));
                    let lp = ptr(lens, lengths.as_mut_ptr());
                    let (s, out, slot) = self.flight_call(
                        op,
                        who,
                        "nart_flight_delta_message",
                        DELTA,
                        &mut |b, f, _| {
                            let c = len(cap, NART_PLAN_DELTA_MAX_BYTES, NART_PLAN_DELTA_MAX_BYTES);
                            b.bytes.fill(SENTINEL);
                            b.words = [usize::MAX; 4];
                            let s = nart_flight_delta_message(
                                f,
                                ptrs.as_ptr(),
                                lp,
                                count,
                                ptr(buf, b.bytes.as_mut_ptr()),
                                c,
                                ptr(written, b.words.as_mut_ptr()),
                            );
                            outputs(s, c, b.words[0], &b.bytes, None)
                        },
                    );
                    if s == NART_OK {
                        let i = slot.expect("a live slot");
                        let kind = nart_fuzz_kind(&out);
                        assert!(kind.is_some(), "a delta is a well-formed message");
                        remember(&mut self.slots[i].delta, out);
                    }
                }
                Op::Meet {
                    who,
                    planner,
                    step,
                    members,
                    msgs,
                    n,
                    count,
                    lens,
                    replan,
                    out,
                } => {
                    let k = n as usize % 5;
                    let args: Vec<Arg> = msgs[..k].iter().map(|&m| self.msg(m)).collect();
                    self.meet(
                        op,
                        who,
                        planner,
                        step,
                        members,
                        &args,
                        count,
                        lens,
                        replan.as_ref(),
                        out,
                    );
                }
                Op::MeetAll {
                    members,
                    replan,
                    order,
                } => self.meet_all(op, members, replan.as_ref(), order),
                Op::PathCells {
                    who,
                    uav,
                    cap,
                    buf,
                    len: l,
                } => {
                    let u = uav as usize % (self.n + 2);
                    self.flight_call(
                        op,
                        who,
                        "nart_flight_path_cells",
                        PATH_CELLS,
                        &mut |b, f, before| {
                            let c = len(cap, NART_MAX_STEPS, NART_MAX_STEPS);
                            b.cells.fill(0xA5A5);
                            b.words = [usize::MAX; 4];
                            let s = nart_flight_path_cells(
                                f,
                                u,
                                ptr(buf, b.cells.as_mut_ptr()),
                                c,
                                ptr(l, b.words.as_mut_ptr()),
                            );
                            let n = b.words[0];
                            if s == NART_OK {
                                let path = &before.expect("live").paths[u];
                                assert_eq!(
                                    &b.cells[..n],
                                    &path[..],
                                    "nart_flight_path_cells copied another path"
                                );
                                assert!(
                                    b.cells[n..].iter().all(|&c| c == 0xA5A5),
                                    "written past the path"
                                );
                            } else {
                                assert!(
                                    b.cells.iter().all(|&c| c == 0xA5A5),
                                    "cells written on {s}"
                                );
                                if s == NART_BUFFER_TOO_SMALL {
                                    assert!(n > c, "BUFFER_TOO_SMALL with {n} <= {c}");
                                } else {
                                    assert_eq!(n, usize::MAX, "*len written on {s}");
                                }
                            }
                            (
                                s,
                                b.cells[..n.min(b.cells.len())]
                                    .iter()
                                    .flat_map(|c| c.to_le_bytes())
                                    .collect(),
                            )
                        },
                    );
                }
                Op::Revision { who, uav, out } => {
                    let u = uav as usize % (self.n + 2);
                    self.flight_call(
                        op,
                        who,
                        "nart_flight_revision",
                        REVISION,
                        &mut |b, f, before| {
                            b.u32s = [u32::MAX; 2];
                            let s = nart_flight_revision(f, u, ptr(out, b.u32s.as_mut_ptr()));
                            if s == NART_OK {
                                assert_eq!(b.u32s[0], before.expect("live").revs[u]);
                            } else {
                                assert_eq!(b.u32s, [u32::MAX; 2], "written on {s}");
                            }
                            (s, b.u32s[0].to_le_bytes().to_vec())
                        },
                    );
                }
                Op::Digest { who, out } => {
                    self.flight_call(
                        op,
                        who,
                        "nart_flight_digest",
                        DIGEST,
                        &mut |b, f, before| {
                            b.u64s = [u64::MAX; 2];
                            let s = nart_flight_digest(f, ptr(out, b.u64s.as_mut_ptr()));
                            if s == NART_OK {
                                assert_eq!(b.u64s[0], before.expect("live").digest);
                            } else {
                                assert_eq!(b.u64s, [u64::MAX; 2], "written on {s}");
                            }
                            (s, b.u64s[0].to_le_bytes().to_vec())
                        },
                    );
                }
                Op::LastError { who, cap, buf } => {
                    let (f, slot) = self.handle(who);
                    let live = slot.is_some_and(|i| self.slots[i].live);
                    let before = live.then(|| flight_error(f));
                    let c = cap as usize % 300;
                    let mut t = [SENTINEL; 300];
                    let s = nart_flight_last_error(f, ptr(buf, t.as_mut_ptr()).cast(), c);
                    documented("nart_flight_last_error", op, s, LAST_ERROR);
                    if let Some(before) = before {
                        // It neither sets nor clears the last error.
                        assert_eq!(before, flight_error(f));
                        if s == NART_OK {
                            assert_eq!(&t[..before.len()], &before[..]);
                            assert_eq!(t[before.len()], 0);
                        }
                    } else {
                        assert!(!ok(s));
                    }
                }
                Op::Kind(m) => {
                    let a = self.msg(m);
                    let (ptrs, lens) = Ctx::lists(std::slice::from_ref(&a));
                    let mut k = [u32::MAX; 2];
                    let s = nart_message_kind(ptrs[0], lens[0], k.as_mut_ptr());
                    documented("nart_message_kind", op, s, MESSAGE_KIND);
                    if s == NART_OK {
                        assert!(
                            KINDS.contains(&k[0]),
                            "nart_message_kind: undocumented kind {}",
                            k[0]
                        );
                    } else {
                        assert_eq!(k[0], u32::MAX, "kind written on {s}");
                    }
                }
                Op::AltBuild { drop } => {
                    if drop && !self.alt.is_null() {
                        assert_eq!(nart_planner_free(self.alt), NART_OK);
                        self.alt = null_mut();
                    }
                    let a = self.planner(Planner::Alt);
                    if !drop {
                        let _ = nart_planner_clear_agents(a);
                        for _ in 0..self.n {
                            assert_eq!(nart_planner_add_uav(a), NART_OK);
                        }
                        assert_eq!(nart_planner_build(a), NART_OK);
                    }
                }
                Op::Busy(i) => {
                    let i = i as usize % self.n;
                    let (f, _) = self.handle(Who::Slot(i as u8));
                    let (spare, _) = self.handle(Who::Zeroed);
                    let mut b = Busy {
                        f,
                        p: self.p,
                        spare: spare.cast(),
                        statuses: Vec::new(),
                    };
                    let mut run = default_plan_config();
                    run.budget = 20;
                    run.chains = 1;
                    let s = nart_plan(self.p, &run, Some(busy), (&mut b as *mut Busy).cast());
                    agrees("nart_plan", op, s, &planner_error(self.p));
                    // Without a built mission (`MainWeights` without a build)
                    // it plans nothing and calls nothing back.
                    assert!(
                        ok(s) || (s == NART_WRONG_STATE && b.statuses.is_empty()),
                        "nart_plan: {s}"
                    );
                    if let [meet, init, digest] = b.statuses[..] {
                        BUSY.fetch_add(1, Relaxed);
                        // The planner is inside nart_plan: both refused at once.
                        assert_eq!(
                            meet, NART_WRONG_STATE,
                            "nart_flight_meet with a busy planner"
                        );
                        assert_eq!(
                            init, NART_WRONG_STATE,
                            "nart_flight_init with a busy planner"
                        );
                        let live = self.slots[i].live;
                        assert_eq!(
                            digest == NART_OK,
                            live,
                            "nart_flight_digest from a callback: {digest}"
                        );
                    }
                    // The zeroed memory is still not a flight.
                    let mut d = 0u64;
                    assert_eq!(nart_flight_digest(spare, &mut d), NART_INVALID_HANDLE);
                }
                Op::MainWeights { restore, build } => {
                    let p = self.p;
                    if restore {
                        let c = mission_config(200.0).cooperation;
                        assert_eq!(nart_planner_set_cooperation(p, &c), NART_OK);
                    } else {
                        assert_eq!(nart_planner_set_weights(p, 0.25, 0.75), NART_OK);
                    }
                    if build {
                        assert_eq!(nart_planner_build(p), NART_OK);
                        if restore {
                            let s = nart_set_plan(
                                p,
                                self.plan_cells.as_ptr(),
                                self.plan_lens.as_ptr(),
                                self.n,
                            );
                            assert_eq!(s, NART_OK);
                        }
                    }
                }
            }
        }
    }

    /// `nart_flight_meet` of `who` with `args` (mirrored on the twin).
    #[allow(clippy::too_many_arguments)]
    fn meet(
        &mut self,
        op: &Op,
        who: Who,
        planner: Planner,
        step: Step,
        members: Members,
        args: &[Arg],
        count: Option<Len>,
        lens: Ptr,
        replan: Option<&Replan>,
        out: Ptr,
    ) -> Option<(nart_status, nart_flight_meeting)> {
        let (f, slot) = self.handle(who);
        let live = slot.is_some_and(|i| self.slots[i].live);
        let (uav, last) = slot.map_or((0, 0), |i| {
            (self.slots[i].uav, self.slots[i].next.wrapping_sub(1))
        });
        let st = match step {
            Step::Due => last,
            Step::Late => last.wrapping_add(1),
            Step::Any(s) => s,
        };
        let me = 1u32 << uav;
        let members = match members {
            Members::Me => me,
            Members::All => (1u32 << self.n) - 1,
            Members::MeAnd(m) => me | u32::from(m),
            Members::Mask(m) => m,
        };
        let p = self.planner(planner);
        let planner_live = matches!(planner, Planner::Main | Planner::Alt);
        let (ptrs, mut lengths) = Ctx::lists(args);
        let count = count.map_or(args.len(), |c| len(c, args.len(), NART_FLIGHT_MAX_MESSAGES));
        let lp = ptr(lens, lengths.as_mut_ptr());
        let cfg = replan.map(replan_config);
        let once = |ctx: &mut Ctx, f: *mut nart_flight, live: bool| {
            let before = live.then(|| snap(f, ctx.n));
            let own_error = live.then(|| flight_error(f));
            ctx.b.meeting = [
                nart_flight_meeting::default(),
                nart_flight_meeting::default(),
            ];
            ctx.b.meeting[0].digest = 0xA5A5;
            let o = ptr(out, ctx.b.meeting.as_mut_ptr());
            let c = cfg
                .as_ref()
                .map_or(null(), |c| c as *const nart_plan_config);
            // SAFETY: as in `run`.
            let s = unsafe { nart_flight_meet(f, p, st, members, ptrs.as_ptr(), lp, count, c, o) };
            documented("nart_flight_meet", op, s, MEET);
            if planner_live {
                agrees("nart_flight_meet", op, s, &planner_error(p));
            }
            let mt = ctx.b.meeting[0];
            if !ok(s) {
                assert_eq!(mt.digest, 0xA5A5, "nart_flight_meet wrote *out on {s}");
            }
            let after = live.then(|| snap(f, ctx.n));
            if let (Some(before), Some(after)) = (&before, &after) {
                assert_eq!(
                    own_error.as_deref(),
                    Some(&flight_error(f)[..]),
                    "nart_flight_meet changed the flight's own last error"
                );
                if ok(s) {
                    assert_eq!(
                        mt.digest, after.digest,
                        "the meeting's digest is not the flight's"
                    );
                } else if cfg.is_some() {
                    // The header: "a failed replan after the merge keeps the merge".
                    merge_only(
                        before,
                        after,
                        uav,
                        &format!("nart_flight_meet ({op:?}): failure {s}"),
                    );
                    if before != after {
                        KEPT_MERGE.fetch_add(1, Relaxed);
                    }
                } else {
                    assert_eq!(
                        before, after,
                        "nart_flight_meet ({op:?}): failure {s} changed the flight"
                    );
                }
            } else {
                assert!(
                    !ok(s),
                    "nart_flight_meet ({op:?}): {s} without a live flight"
                );
            }
            (s, mt, after)
        };
        let (s, mt, after) = once(self, f, live);
        if slot == Some(0) && self.synced {
            let t = self.slots[self.twin()].mem.cast();
            let (ts, tmt, tafter) = once(self, t, true);
            assert_eq!(
                s, ts,
                "nart_flight_meet ({op:?}): the twin's status differs"
            );
            assert_eq!(
                format!("{mt:?}"),
                format!("{tmt:?}"),
                "nart_flight_meet: the twin's meeting differs"
            );
            assert_eq!(after, tafter, "nart_flight_meet: the twin's state differs");
        }
        Some((s, mt))
    }

    /// A genuine meeting of the live slots of `mask` (distinct UAVs, one step).
    fn meet_all(&mut self, op: &Op, mask: u8, replan: Option<&Replan>, order: u8) {
        let group: Vec<usize> = (0..self.n)
            .filter(|&i| mask & (1 << i) != 0 && self.slots[i].live)
            .collect();
        let Some(&first) = group.first() else { return };
        let step = self.slots[first].next;
        let mut uavs = 0u32;
        for &i in &group {
            let bit = 1u32 << self.slots[i].uav;
            if self.slots[i].next != step || step == 0 || uavs & bit != 0 {
                return;
            }
            uavs |= bit;
        }
        // No hidden conflict: equal revisions, equal paths.
        let snaps: Vec<Snap> = group
            .iter()
            .map(|&i| snap(self.slots[i].mem.cast(), self.n))
            .collect();
        let consistent = snaps.iter().all(|a| {
            snaps
                .iter()
                .all(|b| (0..self.n).all(|u| a.revs[u] != b.revs[u] || a.paths[u] == b.paths[u]))
        });
        let know = Op::Knowledge {
            who: Who::Slot(0),
            cap: Len::Exact,
            buf: Ptr::Valid,
            written: Ptr::Valid,
        };
        for &i in &group {
            let o = match know {
                Op::Knowledge {
                    cap, buf, written, ..
                } => Op::Knowledge {
                    who: Who::Slot(i as u8),
                    cap,
                    buf,
                    written,
                },
                _ => unreachable!(),
            };
            self.run(&o);
        }
        let k: Vec<Vec<u8>> = group
            .iter()
            .map(|&i| {
                self.slots[i]
                    .know
                    .last()
                    .cloned()
                    .expect("a knowledge message")
            })
            .collect();
        for (gi, &i) in group.iter().enumerate() {
            let peers: Vec<Arg> = k
                .iter()
                .enumerate()
                .filter(|&(gj, _)| gj != gi)
                .map(|(_, m)| Arg {
                    bytes: m.clone(),
                    null: false,
                    too_long: false,
                })
                .collect();
            let (ptrs, lengths) = Ctx::lists(&peers);
            let (s, out, _) = self.flight_call(
                op,
                Who::Slot(i as u8),
                "nart_flight_delta_message",
                DELTA,
                &mut |b, f, _| {
                    b.words = [usize::MAX; 4];
                    // SAFETY: as in `run`.
                    let s = unsafe {
                        nart_flight_delta_message(
                            f,
                            ptrs.as_ptr(),
                            lengths.as_ptr(),
                            peers.len(),
                            b.bytes.as_mut_ptr(),
                            NART_PLAN_DELTA_MAX_BYTES,
                            b.words.as_mut_ptr(),
                        )
                    };
                    (
                        s,
                        b.bytes[..b.words[0].min(NART_PLAN_DELTA_MAX_BYTES)].to_vec(),
                    )
                },
            );
            assert_eq!(s, NART_OK, "a genuine delta ({op:?})");
            remember(&mut self.slots[i].delta, out);
        }
        let mut digests = Vec::new();
        let mut clean = true;
        for (gi, &i) in group.iter().enumerate() {
            let mut msgs: Vec<Arg> = Vec::new();
            for (gj, &j) in group.iter().enumerate() {
                if gj == gi {
                    continue;
                }
                for m in [&k[gj], self.slots[j].delta.last().expect("a delta")] {
                    msgs.push(Arg {
                        bytes: m.clone(),
                        null: false,
                        too_long: false,
                    });
                }
            }
            if !msgs.is_empty() {
                let r = order as usize % msgs.len();
                msgs.rotate_left(r);
            }
            let r = self.meet(
                op,
                Who::Slot(i as u8),
                Planner::Main,
                Step::Due,
                Members::Mask(uavs),
                &msgs,
                None,
                Ptr::Valid,
                replan,
                Ptr::Valid,
            );
            match r {
                Some((s, mt)) if ok(s) => {
                    clean &= mt.conflicts == 0;
                    digests.push(mt.digest);
                }
                _ => clean = false,
            }
        }
        if consistent && clean && replan.is_some() {
            AGREED.fetch_add(1, Relaxed);
            assert!(
                digests.windows(2).all(|w| w[0] == w[1]),
                "a genuine meeting ({op:?}) of slots {group:?} ended with digests {digests:x?}"
            );
        }
    }
}

/// What `busy` calls from `nart_plan`'s progress callback, and their statuses.
struct Busy {
    f: *mut nart_flight,
    p: *mut nart_planner,
    spare: *mut c_void,
    statuses: Vec<nart_status>,
}

/// A progress callback that, the first time, calls a meeting and an init
/// with the planner that is calling it, and a read of a flight.
unsafe extern "C" fn busy(user: *mut c_void, _done: u64, _total: u64) -> i32 {
    // SAFETY: `user` is the `Busy` of `Op::Busy`, alive during `nart_plan`.
    let b = unsafe { &mut *user.cast::<Busy>() };
    if b.statuses.is_empty() {
        let mut mt = nart_flight_meeting::default();
        let mut g = null_mut();
        let mut d = 0u64;
        // SAFETY: a slot's flight memory, the live planner, zeroed flight
        // memory of the flight's size, locals.
        unsafe {
            let s = nart_flight_meet(b.f, b.p, 0, 1, null(), null(), 0, null(), &mut mt);
            b.statuses.push(s);
            b.statuses.push(nart_flight_init(
                b.spare,
                nart_flight_size(),
                b.p,
                0,
                &mut g,
            ));
            b.statuses.push(nart_flight_digest(b.f, &mut d));
        }
    }
    1
}

/// Checks an encoder's outputs: on `NART_OK` the message is `written`
/// bytes within `cap` and nothing after it was written; on
/// `NART_BUFFER_TOO_SMALL` the needed length is above `cap` and the buffer
/// untouched; otherwise both untouched. Returns the status and the message.
fn outputs(
    s: nart_status,
    cap: usize,
    written: usize,
    buf: &[u8],
    expected: Option<usize>,
) -> (nart_status, Vec<u8>) {
    match s {
        NART_OK => {
            assert!(written <= cap, "{written} bytes written into {cap}");
            if let Some(e) = expected {
                assert_eq!(written, e, "another length than the flight's message");
            }
            assert!(
                buf[written..].iter().all(|&b| b == SENTINEL),
                "written past the message"
            );
            (s, buf[..written].to_vec())
        }
        NART_BUFFER_TOO_SMALL => {
            assert!(written > cap, "BUFFER_TOO_SMALL with {written} <= {cap}");
            assert!(
                buf.iter().all(|&b| b == SENTINEL),
                "buffer written on BUFFER_TOO_SMALL"
            );
            (s, Vec::new())
        }
        _ => {
            assert_eq!(written, usize::MAX, "*written written on {s}");
            assert!(buf.iter().all(|&b| b == SENTINEL), "buffer written on {s}");
            (s, Vec::new())
        }
    }
}

/// `nart_message_kind` of a message the library made (which must succeed).
fn kind_of(m: &[u8]) -> Option<u32> {
    let mut k = 0u32;
    // SAFETY: a slice and a local.
    let s = unsafe { nart_message_kind(m.as_ptr(), m.len(), &mut k) };
    documented("nart_message_kind", &Op::Advance(0), s, MESSAGE_KIND);
    (s == NART_OK).then_some(k)
}

/// The envelope of a message the library made opens (its kind byte).
fn nart_fuzz_kind(m: &[u8]) -> Option<u8> {
    nartplan_core::wire::open(m).ok().map(|e| e.kind as u8)
}

fuzz_target!(|input: Input| {
    let n = if input.three { 3 } else { 2 };
    let p = planner(n, 200.0, u64::from(input.seed), true);
    let layout = flight_layout();
    let mut ctx = Ctx {
        n,
        p,
        alt: null_mut(),
        plan_cells: Vec::new(),
        plan_lens: Vec::new(),
        slots: Vec::new(),
        synced: true,
        zeroed: null_mut(),
        planner_knowledge: Vec::new(),
        plan_msg: Vec::new(),
        mission_msg: Vec::new(),
        b: Box::new(Bufs {
            bytes: [0; NART_MESSAGE_MAX_BYTES + 16],
            cells: [0; NART_MAX_STEPS + 8],
            words: [0; 4],
            u64s: [0; 2],
            u32s: [0; 2],
            meeting: [nart_flight_meeting::default(); 2],
            handle: [null_mut(); 2],
        }),
    };
    // SAFETY (every call): the live planner, buffers as long as given,
    // flight memory of the flight's layout used for nothing else.
    unsafe {
        for u in 0..n {
            let mut cells = [0u16; NART_MAX_STEPS];
            let mut l = 0usize;
            assert_eq!(
                nart_path_cells(p, u, cells.as_mut_ptr(), cells.len(), &mut l),
                NART_OK
            );
            ctx.plan_cells.extend_from_slice(&cells[..l]);
            ctx.plan_lens.push(l);
        }
        // The planner's messages: its version-2 snapshots, its plan, its mission.
        let mut m = vec![0u8; NART_MESSAGE_MAX_BYTES];
        let mut l = 0usize;
        assert_eq!(nart_planner_knowledge_at(p, 10), NART_OK);
        for a in 0..n as u32 {
            assert_eq!(
                nart_planner_encode_knowledge(p, a, 10, 10, 10, m.as_mut_ptr(), m.len(), &mut l),
                NART_OK
            );
            ctx.planner_knowledge.push(m[..l].to_vec());
        }
        assert_eq!(
            nart_planner_encode_plan(p, m.as_mut_ptr(), m.len(), &mut l),
            NART_OK
        );
        ctx.plan_msg = m[..l].to_vec();
        assert_eq!(
            nart_planner_encode_mission(p, 0, m.as_mut_ptr(), m.len(), &mut l),
            NART_OK
        );
        ctx.mission_msg = m[..l].to_vec();
        // One flight per UAV, and the twin of UAV 0's.
        for i in 0..=n {
            let mem = std::alloc::alloc(layout);
            let mut f = null_mut();
            let uav = if i == n { 0 } else { i };
            assert_eq!(
                nart_flight_init(mem.cast(), layout.size(), p, uav, &mut f),
                NART_OK
            );
            ctx.slots.push(Slot {
                mem,
                live: true,
                uav,
                next: 0,
                know: Vec::new(),
                delta: Vec::new(),
            });
        }
    }

    for op in input.ops.iter().take(48) {
        ctx.run(op);
    }
    if std::env::var_os("NART_FUZZ_STATS").is_some() {
        let (a, b, k) = (
            AGREED.load(Relaxed),
            BUSY.load(Relaxed),
            KEPT_MERGE.load(Relaxed),
        );
        eprintln!("agreed {a}, busy {b}, kept merges {k}");
    }

    // SAFETY: every live flight, the planners and the memory of this run, ended once each.
    unsafe {
        for s in &ctx.slots {
            if s.live {
                assert_eq!(nart_flight_deinit(s.mem.cast()), NART_OK);
            }
            std::alloc::dealloc(s.mem, layout);
        }
        if !ctx.zeroed.is_null() {
            std::alloc::dealloc(ctx.zeroed, layout);
        }
        if !ctx.alt.is_null() {
            assert_eq!(nart_planner_free(ctx.alt), NART_OK);
        }
        assert_eq!(nart_planner_free(ctx.p), NART_OK);
    }
});
