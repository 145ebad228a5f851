//! Reading polygons: GeoJSON (RFC 7946, `[lon, lat]` positions) Polygon and
//! MultiPolygon geometries, bare or in a Feature or FeatureCollection, and
//! QGroundControl `.plan` files (`[lat, lon]` pairs): the polygon of a
//! Survey complex item, the inclusion geofences (polygons and circles), and
//! the exclusion geofences (polygons and circles) as no-fly zones.
//!
//! The area of a `.plan`: its survey polygons limited to (intersected with,
//! `geo`'s `BooleanOps`) the union of its inclusion geofences when it has
//! both; the survey polygons alone, or the inclusion geofences alone, when it
//! has only one kind. A geofence circle (`{"circle": {"center": [lat, lon],
//! "radius": m}, "inclusion": b}`) is taken as a polygon of
//! [`CIRCLE_VERTICES`] vertices placed on WGS84 geodesics from its centre:
//! around the circle for an exclusion (vertices at `r / cos(pi / n)`, so the
//! whole circle is no-fly), inside it for an inclusion (vertices at `r`, so
//! the area never passes the fence); its radius is at least
//! [`MIN_CIRCLE_RADIUS_M`] (1 cm) and at most [`MAX_CIRCLE_RADIUS_M`].
//!
//! Polygons stay in degrees here (`x` = longitude, `y` = latitude), each
//! checked by `geo`'s `Validation` (closed rings of 3 distinct points or
//! more, no self-intersection, holes inside the shell) and named by file and
//! feature in every error. A ring whose longitude jumps by more than 180
//! degrees from one vertex to the next crosses the antimeridian (or spans
//! more than half the globe): an error saying so, as RFC 7946 (section
//! 3.1.9) asks such a polygon to be split in two.

use std::path::Path;

use anyhow::{anyhow, bail, Result};
use geo::{BooleanOps, Coord, LineString, MultiPolygon, Polygon, Validation};
use geographiclib_rs::{DirectGeodesic, Geodesic};
use geojson::{GeoJson, Geometry, Value as GeoValue};
use serde_json::Value;

use crate::report::shown;

/// Vertices of the polygon that stands for a geofence circle.
pub const CIRCLE_VERTICES: usize = 72;

/// Smallest radius of a geofence circle, metres: 1 cm, the core's smallest
/// cell side ([`nartplan_core::grid::CELL_M_MIN`]), so a circle below it is
/// below the resolution of any grid. Far below it the circle cannot be drawn
/// at all: its vertices, `2 r sin(pi / 72) = 0.087 r` apart, are held in f64
/// degrees, whose steps are up to about 3e-9 m (a latitude near 90, a longitude
/// near 180), so at a few nanometres of radius they snap onto the same few
/// values and the ring crosses itself (`geo`'s `Validation`: a
/// "self-intersection"). At 1 cm they are some 3e5 such steps apart anywhere.
pub const MIN_CIRCLE_RADIUS_M: f64 = 0.01;

/// Largest radius of a geofence circle, metres (1000 km: far beyond any
/// geofence, and small enough for its polygon to stay a polygon in degrees).
pub const MAX_CIRCLE_RADIUS_M: f64 = 1.0e6;

/// Most polygon vertices of one map file (an area file, a `--no-fly` file,
/// a `.plan`): every ring's vertices (its positions, less the repeat of the
/// first at the end that closes a GeoJSON ring), and [`CIRCLE_VERTICES`]
/// per geofence circle. `geo`'s validity check of a polygon takes time growing
/// with the square of its vertices: 10,000 took 0.66 s, 20,000 3.2 s and
/// 40,000 10.6 s (release build, 2-core machine), so this keeps one file's
/// check within a few seconds.
pub const MAX_MAP_VERTICES: usize = 20_000;

/// Refuses a map file of more than [`MAX_MAP_VERTICES`] vertices, before
/// any of its polygons is checked.
fn check_vertex_count(n: usize, name: &str) -> Result<()> {
    if n > MAX_MAP_VERTICES {
        bail!(
            "{name}: {n} polygon vertices, more than the {MAX_MAP_VERTICES} one map file may hold \
             (checking a polygon takes time growing with the square of its vertices): \
             simplify the outline to at most {MAX_MAP_VERTICES} vertices \
             (e.g. QGIS's Simplify, `ogr2ogr -simplify TOLERANCE`, or mapshaper)"
        );
    }
    Ok(())
}

