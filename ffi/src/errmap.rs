//! The one mapping of core errors to statuses: [`core_status`] for
//! [`nartplan_core::Error`], [`wire_status`] for [`WireError`]. No entry
//! point chooses the status of a core error by hand; it names the input the
//! error is about ([`Input`], [`Content`]) and these functions decide.
//!
//! The variant decides almost always. The input decides only where the same
//! variant can be about different inputs: a cell that is not valid is a bad
//! mission when it is a start or entity cell and a state mismatch when it
//! is a UAV state's cell at a rendezvous; a POC sum above 1 is a bad mission
//! at build and an out-of-range update at a rendezvous; a step beyond a
//! path is a state mismatch for a flying UAV's state and an out-of-range
//! step argument for `nart_uav_state_at`; every content error of a plan is
//! `NART_INVALID_PLAN`.
//!
//! A count that does not match (`CellCountMismatch`, `StateCountMismatch`,
//! `ExchangeCountMismatch`) is `NART_INVALID_ARGUMENT` where the count is
//! an argument of the call that disagrees with the grid or the team, not a
//! bad value of the mission. In a received mission (`Content::Mission`) no
//! argument is wrong: a per-cell table whose length is not its own grid's is
//! a malformed payload, `NART_BAD_MESSAGE` (what `nart_planner_load_mission`
//! documents for a message that is not well formed), as is any other error
//! that would be `NART_INVALID_ARGUMENT` there.
#![forbid(unsafe_code)]

use crate::session::{Refusal, SessionError};
use crate::status::*;
use nartplan_core::flight::FlightError;
use nartplan_core::wire::WireError;
use nartplan_core::Error;

/// Which input of a call a core [`Error`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Input {
    /// The mission: the settings, `nart_planner_build`, a received mission,
    /// the planning configuration.
    Mission,
    /// A plan: given by `nart_set_plan`, received, or the current plan being
    /// evaluated or read at a step.
    Plan,
    /// The inputs of a rendezvous (`nart_replan`): states, last exchanges,
    /// visit counts, POC update.
    Rendezvous,
    /// A step argument (`nart_uav_state_at`).
    Step,
}

/// What a message's content is, for the status of its content errors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Content {
    /// A received mission: content errors are those of `nart_planner_build`.
    Mission,
    /// A received plan: content errors are those of `nart_set_plan`.
    Plan,
    /// A received knowledge snapshot: content errors are a bad message.
    Knowledge,
    /// A snapshot being taken from the caller's arguments: their errors are ranges.
    Capture,
}

/// The status of core error `e` about `input`.
///
/// Every variant the core has today has its arm. `Error` is
/// `#[non_exhaustive]` (another crate), so a catch-all is required: a
/// variant added later gets the input's generic status until it is given
/// its own arm (and `errmap::tests::every_core_error` its row).
pub(crate) fn core_status(e: &Error, input: Input) -> nart_status {
    if input == Input::Plan {
        return match e {
            Error::CapacityExceeded { .. } => NART_CAPACITY_EXCEEDED,
            _ => NART_INVALID_PLAN,
        };
    }
    match e {
        Error::CapacityExceeded { .. } => NART_CAPACITY_EXCEEDED,
        Error::OutOfRange { .. } | Error::ScheduleTooLong { .. } => NART_OUT_OF_RANGE,
        Error::EmptyGrid
        | Error::NoValidCells
        | Error::WrongAgentKind { .. }
        | Error::MissingEntityCell { .. }
        | Error::NoUav
        | Error::AoiRequired
        | Error::RouteDisconnected { .. }
        | Error::PocNoMass
        | Error::RendezvousUnmeetable { .. } => NART_INVALID_MISSION,
        Error::CellCountMismatch { .. }
        | Error::StateCountMismatch { .. }
        | Error::ExchangeCountMismatch { .. }
        | Error::InvalidHeading { .. } => NART_INVALID_ARGUMENT,
        Error::InvalidPoc { .. }
        | Error::CellOffGrid { .. }
        | Error::ExchangeAfterStart { .. }
        | Error::NoSuchAgent { .. }
        | Error::ComponentOffGrid { .. }
        | Error::ZeroBudget => NART_OUT_OF_RANGE,
        Error::PocTotalAboveOne { .. } => match input {
            Input::Rendezvous => NART_OUT_OF_RANGE,
            _ => NART_INVALID_MISSION,
        },
        Error::CellNotValid { .. } => match input {
            Input::Rendezvous => NART_STATE_MISMATCH,
            _ => NART_INVALID_MISSION,
        },
        Error::PlanAgentMismatch { .. }
        | Error::EmptyPath { .. }
        | Error::NotAdjacent { .. }
        | Error::PathCellNotValid { .. }
        | Error::WrongStart { .. }
        | Error::OverBudget { .. }
        | Error::EntityMismatch { .. } => NART_INVALID_PLAN,
        Error::StepBeyondPath { .. } => match input {
            Input::Step => NART_OUT_OF_RANGE,
            _ => NART_STATE_MISMATCH,
        },
        Error::StateCellMismatch { .. } | Error::StateHeadingMismatch { .. } => NART_STATE_MISMATCH,
        Error::NoFlyingUav => NART_NO_FLYING_UAV,
        Error::InvalidMember { .. } => NART_INVALID_ARGUMENT,
        _ => match input {
            Input::Mission => NART_INVALID_MISSION,
            Input::Rendezvous => NART_INVALID_ARGUMENT,
            Input::Plan | Input::Step => NART_INVALID_PLAN,
        },
    }
}

