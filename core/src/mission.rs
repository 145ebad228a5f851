//! The validated mission and its builder (SPEC sections 2, 3, 6, 8, 9, 10).
//!
//! A [`Mission`] holds the grid, the POC map, the sensor, energy, radio and
//! cooperation settings, the agents, and the tables every evaluation reads:
//! the CSI of every cell offset and altitude difference, the discount per
//! step, the VoM exponentials, the mobile entity's circuit and the global
//! rendezvous steps. Build one with [`MissionBuilder`].

use crate::capacity::{
    MAX_AGENTS, MAX_AOI_VERTICES, MAX_CELLS, MAX_LEVELS, MAX_MEETINGS, MAX_MOBILE_ENTITIES,
    MAX_PAIRS, MAX_STEPS,
};
use crate::detection::Sensor;
use crate::energy::{self, first_bad_step, nominal_moves, EnergyModel, MoveCosts};
use crate::error::{check_range, Bounds, Error, Item, Param, Result};
use crate::geo::{GeoFrame, StoredFrame};
use crate::grid::{Cell, Grid};
use crate::knowledge::Knowledge;
use crate::path::Plan;
use crate::poc::{self, Gaussian};
use crate::radio::{LinkMode, LinkModel, RadioParams};
use crate::reward::{Cooperation, UseCase};
use crate::route::{self, RouteScratch};
use crate::vom::Vom;
use heapless::Vec;

/// Largest altitude step `dz` between agents, metres. Agents fly at levels
/// up to `MAX_AGENTS` (8), so 1000 m puts the highest 8 km up: beyond the
/// ceiling of any small UAV (and 60 times the 120 m most rules allow), while
/// keeping every 3-D distance of the link tables well inside f32. 0 (every
/// agent at one altitude) is allowed.
pub const ALTITUDE_STEP_MAX_M: f32 = 1000.0;

/// The kind of an agent (SPEC section 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum AgentKind {
    /// A UAV: explores (and may relay); flies a planned path.
    Uav = 0,
    /// A static external entity (e.g. a ground station): a relay at one cell, altitude 0.
    StaticEntity = 1,
    /// A mobile external entity (e.g. a data mule) on the AoI route, altitude `dz * |NART|`.
    MobileEntity = 2,
}

impl AgentKind {
    /// Its mission-file name.
    pub const fn name(self) -> &'static str {
        match self {
            AgentKind::Uav => "uav",
            AgentKind::StaticEntity => "static-ee",
            AgentKind::MobileEntity => "mobile-ee",
        }
    }
    /// From its mission-file name.
    pub fn from_name(s: &str) -> Option<AgentKind> {
        Some(match s {
            "uav" => AgentKind::Uav,
            "static-ee" => AgentKind::StaticEntity,
            "mobile-ee" => AgentKind::MobileEntity,
            _ => return None,
        })
    }
}

/// An agent of a validated mission.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Agent {
    /// Its kind.
    pub kind: AgentKind,
    /// Explores and detects (UAVs).
    pub explorer: bool,
    /// Reports / relays (depends on the use case).
    pub relay: bool,
    /// Altitude level: altitude = `level * altitude_step_m`.
    pub level: u8,
    /// UAV index (counting UAVs only; 0 for external entities).
    pub uav: u8,
    /// Fixed start cell (UAV) or position (static entity); `None` = free start.
    pub cell: Option<Cell>,
}

/// Where the POC map comes from.
#[derive(Clone, Copy, Debug)]
pub enum PocSource<'a> {
    /// `total / |VC|` on every valid cell.
    Uniform {
        /// Total probability.
        total: f32,
    },
    /// A Gaussian mixture at cell centres, scaled to `total`.
    Mixture {
        /// Components.
        components: &'a [Gaussian],
        /// Total probability.
        total: f32,
    },
    /// Values per cell index (`y * width + x`); rescaled to `total` when given.
    Table {
        /// One value per cell.
        values: &'a [f32],
        /// Rescale to this total, if given.
        total: Option<f32>,
    },
}

/// An agent as given to the builder: kind and optional cell `(x, y)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AgentSpec {
    /// Kind.
    pub kind: AgentKind,
    /// UAV: fixed start cell, if any. Static entity: its cell (required). Mobile entity: unused.
    pub cell: Option<(i32, i32)>,
}

impl AgentSpec {
    /// Checks what a spec alone must satisfy, as agent `agent` of a mission:
    /// a static entity needs its cell ([`Error::MissingEntityCell`]). The
    /// builder checks every agent with it; the cell's place on the grid is
    /// checked with the grid.
    pub fn check(&self, agent: usize) -> Result<()> {
        if self.kind == AgentKind::StaticEntity && self.cell.is_none() {
            return Err(Error::MissingEntityCell {
                agent: agent.min(u8::MAX as usize) as u8,
            });
        }
        Ok(())
    }
}

/// Where an agent's part of a mission starts. A mission built by
/// [`MissionBuilder`] starts fresh ([`AgentStart::FRESH`]); a remainder mission
/// ([`Mission::remainder_into`]) starts each agent from its state at the
/// rendezvous step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AgentStart {
    /// Energy the UAV may spend from step 0 on, units (`E0` in a fresh mission; unused for entities).
    pub energy: f32,
    /// Direction (index into [`crate::grid::DIRECTIONS`]) of the UAV's last move
    /// before step 0: the first move's turn is measured from it. `None`: the first move has no turn.
    pub heading: Option<u8>,
    /// The visit of the start cell at step 0 is already accounted for (in the
    /// knowledge behind the POC map): it gains nothing and does not count as a visit.
    pub start_visited: bool,
    /// Absolute step (see [`Mission::s0`]) of the agent's last exchange that resets
    /// `VoM^ETD` (with an explorer; the single VoM, reset by any exchange, without the role-based loop).
    pub last_etd: u16,
    /// Absolute step of the agent's last exchange with a relay (resets `VoM^R` in the role-based loop).
    pub last_relay: u16,
}

