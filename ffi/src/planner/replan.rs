//! Replanning at a rendezvous through the C ABI (SPEC section 11, issue 5):
//! the UAVs' states at the rendezvous step `s0`, the merged knowledge, the
//! last exchanges and an optional updated POC map in; a new plan for the
//! steps after `s0` out, everything up to `s0` unchanged.
//!
//! The replan's working memory (the remainder mission and its plans, about
//! 390 KiB at the default capacity, 13 KiB with `small`) is a separate caller-owned block, the `nart_replan_scratch`
//! (`nart_replan_scratch_size`, `_align`, `_init`, `_deinit`), so a planner
//! that never replans does not carry it; the annealing chain is the planner's own.

use super::*;
use crate::session::Known;
use nartplan_core::plan::replan::ReplanScratch;
use nartplan_core::{LastExchange, UavState};

/// `"NRSC"`: marks an initialised replan scratch.
const SCRATCH_MAGIC: u32 = 0x4E52_5343;

/// An upper bound of `nart_replan_scratch_size()` on every supported target:
/// size a static buffer with it when the size must be known at compile time.
#[cfg(not(feature = "small"))]
pub const NART_REPLAN_SCRATCH_SIZE_MAX: usize = 524_288;
/// An upper bound of `nart_replan_scratch_size()` on every supported target:
/// size a static buffer with it when the size must be known at compile time.
#[cfg(feature = "small")]
pub const NART_REPLAN_SCRATCH_SIZE_MAX: usize = 16_384;
/// An upper bound of `nart_replan_scratch_align()` on every supported target.
pub const NART_REPLAN_SCRATCH_ALIGN_MAX: usize = 16;

const _: () = assert!(core::mem::size_of::<nart_replan_scratch>() <= NART_REPLAN_SCRATCH_SIZE_MAX);
const _: () =
    assert!(core::mem::align_of::<nart_replan_scratch>() <= NART_REPLAN_SCRATCH_ALIGN_MAX);

/// A UAV's state at the rendezvous step (`nart_uav_state_at` gives the
/// state it has if it flew the current plan exactly).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct nart_uav_state {
    /// Cell index (`y * width + x`) the UAV occupies; ignored for a lost UAV.
    pub cell: u16,
    /// Direction of its last move, `0..=7` counter-clockwise from +x in
    /// steps of 45 degrees: 0 = +x, 1 = +x+y, 2 = +y, 3 = -x+y, 4 = -x,
    /// 5 = -x-y, 6 = -y, 7 = +x-y (x along a row, y across rows; cell index
    /// `y * width + x`); -1 when it has not moved. Ignored for a lost UAV
    /// (but still checked). `nart_uav_state_from_position` converts degrees.
    pub heading: i8,
    /// 1: still flying; 0: lost (its path is cut after `s0`, the others
    /// take over its area). Any other value is `NART_INVALID_ARGUMENT`.
    pub flying: u8,
    /// Energy it may still spend, units, in `[0, E0]`; ignored for a lost UAV.
    pub energy: f32,
}

/// An agent's last exchanges, absolute steps (from the start of the
/// mission), at most `s0`: `s0` for those who exchange at the rendezvous.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct nart_last_exchange {
    /// Last exchange resetting `VoM^ETD` (any exchange without the role-based loop).
    pub etd: u16,
    /// Last exchange with a relay (resets `VoM^R` in the role-based loop).
    pub relay: u16,
}

