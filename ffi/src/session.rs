//! The planner's life cycle and every check of its inputs, in safe Rust:
//! the [`Session`] a `nart_planner` wraps. Its methods take Rust values
//! (slices, core types, the C configuration structs once their enumerations
//! have been checked by the argument layer) and return
//! `Result<T, SessionError>`; the status a C caller gets is chosen from that
//! error by `errmap` alone, and the C boundary (`planner.rs` and the files
//! next to it) only checks pointers, converts C values, holds the call guard
//! and records the last error.
//!
//! Stages: configuring (settings may change, no mission) -> built (a
//! mission, built or loaded, no plan) -> planned (a mission and a valid plan).
//! Every setter sends the session back to configuring, even when it fails.
//! A call that needs a mission or a plan and has none fails with
//! [`SessionError::WrongState`], changing nothing.
//!
//! Where the core validates a value (the mission builder, `poc`, `grid`,
//! `Mission::validate_plan`, the wire decoders, the replan inputs) the
//! session calls it and does not check it again.
#![forbid(unsafe_code)]

#[cfg(test)]
mod tests;

use crate::config::{
    nart_cooperation_config, nart_mission_config, nart_radio_params, NART_OVERRIDE_REWARD,
    NART_OVERRIDE_ROLE_BASED, NART_OVERRIDE_W1, NART_OVERRIDE_W2,
};
use crate::errmap::{Content, Input};
use crate::NART_MAX_GAUSSIANS;
use core::fmt;
use heapless::Vec;
use nartplan_core::capacity::{MAX_AGENTS, MAX_AOI_VERTICES, MAX_CELLS};
use nartplan_core::error::{Num, Past};
use nartplan_core::evaluate::{self, Metrics};
use nartplan_core::geo::{GeoError, GeoFrame, StoredFrame, MAX_HOME_ALT_M};
use nartplan_core::grid::{self, Grid};
use nartplan_core::plan::replan::{self as core_replan, Rendezvous, ReplanOutcome, ReplanScratch};
use nartplan_core::plan::{self, Chain, Outcome, PlannerConfig, Progress};
use nartplan_core::poc::{self, Gaussian};
use nartplan_core::wire::{self, Form, KnowledgeSnapshot, WireError};
use nartplan_core::{
    AgentKind, AgentSpec, Cooperation, Error, Item, Knowledge, KnownVisits, LastExchange, Mission,
    MissionBuilder, Objective, Plan, PocSource, Reward, UavState, UseCase,
};

/// Where a session is in its life cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Stage {
    /// Settings may change; no valid mission.
    Configuring,
    /// The mission is built (or loaded); no plan yet.
    Built,
    /// The mission is built and the current plan is valid for it.
    Planned,
    /// A panic was caught inside a call: nothing but ending it is allowed.
    Poisoned,
}

/// What a call refused for its stage needs first.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Need {
    /// A built or loaded mission.
    Mission,
    /// A plan (planned, set or loaded).
    Plan,
}

/// A value the session refuses itself (no core check covers it); its status
/// is `errmap::refusal_status`'s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Refusal {
    /// A static entity added without its cell.
    StaticEntityWithoutCell,
    /// A mobile entity added with a cell (it follows the AoI route).
    MobileEntityWithCell,
    /// More POC mixture components than `NART_MAX_GAUSSIANS` (the settings' room).
    TooManyComponents(usize),
    /// A UAV index at or past the mission's (or the plan's) UAV count.
    NoSuchUav {
        /// The index given.
        uav: usize,
        /// UAVs there are.
        n_uavs: usize,
    },
    /// An array of an all-meet rendezvous whose length is not the mission's count.
    CountMismatch {
        /// The count, as the C header names it (`"n_states"`).
        name: &'static str,
        /// Its value.
        got: usize,
        /// The mission's.
        expected: usize,
    },
    /// The mission has no geographic frame.
    NoGeoFrame,
    /// A geographic frame out of range.
    GeoFrame(GeoError),
    /// A base altitude, metres above home, out of `[-MAX_HOME_ALT_M, MAX_HOME_ALT_M]` (or NaN).
    BaseAltitude(f64),
    /// A position, metres, that is not finite.
    NonFinitePosition {
        /// x, metres.
        x_m: f32,
        /// y, metres.
        y_m: f32,
    },
    /// An infinite heading, degrees (NaN means no heading).
    InfiniteHeading(f32),
    /// An enumeration of the stored settings that is not valid (the
    /// argument layer checks them on the way in: not reached from C).
    Setting(&'static str),
}

/// Why a session call failed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum SessionError {
    /// A core error about one input of the call.
    Core(Input, Error),
    /// A wire error about a message of the given content.
    Wire(Content, WireError),
    /// The call needs a mission or a plan first.
    WrongState(Need),
    /// A value the session refuses itself.
    Refused(Refusal),
    /// A flight agent's error (`nart_flight_*`) about one input of the call.
    Flight(Input, nartplan_core::flight::FlightError),
}

/// The result of a session call.
pub(crate) type SessionResult<T> = Result<T, SessionError>;

/// Maps a core error about `input` into a [`SessionError`].
fn core_err(input: Input) -> impl Fn(Error) -> SessionError {
    move |e| SessionError::Core(input, e)
}

