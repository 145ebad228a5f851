//! The plan file (JSON) of FORMATS.md: reading it into a core [`Plan`] and
//! writing a [`Plan`] back out.
//!
//! A plan lists agents with their cells `[x, y]` from step 0. Its agents are
//! matched to the mission's by kind, in order (SPEC 3): the first `uav`
//! entry is the mission's first UAV, and so on. External entities may be
//! listed, but their positions follow from the mission; a listed position
//! that differs is an error. Unknown top-level keys (metrics, seed,
//! parameters) are accepted on read and kept in [`PlanFile::extra`].

use std::path::Path;

use anyhow::{anyhow, bail, Context, Result};
use nartplan_core::{AgentKind, Cell, Mission, Plan, MAX_STEPS};
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use crate::input::{json_error, read_text, PLAN_FILE_MAX_BYTES};

/// The `format` value of a plan file.
pub const FORMAT: &str = "nartplan-plan";
/// The `version` this program reads and writes.
pub const VERSION: u32 = 1;

/// One agent of a plan file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanAgent {
    /// Its name (free text; `uav0`, `see0`, `mee0` when written by nartplan).
    #[serde(default)]
    pub name: String,
    /// `uav`, `static-ee` or `mobile-ee`.
    pub kind: String,
    /// Cells `[x, y]`, step 0 first.
    pub cells: Vec<[i64; 2]>,
}

/// A plan file as read: the FORMATS fields and every other top-level key.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanFile {
    /// Must be `"nartplan-plan"`.
    pub format: String,
    /// Must be 1.
    pub version: u32,
    /// Agents (UAVs and possibly external entities).
    pub agents: Vec<PlanAgent>,
    /// Other top-level keys (metrics, seed, parameters, ...), kept as read.
    #[serde(flatten)]
    pub extra: Map<String, Value>,
}

impl PlanFile {
    /// Parses the JSON text of a plan file and checks `format` and `version`.
    pub fn parse(text: &str) -> Result<PlanFile> {
        let f: PlanFile = serde_json::from_str(text).map_err(|e| json_error(text, &e))?;
        if f.format != FORMAT {
            bail!("\"format\" is \"{}\", expected \"{FORMAT}\"", f.format);
        }
        if f.version != VERSION {
            bail!(
                "\"version\" is {}, this program reads version {VERSION}",
                f.version
            );
        }
        Ok(f)
    }

    /// The agent's display name: its `name`, or `agent N` when it has none.
    fn label(&self, idx: usize) -> String {
        let a = &self.agents[idx];
        if a.name.is_empty() {
            format!("agent {idx} ({})", a.kind)
        } else {
            format!("agent \"{}\"", a.name)
        }
    }

