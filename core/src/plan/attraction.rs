//! The attraction initialiser (SPEC section 11), and its rendezvous form for
//! the use cases with global rendezvous (SPEC section 9, Baselines B and C).
//!
//! With rendezvous steps `s_k` (those `>= 1` a path can reach) and two UAVs
//! or more, the walk meets every rendezvous: all UAVs are in one cell at each
//! `s_k` (co-located UAVs have the shortest possible distance, their altitude
//! difference, so one cell is the best place to meet; [`check_rendezvous`]
//! reports a link too short even for that). The meeting cell of `s_1` is the
//! cell minimising the latest arrival from the start cells, ties to the
//! highest POC then the lowest index; that of `s_k`, `k > 1`, is chosen when
//! the UAVs leave the meeting of `s_(k-1)`: the cell with the highest
//! attraction from there (as a UAV would pick it) among those reachable in
//! exactly `s_k - s_(k-1)` moves. A UAV takes its attraction move only if it
//! can still reach the meeting cell in exactly the moves left (a walk of
//! length `r` from `c` exists iff `r >= D_(r mod 2)(c)`, the shortest walk of
//! that parity, found by one breadth-first search over (cell, parity)) and
//! keeps a reserve of energy up to the last rendezvous (a move after a U-turn
//! per step: diagonal for each diagonal step the meeting cell needs at
//! least, straight for the others); otherwise it takes the neighbour with the highest
//! gain among those that keep the meeting in reach and that energy (if none
//! keeps the energy, the cheapest that keeps the meeting). A UAV that
//! cannot afford any such move ends its path there: it is then not in the
//! mission at the later rendezvous (SPEC section 9 counts only pairs in the
//! mission), so the start never misses one. After the last rendezvous the
//! walk is the plain attraction walk.
//!
//! Where no cell can gather the UAVs at `s_1` (fixed starts too far apart
//! for `s_1` moves) but links can, the global rendezvous are met in a
//! *meeting area*: the valid cells within `sqrt(q)` cells of a centre, `q`
//! the largest with every offset `dx² + dy² <= 4 q` usable for every pair
//! of UAVs (`meeting_radius_q`; two cells of the area are at most `2
//! sqrt(q)` cells apart, so every pair in it is linked). The centre is the
//! cell whose area every UAV reaches with the earliest latest arrival (the
//! walks' parity search run from the whole area); after a meeting in an
//! area the next meeting is chosen the same way from where the UAVs are,
//! in one cell if they can gather in one. The plain rendezvous start (one
//! cell) is unchanged wherever it exists. [`check_rendezvous`] refuses a
//! mission only when neither exists.

use crate::capacity::{MAX_AGENTS, MAX_CELLS, MAX_MEETINGS};
use crate::error::{Error, Result};
use crate::grid::{Cell, Grid};
use crate::mission::Mission;
use crate::path::{Path, Plan};
use crate::plan::moves::unit;
use crate::route::{first_move, RouteScratch};
use heapless::Vec;
use rand_core::Rng;

/// Working memory of the initialiser: 116,880 B on x86-64 at the default
/// capacity (2 KiB of it the scan's bounds by block), 7,312 B with `small`.
pub struct AttractionScratch {
    visits: [u16; MAX_CELLS],
    component: [u16; MAX_CELLS],
    /// The queue of [`label_components`](Self::label_components), then the
    /// latest arrival at each cell (choice of the first meeting cell).
    queue: [u16; MAX_CELLS],
    /// `exp(-0.1 * dist / cell_m)` by offset `|dy| * width + |dx|`.
    decay: [f32; MAX_CELLS],
    /// The grid's `(width, height)` `decay`, `rows_bounded` and
    /// `cols_bounded` were built for (`(0, 0)`: none yet;
    /// [`AttractionScratch::build_decay`]).
    decay_dims: (u16, u16),
    /// `decay[dy * width]` bounds the decay of every offset `|dy'| >= dy`
    /// (checked when the table is built), so [`most_attractive`] may stop at
    /// the first row whose bound cannot reach its best.
    rows_bounded: bool,
    /// The highest gain of a first visit of any cell, `pod * max POC`.
    gain_max: f32,
    /// The highest gain of a first visit of the cells of each block of a
    /// row ([`BLOCK_CELLS`] cells; block `b` of row `y` at `y * blocks + b`,
    /// `blocks = ceil(width / BLOCK_CELLS)`), a bound of every gain in the
    /// block, so [`most_attractive`] may skip a block whose bound cannot
    /// reach its best (grids at least [`BLOCK_CELLS`] wide; none on bare
    /// metal and with `small`, whose grids are small enough to scan).
    block_gain_max: [f32; BLOCK_BOUNDS],
    /// Each row of `decay` falls with `dx` (checked), so the block's nearest
    /// column bounds the decay of its cells.
    cols_bounded: bool,
    route: RouteScratch,
    /// Shortest walk from the current source, by parity of its length, then
    /// cell, in moves (`u8::MAX`: none shorter than 255 moves).
    walk: [[u8; MAX_CELLS]; 2],
    /// The last [`AREA_CACHE`] results of [`area_meeting`](Self::area_meeting)
    /// with `q > 0`: (key of its inputs, cell + 1 or 0 for none). A chain's
    /// start draws repeat them (fixed starts walk the same way).
    area_cache: [(u64, u16); AREA_CACHE],
    area_next: u8,
}

/// Results of meeting-area searches kept ([`AttractionScratch`]).
const AREA_CACHE: usize = 8;

/// Cells of a block of [`AttractionScratch::block_gain_max`].
const BLOCK_CELLS: usize = 16;

/// Blocks of [`AttractionScratch`]'s bounds: as many as a grid at least
/// [`BLOCK_CELLS`] wide can have on hosts (2 KiB: `height * ceil(width /
/// 16)` is at most `height * width / 8` there), none on bare metal and with
/// `small`. A narrower grid has no bounds (one block per row would be a
/// table of up to `MAX_CELLS` rows for little gain).
const BLOCK_BOUNDS: usize = if BLOCKS_ON { MAX_CELLS / 8 } else { 0 };

