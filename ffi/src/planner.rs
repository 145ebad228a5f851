//! The C boundary of the planner object: the `nart_planner` handle (its
//! call guard, its last error and the `Session` behind them, all in one
//! block of caller-owned memory), the shared checks of pointer arguments,
//! and the entry points of the life cycle. The life cycle itself and every
//! check of the values are the session's (`crate::session`); an entry point
//! here checks and converts its arguments, calls the session, and records
//! the result's status (`crate::errmap`) and text as the last error.
//!
//! Life cycle: `nart_planner_init` (configuring) -> setters -> `nart_planner_build`
//! or `nart_planner_load_mission` (built) -> `nart_plan`, `nart_set_plan` or
//! `nart_planner_load_plan` (planned) -> read paths, `nart_evaluate`, encode
//! messages -> `nart_planner_deinit`. Any setter sends the planner
//! back to "configuring" (build again). A call made in the wrong state
//! returns `NART_WRONG_STATE`.
//!
//! Thread-safety and re-entrancy of every function taking a planner: each
//! call holds the planner's call guard (an atomic word) for its duration. A
//! call that writes the planner holds it alone; read-only calls (`const
//! nart_planner *`) may hold it together. A call made while the guard is
//! held by an incompatible call — from another thread, or re-entrant from
//! the progress callback of `nart_plan` / `nart_replan` — returns
//! `NART_WRONG_STATE` at once and touches nothing of the planner (its last
//! error included: see `nart_planner_last_error`). The caller still decides
//! who calls when; the guard turns a misuse into a status instead of
//! corrupted memory. Distinct planners are independent and may be used
//! concurrently from different threads.

use crate::config::*;
use crate::errmap::session_status;
use crate::session::{Describe, SessionError, Settings, Stage};
use crate::status::*;
use crate::{catch, guard, NART_ERROR_CAPACITY, NART_MAX_AGENTS, NART_MAX_GAUSSIANS};
use core::cell::UnsafeCell;
use core::ffi::{c_char, c_void};
use core::fmt::{self, Write};
use core::ptr::{addr_of, addr_of_mut};
use core::sync::atomic::{AtomicU32, Ordering};
use heapless::Vec;
use nartplan_core::capacity::{MAX_AGENTS, MAX_CELLS, MAX_STEPS};
use nartplan_core::plan::{Chain, Outcome, Progress};
use nartplan_core::poc::Gaussian;
use nartplan_core::wire::KnowledgeSnapshot;
use nartplan_core::{AgentKind, Knowledge, Mission, Objective, Plan};

pub(crate) use crate::session::Session;

mod flight;
mod info;
mod messages;
mod replan;
pub use flight::*;
pub use info::*;
pub use messages::*;
pub use replan::*;

/// `"NART"`: marks an initialised planner.
const MAGIC: u32 = 0x4E41_5254;

/// An upper bound of `nart_planner_size()` on every supported target: size
/// a static buffer with it when the size must be known at compile time.
#[cfg(not(feature = "small"))]
pub const NART_PLANNER_SIZE_MAX: usize = 3_145_728;
/// An upper bound of `nart_planner_size()` on every supported target: size
/// a static buffer with it when the size must be known at compile time.
#[cfg(feature = "small")]
pub const NART_PLANNER_SIZE_MAX: usize = 65_536;
/// An upper bound of `nart_planner_align()` on every supported target.
pub const NART_PLANNER_ALIGN_MAX: usize = 16;

const _: () = assert!(core::mem::size_of::<nart_planner>() <= NART_PLANNER_SIZE_MAX);
const _: () = assert!(core::mem::align_of::<nart_planner>() <= NART_PLANNER_ALIGN_MAX);

/// The last error's text, NUL-terminated, truncated to fit.
struct ErrorText {
    buf: [u8; NART_ERROR_CAPACITY],
    len: usize,
}

impl Write for ErrorText {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let room = NART_ERROR_CAPACITY - 1 - self.len;
        let n = s.len().min(room);
        self.buf[self.len..self.len + n].copy_from_slice(&s.as_bytes()[..n]);
        self.len += n;
        Ok(())
    }
}

/// The last error of a planner: written by every call that holds the call
/// guard, read-only calls included (several of which may run at once), so
/// it has its own small lock. A call that writes the planner holds the
/// guard alone and always gets it; concurrent read-only calls on one
/// planner take turns (a few hundred nanoseconds each), and one that cannot
/// get it after [`SLOT_SPINS`] tries leaves the text to the others.
struct ErrorSlot {
    lock: AtomicU32,
    text: UnsafeCell<ErrorText>,
}

/// How often a read-only call tries the error slot's lock.
const SLOT_SPINS: u32 = 10_000;

impl ErrorSlot {
    const fn new() -> Self {
        ErrorSlot {
            lock: AtomicU32::new(0),
            text: UnsafeCell::new(ErrorText {
                buf: [0; NART_ERROR_CAPACITY],
                len: 0,
            }),
        }
    }

    /// Runs `f` on the text with the slot's lock held (`None`: not got).
    fn with<R>(&self, f: impl FnOnce(&mut ErrorText) -> R) -> Option<R> {
        for _ in 0..SLOT_SPINS {
            if self
                .lock
                .compare_exchange_weak(0, 1, Ordering::Acquire, Ordering::Relaxed)
                .is_ok()
            {
                // SAFETY: the slot's lock is held: no other reference to the
                // text exists until it is released below.
                let r = f(unsafe { &mut *self.text.get() });
                self.lock.store(0, Ordering::Release);
                return Some(r);
            }
            core::hint::spin_loop();
        }
        None
    }

    #[inline(never)]
    fn set(&self, args: fmt::Arguments<'_>) {
        self.with(|t| {
            t.len = 0;
            let _ = t.write_fmt(args);
            let n = t.len;
            t.buf[n] = 0;
        });
    }

    #[inline(never)]
    fn clear(&self) {
        self.with(|t| {
            t.len = 0;
            t.buf[0] = 0;
        });
    }

    #[inline(never)]
    fn is_empty(&self) -> bool {
        self.with(|t| t.len == 0).unwrap_or(false)
    }
}
/// The planner (opaque to C). Lives in memory the caller provides; see
/// `nart_planner_size`, `nart_planner_align`, `nart_planner_init`. Every
/// call on it holds its call guard: one that cannot (another call is inside)
/// returns `NART_WRONG_STATE` and touches nothing else.
//
// Only the two guard words are ever touched without holding the guard: a
// call first checks `magic`, then takes `busy` (a writer alone, or any number
// of readers), and only then forms a reference to the session behind the
// `UnsafeCell` (and to the error slot, which has its own lock).
pub struct nart_planner {
    /// `MAGIC` while the planner is initialised: stored last by init (Release),
    /// cleared by deinit and free while they hold the guard.
    magic: AtomicU32,
    /// The call guard: 0 (free), `WRITER` (a call that may write is running),
    /// or the number of read-only calls running.
    busy: AtomicU32,
    /// Allocated by `nart_planner_new` (free it with `nart_planner_free`);
    /// written by init only.
    heap: bool,
    /// The last error: written by every call that holds the guard.
    error: ErrorSlot,
    /// Everything else, reached only through a held guard.
    session: UnsafeCell<Session>,
}

/// The planning result's objective (`nart_planner_objective`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct nart_objective {
    /// The cooperative objective `J` (penalty excluded).
    pub j: f32,
    /// `E`: the objective without cooperation.
    pub e: f32,
    /// Global-rendezvous penalty (0 without global rendezvous).
    pub penalty: f32,
    /// Missed global-rendezvous steps.
    pub missed_rendezvous: u32,
}

/// Every metric of SPEC section 13 for the current plan (`nart_evaluate`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct nart_metrics {
    /// The objective `J` (rendezvous penalty excluded).
    pub j: f32,
    /// `E`: the objective without cooperation.
    pub e: f32,
    /// `TPOC`: probability the target is found, percent.
    pub tpoc: f32,
    /// `EP`: fraction of valid cells visited by explorers.
    pub ep: f32,
    /// `ETR`: reports of all explorers.
    pub etr: u32,
    /// `EART`: mean time between reports, steps.
    pub eart: f32,
    /// `ETAK`: mean over all agents of their knowledge at the end.
    pub etak: f32,
    /// `EIK`: mean over valid cells of the least detection probability any agent knows.
    pub eik: f32,
    /// Global-rendezvous penalty.
    pub penalty: f32,
    /// Missed global-rendezvous steps.
    pub missed_rendezvous: u32,
    /// UAVs: entries of `lifetimes` and `energy_used` in use.
    pub n_uavs: u32,
    /// Agents: entries of `reports` in use.
    pub n_agents: u32,
    /// Lifetime of each UAV, steps (its path length).
    pub lifetimes: [u16; NART_MAX_AGENTS],
    /// Energy used by each UAV, units.
    pub energy_used: [f32; NART_MAX_AGENTS],
    /// Reports `Rp_i` of each agent, mission order.
    pub reports: [u32; NART_MAX_AGENTS],
}

/// A point of a path: the centre of a cell and the UAV's altitude, metres
/// in the mission frame (origin at the grid corner, x along a row).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct nart_waypoint {
    /// x, metres.
    pub x_m: f32,
    /// y, metres.
    pub y_m: f32,
    /// Altitude, metres.
    pub z_m: f32,
}

/// Progress callback of `nart_plan`: `done` of at most `total` candidates
/// evaluated so far (all chains). Return nonzero to go on, 0 to cancel.
/// Called from the thread that called `nart_plan`, every few thousand
/// candidates. Calls it makes on the planner being planned (or on the
/// replan scratch in use) return `NART_WRONG_STATE` and change nothing; it
/// may use other planners. It must not unwind (a C++ exception) or `longjmp` out.
pub type nart_progress_fn =
    Option<unsafe extern "C" fn(user: *mut c_void, done: u64, total: u64) -> i32>;

