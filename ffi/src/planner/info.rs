//! What a built or loaded mission holds (`nart_planner_mission_info`,
//! `nart_planner_agent_kind`) and the helpers that make a rendezvous's
//! inputs: every UAV's state at `s0` with the exchanges and visits of an
//! all-meet rendezvous (`nart_planner_rendezvous_all_meet`, as `nartplan
//! replan --at` does), and a UAV state from telemetry
//! (`nart_uav_state_from_position`, `nart_uav_state_from_cell`).
//!
//! Headings: a state's `heading` is the direction of the UAV's last move,
//! an index `0..=7` counter-clockwise from +x in steps of 45 degrees:
//! 0 = +x, 1 = +x+y, 2 = +y, 3 = -x+y, 4 = -x, 5 = -x-y, 6 = -y, 7 = +x-y
//! (x along a row, y across rows, cell index `y * width + x`); -1: it has
//! not moved.

use super::*;
use nartplan_core::{LastExchange, UavState};

/// Use case of a mission loaded from a message whose cooperation settings
/// are those of no use case (overridden weights, an ablation reward, ...).
pub const NART_USE_CASE_UNKNOWN: nart_use_case = 0xFFFF_FFFF;

/// What the planner's mission is (`nart_planner_mission_info`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct nart_mission_info {
    /// Grid width, cells.
    pub width: u32,
    /// Grid height, cells.
    pub height: u32,
    /// Side of a cell, metres.
    pub cell_m: f32,
    /// `dz`: altitude step between levels, metres.
    pub altitude_step_m: f32,
    /// `E0`: every UAV's energy budget, energy units.
    pub energy_budget: f32,
    /// The use case (`NART_USE_CASE_*`) it was built with; for a mission
    /// loaded from a message, the one its cooperation settings and links are
    /// (Baseline B: distance-only links), or `NART_USE_CASE_UNKNOWN` when
    /// they are none of them.
    pub use_case: nart_use_case,
    /// Agents (UAVs and external entities): the entries of a rendezvous's
    /// `last_exchange`.
    pub n_agents: u32,
    /// UAVs: the entries of a rendezvous's `states`.
    pub n_uavs: u32,
    /// Cells (`width * height`): the entries of `visits` and `poc`.
    pub n_cells: u32,
}

/// The C view of a UAV state.
pub(crate) fn state_out(s: &UavState) -> nart_uav_state {
    nart_uav_state {
        cell: s.cell,
        heading: s.heading.map_or(-1, |h| h as i8),
        flying: u8::from(s.flying),
        energy: s.energy,
    }
}

/// Writes what the planner's mission (built or loaded) is to `*out`: grid
/// width and height, `cell_m`, `dz`, `E0`, use case, agent, UAV and cell counts.
///
/// Returns `NART_NULL_POINTER`, `NART_BAD_ALIGNMENT`, `NART_INVALID_HANDLE`,
/// `NART_WRONG_STATE` (no mission). Allocates nothing, does not block; may
/// run concurrently with other readers of the same planner.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it
/// was); `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn nart_planner_mission_info(
    p: *const nart_planner,
    out: *mut nart_mission_info,
) -> nart_status {
    const F: &str = "nart_planner_mission_info";
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner_ref(p, F, arg(out.cast_const(), "out"), |s, ()| {
            let m = s.mission()?;
            let g = m.grid();
            let v = nart_mission_info {
                width: u32::from(g.width()),
                height: u32::from(g.height()),
                cell_m: g.cell_m(),
                altitude_step_m: m.altitude_step_m(),
                energy_budget: m.energy().budget,
                use_case: s.use_case()?.map_or(NART_USE_CASE_UNKNOWN, |uc| uc as u32),
                n_agents: m.agents().len() as u32,
                n_uavs: m.n_uavs() as u32,
                n_cells: g.len() as u32,
            };
            // SAFETY: `out` is non-NULL and aligned; the caller promises it is writable.
            Ok(write_out(out, v))
        })
    }
}

