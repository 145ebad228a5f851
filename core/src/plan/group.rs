//! Group replanning (SPEC section 11a; issue 16): some UAVs meet at step
//! `s0` and replan their own rest, keeping faith with the UAVs that are not
//! in the meeting.
//!
//! (Skeleton: for now only a meeting of every flying UAV is replanned, as
//! [`replan`](crate::plan::replan::replan) does.)

use crate::capacity::{MAX_AGENTS, MAX_STEPS};
use crate::error::{Error, Result};
use crate::mission::Mission;
use crate::path::Plan;
use crate::plan::anneal::Chain;
use crate::plan::replan::{replan, Rendezvous, ReplanOutcome, ReplanScratch};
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

/// The commitments of a meeting ([`commitments`]): for every step and UAV,
/// the mask of UAVs it is committed to at that step (member to non-member
/// and back). Fixed size: one `u32` mask per UAV and step
/// (`MAX_STEPS * MAX_AGENTS` masks: 32 KiB at the default capacity, 1.5 KiB
/// with `small`), so every commitment a plan can have fits and no capacity
/// can be exceeded.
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
}

impl Default for Commitments {
    fn default() -> Self {
        Commitments::new()
    }
}

impl Commitments {
    /// No commitments (usable in a static).
    pub const fn new() -> Commitments {
        Commitments {
            s0: 0,
            end: 0,
            members: 0,
            links: [[0; MAX_AGENTS]; MAX_STEPS],
        }
    }

    /// Removes every commitment.
    pub fn clear(&mut self) {
        let end = (self.end as usize).min(MAX_STEPS);
        for row in self.links[..end].iter_mut() {
            *row = [0; MAX_AGENTS];
        }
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

/// Bits `0..n` set.
pub(crate) fn all_uavs(n: usize) -> u32 {
    if n >= 32 {
        u32::MAX
    } else {
        (1u32 << n) - 1
    }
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
/// 11a), as [`replan`] does for a meeting of every flying UAV.
pub fn replan_group(
    m: &Mission,
    at: &GroupRendezvous<'_>,
    cfg: &PlannerConfig,
    scratch: &mut ReplanScratch,
    chain: &mut Chain,
    out: &mut Plan,
    progress: &mut dyn FnMut(Progress) -> bool,
) -> Result<ReplanOutcome> {
    check_members(at.members, m.n_uavs())?;
    let r = &at.rendezvous;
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
    let absent = flying & !at.members;
    if absent != 0 {
        // Skeleton: partial meetings come next.
        return Err(Error::InvalidMember {
            uav: Some(absent.trailing_zeros() as u8),
            uavs: m.n_uavs() as u8,
        });
    }
    replan(m, r, cfg, scratch, chain, out, progress)
}