/// Whether the scan has bounds by block at all (hosts): a constant, so the
/// bare-metal code is the plain scan, without the blocks' loop.
const BLOCKS_ON: bool = !cfg!(any(target_os = "none", feature = "small"));

impl Default for AttractionScratch {
    fn default() -> Self {
        AttractionScratch::new()
    }
}

impl AttractionScratch {
    /// Fresh scratch.
    #[inline(always)]
    pub const fn new() -> AttractionScratch {
        AttractionScratch {
            visits: [0; MAX_CELLS],
            component: [0; MAX_CELLS],
            queue: [0; MAX_CELLS],
            decay: [0.0; MAX_CELLS],
            decay_dims: (0, 0),
            rows_bounded: false,
            gain_max: 0.0,
            block_gain_max: [0.0; BLOCK_BOUNDS],
            cols_bounded: false,
            route: RouteScratch::new(),
            walk: [[u8::MAX; MAX_CELLS]; 2],
            area_cache: [(0, 0); AREA_CACHE],
            area_next: 0,
        }
    }

    /// One more visit of cell `c`; its block's bound
    /// ([`AttractionScratch::block_gain_max`]) falls to the highest gain of
    /// the block's cells now.
    #[inline(always)]
    fn visit(&mut self, m: &Mission, c: Cell) {
        let i = c as usize;
        if !BLOCKS_ON {
            // (The walk's plain increment: its index is a cell of the grid.)
            self.visits[i] += 1;
            return;
        }
        if let Some(v) = self.visits.get_mut(i) {
            *v += 1;
        }
        if self.cols_bounded {
            let w = m.grid().width().max(1) as usize;
            let (y, b) = (i / w, i % w / BLOCK_CELLS);
            let bound = self.block_bound(m, y, b);
            if let Some(t) = self.block_gain_max.get_mut(y * w.div_ceil(BLOCK_CELLS) + b) {
                *t = bound;
            }
        }
    }

    /// The highest gain, at the visits now, of the cells of block `b` of row
    /// `y` ([`AttractionScratch::block_gain_max`]).
    fn block_bound(&self, m: &Mission, y: usize, b: usize) -> f32 {
        let w = m.grid().width().max(1) as usize;
        let (x0, x1) = (b * BLOCK_CELLS, ((b + 1) * BLOCK_CELLS).min(w));
        let (lo, hi) = (y * w + x0, y * w + x1);
        let (sensor, poc) = (m.sensor(), m.poc_map());
        let (Some(visits), Some(poc)) = (self.visits.get(lo..hi), poc.get(lo..hi)) else {
            return f32::INFINITY;
        };
        visits
            .iter()
            .zip(poc)
            .map(|(&k, &p)| sensor.gain(k, p))
            .fold(0.0f32, |a, g| if g > a { g } else { a })
    }

    /// The decay table of grid `g`'s size and what bounds it gives
    /// (`rows_bounded`, `cols_bounded`): they depend on the width and
    /// height only, so they are built when those change (`decay_dims`), not
    /// for each start draw.
    fn build_decay(&mut self, g: &Grid) {
        if self.decay_dims == (g.width(), g.height()) {
            return;
        }
        let (w, h) = (g.width() as usize, g.height() as usize);
        for dy in 0..h {
            for dx in 0..w {
                let d = libm::sqrtf((dx * dx + dy * dy) as f32);
                self.decay[dy * w + dx] = libm::expf(-0.1 * d);
            }
        }
        let decay = &self.decay;
        // A row's first entry (`dx` = 0) is its largest and no later row's
        // entries exceed it: true of `expf` here, checked rather than assumed.
        self.rows_bounded = (0..h).all(|dy| {
            let first = decay[dy * w];
            decay[dy * w..(dy + 1) * w].iter().all(|&d| d <= first)
                && (dy == 0 || first <= decay[(dy - 1) * w])
        });
        // Bounds by block where the grid is at least [`BLOCK_CELLS`] wide,
        // the table has room and every row falls with `dx` (none on bare
        // metal and with `small`).
        self.cols_bounded = BLOCKS_ON
            && w >= BLOCK_CELLS
            && self.block_gain_max.len() >= h * w.div_ceil(BLOCK_CELLS)
            && (0..h).all(|dy| {
                let row = decay.get(dy * w..(dy + 1) * w).unwrap_or(&[]);
                row.windows(2).all(|d| d[1] <= d[0])
            });
        self.decay_dims = (g.width(), g.height());
    }

    /// Every block's bound at the visits now, where the decay table has
    /// bounds by block (`cols_bounded`, [`AttractionScratch::build_decay`]).
    /// [`visit`] keeps them.
    ///
    /// [`visit`]: AttractionScratch::visit
    fn refresh_block_bounds(&mut self, m: &Mission) {
        if !BLOCKS_ON {
            return;
        }
        let g = m.grid();
        let (w, h) = (g.width() as usize, g.height() as usize);
        let blocks = w.div_ceil(BLOCK_CELLS);
        if self.cols_bounded {
            for y in 0..h {
                for b in 0..blocks {
                    self.block_gain_max[y * blocks + b] = self.block_bound(m, y, b);
                }
            }
        }
    }

    /// Fills `walk` with the shortest walk of each parity from `src` to every
    /// cell over valid cells (8-neighbours, no staying), `u8::MAX` where none
    /// has fewer than 255 moves (so a rendezvous 255 steps ahead, at the very
    /// end of the longest path, counts as out of reach). Breadth-first, one
    /// sweep over the cells per length.
    fn parity_walks(&mut self, m: &Mission, src: Cell) {
        self.area_walks(m, src, 0);
    }