/// Writes a fresh planner for `cfg` into `p`, field by field, so that no
/// large value is built on the stack first: the big tables (`Mission`,
/// `Knowledge`, `Chain`) are written straight into place. The guard words
/// come first (not a planner, free), the magic last (Release): a call that
/// sees it sees every field written.
///
/// # Safety
/// `p` is valid for writes of one `nart_planner` and aligned for it, and no
/// other thread uses that memory during the call.
unsafe fn init_in_place(outer: *mut nart_planner, cfg: &nart_mission_config, heap: bool) {
    // SAFETY: (every write below) `outer` is valid and aligned (caller
    // contract); `addr_of_mut!` takes each field's address without creating a
    // reference to the uninitialised struct, and `write` does not read or
    // drop the old contents. `UnsafeCell<Session>` has the layout of
    // `Session` (`raw_get`). After the last write every field is initialised.
    unsafe {
        addr_of_mut!((*outer).magic).write(AtomicU32::new(0));
        addr_of_mut!((*outer).busy).write(AtomicU32::new(0));
        addr_of_mut!((*outer).heap).write(heap);
        addr_of_mut!((*outer).error).write(ErrorSlot::new());
        let s = UnsafeCell::raw_get(addr_of!((*outer).session));
        write_big(addr_of_mut!((*s).settings), || Settings::new(cfg));
        write_big(addr_of_mut!((*s).best), Plan::new);
        write_big(addr_of_mut!((*s).staging), Plan::new);
        // All zero bytes is `Knowledge::new()`: a struct of plain `u8` tables.
        addr_of_mut!((*s).knowledge).write_bytes(0, 1);
        write_big(addr_of_mut!((*s).mission), Mission::new);
        write_big(addr_of_mut!((*s).snap), KnowledgeSnapshot::new);
        write_big(addr_of_mut!((*s).chain), Chain::new);
        (*addr_of!((*outer).magic)).store(MAGIC, Ordering::Release);
    }
}

// `Knowledge` is written as zero bytes above: keep that equal to `new()`.
const _: fn() -> Knowledge = Knowledge::new;

/// Writes `make()` to `*dst` in a frame of its own: the compiler builds the
/// value in a stack temporary before copying it, and one function writing
/// every big field keeps all those temporaries alive at once (141 KB of
/// stack on the Cortex-M4 with the default capacities). One call per field
/// makes the peak the largest field alone.
///
/// # Safety
/// `dst` is valid for writes of one `T` and aligned; its old contents are
/// not dropped.
#[inline(never)]
unsafe fn write_big<T>(dst: *mut T, make: impl FnOnce() -> T) {
    // SAFETY: the caller's contract.
    unsafe { dst.write(make()) }
}

/// The `busy` value of a call that may write (any other nonzero value
/// counts read-only calls).
const WRITER: u32 = 1 << 31;

/// Text `nart_planner_last_error` gives while the planner is inside a call.
const BUSY_TEXT: &str = "the planner is inside another call (from its progress callback or \
    another thread): calls on it return NART_WRONG_STATE until that call returns";
const _: () = assert!(BUSY_TEXT.len() < NART_ERROR_CAPACITY);

/// A held call guard of a planner or a replan scratch: released when
/// dropped, on every exit path (a caught panic included).
pub(crate) struct Held<'a> {
    busy: &'a AtomicU32,
    write: bool,
}

impl Drop for Held<'_> {
    fn drop(&mut self) {
        if self.write {
            self.busy.store(0, Ordering::Release);
        } else {
            self.busy.fetch_sub(1, Ordering::Release);
        }
    }
}

/// Takes the guard word `busy`: alone (`write`: it was 0), or as one more
/// reader (no writer in). `None` when another call holds it.
pub(crate) fn take(busy: &AtomicU32, write: bool) -> Option<Held<'_>> {
    let taken = if write {
        busy.compare_exchange(0, WRITER, Ordering::Acquire, Ordering::Relaxed)
    } else {
        busy.fetch_update(Ordering::Acquire, Ordering::Relaxed, |v| {
            (v < WRITER - 1).then_some(v + 1)
        })
    };
    taken.ok().map(|_| Held { busy, write })
}

/// The guard check shared by every function taking an object with a magic
/// and a busy word: `NART_INVALID_HANDLE` if `magic` is not `want` (never
/// initialised, or ended), `NART_WRONG_STATE` if another call holds `busy`.
/// The magic is read again once the guard is held (an end may have
/// completed in between).
pub(crate) fn enter<'a>(
    magic: &'a AtomicU32,
    busy: &'a AtomicU32,
    want: u32,
    write: bool,
) -> Result<Held<'a>, nart_status> {
    if magic.load(Ordering::Acquire) != want {
        return Err(NART_INVALID_HANDLE);
    }
    let held = take(busy, write).ok_or(NART_WRONG_STATE)?;
    if magic.load(Ordering::Relaxed) != want {
        return Err(NART_INVALID_HANDLE);
    }
    Ok(held)
}

/// Takes the call guard of the planner behind `p` after the NULL and
/// alignment checks, and returns it with the planner's error slot and a
/// pointer to the session it protects.
///
/// # Safety
/// `p` is NULL or points to memory holding a `nart_planner` written by
/// `nart_planner_init`/`nart_planner_new` (possibly ended since, not freed)
/// or all zero bytes.
unsafe fn lock<'a>(
    p: *const nart_planner,
    write: bool,
) -> Result<(Held<'a>, &'a ErrorSlot, *mut Session), nart_status> {
    if p.is_null() {
        return Err(NART_NULL_POINTER);
    }
    if !p.is_aligned() {
        return Err(NART_BAD_ALIGNMENT);
    }
    // SAFETY: the caller promises readable memory of a planner; only the
    // atomic fields are referenced (they may be used by other threads: a
    // shared reference to an atomic is sound), never the whole struct.
    let (magic, busy) = unsafe { (&*addr_of!((*p).magic), &*addr_of!((*p).busy)) };
    let held = enter(magic, busy, MAGIC, write)?;
    // SAFETY: the planner is live (its magic) and its guard held: its error
    // slot is initialised and only ever shared (it has its own lock); the
    // session is reached through a raw pointer, no reference yet.
    let (error, session) = unsafe {
        (
            &*addr_of!((*p).error),
            UnsafeCell::raw_get(addr_of!((*p).session)),
        )
    };
    Ok((held, error, session))
}

/// A refused argument of an entry point: its status and its name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct BadArg {
    /// The status the call returns.
    pub(crate) status: nart_status,
    /// The parameter, as the header names it (`"out"`, `"cfg->at"`).
    pub(crate) param: &'static str,
    /// What is wrong with its value, when it is not the status's usual
    /// problem (an enumeration value that is not a `NART_*` constant).
    pub(crate) what: Option<&'static str>,
    /// For a count or a length past its bound: the value given and the
    /// bound, both named in the text (the bound wins over `what`).
    pub(crate) bound: Option<Bound>,
}

/// A count or length of an argument and the bound it broke.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Bound {
    /// Which element of the parameter, for a per-element count (`lens[2]`).
    pub(crate) index: Option<usize>,
    /// The value given.
    pub(crate) given: usize,
    /// The bound: the most allowed, or (`NART_BUFFER_TOO_SMALL`) the least needed.
    pub(crate) limit: usize,
    /// What the value counts, plural (`"cells in one path"`, `"bytes"`).
    pub(crate) unit: &'static str,
    /// The bound's name in the header (`"NART_MAX_STEPS"`, `"nart_flight_size()"`).
    pub(crate) name: &'static str,
    /// The count must be 0 or exactly `limit` (a per-cell table).
    pub(crate) exact: bool,
}

impl BadArg {
    /// A refused argument with the status's usual problem.
    pub(crate) const fn new(status: nart_status, param: &'static str) -> BadArg {
        BadArg {
            status,
            param,
            what: None,
            bound: None,
        }
    }

    /// A count or length `given` of parameter `param` past `limit` (the
    /// header's `name`): at most `limit` allowed, or, for
    /// `NART_BUFFER_TOO_SMALL`, at least `limit` needed.
    pub(crate) const fn bound(
        status: nart_status,
        param: &'static str,
        given: usize,
        limit: usize,
        unit: &'static str,
        name: &'static str,
    ) -> BadArg {
        BadArg {
            status,
            param,
            what: None,
            bound: Some(Bound {
                index: None,
                given,
                limit,
                unit,
                name,
                exact: false,
            }),
        }
    }

    /// `NART_INVALID_ARGUMENT`: count `given` of parameter `param` is neither
    /// 0 nor `expected` (the header's `name`).
    pub(crate) const fn zero_or(
        param: &'static str,
        given: usize,
        expected: usize,
        unit: &'static str,
        name: &'static str,
    ) -> BadArg {
        let mut b = BadArg::bound(NART_INVALID_ARGUMENT, param, given, expected, unit, name);
        if let Some(bound) = &mut b.bound {
            bound.exact = true;
        }
        b
    }

    /// As [`BadArg::bound`], about element `index` of the parameter.
    pub(crate) fn at(mut self, index: usize) -> BadArg {
        if let Some(b) = &mut self.bound {
            b.index = Some(index);
        }
        self
    }

    /// What is wrong with it, for the last error.
    fn problem(self) -> &'static str {
        match self.status {
            NART_NULL_POINTER => "is NULL",
            NART_BAD_ALIGNMENT => "is misaligned for its type",
            NART_BUFFER_TOO_SMALL => "is too small",
            NART_CAPACITY_EXCEEDED => "has more elements than the capacity allows",
            NART_NOT_FOUND => "names nothing known (see nart_radio_profile)",
            _ => "is not valid",
        }
    }
}

/// A handle argument other than the planner (`param`: a replan scratch, a
/// flight) whose guard could not be taken, with status `status`: the text
/// `busy` for `NART_WRONG_STATE` (inside another call), `ended` otherwise
/// (`NART_INVALID_HANDLE`: never initialised, or already ended).
pub(crate) fn handle_arg(
    status: nart_status,
    param: &'static str,
    busy: &'static str,
    ended: &'static str,
) -> BadArg {
    BadArg {
        status,
        param,
        what: Some(if status == NART_WRONG_STATE {
            busy
        } else {
            ended
        }),
        bound: None,
    }
}

