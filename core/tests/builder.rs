//! Validation of missions and plans: every bad input gives its exact error.

mod common;
use common::*;
use nartplan_core::{
    AgentKind, AgentSpec, Bounds, Error, Item, MissionBuilder, Param, Plan, PocSource, UseCase,
    MAX_AGENTS, MAX_AOI_VERTICES, MAX_CELLS, MAX_MEETINGS, MAX_STEPS,
};

fn with_uav(w: u16, h: u16) -> MissionBuilder<'static> {
    let mut b = MissionBuilder::new(w, h, 10.0);
    b.uav().unwrap();
    b
}

#[track_caller]
fn param_of(e: Error) -> Param {
    match e {
        Error::OutOfRange { what, .. } => what,
        other => panic!("expected OutOfRange, got {other:?}"),
    }
}

#[test]
fn poc_values() {
    let mut vals = [0.01f32; 9];
    vals[1] = f32::NAN;
    let mut b = with_uav(3, 3);
    b.poc = PocSource::Table {
        values: &vals,
        total: None,
    };
    assert!(matches!(
        build(&b),
        Err(Error::InvalidPoc { x: 1, y: 0, value }) if value.is_nan()
    ));
    let mut vals = [0.01f32; 9];
    vals[5] = f32::INFINITY;
    b.poc = PocSource::Table {
        values: &vals,
        total: None,
    };
    assert!(matches!(
        build(&b),
        Err(Error::InvalidPoc { x: 2, y: 1, value }) if value == f32::INFINITY
    ));
    let mut vals = [0.01f32; 9];
    vals[7] = -0.1;
    b.poc = PocSource::Table {
        values: &vals,
        total: None,
    };
    assert_eq!(
        build(&b).err(),
        Some(Error::InvalidPoc {
            x: 1,
            y: 2,
            value: -0.1
        })
    );
    // Sum 9 * 0.2 = 1.8 > 1.
    let vals = [0.2f32; 9];
    b.poc = PocSource::Table {
        values: &vals,
        total: None,
    };
    assert!(matches!(
        build(&b),
        Err(Error::PocTotalAboveOne { total }) if (total - 1.8).abs() < 1e-5
    ));
    // The same table rescaled to 0.648 is fine: 0.072 per cell.
    b.poc = PocSource::Table {
        values: &vals,
        total: Some(0.648),
    };
    let m = build(&b).unwrap();
    close(m.poc(4), 0.072, 1e-6, "rescaled POC");
    close(m.poc_total(), 0.648, 1e-6, "total");
    // Total 1 exactly is allowed (the target is surely in the area).
    let vals = [0.125f32; 8];
    let mut b2 = with_uav(4, 2);
    b2.poc = PocSource::Table {
        values: &vals,
        total: None,
    };
    assert!(build(&b2).is_ok());
    // A uniform total above 1, or NaN.
    for t in [1.5f32, -0.1, f32::NAN] {
        b.poc = PocSource::Uniform { total: t };
        assert_eq!(param_of(build(&b).err().unwrap()), Param::PocTotal, "{t}");
    }
    // Wrong number of values.
    b.poc = PocSource::Table {
        values: &[0.1; 4],
        total: None,
    };
    assert_eq!(
        build(&b).err(),
        Some(Error::CellCountMismatch {
            expected: 9,
            got: 4
        })
    );
}

#[test]
fn grid_errors() {
    assert_eq!(build(&with_uav(0, 3)).err(), Some(Error::EmptyGrid));
    assert_eq!(build(&with_uav(3, 0)).err(), Some(Error::EmptyGrid));
    // The largest square grid: 64 x 64 = 4096 cells (16 x 16 = 256 with the
    // feature `small`); one more column is too many: 65 x 64 = 4160 (17 x 16 = 272).
    let side = if cfg!(feature = "small") { 16 } else { 64 };
    assert_eq!(side * side, MAX_CELLS as u16);
    assert_eq!(
        build(&with_uav(side + 1, side)).err(),
        Some(Error::CapacityExceeded {
            what: Item::Cells,
            limit: MAX_CELLS,
            requested: if cfg!(feature = "small") { 272 } else { 4160 }
        })
    );
    assert!(build(&with_uav(side, side)).is_ok());
    let none = [false; 4];
    let mut b = with_uav(2, 2);
    b.valid = Some(&none);
    assert_eq!(build(&b).err(), Some(Error::NoValidCells));
    let short = [true; 3];
    b.valid = Some(&short);
    assert_eq!(
        build(&b).err(),
        Some(Error::CellCountMismatch {
            expected: 4,
            got: 3
        })
    );
    for c in [0.0f32, -1.0, f32::NAN, f32::INFINITY] {
        let mut b = with_uav(3, 3);
        b.cell_m = c;
        assert_eq!(param_of(build(&b).err().unwrap()), Param::CellSize, "{c}");
    }
    let mut b = with_uav(3, 3);
    b.altitude_step_m = f32::NAN;
    assert_eq!(param_of(build(&b).err().unwrap()), Param::AltitudeStep);
}