    /// [`parity_walks`](Self::parity_walks) from every valid cell of the
    /// meeting area of `centre` with squared radius `q` ([`area_cells`]; `q`
    /// = 0: `centre` alone): the shortest walk of each parity from the
    /// area to every cell.
    fn area_walks(&mut self, m: &Mission, centre: Cell, q: u32) {
        let g = m.grid();
        let n = g.len().min(MAX_CELLS);
        self.walk[0][..n].fill(u8::MAX);
        self.walk[1][..n].fill(u8::MAX);
        if centre as usize >= n || !g.is_valid(centre) {
            return;
        }
        for c in area_cells(m, centre, q) {
            self.walk[0][c as usize] = 0;
        }
        for d in 0..u8::MAX - 1 {
            let (p, q) = ((d & 1) as usize, ((d + 1) & 1) as usize);
            let mut grew = false;
            for c in 0..n {
                if self.walk[p][c] != d {
                    continue;
                }
                for nb in g.neighbours(c as Cell) {
                    if self.walk[q][nb as usize] == u8::MAX {
                        self.walk[q][nb as usize] = d + 1;
                        grew = true;
                    }
                }
            }
            if !grew {
                break;
            }
        }
    }

    /// Whether a walk of exactly `r` moves exists from the last source of
    /// [`parity_walks`](Self::parity_walks) to `c`.
    fn reaches(&self, c: Cell, r: u16) -> bool {
        self.walk[(r & 1) as usize]
            .get(c as usize)
            .is_some_and(|&d| d != u8::MAX && d as u16 <= r)
    }

    /// The cell minimising the latest arrival at exactly step `step` from the
    /// cells `from` (ties: highest POC, then lowest index); `None` when no cell
    /// can be reached by all of them at that step. Empty `from`: `None`.
    fn first_meeting(&mut self, m: &Mission, from: &[Cell], step: u16) -> Option<Cell> {
        let g = m.grid();
        let n = g.len();
        if from.is_empty() {
            return None;
        }
        self.queue[..n].fill(0);
        let p = (step & 1) as usize;
        for &c in from {
            self.parity_walks(m, c);
            for (l, &d) in self.queue[..n].iter_mut().zip(&self.walk[p][..n]) {
                *l = (*l).max(if d == u8::MAX { u16::MAX } else { d as u16 });
            }
        }
        self.earliest_meeting(m, step)
    }

    /// The valid cell of earliest latest arrival in `queue` (filled by
    /// [`first_meeting`](Self::first_meeting) or
    /// [`area_search`](Self::area_search)) at most `step` (ties: highest POC,
    /// then lowest index); `None` when there is none.
    fn earliest_meeting(&self, m: &Mission, step: u16) -> Option<Cell> {
        let g = m.grid();
        let mut best: Option<(u16, f32, Cell)> = None;
        for c in 0..g.len().min(MAX_CELLS) as Cell {
            let l = self.queue[c as usize];
            if !g.is_valid(c) || l > step {
                continue;
            }
            let poc = m.poc(c);
            if best.is_none_or(|(bl, bp, _)| l < bl || (l == bl && poc > bp)) {
                best = Some((l, poc, c));
            }
        }
        best.map(|b| b.2)
    }

    /// [`first_meeting`](Self::first_meeting) for meeting areas of squared
    /// radius `q` ([`area_cells`]): the valid cell whose area every UAV of
    /// `from` can be in at exactly step `step` with the earliest latest
    /// arrival (ties: highest POC, then lowest index). `None` for `q` = 0
    /// (one cell is `first_meeting`'s, which every caller asks first).
    fn area_meeting(&mut self, m: &Mission, from: &[Cell], step: u16, q: u32) -> Option<Cell> {
        if q == 0 || from.is_empty() {
            return None;
        }
        // FNV-1a of the inputs (the mission by its identity, a hash of its content).
        let mut key = 0xcbf2_9ce4_8422_2325u64;
        let words = [m.identity(), u64::from(q), u64::from(step)];
        for w in words.into_iter().chain(from.iter().map(|&c| u64::from(c))) {
            key = (key ^ w).wrapping_mul(0x0000_0100_0000_01b3);
        }
        let key = key.max(1);
        if let Some(&(_, c)) = self.area_cache.iter().find(|e| e.0 == key) {
            return c.checked_sub(1);
        }
        let found = self.area_search(m, from, step, q);
        let slot = self.area_next as usize % AREA_CACHE;
        self.area_cache[slot] = (key, found.map_or(0, |c| c + 1));
        self.area_next = ((slot + 1) % AREA_CACHE) as u8;
        found
    }

    /// The search of [`area_meeting`](Self::area_meeting) for `q > 0`: per
    /// UAV of `from`, one parity search and, per cell, a scan of its area
    /// (at most `cells² x UAVs` reads, as many as the areas hold: about
    /// 0.1 s for 4 UAVs on 64 x 64 cells with areas as large as the grid).
    fn area_search(&mut self, m: &Mission, from: &[Cell], step: u16, q: u32) -> Option<Cell> {
        let g = m.grid();
        let n = g.len().min(MAX_CELLS);
        self.queue[..n].fill(0);
        let p = (step & 1) as usize;
        for &c in from {
            self.parity_walks(m, c);
            for centre in 0..n as Cell {
                if !g.is_valid(centre) {
                    continue;
                }
                let arrival = area_cells(m, centre, q)
                    .map(|a| self.walk[p][a as usize])
                    .min()
                    .map_or(u16::MAX, |d| if d == u8::MAX { u16::MAX } else { d as u16 });
                let l = &mut self.queue[centre as usize];
                *l = (*l).max(arrival);
            }
        }
        self.earliest_meeting(m, step)
    }

    /// Labels the 8-connected components of valid cells (labels from 1; 0 = invalid).
    fn label_components(&mut self, m: &Mission) {
        let g = m.grid();
        let n = g.len();
        self.component[..n].fill(0);
        let mut label = 0u16;
        for start in 0..n {
            if !g.is_valid(start as Cell) || self.component[start] != 0 {
                continue;
            }
            label += 1;
            let (mut head, mut tail) = (0usize, 0usize);
            self.queue[tail] = start as u16;
            tail += 1;
            self.component[start] = label;
            while head < tail {
                let c = self.queue[head];
                head += 1;
                for nb in g.neighbours(c) {
                    if self.component[nb as usize] == 0 && tail < MAX_CELLS {
                        self.component[nb as usize] = label;
                        self.queue[tail] = nb;
                        tail += 1;
                    }
                }
            }
        }
    }
}