/// The vertices of a ring of `n` positions: the closing repeat of the
/// first is not one.
fn ring_vertices<T: PartialEq>(ring: &[T]) -> usize {
    match ring {
        [first, .., last] if first == last => ring.len() - 1,
        _ => ring.len(),
    }
}

/// The polygon vertices of a GeoJSON geometry, every ring's (other
/// geometries hold none; they are refused later).
fn geometry_vertices(g: &Geometry) -> usize {
    match &g.value {
        GeoValue::Polygon(rings) => rings.iter().map(|r| ring_vertices(r)).sum(),
        GeoValue::MultiPolygon(polys) => polys.iter().flatten().map(|r| ring_vertices(r)).sum(),
        GeoValue::GeometryCollection(gs) => gs.iter().map(geometry_vertices).sum(),
        _ => 0,
    }
}

/// The polygon vertices of a QGroundControl plan: its survey polygons,
/// geofence polygons and [`CIRCLE_VERTICES`] per geofence circle.
fn plan_vertices(v: &Value) -> usize {
    let len = |p: Option<&Value>| p.and_then(Value::as_array).map_or(0, |r| ring_vertices(r));
    let list = |key: &str| {
        v.pointer(key)
            .and_then(Value::as_array)
            .map(Vec::as_slice)
            .unwrap_or(&[])
    };
    let surveys: usize = list("/mission/items")
        .iter()
        .filter(|it| is_survey(it))
        .map(|it| {
            len(it
                .get("polygon")
                .or_else(|| it.pointer("/TransectStyleComplexItem/polygon")))
        })
        .sum();
    let fences: usize = list("/geoFence/polygons")
        .iter()
        .map(|f| len(f.get("polygon")))
        .sum();
    surveys + fences + list("/geoFence/circles").len() * CIRCLE_VERTICES
}

/// A polygon in degrees (`x` = longitude east, `y` = latitude north), with
/// where it came from for messages.
#[derive(Clone, Debug)]
pub struct NamedPolygon {
    /// E.g. `area.geojson feature 2`.
    pub name: String,
    /// The polygon; its holes are outside it.
    pub polygon: Polygon<f64>,
}

/// What a map file holds: the area's polygons and its no-fly polygons.
#[derive(Clone, Debug, Default)]
pub struct MapArea {
    /// The search area: the union of these.
    pub area: Vec<NamedPolygon>,
    /// No-fly zones given by the same file (a `.plan`'s exclusion geofences).
    pub no_fly: Vec<NamedPolygon>,
}

/// Reads a text file (the one place `grid` reads its inputs).
pub fn read_text(path: &Path, what: &str) -> Result<String> {
    crate::input::read_text(path, crate::input::MAP_FILE_MAX_BYTES, what)
}

/// Reads an area: a `.plan` file (by its extension, or by `"fileType": "Plan"`) or GeoJSON.
pub fn load_area(path: &Path) -> Result<MapArea> {
    let text = read_text(path, "area file")?;
    let name = path.display().to_string();
    let is_plan = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("plan"))
        || serde_json::from_str::<Value>(&text)
            .ok()
            .is_some_and(|v| v.get("fileType").and_then(Value::as_str) == Some("Plan"));
    let m = if is_plan {
        let v: Value = serde_json::from_str(&text).map_err(|e| anyhow!("{name}: not JSON: {e}"))?;
        plan_polygons(&v, &name)?
    } else {
        MapArea {
            area: geojson_polygons(&text, &name)?,
            no_fly: Vec::new(),
        }
    };
    if m.area.is_empty() {
        bail!("{name}: no area polygon found");
    }
    Ok(m)
}

/// Reads a no-fly file: GeoJSON polygons (every one is a no-fly zone).
pub fn load_no_fly(path: &Path) -> Result<Vec<NamedPolygon>> {
    let text = read_text(path, "no-fly file")?;
    let name = path.display().to_string();
    let v = geojson_polygons(&text, &name)?;
    if v.is_empty() {
        bail!("{name}: no polygon found");
    }
    Ok(v)
}

