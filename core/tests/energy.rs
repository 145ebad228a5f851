//! SPEC section 4: move energy `0.1164 * distance_m + 0.0173 * turn_deg`, the
//! budget check and the nominal mission length. Values worked out by hand.

mod common;
use common::*;
use nartplan_core::energy::{nominal_moves, EnergyModel, MoveCosts};
use nartplan_core::grid::direction_of;
use nartplan_core::{Error, MissionBuilder};

/// 0.1164 * 200 = 23.28 units.
const STRAIGHT: f64 = 23.28;
/// 0.1164 * 200 * sqrt(2) = 32.922892 units.
const DIAGONAL: f64 = 32.922891732045656;

fn costs() -> MoveCosts {
    MoveCosts::new(&EnergyModel::PAPER, 200.0)
}

fn dir(dx: i32, dy: i32) -> u8 {
    direction_of(dx, dy).unwrap()
}

#[test]
fn first_moves_have_no_turn() {
    let c = costs();
    close(c.cost(None, dir(1, 0)), STRAIGHT, 1e-6, "straight");
    close(c.cost(None, dir(0, -1)), STRAIGHT, 1e-6, "straight south");
    close(c.cost(None, dir(1, 1)), DIAGONAL, 1e-6, "diagonal");
    close(c.cost(None, dir(-1, 1)), DIAGONAL, 1e-6, "diagonal NW");
    close(c.straight(), STRAIGHT, 1e-6, "straight()");
}

#[test]
fn turning_moves() {
    let c = costs();
    let east = Some(dir(1, 0));
    // Each 45 degrees of heading change costs 0.0173 * 45 = 0.7785 units.
    // East then north-east (45, diagonal): 32.922892 + 0.7785 = 33.701392.
    close(c.cost(east, dir(1, 1)), DIAGONAL + 0.7785, 1e-6, "45 deg");
    // East then south-east (45 the other way): the same.
    close(c.cost(east, dir(1, -1)), DIAGONAL + 0.7785, 1e-6, "-45 deg");
    // East then north (90, straight): 23.28 + 1.557 = 24.837.
    close(c.cost(east, dir(0, 1)), STRAIGHT + 1.557, 1e-6, "90 deg");
    close(c.cost(east, dir(0, -1)), STRAIGHT + 1.557, 1e-6, "-90 deg");
    // East then north-west (135, diagonal): 32.922892 + 2.3355 = 35.258392.
    close(c.cost(east, dir(-1, 1)), DIAGONAL + 2.3355, 1e-6, "135 deg");
    // East then west (180, straight): 23.28 + 3.114 = 26.394.
    close(c.cost(east, dir(-1, 0)), STRAIGHT + 3.114, 1e-6, "180 deg");
    // North-east then north-west (90, diagonal after diagonal): 32.922892 + 1.557.
    close(
        c.cost(Some(dir(1, 1)), dir(-1, 1)),
        DIAGONAL + 1.557,
        1e-6,
        "diagonal 90 deg",
    );
    // Going on straight: no turn.
    close(c.cost(east, dir(1, 0)), STRAIGHT, 1e-6, "0 deg");
}

#[test]
fn path_energy_by_hand() {
    let mut b = MissionBuilder::new(3, 3, 200.0);
    b.uav().unwrap();
    let m = build(&b).unwrap();
    // (0,0) E (1,0) NE (2,1) N (2,2) W (1,2) SW (0,1) S (0,0):
    // 4 straight + 2 diagonal moves, turns 45 + 45 + 90 + 45 + 45 = 270 degrees:
    // 4 * 23.28 + 2 * 32.922892 + 0.0173 * 270 = 93.12 + 65.845783 + 4.671 = 163.636783.
    let loop_path = [0u16, 1, 5, 8, 7, 3, 0];
    let e = m.moves().path_energy(m.grid(), &loop_path).unwrap();
    close(e, 163.636783, 1e-6, "loop");
    let used = m.validate_plan(&plan(&[&loop_path])).unwrap();
    close(used[0], 163.636783, 1e-6, "validate_plan energy");
    // There and back: 2 * 23.28 + 0.0173 * 180 = 49.674.
    close(
        m.moves().path_energy(m.grid(), &[0, 1, 0]).unwrap(),
        49.674,
        1e-6,
        "reverse",
    );
    // A single cell is no move: 0.
    assert_eq!(m.moves().path_energy(m.grid(), &[4]).unwrap(), 0.0);
    // Not adjacent: no energy.
    assert_eq!(m.moves().path_energy(m.grid(), &[0, 2]), None);
    // The metrics report the same energy per UAV.
    let (mt, _, _) = run_metrics(&m, &plan(&[&loop_path]));
    close(mt.energy_used[0], 163.636783, 1e-6, "metrics energy");
}

