//! `nartplan export`: one mission per UAV for ground-control software, as a
//! QGroundControl `.plan` file (JSON) or a MAVLink waypoint list
//! (`QGC WPL 110` text).
//!
//! Grid to WGS84: the grid's x axis points east, its y axis north, and the
//! origin given with `--origin` is the grid corner (or its centre with
//! `--origin-at centre`). The centre of cell `(x, y)` lies
//! `((x + 0.5) cell_m, (y + 0.5) cell_m)` metres east and north of the corner
//! (SPEC 2); it is placed on the WGS84 ellipsoid by the direct geodesic
//! problem from the origin (distance `sqrt(e^2 + n^2)`, azimuth
//! `atan2(e, n)`), i.e. the grid is an azimuthal equidistant map about the
//! origin, which agrees with a local tangent plane to well under a
//! millimetre over a few kilometres.
//!
//! Each waypoint is a `MAV_CMD_NAV_WAYPOINT` (16) in
//! `MAV_FRAME_GLOBAL_RELATIVE_ALT` (3): UAV `i` flies at `dz * (i + 1)`
//! metres (SPEC 3) above `--base-alt`, both relative to the home position.
//! The home position is the origin point at the ALT of `--origin` (metres
//! above mean sea level, default 0).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use clap::{Args, ValueEnum};
use geographiclib_rs::{DirectGeodesic, Geodesic};
use nartplan_core::Mission;
use serde_json::{json, Value};

use crate::mission_file::load_mission;
use crate::output::{check_target, is_stdout, write_output};
use crate::plan_file::{agent_names, load_plan};
use crate::report::emit;

/// `MAV_CMD_NAV_WAYPOINT`.
pub const MAV_CMD_NAV_WAYPOINT: u16 = 16;
/// `MAV_FRAME_GLOBAL` (absolute altitude, metres above mean sea level): the home item.
pub const MAV_FRAME_GLOBAL: u8 = 0;
/// `MAV_FRAME_GLOBAL_RELATIVE_ALT` (altitude relative to home, metres): the waypoints.
pub const MAV_FRAME_GLOBAL_RELATIVE_ALT: u8 = 3;
/// `MAV_TYPE_QUADROTOR`, the `vehicleType` of the `.plan` files.
pub const MAV_TYPE_QUADROTOR: u8 = 2;
/// Cruise and hover speed written to the `.plan` files, m/s (the speed of
/// the energy model's measured coefficients, SPEC 4).
pub const SPEED_M_S: f64 = 10.0;

/// Lowest home altitude (the ALT of `--origin`), metres above mean sea level
/// (the lowest land, the Dead Sea shore, is at about -430 m).
pub const HOME_ALT_MIN_M: f64 = -500.0;
/// Highest home altitude, metres above mean sea level (above any airfield).
pub const HOME_ALT_MAX_M: f64 = 9_000.0;
/// Lowest `--base-alt` and lowest waypoint altitude, metres relative to home;
/// a waypoint must also stay at or above [`HOME_ALT_MIN_M`] above mean sea level.
pub const REL_ALT_MIN_M: f64 = -500.0;
/// Highest `--base-alt` and highest waypoint altitude, metres relative to home.
pub const REL_ALT_MAX_M: f64 = 10_000.0;
/// The grid must stay within this latitude, degrees north or south: it is
/// placed by geodesics from the origin, which near a pole would wrap over it.
pub const MAX_GRID_LAT_DEG: f64 = 89.5;
/// The shortest degree of latitude on WGS84 (at the equator,
/// `a (1 - e^2) pi / 180`), metres: a point `d` metres from the origin is
/// at most `d / METRES_PER_DEG_LAT_MIN` degrees of latitude away.
pub const METRES_PER_DEG_LAT_MIN: f64 = 110_574.0;

/// The origin of `--origin LAT,LON[,ALT]`: degrees, degrees, metres above mean sea level.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Origin {
    /// Latitude, degrees north (-90..90).
    pub lat: f64,
    /// Longitude, degrees east (-180..180).
    pub lon: f64,
    /// Home altitude, metres above mean sea level.
    pub alt: f64,
}

/// Parses `LAT,LON[,ALT]`.
pub fn parse_origin(s: &str) -> Result<Origin, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 2 && parts.len() != 3 {
        return Err(format!(
            "expected LAT,LON or LAT,LON,ALT (degrees, degrees, metres), got \"{s}\""
        ));
    }
    let num = |what: &str, t: &str| -> Result<f64, String> {
        t.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("{what} \"{t}\" is not a number"))
    };
    let lat = num("latitude", parts[0])?;
    let lon = num("longitude", parts[1])?;
    let alt = if parts.len() == 3 {
        num("altitude", parts[2])?
    } else {
        0.0
    };
    if !(-90.0..=90.0).contains(&lat) {
        return Err(format!("latitude {lat} is outside -90..90 degrees"));
    }
    if !(-180.0..=180.0).contains(&lon) {
        return Err(format!("longitude {lon} is outside -180..180 degrees"));
    }
    if !(HOME_ALT_MIN_M..=HOME_ALT_MAX_M).contains(&alt) {
        return Err(format!(
            "home altitude {alt} m is outside {HOME_ALT_MIN_M}..{HOME_ALT_MAX_M} m above mean sea level"
        ));
    }
    Ok(Origin { lat, lon, alt })
}