/// Every Polygon / MultiPolygon of a GeoJSON text; any other geometry is an error.
pub fn geojson_polygons(text: &str, name: &str) -> Result<Vec<NamedPolygon>> {
    let gj: GeoJson = text
        .parse()
        .map_err(|e| anyhow!("{name}: not GeoJSON: {e}"))?;
    let vertices = match &gj {
        GeoJson::Geometry(g) => geometry_vertices(g),
        GeoJson::Feature(f) => f.geometry.as_ref().map_or(0, geometry_vertices),
        GeoJson::FeatureCollection(fc) => fc
            .features
            .iter()
            .filter_map(|f| f.geometry.as_ref())
            .map(geometry_vertices)
            .sum(),
    };
    check_vertex_count(vertices, name)?;
    let mut out = Vec::new();
    match gj {
        GeoJson::Geometry(g) => geometry_polygons(&g, name, &mut out)?,
        GeoJson::Feature(f) => match &f.geometry {
            Some(g) => geometry_polygons(g, &format!("{name} feature 0"), &mut out)?,
            None => bail!("{name}: the feature has no geometry"),
        },
        GeoJson::FeatureCollection(fc) => {
            for (i, f) in fc.features.iter().enumerate() {
                let what = format!("{name} feature {i}");
                match &f.geometry {
                    Some(g) => geometry_polygons(g, &what, &mut out)?,
                    None => bail!("{what}: has no geometry"),
                }
            }
        }
    }
    Ok(out)
}

fn geometry_polygons(g: &Geometry, what: &str, out: &mut Vec<NamedPolygon>) -> Result<()> {
    match &g.value {
        GeoValue::Polygon(rings) => out.push(lonlat_polygon(rings, what)?),
        GeoValue::MultiPolygon(polys) => {
            for (k, rings) in polys.iter().enumerate() {
                out.push(lonlat_polygon(rings, &format!("{what} polygon {k}"))?);
            }
        }
        GeoValue::GeometryCollection(gs) => {
            for (k, g) in gs.iter().enumerate() {
                geometry_polygons(g, &format!("{what} geometry {k}"), out)?;
            }
        }
        other => bail!(
            "{what}: a {} is not a polygon (the area and no-fly zones are Polygon or MultiPolygon geometries)",
            other.type_name()
        ),
    }
    Ok(())
}

/// One position `[lon, lat]` (more numbers, e.g. an altitude, are ignored).
fn lonlat(p: &[f64], what: &str) -> Result<Coord<f64>> {
    if p.len() < 2 {
        bail!("{what}: a position needs [longitude, latitude], got {p:?}");
    }
    checked(p[1], p[0], what)
}

/// A checked coordinate from latitude and longitude in degrees.
fn checked(lat: f64, lon: f64, what: &str) -> Result<Coord<f64>> {
    if !lat.is_finite() || !(-90.0..=90.0).contains(&lat) {
        bail!("{what}: latitude {} is outside -90..90 degrees", shown(lat));
    }
    if !lon.is_finite() || !(-180.0..=180.0).contains(&lon) {
        bail!(
            "{what}: longitude {} is outside -180..180 degrees",
            shown(lon)
        );
    }
    Ok(Coord { x: lon, y: lat })
}

/// Refuses a ring whose longitude jumps by more than 180 degrees between
/// neighbouring vertices (the closing edge included): it crosses the
/// antimeridian, which a polygon in longitude and latitude cannot.
fn check_antimeridian(ring: &[Coord<f64>], what: &str) -> Result<()> {
    let n = ring.len();
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        if (b.x - a.x).abs() > 180.0 {
            bail!(
                "{what}: the ring's longitude jumps from {} to {} (vertices {i} and {}), more than 180 degrees: \
                 the polygon crosses the antimeridian (longitude 180), which is not supported; \
                 split it into one polygon east and one west of the antimeridian (RFC 7946, section 3.1.9)",
                a.x,
                b.x,
                (i + 1) % n
            );
        }
    }
    Ok(())
}

fn lonlat_polygon(rings: &[Vec<Vec<f64>>], what: &str) -> Result<NamedPolygon> {
    let mut ls = Vec::new();
    for ring in rings {
        let pts: Vec<Coord<f64>> = ring
            .iter()
            .map(|p| lonlat(p, what))
            .collect::<Result<_>>()?;
        check_antimeridian(&pts, what)?;
        ls.push(LineString::new(pts));
    }
    if ls.is_empty() {
        bail!("{what}: a polygon needs an outer ring");
    }
    let exterior = ls.remove(0);
    valid_polygon(Polygon::new(exterior, ls), what)
}

/// Checks a polygon with `geo`'s `Validation`.
fn valid_polygon(p: Polygon<f64>, what: &str) -> Result<NamedPolygon> {
    if let Err(e) = p.check_validation() {
        bail!("{what}: not a valid polygon: {e}");
    }
    Ok(NamedPolygon {
        name: what.to_string(),
        polygon: p,
    })
}

