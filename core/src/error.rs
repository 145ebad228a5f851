//! The one error type of the core: every rejected input names itself and the limit.

use core::fmt;

/// A countable thing with a compile-time capacity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Item {
    /// Agents in the mission.
    Agents,
    /// Cells of the grid (`width * height`).
    Cells,
    /// Cells in one path (steps).
    PathSteps,
    /// Vertices of the area of interest.
    AoiVertices,
    /// Mobile external entities.
    MobileEntities,
    /// Rendezvous steps (`n_meetings` of a global-rendezvous use case).
    Meetings,
    /// Values given for a per-cell table (POC map or valid mask).
    CellValues,
    /// UAVs in a plan.
    PlanPaths,
    /// Bytes of an output buffer.
    BufferBytes,
    /// Annealing chains of one run ([`crate::MAX_CHAINS`]).
    Chains,
}

/// A numeric parameter of the mission.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Param {
    /// Grid width, cells.
    GridWidth,
    /// Grid height, cells.
    GridHeight,
    /// Side of a cell, metres.
    CellSize,
    /// Altitude step between agents, metres.
    AltitudeStep,
    /// Probability of detection per visit.
    Pod,
    /// Energy budget per UAV, energy units.
    EnergyBudget,
    /// Energy per metre flown.
    EnergyPerMetre,
    /// Energy per degree turned.
    EnergyPerDegree,
    /// Transmit power, dBm.
    TxPower,
    /// Transmit antenna gain, dBi.
    TxGain,
    /// Receive antenna gain, dBi.
    RxGain,
    /// Carrier frequency, Hz.
    Frequency,
    /// Receiver sensitivity `c_min`, dBm.
    Sensitivity,
    /// Path-loss exponent `n`.
    PathLossExponent,
    /// Reference distance `d0`, metres.
    ReferenceDistance,
    /// System loss, dB.
    SystemLoss,
    /// Fade margin, dB.
    FadeMargin,
    /// Log-normal shadowing standard deviation, dB.
    ShadowingSigma,
    /// Required link probability.
    LinkProbability,
    /// Measured loss at the reference distance, dB.
    ReferenceLoss,
    /// The free-space loss at the reference distance computed from the
    /// frequency, the speed of light and `d0` (when no measured loss is given), dB.
    FreeSpaceLoss,
    /// Speed of light, m/s.
    SpeedOfLight,
    /// CSI slope `k` (per dB, or per metre in distance mode).
    CsiK,
    /// CSI tolerance `eps` (dB, or metres in distance mode).
    CsiEps,
    /// Communication range of the distance-only model, metres.
    Range,
    /// Reference number of meetings `n_meetings`.
    Meetings,
    /// Update period `T_sys`, steps.
    UpdatePeriod,
    /// Reporting period `tau = lifetime / n_meetings`, steps.
    Tau,
    /// Discount `eps_J` of the objective, per step.
    Discount,
    /// Cooperation weight `w1`.
    W1,
    /// Cooperation weight `w2`.
    W2,
    /// POC total requested for a generated map.
    PocTotal,
    /// The values of a POC table, by their sum over the valid cells (a table
    /// rescaled to a total must sum to a finite value the rescale keeps finite).
    PocValues,
    /// Standard deviation of Gaussian POC component `k` (its index), cells.
    GaussianSigma(u16),
    /// Weight of Gaussian POC component `k`.
    GaussianWeight(u16),
    /// Centre (x or y) of Gaussian POC component `k`, cells.
    GaussianCentre(u16),
    /// Initial annealing temperature `T_init`.
    InitialTemperature,
    /// Final annealing temperature `T_end` (at most `T_init`).
    FinalTemperature,
    /// Annealing cooling factor `alpha`.
    Cooling,
    /// Annealing candidates per temperature level `L_k`.
    CandidatesPerLevel,
    /// Number of annealing chains.
    Chains,
    /// Energy a UAV still has at the start of a remainder mission, units.
    RemainingEnergy,
}

/// Which ends of an [`Error::OutOfRange`] range are allowed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bounds {
    /// `min <= value <= max`: `[min, max]`.
    Closed,
    /// `min < value < max`: `(min, max)`.
    Open,
    /// `min < value <= max`: `(min, max]`.
    OpenMin,
    /// `min <= value < max`: `[min, max)`.
    OpenMax,
}

impl Bounds {
    /// Whether `min` itself is allowed.
    pub const fn min_allowed(self) -> bool {
        matches!(self, Bounds::Closed | Bounds::OpenMax)
    }

    /// Whether `max` itself is allowed.
    pub const fn max_allowed(self) -> bool {
        matches!(self, Bounds::Closed | Bounds::OpenMin)
    }

    /// Whether `value` lies in the range from `min` to `max` with these
    /// ends (never for NaN).
    pub fn contains(self, value: f32, min: f32, max: f32) -> bool {
        let above = if self.min_allowed() {
            value >= min
        } else {
            value > min
        };
        let below = if self.max_allowed() {
            value <= max
        } else {
            value < max
        };
        above && below
    }
}

