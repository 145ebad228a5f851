//! Radio link model: log-distance / Friis link budget, closed-form range and
//! the communication strength index (SPEC section 6).
//!
//! This module holds the one link-budget computation of the project: the
//! planner's tables, the metrics, the C API and the CLI all call
//! [`LinkModel::margin`] (through [`LinkModel::csi`] and friends).

use crate::error::{check_range, Bounds, Param, Result};

/// Lowest loss at the reference distance `d0`, dB, measured
/// (`reference_loss_db`) or computed (the free-space loss).
pub const REFERENCE_LOSS_MIN_DB: f32 = -100.0;
/// Highest loss at the reference distance `d0`, dB, measured or computed.
pub const REFERENCE_LOSS_MAX_DB: f32 = 400.0;

/// How usable links are decided.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LinkMode {
    /// The radio link budget: usable iff `ERP >= c_min - eps`.
    Radio,
    /// The literature's distance-only model: usable iff `d <= range_m + eps`.
    Distance {
        /// Communication range `R`, metres.
        range_m: f32,
    },
}

/// Every parameter of a radio and of the CSI smoothing (SPEC section 6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RadioParams {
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
    /// Path-loss exponent `n` (2 = free space, the Friis equation).
    pub path_loss_exponent: f32,
    /// Reference distance `d0`, metres.
    pub reference_distance_m: f32,
    /// System loss `L_sys`, dB.
    pub system_loss_db: f32,
    /// Fade margin, dB (added to the one from `shadowing_sigma_db`).
    pub fade_margin_db: f32,
    /// Log-normal shadowing standard deviation `sigma`, dB.
    pub shadowing_sigma_db: f32,
    /// Required link probability `p` in [0.5, 1): adds a fade margin `z(p) * sigma`.
    pub link_probability: f32,
    /// Measured loss at `d0`, dB, replacing the free-space `PL(d0)`; NaN = use
    /// free space. Either loss must be in
    /// [[`REFERENCE_LOSS_MIN_DB`], [`REFERENCE_LOSS_MAX_DB`]].
    pub reference_loss_db: f32,
    /// Speed of light `c`, m/s.
    pub speed_of_light: f32,
    /// CSI slope `k`, per dB (per metre in distance mode).
    pub csi_k: f32,
    /// CSI tolerance `eps`, dB (metres in distance mode).
    pub csi_eps: f32,
    /// Radio or distance-only links.
    pub mode: LinkMode,
}

impl Default for RadioParams {
    fn default() -> Self {
        RadioParams::PAPER_80211G
    }
}

impl RadioParams {
    /// The paper's IEEE 802.11g radio: 20 dBm, unity gains, 2.4 GHz, -73 dBm, n = 2.
    pub const PAPER_80211G: RadioParams = RadioParams {
        tx_power_dbm: 20.0,
        tx_gain_dbi: 0.0,
        rx_gain_dbi: 0.0,
        frequency_hz: 2.4e9,
        sensitivity_dbm: -73.0,
        path_loss_exponent: 2.0,
        reference_distance_m: 1.0,
        system_loss_db: 0.0,
        fade_margin_db: 0.0,
        shadowing_sigma_db: 0.0,
        link_probability: 0.5,
        reference_loss_db: f32::NAN,
        speed_of_light: 3.0e8,
        csi_k: 0.4,
        csi_eps: 1e-6,
        mode: LinkMode::Radio,
    };

    /// The distance-only model of Baseline B and the ablation: `R` = 10 m, `k` = 0.4 per metre.
    pub const DISTANCE_10M: RadioParams = RadioParams {
        mode: LinkMode::Distance { range_m: 10.0 },
        ..RadioParams::PAPER_80211G
    };
}

/// A built-in radio profile.
#[derive(Clone, Copy, Debug)]
pub struct Profile {
    /// Name used in mission files (`[radio] profile = "..."`).
    pub name: &'static str,
    /// What it is and where its numbers come from.
    pub source: &'static str,
    /// Its parameters.
    pub params: RadioParams,
}

const fn radio(tx: f32, gain: f32, f: f32, sens: f32) -> RadioParams {
    RadioParams {
        tx_power_dbm: tx,
        tx_gain_dbi: gain,
        rx_gain_dbi: gain,
        frequency_hz: f,
        sensitivity_dbm: sens,
        ..RadioParams::PAPER_80211G
    }
}