/// What `nart_replan` starts from: the mission's state at the rendezvous
/// step `s0`. Fill it with `nart_rendezvous_default` first, then set the
/// fields. The arrays are the caller's and only read during the call.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct nart_rendezvous {
    /// The rendezvous step (absolute, from the start of the mission).
    pub s0: u16,
    /// Each UAV's state at `s0`, UAV order: exactly the mission's UAV count.
    pub states: *const nart_uav_state,
    /// Entries of `states`.
    pub n_states: usize,
    /// Each agent's last exchanges, mission order: exactly the mission's agent count.
    pub last_exchange: *const nart_last_exchange,
    /// Entries of `last_exchange`.
    pub n_last_exchange: usize,
    /// Where the known visits (SPEC section 5) come from: `>= 0`, the
    /// planner's knowledge table, the view of that agent (mission order;
    /// `visits` must then be empty); -1, `visits` (default).
    pub knowledge_agent: i32,
    /// With `knowledge_agent == -1`: the visit count of each cell (one per
    /// cell of the grid), or none (`n_visits == 0`: no visit is known).
    pub visits: *const u16,
    /// Entries of `visits`: 0 or `width * height`.
    pub n_visits: usize,
    /// An updated POC map for the rest of the mission (one value per cell,
    /// total at most 1), used as the new prior instead of the mission's map
    /// discounted by the known visits; `n_poc == 0`: none (default).
    pub poc: *const f32,
    /// Entries of `poc`: 0 or `width * height`.
    pub n_poc: usize,
}

/// How a replan ended (`nart_replan`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct nart_replan_result {
    /// The objective over the rest of the mission (the remainder mission
    /// from `s0` on) of the current plan's remainder, repaired if needed.
    pub before: nart_objective,
    /// The objective over the rest of the new plan: its score (`j` minus
    /// `penalty`) is at least `before`'s.
    pub after: nart_objective,
    /// Candidates evaluated, all chains together (at most the budget).
    pub candidates: u64,
    /// 1 if the current remainder had to be repaired (a UAV with less energy
    /// than its planned path needs: cut, then extended greedily), else 0.
    pub repaired: u32,
}

/// The replan's working memory (opaque to C). Lives in memory the caller
/// provides; see `nart_replan_scratch_size`, `_align`, `_init`. As the
/// planner, it has a call guard: a replan or deinit while another call holds
/// the scratch returns `NART_WRONG_STATE` and touches nothing else.
pub struct nart_replan_scratch {
    /// `SCRATCH_MAGIC` while initialised.
    magic: AtomicU32,
    /// The call guard (0 free, else held by one call).
    busy: AtomicU32,
    /// The working memory, reached only through a held guard.
    inner: UnsafeCell<ReplanScratch>,
}

/// Takes the call guard of the scratch behind `s` (non-NULL, aligned).
///
/// # Safety
/// `s` points to memory holding a `nart_replan_scratch` written by
/// `nart_replan_scratch_init` (possibly ended since) or all zero bytes.
unsafe fn lock_scratch<'a>(
    s: *const nart_replan_scratch,
) -> Result<(Held<'a>, *mut ReplanScratch), nart_status> {
    // SAFETY: the caller promises the memory of a scratch; only its atomic
    // fields are referenced before the guard is held.
    let (magic, busy) = unsafe { (&*addr_of!((*s).magic), &*addr_of!((*s).busy)) };
    let held = enter(magic, busy, SCRATCH_MAGIC, true)?;
    // SAFETY: as above; a raw pointer, no reference yet.
    let inner = unsafe { UnsafeCell::raw_get(addr_of!((*s).inner)) };
    Ok((held, inner))
}

/// A C state, converted: its heading `-1..=7`, its `flying` 0 or 1.
fn state_of(s: &nart_uav_state) -> Result<UavState, BadArg> {
    let heading = match s.heading {
        -1 => None,
        h @ 0..=7 => Some(h as u8),
        _ => {
            return Err(BadArg {
                status: NART_INVALID_ARGUMENT,
                param: "at->states",
                what: Some("a UAV state's heading must be -1 (none) or 0..7"),
                bound: None,
            })
        }
    };
    let flying = conv(
        "at->states",
        flag_of(u32::from(s.flying), "a UAV state's flying must be 0 or 1"),
    )?;
    Ok(UavState {
        cell: s.cell,
        heading,
        energy: s.energy,
        flying,
    })
}