/// Why a mission, a plan or a parameter was rejected.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// More `what` than the compile-time capacity `limit`.
    CapacityExceeded {
        /// What overflowed.
        what: Item,
        /// The capacity.
        limit: usize,
        /// How many were asked for.
        requested: usize,
    },
    /// A numeric parameter outside its range (NaN and infinities included).
    /// `min`/`max` are the bounds; `bounds` says which of them are allowed.
    /// A bound of `f32::INFINITY` (or `-f32::INFINITY`) means no limit on
    /// that side (the message then reads "must be at least 1", "must be
    /// finite and greater than 0"). A parameter that counts something
    /// ([`Param::is_integer`]) prints its value and bounds as integers.
    OutOfRange {
        /// The parameter.
        what: Param,
        /// The value given.
        value: f32,
        /// Lower bound.
        min: f32,
        /// Upper bound.
        max: f32,
        /// Which of the bounds are themselves allowed.
        bounds: Bounds,
    },
    /// An annealing schedule that needs more temperature levels than
    /// [`crate::plan::MAX_LEVELS`]: `t_init * alpha^k` (computed by repeated
    /// multiplication in f32) is still at least `t_end` after `limit` levels.
    ScheduleTooLong {
        /// The initial temperature `T_init`.
        t_init: f32,
        /// The final temperature `T_end`.
        t_end: f32,
        /// The cooling factor `alpha`.
        alpha: f32,
        /// The most levels a schedule may have ([`crate::plan::MAX_LEVELS`]).
        limit: u32,
    },
    /// The grid has no cells.
    EmptyGrid,
    /// The grid has no valid cell.
    NoValidCells,
    /// A per-cell table was given with the wrong number of values.
    CellCountMismatch {
        /// Values expected (`width * height`).
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// A POC value is NaN, infinite or negative.
    InvalidPoc {
        /// Cell x.
        x: u16,
        /// Cell y.
        y: u16,
        /// The value.
        value: f32,
    },
    /// The POC map sums to more than 1.
    PocTotalAboveOne {
        /// The sum of the map.
        total: f32,
    },
    /// The POC map has no mass: its total is 0, or every valid cell's value is 0.
    PocNoMass,
    /// A Gaussian POC component adds nothing to any valid cell: its centre is
    /// too far from every valid cell centre for its sigma (its density
    /// underflows to 0 there).
    ComponentOffGrid {
        /// Component index.
        component: u16,
        /// Centre x, cells.
        x: f32,
        /// Centre y, cells.
        y: f32,
        /// Standard deviation, cells.
        sigma: f32,
    },
    /// A cell coordinate lies off the grid.
    CellOffGrid {
        /// Cell x.
        x: i32,
        /// Cell y.
        y: i32,
        /// Grid width, cells.
        width: u16,
        /// Grid height, cells.
        height: u16,
    },
    /// A cell is on the grid but not valid (outside the area or a no-fly zone).
    CellNotValid {
        /// Cell x.
        x: u16,
        /// Cell y.
        y: u16,
    },
    /// An agent of the wrong kind for the operation (e.g. a start cell for an entity).
    WrongAgentKind {
        /// Agent index.
        agent: u8,
    },
    /// A static entity was added without its cell.
    MissingEntityCell {
        /// Agent index.
        agent: u8,
    },
    /// The mission has no UAV.
    NoUav,
    /// The mission has a mobile entity but its grid has no usable AoI vertices
    /// (default: the four corner cells, which must be valid).
    AoiRequired,
    /// The mobile entity's route cannot connect two consecutive AoI vertices.
    RouteDisconnected {
        /// Index of the AoI vertex the segment starts from.
        from_vertex: u8,
    },
    /// A plan gives a path for an agent index that the mission does not have,
    /// or a different number of UAV paths than the mission has UAVs.
    PlanAgentMismatch {
        /// UAVs in the mission.
        expected: usize,
        /// Paths in the plan.
        got: usize,
    },
    /// A UAV path is empty.
    EmptyPath {
        /// UAV index (counting UAVs only).
        uav: u8,
    },
    /// A path step is not a move to one of the 8 neighbours.
    NotAdjacent {
        /// UAV index (counting UAVs only).
        uav: u8,
        /// Step of the offending cell.
        step: u16,
    },
    /// A path visits a cell that is not valid.
    PathCellNotValid {
        /// UAV index (counting UAVs only).
        uav: u8,
        /// Step of the offending cell.
        step: u16,
    },
    /// A path does not start at the UAV's fixed start cell.
    WrongStart {
        /// UAV index (counting UAVs only).
        uav: u8,
    },
    /// A path uses more energy than the budget.
    OverBudget {
        /// UAV index (counting UAVs only).
        uav: u8,
        /// Energy the path needs, units.
        used: f32,
        /// The budget, units.
        budget: f32,
    },
    /// An external entity's position in a plan differs from the mission's.
    EntityMismatch {
        /// Agent index.
        agent: u8,
        /// First step that differs.
        step: u16,
    },
    /// Replanning: a flying UAV's path ends before the rendezvous step.
    StepBeyondPath {
        /// UAV index (counting UAVs only).
        uav: u8,
        /// The step asked for.
        step: u16,
        /// Cells in the UAV's path.
        len: u16,
    },
    /// Replanning: a different number of UAV states than the mission has UAVs.
    StateCountMismatch {
        /// UAVs in the mission.
        expected: usize,
        /// States given.
        got: usize,
    },
    /// Replanning: a different number of last-exchange entries than the mission has agents.
    ExchangeCountMismatch {
        /// Agents in the mission.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// Replanning: a UAV's state cell is not its plan's cell at the rendezvous step.
    StateCellMismatch {
        /// UAV index (counting UAVs only).
        uav: u8,
        /// The rendezvous step.
        step: u16,
        /// The plan's cell at that step.
        plan: u16,
        /// The state's cell.
        state: u16,
    },
    /// A heading that is not a direction index `0..=7`.
    InvalidHeading {
        /// UAV index (counting UAVs only).
        uav: u8,
        /// The value given.
        heading: u8,
    },
    /// Replanning: a UAV's state heading is not the direction of its plan's last move before the rendezvous step.
    StateHeadingMismatch {
        /// UAV index (counting UAVs only).
        uav: u8,
        /// The rendezvous step.
        step: u16,
        /// The plan's heading (`None`: no move before the step).
        plan: Option<u8>,
        /// The state's heading.
        state: Option<u8>,
    },
    /// A last exchange after the step the remainder mission starts at.
    ExchangeAfterStart {
        /// Agent index.
        agent: u8,
        /// The step given.
        step: u16,
        /// The start step `s0` (absolute).
        s0: u16,
    },
    /// Replanning: every UAV is lost.
    NoFlyingUav,
    /// Group replanning: the meeting's member mask names a UAV that cannot be
    /// a member: `uav` is beyond the mission's UAVs or lost (not flying);
    /// `None`: the mask names no UAV at all.
    InvalidMember {
        /// The offending UAV index (counting UAVs only); `None` for an empty mask.
        uav: Option<u8>,
        /// UAVs in the mission.
        uavs: u8,
    },
    /// A candidate budget of 0 (`PlannerConfig::budget = Some(0)`): a run needs
    /// at least one candidate; `None` means no cap.
    ZeroBudget,
    /// An agent index the mission does not have.
    NoSuchAgent {
        /// The index given.
        agent: usize,
        /// Agents in the mission.
        agents: usize,
    },
    /// A global rendezvous (Baselines B and C) that no plan can meet, found
    /// before the search: two UAVs have no usable link even in the same cell
    /// (at their altitude difference), or the UAVs with a fixed start cell
    /// that can fly that far cannot all be, at exactly that step, in one
    /// cell or in one meeting area (the cells around a centre within which
    /// every two UAVs have a usable link; `plan::attraction`).
    RendezvousUnmeetable {
        /// The rendezvous step (absolute, from the start of the mission).
        step: u16,
        /// The two UAVs without a link in one cell; `None`: no common cell or
        /// meeting area in reach.
        uavs: Option<(u8, u8)>,
    },
}

impl fmt::Display for Item {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Item::Agents => "agents",
            Item::Cells => "grid cells (width * height)",
            Item::PathSteps => "cells in a path",
            Item::AoiVertices => "AoI vertices",
            Item::MobileEntities => "mobile external entities",
            Item::Meetings => "rendezvous steps (n_meetings)",
            Item::CellValues => "per-cell values",
            Item::PlanPaths => "UAV paths in the plan",
            Item::BufferBytes => "buffer bytes",
            Item::Chains => "annealing chains",
        })
    }
}