/// The built-in profiles. Values are datasheet figures; the free-space
/// exponent `n = 2` suits air-to-air links and is the user's to change.
pub const PROFILES: [Profile; 6] = [
    Profile {
        name: "802.11g",
        source: "the paper's IEEE 802.11g radio: Pt 0.1 W (20 dBm), Gt = Gr = 1, 2.4 GHz, c_min -73 dBm",
        params: RadioParams::PAPER_80211G,
    },
    Profile {
        name: "802.11n-5ghz",
        source: "IEEE 802.11n at 5.18 GHz (channel 36), 17 dBm, 0 dBi; c_min -82 dBm = the standard's minimum input sensitivity for MCS0 at 20 MHz (IEEE 802.11-2012, Table 20-21)",
        params: radio(17.0, 0.0, 5.18e9, -82.0),
    },
    Profile {
        name: "rfd900x",
        source: "RFDesign RFD900x 902-928 MHz telemetry modem: up to +30 dBm, receive sensitivity -121 dBm at low air data rates (RFD900x datasheet), 2 dBi dipoles",
        params: radio(30.0, 2.0, 915.0e6, -121.0),
    },
    Profile {
        name: "sik-433",
        source: "SiK (Si1000/HM-TRP) 433 MHz telemetry radio: 20 dBm, receive sensitivity -117 dBm (HopeRF HM-TRP datasheet), 2 dBi",
        params: radio(20.0, 2.0, 433.0e6, -117.0),
    },
    Profile {
        name: "lora-sf7",
        source: "Semtech SX1276 LoRa at 868 MHz, 125 kHz, SF7: +14 dBm (RFO, EU limit), sensitivity -123 dBm (SX1276 datasheet, LoRa receiver specification, band 1)",
        params: radio(14.0, 0.0, 868.0e6, -123.0),
    },
    Profile {
        name: "lora-sf12",
        source: "Semtech SX1276 LoRa at 868 MHz, 125 kHz, SF12: +14 dBm, sensitivity -136 dBm (SX1276 datasheet, LoRa receiver specification, band 1)",
        params: radio(14.0, 0.0, 868.0e6, -136.0),
    },
];

/// The built-in profile called `name`, if any.
pub fn profile(name: &str) -> Option<&'static Profile> {
    PROFILES.iter().find(|p| p.name == name)
}

/// A validated link model, ready to evaluate links.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkModel {
    params: RadioParams,
    /// `Pt + Gt + Gr - PL(d0) - L_sys - fade margin`, dBm: the received power at `d0`.
    power_at_d0_dbm: f32,
    /// `c_min - eps`, dBm (radio) or `R + eps`, metres (distance).
    threshold: f32,
}

impl LinkModel {
    /// A placeholder (all zero) for statics; replaced when a mission is built.
    pub const PLACEHOLDER: LinkModel = LinkModel {
        params: RadioParams::PAPER_80211G,
        power_at_d0_dbm: 0.0,
        threshold: 0.0,
    };

    /// The paper's link model (for statics; same as `LinkModel::new(&RadioParams::PAPER_80211G)`).
    pub fn paper() -> LinkModel {
        // The paper profile is valid by construction.
        match LinkModel::new(&RadioParams::PAPER_80211G) {
            Ok(m) => m,
            Err(_) => LinkModel {
                params: RadioParams::PAPER_80211G,
                power_at_d0_dbm: 0.0,
                threshold: 0.0,
            },
        }
    }

