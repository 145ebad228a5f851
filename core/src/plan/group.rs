//! Group replanning (SPEC section 11a; issue 16): some UAVs meet at step
//! `s0` and replan their own rest, keeping faith with the UAVs that are not
//! in the meeting (their owners do not know of the replan).
//!
//! - **Frozen non-members.** The remainder mission holds every flying UAV,
//!   members and non-members, so the new rest is scored with the team it
//!   will fly with. A flying non-member is *frozen*: its whole path is the
//!   current plan's (its budget for the rest is what its planned rest needs,
//!   whatever its state says, and the battery repair never touches it), and
//!   the chains move only members (the move generator draws one member at
//!   random; a tail swap with a frozen UAV does not apply). A non-member
//!   given as lost (`flying: false`, e.g. [`presumed_lost`]) is left out, as
//!   in [`replan`](crate::plan::replan::replan): its path ends at `s0`.
//! - **Commitments** ([`commitments`]): every step `t > s0` at which the
//!   current plan has a usable link ([`Mission::linked`]) between a member
//!   and a flying non-member. That is where the news of the replan travels
//!   on, so it is a constraint of the search, like a mandated rendezvous: a
//!   candidate that loses one (checked for the changed members from their
//!   first changed step) is infeasible, never accepted and never the best.
//!   The current rest keeps every commitment by definition (they are taken
//!   from it, after the battery repair of a member whose energy no longer
//!   suffices: a link its battery cannot reach any more is not a
//!   commitment), so the result keeps them all.
//! - **Chains.** Chain 0 starts from the current rest, as in a replan; with
//!   a non-member present the other chains start from the current rest too,
//!   each with its own random stream, because an attraction start would move
//!   frozen UAVs and break commitments. The best chain wins (ties: the
//!   lowest), so the new plan is never worse, by the score over the rest,
//!   than the current rest. With every flying UAV a member there is nothing
//!   to freeze and no commitment: [`replan_group`] is then
//!   [`replan`](crate::plan::replan::replan), to the bit.
//! - **The loss rule** ([`presumed_lost`]): a member presumes a non-member
//!   lost once [`LOSS_GRACE_STEPS`] (3) committed steps of the pair have
//!   passed since it last heard from it. An exchange at any step resets the
//!   count, so the missed steps are consecutive committed steps without news:
//!   a link that fails once or twice (fading) is not a loss. Only committed
//!   steps count (the non-member is known to be in range there, if it flies
//!   its path); a pair with fewer committed steps left is never presumed lost
//!   by this rule. The lost UAV then goes into the next replan as
//!   `flying: false`: no commitment with it, its unsearched area taken over.

use crate::capacity::{MAX_AGENTS, MAX_STEPS};
use crate::error::{Error, Result};
use crate::evaluate::PlanChange;
use crate::mission::Mission;
use crate::path::Plan;
use crate::plan::anneal::Chain;
use crate::plan::moves::copy_suffix;
use crate::plan::replan::{replan_members, Rendezvous, ReplanOutcome, ReplanScratch};
use crate::plan::{PlannerConfig, Progress};

/// Consecutive committed steps of a pair that may pass without hearing from
/// the non-member before the member presumes it lost ([`presumed_lost`]).
pub const LOSS_GRACE_STEPS: u16 = 3;

/// A meeting of some UAVs at step `s0` (SPEC 11a).
#[derive(Clone, Copy)]
pub struct GroupRendezvous<'a> {
    /// Everything an all-meet replan takes; `states` has one entry per UAV (members
    /// and non-members; a non-member's state is what the plan says, `state_at`,
    /// or `flying: false` when it is presumed lost).
    pub rendezvous: Rendezvous<'a>,
    /// Bit `u` set: UAV `u` is in the meeting and may get a new rest.
    pub members: u32,
}

/// One commitment: at step `step` the plan has a usable link between the
/// member `member` and the non-member `non_member` (UAV indices).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Commitment {
    /// The member (UAV index, counting UAVs only).
    pub member: u8,
    /// The non-member (UAV index, counting UAVs only).
    pub non_member: u8,
    /// The step (absolute, from the start of the mission), after `s0`.
    pub step: u16,
}

/// Words of a bit set over the steps (one bit per step).
const STEP_WORDS: usize = MAX_STEPS.div_ceil(WORD_BITS);

/// Steps of a word of [`Commitments::steps`] (`u32`: the commitments'
/// alignment stays 4, as of their masks).
const WORD_BITS: usize = u32::BITS as usize;

