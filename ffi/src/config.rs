//! Configuration structs of the C face, their `nart_*_default` fillers, and
//! their checked translation into the core's types.
//!
//! Enumerations are `uint32_t` values with `#define`d constants (never C
//! `enum`s, whose size `-fshort-enums` changes), checked on the way in.

use crate::status::*;
use nartplan_core::plan::{PlannerConfig, Schedule};
use nartplan_core::radio::{LinkMode, RadioParams};
use nartplan_core::reward::{Cooperation, Reward, UseCase};

/// A use case of SPEC section 14 (`NART_USE_CASE_*`).
pub type nart_use_case = u32;
/// Baseline A: no cooperation (`w1 = w2 = 0`).
pub const NART_USE_CASE_BASELINE_A: nart_use_case = 0;
/// Baseline B: global rendezvous at fixed steps, distance-only links.
pub const NART_USE_CASE_BASELINE_B: nart_use_case = 1;
/// Baseline C: global rendezvous at fixed steps, radio links.
pub const NART_USE_CASE_BASELINE_C: nart_use_case = 2;
/// MUG: the UAVs relay for each other (`w1 = 1, w2 = 0`).
pub const NART_USE_CASE_MUG: nart_use_case = 3;
/// S-EE: a static external entity is the relay (`w1 = 0, w2 = 1`).
pub const NART_USE_CASE_STATIC_ENTITY: nart_use_case = 4;
/// M-EE1: a mobile external entity and the UAVs relay (`w1 = 0.3, w2 = 0.7`).
pub const NART_USE_CASE_MOBILE_ENTITY_1: nart_use_case = 5;
/// M-EE2: as M-EE1 with the role-based behaviour loop.
pub const NART_USE_CASE_MOBILE_ENTITY_2: nart_use_case = 6;

/// An ablation variant of the cooperation reward (`NART_REWARD_*`, SPEC section 9).
pub type nart_reward = u32;
/// `C_i = 0`.
pub const NART_REWARD_NONE: nart_reward = 0;
/// VoM factors replaced by 1: `C_i = w1 CSI^ETD + w2 CSI^R`.
pub const NART_REWARD_CSI: nart_reward = 1;
/// CSI factors replaced by 1: `C_i = w1 VoM^ETD + w2 VoM^R`.
pub const NART_REWARD_VOM: nart_reward = 2;
/// The full formula `w1 VoM^ETD CSI^ETD + w2 VoM^R CSI^R`.
pub const NART_REWARD_BOTH: nart_reward = 3;

/// The kind of an agent (`NART_AGENT_*`, SPEC section 3).
pub type nart_agent_kind = u32;
/// A UAV: explores, flies a planned path.
pub const NART_AGENT_UAV: nart_agent_kind = 0;
/// A static external entity (a relay at one cell, altitude 0).
pub const NART_AGENT_STATIC_ENTITY: nart_agent_kind = 1;
/// A mobile external entity (a relay on the AoI route).
pub const NART_AGENT_MOBILE_ENTITY: nart_agent_kind = 2;

/// How usable links are decided (`NART_LINK_MODE_*`).
pub type nart_link_mode = u32;
/// As the use case says: distance-only for Baseline B, the radio model otherwise.
pub const NART_LINK_MODE_AUTO: nart_link_mode = 0;
/// The radio link budget: usable iff the received power is at least `c_min - eps`.
pub const NART_LINK_MODE_RADIO: nart_link_mode = 1;
/// Distance-only: usable iff the distance is at most `range_m + eps`.
pub const NART_LINK_MODE_DISTANCE: nart_link_mode = 2;

