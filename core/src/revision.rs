//! Plan revisions (issue 16; SPEC 11a): how UAVs that replan in separate
//! meetings keep one plan between them without a ground station.
//!
//! Each UAV's path in a plan carries a revision, a `u32` counting the replans
//! that UAV took part in: 0 for the plan the mission started with, and a
//! replan sets each *member's* revision to its previous one + 1. Nothing else
//! changes a revision: a replan never changes a non-member's path (SPEC 11a),
//! so it keeps the non-member's revision. The revision a UAV holds of its own
//! path is always the newest there is (only replans it takes part in make new
//! ones), and a revision `r` of UAV `u`'s path is made by exactly one replan:
//! equal revisions are the same path.
//!
//! Two plans therefore merge path by path, each UAV's newer path (higher
//! revision) winning ([`merge_plans`]); a stale revision (not higher than the
//! one held) is never adopted. Equal revisions whose paths differ are a
//! conflict: the members of one meeting computed different plans (one of them
//! missed a message, so their inputs differed). The merge keeps its own path
//! then and reports the conflict ([`Merge::conflicts`]); [`plan_digest`] lets
//! the members of a meeting compare their plans before they fly them.
//!
//! A path sent as a *delta* ([`crate::wire::PlanDeltaMessage`]) names the revision it
//! replaces (its base) and the step `from` where it starts to differ: a UAV
//! that holds the base rebuilds the new path as its prefix `..from` followed by
//! the cells sent ([`apply_delta`]); `from = 0` is a whole path, which any UAV
//! with an older revision adopts. Any other entry is ignored (the receiver waits
//! for a whole path).

use crate::capacity::{MAX_AGENTS, MAX_STEPS};
use crate::path::{Path, Plan};

/// A path's revision: replans its UAV took part in (0: the mission's first plan).
pub type Revision = u32;

/// The revision of each UAV's path in a plan, in UAV order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Revisions {
    /// UAVs whose revisions are known (`0` for a sender that sent none, e.g. a
    /// knowledge snapshot of format version 2: every revision is then taken as 0).
    pub n: u8,
    /// `rev[u]`: revision of UAV `u`'s path; entries from `n` on are 0.
    pub rev: [Revision; MAX_AGENTS],
}

impl Default for Revisions {
    fn default() -> Self {
        Revisions::new()
    }
}

impl Revisions {
    /// No revision known (every path at revision 0), for statics.
    pub const fn new() -> Revisions {
        Revisions {
            n: 0,
            rev: [0; MAX_AGENTS],
        }
    }

    /// `n` UAVs, every path at revision 0 (a mission's first plan); `n` is
    /// capped at [`MAX_AGENTS`].
    pub const fn initial(n: usize) -> Revisions {
        let n = if n > MAX_AGENTS { MAX_AGENTS } else { n };
        Revisions {
            n: n as u8,
            rev: [0; MAX_AGENTS],
        }
    }

    /// Revision of UAV `u`'s path (0 when unknown or out of range).
    pub fn get(&self, u: usize) -> Revision {
        if u < self.n as usize {
            self.rev.get(u).copied().unwrap_or(0)
        } else {
            0
        }
    }

    /// The known revisions, `n` of them.
    pub fn as_slice(&self) -> &[Revision] {
        &self.rev[..(self.n as usize).min(MAX_AGENTS)]
    }

    /// Advances the revision of every UAV in `members` (bit `u` = UAV `u`) by
    /// one, as a replan those UAVs took part in does; wraps at `u32::MAX`
    /// (4 billion replans of one UAV do not happen in a mission).
    pub fn bump(&mut self, members: u32) {
        for u in 0..(self.n as usize).min(MAX_AGENTS) {
            if members & (1 << u) != 0 {
                self.rev[u] = self.rev[u].wrapping_add(1);
            }
        }
    }
}

/// What a merge did, as bit masks of UAV indices (bit `u` = UAV `u`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Merge {
    /// Paths taken from the other plan (it held a newer revision).
    pub adopted: u32,
    /// Entries ignored: not newer than the revision held (stale or equal), or a
    /// delta whose base is not the revision held, or whose prefix does not fit.
    pub ignored: u32,
    /// Equal revisions with different paths: members of one meeting computed
    /// different plans (a flight meeting keeps the version the UAV sent
    /// itself, else the lowest digest; [`merge_plans`] keeps its own).
    pub conflicts: u32,
}

impl Merge {
    /// Combines two merges' masks.
    pub fn or(self, o: Merge) -> Merge {
        Merge {
            adopted: self.adopted | o.adopted,
            ignored: self.ignored | o.ignored,
            conflicts: self.conflicts | o.conflicts,
        }
    }
}

