//! The host CLI's readers of users' files on arbitrary text (first byte:
//! which reader): a mission file (TOML) built into a mission; a plan file
//! (JSON) converted for environment A and evaluated; a GeoJSON area and a
//! QGroundControl `.plan` area, each rasterised into 50 m cells. Errors are
//! the expected outcome; a panic, an abort or a hang is a bug.
#![no_main]

use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use nartplan_cli::map::area::{geojson_polygons, plan_polygons};
use nartplan_cli::map::raster::{rasterise, CellSide};
use nartplan_cli::mission_file::parse_mission;
use nartplan_cli::plan_file::PlanFile;
use nartplan_core::{evaluate, Knowledge, Mission, MAX_CELLS};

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
    match k % 4 {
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
        _ => {
            let area = if k % 4 == 2 {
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
