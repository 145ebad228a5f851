//! A flight computer's loop through the C ABI (issue 16): one UAV's flight
//! agent (`nart_flight`, in caller memory, no heap) started from a planner's
//! mission and plan; it observes the steps it flies, says what to send at a
//! meeting (its knowledge with its plan revisions, then the plan delta for
//! the teammates whose revisions it heard), and takes what the teammates sent
//! (`nart_flight_meet`: merge, adopt newer paths, replan with the group).
//! Members that received the same messages compute the same plan, bit for
//! bit (`nart_flight_digest` lets them compare).
//!
//! The flight holds the agent, the working memory of its meetings' replans
//! and room for the messages of a meeting: about 3.2 MiB at the default
//! capacities, 37 KiB with `small` (`nart_flight_size`). The annealing chain
//! and the mission are the planner's, lent at each meeting.
//!
//! Calls that take the planner (`nart_flight_init`, `nart_flight_meet`)
//! report through `nart_planner_last_error`; the others through
//! `nart_flight_last_error`. Every call holds the flight's call guard: one
//! made while another holds it returns `NART_WRONG_STATE`.

use super::*;
use crate::errmap::Input;
use crate::flight::{flight_err, FlightState};
use crate::session::Need;
use nartplan_core::flight::{FlightAgent, FlightError, FlightScratch};
use nartplan_core::revision::Revisions;
use nartplan_core::wire::WireError;
use nartplan_core::wire::{self, PlanDeltaMessage};

/// `"NFLT"`: marks an initialised flight.
const FLIGHT_MAGIC: u32 = 0x4E46_4C54;

/// An upper bound of `nart_flight_size()` on every supported target: size a
/// static buffer with it when the size must be known at compile time.
#[cfg(not(feature = "small"))]
pub const NART_FLIGHT_SIZE_MAX: usize = 4_194_304;
/// An upper bound of `nart_flight_size()` on every supported target: size a
/// static buffer with it when the size must be known at compile time.
#[cfg(feature = "small")]
pub const NART_FLIGHT_SIZE_MAX: usize = 49_152;
/// An upper bound of `nart_flight_align()` on every supported target.
pub const NART_FLIGHT_ALIGN_MAX: usize = 16;

/// Bytes of the longest plan-delta message (`nart_flight_delta_message`).
#[cfg(not(feature = "small"))]
pub const NART_PLAN_DELTA_MAX_BYTES: usize = 24_862;
/// Bytes of the longest plan-delta message (`nart_flight_delta_message`).
#[cfg(feature = "small")]
pub const NART_PLAN_DELTA_MAX_BYTES: usize = 1_242;

const _: () = assert!(core::mem::size_of::<nart_flight>() <= NART_FLIGHT_SIZE_MAX);
const _: () = assert!(core::mem::align_of::<nart_flight>() <= NART_FLIGHT_ALIGN_MAX);
const _: () = assert!(NART_PLAN_DELTA_MAX_BYTES == wire::PLAN_DELTA_MAX_BYTES);

/// Most messages one meeting takes: a knowledge message and a plan delta
/// from every teammate.
pub const NART_FLIGHT_MAX_MESSAGES: usize = 2 * (NART_MAX_AGENTS - 1);

/// One UAV's flight agent (opaque to C). Lives in memory the caller
/// provides; see `nart_flight_size`, `nart_flight_align`, `nart_flight_init`.
pub struct nart_flight {
    /// `FLIGHT_MAGIC` while initialised.
    magic: AtomicU32,
    /// The call guard.
    busy: AtomicU32,
    /// The last error of the calls that take only the flight.
    error: ErrorSlot,
    /// Everything else, reached only through a held guard.
    inner: UnsafeCell<FlightState>,
}