impl Param {
    /// Whether the parameter counts something (cells, meetings, candidates,
    /// chains): its value and bounds are whole numbers and print as such.
    pub const fn is_integer(self) -> bool {
        matches!(
            self,
            Param::GridWidth
                | Param::GridHeight
                | Param::Meetings
                | Param::CandidatesPerLevel
                | Param::Chains
        )
    }

    /// The parameter's name as it appears in a mission file.
    pub const fn name(self) -> &'static str {
        match self {
            Param::GridWidth => "grid.width",
            Param::GridHeight => "grid.height",
            Param::CellSize => "grid.cell_m",
            Param::AltitudeStep => "grid.altitude_step_m",
            Param::Pod => "sensor.pod",
            Param::EnergyBudget => "energy.budget",
            Param::EnergyPerMetre => "energy.per_metre",
            Param::EnergyPerDegree => "energy.per_degree",
            Param::TxPower => "radio.tx_power_dbm",
            Param::TxGain => "radio.tx_gain_dbi",
            Param::RxGain => "radio.rx_gain_dbi",
            Param::Frequency => "radio.frequency_hz",
            Param::Sensitivity => "radio.sensitivity_dbm",
            Param::PathLossExponent => "radio.path_loss_exponent",
            Param::ReferenceDistance => "radio.reference_distance_m",
            Param::SystemLoss => "radio.system_loss_db",
            Param::FadeMargin => "radio.fade_margin_db",
            Param::ShadowingSigma => "radio.shadowing_sigma_db",
            Param::LinkProbability => "radio.link_probability",
            Param::ReferenceLoss => "radio.reference_loss_db",
            Param::FreeSpaceLoss => {
                "free-space loss at radio.reference_distance_m (from radio.frequency_hz and radio.speed_of_light)"
            }
            Param::SpeedOfLight => "radio.speed_of_light",
            Param::CsiK => "radio.csi_k",
            Param::CsiEps => "radio.csi_eps",
            Param::Range => "radio.range_m",
            Param::Meetings => "cooperation.n_meetings",
            Param::UpdatePeriod => "cooperation.t_sys",
            Param::Tau => "tau (lifetime / n_meetings)",
            Param::Discount => "cooperation.discount",
            Param::W1 => "cooperation.w1",
            Param::W2 => "cooperation.w2",
            Param::PocTotal => "poc.total",
            Param::PocValues => "poc.values (their sum over the valid cells)",
            Param::GaussianSigma(_) => "poc.components.sigma",
            Param::GaussianWeight(_) => "poc.components.weight",
            Param::GaussianCentre(_) => "poc.components.x/y",
            Param::InitialTemperature => "schedule t_init",
            Param::FinalTemperature => "schedule t_end",
            Param::Cooling => "schedule alpha",
            Param::CandidatesPerLevel => "schedule per_level (candidates per level)",
            Param::Chains => "chains",
            Param::RemainingEnergy => "uav state energy (remaining, units)",
        }
    }
}