impl AgentStart {
    /// A fresh start: budget `E0` (set by the builder), no heading, start cell not yet visited, last exchanges at step 0.
    pub const FRESH: AgentStart = AgentStart {
        energy: 0.0,
        heading: None,
        start_visited: false,
        last_etd: 0,
        last_relay: 0,
    };
}

/// A UAV's state at a rendezvous step, as replanning takes it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UavState {
    /// Cell the UAV occupies (ignored for a lost UAV).
    pub cell: Cell,
    /// Direction (0..=7, index into [`crate::grid::DIRECTIONS`]) of its last move;
    /// `None` when it has not moved (ignored for a lost UAV).
    pub heading: Option<u8>,
    /// Energy it may still spend, units, in `[0, E0]` (ignored for a lost UAV).
    pub energy: f32,
    /// Still flying; `false`: lost (it takes no further part in the mission).
    pub flying: bool,
}

/// An agent's last exchanges, absolute steps (from the start of the whole mission).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LastExchange {
    /// Last exchange resetting `VoM^ETD` (any exchange without the role-based loop).
    pub etd: u16,
    /// Last exchange with a relay (resets `VoM^R` in the role-based loop).
    pub relay: u16,
}

/// The visits of each cell known when a remainder mission starts (SPEC section 5).
#[derive(Clone, Copy)]
pub enum KnownVisits<'a> {
    /// No visit is known.
    None,
    /// Agent `agent`'s view: `v(c) = sum over n of hc[agent][n][c]`.
    Knowledge {
        /// The knowledge tables.
        knowledge: &'a Knowledge,
        /// Index (mission order) of the agent whose view is used.
        agent: usize,
    },
    /// `v(c)` per cell index, one value per cell of the grid.
    Counts(&'a [u16]),
}

/// The POC map of a remainder mission.
#[derive(Clone, Copy)]
pub enum RestPoc<'a> {
    /// `POC'(c) = POC(c) * (1 - pod)^v(c)` with `v(c)` the known visits: a future
    /// visit of a cell `k` visits after the start then gains `pod (1 - pod)^k POC'(c)`,
    /// the original `pod (1 - pod)^(v + k) POC(c)` (equal up to rounding).
    Discounted(KnownVisits<'a>),
    /// A new map, one value per cell (an area cleared, a new sighting): the prior for
    /// the rest of the mission, used as it is (it is taken to account already for what
    /// was searched; known visits are not applied on top). Checked as a mission's map is.
    Map(&'a [f32]),
}

/// The rest of a mission from one of its steps (replanning, [`Mission::remainder_into`]).
#[derive(Clone, Copy)]
pub struct Remainder<'a> {
    /// Step of the mission that becomes the remainder's step 0.
    pub s0: u16,
    /// Each UAV's state at `s0`, in UAV order; lost UAVs are left out of the remainder.
    pub uavs: &'a [UavState],
    /// Each agent's last exchanges (mission order), absolute steps `<= s0`; a lost UAV's entry is ignored.
    pub last_exchange: &'a [LastExchange],
    /// The remainder's POC map.
    pub poc: RestPoc<'a>,
    /// Whether the UAVs' visits at `s0` are in the known visits (see [`AgentStart::start_visited`]).
    pub start_visited: bool,
}

/// Builds and validates a [`Mission`]. Every field has the SPEC default.
#[derive(Clone, Debug)]
pub struct MissionBuilder<'a> {
    /// Grid width, cells.
    pub width: u16,
    /// Grid height, cells.
    pub height: u16,
    /// Side of a cell, metres.
    pub cell_m: f32,
    /// Valid mask per cell index, or `None` = all valid.
    pub valid: Option<&'a [bool]>,
    /// Altitude step `dz` between agents, metres.
    pub altitude_step_m: f32,
    /// POC map.
    pub poc: PocSource<'a>,
    /// Probability of detection per visit.
    pub pod: f32,
    /// Energy model.
    pub energy: EnergyModel,
    /// Radio and CSI parameters.
    pub radio: RadioParams,
    /// Cooperation settings.
    pub cooperation: Cooperation,
    /// AoI vertices `(x, y)`; empty = the grid's four corners, counter-clockwise from (0, 0).
    pub aoi: Vec<(i32, i32), MAX_AOI_VERTICES>,
    /// Agents, in order.
    pub agents: Vec<AgentSpec, MAX_AGENTS>,
    /// Where the grid lies on Earth, if known (carried along, not used in planning).
    pub geo: Option<GeoFrame>,
}