/// Maps a wire error about `content` into a [`SessionError`].
fn wire_err(content: Content) -> impl Fn(WireError) -> SessionError {
    move |e| SessionError::Wire(content, e)
}

/// A [`SessionError`] with the C entry point it happened in, for the last
/// error's text: the core's or the wire's message as it is; a wrong stage
/// or a refusal names `function`.
pub(crate) struct Describe<'a> {
    /// The error.
    pub(crate) error: &'a SessionError,
    /// The C entry point (`"nart_plan"`).
    pub(crate) function: &'a str,
}

// Numbers through the core's 6-digit formatter (`error::Num`), never core's
// float formatting: every entry point reaches this text, and core's costs
// about 17 KB of flash on a Cortex-M4.
impl fmt::Display for Describe<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let function = self.function;
        match self.error {
            SessionError::Core(_, e) => write!(f, "{e}"),
            SessionError::Wire(_, e) => write!(f, "{e}"),
            SessionError::Flight(_, e) => write!(f, "{function}: {e}"),
            SessionError::WrongState(Need::Mission) => {
                write!(
                    f,
                    "{function} needs a mission: call nart_planner_build or \
                     nart_planner_load_mission first"
                )
            }
            SessionError::WrongState(Need::Plan) => write!(
                f,
                "{function} needs a plan: call nart_plan or nart_set_plan first"
            ),
            SessionError::Refused(r) => match *r {
                Refusal::StaticEntityWithoutCell => {
                    write!(f, "{function}: a static entity needs its cell")
                }
                Refusal::MobileEntityWithCell => write!(
                    f,
                    "{function}: a mobile entity follows the AoI route and takes no cell"
                ),
                Refusal::TooManyComponents(n) => write!(
                    f,
                    "{function}: {n} POC components, more than NART_MAX_GAUSSIANS ({NART_MAX_GAUSSIANS})"
                ),
                Refusal::NoSuchUav { uav, n_uavs } => {
                    write!(f, "{function}: uav {uav} is not below the plan's {n_uavs} UAVs")
                }
                Refusal::CountMismatch {
                    name,
                    got,
                    expected,
                } => write!(f, "{function}: {name} = {got}, the mission needs {expected}"),
                Refusal::NoGeoFrame => write!(f, "{function}: the mission has no geographic frame"),
                Refusal::GeoFrame(e) => write!(f, "geographic frame: {e}"),
                Refusal::BaseAltitude(v) => {
                    // In f32: f64 arithmetic would link soft-float code on the M4.
                    let past = Past::new(v as f32, MAX_HOME_ALT_M.copysign(v) as f32);
                    write!(
                        f,
                        "base_alt_m = {past} m is outside -{max}..{max}",
                        max = Num(MAX_HOME_ALT_M as f32)
                    )
                }
                Refusal::NonFinitePosition { x_m, y_m } => write!(
                    f,
                    "{function}: x_m = {}, y_m = {} must be finite",
                    Num(x_m),
                    Num(y_m)
                ),
                Refusal::InfiniteHeading(deg) => write!(
                    f,
                    "{function}: heading_deg = {} is infinite (NaN: no heading)",
                    Num(deg)
                ),
                Refusal::Setting(text) => write!(f, "{function}: {text}"),
            },
        }
    }
}

/// Where the POC map of the next build comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
enum PocSetting {
    /// `total / |VC|` on every valid cell.
    Uniform { total: f32 },
    /// The table `poc_values[..poc_len]`, rescaled to `total` if given.
    Table { total: Option<f32> },
    /// The mixture `gaussians` scaled to `total`.
    Mixture { total: f32 },
}

/// Where the known visits of a rendezvous come from (`nart_rendezvous`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Known<'a> {
    /// Nothing is known.
    Nothing,
    /// The visit count of each cell.
    Counts(&'a [u16]),
    /// The session's knowledge table, the view of that agent.
    Agent(usize),
}

/// The settings of the next build and the small state of a session.
pub(crate) struct Settings {
    stage: Stage,
    cfg: nart_mission_config,
    has_mask: bool,
    mask: [bool; MAX_CELLS],
    poc: PocSetting,
    poc_values: [f32; MAX_CELLS],
    poc_len: usize,
    gaussians: Vec<Gaussian, NART_MAX_GAUSSIANS>,
    agents: Vec<AgentSpec, MAX_AGENTS>,
    aoi: Vec<(i32, i32), MAX_AOI_VERTICES>,
    /// The geographic frame of the next build, 4-byte aligned.
    geo: Option<StoredFrame>,
    /// The current plan's objective.
    objective: Objective,
    /// The use case of the mission held: the configured one for a built
    /// mission, the one its settings are for a loaded one.
    use_case: Option<UseCase>,
}

