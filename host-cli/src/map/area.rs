//! Reading polygons: GeoJSON (RFC 7946, `[lon, lat]` positions) Polygon and
//! MultiPolygon geometries, bare or in a Feature or FeatureCollection, and
//! QGroundControl `.plan` files (`[lat, lon]` pairs): the polygon of a
//! Survey complex item, the inclusion geofences, and the exclusion geofences
//! as no-fly zones.
//!
//! Polygons stay in degrees here (`x` = longitude, `y` = latitude), each
//! checked by `geo`'s `Validation` (closed rings of 3 distinct points or
//! more, no self-intersection, holes inside the shell) and named by file and
//! feature in every error.

use std::path::Path;

use anyhow::{anyhow, bail, Result};
use geo::{Coord, LineString, Polygon, Validation};
use geojson::{GeoJson, Geometry, Value as GeoValue};
use serde_json::Value;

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
        bail!("{what}: latitude {lat} is outside -90..90 degrees");
    }
    if !lon.is_finite() || !(-180.0..=180.0).contains(&lon) {
        bail!("{what}: longitude {lon} is outside -180..180 degrees");
    }
    Ok(Coord { x: lon, y: lat })
}

fn lonlat_polygon(rings: &[Vec<Vec<f64>>], what: &str) -> Result<NamedPolygon> {
    let mut ls = Vec::new();
    for ring in rings {
        let pts: Result<Vec<Coord<f64>>> = ring.iter().map(|p| lonlat(p, what)).collect();
        ls.push(LineString::new(pts?));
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
    Ok(Polygon::new(LineString::new(ring), Vec::new()))
}

/// The polygons of a QGroundControl plan: every Survey item's polygon and
/// every inclusion geofence make the area; the exclusion geofences are no-fly.
pub fn plan_polygons(v: &Value, name: &str) -> Result<MapArea> {
    if v.get("fileType").and_then(Value::as_str) != Some("Plan") {
        bail!("{name}: not a QGroundControl plan (\"fileType\": \"Plan\" missing)");
    }
    let mut m = MapArea::default();
    let items = v
        .pointer("/mission/items")
        .and_then(Value::as_array)
        .map(Vec::as_slice)
        .unwrap_or(&[]);
    for (i, it) in items.iter().enumerate() {
        let is_survey = it.get("type").and_then(Value::as_str) == Some("ComplexItem")
            && it.get("complexItemType").and_then(Value::as_str) == Some("survey");
        if !is_survey {
            continue;
        }
        let what = format!("{name} mission item {i} (survey)");
        let poly = it
            .get("polygon")
            .or_else(|| it.pointer("/TransectStyleComplexItem/polygon"))
            .ok_or_else(|| anyhow!("{what}: has no `polygon`"))?;
        m.area
            .push(valid_polygon(latlon_ring(poly, &what)?, &what)?);
    }
    let fences = v
        .pointer("/geoFence/polygons")
        .and_then(Value::as_array)
        .map(Vec::as_slice)
        .unwrap_or(&[]);
    for (i, f) in fences.iter().enumerate() {
        let inclusion = f.get("inclusion").and_then(Value::as_bool).unwrap_or(true);
        let what = format!(
            "{name} geofence polygon {i} ({})",
            if inclusion { "inclusion" } else { "exclusion" }
        );
        let poly = f
            .get("polygon")
            .ok_or_else(|| anyhow!("{what}: has no `polygon`"))?;
        let p = valid_polygon(latlon_ring(poly, &what)?, &what)?;
        if inclusion {
            m.area.push(p);
        } else {
            m.no_fly.push(p);
        }
    }
    if m.area.is_empty() {
        bail!("{name}: no survey polygon and no inclusion geofence: no area to search");
    }
    Ok(m)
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