impl<'a> MissionBuilder<'a> {
    /// A `width x height` grid of `cell_m`-metre cells with every other setting at its SPEC default
    /// (uniform POC totalling 0.648, pod 0.63, the paper's energy model and 802.11g radio,
    /// Baseline A cooperation, no agents).
    pub fn new(width: u16, height: u16, cell_m: f32) -> MissionBuilder<'a> {
        MissionBuilder {
            width,
            height,
            cell_m,
            valid: None,
            altitude_step_m: 2.0,
            poc: PocSource::Uniform { total: 0.648 },
            pod: 0.63,
            energy: EnergyModel::PAPER,
            radio: RadioParams::PAPER_80211G,
            cooperation: Cooperation::NONE,
            aoi: Vec::new(),
            agents: Vec::new(),
            geo: None,
        }
    }

    /// Sets where the grid lies on Earth.
    pub fn geo_frame(&mut self, frame: GeoFrame) -> &mut Self {
        self.geo = Some(frame);
        self
    }

    fn push_agent(&mut self, a: AgentSpec) -> Result<&mut Self> {
        let n = self.agents.len();
        self.agents.push(a).map_err(|_| Error::CapacityExceeded {
            what: Item::Agents,
            limit: MAX_AGENTS,
            requested: n + 1,
        })?;
        Ok(self)
    }

    /// Adds a UAV with a free start cell.
    pub fn uav(&mut self) -> Result<&mut Self> {
        self.push_agent(AgentSpec {
            kind: AgentKind::Uav,
            cell: None,
        })
    }
    /// Adds a UAV starting at `(x, y)`.
    pub fn uav_at(&mut self, x: i32, y: i32) -> Result<&mut Self> {
        self.push_agent(AgentSpec {
            kind: AgentKind::Uav,
            cell: Some((x, y)),
        })
    }
    /// Adds a static external entity at `(x, y)`.
    pub fn static_entity(&mut self, x: i32, y: i32) -> Result<&mut Self> {
        self.push_agent(AgentSpec {
            kind: AgentKind::StaticEntity,
            cell: Some((x, y)),
        })
    }
    /// Adds a mobile external entity (it follows the AoI route).
    pub fn mobile_entity(&mut self) -> Result<&mut Self> {
        self.push_agent(AgentSpec {
            kind: AgentKind::MobileEntity,
            cell: None,
        })
    }
    /// Appends an AoI vertex `(x, y)`. With [`MAX_AOI_VERTICES`] already
    /// held, [`Error::CapacityExceeded`] counting the vertices held and this
    /// one (to add a list and have the error count the whole list, use
    /// [`MissionBuilder::aoi_vertices`]).
    pub fn aoi_vertex(&mut self, x: i32, y: i32) -> Result<&mut Self> {
        self.aoi_vertices(&[(x, y)])
    }

    /// Appends the AoI vertices `vertices` `(x, y)` in order; when they do
    /// not all fit, none is added and [`Error::CapacityExceeded`] counts the
    /// vertices held and all of those given.
    pub fn aoi_vertices(&mut self, vertices: &[(i32, i32)]) -> Result<&mut Self> {
        let requested = self.aoi.len().saturating_add(vertices.len());
        if requested > MAX_AOI_VERTICES {
            return Err(Error::CapacityExceeded {
                what: Item::AoiVertices,
                limit: MAX_AOI_VERTICES,
                requested,
            });
        }
        for &v in vertices {
            // Fits: checked above.
            let _ = self.aoi.push(v);
        }
        Ok(self)
    }

    /// Validates everything and writes the mission into `out` (which may be a
    /// static: nothing large goes on the stack but the route search's 14 KiB).
    /// On error `out` is left as it was.
    pub fn build_into(&self, out: &mut Mission) -> Result<()> {
        let grid = Grid::new(self.width, self.height, self.cell_m, self.valid)?;
        check_range(
            Param::AltitudeStep,
            self.altitude_step_m,
            0.0,
            ALTITUDE_STEP_MAX_M,
            Bounds::Closed,
        )?;
        let sensor = Sensor::new(self.pod)?;
        self.energy.validate()?;
        let link = LinkModel::new(&self.radio)?;
        self.cooperation.validate()?;
        let vom = Vom::new(self.cooperation.n_meetings, self.cooperation.t_sys)?;

        // Agents.
        let n_agents = self.agents.len();
        let mut agents: Vec<Agent, MAX_AGENTS> = Vec::new();
        let mut n_uavs = 0u8;
        let mut n_mobile = 0usize;
        for (i, a) in self.agents.iter().enumerate() {
            let cell = match a.cell {
                Some((x, y)) => Some(grid.valid_cell(x, y)?),
                None => None,
            };
            let agent = match a.kind {
                AgentKind::Uav => {
                    n_uavs += 1;
                    Agent {
                        kind: a.kind,
                        explorer: true,
                        relay: self.cooperation.uavs_relay,
                        level: n_uavs,
                        uav: n_uavs - 1,
                        cell,
                    }
                }
                AgentKind::StaticEntity => {
                    a.check(i)?;
                    Agent {
                        kind: a.kind,
                        explorer: false,
                        relay: self.cooperation.entities_relay,
                        level: 0,
                        uav: 0,
                        cell,
                    }
                }
                AgentKind::MobileEntity => {
                    n_mobile += 1;
                    if n_mobile > MAX_MOBILE_ENTITIES {
                        return Err(Error::CapacityExceeded {
                            what: Item::MobileEntities,
                            limit: MAX_MOBILE_ENTITIES,
                            requested: n_mobile,
                        });
                    }
                    Agent {
                        kind: a.kind,
                        explorer: false,
                        relay: self.cooperation.entities_relay,
                        level: n_agents as u8,
                        uav: 0,
                        cell: None,
                    }
                }
            };
            // Capacity was checked when the agent was pushed.
            let _ = agents.push(agent);
        }
        if n_uavs == 0 {
            return Err(Error::NoUav);
        }

        // AoI vertices and the mobile entity's circuit.
        let mut aoi: Vec<Cell, MAX_AOI_VERTICES> = Vec::new();
        let mut route: Vec<Cell, MAX_STEPS> = Vec::new();
        if self.aoi.is_empty() {
            let (w, h) = (self.width as i32 - 1, self.height as i32 - 1);
            let corners = [(0, 0), (w, 0), (w, h), (0, h)];
            let all_valid = corners.iter().all(|&(x, y)| grid.valid_cell(x, y).is_ok());
            if all_valid {
                for &(x, y) in &corners {
                    let c = grid.valid_cell(x, y)?;
                    if aoi.last() != Some(&c) && aoi.first() != Some(&c) {
                        let _ = aoi.push(c);
                    }
                }
            }
        } else {
            for &(x, y) in &self.aoi {
                let _ = aoi.push(grid.valid_cell(x, y)?);
            }
        }
        if n_mobile > 0 {
            if aoi.is_empty() {
                return Err(Error::AoiRequired);
            }
            let mut scratch = RouteScratch::new();
            route = route::circuit(&grid, &aoi, &mut scratch)?;
        }

        // POC map.
        let mut poc_map = [0.0f32; MAX_CELLS];
        match self.poc {
            PocSource::Uniform { total } => poc::uniform(&grid, total, &mut poc_map)?,
            PocSource::Mixture { components, total } => {
                poc::gaussian_mixture(&grid, components, total, &mut poc_map)?
            }
            PocSource::Table { values, total } => {
                if values.len() != grid.len() {
                    return Err(Error::CellCountMismatch {
                        expected: grid.len(),
                        got: values.len(),
                    });
                }
                poc_map[..values.len()].copy_from_slice(values);
                let sum = poc::validate_values(&grid, &mut poc_map[..grid.len()])?;
                poc::rescale_table(&mut poc_map, sum, total)?;
            }
        }
        let poc_total = poc::validate(&grid, &mut poc_map[..grid.len()])?;

        // Global rendezvous steps.
        let moves = MoveCosts::new(&self.energy, grid.cell_m());
        let mut rendezvous: Vec<u16, MAX_MEETINGS> = Vec::new();
        if self.cooperation.global_rendezvous {
            let n = self.cooperation.n_meetings as usize;
            if n > MAX_MEETINGS {
                return Err(Error::CapacityExceeded {
                    what: Item::Meetings,
                    limit: MAX_MEETINGS,
                    requested: n,
                });
            }
            let l_nom = nominal_moves(&self.energy, &moves);
            let t_r = l_nom / (n as u32 + 1);
            for k in 1..=n as u32 {
                let s = k.saturating_mul(t_r);
                if s < MAX_STEPS as u32 && rendezvous.last() != Some(&(s as u16)) {
                    let _ = rendezvous.push(s as u16);
                }
            }
        }

        // Everything validated: write the mission.
        out.grid = grid;
        out.poc = poc_map;
        out.poc_total = poc_total;
        out.sensor = sensor;
        out.energy = self.energy;
        out.moves = moves;
        out.link = link;
        out.cooperation = self.cooperation;
        out.vom = vom;
        out.altitude_step_m = self.altitude_step_m;
        out.agents = agents;
        out.n_uavs = n_uavs;
        out.aoi = aoi;
        out.route = route;
        out.rendezvous = rendezvous;
        out.s0 = 0;
        out.geo = self.geo.map(StoredFrame::from);
        out.start = [AgentStart {
            energy: self.energy.budget,
            ..AgentStart::FRESH
        }; MAX_AGENTS];
        out.fill_tables();
        out.set_identity();
        Ok(())
    }

    /// Validates everything and returns the mission by value (about 70 KiB: on a
    /// small target prefer [`MissionBuilder::build_into`] into a static).
    pub fn build(&self) -> Result<Mission> {
        let mut m = Mission::new();
        self.build_into(&mut m)?;
        Ok(m)
    }
}

