//! The plan-delta message: changed UAV paths, each from a step on. See the
//! module docs of [`super`] and [`crate::revision`].

use super::*;
use crate::path::Path;
use crate::revision::PathDelta;

#[derive(Serialize, Deserialize, MaxSize, Clone, Debug, PartialEq)]
pub(super) struct DeltaEntryWire {
    uav: u8,
    revision: u32,
    base: u32,
    from: u16,
    cells: Bounded<u16, MAX_STEPS>,
}

#[derive(Serialize, Deserialize, MaxSize, Clone, Debug, PartialEq)]
pub(super) struct PlanDeltaWire {
    /// Identity of the mission ([`Mission::identity`]), little-endian.
    mission: [u8; 8],
    /// Grid width, cells.
    width: u16,
    /// Grid height, cells.
    height: u16,
    /// UAVs in the team (the plan's paths).
    n_uavs: u8,
    entries: Bounded<DeltaEntryWire, MAX_AGENTS>,
}

/// A plan delta: the mission it belongs to, its grid and team size, and the
/// changed paths ([`PathDelta`], by increasing UAV index, each UAV once).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlanDeltaMessage {
    /// Identity of the mission ([`Mission::identity`]).
    pub mission: u64,
    /// Grid width, cells.
    pub width: u16,
    /// Grid height, cells.
    pub height: u16,
    /// UAVs in the team.
    pub n_uavs: u8,
    /// The changed paths.
    pub entries: heapless::Vec<PathDelta, MAX_AGENTS>,
}

impl Default for PlanDeltaMessage {
    fn default() -> Self {
        PlanDeltaMessage::new()
    }
}

impl PlanDeltaMessage {
    /// An empty delta (no mission, no entry), for statics.
    #[inline(always)]
    pub const fn new() -> PlanDeltaMessage {
        PlanDeltaMessage {
            mission: 0,
            width: 0,
            height: 0,
            n_uavs: 0,
            entries: heapless::Vec::new(),
        }
    }

    /// Checks what a decoder checks (module docs of [`super`]).
    pub fn check(&self) -> Result<(), WireError> {
        check_delta(
            self.width,
            self.height,
            self.n_uavs,
            self.entries
                .iter()
                .map(|e| (e.uav, e.revision, e.base, e.from, e.cells.as_slice())),
        )
    }
}

fn check_delta<'a>(
    width: u16,
    height: u16,
    n_uavs: u8,
    entries: impl Iterator<Item = (u8, u32, u32, u16, &'a [u16])>,
) -> Result<(), WireError> {
    if width == 0 || height == 0 {
        return Err(Error::EmptyGrid.into());
    }
    let n = width as usize * height as usize;
    if n > MAX_CELLS {
        return Err(Error::CapacityExceeded {
            what: Item::Cells,
            limit: MAX_CELLS,
            requested: n,
        }
        .into());
    }
    if n_uavs as usize > MAX_AGENTS {
        return Err(Error::CapacityExceeded {
            what: Item::PlanPaths,
            limit: MAX_AGENTS,
            requested: n_uavs as usize,
        }
        .into());
    }
    let mut next = 0usize;
    for (uav, revision, base, from, cells) in entries {
        if uav >= n_uavs {
            return Err(WireError::UavOutOfRange { uav, n_uavs });
        }
        if (uav as usize) < next {
            return Err(WireError::DeltaOrder { uav });
        }
        next = uav as usize + 1;
        if revision <= base {
            return Err(WireError::RevisionNotNewer {
                uav,
                revision,
                base,
            });
        }
        if from == 0 && cells.is_empty() {
            return Err(Error::EmptyPath { uav }.into());
        }
        let len = from as usize + cells.len();
        if len > MAX_STEPS {
            return Err(Error::CapacityExceeded {
                what: Item::PathSteps,
                limit: MAX_STEPS,
                requested: len,
            }
            .into());
        }
        if let Some(&c) = cells.iter().find(|&&c| c as usize >= n) {
            return Err(Error::CellOffGrid {
                x: (c % width) as i32,
                y: (c / width) as i32,
                width,
                height,
            }
            .into());
        }
    }
    Ok(())
}

