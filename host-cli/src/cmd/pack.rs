//! `nartplan pack` / `nartplan unpack`: missions and plans to and from the
//! binary messages of the core (`nartplan_core::wire`), as sent over the radio
//! between aircraft and ground.
//!
//! - `pack mission.toml -o mission.bin [--compact]`
//! - `pack plan.json --mission mission.toml -o plan.bin`
//! - `unpack file.bin [-o out.toml|out.json] [--mission mission.toml]`: a
//!   mission message becomes a mission file (FORMATS.md) that builds the same
//!   mission bit for bit; a plan message becomes a plan file (with the
//!   mission, its external entities too, and the plan is validated); a
//!   knowledge snapshot becomes JSON.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Result};
use clap::Args;
use nartplan_core::reward::USE_CASES;
use nartplan_core::wire::{self, Form, Kind, KnowledgeSnapshot};
use nartplan_core::{AgentKind, LinkMode, Mission, Plan};
use serde_json::{json, Map, Value};

use crate::input::{
    read_bytes, read_text, MESSAGE_MAX_BYTES, MISSION_FILE_MAX_BYTES, PLAN_FILE_MAX_BYTES,
};
use crate::mission_file::load_mission;
use crate::output::{check_target, write_output};
use crate::plan_file::{load_plan, plan_file, to_json_text, PlanAgent, PlanFile, FORMAT, VERSION};
use crate::report::emit;

/// Arguments of `nartplan pack`.
#[derive(Args, Debug)]
pub struct PackArgs {
    /// A mission file (`.toml`) or a plan file (`.json`, needs `--mission`).
    pub input: PathBuf,
    /// The binary message to write (`-`: standard output); written whole or
    /// not at all, never over a device, a FIFO, a directory, a read-only file or an input.
    #[arg(short = 'o', long, value_name = "FILE")]
    pub output: PathBuf,
    /// The mission of a plan file.
    #[arg(long, value_name = "MISSION.toml")]
    pub mission: Option<PathBuf>,
    /// Quantise the POC map to 16 bits of its largest value (missions only;
    /// error at most max_poc * (2^-16 + 2^-23) + 2^-149 per cell, never upward).
    #[arg(long)]
    pub compact: bool,
}

/// Arguments of `nartplan unpack`.
#[derive(Args, Debug)]
pub struct UnpackArgs {
    /// The binary message.
    pub input: PathBuf,
    /// Where to write the mission TOML / plan JSON (default or `-`: standard
    /// output); written whole or not at all, never over a device, a FIFO, a directory, a read-only file or an input.
    #[arg(short = 'o', long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// For a plan: the mission it is for (validates the plan, adds external entities).
    #[arg(long, value_name = "MISSION.toml")]
    pub mission: Option<PathBuf>,
}

fn is_plan_file(path: &Path) -> Result<bool> {
    match path.extension().and_then(|e| e.to_str()) {
        Some("json") => Ok(true),
        Some("toml") => Ok(false),
        _ => {
            let limit = MISSION_FILE_MAX_BYTES.max(PLAN_FILE_MAX_BYTES);
            let text = read_text(path, limit, "mission or plan file")?;
            Ok(text.trim_start().starts_with('{'))
        }
    }
}