/// The squared radius `q` (cells²) of the largest meeting area in which
/// every two UAVs of `m` have a usable link wherever they are (SPEC 6, the
/// evaluation's `CSI >= 0`): two cells within `sqrt(q)` cells of a centre
/// are at most `2 sqrt(q)` apart, so every offset `(dx, dy)` with `dx² + dy²
/// <= 4 q` must be usable at every UAV pair's altitude difference. 0 when
/// only one cell is sure (or with fewer than two UAVs).
fn meeting_radius_q(m: &Mission) -> u32 {
    let g = m.grid();
    let (w, h) = (g.width(), g.height());
    let n = m.n_uavs().min(MAX_AGENTS);
    if n < 2 {
        return 0;
    }
    // Whether offset cell `c` (from cell 0) is unusable for some pair.
    let unusable_at = |c: Cell| {
        (0..n).any(|a| {
            ((a + 1)..n).any(|b| match (m.uav_agent(a), m.uav_agent(b)) {
                (Some(i), Some(j)) => m.csi(0, c, m.level_diff(i, j)) < 0.0,
                _ => false,
            })
        })
    };
    // The smallest squared offset without a usable link, for some pair.
    let mut unusable = u32::MAX;
    for dy in 0..h {
        for dx in 0..w {
            let d2 = dx as u32 * dx as u32 + dy as u32 * dy as u32;
            if d2 < unusable && unusable_at(dy * w + dx) {
                unusable = d2;
            }
        }
    }
    if unusable == u32::MAX {
        // Every offset of the grid is usable: an area as large as the grid.
        return w as u32 * w as u32 + h as u32 * h as u32;
    }
    unusable.saturating_sub(1) / 4
}

/// The valid cells of the meeting area of `centre` with squared radius `q`
/// (cells²): those whose offset `(dx, dy)` from it has `dx² + dy² <= q`
/// (`q` = 0: `centre` alone), row by row.
fn area_cells(m: &Mission, centre: Cell, q: u32) -> AreaCells<'_> {
    let g = m.grid();
    let (w, h) = (g.width() as i32, g.height() as i32);
    let (cx, cy) = (g.xy(centre).0 as i32, g.xy(centre).1 as i32);
    // q <= w² + h² <= 2 * 4096² fits an i32, as do the offsets' squares.
    let q = q.min(i32::MAX as u32) as i32;
    let r = libm::sqrtf(q as f32) as i32 + 1;
    let x0 = (cx - r).max(0);
    AreaCells {
        g,
        cx,
        cy,
        q,
        x0,
        x1: (cx + r).min(w - 1),
        y1: (cy + r).min(h - 1),
        x: x0,
        y: (cy - r).max(0),
    }
}

/// The iterator of [`area_cells`].
struct AreaCells<'a> {
    g: &'a crate::grid::Grid,
    cx: i32,
    cy: i32,
    q: i32,
    x0: i32,
    x1: i32,
    y1: i32,
    x: i32,
    y: i32,
}

impl Iterator for AreaCells<'_> {
    type Item = Cell;
    fn next(&mut self) -> Option<Cell> {
        while self.y <= self.y1 {
            if self.x > self.x1 {
                self.x = self.x0;
                self.y += 1;
                continue;
            }
            let (x, y) = (self.x, self.y);
            self.x += 1;
            let (dx, dy) = (x - self.cx, y - self.cy);
            let c = (y * self.g.width() as i32 + x) as Cell;
            if dx * dx + dy * dy <= self.q && self.g.is_valid(c) {
                return Some(c);
            }
        }
        None
    }
}

/// The rendezvous steps the start must meet: those `>= 1` (step 0 of a
/// remainder mission is behind it) that a path of the mission can reach.
fn targets<'a>(m: &Mission, steps: &'a [u16]) -> impl Iterator<Item = u16> + 'a {
    let cap = m.path_capacity();
    steps
        .iter()
        .copied()
        .filter(move |&s| s >= 1 && (s as usize) < cap)
}

/// Whether UAV `u` can fly `steps` moves at all (one straight move each, the cheapest).
fn can_fly(m: &Mission, u: usize, steps: u16) -> bool {
    steps as f32 * m.moves().straight() <= m.uav_budget(u)
}

/// Checks, before a search, that the global rendezvous of `m` can be met
/// (SPEC section 9): every two UAVs have a usable link in the same cell at
/// their altitude difference, and some cell, or some meeting area (module
/// docs), can be reached at exactly the first rendezvous step by every UAV
/// with a fixed start cell that can fly that many moves (the others can
/// start anywhere, or are not in the mission then). Later rendezvous can
/// then be met from the first one's meeting. A mission without rendezvous
/// (or with one UAV) passes.
///
/// Errors: [`Error::RendezvousUnmeetable`] naming the first rendezvous step
/// (absolute) and, for a link too short, the two UAVs.
pub fn check_rendezvous(m: &Mission, s: &mut AttractionScratch) -> Result<()> {
    let Some(s1) = targets(m, m.rendezvous_steps()).next() else {
        return Ok(());
    };
    let n = m.n_uavs().min(MAX_AGENTS);
    if n < 2 {
        return Ok(());
    }
    let step = m.s0().saturating_add(s1);
    for a in 0..n {
        for b in (a + 1)..n {
            let (Some(i), Some(j)) = (m.uav_agent(a), m.uav_agent(b)) else {
                continue;
            };
            let d = m.offset_distance_m(0, 0, m.level_diff(i, j));
            if m.link().csi(d) < 0.0 {
                return Err(Error::RendezvousUnmeetable {
                    step,
                    uavs: Some((a as u8, b as u8)),
                });
            }
        }
    }
    let mut fixed: Vec<Cell, MAX_AGENTS> = Vec::new();
    for u in 0..n {
        if let Some(c) = m.uav_agent(u).and_then(|i| m.agents()[i].cell) {
            if can_fly(m, u, s1) {
                let _ = fixed.push(c);
            }
        }
    }
    if fixed.len() >= 2
        && s.first_meeting(m, &fixed, s1).is_none()
        && s.area_meeting(m, &fixed, s1, meeting_radius_q(m)).is_none()
    {
        return Err(Error::RendezvousUnmeetable { step, uavs: None });
    }
    Ok(())
}

