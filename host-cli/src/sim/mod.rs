//! Monte Carlo flights of a plan (`nartplan simulate`): what the planner
//! cannot know, drawn trial by trial.
//!
//! One trial ([`Flight::run`]):
//!
//! 1. A target cell is drawn from the POC map: `u` uniform in `[0, 1)`
//!    against the cumulative map in cell-index order (values as the mission
//!    holds them, summed in `f64`); `u >= total` means no target in the area.
//! 2. At each step `s`, in agent order, every explorer in the mission adds
//!    its own visit to its knowledge (SPEC 5) and, if it is over the target
//!    and does not know of a detection yet, detects it with probability
//!    `pod`. A detection is a *report*: the step it was made, held by the
//!    agents that know of it.
//! 3. Every active link (both agents in the mission, SPEC 6) is drawn
//!    usable: with shadowing `sigma = 0` by the planner's own rule
//!    `csi >= 0`; with `sigma > 0` with probability `Phi(margin / sigma)`
//!    (log-normal shadowing of the received power, one independent draw per
//!    pair and step; the margin is the mission's, fade margin included). In
//!    distance mode the margin is in metres and is used the same way, so
//!    `--shadowing-sigma` is then a spread of the range in metres.
//! 4. The step's exchanges are simultaneous (SPEC 7): every agent with a
//!    usable link encodes its knowledge as a wire message ([`exchange_messages`]),
//!    and every partner decodes it and merges it. The report travels beside
//!    the message (the knowledge message has no field for it): each partner
//!    takes the earliest detection its partners knew of before the step.
//! 5. The detection is *reported* at the first step after whose exchanges
//!    an external entity knows of it (when the mission has one), or else
//!    every UAV that is not lost (`--lose`) does.
//!
//! A UAV lost at step `s` is out of the mission from `s` on: no visits, no
//! detections, no links. External entities live to the plan's longest UAV
//! path (SPEC 3), lost UAVs included, as in the plan.
//!
//! Trial `t` draws from its own streams ([`trial_rng`]), so results do not
//! depend on the number of threads or on sharding.
//!
//! That is the static policy (`--policy static`: fly the plan as it is).
//! With `--policy replan` ([`replan`], [`Flight::with_replan`]) every UAV
//! flies with its own flight agent, and UAVs that meet replan together.

pub mod plot;
pub mod replan;
pub mod stats;

use anyhow::{anyhow, Result};
use nartplan_core::plan::PlannerConfig;
use nartplan_core::wire::{
    decode_knowledge_for, encode_knowledge, KnowledgeSnapshot, KNOWLEDGE_MAX_BYTES,
};
use nartplan_core::{AgentKind, Cell, Knowledge, Mission, Plan, MAX_AGENTS, MAX_STEPS};
use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// The per-trial pseudo-random generator.
pub type TrialRng = Xoshiro256PlusPlus;

/// SplitMix64's output function (a bijection of `u64`).
fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The random streams of trial `trial` for seed `seed`: xoshiro256++ seeded
/// (`seed_from_u64`) with `splitmix64(splitmix64(seed) ^ trial)` for the
/// target and the detections, and the same advanced by one jump (2^128
/// steps) for the links, so that shadowing never changes what is detected.
pub fn trial_rng(seed: u64, trial: u64) -> (TrialRng, TrialRng) {
    let detect = TrialRng::seed_from_u64(splitmix64(splitmix64(seed) ^ trial));
    let mut links = detect.clone();
    links.jump();
    (detect, links)
}

/// The earlier of two known detection steps (`None`: not known).
fn earliest(a: Option<u16>, b: Option<u16>) -> Option<u16> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