/// The commitments of a meeting ([`commitments`]): for every step and UAV,
/// the mask of UAVs it is committed to at that step (member to non-member
/// and back), and for every UAV the set of its committed steps. Fixed size:
/// one `u32` mask per UAV and step (`MAX_STEPS * MAX_AGENTS` masks: 32 KiB
/// at the default capacity, 1.5 KiB with `small`) and one bit per UAV and
/// step (1 KiB, 48 B with `small`), so every commitment a plan can have
/// fits and no capacity can be exceeded.
#[derive(Clone)]
pub struct Commitments {
    /// The meeting step; commitments are at steps after it.
    pub(crate) s0: u16,
    /// One past the last step with a commitment (0: none).
    pub(crate) end: u16,
    /// The meeting's members (bit per UAV).
    pub(crate) members: u32,
    /// `links[t][u]`, bit `v`: UAVs `u` and `v` are committed at step `t`.
    pub(crate) links: [[u32; MAX_AGENTS]; MAX_STEPS],
    /// `steps[u]`, bit `t`: UAV `u` has a commitment at step `t`
    /// (`links[t][u] != 0`), so a check visits the committed steps only.
    pub(crate) steps: [[u32; STEP_WORDS]; MAX_AGENTS],
}

impl Default for Commitments {
    fn default() -> Self {
        Commitments::new()
    }
}

impl Commitments {
    /// No commitments (usable in a static).
    #[inline(always)]
    pub const fn new() -> Commitments {
        Commitments {
            s0: 0,
            end: 0,
            members: 0,
            links: [[0; MAX_AGENTS]; MAX_STEPS],
            steps: [[0; STEP_WORDS]; MAX_AGENTS],
        }
    }

    /// Removes every commitment.
    pub fn clear(&mut self) {
        let end = (self.end as usize).min(MAX_STEPS);
        for row in self.links[..end].iter_mut() {
            *row = [0; MAX_AGENTS];
        }
        self.steps = [[0; STEP_WORDS]; MAX_AGENTS];
        self.end = 0;
        self.members = 0;
        self.s0 = 0;
    }

    /// The meeting step `s0` (commitments are at steps after it).
    pub fn s0(&self) -> u16 {
        self.s0
    }

    /// The meeting's members (bit `u`: UAV `u`).
    pub fn members(&self) -> u32 {
        self.members
    }

    /// Whether there is no commitment at all.
    pub fn is_empty(&self) -> bool {
        self.iter().next().is_none()
    }

    /// Number of commitments (member, non-member, step).
    pub fn len(&self) -> usize {
        self.iter().count()
    }

    /// Whether UAVs `a` and `b` (either order) are committed at step `step`.
    pub fn linked(&self, a: usize, b: usize, step: u16) -> bool {
        b < 32 && self.partners(a, step) & (1 << b) != 0
    }

    /// The UAVs UAV `u` is committed to at step `step` (bit per UAV).
    pub fn partners(&self, u: usize, step: u16) -> u32 {
        if step >= self.end {
            return 0;
        }
        self.links
            .get(step as usize)
            .and_then(|row| row.get(u))
            .copied()
            .unwrap_or(0)
    }

    /// Every commitment, by step, then member, then non-member.
    pub fn iter(&self) -> impl Iterator<Item = Commitment> + '_ {
        let members = self.members;
        let end = (self.end as usize).min(MAX_STEPS);
        self.links[..end]
            .iter()
            .enumerate()
            .flat_map(move |(t, row)| {
                row.iter().enumerate().flat_map(move |(u, &mask)| {
                    let mask = if members & (1 << u) != 0 { mask } else { 0 };
                    (0..MAX_AGENTS)
                        .filter(move |&v| mask & (1 << v) != 0)
                        .map(move |v| Commitment {
                            member: u as u8,
                            non_member: v as u8,
                            step: t as u16,
                        })
                })
            })
    }

    /// The steps from `from` on at which UAV `u` has a commitment, in
    /// increasing order (none for a UAV index without one).
    pub(crate) fn steps_from(&self, u: usize, from: usize) -> CommittedSteps<'_> {
        let words = self.steps.get(u).map_or(&[][..], |w| &w[..]);
        let w = from / WORD_BITS;
        let bits = words
            .get(w)
            .map_or(0, |&word| word & (u32::MAX << (from % WORD_BITS)));
        CommittedSteps { words, w, bits }
    }

    /// Committed steps of the pair `(member, non_member)` in `(after, upto]`.
    pub fn committed_steps(&self, member: usize, non_member: usize, after: u16, upto: u16) -> u16 {
        let from = after.saturating_add(1);
        let to = upto.min(self.end.saturating_sub(1));
        if from > to {
            return 0;
        }
        (from..=to)
            .filter(|&t| self.linked(member, non_member, t))
            .count() as u16
    }
}

