//! Neighbourhood moves and the battery repair (SPEC section 11).

use crate::capacity::{MAX_CELLS, MAX_VISITS};
use crate::evaluate::PlanChange;
use crate::grid::{Cell, Grid};
use crate::mission::Mission;
use crate::path::{Path, Plan};
use rand_core::Rng;

/// The five neighbourhood moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub(crate) enum MoveKind {
    /// Remove a cell whose two path neighbours are adjacent, or an end cell.
    Remove = 0,
    /// Replace a cell by another valid cell adjacent to both its path neighbours.
    Replace = 1,
    /// Insert a common neighbour between two consecutive cells.
    Insert = 2,
    /// Undo a crossing of two diagonal moves (2-opt within a path, tail swap between two).
    Uncross = 3,
    /// Drop a prefix of the path: the UAV starts elsewhere.
    DropPrefix = 4,
}

/// All moves, by index.
pub(crate) const MOVES: [MoveKind; 5] = [
    MoveKind::Remove,
    MoveKind::Replace,
    MoveKind::Insert,
    MoveKind::Uncross,
    MoveKind::DropPrefix,
];

/// A uniform integer in `0..n` (`n >= 1`), by multiply-shift.
#[inline]
pub(crate) fn below<R: Rng + ?Sized>(rng: &mut R, n: usize) -> usize {
    ((rng.next_u32() as u64 * n as u64) >> 32) as usize
}