/// A uniform `f64` in `[0, 1)` from the top 53 bits of one `u64`.
fn unit(rng: &mut TrialRng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// The standard normal distribution function `Phi(x)` (from `libm`'s
/// `erfc`, the same on every target).
pub fn phi(x: f64) -> f64 {
    0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
}

/// The whole step's exchanges through the wire format (SPEC 7, simultaneous):
/// every agent `i` with `partners[i] != 0` encodes its knowledge `hc[i]` as
/// a knowledge message taken at `step` (its last exchange `last[i]`), then
/// each message is decoded and merged into the knowledge of every partner of
/// its sender. All of the simulator's use of the wire API is here.
// Agent indices address several per-agent tables at once.
#[allow(clippy::needless_range_loop)]
pub fn exchange_messages(
    m: &Mission,
    k: &mut Knowledge,
    partners: &[u32],
    step: u16,
    last: &[u16],
    msgs: &mut [Vec<u8>],
    snap: &mut KnowledgeSnapshot,
) -> Result<()> {
    let mut lens = [0usize; MAX_AGENTS];
    let n = m.agents().len();
    let cells = m.grid().len();
    for i in 0..n {
        if partners[i] == 0 {
            continue;
        }
        snap.capture(k, m.identity(), i, n, cells, step, last[i], last[i])
            .map_err(|e| anyhow!("internal error: knowledge of agent {i}: {e}"))?;
        let buf = &mut msgs[i];
        if buf.len() < KNOWLEDGE_MAX_BYTES {
            buf.resize(KNOWLEDGE_MAX_BYTES, 0);
        }
        lens[i] = encode_knowledge(snap, buf)
            .map_err(|e| anyhow!("internal error: encoding agent {i}'s knowledge: {e}"))?;
    }
    // Each message is decoded once and merged into every partner of its
    // sender: each of them would decode the same bytes to the same snapshot,
    // and a merge takes maxima, so the order of the merges does not matter.
    for j in 0..n {
        let receivers = (0..n).filter(|&i| partners[i] & (1 << j) != 0);
        if receivers.clone().next().is_none() {
            continue;
        }
        decode_knowledge_for(&msgs[j][..lens[j]], m, snap)
            .map_err(|e| anyhow!("internal error: agent {j}'s message: {e}"))?;
        for i in receivers {
            nartplan_core::wire::merge_into(k, i, snap)
                .map_err(|e| anyhow!("internal error: merging agent {j}'s message: {e}"))?;
        }
    }
    Ok(())
}

/// What one trial gave.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TrialResult {
    /// The target's cell (`None`: no target in the area).
    pub target: Option<Cell>,
    /// First step at which an explorer detected the target.
    pub detection: Option<u16>,
    /// Step after whose exchanges the detection had reached the entity (or
    /// every UAV not lost).
    pub report: Option<u16>,
    /// Usable links over the mission (link-steps; one per pair and step).
    pub exchanges: u32,
    /// Replans and agreement (`--policy replan` only).
    pub replan: Option<replan::ReplanResult>,
}

/// A plan ready to fly: per-agent cells, lifetimes, losses, pairs.
pub struct Flight<'a> {
    m: &'a Mission,
    /// Cell of agent `i` at step `s < life[i]`.
    cells: Vec<Vec<Cell>>,
    /// Steps agent `i` is in the mission: `min(lifetime, lost at)`.
    active_until: Vec<usize>,
    /// First step agent `i` is lost (`usize::MAX`: never).
    lost_at: Vec<usize>,
    /// Agents that are UAVs not lost (the report must reach them all when there is no entity).
    survivors: u32,
    /// External entities (any one of them knowing makes the report).
    entities: u32,
    explorers: u32,
    /// Pairs `(i, j, level difference)`, `i < j`.
    pairs: Vec<(usize, usize, u8)>,
    steps: usize,
    /// Cumulative POC by cell index (f64) and its total.
    cumulative: Vec<f64>,
    /// `pod`.
    pod: f64,
    /// Shadowing standard deviation (dB; metres in distance mode).
    sigma: f64,
    /// `--policy replan`: the plan every agent starts from and the replan
    /// configuration (its seed is each meeting's).
    replan: Option<(&'a Plan, PlannerConfig)>,
}

/// Working memory of one thread's trials.
pub struct Scratch {
    k: Box<Knowledge>,
    snap: Box<KnowledgeSnapshot>,
    msgs: Vec<Vec<u8>>,
    /// The flight computers of `--policy replan` (made on first use).
    replan: Option<Box<replan::ReplanScratch>>,
}

impl Default for Scratch {
    fn default() -> Self {
        Scratch::new()
    }
}

impl Scratch {
    /// Fresh working memory (about 72 KiB at the default capacity).
    pub fn new() -> Scratch {
        Scratch {
            k: Box::new(Knowledge::new()),
            snap: Box::new(KnowledgeSnapshot::new()),
            msgs: vec![Vec::new(); MAX_AGENTS],
            replan: None,
        }
    }

