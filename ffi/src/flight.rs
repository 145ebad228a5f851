//! The safe logic of the flight API (`nart_flight_*`, issue 16): one UAV's
//! [`FlightAgent`] with the working memory of its meetings and room for the
//! messages it receives, all in one block of caller memory. The C wrappers
//! (`planner/flight.rs`) check the arguments and hold the guards; this module
//! decodes the received messages and drives the agent.
#![forbid(unsafe_code)]

use crate::errmap::Input;
use crate::session::SessionError;
use nartplan_core::capacity::MAX_AGENTS;
use nartplan_core::flight::{FlightAgent, FlightError, FlightScratch, Meeting, Received};
use nartplan_core::plan::{Chain, PlannerConfig};
use nartplan_core::revision::Revisions;
use nartplan_core::wire::{
    decode_knowledge_revised, decode_plan_delta, open, Kind, KnowledgeSnapshot, PlanDeltaMessage,
};
use nartplan_core::{Error, Item, Mission};

/// One UAV's flight state (opaque to C, inside `nart_flight`).
///
/// The fields are visible to the crate only so that the C boundary can write
/// a fresh state in place, field by field (a whole `FlightState::new()` would
/// be built on the stack first).
pub(crate) struct FlightState {
    /// The agent.
    pub(crate) agent: FlightAgent,
    /// The working memory of a meeting's replan.
    pub(crate) scratch: FlightScratch,
    /// Received knowledge snapshots, one per teammate heard.
    pub(crate) peers: [KnowledgeSnapshot; MAX_AGENTS],
    /// Their revisions.
    pub(crate) revs: [Revisions; MAX_AGENTS],
    /// Received plan deltas; the last one is the outgoing delta's scratch.
    pub(crate) deltas: [PlanDeltaMessage; MAX_AGENTS],
}

/// A flight error about the input `input` (of a flight call), as a session
/// error: its status is `errmap::flight_status_input`'s.
pub(crate) fn flight_err(input: Input) -> impl Fn(FlightError) -> SessionError {
    move |e| SessionError::Flight(input, e)
}

/// Why a message of a meeting was refused before the agent saw it.
fn received_err(index: usize, error: nartplan_core::wire::WireError) -> SessionError {
    SessionError::Flight(
        Input::Rendezvous,
        FlightError::Received {
            index: index.min(255) as u8,
            error,
        },
    )
}

impl FlightState {
    /// Decodes the peers' knowledge messages `msgs` into the peer slots and
    /// checks each against the agent's mission and team as a meeting does
    /// ([`FlightAgent::check_peer`]: a message of another mission is
    /// `WrongMission`); the number of peers decoded.
    fn decode_peers(&mut self, msgs: &[&[u8]]) -> Result<usize, SessionError> {
        if msgs.len() > MAX_AGENTS - 1 {
            return Err(too_many(msgs.len()));
        }
        for (i, m) in msgs.iter().enumerate() {
            decode_knowledge_revised(m, &mut self.peers[i], &mut self.revs[i])
                .map_err(|e| received_err(i, e))?;
            self.agent
                .check_peer(&self.peers[i], &self.revs[i])
                .map_err(|e| received_err(i, e))?;
        }
        Ok(msgs.len())
    }

    /// The plan delta for the teammates whose knowledge messages are `peers`
    /// into `out` (its length).
    pub(crate) fn delta_message(
        &mut self,
        peers: &[&[u8]],
        out: &mut [u8],
    ) -> Result<usize, SessionError> {
        let n = self.decode_peers(peers)?;
        let mut held: heapless::Vec<&Revisions, MAX_AGENTS> = heapless::Vec::new();
        for r in &self.revs[..n] {
            // At most MAX_AGENTS (decode_peers' bound).
            let _ = held.push(r);
        }
        let msg = &mut self.deltas[MAX_AGENTS - 1];
        self.agent.delta_for(&held, msg);
        nartplan_core::wire::encode_plan_delta(msg, out)
            .map_err(|e| SessionError::Flight(Input::Rendezvous, FlightError::Wire(e)))
    }

    /// A meeting at `step` of `members` with the received messages `msgs`
    /// (knowledge messages and plan deltas, any order: the `k`-th delta goes
    /// with the `k`-th knowledge message), replanning with `cfg` if given.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn meet(
        &mut self,
        m: &Mission,
        chain: &mut Chain,
        step: u16,
        members: u32,
        msgs: &[&[u8]],
        cfg: Option<&PlannerConfig>,
    ) -> Result<Meeting, SessionError> {
        let (mut nk, mut nd) = (0usize, 0usize);
        for (i, bytes) in msgs.iter().enumerate() {
            let env = open(bytes).map_err(|e| received_err(i, e))?;
            match env.kind {
                Kind::Knowledge => {
                    if nk == MAX_AGENTS - 1 {
                        return Err(too_many(MAX_AGENTS));
                    }
                    decode_knowledge_revised(bytes, &mut self.peers[nk], &mut self.revs[nk])
                        .map_err(|e| received_err(i, e))?;
                    nk += 1;
                }
                Kind::PlanDelta => {
                    if nd == MAX_AGENTS - 1 {
                        return Err(too_many(MAX_AGENTS));
                    }
                    decode_plan_delta(bytes, &mut self.deltas[nd])
                        .map_err(|e| received_err(i, e))?;
                    nd += 1;
                }
                got => {
                    return Err(received_err(
                        i,
                        nartplan_core::wire::WireError::WrongKind {
                            expected: Kind::Knowledge,
                            got,
                        },
                    ))
                }
            }
        }
        if nd > nk {
            // A delta without the knowledge message of its sender.
            return Err(received_err(
                msgs.len().saturating_sub(1),
                nartplan_core::wire::WireError::WrongKind {
                    expected: Kind::Knowledge,
                    got: Kind::PlanDelta,
                },
            ));
        }
        let mut received: heapless::Vec<Received<'_>, MAX_AGENTS> = heapless::Vec::new();
        for k in 0..nk {
            // At most MAX_AGENTS - 1 (checked above).
            let _ = received.push(Received {
                knowledge: &self.peers[k],
                revisions: &self.revs[k],
                delta: (k < nd).then(|| &self.deltas[k]),
            });
        }
        self.agent
            .meet(
                m,
                step,
                members,
                &received,
                cfg,
                &mut self.scratch,
                chain,
                &mut |_| true,
            )
            .map_err(flight_err(Input::Rendezvous))
    }
}

/// More messages of one kind than a team has teammates.
fn too_many(requested: usize) -> SessionError {
    SessionError::Flight(
        Input::Rendezvous,
        FlightError::Core(Error::CapacityExceeded {
            what: Item::Agents,
            limit: MAX_AGENTS - 1,
            requested,
        }),
    )
}