/// A caller array refused by [`slice_in`] / [`slice_out`] as an argument:
/// the pointer `ptr` for a NULL or misaligned one; for one too long its
/// count `count` = `n` against `max` (the header's `name`, counting `unit`)
/// with the status `too_long`.
pub(crate) fn array_arg(
    b: BadArray,
    too_long: nart_status,
    ptr: &'static str,
    (count, n, max, unit, name): (&'static str, usize, usize, &'static str, &'static str),
) -> BadArg {
    match b {
        BadArray::TooLong => BadArg::bound(too_long, count, n, max, unit, name),
        _ => BadArg::new(b.status(too_long), ptr),
    }
}

/// A C value of parameter `param` converted by `config`'s checked
/// conversions (`use_case_of`, `flag_of`, ...): their refusal as a [`BadArg`].
pub(crate) fn conv<T>(
    param: &'static str,
    r: Result<T, (nart_status, &'static str)>,
) -> Result<T, BadArg> {
    r.map_err(|(status, what)| BadArg {
        status,
        param,
        what: Some(what),
        bound: None,
    })
}

/// A pointer argument that must be non-NULL and aligned for `T`.
pub(crate) fn arg<T>(ptr: *const T, param: &'static str) -> Result<(), BadArg> {
    if ptr.is_null() {
        return Err(BadArg::new(NART_NULL_POINTER, param));
    }
    if !ptr.is_aligned() {
        return Err(BadArg::new(NART_BAD_ALIGNMENT, param));
    }
    Ok(())
}

/// A pointer argument read by value after [`arg`]'s checks.
///
/// # Safety
/// `ptr` is NULL or valid for reading one `T`.
pub(crate) unsafe fn arg_read<T>(ptr: *const T, param: &'static str) -> Result<T, BadArg> {
    arg(ptr, param)?;
    // SAFETY: non-NULL and aligned; the caller promises a readable `T`.
    Ok(unsafe { ptr.read() })
}

/// Why an entry point's work failed after its arguments were taken.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Failure {
    /// The session refused the call: the status is `errmap`'s, the text the error's.
    Session(SessionError),
    /// An argument found bad once the planner was looked at (a NULL buffer
    /// where there is something to copy).
    Arg(BadArg),
}

impl From<SessionError> for Failure {
    fn from(e: SessionError) -> Failure {
        Failure::Session(e)
    }
}

impl From<BadArg> for Failure {
    fn from(b: BadArg) -> Failure {
        Failure::Arg(b)
    }
}

/// What an entry point's work gives: its status (a success, or a failure
/// such as `NART_BUFFER_TOO_SMALL` that has no text of its own), or a
/// [`Failure`].
pub(crate) type Done = Result<nart_status, Failure>;

/// Text of a call on a planner poisoned by a caught panic.
const POISONED_TEXT: &str = "the planner is unusable after an internal error (a caught panic): \
    end it with nart_planner_deinit or nart_planner_free";

/// Records a refused argument of entry point `function`.
#[inline(never)]
fn fail_arg(error: &ErrorSlot, function: &str, bad: BadArg) -> nart_status {
    match (bad.bound, bad.what) {
        (Some(b), _) => error.set(format_args!(
            "{function}: {}",
            Described(bad.param, b, bad.status)
        )),
        (None, Some(what)) => error.set(format_args!("{function}: {what}")),
        (None, None) => error.set(format_args!("{function}: {} {}", bad.param, bad.problem())),
    }
    bad.status
}

/// The text of a count or length past its bound, as `fail_arg` writes it:
/// `"lens[0] = 8193 cells in one path: at most 512 supported (NART_MAX_STEPS)"`,
/// `"len = 99 bytes is too small: at least 100 needed (nart_flight_size())"`.
struct Described(&'static str, Bound, nart_status);

impl fmt::Display for Described {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let Described(param, b, status) = *self;
        f.write_str(param)?;
        if let Some(i) = b.index {
            write!(f, "[{i}]")?;
        }
        write!(f, " = {} {}", b.given, b.unit)?;
        if b.exact {
            write!(f, ": must be 0 or {} ({})", b.limit, b.name)
        } else if status == NART_BUFFER_TOO_SMALL {
            write!(f, " is too small: at least {} needed ({})", b.limit, b.name)
        } else {
            write!(f, ": at most {} supported ({})", b.limit, b.name)
        }
    }
}

/// The status of `done` of entry point `function`; a failure's text goes
/// to the last error.
#[inline(never)]
fn settle(error: &ErrorSlot, function: &str, done: Done) -> nart_status {
    match done {
        Ok(status) => status,
        Err(Failure::Arg(bad)) => fail_arg(error, function, bad),
        Err(Failure::Session(e)) => {
            error.set(format_args!(
                "{}",
                Describe {
                    error: &e,
                    function
                }
            ));
            session_status(&e)
        }
    }
}

/// The end of every call that held the guard: a failure without a text gets
/// one naming `function` and its status.
// Not inlined: one copy for every entry point (flash of the firmware).
#[inline(never)]
fn finish(error: &ErrorSlot, function: &str, status: nart_status) -> nart_status {
    if nart_status_is_ok(status) == 0 && error.is_empty() {
        let text = status_text(status).to_str().unwrap_or("error");
        error.set(format_args!("{function}: {text}"));
    }
    status
}

/// The start of every call that holds the guard: `NART_WRONG_STATE` (with
/// its text) on a poisoned planner, the argument's status (with its text)
/// for a refused argument; otherwise the last error is cleared.
fn start<A>(
    error: &ErrorSlot,
    stage: Stage,
    function: &str,
    args: Result<A, BadArg>,
) -> Result<A, nart_status> {
    start_checks(error, stage, function, args.as_ref().err().copied())?;
    args.map_err(|b| b.status)
}

#[inline(never)]
fn start_checks(
    error: &ErrorSlot,
    stage: Stage,
    function: &str,
    bad: Option<BadArg>,
) -> Result<(), nart_status> {
    if stage == Stage::Poisoned {
        error.set(format_args!("{function}: {POISONED_TEXT}"));
        return Err(NART_WRONG_STATE);
    }
    if let Some(b) = bad {
        return Err(fail_arg(error, function, b));
    }
    error.clear();
    Ok(())
}

/// Runs `f` on the session of the planner behind `p` with the checked
/// arguments `args`, after the NULL, handle and call-guard checks, catching
/// panics (which poison the planner). The last error is cleared first and
/// always says why a call failed (`function:` and the parameter for a
/// refused argument). A refused argument wins over a bad planner handle (its
/// status is returned either way; only a held guard lets it be written).
///
/// # Safety
/// `p` is NULL or points to memory holding a `nart_planner` written by
/// `nart_planner_init`/`nart_planner_new` (possibly deinitialised since, not
/// freed). Concurrent and re-entrant calls are refused by the guard.
pub(crate) unsafe fn with_planner<A>(
    p: *mut nart_planner,
    function: &'static str,
    args: Result<A, BadArg>,
    f: impl FnOnce(&mut Session, A) -> Done,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe { call(p, function, args, false, f) }
}

/// As [`with_planner`], for a setter: a refused value (not a NULL or
/// misaligned pointer, nor an unknown radio profile name) sends the planner
/// back to "configuring" too, as the session's own refusals do.
///
/// # Safety
/// As [`with_planner`].
pub(crate) unsafe fn configure<A>(
    p: *mut nart_planner,
    function: &'static str,
    args: Result<A, BadArg>,
    f: impl FnOnce(&mut Session, A) -> Done,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe { call(p, function, args, true, f) }
}

/// [`with_planner`] and [`configure`].
///
/// # Safety
/// As [`with_planner`].
unsafe fn call<A>(
    p: *mut nart_planner,
    function: &'static str,
    args: Result<A, BadArg>,
    setter: bool,
    f: impl FnOnce(&mut Session, A) -> Done,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    let (_held, error, state) = match unsafe { lock(p, true) } {
        Ok(v) => v,
        Err(s) => return s,
    };
    // SAFETY: the writer guard is held, so no other reference to the session
    // exists until `_held` drops at the end of this function.
    let session = unsafe { &mut *state };
    if let (true, Err(b)) = (setter, &args) {
        // As before the session: a missing or unknown argument (a pointer,
        // a radio profile's name) changes nothing, a refused value does.
        if !matches!(
            b.status,
            NART_NULL_POINTER | NART_BAD_ALIGNMENT | NART_NOT_FOUND
        ) {
            session.touch();
        }
    }
    let a = match start(error, session.stage(), function, args) {
        Ok(a) => a,
        Err(s) => return s,
    };
    let status = match catch(|| f(&mut *session, a)) {
        Some(done) => settle(error, function, done),
        None => {
            session.poison();
            NART_PANIC
        }
    };
    finish(error, function, status)
}

/// As [`with_planner`], read-only: readers may run together, never with a
/// call that writes. The last error is still written (see [`ErrorSlot`]).
///
/// # Safety
/// As [`with_planner`].
pub(crate) unsafe fn with_planner_ref<A>(
    p: *const nart_planner,
    function: &'static str,
    args: Result<A, BadArg>,
    f: impl FnOnce(&Session, A) -> Done,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    let (_held, error, state) = match unsafe { lock(p, false) } {
        Ok(v) => v,
        Err(s) => return s,
    };
    // SAFETY: a reader guard is held: no call that writes runs until `_held`
    // drops, so shared references (other readers') are all there is; the
    // error slot has its own lock.
    let session = unsafe { &*state };
    let a = match start(error, session.stage(), function, args) {
        Ok(a) => a,
        Err(s) => return s,
    };
    let status = match catch(|| f(session, a)) {
        Some(done) => settle(error, function, done),
        None => NART_PANIC,
    };
    finish(error, function, status)
}

/// The progress callback of a C caller as the core's: `progress(user,
/// done, total) != 0` goes on; without a callback, always on.
///
/// # Safety
/// `progress` is NULL or a function safe to call with `user` that does not unwind.
pub(crate) unsafe fn progress_of(
    progress: nart_progress_fn,
    user: *mut c_void,
) -> impl FnMut(Progress) -> bool {
    move |p: Progress| match progress {
        None => true,
        // SAFETY: the caller's contract (a valid function for `user`).
        Some(f) => unsafe { f(user, p.done, p.total) != 0 },
    }
}

/// The C status of a planning run that ended with a valid plan.
pub(crate) fn outcome_status(o: Outcome) -> nart_status {
    match o {
        Outcome::Finished => NART_OK,
        Outcome::BudgetReached => NART_BUDGET_REACHED,
        Outcome::Cancelled => NART_CANCELLED,
    }
}

/// The C view of an objective.
pub(crate) fn objective_out(o: &Objective) -> nart_objective {
    nart_objective {
        j: o.j,
        e: o.e,
        penalty: o.penalty,
        missed_rendezvous: o.missed_rendezvous as u32,
    }
}

/// Why a caller's array was refused by [`slice_in`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum BadArray {
    /// NULL with a nonzero count.
    Null,
    /// Not aligned for its element type.
    Misaligned,
    /// More elements than the capacity bound `max` (or than fit in `isize::MAX` bytes).
    TooLong,
}

