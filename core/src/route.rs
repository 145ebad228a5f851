//! The mobile external entity's route: exact-cost shortest paths between
//! AoI vertices (SPEC section 10's, Dijkstra's, found by an A* search) on a
//! bounded heap; the attraction start's next move by the same search.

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

    /// The cost as one integer that orders as [`Cost::less_than`] does:
    /// `a * 2^40 + b * round(sqrt(2) * 2^40)` for a cost of fewer than 2^16
    /// moves of each kind (`None` otherwise). The search compares these, one
    /// `u64` comparison instead of two of `less_than`'s.
    ///
    /// Why the order is exact: two different costs differ by `|p + q
    /// sqrt(2)|` moves (`p`, `q` the differences of their counts, below 2^16
    /// in size), which is `|p^2 - 2 q^2| / |p - q sqrt(2)|`, at least `1 /
    /// (2^16 * 2.42)` as `p^2 - 2 q^2` is a non-zero integer (`sqrt(2)` is
    /// irrational): more than 6.9e6 units of 2^-40 moves. A key is off the
    /// exact value times 2^40 by at most `b / 2 < 2^15` units (the rounding of
    /// `sqrt(2) * 2^40`), so two keys differ the way their values do, and
    /// only equal costs have equal keys. The largest key is below 2^58.
    pub fn key(self) -> Option<u64> {
        if self.straight >= 1 << 16 || self.diagonal >= 1 << 16 {
            return None;
        }
        Some(((self.straight as u64) << 40) + self.diagonal as u64 * SQRT2_KEY)
    }
}

/// `round(sqrt(2) * 2^40)`: a diagonal move in [`Cost::key`]'s units.
const SQRT2_KEY: u64 = 1_554_944_255_988;
/// A straight move in [`Cost::key`]'s units.
const STRAIGHT_KEY: u64 = 1 << 40;
/// No path found yet: above every key of a search (a path has fewer than
/// 2^16 moves: `Cell` is `u16`).
const UNREACHED: u64 = u64::MAX;

/// Working memory of the route search: 16 bytes a cell (64 KiB at the
/// default capacity, 4 KiB with `small`).
///
/// Between two searches the costs of the first `clean` cells are unreached
/// (`u64::MAX`) and their heap positions none (`u16::MAX`): a search resets
/// only the cells it reached (those it settled, listed in `back`, and those
/// left in its heap), not the whole grid, and a search on a grid of more
/// cells first resets the rest.
pub struct RouteScratch {
    /// Each cell's best cost so far, as [`Cost::key`].
    cost: [u64; MAX_CELLS],
    /// The last search's path, from its target back (its start not included).
    path: [u16; MAX_CELLS],
    heap: [u16; MAX_CELLS],
    pos: [u16; MAX_CELLS],
    /// The cells settled, in order (to reset them after the search).
    back: [u16; MAX_CELLS],
    /// Cells `0..clean` are reset (see above).
    clean: u16,
}

const NONE: u16 = u16::MAX;