/// The status of wire error `e` while reading (or writing) `what`.
///
/// As [`core_status`]: every variant of today has its arm; a later one is a
/// bad message until it gets one.
pub(crate) fn wire_status(e: &WireError, what: Content) -> nart_status {
    match e {
        WireError::BufferTooSmall { .. } => NART_BUFFER_TOO_SMALL,
        WireError::Truncated { .. } => NART_TRUNCATED,
        WireError::BadCrc { .. } => NART_BAD_CRC,
        WireError::WrongKind { .. } => NART_WRONG_KIND,
        WireError::BadMagic
        | WireError::UnsupportedVersion { .. }
        | WireError::UnknownKind { .. }
        | WireError::PayloadTooLarge { .. }
        | WireError::LengthMismatch { .. }
        | WireError::Malformed => NART_BAD_MESSAGE,
        WireError::Invalid(Error::CapacityExceeded { .. }) => NART_CAPACITY_EXCEEDED,
        WireError::Invalid(e) => match what {
            // A received mission inconsistent with itself (a table of
            // another length than its grid's): a malformed payload.
            Content::Mission => match core_status(e, Input::Mission) {
                NART_INVALID_ARGUMENT => NART_BAD_MESSAGE,
                s => s,
            },
            Content::Plan => core_status(e, Input::Plan),
            Content::Knowledge => NART_BAD_MESSAGE,
            Content::Capture => NART_OUT_OF_RANGE,
        },
        WireError::GridMismatch { .. } | WireError::TeamMismatch { .. } => match what {
            Content::Plan => NART_INVALID_PLAN,
            Content::Mission => NART_BAD_MESSAGE,
            _ => NART_INVALID_ARGUMENT,
        },
        WireError::WrongMission { .. } => NART_WRONG_MISSION,
        // A received frame out of range, as `nart_planner_set_geo_frame` refuses it.
        WireError::InvalidFrame(_) => NART_OUT_OF_RANGE,
        // A received message of another team size than the mission's.
        WireError::RevisionCountMismatch { .. } | WireError::UavOutOfRange { .. } => match what {
            Content::Plan => NART_INVALID_PLAN,
            Content::Mission => NART_BAD_MESSAGE,
            _ => NART_INVALID_ARGUMENT,
        },
        WireError::DeltaOrder { .. } | WireError::RevisionNotNewer { .. } => NART_BAD_MESSAGE,
        WireError::AgentOutOfRange { .. } | WireError::ExchangeAfterStep { .. } => match what {
            Content::Capture => NART_OUT_OF_RANGE,
            _ => NART_BAD_MESSAGE,
        },
        _ => NART_BAD_MESSAGE,
    }
}