impl Settings {
    /// The settings of a fresh session for `cfg`: the POC map uniform with
    /// `cfg.poc_total`, every cell valid, no agents, no AoI, no frame.
    pub(crate) fn new(cfg: &nart_mission_config) -> Settings {
        Settings {
            stage: Stage::Configuring,
            cfg: *cfg,
            has_mask: false,
            mask: [true; MAX_CELLS],
            poc: PocSetting::Uniform {
                total: cfg.poc_total,
            },
            poc_values: [0.0; MAX_CELLS],
            poc_len: 0,
            gaussians: Vec::new(),
            agents: Vec::new(),
            aoi: Vec::new(),
            geo: None,
            objective: Objective::default(),
            use_case: None,
        }
    }
}

/// A planner: the settings, the validated [`Mission`], the current plan and a
/// staging plan, the [`Knowledge`] tables, the scratch of the knowledge
/// messages and the annealing [`Chain`]. About 2 MiB at the default
/// capacity, 54 KiB with `small`: it lives in the caller's memory.
///
/// The fields are visible to the crate only so that the C boundary can write
/// a fresh session in place, field by field (`Session::new` would build it on
/// the stack); nothing else touches them.
pub(crate) struct Session {
    /// Settings and small state ([`Settings::new`]).
    pub(crate) settings: Settings,
    /// The mission built or loaded (`Mission::new` while configuring).
    pub(crate) mission: Mission,
    /// The current plan.
    pub(crate) best: Plan,
    /// A plan being checked before it becomes the current one.
    pub(crate) staging: Plan,
    /// Every agent's knowledge: cleared when a mission is built or loaded,
    /// the end of the current plan after an exact evaluation, raised by merges.
    pub(crate) knowledge: Knowledge,
    /// Scratch of the knowledge messages (about 64 KiB at the default capacity).
    pub(crate) snap: KnowledgeSnapshot,
    /// The annealing chain (and its evaluator).
    pub(crate) chain: Chain,
}

/// The cell `(x, y)` of cell index `i` of a table `width` cells wide.
fn xy_of(i: usize, width: u16) -> (u16, u16) {
    let w = usize::from(width.max(1));
    ((i % w) as u16, (i / w).min(u16::MAX as usize) as u16)
}

/// Direction index of a heading in degrees counter-clockwise from +x: the
/// nearest multiple of 45 degrees (a half-way heading goes to the next
/// index counter-clockwise), taken modulo 360; `None` if not finite.
pub(crate) fn heading_index(deg: f32) -> Option<u8> {
    if !deg.is_finite() {
        return None;
    }
    let mut r = deg % 360.0;
    if r < 0.0 {
        r += 360.0;
    }
    // `r` in [0, 360]: (r / 45 + 0.5) truncated is the nearest index, 8 = 0.
    Some(((r / 45.0 + 0.5) as u32 % 8) as u8)
}

/// The objective of an exact evaluation.
fn objective_of(m: &Metrics) -> Objective {
    Objective {
        j: m.j,
        e: m.e,
        penalty: m.penalty,
        missed_rendezvous: m.missed_rendezvous,
    }
}

/// A path of the current plan placed on Earth (`Session::geo_path`).
pub(crate) struct GeoPath<'a> {
    /// The cells, step 0 first.
    pub(crate) cells: &'a [u16],
    grid: &'a Grid,
    frame: GeoFrame,
    /// Altitude of every waypoint above home, metres.
    pub(crate) alt_m: f64,
}

impl GeoPath<'_> {
    /// Latitude and longitude, degrees, of the centre of the path's cell `c`.
    pub(crate) fn latlon(&self, c: u16) -> (f64, f64) {
        let (x, y) = self.grid.xy(c);
        self.frame
            .cell_centre_latlon(x, y, f64::from(self.grid.cell_m()))
    }
}

impl Session {
    /// A fresh session for `cfg`, by value (about 2 MiB at the default
    /// capacity: tests build it on a thread with a large stack; the C
    /// boundary writes it in place instead).
    #[cfg(test)]
    pub(crate) fn new(cfg: &nart_mission_config) -> Session {
        Session {
            settings: Settings::new(cfg),
            mission: Mission::new(),
            best: Plan::new(),
            staging: Plan::new(),
            knowledge: Knowledge::new(),
            snap: KnowledgeSnapshot::new(),
            chain: Chain::new(),
        }
    }

    /// The stage.
    pub(crate) fn stage(&self) -> Stage {
        self.settings.stage
    }

    /// Marks the session unusable (a panic was caught inside a call).
    pub(crate) fn poison(&mut self) {
        self.settings.stage = Stage::Poisoned;
    }

    /// Back to configuring (every setter, first thing; a poisoned session stays so).
    pub(crate) fn touch(&mut self) {
        if self.settings.stage != Stage::Poisoned {
            self.settings.stage = Stage::Configuring;
        }
    }

    /// Width and height of the configured grid, cells (at most 65535 each:
    /// `nart_mission_config::check` at init; larger values saturate).
    fn dims(&self) -> (u16, u16) {
        let c = &self.settings.cfg;
        let w = u16::try_from(c.width).unwrap_or(u16::MAX);
        let h = u16::try_from(c.height).unwrap_or(u16::MAX);
        (w, h)
    }

    fn need_mission(&self) -> SessionResult<()> {
        match self.settings.stage {
            Stage::Built | Stage::Planned => Ok(()),
            _ => Err(SessionError::WrongState(Need::Mission)),
        }
    }

