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
use nartplan_core::plan::replan as core_replan;
use nartplan_core::AgentKind;

/// Use case of a mission loaded from a message: the message does not carry it.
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
    /// The use case (`NART_USE_CASE_*`) it was built with, or
    /// `NART_USE_CASE_UNKNOWN` for a mission loaded from a message.
    pub use_case: nart_use_case,
    /// Agents (UAVs and external entities): the entries of a rendezvous's
    /// `last_exchange`.
    pub n_agents: u32,
    /// UAVs: the entries of a rendezvous's `states`.
    pub n_uavs: u32,
    /// Cells (`width * height`): the entries of `visits` and `poc`.
    pub n_cells: u32,
}

/// Direction index of a heading in degrees counter-clockwise from +x: the
/// nearest multiple of 45 degrees (a half-way heading goes to the next
/// index counter-clockwise), taken modulo 360; `None` if not finite.
pub(crate) fn heading_index(deg: f32) -> Option<u8> {
    if !deg.is_finite() {
        return None;
    }
    let mut r = deg % 360.0;
    if r < 0.0 {
        r += 360.0;
    }
    // `r` in [0, 360]: (r / 45 + 0.5) truncated is the nearest index, 8 = 0.
    Some(((r / 45.0 + 0.5) as u32 % 8) as u8)
}

impl Planner {
    fn need_mission(&self, function: &str) -> Result<(), nart_status> {
        if self.has_mission() {
            return Ok(());
        }
        Err(self.fail_with(
            NART_WRONG_STATE,
            format_args!("{function} needs a mission: build or load one first"),
        ))
    }

    fn mission_info(&self) -> Result<nart_mission_info, nart_status> {
        self.need_mission("nart_planner_mission_info")?;
        let m = &self.mission;
        let g = m.grid();
        Ok(nart_mission_info {
            width: u32::from(g.width()),
            height: u32::from(g.height()),
            cell_m: g.cell_m(),
            altitude_step_m: m.altitude_step_m(),
            energy_budget: m.energy().budget,
            use_case: if self.loaded {
                NART_USE_CASE_UNKNOWN
            } else {
                self.cfg.cooperation.use_case
            },
            n_agents: m.agents().len() as u32,
            n_uavs: m.n_uavs() as u32,
            n_cells: g.len() as u32,
        })
    }

    fn agent_kind(&self, agent: usize) -> Result<u32, nart_status> {
        self.need_mission("nart_planner_agent_kind")?;
        let agents = self.mission.agents();
        match agents.get(agent) {
            Some(a) => Ok(match a.kind {
                AgentKind::Uav => NART_AGENT_UAV,
                AgentKind::StaticEntity => NART_AGENT_STATIC_ENTITY,
                AgentKind::MobileEntity => NART_AGENT_MOBILE_ENTITY,
            }),
            None => {
                let e = Error::NoSuchAgent {
                    agent,
                    agents: agents.len(),
                };
                Err(self.fail_core(Input::Mission, &e))
            }
        }
    }

    /// A state at cell `(x, y)` (checked on the grid) with heading `deg`.
    fn state_from_cell(
        &self,
        function: &str,
        x: i32,
        y: i32,
        deg: f32,
        energy: f32,
    ) -> Result<nart_uav_state, nart_status> {
        self.need_mission(function)?;
        let g = self.mission.grid();
        let cell = g
            .cell(x, y)
            .map_err(|e| self.fail_core(Input::Mission, &e))?;
        let heading = if deg.is_nan() {
            -1
        } else {
            match heading_index(deg) {
                Some(h) => h as i8,
                None => {
                    return Err(self.fail_with(
                        NART_OUT_OF_RANGE,
                        format_args!(
                            "{function}: heading_deg = {deg} is infinite (NaN: no heading)"
                        ),
                    ))
                }
            }
        };
        Ok(nart_uav_state {
            cell,
            heading,
            flying: 1,
            energy,
        })
    }

    fn state_from_position(
        &self,
        x_m: f32,
        y_m: f32,
        deg: f32,
        energy: f32,
    ) -> Result<nart_uav_state, nart_status> {
        const F: &str = "nart_uav_state_from_position";
        self.need_mission(F)?;
        if !(x_m.is_finite() && y_m.is_finite()) {
            return Err(self.fail_with(
                NART_OUT_OF_RANGE,
                format_args!("{F}: x_m = {x_m}, y_m = {y_m} must be finite"),
            ));
        }
        let c = self.mission.grid().cell_m();
        // The cell holding the point: floor(x_m / cell_m); a negative
        // coordinate is off the grid (-1), whatever its size.
        let index = |v: f32| -> i32 {
            let q = v / c;
            if q < 0.0 {
                -1
            } else if q >= i32::MAX as f32 {
                i32::MAX
            } else {
                q as i32
            }
        };
        self.state_from_cell(F, index(x_m), index(y_m), deg, energy)
    }