impl BadArray {
    /// The status of a refused array; `too_long` is the caller's status for
    /// a count above the bound (its documented one).
    pub(crate) fn status(self, too_long: nart_status) -> nart_status {
        match self {
            BadArray::Null => NART_NULL_POINTER,
            BadArray::Misaligned => NART_BAD_ALIGNMENT,
            BadArray::TooLong => too_long,
        }
    }
}

/// The one check of every caller array before a slice of it is formed: `n`
/// at most `max` (the capacity bound) and its bytes at most `isize::MAX`,
/// then `ptr` non-NULL (when `n > 0`) and aligned. Only then the slice.
///
/// # Safety
/// `ptr` is NULL or valid for reading `n` values of `T`, not written during `'a`.
pub(crate) unsafe fn slice_in<'a, T>(
    ptr: *const T,
    n: usize,
    max: usize,
) -> Result<&'a [T], BadArray> {
    if n > max || n > isize::MAX as usize / core::mem::size_of::<T>().max(1) {
        return Err(BadArray::TooLong);
    }
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(BadArray::Null);
    }
    if !ptr.is_aligned() {
        return Err(BadArray::Misaligned);
    }
    // SAFETY: non-NULL, aligned, `n * size_of::<T>() <= isize::MAX`, and the
    // caller promises `n` readable values.
    Ok(unsafe { core::slice::from_raw_parts(ptr, n) })
}

/// As [`slice_in`], for an output array written during `'a`.
///
/// # Safety
/// `ptr` is NULL or valid for writing `n` values of `T`, used by nothing
/// else during `'a`.
pub(crate) unsafe fn slice_out<'a, T>(
    ptr: *mut T,
    n: usize,
    max: usize,
) -> Result<&'a mut [T], BadArray> {
    if n > max || n > isize::MAX as usize / core::mem::size_of::<T>().max(1) {
        return Err(BadArray::TooLong);
    }
    if n == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err(BadArray::Null);
    }
    if !ptr.is_aligned() {
        return Err(BadArray::Misaligned);
    }
    // SAFETY: non-NULL, aligned, `n * size_of::<T>() <= isize::MAX`, and the
    // caller promises `n` writable values nobody else uses.
    Ok(unsafe { core::slice::from_raw_parts_mut(ptr, n) })
}

/// The size in bytes of the memory a planner needs (at most `NART_PLANNER_SIZE_MAX`).
///
/// Allocates nothing, does not block, thread-safe.
#[no_mangle]
pub extern "C" fn nart_planner_size() -> usize {
    core::mem::size_of::<nart_planner>()
}

/// The alignment in bytes the planner's memory needs (at most `NART_PLANNER_ALIGN_MAX`).
///
/// Allocates nothing, does not block, thread-safe.
#[no_mangle]
pub extern "C" fn nart_planner_align() -> usize {
    core::mem::align_of::<nart_planner>()
}

/// Initialises a planner for `cfg` in the caller's memory `mem` of `len`
/// bytes (at least `nart_planner_size()`, aligned to `nart_planner_align()`;
/// a static buffer of `NART_PLANNER_SIZE_MAX` bytes aligned to
/// `NART_PLANNER_ALIGN_MAX` always fits) and writes its handle to `*out`.
/// `cfg` is copied; its enumerations are checked here, its numbers by
/// `nart_planner_build`. The POC map starts uniform with `cfg->poc_total`,
/// all cells valid, no agents.
///
/// Returns `NART_NULL_POINTER`, `NART_BUFFER_TOO_SMALL` (`len` too small),
/// `NART_BAD_ALIGNMENT`, `NART_INVALID_ARGUMENT` (an unknown enumeration
/// value in `cfg`), `NART_OUT_OF_RANGE` (width or height above 65535);
/// `*out` is written only on `NART_OK`. The memory stays the caller's: pair
/// with `nart_planner_deinit`, then reuse or release it.
///
/// Allocates nothing (the no-malloc path), does not block (it clears about
/// 200 KiB). Thread-safe for distinct `mem`. Stack: some large tables are
/// still built on the caller's stack before they are copied into `mem`;
/// with the default (host) capacities this needs about 0.8 MiB of stack
/// (measured on x86-64: 804 KiB; `tests/c/stack.c` checks it stays within
/// 1 MiB), so call it from a thread with at least 2 MiB (a glibc main
/// thread has 8 MiB); with `NART_CAPACITY_SMALL` about 16 KiB (the firmware
/// test's measured peak on the Cortex-M4).
///
/// # Safety
/// `mem` is NULL or valid for writes of `len` bytes and not otherwise used
/// while the planner lives; `cfg` is NULL or points to a readable
/// `nart_mission_config`; `out` is NULL or points to a writable pointer.
/// `mem` is not a live planner (end it first: initialising over a planner
/// inside a call is not detected).
#[cfg(not(feature = "small"))]
#[no_mangle]
pub unsafe extern "C" fn nart_planner_init(
    mem: *mut c_void,
    len: usize,
    cfg: *const nart_mission_config,
    out: *mut *mut nart_planner,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe { planner_init_impl(mem, len, cfg, out) }
}

/// `nart_planner_init` of a library built with the microcontroller capacities
/// (feature `small`): the header calls it under `NART_CAPACITY_SMALL`,
/// so a program compiled for the other capacity set does not link.
/// As `nart_planner_init` in every other respect.
///
/// # Safety
/// As `nart_planner_init`.
#[cfg(feature = "small")]
#[export_name = "nart_planner_init_small"]
pub unsafe extern "C" fn nart_planner_init(
    mem: *mut c_void,
    len: usize,
    cfg: *const nart_mission_config,
    out: *mut *mut nart_planner,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe { planner_init_impl(mem, len, cfg, out) }
}

/// The body of `nart_planner_init` (both link names).
///
/// # Safety
/// As `nart_planner_init`.
unsafe fn planner_init_impl(
    mem: *mut c_void,
    len: usize,
    cfg: *const nart_mission_config,
    out: *mut *mut nart_planner,
) -> nart_status {
    guard(|| {
        if mem.is_null() || cfg.is_null() || out.is_null() {
            return NART_NULL_POINTER;
        }
        if len < nart_planner_size() {
            return NART_BUFFER_TOO_SMALL;
        }
        let p = mem.cast::<nart_planner>();
        if !p.is_aligned() || !cfg.is_aligned() || !out.is_aligned() {
            return NART_BAD_ALIGNMENT;
        }
        // SAFETY: non-NULL, aligned; the caller promises a readable config.
        let cfg = unsafe { cfg.read() };
        if let Err((status, _)) = cfg.check() {
            return status;
        }
        // SAFETY: `p` is non-NULL, aligned and (caller contract) valid for
        // `len >= size_of::<nart_planner>()` bytes of writes.
        unsafe { init_in_place(p, &cfg, false) };
        // SAFETY: `out` is non-NULL and aligned; the caller promises it is writable.
        unsafe { out.write(p) };
        NART_OK
    })
}

/// Ends a planner made by `nart_planner_init`: afterwards its memory is
/// the caller's again and the handle is invalid (`NART_INVALID_HANDLE`).
/// Calling it again, or calling any planner function on the ended planner
/// while its memory is left as it was, returns `NART_INVALID_HANDLE`.
///
/// Returns `NART_NULL_POINTER`, `NART_BAD_ALIGNMENT`, `NART_INVALID_HANDLE`
/// (not a live planner: never initialised or already ended),
/// `NART_WRONG_STATE` (a heap planner from `nart_planner_new`: use
/// `nart_planner_free`; or the planner is inside another call, e.g. this is
/// its own progress callback: nothing is done). Allocates nothing, does not
/// block.
///
/// # Safety
/// `p` is NULL or a pointer given by `nart_planner_init` whose memory is still valid.
#[no_mangle]
pub unsafe extern "C" fn nart_planner_deinit(p: *mut nart_planner) -> nart_status {
    guard(|| {
        if p.is_null() {
            return NART_NULL_POINTER;
        }
        if !p.is_aligned() {
            return NART_BAD_ALIGNMENT;
        }
        // SAFETY: non-NULL, aligned; the caller promises the memory of a planner.
        let (held, _, state) = match unsafe { lock(p, true) } {
            Ok(v) => v,
            Err(s) => return s,
        };
        // SAFETY: a live planner: `heap` was written by init and is only read since.
        if unsafe { (*p).heap } {
            return NART_WRONG_STATE;
        }
        // SAFETY: a live planner whose guard is held: drop its state in place
        // (nothing in it owns resources, but this keeps the contract honest),
        // then mark the memory as no longer a planner, then release the guard.
        unsafe { core::ptr::drop_in_place(state) };
        // SAFETY: as in `lock`: a shared reference to the atomic field only.
        unsafe { &*addr_of!((*p).magic) }.store(0, Ordering::Release);
        drop(held);
        NART_OK
    })
}

/// The live heap planners (addresses), so that `nart_planner_free` can tell a
/// live one from anything else without touching the memory.
#[cfg(feature = "std")]
static LIVE_HEAP: std::sync::Mutex<std::vec::Vec<usize>> =
    std::sync::Mutex::new(std::vec::Vec::new());

/// The registry of live heap planners, locked (a panic while it was held
/// does not poison it: every change to it is a single push or removal).
#[cfg(feature = "std")]
fn live_heap() -> std::sync::MutexGuard<'static, std::vec::Vec<usize>> {
    LIVE_HEAP.lock().unwrap_or_else(|e| e.into_inner())
}

