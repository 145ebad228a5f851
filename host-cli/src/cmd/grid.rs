//! `nartplan grid`: a mission file from a map (FORMATS.md).
//!
//! The search area is read from GeoJSON or a QGroundControl `.plan`
//! ([`crate::map::area`]), rasterised in the local tangent plane of the grid's
//! corner ([`crate::map::raster`]) and written as a mission file with its
//! `[geo]` frame, the `valid` rows, a POC and `--uavs` UAVs. Every other
//! setting is left to the mission file's defaults (SPEC).
//!
//! POC: uniform by default, with `total = --total` (default 1.0: a search
//! area drawn on a map is taken to hold the target unless told otherwise;
//! the FORMATS default of 0.648 is the paper's environments'); with `--poc`,
//! a Gaussian mixture from point features ([`crate::map::poc`]), scaled to the
//! same total.
//!
//! Nothing is written unless the whole mission builds: the text is parsed
//! back and validated by the core first.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use clap::{ArgAction, Args};
use nartplan_core::Grid;

use crate::cmd::export::{check_grid_latitude, check_home_alt, Origin, OriginAt};
use crate::input::MISSION_FILE_MAX_BYTES;
use crate::map::area::{load_area, load_no_fly, NamedPolygon};
use crate::map::poc::{check_reach, components, load_points};
use crate::map::raster::{rasterise, CellSide, Raster};
use crate::mission_file::parse_mission;
use crate::output::{check_target, write_output};
use crate::report::{emit, shown};

/// A camera footprint: flying height, horizontal field of view, overlap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    /// Height above ground, metres.
    pub alt_m: f64,
    /// Horizontal field of view, degrees.
    pub hfov_deg: f64,
    /// Overlap of neighbouring footprints, percent.
    pub overlap_pct: f64,
}

impl Footprint {
    /// The cell side this footprint covers: `2 (1 - overlap) ALT tan(HFOV / 2)`, metres.
    pub fn cell_m(&self) -> f64 {
        2.0 * (1.0 - self.overlap_pct / 100.0)
            * self.alt_m
            * (self.hfov_deg.to_radians() / 2.0).tan()
    }
}

/// Parses `ALT_M,HFOV_DEG,OVERLAP_PCT`.
pub fn parse_footprint(s: &str) -> Result<Footprint, String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("expected ALT_M,HFOV_DEG,OVERLAP_PCT (three numbers), got \"{s}\""))?;
    let [alt_m, hfov_deg, overlap_pct] = v[..] else {
        return Err(format!(
            "expected ALT_M,HFOV_DEG,OVERLAP_PCT (three numbers), got \"{s}\""
        ));
    };
    if !(alt_m.is_finite() && alt_m > 0.0) {
        return Err(format!("altitude {alt_m} m must be above 0"));
    }
    if !(hfov_deg > 0.0 && hfov_deg < 180.0) {
        return Err(format!(
            "field of view {hfov_deg} degrees must be in 0..180 (exclusive)"
        ));
    }
    if !(0.0..100.0).contains(&overlap_pct) {
        return Err(format!("overlap {overlap_pct} % must be in [0, 100)"));
    }
    Ok(Footprint {
        alt_m,
        hfov_deg,
        overlap_pct,
    })
}

fn parse_cell(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if cell_side_ok(v) => Ok(v),
        _ => Err(format!(
            "a cell side is a number of metres in [{}, {}], got \"{s}\"",
            MIN_CELL_M,
            shown(MAX_CELL_M)
        )),
    }
}

/// Largest cell side, metres (`--cell`, and the side a `--footprint` gives).
pub const MAX_CELL_M: f64 = 1.0e6;
/// Smallest cell side, metres: the core's ([`nartplan_core::grid::CELL_M_MIN`]).
pub const MIN_CELL_M: f32 = nartplan_core::grid::CELL_M_MIN;

/// Whether `v` metres is a cell side `grid` takes: within
/// [`MIN_CELL_M`]..[`MAX_CELL_M`] as the mission file's `f32` holds it.
fn cell_side_ok(v: f64) -> bool {
    v.is_finite() && v <= MAX_CELL_M && (v as f32) >= MIN_CELL_M
}

/// `--total`: a probability, finite, in (0, 1] (a POC of total 0 holds no
/// target, which the core refuses).
fn parse_total(s: &str) -> Result<f32, String> {
    match s.trim().parse::<f32>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= 1.0 => Ok(v),
        _ => Err(format!(
            "the total probability is a number in (0, 1], got \"{s}\""
        )),
    }
}