/// Output format of `nartplan export`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// QGroundControl `.plan` (JSON), one `<agent>.plan` per UAV.
    Qgc,
    /// MAVLink waypoint list (`QGC WPL 110`), one `<agent>.waypoints` per UAV.
    Wpl,
}

/// Which point of the grid `--origin` is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum OriginAt {
    /// The grid corner `(0, 0)` (south-west corner of cell `(0, 0)`).
    Corner,
    /// The centre of the whole grid.
    Centre,
}

/// Autopilot family written as `firmwareType` in `.plan` files.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Firmware {
    /// `MAV_AUTOPILOT_PX4` (12).
    Px4,
    /// `MAV_AUTOPILOT_ARDUPILOTMEGA` (3).
    Ardupilot,
    /// `MAV_AUTOPILOT_GENERIC` (0).
    Generic,
}

impl Firmware {
    /// The `MAV_AUTOPILOT` number.
    pub fn mav_autopilot(self) -> u8 {
        match self {
            Firmware::Px4 => 12,
            Firmware::Ardupilot => 3,
            Firmware::Generic => 0,
        }
    }
}

/// Arguments of `nartplan export`.
#[derive(Args, Debug)]
pub struct ExportArgs {
    /// The mission file (TOML).
    pub mission: PathBuf,
    /// The plan file (JSON).
    pub plan: PathBuf,
    /// Where the grid is: latitude and longitude in degrees (WGS84), and
    /// optionally the home altitude in metres above mean sea level.
    #[arg(long, value_name = "LAT,LON[,ALT]", value_parser = parse_origin, allow_hyphen_values = true)]
    pub origin: Origin,
    /// Which point of the grid the origin is.
    #[arg(long, value_enum, default_value = "corner")]
    pub origin_at: OriginAt,
    /// `qgc`: QGroundControl `.plan` files; `wpl`: `QGC WPL 110` waypoint lists.
    #[arg(long, value_enum)]
    pub format: Format,
    /// Output directory (created if missing): one file per UAV.
    #[arg(short = 'o', long, value_name = "DIR")]
    pub output: PathBuf,
    /// Altitude added to every UAV's `dz * (i + 1)`, metres above home.
    #[arg(
        long,
        default_value_t = 0.0,
        value_name = "M",
        allow_hyphen_values = true
    )]
    pub base_alt: f64,
    /// Autopilot family of the `.plan` files (`firmwareType`).
    #[arg(long, value_enum, default_value = "px4")]
    pub firmware: Firmware,
}

/// One waypoint: degrees, degrees, metres relative to home.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Waypoint {
    /// Latitude, degrees.
    pub lat: f64,
    /// Longitude, degrees.
    pub lon: f64,
    /// Altitude above home, metres.
    pub alt: f64,
}

/// The point `east_m`, `north_m` metres from `(lat, lon)` on the WGS84
/// ellipsoid (direct geodesic problem), degrees.
pub fn offset_wgs84(lat: f64, lon: f64, east_m: f64, north_m: f64) -> (f64, f64) {
    let s = east_m.hypot(north_m);
    if s == 0.0 {
        return (lat, lon);
    }
    let azi = east_m.atan2(north_m).to_degrees();
    let (lat2, lon2): (f64, f64) = Geodesic::wgs84().direct(lat, lon, azi, s);
    (lat2, lon2)
}

/// Every UAV's waypoints: `(agent name, waypoints)`, UAV 0 first.
pub fn waypoints(
    m: &Mission,
    plan: &nartplan_core::Plan,
    origin: Origin,
    origin_at: OriginAt,
    base_alt: f64,
) -> Vec<(String, Vec<Waypoint>)> {
    let grid = m.grid();
    let cell_m = grid.cell_m() as f64;
    let (e0, n0) = match origin_at {
        OriginAt::Corner => (0.0, 0.0),
        OriginAt::Centre => (
            grid.width() as f64 * cell_m / 2.0,
            grid.height() as f64 * cell_m / 2.0,
        ),
    };
    let names = agent_names(m);
    plan.paths
        .iter()
        .enumerate()
        .map(|(u, path)| {
            let agent = m.uav_agent(u).unwrap_or(u);
            let alt = base_alt + m.altitude_m(agent) as f64;
            let wps = path
                .iter()
                .map(|&c| {
                    let (x, y) = grid.xy(c);
                    let e = (x as f64 + 0.5) * cell_m - e0;
                    let n = (y as f64 + 0.5) * cell_m - n0;
                    let (lat, lon) = offset_wgs84(origin.lat, origin.lon, e, n);
                    Waypoint { lat, lon, alt }
                })
                .collect();
            (
                names
                    .get(agent)
                    .cloned()
                    .unwrap_or_else(|| format!("uav{u}")),
                wps,
            )
        })
        .collect()
}

