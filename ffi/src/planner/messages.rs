//! Messages through the C ABI: missions, plans and knowledge snapshots in the
//! envelopes of `nartplan_core::wire` (magic, format version, kind, length,
//! CRC-32), encoded into caller buffers and decoded into the planner.
//!
//! Encoders write the whole message or nothing: the needed length is worked
//! out first, so `NART_BUFFER_TOO_SMALL` leaves the buffer untouched and
//! writes the needed length to `*len` (pass `out = NULL, cap = 0` to ask).
//! Decoders check everything before they change the planner: on any error
//! the planner is as it was, and `nart_planner_last_error` names the problem.

use super::*;
use crate::errmap::{wire_status, Content};
use crate::session::SessionResult;
use nartplan_core::wire::{self, Form, Kind, WireError};

/// Worst-case size of a mission message (either form, envelope included),
/// bytes: a buffer this long holds any mission.
#[cfg(not(feature = "small"))]
pub const NART_MISSION_MAX_BYTES: usize = 17304;
/// Worst-case size of a mission message (either form, envelope included),
/// bytes: a buffer this long holds any mission.
#[cfg(feature = "small")]
pub const NART_MISSION_MAX_BYTES: usize = 1367;
/// Worst-case size of a plan message (envelope included), bytes.
#[cfg(not(feature = "small"))]
pub const NART_PLAN_MAX_BYTES: usize = 24637;
/// Worst-case size of a plan message (envelope included), bytes.
#[cfg(feature = "small")]
pub const NART_PLAN_MAX_BYTES: usize = 1185;
/// Worst-case size of a knowledge-snapshot message (envelope included; with
/// the sender's path revisions, format version 3), bytes.
#[cfg(not(feature = "small"))]
pub const NART_KNOWLEDGE_MAX_BYTES: usize = 65656;
/// Worst-case size of a knowledge-snapshot message (envelope included; with
/// the sender's path revisions, format version 3), bytes.
#[cfg(feature = "small")]
pub const NART_KNOWLEDGE_MAX_BYTES: usize = 1083;
/// Worst-case size of any message, bytes: the largest of
/// `NART_MISSION_MAX_BYTES`, `NART_PLAN_MAX_BYTES`, `NART_KNOWLEDGE_MAX_BYTES`.
#[cfg(not(feature = "small"))]
pub const NART_MESSAGE_MAX_BYTES: usize = 65656;
/// Worst-case size of any message, bytes: the largest of
/// `NART_MISSION_MAX_BYTES`, `NART_PLAN_MAX_BYTES`, `NART_KNOWLEDGE_MAX_BYTES`.
#[cfg(feature = "small")]
pub const NART_MESSAGE_MAX_BYTES: usize = 1367;

/// `nart_message_kind`: a mission, its POC map exact.
pub const NART_MESSAGE_KIND_MISSION: u32 = 1;
/// `nart_message_kind`: a mission, its POC map quantised (the compact form).
pub const NART_MESSAGE_KIND_MISSION_COMPACT: u32 = 2;
/// `nart_message_kind`: a plan (one path per UAV).
pub const NART_MESSAGE_KIND_PLAN: u32 = 3;
/// `nart_message_kind`: one agent's knowledge snapshot.
pub const NART_MESSAGE_KIND_KNOWLEDGE: u32 = 4;
/// `nart_message_kind`: a plan delta (`nart_flight_delta_message`).
pub const NART_MESSAGE_KIND_PLAN_DELTA: u32 = 5;

// The header's numbers are literals; these keep them equal to the core's.
const _: () = {
    assert!(NART_MISSION_MAX_BYTES == wire::MISSION_MAX_BYTES);
    assert!(NART_PLAN_MAX_BYTES == wire::PLAN_MAX_BYTES);
    assert!(NART_KNOWLEDGE_MAX_BYTES == wire::KNOWLEDGE_MAX_BYTES);
    assert!(NART_MESSAGE_MAX_BYTES == wire::MAX_MESSAGE_BYTES);
    assert!(NART_MESSAGE_KIND_MISSION == Kind::Mission as u32);
    assert!(NART_MESSAGE_KIND_MISSION_COMPACT == Kind::MissionCompact as u32);
    assert!(NART_MESSAGE_KIND_PLAN == Kind::Plan as u32);
    assert!(NART_MESSAGE_KIND_KNOWLEDGE == Kind::Knowledge as u32);
    assert!(NART_MESSAGE_KIND_PLAN_DELTA == Kind::PlanDelta as u32);
};

