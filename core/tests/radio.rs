//! SPEC section 6: the link budget, range, CSI, distance-only mode, the normal
//! quantile and the validation of radio parameters. Every expected value is
//! derived in the comment next to it (python3 was used as a calculator).

mod common;
use common::*;
use nartplan_core::radio::{csi_of_margin, free_space_loss_db, normal_quantile};
use nartplan_core::{Error, LinkMode, LinkModel, MissionBuilder, Param, RadioParams};

const PAPER: RadioParams = RadioParams::PAPER_80211G;

fn model(p: RadioParams) -> LinkModel {
    LinkModel::new(&p).unwrap()
}

/// 20 log10(4 pi * 1 m / (3e8 / 2.4e9 m)) = 20 log10(100.531) = 40.04600 dB.
const PL_1M_24GHZ: f64 = 40.0459970202808;

#[test]
fn free_space_loss_at_one_metre_24ghz() {
    close(
        free_space_loss_db(1.0, 2.4e9, 3.0e8),
        PL_1M_24GHZ,
        1e-5,
        "PL(1 m)",
    );
    // Rounded as usually quoted: 40.05 dB.
    assert!((free_space_loss_db(1.0, 2.4e9, 3.0e8) - 40.05).abs() < 0.005);
    // Doubling the distance adds 20 log10(2) = 6.0206 dB: PL(2 m) = 46.06660 dB.
    close(
        free_space_loss_db(2.0, 2.4e9, 3.0e8),
        46.06659693356042,
        1e-5,
        "PL(2 m)",
    );
}

#[test]
fn paper_profile_erp_and_range() {
    let m = model(PAPER);
    // ERP(d) = 20 dBm + 0 + 0 - 40.046 - 20 log10(d).
    // d = 100 m: 20 - 40.046 - 40 = -60.046 dBm.
    close(
        m.erp_dbm(100.0),
        20.0 - PL_1M_24GHZ - 40.0,
        1e-5,
        "ERP(100 m)",
    );
    // Range: 20 log10(R) = 20 - 40.046 + 73 + 1e-6 = 52.954 dB -> R = 10^(52.954/20) = 444.324 m.
    close(m.range_m(), 444.3244367101748, 1e-5, "range");
    assert!(m.usable(444.0), "the link is usable at 444 m");
    assert!(!m.usable(445.0), "the link is not usable at 445 m");
    // Margins either side, dB: ERP(444) + 73 = 52.954 - 20 log10(444) = +0.00634 dB;
    // at 445 m: 52.954 - 20 log10(445) = -0.01320 dB.
    close(m.margin(444.0), 0.0063376, 2e-5, "margin at 444 m");
    close(m.margin(445.0), -0.0131999, 2e-5, "margin at 445 m");
}

#[test]
fn log_distance_exponent_three() {
    let m = model(RadioParams {
        path_loss_exponent: 3.0,
        ..PAPER
    });
    // ERP(100 m) = 20 - 40.046 - 30 * log10(100) = -80.046 dBm.
    close(
        m.erp_dbm(100.0),
        -80.0459970202808,
        1e-5,
        "ERP(100 m), n = 3",
    );
    // ERP(10 m) = 20 - 40.046 - 30 = -50.046 dBm.
    close(m.erp_dbm(10.0), -50.0459970202808, 1e-5, "ERP(10 m), n = 3");
    // Range: 30 log10(R) = 52.954 -> R = 10^(52.954/30) = 58.2282 m.
    close(m.range_m(), 58.2282135360082, 1e-5, "range, n = 3");
    assert!(m.usable(58.2));
    assert!(!m.usable(58.3));
}

#[test]
fn system_loss_and_fade_margin_shift_erp() {
    let base = model(PAPER);
    let lossy = model(RadioParams {
        system_loss_db: 3.0,
        fade_margin_db: 2.0,
        ..PAPER
    });
    for d in [1.0f32, 10.0, 123.0, 400.0] {
        close(
            lossy.erp_dbm(d),
            base.erp_dbm(d) as f64 - 5.0,
            1e-5,
            "ERP with 3 dB system loss + 2 dB fade margin",
        );
    }
    // Range: 10^((52.954 - 5)/20) = 249.862 m.
    close(
        lossy.range_m(),
        249.86199255405506,
        1e-5,
        "range with 5 dB losses",
    );
}