/// The committed steps of a UAV ([`Commitments::steps_from`]).
pub(crate) struct CommittedSteps<'a> {
    /// The UAV's bit set of committed steps.
    words: &'a [u32],
    /// The word of `bits`.
    w: usize,
    /// The steps of word `w` not yet returned.
    bits: u32,
}

impl Iterator for CommittedSteps<'_> {
    type Item = usize;

    fn next(&mut self) -> Option<usize> {
        while self.bits == 0 {
            self.w += 1;
            self.bits = *self.words.get(self.w)?;
        }
        let t = self.w * WORD_BITS + self.bits.trailing_zeros() as usize;
        self.bits &= self.bits - 1;
        Some(t)
    }
}

/// Bits `0..n` set.
pub(crate) fn all_uavs(n: usize) -> u32 {
    if n >= 32 {
        u32::MAX
    } else {
        (1u32 << n) - 1
    }
}

/// Index of the `k`-th set bit of `mask` (0-based; 0 when there are fewer).
pub(crate) fn nth_bit(mask: u32, k: usize) -> usize {
    let mut bits = mask;
    for _ in 0..k {
        bits &= bits.wrapping_sub(1);
    }
    if bits == 0 {
        0
    } else {
        bits.trailing_zeros() as usize
    }
}

/// Makes `candidate` equal to `current` again in the UAVs of `change` (they
/// agree before each one's first changed step).
pub(crate) fn undo(candidate: &mut Plan, current: &Plan, change: &PlanChange) {
    let mut bits = change.mask;
    while bits != 0 {
        let u = bits.trailing_zeros() as usize;
        bits &= bits - 1;
        if let (Some(dst), Some(src)) = (candidate.paths.get_mut(u), current.paths.get(u)) {
            copy_suffix(dst, src, change.first.get(u).map_or(0, |&f| f as usize));
        }
    }
}

/// Whether `candidate` breaks a commitment of `c` (its frame: the remainder
/// mission `m`, steps from its step 0): some UAV of `change`, from its first
/// changed step on, at a committed step, has no cell or no usable link
/// ([`Mission::linked`]) to the UAV it is committed to. `agent_of` maps UAV
/// indices to agent indices of `m`. `change` is relative to a plan that
/// keeps every commitment (a chain's current plan): a committed step at
/// which both UAVs have that plan's cells ([`PlanChange::same`], or a UAV
/// outside `change`) keeps its link and is not looked at again.
pub(crate) fn breaks(
    m: &Mission,
    c: &Commitments,
    agent_of: &[u8; MAX_AGENTS],
    candidate: &Plan,
    change: &PlanChange,
) -> bool {
    // Whether UAV `v` has the plan's cell at step `t`.
    let kept = |v: usize, t: usize| {
        change.mask & (1 << v) == 0
            || change
                .same
                .get(v)
                .is_some_and(|&(lo, hi)| lo as usize <= t && t < hi as usize)
    };
    let mut bits = change.mask & all_uavs(candidate.paths.len().min(MAX_AGENTS));
    while bits != 0 {
        let u = bits.trailing_zeros() as usize;
        bits &= bits - 1;
        let path = &candidate.paths[u];
        let from = change.first.get(u).map_or(0, |&f| f as usize);
        for t in c.steps_from(u, from) {
            let mut partners = c.links.get(t).map_or(0, |row| row[u]);
            let u_kept = kept(u, t);
            if u_kept {
                // The partners outside the change keep their cells too.
                partners &= change.mask;
            }
            while partners != 0 {
                let v = partners.trailing_zeros() as usize;
                partners &= partners - 1;
                if u_kept && kept(v, t) {
                    continue;
                }
                let (Some(&a), Some(&b), Some(&j)) = (
                    path.get(t),
                    candidate.paths.get(v).and_then(|p| p.get(t)),
                    agent_of.get(v),
                ) else {
                    return true;
                };
                if !m.linked(agent_of[u] as usize, j as usize, a, b) {
                    return true;
                }
            }
        }
    }
    false
}

/// Checks a member mask against a mission of `n` UAVs: not empty, no bit at
/// or beyond `n`.
fn check_members(members: u32, n: usize) -> Result<()> {
    let uavs = n.min(MAX_AGENTS) as u8;
    if members == 0 {
        return Err(Error::InvalidMember { uav: None, uavs });
    }
    let beyond = members & !all_uavs(n);
    if beyond != 0 {
        return Err(Error::InvalidMember {
            uav: Some(beyond.trailing_zeros() as u8),
            uavs,
        });
    }
    Ok(())
}