/// A QGroundControl `[[lat, lon], ...]` ring.
fn latlon_ring(v: &Value, what: &str) -> Result<Polygon<f64>> {
    let pts = v
        .as_array()
        .ok_or_else(|| anyhow!("{what}: `polygon` must be a list of [lat, lon]"))?;
    let mut ring = Vec::new();
    for p in pts {
        let pair: Option<(f64, f64)> = p.as_array().and_then(|a| {
            if a.len() >= 2 {
                Some((a[0].as_f64()?, a[1].as_f64()?))
            } else {
                None
            }
        });
        let (lat, lon) =
            pair.ok_or_else(|| anyhow!("{what}: a vertex must be [lat, lon], got {p}"))?;
        ring.push(checked(lat, lon, what)?);
    }
    check_antimeridian(&ring, what)?;
    Ok(Polygon::new(LineString::new(ring), Vec::new()))
}

/// A QGroundControl geofence circle `{"center": [lat, lon], "radius": m}`
/// as a polygon ([`CIRCLE_VERTICES`] vertices): around the circle when
/// `around` (an exclusion), inside it otherwise (an inclusion).
fn circle_polygon(c: &Value, around: bool, what: &str) -> Result<Polygon<f64>> {
    let centre = c
        .get("center")
        .and_then(Value::as_array)
        .and_then(|a| match a[..] {
            [ref lat, ref lon] => Some((lat.as_f64()?, lon.as_f64()?)),
            _ => None,
        })
        .ok_or_else(|| anyhow!("{what}: `center` must be [lat, lon] (two numbers)"))?;
    let centre = checked(centre.0, centre.1, &format!("{what}: centre"))?;
    let radius = c
        .get("radius")
        .and_then(Value::as_f64)
        .ok_or_else(|| anyhow!("{what}: `radius` must be a number of metres"))?;
    if !(radius.is_finite() && radius > 0.0 && radius <= MAX_CIRCLE_RADIUS_M) {
        bail!(
            "{what}: radius {} m must be above 0 and at most {MAX_CIRCLE_RADIUS_M} m",
            shown(radius)
        );
    }
    if radius < MIN_CIRCLE_RADIUS_M {
        bail!(
            "{what}: radius {} m is too small: a geofence circle needs at least {MIN_CIRCLE_RADIUS_M} m, \
             the smallest cell side of any grid (far below it, at a few nanometres, \
             its {CIRCLE_VERTICES}-vertex polygon collapses in degrees and crosses itself)",
            shown(radius)
        );
    }
    // A meridian degree is 110.57 to 111.69 km: 110 km is a bound from below.
    if centre.y.abs() + radius / 110_000.0 >= 90.0 {
        bail!("{what}: the circle of {radius} m around latitude {} reaches a pole, which is not supported", centre.y);
    }
    let n = CIRCLE_VERTICES;
    let r = if around {
        radius / (std::f64::consts::PI / n as f64).cos()
    } else {
        radius
    };
    let g = Geodesic::wgs84();
    let ring: Vec<Coord<f64>> = (0..n)
        .map(|k| {
            let (lat, lon) = g.direct(centre.y, centre.x, 360.0 * k as f64 / n as f64, r);
            Coord { x: lon, y: lat }
        })
        .collect();
    check_antimeridian(&ring, what)?;
    Ok(Polygon::new(LineString::new(ring), Vec::new()))
}

/// The union of `polys`, one polygon at a time (each valid by itself; a
/// multipolygon's parts may not overlap, so they are not passed together).
fn union_of(polys: &[NamedPolygon]) -> MultiPolygon<f64> {
    polys.iter().fold(MultiPolygon::new(Vec::new()), |acc, p| {
        acc.union(&MultiPolygon::new(vec![p.polygon.clone()]))
    })
}

/// Whether a `.plan` mission item is a survey (its polygon is area).
fn is_survey(it: &Value) -> bool {
    it.get("type").and_then(Value::as_str) == Some("ComplexItem")
        && it.get("complexItemType").and_then(Value::as_str) == Some("survey")
}