/// Fills `*out` with the defaults of a rendezvous: `s0 = 0`, no states, no
/// last exchanges, `knowledge_agent = -1` with no visits (nothing known),
/// no updated POC map.
///
/// Returns `NART_NULL_POINTER` if `out` is NULL. Allocates nothing, does not
/// block, thread-safe.
///
/// # Safety
/// `out` is NULL or points to writable memory for one `nart_rendezvous`.
#[no_mangle]
pub unsafe extern "C" fn nart_rendezvous_default(out: *mut nart_rendezvous) -> nart_status {
    guard(|| {
        if out.is_null() {
            return NART_NULL_POINTER;
        }
        let v = nart_rendezvous {
            s0: 0,
            states: core::ptr::null(),
            n_states: 0,
            last_exchange: core::ptr::null(),
            n_last_exchange: 0,
            knowledge_agent: -1,
            visits: core::ptr::null(),
            n_visits: 0,
            poc: core::ptr::null(),
            n_poc: 0,
        };
        // SAFETY: `out` is non-NULL; the caller promises it is writable.
        unsafe { write_out(out, v) }
    })
}

/// Sets the planner's knowledge table to what every agent knows after the
/// exchanges of step `step` when the team flies the current plan (SPEC
/// sections 5 and 7): the knowledge at a rendezvous in the middle of the
/// mission. Then `nart_replan` with `knowledge_agent` set uses one agent's
/// view of it, and `nart_planner_encode_knowledge` sends it. A `step` at or
/// past the end of the plan gives the end of the plan (as `nart_evaluate`
/// leaves it).
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`, `NART_WRONG_STATE`
/// (no plan). Allocates nothing, does not block (about one exact
/// evaluation). It writes the knowledge table: concurrent calls on the same
/// planner get `NART_WRONG_STATE`.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it was).
#[no_mangle]
pub unsafe extern "C" fn nart_planner_knowledge_at(p: *mut nart_planner, step: u16) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner(p, "nart_planner_knowledge_at", Ok(()), |s, ()| {
            s.knowledge_at(step)?;
            Ok(NART_OK)
        })
    }
}

/// Writes to `*out` the state UAV `uav` has at step `s0` if it flew the
/// current plan exactly: its cell at `s0`, the direction of its last move
/// (-1 at step 0), `E0` minus the energy of its path up to `s0` (at least
/// 0), `flying = 1`. Set `flying = 0` to declare it lost.
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`, `NART_WRONG_STATE`
/// (no plan), `NART_OUT_OF_RANGE` (`uav` >= the number of UAVs, or its path
/// ends before `s0`). `*out` is written only on `NART_OK`.
///
/// Allocates nothing, does not block. It sets the last error: concurrent
/// calls on the same planner get `NART_WRONG_STATE`.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it was);
/// `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn nart_uav_state_at(
    p: *mut nart_planner,
    uav: usize,
    s0: u16,
    out: *mut nart_uav_state,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner(p, "nart_uav_state_at", arg(out, "out"), |s, ()| {
            let st = s.uav_state_at(uav, s0)?;
            // SAFETY: `out` is non-NULL and aligned; the caller promises it is writable.
            Ok(write_out(out, state_out(&st)))
        })
    }
}

/// The size in bytes of the memory a replan scratch needs (at most
/// `NART_REPLAN_SCRATCH_SIZE_MAX`).
///
/// Allocates nothing, does not block, thread-safe.
#[no_mangle]
pub extern "C" fn nart_replan_scratch_size() -> usize {
    core::mem::size_of::<nart_replan_scratch>()
}

/// The alignment in bytes a replan scratch's memory needs (at most
/// `NART_REPLAN_SCRATCH_ALIGN_MAX`).
///
/// Allocates nothing, does not block, thread-safe.
#[no_mangle]
pub extern "C" fn nart_replan_scratch_align() -> usize {
    core::mem::align_of::<nart_replan_scratch>()
}

/// Initialises a replan scratch in the caller's memory `mem` of `len` bytes
/// (at least `nart_replan_scratch_size()`, aligned to
/// `nart_replan_scratch_align()`; a static buffer of
/// `NART_REPLAN_SCRATCH_SIZE_MAX` bytes aligned to
/// `NART_REPLAN_SCRATCH_ALIGN_MAX` always fits) and writes its handle to
/// `*out`. One scratch serves any number of replans, of any planner (one at a
/// time).
///
/// Returns `NART_NULL_POINTER`, `NART_BUFFER_TOO_SMALL` (`len` too small),
/// `NART_BAD_ALIGNMENT`; `*out` is written only on `NART_OK`. Pair with
/// `nart_replan_scratch_deinit`.
///
/// Allocates nothing, does not block. Thread-safe for distinct `mem`.
///
/// # Safety
/// `mem` is NULL or valid for writes of `len` bytes and not otherwise used
/// while the scratch lives; `out` is NULL or points to a writable pointer.
#[cfg(not(feature = "small"))]
#[no_mangle]
pub unsafe extern "C" fn nart_replan_scratch_init(
    mem: *mut c_void,
    len: usize,
    out: *mut *mut nart_replan_scratch,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe { replan_scratch_init_impl(mem, len, out) }
}

