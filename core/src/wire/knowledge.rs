//! The knowledge snapshot message. See the module docs of [`super`].

use super::*;
use crate::revision::Revisions;

pub(super) const MAX_COUNTS: usize = MAX_AGENTS * MAX_CELLS;

#[derive(Serialize, Deserialize, MaxSize, Clone, Copy, Debug, PartialEq)]
pub(super) struct KnowledgeWire<'a> {
    /// Identity of the mission ([`Mission::identity`]), little-endian.
    mission: [u8; 8],
    agent: u8,
    n_agents: u8,
    cells: u16,
    step: u16,
    last_exchange_etd: u16,
    last_exchange_relay: u16,
    /// `counts[n * cells + c]`.
    #[serde(borrow)]
    counts: Bytes<'a, MAX_COUNTS>,
}

/// One agent's knowledge (SPEC 5 and 8): its visit counts `HC[agent][n][c]`
/// for every agent `n` and cell `c`, and its last-exchange steps.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KnowledgeSnapshot {
    /// Identity of the mission the knowledge belongs to ([`Mission::identity`]).
    pub mission: u64,
    /// Whose knowledge this is (agent index).
    pub agent: u8,
    /// Agents in the team (`n` runs over `0..n_agents`).
    pub n_agents: u8,
    /// Cells of the grid (`c` runs over `0..cells`).
    pub cells: u16,
    /// Step at which the snapshot was taken.
    pub step: u16,
    /// Step of the agent's last exchange with an explorer (`s_i` of `VoM^ETD`).
    pub last_exchange_etd: u16,
    /// Step of the agent's last exchange with a relay (`s_i` of `VoM^R`).
    pub last_exchange_relay: u16,
    /// `counts[n * cells + c] = HC[agent][n][c]`; entries past `n_agents * cells` are unused.
    pub counts: [u8; MAX_AGENTS * MAX_CELLS],
}

impl Default for KnowledgeSnapshot {
    fn default() -> Self {
        KnowledgeSnapshot::new()
    }
}

impl KnowledgeSnapshot {
    /// An empty snapshot (one agent, one cell, no visits), for statics.
    #[inline(always)]
    pub const fn new() -> KnowledgeSnapshot {
        KnowledgeSnapshot {
            mission: 0,
            agent: 0,
            n_agents: 1,
            cells: 1,
            step: 0,
            last_exchange_etd: 0,
            last_exchange_relay: 0,
            counts: [0; MAX_AGENTS * MAX_CELLS],
        }
    }

    /// `HC[agent][n][c]` (0 outside the snapshot).
    pub fn count(&self, n: usize, c: usize) -> u8 {
        if n < self.n_agents as usize && c < self.cells as usize {
            self.counts[n * self.cells as usize + c]
        } else {
            0
        }
    }

    /// The used counts, `n_agents * cells` of them.
    pub fn used_counts(&self) -> &[u8] {
        let len = (self.n_agents as usize * self.cells as usize).min(MAX_COUNTS);
        &self.counts[..len]
    }

    /// Checks the header fields (sizes within capacity, agent in the team, steps in order).
    pub fn check(&self) -> Result<(), WireError> {
        check_header(
            self.agent,
            self.n_agents,
            self.cells,
            self.step,
            self.last_exchange_etd,
            self.last_exchange_relay,
        )
    }

    /// Fills this snapshot from `k`: agent `agent`'s counts of a team of
    /// `n_agents` on a grid of `cells` cells of the mission of identity
    /// `mission` ([`Mission::identity`]), taken at `step`, with its last
    /// exchanges at `last_exchange_etd` and `last_exchange_relay`.
    #[allow(clippy::too_many_arguments)]
    pub fn capture(
        &mut self,
        k: &Knowledge,
        mission: u64,
        agent: usize,
        n_agents: usize,
        cells: usize,
        step: u16,
        last_exchange_etd: u16,
        last_exchange_relay: u16,
    ) -> Result<(), WireError> {
        if n_agents > MAX_AGENTS {
            return Err(Error::CapacityExceeded {
                what: Item::Agents,
                limit: MAX_AGENTS,
                requested: n_agents,
            }
            .into());
        }
        if cells > MAX_CELLS {
            return Err(Error::CapacityExceeded {
                what: Item::Cells,
                limit: MAX_CELLS,
                requested: cells,
            }
            .into());
        }
        check_header(
            agent.min(255) as u8,
            n_agents as u8,
            cells as u16,
            step,
            last_exchange_etd,
            last_exchange_relay,
        )?;
        self.mission = mission;
        self.agent = agent as u8;
        self.n_agents = n_agents as u8;
        self.cells = cells as u16;
        self.step = step;
        self.last_exchange_etd = last_exchange_etd;
        self.last_exchange_relay = last_exchange_relay;
        for n in 0..n_agents {
            self.counts[n * cells..(n + 1) * cells].copy_from_slice(&k.hc[agent][n][..cells]);
        }
        Ok(())
    }
}