/// Draws a valid cell with probability proportional to POC (uniformly when the map is all zero).
fn draw_start<R: Rng + ?Sized>(m: &Mission, rng: &mut R) -> Cell {
    let g = m.grid();
    let u = unit(rng);
    let total = m.poc_total();
    let mut last_valid = 0;
    if total > 0.0 {
        let target = u * total;
        let mut cum = 0.0f32;
        for c in 0..g.len() as Cell {
            if !g.is_valid(c) {
                continue;
            }
            last_valid = c;
            cum += m.poc(c);
            if cum > target {
                return c;
            }
        }
        return last_valid;
    }
    let k = ((u * g.n_valid() as f32) as usize).min(g.n_valid() - 1);
    let mut seen = 0;
    for c in 0..g.len() as Cell {
        if g.is_valid(c) {
            if seen == k {
                return c;
            }
            seen += 1;
            last_valid = c;
        }
    }
    last_valid
}

/// The first move from `cur` towards the most attractive cell (SPEC section
/// 11): the next cell and the move's direction, `None` when there is none.
fn attraction_move(m: &Mission, s: &mut AttractionScratch, cur: Cell) -> Option<(Cell, u8)> {
    let g = m.grid();
    let comp = s.component[(cur as usize).min(MAX_CELLS - 1)];
    let target = most_attractive(m, s, cur, |c, component| c != cur && component == comp)?;
    // The first move of the shortest path (SPEC 10's search), by a search
    // that settles the cells of the shortest paths only.
    let next = first_move(g, &|c| g.is_valid(c), cur, target, &mut s.route)?;
    let dir = g.move_direction(cur, next)?;
    Some((next, dir))
}

/// Where a UAV of the walk is.
struct Walker {
    energy: f32,
    heading: Option<u8>,
    /// It could not move in time for the next rendezvous: its path ends.
    stopped: bool,
}

/// Builds the attraction start of SPEC section 11 into `plan`: start cells
/// (fixed or drawn by POC), then round-robin moves towards the most
/// attractive cell while the battery allows. With global rendezvous (and two
/// UAVs or more) the walk meets every rendezvous in one cell (module docs).
pub fn initial_plan<R: Rng + ?Sized>(
    m: &Mission,
    rng: &mut R,
    plan: &mut Plan,
    s: &mut AttractionScratch,
) {
    walk_plan(m, rng, plan, s, m.rendezvous_steps(), true);
}

/// The attraction start of [`initial_plan`] in its rendezvous form with the
/// meeting steps `rv` (ascending, steps of `m`) instead of the mission's
/// global rendezvous: with two UAVs or more, every UAV that can fly that far
/// is in one cell with the others at each of `rv` (module docs), then the
/// plain walk. A replan's meeting starts (README, "Replanning with a small
/// budget"); with `rv` empty it is the plain attraction start.
pub fn meeting_plan<R: Rng + ?Sized>(
    m: &Mission,
    rng: &mut R,
    plan: &mut Plan,
    s: &mut AttractionScratch,
    rv: &[u16],
) {
    walk_plan(m, rng, plan, s, rv, false);
}

/// [`meeting_plan`]; with `areas` (the mission's global rendezvous, which
/// must be met), a first rendezvous no cell can gather the UAVs for is met
/// in a meeting area instead (module docs).
fn walk_plan<R: Rng + ?Sized>(
    m: &Mission,
    rng: &mut R,
    plan: &mut Plan,
    s: &mut AttractionScratch,
    rv: &[u16],
    areas: bool,
) {
    let g = m.grid();
    s.build_decay(g);
    let poc_max = m
        .poc_map()
        .iter()
        .fold(0.0f32, |a, &p| if p > a { p } else { a });
    s.gain_max = m.sensor().gain(0, poc_max);
    s.label_components(m);
    s.visits[..g.len()].fill(0);
    s.refresh_block_bounds(m);
    plan.paths.clear();
    let n = m.n_uavs();
    let mut walkers: Vec<Walker, { crate::MAX_AGENTS }> = Vec::new();
    let mut starts: Vec<Cell, { crate::MAX_AGENTS }> = Vec::new();
    let mut drawn = [false; MAX_AGENTS];
    for u in 0..n {
        let fixed = m.uav_agent(u).and_then(|i| m.agents()[i].cell);
        let start = match fixed {
            Some(c) => c,
            None => draw_start(m, rng),
        };
        if let Some(d) = drawn.get_mut(u) {
            *d = fixed.is_none();
        }
        let _ = starts.push(start);
        let _ = walkers.push(Walker {
            energy: 0.0,
            heading: m.uav_heading(u),
            stopped: false,
        });
    }
    let mut meetings: Vec<Meeting, MAX_MEETINGS> = Vec::new();
    let rendezvous = n >= 2 && targets(m, rv).next().is_some();
    if rendezvous {
        first_meeting_cell(m, s, rv, &mut starts, &drawn, areas, &mut meetings);
    }
    for &start in starts.iter() {
        let mut p = Path::new();
        let _ = p.push(start);
        let _ = plan.paths.push(p);
        s.visit(m, start);
    }
    if rendezvous {
        meeting_walk(m, s, rv, plan, &mut walkers, &mut meetings);
    } else {
        plain_walk(m, s, plan, &mut walkers);
    }
}