/// Writes the kind (`NART_AGENT_*`) of agent `agent` (mission order, as
/// added; `nart_mission_info.n_agents` of them) to `*out`.
///
/// Returns `NART_NULL_POINTER`, `NART_BAD_ALIGNMENT`, `NART_INVALID_HANDLE`,
/// `NART_WRONG_STATE` (no mission), `NART_OUT_OF_RANGE` (`agent` past the
/// last). Allocates nothing, does not block; may run concurrently with
/// other readers of the same planner.
///
/// # Safety
/// As `nart_planner_mission_info`.
#[no_mangle]
pub unsafe extern "C" fn nart_planner_agent_kind(
    p: *const nart_planner,
    agent: usize,
    out: *mut u32,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner_ref(
            p,
            "nart_planner_agent_kind",
            arg(out.cast_const(), "out"),
            |s, ()| {
                let kind = match s.agent_kind(agent)? {
                    AgentKind::Uav => NART_AGENT_UAV,
                    AgentKind::StaticEntity => NART_AGENT_STATIC_ENTITY,
                    AgentKind::MobileEntity => NART_AGENT_MOBILE_ENTITY,
                };
                // SAFETY: `out` is non-NULL and aligned; the caller promises it is writable.
                Ok(write_out(out, kind))
            },
        )
    }
}

/// Builds a flying UAV's state from telemetry: its position `(x_m, y_m)`,
/// metres in the mission frame (origin at the grid corner, x along a row:
/// the cell is `(floor(x_m / cell_m), floor(y_m / cell_m))`), its heading in
/// degrees counter-clockwise from +x (0 = +x, 90 = +y; rounded to the
/// nearest of the 8 directions, see `nart_uav_state.heading`; NaN: it has
/// not moved, heading -1) and the energy it may still spend, units (checked
/// by `nart_replan`: in `[0, E0]`). Writes it to `*out`.
///
/// Returns `NART_NULL_POINTER`, `NART_BAD_ALIGNMENT`, `NART_INVALID_HANDLE`,
/// `NART_WRONG_STATE` (no mission), `NART_OUT_OF_RANGE` (a coordinate NaN,
/// infinite or off the grid; an infinite heading). Allocates nothing, does
/// not block; may run concurrently with other readers of the same planner.
///
/// # Safety
/// As `nart_planner_mission_info`.
#[no_mangle]
pub unsafe extern "C" fn nart_uav_state_from_position(
    p: *const nart_planner,
    x_m: f32,
    y_m: f32,
    heading_deg: f32,
    energy: f32,
    out: *mut nart_uav_state,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner_ref(
            p,
            "nart_uav_state_from_position",
            arg(out.cast_const(), "out"),
            |s, ()| {
                let st = s.state_from_position(x_m, y_m, heading_deg, energy)?;
                // SAFETY: `out` is non-NULL and aligned; the caller promises it is writable.
                Ok(write_out(out, state_out(&st)))
            },
        )
    }
}

/// As `nart_uav_state_from_position`, from the cell `(x, y)` (cell
/// coordinates: `NART_OUT_OF_RANGE` off the grid).
///
/// # Safety
/// As `nart_planner_mission_info`.
#[no_mangle]
pub unsafe extern "C" fn nart_uav_state_from_cell(
    p: *const nart_planner,
    x: i32,
    y: i32,
    heading_deg: f32,
    energy: f32,
    out: *mut nart_uav_state,
) -> nart_status {
    const F: &str = "nart_uav_state_from_cell";
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner_ref(p, F, arg(out.cast_const(), "out"), |s, ()| {
            let st = s.state_from_cell(x, y, heading_deg, energy)?;
            // SAFETY: `out` is non-NULL and aligned; the caller promises it is writable.
            Ok(write_out(out, state_out(&st)))
        })
    }
}