/// `nart_cooperation_config::overrides` bit: use `w1` instead of the use case's.
pub const NART_OVERRIDE_W1: u32 = 1;
/// `overrides` bit: use `w2` instead of the use case's.
pub const NART_OVERRIDE_W2: u32 = 2;
/// `overrides` bit: use `role_based` instead of the use case's.
pub const NART_OVERRIDE_ROLE_BASED: u32 = 4;
/// `overrides` bit: use `reward` instead of the use case's (`NART_REWARD_BOTH`).
pub const NART_OVERRIDE_REWARD: u32 = 8;
const ALL_OVERRIDES: u32 =
    NART_OVERRIDE_W1 | NART_OVERRIDE_W2 | NART_OVERRIDE_ROLE_BASED | NART_OVERRIDE_REWARD;

/// Radio and CSI parameters (SPEC section 6). Fill with
/// `nart_radio_params_default` or `nart_radio_profile`, then change fields.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct nart_radio_params {
    /// Transmit power `Pt`, dBm.
    pub tx_power_dbm: f32,
    /// Transmit antenna gain `Gt`, dBi.
    pub tx_gain_dbi: f32,
    /// Receive antenna gain `Gr`, dBi.
    pub rx_gain_dbi: f32,
    /// Carrier frequency `f`, Hz.
    pub frequency_hz: f32,
    /// Receiver sensitivity `c_min`, dBm.
    pub sensitivity_dbm: f32,
    /// Path-loss exponent `n` (2 = free space).
    pub path_loss_exponent: f32,
    /// Reference distance `d0`, metres.
    pub reference_distance_m: f32,
    /// System loss, dB.
    pub system_loss_db: f32,
    /// Fade margin, dB.
    pub fade_margin_db: f32,
    /// Log-normal shadowing standard deviation, dB.
    pub shadowing_sigma_db: f32,
    /// Required link probability in [0.5, 1).
    pub link_probability: f32,
    /// Measured loss at `d0`, dB, in [-100, 400]; NaN (the default) = the
    /// free-space loss, which must be in that range too. The one field where
    /// NaN is a value.
    pub reference_loss_db: f32,
    /// Speed of light, m/s.
    pub speed_of_light: f32,
    /// CSI slope `k`, per dB (per metre in distance mode).
    pub csi_k: f32,
    /// CSI tolerance `eps`, dB (metres in distance mode).
    pub csi_eps: f32,
    /// `NART_LINK_MODE_*`.
    pub mode: nart_link_mode,
    /// Range `R` of distance-only links, metres (default 10).
    pub range_m: f32,
}

/// How the team cooperates (SPEC sections 8, 9, 14). The use case sets
/// `w1`, `w2`, `role_based` and `reward` unless the matching
/// `NART_OVERRIDE_*` bit is set in `overrides`; `n_meetings`, `t_sys` and
/// `discount` always apply.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct nart_cooperation_config {
    /// `NART_USE_CASE_*` (default Baseline A).
    pub use_case: nart_use_case,
    /// `NART_OVERRIDE_*` bits (default 0: everything from the use case).
    pub overrides: u32,
    /// Weight of the explorer term (with `NART_OVERRIDE_W1`).
    pub w1: f32,
    /// Weight of the relay term (with `NART_OVERRIDE_W2`).
    pub w2: f32,
    /// 1 = role-based behaviour loop, 0 = not (with `NART_OVERRIDE_ROLE_BASED`).
    pub role_based: u32,
    /// `NART_REWARD_*` (with `NART_OVERRIDE_REWARD`).
    pub reward: nart_reward,
    /// Reference number of meetings `n_meetings` (default 4).
    pub n_meetings: u32,
    /// Update period `T_sys`, steps (default 1).
    pub t_sys: f32,
    /// Discount `eps_J` of the objective, per step (default 0.01).
    pub discount: f32,
}