    /// The knowledge of every agent at the end of the last trial.
    pub fn knowledge(&self) -> &Knowledge {
        &self.k
    }
}

impl<'a> Flight<'a> {
    /// Prepares `plan` (valid for `m`) to be flown with shadowing `sigma`
    /// (dB; metres in distance mode; `>= 0`) and UAV `u` lost at step `s` for
    /// each `(u, s)` of `lose` (the earliest step counts).
    pub fn new(m: &'a Mission, plan: &Plan, sigma: f64, lose: &[(usize, u16)]) -> Flight<'a> {
        let n = m.agents().len();
        let longest = plan.max_len().min(MAX_STEPS);
        let mut cells = Vec::with_capacity(n);
        let mut active_until = Vec::with_capacity(n);
        let mut lost_at = Vec::with_capacity(n);
        let (mut survivors, mut entities, mut explorers) = (0u32, 0u32, 0u32);
        for (i, a) in m.agents().iter().enumerate() {
            let path: Vec<Cell> = match a.kind {
                AgentKind::Uav => plan
                    .paths
                    .get(a.uav as usize)
                    .map(|p| p.iter().copied().take(MAX_STEPS).collect())
                    .unwrap_or_default(),
                _ => (0..longest).filter_map(|s| m.entity_cell(i, s)).collect(),
            };
            let lost = lose
                .iter()
                .filter(|&&(u, _)| a.kind == AgentKind::Uav && u == a.uav as usize)
                .map(|&(_, s)| s as usize)
                .min();
            active_until.push(path.len().min(lost.unwrap_or(usize::MAX)));
            lost_at.push(lost.unwrap_or(usize::MAX));
            cells.push(path);
            match a.kind {
                AgentKind::Uav if lost.is_none() => survivors |= 1 << i,
                AgentKind::Uav => {}
                _ => entities |= 1 << i,
            }
            if a.explorer {
                explorers |= 1 << i;
            }
        }
        let mut pairs = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                pairs.push((i, j, m.level_diff(i, j)));
            }
        }
        let mut acc = 0.0f64;
        let cumulative = (0..m.grid().len())
            .map(|c| {
                if m.grid().is_valid(c as Cell) {
                    acc += m.poc(c as Cell) as f64;
                }
                acc
            })
            .collect();
        Flight {
            m,
            cells,
            active_until,
            lost_at,
            survivors,
            entities,
            explorers,
            pairs,
            steps: longest,
            cumulative,
            pod: m.sensor().pod() as f64,
            sigma,
            replan: None,
        }
    }

    /// The same flight under `--policy replan` ([`replan`]): every UAV
    /// starts its own flight agent with `plan` (the plan given to
    /// [`Flight::new`]) and meetings replan with `cfg` (its seed unused:
    /// each meeting's is [`nartplan_core::flight::meeting_seed`]).
    pub fn with_replan(mut self, plan: &'a Plan, cfg: PlannerConfig) -> Flight<'a> {
        self.replan = Some((plan, cfg));
        let e = self.m.energy();
        let straight = e.per_metre as f64 * self.m.grid().cell_m() as f64;
        let longest = if straight > 0.0 {
            (e.budget as f64 / straight).floor().min(MAX_STEPS as f64) as usize + 1
        } else {
            MAX_STEPS
        };
        self.steps = self.steps.max(longest).min(MAX_STEPS);
        self
    }

    /// Steps of the mission (the plan's longest UAV path).
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Draws the target cell.
    fn draw_target(&self, rng: &mut TrialRng) -> Option<Cell> {
        let u = unit(rng);
        // The first cell whose cumulative POC exceeds u; none past the total.
        let c = self.cumulative.partition_point(|&x| x <= u);
        (c < self.cumulative.len()).then_some(c as Cell)
    }

    /// Whether the link of agents at cells `a` and `b` (pair level `level`)
    /// is usable at this step (module docs, item 3): the planner's rule
    /// `csi >= 0` without shadowing; with shadowing `sigma`, one draw from
    /// `links` against `Phi(margin / sigma)`. Both policies draw through here.
    fn link_usable(&self, a: Cell, b: Cell, level: u8, links: &mut TrialRng) -> bool {
        if self.sigma > 0.0 {
            let p = phi(self.m.margin(a, b, level) as f64 / self.sigma);
            unit(links) < p
        } else {
            self.m.csi(a, b, level) >= 0.0
        }
    }

    /// Flies trial `trial` of seed `seed`.
    // Agent indices address several per-agent tables at once.
    #[allow(clippy::needless_range_loop)]
    pub fn run(&self, seed: u64, trial: u64, scratch: &mut Scratch) -> Result<TrialResult> {
        if let Some((plan, cfg)) = &self.replan {
            return self.run_replan(plan, cfg, seed, trial, scratch);
        }
        let (mut rng, mut link_rng) = trial_rng(seed, trial);
        let m = self.m;
        let n = self.cells.len();
        let k = &mut *scratch.k;
        let cells = m.grid().len();
        for row in k.hc.iter_mut().take(n) {
            for counts in row.iter_mut().take(n) {
                counts[..cells].fill(0);
            }
        }
        let mut out = TrialResult {
            target: self.draw_target(&mut rng),
            ..TrialResult::default()
        };
        // Detection step each agent knows of.
        let mut knows: [Option<u16>; MAX_AGENTS] = [None; MAX_AGENTS];
        let mut last = [0u16; MAX_AGENTS];
        for s in 0..self.steps {
            let step = s as u16;
            let active = |i: usize| s < self.active_until[i];
            for i in 0..n {
                if !active(i) || self.explorers & (1 << i) == 0 {
                    continue;
                }
                let c = self.cells[i][s];
                let slot = &mut k.hc[i][i][c as usize];
                *slot = slot.saturating_add(1);
                if out.target == Some(c) && knows[i].is_none() && unit(&mut rng) < self.pod {
                    knows[i] = Some(step);
                    if out.detection.is_none() {
                        out.detection = Some(step);
                    }
                }
            }
            let mut partners = [0u32; MAX_AGENTS];
            for &(i, j, level) in &self.pairs {
                if !active(i) || !active(j) {
                    continue;
                }
                let (a, b) = (self.cells[i][s], self.cells[j][s]);
                if self.link_usable(a, b, level, &mut link_rng) {
                    partners[i] |= 1 << j;
                    partners[j] |= 1 << i;
                    out.exchanges += 1;
                }
            }
            if partners[..n].iter().any(|&p| p != 0) {
                exchange_messages(
                    m,
                    k,
                    &partners[..n],
                    step,
                    &last[..n],
                    &mut scratch.msgs,
                    &mut scratch.snap,
                )?;
                let before = knows;
                for i in 0..n {
                    let mut p = partners[i];
                    while p != 0 {
                        let j = p.trailing_zeros() as usize;
                        p &= p - 1;
                        knows[i] = earliest(knows[i], before[j]);
                    }
                    if partners[i] != 0 {
                        last[i] = step;
                    }
                }
            }
            if out.detection.is_some() && out.report.is_none() && self.reported(&knows) {
                out.report = Some(step);
            }
        }
        Ok(out)
    }

    /// Whether the report has arrived: an entity knows (when there is one),
    /// or every UAV not lost does (there must be one).
    fn reported(&self, knows: &[Option<u16>; MAX_AGENTS]) -> bool {
        let knowing = |set: u32| {
            (0..MAX_AGENTS)
                .filter(move |i| set & (1 << i) != 0)
                .map(|i| knows[i].is_some())
        };
        if self.entities != 0 {
            knowing(self.entities).any(|b| b)
        } else {
            self.survivors != 0 && knowing(self.survivors).all(|b| b)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phi_values() {
        // Phi(0) = 1/2; Phi(1.959964) = 0.975 (the 95% two-sided quantile).
        assert_eq!(phi(0.0), 0.5);
        assert!((phi(1.959964) - 0.975).abs() < 1e-6);
        assert!((phi(-1.959964) - 0.025).abs() < 1e-6);
    }

    #[test]
    fn streams_differ_per_trial_and_repeat() {
        let a = trial_rng(7, 0).0.next_u64();
        let b = trial_rng(7, 1).0.next_u64();
        assert_ne!(a, b);
        assert_eq!(a, trial_rng(7, 0).0.next_u64());
        assert_ne!(a, trial_rng(7, 0).1.next_u64());
    }
}