/// Allocates a planner on the heap and initialises it for `cfg`, as
/// `nart_planner_init` does. **Hosted builds only** (feature `std`): a
/// bare-metal library does not have this symbol. Pair with `nart_planner_free`.
///
/// Returns as `nart_planner_init`, plus `NART_OUT_OF_MEMORY`. Allocates
/// (one block of `nart_planner_size()` bytes, and room in the registry of
/// live heap planners), does not block, thread-safe.
///
/// # Safety
/// `cfg` is NULL or points to a readable `nart_mission_config`; `out` is NULL
/// or points to a writable pointer.
#[cfg(all(feature = "std", not(feature = "small")))]
#[no_mangle]
pub unsafe extern "C" fn nart_planner_new(
    cfg: *const nart_mission_config,
    out: *mut *mut nart_planner,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe { planner_new_impl(cfg, out) }
}

/// `nart_planner_new` of a library built with the microcontroller capacities
/// (feature `small`): the header calls it under `NART_CAPACITY_SMALL`,
/// so a program compiled for the other capacity set does not link.
/// As `nart_planner_new` in every other respect.
///
/// # Safety
/// As `nart_planner_new`.
#[cfg(all(feature = "std", feature = "small"))]
#[export_name = "nart_planner_new_small"]
pub unsafe extern "C" fn nart_planner_new(
    cfg: *const nart_mission_config,
    out: *mut *mut nart_planner,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe { planner_new_impl(cfg, out) }
}

/// The body of `nart_planner_new` (both link names).
///
/// # Safety
/// As `nart_planner_new`.
#[cfg(feature = "std")]
unsafe fn planner_new_impl(
    cfg: *const nart_mission_config,
    out: *mut *mut nart_planner,
) -> nart_status {
    guard(|| {
        if cfg.is_null() || out.is_null() {
            return NART_NULL_POINTER;
        }
        if !cfg.is_aligned() || !out.is_aligned() {
            return NART_BAD_ALIGNMENT;
        }
        // SAFETY: non-NULL, aligned; the caller promises a readable config.
        let cfg = unsafe { cfg.read() };
        if let Err((status, _)) = cfg.check() {
            return status;
        }
        let mut live = live_heap();
        if live.try_reserve(1).is_err() {
            return NART_OUT_OF_MEMORY;
        }
        let layout = std::alloc::Layout::new::<nart_planner>();
        // SAFETY: the layout has a non-zero size.
        let p = unsafe { std::alloc::alloc(layout) }.cast::<nart_planner>();
        if p.is_null() {
            return NART_OUT_OF_MEMORY;
        }
        // SAFETY: `p` is a fresh allocation of the planner's layout.
        unsafe { init_in_place(p, &cfg, true) };
        live.push(p as usize);
        // SAFETY: `out` is non-NULL and aligned; the caller promises it is writable.
        unsafe { out.write(p) };
        NART_OK
    })
}

/// Frees a planner made by `nart_planner_new`. **Hosted builds only.**
/// NULL is accepted and does nothing (`NART_OK`).
///
/// Returns `NART_INVALID_HANDLE` (not a live heap planner: freed already, a
/// planner made by `nart_planner_init` — end it with `nart_planner_deinit` —
/// or any other pointer; the pointer is looked up in the library's registry
/// of live heap planners and its memory not touched), `NART_WRONG_STATE`
/// (the planner is inside another call, e.g. this is its own progress
/// callback: nothing is done). Frees memory, does not block (it takes the
/// registry's lock).
///
/// # Safety
/// None beyond the call being from C: any pointer value is accepted.
#[cfg(feature = "std")]
#[no_mangle]
pub unsafe extern "C" fn nart_planner_free(p: *mut nart_planner) -> nart_status {
    guard(|| {
        if p.is_null() {
            return NART_OK;
        }
        let mut live = live_heap();
        let Some(at) = live.iter().position(|&a| a == p as usize) else {
            return NART_INVALID_HANDLE;
        };
        // SAFETY: registered, so a live heap planner from `nart_planner_new`
        // (aligned, its memory ours until it leaves the registry).
        let (held, _, state) = match unsafe { lock(p, true) } {
            Ok(v) => v,
            Err(s) => return s,
        };
        live.swap_remove(at);
        drop(live);
        // SAFETY: the writer guard is held and the planner left the registry:
        // drop its session, clear the magic, release the guard, then release
        // the memory allocated with this layout in `nart_planner_new`.
        unsafe {
            core::ptr::drop_in_place(state);
            (*addr_of!((*p).magic)).store(0, Ordering::Release);
            drop(held);
            std::alloc::dealloc(p.cast(), std::alloc::Layout::new::<nart_planner>());
        }
        NART_OK
    })
}

/// Copies the text of the planner's last error (the core's message naming
/// the bad input, e.g. `"grid.cell_m = NaN is out of range: must be in
/// ..."`) into `buf` of `len` bytes, NUL-terminated; the empty string
/// when the last call succeeded. At most `NART_ERROR_CAPACITY` bytes.
///
/// Every call on a planner that fails sets it, read-only calls included,
/// and every call that succeeds clears it. A refused argument is named with
/// its function: `"nart_planner_objective: out is NULL"`. The exceptions,
/// which cannot write the planner: a call whose planner pointer is NULL,
/// misaligned or not a live planner (`NART_NULL_POINTER`,
/// `NART_BAD_ALIGNMENT`, `NART_INVALID_HANDLE`), a call refused because
/// the planner is inside another call (`NART_WRONG_STATE`, see below), and
/// this function itself. When read-only calls run at the same time on one
/// planner from several threads, the text is that of one of them.
///
/// While the planner is inside another call (from that call's progress
/// callback, or from another thread) it returns `NART_WRONG_STATE` and
/// copies a fixed text saying so (the library's own, not the planner's: it
/// does not race with the call in progress). A call refused that way leaves
/// no trace in the planner: afterwards this returns the text of the last
/// call that ran (the one that was in progress, once it has returned).
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`, `NART_WRONG_STATE`
/// (inside another call, see above), or `NART_BUFFER_TOO_SMALL` when the
/// text was truncated (`buf` then holds the truncated, NUL-terminated text;
/// `len == 0` writes nothing). Allocates nothing, does not block; may run
/// concurrently with other read-only calls on the same planner.
///
/// # Safety
/// `p` as for every planner function; `buf` is NULL or valid for writes of `len` bytes.
#[no_mangle]
pub unsafe extern "C" fn nart_planner_last_error(
    p: *const nart_planner,
    buf: *mut c_char,
    len: usize,
) -> nart_status {
    if buf.is_null() {
        return NART_NULL_POINTER;
    }
    if p.is_null() {
        return NART_NULL_POINTER;
    }
    if !p.is_aligned() {
        return NART_BAD_ALIGNMENT;
    }
    // SAFETY: non-NULL, aligned; forwarded caller contract.
    match unsafe { lock(p, false) } {
        // SAFETY: `buf` is non-NULL and (caller contract) valid for `len` bytes.
        Err(NART_WRONG_STATE) => unsafe {
            copy_text(BUSY_TEXT.as_bytes(), buf, len);
            NART_WRONG_STATE
        },
        Err(s) => s,
        Ok((_held, e, _)) => {
            // A reader guard is held (see `with_planner_ref`); a poisoned
            // planner's text is still readable.
            // SAFETY: `buf` as above; the source is the planner's, not `buf`.
            let copied = e.with(|t| unsafe { copy_text(&t.buf[..t.len], buf, len) });
            // SAFETY: as above.
            copied.unwrap_or_else(|| unsafe {
                copy_text(BUSY_TEXT.as_bytes(), buf, len);
                NART_WRONG_STATE
            })
        }
    }
}

/// Copies `text` into `buf` of `len` bytes, truncated and NUL-terminated:
/// `NART_OK`, or `NART_BUFFER_TOO_SMALL` when truncated (nothing written when
/// `len == 0`).
///
/// # Safety
/// `buf` is non-NULL and valid for writes of `len` bytes, not overlapping `text`.
unsafe fn copy_text(text: &[u8], buf: *mut c_char, len: usize) -> nart_status {
    if len == 0 {
        return NART_BUFFER_TOO_SMALL;
    }
    let n = text.len().min(len - 1);
    // SAFETY: `n < len` bytes, then the NUL at `n < len` (caller contract).
    unsafe {
        core::ptr::copy_nonoverlapping(text.as_ptr(), buf.cast::<u8>(), n);
        buf.add(n).write(0);
    }
    if n < text.len() {
        NART_BUFFER_TOO_SMALL
    } else {
        NART_OK
    }
}

/// A setter without arguments: `f` on the session.
///
/// # Safety
/// As [`with_planner`].
unsafe fn setter(p: *mut nart_planner, function: &'static str, f: fn(&mut Session)) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        configure(p, function, Ok(()), |s, ()| {
            f(s);
            Ok(NART_OK)
        })
    }
}

/// The radio setters' common part (`radio` checked).
fn set_radio(s: &mut Session, radio: nart_radio_params) -> Done {
    s.set_radio(radio);
    Ok(NART_OK)
}

/// An agent to add, as the C struct gives it: its kind and cell, converted.
fn agent_of(spec: &nart_agent_spec) -> Result<(AgentKind, Option<(i32, i32)>), BadArg> {
    let has_cell = conv(
        "spec",
        flag_of(spec.has_cell, "agent has_cell must be 0 or 1"),
    )?;
    let kind = match spec.kind {
        NART_AGENT_UAV => AgentKind::Uav,
        NART_AGENT_STATIC_ENTITY => AgentKind::StaticEntity,
        NART_AGENT_MOBILE_ENTITY => AgentKind::MobileEntity,
        _ => {
            return Err(BadArg {
                status: NART_INVALID_ARGUMENT,
                param: "spec",
                what: Some("agent kind is not a NART_AGENT_* value"),
                bound: None,
            })
        }
    };
    Ok((kind, has_cell.then_some((spec.x, spec.y))))
}

/// A per-cell table from C (`ptr`, parameter `param`, `n` entries counted as
/// `unit`): the count against the grid first (a grid above the capacity is
/// refused as such, any other count than width * height as
/// `NART_INVALID_ARGUMENT`), then the slice. Back to "configuring".
///
/// # Safety
/// `ptr` is NULL or valid for reading `n` values.
unsafe fn cell_table<'a, T>(
    s: &mut Session,
    ptr: *const T,
    n: usize,
    param: &'static str,
    unit: &'static str,
) -> Result<&'a [T], Failure> {
    s.check_cell_count(n)?;
    // SAFETY: forwarded caller contract; `n` is the grid's cell count,
    // within the capacity.
    unsafe { slice_in(ptr, n, MAX_CELLS) }.map_err(|b| {
        let count = ("n", n, MAX_CELLS, unit, "NART_MAX_CELLS");
        array_arg(b, NART_CAPACITY_EXCEEDED, param, count).into()
    })
}

/// The agent adders' common part.
fn add_agent(s: &mut Session, (kind, cell): (AgentKind, Option<(i32, i32)>)) -> Done {
    s.add_agent(kind, cell)?;
    Ok(NART_OK)
}

/// Sets the valid mask: `n` values (`n` = width * height), one per cell
/// index `y * width + x`, 1 = valid, 0 = not (outside the area or no-fly).
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`,
/// `NART_CAPACITY_EXCEEDED` (grid above `NART_MAX_CELLS`),
/// `NART_INVALID_ARGUMENT` (`n` is not width * height, or a value is not 0/1).
/// Back to "configuring". Allocates nothing, does not block.
///
/// # Safety
/// `p` as for every planner function; `mask` is NULL or valid for reading `n` bytes.
#[no_mangle]
pub unsafe extern "C" fn nart_planner_set_valid_mask(
    p: *mut nart_planner,
    mask: *const u8,
    n: usize,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        configure(
            p,
            "nart_planner_set_valid_mask",
            arg(mask, "mask"),
            |s, ()| {
                // SAFETY: the caller promises `n` readable bytes at `mask`.
                let v = cell_table(s, mask, n, "mask", "cells")?;
                if v.iter().any(|&f| f > 1) {
                    return Err(BadArg {
                        status: NART_INVALID_ARGUMENT,
                        param: "mask",
                        what: Some("valid mask values must be 0 or 1"),
                        bound: None,
                    }
                    .into());
                }
                s.set_valid_mask(v)?;
                Ok(NART_OK)
            },
        )
    }
}

