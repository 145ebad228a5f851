//! Range errors state the real range: each end open or closed as the check
//! is, one-sided when there is no limit, counts as integers, and the name of
//! the one parameter that is wrong.
//!
//! For every parameter whose error used to misstate its range, the test
//! reads the range from the error and probes it: `min` is accepted exactly
//! when the error says it is allowed, the same for `max`, and a value
//! between them is accepted. The expected texts are written from the
//! documented ranges (SPEC and the doc comments), not from the program.

mod common;

use common::build;
use nartplan_core::detection::Sensor;
use nartplan_core::plan::{PlannerConfig, Schedule};
use nartplan_core::vom::Vom;
use nartplan_core::{
    Bounds, Error, LinkModel, MissionBuilder, Param, PocSource, RadioParams, MAX_CHAINS,
};

/// The range `(min, max, bounds)` of an `OutOfRange` error about `what`.
#[track_caller]
fn range_of(e: Error, what: Param) -> (f32, f32, Bounds) {
    match e {
        Error::OutOfRange {
            what: w,
            value,
            min,
            max,
            bounds,
        } => {
            assert_eq!(w, what, "{e}");
            assert!(
                !bounds.contains(value, min, max),
                "{e}: the value is in the range stated"
            );
            (min, max, bounds)
        }
        other => panic!("expected OutOfRange({what:?}), got {other:?}"),
    }
}

/// Probes the range an error states against the check that made it:
/// `accepts(min)` iff the min is allowed, the same for a finite max, and the
/// middle of a finite range is accepted.
#[track_caller]
fn probe(name: &str, range: (f32, f32, Bounds), accepts: impl Fn(f32) -> bool) {
    let (min, max, bounds) = range;
    assert_eq!(
        accepts(min),
        bounds.min_allowed(),
        "{name} = {min} (the min)"
    );
    if max.is_finite() {
        assert_eq!(
            accepts(max),
            bounds.max_allowed(),
            "{name} = {max} (the max)"
        );
        assert!(
            accepts(0.5 * (min + max)),
            "{name}: the middle of the range"
        );
    } else {
        assert!(accepts(min + 1.0), "{name} = {} (above the min)", min + 1.0);
    }
}

#[test]
fn pod_is_in_0_1_open_at_0() {
    // SPEC: a probability of detection in (0, 1].
    for (pod, text) in [
        (-1.0, "sensor.pod = -1 is out of range: must be in (0, 1]"),
        (0.0, "sensor.pod = 0 is out of range: must be in (0, 1]"),
        (1.5, "sensor.pod = 1.5 is out of range: must be in (0, 1]"),
    ] {
        let e = Sensor::new(pod).err().unwrap();
        assert_eq!(e.to_string(), text);
        let range = range_of(e, Param::Pod);
        assert_eq!(range, (0.0, 1.0, Bounds::OpenMin));
        probe("pod", range, |p| Sensor::new(p).is_ok());
    }
    // Through the builder.
    let mut b = MissionBuilder::new(3, 3, 10.0);
    b.uav().unwrap();
    b.pod = 0.0;
    assert_eq!(
        build(&b).err().unwrap().to_string(),
        "sensor.pod = 0 is out of range: must be in (0, 1]"
    );
}

#[test]
fn link_probability_is_in_half_1_open_at_1() {
    // The required link probability: at least 0.5 (a non-negative quantile),
    // below 1 (the quantile of 1 is infinite).
    let model = |p: f32| {
        LinkModel::new(&RadioParams {
            link_probability: p,
            ..RadioParams::PAPER_80211G
        })
    };
    for (p, text) in [
        (
            0.4,
            "radio.link_probability = 0.4 is out of range: must be in [0.5, 1)",
        ),
        (
            1.0,
            "radio.link_probability = 1 is out of range: must be in [0.5, 1)",
        ),
        (
            f32::NAN,
            "radio.link_probability = NaN is out of range: must be in [0.5, 1)",
        ),
    ] {
        let e = model(p).err().unwrap();
        assert_eq!(e.to_string(), text);
        let range = range_of(e, Param::LinkProbability);
        assert_eq!(range, (0.5, 1.0, Bounds::OpenMax));
        probe("link_probability", range, |p| model(p).is_ok());
    }
}

fn schedule(t_init: f32, t_end: f32, alpha: f32, per_level: u32) -> Schedule {
    Schedule {
        t_init,
        t_end,
        alpha,
        per_level,
    }
}