/// A QGroundControl `.plan` document for one UAV.
pub fn qgc_plan(home: Origin, wps: &[Waypoint], firmware: Firmware) -> Value {
    let items: Vec<Value> = wps
        .iter()
        .enumerate()
        .map(|(k, w)| {
            json!({
                "AMSLAltAboveTerrain": null,
                "Altitude": w.alt,
                "AltitudeMode": 1,
                "autoContinue": true,
                "command": MAV_CMD_NAV_WAYPOINT,
                "doJumpId": k + 1,
                "frame": MAV_FRAME_GLOBAL_RELATIVE_ALT,
                "params": [0, 0, 0, null, w.lat, w.lon, w.alt],
                "type": "SimpleItem"
            })
        })
        .collect();
    json!({
        "fileType": "Plan",
        "version": 1,
        "groundStation": "QGroundControl",
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "rallyPoints": {"points": [], "version": 2},
        "mission": {
            "version": 2,
            "firmwareType": firmware.mav_autopilot(),
            "vehicleType": MAV_TYPE_QUADROTOR,
            "cruiseSpeed": SPEED_M_S,
            "hoverSpeed": SPEED_M_S,
            "globalPlanAltitudeMode": 1,
            "plannedHomePosition": [home.lat, home.lon, home.alt],
            "items": items
        }
    })
}

/// A `QGC WPL 110` waypoint list for one UAV: the home position as item 0
/// (absolute altitude), then one waypoint per step (altitude relative to home).
pub fn wpl_text(home: Origin, wps: &[Waypoint]) -> String {
    let mut o = String::from("QGC WPL 110\n");
    let mut line = |k: usize, current: u8, frame: u8, lat: f64, lon: f64, alt: f64| {
        let _ = writeln!(
            o,
            "{k}\t{current}\t{frame}\t{MAV_CMD_NAV_WAYPOINT}\t0\t0\t0\t0\t{lat:.9}\t{lon:.9}\t{alt:.3}\t1"
        );
    };
    line(0, 1, MAV_FRAME_GLOBAL, home.lat, home.lon, home.alt);
    for (k, w) in wps.iter().enumerate() {
        line(k + 1, 0, MAV_FRAME_GLOBAL_RELATIVE_ALT, w.lat, w.lon, w.alt);
    }
    o
}

/// Checks that the grid placed at `origin` stays within [`MAX_GRID_LAT_DEG`]
/// of latitude: every point of it lies within `D` metres of the origin (`D`
/// the distance to the farthest grid corner), so the rule is
/// `|LAT| + D / METRES_PER_DEG_LAT_MIN <= MAX_GRID_LAT_DEG`.
pub fn check_grid_latitude(m: &Mission, origin: Origin, origin_at: OriginAt) -> Result<()> {
    let g = m.grid();
    let (w, h) = (
        g.width() as f64 * g.cell_m() as f64,
        g.height() as f64 * g.cell_m() as f64,
    );
    let d = match origin_at {
        OriginAt::Corner => w.hypot(h),
        OriginAt::Centre => (w / 2.0).hypot(h / 2.0),
    };
    let max_lat = MAX_GRID_LAT_DEG - d / METRES_PER_DEG_LAT_MIN;
    if origin.lat.abs() > max_lat {
        bail!(
            "--origin latitude {} is too near a pole for this grid: it reaches {:.0} m from its origin, \
             and the grid must stay within {MAX_GRID_LAT_DEG} degrees of latitude \
             (|LAT| + {:.0} m / {METRES_PER_DEG_LAT_MIN} m per degree <= {MAX_GRID_LAT_DEG}), \
             so |LAT| must be at most {max_lat:.4} degrees",
            origin.lat,
            d,
            d
        );
    }
    Ok(())
}