/// The polygons of a QGroundControl plan (module docs): the survey polygons
/// limited to the inclusion geofences (polygons and circles) make the area;
/// the exclusion geofences (polygons and circles) are no-fly.
pub fn plan_polygons(v: &Value, name: &str) -> Result<MapArea> {
    if v.get("fileType").and_then(Value::as_str) != Some("Plan") {
        bail!("{name}: not a QGroundControl plan (\"fileType\": \"Plan\" missing)");
    }
    check_vertex_count(plan_vertices(v), name)?;
    let mut surveys = Vec::new();
    let mut inclusion = Vec::new();
    let mut no_fly = Vec::new();
    let items = v
        .pointer("/mission/items")
        .and_then(Value::as_array)
        .map(Vec::as_slice)
        .unwrap_or(&[]);
    for (i, it) in items.iter().enumerate() {
        if !is_survey(it) {
            continue;
        }
        let what = format!("{name} mission item {i} (survey)");
        let poly = it
            .get("polygon")
            .or_else(|| it.pointer("/TransectStyleComplexItem/polygon"))
            .ok_or_else(|| anyhow!("{what}: has no `polygon`"))?;
        surveys.push(valid_polygon(latlon_ring(poly, &what)?, &what)?);
    }
    let list = |key: &str| {
        v.pointer(key)
            .and_then(Value::as_array)
            .map(Vec::as_slice)
            .unwrap_or(&[])
    };
    let kind = |inclusion: bool| if inclusion { "inclusion" } else { "exclusion" };
    for (i, f) in list("/geoFence/polygons").iter().enumerate() {
        let incl = f.get("inclusion").and_then(Value::as_bool).unwrap_or(true);
        let what = format!("{name} geofence polygon {i} ({})", kind(incl));
        let poly = f
            .get("polygon")
            .ok_or_else(|| anyhow!("{what}: has no `polygon`"))?;
        let p = valid_polygon(latlon_ring(poly, &what)?, &what)?;
        if incl {
            inclusion.push(p);
        } else {
            no_fly.push(p);
        }
    }
    for (i, f) in list("/geoFence/circles").iter().enumerate() {
        let incl = f.get("inclusion").and_then(Value::as_bool).unwrap_or(true);
        let what = format!("{name} geofence circle {i} ({})", kind(incl));
        let c = f
            .get("circle")
            .ok_or_else(|| anyhow!("{what}: has no `circle`"))?;
        let p = valid_polygon(circle_polygon(c, !incl, &what)?, &what)?;
        if incl {
            inclusion.push(p);
        } else {
            no_fly.push(p);
        }
    }
    let area = match (surveys.is_empty(), inclusion.is_empty()) {
        (true, true) => {
            bail!("{name}: no survey polygon and no inclusion geofence: no area to search")
        }
        (false, true) => surveys,
        (true, false) => inclusion,
        (false, false) => {
            let limited = union_of(&surveys).intersection(&union_of(&inclusion));
            if limited.0.is_empty() {
                bail!(
                    "{name}: the survey polygon lies outside every inclusion geofence: no area to search"
                );
            }
            let n = limited.0.len();
            limited
                .0
                .into_iter()
                .enumerate()
                .map(|(k, polygon)| NamedPolygon {
                    name: if n == 1 {
                        format!("{name} survey within the inclusion geofences")
                    } else {
                        format!("{name} survey within the inclusion geofences, part {k}")
                    },
                    polygon,
                })
                .collect()
        }
    };
    Ok(MapArea { area, no_fly })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_is_not_an_area() {
        let e = geojson_polygons(r#"{"type": "Point", "coordinates": [1, 2]}"#, "a.geojson")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("a.geojson") && e.contains("Point is not a polygon"),
            "{e}"
        );
    }

    #[test]
    fn the_smallest_circle_is_the_cores_smallest_cell() {
        assert_eq!(MIN_CIRCLE_RADIUS_M as f32, nartplan_core::grid::CELL_M_MIN);
    }

    /// A circle at the smallest radius is a valid polygon wherever a circle
    /// may lie: where f64 degrees are coarsest (longitude 180, latitude
    /// near 90) and at the pole limit.
    #[test]
    fn a_one_centimetre_circle_is_a_polygon_everywhere() {
        for (lat, lon) in [
            (0.0, 179.9),
            (0.0, -179.9),
            (89.99, 179.9),
            (-89.99, 0.0),
            (45.5, 10.3),
        ] {
            for around in [false, true] {
                let c = serde_json::json!({"center": [lat, lon], "radius": MIN_CIRCLE_RADIUS_M});
                let p = circle_polygon(&c, around, "c").unwrap();
                assert!(p.check_validation().is_ok(), "{lat} {lon} {around}");
            }
        }
    }

    #[test]
    fn a_bow_tie_is_refused() {
        let e = geojson_polygons(
            r#"{"type": "Polygon", "coordinates": [[[0,0],[1,1],[1,0],[0,1],[0,0]]]}"#,
            "b.geojson",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("self-intersection"), "{e}");
    }
}