/// Arguments of `nartplan grid`.
#[derive(Args, Debug)]
#[command(group(clap::ArgGroup::new("side").required(true).args(["cell", "footprint"])))]
pub struct GridArgs {
    /// The search area: GeoJSON (Polygon / MultiPolygon features, lon/lat;
    /// holes are no-fly) or a QGroundControl `.plan` (its survey polygon
    /// limited to its inclusion geofences, or either alone; exclusion
    /// geofences, polygons and circles, are no-fly).
    pub area: PathBuf,
    /// Side of a cell, metres.
    #[arg(long, value_name = "M", value_parser = parse_cell, allow_hyphen_values = true)]
    pub cell: Option<f64>,
    /// Cell side from a camera footprint: `2 (1 - overlap) ALT tan(HFOV / 2)`.
    #[arg(long, value_name = "ALT_M,HFOV_DEG,OVERLAP_PCT", value_parser = parse_footprint)]
    pub footprint: Option<Footprint>,
    /// No-fly zones: GeoJSON polygon files (repeatable, several per flag).
    #[arg(long, value_name = "F.geojson", num_args = 1.., action = ArgAction::Append)]
    pub no_fly: Vec<PathBuf>,
    /// The grid's +y axis, degrees clockwise from true north (0: x east, y north).
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub rotation: f64,
    /// POC from GeoJSON Point features with properties `weight` and `sigma_m`
    /// (a Gaussian mixture in metres); default uniform.
    #[arg(long, value_name = "F.geojson")]
    pub poc: Option<PathBuf>,
    /// Total probability that the target is in the area (`poc.total`), in (0, 1].
    #[arg(long, value_name = "P", default_value_t = 1.0, value_parser = parse_total, allow_hyphen_values = true)]
    pub total: f32,
    /// Number of UAVs (`[[agent]]` entries).
    #[arg(long, value_name = "N", default_value_t = 3)]
    pub uavs: usize,
    /// Home altitude that the mission's altitudes are relative to, metres (`geo.home_alt_m`).
    #[arg(
        long,
        value_name = "M",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub home_alt: f64,
    /// The mission file to write (default: standard output).
    #[arg(short = 'o', long, value_name = "mission.toml")]
    pub output: Option<PathBuf>,
}

/// A number as TOML reads it back exactly (shortest round-trip form, with a point).
fn toml_f64(x: f64) -> String {
    format!("{x:?}")
}

/// The mission file of a raster.
pub fn mission_text(r: &Raster, source: &str, poc: &str, uavs: usize) -> Result<String> {
    let mut s = String::new();
    writeln!(
        s,
        "# Made by `nartplan grid` from {source}: {} x {} cells of {} m, {} valid.",
        r.width,
        r.height,
        r.cell.shown(),
        r.valid.iter().filter(|&&v| v).count()
    )?;
    writeln!(s, "\n[grid]\nwidth = {}\nheight = {}", r.width, r.height)?;
    writeln!(s, "cell_m = {:?}", r.cell.m as f32)?;
    writeln!(s, "valid = [")?;
    let w = r.width as usize;
    for y in (0..r.height as usize).rev() {
        let row: String = r.valid[y * w..(y + 1) * w]
            .iter()
            .map(|&v| if v { '.' } else { '#' })
            .collect();
        writeln!(s, "  \"{row}\",")?;
    }
    writeln!(s, "]")?;
    let f = &r.frame;
    writeln!(
        s,
        "\n[geo]\norigin = [{}, {}]\nrotation_deg = {}\nhome_alt_m = {}",
        toml_f64(f.origin_lat_deg),
        toml_f64(f.origin_lon_deg),
        toml_f64(f.rotation_deg),
        toml_f64(f.home_alt_m)
    )?;
    writeln!(s, "\n[poc]\n{poc}")?;
    for _ in 0..uavs {
        writeln!(s, "\n[[agent]]\nkind = \"uav\"")?;
    }
    Ok(s)
}