/// A uniform `f32` in `[0, 1)` with 24 random bits.
#[inline]
pub(crate) fn unit<R: Rng + ?Sized>(rng: &mut R) -> f32 {
    (rng.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// Valid cells adjacent to both `a` and `b` (or to `a` alone when `b` is `None`), other than
/// the two cells `not` (which may be one cell twice), in direction order from `a`
/// ([`Grid::neighbours`]). A neighbour's adjacency to `b` is tested on its
/// coordinates, `a`'s moved by its direction ([`Grid::adjacent`]'s answer
/// for cells of the grid), before `not`.
fn common_neighbours(
    grid: &Grid,
    a: Cell,
    b: Option<Cell>,
    not: [Cell; 2],
    out: &mut [Cell; 8],
) -> usize {
    let (ax, ay) = grid.xy(a);
    // `b`'s coordinates less `a`'s, less one (wrapping): a neighbour in
    // direction `(dx, dy)` is adjacent to `b` iff `dx - bx + 1` and `dy - by
    // + 1` are in 0..3 and not both 1 (no move).
    let (bx, by) = match b {
        Some(b) => {
            let (x, y) = grid.xy(b);
            (
                (x as u32).wrapping_sub(ax as u32),
                (y as u32).wrapping_sub(ay as u32),
            )
        }
        None => (0, 0),
    };
    let mut nbs = grid.neighbour_mask(a);
    let mut n = 0;
    while nbs != 0 {
        let dir = nbs.trailing_zeros() as u8;
        nbs &= nbs - 1;
        if b.is_some() {
            let (dx, dy) = crate::grid::DIRECTIONS[(dir & 7) as usize];
            let ex = (dx as u32).wrapping_sub(bx).wrapping_add(1);
            let ey = (dy as u32).wrapping_sub(by).wrapping_add(1);
            if ex >= 3 || ey >= 3 || (ex == 1 && ey == 1) {
                continue;
            }
        }
        let nb = grid.neighbour_in_mask(a, dir);
        if nb == not[0] || nb == not[1] {
            continue;
        }
        out[n & 7] = nb;
        n += 1;
    }
    n
}

/// Removes cell `i` of `p` (none past its end): [`Path::remove`]. On bare
/// metal the cells after it move one by one through a register
/// ([`remove_by_swaps`]: a memmove of cells offset by one cell took the
/// Cortex-M4 about 4 instructions a byte), on hosts with `remove`'s memmove.
fn remove_at(p: &mut Path, i: usize) {
    if i >= p.len() {
        return;
    }
    if cfg!(target_os = "none") {
        remove_by_swaps(p, i);
    } else {
        p.remove(i);
    }
}

/// [`Path::remove`] of cell `i < p.len()`, the cells after it moved down one
/// by one through a register.
fn remove_by_swaps(p: &mut Path, i: usize) {
    let Some(mut carry) = p.pop() else { return };
    for c in p.get_mut(i..).unwrap_or(&mut []).iter_mut().rev() {
        core::mem::swap(c, &mut carry);
    }
}

/// Inserts `c` into `p` before cell `i <= p.len()` ([`Path::insert`]);
/// `false`, and `p` unchanged, when it is full. On bare metal the cells from
/// `i` on move one by one through a register ([`insert_by_swaps`]), as in
/// [`remove_at`].
fn insert_at(p: &mut Path, i: usize, c: Cell) -> bool {
    if cfg!(target_os = "none") {
        insert_by_swaps(p, i, c)
    } else {
        p.insert(i, c).is_ok()
    }
}

/// [`Path::insert`] of `c` before cell `i`, the cells from `i` on moved up
/// one by one through a register; `false`, and `p` unchanged, when it is
/// full or `i > p.len()`.
fn insert_by_swaps(p: &mut Path, i: usize, c: Cell) -> bool {
    if p.is_full() || i > p.len() {
        return false;
    }
    let mut carry = c;
    for x in p[i..].iter_mut() {
        core::mem::swap(x, &mut carry);
    }
    p.push(carry).is_ok()
}

/// Applies move `kind` to UAV `u` of `plan` with random choices from `rng`.
/// `fixed_start` tells whether the UAV's start cell is fixed. Returns a bit
/// mask of the UAV paths changed (0: the move did not apply). Paths stay
/// valid (adjacent steps, valid cells); energy is the repair's job. (The
/// chain uses [`apply_tracked`]; the tests use this.)
#[cfg(test)]
pub(crate) fn apply<R: Rng + ?Sized>(
    m: &Mission,
    plan: &mut Plan,
    u: usize,
    fixed_start: bool,
    kind: MoveKind,
    rng: &mut R,
) -> u32 {
    let mut change = PlanChange::NONE;
    apply_tracked(m, plan, u, fixed_start, kind, rng, &mut change)
}

/// [`apply`], also marking in `change` each changed UAV with its first
/// changed step (the same random draws and the same result as [`apply`]).
#[cfg(test)]
pub(crate) fn apply_tracked<R: Rng + ?Sized>(
    m: &Mission,
    plan: &mut Plan,
    u: usize,
    fixed_start: bool,
    kind: MoveKind,
    rng: &mut R,
    change: &mut PlanChange,
) -> u32 {
    let mut delta = VisitDelta::NONE;
    apply_delta(m, plan, u, fixed_start, kind, rng, change, &mut delta)
}

/// How an applied move changed the team's visit counts (the cells of all
/// paths, counted with multiplicity), when that is simple to say: the cells
/// `removed` (a range of UAV `u`'s path before the move) left and the cell
/// `added` (if any) came in. A 2-opt reverses cells: no change. A tail swap
/// (whose paths may be clipped) is not described (`known` false).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct VisitDelta {
    /// Whether the fields below describe the move.
    pub known: bool,
    /// The UAV whose path changed.
    pub uav: u8,
    /// Cell indices `removed.0..removed.1` of the path before the move left it.
    pub removed: (u16, u16),
    /// A cell that came into the path.
    pub added: Option<Cell>,
    /// From this cell on, the direction into cell `k` of the moved path is
    /// that into cell `k + shift` before the move ([`Directions`]).
    pub dirs_from: u16,
    /// See `dirs_from`.
    pub shift: i16,
    /// From this cell on, the moved path's cells are those before the move
    /// at the same index (a replace, a 2-opt; [`u16::MAX`]: none).
    pub same_from: u16,
    /// From this cell on, the moved path's cells are those before the move
    /// at `shift` cells later (a remove, an insert, a prefix drop;
    /// [`u16::MAX`]: none).
    pub moved_from: u16,
}

impl VisitDelta {
    /// No move described.
    pub const NONE: VisitDelta = VisitDelta {
        known: false,
        uav: 0,
        removed: (0, 0),
        added: None,
        dirs_from: u16::MAX,
        shift: 0,
        same_from: u16::MAX,
        moved_from: u16::MAX,
    };

    fn of(
        u: usize,
        removed: (usize, usize),
        added: Option<Cell>,
        dirs_from: usize,
        shift: isize,
    ) -> VisitDelta {
        VisitDelta {
            known: true,
            uav: u as u8,
            removed: (removed.0 as u16, removed.1 as u16),
            added,
            dirs_from: dirs_from.min(u16::MAX as usize) as u16,
            shift: shift as i16,
            same_from: u16::MAX,
            moved_from: u16::MAX,
        }
    }

    /// `self` with the moved path's cells those before at `shift` cells
    /// later from `cell` on.
    fn with_moved_from(self, cell: usize) -> VisitDelta {
        VisitDelta {
            moved_from: cell.min(u16::MAX as usize) as u16,
            ..self
        }
    }

    /// `self` with the moved path's cells the same as before from `cell` on.
    fn with_same_from(self, cell: usize) -> VisitDelta {
        VisitDelta {
            same_from: cell.min(u16::MAX as usize) as u16,
            ..self
        }
    }
}

/// [`apply_tracked`] (the same random draws and the same result), also
/// describing in `delta` how the team's visit counts changed
/// ([`VisitDelta`]; left as it was when the move does not apply).
#[allow(clippy::too_many_arguments)]
pub(crate) fn apply_delta<R: Rng + ?Sized>(
    m: &Mission,
    plan: &mut Plan,
    u: usize,
    fixed_start: bool,
    kind: MoveKind,
    rng: &mut R,
    change: &mut PlanChange,
    delta: &mut VisitDelta,
) -> u32 {
    let grid = m.grid();
    let Some(path) = plan.paths.get(u) else {
        return 0;
    };
    let len = path.len();
    if len == 0 {
        return 0;
    }
    let mine = 1u32 << u;
    let mut buf = [0 as Cell; 8];
    match kind {
        MoveKind::Remove => {
            if len < 2 {
                return 0;
            }
            let i = below(rng, len);
            let ok = if i == 0 {
                !fixed_start
            } else if i == len - 1 {
                true
            } else {
                grid.adjacent(path[i - 1], path[i + 1])
            };
            if !ok {
                return 0;
            }
            remove_at(&mut plan.paths[u], i);
            change.mark(u, i);
            *delta = VisitDelta::of(u, (i, i + 1), None, i + 1, 1).with_moved_from(i);
            mine
        }
        MoveKind::Replace => {
            let i = below(rng, len);
            if i == 0 && fixed_start {
                return 0;
            }
            let n = match (i > 0, i + 1 < len) {
                (true, true) => {
                    common_neighbours(grid, path[i - 1], Some(path[i + 1]), [path[i]; 2], &mut buf)
                }
                (true, false) => common_neighbours(grid, path[i - 1], None, [path[i]; 2], &mut buf),
                (false, true) => common_neighbours(grid, path[i + 1], None, [path[i]; 2], &mut buf),
                (false, false) => common_neighbours(grid, path[i], None, [path[i]; 2], &mut buf),
            };
            if n == 0 {
                return 0;
            }
            let c = buf[below(rng, n)];
            plan.paths[u][i] = c;
            change.mark(u, i);
            *delta = VisitDelta::of(u, (i, i + 1), Some(c), i + 2, 0).with_same_from(i + 1);
            mine
        }
        MoveKind::Insert => {
            if !(2..m.path_capacity()).contains(&len) {
                return 0;
            }
            let i = below(rng, len - 1);
            let n = common_neighbours(
                grid,
                path[i],
                Some(path[i + 1]),
                [path[i], path[i + 1]],
                &mut buf,
            );
            if n == 0 {
                return 0;
            }
            let c = buf[below(rng, n)];
            if !insert_at(&mut plan.paths[u], i + 1, c) {
                return 0;
            }
            change.mark(u, i + 1);
            *delta = VisitDelta::of(u, (0, 0), Some(c), i + 3, -1).with_moved_from(i + 2);
            mine
        }
        MoveKind::Uncross => {
            let mut hi = 0;
            let changed = uncross(grid, plan, u, rng, change, &mut hi);
            if changed != 0 {
                *delta = if changed == mine {
                    VisitDelta::of(u, (0, 0), None, hi + 2, 0).with_same_from(hi + 1)
                } else {
                    VisitDelta::NONE
                };
            }
            changed
        }
        MoveKind::DropPrefix => {
            if fixed_start || len < 2 {
                return 0;
            }
            let k = 1 + below(rng, len - 1);
            let p = &mut plan.paths[u];
            let rest = p.len() - k;
            p.copy_within(k.., 0);
            p.truncate(rest);
            change.mark(u, 0);
            *delta = VisitDelta::of(u, (0, k), None, 1, k as isize).with_moved_from(0);
            mine
        }
    }
}

/// Undo a crossing: a random diagonal move `a -> b` of UAV `u`, and the move between the two
/// other corners of its 2 x 2 block, searched in every path (UAV order, then step order).
/// A 2-opt puts the last reversed cell into `reversed_to`.
fn uncross<R: Rng + ?Sized>(
    grid: &Grid,
    plan: &mut Plan,
    u: usize,
    rng: &mut R,
    change: &mut PlanChange,
    reversed_to: &mut usize,
) -> u32 {
    let len = plan.paths[u].len();
    if len < 2 {
        return 0;
    }
    let i = below(rng, len - 1);
    let (a, b) = (plan.paths[u][i], plan.paths[u][i + 1]);
    let (ax, ay) = grid.xy(a);
    let (bx, by) = grid.xy(b);
    if ax == bx || ay == by {
        return 0; // not a diagonal move
    }
    // The other two corners: (bx, ay) and (ax, by).
    let w = grid.width();
    let p = ay * w + bx;
    let q = by * w + ax;
    for v in 0..plan.paths.len() {
        if let Some(j) = find_move(&plan.paths[v], p, q) {
            if v == u {
                // 2-opt: reverse the cells between the two moves.
                let (lo, hi) = if i < j { (i + 1, j) } else { (j + 1, i) };
                plan.paths[u][lo..=hi].reverse();
                change.mark(u, lo);
                *reversed_to = hi;
                return 1 << u;
            }
            // Swap the tails after the crossing moves.
            change.mark(u, i + 1);
            change.mark(v, j + 1);
            return swap_tails(plan, u, i + 1, v, j + 1);
        }
    }
    0
}

/// The first `j` at which `path` moves between `p` and `q` (`(path[j],
/// path[j + 1])` is `(p, q)` or `(q, p)`). On hosts searched eight moves at
/// a time (a test of eight without a branch each, which the compiler
/// vectorises; most paths have no such move); on bare metal, without
/// vectors, one by one as before.
fn find_move(path: &[Cell], p: Cell, q: Cell) -> Option<usize> {
    if cfg!(target_os = "none") {
        return find_move_one_by_one(path, p, q);
    }
    let n = path.len().saturating_sub(1);
    let (cs, ds) = (&path[..n], path.get(1..).unwrap_or(&[]));
    let hit = |c: Cell, d: Cell| ((c == p) & (d == q)) | ((c == q) & (d == p));
    let head = n - n % 8;
    let chunks = cs[..head].chunks_exact(8).zip(ds[..head].chunks_exact(8));
    for (k, (cc, dd)) in chunks.enumerate() {
        if cc.iter().zip(dd).fold(false, |a, (&c, &d)| a | hit(c, d)) {
            return (0..8).find(|&t| hit(cc[t], dd[t])).map(|t| k * 8 + t);
        }
    }
    (head..n).find(|&j| hit(cs[j], ds[j]))
}

/// [`find_move`] one move at a time (bare metal), each cell read once: a
/// function of its own, so that its loop keeps `p`, `q` and the cell in
/// registers. A move's two cells are `p` and `q` iff their sum is `p + q`
/// and the first is one of them (then the second is the other): one test
/// for most moves.
#[inline(never)]
fn find_move_one_by_one(path: &[Cell], p: Cell, q: Cell) -> Option<usize> {
    let (&first, rest) = path.split_first()?;
    let sum = p as u32 + q as u32;
    let mut c = first;
    for (j, &d) in rest.iter().enumerate() {
        if c as u32 + d as u32 == sum && (c == p || c == q) {
            return Some(j);
        }
        c = d;
    }
    None
}

/// `a' = a[..ia] + b[ib..]`, `b' = b[..ib] + a[ia..]`, each clipped to `MAX_STEPS`.
fn swap_tails(plan: &mut Plan, u: usize, iu: usize, v: usize, iv: usize) -> u32 {
    let mut tail_u: Path = Path::new();
    let _ = tail_u.extend_from_slice(&plan.paths[u][iu..]);
    let mut nu: Path = Path::new();
    let _ = nu.extend_from_slice(&plan.paths[u][..iu]);
    for &c in plan.paths[v][iv..].iter() {
        if nu.push(c).is_err() {
            break;
        }
    }
    plan.paths[v].truncate(iv);
    for &c in tail_u.iter() {
        if plan.paths[v].push(c).is_err() {
            break;
        }
    }
    plan.paths[u] = nu;
    (1 << u) | (1 << v)
}

/// Team visit counts of every cell in `plan` into `visits` (all zero on entry).
pub(crate) fn count_visits(plan: &Plan, visits: &mut [u16; MAX_CELLS]) {
    for p in plan.paths.iter() {
        for &c in p.iter() {
            let c = (c as usize).min(MAX_CELLS - 1);
            visits[c] = visits[c].saturating_add(1);
        }
    }
}

/// Adds one visit of each cell of `cells` to `visits`.
#[cfg(test)]
pub(crate) fn visit(cells: &[Cell], visits: &mut [u16; MAX_CELLS]) {
    for &c in cells {
        let c = (c as usize).min(MAX_CELLS - 1);
        visits[c] = visits[c].saturating_add(1);
    }
}

/// Takes one visit of each cell of `cells` out of `visits`.
#[cfg(test)]
pub(crate) fn unvisit(cells: &[Cell], visits: &mut [u16; MAX_CELLS]) {
    for &c in cells {
        let c = (c as usize).min(MAX_CELLS - 1);
        visits[c] = visits[c].saturating_sub(1);
    }
}

/// The gain a further visit of each cell would bring with the team's visit
/// counts `visits` (`Sensor::gain`), into `gains` (as many cells as it holds:
/// a table of [`MAX_CELLS`] and more, or none), and after the cells, where
/// the table has room for them, `pod * (1 - pod)^k` for every visit count
/// `k` below [`MAX_VISITS`] (`Sensor::gain`'s first product: [`next_gain`]).
pub(crate) fn fill_gains(m: &Mission, visits: &[u16; MAX_CELLS], gains: &mut [f32]) {
    let sensor = m.sensor();
    for (c, (g, &v)) in gains.iter_mut().zip(visits.iter()).enumerate() {
        *g = sensor.gain(v, m.poc(c as Cell));
    }
    if let Some(pow) = gains.get_mut(MAX_CELLS..MAX_CELLS + MAX_VISITS) {
        sensor.fill_gain_per_poc(pow);
    }
}

/// [`crate::detection::Sensor::gain`] of `m`'s sensor for a cell of prior
/// `poc` visited `k` times by a plan (so `k < MAX_VISITS`), bit for bit:
/// read from `pow` when it is the table of `pod * (1 - pod)^k` for every
/// such `k` ([`fill_gains`]: `Sensor::gain`'s first product; the count
/// masked, no clamp), else computed (an empty `pow`).
#[inline(always)]
fn next_gain(m: &Mission, pow: &[f32], k: u16, poc: f32) -> f32 {
    match <&[f32; MAX_VISITS]>::try_from(pow) {
        Ok(t) => {
            debug_assert!((k as usize) < MAX_VISITS, "a plan's visits of one cell");
            t[k as usize & (MAX_VISITS - 1)] * poc
        }
        Err(_) => m.sensor().gain(k, poc),
    }
}

/// [`visit`], keeping `gains` ([`fill_gains`]) up to date.
#[inline]
pub(crate) fn visit_gains(
    m: &Mission,
    cells: &[Cell],
    visits: &mut [u16; MAX_CELLS],
    gains: &mut [f32],
) {
    count_gains(m, cells, visits, gains, true);
}

/// [`unvisit`], keeping `gains` ([`fill_gains`]) up to date.
#[inline]
pub(crate) fn unvisit_gains(
    m: &Mission,
    cells: &[Cell],
    visits: &mut [u16; MAX_CELLS],
    gains: &mut [f32],
) {
    count_gains(m, cells, visits, gains, false);
}

/// One more (`add`) or one fewer visit of each of `cells`, with the gain of
/// the next visit of each.
#[inline(always)]
fn count_gains(
    m: &Mission,
    cells: &[Cell],
    visits: &mut [u16; MAX_CELLS],
    gains: &mut [f32],
    add: bool,
) {
    // The cells' gains, then the table of `pod * (1 - pod)^k` ([`fill_gains`]).
    let (gains, pow) = gains.split_at_mut(MAX_CELLS.min(gains.len()));
    for &c in cells {
        // Masked (a power of two): the identity for every cell of a grid,
        // which has at most `MAX_CELLS`.
        let i = c as usize & (MAX_CELLS - 1);
        visits[i] = if add {
            visits[i].saturating_add(1)
        } else {
            visits[i].saturating_sub(1)
        };
        if let Some(g) = gains.get_mut(i) {
            *g = next_gain(m, pow, visits[i], m.poc(i as Cell));
        }
    }
}

/// Makes `dst` equal to `src` when both already agree before cell `from`:
/// copies only the cells from `from` on.
#[inline]
pub(crate) fn copy_suffix(dst: &mut Path, src: &Path, from: usize) {
    let from = from.min(src.len()).min(dst.len());
    dst.truncate(from);
    // Cannot fail: both have the capacity MAX_STEPS.
    let _ = dst.extend_from_slice(&src[from..]);
}

/// Sets `visits` back to zero for every cell of `plan`.
pub(crate) fn clear_visits(plan: &Plan, visits: &mut [u16; MAX_CELLS]) {
    for p in plan.paths.iter() {
        for &c in p.iter() {
            visits[(c as usize).min(MAX_CELLS - 1)] = 0;
        }
    }
}

/// Battery repair of UAV `u` (SPEC section 11): cut the path where it
/// exceeds the budget (the UAV's own: [`Mission::uav_budget`], its first turn
/// from [`Mission::uav_heading`]) or [`Mission::path_capacity`], then, while
/// energy remains, extend it greedily into the neighbour of highest remaining
/// gain (ties: lowest cell index). `visits` holds the team's visit counts of
/// `plan` and is kept up to date. Returns the first cell index the repair may
/// have changed (the path's cells before it are untouched).
pub(crate) fn repair(
    m: &Mission,
    plan: &mut Plan,
    u: usize,
    visits: &mut [u16; MAX_CELLS],
) -> usize {
    repair_resumed(m, plan, u, visits, 0, &[], &mut []).0
}

/// The repair's cut over a run of moves of known directions `dirs` after a
/// move in direction `prev`, from the energy `energy` (units): each move's
/// energy summed in order into `out` and its direction into `dirs_out`
/// while the sum stays within `budget`. Returns the moves taken and whether
/// the budget stopped it (`energy` and `prev` then those of the last move
/// taken). A function of its own: its loop keeps its slices in registers.
#[inline(never)]
fn cut_run(
    costs: &crate::energy::MoveCosts,
    budget: f32,
    energy: &mut f32,
    prev: &mut u8,
    dirs: &[u8],
    out: &mut [f32],
    dirs_out: &mut [u8],
) -> (usize, bool) {
    // `MoveCosts::cost`'s table, flat: entry `8 p + k` for a move in
    // direction `k` after one in direction `p`, each masked once (`p8` = `8
    // p`; below 64, within the table's 72 entries).
    let flat = costs.table().as_flattened();
    let (mut e0, mut p8) = (*energy, (*prev & 7) as usize * 8);
    let n = dirs.len().min(out.len()).min(dirs_out.len());
    let (dirs, out, dirs_out) = (&dirs[..n], &mut out[..n], &mut dirs_out[..n]);
    let mut t = 0;
    while t < n {
        let k = (dirs[t] & 7) as usize;
        let e = e0 + flat[(p8 | k) & 63];
        if e > budget {
            break;
        }
        e0 = e;
        (out[t], dirs_out[t]) = (e, dirs[t]);
        p8 = k * 8;
        t += 1;
    }
    // (The last move's direction, masked: the same costs after it.)
    (*energy, *prev) = (e0, (p8 / 8) as u8);
    (t, t < n)
}

/// The direction ([`crate::grid::DIRECTIONS`]) of a move by `(dx, dy)`, each
/// in -1..=1, at `(dx + 1) | (dy + 1) << 2`, as [`Grid::move_direction`]
/// finds it; 8 for no move and where `dx + 1` or `dy + 1` is 3 (a move by two).
const DIR_OF_DXY: [u8; 16] = {
    let mut t = [8u8; 16];
    let mut i = 0;
    while i < 16 {
        let (dx, dy) = ((i & 3) as i32 - 1, (i >> 2) as i32 - 1);
        if let Some(d) = crate::grid::direction_of(dx, dy) {
            t[i] = d;
        }
        i += 1;
    }
    t
};

/// The repair's cut over the moves of `cells` (each from the cell before),
/// without tables of their directions (bare metal; the `small` capacities),
/// after a move in direction `prev`, from the energy `energy` (units): each
/// move's energy summed in order into `out` while the sum stays within
/// `budget` and the cells are 8-neighbours ([`Grid::move_direction`]).
/// Returns the moves taken and whether the budget or a non-move stopped it
/// (`energy` and `prev` then those of the last move taken), as
/// [`cut_run`] does with known directions: the same sums, the same cut. The
/// coordinates of each cell are read once, not once per move it ends and
/// once per move it starts.
#[inline(never)]
fn cut_cells(
    grid: &Grid,
    costs: &crate::energy::MoveCosts,
    budget: f32,
    energy: &mut f32,
    prev: &mut u8,
    cells: &[Cell],
    out: &mut [f32],
) -> (usize, bool) {
    // `MoveCosts::cost`'s table, flat, as in [`cut_run`].
    let flat = costs.table().as_flattened();
    let (mut e0, mut p8) = (*energy, (*prev & 7) as usize * 8);
    let Some((&first, cells)) = cells.split_first() else {
        return (0, false);
    };
    let n = cells.len().min(out.len());
    let (cells, out) = (&cells[..n], &mut out[..n]);
    let (mut ax, mut ay) = grid.xy(first);
    let mut t = 0;
    while t < n {
        let (bx, by) = grid.xy(cells[t]);
        // (dx + 1, dy + 1) in 0..3 each, as `Grid::move_direction`: in
        // 0..4 each with one test, then 3 and no move are 8 in the table.
        let dx = (bx as u32).wrapping_sub(ax as u32).wrapping_add(1);
        let dy = (by as u32).wrapping_sub(ay as u32).wrapping_add(1);
        if dx | dy >= 4 {
            break;
        }
        let k = DIR_OF_DXY[(dx | dy << 2) as usize & 15] as usize;
        if k >= 8 {
            break;
        }
        let e = e0 + flat[(p8 | k) & 63];
        if e > budget {
            break;
        }
        e0 = e;
        out[t] = e;
        (ax, ay, p8) = (bx, by, k * 8);
        t += 1;
    }
    (*energy, *prev) = (e0, (p8 / 8) as u8);
    (t, t < n)
}

/// Energy used along UAV `u`'s `path` through each of its cells, as
/// [`repair`] sums it (`out[k]`: the moves up to cell `k`, units; `out[0]` =
/// 0), for the cells that pass the repair's cut (within the budget and
/// [`Mission::path_capacity`]); returns their number. `out` holds at least
/// `path.len()` values.
pub(crate) fn path_energies(m: &Mission, path: &[Cell], u: usize, out: &mut [f32]) -> usize {
    let grid = m.grid();
    let costs = m.moves();
    let budget = m.uav_budget(u);
    let cap = m.path_capacity();
    let mut energy = 0.0f32;
    let mut prev: Option<u8> = m.uav_heading(u);
    let mut keep = path.len().min(1);
    if let Some(e) = out.first_mut() {
        *e = 0.0;
    }
    for k in 1..path.len().min(cap).min(out.len()) {
        let Some(dir) = grid.move_direction(path[k - 1], path[k]) else {
            break;
        };
        let e = energy + costs.cost(prev, dir);
        if e > budget {
            break;
        }
        energy = e;
        out[k] = e;
        prev = Some(dir);
        keep = k + 1;
    }
    keep
}

/// [`repair`] (the same path, bit for bit) resumed at cell `from`: the
/// path's cells before `from` are those of a path whose energies through each
/// cell are `known` ([`path_energies`], as many cells as passed the cut), so
/// the energy is summed from `min(from, known.len())` on only. The repaired
/// path's energies from that cell on go into `out` (when it is long enough).
/// Returns the first cell index the repair may have changed and the first
/// index written in `out`.
pub(crate) fn repair_resumed(
    m: &Mission,
    plan: &mut Plan,
    u: usize,
    visits: &mut [u16; MAX_CELLS],
    from: usize,
    known: &[f32],
    out: &mut [f32],
) -> (usize, usize) {
    let dirs = Directions {
        known: &[],
        from: usize::MAX,
        shift: 0,
        out: &mut [],
    };
    repair_logged(m, plan, u, visits, &mut [], from, known, out, dirs, None)
}

/// The move directions of a path's cells for [`repair_logged`]: the
/// direction into cell `k` of the path before the move is `known[k]` (for
/// `k >= 1`; the move direction from cell `k - 1`), and from cell `from` on
/// the direction into cell `k` of the moved path is that into cell `k +
/// shift` before (where `known` has it). The repaired path's directions go
/// into `out` (where it is long enough) from the first cell whose energy is
/// written on.
pub(crate) struct Directions<'a> {
    /// Direction into each cell of the path before the move.
    pub known: &'a [u8],
    /// First cell of the moved path whose direction is known, shifted.
    pub from: usize,
    /// Offset of a moved cell's index in the path before the move.
    pub shift: isize,
    /// The repaired path's directions.
    pub out: &'a mut [u8],
}

