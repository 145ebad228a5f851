//! `nartplan render` (a plan on its POC map) and `nartplan plot` (VoM, CSI
//! and EAK over the mission): SVG pictures of a plan, drawn by [`crate::charts`].

use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::{Args, ValueEnum};
use nartplan_core::Mission;

use crate::charts::{plot_series, render_map, MapAxes, MapScene};
use crate::mission_file::{load_mission, LoadedMission};
use crate::output::check_target;
use crate::plan_file::load_plan;
use crate::trace::Trace;

/// Arguments of `nartplan render` and `nartplan plot`.
#[derive(Args, Debug)]
pub struct PictureArgs {
    /// The mission file (TOML).
    pub mission: PathBuf,
    /// The plan file (JSON).
    pub plan: PathBuf,
    /// The picture to write (SVG, `.svg`; `-`: standard output). Never one of the inputs.
    #[arg(short = 'o', long, value_name = "FILE.svg")]
    pub output: PathBuf,
}

/// Arguments of `nartplan render`: a picture's, and its axes.
#[derive(Args, Debug)]
pub struct RenderArgs {
    /// The mission, the plan and the picture to write.
    #[command(flatten)]
    pub picture: PictureArgs,
    /// Axis labels: metres from the grid corner (with a `[geo]` frame: along
    /// the grid's axes, the corner's latitude and longitude named), or cell
    /// indices.
    #[arg(long, value_enum, default_value = "metres")]
    pub axes: AxesUnit,
}

/// Unit of `render --axes`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum AxesUnit {
    /// Metres from the grid corner.
    Metres,
    /// Cell indices.
    Cells,
}

/// The map's axis labels for a mission: with a frame, metres along the
/// grid's axes from its corner on WGS84 (a rotated grid's x is not east).
pub fn map_axes(m: &Mission, unit: AxesUnit) -> MapAxes {
    match (unit, m.geo()) {
        (AxesUnit::Cells, _) => MapAxes {
            x_desc: "x (cells)".into(),
            y_desc: "y (cells)".into(),
            unit_m: m.grid().cell_m() as f64,
        },
        (AxesUnit::Metres, None) => MapAxes::default(),
        (AxesUnit::Metres, Some(g)) => {
            let hemi = |v: f64, p: char, n: char| {
                format!("{:.5} {}", v.abs(), if v < 0.0 { n } else { p })
            };
            let corner = format!(
                "{}, {}",
                hemi(g.origin_lat_deg, 'N', 'S'),
                hemi(g.origin_lon_deg, 'E', 'W')
            );
            if g.rotation_deg == 0.0 {
                MapAxes {
                    x_desc: format!("east of the grid corner {corner} (m)"),
                    y_desc: "north of the grid corner (m)".into(),
                    unit_m: 1.0,
                }
            } else {
                MapAxes {
                    x_desc: format!("grid x from the corner {corner} (m)"),
                    y_desc: format!("grid y, {} deg clockwise from north (m)", g.rotation_deg),
                    unit_m: 1.0,
                }
            }
        }
    }
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| p.display().to_string())
}

/// The first title line: plan, mission, use case and team.
fn title(lm: &LoadedMission, plan: &Path) -> String {
    format!(
        "{} on {}: use case {}, {}",
        file_name(plan),
        file_name(&lm.path),
        lm.use_case_name().to_uppercase(),
        crate::report::Count(lm.mission.n_uavs() as u64, "UAV")
    )
}

fn load(args: &PictureArgs) -> Result<(LoadedMission, Trace)> {
    check_target(&args.output, &[&args.mission, &args.plan])?;
    let lm = load_mission(&args.mission)?;
    let (file, plan) = load_plan(&args.plan, &lm.mission)?;
    let trace = Trace::of(&lm, &file, &plan, &args.plan)?;
    Ok((lm, trace))
}

/// Runs `nartplan render`: the POC heat map with every agent's path, the
/// exchanges, the entities, a legend, a scale bar and the main metrics.
pub fn run_render(r: &RenderArgs) -> Result<()> {
    let args = &r.picture;
    let (lm, trace) = load(args)?;
    let scene = MapScene {
        mission: &lm.mission,
        trace: &trace,
        title: title(&lm, &args.plan),
        axes: map_axes(&lm.mission, r.axes),
    };
    render_map(&args.output, &[&args.mission, &args.plan], &scene)
}

/// Runs `nartplan plot`: per-agent VoM, CSI and EAK over the mission.
pub fn run_plot(args: &PictureArgs) -> Result<()> {
    let (lm, trace) = load(args)?;
    let x = &trace.metrics;
    let t = format!(
        "{}\nJ = {:.4}  ·  TPOC = {:.2} %  ·  ETR = {}  ·  EART = {:.2} steps",
        title(&lm, &args.plan),
        x.j,
        x.tpoc,
        x.etr,
        x.eart
    );
    plot_series(&args.output, &[&args.mission, &args.plan], &trace, &t)
}