impl fmt::Display for Param {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Param::GaussianSigma(k) => write!(f, "poc.components[{k}].sigma"),
            Param::GaussianWeight(k) => write!(f, "poc.components[{k}].weight"),
            Param::GaussianCentre(k) => write!(f, "poc.components[{k}].x/y"),
            _ => f.write_str(self.name()),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::CapacityExceeded { what, limit, requested } => write!(
                f,
                "capacity exceeded: {requested} {what} requested, at most {limit} supported"
            ),
            Error::OutOfRange { what, value, min, max, bounds } => {
                let int = what.is_integer();
                if int {
                    write!(f, "{what} = {} is out of range: must be ", Value(value, int))?;
                } else {
                    // The bound it is past, so a value just past it shows as such.
                    let over = value > max || (value == max && !bounds.max_allowed());
                    let past = Past::new(value, if over { max } else { min });
                    write!(f, "{what} = {past} is out of range: must be ")?;
                }
                write_range(f, min, max, bounds, int)
            }
            Error::ScheduleTooLong { t_init, t_end, alpha, limit } => write!(
                f,
                "the schedule (t_init = {}, t_end = {}, alpha = {}) needs more than {limit} temperature levels, the most supported: t_init * alpha^k stays >= t_end; lower alpha or raise t_end",
                Num(t_init),
                Num(t_end),
                Past::new(alpha, 1.0)
            ),
            Error::EmptyGrid => f.write_str("the grid has no cells (width or height is 0)"),
            Error::NoValidCells => f.write_str("the grid has no valid cell"),
            Error::CellCountMismatch { expected, got } => write!(
                f,
                "a per-cell table has {got} values, the grid has {expected} cells"
            ),
            Error::InvalidPoc { x, y, value } => write!(
                f,
                "POC of cell ({x}, {y}) is {}: must be finite and >= 0",
                Num(value)
            ),
            Error::PocTotalAboveOne { total } => {
                write!(f, "the POC map sums to {}: must be at most 1", Past::new(total, 1.0))
            }
            Error::PocNoMass => f.write_str(
                "the POC map has no mass (poc.total is 0, or every valid cell's value is 0): it must hold some probability",
            ),
            Error::ComponentOffGrid { component, x, y, sigma } => write!(
                f,
                "poc.components[{component}] at ({}, {}) contributes nothing to the grid: too far from every valid cell for its sigma {}",
                Num(x),
                Num(y),
                Num(sigma)
            ),
            Error::CellOffGrid { x, y, width, height } => write!(
                f,
                "cell ({x}, {y}) is off the {width} x {height} grid"
            ),
            Error::CellNotValid { x, y } => {
                write!(f, "cell ({x}, {y}) is not valid (outside the area or no-fly)")
            }
            Error::WrongAgentKind { agent } => {
                write!(f, "agent {agent} is of the wrong kind for this operation")
            }
            Error::MissingEntityCell { agent } => {
                write!(f, "static entity (agent {agent}) needs its cell")
            }
            Error::NoUav => f.write_str("the mission has no UAV"),
            Error::AoiRequired => f.write_str(
                "a mobile entity needs AoI vertices: the grid's corner cells are not all valid, so grid.aoi must list them",
            ),
            Error::RouteDisconnected { from_vertex } => write!(
                f,
                "the mobile entity's route cannot reach the AoI vertex after vertex {from_vertex}"
            ),
            Error::PlanAgentMismatch { expected, got } => write!(
                f,
                "the plan has {got} UAV paths, the mission has {expected} UAVs"
            ),
            Error::EmptyPath { uav } => write!(f, "path of uav{uav} is empty"),
            Error::NotAdjacent { uav, step } => write!(
                f,
                "path of uav{uav}: step {step} is not a move to a neighbouring cell"
            ),
            Error::PathCellNotValid { uav, step } => write!(
                f,
                "path of uav{uav}: the cell at step {step} is not valid"
            ),
            Error::WrongStart { uav } => write!(
                f,
                "path of uav{uav} does not start at its fixed start cell"
            ),
            Error::OverBudget { uav, used, budget } => write!(
                f,
                "path of uav{uav} needs {} energy units, over its budget of {}",
                Num(used),
                Num(budget)
            ),
            Error::EntityMismatch { agent, step } => write!(
                f,
                "agent {agent}: the plan's position at step {step} differs from the mission's"
            ),
            Error::StepBeyondPath { uav, step, len } => write!(
                f,
                "uav{uav} is flying at step {step} but its path has only {len} cells"
            ),
            Error::StateCountMismatch { expected, got } => write!(
                f,
                "{got} UAV states given, the mission has {expected} UAVs"
            ),
            Error::ExchangeCountMismatch { expected, got } => write!(
                f,
                "{got} last-exchange entries given, the mission has {expected} agents"
            ),
            Error::StateCellMismatch { uav, step, plan, state } => write!(
                f,
                "uav{uav}: state cell {state} differs from the plan's cell {plan} at step {step}"
            ),
            Error::InvalidHeading { uav, heading } => write!(
                f,
                "uav{uav}: heading {heading} is not a direction index (0..=7)"
            ),
            Error::StateHeadingMismatch { uav, step, plan, state } => {
                write!(f, "uav{uav}: state heading ")?;
                write_heading(f, state)?;
                write!(f, " differs from the plan's heading ")?;
                write_heading(f, plan)?;
                write!(f, " at step {step}")
            }
            Error::ExchangeAfterStart { agent, step, s0 } => write!(
                f,
                "agent {agent}: last exchange at step {step} is after the start step {s0}"
            ),
            Error::NoFlyingUav => f.write_str("every UAV is lost: nothing to replan"),
            Error::InvalidMember {
                uav: Some(u),
                uavs,
            } => write!(
                f,
                "uav{u} cannot be a member of the meeting: it is lost or beyond the mission's {uavs} UAVs"
            ),
            Error::InvalidMember { uav: None, .. } => {
                f.write_str("the meeting has no member: its member mask is 0")
            }
            Error::ZeroBudget => f.write_str(
                "budget = 0 candidates: give at least 1, or no budget (None) for no cap",
            ),
            Error::NoSuchAgent { agent, agents } => write!(
                f,
                "agent {agent} does not exist: the mission has {agents} agents"
            ),
            Error::RendezvousUnmeetable {
                step,
                uavs: Some((a, b)),
            } => write!(
                f,
                "the rendezvous at step {step} cannot be met: UAVs {a} and {b} have no usable link even in the same cell (their altitude difference is too large for the link)"
            ),
            Error::RendezvousUnmeetable { step, uavs: None } => write!(
                f,
                "the rendezvous at step {step} cannot be met: the UAVs with a fixed start cell cannot all reach, at exactly that step, one cell or the cells around one within link range of each other"
            ),
        }
    }
}