/// Runs an encoder twice: first into no room at all, which writes nothing
/// and gives the message's exact length, then, if `cap` is enough, into
/// `out`. Writes the length to `*len` on success and on `NART_BUFFER_TOO_SMALL`
/// (`out` untouched then).
///
/// # Safety
/// `out` is NULL or valid for writing `cap` bytes; `len` is non-NULL, aligned and writable.
unsafe fn encode_into(
    out: *mut u8,
    cap: usize,
    len: *mut usize,
    mut encode: impl FnMut(&mut [u8]) -> SessionResult<usize>,
) -> Done {
    let needed = match encode(&mut []) {
        Err(SessionError::Wire(_, WireError::BufferTooSmall { needed })) => needed,
        Err(e) => return Err(e.into()),
        Ok(n) => n,
    };
    if cap < needed {
        // SAFETY: `len` is non-NULL, aligned and writable (caller contract).
        unsafe { len.write(needed) };
        return Ok(NART_BUFFER_TOO_SMALL);
    }
    // SAFETY: `out` is NULL or (caller contract) valid for `cap >= needed`
    // byte writes, and no other reference to those bytes exists during the
    // call; only the `needed` bytes the message takes are sliced.
    let buf = unsafe { slice_out(out, needed, wire::MAX_MESSAGE_BYTES) }
        .map_err(|b| BadArg::new(b.status(NART_BUFFER_TOO_SMALL), "out"))?;
    let n = encode(buf)?;
    // SAFETY: as above.
    unsafe { len.write(n) };
    Ok(NART_OK)
}

/// A received message as a slice: `NART_NULL_POINTER` when `msg` is NULL
/// (whatever `len`), `NART_BAD_MESSAGE` when `len` is above
/// `NART_MESSAGE_MAX_BYTES` (no message is that long: bytes after its CRC),
/// checked before the slice is formed.
///
/// # Safety
/// `msg` is NULL or valid for reading `len` bytes, not written during `'a`.
unsafe fn message<'a>(msg: *const u8, len: usize) -> Result<&'a [u8], nart_status> {
    if msg.is_null() {
        return Err(NART_NULL_POINTER);
    }
    // SAFETY: forwarded caller contract (bytes need no alignment).
    unsafe { slice_in(msg, len, wire::MAX_MESSAGE_BYTES) }.map_err(|b| b.status(NART_BAD_MESSAGE))
}

/// [`message`] as the argument `msg` of a planner call (a too long one is
/// named in `nart_planner_last_error`).
///
/// # Safety
/// As [`message`].
unsafe fn message_arg<'a>(msg: *const u8, len: usize) -> Result<&'a [u8], BadArg> {
    // SAFETY: forwarded caller contract.
    unsafe { message(msg, len) }.map_err(|status| match status {
        NART_BAD_MESSAGE => {
            let (max, name) = (wire::MAX_MESSAGE_BYTES, "NART_MESSAGE_MAX_BYTES");
            BadArg::bound(status, "len", len, max, "bytes", name)
        }
        _ => BadArg::new(status, "msg"),
    })
}

