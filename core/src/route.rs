//! The mobile external entity's route: exact-cost Dijkstra between AoI
//! vertices on a bounded heap (SPEC section 10).

use crate::capacity::{MAX_CELLS, MAX_STEPS};
use crate::error::{Error, Result};
use crate::grid::{Cell, Grid};
use heapless::Vec;

/// An exact path cost: `straight` moves of one cell plus `diagonal` moves of sqrt(2) cells.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cost {
    /// Straight moves.
    pub straight: u32,
    /// Diagonal moves.
    pub diagonal: u32,
}

impl Cost {
    const ZERO: Cost = Cost {
        straight: 0,
        diagonal: 0,
    };
    const INFINITE: Cost = Cost {
        straight: u32::MAX,
        diagonal: u32::MAX,
    };

    /// Whether `self < other` by the value `a + b sqrt(2)`, exactly, in integers.
    pub fn less_than(self, other: Cost) -> bool {
        let p = self.straight as i64 - other.straight as i64;
        let q = other.diagonal as i64 - self.diagonal as i64;
        // a1 + b1 s < a2 + b2 s  <=>  p < q s
        if q >= 0 {
            p < 0 || (p as i128 * p as i128) < 2 * (q as i128 * q as i128)
        } else {
            p < 0 && (p as i128 * p as i128) > 2 * (q as i128 * q as i128)
        }
    }

    fn plus(self, diagonal: bool) -> Cost {
        if diagonal {
            Cost {
                straight: self.straight,
                diagonal: self.diagonal + 1,
            }
        } else {
            Cost {
                straight: self.straight + 1,
                diagonal: self.diagonal,
            }
        }
    }
}

/// Working memory of the route search (about 14 KiB at the default capacity).
pub struct RouteScratch {
    cost: [Cost; MAX_CELLS],
    prev: [u16; MAX_CELLS],
    heap: [u16; MAX_CELLS],
    pos: [u16; MAX_CELLS],
    settled: [bool; MAX_CELLS],
    back: [u16; MAX_CELLS],
}

const NONE: u16 = u16::MAX;

impl RouteScratch {
    /// Fresh scratch (usable in a static). Zero bytes only: every search
    /// ([`shortest_path`]) first resets the entries of the grid's cells it
    /// reads, so the start values do not matter, and zeros let the compiler
    /// write a scratch inside a bigger value in place with one memset (with
    /// tables of `u16::MAX` beside tables of zeros it built the whole
    /// attraction scratch, 6.9 KB on the Cortex-M4, on the stack and copied
    /// it into the chain).
    #[inline(always)]
    pub const fn new() -> RouteScratch {
        RouteScratch {
            cost: [Cost::ZERO; MAX_CELLS],
            prev: [0; MAX_CELLS],
            heap: [0; MAX_CELLS],
            pos: [0; MAX_CELLS],
            settled: [false; MAX_CELLS],
            back: [0; MAX_CELLS],
        }
    }
}

impl Default for RouteScratch {
    fn default() -> Self {
        RouteScratch::new()
    }
}

/// Binary min-heap of cells keyed by (cost, cell index), with decrease-key.
struct Heap<'a> {
    s: &'a mut RouteScratch,
    len: usize,
}

impl Heap<'_> {
    fn key_less(&self, a: u16, b: u16) -> bool {
        let (ca, cb) = (self.s.cost[a as usize], self.s.cost[b as usize]);
        ca.less_than(cb) || (!cb.less_than(ca) && a < b)
    }
    fn swap(&mut self, i: usize, j: usize) {
        self.s.heap.swap(i, j);
        self.s.pos[self.s.heap[i] as usize] = i as u16;
        self.s.pos[self.s.heap[j] as usize] = j as u16;
    }
    fn up(&mut self, mut i: usize) {
        while i > 0 {
            let p = (i - 1) / 2;
            if self.key_less(self.s.heap[i], self.s.heap[p]) {
                self.swap(i, p);
                i = p;
            } else {
                break;
            }
        }
    }
    fn down(&mut self, mut i: usize) {
        loop {
            let (l, r) = (2 * i + 1, 2 * i + 2);
            let mut m = i;
            if l < self.len && self.key_less(self.s.heap[l], self.s.heap[m]) {
                m = l;
            }
            if r < self.len && self.key_less(self.s.heap[r], self.s.heap[m]) {
                m = r;
            }
            if m == i {
                break;
            }
            self.swap(i, m);
            i = m;
        }
    }
    /// Inserts `c` or restores order after its cost decreased.
    fn push_or_decrease(&mut self, c: u16) {
        let p = self.s.pos[c as usize];
        if p == NONE {
            let i = self.len;
            self.s.heap[i] = c;
            self.s.pos[c as usize] = i as u16;
            self.len += 1;
            self.up(i);
        } else {
            self.up(p as usize);
        }
    }
    fn pop(&mut self) -> Option<u16> {
        if self.len == 0 {
            return None;
        }
        let top = self.s.heap[0];
        self.len -= 1;
        if self.len > 0 {
            self.swap(0, self.len);
            self.down(0);
        }
        self.s.pos[top as usize] = NONE;
        Some(top)
    }
}