/// A pair of agents `i < j` as the step loop needs it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Pair {
    pub i: u8,
    pub j: u8,
    /// Offset of the pair's altitude level in the CSI table (`level * width * height`).
    pub level_offset: u32,
    /// `PAIR_*` flags.
    pub flags: u8,
}

/// `j` is an explorer: the link counts for `CSI_i^ETD`.
pub(crate) const PAIR_J_EXPLORER: u8 = 1;
/// `j` is a relay: the link counts for `CSI_i^R`.
pub(crate) const PAIR_J_RELAY: u8 = 2;
/// `i` is an explorer.
pub(crate) const PAIR_I_EXPLORER: u8 = 4;
/// `i` is a relay.
pub(crate) const PAIR_I_RELAY: u8 = 8;
/// Both are UAVs (the pair counts for a global rendezvous).
pub(crate) const PAIR_UAVS: u8 = 16;

/// A validated mission with its evaluation tables.
#[derive(Clone)]
pub struct Mission {
    pub(crate) grid: Grid,
    pub(crate) poc: [f32; MAX_CELLS],
    pub(crate) poc_total: f32,
    pub(crate) sensor: Sensor,
    pub(crate) energy: EnergyModel,
    pub(crate) moves: MoveCosts,
    pub(crate) link: LinkModel,
    pub(crate) cooperation: Cooperation,
    pub(crate) vom: Vom,
    pub(crate) altitude_step_m: f32,
    pub(crate) agents: Vec<Agent, MAX_AGENTS>,
    pub(crate) n_uavs: u8,
    pub(crate) aoi: Vec<Cell, MAX_AOI_VERTICES>,
    pub(crate) route: Vec<Cell, MAX_STEPS>,
    pub(crate) rendezvous: Vec<u16, MAX_MEETINGS>,
    pub(crate) pairs: Vec<Pair, MAX_PAIRS>,
    /// CSI by `[level difference][|dy|][|dx|]`, `width * height` entries per level.
    pub(crate) csi: [f32; MAX_LEVELS * MAX_CELLS],
    /// `e^(-eps_J s)` per step.
    pub(crate) discount: [f32; MAX_STEPS],
    /// Penalty of one missed rendezvous step (> the whole range of `J`).
    pub(crate) miss_penalty: f32,
    /// Absolute step of step 0 (0 for a fresh mission; `s0` for a remainder mission).
    pub(crate) s0: u16,
    /// Where each agent starts, by agent index.
    pub(crate) start: [AgentStart; MAX_AGENTS],
    /// Where the grid lies on Earth, stored as the bits of its `f64`s
    /// ([`StoredFrame`]) so a `Mission` stays 4-byte aligned (see `identity`).
    pub(crate) geo: Option<StoredFrame>,
    /// [`crate::wire::mission_identity`] of this mission, set when it is
    /// built: low and high 32 bits (two `u32`, so a `Mission` stays 4-byte
    /// aligned: a u64 made the replan scratch 8-aligned, and writing it in
    /// `nart_replan_scratch_init` then took 13 KiB of stack on a Cortex-M4).
    pub(crate) identity: [u32; 2],
}