/// Checks a message's envelope (buffer length, magic, format version, kind,
/// length field, CRC-32) and writes its kind to `*kind_out`
/// (`NART_MESSAGE_KIND_*`): use it to dispatch a received message to the
/// right loader. The payload is not decoded.
///
/// Returns `NART_NULL_POINTER` (`msg` or `kind_out` NULL),
/// `NART_BAD_ALIGNMENT` (`kind_out`), `NART_TRUNCATED` (fewer bytes than
/// the header says: wait for more), `NART_BAD_MESSAGE` (`len` above
/// `NART_MESSAGE_MAX_BYTES`, bad magic, unsupported version, unknown kind,
/// length field above the kind's worst case, or bytes after the CRC),
/// `NART_BAD_CRC` (damaged). `*kind_out` is written only on `NART_OK`:
/// `NART_MESSAGE_KIND_MISSION`, `_MISSION_COMPACT`, `_PLAN`, `_KNOWLEDGE`
/// or `_PLAN_DELTA` (a flight's plan delta).
///
/// Allocates nothing, does not block, thread-safe.
///
/// # Safety
/// `msg` is NULL or valid for reading `len` bytes; `kind_out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn nart_message_kind(
    msg: *const u8,
    len: usize,
    kind_out: *mut u32,
) -> nart_status {
    guard(|| {
        if kind_out.is_null() {
            return NART_NULL_POINTER;
        }
        // SAFETY: forwarded caller contract.
        let bytes = match unsafe { message(msg, len) } {
            Ok(b) => b,
            Err(s) => return s,
        };
        match wire::open(bytes) {
            // SAFETY: `kind_out` is non-NULL; the caller promises it is writable.
            Ok(env) => unsafe { write_out(kind_out, env.kind as u32) },
            // Only envelope errors arise here; they map alike for every content.
            Err(e) => wire_status(&e, Content::Knowledge),
        }
    })
}

/// Encodes the built mission (its configuration, agents, valid mask and POC
/// map) into `out` (room for `cap` bytes) and writes the message length to
/// `*len`: at most `NART_MISSION_MAX_BYTES`. `compact` = 0 sends every value
/// exactly (`NART_MESSAGE_KIND_MISSION`: the receiver's mission equals this
/// one bit for bit, its identity included); 1 quantises the POC map to 16
/// bits of its largest value, rounded down
/// (`NART_MESSAGE_KIND_MISSION_COMPACT`: each value loses at most about
/// 1.5e-5 of the largest; a uniform map is exact). Both forms carry this
/// mission's identity, so a mission received in the compact form and sent
/// on in either form still takes the first sender's plans and knowledge.
///
/// Returns `NART_NULL_POINTER` (`p` or `len` NULL, or `out` NULL with
/// `cap` enough), `NART_INVALID_HANDLE`, `NART_WRONG_STATE` (no mission:
/// build or load one first), `NART_INVALID_ARGUMENT` (`compact` not 0 or 1),
/// `NART_BUFFER_TOO_SMALL` (the needed length is written to `*len`, `out`
/// untouched; pass `out = NULL, cap = 0` to ask).
///
/// Allocates nothing, does not block (it uses about 40 KiB of stack with the
/// default capacities on x86-64, `tests/c/stack.c`: within 64 KiB); may run
/// concurrently with other readers of the same planner.
///
/// # Safety
/// `p` is NULL or a live planner not written during the call; `out` is NULL
/// or valid for writing `cap` bytes; `len` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn nart_planner_encode_mission(
    p: *const nart_planner,
    compact: u32,
    out: *mut u8,
    cap: usize,
    len: *mut usize,
) -> nart_status {
    const F: &str = "nart_planner_encode_mission";
    let args = arg(len, "len").and_then(|()| {
        match conv("compact", flag_of(compact, "compact must be 0 or 1"))? {
            false => Ok(Form::Full),
            true => Ok(Form::Compact),
        }
    });
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner_ref(p, F, args, |s, form| {
            // SAFETY: forwarded caller contract (`out`, `cap`, `len`).
            encode_into(out, cap, len, |buf| s.encode_mission(form, buf))
        })
    }
}

