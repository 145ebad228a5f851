//! The mission file (TOML) of FORMATS.md: parsing, defaults and conversion to a
//! core [`MissionBuilder`].
//!
//! Every table is read with `deny_unknown_fields`, so a misspelt key is an
//! error naming it. Keys left out take the SPEC defaults, which are the
//! core's defaults ([`MissionBuilder::new`], [`EnergyModel::PAPER`],
//! [`RadioParams::PAPER_80211G`], [`UseCase::cooperation`]).
//!
//! Rows of `grid.valid` and of a `poc.values` table are written top-down, as a
//! map is drawn: the first row is `y = height - 1`. They are converted here to
//! the core's cell index `c = y * width + x`.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use nartplan_core::energy::EnergyModel;
use nartplan_core::geo::GeoFrame;
use nartplan_core::poc::Gaussian;
use nartplan_core::{
    AgentKind, AgentSpec, Cooperation, LinkMode, Mission, MissionBuilder, PocSource, RadioParams,
    Reward, UseCase,
};
use serde::Deserialize;

use crate::input::{read_text, toml_error, MISSION_FILE_MAX_BYTES};

/// Side of a cell when `grid.cell_m` is left out, metres (the paper's setting, SPEC 4).
pub const DEFAULT_CELL_M: f32 = 200.0;
/// Range of the distance-only link model when `radio.range_m` is left out, metres (SPEC 6).
pub const DEFAULT_RANGE_M: f32 = 10.0;

/// The whole mission file as written (every section optional at this level).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MissionFile {
    /// `[grid]`: required for a mission (not for a radio file).
    pub grid: Option<GridSection>,
    /// `[poc]`.
    pub poc: Option<PocSection>,
    /// `[sensor]`.
    pub sensor: Option<SensorSection>,
    /// `[energy]`.
    pub energy: Option<EnergySection>,
    /// `[radio]`.
    pub radio: Option<RadioSection>,
    /// `[cooperation]`.
    pub cooperation: Option<CooperationSection>,
    /// `[[agent]]`, in mission order.
    #[serde(default)]
    pub agent: Vec<AgentSection>,
    /// `[geo]`: where the grid lies on Earth.
    pub geo: Option<GeoSection>,
}

/// `[geo]`: the grid's corner on WGS84, its rotation and the home altitude.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeoSection {
    /// `[lat, lon]` of the grid's corner `(0 m, 0 m)`, degrees (WGS84);
    /// exactly two numbers (an altitude is `home_alt_m`).
    #[serde(deserialize_with = "exact::geo_origin")]
    pub origin: [f64; 2],
    /// The grid's +y axis, degrees clockwise from true north (default 0).
    pub rotation_deg: Option<f64>,
    /// Home altitude that altitudes are relative to, metres (default 0).
    pub home_alt_m: Option<f64>,
}

/// `[grid]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridSection {
    /// Width, cells.
    pub width: u16,
    /// Height, cells.
    pub height: u16,
    /// Side of a cell, metres (default [`DEFAULT_CELL_M`]).
    pub cell_m: Option<f32>,
    /// Valid mask, rows top-down (first row = `y = height - 1`), `.` valid, `#` invalid.
    pub valid: Option<Vec<String>>,
    /// AoI vertices `[x, y]` of the mobile entity's route (each exactly two integers).
    #[serde(default, deserialize_with = "exact::grid_aoi")]
    pub aoi: Option<Vec<[i64; 2]>>,
    /// Altitude step `dz` between agents, metres (default 2).
    pub altitude_step_m: Option<f32>,
}

/// Kind of POC map.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PocKind {
    /// `total / |VC|` on every valid cell.
    #[default]
    Uniform,
    /// A mixture of isotropic Gaussians at cell centres.
    GaussianMixture,
    /// One value per cell.
    Table,
}

/// One Gaussian component of `poc.components`, in cell units.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComponentSection {
    /// Centre x, cells.
    pub x: f32,
    /// Centre y, cells.
    pub y: f32,
    /// Standard deviation, cells.
    pub sigma: f32,
    /// Relative weight.
    pub weight: f32,
}

/// `[poc]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PocSection {
    /// Kind of map (default uniform).
    #[serde(default)]
    pub kind: PocKind,
    /// Total probability (required for uniform and gaussian-mixture).
    pub total: Option<f32>,
    /// Gaussian components (gaussian-mixture only).
    pub components: Option<Vec<ComponentSection>>,
    /// Table rows, top-down (table only).
    pub values: Option<Vec<Vec<f32>>>,
}

/// `[sensor]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSection {
    /// Probability of detection per visit (default 0.63).
    pub pod: Option<f32>,
}

/// `[energy]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnergySection {
    /// Budget per UAV, energy units.
    pub budget: Option<f32>,
    /// Energy per metre flown, units/m.
    pub per_metre: Option<f32>,
    /// Energy per degree of heading change, units/degree.
    pub per_degree: Option<f32>,
}