#[test]
fn antenna_gains_add_to_erp() {
    // 3 dBi at each end: ERP(100 m) = 20 + 3 + 3 - 40.046 - 40 = -54.046 dBm.
    let m = model(RadioParams {
        tx_gain_dbi: 3.0,
        rx_gain_dbi: 3.0,
        ..PAPER
    });
    close(m.erp_dbm(100.0), -54.0459970202808, 1e-5, "ERP with gains");
}

#[test]
fn shadowing_margin_is_z_of_p_times_sigma() {
    let base = model(PAPER);
    // z(0.9) = 1.2816 (standard normal table): sigma = 4 dB -> 5.1262 dB fade margin.
    let p90 = model(RadioParams {
        shadowing_sigma_db: 4.0,
        link_probability: 0.9,
        ..PAPER
    });
    // z(0.975) = 1.95996: sigma = 2 dB -> 3.91993 dB.
    let p975 = model(RadioParams {
        shadowing_sigma_db: 2.0,
        link_probability: 0.975,
        ..PAPER
    });
    // p = 0.5: z = 0, no margin whatever sigma.
    let p50 = model(RadioParams {
        shadowing_sigma_db: 8.0,
        link_probability: 0.5,
        ..PAPER
    });
    for d in [1.0f32, 50.0, 300.0] {
        let b = base.erp_dbm(d) as f64;
        close(
            p90.erp_dbm(d),
            b - 1.2815516 * 4.0,
            2e-5,
            "ERP, sigma 4 dB, p 0.9",
        );
        close(
            p975.erp_dbm(d),
            b - 1.959964 * 2.0,
            2e-5,
            "ERP, sigma 2 dB, p 0.975",
        );
        close(p50.erp_dbm(d), b, 1e-6, "ERP, p 0.5");
    }
    // Range with the 5.1262 dB margin: 10^((52.954 - 5.1262)/20) = 246.258 m.
    close(
        p90.range_m(),
        246.25773405523597,
        2e-5,
        "range, sigma 4 dB, p 0.9",
    );
    // The shadowing margin adds to an explicit fade margin.
    let both = model(RadioParams {
        shadowing_sigma_db: 4.0,
        link_probability: 0.9,
        fade_margin_db: 1.0,
        ..PAPER
    });
    close(
        both.erp_dbm(10.0),
        base.erp_dbm(10.0) as f64 - 1.0 - 5.1262063,
        2e-5,
        "fade + shadowing",
    );
}

#[test]
fn reference_loss_replaces_free_space_pl0() {
    // Measured PL(d0 = 1 m) = 50 dB: ERP(1 m) = 20 - 50 = -30 dBm,
    // ERP(10 m) = -30 - 20 = -50 dBm, range 10^((20 - 50 + 73)/20) = 10^2.15 = 141.254 m.
    let m = model(RadioParams {
        reference_loss_db: 50.0,
        ..PAPER
    });
    close(m.erp_dbm(1.0), -30.0, 1e-6, "ERP(d0)");
    close(m.erp_dbm(10.0), -50.0, 1e-6, "ERP(10 m)");
    close(m.range_m(), 141.2537545, 2e-5, "range");
    // With a measured loss the frequency is not used (even a nonsensical one).
    let f = model(RadioParams {
        reference_loss_db: 50.0,
        frequency_hz: 5.0e9,
        ..PAPER
    });
    close(f.erp_dbm(10.0), -50.0, 1e-6, "ERP(10 m), other frequency");
}

#[test]
fn below_reference_distance_is_evaluated_at_d0() {
    // d0 = 2 m: PL(d0) = 46.0666 dB, so ERP(d <= 2 m) = 20 - 46.0666 = -26.0666 dBm,
    // and ERP(20 m) = -26.0666 - 20 log10(20 / 2) = -46.0666 dBm.
    let m = model(RadioParams {
        reference_distance_m: 2.0,
        ..PAPER
    });
    for d in [0.0f32, 0.5, 1.0, 2.0] {
        close(m.erp_dbm(d), -26.06659693356042, 1e-5, "ERP below d0");
    }
    close(
        m.erp_dbm(20.0),
        -46.06659693356042,
        1e-5,
        "ERP(20 m), d0 = 2 m",
    );
    // The paper profile at 0 m: loss never becomes a gain, ERP(0) = ERP(1 m) = -20.046 dBm.
    close(
        model(PAPER).erp_dbm(0.0),
        20.0 - PL_1M_24GHZ,
        1e-5,
        "ERP(0 m)",
    );
}