/// The plain attraction walk (SPEC section 11), until no UAV can move in a whole round.
fn plain_walk(m: &Mission, s: &mut AttractionScratch, plan: &mut Plan, walkers: &mut [Walker]) {
    let cap = m.path_capacity();
    loop {
        let mut moved = false;
        for (u, wk) in walkers.iter_mut().enumerate() {
            let path = &plan.paths[u];
            if path.len() >= cap {
                continue;
            }
            let cur = path[path.len() - 1];
            let Some((next, dir)) = attraction_move(m, s, cur) else {
                continue;
            };
            let e = wk.energy + m.moves().cost(wk.heading, dir);
            if e > m.uav_budget(u) {
                continue;
            }
            wk.energy = e;
            wk.heading = Some(dir);
            let _ = plan.paths[u].push(next);
            s.visit(m, next);
            moved = true;
        }
        if !moved {
            break;
        }
    }
}

/// Chooses the meeting cell of the first rendezvous step into `meetings`
/// (module docs), over the UAVs that can fly that many moves. If the drawn
/// start cells leave no common cell in reach, every UAV with a drawn start
/// starts at the first such UAV's fixed start cell (or UAV 0's) instead. Nothing is pushed when even that fails (a mission
/// [`check_rendezvous`] rejects).
fn first_meeting_cell(
    m: &Mission,
    s: &mut AttractionScratch,
    rv: &[u16],
    starts: &mut [Cell],
    drawn: &[bool; MAX_AGENTS],
    areas: bool,
    meetings: &mut Vec<Meeting, MAX_MEETINGS>,
) {
    let Some(s1) = targets(m, rv).next() else {
        return;
    };
    // Only the UAVs that can fly s1 moves take part (the others are not in
    // the mission then).
    let flyers = |starts: &[Cell]| -> Vec<Cell, MAX_AGENTS> {
        let mut v = Vec::new();
        for (u, &c) in starts.iter().enumerate() {
            if can_fly(m, u, s1) {
                let _ = v.push(c);
            }
        }
        v
    };
    let mut cell = s.first_meeting(m, &flyers(starts), s1);
    if cell.is_none() {
        let anchor = (0..starts.len())
            .find(|&u| !drawn[u.min(MAX_AGENTS - 1)] && can_fly(m, u, s1))
            .map_or(starts[0], |u| starts[u]);
        for (u, c) in starts.iter_mut().enumerate() {
            if drawn[u.min(MAX_AGENTS - 1)] {
                *c = anchor;
            }
        }
        cell = s.first_meeting(m, &flyers(starts), s1);
    }
    let mut q = 0;
    if cell.is_none() && areas {
        q = meeting_radius_q(m);
        cell = s.area_meeting(m, &flyers(starts), s1, q);
    }
    if let Some(c) = cell {
        let _ = meetings.push(Meeting {
            step: s1,
            cell: c,
            q,
        });
    }
}

/// A meeting of the start: at step `step`, in cell `cell` (`q` = 0) or in
/// its meeting area of squared radius `q` ([`area_cells`]).
#[derive(Clone, Copy)]
struct Meeting {
    step: u16,
    cell: Cell,
    q: u32,
}

/// The meeting of step `step` after a meeting in an area, at step
/// `prev_step`: chosen as the first one is, from where the UAVs of the walk
/// are (those `moving`, at `prev_step`): one cell if they can gather in
/// one, else an area of squared radius `q`.
#[allow(clippy::too_many_arguments)]
fn next_area_meeting(
    m: &Mission,
    s: &mut AttractionScratch,
    plan: &Plan,
    moving: &[bool; MAX_AGENTS],
    prev_step: u16,
    step: u16,
    q: u32,
) -> Option<Meeting> {
    let cap = m.path_capacity();
    let mut at: Vec<Cell, MAX_AGENTS> = Vec::new();
    for (p, &moves) in plan.paths.iter().zip(moving) {
        if moves && p.len() < cap && p.len() == prev_step as usize + 1 {
            let _ = at.push(p[p.len() - 1]);
        }
    }
    let gap = step.saturating_sub(prev_step);
    if let Some(cell) = s.first_meeting(m, &at, gap) {
        return Some(Meeting { step, cell, q: 0 });
    }
    let cell = s.area_meeting(m, &at, gap, q)?;
    Some(Meeting { step, cell, q })
}

/// The meeting cell of rendezvous step `step` after the meeting at `prev` at
/// step `prev_step`: the most attractive cell from `prev` among those reachable
/// in exactly `step - prev_step` moves (ties: the lowest index).
fn next_meeting_cell(
    m: &Mission,
    s: &mut AttractionScratch,
    prev: Cell,
    prev_step: u16,
    step: u16,
) -> Option<Cell> {
    s.parity_walks(m, prev);
    let gap = step.saturating_sub(prev_step);
    let s: &AttractionScratch = s;
    most_attractive(m, s, prev, |c, _| s.reaches(c, gap))
}