/// The status of a failed session call: [`core_status`] or [`wire_status`]
/// for a core or wire error, `NART_WRONG_STATE` for a call made in the wrong
/// stage, [`refusal_status`] for the session's own refusals.
pub(crate) fn session_status(e: &SessionError) -> nart_status {
    match e {
        SessionError::Core(input, e) => core_status(e, *input),
        SessionError::Wire(content, e) => wire_status(e, *content),
        SessionError::WrongState(_) => NART_WRONG_STATE,
        SessionError::Refused(r) => refusal_status(r),
        SessionError::Flight(input, e) => flight_status(e, *input),
    }
}

/// The status of flight-agent error `e` (`nart_flight_*`) about `input`: a
/// core error is [`core_status`]'s about `input`, a received message's error
/// [`wire_status`]'s for a knowledge message, an outgoing one's too (a
/// buffer too small); the agent's own refusals by variant.
pub(crate) fn flight_status(e: &FlightError, input: Input) -> nart_status {
    match e {
        FlightError::NotStarted => NART_WRONG_STATE,
        FlightError::WrongMission { .. } => NART_WRONG_MISSION,
        FlightError::StepOrder { .. }
        | FlightError::NothingObserved { .. }
        | FlightError::PathEnded { .. } => NART_OUT_OF_RANGE,
        FlightError::BadMembers { .. } => NART_INVALID_ARGUMENT,
        FlightError::Received { error, .. } | FlightError::Wire(error) => {
            wire_status(error, Content::Knowledge)
        }
        FlightError::Core(e) => core_status(e, input),
        _ => NART_INVALID_ARGUMENT,
    }
}