#[test]
fn csi_sign_and_bounds() {
    // A measured reference loss of 93 dB puts ERP(d0) at exactly 20 - 93 = -73 dBm = c_min.
    // With eps = 0 the margin is exactly 0: csi = 0, and the link is usable (csi >= 0).
    let at = model(RadioParams {
        reference_loss_db: 93.0,
        csi_eps: 0.0,
        ..PAPER
    });
    assert_eq!(at.margin(1.0), 0.0);
    assert_eq!(at.csi(1.0), 0.0);
    assert!(at.usable(1.0));
    // With the paper's eps = 1e-6 the threshold is c_min - eps: still usable at ERP = c_min.
    let at_eps = model(RadioParams {
        reference_loss_db: 93.0,
        ..PAPER
    });
    assert!(at_eps.usable(1.0));
    // 0.01 dB short: x = 0.4 * -0.01 = -0.004, csi = -0.004 / 1.004 = -0.0039841.
    let short = model(RadioParams {
        reference_loss_db: 93.01,
        csi_eps: 0.0,
        ..PAPER
    });
    assert!(!short.usable(1.0));
    close(short.csi(1.0), -0.004 / 1.004, 1e-5, "csi 0.01 dB short");
    // Margin +10 dB: x = 4, csi = 4/5 = 0.8; margin -10 dB: -0.8.
    let plus10 = model(RadioParams {
        reference_loss_db: 83.0,
        csi_eps: 0.0,
        ..PAPER
    });
    close(plus10.csi(1.0), 0.8, 1e-6, "csi at +10 dB");
    close(csi_of_margin(0.4, -10.0), -0.8, 1e-6, "csi at -10 dB");
    assert_eq!(csi_of_margin(0.4, 0.0), 0.0);
    // At d0 the paper margin is 20 - 40.046 + 73 + 1e-6 = 52.954 dB: x = 21.1816,
    // csi = 21.1816 / 22.1816 = 0.954917.
    close(model(PAPER).csi(1.0), 0.954917, 1e-5, "paper csi at 1 m");
    // csi lies in (-1, 1) and changes sign at the range, over the paper's distances.
    let m = model(PAPER);
    let r = m.range_m();
    let mut d = 0.0f32;
    while d < 20_000.0 {
        let c = m.csi(d);
        assert!(c > -1.0 && c < 1.0, "csi({d}) = {c}");
        assert_eq!(c >= 0.0, m.usable(d));
        if d < r * 0.999 {
            assert!(c > 0.0, "csi({d}) = {c} inside the range");
        }
        if d > r * 1.001 {
            assert!(c < 0.0, "csi({d}) = {c} outside the range");
        }
        d += 7.25;
    }
}

#[test]
fn distance_only_mode() {
    let m = model(RadioParams::DISTANCE_10M);
    assert!(m.is_distance_only());
    // Usable iff d <= R + eps = 10.000001 m.
    assert!(m.usable(10.0));
    assert!(m.usable(0.0));
    assert!(!m.usable(10.001));
    assert!(!m.usable(11.0));
    close(m.range_m(), 10.0, 1e-6, "range");
    // csi(5 m) = 0.4 * 5 / (1 + 2) = 0.666667; csi(15 m) = -2/3; csi(0) = 4/5 = 0.8.
    close(m.csi(5.0), 2.0 / 3.0, 1e-6, "csi(5 m)");
    close(m.csi(15.0), -2.0 / 3.0, 1e-6, "csi(15 m)");
    close(m.csi(0.0), 0.8, 1e-6, "csi(0 m)");
    // Radio parameters play no part: a NaN transmit power is not even looked at.
    let r = model(RadioParams {
        tx_power_dbm: f32::NAN,
        mode: LinkMode::Distance { range_m: 25.0 },
        ..PAPER
    });
    assert!(r.usable(25.0));
    assert!(!r.usable(25.01));
}