/// Everything about a mission that is not a per-cell table or an agent
/// list. Numbers are checked by `nart_planner_build` (which names the bad
/// one); enumerations by `nart_planner_init`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct nart_mission_config {
    /// Grid width, cells (default 16); `width * height <= NART_MAX_CELLS`.
    pub width: u32,
    /// Grid height, cells (default 16).
    pub height: u32,
    /// Side of a cell, metres (default 200).
    pub cell_m: f32,
    /// Altitude step `dz` between agents, metres (default 2).
    pub altitude_step_m: f32,
    /// Total of the uniform POC map used until a POC setter is called (default 0.648).
    pub poc_total: f32,
    /// Probability of detection per visit (default 0.63).
    pub pod: f32,
    /// Energy budget `E0` per UAV, units (default 2000).
    pub energy_budget: f32,
    /// Energy per metre flown (default 0.1164).
    pub energy_per_metre: f32,
    /// Energy per degree of heading change (default 0.0173).
    pub energy_per_degree: f32,
    /// Radio (default: the paper's 802.11g radio, `NART_LINK_MODE_AUTO`).
    pub radio: nart_radio_params,
    /// Cooperation (default: Baseline A).
    pub cooperation: nart_cooperation_config,
}

/// The simulated-annealing temperature schedule (SPEC section 11).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct nart_schedule {
    /// Initial temperature `T_init`, objective units, finite and > 0
    /// (default 1.83e-3).
    pub t_init: f32,
    /// Final temperature `T_end`, in (0, `t_init`] (default 2.11e-5).
    pub t_end: f32,
    /// Cooling factor per level, in (0, 1) (default 0.954). The schedule
    /// runs from `t_init` down to below `t_end` in at most
    /// `NART_MAX_LEVELS` levels: a longer one (`alpha` too close to 1 for
    /// the two temperatures) is `NART_OUT_OF_RANGE`.
    pub alpha: f32,
    /// Candidates per temperature level `L_k` (default 2653).
    pub per_level: u32,
}

/// What `nart_plan` is asked to do.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct nart_plan_config {
    /// Seed of the random streams (default 0). Same seed, same plan.
    pub seed: u64,
    /// Cap on candidates evaluated, all chains together; 0 = no cap, the
    /// whole schedule (default 0). With a cap each chain's schedule is fitted
    /// to its share, it starts from the best of several attraction draws,
    /// and its temperatures are the schedule's times `(256 / valid cells)^(3/2)`
    /// (factor clamped to [1/64, 8]; 1 for the paper's 256-cell missions):
    /// README, "Planning with a budget".
    pub budget: u64,
    /// Independent annealing chains, from 1 to `NART_MAX_CHAINS` (4096;
    /// default 15): 0 is `NART_OUT_OF_RANGE`, more than `NART_MAX_CHAINS`
    /// is `NART_CAPACITY_EXCEEDED` (`nart_plan`, `nart_replan`,
    /// `nart_flight_meet`).
    pub chains: u32,
    /// Temperature schedule (default: the paper's).
    pub schedule: nart_schedule,
}

/// One isotropic Gaussian of a POC mixture, in cell units (the centre of cell
/// `(x, y)` is the point `(x, y)`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct nart_gaussian {
    /// Centre x, cells.
    pub x: f32,
    /// Centre y, cells.
    pub y: f32,
    /// Standard deviation, cells.
    pub sigma: f32,
    /// Relative weight.
    pub weight: f32,
}

/// An agent to add (`nart_planner_add_agent`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct nart_agent_spec {
    /// `NART_AGENT_*`.
    pub kind: nart_agent_kind,
    /// 1 = `x`, `y` give a cell (a UAV's fixed start, a static entity's
    /// position: required for it), 0 = no cell (a UAV's free start; always 0
    /// for a mobile entity).
    pub has_cell: u32,
    /// Cell x, `0 <= x < width`.
    pub x: i32,
    /// Cell y, `0 <= y < height`.
    pub y: i32,
}