/// What `nart_flight_meet` did.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct nart_flight_meeting {
    /// UAVs (bit `u` = UAV `u`) whose newer path was adopted from a received delta.
    pub adopted: u32,
    /// UAVs of received delta entries that were ignored (stale, not
    /// applicable, invalid for the mission, or this UAV's own path).
    pub ignored: u32,
    /// UAVs of received entries in conflict (equal revisions, different
    /// paths): the version the UAV sent itself is kept, else the one with the
    /// lowest FNV-1a digest of its cells, in any order of the messages.
    pub conflicts: u32,
    /// UAVs of which a teammate holds a newer revision than this agent after
    /// the merge (a delta was missing): this member's replan may differ.
    pub behind: u32,
    /// Non-members presumed lost for the replan.
    pub presumed_lost: u32,
    /// 1 if the meeting replanned (a configuration was given), else 0.
    pub replanned: u32,
    /// The replan's seed (derived from the mission, step, members and
    /// revisions); 0 without a replan.
    pub seed: u64,
    /// Candidates the replan evaluated; 0 without a replan.
    pub candidates: u64,
    /// The objective over the rest of the mission of the current remainder.
    pub before: nart_objective,
    /// The objective over the rest of the new plan (at least `before`'s score).
    pub after: nart_objective,
    /// `nart_flight_digest` after the meeting.
    pub digest: u64,
}

/// Takes the call guard of the flight behind `f` after the NULL and
/// alignment checks.
///
/// # Safety
/// `f` is NULL or points to memory holding a `nart_flight` written by
/// `nart_flight_init` (possibly ended since) or all zero bytes.
unsafe fn lock_flight<'a>(
    f: *const nart_flight,
    write: bool,
) -> Result<(Held<'a>, &'a ErrorSlot, *mut FlightState), nart_status> {
    if f.is_null() {
        return Err(NART_NULL_POINTER);
    }
    if !f.is_aligned() {
        return Err(NART_BAD_ALIGNMENT);
    }
    // SAFETY: the caller promises readable memory of a flight; only the
    // atomic fields are referenced before the guard is held.
    let (magic, busy) = unsafe { (&*addr_of!((*f).magic), &*addr_of!((*f).busy)) };
    let held = enter(magic, busy, FLIGHT_MAGIC, write)?;
    // SAFETY: live (magic) and guarded: the error slot is initialised and
    // only shared; the state is reached through a raw pointer.
    let (error, state) = unsafe {
        (
            &*addr_of!((*f).error),
            UnsafeCell::raw_get(addr_of!((*f).inner)),
        )
    };
    Ok((held, error, state))
}

/// Runs `g` on the state of the flight behind `f` with the checked
/// arguments `args`, holding its writer guard (alone: no other call on the
/// flight runs meanwhile), the last error cleared first and set on failure.
///
/// # Safety
/// As [`lock_flight`].
unsafe fn with_flight<A>(
    f: *const nart_flight,
    function: &'static str,
    args: Result<A, BadArg>,
    g: impl FnOnce(&mut FlightState, A) -> Done,
) -> nart_status {
    // SAFETY: forwarded caller contract; with the writer guard held no other
    // reference to the state exists.
    unsafe { flight_call(f, function, args, true, |st, a| g(&mut *st, a)) }
}

/// As [`with_flight`], read-only: readers may run together, never with a
/// call that writes (the error slot has its own lock).
///
/// # Safety
/// As [`lock_flight`].
unsafe fn with_flight_ref<A>(
    f: *const nart_flight,
    function: &'static str,
    args: Result<A, BadArg>,
    g: impl FnOnce(&FlightState, A) -> Done,
) -> nart_status {
    // SAFETY: forwarded caller contract; with a reader guard held only shared
    // references to the state exist.
    unsafe { flight_call(f, function, args, false, |st, a| g(&*st, a)) }
}

/// [`with_flight`] and [`with_flight_ref`]: `g` gets the state's pointer
/// with the guard (`write`: the writer's) held.
///
/// # Safety
/// As [`lock_flight`]; `g` makes only the references the guard allows.
unsafe fn flight_call<A>(
    f: *const nart_flight,
    function: &'static str,
    args: Result<A, BadArg>,
    write: bool,
    g: impl FnOnce(*mut FlightState, A) -> Done,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    let (_held, error, state) = match unsafe { lock_flight(f, write) } {
        Ok(v) => v,
        Err(s) => return s,
    };
    let a = match start(error, Stage::Planned, function, args) {
        Ok(a) => a,
        Err(s) => return s,
    };
    let status = match catch(|| g(state, a)) {
        Some(done) => settle(error, function, done),
        None => NART_PANIC,
    };
    finish(error, function, status)
}