/// `csi_k` and a distance-mode range just under validation's limit (1e30,
/// exclusive) make `k * margin` overflow to infinity; the CSI is then the
/// smoothing's limit (`x / (1 + |x|)` tends to +-1), not `inf / inf` = NaN,
/// so the link inside the range is usable and its CSI is a number. By hand:
/// the margin at 10 m is `9.9e29 + 1e-6 - 10 = 9.9e29` in f32 and
/// `x = 9.9e29 * 9.9e29` overflows; with a 10 m range the margin at 1e30 m
/// is about `-1e30`, `x = -inf`.
#[test]
fn csi_saturates_where_k_times_margin_overflows() {
    let far = model(RadioParams {
        csi_k: 9.9e29,
        mode: LinkMode::Distance { range_m: 9.9e29 },
        ..PAPER
    });
    assert_eq!(far.csi(10.0), 1.0);
    assert!(far.usable(10.0));
    let near = model(RadioParams {
        csi_k: 9.9e29,
        mode: LinkMode::Distance { range_m: 10.0 },
        ..PAPER
    });
    assert_eq!(near.csi(1.0e30), -1.0);
    assert!(!near.usable(1.0e30));
    assert_eq!(csi_of_margin(f32::MAX, 2.0), 1.0);
    assert_eq!(csi_of_margin(f32::MAX, -2.0), -1.0);
    // Below overflow, the formula: the margin at 10 m is (10 + 1e-6) - 10, about 1e-6 in f32,
    // so x is about 1e24 and x / (1 + x) rounds to 1.
    assert_eq!(near.csi(10.0), 1.0);
}

#[test]
fn normal_quantile_against_table() {
    // Standard normal quantiles, e.g. NIST/SEMATECH e-Handbook of Statistical Methods,
    // section 1.3.6.7.1 (critical values), and Abramowitz & Stegun Table 26.5:
    let table: [(f32, f64); 13] = [
        (0.5, 0.0),
        (0.6, 0.2533471),
        (0.75, 0.6744898),
        (0.9, 1.2815516),
        (0.95, 1.6448536),
        (0.975, 1.9599640),
        (0.99, 2.3263479),
        (0.995, 2.5758293),
        (0.999, 3.0902323),
        // (Near 1, f32 cannot hold p finely enough: f32(0.9999) = 0.99989998, off by
        // 1.7e-8, which moves z by 4e-5 to 3.718975; the lower tail is fine in f32.)
        (1.0e-4, -3.7190165),
        (0.1, -1.2815516),
        (0.025, -1.9599640),
        (1.0e-6, -4.7534243),
    ];
    for (p, z) in table {
        close(normal_quantile(p), z, 2e-6, "normal quantile");
    }
    // The 4-decimal values of the brief.
    assert!((normal_quantile(0.9) - 1.2816).abs() < 5e-5);
    assert!((normal_quantile(0.975) - 1.95996).abs() < 5e-6);
}

fn radio_err(p: RadioParams) -> Error {
    LinkModel::new(&p).unwrap_err()
}

#[track_caller]
fn assert_param(e: Error, want: Param) {
    match e {
        Error::OutOfRange { what, .. } => assert_eq!(what, want, "{e:?}"),
        other => panic!("expected OutOfRange({want:?}), got {other:?}"),
    }
}

#[test]
fn invalid_radio_values_name_their_parameter() {
    let cases: [(RadioParams, Param); 20] = [
        (
            RadioParams {
                tx_power_dbm: f32::NAN,
                ..PAPER
            },
            Param::TxPower,
        ),
        (
            RadioParams {
                tx_power_dbm: f32::INFINITY,
                ..PAPER
            },
            Param::TxPower,
        ),
        (
            RadioParams {
                tx_gain_dbi: f32::NAN,
                ..PAPER
            },
            Param::TxGain,
        ),
        (
            RadioParams {
                rx_gain_dbi: f32::NEG_INFINITY,
                ..PAPER
            },
            Param::RxGain,
        ),
        (
            RadioParams {
                frequency_hz: 0.0,
                ..PAPER
            },
            Param::Frequency,
        ),
        (
            RadioParams {
                frequency_hz: -2.4e9,
                ..PAPER
            },
            Param::Frequency,
        ),
        (
            RadioParams {
                frequency_hz: f32::NAN,
                ..PAPER
            },
            Param::Frequency,
        ),
        (
            RadioParams {
                sensitivity_dbm: f32::NAN,
                ..PAPER
            },
            Param::Sensitivity,
        ),
        (
            RadioParams {
                path_loss_exponent: -1.0,
                ..PAPER
            },
            Param::PathLossExponent,
        ),
        (
            RadioParams {
                path_loss_exponent: 0.0,
                ..PAPER
            },
            Param::PathLossExponent,
        ),
        (
            RadioParams {
                reference_distance_m: 0.0,
                ..PAPER
            },
            Param::ReferenceDistance,
        ),
        (
            RadioParams {
                system_loss_db: -1.0,
                ..PAPER
            },
            Param::SystemLoss,
        ),
        (
            RadioParams {
                fade_margin_db: f32::NAN,
                ..PAPER
            },
            Param::FadeMargin,
        ),
        (
            RadioParams {
                shadowing_sigma_db: -0.5,
                ..PAPER
            },
            Param::ShadowingSigma,
        ),
        (
            RadioParams {
                link_probability: 0.4,
                ..PAPER
            },
            Param::LinkProbability,
        ),
        (
            RadioParams {
                link_probability: 1.0,
                ..PAPER
            },
            Param::LinkProbability,
        ),
        (
            RadioParams {
                link_probability: f32::NAN,
                ..PAPER
            },
            Param::LinkProbability,
        ),
        (
            RadioParams {
                speed_of_light: 0.0,
                ..PAPER
            },
            Param::SpeedOfLight,
        ),
        (
            RadioParams {
                csi_k: 0.0,
                ..PAPER
            },
            Param::CsiK,
        ),
        (
            RadioParams {
                mode: LinkMode::Distance { range_m: -1.0 },
                ..PAPER
            },
            Param::Range,
        ),
    ];
    for (p, want) in cases {
        assert_param(radio_err(p), want);
        // The builder reports the same error.
        let mut b = MissionBuilder::new(3, 3, 10.0);
        b.uav().unwrap();
        b.radio = p;
        assert_param(build(&b).err().unwrap(), want);
    }
    assert_param(
        radio_err(RadioParams {
            csi_eps: f32::NAN,
            ..PAPER
        }),
        Param::CsiEps,
    );
    assert_param(
        radio_err(RadioParams {
            reference_loss_db: f32::INFINITY,
            ..PAPER
        }),
        Param::ReferenceLoss,
    );
    // Boundary values that are allowed: p = 0.5, sigma = 0, zero losses.
    assert!(LinkModel::new(&RadioParams {
        link_probability: 0.5,
        ..PAPER
    })
    .is_ok());
}