impl nart_radio_params {
    /// The C view of core radio parameters, with `mode` left to the use case.
    pub fn from_core(p: &RadioParams) -> nart_radio_params {
        let (mode, range_m) = match p.mode {
            LinkMode::Radio => (NART_LINK_MODE_AUTO, DEFAULT_RANGE_M),
            LinkMode::Distance { range_m } => (NART_LINK_MODE_DISTANCE, range_m),
        };
        nart_radio_params {
            tx_power_dbm: p.tx_power_dbm,
            tx_gain_dbi: p.tx_gain_dbi,
            rx_gain_dbi: p.rx_gain_dbi,
            frequency_hz: p.frequency_hz,
            sensitivity_dbm: p.sensitivity_dbm,
            path_loss_exponent: p.path_loss_exponent,
            reference_distance_m: p.reference_distance_m,
            system_loss_db: p.system_loss_db,
            fade_margin_db: p.fade_margin_db,
            shadowing_sigma_db: p.shadowing_sigma_db,
            link_probability: p.link_probability,
            reference_loss_db: p.reference_loss_db,
            speed_of_light: p.speed_of_light,
            csi_k: p.csi_k,
            csi_eps: p.csi_eps,
            mode,
            range_m,
        }
    }

    /// Checks the enumeration fields.
    pub fn check(&self) -> Result<(), (nart_status, &'static str)> {
        match self.mode {
            NART_LINK_MODE_AUTO | NART_LINK_MODE_RADIO | NART_LINK_MODE_DISTANCE => Ok(()),
            _ => Err((
                NART_INVALID_ARGUMENT,
                "radio.mode is not a NART_LINK_MODE_* value",
            )),
        }
    }

    /// The core's parameters for use case `uc` (numbers are checked when the mission is built).
    pub fn to_core(&self, uc: UseCase) -> Result<RadioParams, (nart_status, &'static str)> {
        self.check()?;
        let distance = match self.mode {
            NART_LINK_MODE_RADIO => false,
            NART_LINK_MODE_DISTANCE => true,
            _ => uc.distance_only(),
        };
        Ok(RadioParams {
            tx_power_dbm: self.tx_power_dbm,
            tx_gain_dbi: self.tx_gain_dbi,
            rx_gain_dbi: self.rx_gain_dbi,
            frequency_hz: self.frequency_hz,
            sensitivity_dbm: self.sensitivity_dbm,
            path_loss_exponent: self.path_loss_exponent,
            reference_distance_m: self.reference_distance_m,
            system_loss_db: self.system_loss_db,
            fade_margin_db: self.fade_margin_db,
            shadowing_sigma_db: self.shadowing_sigma_db,
            link_probability: self.link_probability,
            reference_loss_db: self.reference_loss_db,
            speed_of_light: self.speed_of_light,
            csi_k: self.csi_k,
            csi_eps: self.csi_eps,
            mode: if distance {
                LinkMode::Distance {
                    range_m: self.range_m,
                }
            } else {
                LinkMode::Radio
            },
        })
    }
}

/// Range of distance-only links when none is given, metres (SPEC section 6).
pub const DEFAULT_RANGE_M: f32 = 10.0;

/// The use case of a C value.
pub fn use_case_of(v: nart_use_case) -> Result<UseCase, (nart_status, &'static str)> {
    Ok(match v {
        NART_USE_CASE_BASELINE_A => UseCase::BaselineA,
        NART_USE_CASE_BASELINE_B => UseCase::BaselineB,
        NART_USE_CASE_BASELINE_C => UseCase::BaselineC,
        NART_USE_CASE_MUG => UseCase::Mug,
        NART_USE_CASE_STATIC_ENTITY => UseCase::StaticEntity,
        NART_USE_CASE_MOBILE_ENTITY_1 => UseCase::MobileEntity1,
        NART_USE_CASE_MOBILE_ENTITY_2 => UseCase::MobileEntity2,
        _ => {
            return Err((
                NART_INVALID_ARGUMENT,
                "use case is not a NART_USE_CASE_* value",
            ))
        }
    })
}