/// The status of a value the session refuses itself.
pub(crate) fn refusal_status(r: &Refusal) -> nart_status {
    match r {
        Refusal::StaticEntityWithoutCell
        | Refusal::MobileEntityWithCell
        | Refusal::CountMismatch { .. }
        | Refusal::Setting(_) => NART_INVALID_ARGUMENT,
        Refusal::TooManyComponents(_) => NART_CAPACITY_EXCEEDED,
        Refusal::NoSuchUav { .. }
        | Refusal::GeoFrame(_)
        | Refusal::BaseAltitude(_)
        | Refusal::NonFinitePosition { .. }
        | Refusal::InfiniteHeading(_) => NART_OUT_OF_RANGE,
        Refusal::NoGeoFrame => NART_NOT_FOUND,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nartplan_core::wire::Kind;
    use nartplan_core::{Bounds, Item, Param};

    const INPUTS: [Input; 4] = [Input::Mission, Input::Plan, Input::Rendezvous, Input::Step];
    const CONTENTS: [Content; 4] = [
        Content::Mission,
        Content::Plan,
        Content::Knowledge,
        Content::Capture,
    ];

    /// One value of every variant of the core's `Error` (36 today, the array's length). `expected`
    /// names every variant; `Error` is `#[non_exhaustive]`, so a variant the
    /// core adds later compiles, and must be added here and there.
    fn all_core_errors() -> [Error; 36] {
        [
            Error::CapacityExceeded {
                what: Item::Agents,
                limit: 8,
                requested: 9,
            },
            Error::OutOfRange {
                what: Param::Pod,
                value: 2.0,
                min: 0.0,
                max: 1.0,
                bounds: Bounds::OpenMin,
            },
            Error::ScheduleTooLong {
                t_init: 1.83e-3,
                t_end: 2.11e-5,
                alpha: 0.999_999,
                limit: 1_000_000,
            },
            Error::EmptyGrid,
            Error::NoValidCells,
            Error::CellCountMismatch {
                expected: 4,
                got: 3,
            },
            Error::InvalidPoc {
                x: 0,
                y: 0,
                value: -1.0,
            },
            Error::PocTotalAboveOne { total: 2.0 },
            Error::CellOffGrid {
                x: 9,
                y: 0,
                width: 4,
                height: 4,
            },
            Error::CellNotValid { x: 0, y: 0 },
            Error::WrongAgentKind { agent: 1 },
            Error::MissingEntityCell { agent: 1 },
            Error::NoUav,
            Error::AoiRequired,
            Error::RouteDisconnected { from_vertex: 0 },
            Error::PlanAgentMismatch {
                expected: 2,
                got: 1,
            },
            Error::EmptyPath { uav: 0 },
            Error::NotAdjacent { uav: 0, step: 1 },
            Error::PathCellNotValid { uav: 0, step: 1 },
            Error::WrongStart { uav: 0 },
            Error::OverBudget {
                uav: 0,
                used: 2.0,
                budget: 1.0,
            },
            Error::EntityMismatch { agent: 1, step: 1 },
            Error::StepBeyondPath {
                uav: 0,
                step: 9,
                len: 3,
            },
            Error::StateCountMismatch {
                expected: 2,
                got: 1,
            },
            Error::ExchangeCountMismatch {
                expected: 2,
                got: 1,
            },
            Error::StateCellMismatch {
                uav: 0,
                step: 3,
                plan: 1,
                state: 2,
            },
            Error::InvalidHeading { uav: 0, heading: 9 },
            Error::StateHeadingMismatch {
                uav: 0,
                step: 3,
                plan: Some(1),
                state: Some(2),
            },
            Error::ExchangeAfterStart {
                agent: 0,
                step: 9,
                s0: 3,
            },
            Error::NoFlyingUav,
            Error::NoSuchAgent {
                agent: 9,
                agents: 2,
            },
            Error::PocNoMass,
            Error::ComponentOffGrid {
                component: 1,
                x: 1000.0,
                y: -3.0,
                sigma: 1.0,
            },
            Error::ZeroBudget,
            Error::RendezvousUnmeetable {
                step: 17,
                uavs: None,
            },
            Error::InvalidMember {
                uav: Some(3),
                uavs: 2,
            },
        ]
    }

    /// The expected statuses of `e` for Mission, Plan, Rendezvous, Step,
    /// worked out from the status documentation (status.rs), by variant.
    fn expected(e: &Error) -> [nart_status; 4] {
        const M: nart_status = NART_INVALID_MISSION;
        const P: nart_status = NART_INVALID_PLAN;
        const A: nart_status = NART_INVALID_ARGUMENT;
        const R: nart_status = NART_OUT_OF_RANGE;
        const S: nart_status = NART_STATE_MISMATCH;
        match e {
            Error::CapacityExceeded { .. } => [NART_CAPACITY_EXCEEDED; 4],
            Error::OutOfRange { .. } => [R, P, R, R],
            Error::ScheduleTooLong { .. } => [R, P, R, R],
            Error::EmptyGrid => [M, P, M, M],
            Error::NoValidCells => [M, P, M, M],
            Error::CellCountMismatch { .. } => [A, P, A, A],
            Error::InvalidPoc { .. } => [R, P, R, R],
            Error::PocTotalAboveOne { .. } => [M, P, R, M],
            Error::CellOffGrid { .. } => [R, P, R, R],
            Error::CellNotValid { .. } => [M, P, S, M],
            Error::WrongAgentKind { .. } => [M, P, M, M],
            Error::MissingEntityCell { .. } => [M, P, M, M],
            Error::NoUav => [M, P, M, M],
            Error::AoiRequired => [M, P, M, M],
            Error::RouteDisconnected { .. } => [M, P, M, M],
            Error::PlanAgentMismatch { .. } => [P; 4],
            Error::EmptyPath { .. } => [P; 4],
            Error::NotAdjacent { .. } => [P; 4],
            Error::PathCellNotValid { .. } => [P; 4],
            Error::WrongStart { .. } => [P; 4],
            Error::OverBudget { .. } => [P; 4],
            Error::EntityMismatch { .. } => [P; 4],
            Error::StepBeyondPath { .. } => [S, P, S, R],
            Error::StateCountMismatch { .. } => [A, P, A, A],
            Error::ExchangeCountMismatch { .. } => [A, P, A, A],
            Error::StateCellMismatch { .. } => [S, P, S, S],
            Error::InvalidHeading { .. } => [A, P, A, A],
            Error::StateHeadingMismatch { .. } => [S, P, S, S],
            Error::ExchangeAfterStart { .. } => [R, P, R, R],
            Error::NoFlyingUav => [
                NART_NO_FLYING_UAV,
                P,
                NART_NO_FLYING_UAV,
                NART_NO_FLYING_UAV,
            ],
            Error::NoSuchAgent { .. } => [R, P, R, R],
            Error::PocNoMass => [M, P, M, M],
            Error::ComponentOffGrid { .. } => [R, P, R, R],
            Error::ZeroBudget => [R, P, R, R],
            Error::RendezvousUnmeetable { .. } => [M, P, M, M],
            Error::InvalidMember { .. } => [A, P, A, A],
            // A variant added to the core: give it its row above.
            _ => panic!("core Error variant without an expected status: {e:?}"),
        }
    }

    #[test]
    fn every_core_error() {
        let all = all_core_errors();
        for (i, a) in all.iter().enumerate() {
            for b in &all[..i] {
                assert_ne!(
                    core::mem::discriminant(a),
                    core::mem::discriminant(b),
                    "{a:?} listed twice"
                );
            }
        }
        for e in &all {
            let want = expected(e);
            for (k, input) in INPUTS.iter().enumerate() {
                assert_eq!(core_status(e, *input), want[k], "{e:?} about {input:?}");
            }
        }
    }

    #[test]
    fn every_wire_error() {
        let cap = Error::CapacityExceeded {
            what: Item::Cells,
            limit: 1,
            requested: 2,
        };
        let off = Error::CellOffGrid {
            x: 9,
            y: 0,
            width: 4,
            height: 4,
        };
        let b = NART_BAD_MESSAGE;
        // Rows: the status for Mission, Plan, Knowledge, Capture.
        let rows: [(WireError, [nart_status; 4]); 22] = [
            (
                WireError::BufferTooSmall { needed: 9 },
                [NART_BUFFER_TOO_SMALL; 4],
            ),
            (
                WireError::Truncated { needed: 9, got: 1 },
                [NART_TRUNCATED; 4],
            ),
            (WireError::BadMagic, [b; 4]),
            (WireError::UnsupportedVersion { got: 9 }, [b; 4]),
            (WireError::UnknownKind { got: 9 }, [b; 4]),
            (
                WireError::WrongKind {
                    expected: Kind::Plan,
                    got: Kind::Mission,
                },
                [NART_WRONG_KIND; 4],
            ),
            (WireError::PayloadTooLarge { len: 9, max: 1 }, [b; 4]),
            (
                WireError::LengthMismatch {
                    declared: 1,
                    actual: 2,
                },
                [b; 4],
            ),
            (
                WireError::BadCrc {
                    stored: 1,
                    computed: 2,
                },
                [NART_BAD_CRC; 4],
            ),
            (WireError::Malformed, [b; 4]),
            (
                WireError::WrongMission {
                    expected: 1,
                    found: 2,
                },
                [NART_WRONG_MISSION; 4],
            ),
            (
                WireError::InvalidFrame(nartplan_core::geo::GeoError::Latitude {
                    value: 91.0,
                    limit: 89.5,
                }),
                [NART_OUT_OF_RANGE; 4],
            ),
            (WireError::Invalid(cap), [NART_CAPACITY_EXCEEDED; 4]),
            (
                WireError::Invalid(off),
                [NART_OUT_OF_RANGE, NART_INVALID_PLAN, b, NART_OUT_OF_RANGE],
            ),
            (
                WireError::AgentOutOfRange {
                    agent: 9,
                    n_agents: 2,
                },
                [b, b, b, NART_OUT_OF_RANGE],
            ),
            (
                WireError::ExchangeAfterStep {
                    step: 1,
                    last_exchange: 2,
                },
                [b, b, b, NART_OUT_OF_RANGE],
            ),
            (
                WireError::RevisionCountMismatch {
                    got: 3,
                    expected: 2,
                },
                [
                    NART_BAD_MESSAGE,
                    NART_INVALID_PLAN,
                    NART_INVALID_ARGUMENT,
                    NART_INVALID_ARGUMENT,
                ],
            ),
            (
                WireError::UavOutOfRange { uav: 3, n_uavs: 2 },
                [
                    NART_BAD_MESSAGE,
                    NART_INVALID_PLAN,
                    NART_INVALID_ARGUMENT,
                    NART_INVALID_ARGUMENT,
                ],
            ),
            (WireError::DeltaOrder { uav: 1 }, [b; 4]),
            (
                WireError::RevisionNotNewer {
                    uav: 1,
                    revision: 1,
                    base: 1,
                },
                [b; 4],
            ),
            (
                WireError::GridMismatch {
                    got: 1,
                    expected: 2,
                },
                [
                    NART_BAD_MESSAGE,
                    NART_INVALID_PLAN,
                    NART_INVALID_ARGUMENT,
                    NART_INVALID_ARGUMENT,
                ],
            ),
            (
                WireError::TeamMismatch {
                    got: 3,
                    expected: 4,
                },
                [
                    NART_BAD_MESSAGE,
                    NART_INVALID_PLAN,
                    NART_INVALID_ARGUMENT,
                    NART_INVALID_ARGUMENT,
                ],
            ),
        ];
        for (e, want) in &rows {
            // Names every variant: a new one panics here until it has a row.
            match e {
                WireError::BufferTooSmall { .. }
                | WireError::Truncated { .. }
                | WireError::BadMagic
                | WireError::UnsupportedVersion { .. }
                | WireError::UnknownKind { .. }
                | WireError::WrongKind { .. }
                | WireError::PayloadTooLarge { .. }
                | WireError::LengthMismatch { .. }
                | WireError::BadCrc { .. }
                | WireError::Malformed
                | WireError::Invalid(_)
                | WireError::AgentOutOfRange { .. }
                | WireError::ExchangeAfterStep { .. }
                | WireError::GridMismatch { .. }
                | WireError::TeamMismatch { .. }
                | WireError::WrongMission { .. }
                | WireError::RevisionCountMismatch { .. }
                | WireError::UavOutOfRange { .. }
                | WireError::DeltaOrder { .. }
                | WireError::RevisionNotNewer { .. }
                | WireError::InvalidFrame(_) => {}
                _ => panic!("wire error variant without a row: {e:?}"),
            }
            for (k, what) in CONTENTS.iter().enumerate() {
                assert_eq!(wire_status(e, *what), want[k], "{e:?} in {what:?}");
            }
        }
        // Every wire content error of a mission is the core error's status
        // (that of `nart_planner_build`), except that a received mission has
        // no argument to blame: what is an argument's error at build (a count
        // that does not match) is a malformed message there.
        for e in all_core_errors() {
            if !matches!(e, Error::CapacityExceeded { .. }) {
                let want = match expected(&e)[0] {
                    NART_INVALID_ARGUMENT => NART_BAD_MESSAGE,
                    s => s,
                };
                assert_eq!(
                    wire_status(&WireError::Invalid(e), Content::Mission),
                    want,
                    "{e:?} in a received mission"
                );
            }
        }
        // The counts: a per-cell table of another length than the grid's.
        let count = Error::CellCountMismatch {
            expected: 72,
            got: 64,
        };
        assert_eq!(
            wire_status(&WireError::Invalid(count), Content::Mission),
            NART_BAD_MESSAGE
        );
        assert_eq!(core_status(&count, Input::Mission), NART_INVALID_ARGUMENT);
    }

    #[test]
    fn every_flight_error() {
        let wire = WireError::WrongMission {
            expected: 1,
            found: 2,
        };
        let beyond = Error::StepBeyondPath {
            uav: 0,
            step: 9,
            len: 3,
        };
        // Rows: the status about a Rendezvous (a meeting) and a Step (observe).
        let rows: [(FlightError, [nart_status; 2]); 11] = [
            (FlightError::NotStarted, [NART_WRONG_STATE; 2]),
            (
                FlightError::WrongMission {
                    expected: 1,
                    found: 2,
                },
                [NART_WRONG_MISSION; 2],
            ),
            (
                FlightError::StepOrder {
                    step: 3,
                    expected: 2,
                },
                [NART_OUT_OF_RANGE; 2],
            ),
            (
                FlightError::NothingObserved { step: 0 },
                [NART_OUT_OF_RANGE; 2],
            ),
            (
                FlightError::PathEnded { step: 9, len: 3 },
                [NART_OUT_OF_RANGE; 2],
            ),
            (
                FlightError::BadMembers {
                    members: 4,
                    uav: 0,
                    n_uavs: 2,
                },
                [NART_INVALID_ARGUMENT; 2],
            ),
            (
                FlightError::Received {
                    index: 0,
                    error: wire,
                },
                [NART_WRONG_MISSION; 2],
            ),
            (
                FlightError::Received {
                    index: 1,
                    error: WireError::Truncated { needed: 9, got: 1 },
                },
                [NART_TRUNCATED; 2],
            ),
            (
                FlightError::Wire(WireError::BufferTooSmall { needed: 9 }),
                [NART_BUFFER_TOO_SMALL; 2],
            ),
            (
                FlightError::Core(beyond),
                [NART_STATE_MISMATCH, NART_OUT_OF_RANGE],
            ),
            (
                FlightError::Core(Error::InvalidMember { uav: None, uavs: 2 }),
                [NART_INVALID_ARGUMENT; 2],
            ),
        ];
        for (e, want) in &rows {
            // Names every variant: a new one panics here until it has a row.
            match e {
                FlightError::NotStarted
                | FlightError::WrongMission { .. }
                | FlightError::StepOrder { .. }
                | FlightError::NothingObserved { .. }
                | FlightError::PathEnded { .. }
                | FlightError::BadMembers { .. }
                | FlightError::Received { .. }
                | FlightError::Core(_)
                | FlightError::Wire(_) => {}
                _ => panic!("flight error variant without a row: {e:?}"),
            }
            for (k, input) in [Input::Rendezvous, Input::Step].iter().enumerate() {
                assert_eq!(flight_status(e, *input), want[k], "{e:?} about {input:?}");
                assert_eq!(session_status(&SessionError::Flight(*input, *e)), want[k]);
            }
        }
        // A core error inside a flight error is the one mapping's.
        for e in all_core_errors() {
            for input in INPUTS {
                assert_eq!(
                    flight_status(&FlightError::Core(e), input),
                    core_status(&e, input)
                );
            }
        }
    }

    #[test]
    fn every_session_error() {
        use crate::session::Need;
        let geo = nartplan_core::geo::GeoError::Latitude {
            value: 91.0,
            limit: 89.5,
        };
        // Each refusal with the status the C header documents for it.
        let rows: [(Refusal, nart_status); 11] = [
            (Refusal::StaticEntityWithoutCell, NART_INVALID_ARGUMENT),
            (Refusal::MobileEntityWithCell, NART_INVALID_ARGUMENT),
            (Refusal::TooManyComponents(9), NART_CAPACITY_EXCEEDED),
            (Refusal::NoSuchUav { uav: 2, n_uavs: 2 }, NART_OUT_OF_RANGE),
            (
                Refusal::CountMismatch {
                    name: "n_states",
                    got: 1,
                    expected: 2,
                },
                NART_INVALID_ARGUMENT,
            ),
            (Refusal::NoGeoFrame, NART_NOT_FOUND),
            (Refusal::GeoFrame(geo), NART_OUT_OF_RANGE),
            (Refusal::BaseAltitude(f64::NAN), NART_OUT_OF_RANGE),
            (
                Refusal::NonFinitePosition {
                    x_m: f32::NAN,
                    y_m: 0.0,
                },
                NART_OUT_OF_RANGE,
            ),
            (Refusal::InfiniteHeading(f32::INFINITY), NART_OUT_OF_RANGE),
            (Refusal::Setting("bad"), NART_INVALID_ARGUMENT),
        ];
        for (r, want) in &rows {
            // Names every variant: one added later fails to compile here.
            match r {
                Refusal::StaticEntityWithoutCell
                | Refusal::MobileEntityWithCell
                | Refusal::TooManyComponents(_)
                | Refusal::NoSuchUav { .. }
                | Refusal::CountMismatch { .. }
                | Refusal::NoGeoFrame
                | Refusal::GeoFrame(_)
                | Refusal::BaseAltitude(_)
                | Refusal::NonFinitePosition { .. }
                | Refusal::InfiniteHeading(_)
                | Refusal::Setting(_) => {}
            }
            assert_eq!(session_status(&SessionError::Refused(*r)), *want, "{r:?}");
        }
        for need in [Need::Mission, Need::Plan] {
            assert_eq!(
                session_status(&SessionError::WrongState(need)),
                NART_WRONG_STATE
            );
        }
        // Core and wire errors: exactly the one mapping's statuses.
        for e in all_core_errors() {
            for input in INPUTS {
                assert_eq!(
                    session_status(&SessionError::Core(input, e)),
                    core_status(&e, input)
                );
            }
        }
        let w = WireError::BadCrc {
            stored: 1,
            computed: 2,
        };
        for what in CONTENTS {
            assert_eq!(session_status(&SessionError::Wire(what, w)), NART_BAD_CRC);
        }
    }
}