#[test]
fn capacities() {
    let mut b = MissionBuilder::new(3, 3, 10.0);
    for _ in 0..MAX_AGENTS {
        b.uav().unwrap();
    }
    assert_eq!(
        b.uav().err(),
        Some(Error::CapacityExceeded {
            what: Item::Agents,
            limit: MAX_AGENTS,
            requested: if cfg!(feature = "small") { 5 } else { 17 }
        })
    );
    assert_eq!(
        b.static_entity(0, 0).err(),
        Some(Error::CapacityExceeded {
            what: Item::Agents,
            limit: MAX_AGENTS,
            requested: if cfg!(feature = "small") { 5 } else { 17 }
        })
    );
    assert!(build(&b).is_ok(), "MAX_AGENTS agents fit");

    let mut b = with_uav(3, 3);
    b.mobile_entity().unwrap().mobile_entity().unwrap();
    assert_eq!(
        build(&b).err(),
        Some(Error::CapacityExceeded {
            what: Item::MobileEntities,
            limit: 1,
            requested: 2
        })
    );

    let mut b = with_uav(3, 3);
    for _ in 0..MAX_AOI_VERTICES {
        b.aoi_vertex(0, 0).unwrap();
    }
    assert_eq!(
        b.aoi_vertex(1, 1).err(),
        Some(Error::CapacityExceeded {
            what: Item::AoiVertices,
            limit: MAX_AOI_VERTICES,
            requested: 17
        })
    );
    // A list of 100 vertices: the error counts the 100 given, and none is added.
    let mut b = with_uav(3, 3);
    let hundred: Vec<(i32, i32)> = (0..100).map(|k| (k % 3, k / 3 % 3)).collect();
    let e = b.aoi_vertices(&hundred).err().unwrap();
    assert_eq!(
        e,
        Error::CapacityExceeded {
            what: Item::AoiVertices,
            limit: MAX_AOI_VERTICES,
            requested: 100
        }
    );
    assert_eq!(
        e.to_string(),
        "capacity exceeded: 100 AoI vertices requested, at most 16 supported"
    );
    assert!(b.aoi.is_empty());
    // Held vertices count too: 10 held and 10 more given are 20.
    b.aoi_vertices(&hundred[..10]).unwrap();
    assert_eq!(
        b.aoi_vertices(&hundred[10..20]).err(),
        Some(Error::CapacityExceeded {
            what: Item::AoiVertices,
            limit: MAX_AOI_VERTICES,
            requested: 20
        })
    );
    assert_eq!(&b.aoi[..], &hundred[..10]);
    b.aoi_vertices(&hundred[10..16]).unwrap();
    assert_eq!(&b.aoi[..], &hundred[..16]);

    let mut b = with_uav(3, 3);
    b.cooperation = UseCase::BaselineC.cooperation();
    b.cooperation.n_meetings = MAX_MEETINGS as u32 + 1;
    assert_eq!(
        build(&b).err(),
        Some(Error::CapacityExceeded {
            what: Item::Meetings,
            limit: MAX_MEETINGS,
            requested: 65
        })
    );

    let long: Vec<u16> = vec![0; MAX_STEPS + 1];
    assert_eq!(
        Plan::from_slices(&[&long]).err(),
        Some(Error::CapacityExceeded {
            what: Item::PathSteps,
            limit: MAX_STEPS,
            requested: MAX_STEPS + 1
        })
    );
    let one: &[u16] = &[0];
    assert_eq!(
        Plan::from_slices(&[one; MAX_AGENTS + 1]).err(),
        Some(Error::CapacityExceeded {
            what: Item::PlanPaths,
            limit: MAX_AGENTS,
            requested: if cfg!(feature = "small") { 5 } else { 17 }
        })
    );
}