/// Forgets the valid mask: every cell valid again. Back to "configuring".
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`. Allocates nothing, does not block.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it was).
#[no_mangle]
pub unsafe extern "C" fn nart_planner_clear_valid_mask(p: *mut nart_planner) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        setter(
            p,
            "nart_planner_clear_valid_mask",
            Session::clear_valid_mask,
        )
    }
}

/// POC map: `total / |VC|` on every valid cell. `total` in [0, 1].
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`, `NART_OUT_OF_RANGE`
/// (NaN, infinite, outside [0, 1]). Back to "configuring". Allocates
/// nothing, does not block.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it was).
#[no_mangle]
pub unsafe extern "C" fn nart_planner_set_poc_uniform(
    p: *mut nart_planner,
    total: f32,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        configure(p, "nart_planner_set_poc_uniform", Ok(()), |s, ()| {
            s.set_poc_uniform(total)?;
            Ok(NART_OK)
        })
    }
}

/// POC map from `n` values (`n` = width * height), one per cell index
/// `y * width + x`, each finite and >= 0 (invalid cells' values are
/// ignored). If `total >= 0` the map is rescaled to sum to `total` (in [0,
/// 1]); a negative `total` keeps the values as given (their sum must then
/// be at most 1, checked at build).
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`,
/// `NART_CAPACITY_EXCEEDED` (grid above `NART_MAX_CELLS`),
/// `NART_INVALID_ARGUMENT` (`n` is not width * height), `NART_OUT_OF_RANGE`
/// (a NaN, infinite or negative value; `total`
/// NaN or above 1). Back to "configuring". Allocates nothing, does not block.
///
/// # Safety
/// `p` as for every planner function; `values` is NULL or valid for reading `n` floats.
#[no_mangle]
pub unsafe extern "C" fn nart_planner_set_poc_map(
    p: *mut nart_planner,
    values: *const f32,
    n: usize,
    total: f32,
) -> nart_status {
    // A negative total: the values as given.
    let total = if total < 0.0 { None } else { Some(total) };
    // SAFETY: forwarded caller contract.
    unsafe {
        configure(
            p,
            "nart_planner_set_poc_map",
            arg(values, "values"),
            |s, ()| {
                // SAFETY: the caller promises `n` readable floats at `values`.
                let v = cell_table(s, values, n, "values", "values")?;
                s.set_poc_map(v, total)?;
                Ok(NART_OK)
            },
        )
    }
}

/// POC map from a mixture of `n` isotropic Gaussians (at most
/// `NART_MAX_GAUSSIANS`) evaluated at cell centres and scaled to `total`
/// (in [0, 1]); environment B of the paper is the three components
/// (4, 4, 1.5, 0.40), (11, 6, 2.0, 0.35), (6, 12, 1.5, 0.25), total 0.648.
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`,
/// `NART_CAPACITY_EXCEEDED`, `NART_OUT_OF_RANGE` (a field NaN, infinite or
/// out of its range: `sigma` in [1e-3, 1e4] cells, `weight` in [0, 1e6],
/// the centre within 1e6 cells; `total` outside [0, 1]; whether a component
/// reaches a valid cell is checked at build).
/// Back to "configuring". Allocates nothing, does not block.
///
/// # Safety
/// `p` as for every planner function; `components` is NULL or valid for reading `n` values.
#[no_mangle]
pub unsafe extern "C" fn nart_planner_set_poc_gaussians(
    p: *mut nart_planner,
    components: *const nart_gaussian,
    n: usize,
    total: f32,
) -> nart_status {
    let args = arg(components, "components")
        .and_then(|()| {
            // SAFETY: the caller promises `n` readable values at `components`.
            unsafe { slice_in(components, n, NART_MAX_GAUSSIANS) }.map_err(|b| {
                let count = (
                    "n",
                    n,
                    NART_MAX_GAUSSIANS,
                    "components",
                    "NART_MAX_GAUSSIANS",
                );
                array_arg(b, NART_CAPACITY_EXCEEDED, "components", count)
            })
        })
        .map(|c| {
            let mut v: Vec<Gaussian, NART_MAX_GAUSSIANS> = Vec::new();
            for g in c {
                // At most NART_MAX_GAUSSIANS (the slice's bound).
                let _ = v.push(Gaussian {
                    x: g.x,
                    y: g.y,
                    sigma: g.sigma,
                    weight: g.weight,
                });
            }
            v
        });
    // SAFETY: forwarded caller contract.
    unsafe {
        configure(p, "nart_planner_set_poc_gaussians", args, |s, c| {
            s.set_poc_gaussians(&c, total)?;
            Ok(NART_OK)
        })
    }
}

/// Replaces the radio parameters (numbers are checked at build).
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`,
/// `NART_INVALID_ARGUMENT` (unknown `mode`). Back to "configuring".
/// Allocates nothing, does not block.
///
/// # Safety
/// `p` as for every planner function; `radio` is NULL or points to a readable `nart_radio_params`.
#[no_mangle]
pub unsafe extern "C" fn nart_planner_set_radio(
    p: *mut nart_planner,
    radio: *const nart_radio_params,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    let args =
        unsafe { arg_read(radio, "radio") }.and_then(|r| conv("radio", r.check()).map(|()| r));
    // SAFETY: forwarded caller contract.
    unsafe { configure(p, "nart_planner_set_radio", args, set_radio) }
}

/// Replaces the radio parameters with the built-in profile `name` (see
/// `nart_radio_profile`).
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`, `NART_NOT_FOUND`.
/// Back to "configuring". Allocates nothing, does not block.
///
/// # Safety
/// `p` as for every planner function; `name` is NULL or a NUL-terminated string.
#[no_mangle]
pub unsafe extern "C" fn nart_planner_set_radio_profile(
    p: *mut nart_planner,
    name: *const c_char,
) -> nart_status {
    let mut params = default_radio();
    // SAFETY: forwarded caller contract; `params` is a local.
    let found = unsafe { nart_radio_profile(name, &mut params) };
    let args = match found {
        NART_OK => Ok(params),
        status => Err(BadArg::new(status, "name")),
    };
    // SAFETY: forwarded caller contract.
    unsafe { configure(p, "nart_planner_set_radio_profile", args, set_radio) }
}

/// Replaces the cooperation settings (enumerations checked now, numbers at build).
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`,
/// `NART_INVALID_ARGUMENT` (unknown use case, reward, override bit, or
/// `role_based` not 0/1). Back to "configuring". Allocates nothing, does not block.
///
/// # Safety
/// `p` as for every planner function; `c` is NULL or points to a readable `nart_cooperation_config`.
#[no_mangle]
pub unsafe extern "C" fn nart_planner_set_cooperation(
    p: *mut nart_planner,
    c: *const nart_cooperation_config,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    let args = unsafe { arg_read(c, "c") }.and_then(|c| conv("c", c.check()).map(|()| c));
    // SAFETY: forwarded caller contract.
    unsafe {
        configure(p, "nart_planner_set_cooperation", args, |s, c| {
            s.set_cooperation(c);
            Ok(NART_OK)
        })
    }
}

/// Sets the use case (`NART_USE_CASE_*`); overrides already set stay.
/// A use case whose relay entity the mission lacks plans as written:
/// `NART_USE_CASE_STATIC_ENTITY` without a static entity has no relay (with the use
/// case's own weights, `J = E`);
/// the mobile-entity use cases without a mobile entity have only the UAVs as relays.
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`, `NART_INVALID_ARGUMENT`.
/// Back to "configuring". Allocates nothing, does not block.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it was).
#[no_mangle]
pub unsafe extern "C" fn nart_planner_set_use_case(
    p: *mut nart_planner,
    use_case: nart_use_case,
) -> nart_status {
    let args = conv("use_case", use_case_of(use_case));
    // SAFETY: forwarded caller contract.
    unsafe {
        configure(p, "nart_planner_set_use_case", args, |s, uc| {
            s.set_use_case(uc);
            Ok(NART_OK)
        })
    }
}

/// Overrides the cooperation weights `w1` (explorer term) and `w2` (relay
/// term), each finite with magnitude at most 1e6.
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`, `NART_OUT_OF_RANGE`.
/// Back to "configuring". Allocates nothing, does not block.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it was).
#[no_mangle]
pub unsafe extern "C" fn nart_planner_set_weights(
    p: *mut nart_planner,
    w1: f32,
    w2: f32,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        configure(p, "nart_planner_set_weights", Ok(()), |s, ()| {
            s.set_weights(w1, w2)?;
            Ok(NART_OK)
        })
    }
}

/// Overrides the role-based behaviour loop: 1 = on, 0 = off.
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`, `NART_INVALID_ARGUMENT`.
/// Back to "configuring". Allocates nothing, does not block.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it was).
#[no_mangle]
pub unsafe extern "C" fn nart_planner_set_role_based(p: *mut nart_planner, on: u32) -> nart_status {
    let args = conv("on", flag_of(on, "role_based must be 0 or 1"));
    // SAFETY: forwarded caller contract.
    unsafe {
        configure(p, "nart_planner_set_role_based", args, |s, on| {
            s.set_role_based(on);
            Ok(NART_OK)
        })
    }
}