/// Encodes a plan delta into `out` after the checks a decoder makes; returns
/// the message length (at most [`PLAN_DELTA_MAX_BYTES`]).
pub fn encode_plan_delta(msg: &PlanDeltaMessage, out: &mut [u8]) -> Result<usize, WireError> {
    msg.check()?;
    let wire = PlanDeltaWire {
        mission: msg.mission.to_le_bytes(),
        width: msg.width,
        height: msg.height,
        n_uavs: msg.n_uavs,
        entries: Bounded::from_iter(msg.entries.iter().map(|e| DeltaEntryWire {
            uav: e.uav,
            revision: e.revision,
            base: e.base,
            from: e.from,
            cells: Bounded::from_iter(e.cells.iter().copied()),
        })),
    };
    seal(Kind::PlanDelta, &wire, out)
}

/// Decodes a plan-delta message into `out` (left as it was on error): the
/// envelope, capacities, UAV indices and order, revisions above their bases,
/// whole paths not empty, paths within [`MAX_STEPS`] and every cell on the
/// message's grid. About 17 KiB of stack at the default capacities.
pub fn decode_plan_delta(bytes: &[u8], out: &mut PlanDeltaMessage) -> Result<(), WireError> {
    decode_plan_delta_with(bytes, out, |_| Ok(()))
}

/// Decodes a plan delta for mission `m`: its grid must be the mission's
/// ([`WireError::GridMismatch`]), its team the mission's UAVs
/// ([`WireError::UavOutOfRange`] names the count), and it must have been made
/// for `m` ([`WireError::WrongMission`]). Whether the paths it gives are valid
/// for `m` depends on the base path each entry applies to: a receiver checks
/// the plan it rebuilds ([`Mission::validate_plan`]).
pub fn decode_plan_delta_for(
    bytes: &[u8],
    m: &Mission,
    out: &mut PlanDeltaMessage,
) -> Result<(), WireError> {
    decode_plan_delta_with(bytes, out, |w| {
        let g = m.grid();
        if (w.width, w.height) != (g.width(), g.height()) {
            return Err(WireError::GridMismatch {
                got: w.width as usize * w.height as usize,
                expected: g.len(),
            });
        }
        if w.n_uavs as usize != m.n_uavs() {
            return Err(WireError::UavOutOfRange {
                uav: w.n_uavs,
                n_uavs: m.n_uavs() as u8,
            });
        }
        check_mission(m, u64::from_le_bytes(w.mission))
    })
}

fn decode_plan_delta_with(
    bytes: &[u8],
    out: &mut PlanDeltaMessage,
    check: impl Fn(&PlanDeltaWire) -> Result<(), WireError>,
) -> Result<(), WireError> {
    let env = open_kind(bytes, &[Kind::PlanDelta])?;
    let w: PlanDeltaWire = take_all(env.payload)?;
    let entries = w.entries.get(Item::PlanPaths)?;
    for e in entries {
        e.cells.get(Item::PathSteps)?;
    }
    check_delta(
        w.width,
        w.height,
        w.n_uavs,
        entries.iter().map(|e| {
            (
                e.uav,
                e.revision,
                e.base,
                e.from,
                e.cells.get(Item::PathSteps).unwrap_or(&[]),
            )
        }),
    )?;
    check(&w)?;
    out.mission = u64::from_le_bytes(w.mission);
    out.width = w.width;
    out.height = w.height;
    out.n_uavs = w.n_uavs;
    out.entries.clear();
    for e in entries {
        let mut cells = Path::new();
        // Fits: checked above (at most MAX_STEPS cells).
        let _ = cells.extend_from_slice(e.cells.get(Item::PathSteps).unwrap_or(&[]));
        let _ = out.entries.push(PathDelta {
            uav: e.uav,
            revision: e.revision,
            base: e.base,
            from: e.from,
            cells,
        });
    }
    Ok(())
}