/// Checks `--base-alt` and every waypoint altitude (relative to home) against
/// [`REL_ALT_MIN_M`]..[`REL_ALT_MAX_M`], and that no waypoint is below
/// [`HOME_ALT_MIN_M`] above mean sea level.
pub fn check_altitudes(
    all: &[(String, Vec<Waypoint>)],
    origin: Origin,
    base_alt: f64,
) -> Result<()> {
    if !(REL_ALT_MIN_M..=REL_ALT_MAX_M).contains(&base_alt) {
        bail!("--base-alt {base_alt} m is outside {REL_ALT_MIN_M}..{REL_ALT_MAX_M} m above home");
    }
    for (name, wps) in all {
        for w in wps {
            if !(REL_ALT_MIN_M..=REL_ALT_MAX_M).contains(&w.alt) {
                bail!(
                    "{name} would fly at {} m above home (--base-alt plus its altitude level), \
                     outside {REL_ALT_MIN_M}..{REL_ALT_MAX_M} m",
                    w.alt
                );
            }
            if origin.alt + w.alt < HOME_ALT_MIN_M {
                bail!(
                    "{name} would fly at {} m above mean sea level (home {} m, {} m above home), \
                     below {HOME_ALT_MIN_M} m",
                    origin.alt + w.alt,
                    origin.alt,
                    w.alt
                );
            }
        }
    }
    Ok(())
}

/// Creates `dir` if it does not exist; an error if it exists and is not a directory.
fn ensure_dir(dir: &Path) -> Result<()> {
    if dir.exists() {
        if !dir.is_dir() {
            bail!("output {} exists and is not a directory", dir.display());
        }
        return Ok(());
    }
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create output directory {}", dir.display()))
}

/// Runs `nartplan export`.
pub fn run(args: &ExportArgs) -> Result<()> {
    let lm = load_mission(&args.mission)?;
    let (file, plan) = load_plan(&args.plan, &lm.mission)?;
    lm.mission.validate_plan(&plan).map_err(|e| {
        anyhow!(
            "{}: invalid plan: {}",
            args.plan.display(),
            crate::cmd::eval::describe_plan_error(&e, &lm.mission, &file, &plan)
        )
    })?;
    if !args.base_alt.is_finite() {
        bail!("--base-alt must be a number of metres");
    }
    if is_stdout(&args.output) {
        bail!("-o - (standard output) is not possible: export writes one file per UAV into a directory");
    }
    check_grid_latitude(&lm.mission, args.origin, args.origin_at)?;
    let all = waypoints(
        &lm.mission,
        &plan,
        args.origin,
        args.origin_at,
        args.base_alt,
    );
    check_altitudes(&all, args.origin, args.base_alt)?;
    ensure_dir(&args.output)?;
    let inputs: [&Path; 2] = [&args.mission, &args.plan];
    let file_of = |name: &str| match args.format {
        Format::Qgc => args.output.join(format!("{name}.plan")),
        Format::Wpl => args.output.join(format!("{name}.waypoints")),
    };
    // Every target checked before the first is written.
    for (name, _) in &all {
        check_target(&file_of(name), &inputs)?;
    }
    let mut report = String::new();
    for (name, wps) in &all {
        let path = file_of(name);
        let text = match args.format {
            Format::Qgc => format!(
                "{}\n",
                serde_json::to_string_pretty(&qgc_plan(args.origin, wps, args.firmware))?
            ),
            Format::Wpl => wpl_text(args.origin, wps),
        };
        write_output(&path, text.as_bytes(), &inputs)?;
        let _ = writeln!(
            report,
            "{}  {} waypoints at {} m above home",
            path.display(),
            wps.len(),
            wps.first().map_or(0.0, |w| w.alt)
        );
    }
    emit(&report)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn origin_parsing() {
        assert_eq!(
            parse_origin("38.7,-9.1").unwrap(),
            Origin {
                lat: 38.7,
                lon: -9.1,
                alt: 0.0
            }
        );
        assert_eq!(parse_origin("38.7, -9.1, 120").unwrap().alt, 120.0);
        assert!(parse_origin("91,0").unwrap_err().contains("latitude"));
        assert!(parse_origin("1").is_err());
        assert!(parse_origin("1,x").unwrap_err().contains("longitude"));
    }

    #[test]
    fn one_degree_of_latitude() {
        // A meridian degree centred on latitude phi is, on WGS84,
        // 111 132.954 - 559.822 cos 2phi + 1.175 cos 4phi metres (the
        // meridian arc series): 111 131.779 m at 45 N. Going that far north
        // from 44.5 N lands on 45.5 N within a few centimetres.
        let (lat, lon) = offset_wgs84(44.5, 7.0, 0.0, 111_131.779);
        assert!((lat - 45.5).abs() < 1e-6, "{lat}");
        assert!((lon - 7.0).abs() < 1e-12);
        // 1 km east at the equator: 1000 / 6378137 rad of longitude.
        let (lat, lon) = offset_wgs84(0.0, 0.0, 1000.0, 0.0);
        assert!(lat.abs() < 1e-12);
        assert!((lon - (1000.0f64 / 6_378_137.0).to_degrees()).abs() < 1e-10);
    }
}