impl Default for Mission {
    fn default() -> Self {
        Mission::new()
    }
}

/// A UAV's energy budget from its start (units; `e0` without one).
#[inline(always)]
fn budget_of(start: Option<&AgentStart>, e0: f32) -> f32 {
    start.map_or(e0, |a| a.energy)
}

/// A UAV's heading before step 0 from its start (`None` without one).
#[inline(always)]
fn heading_of(start: Option<&AgentStart>) -> Option<u8> {
    start.and_then(|a| a.heading)
}

impl Mission {
    /// An empty placeholder (no agents, empty grid), usable in a static; fill it with
    /// [`MissionBuilder::build_into`].
    #[inline(always)]
    pub const fn new() -> Mission {
        Mission {
            grid: Grid::EMPTY,
            poc: [0.0; MAX_CELLS],
            poc_total: 0.0,
            sensor: Sensor::EMPTY,
            energy: EnergyModel::PAPER,
            moves: MoveCosts::ZERO,
            link: LinkModel::PLACEHOLDER,
            cooperation: Cooperation::NONE,
            vom: Vom::EMPTY,
            altitude_step_m: 2.0,
            agents: Vec::new(),
            n_uavs: 0,
            aoi: Vec::new(),
            route: Vec::new(),
            rendezvous: Vec::new(),
            pairs: Vec::new(),
            csi: [0.0; MAX_LEVELS * MAX_CELLS],
            discount: [0.0; MAX_STEPS],
            miss_penalty: 0.0,
            s0: 0,
            start: [AgentStart::FRESH; MAX_AGENTS],
            geo: None,
            identity: [0; 2],
        }
    }

    fn fill_tables(&mut self) {
        let (w, h) = (self.grid.width() as usize, self.grid.height() as usize);
        let levels = self.agents.len() + 1;
        for level in 0..levels.min(MAX_LEVELS) {
            for dy in 0..h {
                for dx in 0..w {
                    let d = self.offset_distance_m(dx as u16, dy as u16, level as u8);
                    self.csi[level * w * h + dy * w + dx] = self.link.csi(d);
                }
            }
        }
        // Never NaN (finite distances, validated radio parameters and the CSI's
        // limit where `k * margin` overflows: `radio::csi_of_margin`), so every
        // CSI is in `[-1, 1]`, above the evaluator's `NO_LINK`, which lets it
        // write a table's first link instead of folding it (`evaluate::run`).
        debug_assert!(!self.csi.iter().any(|c| c.is_nan()), "a NaN CSI");
        self.fill_agent_tables();
    }

    /// The tables that depend on the agents, the POC total and `s0`: the pairs,
    /// the discount `e^(-eps_J (s + s0))` and the rendezvous penalty.
    fn fill_agent_tables(&mut self) {
        let (w, h) = (self.grid.width() as usize, self.grid.height() as usize);
        self.pairs.clear();
        let n = self.agents.len();
        for i in 0..n {
            for j in (i + 1)..n {
                let (ai, aj) = (self.agents[i], self.agents[j]);
                let mut flags = 0;
                if aj.explorer {
                    flags |= PAIR_J_EXPLORER;
                }
                if aj.relay {
                    flags |= PAIR_J_RELAY;
                }
                if ai.explorer {
                    flags |= PAIR_I_EXPLORER;
                }
                if ai.relay {
                    flags |= PAIR_I_RELAY;
                }
                if ai.kind == AgentKind::Uav && aj.kind == AgentKind::Uav {
                    flags |= PAIR_UAVS;
                }
                let level = ai.level.abs_diff(aj.level) as u32;
                let _ = self.pairs.push(Pair {
                    i: i as u8,
                    j: j as u8,
                    level_offset: level * (w * h) as u32,
                    flags,
                });
            }
        }
        let s0 = self.s0 as usize;
        for (s, d) in self.discount.iter_mut().enumerate() {
            *d = libm::expf(-self.cooperation.discount * (s + s0) as f32);
        }
        let a = self.agents.len() as f32;
        let w = libm::fabsf(self.cooperation.w1) + libm::fabsf(self.cooperation.w2);
        self.miss_penalty = self.poc_total * (1.0 + 2.0 * a * w) + 1.0e-3;
    }

    /// 3-D distance between the centres of two cells `dx`, `dy` cells apart at
    /// altitudes `level` steps of `dz` apart, metres. The one geometry the link tables and
    /// the rendezvous margins use.
    pub fn offset_distance_m(&self, dx: u16, dy: u16, level: u8) -> f32 {
        let x = dx as f32 * self.grid.cell_m();
        let y = dy as f32 * self.grid.cell_m();
        let z = level as f32 * self.altitude_step_m;
        libm::sqrtf(x * x + y * y + z * z)
    }

    /// The mission's identity: a 64-bit hash of its whole content (what its
    /// mission message carries, and the start state; [`crate::wire::mission_identity`]),
    /// the same on every target. Plan and knowledge messages carry it, and
    /// decoding them for a mission checks it. 0 for the empty placeholder.
    pub fn identity(&self) -> u64 {
        u64::from(self.identity[0]) | u64::from(self.identity[1]) << 32
    }

    fn set_identity(&mut self) {
        let id = crate::wire::mission_identity(self);
        self.identity = [id as u32, (id >> 32) as u32];
    }