/// Decodes a mission message (either form) into the planner's mission,
/// through the same validation as `nart_planner_build`. On success the
/// planner is "built" with the received mission: no plan, its knowledge
/// table cleared. The planner's settings (what the setters set) are not
/// changed: a setter afterwards sends it back to "configuring", and
/// `nart_planner_build` then builds from those settings, not from the
/// received mission.
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`, `NART_TRUNCATED`,
/// `NART_BAD_MESSAGE` (including a payload inconsistent with itself, such
/// as a per-cell table whose length is not its grid's), `NART_BAD_CRC`,
/// `NART_WRONG_KIND` (not a mission), and for content that does not
/// validate the statuses of `nart_planner_build` (`NART_OUT_OF_RANGE`,
/// `NART_CAPACITY_EXCEEDED`, `NART_INVALID_MISSION`), the reason in
/// `nart_planner_last_error`. On any error the planner is as
/// it was (state, mission, plan).
///
/// Allocates nothing; does not block (a few milliseconds; it uses about
/// 270 KiB of stack with the default capacities on x86-64, `tests/c/stack.c`:
/// within 320 KiB, so not from a thread of 256 KiB). Not thread-safe for the
/// same planner.
///
/// # Safety
/// `p` is NULL or a live planner, not used by another thread during the
/// call; `msg` is NULL or valid for reading `len` bytes.
#[no_mangle]
pub unsafe extern "C" fn nart_planner_load_mission(
    p: *mut nart_planner,
    msg: *const u8,
    len: usize,
) -> nart_status {
    // SAFETY: forwarded caller contract (`msg` readable for `len` bytes).
    let args = arg(msg, "msg").and_then(|()| unsafe { message_arg(msg, len) });
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner(p, "nart_planner_load_mission", args, |s, bytes| {
            s.load_mission(bytes)?;
            Ok(NART_OK)
        })
    }
}

/// Encodes the current plan (one path of cell indices per UAV, with the
/// grid's width and height and the mission's identity) into `out` (room for `cap` bytes) and writes
/// the message length to `*len`: at most `NART_PLAN_MAX_BYTES`.
///
/// Returns `NART_NULL_POINTER` (`p` or `len` NULL, or `out` NULL with
/// `cap` enough), `NART_INVALID_HANDLE`, `NART_WRONG_STATE` (no plan),
/// `NART_BUFFER_TOO_SMALL` (the needed length is written to `*len`, `out`
/// untouched; pass `out = NULL, cap = 0` to ask).
///
/// Allocates nothing, does not block; may run concurrently with other
/// readers of the same planner.
///
/// # Safety
/// `p` is NULL or a live planner not written during the call; `out` is NULL
/// or valid for writing `cap` bytes; `len` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn nart_planner_encode_plan(
    p: *const nart_planner,
    out: *mut u8,
    cap: usize,
    len: *mut usize,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner_ref(p, "nart_planner_encode_plan", arg(len, "len"), |s, ()| {
            // SAFETY: forwarded caller contract (`out`, `cap`, `len`).
            encode_into(out, cap, len, |buf| s.encode_plan(buf))
        })
    }
}

/// Decodes a plan message and loads it as `nart_set_plan` does: its grid
/// must be the mission's, it must have been made for this mission (the
/// mission identity it carries), and it is checked against the mission
/// (adjacency, validity, fixed starts, energy) and its objective computed
/// (the knowledge table then holds the end of this plan).
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`, `NART_WRONG_STATE`
/// (no mission), `NART_TRUNCATED`, `NART_BAD_MESSAGE`, `NART_BAD_CRC`,
/// `NART_WRONG_KIND` (not a plan), `NART_CAPACITY_EXCEEDED`,
/// `NART_INVALID_PLAN` (another grid, or a plan that does not fit the
/// mission), `NART_WRONG_MISSION` (a plan of another mission, even with the
/// same grid and UAVs), the reason in `nart_planner_last_error`; on any error the
/// previous plan, if any, is kept. On success the planner is "planned".
///
/// Allocates nothing, does not block (milliseconds). Not thread-safe for the
/// same planner.
///
/// # Safety
/// `p` is NULL or a live planner, not used by another thread during the
/// call; `msg` is NULL or valid for reading `len` bytes.
#[no_mangle]
pub unsafe extern "C" fn nart_planner_load_plan(
    p: *mut nart_planner,
    msg: *const u8,
    len: usize,
) -> nart_status {
    // SAFETY: forwarded caller contract (`msg` readable for `len` bytes).
    let args = arg(msg, "msg").and_then(|()| unsafe { message_arg(msg, len) });
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner(p, "nart_planner_load_plan", args, |s, bytes| {
            s.load_plan(bytes)?;
            Ok(NART_OK)
        })
    }
}

