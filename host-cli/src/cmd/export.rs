//! `nartplan export`: one mission per UAV for ground-control software, as a
//! QGroundControl `.plan` file (JSON) or a MAVLink waypoint list
//! (`QGC WPL 110` text).
//!
//! Grid to WGS84: the mission's `[geo]` frame (FORMATS.md), or `--origin`,
//! which overrides the frame's origin and home altitude (the rotation is
//! the mission's, 0 without a frame). The origin is the grid corner (or,
//! for `--origin`, the grid's centre with `--origin-at centre`). The centre
//! of cell `(x, y)` lies at grid metres `((x + 0.5) cell_m, (y + 0.5) cell_m)`
//! from the corner (SPEC 2), turned by the frame's rotation into east and
//! north of the local tangent plane at the origin and placed on the WGS84
//! ellipsoid by the core's [`nartplan_core::geo`] (the same plane `nartplan
//! grid` rasterised the area in). Until this version export placed points
//! by the direct geodesic from the origin (an azimuthal equidistant map);
//! the two agree to `s^3 / (6 R^2)`: 0.35 mm at most over the 3.2 km of the
//! paper's environments, 3.3 cm at 20 km.
//!
//! Flown in step (`--cruise-speed V`): every step lasts `T = cell_m / V`
//! seconds, and each leg is flown at its length over `T` (a diagonal leg,
//! `sqrt(2) cell_m`, at `sqrt(2) V`), so that every UAV reaches step `s`'s
//! waypoint `s T` seconds after its step-0 waypoint. With `--max-speed`,
//! when a leg would need more, `T` grows for every UAV to
//! `longest leg / max speed`. A `MAV_CMD_DO_CHANGE_SPEED` (178, ground
//! speed) item goes before the first leg and before each leg whose speed
//! differs from the one before. The times count neither acceleration nor
//! the transit to the start cell. The energy model is not changed by the
//! speeds: SPEC 4's coefficients were measured at 10 m/s, so the plan's
//! energy estimate holds for legs flown near 10 m/s and is only indicative
//! at other speeds (a multirotor's energy per metre grows away from its
//! best-range speed).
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
use nartplan_core::geo::GeoFrame;
use nartplan_core::Mission;
use serde_json::{json, Value};

use crate::mission_file::load_mission;
use crate::output::{check_distinct, check_target, is_stdout, write_output};
use crate::plan_file::{agent_names, load_plan};
use crate::report::{emit, shown};

/// `MAV_CMD_NAV_WAYPOINT`.
pub const MAV_CMD_NAV_WAYPOINT: u16 = 16;
/// `MAV_CMD_DO_CHANGE_SPEED`: param 1 speed type (1 = ground speed), param 2 speed (m/s),
/// param 3 throttle (-1 = no change).
pub const MAV_CMD_DO_CHANGE_SPEED: u16 = 178;
/// `MAV_FRAME_MISSION`: the frame of commands that are not positions.
pub const MAV_FRAME_MISSION: u8 = 2;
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
        return Err(format!(
            "latitude {} is outside -90..90 degrees",
            shown(lat)
        ));
    }
    if !(-180.0..=180.0).contains(&lon) {
        return Err(format!(
            "longitude {} is outside -180..180 degrees",
            shown(lon)
        ));
    }
    check_home_alt(alt)?;
    Ok(Origin { lat, lon, alt })
}