/// The size in bytes of the memory a flight needs (at most `NART_FLIGHT_SIZE_MAX`).
///
/// Allocates nothing, does not block, thread-safe.
#[no_mangle]
pub extern "C" fn nart_flight_size() -> usize {
    core::mem::size_of::<nart_flight>()
}

/// The alignment in bytes a flight's memory needs (at most `NART_FLIGHT_ALIGN_MAX`).
///
/// Allocates nothing, does not block, thread-safe.
#[no_mangle]
pub extern "C" fn nart_flight_align() -> usize {
    core::mem::align_of::<nart_flight>()
}

/// Writes a fresh flight into `f`, field by field (each in its own frame:
/// the largest field's temporary is the stack's peak).
///
/// # Safety
/// `f` is valid for writes of one `nart_flight` and aligned.
unsafe fn flight_in_place(f: *mut nart_flight) {
    // SAFETY: (every write) `f` is valid and aligned; fields are addressed
    // without references to the uninitialised memory; after the writes
    // every field is initialised.
    unsafe {
        addr_of_mut!((*f).magic).write(AtomicU32::new(0));
        addr_of_mut!((*f).busy).write(AtomicU32::new(0));
        addr_of_mut!((*f).error).write(ErrorSlot::new());
        let s = UnsafeCell::raw_get(addr_of!((*f).inner));
        write_big(addr_of_mut!((*s).agent), FlightAgent::new);
        write_big(addr_of_mut!((*s).scratch), FlightScratch::new);
        let peers = addr_of_mut!((*s).peers).cast::<KnowledgeSnapshot>();
        let revs = addr_of_mut!((*s).revs).cast::<Revisions>();
        let deltas = addr_of_mut!((*s).deltas).cast::<PlanDeltaMessage>();
        for i in 0..MAX_AGENTS {
            write_big(peers.add(i), KnowledgeSnapshot::new);
            revs.add(i).write(Revisions::new());
            write_big(deltas.add(i), PlanDeltaMessage::new);
        }
    }
}

/// Starts the flight agent of UAV `uav` in the caller's memory `mem` of
/// `len` bytes (at least `nart_flight_size()`, aligned to
/// `nart_flight_align()`; a static buffer of `NART_FLIGHT_SIZE_MAX` bytes
/// aligned to `NART_FLIGHT_ALIGN_MAX` always fits) from planner `p`'s mission
/// and current plan: every path at revision 0, nothing known yet, the next
/// step to observe 0. Writes its handle to `*out`. The flight keeps a copy
/// of the plan; the planner must stay the one of this mission for its
/// meetings (`NART_WRONG_MISSION` otherwise).
///
/// Returns `NART_NULL_POINTER` (`mem` or `out` NULL), `NART_BUFFER_TOO_SMALL`
/// (`len`), `NART_BAD_ALIGNMENT`, `NART_INVALID_HANDLE`, `NART_WRONG_STATE`
/// (no plan, or the planner inside another call), `NART_OUT_OF_RANGE` (`uav`
/// at or past the number of UAVs). `*out` is written only on `NART_OK`; the reason of
/// a failure is in `nart_planner_last_error`. Pair with `nart_flight_deinit`.
///
/// Allocates nothing, does not block (it clears `nart_flight_size()` bytes).
/// Stack: as `nart_planner_init` (its largest table, about 1.8 MiB with the
/// default capacities, is built on the stack first; give the thread at least
/// 4 MiB; about 40 KiB with `NART_CAPACITY_SMALL`).
///
/// # Safety
/// `p` is NULL or a planner handle; `mem` is NULL or valid for writes of
/// `len` bytes and not otherwise used while the flight lives (and not a live
/// flight); `out` is NULL or points to a writable pointer.
#[no_mangle]
pub unsafe extern "C" fn nart_flight_init(
    mem: *mut c_void,
    len: usize,
    p: *mut nart_planner,
    uav: usize,
    out: *mut *mut nart_flight,
) -> nart_status {
    let args = (|| {
        let f = mem.cast::<nart_flight>();
        arg(f.cast_const(), "mem")?;
        arg(out.cast_const(), "out")?;
        let need = nart_flight_size();
        if len < need {
            let name = "nart_flight_size()";
            return Err(BadArg::bound(
                NART_BUFFER_TOO_SMALL,
                "len",
                len,
                need,
                "bytes",
                name,
            ));
        }
        Ok(f)
    })();
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner(p, "nart_flight_init", args, |s, f| {
            s.path(uav)?;
            // SAFETY: `f` is non-NULL, aligned and (caller contract) valid
            // for `len >= size_of::<nart_flight>()` bytes of writes.
            flight_in_place(f);
            // SAFETY: initialised just above; not yet shared (magic 0).
            let st = &mut *UnsafeCell::raw_get(addr_of!((*f).inner));
            st.agent
                .start(&s.mission, uav, &s.best)
                .map_err(flight_err(Input::Plan))?;
            (*addr_of!((*f).magic)).store(FLIGHT_MAGIC, Ordering::Release);
            // SAFETY: non-NULL, aligned; the caller promises it is writable.
            out.write(f);
            Ok(NART_OK)
        })
    }
}

