//! Move energy and path energy (SPEC section 4).

use crate::error::{check_range, Bounds, Param, Result};
use crate::grid::{Cell, Grid};

/// Energy model of a UAV: `per_metre * distance_m + per_degree * turn_deg` per move.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnergyModel {
    /// Energy budget `E0` per UAV, energy units.
    pub budget: f32,
    /// Energy per metre flown, units/m.
    pub per_metre: f32,
    /// Energy per degree of heading change, units/degree.
    pub per_degree: f32,
}

impl Default for EnergyModel {
    fn default() -> Self {
        EnergyModel::PAPER
    }
}

impl EnergyModel {
    /// The paper's small multirotor at 10 m/s: budget 2000, 0.1164 per metre, 0.0173 per degree.
    pub const PAPER: EnergyModel = EnergyModel {
        budget: 2000.0,
        per_metre: 0.1164,
        per_degree: 0.0173,
    };

    /// Checks every field is finite and non-negative (budget positive).
    pub fn validate(&self) -> Result<()> {
        check_range(Param::EnergyBudget, self.budget, 0.0, 1.0e12, Bounds::Open)?;
        check_range(
            Param::EnergyPerMetre,
            self.per_metre,
            0.0,
            1.0e9,
            Bounds::Closed,
        )?;
        check_range(
            Param::EnergyPerDegree,
            self.per_degree,
            0.0,
            1.0e9,
            Bounds::Closed,
        )?;
        Ok(())
    }
}

/// Energy of every move kind on one grid: `cost[prev][dir]`, `prev` = 8 for the first move.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MoveCosts {
    cost: [[f32; 8]; 9],
    straight: f32,
    /// The largest entry of `cost`.
    max: f32,
}

impl MoveCosts {
    /// All zero; for statics.
    pub const ZERO: MoveCosts = MoveCosts {
        cost: [[0.0; 8]; 9],
        straight: 0.0,
        max: 0.0,
    };

    /// The table for `model` on cells of `cell_m` metres.
    pub fn new(model: &EnergyModel, cell_m: f32) -> MoveCosts {
        let diag = libm::sqrtf(2.0) * cell_m;
        let mut cost = [[0.0; 8]; 9];
        for (prev, row) in cost.iter_mut().enumerate() {
            for (dir, c) in row.iter_mut().enumerate() {
                let dist = if dir % 2 == 1 { diag } else { cell_m };
                let turn_deg = if prev == 8 {
                    0.0
                } else {
                    let d = (prev as i32 - dir as i32).unsigned_abs();
                    (d.min(8 - d) * 45) as f32
                };
                *c = model.per_metre * dist + model.per_degree * turn_deg;
            }
        }
        let max = cost.iter().flatten().fold(0.0f32, |a, &c| a.max(c));
        MoveCosts {
            cost,
            straight: model.per_metre * cell_m,
            max,
        }
    }

    /// Energy of a move in direction `dir` after a move in direction `prev` (`None`: first move).
    #[inline]
    pub fn cost(&self, prev: Option<u8>, dir: u8) -> f32 {
        self.cost[prev.map_or(8, |p| (p & 7) as usize)][(dir & 7) as usize]
    }

    /// The energies of [`MoveCosts::cost`] as a table (units): row `prev & 7`
    /// after a move in direction `prev`, row 8 for a first move, column `dir &
    /// 7` for a move in direction `dir` (a loop over moves indexes it with
    /// directions it has masked once).
    #[inline]
    pub(crate) fn table(&self) -> &[[f32; 8]; 9] {
        &self.cost
    }

    /// The largest energy of any move (units; costs are never negative): a
    /// sum `e` of moves with `e + max_cost() <= budget` stays within
    /// `budget` after any move (an f32 sum is monotonic in its terms).
    #[inline]
    pub fn max_cost(&self) -> f32 {
        self.max
    }

    /// The smallest energy of any move (units): a straight move without a
    /// turn ([`MoveCosts::straight`]; a diagonal is longer, a turn costs
    /// more, both per unit never negative), so a sum `e` of moves with `e +
    /// min_cost() > budget` exceeds `budget` after any move.
    #[inline]
    pub fn min_cost(&self) -> f32 {
        self.straight
    }

    /// Energy of one straight move without a turn.
    pub fn straight(&self) -> f32 {
        self.straight
    }

    /// Energy of a path, summed move by move from step 0; `None` if two
    /// consecutive cells are not 8-neighbours (the index of the bad step is then found by [`first_bad_step`]).
    pub fn path_energy(&self, grid: &Grid, path: &[Cell]) -> Option<f32> {
        self.path_energy_from(grid, path, None)
    }

    /// [`MoveCosts::path_energy`] for a UAV whose last move before step 0 was in
    /// direction `heading` (`None`: no turn for the first move), as in a remainder mission.
    pub fn path_energy_from(&self, grid: &Grid, path: &[Cell], heading: Option<u8>) -> Option<f32> {
        let mut e = 0.0f32;
        let mut prev = heading;
        for w in path.windows(2) {
            let dir = grid.move_direction(w[0], w[1])?;
            e += self.cost(prev, dir);
            prev = Some(dir);
        }
        Some(e)
    }
}

/// How far a path's f32 energy may exceed its budget and still be within it,
/// units: `2 (moves + 1) ulp(budget)`.
///
/// Summing the same move costs in another grouping (a replanned path: the
/// flown part to the rendezvous, then the new rest, checked against the
/// remaining energy) changes the f32 total by at most `moves + 1` units in
/// the last place of the partial sums (each addition rounds by half an ulp,
/// for the whole path and for each part; the remaining energy `E0 - past` by
/// another half); the factor 2 covers partial sums that end in the next
/// binade above `budget`. About 0.06 units for `E0 = 2000` and 256 moves: a
/// 400th of a 200 m move.
pub fn summation_tolerance(budget: f32, moves: usize) -> f32 {
    if !(budget.is_finite() && budget > 0.0) {
        return 0.0;
    }
    let next = f32::from_bits(budget.to_bits() + 1);
    if !next.is_finite() {
        return 0.0;
    }
    2.0 * (moves as f32 + 1.0) * (next - budget)
}

/// The first step `s >= 1` whose cell is not an 8-neighbour of the cell at `s - 1`.
pub fn first_bad_step(grid: &Grid, path: &[Cell]) -> Option<usize> {
    path.windows(2)
        .position(|w| !grid.adjacent(w[0], w[1]))
        .map(|i| i + 1)
}

/// Nominal mission length `L_nom = floor(E0 / straight-move energy)`, in moves (SPEC section 9).
pub fn nominal_moves(model: &EnergyModel, costs: &MoveCosts) -> u32 {
    if costs.straight() <= 0.0 {
        return u32::MAX;
    }
    let l = libm::floorf(model.budget / costs.straight());
    if l >= u32::MAX as f32 {
        u32::MAX
    } else {
        l as u32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_cost_is_the_smallest_move_energy() {
        let models = [
            EnergyModel::PAPER,
            EnergyModel {
                budget: 10.0,
                per_metre: 0.0,
                per_degree: 0.5,
            },
            EnergyModel {
                budget: 10.0,
                per_metre: 3.0,
                per_degree: 0.0,
            },
        ];
        for model in models {
            for cell_m in [1.0, 37.5, 200.0] {
                let c = MoveCosts::new(&model, cell_m);
                let min = c
                    .table()
                    .iter()
                    .flatten()
                    .fold(f32::INFINITY, |a, &x| a.min(x));
                assert_eq!(c.min_cost(), min, "{model:?} {cell_m}");
            }
        }
    }
}