/// Overrides the reward variant (`NART_REWARD_*`).
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`, `NART_INVALID_ARGUMENT`.
/// Back to "configuring". Allocates nothing, does not block.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it was).
#[no_mangle]
pub unsafe extern "C" fn nart_planner_set_reward(
    p: *mut nart_planner,
    reward: nart_reward,
) -> nart_status {
    let args = conv("reward", reward_of(reward));
    // SAFETY: forwarded caller contract.
    unsafe {
        configure(p, "nart_planner_set_reward", args, |s, r| {
            s.set_reward(r);
            Ok(NART_OK)
        })
    }
}

/// Adds an agent (agents keep the order they are added in; UAVs are numbered
/// 0, 1, ... in that order).
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`,
/// `NART_INVALID_ARGUMENT` (unknown kind, `has_cell` not 0/1, a static
/// entity without a cell, a mobile entity with one), `NART_OUT_OF_RANGE`
/// (cell off the grid), `NART_CAPACITY_EXCEEDED` (`NART_MAX_AGENTS`). Back
/// to "configuring". Allocates nothing, does not block.
///
/// # Safety
/// `p` as for every planner function; `spec` is NULL or points to a readable `nart_agent_spec`.
#[no_mangle]
pub unsafe extern "C" fn nart_planner_add_agent(
    p: *mut nart_planner,
    spec: *const nart_agent_spec,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    let args = unsafe { arg_read(spec, "spec") }.and_then(|spec| agent_of(&spec));
    // SAFETY: forwarded caller contract.
    unsafe { configure(p, "nart_planner_add_agent", args, add_agent) }
}

/// Adds a UAV whose start cell the planner chooses. As `nart_planner_add_agent`.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it was).
#[no_mangle]
pub unsafe extern "C" fn nart_planner_add_uav(p: *mut nart_planner) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        configure(
            p,
            "nart_planner_add_uav",
            Ok((AgentKind::Uav, None)),
            add_agent,
        )
    }
}

/// Adds a UAV that starts at cell `(x, y)`. As `nart_planner_add_agent`.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it was).
#[no_mangle]
pub unsafe extern "C" fn nart_planner_add_uav_at(
    p: *mut nart_planner,
    x: i32,
    y: i32,
) -> nart_status {
    let args = Ok((AgentKind::Uav, Some((x, y))));
    // SAFETY: forwarded caller contract.
    unsafe { configure(p, "nart_planner_add_uav_at", args, add_agent) }
}

/// Adds a static external entity (e.g. a ground station) at cell `(x, y)`.
/// As `nart_planner_add_agent`.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it was).
#[no_mangle]
pub unsafe extern "C" fn nart_planner_add_static_entity(
    p: *mut nart_planner,
    x: i32,
    y: i32,
) -> nart_status {
    let args = Ok((AgentKind::StaticEntity, Some((x, y))));
    // SAFETY: forwarded caller contract.
    unsafe { configure(p, "nart_planner_add_static_entity", args, add_agent) }
}

/// Adds a mobile external entity (it follows the AoI route). As `nart_planner_add_agent`.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it was).
#[no_mangle]
pub unsafe extern "C" fn nart_planner_add_mobile_entity(p: *mut nart_planner) -> nart_status {
    let args = Ok((AgentKind::MobileEntity, None));
    // SAFETY: forwarded caller contract.
    unsafe { configure(p, "nart_planner_add_mobile_entity", args, add_agent) }
}

/// Removes every agent. Back to "configuring".
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`. Allocates nothing, does not block.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it was).
#[no_mangle]
pub unsafe extern "C" fn nart_planner_clear_agents(p: *mut nart_planner) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe { setter(p, "nart_planner_clear_agents", Session::clear_agents) }
}

/// Appends an AoI vertex `(x, y)` (the mobile entity's route corners;
/// without any, the grid's four corners counter-clockwise from (0, 0)).
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`, `NART_OUT_OF_RANGE`
/// (off the grid), `NART_CAPACITY_EXCEEDED` (`NART_MAX_AOI_VERTICES`). Back
/// to "configuring". Allocates nothing, does not block.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it was).
#[no_mangle]
pub unsafe extern "C" fn nart_planner_add_aoi_vertex(
    p: *mut nart_planner,
    x: i32,
    y: i32,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        configure(p, "nart_planner_add_aoi_vertex", Ok(()), |s, ()| {
            s.add_aoi_vertex(x, y)?;
            Ok(NART_OK)
        })
    }
}

/// Removes every AoI vertex (back to the default corners). Back to "configuring".
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`. Allocates nothing, does not block.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it was).
#[no_mangle]
pub unsafe extern "C" fn nart_planner_clear_aoi(p: *mut nart_planner) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe { setter(p, "nart_planner_clear_aoi", Session::clear_aoi) }
}

/// Validates the settings and builds the mission with its tables (the link
/// table, the mobile entity's route, the rendezvous steps).
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`, or, naming the
/// problem in `nart_planner_last_error`: `NART_OUT_OF_RANGE` (a number,
/// NaN included), `NART_CAPACITY_EXCEEDED`, `NART_INVALID_MISSION` (anything
/// else: no UAV, a cell not valid, a POC map above 1, a disconnected
/// route, ...). On success the planner is "built" (no plan yet).
///
/// Allocates nothing; does not block (a few milliseconds). Stack: about
/// 230 KiB with the default capacities on x86-64 (`tests/c/stack.c`: within
/// 320 KiB), about 16 KiB with `NART_CAPACITY_SMALL` on the Cortex-M4 (the
/// firmware test's peak). Concurrent calls on the same planner get `NART_WRONG_STATE`.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it was).
#[no_mangle]
pub unsafe extern "C" fn nart_planner_build(p: *mut nart_planner) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner(p, "nart_planner_build", Ok(()), |s, ()| {
            s.build()?;
            Ok(NART_OK)
        })
    }
}

/// Plans: runs `cfg->chains` annealing chains one after the other and keeps
/// the best plan (ties: the lowest chain). Same mission, config and seed give
/// the same plan, bit for bit, on every target. `progress`, if not NULL, is
/// called with `user` every few thousand candidates; returning 0 cancels.
///
/// Returns `NART_OK` (the whole schedule ran), `NART_BUDGET_REACHED` (the
/// budget ran out; the plan is valid), `NART_CANCELLED` (the plan is the
/// valid best so far) — after these the planner is "planned"; or
/// `NART_NULL_POINTER`, `NART_INVALID_HANDLE`, `NART_WRONG_STATE` (not
/// built), `NART_BAD_ALIGNMENT` (`cfg`), `NART_OUT_OF_RANGE` (0 chains, a
/// bad schedule), `NART_CAPACITY_EXCEEDED` (`cfg->chains`
/// above `NART_MAX_CHAINS`), `NART_INVALID_MISSION` (a global-rendezvous
/// mission whose rendezvous no plan can meet, e.g. two UAVs without a
/// usable link even in the same cell: reported before the search, SPEC
/// section 9), leaving any previous plan as it was; the reason is in
/// `nart_planner_last_error`.
///
/// Allocates nothing. **Blocks**: CPU-bound for as long as the budget or
/// schedule says (the paper's full schedule: 15 x 252k candidates); use the
/// budget or the callback to bound it. Concurrent calls on the same planner get `NART_WRONG_STATE`.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it was);
/// `cfg` is NULL or points to a readable `nart_plan_config`; `progress` is
/// NULL or a function safe to call with `user`.
#[no_mangle]
pub unsafe extern "C" fn nart_plan(
    p: *mut nart_planner,
    cfg: *const nart_plan_config,
    progress: nart_progress_fn,
    user: *mut c_void,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    let args = unsafe { arg_read(cfg, "cfg") };
    // SAFETY: forwarded caller contract (`progress` and `user`).
    let mut cb = unsafe { progress_of(progress, user) };
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner(p, "nart_plan", args, |s, cfg| {
            Ok(outcome_status(s.plan(&cfg.to_core(), &mut cb)?))
        })
    }
}

/// Loads a plan given as cells: `n_paths` paths (one per UAV, UAV 0 first),
/// path `i` being the next `lens[i]` values of `cells` (cell indices
/// `y * width + x`, step 0 first). It is checked against the mission
/// (adjacency, validity, fixed starts, energy) and its objective computed.
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`, `NART_WRONG_STATE`
/// (not built), `NART_CAPACITY_EXCEEDED` (more than `NART_MAX_AGENTS`
/// paths or `NART_MAX_STEPS` cells in one), `NART_INVALID_PLAN` (the reason
/// in `nart_planner_last_error`; the previous plan, if any, is kept). On
/// success the planner is "planned".
///
/// Allocates nothing, does not block. Concurrent calls on the same planner get `NART_WRONG_STATE`.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it was);
/// `lens` is NULL or valid for reading `n_paths` values; `cells` is NULL or
/// valid for reading the sum of `lens` values.
#[no_mangle]
pub unsafe extern "C" fn nart_set_plan(
    p: *mut nart_planner,
    cells: *const u16,
    lens: *const usize,
    n_paths: usize,
) -> nart_status {
    let args = arg(cells, "cells").and(arg(lens, "lens")).and_then(|()| {
        // SAFETY: the caller promises `n_paths` values at `lens`; at most
        // MAX_AGENTS of them are sliced.
        let lens = unsafe { slice_in(lens, n_paths, MAX_AGENTS) }.map_err(|b| {
            let count = ("n_paths", n_paths, MAX_AGENTS, "paths", "NART_MAX_AGENTS");
            array_arg(b, NART_CAPACITY_EXCEEDED, "lens", count)
        })?;
        // Each path within a path's capacity (so their sum is within a plan's).
        if let Some((i, &l)) = lens.iter().enumerate().find(|(_, &l)| l > MAX_STEPS) {
            let unit = "cells in one path";
            let b = BadArg::bound(
                NART_CAPACITY_EXCEEDED,
                "lens",
                l,
                MAX_STEPS,
                unit,
                "NART_MAX_STEPS",
            );
            return Err(b.at(i));
        }
        let total = lens.iter().sum::<usize>();
        // SAFETY: the caller promises the sum of `lens` values at `cells`; at
        // most a plan's capacity (each path's, checked above) are sliced.
        let cells = unsafe { slice_in(cells, total, MAX_AGENTS * MAX_STEPS) }
            .map_err(|b| BadArg::new(b.status(NART_CAPACITY_EXCEEDED), "cells"))?;
        Ok((cells, lens))
    });
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner(p, "nart_set_plan", args, |s, (cells, lens)| {
            s.set_plan(cells, lens)?;
            Ok(NART_OK)
        })
    }
}

/// Writes the number of UAVs of the built mission to `*out`.
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`, `NART_WRONG_STATE`
/// (not built). Allocates nothing, does not block; may run concurrently with
/// other readers of the same planner.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it
/// was); `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn nart_planner_uav_count(
    p: *const nart_planner,
    out: *mut usize,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner_ref(p, "nart_planner_uav_count", arg(out, "out"), |s, ()| {
            let n = s.mission()?.n_uavs();
            // SAFETY: `out` is non-NULL and aligned; the caller promises it is writable.
            Ok(write_out(out, n))
        })
    }
}