impl RouteScratch {
    /// Fresh scratch (usable in a static). Zero bytes only (no cell reset
    /// yet: `clean` is 0), so the compiler writes a scratch inside a bigger
    /// value in place with one memset (with tables of `u16::MAX` beside
    /// tables of zeros it built the whole attraction scratch, 6.9 KB on the
    /// Cortex-M4, on the stack and copied it into the chain).
    #[inline(always)]
    pub const fn new() -> RouteScratch {
        RouteScratch {
            cost: [0; MAX_CELLS],
            path: [0; MAX_CELLS],
            heap: [0; MAX_CELLS],
            pos: [0; MAX_CELLS],
            back: [0; MAX_CELLS],
            clean: 0,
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
    /// Whether `a` comes before `b`: a lower cost, or the same cost and a lower cell.
    fn key_less(&self, a: u16, b: u16) -> bool {
        (self.s.cost[a as usize], a) < (self.s.cost[b as usize], b)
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

/// Shortest path `from -> to` over cells where `allowed` holds (SPEC
/// section 10's: [`search`]); appends it to `out` without its first cell.
/// Returns false if `to` cannot be reached. Cells past `MAX_STEPS` in `out`
/// are dropped (the route is clipped to the mission anyway).
pub(crate) fn shortest_path(
    grid: &Grid,
    allowed: &dyn Fn(Cell) -> bool,
    from: Cell,
    to: Cell,
    s: &mut RouteScratch,
    out: &mut Vec<Cell, MAX_STEPS>,
) -> bool {
    let Some(len) = search(grid, allowed, from, to, s) else {
        return false;
    };
    // The first cells of the path, as many as fit (`s.path` holds it from
    // `to` back).
    let keep = len.min(out.capacity() - out.len());
    for &c in s.path[..len].iter().rev().take(keep) {
        let _ = out.push(c);
    }
    true
}

/// The first cell after `from` of the path [`shortest_path`] finds from
/// `from` to `to` (`None` where it finds none, or none is needed: `to` is
/// `from`): a walk's next move towards a target (the attraction start).
pub(crate) fn first_move(
    grid: &Grid,
    allowed: &dyn Fn(Cell) -> bool,
    from: Cell,
    to: Cell,
    s: &mut RouteScratch,
) -> Option<Cell> {
    let len = search(grid, allowed, from, to, s)?;
    len.checked_sub(1).map(|last| s.path[last])
}

/// SPEC section 10's shortest path `from -> to` over cells where `allowed`
/// holds, by an A* search: its cells from `to` back to `from` (not
/// included) into `s.path`, and their number; `None` when `to` cannot be
/// reached (or either cell is off the grid).
///
/// Why it is SPEC's path, Dijkstra's: Dijkstra settles cells by (cost, cell
/// index), and a cell's predecessor is the first settled neighbour that
/// reaches it at its final cost, so the path, traced back from `to`, takes
/// at each cell the neighbour `p` of least (cost, index) among those with
/// `cost(p) + move = cost(cell)`. Every such neighbour lies on a shortest
/// path to `to`, so its `f = cost + h` is at most `cost(to)`, with `h` the
/// distance ignoring invalid cells (`|dx - dy|` straight moves and
/// `min(dx, dy)` diagonal ones, in [`Cost::key`]'s units: a consistent
/// bound, exactly, as keys add and order as the costs do). The search
/// settles every cell of `f <= cost(to)` (it stops when the least `f` left
/// is above it), each at its exact cost, and traces the path back by that
/// rule. On an open grid it settles the cells of the shortest paths only,
/// not every cell as near as the target.
fn search(
    grid: &Grid,
    allowed: &dyn Fn(Cell) -> bool,
    from: Cell,
    to: Cell,
    s: &mut RouteScratch,
) -> Option<usize> {
    // A neighbour reached in one move: that move is the only shortest path
    // (cost 1 or sqrt 2, any other at least 2).
    for dir in 0..8u8 {
        if grid.neighbour(from, dir) == Some(to) && allowed(to) {
            s.path[0] = to;
            return Some(1);
        }
    }
    let n = grid.len().min(MAX_CELLS);
    if from as usize >= n || to as usize >= n {
        return None;
    }
    if from == to {
        return Some(0);
    }
    if n > s.clean as usize {
        s.cost[..n].fill(UNREACHED);
        s.pos[..n].fill(NONE);
        s.clean = n as u16;
    }
    let (tx, ty) = grid.xy(to);
    // The bound on the cost from `c` to `to`, a key.
    let bound = |c: Cell| {
        let (x, y) = grid.xy(c);
        let (dx, dy) = (x.abs_diff(tx) as u64, y.abs_diff(ty) as u64);
        let (lo, hi) = (dx.min(dy), dx.max(dy));
        (hi - lo) * STRAIGHT_KEY + lo * SQRT2_KEY
    };
    // A move's key by its direction's parity (odd: diagonal).
    let step = |dir: u8| {
        if dir % 2 == 1 {
            SQRT2_KEY
        } else {
            STRAIGHT_KEY
        }
    };
    // `cost` holds `f = cost + bound` during the search: the heap orders by
    // it. Fewer than 2^16 moves on any path (`Cell` is `u16`): no key
    // overflows.
    s.cost[from as usize] = bound(from);
    let mut settled = 0;
    let mut heap = Heap { s, len: 0 };
    heap.push_or_decrease(from);
    // `cost(to)` once `to` is settled.
    let mut limit = UNREACHED;
    while heap.len > 0 && heap.s.cost[heap.s.heap[0] as usize] <= limit {
        let Some(c) = heap.pop() else { break };
        heap.s.back[settled] = c;
        settled += 1;
        let f = heap.s.cost[c as usize];
        if c == to {
            limit = f;
        }
        let base = f - bound(c);
        for dir in 0..8u8 {
            let Some(nb) = grid.neighbour(c, dir) else {
                continue;
            };
            // A settled neighbour never passes the cost test: it was settled
            // at its exact cost, and the bound is consistent, so its `f` is
            // at most `cand` (each cell settles once: `back` and `path` hold
            // at most the grid's cells).
            let cand = base + step(dir) + bound(nb);
            if cand < heap.s.cost[nb as usize] && allowed(nb) {
                heap.s.cost[nb as usize] = cand;
                heap.push_or_decrease(nb);
            }
        }
    }
    let (s, left) = (heap.s, heap.len);
    // A settled cell's exact cost (`None`: not settled).
    let cost = |s: &RouteScratch, c: Cell| {
        let i = c as usize;
        (s.cost[i] != UNREACHED && s.pos[i] == NONE).then(|| s.cost[i] - bound(c))
    };
    // Traced back from `to` (not when it was not reached).
    let mut len = 0;
    let mut c = to;
    let mut found = false;
    while let Some(k) = cost(s, c).filter(|_| limit != UNREACHED) {
        s.path[len] = c;
        len += 1;
        // `from` (cost 0, the least) when it is the predecessor: a
        // neighbour whether or not it is valid itself.
        if grid.move_direction(c, from).is_some_and(|d| step(d) == k) {
            found = true;
            break;
        }
        let mut pred: Option<(u64, Cell)> = None;
        for dir in 0..8u8 {
            let Some(p) = grid.neighbour(c, dir) else {
                continue;
            };
            if let Some(kp) = cost(s, p) {
                if kp + step(dir) == k && pred.is_none_or(|b| (kp, p) < b) {
                    pred = Some((kp, p));
                }
            }
        }
        match pred {
            Some((_, p)) => c = p,
            None => break,
        }
    }
    // The cells reached back to unreached: those settled (their heap
    // positions are `NONE` again) and those left in the heap.
    for &c in &s.back[..settled] {
        s.cost[c as usize] = UNREACHED;
    }
    for i in 0..left {
        let c = s.heap[i] as usize;
        (s.cost[c], s.pos[c]) = (UNREACHED, NONE);
    }
    found.then_some(len)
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
    extern crate std;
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

    /// SPEC 10's search, written plainly: the unsettled reached cell of
    /// least (cost, index) settles next (a scan, no heap), its neighbours in
    /// direction order take it as predecessor on a strictly lower cost
    /// (compared with `Cost::less_than`). The path `from -> to` without its
    /// first cell, or `None`.
    fn reference_path(
        grid: &Grid,
        allowed: &dyn Fn(Cell) -> bool,
        from: Cell,
        to: Cell,
    ) -> Option<std::vec::Vec<Cell>> {
        let n = grid.len();
        let mut cost: std::vec::Vec<Option<Cost>> = std::vec![None; n];
        let mut prev = std::vec![NONE; n];
        let mut settled = std::vec![false; n];
        cost[from as usize] = Some(Cost {
            straight: 0,
            diagonal: 0,
        });
        loop {
            let mut next: Option<(Cost, usize)> = None;
            for c in 0..n {
                if let (Some(k), false) = (cost[c], settled[c]) {
                    if next.is_none_or(|(b, _)| k.less_than(b)) {
                        next = Some((k, c));
                    }
                }
            }
            let (k, c) = next?;
            settled[c] = true;
            if c == to as usize {
                break;
            }
            for dir in 0..8u8 {
                let Some(nb) = grid.neighbour(c as Cell, dir) else {
                    continue;
                };
                if settled[nb as usize] || !allowed(nb) {
                    continue;
                }
                let cand = if dir % 2 == 1 {
                    Cost {
                        diagonal: k.diagonal + 1,
                        ..k
                    }
                } else {
                    Cost {
                        straight: k.straight + 1,
                        ..k
                    }
                };
                if cost[nb as usize].is_none_or(|o| cand.less_than(o)) {
                    cost[nb as usize] = Some(cand);
                    prev[nb as usize] = c as u16;
                }
            }
        }
        let mut path = std::vec![];
        let mut c = to;
        while c != from {
            path.push(c);
            c = prev[c as usize];
        }
        path.reverse();
        Some(path)
    }

    /// A deterministic stream (xorshift64 from `seed`): each call a number
    /// below its argument.
    fn stream(mut seed: u64) -> impl FnMut(u64) -> u64 {
        move |m: u64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed % m
        }
    }

    /// `shortest_path` finds SPEC 10's path, the reference search's, on one
    /// scratch reused across random grids (sizes up and down, invalid cells,
    /// `allowed` a random subset), pairs of cells (reachable or not, equal,
    /// adjacent) and outputs partly full (the path clipped to what fits).
    #[test]
    #[cfg_attr(miri, ignore)]
    fn reused_search_finds_the_reference_paths() {
        let mut next = stream(0x9e37_79b9_7f4a_7c15u64);
        let mut s = std::boxed::Box::new(RouteScratch::new());
        let (mut found, mut missing, mut clipped) = (0, 0, 0);
        for case in 0..400 {
            let side = if case % 10 == 0 { 64 } else { 17 };
            let w = 1 + next(side) as u16;
            let h = (1 + next(side) as u16).min((MAX_CELLS / w as usize) as u16);
            let n = w as usize * h as usize;
            let valid: std::vec::Vec<bool> = (0..n).map(|_| next(6) != 0).collect();
            let Ok(grid) = Grid::new(w, h, 100.0, Some(&valid)) else {
                continue;
            };
            let open: std::vec::Vec<bool> = (0..n).map(|_| next(8) != 0).collect();
            let allowed = |c: Cell| grid.is_valid(c) && open[c as usize];
            for _ in 0..20 {
                let from = next(n as u64) as Cell;
                let to = if next(4) == 0 {
                    grid.neighbours(from).next().unwrap_or(from)
                } else {
                    next(n as u64) as Cell
                };
                let mut out: Vec<Cell, MAX_STEPS> = Vec::new();
                let pre = if next(3) == 0 {
                    MAX_STEPS - next(48) as usize
                } else {
                    0
                };
                for _ in 0..pre {
                    let _ = out.push(7);
                }
                let got = shortest_path(&grid, &allowed, from, to, &mut s, &mut out);
                // The adjacent shortcut, as the search takes it.
                let want = if grid.neighbours(from).any(|c| c == to) && allowed(to) {
                    Some(std::vec![to])
                } else {
                    reference_path(&grid, &allowed, from, to)
                };
                assert_eq!(
                    got,
                    want.is_some(),
                    "case {case}: {w} x {h}, {from} -> {to}"
                );
                assert!(out[..pre].iter().all(|&c| c == 7));
                let want = want.unwrap_or_default();
                let fit = want.len().min(MAX_STEPS - pre);
                assert_eq!(
                    &out[pre..],
                    &want[..fit],
                    "case {case}: {w} x {h}, {from} -> {to}"
                );
                found += usize::from(got && want.len() > 1);
                missing += usize::from(!got);
                clipped += usize::from(fit < want.len());
            }
        }
        assert!(
            found > 1500 && missing > 300 && clipped > 100,
            "{found} {missing} {clipped}"
        );
        // A target off the grid is never found, whatever the scratch holds.
        let grid = Grid::new(4, 3, 100.0, None).unwrap();
        for to in [12, 13, 4095, u16::MAX] {
            let mut out: Vec<Cell, MAX_STEPS> = Vec::new();
            assert!(!shortest_path(&grid, &|_| true, 5, to, &mut s, &mut out));
            assert!(out.is_empty());
        }
    }

    /// `first_move` is the first cell of the reference search's path, on
    /// one scratch reused with `shortest_path` across random grids: open
    /// ones (every cell valid and allowed: the most ties), with invalid
    /// cells, with a random `allowed`, sizes up and down, pairs of cells
    /// reachable or not, equal, adjacent, and starts on cells that are not
    /// valid.
    #[test]
    #[cfg_attr(miri, ignore)]
    fn first_move_is_the_first_cell_of_the_shortest_path() {
        let mut next = stream(0x2545_f491_4f6c_dd1du64);
        let mut s = std::boxed::Box::new(RouteScratch::new());
        let (mut moved, mut none) = (0, 0);
        for case in 0..600 {
            let side = if case % 10 == 0 { 64 } else { 24 };
            let w = 1 + next(side) as u16;
            let h = (1 + next(side) as u16).min((MAX_CELLS / w as usize) as u16);
            let n = w as usize * h as usize;
            let kind = case % 3;
            let valid: std::vec::Vec<bool> = (0..n).map(|_| kind == 0 || next(6) != 0).collect();
            let Ok(grid) = Grid::new(w, h, 100.0, Some(&valid)) else {
                continue;
            };
            let open: std::vec::Vec<bool> = (0..n).map(|_| kind != 2 || next(8) != 0).collect();
            let allowed = |c: Cell| grid.is_valid(c) && open[c as usize];
            for _ in 0..20 {
                let from = next(n as u64) as Cell;
                let to = match next(6) {
                    0 => grid.neighbours(from).next().unwrap_or(from),
                    1 => from,
                    _ => next(n as u64) as Cell,
                };
                // The adjacent shortcut, as the search takes it.
                let want = if grid.neighbours(from).any(|c| c == to) && allowed(to) {
                    Some(to)
                } else {
                    reference_path(&grid, &allowed, from, to).and_then(|p| p.first().copied())
                };
                let got = first_move(&grid, &allowed, from, to, &mut s);
                // The same scratch between the searches of both kinds.
                if next(2) == 0 {
                    let mut out: Vec<Cell, MAX_STEPS> = Vec::new();
                    let _ = shortest_path(&grid, &allowed, to, from, &mut s, &mut out);
                }
                assert_eq!(got, want, "case {case}: {w} x {h}, {from} -> {to}");
                moved += usize::from(
                    got.is_some_and(|c| !grid.neighbours(from).any(|x| x == to) && c != to),
                );
                none += usize::from(got.is_none());
            }
        }
        assert!(moved > 3000 && none > 500, "{moved} {none}");
        // Off the grid: no move, whatever the scratch holds.
        let grid = Grid::new(4, 3, 100.0, None).unwrap();
        for (from, to) in [(5, 12), (5, u16::MAX), (12, 5), (u16::MAX, 0)] {
            assert_eq!(first_move(&grid, &|_| true, from, to, &mut s), None);
        }
    }

    /// `Cost::key` orders as `less_than` does: on the closest pairs of values
    /// (the convergents `p / q` of sqrt(2) and their neighbours, up to 2^16
    /// moves), on random pairs of every size, and on equal costs; beyond 2^16
    /// moves of a kind there is no key.
    #[test]
    fn keys_order_as_the_exact_comparison() {
        let c = |a: u32, b: u32| Cost {
            straight: a,
            diagonal: b,
        };
        let agree = |x: Cost, y: Cost| {
            let (kx, ky) = (x.key().unwrap(), y.key().unwrap());
            assert_eq!(kx < ky, x.less_than(y), "{x:?} {y:?}");
            assert_eq!(ky < kx, y.less_than(x), "{x:?} {y:?}");
            assert_eq!(kx == ky, x == y, "{x:?} {y:?}");
        };
        // Convergents of sqrt(2): p^2 - 2 q^2 = +-1, so p straight moves and
        // q diagonal ones are the closest values there are.
        let (mut p, mut q) = (1u32, 1u32);
        let mut pairs = 0;
        while p < 1 << 16 {
            for (dp, dq) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                let top = |n: u32| ((1u32 << 16) - 1).saturating_sub(n);
                for (a, b) in [(0, 0), (7, 5), (top(p + dp), top(q + dq))] {
                    if a + p + dp < 1 << 16 && b + q + dq < 1 << 16 {
                        agree(c(a + p + dp, b), c(a, b + q + dq));
                        pairs += 1;
                    }
                }
            }
            (p, q) = (p + 2 * q, p + q);
        }
        assert!(pairs > 40, "{pairs}");
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = |bits: u32| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 20) as u32 & ((1 << bits) - 1)
        };
        for k in 0..if cfg!(miri) { 2_000 } else { 200_000 } {
            let bits = 1 + k % 16;
            let x = c(next(bits), next(bits));
            let y = if k % 3 == 0 {
                x
            } else {
                c(next(bits), next(bits))
            };
            agree(x, y);
        }
        assert_eq!(c(1 << 16, 0).key(), None);
        assert_eq!(c(0, 1 << 16).key(), None);
        assert!(c((1 << 16) - 1, (1 << 16) - 1).key().unwrap() < 1 << 58);
    }
}