/// Ends a flight made by `nart_flight_init`: its memory is the caller's again.
///
/// Returns `NART_NULL_POINTER`, `NART_BAD_ALIGNMENT`, `NART_INVALID_HANDLE`
/// (not a live flight), `NART_WRONG_STATE` (inside another call: nothing is
/// done). Allocates nothing, does not block.
///
/// # Safety
/// `f` is NULL or a pointer given by `nart_flight_init` whose memory is still valid.
#[no_mangle]
pub unsafe extern "C" fn nart_flight_deinit(f: *mut nart_flight) -> nart_status {
    guard(|| {
        // SAFETY: forwarded caller contract.
        let (held, _, state) = match unsafe { lock_flight(f, true) } {
            Ok(v) => v,
            Err(s) => return s,
        };
        // SAFETY: live and guarded: drop in place, then unmark.
        unsafe {
            core::ptr::drop_in_place(state);
            (*addr_of!((*f).magic)).store(0, Ordering::Release);
        }
        drop(held);
        NART_OK
    })
}

/// After flying step `step` (steps in order, each once, from 0): the UAV
/// adds its own visit of its plan's cell at `step` to its knowledge.
///
/// Returns `NART_NULL_POINTER`, `NART_BAD_ALIGNMENT`, `NART_INVALID_HANDLE`,
/// `NART_WRONG_STATE` (inside another call), `NART_OUT_OF_RANGE` (`step`
/// is not the next step, or past the end of the UAV's path; the expected
/// one is in `nart_flight_last_error`). Allocates nothing, does not block.
///
/// # Safety
/// `f` is NULL or a flight handle (live, or ended with its memory left as it was).
#[no_mangle]
pub unsafe extern "C" fn nart_flight_observe(f: *mut nart_flight, step: u16) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        with_flight(f, "nart_flight_observe", Ok(()), |st, ()| {
            st.agent.observe(step).map_err(flight_err(Input::Step))?;
            Ok(NART_OK)
        })
    }
}

/// Runs an encoder into `out` of `cap` bytes: the length to `*written`, or
/// `NART_BUFFER_TOO_SMALL` with the needed length in `*written`.
///
/// # Safety
/// `out` is NULL or valid for writing `cap` bytes; `written` non-NULL, aligned, writable.
unsafe fn encode_out(
    out: *mut u8,
    cap: usize,
    written: *mut usize,
    mut encode: impl FnMut(&mut [u8]) -> Result<usize, SessionError>,
) -> Done {
    let needed = match encode(&mut []) {
        Err(SessionError::Flight(_, FlightError::Wire(WireError::BufferTooSmall { needed }))) => {
            needed
        }
        Err(e) => return Err(e.into()),
        Ok(n) => n,
    };
    if cap < needed {
        // SAFETY: caller contract.
        unsafe { written.write(needed) };
        return Ok(NART_BUFFER_TOO_SMALL);
    }
    // SAFETY: `out` is NULL or valid for `cap >= needed` byte writes.
    let buf = unsafe { slice_out(out, needed, wire::MAX_MESSAGE_BYTES) }
        .map_err(|b| BadArg::new(b.status(NART_BUFFER_TOO_SMALL), "buf"))?;
    let n = encode(buf)?;
    // SAFETY: as above.
    unsafe { written.write(n) };
    Ok(NART_OK)
}