/// Merges plan `theirs` (revisions `their_rev`) into `mine` (revisions
/// `my_rev`): every UAV path whose revision in `theirs` is higher than in
/// `mine` is copied over with its revision; every other path stays. Only the
/// UAVs both plans have (and both revision lists know) take part.
pub fn merge_plans(
    mine: &mut Plan,
    my_rev: &mut Revisions,
    theirs: &Plan,
    their_rev: &Revisions,
) -> Merge {
    let n = mine
        .paths
        .len()
        .min(theirs.paths.len())
        .min(my_rev.n as usize)
        .min(their_rev.n as usize)
        .min(MAX_AGENTS);
    let mut out = Merge::default();
    for u in 0..n {
        let bit = 1u32 << u;
        let (r_mine, r_theirs) = (my_rev.rev[u], their_rev.rev[u]);
        if r_theirs > r_mine {
            crate::path::copy_path(&mut mine.paths[u], &theirs.paths[u]);
            my_rev.rev[u] = r_theirs;
            out.adopted |= bit;
        } else if r_theirs == r_mine && mine.paths[u] != theirs.paths[u] {
            out.conflicts |= bit;
        }
    }
    out
}

/// One UAV's entry of a plan delta: its path at `revision`, given from step
/// `from` on, replacing the path at revision `base` (see the module docs).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PathDelta {
    /// UAV index (counting UAVs only).
    pub uav: u8,
    /// The revision of the path sent.
    pub revision: Revision,
    /// The revision it replaces (below `revision`); a receiver rebuilding the
    /// path does not use it when `from` is 0 (a whole path), a flight meeting
    /// ranking entries of one path does ([`crate::flight`]).
    pub base: Revision,
    /// First step sent; the path's steps `..from` are the base path's.
    pub from: u16,
    /// The path's cells from step `from` on (a whole path, `from = 0`, is not empty).
    pub cells: Path,
}

/// How [`apply_delta`] would treat one entry against the revision held.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DeltaFit {
    /// Newer, and a whole path or a delta on the base held: adopt it.
    Adopt,
    /// The same revision as held (the same path, unless the plans conflict).
    Same,
    /// Older than the revision held: never adopted.
    Stale,
    /// Newer, but a delta on a base this UAV does not hold (or a prefix longer
    /// than the path held): wait for a whole path.
    NeedsWhole,
}

/// How entry `d` fits the path `path` held at revision `held`.
pub fn delta_fit(d: &PathDelta, path: &Path, held: Revision) -> DeltaFit {
    if d.revision < held {
        DeltaFit::Stale
    } else if d.revision == held {
        DeltaFit::Same
    } else if d.from == 0 {
        if d.cells.is_empty() {
            DeltaFit::NeedsWhole
        } else {
            DeltaFit::Adopt
        }
    } else if d.base == held
        && d.from as usize <= path.len()
        && d.from as usize + d.cells.len() <= MAX_STEPS
    {
        DeltaFit::Adopt
    } else {
        DeltaFit::NeedsWhole
    }
}

/// Applies one delta entry to `plan` (revisions `revs`): a newer whole path
/// replaces UAV `d.uav`'s path; a newer delta on the base revision held
/// replaces it by its prefix `..from` and the cells sent; anything else
/// changes nothing. An equal revision whose cells differ from the path held is
/// reported as a conflict. Returns what was done for that UAV's bit.
pub fn apply_delta(plan: &mut Plan, revs: &mut Revisions, d: &PathDelta) -> Merge {
    let u = d.uav as usize;
    let mut out = Merge::default();
    if u >= plan.paths.len().min(revs.n as usize).min(MAX_AGENTS) {
        return out;
    }
    let bit = 1u32 << u;
    let held = revs.rev[u];
    let path = &mut plan.paths[u];
    match delta_fit(d, path, held) {
        DeltaFit::Adopt => {
            path.truncate(d.from as usize);
            // Fits: `delta_fit` checked `from + cells <= MAX_STEPS`, or `from` is 0.
            let _ = path.extend_from_slice(&d.cells);
            revs.rev[u] = d.revision;
            out.adopted = bit;
        }
        DeltaFit::Same => {
            let from = (d.from as usize).min(path.len());
            if path[from..] != d.cells[..] {
                out.conflicts = bit;
            }
        }
        DeltaFit::Stale | DeltaFit::NeedsWhole => out.ignored = bit,
    }
    out
}