    /// Converts to a core [`Plan`] for `m`, checking that the UAV entries
    /// match the mission's UAVs, that every cell is on the grid and that
    /// listed external entities are where the mission puts them. Validity,
    /// adjacency and energy are the core's to check ([`Mission::validate_plan`]).
    pub fn to_plan(&self, m: &Mission) -> Result<Plan> {
        let grid = m.grid();
        let (w, h) = (grid.width() as i64, grid.height() as i64);
        let mut kinds = Vec::with_capacity(self.agents.len());
        for (idx, a) in self.agents.iter().enumerate() {
            let kind = AgentKind::from_name(&a.kind).ok_or_else(|| {
                anyhow!(
                    "{}: kind \"{}\" is not one of uav, static-ee, mobile-ee",
                    self.label(idx),
                    a.kind
                )
            })?;
            if a.cells.is_empty() {
                bail!("{}: \"cells\" is empty", self.label(idx));
            }
            if a.cells.len() > MAX_STEPS {
                bail!(
                    "{}: {} cells, at most {MAX_STEPS} steps supported",
                    self.label(idx),
                    a.cells.len()
                );
            }
            for (s, &[x, y]) in a.cells.iter().enumerate() {
                if x < 0 || y < 0 || x >= w || y >= h {
                    bail!(
                        "{}: step {s}: cell [{x}, {y}] is off the {w} x {h} grid",
                        self.label(idx)
                    );
                }
            }
            kinds.push(kind);
        }
        let index = |[x, y]: [i64; 2]| (y * w + x) as Cell;

        // UAVs, in order.
        let uav_entries: Vec<usize> = (0..kinds.len())
            .filter(|&i| kinds[i] == AgentKind::Uav)
            .collect();
        if uav_entries.len() != m.n_uavs() {
            bail!(
                "the plan lists {} UAVs, the mission has {}",
                uav_entries.len(),
                m.n_uavs()
            );
        }
        let mut plan = Plan::new();
        for &idx in &uav_entries {
            let cells: Vec<Cell> = self.agents[idx].cells.iter().map(|&c| index(c)).collect();
            plan.push_path(&cells)
                .map_err(|e| anyhow!("{}: {e}", self.label(idx)))?;
        }
        let max_len = plan.max_len();

        // External entities, matched by kind in order.
        for kind in [AgentKind::StaticEntity, AgentKind::MobileEntity] {
            let listed: Vec<usize> = (0..kinds.len()).filter(|&i| kinds[i] == kind).collect();
            let mission_idx: Vec<usize> = m
                .agents()
                .iter()
                .enumerate()
                .filter(|(_, a)| a.kind == kind)
                .map(|(i, _)| i)
                .collect();
            if listed.len() > mission_idx.len() {
                bail!(
                    "the plan lists {} {} entries, the mission has {}",
                    listed.len(),
                    kind.name(),
                    mission_idx.len()
                );
            }
            for (&idx, &mi) in listed.iter().zip(&mission_idx) {
                let cells = &self.agents[idx].cells;
                // The mission gives an entity's cells: a listing is checked
                // against them, step by step from step 0 (FORMATS' example
                // lists a prefix); a static entity may list its one cell.
                let one_cell = kind == AgentKind::StaticEntity && cells.len() == 1;
                if !one_cell && cells.len() > max_len {
                    bail!(
                        "{}: {} cells, the mission lasts {max_len} steps (list at most one cell per step)",
                        self.label(idx),
                        cells.len(),
                    );
                }
                for (s, &c) in cells.iter().enumerate() {
                    let want = m.entity_cell(mi, s);
                    if want != Some(index(c)) {
                        let (wx, wy) = want.map_or((-1, -1), |c| {
                            let (x, y) = grid.xy(c);
                            (x as i64, y as i64)
                        });
                        bail!(
                            "{}: step {s}: cell [{}, {}] differs from the mission's [{wx}, {wy}]",
                            self.label(idx),
                            c[0],
                            c[1]
                        );
                    }
                }
            }
        }
        Ok(plan)
    }
}

/// Names of the mission's agents in plan files: `uav0, uav1, ..., see0, mee0`.
pub fn agent_names(m: &Mission) -> Vec<String> {
    let mut counts = [0usize; 3];
    m.agents()
        .iter()
        .map(|a| {
            let (prefix, k) = match a.kind {
                AgentKind::Uav => ("uav", 0),
                AgentKind::StaticEntity => ("see", 1),
                AgentKind::MobileEntity => ("mee", 2),
            };
            counts[k] += 1;
            format!("{prefix}{}", counts[k] - 1)
        })
        .collect()
}

/// The plan file of `plan` for mission `m`: every agent in mission order,
/// external entities with their cell at every step.
pub fn plan_file(m: &Mission, plan: &Plan, extra: Map<String, Value>) -> PlanFile {
    let grid = m.grid();
    let xy = |c: Cell| {
        let (x, y) = grid.xy(c);
        [x as i64, y as i64]
    };
    let max_len = plan.max_len();
    let names = agent_names(m);
    let agents = m
        .agents()
        .iter()
        .enumerate()
        .map(|(i, a)| PlanAgent {
            name: names[i].clone(),
            kind: a.kind.name().to_string(),
            cells: match a.kind {
                AgentKind::Uav => plan
                    .paths
                    .get(a.uav as usize)
                    .map(|p| p.iter().map(|&c| xy(c)).collect())
                    .unwrap_or_default(),
                _ => (0..max_len)
                    .filter_map(|s| m.entity_cell(i, s))
                    .map(xy)
                    .collect(),
            },
        })
        .collect();
    PlanFile {
        format: FORMAT.to_string(),
        version: VERSION,
        agents,
        extra,
    }
}