/// The names of `nart_flight_delta_message`'s message list.
const PEER_NAMES: ListNames = ("peer_msgs", "peer_lens", "n_peers", "NART_MAX_AGENTS - 1");
/// The names of `nart_flight_meet`'s message list.
const MEET_NAMES: ListNames = ("msgs", "lens", "n_msgs", "NART_FLIGHT_MAX_MESSAGES");

/// The parameter names of a message list: the messages, their lengths,
/// their count, and the header's name of the count's bound.
type ListNames = (&'static str, &'static str, &'static str, &'static str);

/// A caller's list of `n` messages (`msgs[i]`, `lens[i]` bytes), checked
/// before any slice is formed: `NART_NULL_POINTER` for a NULL array or
/// message, `NART_CAPACITY_EXCEEDED` for more than `max` messages,
/// `NART_BAD_MESSAGE` for a length above `NART_MESSAGE_MAX_BYTES`; the
/// refusal names the parameter (`names`) and the bound.
///
/// # Safety
/// `msgs` and `lens` are NULL or readable for `n` values, each `msgs[i]` NULL
/// or readable for `lens[i]` bytes, none written during `'a`.
unsafe fn message_list<'a>(
    msgs: *const *const u8,
    lens: *const usize,
    n: usize,
    max: usize,
    (msgs_param, lens_param, count, max_name): ListNames,
) -> Result<Vec<&'a [u8], NART_FLIGHT_MAX_MESSAGES>, BadArg> {
    let bad = |param: &'static str| {
        move |b: BadArray| {
            let count = (count, n, max, "messages", max_name);
            array_arg(b, NART_CAPACITY_EXCEEDED, param, count)
        }
    };
    // SAFETY: forwarded caller contract.
    let ptrs = unsafe { slice_in(msgs, n, max) }.map_err(bad(msgs_param))?;
    // SAFETY: as above.
    let lens = unsafe { slice_in(lens, n, max) }.map_err(bad(lens_param))?;
    let mut out = Vec::new();
    for (i, (&p, &len)) in ptrs.iter().zip(lens).enumerate() {
        if p.is_null() {
            return Err(BadArg::new(NART_NULL_POINTER, msgs_param));
        }
        // SAFETY: forwarded caller contract (bytes need no alignment).
        let m = unsafe { slice_in(p, len, wire::MAX_MESSAGE_BYTES) }.map_err(|_| {
            let name = "NART_MESSAGE_MAX_BYTES";
            let max = wire::MAX_MESSAGE_BYTES;
            BadArg::bound(NART_BAD_MESSAGE, lens_param, len, max, "bytes", name).at(i)
        })?;
        // At most `max <= NART_FLIGHT_MAX_MESSAGES` (slice_in's bound).
        let _ = out.push(m);
    }
    Ok(out)
}

/// Writes the knowledge message to send at a meeting (the UAV's knowledge
/// with its plan revisions, format version 3) into `buf` of `len` bytes
/// (`NART_KNOWLEDGE_MAX_BYTES` always suffice) and its length to `*written`.
///
/// Returns `NART_NULL_POINTER` (`written` NULL, or `buf` NULL with room),
/// `NART_BAD_ALIGNMENT`, `NART_INVALID_HANDLE`, `NART_WRONG_STATE`,
/// `NART_BUFFER_TOO_SMALL` (the needed length written to `*written`, `buf`
/// untouched). Allocates nothing, does not block.
///
/// # Safety
/// `f` is NULL or a flight handle; `buf` is NULL or valid for writing `len`
/// bytes; `written` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn nart_flight_knowledge_message(
    f: *const nart_flight,
    buf: *mut u8,
    len: usize,
    written: *mut usize,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        with_flight_ref(
            f,
            "nart_flight_knowledge_message",
            arg(written, "written"),
            |st, ()| {
                encode_out(buf, len, written, |out| {
                    st.agent
                        .outgoing_knowledge(out)
                        .map_err(flight_err(Input::Rendezvous))
                })
            },
        )
    }
}

