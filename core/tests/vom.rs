//! SPEC section 8: the Value of Movement. Expected values from the original
//! formula `VoM = (2 e^(delta/T) - 1) / (e^(tau/T) - 1) - 1` (delta <= tau),
//! `1` otherwise, `tau = lifetime / n_meetings`, evaluated by hand/python.

mod common;
use common::*;
use nartplan_core::vom::Vom;
use nartplan_core::{Error, MissionBuilder, Param};

#[test]
fn at_delta_zero() {
    // L = 8, n = 4: tau = 2. VoM(0) = 1/(e^2 - 1) - 1 = 0.156518 - 1 = -0.843482.
    let v = Vom::new(4, 1.0).unwrap();
    close(v.vom(8, 0), -0.8434823572503344, 1e-6, "VoM(0), tau 2");
    // L = 80, n = 4: tau = 20. VoM(0) = 1/(e^20 - 1) - 1 = -1 + 2.06e-9 = -1 in f32.
    close(v.vom(80, 0), -0.9999999979388464, 1e-6, "VoM(0), tau 20");
    assert!(v.vom(80, 0) >= -1.0);
}

#[test]
fn mid_values() {
    let v = Vom::new(4, 1.0).unwrap();
    // tau = 2, delta = 1: (2e - 1)/(e^2 - 1) - 1 = 4.43656/6.38906 - 1 = -0.305600.
    close(v.vom(8, 1), -0.3055995145103442, 1e-6, "VoM(1), tau 2");
    // L = 10: tau = 2.5 (real division), delta = 2: (2e^2 - 1)/(e^2.5 - 1) - 1 = 0.232114.
    close(v.vom(10, 2), 0.2321144322795181, 1e-6, "VoM(2), tau 2.5");
    // delta = 1: (2e - 1)/(e^2.5 - 1) - 1 = -0.603258.
    close(v.vom(10, 1), -0.603258121801034, 1e-6, "VoM(1), tau 2.5");
    // n = 1, L = 5: tau = 5, delta = 4: (2e^4 - 1)/(e^5 - 1) - 1 = -0.266034.
    let one = Vom::new(1, 1.0).unwrap();
    close(one.vom(5, 4), -0.2660336382113574, 1e-6, "VoM(4), tau 5");
}

#[test]
fn at_and_after_tau() {
    let v = Vom::new(4, 1.0).unwrap();
    // delta = tau = 2: e^2/(e^2 - 1) = 1.15652 > 1, clamped to 1.
    assert_eq!(v.vom(8, 2), 1.0);
    // delta > tau: 1.
    assert_eq!(v.vom(8, 3), 1.0);
    assert_eq!(v.vom(10, 3), 1.0); // 3 > 2.5
    assert_eq!(v.vom(8, 200), 1.0);
    // n = 1, L = 5, delta = tau = 5: 1/(1 - e^-5) = 1.00678, clamped to 1.
    assert_eq!(Vom::new(1, 1.0).unwrap().vom(5, 5), 1.0);
}

#[test]
fn update_period_other_than_one() {
    // T = 2, tau = 2: delta = 1: (2 e^0.5 - 1)/(e^1 - 1) - 1 = 0.337058.
    let v = Vom::new(4, 2.0).unwrap();
    close(v.vom(8, 1), 0.3370580444656175, 1e-6, "VoM(1), T 2");
    // delta = 0: 1/(e - 1) - 1 = -0.418023.
    close(v.vom(8, 0), -0.41802329313067355, 1e-6, "VoM(0), T 2");
    // T = 0.5, tau = 3 (L = 6, n = 2), delta = 3: e^6/(e^6 - 1) = 1.00248, clamped to 1.
    assert_eq!(Vom::new(2, 0.5).unwrap().vom(6, 3), 1.0);
}

#[test]
fn overflow_safe_for_long_tau() {
    // n = 1, L = MAX_STEPS (512, or 96 with the feature `small`): e^512 and
    // e^96 both overflow f32 (max 3.4e38) in the original form. delta = L - 1:
    // (2 e^(-1) - e^(-L)) / (1 - e^(-L)) - 1 = 2/e - 1 = -0.264241 (e^(-L) < 1e-41).
    let v = Vom::new(1, 1.0).unwrap();
    let l = nartplan_core::MAX_STEPS as u16;
    close(
        v.vom(l, l - 1),
        -0.26424111765711533,
        1e-6,
        "VoM(L - 1), tau = L",
    );
    assert_eq!(v.vom(l, 0), -1.0);
    for delta in 0..=300u16 {
        let x = v.vom(l, delta);
        assert!(
            x.is_finite() && (-1.0..=1.0).contains(&x),
            "VoM({delta}) = {x}"
        );
    }
}

#[test]
fn monotone_in_delta() {
    // The urgency rises with the time since the last exchange.
    let v = Vom::new(4, 1.0).unwrap();
    for life in [4u16, 8, 40, 85, 256] {
        let mut prev = -2.0f32;
        for delta in 0..=life {
            let x = v.vom(life, delta);
            assert!(x >= prev, "VoM not monotone at L {life}, delta {delta}");
            prev = x;
        }
    }
}

#[test]
fn n_meetings_zero_and_bad_period_rejected() {
    assert!(matches!(
        Vom::new(0, 1.0),
        Err(Error::OutOfRange {
            what: Param::Meetings,
            ..
        })
    ));
    for t in [0.0f32, -1.0, f32::NAN, f32::INFINITY] {
        assert!(
            matches!(
                Vom::new(4, t),
                Err(Error::OutOfRange {
                    what: Param::UpdatePeriod,
                    ..
                })
            ),
            "T_sys = {t}"
        );
    }
    // Through the builder.
    let mut b = MissionBuilder::new(3, 3, 10.0);
    b.uav().unwrap();
    b.cooperation.n_meetings = 0;
    assert!(matches!(
        build(&b),
        Err(Error::OutOfRange {
            what: Param::Meetings,
            ..
        })
    ));
}
