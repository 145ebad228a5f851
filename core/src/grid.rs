//! Cells, neighbours and geometry (SPEC sections 2 and 4).

use crate::capacity::MAX_CELLS;
use crate::error::{check_range, Bounds, Error, Param, Result};

/// Smallest side of a cell, metres: 1 cm, below any sensor footprint a
/// search plans for (and `1e-45` would put every agent in range of every other).
pub const CELL_M_MIN: f32 = 0.01;
/// Largest side of a cell, metres: 100 km, so the largest grid (32 cells a
/// side) spans 3200 km, beyond any UAV's range, and cell distances stay far
/// inside f32 (squared: at most about 1e13 m^2).
pub const CELL_M_MAX: f32 = 1.0e5;

/// A cell index `c = y * width + x`.
pub type Cell = u16;

/// The 8 move directions, counter-clockwise from east; heading = 45 degrees * index.
pub const DIRECTIONS: [(i8, i8); 8] = [
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
];

/// Direction index (into [`DIRECTIONS`]) of a move by `(dx, dy)`, each in -1..=1,
/// or `None` for no move or a longer one.
pub const fn direction_of(dx: i32, dy: i32) -> Option<u8> {
    match (dx, dy) {
        (1, 0) => Some(0),
        (1, 1) => Some(1),
        (0, 1) => Some(2),
        (-1, 1) => Some(3),
        (-1, 0) => Some(4),
        (-1, -1) => Some(5),
        (0, -1) => Some(6),
        (1, -1) => Some(7),
        _ => None,
    }
}

/// A rectangular grid of square cells with a valid mask.
///
/// The centre of cell `(x, y)` lies at `((x + 0.5) * cell_m, (y + 0.5) * cell_m)`
/// metres from the grid corner (SPEC section 2).
#[derive(Clone)]
pub struct Grid {
    width: u16,
    height: u16,
    cell_m: f32,
    valid: [bool; MAX_CELLS],
    n_valid: u16,
    /// `x` of each cell (saves a division in the hot loops).
    cx: [u16; MAX_CELLS],
    /// `y` of each cell.
    cy: [u16; MAX_CELLS],
    /// Bit `d` of cell `c`: the neighbour of `c` in direction `d` is on the
    /// grid and valid ([`Grid::neighbour`] without bounds arithmetic).
    nb_mask: [u8; MAX_CELLS],
    /// Index offset of the neighbour in each direction: `dy * width + dx`.
    nb_off: [i16; 8],
}

/// Direction index of a move by `(dx + 1) + 3 * (dy + 1)`, [`NO_DIR`] for no move.
const DIR_OF: [u8; 9] = [5, 6, 7, 4, NO_DIR, 0, 3, 2, 1];
const NO_DIR: u8 = 8;

/// The cells of a `width x height` grid, at most [`MAX_CELLS`]
/// ([`Error::CapacityExceeded`] on [`crate::Item::Cells`] otherwise).
pub fn cell_count(width: u16, height: u16) -> Result<usize> {
    let n = width as usize * height as usize;
    if n > MAX_CELLS {
        return Err(Error::CapacityExceeded {
            what: crate::Item::Cells,
            limit: MAX_CELLS,
            requested: n,
        });
    }
    Ok(n)
}

/// The length a per-cell table of a `width x height` grid must have
/// ([`cell_count`]): `got` values, one per cell, or
/// [`Error::CellCountMismatch`].
pub fn table_len(width: u16, height: u16, got: usize) -> Result<usize> {
    let expected = cell_count(width, height)?;
    if got != expected {
        return Err(Error::CellCountMismatch { expected, got });
    }
    Ok(expected)
}

/// The index (`y * width + x`) of cell `(x, y)` of a `width x height`
/// grid, or [`Error::CellOffGrid`] naming it when it is off the grid.
pub fn cell_at(width: u16, height: u16, x: i32, y: i32) -> Result<Cell> {
    if x < 0 || y < 0 || x >= width as i32 || y >= height as i32 {
        return Err(Error::CellOffGrid {
            x,
            y,
            width,
            height,
        });
    }
    Ok((y as u32 * width as u32 + x as u32) as Cell)
}

