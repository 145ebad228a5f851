//! Where the grid lies on Earth (SPEC 2's frame `{I}` placed on WGS84): the
//! geographic frame of a mission and the conversions between the grid's
//! metres and WGS84 latitude / longitude.
//!
//! A [`GeoFrame`] is the latitude and longitude of the grid's corner
//! `(0 m, 0 m)`, the grid's rotation (its +y axis, clockwise from true north
//! at the origin) and the home altitude. The grid's plane is the local
//! tangent plane (east, north, up) of the WGS84 ellipsoid at the origin:
//!
//! - grid metres `(x, y)` -> east / north `(e, n)` by the rotation
//!   `e = x cos r + y sin r`, `n = -x sin r + y cos r`;
//! - `(e, n)` -> the point of the ellipsoid surface whose tangent-plane
//!   coordinates are `(e, n, u)` (the `u` that puts it on the surface, found
//!   by a fixed number of Newton steps) -> latitude, longitude;
//! - back: latitude, longitude -> ECEF -> ENU, dropping `u`.
//!
//! Over a grid of 20 km this agrees with the direct geodesic (an azimuthal
//! equidistant map about the origin) to a few centimetres: the tangent plane
//! shortens a distance `s` by about `s^3 / (6 R^2)` (3.3 cm at 20 km). The
//! core's tests against geographiclib pin that (`core/tests/geo.rs`).
//!
//! Numbers are `f64`, unlike the planning core's `f32`: a degree of
//! latitude is 111 km, so `f32`'s 24 bits would round a position to about a
//! metre. The conversions use only `+ - * /`, `sqrt` and `libm`'s
//! trigonometry (a pure-Rust port of musl's, the same bits on every target),
//! and they take no part in planning, so plans stay bit-identical.
//!
//! Pure functions, no state, no panics: invalid frames are refused by
//! [`GeoFrame::new`] with a [`GeoError`] naming the value and its limit.

use crate::error::{Num, Past};

/// Semi-major axis of the WGS84 ellipsoid, metres.
pub const WGS84_A: f64 = 6_378_137.0;
/// Flattening of the WGS84 ellipsoid.
pub const WGS84_F: f64 = 1.0 / 298.257_223_563;
/// First eccentricity squared of WGS84, `f (2 - f)`.
pub const WGS84_E2: f64 = WGS84_F * (2.0 - WGS84_F);

/// Largest |latitude| of a frame's origin, degrees: east and north are
/// undefined at a pole, and near it a grid's rotation loses its meaning.
pub const MAX_ORIGIN_LAT_DEG: f64 = 89.5;
/// Largest |home altitude| of a frame, metres.
pub const MAX_HOME_ALT_M: f64 = 100_000.0;

/// Which value of a frame is out of range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GeoError {
    /// The origin's latitude (degrees) is not a number or outside `-limit..=limit`.
    Latitude {
        /// The value given, degrees.
        value: f64,
        /// The largest |latitude| accepted, degrees.
        limit: f64,
    },
    /// The origin's longitude (degrees) is not a number or outside `-180..=180`.
    Longitude {
        /// The value given, degrees.
        value: f64,
    },
    /// The rotation (degrees) is not a finite number in `-360..=360`.
    Rotation {
        /// The value given, degrees.
        value: f64,
    },
    /// The home altitude (metres) is not a number or outside `-limit..=limit`.
    HomeAltitude {
        /// The value given, metres.
        value: f64,
        /// The largest |altitude| accepted, metres.
        limit: f64,
    },
}

impl core::fmt::Display for GeoError {
    // Numbers through the core's 6-digit formatter (`error::Num`), as every
    // core error message: core's float formatting would add about 17 KB of
    // flash to the Cortex-M library.
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let n = |v: f64| Num(v as f32);
        // A value against the bound `limit` of its sign (`Past`: just past
        // it, it shows as `limit + d`; in f32, as every number of a message:
        // f64 arithmetic would link soft-float code on the Cortex-M4).
        let past = |v: f64, limit: f64| Past::new(v as f32, limit.copysign(v) as f32);
        match *self {
            GeoError::Latitude { value, limit } => write!(
                f,
                "origin latitude {} degrees is outside -{}..{} (no grid at a pole)",
                past(value, limit),
                n(limit),
                n(limit)
            ),
            GeoError::Longitude { value } => {
                write!(
                    f,
                    "origin longitude {} degrees is outside -180..180",
                    past(value, 180.0)
                )
            }
            GeoError::Rotation { value } => {
                write!(
                    f,
                    "rotation {} degrees is outside -360..360",
                    past(value, 360.0)
                )
            }
            GeoError::HomeAltitude { value, limit } => write!(
                f,
                "home altitude {} m is outside -{}..{}",
                past(value, limit),
                n(limit),
                n(limit)
            ),
        }
    }
}