/// A value in a message: an integer when `int` (a parameter that counts
/// something) and it is a whole number, else [`Num`].
struct Value(f32, bool);

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let Value(x, int) = *self;
        // A whole f32 in the range of `u32` (or, negative, of `i32`)
        // converts exactly; those two printers are linked anyway, a 64-bit
        // one would add 0.3 KB of flash on the M4 for counts no capacity
        // reaches.
        if int && (0.0..4_294_967_296.0).contains(&x) && (x as u32) as f32 == x {
            write!(f, "{}", x as u32)
        } else if int && (-2_147_483_648.0..0.0).contains(&x) && (x as i32) as f32 == x {
            write!(f, "{}", x as i32)
        } else {
            Num(x).fmt(f)
        }
    }
}

/// The allowed range of an [`Error::OutOfRange`], after "must be ": an
/// interval (`in (0, 1]`), or a one-sided statement when a bound is infinite
/// (`at least 1`, `finite and greater than 0`, `at most 5`).
fn write_range(
    f: &mut fmt::Formatter<'_>,
    min: f32,
    max: f32,
    bounds: Bounds,
    int: bool,
) -> fmt::Result {
    let (lo, hi) = (Value(min, int), Value(max, int));
    let below = min == f32::NEG_INFINITY;
    let above = max == f32::INFINITY;
    // An excluded infinite bound excludes the infinity itself.
    let finite = (below && !bounds.min_allowed()) || (above && !bounds.max_allowed());
    if below && above {
        return f.write_str(if finite { "finite" } else { "a number" });
    }
    if finite {
        f.write_str("finite and ")?;
    }
    match (below, above) {
        (false, true) if bounds.min_allowed() => write!(f, "at least {lo}"),
        (false, true) => write!(f, "greater than {lo}"),
        (true, false) if bounds.max_allowed() => write!(f, "at most {hi}"),
        (true, false) => write!(f, "less than {hi}"),
        _ => {
            let l = if bounds.min_allowed() { '[' } else { '(' };
            let r = if bounds.max_allowed() { ']' } else { ')' };
            write!(f, "in {l}{lo}, {hi}{r}")
        }
    }
}