    /// Takes the identity a mission message carries (the sender's mission:
    /// [`crate::wire::decode_mission`]).
    pub(crate) fn adopt_identity(&mut self, id: u64) {
        self.identity = [id as u32, (id >> 32) as u32];
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }
    /// Where the grid lies on Earth, if the mission says.
    pub fn geo(&self) -> Option<GeoFrame> {
        self.geo.map(StoredFrame::frame)
    }
    /// POC of a cell (0 for invalid cells).
    pub fn poc(&self, c: Cell) -> f32 {
        self.poc.get(c as usize).copied().unwrap_or(0.0)
    }
    /// The POC map, one value per cell.
    pub fn poc_map(&self) -> &[f32] {
        &self.poc[..self.grid.len()]
    }
    /// Sum of the POC map.
    pub fn poc_total(&self) -> f32 {
        self.poc_total
    }
    /// The sensor.
    pub fn sensor(&self) -> &Sensor {
        &self.sensor
    }
    /// The energy model.
    pub fn energy(&self) -> &EnergyModel {
        &self.energy
    }
    /// Energy of each move kind.
    pub fn moves(&self) -> &MoveCosts {
        &self.moves
    }
    /// The link model.
    pub fn link(&self) -> &LinkModel {
        &self.link
    }
    /// The cooperation settings.
    pub fn cooperation(&self) -> &Cooperation {
        &self.cooperation
    }
    /// The use case of SPEC section 14 the mission's cooperation settings
    /// and links are ([`UseCase::of`]); `None` when they are none of them.
    pub fn use_case(&self) -> Option<UseCase> {
        let distance = matches!(self.link.params().mode, LinkMode::Distance { .. });
        UseCase::of(&self.cooperation, distance)
    }
    /// The VoM tables.
    pub fn vom(&self) -> &Vom {
        &self.vom
    }
    /// Altitude step `dz`, metres.
    pub fn altitude_step_m(&self) -> f32 {
        self.altitude_step_m
    }
    /// The agents, in mission order.
    pub fn agents(&self) -> &[Agent] {
        &self.agents
    }
    /// Number of UAVs.
    pub fn n_uavs(&self) -> usize {
        self.n_uavs as usize
    }
    /// Agent index of UAV `u`.
    pub fn uav_agent(&self, u: usize) -> Option<usize> {
        self.agents
            .iter()
            .position(|a| a.kind == AgentKind::Uav && a.uav as usize == u)
    }
    /// Altitude of agent `i`, metres.
    pub fn altitude_m(&self, i: usize) -> f32 {
        self.agents
            .get(i)
            .map_or(0.0, |a| a.level as f32 * self.altitude_step_m)
    }
    /// The AoI vertices.
    pub fn aoi(&self) -> &[Cell] {
        &self.aoi
    }
    /// The mobile entity's circuit (empty without one), clipped to `MAX_STEPS`.
    pub fn route(&self) -> &[Cell] {
        &self.route
    }
    /// Global rendezvous steps (empty unless the use case has them).
    pub fn rendezvous_steps(&self) -> &[u16] {
        &self.rendezvous
    }
    /// Discount `e^(-eps_J (s + s0))` of step `s`.
    pub fn discount(&self, s: usize) -> f32 {
        self.discount.get(s).copied().unwrap_or(0.0)
    }
    /// Absolute step of step 0: 0 for a fresh mission, the rendezvous step for a
    /// remainder mission ([`Mission::remainder_into`]). Discount, VoM, the mobile
    /// entity's position and the global rendezvous steps are taken at absolute steps.
    pub fn s0(&self) -> u16 {
        self.s0
    }
    /// Where agent `i` starts (its energy, heading, last exchanges).
    pub(crate) fn agent_start(&self, i: usize) -> Option<&AgentStart> {
        self.start.get(i).filter(|_| i < self.agents.len())
    }
    /// Energy UAV `u` may spend, units (`E0` in a fresh mission).
    pub fn uav_budget(&self, u: usize) -> f32 {
        budget_of(self.uav_start(u), self.energy.budget)
    }
    /// Direction of UAV `u`'s last move before step 0 (`None` in a fresh mission).
    pub fn uav_heading(&self, u: usize) -> Option<u8> {
        heading_of(self.uav_start(u))
    }
    /// [`Mission::uav_budget`] and [`Mission::uav_heading`] from one search
    /// for UAV `u`'s agent (units, a direction; the battery repair's, once
    /// per candidate).
    #[inline]
    pub(crate) fn uav_budget_and_heading(&self, u: usize) -> (f32, Option<u8>) {
        let start = self.uav_start(u);
        (budget_of(start, self.energy.budget), heading_of(start))
    }
    /// Where UAV `u`'s agent starts (`None`: no such UAV).
    #[inline]
    fn uav_start(&self, u: usize) -> Option<&AgentStart> {
        self.uav_agent(u).and_then(|i| self.start.get(i))
    }
    /// Most cells a path may have: `MAX_STEPS - s0`, so that a remainder's paths
    /// appended to the `s0` steps already flown still fit in a [`crate::Path`].
    pub fn path_capacity(&self) -> usize {
        MAX_STEPS.saturating_sub(self.s0 as usize)
    }

    /// Cell of agent `i` at step `s` for an external entity (`None` for UAVs):
    /// the static entity's cell, or the circuit position `(s + s0) mod len`.
    #[inline]
    pub fn entity_cell(&self, i: usize, s: usize) -> Option<Cell> {
        let a = self.agents.get(i)?;
        match a.kind {
            AgentKind::Uav => None,
            AgentKind::StaticEntity => a.cell,
            AgentKind::MobileEntity => {
                if self.route.is_empty() {
                    None
                } else {
                    Some(self.route[(s + self.s0 as usize) % self.route.len()])
                }
            }
        }
    }