/// Link decision mode of `radio.mode`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModeName {
    /// The radio link budget.
    Radio,
    /// Distance-only links with `range_m`.
    Distance,
}

/// `[radio]`: a profile name and/or explicit fields (fields override the profile).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RadioSection {
    /// A built-in profile (`nartplan link --list`).
    pub profile: Option<String>,
    /// Transmit power, dBm.
    pub tx_power_dbm: Option<f32>,
    /// Transmit antenna gain, dBi.
    pub tx_gain_dbi: Option<f32>,
    /// Receive antenna gain, dBi.
    pub rx_gain_dbi: Option<f32>,
    /// Carrier frequency, Hz.
    pub frequency_hz: Option<f32>,
    /// Receiver sensitivity `c_min`, dBm.
    pub sensitivity_dbm: Option<f32>,
    /// Path-loss exponent `n`.
    pub path_loss_exponent: Option<f32>,
    /// Reference distance `d0`, metres.
    pub reference_distance_m: Option<f32>,
    /// System loss, dB.
    pub system_loss_db: Option<f32>,
    /// Fade margin, dB.
    pub fade_margin_db: Option<f32>,
    /// Log-normal shadowing standard deviation, dB.
    pub shadowing_sigma_db: Option<f32>,
    /// Required link probability in [0.5, 1).
    pub link_probability: Option<f32>,
    /// Measured loss at `d0`, dB, finite (absent: free space).
    pub reference_loss_db: Option<f32>,
    /// Speed of light, m/s.
    pub speed_of_light: Option<f32>,
    /// CSI slope `k`, per dB (per metre in distance mode).
    pub csi_k: Option<f32>,
    /// CSI tolerance `eps`, dB (metres in distance mode).
    pub csi_eps: Option<f32>,
    /// `"radio"` or `"distance"`.
    pub mode: Option<ModeName>,
    /// Range of the distance-only model, metres.
    pub range_m: Option<f32>,
}

/// `[cooperation]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CooperationSection {
    /// Use case name (SPEC 14), default `baseline-a`.
    pub use_case: Option<String>,
    /// Reference number of meetings.
    pub n_meetings: Option<u32>,
    /// Update period `T_sys`, steps.
    pub t_sys: Option<f32>,
    /// Weight of the explorer term (overrides the use case's).
    pub w1: Option<f32>,
    /// Weight of the relay term (overrides the use case's).
    pub w2: Option<f32>,
    /// Role-based behaviour loop (overrides the use case's).
    pub role_based: Option<bool>,
    /// Ablation variant: none | csi | vom | both.
    pub reward: Option<String>,
    /// Discount `eps_J` per step.
    pub discount: Option<f32>,
}

/// Kind of an `[[agent]]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AgentKindName {
    /// A UAV.
    Uav,
    /// A static external entity.
    StaticEe,
    /// A mobile external entity.
    MobileEe,
}

impl From<AgentKindName> for AgentKind {
    fn from(k: AgentKindName) -> AgentKind {
        match k {
            AgentKindName::Uav => AgentKind::Uav,
            AgentKindName::StaticEe => AgentKind::StaticEntity,
            AgentKindName::MobileEe => AgentKind::MobileEntity,
        }
    }
}

/// One `[[agent]]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgentSection {
    /// uav | static-ee | mobile-ee.
    pub kind: AgentKindName,
    /// Fixed start cell `[x, y]` of a UAV (exactly two integers).
    #[serde(default, deserialize_with = "exact::agent_start")]
    pub start: Option<[i64; 2]>,
    /// Cell `[x, y]` of a static entity (exactly two integers).
    #[serde(default, deserialize_with = "exact::agent_cell")]
    pub cell: Option<[i64; 2]>,
}

/// Fixed-length arrays of the mission file, read so that a wrong length is
/// an error naming the key and the length expected. (The `toml`
/// deserializer leaves elements past an array's length unread without a
/// word, so `start = [1, 0, 2, 7, "x"]` would be the cell `[1, 0]`: a typo
/// must not pass silently, FORMATS.md.)
mod exact {
    use std::fmt;
    use std::marker::PhantomData;

    use serde::de::{DeserializeSeed, Deserializer, Error, IgnoredAny, SeqAccess, Visitor};
    use serde::Deserialize;