/// A heading for messages: its index, or "none".
fn write_heading(f: &mut fmt::Formatter<'_>, h: Option<u8>) -> fmt::Result {
    match h {
        Some(d) => write!(f, "{d}"),
        None => f.write_str("none"),
    }
}

/// Result with the core's [`Error`].
pub type Result<T> = core::result::Result<T, Error>;

/// Checks that `value` lies between `min` and `max` with the ends `bounds`
/// allows ([`Bounds::contains`]; NaN never does), else the
/// [`Error::OutOfRange`] that states exactly that range.
pub(crate) fn check_range(
    what: Param,
    value: f32,
    min: f32,
    max: f32,
    bounds: Bounds,
) -> Result<f32> {
    if bounds.contains(value, min, max) {
        Ok(value)
    } else {
        Err(Error::OutOfRange {
            what,
            value,
            min,
            max,
            bounds,
        })
    }
}

/// An `f32` in an error message: 6 significant digits, trailing zeros
/// dropped; plain for `1e-4 <= |x| < 1e7` (`0.648`, `2000`, `-3.5`), else
/// `d.ddddde±k` (`1e12`, `1.23457e7`); `NaN`, `inf`, `-inf`, `0`.
///
/// Written here because core's float formatting (shortest round-trip
/// digits) costs about 17 KB of flash on a Cortex-M4, 13 % of the library;
/// an error message needs the value, not its last bit. Scaling by powers of
/// ten in f32 (exact up to 10^10, applied in such steps) keeps the relative
/// error below 1e-6, under the 6th digit. Public for the messages of the C
/// library (`nartplan-ffi`), which has the same flash budget.
pub struct Num(pub f32);

/// 10^0 ..= 10^10, all exact in f32.
const POW10: [f32; 11] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10];

/// `x * 10^p` in f32, in exact steps of at most 10^10.
fn scale10(mut x: f32, mut p: i32) -> f32 {
    while p > 10 {
        x *= 1e10;
        p -= 10;
    }
    while p < -10 {
        x /= 1e10;
        p += 10;
    }
    if p >= 0 {
        x * POW10[p as usize]
    } else {
        x / POW10[(-p) as usize]
    }
}

/// The 6 significant digits `d` (`100000 <= d <= 999999`) and the decimal
/// exponent `k` of a finite `a > 0`: `a ≈ d * 10^(k - 5)`.
fn digits6(a: f32) -> (u32, i32) {
    let bits = a.to_bits();
    let exp = ((bits >> 23) & 0xff) as i32;
    let e2 = if exp == 0 {
        // Subnormal: the highest set bit of the mantissa.
        -149 + (31 - (bits & 0x7f_ffff).leading_zeros() as i32)
    } else {
        exp - 127
    };
    // floor(e2 log10 2): the decimal exponent, or one less.
    let mut k = (e2 * 30103).div_euclid(100_000);
    let mut scaled = scale10(a, 5 - k);
    if scaled >= 1e6 {
        k += 1;
        scaled = scale10(a, 5 - k);
    }
    let mut d = (scaled + 0.5) as u32;
    if d >= 1_000_000 {
        // 999999.5 and up rounded to 10^6.
        d /= 10;
        k += 1;
    }
    (d.max(100_000), k)
}

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if x.is_nan() {
            return f.write_str("NaN");
        }
        if x < 0.0 {
            f.write_str("-")?;
        }
        let a = x.abs();
        if a.is_infinite() {
            return f.write_str("inf");
        }
        if a == 0.0 {
            return f.write_str("0");
        }
        let (d, k) = digits6(a);
        let mut buf = [b'0'; 6];
        let mut v = d;
        for b in buf.iter_mut().rev() {
            *b = b'0' + (v % 10) as u8;
            v /= 10;
        }
        let used = 6 - buf.iter().rev().take_while(|&&b| b == b'0').count();
        let digits = |r: core::ops::Range<usize>| core::str::from_utf8(&buf[r]).unwrap_or("?");
        if (-4..7).contains(&k) {
            if k < 0 {
                f.write_str("0.")?;
                for _ in 0..(-k - 1) {
                    f.write_str("0")?;
                }
                f.write_str(digits(0..used))
            } else {
                let int = (k + 1) as usize;
                if int >= 6 {
                    f.write_str(digits(0..6))?;
                    (6..int).try_for_each(|_| f.write_str("0"))
                } else {
                    f.write_str(digits(0..int))?;
                    if used > int {
                        f.write_str(".")?;
                        f.write_str(digits(int..used))?;
                    }
                    Ok(())
                }
            }
        } else {
            f.write_str(digits(0..1))?;
            if used > 1 {
                f.write_str(".")?;
                f.write_str(digits(1..used))?;
            }
            write!(f, "e{k}")
        }
    }
}