/// Checks a home altitude (the ALT of `--origin`, a mission's `[geo]
/// home_alt_m`, `grid --home-alt`), metres above mean sea level, against
/// [`HOME_ALT_MIN_M`]..[`HOME_ALT_MAX_M`]; the error names the value and
/// the limits (the caller says where the value came from).
pub fn check_home_alt(alt: f64) -> Result<(), String> {
    if !(alt.is_finite() && (HOME_ALT_MIN_M..=HOME_ALT_MAX_M).contains(&alt)) {
        return Err(format!(
            "home altitude {} m is outside {HOME_ALT_MIN_M}..{HOME_ALT_MAX_M} m above mean sea level",
            shown(alt)
        ));
    }
    Ok(())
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
    /// optionally the home altitude in metres above mean sea level. Default:
    /// the mission's `[geo]` frame; given, it overrides the frame's origin.
    #[arg(long, value_name = "LAT,LON[,ALT]", value_parser = parse_origin, allow_hyphen_values = true)]
    pub origin: Option<Origin>,
    /// Which point of the grid `--origin` is.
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
    /// Fly in step: every step lasts `cell_m / M_S` seconds, each leg at
    /// its length over that time (diagonals faster by sqrt 2), written as
    /// `MAV_CMD_DO_CHANGE_SPEED` items. In [0.1, 1000] m/s.
    #[arg(long, value_name = "M_S")]
    pub cruise_speed: Option<f64>,
    /// Highest leg speed with `--cruise-speed`, m/s, in [0.1, 1000]: above it the step
    /// time grows for every UAV.
    #[arg(long, value_name = "M_S", requires = "cruise_speed")]
    pub max_speed: Option<f64>,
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

/// Every UAV's waypoints: `(agent name, waypoints)`, UAV 0 first. Cell
/// centres are at grid metres `((x + 0.5) cell_m - e0, (y + 0.5) cell_m - n0)`
/// from the frame's origin, `(e0, n0)` the origin's place on the grid
/// (`(0, 0)` for the corner).
pub fn waypoints(
    m: &Mission,
    plan: &nartplan_core::Plan,
    frame: &GeoFrame,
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
                    let (lat, lon) = frame.grid_to_latlon(
                        (x as f64 + 0.5) * cell_m - e0,
                        (y as f64 + 0.5) * cell_m - n0,
                    );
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

/// Leg speeds for flying in step: the step time, seconds, and for every UAV
/// the speed of each leg `k` (from waypoint `k` to `k + 1`), m/s.
#[derive(Clone, Debug, PartialEq)]
pub struct InStep {
    /// Duration of every step, seconds.
    pub step_s: f64,
    /// `speeds[u][k]`: UAV `u`'s speed from waypoint `k` to `k + 1`, m/s.
    pub speeds: Vec<Vec<f64>>,
}

/// The leg speeds of `--cruise-speed` / `--max-speed` (module docs): a leg
/// between 8-neighbour cells is `cell_m` or `sqrt(2) cell_m` long (SPEC 4).
pub fn in_step(
    m: &Mission,
    plan: &nartplan_core::Plan,
    cruise_m_s: f64,
    max_m_s: Option<f64>,
) -> InStep {
    let grid = m.grid();
    let cell_m = grid.cell_m() as f64;
    let lengths: Vec<Vec<f64>> = plan
        .paths
        .iter()
        .map(|p| {
            p.windows(2)
                .map(|w| {
                    let (a, b) = (grid.xy(w[0]), grid.xy(w[1]));
                    let (dx, dy) = (a.0 as f64 - b.0 as f64, a.1 as f64 - b.1 as f64);
                    dx.hypot(dy) * cell_m
                })
                .collect()
        })
        .collect();
    let longest = lengths.iter().flatten().fold(0.0f64, |a, &b| a.max(b));
    let mut step_s = cell_m / cruise_m_s;
    if let Some(vmax) = max_m_s {
        step_s = step_s.max(longest / vmax);
    }
    let speeds = lengths
        .iter()
        .map(|ls| ls.iter().map(|l| l / step_s).collect())
        .collect();
    InStep { step_s, speeds }
}

/// One item of an exported mission.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Item {
    /// Fly to a waypoint.
    Waypoint(Waypoint),
    /// `MAV_CMD_DO_CHANGE_SPEED` to this ground speed, m/s.
    Speed(f64),
}

/// The items of one UAV: its waypoints, with a speed change before the
/// first leg and before each leg whose speed differs from the previous one.
pub fn items(wps: &[Waypoint], speeds: Option<&[f64]>) -> Vec<Item> {
    let mut out = Vec::with_capacity(wps.len() + 1);
    let mut current: Option<f64> = None;
    for (k, w) in wps.iter().enumerate() {
        if let Some(v) = k.checked_sub(1).and_then(|j| speeds.and_then(|s| s.get(j))) {
            if current != Some(*v) {
                out.push(Item::Speed(*v));
                current = Some(*v);
            }
        }
        out.push(Item::Waypoint(*w));
    }
    out
}

/// A QGroundControl `.plan` document for one UAV; `cruise_m_s` is written
/// as its cruise and hover speed.
pub fn qgc_plan(home: Origin, items: &[Item], firmware: Firmware, cruise_m_s: f64) -> Value {
    let items: Vec<Value> = items
        .iter()
        .enumerate()
        .map(|(k, it)| match it {
            Item::Waypoint(w) => json!({
                "AMSLAltAboveTerrain": null,
                "Altitude": w.alt,
                "AltitudeMode": 1,
                "autoContinue": true,
                "command": MAV_CMD_NAV_WAYPOINT,
                "doJumpId": k + 1,
                "frame": MAV_FRAME_GLOBAL_RELATIVE_ALT,
                "params": [0, 0, 0, null, w.lat, w.lon, w.alt],
                "type": "SimpleItem"
            }),
            Item::Speed(v) => json!({
                "autoContinue": true,
                "command": MAV_CMD_DO_CHANGE_SPEED,
                "doJumpId": k + 1,
                "frame": MAV_FRAME_MISSION,
                "params": [1, v, -1, 0, 0, 0, 0],
                "type": "SimpleItem"
            }),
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
            "cruiseSpeed": cruise_m_s,
            "hoverSpeed": cruise_m_s,
            "globalPlanAltitudeMode": 1,
            "plannedHomePosition": [home.lat, home.lon, home.alt],
            "items": items
        }
    })
}