/// `nart_replan_scratch_init` of a library built with the microcontroller
/// capacities (feature `small`): the header calls it under
/// `NART_CAPACITY_SMALL`, so a program compiled for the other capacity set
/// does not link.
/// As `nart_replan_scratch_init` in every other respect.
///
/// # Safety
/// As `nart_replan_scratch_init`.
#[cfg(feature = "small")]
#[export_name = "nart_replan_scratch_init_small"]
pub unsafe extern "C" fn nart_replan_scratch_init(
    mem: *mut c_void,
    len: usize,
    out: *mut *mut nart_replan_scratch,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe { replan_scratch_init_impl(mem, len, out) }
}

/// The body of `nart_replan_scratch_init` (both link names).
///
/// # Safety
/// As `nart_replan_scratch_init`.
unsafe fn replan_scratch_init_impl(
    mem: *mut c_void,
    len: usize,
    out: *mut *mut nart_replan_scratch,
) -> nart_status {
    guard(|| {
        if mem.is_null() || out.is_null() {
            return NART_NULL_POINTER;
        }
        if len < nart_replan_scratch_size() {
            return NART_BUFFER_TOO_SMALL;
        }
        let s = mem.cast::<nart_replan_scratch>();
        if !s.is_aligned() || !out.is_aligned() {
            return NART_BAD_ALIGNMENT;
        }
        // SAFETY: `s` is non-NULL, aligned and (caller contract) valid for
        // `len >= size_of::<nart_replan_scratch>()` bytes of writes; each
        // field is written in place without reading the old contents.
        unsafe {
            addr_of_mut!((*s).magic).write(AtomicU32::new(0));
            addr_of_mut!((*s).busy).write(AtomicU32::new(0));
            UnsafeCell::raw_get(addr_of!((*s).inner)).write(ReplanScratch::new());
            (*addr_of!((*s).magic)).store(SCRATCH_MAGIC, Ordering::Release);
        }
        // SAFETY: `out` is non-NULL and aligned; the caller promises it is writable.
        unsafe { out.write(s) };
        NART_OK
    })
}

/// Ends a replan scratch made by `nart_replan_scratch_init`: afterwards its
/// memory is the caller's again and the handle is invalid.
///
/// Returns `NART_NULL_POINTER`, `NART_BAD_ALIGNMENT`, `NART_INVALID_HANDLE`
/// (not a live scratch: never initialised or already ended),
/// `NART_WRONG_STATE` (a `nart_replan` is using it: nothing is done).
/// Allocates nothing, does not block.
///
/// # Safety
/// `s` is NULL or a pointer given by `nart_replan_scratch_init` whose memory is still valid.
#[no_mangle]
pub unsafe extern "C" fn nart_replan_scratch_deinit(s: *mut nart_replan_scratch) -> nart_status {
    guard(|| {
        if s.is_null() {
            return NART_NULL_POINTER;
        }
        if !s.is_aligned() {
            return NART_BAD_ALIGNMENT;
        }
        // SAFETY: non-NULL, aligned; the caller promises the memory of an
        // initialised (maybe ended) scratch.
        let (held, inner) = match unsafe { lock_scratch(s) } {
            Ok(v) => v,
            Err(st) => return st,
        };
        // SAFETY: a live scratch whose guard is held: drop it in place, mark
        // the memory as no longer a scratch, then release the guard.
        unsafe {
            core::ptr::drop_in_place(inner);
            (*addr_of!((*s).magic)).store(0, Ordering::Release);
        }
        drop(held);
        NART_OK
    })
}