    fn need_plan(&self) -> SessionResult<()> {
        match self.settings.stage {
            Stage::Planned => Ok(()),
            _ => Err(SessionError::WrongState(Need::Plan)),
        }
    }

    // --- Settings -------------------------------------------------------

    /// The first step of setting a per-cell table of `n` values (the valid
    /// mask, the POC map): back to configuring, and `n` must be the grid's
    /// cell count.
    pub(crate) fn check_cell_count(&mut self, n: usize) -> SessionResult<usize> {
        self.touch();
        let (w, h) = self.dims();
        grid::table_len(w, h, n).map_err(core_err(Input::Mission))
    }

    /// Sets the valid mask: one flag per cell (`y * width + x`), nonzero =
    /// valid; `mask.len()` must be the grid's cell count.
    pub(crate) fn set_valid_mask(&mut self, mask: &[u8]) -> SessionResult<()> {
        self.touch();
        let (w, h) = self.dims();
        grid::table_len(w, h, mask.len()).map_err(core_err(Input::Mission))?;
        for (dst, &v) in self.settings.mask.iter_mut().zip(mask) {
            *dst = v != 0;
        }
        self.settings.has_mask = true;
        Ok(())
    }

    /// Forgets the valid mask: every cell valid.
    pub(crate) fn clear_valid_mask(&mut self) {
        self.touch();
        self.settings.has_mask = false;
    }

    /// POC map `total / |VC|` on every valid cell, `total` in `[0, 1]`.
    pub(crate) fn set_poc_uniform(&mut self, total: f32) -> SessionResult<()> {
        self.touch();
        poc::check_total_bounds(total).map_err(core_err(Input::Mission))?;
        self.settings.poc = PocSetting::Uniform { total };
        Ok(())
    }

    /// POC map from one value per cell, each finite and >= 0, rescaled to
    /// `total` (in `[0, 1]`) if given.
    pub(crate) fn set_poc_map(&mut self, values: &[f32], total: Option<f32>) -> SessionResult<()> {
        self.touch();
        let (w, h) = self.dims();
        let n = grid::table_len(w, h, values.len()).map_err(core_err(Input::Mission))?;
        if let Some(t) = total {
            poc::check_total_bounds(t).map_err(core_err(Input::Mission))?;
        }
        for (i, &v) in values.iter().enumerate() {
            let (x, y) = xy_of(i, w);
            poc::check_value(x, y, v).map_err(core_err(Input::Mission))?;
        }
        let s = &mut self.settings;
        s.poc_values[..n].copy_from_slice(values);
        s.poc_len = n;
        s.poc = PocSetting::Table { total };
        Ok(())
    }

    /// POC map from a mixture of at most `NART_MAX_GAUSSIANS` components
    /// (each field in its range) scaled to `total` (in `[0, 1]`).
    pub(crate) fn set_poc_gaussians(
        &mut self,
        components: &[Gaussian],
        total: f32,
    ) -> SessionResult<()> {
        self.touch();
        if components.len() > NART_MAX_GAUSSIANS {
            return Err(SessionError::Refused(Refusal::TooManyComponents(
                components.len(),
            )));
        }
        poc::check_total_bounds(total).map_err(core_err(Input::Mission))?;
        poc::check_components(components).map_err(core_err(Input::Mission))?;
        let s = &mut self.settings;
        s.gaussians.clear();
        for g in components {
            // The count was checked above.
            let _ = s.gaussians.push(*g);
        }
        s.poc = PocSetting::Mixture { total };
        Ok(())
    }

    /// Replaces the radio parameters (enumerations checked by the caller,
    /// numbers at build).
    pub(crate) fn set_radio(&mut self, radio: nart_radio_params) {
        self.touch();
        self.settings.cfg.radio = radio;
    }

    /// Replaces the cooperation settings (enumerations checked by the
    /// caller, numbers at build).
    pub(crate) fn set_cooperation(&mut self, c: nart_cooperation_config) {
        self.touch();
        self.settings.cfg.cooperation = c;
    }

    /// Sets the use case; overrides already set stay.
    pub(crate) fn set_use_case(&mut self, uc: UseCase) {
        self.touch();
        self.settings.cfg.cooperation.use_case = uc as u32;
    }

    /// Overrides the weights `w1` and `w2` (the core's bounds).
    pub(crate) fn set_weights(&mut self, w1: f32, w2: f32) -> SessionResult<()> {
        self.touch();
        let weights = Cooperation {
            w1,
            w2,
            ..Cooperation::NONE
        };
        weights.validate().map_err(core_err(Input::Mission))?;
        let c = &mut self.settings.cfg.cooperation;
        c.w1 = w1;
        c.w2 = w2;
        c.overrides |= NART_OVERRIDE_W1 | NART_OVERRIDE_W2;
        Ok(())
    }

    /// Overrides the role-based behaviour loop.
    pub(crate) fn set_role_based(&mut self, on: bool) {
        self.touch();
        let c = &mut self.settings.cfg.cooperation;
        c.role_based = u32::from(on);
        c.overrides |= NART_OVERRIDE_ROLE_BASED;
    }

