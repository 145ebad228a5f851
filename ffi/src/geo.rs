//! Where the grid lies on Earth, through the C ABI: the mission's geographic
//! frame (`nartplan_core::geo`: WGS84, the grid's corner `(0 m, 0 m)`, its
//! rotation and the home altitude) and the plan's paths as WGS84 waypoints
//! and as MAVLink `MISSION_ITEM_INT` items.
//!
//! Latitudes and longitudes are `double` (a `float` would round a position
//! to about a metre); they are the core's tangent-plane conversion
//! (`GeoFrame::cell_centre_latlon`), the same `nartplan export` uses, so the
//! CLI and the C library give the same coordinates for the same mission and
//! plan. Altitudes are relative to the home position, metres:
//! `base_alt_m + dz (uav_level)`, UAV `i` at level `i + 1` (SPEC 3), as
//! `nartplan export --base-alt` computes them. No function here allocates or
//! blocks; every one works in the `small` (bare-metal) build.

use crate::planner::{
    arg, configure, nart_planner, slice_out, with_planner_ref, write_out, BadArg,
};
use crate::session::{Refusal, SessionError};
use crate::status::*;
use nartplan_core::capacity::MAX_STEPS;

/// MAVLink `MAV_CMD_NAV_WAYPOINT`: the `command` of a waypoint item.
pub const NART_MAV_CMD_NAV_WAYPOINT: u16 = 16;
/// MAVLink `MAV_FRAME_GLOBAL_RELATIVE_ALT_INT`: the `frame` of an item whose
/// `x`, `y` are degrees * 1e7 and `z` metres above the home position.
pub const NART_MAV_FRAME_GLOBAL_RELATIVE_ALT_INT: u8 = 6;

/// A mission's geographic frame (`nart_planner_set_geo_frame`,
/// `nart_planner_geo_frame`), WGS84.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct nart_geo_frame {
    /// Latitude of the grid's corner `(0 m, 0 m)` (the outer corner of cell
    /// `(0, 0)`), degrees north.
    pub origin_lat_deg: f64,
    /// Longitude of that corner, degrees east.
    pub origin_lon_deg: f64,
    /// The grid's +y axis, degrees clockwise from true north (0: x east, y north).
    pub rotation_deg: f64,
    /// Altitude that waypoint altitudes are relative to (the home position),
    /// metres above mean sea level.
    pub home_alt_m: f64,
}

/// A point of a path on Earth (`nart_path_waypoints_wgs84`): the centre of a
/// cell, WGS84, and the UAV's altitude relative to the home position.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct nart_waypoint_wgs84 {
    /// Latitude, degrees north.
    pub lat_deg: f64,
    /// Longitude, degrees east.
    pub lon_deg: f64,
    /// Altitude above the home position, metres.
    pub alt_m: f64,
}

/// One waypoint as MAVLink's `MISSION_ITEM_INT` message (common.xml, id 73)
/// carries it, its fields in the order of `mavlink_mission_item_int_t`
/// (`nart_path_mission_items`). Not packed: 40 bytes with 2 of trailing
/// padding where MAVLink's packed struct has 38, so copy field by field
/// (e.g. into `mavlink_msg_mission_item_int_pack`), not with `memcpy`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct nart_mission_item_int {
    /// `param1`: hold time at the waypoint, seconds (0).
    pub param1: f32,
    /// `param2`: acceptance radius, metres (0: the autopilot's default).
    pub param2: f32,
    /// `param3`: pass radius, metres (0: through the waypoint).
    pub param3: f32,
    /// `param4`: yaw, degrees (NaN: the autopilot's default heading, as
    /// `nartplan export` writes it).
    pub param4: f32,
    /// `x`: latitude, degrees * 1e7, rounded half away from zero.
    pub x: i32,
    /// `y`: longitude, degrees * 1e7, rounded half away from zero.
    pub y: i32,
    /// `z`: altitude above the home position, metres.
    pub z: f32,
    /// `seq`: the item's index, 0 for the path's first cell (step 0).
    pub seq: u16,
    /// `command`: `MAV_CMD_NAV_WAYPOINT` (16).
    pub command: u16,
    /// `target_system`: 0 (the caller sets it).
    pub target_system: u8,
    /// `target_component`: 0 (the caller sets it).
    pub target_component: u8,
    /// `frame`: `MAV_FRAME_GLOBAL_RELATIVE_ALT_INT` (6).
    pub frame: u8,
    /// `current`: 1 for item 0, else 0.
    pub current: u8,
    /// `autocontinue`: 1.
    pub autocontinue: u8,
    /// `mission_type`: `MAV_MISSION_TYPE_MISSION` (0).
    pub mission_type: u8,
}

/// Degrees to MAVLink's `int32` degrees * 1e7: `round(deg * 1e7)`, half
/// away from zero, in `f64` (libm: the same on every target). `as`
/// saturates; |deg| <= 180 gives at most 1.8e9 < 2^31 anyway.
fn deg_e7(deg: f64) -> i32 {
    libm::round(deg * 1e7) as i32
}