/// Runs `nartplan pack`.
pub fn run_pack(a: &PackArgs) -> Result<()> {
    let mut inputs: Vec<&Path> = vec![&a.input];
    inputs.extend(a.mission.as_deref());
    check_target(&a.output, &inputs)?;
    let mut buf = vec![0u8; wire::MAX_MESSAGE_BYTES];
    let (n, what) = if is_plan_file(&a.input)? {
        if a.compact {
            bail!("--compact applies to missions only (a plan has no probabilities)");
        }
        let mission = a.mission.as_ref().ok_or_else(|| {
            anyhow!(
                "{}: packing a plan needs its mission: add --mission mission.toml",
                a.input.display()
            )
        })?;
        let lm = load_mission(mission)?;
        let m = &*lm.mission;
        let (_, plan) = load_plan(&a.input, m)?;
        m.validate_plan(&plan)
            .map_err(|e| anyhow!("{}: invalid plan: {e}", a.input.display()))?;
        let n = wire::encode_plan(&plan, m, &mut buf).map_err(|e| anyhow!("{e}"))?;
        (n, "plan")
    } else {
        if a.mission.is_some() {
            bail!("--mission applies to plan files only");
        }
        let lm = load_mission(&a.input)?;
        let form = if a.compact { Form::Compact } else { Form::Full };
        let n = wire::encode_mission(&lm.mission, form, &mut buf).map_err(|e| anyhow!("{e}"))?;
        (
            n,
            if a.compact {
                "compact mission"
            } else {
                "mission"
            },
        )
    };
    write_output(&a.output, &buf[..n], &inputs)?;
    eprintln_quiet(&format!(
        "packed {what} into {} ({n} bytes)",
        a.output.display()
    ));
    Ok(())
}

fn eprintln_quiet(s: &str) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stderr(), "{s}");
}

/// Runs `nartplan unpack`.
pub fn run_unpack(a: &UnpackArgs) -> Result<()> {
    let mut inputs: Vec<&Path> = vec![&a.input];
    inputs.extend(a.mission.as_deref());
    if let Some(p) = &a.output {
        check_target(p, &inputs)?;
    }
    let bytes = read_bytes(&a.input, MESSAGE_MAX_BYTES, "message")?;
    let name = a.input.display().to_string();
    let env = wire::open(&bytes).map_err(|e| anyhow!("{name}: {e}"))?;
    let text = match env.kind {
        Kind::Mission | Kind::MissionCompact => {
            if a.mission.is_some() {
                bail!("{name} holds a mission: --mission applies to plans only");
            }
            let mut m = Box::new(Mission::new());
            let form = wire::decode_mission(&bytes, &mut m).map_err(|e| anyhow!("{name}: {e}"))?;
            let header = format!(
                "# Unpacked by nartplan from {} ({} form, {} bytes).\n",
                a.input
                    .file_name()
                    .map_or(name.clone(), |f| f.to_string_lossy().into_owned()),
                if form == Form::Full {
                    "exact"
                } else {
                    "compact: POC quantised"
                },
                bytes.len()
            );
            header + &mission_toml(&m)?
        }
        Kind::Plan => {
            let file = match &a.mission {
                Some(mp) => {
                    let lm = load_mission(mp)?;
                    let plan = wire::decode_plan_for(&bytes, &lm.mission)
                        .map_err(|e| anyhow!("{name}: {e}"))?;
                    plan_file(&lm.mission, &plan, Map::new())
                }
                None => {
                    let msg = wire::decode_plan(&bytes).map_err(|e| anyhow!("{name}: {e}"))?;
                    uav_plan_file(&msg.plan, msg.width)
                }
            };
            to_json_text(&file)
        }
        Kind::Knowledge => {
            let mut s = Box::new(KnowledgeSnapshot::new());
            wire::decode_knowledge(&bytes, &mut s).map_err(|e| anyhow!("{name}: {e}"))?;
            knowledge_json(&s)
        }
        Kind::PlanDelta => {
            bail!("{name} holds a plan delta: unpack reads missions, plans and knowledge snapshots")
        }
    };
    match &a.output {
        Some(p) => write_output(p, text.as_bytes(), &inputs),
        None => emit(&text),
    }
}

/// A plan file of the UAV paths alone (no mission at hand: no entities).
fn uav_plan_file(plan: &Plan, width: u16) -> PlanFile {
    let w = width.max(1) as i64;
    PlanFile {
        format: FORMAT.to_string(),
        version: VERSION,
        agents: plan
            .paths
            .iter()
            .enumerate()
            .map(|(u, p)| PlanAgent {
                name: format!("uav{u}"),
                kind: "uav".to_string(),
                cells: p.iter().map(|&c| [c as i64 % w, c as i64 / w]).collect(),
            })
            .collect(),
        extra: Map::new(),
    }
}