/// Writes the plan delta to send at a meeting into `buf` of `len` bytes
/// (`NART_PLAN_DELTA_MAX_BYTES` always suffice) and its length to
/// `*written`: the paths this UAV holds newer than some of the teammates
/// whose knowledge messages are `peer_msgs` (`peer_lens[i]` bytes each,
/// `n_peers` of them, at most `NART_MAX_AGENTS - 1`) do; a delta without
/// entries when they are all up to date.
///
/// Each message is checked as `nart_flight_meet` checks a knowledge
/// message, with the same statuses and texts: it must have been made in
/// this flight's mission (its mission identity) by a team and grid of its
/// size.
///
/// Returns `NART_NULL_POINTER`, `NART_BAD_ALIGNMENT`, `NART_INVALID_HANDLE`,
/// `NART_WRONG_STATE`, `NART_CAPACITY_EXCEEDED` (`n_peers`), a received
/// message's status (`NART_TRUNCATED`, `NART_BAD_CRC`, `NART_WRONG_KIND`,
/// `NART_BAD_MESSAGE`, `NART_WRONG_MISSION` (made for another mission),
/// `NART_INVALID_ARGUMENT` (another team or grid size): its index in
/// `nart_flight_last_error`), `NART_BUFFER_TOO_SMALL` (the needed length
/// written to `*written`); `buf` and `*written` are untouched on an error
/// other than `NART_BUFFER_TOO_SMALL`.
/// Allocates nothing, does not block.
///
/// # Safety
/// `f` is NULL or a flight handle; `peer_msgs`/`peer_lens` NULL or readable
/// for `n_peers` values, each message readable for its length; `buf` NULL or
/// valid for writing `len` bytes; `written` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn nart_flight_delta_message(
    f: *mut nart_flight,
    peer_msgs: *const *const u8,
    peer_lens: *const usize,
    n_peers: usize,
    buf: *mut u8,
    len: usize,
    written: *mut usize,
) -> nart_status {
    let args = (|| {
        arg(written.cast_const(), "written")?;
        // SAFETY: forwarded caller contract.
        unsafe { message_list(peer_msgs, peer_lens, n_peers, MAX_AGENTS - 1, PEER_NAMES) }
    })();
    // SAFETY: forwarded caller contract.
    unsafe {
        with_flight(f, "nart_flight_delta_message", args, |st, peers| {
            encode_out(buf, len, written, |out| st.delta_message(&peers, out))
        })
    }
}