/// Writes a plan file as JSON text: one agent per line, other keys pretty-printed.
pub fn to_json_text(f: &PlanFile) -> String {
    let mut s = String::from("{\n");
    s.push_str(&format!(
        "  \"format\": {},\n",
        Value::from(f.format.clone())
    ));
    s.push_str(&format!("  \"version\": {},\n", f.version));
    s.push_str("  \"agents\": [\n");
    for (k, a) in f.agents.iter().enumerate() {
        let cells: Vec<String> = a.cells.iter().map(|[x, y]| format!("[{x}, {y}]")).collect();
        s.push_str(&format!(
            "    {{\"name\": {}, \"kind\": {}, \"cells\": [{}]}}{}\n",
            Value::from(a.name.clone()),
            Value::from(a.kind.clone()),
            cells.join(", "),
            if k + 1 < f.agents.len() { "," } else { "" }
        ));
    }
    s.push_str("  ]");
    for (key, v) in &f.extra {
        let pretty = serde_json::to_string_pretty(v).unwrap_or_else(|_| "null".into());
        let indented = pretty.replace('\n', "\n  ");
        s.push_str(&format!(",\n  {}: {indented}", Value::from(key.clone())));
    }
    s.push_str("\n}\n");
    s
}

/// Reads a plan file and converts it for mission `m`; errors name the file.
pub fn load_plan(path: impl AsRef<Path>, m: &Mission) -> Result<(PlanFile, Plan)> {
    let path = path.as_ref();
    let text = read_text(path, PLAN_FILE_MAX_BYTES, "plan file")?;
    let f = PlanFile::parse(&text).with_context(|| path.display().to_string())?;
    let plan = f.to_plan(m).with_context(|| path.display().to_string())?;
    Ok((f, plan))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nartplan_core::MissionBuilder;

    fn mission() -> Box<Mission> {
        let mut b = MissionBuilder::new(4, 3, 200.0);
        b.uav().unwrap().uav().unwrap().static_entity(1, 1).unwrap();
        b.mobile_entity().unwrap();
        let mut m = Box::new(Mission::new());
        b.build_into(&mut m).unwrap();
        m
    }

    #[test]
    fn round_trip_with_entities_and_extra_keys() {
        let m = mission();
        let plan = Plan::from_slices(&[&[0, 1, 2], &[5]]).unwrap();
        let mut extra = Map::new();
        extra.insert("seed".into(), Value::from(7));
        let f = plan_file(&m, &plan, extra);
        assert_eq!(f.agents.len(), 4);
        assert_eq!(f.agents[2].name, "see0");
        assert_eq!(f.agents[2].cells, vec![[1, 1]; 3]);
        assert_eq!(f.agents[3].name, "mee0");
        assert_eq!(f.agents[3].cells.len(), 3);
        let text = to_json_text(&f);
        let back = PlanFile::parse(&text).unwrap();
        assert_eq!(back, f);
        assert_eq!(back.to_plan(&m).unwrap(), plan);
    }

    #[test]
    fn entity_mismatch_is_named() {
        let m = mission();
        let text = r#"{"format": "nartplan-plan", "version": 1, "agents": [
            {"name": "a", "kind": "uav", "cells": [[0, 0], [1, 0]]},
            {"name": "b", "kind": "uav", "cells": [[1, 1]]},
            {"name": "gs", "kind": "static-ee", "cells": [[1, 1], [2, 1]]}]}"#;
        let e = PlanFile::parse(text).unwrap().to_plan(&m).unwrap_err();
        assert!(e.to_string().contains("agent \"gs\": step 1"), "{e}");
    }
}