/// The reward variant of a C value.
pub fn reward_of(v: nart_reward) -> Result<Reward, (nart_status, &'static str)> {
    Ok(match v {
        NART_REWARD_NONE => Reward::None,
        NART_REWARD_CSI => Reward::Csi,
        NART_REWARD_VOM => Reward::Vom,
        NART_REWARD_BOTH => Reward::Both,
        _ => return Err((NART_INVALID_ARGUMENT, "reward is not a NART_REWARD_* value")),
    })
}

/// A C boolean (`uint32_t` 0 or 1).
pub fn flag_of(v: u32, what: &'static str) -> Result<bool, (nart_status, &'static str)> {
    match v {
        0 => Ok(false),
        1 => Ok(true),
        _ => Err((NART_INVALID_ARGUMENT, what)),
    }
}

impl nart_cooperation_config {
    /// Checks every enumeration and flag field.
    pub fn check(&self) -> Result<(), (nart_status, &'static str)> {
        use_case_of(self.use_case)?;
        reward_of(self.reward)?;
        flag_of(self.role_based, "cooperation.role_based must be 0 or 1")?;
        if self.overrides & !ALL_OVERRIDES != 0 {
            return Err((
                NART_INVALID_ARGUMENT,
                "cooperation.overrides has bits that are not NART_OVERRIDE_* flags",
            ));
        }
        Ok(())
    }

    /// The use case and the core's cooperation settings.
    pub fn to_core(&self) -> Result<(UseCase, Cooperation), (nart_status, &'static str)> {
        self.check()?;
        let uc = use_case_of(self.use_case)?;
        let mut c = uc.cooperation();
        if self.overrides & NART_OVERRIDE_W1 != 0 {
            c.w1 = self.w1;
        }
        if self.overrides & NART_OVERRIDE_W2 != 0 {
            c.w2 = self.w2;
        }
        if self.overrides & NART_OVERRIDE_ROLE_BASED != 0 {
            c.role_based = flag_of(self.role_based, "cooperation.role_based must be 0 or 1")?;
        }
        if self.overrides & NART_OVERRIDE_REWARD != 0 {
            c.reward = reward_of(self.reward)?;
        }
        c.n_meetings = self.n_meetings;
        c.t_sys = self.t_sys;
        c.discount = self.discount;
        Ok((uc, c))
    }
}

impl nart_mission_config {
    /// Checks the enumerations and the grid's size (numbers are checked at build).
    pub fn check(&self) -> Result<(), (nart_status, &'static str)> {
        if self.width > u16::MAX as u32 || self.height > u16::MAX as u32 {
            return Err((
                NART_OUT_OF_RANGE,
                "grid width and height must be at most 65535",
            ));
        }
        self.radio.check()?;
        self.cooperation.check()
    }
}

impl nart_plan_config {
    /// The core's planner configuration (checked by the planner).
    pub fn to_core(&self) -> PlannerConfig {
        PlannerConfig {
            schedule: Schedule {
                t_init: self.schedule.t_init,
                t_end: self.schedule.t_end,
                alpha: self.schedule.alpha,
                per_level: self.schedule.per_level,
            },
            chains: self.chains,
            budget: if self.budget == 0 {
                None
            } else {
                Some(self.budget)
            },
            seed: self.seed,
        }
    }
}

/// The SPEC defaults of the radio (the paper's 802.11g radio, link mode auto).
pub fn default_radio() -> nart_radio_params {
    nart_radio_params::from_core(&RadioParams::PAPER_80211G)
}

/// The SPEC defaults of the cooperation (Baseline A).
pub fn default_cooperation() -> nart_cooperation_config {
    let c = Cooperation::NONE;
    nart_cooperation_config {
        use_case: NART_USE_CASE_BASELINE_A,
        overrides: 0,
        w1: c.w1,
        w2: c.w2,
        role_based: u32::from(c.role_based),
        reward: c.reward as u32,
        n_meetings: c.n_meetings,
        t_sys: c.t_sys,
        discount: c.discount,
    }
}