/// The commitments of a meeting: every later step `t > s0` at which the current plan
/// has a usable link between a member and a flying non-member (SPEC 11a).
///
/// A non-member is flying at step `t` when its path has a cell there; the
/// link rule is the mission's ([`Mission::linked`]). `plan` must be valid for
/// `m`; `members` must name UAVs of `m` and at least one
/// ([`Error::InvalidMember`]). On error `out` is left as it was.
pub fn commitments(
    m: &Mission,
    plan: &Plan,
    s0: u16,
    members: u32,
    out: &mut Commitments,
) -> Result<()> {
    m.validate_plan(plan)?;
    check_members(members, m.n_uavs())?;
    fill(m, plan, s0, members, all_uavs(m.n_uavs()), out);
    Ok(())
}

/// [`commitments`] without the checks, for non-members in `flying` only.
pub(crate) fn fill(
    m: &Mission,
    plan: &Plan,
    s0: u16,
    members: u32,
    flying: u32,
    out: &mut Commitments,
) {
    out.clear();
    out.s0 = s0;
    out.members = members;
    let n = plan.paths.len().min(m.n_uavs()).min(MAX_AGENTS);
    let mut end = 0usize;
    for u in (0..n).filter(|&u| members & (1 << u) != 0) {
        let Some(iu) = m.uav_agent(u) else { continue };
        for v in (0..n).filter(|&v| members & (1 << v) == 0 && flying & (1 << v) != 0) {
            let Some(iv) = m.uav_agent(v) else { continue };
            let (pu, pv) = (&plan.paths[u], &plan.paths[v]);
            let len = pu.len().min(pv.len()).min(MAX_STEPS);
            for t in (s0 as usize + 1)..len {
                if m.linked(iu, iv, pu[t], pv[t]) {
                    out.links[t][u] |= 1 << v;
                    out.links[t][v] |= 1 << u;
                    out.steps[u][t / WORD_BITS] |= 1 << (t % WORD_BITS);
                    out.steps[v][t / WORD_BITS] |= 1 << (t % WORD_BITS);
                    end = end.max(t + 1);
                }
            }
        }
    }
    out.end = end as u16;
}

/// Whether member `member` presumes non-member `non_member` lost at step
/// `now`, having last heard from it (an exchange, directly) at step
/// `last_heard`: at least [`LOSS_GRACE_STEPS`] committed steps of the pair
/// (`commitments`, the meeting that gave the member its current path) lie in
/// `(last_heard, now]`. Every exchange resets `last_heard`, so these are
/// consecutive committed steps without news: one failed link is not a loss.
pub fn presumed_lost(
    commitments: &Commitments,
    member: usize,
    non_member: usize,
    last_heard: u16,
    now: u16,
) -> bool {
    commitments.committed_steps(member, non_member, last_heard, now) >= LOSS_GRACE_STEPS
}

/// Replans the rest of the meeting's members from the meeting `at` (SPEC
/// 11a, module docs) with the schedule, chains, budget and seed of `cfg`,
/// using `scratch` and `chain` as working memory, into `out`: every member's
/// path is the current one up to `s0` then its new rest, every flying
/// non-member's path is the current one, whole, and a lost UAV's path is
/// cut after `s0`. Every commitment of the meeting is kept, and the score
/// over the rest is at least the current rest's
/// ([`ReplanOutcome::current`]). `progress` as for
/// [`replan`](crate::plan::replan::replan).
///
/// Errors: those of [`replan`](crate::plan::replan::replan) (the states,
/// including the non-members', are checked against the plan as there), and
/// [`Error::InvalidMember`] for an empty member mask, a member beyond the
/// mission's UAVs or a lost member.
pub fn replan_group(
    m: &Mission,
    at: &GroupRendezvous<'_>,
    cfg: &PlannerConfig,
    scratch: &mut ReplanScratch,
    chain: &mut Chain,
    out: &mut Plan,
    progress: &mut dyn FnMut(Progress) -> bool,
) -> Result<ReplanOutcome> {
    let r = &at.rendezvous;
    if r.states.len() != m.n_uavs() {
        return Err(Error::StateCountMismatch {
            expected: m.n_uavs(),
            got: r.states.len(),
        });
    }
    check_members(at.members, m.n_uavs())?;
    let mut flying = 0u32;
    for (u, st) in r.states.iter().enumerate().take(MAX_AGENTS) {
        if st.flying {
            flying |= 1 << u;
        }
    }
    let lost_members = at.members & !flying;
    if lost_members != 0 {
        return Err(Error::InvalidMember {
            uav: Some(lost_members.trailing_zeros() as u8),
            uavs: m.n_uavs() as u8,
        });
    }
    replan_members(m, r, at.members, cfg, scratch, chain, out, progress)
}