/// A value refused against `bound`, in an error message: as [`Num`], unless
/// it is within `5e-6` of the bound, relatively (where its 6 digits may be
/// the bound's: `1.0000001` against `1`), then `bound + d` or `bound - d`
/// with `d` the exact difference (exact in f32 for values within a factor
/// 2, Sterbenz), so a message never shows a refused value as the bound
/// itself (an `f64` input closer to its bound than f32 resolves shows as the
/// bound).
pub struct Past {
    /// The value refused.
    value: f32,
    /// The bound it is past.
    bound: f32,
}

impl Past {
    /// `value` against `bound`.
    pub fn new(value: f32, bound: f32) -> Past {
        Past { value, bound }
    }
}

impl fmt::Display for Past {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (x, b) = (self.value, self.bound);
        let d = x - b;
        // NaN fails the comparison; a finite value is never refused against
        // an infinite bound.
        if d != 0.0 && d.abs() <= 5e-6 * b.abs() {
            let sign = if d > 0.0 { '+' } else { '-' };
            write!(f, "{} {sign} {}", Num(b), Num(d.abs()))
        } else {
            Num(x).fmt(f)
        }
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::{Bounds, Error, Num, Param, Past};
    use std::string::{String, ToString};

    #[test]
    fn a_value_just_past_its_bound_is_not_shown_as_the_bound() {
        // 1.0000001 is the f32 after 1 (1 + 2^-23 = 1.00000012); its 6 digits are "1".
        let next = f32::from_bits(1.0f32.to_bits() + 1);
        assert_eq!(Past::new(next, 1.0).to_string(), "1 + 1.19209e-7");
        let below = f32::from_bits(1.0f32.to_bits() - 1);
        assert_eq!(Past::new(below, 1.0).to_string(), "1 - 5.96046e-8");
        assert_eq!(Past::new(2.0, 1.0).to_string(), "2");
        assert_eq!(Past::new(-1.5, -1.0).to_string(), "-1.5");
        assert_eq!(
            out_of_range(Param::PocTotal, next, 0.0, 1.0, Bounds::Closed),
            "poc.total = 1 + 1.19209e-7 is out of range: must be in [0, 1]"
        );
        assert_eq!(
            out_of_range(Param::PocTotal, -1e-9, 0.0, 1.0, Bounds::Closed),
            "poc.total = -1e-9 is out of range: must be in [0, 1]"
        );
    }

    fn out_of_range(what: Param, value: f32, min: f32, max: f32, bounds: Bounds) -> String {
        Error::OutOfRange {
            what,
            value,
            min,
            max,
            bounds,
        }
        .to_string()
    }

    #[test]
    fn each_end_of_a_range_printed_as_it_is() {
        let pod = |b| out_of_range(Param::Pod, 2.0, 0.0, 1.0, b);
        assert_eq!(
            pod(Bounds::Closed),
            "sensor.pod = 2 is out of range: must be in [0, 1]"
        );
        assert_eq!(
            pod(Bounds::Open),
            "sensor.pod = 2 is out of range: must be in (0, 1)"
        );
        assert_eq!(
            pod(Bounds::OpenMin),
            "sensor.pod = 2 is out of range: must be in (0, 1]"
        );
        assert_eq!(
            pod(Bounds::OpenMax),
            "sensor.pod = 2 is out of range: must be in [0, 1)"
        );
    }

    #[test]
    fn an_infinite_bound_is_no_limit() {
        let inf = f32::INFINITY;
        let t = |b| out_of_range(Param::InitialTemperature, 0.0, 0.0, inf, b);
        assert_eq!(
            t(Bounds::Open),
            "schedule t_init = 0 is out of range: must be finite and greater than 0"
        );
        assert_eq!(
            t(Bounds::OpenMin),
            "schedule t_init = 0 is out of range: must be greater than 0"
        );
        assert_eq!(
            t(Bounds::Closed),
            "schedule t_init = 0 is out of range: must be at least 0"
        );
        let w = |b| out_of_range(Param::W1, 9.0, -inf, 5.0, b);
        assert_eq!(
            w(Bounds::Closed),
            "cooperation.w1 = 9 is out of range: must be at most 5"
        );
        assert_eq!(
            w(Bounds::OpenMax),
            "cooperation.w1 = 9 is out of range: must be less than 5"
        );
        assert_eq!(
            w(Bounds::Open),
            "cooperation.w1 = 9 is out of range: must be finite and less than 5"
        );
    }