/// Writes the objective of the current plan to `*out` (from `nart_plan` or
/// `nart_set_plan`).
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`, `NART_WRONG_STATE`
/// (no plan). Allocates nothing, does not block; may run concurrently with
/// other readers of the same planner.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it
/// was); `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn nart_planner_objective(
    p: *const nart_planner,
    out: *mut nart_objective,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner_ref(p, "nart_planner_objective", arg(out, "out"), |s, ()| {
            let o = objective_out(&s.objective()?);
            // SAFETY: `out` is non-NULL and aligned; the caller promises it is writable.
            Ok(write_out(out, o))
        })
    }
}

/// Copies the current plan's path of UAV `uav` as cell indices (`y * width
/// + x`, step 0 first) into `buf` (room for `cap` values) and writes its
/// length to `*len`. Pass `buf = NULL, cap = 0` to ask for the length.
///
/// Returns `NART_NULL_POINTER` (`p` or `len` NULL, or `buf` NULL with a
/// path to copy), `NART_INVALID_HANDLE`, `NART_WRONG_STATE` (no plan),
/// `NART_OUT_OF_RANGE` (`uav` >= the number of UAVs),
/// `NART_BUFFER_TOO_SMALL` (`cap` below the length: the needed length is
/// written to `*len`, `buf` untouched). A path has at most `NART_MAX_STEPS` cells.
///
/// Allocates nothing, does not block; may run concurrently with other
/// readers of the same planner.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it was); `buf` is NULL
/// or valid for writing `cap` values; `len` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn nart_path_cells(
    p: *const nart_planner,
    uav: usize,
    buf: *mut u16,
    cap: usize,
    len: *mut usize,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner_ref(p, "nart_path_cells", arg(len, "len"), |s, ()| {
            read_path(s.path(uav)?, buf, cap, len, |c| c)
        })
    }
}

/// Copies the current plan's path of UAV `uav` as waypoints: each cell's
/// centre `((x + 0.5) cell_m, (y + 0.5) cell_m)` and the UAV's altitude
/// `dz (uav_level)`, metres. Otherwise as `nart_path_cells`.
///
/// # Safety
/// As `nart_path_cells`.
#[no_mangle]
pub unsafe extern "C" fn nart_path_waypoints(
    p: *const nart_planner,
    uav: usize,
    buf: *mut nart_waypoint,
    cap: usize,
    len: *mut usize,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner_ref(p, "nart_path_waypoints", arg(len, "len"), |s, ()| {
            let path = s.path(uav)?;
            let m = s.mission()?;
            let z = m.uav_agent(uav).map_or(0.0, |i| m.altitude_m(i));
            read_path(path, buf, cap, len, |c| {
                let (x, y) = m.grid().centre(c);
                nart_waypoint {
                    x_m: x,
                    y_m: y,
                    z_m: z,
                }
            })
        })
    }
}

/// Evaluates the current plan exactly and writes every metric (J, E, TPOC,
/// EP, ETR, EART, ETAK, EIK, penalty, missed rendezvous, lifetimes, energy
/// used, reports) to `*out`. Uses the planner's knowledge tables.
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`, `NART_WRONG_STATE`
/// (no plan). Allocates nothing, does not block (milliseconds). It writes
/// the knowledge tables: concurrent calls on the same planner get `NART_WRONG_STATE`.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it was);
/// `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn nart_evaluate(
    p: *mut nart_planner,
    out: *mut nart_metrics,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner(p, "nart_evaluate", arg(out, "out"), |s, ()| {
            let m = s.metrics()?;
            let mut v = nart_metrics {
                j: m.j,
                e: m.e,
                tpoc: m.tpoc,
                ep: m.ep,
                etr: m.etr,
                eart: m.eart,
                etak: m.etak,
                eik: m.eik,
                penalty: m.penalty,
                missed_rendezvous: m.missed_rendezvous as u32,
                n_uavs: m.lifetimes.len() as u32,
                n_agents: m.reports.len() as u32,
                ..nart_metrics::default()
            };
            v.lifetimes[..m.lifetimes.len()].copy_from_slice(&m.lifetimes);
            v.energy_used[..m.energy_used.len()].copy_from_slice(&m.energy_used);
            v.reports[..m.reports.len()].copy_from_slice(&m.reports);
            // SAFETY: `out` is non-NULL and aligned; the caller promises it is writable.
            Ok(write_out(out, v))
        })
    }
}

/// Writes `v` to a non-NULL out-parameter after the alignment check.
///
/// # Safety
/// `out` is non-NULL and valid for one write of `T`.
pub(crate) unsafe fn write_out<T>(out: *mut T, v: T) -> nart_status {
    if !out.is_aligned() {
        return NART_BAD_ALIGNMENT;
    }
    // SAFETY: non-NULL (caller), aligned, writable (caller contract).
    unsafe { out.write(v) };
    NART_OK
}

/// Common part of the two path readers: the needed length, then the copy
/// through `map`.
///
/// # Safety
/// `buf` is NULL or valid for writing `cap` values; `len` is non-NULL, aligned and writable.
unsafe fn read_path<T>(
    path: &[u16],
    buf: *mut T,
    cap: usize,
    len: *mut usize,
    map: impl Fn(u16) -> T,
) -> Done {
    if !buf.is_null() && !buf.is_aligned() {
        return Err(BadArg::new(NART_BAD_ALIGNMENT, "buf").into());
    }
    if cap < path.len() {
        // SAFETY: `len` is non-NULL, aligned and writable (caller contract).
        unsafe { len.write(path.len()) };
        return Ok(NART_BUFFER_TOO_SMALL);
    }
    // SAFETY: `buf` is NULL or valid for `cap >= path.len()` writes (caller
    // contract); a path has at most MAX_STEPS cells.
    let out = unsafe { slice_out(buf, path.len(), MAX_STEPS) }
        .map_err(|b| BadArg::new(b.status(NART_BUFFER_TOO_SMALL), "buf"))?;
    for (o, &c) in out.iter_mut().zip(path) {
        *o = map(c);
    }
    // SAFETY: as above.
    unsafe { len.write(path.len()) };
    Ok(NART_OK)
}
#[cfg(test)]
mod guard_tests {
    use super::*;

    #[test]
    fn a_writer_is_alone() {
        let busy = AtomicU32::new(0);
        let w = take(&busy, true).expect("free: the writer gets it");
        assert!(take(&busy, true).is_none());
        assert!(take(&busy, false).is_none());
        drop(w);
        assert_eq!(busy.load(Ordering::Relaxed), 0);
        assert!(take(&busy, true).is_some());
    }

    #[test]
    fn readers_share_and_keep_writers_out() {
        let busy = AtomicU32::new(0);
        let r1 = take(&busy, false).expect("first reader");
        let r2 = take(&busy, false).expect("second reader");
        assert_eq!(busy.load(Ordering::Relaxed), 2);
        assert!(take(&busy, true).is_none());
        drop(r1);
        assert!(take(&busy, true).is_none());
        drop(r2);
        assert_eq!(busy.load(Ordering::Relaxed), 0);
        assert!(take(&busy, true).is_some());
    }

    #[test]
    fn enter_checks_the_magic_then_the_guard() {
        let (magic, busy) = (AtomicU32::new(0), AtomicU32::new(0));
        assert_eq!(
            enter(&magic, &busy, MAGIC, true).err(),
            Some(NART_INVALID_HANDLE)
        );
        assert_eq!(busy.load(Ordering::Relaxed), 0); // a refused call took nothing
        magic.store(MAGIC, Ordering::Relaxed);
        let held = enter(&magic, &busy, MAGIC, true).expect("live and free");
        assert_eq!(
            enter(&magic, &busy, MAGIC, false).err(),
            Some(NART_WRONG_STATE)
        );
        drop(held);
        assert!(enter(&magic, &busy, MAGIC, false).is_ok());
    }

    #[test]
    fn slices_are_checked_before_they_are_formed() {
        let v = [1u16, 2, 3];
        // SAFETY (each): `v` holds 3 values; the refused cases form no slice.
        unsafe {
            assert_eq!(slice_in(v.as_ptr(), 3, 3), Ok(&v[..]));
            assert_eq!(slice_in(v.as_ptr(), 4, 3), Err(BadArray::TooLong));
            assert_eq!(
                slice_in(v.as_ptr(), usize::MAX, usize::MAX),
                Err(BadArray::TooLong)
            );
            assert_eq!(
                slice_in(core::ptr::null::<u16>(), 1, 3),
                Err(BadArray::Null)
            );
            assert_eq!(slice_in(core::ptr::null::<u16>(), 0, 3), Ok(&[][..]));
            let odd = v.as_ptr().cast::<u8>().add(1).cast::<u16>();
            assert_eq!(slice_in(odd, 1, 3), Err(BadArray::Misaligned));
        }
    }
}
