//! `nartplan link`: the link budget of a radio at given distances (SPEC 6),
//! and `nartplan profiles` / `link --list`: the built-in radio profiles.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{anyhow, bail, Context, Result};
use clap::Args;
use nartplan_core::radio::PROFILES;
use nartplan_core::{LinkMode, LinkModel, RadioParams};
use serde_json::{json, Value};

use crate::mission_file::parse_radio_file;
use crate::report::{emit, num};

/// Arguments of `nartplan link`.
#[derive(Args, Debug)]
pub struct LinkArgs {
    /// A built-in profile name (see --list) or a TOML file with a `[radio]` table.
    #[arg(long, value_name = "PROFILE|FILE", required_unless_present = "list")]
    pub radio: Option<String>,
    /// Distances to evaluate, metres (repeatable, several per flag:
    /// `--distance 10 20`; default: a set around the range).
    #[arg(long = "distance", value_name = "M", num_args = 1.., action = clap::ArgAction::Append)]
    pub distances: Vec<f32>,
    /// Print JSON: `{"range_m": R, "links": [{"distance_m", "erp_dbm", "csi", "usable"}]}`.
    #[arg(long)]
    pub json: bool,
    /// List the built-in profiles with their sources instead.
    #[arg(long, conflicts_with_all = ["radio", "distances"])]
    pub list: bool,
}

/// Arguments of `nartplan profiles`.
#[derive(Args, Debug)]
pub struct ProfilesArgs {
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Resolves `--radio`: a built-in profile name first, else a radio file.
/// Returns the parameters and a label for the output.
pub fn resolve_radio(arg: &str) -> Result<(RadioParams, String)> {
    if let Some(p) = nartplan_core::radio::profile(arg) {
        return Ok((p.params, p.name.to_string()));
    }
    let path = Path::new(arg);
    // Anything that exists goes to the one reader (a FIFO, `<(...)`, a
    // device: read up to the limit or refused there, with the limit named).
    if !path.exists() {
        let names: Vec<&str> = PROFILES.iter().map(|p| p.name).collect();
        bail!(
            "--radio {arg}: neither a built-in profile ({}) nor a file",
            names.join(", ")
        );
    }
    let text = crate::input::read_text(path, crate::input::MISSION_FILE_MAX_BYTES, "radio file")?;
    let p = parse_radio_file(&text).with_context(|| path.display().to_string())?;
    Ok((p, path.display().to_string()))
}

fn model(p: &RadioParams, label: &str) -> Result<LinkModel> {
    LinkModel::new(p).map_err(|e| anyhow!("{label}: {e}"))
}

/// The default distances: round figures and the neighbourhood of the range, metres.
pub fn default_distances(range_m: f32) -> Vec<f32> {
    let mut d = vec![1.0, 10.0, 100.0, 1000.0];
    if range_m.is_finite() && range_m > 0.0 {
        let r = range_m.floor();
        d.extend([
            0.5 * range_m,
            r,
            (r + 1.0).max(1.001 * range_m),
            2.0 * range_m,
        ]);
    }
    d.retain(|x| x.is_finite() && *x > 0.0);
    d.sort_by(f32::total_cmp);
    d.dedup();
    d
}

/// Runs `nartplan link`.
pub fn run(args: &LinkArgs) -> Result<()> {
    if args.list {
        return list_profiles(args.json);
    }
    let arg = args
        .radio
        .as_deref()
        .ok_or_else(|| anyhow!("--radio is required"))?;
    let (params, label) = resolve_radio(arg)?;
    let m = model(&params, &label)?;
    for &d in &args.distances {
        if !(d.is_finite() && d >= 0.0) {
            bail!("--distance {d}: must be a finite number of metres >= 0");
        }
    }
    let distances = if args.distances.is_empty() {
        default_distances(m.range_m())
    } else {
        args.distances.clone()
    };
    let distance_only = m.is_distance_only();
    let mut o = String::new();
    if args.json {
        let links: Vec<Value> = distances
            .iter()
            .map(|&d| {
                json!({
                    "distance_m": num(d),
                    "erp_dbm": if distance_only { Value::Null } else { num(m.erp_dbm(d)) },
                    "margin": num(m.margin(d)),
                    "csi": num(m.csi(d)),
                    "usable": m.usable(d),
                })
            })
            .collect();
        let out = json!({
            "radio": label,
            "mode": if distance_only { "distance" } else { "radio" },
            "range_m": num(m.range_m()),
            "links": links,
        });
        let _ = writeln!(o, "{}", serde_json::to_string_pretty(&out)?);
        return emit(&o);
    }
    let _ = match params.mode {
        LinkMode::Distance { range_m } => writeln!(
            o,
            "radio {label}: distance-only links, R = {range_m} m, k = {} per metre, eps = {} m",
            params.csi_k, params.csi_eps
        ),
        LinkMode::Radio => writeln!(
            o,
            "radio {label}: Pt {} dBm, Gt {} dBi, Gr {} dBi, f {} Hz, c_min {} dBm, n {}",
            params.tx_power_dbm,
            params.tx_gain_dbi,
            params.rx_gain_dbi,
            params.frequency_hz,
            params.sensitivity_dbm,
            params.path_loss_exponent
        ),
    };
    let _ = writeln!(o, "range: {:.1} m", m.range_m());
    let unit = if distance_only { "m" } else { "dB" };
    let _ = writeln!(
        o,
        "{:>12}  {:>10}  {:>11}  {:>8}  usable",
        "distance_m",
        "erp_dbm",
        format!("margin_{unit}"),
        "csi"
    );
    for &d in &distances {
        let erp = if distance_only {
            "-".to_string()
        } else {
            format!("{:.2}", m.erp_dbm(d))
        };
        let _ = writeln!(
            o,
            "{:>12.2}  {:>10}  {:>11.3}  {:>8.4}  {}",
            d,
            erp,
            m.margin(d),
            m.csi(d),
            if m.usable(d) { "yes" } else { "no" }
        );
    }
    emit(&o)
}

/// Runs `nartplan profiles` (and `link --list`).
pub fn list_profiles(as_json: bool) -> Result<()> {
    let mut o = String::new();
    if as_json {
        let rows: Vec<Value> = PROFILES
            .iter()
            .map(|p| {
                let q = &p.params;
                json!({
                    "name": p.name,
                    "source": p.source,
                    "tx_power_dbm": num(q.tx_power_dbm),
                    "tx_gain_dbi": num(q.tx_gain_dbi),
                    "rx_gain_dbi": num(q.rx_gain_dbi),
                    "frequency_hz": num(q.frequency_hz),
                    "sensitivity_dbm": num(q.sensitivity_dbm),
                    "path_loss_exponent": num(q.path_loss_exponent),
                    "range_m": LinkModel::new(q).map_or(Value::Null, |m| num(m.range_m())),
                })
            })
            .collect();
        let _ = writeln!(o, "{}", serde_json::to_string_pretty(&Value::Array(rows))?);
        return emit(&o);
    }
    for p in PROFILES.iter() {
        let range = LinkModel::new(&p.params).map_or(f32::NAN, |m| m.range_m());
        let _ = writeln!(o, "{:<14} range {:>10.1} m  {}", p.name, range, p.source);
    }
    emit(&o)
}