#[test]
fn agent_errors() {
    let mut b = MissionBuilder::new(3, 3, 10.0);
    b.uav_at(3, 0).unwrap();
    assert_eq!(
        build(&b).err(),
        Some(Error::CellOffGrid {
            x: 3,
            y: 0,
            width: 3,
            height: 3
        })
    );
    let mut b = MissionBuilder::new(3, 3, 10.0);
    b.uav_at(-1, 2).unwrap();
    assert_eq!(
        build(&b).err(),
        Some(Error::CellOffGrid {
            x: -1,
            y: 2,
            width: 3,
            height: 3
        })
    );
    let mut valid = [true; 9];
    valid[4] = false;
    let mut b = MissionBuilder::new(3, 3, 10.0);
    b.valid = Some(&valid);
    b.uav_at(1, 1).unwrap();
    assert_eq!(build(&b).err(), Some(Error::CellNotValid { x: 1, y: 1 }));
    let mut b = with_uav(3, 3);
    b.valid = Some(&valid);
    b.static_entity(1, 1).unwrap();
    assert_eq!(build(&b).err(), Some(Error::CellNotValid { x: 1, y: 1 }));
    // No UAV.
    let mut b = MissionBuilder::new(3, 3, 10.0);
    assert_eq!(build(&b).err(), Some(Error::NoUav));
    b.static_entity(0, 0).unwrap();
    assert_eq!(build(&b).err(), Some(Error::NoUav));
    // A static entity without its cell.
    let mut b = with_uav(3, 3);
    b.agents
        .push(AgentSpec {
            kind: AgentKind::StaticEntity,
            cell: None,
        })
        .unwrap();
    assert_eq!(build(&b).err(), Some(Error::MissingEntityCell { agent: 1 }));
    // The same rule on a spec alone (the C API's add_agent uses it).
    let spec = |kind, cell| AgentSpec { kind, cell };
    assert_eq!(
        spec(AgentKind::StaticEntity, None).check(2),
        Err(Error::MissingEntityCell { agent: 2 })
    );
    assert_eq!(spec(AgentKind::StaticEntity, Some((1, 1))).check(2), Ok(()));
    assert_eq!(spec(AgentKind::Uav, None).check(0), Ok(()));
    assert_eq!(spec(AgentKind::MobileEntity, None).check(3), Ok(()));
}

#[test]
fn sensor_and_cooperation_values() {
    for pod in [0.0f32, -0.1, 1.5, f32::NAN, f32::INFINITY] {
        let mut b = with_uav(3, 3);
        b.pod = pod;
        assert_eq!(param_of(build(&b).err().unwrap()), Param::Pod, "pod {pod}");
    }
    let mut b = with_uav(3, 3);
    b.pod = 1.0;
    assert!(build(&b).is_ok(), "pod = 1 is allowed");
    let mut b = with_uav(3, 3);
    b.cooperation.n_meetings = 0;
    assert_eq!(param_of(build(&b).err().unwrap()), Param::Meetings);
    let mut b = with_uav(3, 3);
    b.cooperation.t_sys = 0.0;
    assert_eq!(param_of(build(&b).err().unwrap()), Param::UpdatePeriod);
    let mut b = with_uav(3, 3);
    b.cooperation.w1 = f32::NAN;
    assert_eq!(param_of(build(&b).err().unwrap()), Param::W1);
    let mut b = with_uav(3, 3);
    b.cooperation.w2 = f32::INFINITY;
    assert_eq!(param_of(build(&b).err().unwrap()), Param::W2);
    let mut b = with_uav(3, 3);
    b.cooperation.discount = -0.01;
    assert_eq!(param_of(build(&b).err().unwrap()), Param::Discount);
}