    #[test]
    fn counts_print_as_integers() {
        // 12,345,678 and 2^24 = 16,777,216 are exact in f32; Num would give
        // 6 digits (1.23457e7).
        assert_eq!(
            out_of_range(
                Param::Chains,
                12_345_678.0,
                1.0,
                16_777_216.0,
                Bounds::Closed
            ),
            "chains = 12345678 is out of range: must be in [1, 16777216]"
        );
        assert_eq!(
            out_of_range(Param::Meetings, 0.0, 1.0, f32::INFINITY, Bounds::Closed),
            "cooperation.n_meetings = 0 is out of range: must be at least 1"
        );
        // A parameter that is not a count keeps the 6-digit printer.
        assert_eq!(
            out_of_range(Param::EnergyBudget, 12_345_678.0, 0.0, 1e7, Bounds::Closed),
            "energy.budget = 1.23457e7 is out of range: must be in [0, 1e7]"
        );
        // A fraction given for a count prints as it is.
        assert_eq!(
            out_of_range(Param::Chains, 0.5, 1.0, 4096.0, Bounds::Closed),
            "chains = 0.5 is out of range: must be in [1, 4096]"
        );
        // Negative, and the largest u32 range: whole values from -2^31 to
        // 2^32 - 256 (the last f32 below 2^32) print as integers; below
        // -2^31 or from 2^32 on (5e9) they take the 6-digit printer (no
        // capacity or range of the mission reaches them).
        assert_eq!(
            out_of_range(Param::Chains, -3.0, 1.0, 4_294_967_040.0, Bounds::Closed),
            "chains = -3 is out of range: must be in [1, 4294967040]"
        );
        assert_eq!(
            out_of_range(Param::Chains, 5e9, 1.0, 4096.0, Bounds::Closed),
            "chains = 5e9 is out of range: must be in [1, 4096]"
        );
    }

    #[test]
    fn bounds_contain_what_they_print() {
        for (b, lo, hi) in [
            (Bounds::Closed, true, true),
            (Bounds::Open, false, false),
            (Bounds::OpenMin, false, true),
            (Bounds::OpenMax, true, false),
        ] {
            assert_eq!(b.contains(0.0, 0.0, 1.0), lo, "{b:?} at min");
            assert_eq!(b.contains(1.0, 0.0, 1.0), hi, "{b:?} at max");
            assert!(b.contains(0.5, 0.0, 1.0), "{b:?} inside");
            assert!(!b.contains(-0.1, 0.0, 1.0), "{b:?} below");
            assert!(!b.contains(1.1, 0.0, 1.0), "{b:?} above");
            assert!(!b.contains(f32::NAN, 0.0, 1.0), "{b:?} NaN");
        }
    }

    fn show(x: f32) -> String {
        Num(x).to_string()
    }

    #[test]
    fn numbers_by_hand() {
        for (x, want) in [
            (0.648f32, "0.648"),
            (2000.0, "2000"),
            (2001.3, "2001.3"),
            (-3.5, "-3.5"),
            (2.56, "2.56"),
            (1.0, "1"),
            (0.1, "0.1"),
            (0.0001, "0.0001"),
            (0.00001, "1e-5"),
            (1e12, "1e12"),
            (2.412e9, "2.412e9"),
            (12345678.0, "1.23457e7"),
            (9999999.0, "1e7"),
            (999999.94, "1000000"),
            (99999.94, "99999.9"),
            (123456.0, "123456"),
            (1234567.0, "1234570"),
            (0.0, "0"),
            (-0.0, "0"),
            (f32::NAN, "NaN"),
            (f32::INFINITY, "inf"),
            (f32::NEG_INFINITY, "-inf"),
            (f32::MAX, "3.40282e38"),
            (f32::MIN_POSITIVE, "1.17549e-38"),
            (1e-45, "1.4013e-45"),
        ] {
            assert_eq!(show(x), want, "{x:e}");
        }
    }

    #[test]
    fn six_digits_everywhere() {
        // Read back, every printed value is within half a unit of its 6th
        // significant digit (5e-6 relative; 6e-6 allows the f32 scaling).
        // Every 4,660th positive finite f32 (about 459,000; 1,792 under Miri).
        let stride = if cfg!(miri) { 0x12_3456 } else { 0x1234 };
        let mut bits = 1u32;
        while bits < 0x7f80_0000 {
            let x = f32::from_bits(bits);
            let back: f64 = show(x).parse().unwrap();
            let rel = (back - x as f64).abs() / x as f64;
            assert!(rel <= 6e-6, "{x:e} printed as {} ({rel:e})", show(x));
            bits += stride;
        }
    }
}
