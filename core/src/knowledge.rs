//! What each agent knows (SPEC section 5): the visit-count tables `HC` and
//! their simultaneous exchange (SPEC section 7). The mission (a remainder
//! mission's known visits), the evaluator and the message encodings share
//! this type, so it has its own module, which depends on none of them.

use crate::capacity::{MAX_AGENTS, MAX_CELLS};
use crate::grid::Cell;

/// What each agent knows: `hc[i][n][c]` = visits of agent `n` to cell `c` as
/// far as agent `i` knows (SPEC section 5), saturating at 255. 64 KiB at the default capacity.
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
        if partners.iter().all(|&p| p == 0) {
            return;
        }
        for nn in 0..a {
            for c in 0..cells.min(MAX_CELLS) {
                let mut old = [0u8; MAX_AGENTS];
                for (i, o) in old.iter_mut().enumerate().take(a) {
                    *o = self.hc[i][nn][c];
                }
                for i in 0..a {
                    let mut v = old[i];
                    let mut p = partners[i];
                    while p != 0 {
                        let j = p.trailing_zeros() as usize;
                        p &= p - 1;
                        if j < a && old[j] > v {
                            v = old[j];
                        }
                    }
                    self.hc[i][nn][c] = v;
                }
            }
        }
    }
}
