//! The plan message. See the module docs of [`super`].

use super::*;

#[derive(Serialize, Deserialize, MaxSize, Clone, Debug, PartialEq)]
pub(super) struct PlanWire {
    /// Identity of the mission the plan is for ([`Mission::identity`]), little-endian.
    mission: [u8; 8],
    /// Grid width, cells (so the cells can be checked and drawn without the mission).
    width: u16,
    /// Grid height, cells.
    height: u16,
    /// UAV paths of cell indices.
    paths: Bounded<Bounded<u16, MAX_STEPS>, MAX_AGENTS>,
}

/// Encodes `plan`, a plan for mission `m` (its grid size and identity go
/// with it), into `out`; returns the message length (at most [`PLAN_MAX_BYTES`]).
pub fn encode_plan(plan: &Plan, m: &Mission, out: &mut [u8]) -> Result<usize, WireError> {
    let g = m.grid();
    encode_plan_parts(plan, m.identity(), g.width(), g.height(), out)
}

/// Encodes a plan message as it is (e.g. one decoded with [`decode_plan`]);
/// returns the message length (at most [`PLAN_MAX_BYTES`]).
pub fn encode_plan_message(msg: &PlanMessage, out: &mut [u8]) -> Result<usize, WireError> {
    encode_plan_parts(&msg.plan, msg.mission, msg.width, msg.height, out)
}

pub(super) fn encode_plan_parts(
    plan: &Plan,
    mission: u64,
    width: u16,
    height: u16,
    out: &mut [u8],
) -> Result<usize, WireError> {
    let wire = PlanWire {
        mission: mission.to_le_bytes(),
        width,
        height,
        paths: Bounded::from_iter(
            plan.paths
                .iter()
                .map(|p| Bounded::from_iter(p.iter().copied())),
        ),
    };
    seal(Kind::Plan, &wire, out)
}

/// A decoded plan with the mission identity and grid size it was made for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlanMessage {
    /// Identity of the mission the plan was made for ([`Mission::identity`]).
    pub mission: u64,
    /// Grid width, cells.
    pub width: u16,
    /// Grid height, cells.
    pub height: u16,
    /// The UAV paths (each non-empty, every cell on the grid).
    pub plan: Plan,
}

/// Decodes a plan message: capacities, a non-empty path per UAV and every cell
/// on the message's grid are checked; adjacency, validity and energy are the
/// mission's to check ([`decode_plan_for`]).
pub fn decode_plan(bytes: &[u8]) -> Result<PlanMessage, WireError> {
    let env = open_kind(bytes, &[Kind::Plan])?;
    let wire: PlanWire = take_all(env.payload)?;
    let (w, h) = (wire.width, wire.height);
    if w == 0 || h == 0 {
        return Err(Error::EmptyGrid.into());
    }
    let n = w as usize * h as usize;
    if n > MAX_CELLS {
        return Err(Error::CapacityExceeded {
            what: Item::Cells,
            limit: MAX_CELLS,
            requested: n,
        }
        .into());
    }
    let mut plan = Plan::new();
    for (u, path) in wire.paths.get(Item::PlanPaths)?.iter().enumerate() {
        let cells = path.get(Item::PathSteps)?;
        if cells.is_empty() {
            return Err(Error::EmptyPath { uav: u as u8 }.into());
        }
        if let Some(&c) = cells.iter().find(|&&c| c as usize >= n) {
            return Err(Error::CellOffGrid {
                x: (c % w) as i32,
                y: (c / w) as i32,
                width: w,
                height: h,
            }
            .into());
        }
        plan.push_path(cells)?;
    }
    Ok(PlanMessage {
        mission: u64::from_le_bytes(wire.mission),
        width: w,
        height: h,
        plan,
    })
}

/// Decodes a plan message for mission `m`: its grid must be the mission's
/// ([`WireError::GridMismatch`]), it must have been made for `m`
/// ([`WireError::WrongMission`]), and the plan must pass [`Mission::validate_plan`].
pub fn decode_plan_for(bytes: &[u8], m: &Mission) -> Result<Plan, WireError> {
    let msg = decode_plan(bytes)?;
    let g = m.grid();
    if (msg.width, msg.height) != (g.width(), g.height()) {
        return Err(WireError::GridMismatch {
            got: msg.width as usize * msg.height as usize,
            expected: g.len(),
        });
    }
    check_mission(m, msg.mission)?;
    m.validate_plan(&msg.plan)?;
    Ok(msg.plan)
}