fn line_plan(cells: u16) -> nartplan_core::Plan {
    let path: Vec<u16> = (0..cells).collect();
    plan(&[&path])
}

#[test]
fn eighty_five_straight_moves_fit_eighty_six_do_not() {
    // 85 * 23.28 = 1978.8 <= 2000; 86 * 23.28 = 2002.08 > 2000.
    let mut b = MissionBuilder::new(87, 1, 200.0);
    b.uav().unwrap();
    let m = build(&b).unwrap();
    let used = m.validate_plan(&line_plan(86)).unwrap();
    close(used[0], 1978.8, 1e-5, "85 moves");
    match m.validate_plan(&line_plan(87)) {
        Err(Error::OverBudget { uav, used, budget }) => {
            assert_eq!(uav, 0);
            close(used, 2002.08, 1e-5, "86 moves");
            assert_eq!(budget, 2000.0);
        }
        other => panic!("expected OverBudget, got {other:?}"),
    }
    // L_nom = floor(2000 / 23.28) = floor(85.91) = 85.
    assert_eq!(nominal_moves(&EnergyModel::PAPER, &costs()), 85);
}

#[test]
fn energy_model_validation() {
    for (budget, per_metre, per_degree) in [
        (0.0f32, 0.1164f32, 0.0173f32),
        (f32::NAN, 0.1164, 0.0173),
        (2000.0, -0.1, 0.0173),
        (2000.0, 0.1164, f32::INFINITY),
    ] {
        let mut b = MissionBuilder::new(3, 3, 10.0);
        b.uav().unwrap();
        b.energy = EnergyModel {
            budget,
            per_metre,
            per_degree,
        };
        assert!(
            matches!(build(&b), Err(Error::OutOfRange { .. })),
            "{budget} {per_metre} {per_degree}"
        );
    }
}

#[test]
fn summation_tolerance_is_a_few_ulps() {
    use nartplan_core::energy::summation_tolerance;
    // ulp(2000) = 2^(10 - 23) = 1 / 8192; 2 (moves + 1) ulps.
    assert_eq!(summation_tolerance(2000.0, 0), 2.0 / 8192.0);
    assert_eq!(summation_tolerance(2000.0, 255), 512.0 / 8192.0);
    // ulp(1) = 2^-23.
    assert_eq!(summation_tolerance(1.0, 3), 8.0 * f32::EPSILON);
    for bad in [0.0, -1.0, f32::NAN, f32::INFINITY, f32::MAX] {
        assert_eq!(summation_tolerance(bad, 10), 0.0, "{bad}");
    }
}

#[test]
fn a_path_within_rounding_of_its_budget_is_valid() {
    // 3 x 1 of 10 m cells, no turn cost, 0.1 per metre: each straight move
    // costs 1.0 (0.1f32 * 10 = 1.0000000149, rounded to 1.0), the path 2.0.
    // A budget 1 ulp below 2.0 is within the tolerance (6 ulps); one 10^6
    // ulps (0.12 units) below is not.
    let path: &[u16] = &[0, 1, 2];
    for (below, ok) in [(1u32, true), (0, true), (1_000_000, false)] {
        let mut b = nartplan_core::MissionBuilder::new(3, 1, 10.0);
        b.energy.per_metre = 0.1;
        b.energy.per_degree = 0.0;
        let e = 2.0f32;
        b.energy.budget = f32::from_bits(e.to_bits() - below);
        b.uav().unwrap();
        let m = common::build(&b).unwrap();
        let r = m.validate_plan(&common::plan(&[path]));
        assert_eq!(
            r.is_ok(),
            ok,
            "budget {} for energy {e}: {r:?}",
            b.energy.budget
        );
    }
}