    /// Reads an array of exactly `N` values of `T`; `key` and `shape`
    /// (e.g. `"agent.start"`, `"[x, y]"`) name it in errors.
    struct Exact<'k, T, const N: usize> {
        key: &'k str,
        shape: &'static str,
        kind: &'static str,
        _t: PhantomData<T>,
    }

    impl<'k, T, const N: usize> Exact<'k, T, N> {
        fn new(key: &'k str, shape: &'static str, kind: &'static str) -> Self {
            Exact {
                key,
                shape,
                kind,
                _t: PhantomData,
            }
        }
    }

    impl<'de, T: Deserialize<'de>, const N: usize> Visitor<'de> for Exact<'_, T, N> {
        type Value = [T; N];

        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            write!(
                f,
                "{} = {}: an array of exactly {N} {}",
                self.key, self.shape, self.kind
            )
        }

        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[T; N], A::Error> {
            let mut got: Vec<T> = Vec::with_capacity(N);
            while got.len() < N {
                match seq.next_element()? {
                    Some(v) => got.push(v),
                    None => break,
                }
            }
            let mut len = got.len();
            while seq.next_element::<IgnoredAny>()?.is_some() {
                len += 1;
            }
            if len != N {
                return Err(A::Error::custom(format!(
                    "{} has {len} value{}, expected exactly {N} {} ({})",
                    self.key,
                    if len == 1 { "" } else { "s" },
                    self.kind,
                    self.shape
                )));
            }
            got.try_into()
                .map_err(|_| A::Error::custom(format!("{}: expected {N} values", self.key)))
        }
    }

    impl<'de, T: Deserialize<'de>, const N: usize> DeserializeSeed<'de> for Exact<'_, T, N> {
        type Value = [T; N];

        fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<[T; N], D::Error> {
            d.deserialize_seq(self)
        }
    }

    /// `[geo] origin = [lat, lon]`.
    pub fn geo_origin<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
        Exact::new("geo.origin", "[lat, lon]", "numbers (degrees)").deserialize(d)
    }

    /// `[[agent]] start = [x, y]`.
    pub fn agent_start<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[i64; 2]>, D::Error> {
        Exact::new("agent.start", "[x, y]", "integers (a cell)")
            .deserialize(d)
            .map(Some)
    }

    /// `[[agent]] cell = [x, y]`.
    pub fn agent_cell<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[i64; 2]>, D::Error> {
        Exact::new("agent.cell", "[x, y]", "integers (a cell)")
            .deserialize(d)
            .map(Some)
    }

    /// `[grid] aoi = [[x, y], ...]`: each vertex exactly two integers.
    pub fn grid_aoi<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<[i64; 2]>>, D::Error> {
        struct Vertices;
        impl<'de> Visitor<'de> for Vertices {
            type Value = Vec<[i64; 2]>;

            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("grid.aoi = [[x, y], ...]: an array of cells")
            }

            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut out = Vec::new();
                loop {
                    let key = format!("grid.aoi vertex {}", out.len());
                    match seq.next_element_seed(Exact::<i64, 2>::new(
                        &key,
                        "[x, y]",
                        "integers (a cell)",
                    ))? {
                        Some(v) => out.push(v),
                        None => return Ok(out),
                    }
                }
            }
        }
        d.deserialize_seq(Vertices).map(Some)
    }
}

/// Owned POC source (the core's [`PocSource`] borrows).
#[derive(Clone, Debug, PartialEq)]
pub enum PocSpec {
    /// Uniform with a total.
    Uniform {
        /// Total probability.
        total: f32,
    },
    /// Gaussian mixture scaled to a total.
    Mixture {
        /// Components, cell units.
        components: Vec<Gaussian>,
        /// Total probability.
        total: f32,
    },
    /// Per-cell values by cell index, rescaled to `total` when given.
    Table {
        /// One value per cell index `y * width + x`.
        values: Vec<f32>,
        /// Rescale to this total, if given.
        total: Option<f32>,
    },
}

/// Every input of a mission, owned, with defaults applied: the builder's
/// inputs, from which [`MissionSpec::builder`] makes a [`MissionBuilder`].
#[derive(Clone, Debug)]
pub struct MissionSpec {
    /// Grid width, cells.
    pub width: u16,
    /// Grid height, cells.
    pub height: u16,
    /// Side of a cell, metres.
    pub cell_m: f32,
    /// Valid mask by cell index, or `None` = all valid.
    pub valid: Option<Vec<bool>>,
    /// Altitude step `dz`, metres.
    pub altitude_step_m: f32,
    /// POC map source.
    pub poc: PocSpec,
    /// Probability of detection per visit.
    pub pod: f32,
    /// Energy model.
    pub energy: EnergyModel,
    /// Radio parameters (profile, overrides and mode resolved).
    pub radio: RadioParams,
    /// The use case named in the file (default Baseline A).
    pub use_case: UseCase,
    /// Cooperation settings (use case, overrides).
    pub cooperation: Cooperation,
    /// AoI vertices `(x, y)`; empty = the grid's corners.
    pub aoi: Vec<(i32, i32)>,
    /// Agents in mission order.
    pub agents: Vec<AgentSpec>,
    /// Where the grid lies on Earth (`[geo]`), if given.
    pub geo: Option<GeoFrame>,
}