#[test]
fn plan_errors() {
    let mut valid = [true; 9];
    valid[4] = false;
    let mut b = MissionBuilder::new(3, 3, 10.0);
    b.valid = Some(&valid);
    b.uav().unwrap().uav_at(2, 2).unwrap();
    let m = build(&b).unwrap();
    let ok: &[u16] = &[8, 7, 6];
    assert!(m.validate_plan(&plan(&[&[0, 1, 2], ok])).is_ok());
    assert_eq!(
        m.validate_plan(&plan(&[&[0, 1]])).err(),
        Some(Error::PlanAgentMismatch {
            expected: 2,
            got: 1
        })
    );
    assert_eq!(
        m.validate_plan(&plan(&[&[], ok])).err(),
        Some(Error::EmptyPath { uav: 0 })
    );
    // Through the invalid centre.
    assert_eq!(
        m.validate_plan(&plan(&[&[0, 4, 8], ok])).err(),
        Some(Error::PathCellNotValid { uav: 0, step: 1 })
    );
    // A cell index off the grid.
    assert_eq!(
        m.validate_plan(&plan(&[&[0, 1, 999], ok])).err(),
        Some(Error::PathCellNotValid { uav: 0, step: 2 })
    );
    // (2,0) -> (0,1) is not a move, though the indices are consecutive.
    assert_eq!(
        m.validate_plan(&plan(&[&[1, 2, 3], ok])).err(),
        Some(Error::NotAdjacent { uav: 0, step: 2 })
    );
    // Staying in the same cell is not a move.
    assert_eq!(
        m.validate_plan(&plan(&[&[0, 1, 2], &[8, 8]])).err(),
        Some(Error::NotAdjacent { uav: 1, step: 1 })
    );
    // UAV1 is fixed at (2, 2) = 8.
    assert_eq!(
        m.validate_plan(&plan(&[&[0, 1, 2], &[7, 8]])).err(),
        Some(Error::WrongStart { uav: 1 })
    );
    // Over budget: 10 m cells cost 1.164 per move; a budget of 2 allows one move.
    let mut b = with_uav(3, 3);
    b.energy.budget = 2.0;
    let m = build(&b).unwrap();
    assert!(m.validate_plan(&plan(&[&[0, 1]])).is_ok());
    match m.validate_plan(&plan(&[&[0, 1, 2]])) {
        Err(Error::OverBudget {
            uav: 0,
            used,
            budget,
        }) => {
            close(used, 2.328, 1e-6, "used");
            assert_eq!(budget, 2.0);
        }
        other => panic!("expected OverBudget, got {other:?}"),
    }
    // metrics() validates too.
    let mut k = knowledge();
    assert_eq!(
        nartplan_core::metrics(&m, &plan(&[&[0, 2]]), &mut k, &mut |_| {}).err(),
        Some(Error::NotAdjacent { uav: 0, step: 1 })
    );
}

#[test]
fn poc_maps_without_mass_or_with_overflowing_sums() {
    let mut b = with_uav(3, 3);
    // All zero, with or without a total.
    let zeros = [0.0f32; 9];
    for total in [None, Some(0.648)] {
        b.poc = PocSource::Table {
            values: &zeros,
            total,
        };
        let e = build(&b).err().unwrap();
        assert_eq!(e, Error::PocNoMass, "{total:?}");
        assert!(e.to_string().contains("no mass"), "{e}");
    }
    // A total of 0 is no mass either, for every source.
    b.poc = PocSource::Uniform { total: 0.0 };
    assert_eq!(build(&b).err(), Some(Error::PocNoMass));
    b.poc = PocSource::Table {
        values: &common::POC9,
        total: Some(0.0),
    };
    assert_eq!(build(&b).err(), Some(Error::PocNoMass));
    // A positive total so small that each of the 9 cells' share rounds to 0
    // in f32 (1e-45 / 9 is below the least subnormal, 1.4e-45): no mass.
    for poc in [
        PocSource::Uniform { total: 1e-45 },
        PocSource::Table {
            values: &common::POC9,
            total: Some(1e-45),
        },
    ] {
        b.poc = poc;
        assert_eq!(build(&b).err(), Some(Error::PocNoMass));
    }
    // FLT_MAX values: the sum overflows f32; rescaled it must not turn to zeros.
    let huge = [f32::MAX; 9];
    b.poc = PocSource::Table {
        values: &huge,
        total: Some(0.5),
    };
    let e = build(&b).err().unwrap();
    assert!(
        matches!(e, Error::OutOfRange { what: Param::PocValues, value, max, .. }
            if value == f32::INFINITY && max == f32::MAX),
        "{e:?}"
    );
    assert_eq!(
        e.to_string(),
        "poc.values (their sum over the valid cells) = inf is out of range: must be in [1.46937e-39, 3.40282e38]"
    );
    // Without a total the overflowing sum is above 1.
    b.poc = PocSource::Table {
        values: &huge,
        total: None,
    };
    assert!(matches!(
        build(&b).err(),
        Some(Error::PocTotalAboveOne { total }) if total == f32::INFINITY
    ));
    // Tiny values: 0.648 / (9 * 1e-45) overflows; the error names the
    // values and the smallest sum that rescales, 0.648 / f32::MAX = 1.9043e-39.
    let tiny = [1e-45f32; 9];
    b.poc = PocSource::Table {
        values: &tiny,
        total: Some(0.648),
    };
    let e = build(&b).err().unwrap();
    match e {
        Error::OutOfRange {
            what: Param::PocValues,
            value,
            min,
            ..
        } => {
            // 9 subnormal steps of 2^-149.
            assert_eq!(value, f32::from_bits(9));
            close(min, 0.648 / 3.402_823_5e38, 1e-6, "min");
        }
        other => panic!("{other:?}"),
    }
    assert!(e.to_string().starts_with("poc.values"), "{e}");
    // Small but rescalable values are fine: 1e-30 each, rescaled to 0.072.
    let small = [1e-30f32; 9];
    b.poc = PocSource::Table {
        values: &small,
        total: Some(0.648),
    };
    let m = build(&b).unwrap();
    close(m.poc(4), 0.072, 1e-6, "rescaled small values");
}