impl Grid {
    /// An empty 0 x 0 grid, for statics; replace it with [`Grid::new`].
    pub const EMPTY: Grid = Grid {
        width: 0,
        height: 0,
        cell_m: 1.0,
        valid: [false; MAX_CELLS],
        n_valid: 0,
        cx: [0; MAX_CELLS],
        cy: [0; MAX_CELLS],
        nb_mask: [0; MAX_CELLS],
        nb_off: [0; 8],
    };

    /// A `width x height` grid of `cell_m`-metre cells; `valid`, if given, holds
    /// `width * height` flags indexed by cell (`y * width + x`); otherwise every cell is valid.
    pub fn new(width: u16, height: u16, cell_m: f32, valid: Option<&[bool]>) -> Result<Grid> {
        if width == 0 || height == 0 {
            return Err(Error::EmptyGrid);
        }
        let n = cell_count(width, height)?;
        check_range(
            Param::CellSize,
            cell_m,
            CELL_M_MIN,
            CELL_M_MAX,
            Bounds::Closed,
        )?;
        let mut g = Grid {
            width,
            height,
            cell_m,
            valid: [false; MAX_CELLS],
            n_valid: 0,
            cx: [0; MAX_CELLS],
            cy: [0; MAX_CELLS],
            nb_mask: [0; MAX_CELLS],
            nb_off: [0; 8],
        };
        for c in 0..n {
            g.cx[c] = (c % width as usize) as u16;
            g.cy[c] = (c / width as usize) as u16;
        }
        match valid {
            Some(v) => {
                table_len(width, height, v.len())?;
                g.valid[..n].copy_from_slice(v);
            }
            None => g.valid[..n].iter_mut().for_each(|v| *v = true),
        }
        g.n_valid = g.valid[..n].iter().filter(|v| **v).count() as u16;
        if g.n_valid == 0 {
            return Err(Error::NoValidCells);
        }
        for (d, &(dx, dy)) in DIRECTIONS.iter().enumerate() {
            g.nb_off[d] = dy as i16 * width as i16 + dx as i16;
        }
        for c in 0..n {
            let mut mask = 0u8;
            for d in 0..8u8 {
                if g.neighbour_checked(c as Cell, d).is_some() {
                    mask |= 1 << d;
                }
            }
            g.nb_mask[c] = mask;
        }
        Ok(g)
    }

    /// Width, cells.
    pub fn width(&self) -> u16 {
        self.width
    }
    /// Height, cells.
    pub fn height(&self) -> u16 {
        self.height
    }
    /// Side of a cell, metres.
    pub fn cell_m(&self) -> f32 {
        self.cell_m
    }
    /// Number of cells (`width * height`), valid or not.
    pub fn len(&self) -> usize {
        self.width as usize * self.height as usize
    }
    /// Whether the grid has no cells (only [`Grid::EMPTY`]).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Number of valid cells `|VC|`.
    pub fn n_valid(&self) -> usize {
        self.n_valid as usize
    }

    /// The cell at `(x, y)`, or an error naming it when it is off the grid.
    pub fn cell(&self, x: i32, y: i32) -> Result<Cell> {
        cell_at(self.width, self.height, x, y)
    }

    /// The valid cell at `(x, y)`, or an error naming it.
    pub fn valid_cell(&self, x: i32, y: i32) -> Result<Cell> {
        let c = self.cell(x, y)?;
        if !self.is_valid(c) {
            return Err(Error::CellNotValid {
                x: x as u16,
                y: y as u16,
            });
        }
        Ok(c)
    }