/// FNV-1a, 64 bits, continued from `h` over `bytes`.
pub(crate) fn fnv1a(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// FNV-1a, 64 bits: offset basis.
pub(crate) const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// FNV-1a, 64 bits, continued from `h` over `cells` (each a u16,
/// little-endian). Not inlined: one copy in flash for its callers (plan
/// digests, a flight meeting's entries).
#[inline(never)]
pub(crate) fn fnv1a_cells(mut h: u64, cells: &[u16]) -> u64 {
    for &c in cells {
        h = fnv1a(h, &c.to_le_bytes());
    }
    h
}

/// A digest of a plan and its revisions, for the members of a meeting to
/// compare the plans they computed (equal plans, equal digests): the 64-bit
/// FNV-1a hash of, little-endian, the number of paths (u16), then per UAV its
/// revision (u32, 0 past `revs.n`), its path length (u16) and its cells (u16 each).
pub fn plan_digest(plan: &Plan, revs: &Revisions) -> u64 {
    let mut h = fnv1a(FNV_OFFSET, &(plan.paths.len() as u16).to_le_bytes());
    for (u, p) in plan.paths.iter().enumerate() {
        h = fnv1a(h, &revs.get(u).to_le_bytes());
        h = fnv1a(h, &(p.len() as u16).to_le_bytes());
        h = fnv1a_cells(h, p);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(paths: &[&[u16]]) -> Plan {
        Plan::from_slices(paths).unwrap()
    }

    fn revs(r: &[u32]) -> Revisions {
        let mut v = Revisions::initial(r.len());
        v.rev[..r.len()].copy_from_slice(r);
        v
    }

    fn delta(uav: u8, revision: u32, base: u32, from: u16, cells: &[u16]) -> PathDelta {
        PathDelta {
            uav,
            revision,
            base,
            from,
            cells: Path::from_slice(cells).unwrap(),
        }
    }

    #[test]
    fn newer_paths_win_and_equal_ones_are_checked() {
        let mut mine = plan(&[&[0, 1], &[5, 6], &[9]]);
        let mut mr = revs(&[2, 1, 0]);
        let theirs = plan(&[&[0, 2], &[5, 7], &[9, 10]]);
        let tr = revs(&[1, 3, 0]);
        let got = merge_plans(&mut mine, &mut mr, &theirs, &tr);
        // UAV 0: theirs is stale (1 < 2); UAV 1: newer (3 > 1); UAV 2: equal
        // revisions, different paths: a conflict, mine kept.
        assert_eq!(
            got,
            Merge {
                adopted: 0b010,
                ignored: 0,
                conflicts: 0b100
            }
        );
        assert_eq!(mine, plan(&[&[0, 1], &[5, 7], &[9]]));
        assert_eq!(mr.as_slice(), &[2, 3, 0]);
    }

    #[test]
    fn deltas_apply_on_their_base_only() {
        let mut p = plan(&[&[0, 1, 2, 3], &[5, 6]]);
        let mut r = revs(&[4, 1]);
        // From step 2 on, on base 4: prefix 0 1, then 9 10.
        assert_eq!(
            apply_delta(&mut p, &mut r, &delta(0, 5, 4, 2, &[9, 10])).adopted,
            1
        );
        assert_eq!(p.paths[0].as_slice(), &[0, 1, 9, 10]);
        assert_eq!(r.rev[0], 5);
        // On a base not held (3): ignored, waits for a whole path.
        let d = delta(0, 6, 3, 1, &[7]);
        assert_eq!(delta_fit(&d, &p.paths[0], 5), DeltaFit::NeedsWhole);
        assert_eq!(apply_delta(&mut p, &mut r, &d).ignored, 1);
        assert_eq!(p.paths[0].as_slice(), &[0, 1, 9, 10]);
        // A whole path of a newer revision applies whatever the base.
        assert_eq!(
            apply_delta(&mut p, &mut r, &delta(0, 7, 3, 0, &[4])).adopted,
            1
        );
        assert_eq!((p.paths[0].as_slice(), r.rev[0]), (&[4u16][..], 7));
        // Stale: never adopted.
        let d = delta(1, 1, 0, 0, &[8]);
        assert_eq!(delta_fit(&d, &p.paths[1], 1), DeltaFit::Same);
        assert_eq!(apply_delta(&mut p, &mut r, &d).conflicts, 2);
        let d = delta(1, 0, 0, 0, &[8]);
        assert_eq!(delta_fit(&d, &p.paths[1], 1), DeltaFit::Stale);
        assert_eq!(apply_delta(&mut p, &mut r, &d).ignored, 2);
        assert_eq!(p.paths[1].as_slice(), &[5, 6]);
        // A prefix longer than the path held: ignored.
        let d = delta(1, 2, 1, 3, &[8]);
        assert_eq!(delta_fit(&d, &p.paths[1], 1), DeltaFit::NeedsWhole);
        // A UAV outside the plan: nothing.
        assert_eq!(
            apply_delta(&mut p, &mut r, &delta(5, 2, 1, 0, &[8])),
            Merge::default()
        );
    }

    #[test]
    fn bump_advances_members_only() {
        let mut r = revs(&[3, 0, 7]);
        r.bump(0b101);
        assert_eq!(r.as_slice(), &[4, 0, 8]);
        r.bump(1 << 20);
        assert_eq!(r.as_slice(), &[4, 0, 8]);
        assert_eq!(r.get(9), 0);
    }

    #[test]
    fn digest_is_fnv1a_of_the_listed_bytes() {
        let p = plan(&[&[1, 2]]);
        let r = revs(&[3]);
        // 1 path; revision 3; 2 cells; cells 1, 2 (all little-endian).
        let bytes = [1u8, 0, 3, 0, 0, 0, 2, 0, 1, 0, 2, 0];
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        for b in bytes {
            h = (h ^ b as u64).wrapping_mul(0x100_0000_01b3);
        }
        assert_eq!(plan_digest(&p, &r), h);
        assert_ne!(plan_digest(&p, &revs(&[4])), h);
    }
}