#[test]
fn gaussian_components_out_of_range_name_their_index() {
    use nartplan_core::poc::Gaussian;
    let good = Gaussian {
        x: 1.0,
        y: 1.0,
        sigma: 1.0,
        weight: 1.0,
    };
    let mixture = |components: &[Gaussian]| {
        let mut b = MissionBuilder::new(3, 3, 10.0);
        b.uav().unwrap();
        b.poc = PocSource::Mixture {
            components,
            total: 0.5,
        };
        build(&b)
    };
    for sigma in [1e-45f32, 0.0, 9.9e-4, 1.01e4, f32::NAN] {
        let comps = [good, Gaussian { sigma, ..good }];
        let e = mixture(&comps).err().unwrap();
        assert!(
            matches!(e, Error::OutOfRange { what: Param::GaussianSigma(1), min, max, bounds: Bounds::Closed, .. }
                if min == 1e-3 && max == 1e4),
            "{sigma}: {e:?}"
        );
        assert!(
            e.to_string().starts_with("poc.components[1].sigma = ")
                && e.to_string().ends_with("must be in [0.001, 10000]"),
            "{e}"
        );
    }
    // The limits themselves are allowed.
    for sigma in [1e-3f32, 1e4] {
        let comps = [Gaussian { sigma, ..good }];
        let m = mixture(&comps).unwrap();
        close(m.poc_total(), 0.5, 1e-5, "total");
    }
    // Component 1 sits 1000 cells off a 3 x 3 grid with sigma 1: its density
    // there is exp(-1000^2 / 2) = 0 in f32.
    let comps = [
        good,
        Gaussian {
            x: 1000.0,
            y: -3.0,
            ..good
        },
    ];
    let e = mixture(&comps).err().unwrap();
    assert_eq!(
        e,
        Error::ComponentOffGrid {
            component: 1,
            x: 1000.0,
            y: -3.0,
            sigma: 1.0
        }
    );
    assert_eq!(
        e.to_string(),
        "poc.components[1] at (1000, -3) contributes nothing to the grid: too far from every valid cell for its sigma 1"
    );
    // Every weight 0: no mass.
    let comps = [Gaussian {
        weight: 0.0,
        ..good
    }];
    assert_eq!(mixture(&comps).err(), Some(Error::PocNoMass));
    // A weight's error names its component too.
    let comps = [
        good,
        good,
        Gaussian {
            weight: -1.0,
            ..good
        },
    ];
    assert_eq!(
        param_of(mixture(&comps).err().unwrap()),
        Param::GaussianWeight(2)
    );
}

#[test]
fn physically_absurd_sizes_are_out_of_range() {
    // cell_m in [0.01 m, 100 km]; the limits themselves are allowed.
    for c in [1e-45f32, 0.009, 100_001.0, 1e6] {
        let mut b = with_uav(3, 3);
        b.cell_m = c;
        let e = build(&b).err().unwrap();
        assert!(
            matches!(e, Error::OutOfRange { what: Param::CellSize, min, max, bounds: Bounds::Closed, .. }
                if min == 0.01 && max == 1e5),
            "{c}: {e:?}"
        );
        assert!(e.to_string().ends_with("must be in [0.01, 100000]"), "{e}");
    }
    for c in [0.01f32, 1e5] {
        let mut b = with_uav(3, 3);
        b.cell_m = c;
        assert!(build(&b).is_ok(), "{c}");
    }
    // dz in [0, 1000 m].
    for dz in [-1.0f32, 1000.5, 1e6, f32::INFINITY] {
        let mut b = with_uav(3, 3);
        b.altitude_step_m = dz;
        let e = build(&b).err().unwrap();
        assert!(
            matches!(e, Error::OutOfRange { what: Param::AltitudeStep, max, .. } if max == 1000.0),
            "{dz}: {e:?}"
        );
    }
    for dz in [0.0f32, 1000.0] {
        let mut b = with_uav(3, 3);
        b.altitude_step_m = dz;
        assert!(build(&b).is_ok(), "{dz}");
    }
}