/// Replans the rest of the mission from the rendezvous `at` (SPEC section
/// 11): checks the states against the current plan at `at->s0`, builds the
/// remainder mission (lost UAVs left out, the others starting from their
/// states, the POC map discounted by the known visits or replaced by
/// `at->poc`), then anneals with `cfg` (schedule, chains, budget, seed; chain
/// 0 starts from the current plan's remainder, the others from attraction
/// plans) using `s` and the planner's own chain. On success the planner's
/// plan is replaced by the new whole plan: equal to the old one on steps
/// `0..=s0` for every flying UAV, a lost UAV's path cut after `s0`; its
/// objective (`nart_planner_objective`) is the whole plan's, and the
/// knowledge table holds the end of the new plan (as after `nart_set_plan`).
/// The new plan's score over the rest is never below the current
/// remainder's (`out->after` against `out->before`). Same inputs and `cfg`,
/// same plan, bit for bit, on every target. `progress`, if not NULL, is
/// called with `user` every few thousand candidates; returning 0 cancels.
///
/// Returns `NART_OK`, `NART_BUDGET_REACHED` or `NART_CANCELLED` (the plan is
/// the valid best so far), writing `*out`; or, with the plan, the knowledge
/// and `*out` unchanged and the reason in `nart_planner_last_error`:
/// `NART_NULL_POINTER` (`s`, `at`, `cfg` or `out` NULL, or an array NULL with
/// a nonzero count), `NART_INVALID_HANDLE` (`p` or `s` not live; the last
/// error names `s` when the planner is live),
/// `NART_WRONG_STATE` (no plan, or the planner or `s` inside another call),
/// `NART_BAD_ALIGNMENT`,
/// `NART_INVALID_ARGUMENT` (a count that is not the UAV, agent or cell
/// count; a `flying` not 0/1; a heading not -1..7; a bad `knowledge_agent`
/// or both it and `visits`), `NART_STATE_MISMATCH` (a flying UAV's cell or
/// heading is not the plan's at `s0`, or its path ends before `s0`),
/// `NART_NO_FLYING_UAV`, `NART_OUT_OF_RANGE` (an energy NaN or outside
/// `[0, E0]`, a last exchange after `s0`, `knowledge_agent` past the
/// agents, a bad POC value or a map above 1, a bad schedule or 0 chains),
/// `NART_CAPACITY_EXCEEDED` (`cfg->chains` above `NART_MAX_CHAINS`). Global
/// rendezvous of the rest that no start can be steered to meet are not an
/// error here (unlike `nart_plan`): every chain then starts from the current
/// rest, and `after` (never below `before` by score) tells how many are
/// missed.
///
/// Allocates nothing (the scratch is the caller's). **Blocks**: CPU-bound for
/// as long as the budget or schedule says; use the budget or the callback to
/// bound it. Stack: about 46 KiB with the default capacities on x86-64
/// (`tests/c/stack.c`: within 64 KiB; `nart_evaluate` about 9 KiB), about
/// 4.5 KiB with `NART_CAPACITY_SMALL` on the Cortex-M4. Concurrent calls on
/// the same planner or scratch get `NART_WRONG_STATE`.
///
/// # Safety
/// `p` is NULL or a planner handle and `s` NULL or a scratch handle (each
/// live, or ended with its memory left as it was); `at` is NULL or a readable
/// `nart_rendezvous` whose arrays are NULL or readable for their counts;
/// `cfg` is NULL or readable; `progress` is NULL or a function safe to call
/// with `user`; `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn nart_replan(
    p: *mut nart_planner,
    s: *mut nart_replan_scratch,
    at: *const nart_rendezvous,
    cfg: *const nart_plan_config,
    progress: nart_progress_fn,
    user: *mut c_void,
    out: *mut nart_replan_result,
) -> nart_status {
    let args = (|| {
        arg(s.cast_const(), "s")?;
        // SAFETY: forwarded caller contract (NULL or a readable value).
        let at = unsafe { arg_read(at, "at") }?;
        // SAFETY: as above.
        let cfg = unsafe { arg_read(cfg, "cfg") }?;
        arg(out.cast_const(), "out")?;
        let bad = |param: &'static str, count| {
            move |b: BadArray| array_arg(b, NART_INVALID_ARGUMENT, param, count)
        };
        let agents = |count, n| (count, n, MAX_AGENTS, "entries", "NART_MAX_AGENTS");
        let cells = |count, n| (count, n, MAX_CELLS, "entries", "NART_MAX_CELLS");
        // SAFETY: (and the next three) the caller promises each array NULL or
        // readable for its count; no slice is formed past a capacity bound.
        let states = unsafe { slice_in(at.states, at.n_states, MAX_AGENTS) }
            .map_err(bad("at->states", agents("at->n_states", at.n_states)))?;
        // SAFETY: as above.
        let last =
            unsafe { slice_in(at.last_exchange, at.n_last_exchange, MAX_AGENTS) }.map_err(bad(
                "at->last_exchange",
                agents("at->n_last_exchange", at.n_last_exchange),
            ))?;
        // SAFETY: as above.
        let visits = unsafe { slice_in(at.visits, at.n_visits, MAX_CELLS) }
            .map_err(bad("at->visits", cells("at->n_visits", at.n_visits)))?;
        // SAFETY: as above.
        let poc = unsafe { slice_in(at.poc, at.n_poc, MAX_CELLS) }
            .map_err(bad("at->poc", cells("at->n_poc", at.n_poc)))?;
        let mut st: Vec<UavState, MAX_AGENTS> = Vec::new();
        for x in states {
            // At most MAX_AGENTS (the slice's bound).
            let _ = st.push(state_of(x)?);
        }
        let mut lx: Vec<LastExchange, MAX_AGENTS> = Vec::new();
        for l in last {
            let _ = lx.push(LastExchange {
                etd: l.etd,
                relay: l.relay,
            });
        }
        let known = match at.knowledge_agent {
            -1 if visits.is_empty() => Known::Nothing,
            -1 => Known::Counts(visits),
            a if a >= 0 && visits.is_empty() => Known::Agent(a as usize),
            a => {
                return Err(BadArg {
                    status: NART_INVALID_ARGUMENT,
                    param: "at->knowledge_agent",
                    what: Some(if a >= 0 {
                        "give either knowledge_agent >= 0 or visits, not both"
                    } else {
                        "knowledge_agent must be -1 (use visits) or an agent index"
                    }),
                    bound: None,
                })
            }
        };
        let poc = (!poc.is_empty()).then_some(poc);
        Ok((at.s0, st, lx, known, poc, cfg.to_core()))
    })();
    // SAFETY: forwarded caller contract (`progress` and `user`).
    let mut cb = unsafe { progress_of(progress, user) };
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner(
            p,
            "nart_replan",
            args,
            |pl, (s0, st, lx, known, poc, pc)| {
                // SAFETY: non-NULL, aligned; the caller promises the memory of a
                // scratch (maybe never initialised: the magic says).
                let (_held, inner) = lock_scratch(s).map_err(|st| {
                    handle_arg(
                        st,
                        "s",
                        "the replan scratch is in use by another nart_replan call",
                        "s is not an initialised replan scratch (never initialised, or already ended)",
                    )
                })?;
                // SAFETY: the scratch's guard is held until `_held` drops.
                let sc = &mut *inner;
                // The per-cell tables' counts, each named (the core's
                // refusal would not say which table).
                let cells = pl.mission()?.grid().len();
                let n_visits = match known {
                    Known::Counts(v) => v.len(),
                    _ => 0,
                };
                for (param, n) in [
                    ("at->n_visits", n_visits),
                    ("at->n_poc", poc.map_or(0, <[f32]>::len)),
                ] {
                    if n != 0 && n != cells {
                        return Err(
                            BadArg::zero_or(param, n, cells, "entries", "width * height").into(),
                        );
                    }
                }
                let o = pl.replan(sc, s0, &st, &lx, known, poc, &pc, &mut cb)?;
                let res = nart_replan_result {
                    before: objective_out(&o.current),
                    after: objective_out(&o.replanned),
                    candidates: o.candidates,
                    repaired: u32::from(o.repaired),
                };
                // SAFETY: `out` is non-NULL and aligned; the caller promises it is writable.
                out.write(res);
                Ok(outcome_status(o.outcome))
            },
        )
    }
}