    /// CSI of a link between cells `a` and `b` for agents `level` altitude steps apart.
    #[inline]
    pub fn csi(&self, a: Cell, b: Cell, level: u8) -> f32 {
        let (ax, ay) = self.grid.xy(a);
        let (bx, by) = self.grid.xy(b);
        let w = self.grid.width() as usize;
        let n = self.grid.len();
        let i = level as usize * n + ay.abs_diff(by) as usize * w + ax.abs_diff(bx) as usize;
        self.csi[i.min(MAX_LEVELS * MAX_CELLS - 1)]
    }

    /// Link margin (dB, or metres in distance mode) between cells `a` and `b`, `level` altitude steps apart.
    pub fn margin(&self, a: Cell, b: Cell, level: u8) -> f32 {
        let (ax, ay) = self.grid.xy(a);
        let (bx, by) = self.grid.xy(b);
        self.link
            .margin(self.offset_distance_m(ax.abs_diff(bx), ay.abs_diff(by), level))
    }

    /// Whether agents `i` and `j` (mission order) in cells `a` and `b` have a
    /// usable link (SPEC section 6: `CSI >= 0`): the rule the evaluation uses to
    /// decide exchanges, from the same tables. `false` for an agent index the
    /// mission does not have.
    #[inline]
    pub fn linked(&self, i: usize, j: usize, a: Cell, b: Cell) -> bool {
        match (self.agents.get(i), self.agents.get(j)) {
            (Some(x), Some(y)) => self.csi(a, b, x.level.abs_diff(y.level)) >= 0.0,
            _ => false,
        }
    }

    /// Altitude levels between agents `i` and `j`.
    #[inline]
    pub fn level_diff(&self, i: usize, j: usize) -> u8 {
        self.agents[i].level.abs_diff(self.agents[j].level)
    }

    /// Checks a plan against the mission: one non-empty path per UAV of at most
    /// [`Mission::path_capacity`] cells, valid cells, 8-adjacent steps, fixed starts
    /// honoured, energy (from the UAV's start heading) within its budget up
    /// to the rounding of f32 sums ([`energy::summation_tolerance`]: a
    /// replanned path, summed as past then rest, may differ by a few ulps).
    /// Returns each UAV's energy use, units.
    pub fn validate_plan(&self, plan: &Plan) -> Result<Vec<f32, MAX_AGENTS>> {
        if plan.paths.len() != self.n_uavs() {
            return Err(Error::PlanAgentMismatch {
                expected: self.n_uavs(),
                got: plan.paths.len(),
            });
        }
        let mut used = Vec::new();
        for (u, path) in plan.paths.iter().enumerate() {
            let uav = u as u8;
            if path.is_empty() {
                return Err(Error::EmptyPath { uav });
            }
            if path.len() > self.path_capacity() {
                return Err(Error::CapacityExceeded {
                    what: Item::PathSteps,
                    limit: self.path_capacity(),
                    requested: path.len(),
                });
            }
            if let Some(step) = path.iter().position(|&c| !self.grid.is_valid(c)) {
                return Err(Error::PathCellNotValid {
                    uav,
                    step: step as u16,
                });
            }
            if let Some(step) = first_bad_step(&self.grid, path) {
                return Err(Error::NotAdjacent {
                    uav,
                    step: step as u16,
                });
            }
            let agent = self.uav_agent(u).map(|i| self.agents[i]);
            if let Some(Agent {
                cell: Some(start), ..
            }) = agent
            {
                if path[0] != start {
                    return Err(Error::WrongStart { uav });
                }
            }
            let e = self
                .moves
                .path_energy_from(&self.grid, path, self.uav_heading(u))
                .unwrap_or(f32::INFINITY);
            let budget = self.uav_budget(u);
            if e > budget + energy::summation_tolerance(budget, path.len() - 1) {
                return Err(Error::OverBudget {
                    uav,
                    used: e,
                    budget,
                });
            }
            let _ = used.push(e);
        }
        Ok(used)
    }