impl MissionSpec {
    /// A builder borrowing this spec's tables.
    pub fn builder(&self) -> Result<MissionBuilder<'_>> {
        let mut b = MissionBuilder::new(self.width, self.height, self.cell_m);
        b.valid = self.valid.as_deref();
        b.altitude_step_m = self.altitude_step_m;
        b.poc = match &self.poc {
            PocSpec::Uniform { total } => PocSource::Uniform { total: *total },
            PocSpec::Mixture { components, total } => PocSource::Mixture {
                components,
                total: *total,
            },
            PocSpec::Table { values, total } => PocSource::Table {
                values,
                total: *total,
            },
        };
        b.pod = self.pod;
        b.energy = self.energy;
        b.radio = self.radio;
        b.cooperation = self.cooperation;
        b.geo = self.geo;
        b.aoi_vertices(&self.aoi)
            .map_err(|e| anyhow!("grid.aoi: {e}"))?;
        for (i, a) in self.agents.iter().enumerate() {
            if b.agents.push(*a).is_err() {
                bail!(
                    "agent {i}: too many agents, at most {} supported",
                    nartplan_core::MAX_AGENTS
                );
            }
        }
        Ok(b)
    }

    /// A remark on a mission that is valid but probably not what its author
    /// meant: a use case whose relay entity (SPEC 14) the mission lacks. The
    /// mission plans as written (S-EE without a static-ee has no relay, so its
    /// relay term is 0 and, with its `w1 = 0`, `J = E`; M-EE1/2 without a
    /// mobile-ee has only the UAVs as relays); the CLI prints it as a note.
    pub fn remark(&self) -> Option<String> {
        let has = |k: AgentKind| self.agents.iter().any(|a| a.kind == k);
        let name = self.use_case.name();
        match self.use_case {
            UseCase::StaticEntity if !has(AgentKind::StaticEntity) => Some(format!(
                "cooperation.use_case = \"{name}\" names a static-ee agent as the relay, and the mission has none: no agent relays, so the relay term (w2) is 0 at every step"
            )),
            UseCase::MobileEntity1 | UseCase::MobileEntity2 if !has(AgentKind::MobileEntity) => {
                Some(format!(
                    "cooperation.use_case = \"{name}\" names a mobile-ee agent as a relay, and the mission has none: only the UAVs relay"
                ))
            }
            _ => None,
        }
    }

    /// Builds and validates the core mission (boxed: it is about 350 KiB).
    pub fn build(&self) -> Result<Box<Mission>> {
        let b = self.builder()?;
        let mut m = Box::new(Mission::new());
        b.build_into(&mut m).map_err(|e| anyhow!("{e}"))?;
        Ok(m)
    }
}

/// A mission read from a file: its text, the owned inputs and the built mission.
pub struct LoadedMission {
    /// The file it came from.
    pub path: PathBuf,
    /// The file's text.
    pub source: String,
    /// The inputs with defaults applied.
    pub spec: MissionSpec,
    /// The validated mission.
    pub mission: Box<Mission>,
}

impl LoadedMission {
    /// The use case's mission-file name (e.g. `"mug"`).
    pub fn use_case_name(&self) -> &'static str {
        self.spec.use_case.name()
    }

    /// A note when the mission's global rendezvous (Baselines B and C) lost
    /// steps to the path horizon: the core places rendezvous `k` at step
    /// `k T_R`, `T_R = L_nom / (n_meetings + 1)` (`L_nom` the straight moves
    /// the energy budget flies), and keeps only those below
    /// [`nartplan_core::MAX_STEPS`], the most steps a path has; `None` when
    /// every one of the `n_meetings` is kept (or the mission has none).
    pub fn rendezvous_note(&self) -> Option<String> {
        let m = &*self.mission;
        let c = m.cooperation();
        if !c.global_rendezvous {
            return None;
        }
        let n = c.n_meetings;
        let l_nom = nartplan_core::energy::nominal_moves(m.energy(), m.moves());
        let t_r = l_nom / (n + 1);
        let horizon = nartplan_core::MAX_STEPS;
        // The steps the core kept (`T_R = 0` puts every rendezvous at step 0,
        // one step: not the horizon's doing).
        let kept = m.rendezvous_steps();
        let dropped = (n as usize).saturating_sub(kept.len());
        if dropped == 0 || t_r == 0 {
            return None;
        }
        let steps: Vec<String> = kept.iter().map(u16::to_string).collect();
        let (l_text, fix) = if m.moves().straight() <= 0.0 {
            (
                "L_nom unbounded: a straight move costs no energy, energy.per_metre = 0"
                    .to_string(),
                "give energy.per_metre > 0",
            )
        } else {
            (
                format!("L_nom = {l_nom} moves: T_R = {t_r}"),
                "lower energy.budget",
            )
        };
        Some(format!(
            "use case {} meets at global rendezvous every T_R = L_nom / (n_meetings + 1) steps ({l_text}), \
             but a path has at most {horizon} steps (the path horizon): \
             {} of its n_meetings = {n} rendezvous steps remain{}; the {dropped} at step {horizon} or later \
             are dropped; {fix} to keep them",
            self.use_case_name(),
            kept.len(),
            if steps.is_empty() {
                String::new()
            } else {
                format!(" ({})", steps.join(", "))
            },
        ))
    }

    /// Prints [`Self::rendezvous_note`] on standard error, if any.
    pub fn print_rendezvous_note(&self) {
        if let Some(r) = self.rendezvous_note() {
            let _ = writeln!(std::io::stderr(), "note: {}: {r}", self.path.display());
        }
    }
}

