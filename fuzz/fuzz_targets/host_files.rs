//! The host CLI's readers of users' files on arbitrary text (first byte:
//! which reader): a mission file (TOML) built into a mission; a plan file
//! (JSON) converted for environment A and evaluated; a GeoJSON area and a
//! QGroundControl `.plan` area, each rasterised into 50 m cells; a radio
//! file (TOML); GeoJSON POC points in a frame at the example area, made into
//! the Gaussians of a 32 x 32 grid of 50 m cells and built into its POC.
//! Errors are the expected outcome; a panic, an abort or a hang is a bug.
#![no_main]

use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use nartplan_cli::map::area::{geojson_polygons, plan_polygons};
use nartplan_cli::map::poc::{components, parse_points};
use nartplan_cli::map::raster::{rasterise, CellSide};
use nartplan_cli::mission_file::{parse_mission, parse_radio_file};
use nartplan_cli::plan_file::PlanFile;
use nartplan_core::geo::GeoFrame;
use nartplan_core::{evaluate, Knowledge, Mission, MissionBuilder, PocSource, MAX_CELLS};

/// Environment A, built once from the bundled example.
fn env_a() -> &'static Mission {
    static M: OnceLock<Box<Mission>> = OnceLock::new();
    M.get_or_init(|| {
        parse_mission(include_str!("../../examples/env-a.toml"))
            .and_then(|s| s.build())
            .expect("examples/env-a.toml builds")
    })
}

fuzz_target!(|data: &[u8]| {
    let Some((&k, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    match k % 6 {
        0 => {
            if let Ok(spec) = parse_mission(text) {
                let _ = spec.build();
            }
        }
        1 => {
            let m = env_a();
            if let Ok(plan) = PlanFile::parse(text).and_then(|f| f.to_plan(m)) {
                let mut knowledge = Box::new(Knowledge::new());
                let _ = evaluate::metrics(m, &plan, &mut knowledge, &mut |_| {});
            }
        }
        4 => {
            let _ = parse_radio_file(text);
        }
        5 => {
            let frame = GeoFrame::new(38.72, -9.19, 0.0, 0.0).expect("a valid frame");
            let cell = CellSide::new(50.0);
            let Ok(points) = parse_points(text, "fuzz", &frame) else {
                return;
            };
            if let Ok(gaussians) = components(&points, cell, "fuzz") {
                let mut b = MissionBuilder::new(32, 32, 50.0);
                b.poc = PocSource::Mixture {
                    components: &gaussians,
                    total: 0.9,
                };
                if b.uav().is_ok() {
                    let mut m = Box::new(Mission::new());
                    let _ = b.build_into(&mut m);
                }
            }
        }
        _ => {
            let area = if k % 6 == 2 {
                geojson_polygons(text, "fuzz")
            } else {
                serde_json::from_str(text)
                    .map_err(|e| anyhow::anyhow!("{e}"))
                    .and_then(|v| plan_polygons(&v, "fuzz").map(|a| a.area))
            };
            if let Ok(area) = area {
                let _ = rasterise(&area, &[], 0.0, 0.0, CellSide::new(50.0), MAX_CELLS);
            }
        }
    }
});