/// The directions ([`crate::grid::DIRECTIONS`]) of a cell's neighbours in
/// the order of their cell indices (`y` first, then `x`): `(-1, -1)`, `(0,
/// -1)`, `(1, -1)`, `(-1, 0)`, `(1, 0)`, `(-1, 1)`, `(0, 1)`, `(1, 1)`. On a
/// grid of width `w` their offsets are `-w - 1 < -w < -w + 1 < -1 < 1 < w - 1
/// < w < w + 1` for `w >= 3`; for `w <= 2` two of them may meet, but never
/// two valid ones of one cell (one needs `x = 0`, the other `x >= 1`).
const BY_INDEX: [u8; 8] = [5, 6, 7, 4, 0, 3, 2, 1];

/// The offsets (wrapping) of a cell's neighbours on a grid of width `w`
/// in the order of [`BY_INDEX`]: `dy * w + dx` of each direction's `(dx, dy)`.
#[inline(always)]
fn by_index_offsets(w: usize) -> [usize; 8] {
    let z = 0usize;
    let up = z.wrapping_sub(w);
    [
        up.wrapping_sub(1),
        up,
        up.wrapping_add(1),
        z.wrapping_sub(1),
        1,
        w.wrapping_sub(1),
        w,
        w + 1,
    ]
}