/// Encodes agent `agent`'s knowledge snapshot (SPEC sections 5 and 8): its
/// visit counts `HC[agent][n][c]` for every agent `n` and cell `c` of the
/// planner's knowledge table, taken at step `step`, with its last exchanges
/// with an explorer at `last_etd` and with a relay at `last_relay` (both at
/// most `step`). Writes the message length to `*len`: at most
/// `NART_KNOWLEDGE_MAX_BYTES`.
///
/// The knowledge table is the planner's own: cleared (nobody knows
/// anything) when a mission is built or loaded; every agent's knowledge at
/// the end of the current plan after `nart_evaluate`, `nart_set_plan` or
/// `nart_planner_load_plan` (`nart_plan` does not update it: call
/// `nart_evaluate` after it); raised by `nart_planner_merge_knowledge`.
///
/// Returns `NART_NULL_POINTER` (`p` or `len` NULL, or `out` NULL with
/// `cap` enough), `NART_INVALID_HANDLE`, `NART_WRONG_STATE` (no mission),
/// `NART_OUT_OF_RANGE` (`agent` not an agent of the mission, a step above
/// 65535, a last exchange after `step`), `NART_BUFFER_TOO_SMALL` (the needed
/// length is written to `*len`, `out` untouched; pass `out = NULL, cap = 0`
/// to ask).
///
/// The planner is not `const`: the snapshot (about 8 KiB) is built in the
/// planner's memory, not on the stack. Allocates nothing, does not block;
/// not thread-safe for the same planner.
///
/// # Safety
/// `p` is NULL or a live planner, not used by another thread during the
/// call; `out` is NULL or valid for writing `cap` bytes; `len` is NULL or writable.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn nart_planner_encode_knowledge(
    p: *mut nart_planner,
    agent: u32,
    step: u32,
    last_etd: u32,
    last_relay: u32,
    out: *mut u8,
    cap: usize,
    len: *mut usize,
) -> nart_status {
    let steps = |v: u32| {
        u16::try_from(v).map_err(|_| BadArg {
            status: NART_OUT_OF_RANGE,
            param: "step",
            what: Some("step and last-exchange steps must be at most 65535"),
            bound: None,
        })
    };
    let args =
        arg(len, "len").and_then(|()| Ok((steps(step)?, steps(last_etd)?, steps(last_relay)?)));
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner(
            p,
            "nart_planner_encode_knowledge",
            args,
            |s, (step, etd, relay)| {
                s.capture(agent as usize, step, etd, relay)?;
                let s = &*s;
                // SAFETY: forwarded caller contract (`out`, `cap`, `len`).
                encode_into(out, cap, len, |buf| s.encode_snapshot(buf))
            },
        )
    }
}

/// Decodes a partner's knowledge snapshot and merges it into agent
/// `agent`'s knowledge in the planner's table (SPEC section 5): for every
/// agent `n` and cell `c`, `HC[agent][n][c] = max(HC[agent][n][c],
/// snapshot)`. The snapshot must be of a team and grid the size of the
/// mission's, taken in this mission (its mission identity). See `nart_planner_encode_knowledge` for what the table holds;
/// the next `nart_evaluate`, `nart_set_plan` or `nart_planner_load_plan`
/// recomputes it from the plan (merges are then lost).
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`, `NART_WRONG_STATE`
/// (no mission), `NART_OUT_OF_RANGE` (`agent` not an agent of the mission),
/// `NART_TRUNCATED`, `NART_BAD_MESSAGE` (including inconsistent content: an
/// agent outside its team, a last exchange after its step),
/// `NART_BAD_CRC`, `NART_WRONG_KIND` (not a knowledge snapshot),
/// `NART_CAPACITY_EXCEEDED`, `NART_INVALID_ARGUMENT` (the snapshot's team or
/// grid size is not the mission's), `NART_WRONG_MISSION` (a snapshot of
/// another mission), the reason in
/// `nart_planner_last_error`; on any error the table is as it was.
///
/// Allocates nothing (the snapshot is decoded into the planner's memory),
/// does not block. Not thread-safe for the same planner.
///
/// # Safety
/// `p` is NULL or a live planner, not used by another thread during the
/// call; `msg` is NULL or valid for reading `len` bytes.
#[no_mangle]
pub unsafe extern "C" fn nart_planner_merge_knowledge(
    p: *mut nart_planner,
    agent: u32,
    msg: *const u8,
    len: usize,
) -> nart_status {
    // SAFETY: forwarded caller contract (`msg` readable for `len` bytes).
    let args = arg(msg, "msg").and_then(|()| unsafe { message_arg(msg, len) });
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner(p, "nart_planner_merge_knowledge", args, |s, bytes| {
            s.merge_knowledge(agent as usize, bytes)?;
            Ok(NART_OK)
        })
    }
}