/// Reads, parses and validates a mission file. Errors name the file and,
/// where it applies, the key, row, agent or cell at fault.
pub fn load_mission(path: impl AsRef<Path>) -> Result<LoadedMission> {
    let path = path.as_ref();
    let source = read_text(path, MISSION_FILE_MAX_BYTES, "mission file")?;
    let spec = parse_mission(&source).with_context(|| path.display().to_string())?;
    let mission = spec
        .build()
        .with_context(|| format!("{}: invalid mission", path.display()))?;
    if let Some(r) = spec.remark() {
        let _ = writeln!(std::io::stderr(), "note: {}: {r}", path.display());
    }
    Ok(LoadedMission {
        path: path.to_path_buf(),
        source,
        spec,
        mission,
    })
}

/// Parses the text of a mission file into its owned inputs (not yet validated by the core).
pub fn parse_mission(text: &str) -> Result<MissionSpec> {
    let file: MissionFile = toml::from_str(text).map_err(|e| toml_error(text, &e))?;
    spec_from_file(&file)
}

/// Parses a radio file: the `[radio]` table of a mission file (a whole
/// mission file is accepted too; its use case then decides the default mode).
/// Returns the resolved parameters.
pub fn parse_radio_file(text: &str) -> Result<RadioParams> {
    let file: MissionFile = toml::from_str(text).map_err(|e| toml_error(text, &e))?;
    let use_case = use_case_of(file.cooperation.as_ref())?;
    radio_params(file.radio.as_ref(), use_case)
}

fn use_case_of(c: Option<&CooperationSection>) -> Result<UseCase> {
    match c.and_then(|c| c.use_case.as_deref()) {
        None => Ok(UseCase::BaselineA),
        Some(name) => UseCase::from_name(name).ok_or_else(|| {
            let names: Vec<&str> = nartplan_core::reward::USE_CASES
                .iter()
                .map(|u| u.name())
                .collect();
            anyhow!(
                "cooperation.use_case = \"{name}\" is not a use case: expected one of {}",
                names.join(", ")
            )
        }),
    }
}

/// Resolves a `[radio]` table: the profile (default 802.11g), then explicit
/// fields over it, then the mode. Without an explicit `mode`, Baseline B uses
/// distance-only links (range `range_m`, default 10 m), every other use case the radio model.
pub fn radio_params(r: Option<&RadioSection>, use_case: UseCase) -> Result<RadioParams> {
    let default = RadioSection::default();
    let r = r.unwrap_or(&default);
    let mut p = match r.profile.as_deref() {
        None => RadioParams::PAPER_80211G,
        Some(name) => {
            nartplan_core::radio::profile(name)
                .ok_or_else(|| {
                    let names: Vec<&str> = nartplan_core::radio::PROFILES
                        .iter()
                        .map(|p| p.name)
                        .collect();
                    anyhow!(
                        "radio.profile = \"{name}\" is not a built-in profile: expected one of {}",
                        names.join(", ")
                    )
                })?
                .params
        }
    };
    let set = |dst: &mut f32, v: Option<f32>| {
        if let Some(v) = v {
            *dst = v;
        }
    };
    set(&mut p.tx_power_dbm, r.tx_power_dbm);
    set(&mut p.tx_gain_dbi, r.tx_gain_dbi);
    set(&mut p.rx_gain_dbi, r.rx_gain_dbi);
    set(&mut p.frequency_hz, r.frequency_hz);
    set(&mut p.sensitivity_dbm, r.sensitivity_dbm);
    set(&mut p.path_loss_exponent, r.path_loss_exponent);
    set(&mut p.reference_distance_m, r.reference_distance_m);
    set(&mut p.system_loss_db, r.system_loss_db);
    set(&mut p.fade_margin_db, r.fade_margin_db);
    set(&mut p.shadowing_sigma_db, r.shadowing_sigma_db);
    set(&mut p.link_probability, r.link_probability);
    // The core reads a NaN `reference_loss_db` as "absent: free space", so an
    // explicit non-finite value must not reach it (it would pass as that).
    if let Some(v) = r.reference_loss_db {
        if !v.is_finite() {
            bail!(
                "radio.reference_loss_db = {v}: must be a finite number of dB \
                 (leave the key out for the free-space loss)"
            );
        }
    }
    set(&mut p.reference_loss_db, r.reference_loss_db);
    set(&mut p.speed_of_light, r.speed_of_light);
    set(&mut p.csi_k, r.csi_k);
    set(&mut p.csi_eps, r.csi_eps);
    let distance = match r.mode {
        Some(ModeName::Distance) => true,
        Some(ModeName::Radio) => false,
        None => use_case.distance_only(),
    };
    p.mode = if distance {
        LinkMode::Distance {
            range_m: r.range_m.unwrap_or(DEFAULT_RANGE_M),
        }
    } else {
        if r.range_m.is_some() {
            bail!("radio.range_m applies only to distance-only links: add mode = \"distance\"");
        }
        LinkMode::Radio
    };
    Ok(p)
}

