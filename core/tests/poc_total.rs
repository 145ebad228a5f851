//! `sum POC <= 1` is checked on the map's true total, not on the rounding of
//! a long f32 sum: a uniform map of total 1 is accepted on every grid size,
//! a table scaled to total 1 too, and a map truly above `1 + 1e-5` is still
//! refused.
//!
//! Why a uniform map is at most 1 in truth: each value is `fl(1 / n)`, within
//! half an ulp (2^-24 relative) of `1 / n`, so `n` of them add up to
//! `1 +- 6e-8`, far inside the 1e-5 tolerance. An f32 sum of them, added one
//! after the other, rounds at every addition; from about 700 cells on these
//! roundings alone can take it past `1 + 1e-5` (the reproducer: 1,009 cells).

mod common;

use common::build;
use nartplan_core::mission::{Remainder, RestPoc, UavState};
use nartplan_core::poc::{self, TOTAL_TOLERANCE};
use nartplan_core::{Error, Grid, LastExchange, MissionBuilder, PocSource, MAX_CELLS};

/// The f32 sum of `n` copies of `v`, added one after the other.
fn f32_sum(v: f32, n: usize) -> f32 {
    (0..n).fold(0.0f32, |s, _| s + v)
}

/// A uniform map of total 1 over `n` valid cells (a row of `MAX_CELLS`
/// cells, the first `n` valid) passes `poc::validate`, which returns the f32
/// sum the planner uses, unchanged.
#[test]
fn uniform_total_1_validates_for_every_valid_cell_count() {
    let width = MAX_CELLS as u16;
    let mut valid = vec![false; MAX_CELLS];
    let mut map = Box::new([0.0f32; MAX_CELLS]);
    let mut over_in_f32 = Vec::new();
    let step = if cfg!(miri) { 97 } else { 1 };
    for n in (1..=MAX_CELLS).step_by(step).chain([MAX_CELLS]) {
        valid[..n].iter_mut().for_each(|v| *v = true);
        let grid = Grid::new(width, 1, 10.0, Some(&valid)).unwrap();
        poc::uniform(&grid, 1.0, &mut map).unwrap();
        let v = 1.0f32 / n as f32;
        assert!(
            map[..n].iter().all(|&p| p == v),
            "n = {n}: the stored values"
        );
        // The true total, in f64 (exact for these n values).
        let exact = v as f64 * n as f64;
        assert!((exact - 1.0).abs() <= 6e-8, "n = {n}: {exact}");
        let sum =
            poc::validate(&grid, &mut map[..MAX_CELLS]).unwrap_or_else(|e| panic!("n = {n}: {e}"));
        assert_eq!(sum.to_bits(), f32_sum(v, n).to_bits(), "n = {n}");
        if sum > 1.0 + TOTAL_TOLERANCE {
            over_in_f32.push(n);
        }
    }
    // The cases the f32 check refused are among them (about a third of the
    // sizes from 700 on; 1,009 is the reproducer).
    if MAX_CELLS >= 1009 && step == 1 {
        for n in [712, 714, 784, 800, 1009] {
            assert!(over_in_f32.contains(&n), "{n}: {over_in_f32:?}");
        }
        assert!(over_in_f32.len() > MAX_CELLS / 10, "{}", over_in_f32.len());
    }
}

/// The sizes of the audit (a row of `n` cells, all valid), each as a whole
/// mission: uniform total 1, a table scaled to total 1, and the same map
/// given again as the prior of a remainder mission.
#[test]
fn missions_with_total_1_build_on_large_grids() {
    for n in [712usize, 714, 784, 800, 1009, MAX_CELLS] {
        if n > MAX_CELLS {
            continue;
        }
        let mut b = MissionBuilder::new(n as u16, 1, 10.0);
        b.uav_at(0, 0).unwrap();
        b.poc = PocSource::Uniform { total: 1.0 };
        let m = build(&b).unwrap_or_else(|e| panic!("uniform, {n} cells: {e}"));
        let v = 1.0f32 / n as f32;
        assert!(m.poc_map()[..n].iter().all(|&p| p == v));
        assert_eq!(m.poc_total().to_bits(), f32_sum(v, n).to_bits());

        // A table of 1, 2, ..., 7, 1, 2, ... rescaled to 1.
        let table: Vec<f32> = (0..n).map(|c| (c % 7 + 1) as f32).collect();
        b.poc = PocSource::Table {
            values: &table,
            total: Some(1.0),
        };
        build(&b).unwrap_or_else(|e| panic!("table, {n} cells: {e}"));

        // The uniform map as the new prior at step 0.
        let uavs = [UavState {
            cell: 0,
            heading: None,
            energy: m.energy().budget,
            flying: true,
        }];
        let last = vec![LastExchange::default(); m.agents().len()];
        let mut rm = Box::new(nartplan_core::Mission::new());
        m.remainder_into(
            &Remainder {
                s0: 0,
                uavs: &uavs,
                last_exchange: &last,
                poc: RestPoc::Map(m.poc_map()),
                start_visited: false,
            },
            &mut rm,
        )
        .unwrap_or_else(|e| panic!("remainder, {n} cells: {e}"));
    }
}

/// A map truly above `1 + TOTAL_TOLERANCE` is refused, on a small grid and
/// on the largest; one within it is accepted. The values are exact in f32
/// (powers of two, or `2^-k (1 + 2^-j)`), so their totals are exact.
#[test]
fn a_map_truly_above_1_is_refused() {
    let table_mission = |w: u16, values: &[f32]| {
        let mut b = MissionBuilder::new(w, 1, 10.0);
        b.uav_at(0, 0).unwrap();
        b.poc = PocSource::Table {
            values,
            total: None,
        };
        build(&b).map(|m| m.poc_total())
    };
    // 0.5 + 0.25 + 0.251 = 1.001.
    match table_mission(3, &[0.5, 0.25, 0.251]) {
        Err(Error::PocTotalAboveOne { total }) => {
            assert!((total - 1.001).abs() < 1e-6, "{total}");
            assert_eq!(
                Error::PocTotalAboveOne { total }.to_string(),
                "the POC map sums to 1.001: must be at most 1"
            );
        }
        other => panic!("{other:?}"),
    }
    // 0.5 + 0.5 + 2^-15 = 1.0000305 (refused), + 2^-17 = 1.0000076 (within).
    let t15 = 2f32.powi(-15);
    let t17 = 2f32.powi(-17);
    assert!(matches!(
        table_mission(3, &[0.5, 0.5, t15]),
        Err(Error::PocTotalAboveOne { .. })
    ));
    assert!(table_mission(3, &[0.5, 0.5, t17]).is_ok());

    // MAX_CELLS = 2^k cells of 2^-k (1 + 2^-14): total 1 + 2^-14 = 1.000061,
    // refused; of 2^-k (1 + 2^-18): total 1 + 2^-18 = 1.0000038, accepted.
    let n = MAX_CELLS;
    let over = vec![(1.0 + 2f32.powi(-14)) / n as f32; n];
    assert!(matches!(
        table_mission(n as u16, &over),
        Err(Error::PocTotalAboveOne { .. })
    ));
    let within = vec![(1.0 + 2f32.powi(-18)) / n as f32; n];
    assert!(table_mission(n as u16, &within).is_ok());
}