    /// Validates `p` and derives the constant part of the link budget.
    pub fn new(p: &RadioParams) -> Result<LinkModel> {
        const BIG: f32 = 1.0e30;
        check_range(Param::CsiK, p.csi_k, 0.0, BIG, Bounds::Open)?;
        check_range(Param::CsiEps, p.csi_eps, 0.0, 1.0e6, Bounds::Closed)?;
        match p.mode {
            LinkMode::Distance { range_m } => {
                check_range(Param::Range, range_m, 0.0, BIG, Bounds::Open)?;
                Ok(LinkModel {
                    params: *p,
                    power_at_d0_dbm: 0.0,
                    threshold: range_m + p.csi_eps,
                })
            }
            LinkMode::Radio => {
                check_range(
                    Param::TxPower,
                    p.tx_power_dbm,
                    -200.0,
                    200.0,
                    Bounds::Closed,
                )?;
                check_range(Param::TxGain, p.tx_gain_dbi, -100.0, 100.0, Bounds::Closed)?;
                check_range(Param::RxGain, p.rx_gain_dbi, -100.0, 100.0, Bounds::Closed)?;
                check_range(
                    Param::Sensitivity,
                    p.sensitivity_dbm,
                    -300.0,
                    100.0,
                    Bounds::Closed,
                )?;
                check_range(
                    Param::PathLossExponent,
                    p.path_loss_exponent,
                    0.0,
                    20.0,
                    Bounds::Open,
                )?;
                check_range(
                    Param::ReferenceDistance,
                    p.reference_distance_m,
                    0.0,
                    1.0e6,
                    Bounds::Open,
                )?;
                check_range(
                    Param::SystemLoss,
                    p.system_loss_db,
                    0.0,
                    300.0,
                    Bounds::Closed,
                )?;
                check_range(
                    Param::FadeMargin,
                    p.fade_margin_db,
                    0.0,
                    300.0,
                    Bounds::Closed,
                )?;
                check_range(
                    Param::ShadowingSigma,
                    p.shadowing_sigma_db,
                    0.0,
                    100.0,
                    Bounds::Closed,
                )?;
                check_range(
                    Param::LinkProbability,
                    p.link_probability,
                    0.5,
                    1.0,
                    Bounds::OpenMax,
                )?;
                let pl0 = if p.reference_loss_db.is_nan() {
                    check_range(Param::Frequency, p.frequency_hz, 0.0, 1.0e15, Bounds::Open)?;
                    check_range(
                        Param::SpeedOfLight,
                        p.speed_of_light,
                        0.0,
                        1.0e12,
                        Bounds::Open,
                    )?;
                    // Each input is in range, but together they can put the
                    // loss anywhere, even at an infinity (lambda overflowing or
                    // `d0 / lambda` underflowing), and an infinite power at
                    // `d0` would make a margin `inf - inf`, a NaN CSI. The
                    // computed loss keeps to a measured one's range.
                    let fsl = free_space_loss_db(
                        p.reference_distance_m,
                        p.frequency_hz,
                        p.speed_of_light,
                    );
                    check_range(
                        Param::FreeSpaceLoss,
                        fsl,
                        REFERENCE_LOSS_MIN_DB,
                        REFERENCE_LOSS_MAX_DB,
                        Bounds::Closed,
                    )?;
                    fsl
                } else {
                    check_range(
                        Param::ReferenceLoss,
                        p.reference_loss_db,
                        REFERENCE_LOSS_MIN_DB,
                        REFERENCE_LOSS_MAX_DB,
                        Bounds::Closed,
                    )?;
                    p.reference_loss_db
                };
                let fade =
                    p.fade_margin_db + normal_quantile(p.link_probability) * p.shadowing_sigma_db;
                Ok(LinkModel {
                    params: *p,
                    power_at_d0_dbm: p.tx_power_dbm + p.tx_gain_dbi + p.rx_gain_dbi
                        - pl0
                        - p.system_loss_db
                        - fade,
                    threshold: p.sensitivity_dbm - p.csi_eps,
                })
            }
        }
    }

    /// The parameters this model was built from.
    pub fn params(&self) -> &RadioParams {
        &self.params
    }

    /// Whether links are decided by distance only.
    pub fn is_distance_only(&self) -> bool {
        matches!(self.params.mode, LinkMode::Distance { .. })
    }

    /// Received power at distance `d_m` metres, dBm (radio mode; in
    /// distance mode, the radio parameters are not used and this is NaN).
    /// Distances below `d0` are evaluated at `d0`.
    pub fn erp_dbm(&self, d_m: f32) -> f32 {
        match self.params.mode {
            LinkMode::Distance { .. } => f32::NAN,
            LinkMode::Radio => {
                let d0 = self.params.reference_distance_m;
                let d = if d_m > d0 { d_m } else { d0 };
                let ratio = d / d0;
                // `d / d0` overflows for a tiny `d0` (a measured reference
                // loss lets `d0` be any positive value); the logarithms'
                // difference is then finite where the ratio's is not.
                let decades = if ratio.is_finite() {
                    libm::log10f(ratio)
                } else {
                    libm::log10f(d) - libm::log10f(d0)
                };
                self.power_at_d0_dbm - 10.0 * self.params.path_loss_exponent * decades
            }
        }
    }