fn coord(v: [i64; 2], width: u16, height: u16, what: &str) -> Result<(i32, i32)> {
    let [x, y] = v;
    if x < 0 || y < 0 || x >= width as i64 || y >= height as i64 {
        bail!("{what}: cell [{x}, {y}] is off the {width} x {height} grid");
    }
    Ok((x as i32, y as i32))
}

/// Converts rows written top-down (first row = `y = height - 1`) into a
/// vector by cell index `y * width + x`, checking the row count and lengths.
fn rows_top_down<T: Copy, R>(
    rows: &[R],
    width: u16,
    height: u16,
    what: &str,
    mut row_values: impl FnMut(&R, usize, usize) -> Result<Vec<T>>,
) -> Result<Vec<T>> {
    let (w, h) = (width as usize, height as usize);
    if rows.len() != h {
        bail!(
            "{what}: {} rows given, the grid has height {h} (one row per y, first row = y = {})",
            rows.len(),
            h.saturating_sub(1)
        );
    }
    let mut out: Vec<Option<T>> = vec![None; w * h];
    for (r, row) in rows.iter().enumerate() {
        let y = h - 1 - r;
        let vals = row_values(row, r + 1, y)?;
        if vals.len() != w {
            bail!(
                "{what}: row {} (y = {y}) has {} values, the grid has width {w}",
                r + 1,
                vals.len()
            );
        }
        for (x, v) in vals.into_iter().enumerate() {
            out[y * w + x] = Some(v);
        }
    }
    Ok(out.into_iter().flatten().collect())
}