/// A point on or above the WGS84 ellipsoid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geodetic {
    /// Latitude, degrees north.
    pub lat_deg: f64,
    /// Longitude, degrees east.
    pub lon_deg: f64,
    /// Height above the ellipsoid, metres.
    pub h_m: f64,
}

/// Earth-centred, Earth-fixed coordinates, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ecef {
    /// Towards latitude 0, longitude 0, metres.
    pub x: f64,
    /// Towards latitude 0, longitude 90 E, metres.
    pub y: f64,
    /// Towards the north pole, metres.
    pub z: f64,
}

/// Local tangent-plane coordinates about an origin, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Enu {
    /// East, metres.
    pub e: f64,
    /// North, metres.
    pub n: f64,
    /// Up (along the origin's ellipsoid normal), metres.
    pub u: f64,
}

/// Geodetic to ECEF on WGS84.
pub fn geodetic_to_ecef(p: Geodetic) -> Ecef {
    let (sl, cl) = (
        libm::sin(p.lat_deg.to_radians()),
        libm::cos(p.lat_deg.to_radians()),
    );
    let (so, co) = (
        libm::sin(p.lon_deg.to_radians()),
        libm::cos(p.lon_deg.to_radians()),
    );
    let n = WGS84_A / libm::sqrt(1.0 - WGS84_E2 * sl * sl);
    Ecef {
        x: (n + p.h_m) * cl * co,
        y: (n + p.h_m) * cl * so,
        z: (n * (1.0 - WGS84_E2) + p.h_m) * sl,
    }
}

/// ECEF to geodetic on WGS84: the latitude by the fixed-point iteration
/// `lat = atan2(z + e^2 N(lat) sin lat, p)` (contracting by about `e^2` per
/// step: 8 steps reach the last bit), the height by
/// `h = p cos lat + z sin lat - a sqrt(1 - e^2 sin^2 lat)`, which holds at
/// the poles too.
pub fn ecef_to_geodetic(p: Ecef) -> Geodetic {
    let r = libm::hypot(p.x, p.y);
    let lon = libm::atan2(p.y, p.x);
    let mut lat = libm::atan2(p.z, r * (1.0 - WGS84_E2));
    for _ in 0..8 {
        let s = libm::sin(lat);
        let n = WGS84_A / libm::sqrt(1.0 - WGS84_E2 * s * s);
        lat = libm::atan2(p.z + WGS84_E2 * n * s, r);
    }
    let (s, c) = (libm::sin(lat), libm::cos(lat));
    let h = r * c + p.z * s - WGS84_A * libm::sqrt(1.0 - WGS84_E2 * s * s);
    Geodetic {
        lat_deg: lat.to_degrees(),
        lon_deg: lon.to_degrees(),
        h_m: h,
    }
}

/// The ENU axes at `origin`: (east, north, up) unit vectors in ECEF.
fn enu_axes(origin: Geodetic) -> [[f64; 3]; 3] {
    let (sl, cl) = (
        libm::sin(origin.lat_deg.to_radians()),
        libm::cos(origin.lat_deg.to_radians()),
    );
    let (so, co) = (
        libm::sin(origin.lon_deg.to_radians()),
        libm::cos(origin.lon_deg.to_radians()),
    );
    [
        [-so, co, 0.0],
        [-sl * co, -sl * so, cl],
        [cl * co, cl * so, sl],
    ]
}

/// ECEF to the tangent plane at `origin`.
pub fn ecef_to_enu(origin: Geodetic, p: Ecef) -> Enu {
    let o = geodetic_to_ecef(origin);
    let d = [p.x - o.x, p.y - o.y, p.z - o.z];
    let [ea, na, ua] = enu_axes(origin);
    let dot = |a: [f64; 3]| a[0] * d[0] + a[1] * d[1] + a[2] * d[2];
    Enu {
        e: dot(ea),
        n: dot(na),
        u: dot(ua),
    }
}

/// The tangent plane at `origin` to ECEF.
pub fn enu_to_ecef(origin: Geodetic, p: Enu) -> Ecef {
    let o = geodetic_to_ecef(origin);
    let [ea, na, ua] = enu_axes(origin);
    let at = |o: f64, i: usize| o + ea[i] * p.e + na[i] * p.n + ua[i] * p.u;
    Ecef {
        x: at(o.x, 0),
        y: at(o.y, 1),
        z: at(o.z, 2),
    }
}