/// Sets (replaces) the mission's geographic frame: the grid's corner
/// `(0 m, 0 m)` at `lat_deg`, `lon_deg` (WGS84, degrees), its +y axis
/// `rotation_deg` clockwise from true north, altitudes relative to
/// `home_alt_m` (metres above mean sea level). The next `nart_planner_build`
/// puts it in the mission, whose messages then carry it.
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`, `NART_OUT_OF_RANGE`
/// (a value not a finite number, |latitude| above 89.5, |longitude| above
/// 180, |rotation| above 360 degrees, |home altitude| above 100000 m; the
/// last error names it; the frame is left as it was). Back to "configuring".
/// Allocates nothing, does not block.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it was).
#[no_mangle]
pub unsafe extern "C" fn nart_planner_set_geo_frame(
    p: *mut nart_planner,
    lat_deg: f64,
    lon_deg: f64,
    rotation_deg: f64,
    home_alt_m: f64,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        configure(p, "nart_planner_set_geo_frame", Ok(()), |s, ()| {
            s.set_geo_frame(lat_deg, lon_deg, rotation_deg, home_alt_m)?;
            Ok(NART_OK)
        })
    }
}

/// Removes the geographic frame: the next build makes a mission without one.
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`. Back to "configuring".
/// Allocates nothing, does not block.
///
/// # Safety
/// As `nart_planner_set_geo_frame`.
#[no_mangle]
pub unsafe extern "C" fn nart_planner_clear_geo_frame(p: *mut nart_planner) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        configure(p, "nart_planner_clear_geo_frame", Ok(()), |s, ()| {
            s.clear_geo_frame();
            Ok(NART_OK)
        })
    }
}

/// Writes the geographic frame of the built (or loaded) mission to `*out`,
/// bit for bit as it was set or received.
///
/// Returns `NART_NULL_POINTER`, `NART_INVALID_HANDLE`, `NART_BAD_ALIGNMENT`,
/// `NART_WRONG_STATE` (no mission: build or load one first), `NART_NOT_FOUND`
/// (the mission has no frame; `*out` untouched). Allocates nothing, does not
/// block; may run concurrently with other readers of the same planner.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it
/// was); `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn nart_planner_geo_frame(
    p: *const nart_planner,
    out: *mut nart_geo_frame,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner_ref(p, "nart_planner_geo_frame", arg(out, "out"), |s, ()| {
            let f = s
                .mission()?
                .geo()
                .ok_or(SessionError::Refused(Refusal::NoGeoFrame))?;
            let v = nart_geo_frame {
                origin_lat_deg: f.origin_lat_deg,
                origin_lon_deg: f.origin_lon_deg,
                rotation_deg: f.rotation_deg,
                home_alt_m: f.home_alt_m,
            };
            // SAFETY: `out` is non-NULL and aligned; the caller promises it is writable.
            Ok(write_out(out, v))
        })
    }
}

/// Shared part of the two readers: the checks in the documented order, the
/// needed length, then `item(step, lat, lon, alt)` for every step into `out`.
///
/// # Safety
/// `p` as for every planner reader; `out` is NULL or valid for writing `cap`
/// values; `needed` is NULL or writable.
#[allow(clippy::too_many_arguments)]
unsafe fn read_geo_path<T>(
    function: &'static str,
    p: *const nart_planner,
    uav: usize,
    base_alt_m: f64,
    out: *mut T,
    cap: usize,
    needed: *mut usize,
    item: impl Fn(usize, f64, f64, f64) -> T,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        with_planner_ref(p, function, arg(needed, "needed"), |s, ()| {
            let path = s.geo_path(uav, base_alt_m)?;
            let n = path.cells.len();
            if cap < n {
                // SAFETY: `needed` is non-NULL, aligned and writable (caller contract).
                needed.write(n);
                return Ok(NART_BUFFER_TOO_SMALL);
            }
            // SAFETY: `out` is NULL or valid for `cap >= n` writes (caller
            // contract); a path has at most MAX_STEPS cells.
            let buf = slice_out(out, n, MAX_STEPS)
                .map_err(|b| BadArg::new(b.status(NART_BUFFER_TOO_SMALL), "out"))?;
            for (i, (slot, &c)) in buf.iter_mut().zip(path.cells).enumerate() {
                let (lat, lon) = path.latlon(c);
                *slot = item(i, lat, lon, path.alt_m);
            }
            // SAFETY: as above.
            needed.write(n);
            Ok(NART_OK)
        })
    }
}