/// Runs `nartplan grid`.
pub fn run(args: &GridArgs) -> Result<()> {
    let cell_m = match (args.cell, args.footprint) {
        (Some(c), _) => c,
        (None, Some(fp)) => fp.cell_m(),
        (None, None) => bail!("give --cell M or --footprint ALT_M,HFOV_DEG,OVERLAP_PCT"),
    };
    // The value given is named (not its f32, which may be 0).
    if !cell_side_ok(cell_m) {
        bail!(
            "the cell side {} m{} is not a number of metres in [{MIN_CELL_M}, {}]",
            shown(cell_m),
            if args.cell.is_none() {
                " of --footprint"
            } else {
                ""
            },
            shown(MAX_CELL_M)
        );
    }
    // The mission holds cell_m as f32: rasterise with the value it will
    // read, and name the side as given.
    let cell = CellSide::new(cell_m);
    if !args.rotation.is_finite() || !(-360.0..=360.0).contains(&args.rotation) {
        bail!(
            "--rotation {} must be in -360..360 degrees",
            shown(args.rotation)
        );
    }
    // `export`'s limits on a home altitude (the frame's `home_alt_m`).
    check_home_alt(args.home_alt).map_err(|e| anyhow!("--home-alt: {e}"))?;
    if args.uavs == 0 || args.uavs > nartplan_core::MAX_AGENTS {
        bail!(
            "--uavs {}: a mission has 1 to {} UAVs",
            args.uavs,
            nartplan_core::MAX_AGENTS
        );
    }
    let mut inputs: Vec<&Path> = vec![&args.area];
    inputs.extend(args.no_fly.iter().map(PathBuf::as_path));
    inputs.extend(args.poc.as_deref());
    if let Some(path) = &args.output {
        check_target(path, &inputs)?;
    }
    let map = load_area(&args.area)?;
    let mut no_fly: Vec<NamedPolygon> = map.no_fly.clone();
    for f in &args.no_fly {
        no_fly.extend(load_no_fly(f)?);
    }
    let r = rasterise(
        &map.area,
        &no_fly,
        args.rotation,
        args.home_alt,
        cell,
        nartplan_core::MAX_CELLS,
    )
    .with_context(|| args.area.display().to_string())?;
    // The `--poc` points as read and as components, kept to name a point
    // the mission's build refuses.
    let mut points = None;
    let poc = match &args.poc {
        None => format!("kind = \"uniform\"\ntotal = {:?}", args.total),
        Some(p) => {
            let pts = load_points(p, &r.frame)?;
            let name = p.display().to_string();
            let comps = components(&pts, r.cell, &name)?;
            let lines: Vec<String> = comps
                .iter()
                .map(|g| {
                    format!(
                        "  {{ x = {:?}, y = {:?}, sigma = {:?}, weight = {:?} }},",
                        g.x, g.y, g.sigma, g.weight
                    )
                })
                .collect();
            points = Some((name, pts, comps));
            format!(
                "kind = \"gaussian-mixture\"\ntotal = {:?}\n# from {}: points in grid cells (x = metres / cell_m - 0.5), sigma = sigma_m / cell_m\ncomponents = [\n{}\n]",
                args.total,
                p.display(),
                lines.join("\n")
            )
        }
    };
    let source = args
        .area
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let text = mission_text(&r, &source, &poc, args.uavs)?;
    // The mission must load as written: parse it back and build it.
    let mission = parse_mission(&text)
        .and_then(|spec| spec.build())
        .map_err(|e| {
            // A `--poc` point that reaches no valid cell, named as written
            // (the core names the component in cells).
            let unreached = points.as_ref().and_then(|(name, pts, comps)| {
                let g = Grid::new(r.width, r.height, r.cell.m as f32, Some(&r.valid)).ok()?;
                check_reach(pts, comps, &g, name, r.cell).err()
            });
            unreached.unwrap_or_else(|| {
                anyhow!(
                    "the mission made from {} is invalid: {e:#}",
                    args.area.display()
                )
            })
        })?;
    // ... and every other command must read it (`--poc` points are capped
    // above; this is the file's own limit).
    if text.len() as u64 > MISSION_FILE_MAX_BYTES {
        bail!(
            "the mission made from {} would be {} bytes, more than the {MISSION_FILE_MAX_BYTES} bytes a mission file may hold",
            args.area.display(),
            text.len()
        );
    }
    // `export` must be able to fly it: its rule for the whole grid near a pole.
    let corner = Origin {
        lat: r.frame.origin_lat_deg,
        lon: r.frame.origin_lon_deg,
        alt: r.frame.home_alt_m,
    };
    check_grid_latitude(
        &mission,
        corner,
        OriginAt::Corner,
        "the grid's corner ([geo] origin)",
    )
    .with_context(|| {
        format!(
            "{}: `export` could not place this grid on Earth",
            args.area.display()
        )
    })?;
    match &args.output {
        Some(path) => {
            write_output(path, text.as_bytes(), &inputs)?;
            emit(&format!(
                "{}  {} x {} cells of {:.3} m, {} valid, corner at {:.7}, {:.7}\n",
                path.display(),
                r.width,
                r.height,
                r.cell.m,
                r.valid.iter().filter(|&&v| v).count(),
                r.frame.origin_lat_deg,
                r.frame.origin_lon_deg
            ))
        }
        None => emit(&text),
    }
}
