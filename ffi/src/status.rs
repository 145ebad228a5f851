//! Status codes: fixed numbers, never renumbered.

use core::ffi::{c_char, CStr};

/// What a fallible function returns. `NART_OK`, `NART_BUDGET_REACHED` and
/// `NART_CANCELLED` are successes (below 100); every other value is an error.
/// Numbers are fixed forever: a new status gets a new number.
pub type nart_status = i32;

/// Success.
pub const NART_OK: nart_status = 0;
/// Planning stopped because the candidate budget ran out: the plan is the
/// best found so far and valid. A success.
pub const NART_BUDGET_REACHED: nart_status = 1;
/// Planning stopped because the progress callback returned 0: the plan is the
/// best found so far and valid. A success.
pub const NART_CANCELLED: nart_status = 2;
/// A required pointer argument was NULL.
pub const NART_NULL_POINTER: nart_status = 100;
/// An argument is not one of its allowed values (an unknown enumeration
/// value or flag, a count that does not match, a malformed string).
pub const NART_INVALID_ARGUMENT: nart_status = 101;
/// A number is out of its range (NaN and infinities included), or an index
/// (UAV, cell coordinate) is past the end.
pub const NART_OUT_OF_RANGE: nart_status = 102;
/// An output buffer is too small; where the function has a length
/// out-parameter, the needed length was written to it.
pub const NART_BUFFER_TOO_SMALL: nart_status = 103;
/// The call is not allowed in the handle's current state (e.g. planning
/// before `nart_planner_build`, reading a path before planning), or the
/// planner, replan scratch or flight is inside another call: re-entrant
/// from a progress callback, or from another thread. Nothing was changed.
pub const NART_WRONG_STATE: nart_status = 104;
/// More of something than a compile-time capacity (`NART_MAX_*`) allows.
pub const NART_CAPACITY_EXCEEDED: nart_status = 105;
/// The mission does not validate; `nart_planner_last_error` says why.
pub const NART_INVALID_MISSION: nart_status = 106;
/// The plan does not fit the mission; `nart_planner_last_error` says why.
pub const NART_INVALID_PLAN: nart_status = 107;
/// No item of that name (e.g. an unknown radio profile).
pub const NART_NOT_FOUND: nart_status = 108;
/// The memory given to `nart_planner_init` is not aligned to `nart_planner_align()`
/// (or an output buffer is misaligned for its type).
pub const NART_BAD_ALIGNMENT: nart_status = 109;
/// An internal error (a Rust panic) was caught; the planner is unusable
/// until deinitialised. Never returned by a correct library.
pub const NART_PANIC: nart_status = 110;
/// A handle (a planner, a replan scratch or a flight) does not point to an
/// initialised object of its type (never initialised, or already ended).
/// Where a call takes several handles, `nart_planner_last_error` names the
/// one that is not (when the planner itself is live).
pub const NART_INVALID_HANDLE: nart_status = 111;
/// The heap allocation of `nart_planner_new` failed.
pub const NART_OUT_OF_MEMORY: nart_status = 112;
/// A received message is not a well-formed nartplan message: bad magic, a
/// format version this build does not read, an unknown kind, a length field
/// above the kind's worst case or not matching the bytes given, a malformed
/// payload, or content inconsistent with itself (a knowledge snapshot's; a
/// mission whose per-cell tables do not match its grid).
/// `nart_planner_last_error` says which.
pub const NART_BAD_MESSAGE: nart_status = 113;
/// A received message's CRC-32 does not match its bytes: it was damaged.
pub const NART_BAD_CRC: nart_status = 114;
/// A received message is valid but of another kind than the function reads
/// (e.g. a plan given to `nart_planner_load_mission`).
pub const NART_WRONG_KIND: nart_status = 115;
/// A received message is shorter than its header says (or than a header):
/// more bytes are needed.
pub const NART_TRUNCATED: nart_status = 116;
/// Replanning: a UAV's state does not agree with the current plan at the
/// rendezvous step `s0` (its cell or heading is not the plan's there, or it
/// is flying although its path ends before `s0`). `nart_planner_last_error`
/// names the UAV.
pub const NART_STATE_MISMATCH: nart_status = 117;
/// Replanning: every UAV is lost (`flying = 0` in every state): there is
/// nobody to plan for.
pub const NART_NO_FLYING_UAV: nart_status = 118;
/// A received plan or knowledge snapshot was made for another mission: the
/// mission identity it carries (a 64-bit hash of the whole mission, the same
/// on every target) is not the planner's mission's, even though grid and team
/// may match. `nart_planner_last_error` gives both identities.
pub const NART_WRONG_MISSION: nart_status = 119;