/// A `QGC WPL 110` waypoint list for one UAV: the home position as item 0
/// (absolute altitude), then its items (waypoints with altitudes relative
/// to home, speed changes).
pub fn wpl_text(home: Origin, items: &[Item]) -> String {
    let mut o = String::from("QGC WPL 110\n");
    let waypoint = |o: &mut String, k: usize, current: u8, frame: u8, w: Waypoint| {
        let _ = writeln!(
            o,
            "{k}\t{current}\t{frame}\t{MAV_CMD_NAV_WAYPOINT}\t0\t0\t0\t0\t{:.9}\t{:.9}\t{:.3}\t1",
            w.lat, w.lon, w.alt
        );
    };
    let h = Waypoint {
        lat: home.lat,
        lon: home.lon,
        alt: home.alt,
    };
    waypoint(&mut o, 0, 1, MAV_FRAME_GLOBAL, h);
    for (k, it) in items.iter().enumerate() {
        match it {
            Item::Waypoint(w) => waypoint(&mut o, k + 1, 0, MAV_FRAME_GLOBAL_RELATIVE_ALT, *w),
            Item::Speed(v) => {
                let _ = writeln!(
                    o,
                    "{}\t0\t{MAV_FRAME_MISSION}\t{MAV_CMD_DO_CHANGE_SPEED}\t1\t{v:.6}\t-1\t0\t0\t0\t0\t1",
                    k + 1
                );
            }
        }
    }
    o
}

