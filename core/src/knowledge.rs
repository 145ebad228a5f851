//! What each agent knows (SPEC section 5): the visit-count tables `HC` and
//! their simultaneous exchange (SPEC section 7). The mission (a remainder
//! mission's known visits), the evaluator and the message encodings share
//! this type, so it has its own module, which depends on none of them.

use crate::capacity::{MAX_AGENTS, MAX_CELLS};
use crate::grid::Cell;

/// Cells of one run of [`Knowledge::exchange`]: its copy of the counts
/// before the exchange is `MAX_AGENTS` runs (1 KiB on the stack at the
/// default capacity, 256 B with `small`).
const EXCHANGE_RUN: usize = 64;
const _: () = assert!(
    MAX_AGENTS.is_power_of_two() && MAX_AGENTS < 32,
    "an agent index is masked into the runs; a team's mask fits a u32"
);

/// What each agent knows: `hc[i][n][c]` = visits of agent `n` to cell `c` as
/// far as agent `i` knows (SPEC section 5), saturating at 255. 1 MiB at the
/// default capacity (16 agents x 16 x 4096 cells), 4 KiB with `small`.
#[derive(Clone)]
pub struct Knowledge {
    /// `hc[i][n][c]`.
    pub hc: [[[u8; MAX_CELLS]; MAX_AGENTS]; MAX_AGENTS],
}

impl Default for Knowledge {
    fn default() -> Self {
        Knowledge::new()
    }
}

impl Knowledge {
    /// Nobody knows anything.
    #[inline(always)]
    pub const fn new() -> Knowledge {
        Knowledge {
            hc: [[[0; MAX_CELLS]; MAX_AGENTS]; MAX_AGENTS],
        }
    }

    /// Forgets everything.
    pub fn clear(&mut self) {
        for t in self.hc.iter_mut() {
            for row in t.iter_mut() {
                row.fill(0);
            }
        }
    }

    /// `v(i, c)`: visits of cell `c` that agent `i` knows of, by anybody.
    pub fn known_visits(&self, i: usize, c: Cell, n_agents: usize) -> u16 {
        let c = (c as usize).min(MAX_CELLS - 1);
        self.hc[i]
            .iter()
            .take(n_agents)
            .map(|row| row[c] as u16)
            .sum()
    }

    /// Simultaneous exchange (SPEC section 7): agent `i` takes, for every `n`
    /// and `c`, the max of its own count and those its partners (`partners[i]`,
    /// a bit mask) held before this exchange.
    pub fn exchange(&mut self, partners: &[u32], cells: usize) {
        let a = partners.len().min(MAX_AGENTS);
        let agents = (1u32 << a) - 1;
        if partners.iter().take(a).all(|&p| p & agents == 0) {
            return;
        }
        let cells = cells.min(MAX_CELLS);
        // The counts before the exchange, a run of cells at a time (a bounded
        // copy on the stack), then each agent's row folded with its
        // partners' ([`fold_max`]; a max of counts in any order is the same
        // count).
        let mut before = [[0u8; EXCHANGE_RUN]; MAX_AGENTS];
        for nn in 0..a {
            let mut lo = 0;
            while lo < cells {
                let hi = (lo + EXCHANGE_RUN).min(cells);
                for (b, t) in before.iter_mut().zip(self.hc.iter()).take(a) {
                    b[..hi - lo].copy_from_slice(&t[nn][lo..hi]);
                }
                for (i, &p) in partners.iter().enumerate().take(a) {
                    let mut p = p & agents;
                    while p != 0 {
                        let j = p.trailing_zeros() as usize;
                        p &= p - 1;
                        let theirs = &before[j & (MAX_AGENTS - 1)][..hi - lo];
                        fold_max(&mut self.hc[i][nn][lo..hi], theirs);
                    }
                }
                lo = hi;
            }
        }
    }
}

/// `mine[c] = max(mine[c], theirs[c])` over the shorter of the two: a max
/// without a branch, one loop the compiler vectorises (the exchange's and a
/// received snapshot's merge, [`crate::wire::merge_into`]).
#[inline]
pub(crate) fn fold_max(mine: &mut [u8], theirs: &[u8]) {
    for (m, &t) in mine.iter_mut().zip(theirs) {
        *m = (*m).max(t);
    }
}

#[cfg(test)]
mod tests {
    use super::Knowledge;
    use crate::capacity::MAX_CELLS;

    /// Agents 0 - 1 - 2 in a line (0 and 2 not partners) over 150 cells
    /// (runs of 64, 64 and 22): each takes the max of its own and its
    /// partners' counts as they were before the exchange, so 2's counts
    /// reach 1 but not 0 in one exchange; agent 3, without partners, keeps
    /// its own. Worked out cell by cell from SPEC 7.
    #[test]
    fn an_exchange_takes_the_partners_counts_from_before_it() {
        let cells = 150.min(MAX_CELLS);
        let mut k = Knowledge::new();
        // Agent i's count of agent n's visits of cell c: (i + 1) * (c % 5) in
        // row n = i (its own visits); agent 2 alone knows row 3 (7 everywhere).
        for i in 0..4 {
            for c in 0..cells {
                k.hc[i][i][c] = ((i + 1) * (c % 5)) as u8;
            }
        }
        for c in 0..cells {
            k.hc[2][3][c] = 7;
        }
        // A count past the cells given (the grid's), which no exchange reads.
        if cells < MAX_CELLS {
            k.hc[2][2][cells] = 9;
        }
        k.exchange(&[0b010, 0b101, 0b010, 0], cells);
        for c in 0..cells {
            let own = |i: usize| ((i + 1) * (c % 5)) as u8;
            // Agent 0: its own row 0, agent 1's row 1; nothing of rows 2, 3.
            assert_eq!(
                [k.hc[0][0][c], k.hc[0][1][c], k.hc[0][2][c], k.hc[0][3][c]],
                [own(0), own(1), 0, 0],
                "agent 0, cell {c}"
            );
            // Agent 1: rows 0, 1, 2 and agent 2's row 3.
            assert_eq!(
                [k.hc[1][0][c], k.hc[1][1][c], k.hc[1][2][c], k.hc[1][3][c]],
                [own(0), own(1), own(2), 7],
                "agent 1, cell {c}"
            );
            // Agent 2: agent 1's row 1 and its own rows; not agent 0's.
            assert_eq!(
                [k.hc[2][0][c], k.hc[2][1][c], k.hc[2][2][c], k.hc[2][3][c]],
                [0, own(1), own(2), 7],
                "agent 2, cell {c}"
            );
            assert_eq!(
                [k.hc[3][0][c], k.hc[3][1][c], k.hc[3][2][c], k.hc[3][3][c]],
                [0, 0, 0, own(3)],
                "agent 3, cell {c}"
            );
        }
        // Past the cells given, nothing moved.
        if cells < MAX_CELLS {
            assert_eq!((k.hc[1][2][cells], k.hc[2][2][cells]), (0, 9));
        }
    }
}