    /// `(x, y)` of a cell.
    #[inline]
    pub fn xy(&self, c: Cell) -> (u16, u16) {
        // Modulo MAX_CELLS, a power of two (one `and` instead of a clamp):
        // every cell of the grid is below it.
        const _: () = assert!(MAX_CELLS.is_power_of_two());
        let i = c as usize & (MAX_CELLS - 1);
        (self.cx[i], self.cy[i])
    }

    /// Whether `c` is on the grid and valid.
    #[inline]
    pub fn is_valid(&self, c: Cell) -> bool {
        (c as usize) < self.len() && self.valid[(c as usize).min(MAX_CELLS - 1)]
    }

    /// The valid mask, one flag per cell.
    pub fn valid_mask(&self) -> &[bool] {
        &self.valid[..self.len()]
    }

    /// Centre of a cell, metres from the grid corner.
    pub fn centre(&self, c: Cell) -> (f32, f32) {
        let (x, y) = self.xy(c);
        (
            (x as f32 + 0.5) * self.cell_m,
            (y as f32 + 0.5) * self.cell_m,
        )
    }

    /// The neighbour of `c` in direction `dir` (index into [`DIRECTIONS`]) if it is on the grid and valid.
    #[inline]
    pub fn neighbour(&self, c: Cell, dir: u8) -> Option<Cell> {
        let mask = self.neighbour_mask(c);
        let d = dir & 7;
        if mask & (1 << d) == 0 {
            return None;
        }
        Some(self.neighbour_in_mask(c, d))
    }

    /// Bit `d` set: the neighbour of `c` in direction `d` is on the grid and
    /// valid ([`Grid::neighbour`] is `Some`); 0 for a cell off the grid.
    #[inline]
    pub fn neighbour_mask(&self, c: Cell) -> u8 {
        match self.nb_mask.get(c as usize) {
            Some(&m) => m,
            None => 0,
        }
    }

    /// The cell one step from `c` in direction `dir`, for a direction whose
    /// bit is set in [`Grid::neighbour_mask`] (then it equals
    /// [`Grid::neighbour`]; for another direction a meaningless cell index).
    #[inline]
    pub(crate) fn neighbour_in_mask(&self, c: Cell, dir: u8) -> Cell {
        (c as i32).wrapping_add(self.nb_off[(dir & 7) as usize] as i32) as Cell
    }

    /// [`Grid::neighbour`] from the coordinates (builds the masks).
    fn neighbour_checked(&self, c: Cell, dir: u8) -> Option<Cell> {
        let (x, y) = self.xy(c);
        let (dx, dy) = DIRECTIONS[(dir & 7) as usize];
        let nx = x as i32 + dx as i32;
        let ny = y as i32 + dy as i32;
        if nx < 0 || ny < 0 || nx >= self.width as i32 || ny >= self.height as i32 {
            return None;
        }
        let n = (ny as u32 * self.width as u32 + nx as u32) as Cell;
        if self.valid[(n as usize).min(MAX_CELLS - 1)] {
            Some(n)
        } else {
            None
        }
    }