/// A meeting at step `step` (the step observed last) of the UAVs in
/// `members` (bit `u` = UAV `u`; this flight's UAV among them) with what the
/// teammates sent: `msgs[i]` of `lens[i]` bytes, `n_msgs` of them (at most
/// `NART_FLIGHT_MAX_MESSAGES`), each teammate's knowledge message and, if it
/// sent one, its plan delta, in any order. Merges the knowledge (elementwise
/// max), adopts newer paths of teammates, then, with `replan` not NULL,
/// replans the members' rest with the group (SPEC 11a: non-members' paths
/// and the plan's links with them kept), with that configuration's schedule,
/// chains and budget and a seed derived from the mission, step, members and
/// revisions, using the flight's working memory and planner `p`'s annealing
/// chain; `p` must hold the mission the flight was started from. `replan`
/// NULL: merge only. Writes `*out`.
///
/// Returns `NART_OK`, `NART_BUDGET_REACHED` (the replan used its budget:
/// the plan is valid), writing `*out`; or, with the flight unchanged (the
/// messages and `replan`'s values are checked before the merge; a replan
/// that fails after it, `NART_INVALID_MISSION`, keeps the merge) and the reason in
/// `nart_planner_last_error`: `NART_NULL_POINTER`, `NART_BAD_ALIGNMENT`,
/// `NART_INVALID_HANDLE` (`p` or `f`; the last error names `f` when the
/// planner is live), `NART_WRONG_STATE` (`p` without a
/// mission, or either inside another call), `NART_WRONG_MISSION` (`p`'s
/// mission, or a message's, is not the flight's), `NART_OUT_OF_RANGE`
/// (`step` is not the step observed last; a configuration value),
/// `NART_INVALID_ARGUMENT` (`members` without this UAV or naming a UAV the
/// mission lacks; a message of another grid or team), `NART_CAPACITY_EXCEEDED`
/// (`n_msgs`, more than `NART_MAX_AGENTS - 1` messages of a kind, or
/// `replan->chains` above `NART_MAX_CHAINS`), a message's status
/// (`NART_TRUNCATED`, `NART_BAD_CRC`, `NART_WRONG_KIND` (a delta without a
/// knowledge message too), `NART_BAD_MESSAGE`).
///
/// Allocates nothing. **Blocks** for the replan's budget.
///
/// # Safety
/// `f` is NULL or a flight handle and `p` NULL or a planner handle; `msgs`
/// and `lens` NULL or readable for `n_msgs` values, each message readable for
/// its length; `replan` NULL or readable; `out` NULL or writable.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn nart_flight_meet(
    f: *mut nart_flight,
    p: *mut nart_planner,
    step: u16,
    members: u32,
    msgs: *const *const u8,
    lens: *const usize,
    n_msgs: usize,
    replan: *const nart_plan_config,
    out: *mut nart_flight_meeting,
) -> nart_status {
    let args = (|| {
        arg(f.cast_const(), "f")?;
        arg(out.cast_const(), "out")?;
        let cfg = if replan.is_null() {
            None
        } else {
            // SAFETY: forwarded caller contract (non-NULL: readable).
            Some(unsafe { arg_read(replan, "replan") }?.to_core())
        };
        // SAFETY: forwarded caller contract.
        let msgs =
            unsafe { message_list(msgs, lens, n_msgs, NART_FLIGHT_MAX_MESSAGES, MEET_NAMES) }?;
        Ok((cfg, msgs))
    })();
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner(p, "nart_flight_meet", args, |s, (cfg, msgs)| {
            if s.mission().is_err() {
                return Err(SessionError::WrongState(Need::Mission).into());
            }
            // SAFETY: non-NULL, aligned; the caller promises a flight's memory.
            let (_held, _, state) = lock_flight(f, true).map_err(|st| {
                handle_arg(
                    st,
                    "f",
                    "f is inside another call (from another thread): nothing was done",
                    "f is not an initialised flight (never initialised, or already ended)",
                )
            })?;
            // SAFETY: the flight's writer guard is held until `_held` drops.
            let st = &mut *state;
            let mt = st.meet(&s.mission, &mut s.chain, step, members, &msgs, cfg.as_ref())?;
            let (seed, o) = match mt.replan {
                Some((seed, o)) => (seed, Some(o)),
                None => (0, None),
            };
            let res = nart_flight_meeting {
                adopted: mt.merge.adopted,
                ignored: mt.merge.ignored,
                conflicts: mt.merge.conflicts,
                behind: mt.behind,
                presumed_lost: mt.presumed_lost,
                replanned: u32::from(o.is_some()),
                seed,
                candidates: o.map_or(0, |o| o.candidates),
                before: o.map_or(nart_objective::default(), |o| objective_out(&o.current)),
                after: o.map_or(nart_objective::default(), |o| objective_out(&o.replanned)),
                digest: mt.digest,
            };
            // SAFETY: non-NULL, aligned; the caller promises it is writable.
            out.write(res);
            Ok(o.map_or(NART_OK, |o| outcome_status(o.outcome)))
        })
    }
}