    /// Overrides the reward variant.
    pub(crate) fn set_reward(&mut self, reward: Reward) {
        self.touch();
        let c = &mut self.settings.cfg.cooperation;
        c.reward = reward as u32;
        c.overrides |= NART_OVERRIDE_REWARD;
    }

    /// Adds an agent of `kind`, at `cell` if given (on the grid; a static
    /// entity needs one, a mobile entity takes none).
    pub(crate) fn add_agent(
        &mut self,
        kind: AgentKind,
        cell: Option<(i32, i32)>,
    ) -> SessionResult<()> {
        self.touch();
        let spec = AgentSpec { kind, cell };
        // The core's rule; refused here as the argument of this call.
        spec.check(self.settings.agents.len())
            .map_err(|_| SessionError::Refused(Refusal::StaticEntityWithoutCell))?;
        if kind == AgentKind::MobileEntity && cell.is_some() {
            return Err(SessionError::Refused(Refusal::MobileEntityWithCell));
        }
        if let Some((x, y)) = cell {
            let (w, h) = self.dims();
            grid::cell_at(w, h, x, y).map_err(core_err(Input::Mission))?;
        }
        let agents = &mut self.settings.agents;
        let n = agents.len();
        agents.push(spec).map_err(|_| {
            let e = Error::CapacityExceeded {
                what: Item::Agents,
                limit: MAX_AGENTS,
                requested: n + 1,
            };
            SessionError::Core(Input::Mission, e)
        })
    }

    /// Removes every agent.
    pub(crate) fn clear_agents(&mut self) {
        self.touch();
        self.settings.agents.clear();
    }

    /// Appends an AoI vertex (on the grid).
    pub(crate) fn add_aoi_vertex(&mut self, x: i32, y: i32) -> SessionResult<()> {
        self.touch();
        let (w, h) = self.dims();
        grid::cell_at(w, h, x, y).map_err(core_err(Input::Mission))?;
        let aoi = &mut self.settings.aoi;
        let n = aoi.len();
        aoi.push((x, y)).map_err(|_| {
            let e = Error::CapacityExceeded {
                what: Item::AoiVertices,
                limit: MAX_AOI_VERTICES,
                requested: n + 1,
            };
            SessionError::Core(Input::Mission, e)
        })
    }

    /// Removes every AoI vertex.
    pub(crate) fn clear_aoi(&mut self) {
        self.touch();
        self.settings.aoi.clear();
    }

    /// Sets the geographic frame of the next build (degrees, metres; the
    /// core's bounds). The frame is left as it was on error.
    pub(crate) fn set_geo_frame(
        &mut self,
        lat_deg: f64,
        lon_deg: f64,
        rotation_deg: f64,
        home_alt_m: f64,
    ) -> SessionResult<()> {
        self.touch();
        let f = GeoFrame::new(lat_deg, lon_deg, rotation_deg, home_alt_m)
            .map_err(|e| SessionError::Refused(Refusal::GeoFrame(e)))?;
        self.settings.geo = Some(StoredFrame::from(f));
        Ok(())
    }

    /// Removes the geographic frame.
    pub(crate) fn clear_geo_frame(&mut self) {
        self.touch();
        self.settings.geo = None;
    }

    // --- Build, plan, evaluate ------------------------------------------

    /// Validates the settings and builds the mission (the core's
    /// `MissionBuilder`); built on success, configuring otherwise.
    pub(crate) fn build(&mut self) -> SessionResult<()> {
        self.touch();
        let refused = |(_, text)| SessionError::Refused(Refusal::Setting(text));
        let s = &self.settings;
        let (uc, cooperation) = s.cfg.cooperation.to_core().map_err(refused)?;
        let radio = s.cfg.radio.to_core(uc).map_err(refused)?;
        let (w, h) = self.dims();
        let n = usize::from(w) * usize::from(h);
        let c = &s.cfg;
        let mut b = MissionBuilder::new(w, h, c.cell_m);
        if s.has_mask {
            b.valid = Some(&s.mask[..n.min(MAX_CELLS)]);
        }
        b.altitude_step_m = c.altitude_step_m;
        b.poc = match s.poc {
            PocSetting::Uniform { total } => PocSource::Uniform { total },
            PocSetting::Table { total } => PocSource::Table {
                values: &s.poc_values[..s.poc_len],
                total,
            },
            PocSetting::Mixture { total } => PocSource::Mixture {
                components: &s.gaussians,
                total,
            },
        };
        b.pod = c.pod;
        b.energy.budget = c.energy_budget;
        b.energy.per_metre = c.energy_per_metre;
        b.energy.per_degree = c.energy_per_degree;
        b.radio = radio;
        b.cooperation = cooperation;
        b.aoi = s.aoi.clone();
        b.agents = s.agents.clone();
        b.geo = s.geo.map(StoredFrame::frame);
        b.build_into(&mut self.mission)
            .map_err(core_err(Input::Mission))?;
        self.built(Some(uc));
        Ok(())
    }

    /// A mission was just built or loaded: nobody knows anything yet, no plan.
    fn built(&mut self, use_case: Option<UseCase>) {
        self.knowledge.clear();
        self.settings.use_case = use_case;
        self.settings.stage = Stage::Built;
    }