/// Fills the inputs of an all-meet rendezvous at step `s0` from the current
/// plan, as `nartplan replan --at s0` does: `states[u]` is UAV `u`'s state
/// at `s0` (`nart_uav_state_at`; all flying: set `flying = 0` for a lost
/// one afterwards), every agent's last exchange is `s0` (everyone meets),
/// and `visits[c]` counts the visits of cell `c` by every explorer over
/// steps `0..=s0` (the knowledge everyone shares after the meeting). Then
/// `*out` is a rendezvous pointing at these arrays (`knowledge_agent = -1`,
/// no POC update): pass it to `nart_replan` while the arrays live.
///
/// `n_states` must be the mission's UAV count, `n_last_exchange` its agent
/// count, `n_visits` its cell count (`nart_planner_mission_info`).
///
/// Returns `NART_NULL_POINTER`, `NART_BAD_ALIGNMENT`, `NART_INVALID_HANDLE`,
/// `NART_WRONG_STATE` (no plan), `NART_INVALID_ARGUMENT` (a count that is
/// not the mission's), `NART_OUT_OF_RANGE` (`s0` past a UAV's path). The
/// arrays and `*out` are written only on `NART_OK`. Allocates nothing, does
/// not block; may run concurrently with other readers of the same planner.
///
/// # Safety
/// `p` as for every planner function; each array is NULL or valid for
/// writing its count, not used by anything else during the call; `out` is
/// NULL or writable.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn nart_planner_rendezvous_all_meet(
    p: *const nart_planner,
    s0: u16,
    states: *mut nart_uav_state,
    n_states: usize,
    last_exchange: *mut nart_last_exchange,
    n_last_exchange: usize,
    visits: *mut u16,
    n_visits: usize,
    out: *mut nart_rendezvous,
) -> nart_status {
    const F: &str = "nart_planner_rendezvous_all_meet";
    let args = arg(out.cast_const(), "out").and_then(|()| {
        let bad = |param: &'static str, count| {
            move |b: BadArray| array_arg(b, NART_INVALID_ARGUMENT, param, count)
        };
        let agents = |count, n| (count, n, MAX_AGENTS, "entries", "NART_MAX_AGENTS");
        // SAFETY: (and the next two) the caller promises each array writable
        // for its count, used by nothing else during the call; no slice is
        // formed past a capacity bound.
        let st = unsafe { slice_out(states, n_states, MAX_AGENTS) }
            .map_err(bad("states", agents("n_states", n_states)))?;
        // SAFETY: as above.
        let lx = unsafe { slice_out(last_exchange, n_last_exchange, MAX_AGENTS) }.map_err(bad(
            "last_exchange",
            agents("n_last_exchange", n_last_exchange),
        ))?;
        // SAFETY: as above.
        let vs = unsafe { slice_out(visits, n_visits, MAX_CELLS) }.map_err(bad(
            "visits",
            ("n_visits", n_visits, MAX_CELLS, "entries", "NART_MAX_CELLS"),
        ))?;
        Ok((st, lx, vs))
    });
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner_ref(p, F, args, |s, (st, lx, vs)| {
            let mut got = [UavState {
                cell: 0,
                heading: None,
                energy: 0.0,
                flying: true,
            }; MAX_AGENTS];
            let mut last = [LastExchange { etd: 0, relay: 0 }; MAX_AGENTS];
            let (got, last) = (&mut got[..st.len()], &mut last[..lx.len()]);
            s.all_meet(s0, got, last, vs)?;
            for (o, g) in st.iter_mut().zip(got.iter()) {
                *o = state_out(g);
            }
            for (o, l) in lx.iter_mut().zip(last.iter()) {
                *o = nart_last_exchange {
                    etd: l.etd,
                    relay: l.relay,
                };
            }
            let rv = nart_rendezvous {
                s0,
                states: st.as_ptr(),
                n_states,
                last_exchange: lx.as_ptr(),
                n_last_exchange,
                knowledge_agent: -1,
                visits: vs.as_ptr(),
                n_visits,
                poc: core::ptr::null(),
                n_poc: 0,
            };
            // SAFETY: `out` is non-NULL and aligned; the caller promises it is writable.
            Ok(write_out(out, rv))
        })
    }
}