/// Checks that the grid placed at `origin` stays within [`MAX_GRID_LAT_DEG`]
/// of latitude: every point of it lies within `D` metres of the origin (`D`
/// the distance to the farthest grid corner), so the rule is
/// `|LAT| + D / METRES_PER_DEG_LAT_MIN <= MAX_GRID_LAT_DEG`.
/// `what` names where the origin came from in the message (`--origin`, or
/// the mission's `[geo] origin`).
pub fn check_grid_latitude(
    m: &Mission,
    origin: Origin,
    origin_at: OriginAt,
    what: &str,
) -> Result<()> {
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
        // Printed rounded down, so the figure shown is itself accepted.
        let shown = (max_lat * 1e4).floor() / 1e4;
        bail!(
            "{what} latitude {} is too near a pole for this grid: it reaches {:.0} m from its origin, \
             and the grid must stay within {MAX_GRID_LAT_DEG} degrees of latitude \
             (|LAT| + {:.0} m / {METRES_PER_DEG_LAT_MIN} m per degree <= {MAX_GRID_LAT_DEG}), \
             so |LAT| must be at most {shown:.4} degrees",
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
        bail!(
            "--base-alt {} m is outside {REL_ALT_MIN_M}..{REL_ALT_MAX_M} m above home",
            shown(base_alt)
        );
    }
    for (name, wps) in all {
        for w in wps {
            if !(REL_ALT_MIN_M..=REL_ALT_MAX_M).contains(&w.alt) {
                bail!(
                    "{name} would fly at {} m above home (--base-alt plus its altitude level), \
                     outside {REL_ALT_MIN_M}..{REL_ALT_MAX_M} m",
                    shown(w.alt)
                );
            }
            if origin.alt + w.alt < HOME_ALT_MIN_M {
                bail!(
                    "{name} would fly at {} m above mean sea level (home {} m, {} m above home), \
                     below {HOME_ALT_MIN_M} m",
                    shown(origin.alt + w.alt),
                    shown(origin.alt),
                    shown(w.alt)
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
    // The pole rule first: it is stricter than the frame's own latitude limit
    // and says how far this grid may go.
    if let Some(o) = args.origin {
        check_grid_latitude(&lm.mission, o, args.origin_at, "--origin")?;
    }
    let (frame, home, origin_at) = frame_of(args, &lm.mission)?;
    if args.origin.is_none() {
        check_grid_latitude(&lm.mission, home, origin_at, "the mission's [geo] origin")?;
    }
    let timing = match args.cruise_speed {
        None => None,
        Some(v) => {
            check_speed("--cruise-speed", v)?;
            if let Some(vmax) = args.max_speed {
                check_speed("--max-speed", vmax)?;
            }
            Some(in_step(&lm.mission, &plan, v, args.max_speed))
        }
    };
    let all = waypoints(&lm.mission, &plan, &frame, origin_at, args.base_alt);
    check_altitudes(&all, home, args.base_alt)?;
    ensure_dir(&args.output)?;
    let inputs: [&Path; 2] = [&args.mission, &args.plan];
    let file_of = |name: &str| match args.format {
        Format::Qgc => args.output.join(format!("{name}.plan")),
        Format::Wpl => args.output.join(format!("{name}.waypoints")),
    };
    // Every target checked before the first is written, each against the
    // inputs and against the others (a symlink or hard link between two).
    let files: Vec<(String, PathBuf)> = all
        .iter()
        .map(|(name, _)| (format!("the {name} file"), file_of(name)))
        .collect();
    for (_, f) in &files {
        check_target(f, &inputs)?;
    }
    check_distinct(
        &files
            .iter()
            .map(|(n, f)| (n.as_str(), f.as_path()))
            .collect::<Vec<_>>(),
    )?;
    let cruise = args.cruise_speed.unwrap_or(SPEED_M_S);
    let mut report = String::new();
    for (u, (name, wps)) in all.iter().enumerate() {
        let speeds = timing
            .as_ref()
            .and_then(|t| t.speeds.get(u))
            .map(Vec::as_slice);
        let its = items(wps, speeds);
        let path = file_of(name);
        let text = match args.format {
            Format::Qgc => format!(
                "{}\n",
                serde_json::to_string_pretty(&qgc_plan(home, &its, args.firmware, cruise))?
            ),
            Format::Wpl => wpl_text(home, &its),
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
    if let Some(t) = &timing {
        let _ = writeln!(
            report,
            "in step: {:.3} s per step, leg speeds {:.3} to {:.3} m/s",
            t.step_s,
            t.speeds
                .iter()
                .flatten()
                .fold(f64::INFINITY, |a, &b| a.min(b)),
            t.speeds.iter().flatten().fold(0.0f64, |a, &b| a.max(b))
        );
    }
    emit(&report)
}

/// Slowest `--cruise-speed` / `--max-speed`, m/s: a leg's speed is written
/// with 6 decimals, and a speed that prints as 0 would stop the aircraft.
pub const MIN_SPEED_M_S: f64 = 0.1;
/// Fastest `--cruise-speed` / `--max-speed`, m/s.
pub const MAX_SPEED_M_S: f64 = 1000.0;

fn check_speed(what: &str, v: f64) -> Result<()> {
    if !(v.is_finite() && (MIN_SPEED_M_S..=MAX_SPEED_M_S).contains(&v)) {
        bail!(
            "{what} {}: a speed is a number of m/s in [{MIN_SPEED_M_S}, {MAX_SPEED_M_S}]",
            shown(v)
        );
    }
    Ok(())
}

/// The frame waypoints are placed in, the home position, and which grid
/// point the frame's origin is: `--origin` (with the mission's rotation, if
/// it has a frame), else the mission's `[geo]` frame (its corner).
pub fn frame_of(args: &ExportArgs, m: &Mission) -> Result<(GeoFrame, Origin, OriginAt)> {
    let rotation = m.geo().map_or(0.0, |g| g.rotation_deg);
    match (args.origin, m.geo()) {
        (Some(o), _) => {
            let f = GeoFrame::new(o.lat, o.lon, rotation, o.alt)
                .map_err(|e| anyhow!("--origin: {e}"))?;
            Ok((f, o, args.origin_at))
        }
        (None, Some(g)) => {
            if args.origin_at != OriginAt::Corner {
                bail!("--origin-at applies to --origin: the mission's [geo] origin is the grid corner");
            }
            check_home_alt(g.home_alt_m).map_err(|e| {
                anyhow!(
                    "{}: the mission's [geo] home_alt_m: {e}",
                    args.mission.display()
                )
            })?;
            let home = Origin {
                lat: g.origin_lat_deg,
                lon: g.origin_lon_deg,
                alt: g.home_alt_m,
            };
            Ok((g, home, OriginAt::Corner))
        }
        (None, None) => bail!(
            "{}: the mission has no [geo] frame: give --origin LAT,LON[,ALT] (or make the mission with `nartplan grid`)",
            args.mission.display()
        ),
    }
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

    fn frame(lat: f64, lon: f64, rot: f64) -> GeoFrame {
        GeoFrame::new(lat, lon, rot, 0.0).unwrap()
    }

    #[test]
    fn ten_kilometres_north_and_east() {
        // North along the meridian: the WGS84 meridian radius at 45 N is
        // M = a (1 - e^2) / (1 - e^2 sin^2 45)^1.5 = 6 367 381.8 m, so
        // 10 km is 10 000 / M rad = 0.0899817 degrees (the tangent plane's
        // s^3 / (6 R^2) = 4 mm is 4e-8 degrees).
        let (lat, lon) = frame(45.0, 7.0, 0.0).grid_to_latlon(0.0, 10_000.0);
        assert!((lat - 45.0899817).abs() < 1e-6, "{lat}");
        assert!((lon - 7.0).abs() < 1e-12, "{lon}");
        // 1 km east on the equator: 1000 / 6378137 rad of longitude.
        let (lat, lon) = frame(0.0, 0.0, 0.0).grid_to_latlon(1000.0, 0.0);
        assert!(lat.abs() < 1e-12);
        assert!((lon - (1000.0f64 / 6_378_137.0).to_degrees()).abs() < 1e-10);
        // Rotated by 90 degrees the grid's +y is east.
        let (lat, lon) = frame(0.0, 0.0, 90.0).grid_to_latlon(0.0, 1000.0);
        assert!(lat.abs() < 1e-9);
        assert!((lon - (1000.0f64 / 6_378_137.0).to_degrees()).abs() < 1e-9);
    }

    #[test]
    fn speed_items_before_changed_legs() {
        let w = |k: f64| Waypoint {
            lat: k,
            lon: 0.0,
            alt: 0.0,
        };
        let wps = [w(0.0), w(1.0), w(2.0), w(3.0)];
        let it = items(&wps, Some(&[10.0, 10.0, 14.0]));
        assert_eq!(
            it,
            vec![
                Item::Waypoint(w(0.0)),
                Item::Speed(10.0),
                Item::Waypoint(w(1.0)),
                Item::Waypoint(w(2.0)),
                Item::Speed(14.0),
                Item::Waypoint(w(3.0)),
            ]
        );
        assert_eq!(items(&wps, None).len(), 4);
    }
}