/// A mask of directions (bit `d` for direction `d`, as
/// [`Grid::neighbour_mask`]) in the order of [`BY_INDEX`]: bit `k` of the
/// result is bit `BY_INDEX[k]` of `mask`.
#[inline(always)]
fn by_index_mask(mask: u8) -> u32 {
    let m = mask as u32;
    (m >> 5) & 0x07 | (m >> 1) & 0x08 | (m << 4) & 0x50 | (m << 2) & 0x20 | (m << 6) & 0x80
}

/// [`repair_resumed`] (the same path, visits and energies), also putting the
/// cells its cut takes off the path into `cut` (cleared first), when given:
/// with the returned first changed cell `keep`, the repair's change of the
/// visit counts is `cut` out, the repaired path's cells from `keep` on in.
/// With `gains` (the gains of `visits` and the sensor's table after them,
/// [`fill_gains`], or empty) the
/// extension reads a cell's gain there, and the table is kept up to date;
/// `dirs` spares the cut the direction of each move it knows.
#[allow(clippy::too_many_arguments)]
pub(crate) fn repair_logged(
    m: &Mission,
    plan: &mut Plan,
    u: usize,
    visits: &mut [u16; MAX_CELLS],
    gains: &mut [f32],
    from: usize,
    known: &[f32],
    out: &mut [f32],
    dirs: Directions<'_>,
    cut: Option<&mut Path>,
) -> (usize, usize) {
    let grid = m.grid();
    let costs = m.moves();
    let (budget, heading) = m.uav_budget_and_heading(u);
    let cap = m.path_capacity();
    let sensor = m.sensor();
    let Some(path) = plan.paths.get_mut(u) else {
        return (usize::MAX, usize::MAX);
    };
    // Resume after the known cells: their energy and the direction into the last.
    let mut r = from.min(known.len()).min(path.len()).max(1);
    let mut energy = 0.0f32;
    let mut prev: Option<u8> = heading;
    if r >= 2 {
        match grid.move_direction(path[r - 2], path[r - 1]) {
            Some(dir) => {
                energy = known[r - 1];
                prev = Some(dir);
            }
            None => r = 1,
        }
    }
    if r == 1 {
        if let Some(e) = out.first_mut() {
            *e = 0.0;
        }
    }
    // Cut.
    let mut keep = path.len().min(r);
    let end = path.len().min(cap);
    // The cells whose directions are known (shifted) and whose energies and
    // directions `out` and `dirs.out` have room for end here (none without
    // the direction tables, as on bare metal: one comparison per cell).
    let run_end = ((dirs.known.len() as isize - dirs.shift).max(0) as usize)
        .min(end)
        .min(out.len())
        .min(dirs.out.len());
    // Without the direction tables (bare metal, `small`), the cells from
    // where `out` has no room on go one by one.
    let cells_end = match dirs.known.is_empty() && dirs.out.is_empty() {
        true => end.min(out.len()),
        false => 0,
    };
    let mut k = r;
    'cut: while k < end {
        // There, after a first move: the rest in one loop over the cells.
        if k < cells_end {
            if let Some(mut p) = prev {
                let (cells, o) = (&path[k - 1..cells_end], &mut out[k..cells_end]);
                let (t, cut) = cut_cells(grid, costs, budget, &mut energy, &mut p, cells, o);
                prev = Some(p);
                keep = k + t;
                if cut {
                    break 'cut;
                }
                k = cells_end;
                continue;
            }
        }
        // After a first move, a run of those cells: one loop without the
        // checks of each cell (the same sums in the same order, the same cut).
        let lo = k as isize + dirs.shift;
        if k < run_end && k >= dirs.from && lo >= 0 {
            if let Some(mut p) = prev {
                let (lo, n) = (lo as usize, run_end - k);
                let src = &dirs.known[lo..lo + n];
                let (o, d) = (&mut out[k..run_end], &mut dirs.out[k..run_end]);
                let (t, cut) = cut_run(costs, budget, &mut energy, &mut p, src, o, d);
                prev = Some(p);
                keep = k + t;
                if cut {
                    break 'cut;
                }
                k = run_end;
                continue;
            }
        }
        let shifted = match k >= dirs.from {
            true => dirs.known.get(k.wrapping_add_signed(dirs.shift)).copied(),
            false => None,
        };
        let dir = match shifted {
            Some(d) => d,
            None => match grid.move_direction(path[k - 1], path[k]) {
                Some(d) => d,
                None => break,
            },
        };
        let e = energy + costs.cost(prev, dir);
        if e > budget {
            break;
        }
        energy = e;
        if let Some(o) = out.get_mut(k) {
            *o = e;
        }
        if let Some(o) = dirs.out.get_mut(k) {
            *o = dir;
        }
        prev = Some(dir);
        keep = k + 1;
        k += 1;
    }
    unvisit_gains(m, &path[keep..], visits, gains);
    if let Some(cut) = cut {
        cut.clear();
        let _ = cut.extend_from_slice(&path[keep..]);
    }
    path.truncate(keep);
    // Extend. The offsets of a cell's neighbours in the order of their
    // indices ([`BY_INDEX`]; wrapping, as `Grid::neighbour_in_mask`).
    let by_index = by_index_offsets(grid.width() as usize);
    while path.len() < cap {
        let Some(&last) = path.last() else { break };
        // The best neighbour so far: gain, cell, direction, energy. Gains are
        // finite and never negative, so the first neighbour within the budget
        // beats the initial -inf (none found while it stays).
        let (mut bg, mut bc, mut bd, mut be) = (f32::NEG_INFINITY, 0 as Cell, 0u8, 0.0f32);
        // A whole table (masked, the same entries as the cells' gains), or none.
        let table = gains.first_chunk::<MAX_CELLS>();
        // The valid neighbours in direction order (as `Grid::neighbour` finds them).
        let nbs = grid.neighbour_mask(last);
        // (Masked, as the table: the identity for every cell of a grid;
        // `Sensor::visit_gain`: a plan's visits of a cell are below
        // `MAX_VISITS`, the same gain as `Sensor::gain`.)
        let gain_of = |nb: Cell| {
            let i = nb as usize & (MAX_CELLS - 1);
            match table {
                Some(t) => t[i],
                None => sensor.visit_gain(visits[i], m.poc(i as Cell)),
            }
        };
        // Two loops, not one with a loop-invariant test: one loop cost the
        // M4's plan 1 % more instructions (594.0 -> 600.0 M).
        let fits = energy + costs.max_cost() <= budget;
        if let (true, Some(t), false) = (fits, table, cfg!(target_os = "none")) {
            // Every move fits, with the gains' table (hosts): all eight
            // neighbours in the order of their cells' indices, an invalid one
            // as -inf, so the first strictly greater gain wins and ties go to
            // the lowest cell (the same choice; gains are finite). No loop
            // over the mask's bits: about 8 instructions per neighbour, not 15.
            let c = last as usize;
            let (mut g0, mut k0) = (f32::NEG_INFINITY, 0usize);
            for (k, (&dir, &off)) in BY_INDEX.iter().zip(&by_index).enumerate() {
                let g = t[c.wrapping_add(off) & (MAX_CELLS - 1)];
                let g = if nbs & (1 << dir) != 0 {
                    g
                } else {
                    f32::NEG_INFINITY
                };
                if g > g0 {
                    (g0, k0) = (g, k);
                }
            }
            let dir = BY_INDEX[k0];
            (bg, bc, bd) = (g0, c.wrapping_add(by_index[k0]) as Cell, dir);
            be = energy + costs.cost(prev, dir);
        } else if fits || energy + costs.min_cost() <= budget {
            // The valid neighbours in the order of their cells' indices (bit
            // `k` of `idx` for direction `BY_INDEX[k]`), so the first
            // strictly greater gain wins and ties go to the lowest cell (the
            // same choice as in direction order with ties to the lowest
            // cell). Where every move fits, no energy per neighbour, only
            // the chosen one's (the same sum); else a neighbour beyond the
            // budget is skipped (none is within it when the cheapest move
            // is not: an f32 sum is monotonic in its terms).
            let c = last as usize;
            let row = &costs.table()[prev.map_or(8, |p| (p & 7) as usize)];
            let mut idx = by_index_mask(nbs);
            let mut bk = 8;
            // Two loops, not one with a loop-invariant test (see above).
            if fits {
                while idx != 0 {
                    let k = idx.trailing_zeros() as usize & 7;
                    idx &= idx - 1;
                    let g = gain_of(c.wrapping_add(by_index[k]) as Cell);
                    if g > bg {
                        (bg, bk) = (g, k);
                    }
                }
            } else {
                while idx != 0 {
                    let k = idx.trailing_zeros() as usize & 7;
                    idx &= idx - 1;
                    if energy + row[BY_INDEX[k] as usize & 7] > budget {
                        continue;
                    }
                    let g = gain_of(c.wrapping_add(by_index[k]) as Cell);
                    if g > bg {
                        (bg, bk) = (g, k);
                    }
                }
            }
            if let (Some(&dir), Some(&off)) = (BY_INDEX.get(bk), by_index.get(bk)) {
                (bc, bd) = (c.wrapping_add(off) as Cell, dir);
                be = energy + row[dir as usize & 7];
            }
        }
        if bg == f32::NEG_INFINITY {
            break;
        }
        let (nb, dir, e) = (bc, bd, be);
        if let Some(o) = out.get_mut(path.len()) {
            *o = e;
        }
        if let Some(o) = dirs.out.get_mut(path.len()) {
            *o = dir;
        }
        let _ = path.push(nb);
        visits[nb as usize] = visits[nb as usize].saturating_add(1);
        let (cell_gains, pow) = gains.split_at_mut(MAX_CELLS.min(gains.len()));
        if let Some(t) = cell_gains.get_mut(nb as usize) {
            *t = next_gain(m, pow, visits[nb as usize], m.poc(nb));
        }
        energy = e;
        prev = Some(dir);
    }
    (keep, if r == 1 { 0 } else { r })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{direction_of, DIRECTIONS};

    #[test]
    fn by_index_tables_follow_the_directions_of_by_index() {
        for mask in 0..=255u8 {
            let want = (0..8).fold(0u32, |a, k| a | ((mask >> BY_INDEX[k] & 1) as u32) << k);
            assert_eq!(by_index_mask(mask), want, "mask {mask:#010b}");
        }
        for w in 1..40usize {
            let want = BY_INDEX.map(|d| {
                let (dx, dy) = DIRECTIONS[d as usize];
                (dy as isize * w as isize + dx as isize) as usize
            });
            assert_eq!(by_index_offsets(w), want, "width {w}");
        }
    }

    #[test]
    fn swaps_remove_and_insert_as_the_path_does() {
        for len in 0..12usize {
            let p: Path = (0..len as Cell).map(|c| 100 + c).collect();
            for i in 0..=len {
                let (mut a, mut b) = (p.clone(), p.clone());
                if i < len {
                    a.remove(i);
                    remove_by_swaps(&mut b, i);
                    assert_eq!(a, b, "remove {i} of {len}");
                }
                let (mut a, mut b) = (p.clone(), p.clone());
                assert!(a.insert(i, 7).is_ok());
                assert!(insert_by_swaps(&mut b, i, 7));
                assert_eq!(a, b, "insert at {i} of {len}");
            }
        }
        let mut full: Path = (0..crate::capacity::MAX_STEPS as Cell).collect();
        let before = full.clone();
        assert!(!insert_by_swaps(&mut full, 3, 7));
        assert_eq!(full, before);
    }

    #[test]
    fn direction_table_of_dx_dy_is_direction_of() {
        for dy in -1..=1 {
            for dx in -1..=1 {
                let i = (dx + 1) as usize | ((dy + 1) as usize) << 2;
                assert_eq!(
                    DIR_OF_DXY[i],
                    direction_of(dx, dy).unwrap_or(8),
                    "({dx}, {dy})"
                );
            }
        }
        for (i, &d) in DIR_OF_DXY.iter().enumerate() {
            if i & 3 == 3 || i >> 2 == 3 {
                assert_eq!(d, 8, "index {i}");
            }
        }
    }
}