    /// Link margin at `d_m` metres: `ERP - (c_min - eps)` in dB, or
    /// `(R + eps) - d` in metres in distance mode. Usable iff `>= 0`.
    pub fn margin(&self, d_m: f32) -> f32 {
        match self.params.mode {
            LinkMode::Distance { .. } => self.threshold - d_m,
            LinkMode::Radio => self.erp_dbm(d_m) - self.threshold,
        }
    }

    /// Communication strength index at `d_m` metres, in (-1, 1) (in `f32`,
    /// `[-1, 1]`: [`csi_of_margin`]): `x / (1 + |x|)` with `x = k * margin`.
    pub fn csi(&self, d_m: f32) -> f32 {
        csi_of_margin(self.params.csi_k, self.margin(d_m))
    }

    /// Whether a link at `d_m` metres is usable (a data exchange happens).
    pub fn usable(&self, d_m: f32) -> bool {
        self.csi(d_m) >= 0.0
    }

    /// Closed-form range: the largest distance at which the link is usable, metres
    /// (0 when not even `d0` is usable in radio mode).
    pub fn range_m(&self) -> f32 {
        match self.params.mode {
            LinkMode::Distance { .. } => self.threshold,
            LinkMode::Radio => {
                let excess = self.power_at_d0_dbm - self.threshold;
                if excess < 0.0 {
                    0.0
                } else {
                    self.params.reference_distance_m
                        * libm::powf(10.0, excess / (10.0 * self.params.path_loss_exponent))
                }
            }
        }
    }
}

/// The CSI smoothing `x / (1 + |x|)` of `x = k * margin` (`k` per dB or per
/// metre, `margin` in dB or metres), in `[-1, 1]`. Where `k * margin`
/// overflows `f32` (validation allows `k` and a distance-mode range up to
/// 1e30 each) the CSI is the smoothing's limit, `-1` or `1`, not
/// `inf / inf`: a CSI is never NaN, so its sign always decides the link. For
/// finite `x` the value is the formula's (above `|x| = 2^24` it rounds to
/// `+-1` anyway).
#[inline]
pub fn csi_of_margin(k: f32, margin: f32) -> f32 {
    let x = k * margin;
    if x.is_infinite() {
        return if x > 0.0 { 1.0 } else { -1.0 };
    }
    x / (1.0 + libm::fabsf(x))
}

/// Free-space loss at distance `d_m`: `20 log10(4 pi d / lambda)`, `lambda = c / f`, dB.
pub fn free_space_loss_db(d_m: f32, frequency_hz: f32, speed_of_light: f32) -> f32 {
    let lambda = speed_of_light / frequency_hz;
    20.0 * libm::log10f(4.0 * core::f32::consts::PI * d_m / lambda)
}

/// Standard normal quantile `z(p)` for `p` in (0, 1) (Wichura's AS 241, PPND7:
/// about 1e-7 relative accuracy, enough for a fade margin in dB).
pub fn normal_quantile(p: f32) -> f32 {
    let q = p - 0.5;
    if libm::fabsf(q) <= 0.425 {
        let r = 0.180625 - q * q;
        return q * (((59.109_375 * r + 159.291_13) * r + 50.434_27) * r + 3.387_133)
            / (((67.187_56 * r + 78.757_76) * r + 17.895_17) * r + 1.0);
    }
    let r0 = if q < 0.0 { p } else { 1.0 - p };
    if r0 <= 0.0 {
        return if q < 0.0 {
            f32::NEG_INFINITY
        } else {
            f32::INFINITY
        };
    }
    let mut r = libm::sqrtf(-libm::logf(r0));
    let z = if r <= 5.0 {
        r -= 1.6;
        (((0.170_238_21 * r + 1.306_728_5) * r + 2.756_815_4) * r + 1.423_437_3)
            / ((0.120_211_33 * r + 0.737_001_6) * r + 1.0)
    } else {
        r -= 5.0;
        (((0.017_337_204 * r + 0.428_682_94) * r + 3.081_226_4) * r + 6.657_905)
            / ((0.012_258_203 * r + 0.241_978_94) * r + 1.0)
    };
    if q < 0.0 {
        -z
    } else {
        z
    }
}