/// The defaults of a mission: environment A's grid (16 x 16 cells of 200 m),
/// uniform POC totalling 0.648, and every other SPEC default.
pub fn default_mission() -> nart_mission_config {
    let e = nartplan_core::energy::EnergyModel::PAPER;
    nart_mission_config {
        width: 16,
        height: 16,
        cell_m: 200.0,
        altitude_step_m: 2.0,
        poc_total: 0.648,
        pod: 0.63,
        energy_budget: e.budget,
        energy_per_metre: e.per_metre,
        energy_per_degree: e.per_degree,
        radio: default_radio(),
        cooperation: default_cooperation(),
    }
}

/// The paper's schedule.
pub fn default_schedule() -> nart_schedule {
    let s = Schedule::PAPER;
    nart_schedule {
        t_init: s.t_init,
        t_end: s.t_end,
        alpha: s.alpha,
        per_level: s.per_level,
    }
}

/// The defaults of a planning run: seed 0, no budget, 15 chains, the paper's schedule.
pub fn default_plan_config() -> nart_plan_config {
    let d = PlannerConfig::default();
    nart_plan_config {
        seed: d.seed,
        budget: 0,
        chains: d.chains,
        schedule: default_schedule(),
    }
}

/// Writes `value` to `out` if `out` is not NULL.
///
/// # Safety
/// `out` is NULL or valid for writing one `T`.
unsafe fn fill<T>(out: *mut T, value: T) -> nart_status {
    if out.is_null() {
        return NART_NULL_POINTER;
    }
    if !out.is_aligned() {
        return NART_BAD_ALIGNMENT;
    }
    // SAFETY: `out` is non-NULL and aligned; the caller promises it is valid for a write.
    unsafe { out.write(value) };
    NART_OK
}

/// Fills `*out` with the defaults of a mission: environment A's grid (16 x
/// 16 cells of 200 m, all valid), uniform POC totalling 0.648, pod 0.63, the
/// paper's energy model and 802.11g radio, Baseline A cooperation.
///
/// Returns `NART_NULL_POINTER` if `out` is NULL. Allocates nothing, does not
/// block, thread-safe.
///
/// # Safety
/// `out` is NULL or points to writable memory for one `nart_mission_config`.
#[no_mangle]
pub unsafe extern "C" fn nart_mission_config_default(out: *mut nart_mission_config) -> nart_status {
    // SAFETY: forwarded caller contract.
    crate::guard(|| unsafe { fill(out, default_mission()) })
}

/// Fills `*out` with the paper's 802.11g radio (20 dBm, 0 dBi, 2.4 GHz,
/// -73 dBm, n = 2, k = 0.4, eps = 1e-6), `NART_LINK_MODE_AUTO`, range 10 m.
///
/// Returns `NART_NULL_POINTER` if `out` is NULL. Allocates nothing, does not
/// block, thread-safe.
///
/// # Safety
/// `out` is NULL or points to writable memory for one `nart_radio_params`.
#[no_mangle]
pub unsafe extern "C" fn nart_radio_params_default(out: *mut nart_radio_params) -> nart_status {
    // SAFETY: forwarded caller contract.
    crate::guard(|| unsafe { fill(out, default_radio()) })
}

/// Fills `*out` with Baseline A cooperation: no override, `reward` both,
/// `n_meetings` 4, `T_sys` 1, discount 0.01.
///
/// Returns `NART_NULL_POINTER` if `out` is NULL. Allocates nothing, does not
/// block, thread-safe.
///
/// # Safety
/// `out` is NULL or points to writable memory for one `nart_cooperation_config`.
#[no_mangle]
pub unsafe extern "C" fn nart_cooperation_config_default(
    out: *mut nart_cooperation_config,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    crate::guard(|| unsafe { fill(out, default_cooperation()) })
}

