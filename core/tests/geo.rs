//! The geographic frame (`core/src/geo.rs`) against geographiclib's geodesics
//! on WGS84: a point placed `s` metres from the origin at azimuth `az` on the
//! grid lies within 0.1 m of geographiclib's direct geodesic, for `s` up to
//! 20 km, at several latitudes including 69 N, with and without rotation.

use geographiclib_rs::{DirectGeodesic, Geodesic, InverseGeodesic};
use nartplan_core::geo::GeoFrame;

const LATS: [f64; 6] = [0.0, 38.7369, -45.0, 60.0, 69.6492, 80.0];
const DISTANCES: [f64; 5] = [100.0, 1_000.0, 5_000.0, 10_000.0, 20_000.0];

/// Distance (m) between two points by geographiclib's inverse problem.
fn apart(g: &Geodesic, a: (f64, f64), b: (f64, f64)) -> f64 {
    let s: f64 = g.inverse(a.0, a.1, b.0, b.1);
    s
}

#[test]
fn tangent_plane_agrees_with_the_direct_geodesic_within_10_cm() {
    let g = Geodesic::wgs84();
    let mut worst: f64 = 0.0;
    for &lat in &LATS {
        for &rot in &[0.0, 25.0, -130.0] {
            let f = GeoFrame::new(lat, 18.9, rot, 0.0).unwrap();
            for &s in &DISTANCES {
                for k in 0..12 {
                    // Grid direction k * 30 deg clockwise from the grid's +y axis:
                    // azimuth (from true north at the origin) rot + k * 30.
                    let a = (k as f64 * 30.0).to_radians();
                    let (x, y) = (s * a.sin(), s * a.cos());
                    let azi = rot + k as f64 * 30.0;
                    let (lat2, lon2): (f64, f64) = g.direct(lat, 18.9, azi, s);
                    let ours = f.grid_to_latlon(x, y);
                    let d = apart(&g, ours, (lat2, lon2));
                    worst = worst.max(d);
                    assert!(
                        d < 0.1,
                        "lat {lat} rot {rot} s {s} azi {azi}: {d} m from the geodesic"
                    );
                    // And back: the geodesic's end point in grid metres.
                    let (bx, by) = f.latlon_to_grid(lat2, lon2);
                    let e = (bx - x).hypot(by - y);
                    assert!(e < 0.1, "lat {lat} s {s} azi {azi}: back {e} m off");
                }
            }
        }
    }
    println!("worst distance from the geodesic: {worst:.4} m");
    // The tangent plane shortens a distance s by about s^3 / (6 R^2):
    // 3.3 cm at 20 km; the worst case is of that order, not zero.
    assert!(worst > 0.005 && worst < 0.06, "worst {worst} m");
}

#[test]
fn short_distances_are_exact_to_a_millimetre() {
    // At 1 km the tangent plane and the geodesic differ by
    // s^3 / (6 R^2) = 4 micrometres.
    let g = Geodesic::wgs84();
    for &lat in &LATS {
        let f = GeoFrame::new(lat, -9.1427, 0.0, 0.0).unwrap();
        let (lat2, lon2): (f64, f64) = g.direct(lat, -9.1427, 45.0, 1_000.0);
        let s = 1_000.0 / 2f64.sqrt();
        let d = apart(&g, f.grid_to_latlon(s, s), (lat2, lon2));
        assert!(d < 0.001, "lat {lat}: {d} m");
    }
}

#[test]
fn cell_centres_are_half_a_cell_in() {
    // The centre of cell (0, 0) of 200 m cells is 100 m east and 100 m north
    // of the corner: 141.42 m at azimuth 45 deg.
    let g = Geodesic::wgs84();
    let f = GeoFrame::new(69.6492, 18.9553, 0.0, 0.0).unwrap();
    let c = f.cell_centre_latlon(0, 0, 200.0);
    let (lat2, lon2): (f64, f64) = g.direct(69.6492, 18.9553, 45.0, 200.0 / 2f64.sqrt());
    assert!(apart(&g, c, (lat2, lon2)) < 0.001);
}