fn knowledge_json(s: &KnowledgeSnapshot) -> String {
    let counts: Vec<Value> = (0..s.n_agents as usize)
        .map(|n| {
            Value::from(
                (0..s.cells as usize)
                    .map(|c| s.count(n, c))
                    .collect::<Vec<u8>>(),
            )
        })
        .collect();
    let v = json!({
        "agent": s.agent,
        "n_agents": s.n_agents,
        "cells": s.cells,
        "step": s.step,
        "last_exchange_etd": s.last_exchange_etd,
        "last_exchange_relay": s.last_exchange_relay,
        "counts": counts,
    });
    serde_json::to_string_pretty(&v).unwrap_or_default() + "\n"
}

/// A TOML float that the mission-file reader (TOML -> f64 -> f32) turns back
/// into exactly `x`: the shortest f32 form when it survives that path, else
/// the exact f64 value of `x`.
fn toml_f32(x: f32) -> String {
    let short = format!("{x:?}");
    let back = short.parse::<f64>().map(|v| v as f32);
    if back.map(f32::to_bits) == Ok(x.to_bits()) {
        short
    } else {
        format!("{:?}", x as f64)
    }
}

/// The mission file (FORMATS.md) of `m`: every setting written out, so that
/// loading it builds the same mission bit for bit.
pub fn mission_toml(m: &Mission) -> Result<String> {
    use std::fmt::Write as _;
    let f = toml_f32;
    let g = m.grid();
    let (w, h) = (g.width() as usize, g.height() as usize);
    let mut s = String::new();
    let xy = |c: nartplan_core::Cell| {
        let (x, y) = g.xy(c);
        format!("[{x}, {y}]")
    };

    writeln!(s, "[grid]")?;
    writeln!(s, "width = {w}\nheight = {h}")?;
    writeln!(s, "cell_m = {}", f(g.cell_m()))?;
    writeln!(s, "altitude_step_m = {}", f(m.altitude_step_m()))?;
    if g.n_valid() != g.len() {
        writeln!(s, "valid = [")?;
        for y in (0..h).rev() {
            let row: String = (0..w)
                .map(|x| {
                    if g.is_valid((y * w + x) as u16) {
                        '.'
                    } else {
                        '#'
                    }
                })
                .collect();
            writeln!(s, "  \"{row}\",")?;
        }
        writeln!(s, "]")?;
    }
    if !m.aoi().is_empty() {
        let v: Vec<String> = m.aoi().iter().map(|&c| xy(c)).collect();
        writeln!(s, "aoi = [{}]", v.join(", "))?;
    }

    // The frame: `{:?}` of an f64 is its shortest form that reads back exactly.
    if let Some(geo) = m.geo() {
        writeln!(s, "\n[geo]")?;
        writeln!(
            s,
            "origin = [{:?}, {:?}]",
            geo.origin_lat_deg, geo.origin_lon_deg
        )?;
        writeln!(s, "rotation_deg = {:?}", geo.rotation_deg)?;
        writeln!(s, "home_alt_m = {:?}", geo.home_alt_m)?;
    }

    // POC: uniform when that rebuilds the same values, else the table.
    writeln!(s, "\n[poc]")?;
    let map = m.poc_map();
    let valid: Vec<usize> = (0..g.len()).filter(|&c| g.is_valid(c as u16)).collect();
    let v0 = map[valid[0]];
    let uniform_total = if valid.iter().all(|&c| map[c].to_bits() == v0.to_bits()) {
        let t = v0 * valid.len() as f32;
        let t = f(t).parse::<f64>().map_or(f32::NAN, |v| v as f32);
        ((t / valid.len() as f32).to_bits() == v0.to_bits() && (0.0..=1.0).contains(&t))
            .then_some(t)
    } else {
        None
    };
    match uniform_total {
        Some(t) => writeln!(s, "kind = \"uniform\"\ntotal = {}", f(t))?,
        None => {
            writeln!(s, "kind = \"table\"\nvalues = [")?;
            for y in (0..h).rev() {
                let row: Vec<String> = (0..w).map(|x| f(map[y * w + x])).collect();
                writeln!(s, "  [{}],", row.join(", "))?;
            }
            writeln!(s, "]")?;
        }
    }

    writeln!(s, "\n[sensor]\npod = {}", f(m.sensor().pod()))?;
    let e = m.energy();
    writeln!(
        s,
        "\n[energy]\nbudget = {}\nper_metre = {}\nper_degree = {}",
        f(e.budget),
        f(e.per_metre),
        f(e.per_degree)
    )?;

    let r = m.link().params();
    writeln!(s, "\n[radio]")?;
    for (k, v) in [
        ("tx_power_dbm", r.tx_power_dbm),
        ("tx_gain_dbi", r.tx_gain_dbi),
        ("rx_gain_dbi", r.rx_gain_dbi),
        ("frequency_hz", r.frequency_hz),
        ("sensitivity_dbm", r.sensitivity_dbm),
        ("path_loss_exponent", r.path_loss_exponent),
        ("reference_distance_m", r.reference_distance_m),
        ("system_loss_db", r.system_loss_db),
        ("fade_margin_db", r.fade_margin_db),
        ("shadowing_sigma_db", r.shadowing_sigma_db),
        ("link_probability", r.link_probability),
        ("reference_loss_db", r.reference_loss_db),
        ("speed_of_light", r.speed_of_light),
        ("csi_k", r.csi_k),
        ("csi_eps", r.csi_eps),
    ] {
        if !v.is_nan() {
            writeln!(s, "{k} = {}", f(v))?;
        }
    }
    match r.mode {
        LinkMode::Radio => writeln!(s, "mode = \"radio\"")?,
        LinkMode::Distance { range_m } => {
            writeln!(s, "mode = \"distance\"\nrange_m = {}", f(range_m))?
        }
    }

    // The use case fixes who relays and the global rendezvous; the rest is written out.
    let c = m.cooperation();
    let flags =
        |k: &nartplan_core::Cooperation| (k.uavs_relay, k.entities_relay, k.global_rendezvous);
    let distance = matches!(r.mode, LinkMode::Distance { .. });
    let mut matching = USE_CASES
        .iter()
        .filter(|u| flags(&u.cooperation()) == flags(c));
    let first = matching.clone().next().ok_or_else(|| {
        anyhow!(
            "this mission's relay settings (UAVs relay: {}, entities relay: {}, global rendezvous: {}) match no use case of the mission-file format",
            c.uavs_relay,
            c.entities_relay,
            c.global_rendezvous
        )
    })?;
    let use_case = matching
        .find(|u| u.distance_only() == distance)
        .unwrap_or(first);
    writeln!(s, "\n[cooperation]\nuse_case = \"{}\"", use_case.name())?;
    writeln!(s, "n_meetings = {}", c.n_meetings)?;
    writeln!(s, "t_sys = {}", f(c.t_sys))?;
    writeln!(s, "w1 = {}\nw2 = {}", f(c.w1), f(c.w2))?;
    writeln!(s, "role_based = {}", c.role_based)?;
    writeln!(s, "reward = \"{}\"", c.reward.name())?;
    writeln!(s, "discount = {}", f(c.discount))?;

    for a in m.agents() {
        writeln!(s, "\n[[agent]]\nkind = \"{}\"", a.kind.name())?;
        match (a.kind, a.cell) {
            (AgentKind::Uav, Some(cell)) => writeln!(s, "start = {}", xy(cell))?,
            (AgentKind::StaticEntity, Some(cell)) => writeln!(s, "cell = {}", xy(cell))?,
            _ => {}
        }
    }
    Ok(s)
}