    /// Plans with `cfg` (checked by the core), reporting to `progress`
    /// (`false`: cancel). On success the session is planned; on error any
    /// previous plan is kept.
    pub(crate) fn plan(
        &mut self,
        cfg: &PlannerConfig,
        progress: &mut dyn FnMut(Progress) -> bool,
    ) -> SessionResult<Outcome> {
        self.need_mission()?;
        let (obj, outcome) = plan::plan(
            &self.mission,
            cfg,
            &mut self.chain,
            &mut self.best,
            progress,
        )
        .map_err(core_err(Input::Mission))?;
        self.settings.objective = obj;
        self.settings.stage = Stage::Planned;
        Ok(outcome)
    }

    /// Loads a plan given as cells: path `i` is the next `lens[i]` values of
    /// `cells` (which holds exactly their sum). Checked against the mission;
    /// the previous plan is kept on error.
    pub(crate) fn set_plan(&mut self, cells: &[u16], lens: &[usize]) -> SessionResult<()> {
        self.need_mission()?;
        let total = lens.iter().try_fold(0usize, |t, &l| t.checked_add(l));
        if total != Some(cells.len()) {
            let e = Error::CellCountMismatch {
                expected: total.unwrap_or(usize::MAX),
                got: cells.len(),
            };
            return Err(SessionError::Core(Input::Plan, e));
        }
        self.staging.paths.clear();
        let mut rest = cells;
        for &len in lens {
            let (path, tail) = rest.split_at(len.min(rest.len()));
            rest = tail;
            self.staging
                .push_path(path)
                .map_err(core_err(Input::Plan))?;
        }
        self.adopt_staging()
    }

    /// Makes the plan in `staging` the current one if it fits the mission
    /// (the previous plan is kept otherwise) and computes its objective.
    fn adopt_staging(&mut self) -> SessionResult<()> {
        self.mission
            .validate_plan(&self.staging)
            .map_err(core_err(Input::Plan))?;
        // The exact evaluation gives the objective (the knowledge tables are
        // its working memory; no separate evaluator is kept).
        let m = evaluate::metrics_with(
            &self.mission,
            &self.staging,
            &mut self.knowledge,
            self.chain.evaluator_mut(),
            &mut |_| {},
        )
        .map_err(core_err(Input::Plan))?;
        self.best.clone_from(&self.staging);
        self.settings.objective = objective_of(&m);
        self.settings.stage = Stage::Planned;
        Ok(())
    }

    /// The current plan's objective.
    pub(crate) fn objective(&self) -> SessionResult<Objective> {
        self.need_plan()?;
        Ok(self.settings.objective)
    }

    /// Every metric of the current plan (exact evaluation; the knowledge
    /// tables then hold the end of the plan).
    pub(crate) fn metrics(&mut self) -> SessionResult<Metrics> {
        self.need_plan()?;
        evaluate::metrics_with(
            &self.mission,
            &self.best,
            &mut self.knowledge,
            self.chain.evaluator_mut(),
            &mut |_| {},
        )
        .map_err(core_err(Input::Plan))
    }

    /// The built or loaded mission.
    pub(crate) fn mission(&self) -> SessionResult<&Mission> {
        self.need_mission()?;
        Ok(&self.mission)
    }

    /// The use case of the mission held: the configured one for a built
    /// mission, [`Mission::use_case`] for a loaded one (`None`: none of them).
    pub(crate) fn use_case(&self) -> SessionResult<Option<UseCase>> {
        self.need_mission()?;
        Ok(self.settings.use_case)
    }

    /// The kind of agent `agent` (mission order).
    pub(crate) fn agent_kind(&self, agent: usize) -> SessionResult<AgentKind> {
        let agents = self.mission()?.agents();
        agents.get(agent).map(|a| a.kind).ok_or({
            let e = Error::NoSuchAgent {
                agent,
                agents: agents.len(),
            };
            SessionError::Core(Input::Mission, e)
        })
    }

    /// The current plan's path of UAV `uav`.
    pub(crate) fn path(&self, uav: usize) -> SessionResult<&[u16]> {
        self.need_plan()?;
        let paths = &self.best.paths;
        paths.get(uav).map(|p| p.as_slice()).ok_or({
            SessionError::Refused(Refusal::NoSuchUav {
                uav,
                n_uavs: paths.len(),
            })
        })
    }