/// Fills `*out` with the paper's schedule: `T_init` 1.83e-3, `T_end`
/// 2.11e-5, `alpha` 0.954, 2653 candidates per level.
///
/// Returns `NART_NULL_POINTER` if `out` is NULL. Allocates nothing, does not
/// block, thread-safe.
///
/// # Safety
/// `out` is NULL or points to writable memory for one `nart_schedule`.
#[no_mangle]
pub unsafe extern "C" fn nart_schedule_default(out: *mut nart_schedule) -> nart_status {
    // SAFETY: forwarded caller contract.
    crate::guard(|| unsafe { fill(out, default_schedule()) })
}

/// Fills `*out` with the defaults of a planning run: seed 0, no budget (the
/// whole schedule), 15 chains, the paper's schedule.
///
/// Returns `NART_NULL_POINTER` if `out` is NULL. Allocates nothing, does not
/// block, thread-safe.
///
/// # Safety
/// `out` is NULL or points to writable memory for one `nart_plan_config`.
#[no_mangle]
pub unsafe extern "C" fn nart_plan_config_default(out: *mut nart_plan_config) -> nart_status {
    // SAFETY: forwarded caller contract.
    crate::guard(|| unsafe { fill(out, default_plan_config()) })
}

/// Fills `*out` with the defaults of a planning run with a budget of
/// `budget` candidates (all chains together; 0 = no cap): as
/// `nart_plan_config_default`, with `budget` set and the chains the core's
/// rule gives for it, `clamp(budget / 500,000, 1, 15)` (15 without a budget).
/// The CLI's `plan`, `experiment` and `replan` take the same rule when
/// `--chains` is not given, so `nart_plan` then makes the CLI's plan. One
/// chain with the whole budget plans best up to 500,000 candidates (README,
/// "Planning with a budget").
///
/// Returns `NART_NULL_POINTER` if `out` is NULL. Allocates nothing, does not
/// block, thread-safe.
///
/// # Safety
/// `out` is NULL or points to writable memory for one `nart_plan_config`.
#[no_mangle]
pub unsafe extern "C" fn nart_plan_config_for_budget(
    budget: u64,
    out: *mut nart_plan_config,
) -> nart_status {
    let cap = (budget != 0).then_some(budget);
    let cfg = nart_plan_config {
        budget,
        chains: nartplan_core::plan::default_chains(cap),
        ..default_plan_config()
    };
    // SAFETY: forwarded caller contract.
    crate::guard(|| unsafe { fill(out, cfg) })
}

/// Fills `*out` with the built-in radio profile called `name` (a
/// NUL-terminated string: "802.11g", "802.11n-5ghz", "rfd900x", "sik-433",
/// "lora-sf7", "lora-sf12"), with `NART_LINK_MODE_AUTO` and range 10 m.
///
/// Returns `NART_NULL_POINTER` if a pointer is NULL, `NART_NOT_FOUND` for an
/// unknown name (`*out` untouched). Allocates nothing, does not block,
/// thread-safe.
///
/// # Safety
/// `name` is NULL or a NUL-terminated string; `out` is NULL or points to
/// writable memory for one `nart_radio_params`.
#[no_mangle]
pub unsafe extern "C" fn nart_radio_profile(
    name: *const core::ffi::c_char,
    out: *mut nart_radio_params,
) -> nart_status {
    crate::guard(|| {
        if name.is_null() || out.is_null() {
            return NART_NULL_POINTER;
        }
        // SAFETY: `name` is non-NULL and the caller promises a NUL-terminated string.
        let name = unsafe { core::ffi::CStr::from_ptr(name) };
        let Some(p) = name.to_str().ok().and_then(nartplan_core::radio::profile) else {
            return NART_NOT_FOUND;
        };
        // SAFETY: `out` is non-NULL; the caller promises it is writable.
        unsafe { fill(out, nart_radio_params::from_core(&p.params)) }
    })
}