/// The cell of highest attraction `pod * (1 - pod)^k * POC(c) * exp(-0.1 *
/// dist / cell_m)` seen from `from` among the cells `c` for which
/// `eligible(c, component of c)` holds (ties: the lowest index); `None` when
/// none is. Rows outward from `from`'s row, each over its cells, the
/// distance's decay by offset; it stops at the first row distance whose
/// bound `gain_max * decay[dy * width]` is below the best found (no farther
/// cell can reach it: every gain is at most `gain_max`, every decay of a
/// farther row at most that entry, and f32 products of non-negative values
/// are monotone), and within a row skips a block of cells whose bound
/// `block_gain_max * decay` at its nearest column is below it, so the choice
/// is that of a scan of every cell.
fn most_attractive(
    m: &Mission,
    s: &AttractionScratch,
    from: Cell,
    eligible: impl Fn(Cell, u16) -> bool,
) -> Option<Cell> {
    let g = m.grid();
    let (w, n) = (g.width() as usize, g.len().min(MAX_CELLS));
    if w == 0 {
        return None;
    }
    let (fx, fy) = (g.xy(from).0 as usize, g.xy(from).1 as usize);
    let (sensor, poc) = (m.sensor(), m.poc_map());
    let h = n / w;
    // The best attraction so far and its cell (`u32::MAX`: none).
    let mut best = (f32::NEG_INFINITY, u32::MAX);
    let blocks = w.div_ceil(BLOCK_CELLS);
    // Blocks may be skipped: every gain of a block is at most its bound and
    // every decay of its cells at most that of its nearest column.
    let by_block = BLOCKS_ON && s.rows_bounded && s.cols_bounded;
    let row_scan = |y: usize, dy: usize, best: &mut (f32, u32)| {
        let row = y * w;
        // The decay of this row's offsets `|dy| * width + |dx|`.
        let decay = &s.decay[dy * w..dy * w + w];
        let (comp, visits, p) = (
            &s.component[row..row + w],
            &s.visits[row..row + w],
            &poc[row..row + w],
        );
        let consider = |x: usize, best: &mut (f32, u32)| {
            let d = decay.get(x.abs_diff(fx)).copied().unwrap_or(0.0);
            let a = sensor.gain(visits[x], p[x]) * d;
            let c = (row + x) as u32;
            if (a > best.0 || (a == best.0 && c < best.1)) && eligible(c as Cell, comp[x]) {
                *best = (a, c);
            }
        };
        if !BLOCKS_ON {
            // Bare metal, `small`: the plain scan of the row.
            for x in 0..w {
                consider(x, best);
            }
            return;
        }
        // Without bounds (a grid narrower than a block, a decay whose rows
        // do not bound the farther ones or do not fall with `dx`): the whole
        // row as one block.
        let (n_blocks, block) = if by_block {
            (blocks, BLOCK_CELLS)
        } else {
            (1, w)
        };
        for b in 0..n_blocks {
            let (x0, x1) = (b * block, ((b + 1) * block).min(w));
            if by_block {
                // The block's nearest column to `from`'s.
                let dx = match fx {
                    f if f < x0 => x0 - f,
                    f if f >= x1 => f - (x1 - 1),
                    _ => 0,
                };
                let bound = s
                    .block_gain_max
                    .get(y * blocks + b)
                    .copied()
                    .unwrap_or(f32::INFINITY)
                    * decay.get(dx).copied().unwrap_or(f32::INFINITY);
                // Below the best: no cell of the block can hold it, nor tie.
                if bound < best.0 {
                    continue;
                }
            }
            for x in x0..x1 {
                consider(x, best);
            }
        }
    };
    for dy in 0..h.max(fy + 1) {
        if s.rows_bounded && s.gain_max * s.decay[(dy * w).min(MAX_CELLS - 1)] < best.0 {
            break;
        }
        if dy <= fy {
            row_scan(fy - dy, dy, &mut best);
        }
        if dy > 0 && fy + dy < h {
            row_scan(fy + dy, dy, &mut best);
        }
    }
    (best.1 != u32::MAX).then_some(best.1 as Cell)
}