/// Every status, for tests and tables.
pub const ALL_STATUSES: [nart_status; 23] = [
    NART_OK,
    NART_BUDGET_REACHED,
    NART_CANCELLED,
    NART_NULL_POINTER,
    NART_INVALID_ARGUMENT,
    NART_OUT_OF_RANGE,
    NART_BUFFER_TOO_SMALL,
    NART_WRONG_STATE,
    NART_CAPACITY_EXCEEDED,
    NART_INVALID_MISSION,
    NART_INVALID_PLAN,
    NART_NOT_FOUND,
    NART_BAD_ALIGNMENT,
    NART_PANIC,
    NART_INVALID_HANDLE,
    NART_OUT_OF_MEMORY,
    NART_BAD_MESSAGE,
    NART_BAD_CRC,
    NART_WRONG_KIND,
    NART_TRUNCATED,
    NART_STATE_MISMATCH,
    NART_NO_FLYING_UAV,
    NART_WRONG_MISSION,
];

/// The text of a status (as `nart_status_str` returns it).
pub fn status_text(status: nart_status) -> &'static CStr {
    match status {
        NART_OK => c"ok",
        NART_BUDGET_REACHED => c"stopped at the candidate budget; the plan is valid",
        NART_CANCELLED => c"cancelled by the progress callback; the plan is the valid best so far",
        NART_NULL_POINTER => c"a required pointer is NULL",
        NART_INVALID_ARGUMENT => c"invalid argument (unknown enumeration value, flag or count)",
        NART_OUT_OF_RANGE => c"a number or an index is out of range (NaN included)",
        NART_BUFFER_TOO_SMALL => c"the output buffer is too small",
        NART_WRONG_STATE => c"call not allowed in the handle's current state (planner, replan scratch or flight), or the handle is inside another call",
        NART_CAPACITY_EXCEEDED => c"a compile-time capacity (NART_MAX_*) is exceeded",
        NART_INVALID_MISSION => c"the mission is invalid",
        NART_INVALID_PLAN => c"the plan does not fit the mission",
        NART_NOT_FOUND => c"not found",
        NART_BAD_ALIGNMENT => c"memory is misaligned",
        NART_PANIC => c"internal error (a panic was caught)",
        NART_INVALID_HANDLE => c"not an initialised handle (planner, replan scratch or flight)",
        NART_OUT_OF_MEMORY => c"out of memory",
        NART_BAD_MESSAGE => c"not a well-formed message (magic, version, kind, length or payload)",
        NART_BAD_CRC => c"the message's CRC does not match: it was damaged",
        NART_WRONG_KIND => c"the message is of another kind than expected",
        NART_TRUNCATED => c"the message is truncated",
        NART_STATE_MISMATCH => c"a UAV state does not agree with the plan at the rendezvous step",
        NART_NO_FLYING_UAV => c"every UAV is lost: nothing to replan",
        NART_WRONG_MISSION => c"the message was made for another mission",
        _ => c"unknown status",
    }
}

/// A static, NUL-terminated English description of `status` (`"unknown
/// status"` for a number that is not a status). Never NULL, never to be freed.
///
/// Allocates nothing, does not block, thread-safe.
#[no_mangle]
pub extern "C" fn nart_status_str(status: nart_status) -> *const c_char {
    status_text(status).as_ptr()
}

/// Whether `status` is a success (`NART_OK`, `NART_BUDGET_REACHED`,
/// `NART_CANCELLED`): 1 if so, 0 otherwise.
///
/// Allocates nothing, does not block, thread-safe.
#[no_mangle]
pub extern "C" fn nart_status_is_ok(status: nart_status) -> i32 {
    i32::from(matches!(
        status,
        NART_OK | NART_BUDGET_REACHED | NART_CANCELLED
    ))
}