    /// The current plan's path of UAV `uav` on Earth, its altitude
    /// `base_alt_m + dz (level)` above home.
    pub(crate) fn geo_path(&self, uav: usize, base_alt_m: f64) -> SessionResult<GeoPath<'_>> {
        let cells = self.path(uav)?;
        let m = &self.mission;
        let frame = m.geo().ok_or(SessionError::Refused(Refusal::NoGeoFrame))?;
        // The range refuses NaN and the infinities too.
        if !(-MAX_HOME_ALT_M..=MAX_HOME_ALT_M).contains(&base_alt_m) {
            return Err(SessionError::Refused(Refusal::BaseAltitude(base_alt_m)));
        }
        let agent = m.uav_agent(uav).unwrap_or(uav);
        Ok(GeoPath {
            cells,
            grid: m.grid(),
            frame,
            alt_m: base_alt_m + f64::from(m.altitude_m(agent)),
        })
    }

    // --- Rendezvous inputs ----------------------------------------------

    /// A flying UAV's state at cell `(x, y)` (on the grid) with heading
    /// `deg` degrees counter-clockwise from +x (NaN: none) and `energy` left.
    pub(crate) fn state_from_cell(
        &self,
        x: i32,
        y: i32,
        deg: f32,
        energy: f32,
    ) -> SessionResult<UavState> {
        let cell = self
            .mission()?
            .grid()
            .cell(x, y)
            .map_err(core_err(Input::Mission))?;
        let heading = if deg.is_nan() {
            None
        } else {
            Some(heading_index(deg).ok_or(SessionError::Refused(Refusal::InfiniteHeading(deg)))?)
        };
        Ok(UavState {
            cell,
            heading,
            energy,
            flying: true,
        })
    }

    /// As [`Session::state_from_cell`], from a position in metres of the
    /// mission frame: the cell `(floor(x_m / cell_m), floor(y_m / cell_m))`.
    pub(crate) fn state_from_position(
        &self,
        x_m: f32,
        y_m: f32,
        deg: f32,
        energy: f32,
    ) -> SessionResult<UavState> {
        let c = self.mission()?.grid().cell_m();
        if !(x_m.is_finite() && y_m.is_finite()) {
            return Err(SessionError::Refused(Refusal::NonFinitePosition {
                x_m,
                y_m,
            }));
        }
        // The cell holding the point: floor(v / cell_m); a negative
        // coordinate is off the grid (-1), whatever its size.
        let index = |v: f32| -> i32 {
            let q = v / c;
            if q < 0.0 {
                -1
            } else if q >= i32::MAX as f32 {
                i32::MAX
            } else {
                q as i32
            }
        };
        self.state_from_cell(index(x_m), index(y_m), deg, energy)
    }

    /// The inputs of an all-meet rendezvous at `s0` from the current plan,
    /// into arrays of the mission's UAV, agent and cell counts: each UAV's
    /// state at `s0`, every last exchange at `s0`, and every explorer's
    /// visits of steps `0..=s0`. Nothing is written on error.
    pub(crate) fn all_meet(
        &self,
        s0: u16,
        states: &mut [UavState],
        last: &mut [LastExchange],
        visits: &mut [u16],
    ) -> SessionResult<()> {
        self.need_plan()?;
        let m = &self.mission;
        let counts = [
            ("n_states", states.len(), m.n_uavs()),
            ("n_last_exchange", last.len(), m.agents().len()),
            ("n_visits", visits.len(), m.grid().len()),
        ];
        for (name, got, expected) in counts {
            if got != expected {
                return Err(SessionError::Refused(Refusal::CountMismatch {
                    name,
                    got,
                    expected,
                }));
            }
        }
        // Every state first: nothing is written unless all of them exist.
        let mut got = [UavState {
            cell: 0,
            heading: None,
            energy: 0.0,
            flying: true,
        }; MAX_AGENTS];
        for (u, out) in got.iter_mut().enumerate().take(states.len()) {
            *out = core_replan::state_at(m, &self.best, u, s0).map_err(core_err(Input::Step))?;
        }
        states.copy_from_slice(&got[..states.len()]);
        last.fill(LastExchange { etd: s0, relay: s0 });
        // Everyone meets at s0: each knows every explorer's visits of steps 0..=s0.
        visits.fill(0);
        for (i, a) in m.agents().iter().enumerate() {
            if !a.explorer {
                continue;
            }
            for s in 0..=s0 as usize {
                let cell = match a.kind {
                    AgentKind::Uav => self
                        .best
                        .paths
                        .get(a.uav as usize)
                        .and_then(|p| p.get(s))
                        .copied(),
                    _ => m.entity_cell(i, s),
                };
                if let Some(c) = cell.and_then(|c| visits.get_mut(c as usize)) {
                    *c = c.saturating_add(1);
                }
            }
        }
        Ok(())
    }

    /// UAV `uav`'s state at step `s0` if it flew the current plan exactly.
    pub(crate) fn uav_state_at(&self, uav: usize, s0: u16) -> SessionResult<UavState> {
        self.need_plan()?;
        let n_uavs = self.mission.n_uavs();
        if uav >= n_uavs {
            return Err(SessionError::Refused(Refusal::NoSuchUav { uav, n_uavs }));
        }
        core_replan::state_at(&self.mission, &self.best, uav, s0).map_err(core_err(Input::Step))
    }

    /// Sets the knowledge tables to what every agent knows after the
    /// exchanges of step `step` along the current plan.
    pub(crate) fn knowledge_at(&mut self, step: u16) -> SessionResult<()> {
        self.need_plan()?;
        nartplan_core::knowledge_at(
            &self.mission,
            &self.best,
            step,
            &mut self.knowledge,
            self.chain.evaluator_mut(),
        )
        .map_err(core_err(Input::Plan))
    }

    /// Replans the rest of the mission from the rendezvous at `s0` (the
    /// core checks every input); on success the current plan is the new
    /// whole plan, its objective the whole plan's, and the knowledge tables
    /// hold its end. Everything is left as it was on error.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn replan(
        &mut self,
        scratch: &mut ReplanScratch,
        s0: u16,
        states: &[UavState],
        last: &[LastExchange],
        known: Known<'_>,
        poc: Option<&[f32]>,
        cfg: &PlannerConfig,
        progress: &mut dyn FnMut(Progress) -> bool,
    ) -> SessionResult<ReplanOutcome> {
        self.need_plan()?;
        let visits = match known {
            Known::Nothing => KnownVisits::None,
            Known::Counts(v) => KnownVisits::Counts(v),
            Known::Agent(agent) => KnownVisits::Knowledge {
                knowledge: &self.knowledge,
                agent,
            },
        };
        let at = Rendezvous {
            plan: &self.best,
            s0,
            states,
            visits,
            last_exchange: last,
            poc,
        };
        let o = core_replan::replan(
            &self.mission,
            &at,
            cfg,
            scratch,
            &mut self.chain,
            &mut self.staging,
            progress,
        )
        .map_err(core_err(Input::Rendezvous))?;
        // The whole new plan's objective (exact evaluation; the knowledge
        // tables then hold the end of the new plan, as after set_plan).
        let m = evaluate::metrics_with(
            &self.mission,
            &self.staging,
            &mut self.knowledge,
            self.chain.evaluator_mut(),
            &mut |_| {},
        )
        .map_err(core_err(Input::Plan))?;
        core::mem::swap(&mut self.best, &mut self.staging);
        self.settings.objective = objective_of(&m);
        self.settings.stage = Stage::Planned;
        Ok(o)
    }

    // --- Messages -------------------------------------------------------

    /// Decodes a mission message into the mission (the core's validation);
    /// built on success, everything as it was on error.
    pub(crate) fn load_mission(&mut self, msg: &[u8]) -> SessionResult<()> {
        wire::decode_mission(msg, &mut self.mission).map_err(wire_err(Content::Mission))?;
        let uc = self.mission.use_case();
        self.built(uc);
        Ok(())
    }

    /// Decodes a plan message for the mission and loads it as
    /// [`Session::set_plan`] does.
    pub(crate) fn load_plan(&mut self, msg: &[u8]) -> SessionResult<()> {
        self.need_mission()?;
        self.staging =
            wire::decode_plan_for(msg, &self.mission).map_err(wire_err(Content::Plan))?;
        self.adopt_staging()
    }

    /// Encodes the mission into `out`; its length (`BufferTooSmall` with the
    /// needed length when `out` is short, nothing written).
    pub(crate) fn encode_mission(&self, form: Form, out: &mut [u8]) -> SessionResult<usize> {
        let m = self.mission()?;
        wire::encode_mission(m, form, out).map_err(wire_err(Content::Capture))
    }

    /// Encodes the current plan into `out`, as [`Session::encode_mission`].
    pub(crate) fn encode_plan(&self, out: &mut [u8]) -> SessionResult<usize> {
        self.need_plan()?;
        wire::encode_plan(&self.best, &self.mission, out).map_err(wire_err(Content::Capture))
    }

    /// Takes agent `agent`'s knowledge snapshot at `step`, its last
    /// exchanges at `etd` and `relay` (at most `step`), into the scratch
    /// [`Session::encode_snapshot`] encodes.
    pub(crate) fn capture(
        &mut self,
        agent: usize,
        step: u16,
        etd: u16,
        relay: u16,
    ) -> SessionResult<()> {
        let m = self.mission()?;
        let n_agents = m.agents().len();
        if agent >= n_agents {
            let e = Error::NoSuchAgent {
                agent,
                agents: n_agents,
            };
            return Err(SessionError::Core(Input::Mission, e));
        }
        let (identity, cells) = (m.identity(), m.grid().len());
        self.snap
            .capture(
                &self.knowledge,
                identity,
                agent,
                n_agents,
                cells,
                step,
                etd,
                relay,
            )
            .map_err(wire_err(Content::Capture))
    }

    /// Encodes the snapshot [`Session::capture`] took, as [`Session::encode_mission`].
    pub(crate) fn encode_snapshot(&self, out: &mut [u8]) -> SessionResult<usize> {
        wire::encode_knowledge(&self.snap, out).map_err(wire_err(Content::Capture))
    }

    /// Decodes a partner's snapshot (of the mission's grid and team, taken in
    /// this mission) and merges it into agent `agent`'s knowledge; the
    /// tables are as they were on error.
    pub(crate) fn merge_knowledge(&mut self, agent: usize, msg: &[u8]) -> SessionResult<()> {
        let m = self.mission()?;
        let n_agents = m.agents().len();
        if agent >= n_agents {
            let e = Error::NoSuchAgent {
                agent,
                agents: n_agents,
            };
            return Err(SessionError::Core(Input::Mission, e));
        }
        // The grid, team and mission checks are the decoder's.
        wire::decode_knowledge_for(msg, &self.mission, &mut self.snap)
            .map_err(wire_err(Content::Knowledge))?;
        wire::merge_into(&mut self.knowledge, agent, &self.snap)
            .map_err(wire_err(Content::Knowledge))
    }
}