/// The walk that meets every rendezvous (module docs).
fn meeting_walk(
    m: &Mission,
    s: &mut AttractionScratch,
    rv: &[u16],
    plan: &mut Plan,
    walkers: &mut [Walker],
    meetings: &mut Vec<Meeting, MAX_MEETINGS>,
) {
    let g = m.grid();
    let cap = m.path_capacity();
    let last = targets(m, rv).last().unwrap_or(0);
    // The reserve kept per step: a move after a U-turn, straight or diagonal.
    let per_step = m.moves().cost(Some(4), 0);
    let per_diagonal = m.moves().cost(Some(5), 1);
    // Index in `meetings` of the cell `s.walk` holds the walks from.
    let mut loaded: Option<usize> = None;
    loop {
        let mut moved = false;
        // Who still moves as the round starts (a meeting after one in an
        // area is chosen from where they are; the first walker of a round
        // chooses it, before anybody moved or stopped in it).
        let moving: [bool; MAX_AGENTS] =
            core::array::from_fn(|v| walkers.get(v).is_some_and(|w| !w.stopped));
        for (u, wk) in walkers.iter_mut().enumerate() {
            let path = &plan.paths[u];
            if path.len() >= cap || wk.stopped {
                continue;
            }
            let cur = path[path.len() - 1];
            let t = (path.len() - 1) as u16;
            let budget = m.uav_budget(u);
            // The next rendezvous and its meeting cell (chosen when first needed).
            let next_target = targets(m, rv).find(|&st| st > t);
            let meeting = match next_target {
                None => None,
                Some(st) => {
                    let k = meetings.iter().position(|mt| mt.step == st);
                    let k = match k {
                        Some(k) => Some(k),
                        None => meetings.last().copied().and_then(|prev| {
                            let next = if prev.q == 0 {
                                let cell = next_meeting_cell(m, s, prev.cell, prev.step, st)?;
                                Meeting {
                                    step: st,
                                    cell,
                                    q: 0,
                                }
                            } else {
                                next_area_meeting(m, s, plan, &moving, prev.step, st, prev.q)?
                            };
                            loaded = None;
                            meetings.push(next).ok()?;
                            Some(meetings.len() - 1)
                        }),
                    };
                    k.map(|k| (k, st, meetings[k].cell))
                }
            };
            let Some((k, st, cell)) = meeting else {
                // After the last rendezvous (or none can be met): the plain walk.
                let Some((next, dir)) = attraction_move(m, s, cur) else {
                    continue;
                };
                let e = wk.energy + m.moves().cost(wk.heading, dir);
                if e > budget {
                    continue;
                }
                wk.energy = e;
                wk.heading = Some(dir);
                let _ = plan.paths[u].push(next);
                s.visit(m, next);
                moved = true;
                continue;
            };
            if loaded != Some(k) {
                s.area_walks(m, cell, meetings[k].q);
                loaded = Some(k);
            }
            // After the move: `left` moves to the meeting, and the energy of a
            // straight move after a right-angle turn kept per step up to the
            // last rendezvous.
            let left = st - t - 1;
            let (mx, my) = g.xy(cell);
            let keeps = |nb: Cell, e: f32| {
                let (x, y) = g.xy(nb);
                let diagonals = x.abs_diff(mx).min(y.abs_diff(my)).min(left);
                let reserve = diagonals as f32 * per_diagonal
                    + last.saturating_sub(t + 1 + diagonals) as f32 * per_step;
                e + reserve <= budget
            };
            let mut choice = None;
            if let Some((next, dir)) = attraction_move(m, s, cur) {
                let e = wk.energy + m.moves().cost(wk.heading, dir);
                if s.reaches(next, left) && keeps(next, e) {
                    choice = Some((next, dir, e));
                }
            }
            if choice.is_none() {
                // The neighbour of highest gain that keeps the meeting in reach
                // and the reserve; if none keeps the reserve, the cheapest
                // (ties: the first neighbour).
                let mut best: Option<(bool, f32, Cell, u8, f32)> = None;
                for nb in g.neighbours(cur) {
                    if !s.reaches(nb, left) {
                        continue;
                    }
                    let Some(dir) = g.move_direction(cur, nb) else {
                        continue;
                    };
                    let e = wk.energy + m.moves().cost(wk.heading, dir);
                    if e > budget {
                        continue;
                    }
                    let kept = keeps(nb, e);
                    let gain = if kept {
                        m.sensor().gain(s.visits[nb as usize], m.poc(nb))
                    } else {
                        -e
                    };
                    if best.is_none_or(|(bk, bg, ..)| (kept && !bk) || (kept == bk && gain > bg)) {
                        best = Some((kept, gain, nb, dir, e));
                    }
                }
                choice = best.map(|(_, _, nb, dir, e)| (nb, dir, e));
            }
            let Some((next, dir, e)) = choice else {
                wk.stopped = true;
                continue;
            };
            wk.energy = e;
            wk.heading = Some(dir);
            let _ = plan.paths[u].push(next);
            s.visit(m, next);
            moved = true;
        }
        if !moved {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    extern crate std;

    use super::*;
    use crate::mission::{MissionBuilder, PocSource};
    use std::boxed::Box;

    /// xorshift64*, the test's own stream.
    fn next(s: &mut u64) -> u64 {
        *s ^= *s >> 12;
        *s ^= *s << 25;
        *s ^= *s >> 27;
        s.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// The choice of SPEC 11 by a scan of every cell in index order: the
    /// highest attraction among the eligible cells, the first on ties.
    fn every_cell(m: &Mission, s: &AttractionScratch, from: Cell, comp: u16) -> Option<Cell> {
        let g = m.grid();
        let w = g.width() as usize;
        let (fx, fy) = g.xy(from);
        let mut best: Option<(f32, Cell)> = None;
        for c in 0..g.len() as Cell {
            if c == from || s.component[c as usize] != comp {
                continue;
            }
            let (x, y) = g.xy(c);
            let off = fy.abs_diff(y) as usize * w + fx.abs_diff(x) as usize;
            let a = m.sensor().gain(s.visits[c as usize], m.poc(c)) * s.decay[off];
            if best.is_none_or(|(b, _)| a > b) {
                best = Some((a, c));
            }
        }
        best.map(|b| b.1)
    }

    /// The row-by-row scan that stops early chooses what the scan of every
    /// cell chooses: random grids, invalid cells, maps (uniform, so with
    /// many ties, and tabulated), visit counts and UAV cells.
    #[test]
    fn most_attractive_equals_a_scan_of_every_cell() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut m = Box::new(Mission::new());
        let mut s = Box::new(AttractionScratch::new());
        let mut plan = Box::new(Plan::new());
        let mut rng = crate::plan::anneal::chain_rng(1, 0);
        let mut built = 0;
        // Under Miri (tests/miri.sh) a few cases: 300 take hours there.
        let (cases, min_built) = if cfg!(miri) { (4, 1) } else { (300, 251) };
        // Up to 40 cells wide where the capacity allows (three blocks of
        // `most_attractive`'s bounds in a row), else 16.
        let widths = if MAX_CELLS >= 40 * 16 { 40 } else { 16 };
        for case in 0..cases {
            let w = 1 + (next(&mut seed) % widths) as u16;
            let h = 1 + (next(&mut seed) % 16) as u16;
            let n = w as usize * h as usize;
            let mut valid = [true; 640];
            for v in valid[..n].iter_mut() {
                *v = next(&mut seed) % 5 != 0;
            }
            valid[0] = true;
            let mut values = [0.0f32; 640];
            for v in values[..n].iter_mut() {
                *v = (next(&mut seed) % 1000) as f32;
            }
            let mut b = MissionBuilder::new(w, h, 100.0 + (next(&mut seed) % 300) as f32);
            b.valid = Some(&valid[..n]);
            b.poc = if case % 2 == 0 {
                PocSource::Uniform { total: 0.6 }
            } else {
                PocSource::Table {
                    values: &values[..n],
                    total: Some(0.8),
                }
            };
            b.uav().unwrap();
            if b.build_into(&mut m).is_err() {
                continue;
            }
            built += 1;
            // The scratch's tables as a walk leaves them: a start, then visits.
            initial_plan(&m, &mut rng, &mut plan, &mut s);
            // The block bounds as the walk's visits kept them, then bounds
            // made afresh for other visits.
            for fresh in [false, true] {
                if fresh {
                    for c in 0..n {
                        s.visits[c] =
                            (next(&mut seed) % 4) as u16 * u16::from(next(&mut seed) % 3 == 0);
                    }
                    s.refresh_block_bounds(&m);
                }
                for from in 0..n as Cell {
                    if !m.grid().is_valid(from) {
                        continue;
                    }
                    let comp = s.component[from as usize];
                    let fast = most_attractive(&m, &s, from, |c, k| c != from && k == comp);
                    assert_eq!(
                        fast,
                        every_cell(&m, &s, from, comp),
                        "case {case}, {w} x {h}, from {from}, fresh bounds {fresh}"
                    );
                }
            }
        }
        assert!(built >= min_built, "only {built} of {cases} missions built");
    }
}