/// Applies the defaults and checks the file's structure (row shapes, kinds,
/// keys that do not apply); the numeric ranges are the core's to check.
pub fn spec_from_file(f: &MissionFile) -> Result<MissionSpec> {
    let g = f
        .grid
        .as_ref()
        .ok_or_else(|| anyhow!("missing [grid] section (width and height are required)"))?;
    let (width, height) = (g.width, g.height);
    if width == 0 || height == 0 {
        bail!("grid: width and height must be at least 1 (got {width} x {height})");
    }
    let n_cells = width as usize * height as usize;
    if n_cells > nartplan_core::MAX_CELLS {
        bail!(
            "grid: {width} x {height} = {n_cells} cells, at most {} supported",
            nartplan_core::MAX_CELLS
        );
    }
    let valid = match &g.valid {
        None => None,
        Some(rows) => Some(rows_top_down(
            rows,
            width,
            height,
            "grid.valid",
            |row: &String, r, y| {
                row.chars()
                    .enumerate()
                    .map(|(x, ch)| match ch {
                        '.' => Ok(true),
                        '#' => Ok(false),
                        other => Err(anyhow!(
                            "grid.valid: row {r} (y = {y}), column {x}: '{other}' is neither '.' (valid) nor '#' (invalid)"
                        )),
                    })
                    .collect()
            },
        )?),
    };
    let is_valid = |(x, y): (i32, i32)| {
        valid
            .as_ref()
            .is_none_or(|v| v[y as usize * width as usize + x as usize])
    };
    let mut aoi = Vec::new();
    for (k, v) in g.aoi.iter().flatten().enumerate() {
        let xy = coord(*v, width, height, &format!("grid.aoi vertex {k}"))?;
        if !is_valid(xy) {
            bail!(
                "grid.aoi vertex {k}: cell [{}, {}] is not valid",
                xy.0,
                xy.1
            );
        }
        aoi.push(xy);
    }

    let poc = match &f.poc {
        None => PocSpec::Uniform { total: 0.648 },
        Some(p) => {
            if p.kind != PocKind::GaussianMixture && p.components.is_some() {
                bail!("poc.components applies only to kind = \"gaussian-mixture\"");
            }
            if p.kind != PocKind::Table && p.values.is_some() {
                bail!("poc.values applies only to kind = \"table\"");
            }
            match p.kind {
                PocKind::Uniform => PocSpec::Uniform {
                    total: p
                        .total
                        .ok_or_else(|| anyhow!("poc.total is required for kind = \"uniform\""))?,
                },
                PocKind::GaussianMixture => {
                    let total = p.total.ok_or_else(|| {
                        anyhow!("poc.total is required for kind = \"gaussian-mixture\"")
                    })?;
                    let comps = p.components.as_ref().ok_or_else(|| {
                        anyhow!("poc.components is required for kind = \"gaussian-mixture\"")
                    })?;
                    if comps.is_empty() {
                        bail!("poc.components: at least one component is required");
                    }
                    PocSpec::Mixture {
                        components: comps
                            .iter()
                            .map(|c| Gaussian {
                                x: c.x,
                                y: c.y,
                                sigma: c.sigma,
                                weight: c.weight,
                            })
                            .collect(),
                        total,
                    }
                }
                PocKind::Table => {
                    let rows = p
                        .values
                        .as_ref()
                        .ok_or_else(|| anyhow!("poc.values is required for kind = \"table\""))?;
                    let values = rows_top_down(
                        rows,
                        width,
                        height,
                        "poc.values",
                        |row: &Vec<f32>, _, _| Ok(row.clone()),
                    )?;
                    PocSpec::Table {
                        values,
                        total: p.total,
                    }
                }
            }
        }
    };

    let geo = match &f.geo {
        None => None,
        Some(g) => Some({
            // NaN or an infinity is not a place (the core's range text would
            // say "outside -89.5..89.5 (no grid at a pole)").
            let values = [
                ("origin latitude", g.origin[0]),
                ("origin longitude", g.origin[1]),
                ("rotation_deg", g.rotation_deg.unwrap_or(0.0)),
                ("home_alt_m", g.home_alt_m.unwrap_or(0.0)),
            ];
            if let Some((what, v)) = values.iter().find(|(_, v)| !v.is_finite()) {
                bail!("[geo]: {what} is {v}: it must be a finite number");
            }
            GeoFrame::new(
                g.origin[0],
                g.origin[1],
                g.rotation_deg.unwrap_or(0.0),
                g.home_alt_m.unwrap_or(0.0),
            )
            .map_err(|e| anyhow!("[geo]: {e}"))?
        }),
    };

    let pod = f.sensor.as_ref().and_then(|s| s.pod).unwrap_or(0.63);
    let mut energy = EnergyModel::PAPER;
    if let Some(e) = &f.energy {
        energy.budget = e.budget.unwrap_or(energy.budget);
        energy.per_metre = e.per_metre.unwrap_or(energy.per_metre);
        energy.per_degree = e.per_degree.unwrap_or(energy.per_degree);
    }

    let use_case = use_case_of(f.cooperation.as_ref())?;
    let radio = radio_params(f.radio.as_ref(), use_case)?;
    let mut cooperation = use_case.cooperation();
    if let Some(c) = &f.cooperation {
        cooperation.w1 = c.w1.unwrap_or(cooperation.w1);
        cooperation.w2 = c.w2.unwrap_or(cooperation.w2);
        cooperation.role_based = c.role_based.unwrap_or(cooperation.role_based);
        cooperation.n_meetings = c.n_meetings.unwrap_or(cooperation.n_meetings);
        cooperation.t_sys = c.t_sys.unwrap_or(cooperation.t_sys);
        cooperation.discount = c.discount.unwrap_or(cooperation.discount);
        if let Some(name) = &c.reward {
            cooperation.reward = Reward::from_name(name).ok_or_else(|| {
                anyhow!(
                    "cooperation.reward = \"{name}\" is not a reward variant: expected one of none, csi, vom, both"
                )
            })?;
        }
    }

    let mut agents = Vec::new();
    for (i, a) in f.agent.iter().enumerate() {
        let kind: AgentKind = a.kind.into();
        let what = format!("agent {i} ({})", kind.name());
        let cell = match a.kind {
            AgentKindName::Uav => {
                if a.cell.is_some() {
                    bail!("{what}: `cell` is for a static-ee; a UAV's fixed start cell is `start`");
                }
                a.start
                    .map(|v| coord(v, width, height, &what))
                    .transpose()?
            }
            AgentKindName::StaticEe => {
                if a.start.is_some() {
                    bail!("{what}: `start` is for a UAV; a static-ee's position is `cell`");
                }
                let v = a
                    .cell
                    .ok_or_else(|| anyhow!("{what}: `cell = [x, y]` is required"))?;
                Some(coord(v, width, height, &what)?)
            }
            AgentKindName::MobileEe => {
                if a.start.is_some() || a.cell.is_some() {
                    bail!(
                        "{what}: a mobile-ee follows the AoI route and takes no `start` or `cell`"
                    );
                }
                None
            }
        };
        if let Some(xy) = cell {
            if !is_valid(xy) {
                bail!("{what}: cell [{}, {}] is not valid", xy.0, xy.1);
            }
        }
        agents.push(AgentSpec { kind, cell });
    }

    Ok(MissionSpec {
        width,
        height,
        cell_m: g.cell_m.unwrap_or(DEFAULT_CELL_M),
        valid,
        altitude_step_m: g.altitude_step_m.unwrap_or(2.0),
        poc,
        pod,
        energy,
        radio,
        use_case,
        cooperation,
        aoi,
        agents,
        geo,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_read_top_down() {
        let s = parse_mission(
            "[grid]\nwidth = 3\nheight = 2\nvalid = [\"..#\", \"...\"]\n\
             [poc]\nkind = \"table\"\nvalues = [[1, 2, 3], [4, 5, 6]]\n[[agent]]\nkind = \"uav\"\n",
        )
        .unwrap();
        // First row is y = 1: cell (2, 1) = index 5 is invalid and holds 3.
        assert_eq!(s.valid.unwrap(), vec![true, true, true, true, true, false]);
        match s.poc {
            PocSpec::Table { values, total } => {
                assert_eq!(values, vec![4.0, 5.0, 6.0, 1.0, 2.0, 3.0]);
                assert_eq!(total, None);
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn bad_row_is_named() {
        let e = parse_mission("[grid]\nwidth = 3\nheight = 2\nvalid = [\"..\", \"...\"]\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("row 1 (y = 1)"), "{e}");
        let e = parse_mission("[grid]\nwidth = 3\nheight = 2\nvalid = [\"...\", \".x.\"]\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("row 2 (y = 0), column 1"), "{e}");
    }

    #[test]
    fn geo_table_is_read() {
        let s = parse_mission(
            "[grid]\nwidth = 2\nheight = 2\n[geo]\norigin = [69.5, -9.25]\nrotation_deg = 30.0\n",
        )
        .unwrap();
        let g = s.geo.unwrap();
        assert_eq!(
            (
                g.origin_lat_deg,
                g.origin_lon_deg,
                g.rotation_deg,
                g.home_alt_m
            ),
            (69.5, -9.25, 30.0, 0.0)
        );
        let e = parse_mission("[grid]\nwidth = 2\nheight = 2\n[geo]\norigin = [95.0, 0.0]\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("latitude 95"), "{e}");
        let e =
            parse_mission("[grid]\nwidth = 2\nheight = 2\n[geo]\norigin = [1.0, 0.0]\nrot = 1\n")
                .unwrap_err()
                .to_string();
        assert!(e.contains("rot"), "{e}");
    }

    #[test]
    fn fixed_length_arrays_refuse_a_wrong_length() {
        const GRID: &str = "[grid]\nwidth = 4\nheight = 4\n";
        let err = |text: &str| parse_mission(text).unwrap_err().to_string();
        // Too many, too few, and a stray element after the two wanted.
        for (tail, key, got) in [
            (
                "[[agent]]\nkind = \"uav\"\nstart = [1, 0, 2, 7, \"x\"]\n",
                "agent.start",
                5,
            ),
            ("[[agent]]\nkind = \"uav\"\nstart = [1]\n", "agent.start", 1),
            (
                "[[agent]]\nkind = \"static-ee\"\ncell = [1, 1, 1]\n",
                "agent.cell",
                3,
            ),
            ("[geo]\norigin = [38.7, -9.1, 100.0]\n", "geo.origin", 3),
        ] {
            let e = err(&format!("{GRID}{tail}"));
            assert!(
                e.contains(&format!("{key} has {got} value")) && e.contains("exactly 2"),
                "{tail}: {e}"
            );
        }
        // The second AoI vertex has 4 values.
        let e = err("[grid]\nwidth = 4\nheight = 4\naoi = [[0, 0], [3, 3, 9, 9]]\n");
        assert!(
            e.contains("grid.aoi vertex 1 has 4 values") && e.contains("exactly 2"),
            "{e}"
        );
        // The right lengths still read as before.
        let s = parse_mission(
            "[grid]\nwidth = 4\nheight = 4\naoi = [[0, 0], [3, 3]]\n\
             [geo]\norigin = [38.7, -9.1]\n[[agent]]\nkind = \"uav\"\nstart = [1, 2]\n\
             [[agent]]\nkind = \"static-ee\"\ncell = [3, 0]\n",
        )
        .unwrap();
        assert_eq!(s.aoi, vec![(0, 0), (3, 3)]);
        assert_eq!(s.agents[0].cell, Some((1, 2)));
        assert_eq!(s.agents[1].cell, Some((3, 0)));
        let g = s.geo.unwrap();
        assert_eq!((g.origin_lat_deg, g.origin_lon_deg), (38.7, -9.1));
    }

    #[test]
    fn a_non_finite_reference_loss_is_refused() {
        for v in ["nan", "inf", "-inf"] {
            let e = parse_mission(&format!(
                "[grid]\nwidth = 2\nheight = 2\n[radio]\nreference_loss_db = {v}\n"
            ))
            .unwrap_err()
            .to_string();
            assert!(
                e.contains("radio.reference_loss_db") && e.contains("finite"),
                "{v}: {e}"
            );
        }
        // A measured value is taken as given.
        let s = parse_mission("[grid]\nwidth = 2\nheight = 2\n[radio]\nreference_loss_db = 40.5\n")
            .unwrap();
        assert_eq!(s.radio.reference_loss_db, 40.5);
    }

    #[test]
    fn baseline_b_defaults_to_distance_links() {
        let p = radio_params(None, UseCase::BaselineB).unwrap();
        assert_eq!(p.mode, RadioParams::DISTANCE_10M.mode);
        let r = RadioSection {
            mode: Some(ModeName::Radio),
            ..RadioSection::default()
        };
        assert_eq!(p.csi_k, 0.4);
        let p = radio_params(Some(&r), UseCase::BaselineB).unwrap();
        assert_eq!(p.mode, LinkMode::Radio);
    }
}