/// Copies the flight's current path of UAV `uav` (cell indices, step 0
/// first) into `cells` (room for `cap`) and its length to `*len`; pass
/// `cells = NULL, cap = 0` to ask for the length.
///
/// Returns `NART_NULL_POINTER`, `NART_BAD_ALIGNMENT`, `NART_INVALID_HANDLE`,
/// `NART_WRONG_STATE`, `NART_OUT_OF_RANGE` (`uav` >= the number of UAVs),
/// `NART_BUFFER_TOO_SMALL` (the needed length written to `*len`).
/// Allocates nothing, does not block.
///
/// # Safety
/// `f` is NULL or a flight handle; `cells` NULL or valid for writing `cap`
/// values; `len` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn nart_flight_path_cells(
    f: *const nart_flight,
    uav: usize,
    cells: *mut u16,
    cap: usize,
    len: *mut usize,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        with_flight_ref(f, "nart_flight_path_cells", arg(len, "len"), |st, ()| {
            let path = flight_path(st, uav)?;
            read_path(path, cells, cap, len, |c| c)
        })
    }
}

/// UAV `uav`'s path of the flight's plan, or the refusal of a bad index.
fn flight_path(st: &FlightState, uav: usize) -> Result<&[u16], SessionError> {
    let n = st.agent.revisions().n as usize;
    let paths = &st.agent.plan().paths;
    match paths.get(uav) {
        Some(p) if uav < n => Ok(p.as_slice()),
        _ => Err(SessionError::Refused(crate::session::Refusal::NoSuchUav {
            uav,
            n_uavs: n,
        })),
    }
}

/// Writes the digest of the flight's plan and revisions to `*out`: members
/// of a meeting that computed the same plan have the same digest.
///
/// Returns `NART_NULL_POINTER`, `NART_BAD_ALIGNMENT`, `NART_INVALID_HANDLE`,
/// `NART_WRONG_STATE`. Allocates nothing, does not block.
///
/// # Safety
/// `f` is NULL or a flight handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn nart_flight_digest(f: *const nart_flight, out: *mut u64) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        with_flight_ref(f, "nart_flight_digest", arg(out, "out"), |st, ()| {
            Ok(write_out(out, st.agent.digest()))
        })
    }
}

/// Writes the revision of UAV `uav`'s path in the flight's plan to `*out`
/// (0 at the start; each replan the UAV took part in adds one).
///
/// Returns `NART_NULL_POINTER`, `NART_BAD_ALIGNMENT`, `NART_INVALID_HANDLE`,
/// `NART_WRONG_STATE`, `NART_OUT_OF_RANGE` (`uav`). Allocates nothing.
///
/// # Safety
/// `f` is NULL or a flight handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn nart_flight_revision(
    f: *const nart_flight,
    uav: usize,
    out: *mut u32,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        with_flight_ref(f, "nart_flight_revision", arg(out, "out"), |st, ()| {
            flight_path(st, uav)?;
            Ok(write_out(out, st.agent.revisions().get(uav)))
        })
    }
}

/// Copies the reason of the last failed call that took only this flight
/// (NUL-terminated, truncated to `len`) into `buf`: "" after a success.
///
/// Returns `NART_NULL_POINTER`, `NART_BAD_ALIGNMENT`, `NART_INVALID_HANDLE`,
/// `NART_WRONG_STATE` (inside another call), `NART_BUFFER_TOO_SMALL`
/// (truncated). Allocates nothing, does not block.
///
/// # Safety
/// `f` is NULL or a flight handle; `buf` NULL or valid for writes of `len` bytes.
#[no_mangle]
pub unsafe extern "C" fn nart_flight_last_error(
    f: *const nart_flight,
    buf: *mut c_char,
    len: usize,
) -> nart_status {
    if buf.is_null() {
        return NART_NULL_POINTER;
    }
    // SAFETY: forwarded caller contract.
    match unsafe { lock_flight(f, false) } {
        Err(s) => s,
        Ok((_held, e, _)) => {
            // SAFETY: `buf` is non-NULL and valid for `len` bytes.
            let copied = e.with(|t| unsafe { copy_text(&t.buf[..t.len], buf, len) });
            copied.unwrap_or(NART_WRONG_STATE)
        }
    }
}