/// Shortest path `from -> to` over cells where `allowed` holds; appends it
/// to `out` without its first cell. Returns false if `to` cannot be reached.
/// Cells past `MAX_STEPS` in `out` are dropped (the route is clipped to the mission anyway).
pub(crate) fn shortest_path(
    grid: &Grid,
    allowed: &dyn Fn(Cell) -> bool,
    from: Cell,
    to: Cell,
    s: &mut RouteScratch,
    out: &mut Vec<Cell, MAX_STEPS>,
) -> bool {
    // A neighbour reached in one move: that move is the only shortest path
    // (cost 1 or sqrt 2, any other at least 2), the one the search finds.
    for dir in 0..8u8 {
        if grid.neighbour(from, dir) == Some(to) && allowed(to) {
            let _ = out.push(to);
            return true;
        }
    }
    let n = grid.len();
    s.cost[..n].iter_mut().for_each(|c| *c = Cost::INFINITE);
    s.prev[..n].iter_mut().for_each(|p| *p = NONE);
    s.pos[..n].iter_mut().for_each(|p| *p = NONE);
    s.settled[..n].iter_mut().for_each(|v| *v = false);
    s.cost[from as usize] = Cost::ZERO;
    let mut heap = Heap { s, len: 0 };
    heap.push_or_decrease(from);
    while let Some(c) = heap.pop() {
        heap.s.settled[c as usize] = true;
        if c == to {
            break;
        }
        let base = heap.s.cost[c as usize];
        for dir in 0..8u8 {
            let Some(nb) = grid.neighbour(c, dir) else {
                continue;
            };
            if heap.s.settled[nb as usize] || !allowed(nb) {
                continue;
            }
            let cand = base.plus(dir % 2 == 1);
            if cand.less_than(heap.s.cost[nb as usize]) {
                heap.s.cost[nb as usize] = cand;
                heap.s.prev[nb as usize] = c;
                heap.push_or_decrease(nb);
            }
        }
    }
    let s = heap.s;
    if !s.settled[to as usize] {
        return false;
    }
    // Walk back from `to`, then append forwards.
    let mut len = 0;
    let mut c = to;
    while c != from {
        s.back[len] = c;
        len += 1;
        c = s.prev[c as usize];
    }
    for i in (0..len).rev() {
        let _ = out.push(s.back[i]);
    }
    true
}

/// The closed circuit through `vertices` (SPEC section 10), without its final
/// return to the first vertex, clipped to `MAX_STEPS` cells.
///
/// Uses frontier cells only when every vertex is a frontier cell and every
/// segment connects there; otherwise all valid cells.
pub fn circuit(
    grid: &Grid,
    vertices: &[Cell],
    scratch: &mut RouteScratch,
) -> Result<Vec<Cell, MAX_STEPS>> {
    let frontier_ok = vertices.iter().all(|&v| grid.is_frontier(v));
    if frontier_ok {
        if let Ok(r) = circuit_over(grid, vertices, &|c| grid.is_frontier(c), scratch) {
            return Ok(r);
        }
    }
    circuit_over(grid, vertices, &|c| grid.is_valid(c), scratch)
}

fn circuit_over(
    grid: &Grid,
    vertices: &[Cell],
    allowed: &dyn Fn(Cell) -> bool,
    scratch: &mut RouteScratch,
) -> Result<Vec<Cell, MAX_STEPS>> {
    let mut out: Vec<Cell, MAX_STEPS> = Vec::new();
    let Some(&first) = vertices.first() else {
        return Err(Error::AoiRequired);
    };
    let _ = out.push(first);
    for (i, &v) in vertices.iter().enumerate() {
        let next = vertices[(i + 1) % vertices.len()];
        if v == next {
            continue;
        }
        if !shortest_path(grid, allowed, v, next, scratch, &mut out) {
            return Err(Error::RouteDisconnected {
                from_vertex: i as u8,
            });
        }
    }
    // Drop the final return to the first vertex.
    if out.len() > 1 && out.last() == Some(&first) {
        out.pop();
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_cost_order() {
        let c = |a, b| Cost {
            straight: a,
            diagonal: b,
        };
        // 1 diagonal (1.414) < 2 straight
        assert!(c(0, 1).less_than(c(2, 0)));
        assert!(!c(2, 0).less_than(c(0, 1)));
        // 3 straight > 2 diagonals (2.83)
        assert!(c(0, 2).less_than(c(3, 0)));
        // 7 diagonals (9.899) < 10 straight, 10 diagonals (14.14) > 14 straight
        assert!(c(0, 7).less_than(c(10, 0)));
        assert!(c(14, 0).less_than(c(0, 10)));
        assert!(!c(3, 1).less_than(c(3, 1)));
    }
}