    /// The valid neighbours of `c`, in direction order.
    pub fn neighbours(&self, c: Cell) -> impl Iterator<Item = Cell> + '_ {
        (0..8u8).filter_map(move |d| self.neighbour(c, d))
    }

    /// Direction of the move `a -> b` if the cells are 8-neighbours (not equal).
    #[inline]
    pub fn move_direction(&self, a: Cell, b: Cell) -> Option<u8> {
        let (ax, ay) = self.xy(a);
        let (bx, by) = self.xy(b);
        // (dx + 1, dy + 1) in 0..3 each, found with one unsigned comparison each.
        let dx = (bx as u32).wrapping_sub(ax as u32).wrapping_add(1);
        let dy = (by as u32).wrapping_sub(ay as u32).wrapping_add(1);
        if dx >= 3 || dy >= 3 {
            return None;
        }
        match DIR_OF[(dx + 3 * dy) as usize] {
            NO_DIR => None,
            d => Some(d),
        }
    }

    /// Whether `a` and `b` are distinct 8-neighbours.
    #[inline]
    pub fn adjacent(&self, a: Cell, b: Cell) -> bool {
        self.move_direction(a, b).is_some()
    }

    /// Whether `c` is a frontier cell: valid, with at least one of its 8
    /// neighbours invalid or off the grid (SPEC section 10).
    pub fn is_frontier(&self, c: Cell) -> bool {
        self.is_valid(c) && (0..8u8).any(|d| self.neighbour(c, d).is_none())
    }

    /// Distance between two cell centres, metres.
    pub fn distance_m(&self, a: Cell, b: Cell) -> f32 {
        let (ax, ay) = self.xy(a);
        let (bx, by) = self.xy(b);
        let dx = (ax as f32 - bx as f32) * self.cell_m;
        let dy = (ay as f32 - by as f32) * self.cell_m;
        libm::sqrtf(dx * dx + dy * dy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neighbours_and_frontier() {
        let g = Grid::new(3, 3, 10.0, None).unwrap();
        let centre = g.cell(1, 1).unwrap();
        assert_eq!(g.neighbours(centre).count(), 8);
        assert_eq!(g.neighbours(0).count(), 3);
        assert!(!g.is_frontier(centre));
        assert!(g.is_frontier(0));
        assert_eq!(g.centre(centre), (15.0, 15.0));
        assert!(g.adjacent(0, 4));
        assert!(!g.adjacent(0, 2));
        assert!(!g.adjacent(0, 0));
        // (2, 0) and (0, 1) are not neighbours even though their indices differ by 1.
        assert!(!g.adjacent(2, 3));
    }

    /// The neighbour masks and the direction table agree with the grid's
    /// coordinates: every cell and direction of a non-square grid with holes,
    /// and every pair of cells.
    #[test]
    fn masks_and_directions_follow_the_coordinates() {
        let (w, h) = (7u16, 4u16);
        let valid: [bool; 28] = core::array::from_fn(|c| c % 5 != 3);
        let g = Grid::new(w, h, 10.0, Some(&valid)).unwrap();
        for c in 0..28u16 {
            let (x, y) = (c % w, c / w);
            for (d, &(dx, dy)) in DIRECTIONS.iter().enumerate() {
                let (nx, ny) = (x as i32 + dx as i32, y as i32 + dy as i32);
                let on = nx >= 0 && ny >= 0 && nx < w as i32 && ny < h as i32;
                let n = (ny * w as i32 + nx) as usize;
                let expect = (on && valid[n]).then_some(n as Cell);
                assert_eq!(g.neighbour(c, d as u8), expect, "cell {c} dir {d}");
                assert_eq!(g.neighbour_mask(c) & (1 << d) != 0, expect.is_some());
            }
            for b in 0..28u16 {
                let (bx, by) = ((b % w) as i32, (b / w) as i32);
                let expect = direction_of(bx - x as i32, by - y as i32);
                assert_eq!(g.move_direction(c, b), expect, "{c} -> {b}");
            }
        }
        assert_eq!(g.neighbour_mask(28), 0);
        assert_eq!(g.neighbour(28, 0), None);
    }

    #[test]
    fn bad_grids() {
        assert_eq!(Grid::new(0, 3, 1.0, None).err(), Some(Error::EmptyGrid));
        assert!(matches!(
            Grid::new(65, 65, 1.0, None),
            Err(Error::CapacityExceeded {
                limit: crate::MAX_CELLS,
                requested: 4225,
                ..
            })
        ));
        assert!(matches!(
            Grid::new(2, 2, f32::NAN, None),
            Err(Error::OutOfRange {
                what: Param::CellSize,
                ..
            })
        ));
        assert_eq!(
            Grid::new(2, 1, 1.0, Some(&[false, false])).err(),
            Some(Error::NoValidCells)
        );
        assert_eq!(
            Grid::new(2, 1, 1.0, Some(&[true])).err(),
            Some(Error::CellCountMismatch {
                expected: 2,
                got: 1
            })
        );
    }
}