#[test]
fn schedule_errors_name_the_field_and_its_range() {
    let p = Schedule::PAPER;
    let err = |s: Schedule| s.validate().err().unwrap();
    let ok = |s: Schedule| s.validate().is_ok();

    // t_init: finite and > 0.
    for t in [0.0, -1.0, f32::INFINITY, f32::NAN] {
        let e = err(schedule(t, p.t_end, p.alpha, p.per_level));
        let v = nartplan_core::error::Num(t);
        assert_eq!(
            e.to_string(),
            format!("schedule t_init = {v} is out of range: must be finite and greater than 0")
        );
        let range = range_of(e, Param::InitialTemperature);
        assert_eq!(range, (0.0, f32::INFINITY, Bounds::Open));
        // t_end = t_init keeps the probe about t_init alone.
        probe("t_init", range, |t| {
            ok(schedule(t, t, p.alpha, p.per_level))
        });
    }

    // t_end: in (0, t_init]; the paper's t_init 1.83e-3 prints as 0.00183.
    for (t, text) in [
        (
            0.0,
            "schedule t_end = 0 is out of range: must be in (0, 0.00183]",
        ),
        (
            -1.0,
            "schedule t_end = -1 is out of range: must be in (0, 0.00183]",
        ),
        (
            0.002,
            "schedule t_end = 0.002 is out of range: must be in (0, 0.00183]",
        ),
    ] {
        let e = err(schedule(p.t_init, t, p.alpha, p.per_level));
        assert_eq!(e.to_string(), text);
        let range = range_of(e, Param::FinalTemperature);
        assert_eq!(range, (0.0, p.t_init, Bounds::OpenMin));
        probe("t_end", range, |t| {
            ok(schedule(p.t_init, t, p.alpha, p.per_level))
        });
    }

    // alpha: in (0, 1).
    for a in [0.0, 1.0, 1.5] {
        let e = err(schedule(p.t_init, p.t_end, a, p.per_level));
        let v = nartplan_core::error::Num(a);
        assert_eq!(
            e.to_string(),
            format!("schedule alpha = {v} is out of range: must be in (0, 1)")
        );
        let range = range_of(e, Param::Cooling);
        assert_eq!(range, (0.0, 1.0, Bounds::Open));
        // A high t_end keeps alpha's probe short of the level cap.
        probe("alpha", range, |a| {
            ok(schedule(p.t_init, p.t_init / 2.0, a, 1))
        });
    }

    // per_level: a count, at least 1, no upper limit (it is a u32).
    let e = err(schedule(p.t_init, p.t_end, p.alpha, 0));
    assert_eq!(
        e.to_string(),
        "schedule per_level (candidates per level) = 0 is out of range: must be at least 1"
    );
    let range = range_of(e, Param::CandidatesPerLevel);
    assert_eq!(range, (1.0, f32::INFINITY, Bounds::Closed));
    assert!(ok(schedule(p.t_init, p.t_end, p.alpha, 1)));
    assert!(ok(schedule(p.t_init, p.t_end, p.alpha, u32::MAX)));
}

#[test]
fn chains_and_meetings_are_counts() {
    let e = PlannerConfig {
        chains: 0,
        ..PlannerConfig::default()
    }
    .validate()
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "chains = 0 is out of range: must be in [1, 4096]"
    );
    let range = range_of(e, Param::Chains);
    assert_eq!(range, (1.0, MAX_CHAINS as f32, Bounds::Closed));
    probe("chains", range, |n| {
        PlannerConfig {
            chains: n as u32,
            ..PlannerConfig::default()
        }
        .validate()
        .is_ok()
    });

    let e = Vom::new(0, 1.0).err().unwrap();
    assert_eq!(
        e.to_string(),
        "cooperation.n_meetings = 0 is out of range: must be at least 1"
    );
    let range = range_of(e, Param::Meetings);
    assert_eq!(range, (1.0, f32::INFINITY, Bounds::Closed));
    assert!(Vom::new(1, 1.0).is_ok());
    assert!(Vom::new(u32::MAX, 1.0).is_ok());
}

#[test]
fn a_poc_total_is_in_0_1_open_at_0() {
    // A generated map's total is in (0, 1]; 0 is a map with no mass.
    let with_total = |t: f32| {
        let mut b = MissionBuilder::new(3, 3, 10.0);
        b.uav().unwrap();
        b.poc = PocSource::Uniform { total: t };
        build(&b).map(|_| ())
    };
    let e = with_total(-1.0).unwrap_err();
    assert_eq!(
        e.to_string(),
        "poc.total = -1 is out of range: must be in (0, 1]"
    );
    let range = range_of(e, Param::PocTotal);
    assert_eq!(range, (0.0, 1.0, Bounds::OpenMin));
    probe("poc.total", range, |t| with_total(t).is_ok());
    assert_eq!(with_total(0.0), Err(Error::PocNoMass));
    assert_eq!(
        with_total(1.5).unwrap_err().to_string(),
        "poc.total = 1.5 is out of range: must be in (0, 1]"
    );
}