    /// The inputs of an all-meet rendezvous at `s0`, into the caller's arrays.
    fn all_meet(
        &self,
        s0: u16,
        states: &mut [nart_uav_state],
        last: &mut [nart_last_exchange],
        visits: &mut [u16],
    ) -> Result<(), nart_status> {
        self.require_plan_ref("nart_planner_rendezvous_all_meet")?;
        let m = &self.mission;
        // Every state first: nothing is written unless all of them exist.
        let mut got = [nart_uav_state::default(); MAX_AGENTS];
        for (u, out) in got.iter_mut().enumerate().take(states.len()) {
            let st = core_replan::state_at(m, &self.best, u, s0)
                .map_err(|e| self.fail_core(Input::Step, &e))?;
            *out = nart_uav_state {
                cell: st.cell,
                heading: st.heading.map_or(-1, |h| h as i8),
                flying: u8::from(st.flying),
                energy: st.energy,
            };
        }
        states.copy_from_slice(&got[..states.len()]);
        for l in last.iter_mut() {
            *l = nart_last_exchange { etd: s0, relay: s0 };
        }
        // Everyone meets at s0: each knows every explorer's visits of steps 0..=s0.
        visits.fill(0);
        for (i, a) in m.agents().iter().enumerate() {
            if !a.explorer {
                continue;
            }
            for s in 0..=s0 as usize {
                let cell = match a.kind {
                    AgentKind::Uav => self
                        .best
                        .paths
                        .get(a.uav as usize)
                        .and_then(|p| p.get(s))
                        .copied(),
                    _ => m.entity_cell(i, s),
                };
                if let Some(c) = cell.and_then(|c| visits.get_mut(c as usize)) {
                    *c = c.saturating_add(1);
                }
            }
        }
        Ok(())
    }

    /// As `require_plan`, for read-only calls (the last error is cleared already).
    fn require_plan_ref(&self, function: &str) -> Result<(), nart_status> {
        if self.stage == Stage::Planned {
            return Ok(());
        }
        Err(self.fail_with(
            NART_WRONG_STATE,
            format_args!("{function} needs a plan: call nart_plan or nart_set_plan first"),
        ))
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
        with_planner_ref(p, F, arg(out.cast_const(), "out"), |pl, ()| {
            match pl.mission_info() {
                // SAFETY: `out` is non-NULL and aligned; the caller promises it is writable.
                Ok(v) => write_out(out, v),
                Err(s) => s,
            }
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
            |pl, ()| match pl.agent_kind(agent) {
                // SAFETY: `out` is non-NULL and aligned; the caller promises it is writable.
                Ok(v) => write_out(out, v),
                Err(s) => s,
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
            |pl, ()| match pl.state_from_position(x_m, y_m, heading_deg, energy) {
                // SAFETY: `out` is non-NULL and aligned; the caller promises it is writable.
                Ok(v) => write_out(out, v),
                Err(s) => s,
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
        with_planner_ref(p, F, arg(out.cast_const(), "out"), |pl, ()| {
            match pl.state_from_cell(F, x, y, heading_deg, energy) {
                // SAFETY: `out` is non-NULL and aligned; the caller promises it is writable.
                Ok(v) => write_out(out, v),
                Err(s) => s,
            }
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
    let args = arg(out.cast_const(), "out");
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner_ref(p, F, args, |pl, ()| {
            if let Err(s) = pl.require_plan_ref(F) {
                return s;
            }
            let m = &pl.mission;
            let counts = [
                ("n_states", n_states, m.n_uavs()),
                ("n_last_exchange", n_last_exchange, m.agents().len()),
                ("n_visits", n_visits, m.grid().len()),
            ];
            for (name, got, want) in counts {
                if got != want {
                    return pl.fail_with(
                        NART_INVALID_ARGUMENT,
                        format_args!("{F}: {name} = {got}, the mission needs {want}"),
                    );
                }
            }
            let bad = |param: &'static str| {
                move |b: BadArray| BadArg {
                    status: b.status(NART_INVALID_ARGUMENT),
                    param,
                }
            };
            // SAFETY (each): the caller promises each array writable for its
            // count; the counts are the mission's, within the capacities.
            let arrays = (|| {
                Ok((
                    slice_out(states, n_states, MAX_AGENTS).map_err(bad("states"))?,
                    slice_out(last_exchange, n_last_exchange, MAX_AGENTS)
                        .map_err(bad("last_exchange"))?,
                    slice_out(visits, n_visits, MAX_CELLS).map_err(bad("visits"))?,
                ))
            })();
            let (st, lx, vs) = match arrays {
                Ok(v) => v,
                Err(b) => return pl.fail_arg(F, b),
            };
            if let Err(s) = pl.all_meet(s0, st, lx, vs) {
                return s;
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
            write_out(out, rv)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::heading_index;

    #[test]
    fn headings_round_to_the_nearest_direction() {
        // 0 = +x, counter-clockwise in steps of 45 degrees.
        let cases = [
            (0.0, 0),
            (45.0, 1),
            (90.0, 2),
            (135.0, 3),
            (180.0, 4),
            (225.0, 5),
            (270.0, 6),
            (315.0, 7),
            (360.0, 0),
            (-90.0, 6),
            (22.4, 0),
            (22.5, 1),
            (337.6, 0),
            (719.0, 0),
        ];
        for (deg, want) in cases {
            assert_eq!(heading_index(deg), Some(want), "{deg} degrees");
        }
        assert_eq!(heading_index(f32::INFINITY), None);
        assert_eq!(heading_index(f32::NAN), None);
    }
}