/// Where a mission's grid lies on Earth (the `[geo]` table of a mission file).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GeoFrame {
    /// Latitude of the grid's corner `(0 m, 0 m)` (the outer corner of cell
    /// `(0, 0)`), degrees north, WGS84.
    pub origin_lat_deg: f64,
    /// Longitude of that corner, degrees east, WGS84.
    pub origin_lon_deg: f64,
    /// The grid's +y axis, degrees clockwise from true north at the origin
    /// (0: x east, y north).
    pub rotation_deg: f64,
    /// Altitude that the mission's altitudes are relative to, metres (above
    /// mean sea level, as ground-control software takes a home position).
    pub home_alt_m: f64,
}

/// A [`GeoFrame`] kept as the bits of its four `f64`s in `u32` halves, so a
/// structure that holds one (the [`Mission`](crate::Mission)) needs only
/// 4-byte alignment: an 8-aligned mission makes the C library's in-place
/// initialisers build larger temporaries on a Cortex-M4's stack.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StoredFrame([u32; 8]);

impl From<GeoFrame> for StoredFrame {
    fn from(f: GeoFrame) -> StoredFrame {
        let mut w = [0u32; 8];
        for (k, v) in [
            f.origin_lat_deg,
            f.origin_lon_deg,
            f.rotation_deg,
            f.home_alt_m,
        ]
        .iter()
        .enumerate()
        {
            let b = v.to_bits();
            w[2 * k] = b as u32;
            w[2 * k + 1] = (b >> 32) as u32;
        }
        StoredFrame(w)
    }
}

impl StoredFrame {
    /// The frame, bit for bit as it was stored.
    pub fn frame(self) -> GeoFrame {
        let v = |k: usize| {
            f64::from_bits(u64::from(self.0[2 * k]) | (u64::from(self.0[2 * k + 1]) << 32))
        };
        GeoFrame {
            origin_lat_deg: v(0),
            origin_lon_deg: v(1),
            rotation_deg: v(2),
            home_alt_m: v(3),
        }
    }
}

impl GeoFrame {
    /// A checked frame: latitude within [`MAX_ORIGIN_LAT_DEG`], longitude
    /// within 180, rotation within 360 degrees, home altitude within
    /// [`MAX_HOME_ALT_M`], all finite.
    pub fn new(
        origin_lat_deg: f64,
        origin_lon_deg: f64,
        rotation_deg: f64,
        home_alt_m: f64,
    ) -> Result<GeoFrame, GeoError> {
        let within = |v: f64, l: f64| v.is_finite() && (-l..=l).contains(&v);
        if !within(origin_lat_deg, MAX_ORIGIN_LAT_DEG) {
            return Err(GeoError::Latitude {
                value: origin_lat_deg,
                limit: MAX_ORIGIN_LAT_DEG,
            });
        }
        if !within(origin_lon_deg, 180.0) {
            return Err(GeoError::Longitude {
                value: origin_lon_deg,
            });
        }
        if !within(rotation_deg, 360.0) {
            return Err(GeoError::Rotation {
                value: rotation_deg,
            });
        }
        if !within(home_alt_m, MAX_HOME_ALT_M) {
            return Err(GeoError::HomeAltitude {
                value: home_alt_m,
                limit: MAX_HOME_ALT_M,
            });
        }
        Ok(GeoFrame {
            origin_lat_deg,
            origin_lon_deg,
            rotation_deg,
            home_alt_m,
        })
    }

    /// The origin on the ellipsoid surface (height 0).
    pub fn origin(&self) -> Geodetic {
        Geodetic {
            lat_deg: self.origin_lat_deg,
            lon_deg: self.origin_lon_deg,
            h_m: 0.0,
        }
    }

    /// Grid metres `(x, y)` to east / north metres of the origin's tangent plane.
    pub fn grid_to_en(&self, x_m: f64, y_m: f64) -> (f64, f64) {
        let r = self.rotation_deg.to_radians();
        let (s, c) = (libm::sin(r), libm::cos(r));
        (x_m * c + y_m * s, -x_m * s + y_m * c)
    }

    /// East / north metres of the origin's tangent plane to grid metres `(x, y)`.
    pub fn en_to_grid(&self, e_m: f64, n_m: f64) -> (f64, f64) {
        let r = self.rotation_deg.to_radians();
        let (s, c) = (libm::sin(r), libm::cos(r));
        (e_m * c - n_m * s, e_m * s + n_m * c)
    }

    /// Latitude and longitude (degrees) of the ellipsoid point at grid metres
    /// `(x, y)`: the surface point whose tangent-plane coordinates are
    /// `(e, n, u)`, `u` found by Newton steps on its height (each step
    /// shrinks the height error by about `d^2 / R^2`; 4 are exact to far
    /// below a millimetre for any grid the core can hold).
    pub fn grid_to_latlon(&self, x_m: f64, y_m: f64) -> (f64, f64) {
        let (e, n) = self.grid_to_en(x_m, y_m);
        let o = self.origin();
        let mut u = 0.0;
        let mut g = ecef_to_geodetic(enu_to_ecef(o, Enu { e, n, u }));
        for _ in 0..4 {
            u -= g.h_m;
            g = ecef_to_geodetic(enu_to_ecef(o, Enu { e, n, u }));
        }
        (g.lat_deg, g.lon_deg)
    }