    /// Writes into `out` the rest of this mission from its step `r.s0`: the
    /// *remainder mission* that replanning optimises (SPEC section 11, replanning).
    ///
    /// - Lost UAVs are left out; the others keep their order, altitude and radio,
    ///   and start at their state cell (a fixed start), with their heading and
    ///   remaining energy as budget. External entities are kept.
    /// - Steps are counted from the remainder's step 0 = absolute step
    ///   `self.s0() + r.s0` ([`Mission::s0`]): the discount is `e^(-eps_J (s + s0))`,
    ///   the mobile entity is at its circuit position of step `s + s0`, the global
    ///   rendezvous steps `>= s0` are kept (shifted), and the VoM uses absolute
    ///   steps: `tau_i = (s0 + lifetime_i) / n_meetings` (the whole mission's
    ///   lifetime) and `delta = s0 + s - last_i` from the given last exchanges.
    /// - The POC map is [`RestPoc`]'s.
    ///
    /// A remainder with `s0 = 0`, no known visits, the original start cells, no
    /// heading, the full budget, no start visit and last exchanges at 0 evaluates
    /// every plan exactly (to the bit) as this mission does. Nothing large goes on
    /// the stack. On error `out` is left as it was.
    pub fn remainder_into(&self, r: &Remainder<'_>, out: &mut Mission) -> Result<()> {
        let n_agents = self.agents.len();
        if r.uavs.len() != self.n_uavs() {
            return Err(Error::StateCountMismatch {
                expected: self.n_uavs(),
                got: r.uavs.len(),
            });
        }
        if r.last_exchange.len() != n_agents {
            return Err(Error::ExchangeCountMismatch {
                expected: n_agents,
                got: r.last_exchange.len(),
            });
        }
        let s0 = self.s0 as usize + r.s0 as usize;
        if s0 >= MAX_STEPS {
            return Err(Error::CapacityExceeded {
                what: Item::PathSteps,
                limit: MAX_STEPS,
                requested: s0 + 1,
            });
        }
        let s0 = s0 as u16;
        let mut flying = 0usize;
        for (u, st) in r.uavs.iter().enumerate() {
            if !st.flying {
                continue;
            }
            flying += 1;
            let uav = u as u8;
            if !self.grid.is_valid(st.cell) {
                let w = self.grid.width().max(1) as i32;
                let (x, y) = (st.cell as i32 % w, st.cell as i32 / w);
                return Err(if (st.cell as usize) < self.grid.len() {
                    Error::CellNotValid {
                        x: x as u16,
                        y: y as u16,
                    }
                } else {
                    Error::CellOffGrid {
                        x,
                        y,
                        width: self.grid.width(),
                        height: self.grid.height(),
                    }
                });
            }
            if let Some(h) = st.heading {
                if h > 7 {
                    return Err(Error::InvalidHeading { uav, heading: h });
                }
            }
            check_range(
                Param::RemainingEnergy,
                st.energy,
                0.0,
                self.uav_budget(u),
                Bounds::Closed,
            )?;
        }
        if flying == 0 {
            return Err(Error::NoFlyingUav);
        }
        for (i, (a, l)) in self.agents.iter().zip(r.last_exchange).enumerate() {
            let lost =
                a.kind == AgentKind::Uav && r.uavs.get(a.uav as usize).is_some_and(|st| !st.flying);
            if lost {
                continue;
            }
            for step in [l.etd, l.relay] {
                if step > s0 {
                    return Err(Error::ExchangeAfterStart {
                        agent: i as u8,
                        step,
                        s0,
                    });
                }
            }
        }
        let cells = self.grid.len();
        match r.poc {
            RestPoc::Map(values) => {
                if values.len() != cells {
                    return Err(Error::CellCountMismatch {
                        expected: cells,
                        got: values.len(),
                    });
                }
                for (c, &p) in values.iter().enumerate() {
                    if !self.grid.is_valid(c as Cell) {
                        continue;
                    }
                    if !p.is_finite() || p < 0.0 {
                        let (x, y) = self.grid.xy(c as Cell);
                        return Err(Error::InvalidPoc { x, y, value: p });
                    }
                }
                let valid = |&(c, _): &(usize, &f32)| self.grid.is_valid(c as Cell);
                poc::check_total_at_most_one(
                    values.iter().enumerate().filter(valid).map(|(_, &p)| p),
                )?;
            }
            RestPoc::Discounted(KnownVisits::Knowledge { agent, .. }) if agent >= n_agents => {
                return Err(Error::NoSuchAgent {
                    agent,
                    agents: n_agents,
                });
            }
            RestPoc::Discounted(KnownVisits::Counts(v)) if v.len() != cells => {
                return Err(Error::CellCountMismatch {
                    expected: cells,
                    got: v.len(),
                });
            }
            RestPoc::Discounted(_) => {}
        }

        // Everything validated: write the remainder.
        out.grid = self.grid.clone();
        for c in 0..cells.min(MAX_CELLS) {
            let p = self.poc[c];
            out.poc[c] = match r.poc {
                RestPoc::Map(values) => values.get(c).copied().unwrap_or(0.0),
                RestPoc::Discounted(KnownVisits::None) => p,
                RestPoc::Discounted(KnownVisits::Knowledge { knowledge, agent }) => {
                    p * self
                        .sensor
                        .miss(knowledge.known_visits(agent, c as Cell, n_agents))
                }
                RestPoc::Discounted(KnownVisits::Counts(v)) => {
                    p * self.sensor.miss(v.get(c).copied().unwrap_or(0))
                }
            };
        }
        out.poc[cells.min(MAX_CELLS)..].fill(0.0);
        // Checked above; sums in cell order as the builder does.
        out.poc_total = poc::validate(&self.grid, &mut out.poc[..cells]).unwrap_or(0.0);
        out.sensor = self.sensor.clone();
        out.energy = self.energy;
        out.moves = self.moves;
        out.link = self.link;
        out.cooperation = self.cooperation;
        out.vom = self.vom.clone();
        out.altitude_step_m = self.altitude_step_m;
        out.geo = self.geo;
        out.agents.clear();
        out.start = [AgentStart::FRESH; MAX_AGENTS];
        let mut n_uavs = 0u8;
        for (a, l) in self.agents.iter().zip(r.last_exchange) {
            let mut agent = *a;
            let mut start = AgentStart {
                energy: self.energy.budget,
                heading: None,
                start_visited: false,
                last_etd: l.etd,
                last_relay: l.relay,
            };
            if a.kind == AgentKind::Uav {
                let Some(st) = r.uavs.get(a.uav as usize) else {
                    continue;
                };
                if !st.flying {
                    continue;
                }
                agent.uav = n_uavs;
                agent.cell = Some(st.cell);
                n_uavs += 1;
                start.energy = st.energy;
                start.heading = st.heading;
                start.start_visited = r.start_visited;
            }
            if let Some(slot) = out.start.get_mut(out.agents.len()) {
                *slot = start;
            }
            let _ = out.agents.push(agent);
        }
        out.n_uavs = n_uavs;
        out.aoi = self.aoi.clone();
        out.route = self.route.clone();
        out.rendezvous.clear();
        for &s in self.rendezvous.iter() {
            if s >= r.s0 {
                let _ = out.rendezvous.push(s - r.s0);
            }
        }
        // The CSI table keeps every altitude level of the original agents.
        out.csi.copy_from_slice(&self.csi);
        out.s0 = s0;
        out.fill_agent_tables();
        out.set_identity();
        Ok(())
    }
}