#[test]
fn a_free_space_loss_out_of_a_measured_ones_range_is_rejected() {
    // lambda = 1e11 / 1e-30 overflows f32: PL(d0) = 20 log10(0) = -inf, and
    // the power at d0 would be +inf (a margin inf - inf, a NaN CSI).
    let overflow = RadioParams {
        reference_distance_m: 1e-40,
        frequency_hz: 1e-30,
        speed_of_light: 1e11,
        ..PAPER
    };
    // Finite but far below -100 dB: 20 log10(4 pi 1e-9 m / 0.125 m) = -139.96 dB.
    let tiny_d0 = RadioParams {
        reference_distance_m: 1e-9,
        ..PAPER
    };
    for p in [overflow, tiny_d0] {
        assert_param(radio_err(p), Param::FreeSpaceLoss);
        let mut b = MissionBuilder::new(3, 3, 10.0);
        b.uav().unwrap();
        b.radio = p;
        assert_param(build(&b).err().unwrap(), Param::FreeSpaceLoss);
    }
    match radio_err(tiny_d0) {
        Error::OutOfRange {
            value, min, max, ..
        } => {
            assert!((value - -139.96).abs() < 0.01, "{value}");
            assert_eq!((min, max), (-100.0, 400.0));
        }
        e => panic!("{e:?}"),
    }
    // At 1e-6 m the loss is 20 log10(4 pi 1e-6 / 0.125) = -79.96 dB: in range.
    assert!(LinkModel::new(&RadioParams {
        reference_distance_m: 1e-6,
        ..PAPER
    })
    .is_ok());
}

#[test]
fn a_tiny_reference_distance_keeps_a_finite_margin() {
    // A measured loss of 0 dB at d0 = 1e-40 m, n = 0.01: at 1 m, d / d0 = 1e40
    // overflows f32, but the loss is 10 * 0.01 * 40 = 4 dB, so
    // ERP = 20 - 0 - 4 = 16 dBm and the margin is 16 - (-73 - 1e-6) = 89 dB.
    let m = LinkModel::new(&RadioParams {
        reference_distance_m: 1e-40,
        reference_loss_db: 0.0,
        path_loss_exponent: 0.01,
        ..PAPER
    })
    .unwrap();
    assert!((m.margin(1.0) - 89.0).abs() < 1e-3, "{}", m.margin(1.0));
    // csi = 0.4 * 89 / (1 + 0.4 * 89) = 35.6 / 36.6.
    assert!((m.csi(1.0) - 35.6 / 36.6).abs() < 1e-5);
    assert!(m.usable(1.0));
    // Beyond every finite distance the link is gone, not NaN.
    assert_eq!(m.csi(f32::INFINITY), -1.0);
}