/// Copies the current plan's path of UAV `uav` as WGS84 waypoints: per step
/// the latitude and longitude (degrees) of its cell's centre
/// `((x + 0.5) cell_m, (y + 0.5) cell_m)` in the mission's geographic frame,
/// and the altitude above the home position `base_alt_m + dz (uav_level)`
/// (metres; UAV `i` at level `i + 1`), the numbers `nartplan export` writes.
/// `out` has room for `cap` waypoints; the path's length goes to `*needed`.
/// Pass `out = NULL, cap = 0` to ask for the length.
///
/// Returns `NART_NULL_POINTER` (`p` or `needed` NULL, or `out` NULL with a
/// path to copy), `NART_INVALID_HANDLE`, `NART_WRONG_STATE` (no plan),
/// `NART_OUT_OF_RANGE` (`uav` >= the number of UAVs, or `base_alt_m` not a
/// finite number within -100000..=100000 m), `NART_NOT_FOUND` (the mission has no
/// geographic frame: `nart_planner_set_geo_frame` before the build),
/// `NART_BAD_ALIGNMENT`, `NART_BUFFER_TOO_SMALL` (`cap` below the length:
/// the length is written to `*needed`, `out` untouched). A path has at most
/// `NART_MAX_STEPS` cells. Allocates nothing, does not block; may run
/// concurrently with other readers of the same planner.
///
/// # Safety
/// `p` is NULL or a planner handle (live, or ended with its memory left as it
/// was); `out` is NULL or valid for writing `cap` values; `needed` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn nart_path_waypoints_wgs84(
    p: *const nart_planner,
    uav: usize,
    base_alt_m: f64,
    out: *mut nart_waypoint_wgs84,
    cap: usize,
    needed: *mut usize,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        read_geo_path(
            "nart_path_waypoints_wgs84",
            p,
            uav,
            base_alt_m,
            out,
            cap,
            needed,
            |_, lat, lon, alt| nart_waypoint_wgs84 {
                lat_deg: lat,
                lon_deg: lon,
                alt_m: alt,
            },
        )
    }
}

/// Copies the current plan's path of UAV `uav` as MAVLink mission items
/// (`MISSION_ITEM_INT`, one `MAV_CMD_NAV_WAYPOINT` per step), ready to upload
/// with the MAVLink mission protocol: `x` = latitude * 1e7 and `y` =
/// longitude * 1e7 (`int32`, rounded half away from zero) of the waypoints
/// of `nart_path_waypoints_wgs84`, `z` = their altitude (metres above home,
/// as `float`), `frame` = `MAV_FRAME_GLOBAL_RELATIVE_ALT_INT` (6), `command`
/// = `MAV_CMD_NAV_WAYPOINT` (16), `seq` = 0, 1, ... (step index), `current`
/// = 1 for item 0, `autocontinue` = 1, `mission_type` = 0, `param1..3` = 0,
/// `param4` = NaN (yaw: the autopilot's default), `target_system` and
/// `target_component` = 0 (set them before sending). The home position
/// (`home_alt_m` of the frame) is the vehicle's, not an item. Buffers,
/// lengths and statuses as `nart_path_waypoints_wgs84`.
///
/// # Safety
/// As `nart_path_waypoints_wgs84`.
#[no_mangle]
pub unsafe extern "C" fn nart_path_mission_items(
    p: *const nart_planner,
    uav: usize,
    base_alt_m: f64,
    out: *mut nart_mission_item_int,
    cap: usize,
    needed: *mut usize,
) -> nart_status {
    // SAFETY: forwarded caller contract.
    unsafe {
        read_geo_path(
            "nart_path_mission_items",
            p,
            uav,
            base_alt_m,
            out,
            cap,
            needed,
            |i, lat, lon, alt| {
                nart_mission_item_int {
                    param1: 0.0,
                    param2: 0.0,
                    param3: 0.0,
                    param4: f32::NAN,
                    x: deg_e7(lat),
                    y: deg_e7(lon),
                    z: alt as f32,
                    // A path has at most MAX_STEPS (<= 256) cells.
                    seq: i as u16,
                    command: NART_MAV_CMD_NAV_WAYPOINT,
                    target_system: 0,
                    target_component: 0,
                    frame: NART_MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
                    current: u8::from(i == 0),
                    autocontinue: 1,
                    mission_type: 0,
                }
            },
        )
    }
}

const _: () = assert!(MAX_STEPS <= u16::MAX as usize + 1);
const _: () = assert!(core::mem::size_of::<nart_mission_item_int>() == 40);

#[cfg(test)]
mod tests {
    use super::deg_e7;

    #[test]
    fn degrees_round_half_away_from_zero() {
        // 0.5e-7 degree steps land on .5 exactly only for dyadic values;
        // these are exact in binary: 2^-24 * 1e7 = 0.59604644775390625.
        assert_eq!(deg_e7(0.0), 0);
        assert_eq!(deg_e7(1.0), 10_000_000);
        assert_eq!(deg_e7(-1.0), -10_000_000);
        assert_eq!(deg_e7(2f64.powi(-24)), 1);
        assert_eq!(deg_e7(-(2f64.powi(-24))), -1);
        // 0.25e-7 * 2 = exactly half a unit: 1.5e-7 -> 2, -1.5e-7 -> -2
        // (1.5e-7 is not exact in binary, but 1.5e-7 * 1e7 rounds to 1.5).
        assert_eq!(1.5e-7 * 1e7, 1.5);
        assert_eq!(deg_e7(1.5e-7), 2);
        assert_eq!(deg_e7(-1.5e-7), -2);
        assert_eq!(deg_e7(180.0), 1_800_000_000);
        assert_eq!(deg_e7(-180.0), -1_800_000_000);
    }
}
