//! UAV paths and plans (SPEC sections 3 and 4).

use crate::capacity::{MAX_AGENTS, MAX_STEPS};
use crate::error::{Error, Item, Result};
use crate::grid::Cell;
use heapless::Vec;

/// One UAV's path: cells from step 0, at most [`MAX_STEPS`].
pub type Path = Vec<Cell, MAX_STEPS>;

/// Makes `dst` equal to `src`, copying only the cells in use (`clone_from`
/// moves a whole `MAX_STEPS` buffer; the annealing chain copies a path per candidate).
#[inline]
pub fn copy_path(dst: &mut Path, src: &Path) {
    dst.clear();
    // Cannot fail: both have the capacity MAX_STEPS.
    let _ = dst.extend_from_slice(src);
}

/// A plan: one path per UAV, in the mission's UAV order. External entities
/// are not part of a plan: their positions follow from the mission.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Plan {
    /// UAV paths, UAV 0 first.
    pub paths: Vec<Path, MAX_AGENTS>,
}

impl Plan {
    /// An empty plan.
    #[inline(always)]
    pub const fn new() -> Plan {
        Plan { paths: Vec::new() }
    }

    /// A plan from slices of cells (one per UAV); fails when a capacity is exceeded.
    pub fn from_slices(paths: &[&[Cell]]) -> Result<Plan> {
        let mut p = Plan::new();
        for path in paths {
            p.push_path(path)?;
        }
        Ok(p)
    }

    /// Appends a UAV path.
    pub fn push_path(&mut self, cells: &[Cell]) -> Result<()> {
        let path = Path::from_slice(cells).map_err(|_| Error::CapacityExceeded {
            what: Item::PathSteps,
            limit: MAX_STEPS,
            requested: cells.len(),
        })?;
        self.paths.push(path).map_err(|_| Error::CapacityExceeded {
            what: Item::PlanPaths,
            limit: MAX_AGENTS,
            requested: self.paths.len() + 1,
        })
    }

    /// Makes `self` equal to `src`, copying only the cells in use (see [`copy_path`]).
    pub fn copy_from(&mut self, src: &Plan) {
        self.paths.truncate(src.paths.len());
        for (k, p) in src.paths.iter().enumerate() {
            match self.paths.get_mut(k) {
                Some(d) => copy_path(d, p),
                None => {
                    let mut d = Path::new();
                    copy_path(&mut d, p);
                    // Cannot fail: both have the capacity MAX_AGENTS.
                    let _ = self.paths.push(d);
                }
            }
        }
    }

    /// The longest path length, cells (`max_path_len`).
    pub fn max_len(&self) -> usize {
        self.paths.iter().map(|p| p.len()).max().unwrap_or(0)
    }
}