    /// Grid metres `(x, y)` of the ellipsoid point at `lat_deg`, `lon_deg`
    /// (its tangent-plane east / north, rotated into the grid).
    pub fn latlon_to_grid(&self, lat_deg: f64, lon_deg: f64) -> (f64, f64) {
        let p = geodetic_to_ecef(Geodetic {
            lat_deg,
            lon_deg,
            h_m: 0.0,
        });
        let enu = ecef_to_enu(self.origin(), p);
        self.en_to_grid(enu.e, enu.n)
    }

    /// Latitude and longitude (degrees) of the centre of cell `(x, y)` of a
    /// grid of `cell_m`-metre cells: grid metres `((x + 0.5) cell_m, (y + 0.5) cell_m)` (SPEC 2).
    pub fn cell_centre_latlon(&self, x: u16, y: u16, cell_m: f64) -> (f64, f64) {
        self.grid_to_latlon((x as f64 + 0.5) * cell_m, (y as f64 + 0.5) * cell_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ecef_of_known_points() {
        // On the equator at longitude 0 the point is (a, 0, 0); at the north
        // pole z = b = a (1 - f).
        let p = geodetic_to_ecef(Geodetic {
            lat_deg: 0.0,
            lon_deg: 0.0,
            h_m: 0.0,
        });
        assert!((p.x - WGS84_A).abs() < 1e-6 && p.y.abs() < 1e-6 && p.z.abs() < 1e-6);
        let p = geodetic_to_ecef(Geodetic {
            lat_deg: 90.0,
            lon_deg: 0.0,
            h_m: 10.0,
        });
        assert!(
            (p.z - (WGS84_A * (1.0 - WGS84_F) + 10.0)).abs() < 1e-6,
            "{p:?}"
        );
        let g = ecef_to_geodetic(p);
        assert!((g.lat_deg - 90.0).abs() < 1e-9 && (g.h_m - 10.0).abs() < 1e-6);
    }

    #[test]
    fn round_trips() {
        for &(lat, lon, h) in &[
            (38.7, -9.1, 120.0),
            (69.6, 18.9, 0.0),
            (-33.9, 151.2, -20.0),
        ] {
            let g = ecef_to_geodetic(geodetic_to_ecef(Geodetic {
                lat_deg: lat,
                lon_deg: lon,
                h_m: h,
            }));
            assert!((g.lat_deg - lat).abs() < 1e-11, "{g:?}");
            assert!((g.lon_deg - lon).abs() < 1e-11, "{g:?}");
            assert!((g.h_m - h).abs() < 1e-6, "{g:?}");
            let f = GeoFrame::new(lat, lon, 30.0, 0.0).unwrap();
            let (a, b) = f.grid_to_latlon(1234.0, -5678.0);
            let (x, y) = f.latlon_to_grid(a, b);
            assert!(
                (x - 1234.0).abs() < 1e-6 && (y + 5678.0).abs() < 1e-6,
                "{x} {y}"
            );
        }
    }

    #[test]
    fn rotation_turns_the_y_axis_clockwise() {
        // Rotation 90: +y points east, +x points south.
        let f = GeoFrame::new(10.0, 20.0, 90.0, 0.0).unwrap();
        let (e, n) = f.grid_to_en(0.0, 1.0);
        assert!((e - 1.0).abs() < 1e-12 && n.abs() < 1e-12);
        let (e, n) = f.grid_to_en(1.0, 0.0);
        assert!(e.abs() < 1e-12 && (n + 1.0).abs() < 1e-12);
    }

    #[test]
    fn bad_frames_are_named() {
        assert_eq!(
            GeoFrame::new(90.0, 0.0, 0.0, 0.0),
            Err(GeoError::Latitude {
                value: 90.0,
                limit: MAX_ORIGIN_LAT_DEG
            })
        );
        assert!(matches!(
            GeoFrame::new(0.0, 181.0, 0.0, 0.0),
            Err(GeoError::Longitude { .. })
        ));
        assert!(matches!(
            GeoFrame::new(0.0, 0.0, f64::NAN, 0.0),
            Err(GeoError::Rotation { .. })
        ));
        assert!(matches!(
            GeoFrame::new(0.0, 0.0, 0.0, 1e9),
            Err(GeoError::HomeAltitude { .. })
        ));
    }
}