pub(super) fn check_header(
    agent: u8,
    n_agents: u8,
    cells: u16,
    step: u16,
    last_etd: u16,
    last_relay: u16,
) -> Result<(), WireError> {
    if n_agents as usize > MAX_AGENTS {
        return Err(Error::CapacityExceeded {
            what: Item::Agents,
            limit: MAX_AGENTS,
            requested: n_agents as usize,
        }
        .into());
    }
    if cells == 0 {
        return Err(Error::EmptyGrid.into());
    }
    if cells as usize > MAX_CELLS {
        return Err(Error::CapacityExceeded {
            what: Item::Cells,
            limit: MAX_CELLS,
            requested: cells as usize,
        }
        .into());
    }
    if agent >= n_agents {
        return Err(WireError::AgentOutOfRange { agent, n_agents });
    }
    for last_exchange in [last_etd, last_relay] {
        if last_exchange > step {
            return Err(WireError::ExchangeAfterStep {
                step,
                last_exchange,
            });
        }
    }
    Ok(())
}

/// Agent `agent`'s snapshot of `k` (see [`KnowledgeSnapshot::capture`]); about 8 KiB by value.
#[allow(clippy::too_many_arguments)]
pub fn snapshot(
    k: &Knowledge,
    mission: u64,
    agent: usize,
    n_agents: usize,
    cells: usize,
    step: u16,
    last_exchange_etd: u16,
    last_exchange_relay: u16,
) -> Result<KnowledgeSnapshot, WireError> {
    let mut s = KnowledgeSnapshot::new();
    s.capture(
        k,
        mission,
        agent,
        n_agents,
        cells,
        step,
        last_exchange_etd,
        last_exchange_relay,
    )?;
    Ok(s)
}

/// Merges a partner's snapshot into agent `agent`'s knowledge (SPEC 5): for
/// every `n` and `c` of the snapshot, `HC[agent][n][c] = max(HC[agent][n][c], snapshot)`.
/// Merging every partner's snapshot, taken before the step's exchanges,
/// gives the simultaneous exchange of SPEC 7 ([`Knowledge::exchange`]).
pub fn merge_into(
    k: &mut Knowledge,
    agent: usize,
    snap: &KnowledgeSnapshot,
) -> Result<(), WireError> {
    snap.check()?;
    if agent >= snap.n_agents as usize {
        return Err(WireError::AgentOutOfRange {
            agent: agent.min(255) as u8,
            n_agents: snap.n_agents,
        });
    }
    let cells = snap.cells as usize;
    for n in 0..snap.n_agents as usize {
        let theirs = &snap.counts[n * cells..(n + 1) * cells];
        crate::knowledge::fold_max(&mut k.hc[agent][n][..cells], theirs);
    }
    Ok(())
}

/// Encodes a knowledge snapshot into `out` in format version 2 (without
/// revisions); returns the message length (at most [`KNOWLEDGE_MAX_BYTES`]).
pub fn encode_knowledge(snap: &KnowledgeSnapshot, out: &mut [u8]) -> Result<usize, WireError> {
    snap.check()?;
    seal_version(Kind::Knowledge, VERSION, &knowledge_wire(snap), out)
}

/// Encodes a knowledge snapshot with the sender's revision of every UAV's path
/// (`revs`, [`Revisions::n`] of them: the mission's UAV count, at most the
/// snapshot's agents) into `out`, format version [`KNOWLEDGE_VERSION`];
/// returns the message length (at most [`KNOWLEDGE_MAX_BYTES`]).
pub fn encode_knowledge_revised(
    snap: &KnowledgeSnapshot,
    revs: &Revisions,
    out: &mut [u8],
) -> Result<usize, WireError> {
    snap.check()?;
    let n = revs.n as usize;
    if n > snap.n_agents as usize {
        return Err(WireError::RevisionCountMismatch {
            got: n,
            expected: snap.n_agents as usize,
        });
    }
    let tail: Bounded<u32, MAX_AGENTS> = Bounded::from_iter(revs.as_slice().iter().copied());
    seal_version(
        Kind::Knowledge,
        KNOWLEDGE_VERSION,
        &(knowledge_wire(snap), tail),
        out,
    )
}

fn knowledge_wire(snap: &KnowledgeSnapshot) -> KnowledgeWire<'_> {
    KnowledgeWire {
        mission: snap.mission.to_le_bytes(),
        agent: snap.agent,
        n_agents: snap.n_agents,
        cells: snap.cells,
        step: snap.step,
        last_exchange_etd: snap.last_exchange_etd,
        last_exchange_relay: snap.last_exchange_relay,
        counts: Bytes(snap.used_counts()),
    }
}

/// Decodes a knowledge-snapshot message of either version into `out` (left as
/// it was on error); the revisions of a version-3 snapshot are checked and dropped.
pub fn decode_knowledge(bytes: &[u8], out: &mut KnowledgeSnapshot) -> Result<(), WireError> {
    decode_knowledge_with(bytes, out, None, |_, _| Ok(()))
}

/// Decodes a knowledge-snapshot message of either version into `out` and the
/// sender's path revisions into `revs` (a version-2 snapshot has none:
/// `revs.n = 0`, every revision 0); both are left as they were on error. A
/// version-3 snapshot carries at most one revision per agent of its team.
pub fn decode_knowledge_revised(
    bytes: &[u8],
    out: &mut KnowledgeSnapshot,
    revs: &mut Revisions,
) -> Result<(), WireError> {
    decode_knowledge_with(bytes, out, Some(revs), |_, _| Ok(()))
}

/// [`decode_knowledge_revised`] for mission `m`, with the checks of
/// [`decode_knowledge_for`]; a version-3 snapshot must carry one revision per
/// UAV of `m` ([`WireError::RevisionCountMismatch`]).
pub fn decode_knowledge_revised_for(
    bytes: &[u8],
    m: &Mission,
    out: &mut KnowledgeSnapshot,
    revs: &mut Revisions,
) -> Result<(), WireError> {
    decode_knowledge_with(bytes, out, Some(revs), |w, r| {
        check_knowledge_for(m, w)?;
        match r {
            Some(r) if r.len() != m.n_uavs() => Err(WireError::RevisionCountMismatch {
                got: r.len(),
                expected: m.n_uavs(),
            }),
            _ => Ok(()),
        }
    })
}

fn check_knowledge_for(m: &Mission, w: &KnowledgeWire<'_>) -> Result<(), WireError> {
    if w.cells as usize != m.grid().len() {
        return Err(WireError::GridMismatch {
            got: w.cells as usize,
            expected: m.grid().len(),
        });
    }
    if w.n_agents as usize != m.agents().len() {
        return Err(WireError::TeamMismatch {
            got: w.n_agents as usize,
            expected: m.agents().len(),
        });
    }
    check_mission(m, u64::from_le_bytes(w.mission))
}

/// Decodes a knowledge snapshot for mission `m`: its grid and team must be the
/// mission's, and it must have been taken in `m` ([`WireError::WrongMission`]);
/// `out` is left as it was on error.
pub fn decode_knowledge_for(
    bytes: &[u8],
    m: &Mission,
    out: &mut KnowledgeSnapshot,
) -> Result<(), WireError> {
    decode_knowledge_with(bytes, out, None, |w, _| check_knowledge_for(m, w))
}

pub(super) fn decode_knowledge_with(
    bytes: &[u8],
    out: &mut KnowledgeSnapshot,
    revs: Option<&mut Revisions>,
    check: impl Fn(&KnowledgeWire<'_>, Option<&[u32]>) -> Result<(), WireError>,
) -> Result<(), WireError> {
    let env = open_kind(bytes, &[Kind::Knowledge])?;
    // `open` checked the version is one the kind reads (2 or 3).
    let (w, tail): (KnowledgeWire<'_>, Option<Bounded<u32, MAX_AGENTS>>) =
        if bytes[4] == KNOWLEDGE_VERSION {
            let (w, t) = take_all(env.payload)?;
            (w, Some(t))
        } else {
            (take_all(env.payload)?, None)
        };
    check_header(
        w.agent,
        w.n_agents,
        w.cells,
        w.step,
        w.last_exchange_etd,
        w.last_exchange_relay,
    )?;
    let expected = w.n_agents as usize * w.cells as usize;
    if w.counts.0.len() != expected {
        return Err(Error::CellCountMismatch {
            expected,
            got: w.counts.0.len(),
        }
        .into());
    }
    let tail = match &tail {
        Some(t) => {
            let r = t.get(Item::PlanPaths)?;
            if r.len() > w.n_agents as usize {
                return Err(WireError::RevisionCountMismatch {
                    got: r.len(),
                    expected: w.n_agents as usize,
                });
            }
            Some(r)
        }
        None => None,
    };
    check(&w, tail)?;
    if let Some(revs) = revs {
        *revs = Revisions::new();
        if let Some(r) = tail {
            revs.n = r.len() as u8;
            revs.rev[..r.len()].copy_from_slice(r);
        }
    }
    out.mission = u64::from_le_bytes(w.mission);
    out.agent = w.agent;
    out.n_agents = w.n_agents;
    out.cells = w.cells;
    out.step = w.step;
    out.last_exchange_etd = w.last_exchange_etd;
    out.last_exchange_relay = w.last_exchange_relay;
    out.counts[..expected].copy_from_slice(w.counts.0);
    out.counts[expected..].fill(0);
    Ok(())
}
