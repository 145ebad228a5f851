//! Placing the area on a grid: the frame and the valid cells.
//!
//! 1. The area's polygons are projected into the local tangent plane of its
//!    centroid (the core's [`GeoFrame`], rotated by `--rotation`) and their
//!    bounding box there gives the grid's corner `(0 m, 0 m)`.
//! 2. The frame is moved to that corner (its `[geo]` origin), and the
//!    polygons are projected again into the corner's own tangent plane, the
//!    one `export` uses to place waypoints; the corner is nudged until the
//!    bounding box starts at `(0, 0)` in it (north turns by about
//!    `dlon sin(lat)` from the centroid to the corner: 0.1 degree over 5 km at
//!    69 N, so this matters). Rasterising in the exported frame means a cell
//!    that was tested inside the area is flown where it was tested.
//! 3. The grid is the bounding box in cells of side `cell_m`; a cell is valid
//!    when its centre `((x + 0.5) cell_m, (y + 0.5) cell_m)` lies inside an
//!    area polygon (`Contains`: not in a hole, not on the edge) and touches no
//!    no-fly polygon (`Intersects`: the edge of a no-fly zone is no-fly).

use anyhow::{anyhow, bail, Result};
use geo::{BoundingRect, Centroid, Contains, Coord, Intersects, MapCoords, MultiPolygon, Point};
use nartplan_core::geo::GeoFrame;

use super::area::NamedPolygon;
use crate::report::shown;

/// A cell side: the metres the grid is made with (the mission file's `f32`,
/// as an `f64`) and the side as the user gave it (`--cell`, or what
/// `--footprint` makes), which every message shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellSide {
    /// The side the grid uses, metres: `given` rounded to `f32`.
    pub m: f64,
    /// The side as given, metres.
    pub given: f64,
}

impl CellSide {
    /// The side `given` metres, used as the mission file will hold it.
    pub fn new(given: f64) -> CellSide {
        CellSide {
            m: given as f32 as f64,
            given,
        }
    }

    /// The side for a message, as given: `0.01`, not its `f32`
    /// (`0.009999999776482582`).
    pub fn shown(&self) -> String {
        shown(self.given)
    }
}

/// A rasterised area.
#[derive(Clone, Debug)]
pub struct Raster {
    /// The grid's frame: its corner, rotation, home altitude.
    pub frame: GeoFrame,
    /// Width, cells.
    pub width: u16,
    /// Height, cells.
    pub height: u16,
    /// Side of a cell, metres: the mission's (`cell.m`) and as given.
    pub cell: CellSide,
    /// Valid cells by index `y * width + x`.
    pub valid: Vec<bool>,
    /// The area's extent in the frame, metres (east-ish, north-ish along the grid axes).
    pub extent_m: (f64, f64),
}

/// Projects a lon/lat polygon into the frame's grid metres.
fn project(frame: &GeoFrame, p: &geo::Polygon<f64>) -> geo::Polygon<f64> {
    p.map_coords(|c| {
        let (x, y) = frame.latlon_to_grid(c.y, c.x);
        Coord { x, y }
    })
}

/// Bounding box `(min x, min y, max x, max y)` of the area in a frame, metres.
fn bbox(frame: &GeoFrame, area: &[NamedPolygon]) -> Result<(f64, f64, f64, f64)> {
    let mp = MultiPolygon::new(area.iter().map(|p| project(frame, &p.polygon)).collect());
    let r = mp
        .bounding_rect()
        .ok_or_else(|| anyhow!("the area has no vertices"))?;
    Ok((r.min().x, r.min().y, r.max().x, r.max().y))
}

/// The frame of the grid covering `area` with its +y axis `rotation_deg`
/// clockwise from north: the corner `(0 m, 0 m)` at the bounding box's
/// minimum in the corner's own tangent plane; and the box's size, metres.
pub fn fit_frame(
    area: &[NamedPolygon],
    rotation_deg: f64,
    home_alt_m: f64,
) -> Result<(GeoFrame, f64, f64)> {
    let mp = MultiPolygon::new(area.iter().map(|p| p.polygon.clone()).collect());
    let c: Point<f64> = mp
        .centroid()
        .ok_or_else(|| anyhow!("the area has no extent"))?;
    let mut frame = GeoFrame::new(c.y(), c.x(), rotation_deg, home_alt_m)
        .map_err(|e| anyhow!("the area's centroid: {e}"))?;
    let mut b = bbox(&frame, area)?;
    // Move the origin to the box's minimum corner, re-project, repeat: each
    // pass shrinks the offset by about (extent / R), so 4 reach micrometres.
    for _ in 0..4 {
        let (lat, lon) = frame.grid_to_latlon(b.0, b.1);
        frame = GeoFrame::new(lat, lon, rotation_deg, home_alt_m)
            .map_err(|e| anyhow!("the grid's corner: {e}"))?;
        b = bbox(&frame, area)?;
    }
    // The origin as written to the mission file: rounded to 1e-10 degrees
    // (10 micrometres), so the file holds no digits of iteration noise.
    let round = |v: f64| (v * 1e10).round() / 1e10 + 0.0; // + 0.0: no -0.0
    let (lat, lon) = frame.grid_to_latlon(b.0, b.1);
    frame = GeoFrame::new(round(lat), round(lon), rotation_deg, home_alt_m)
        .map_err(|e| anyhow!("the grid's corner: {e}"))?;
    b = bbox(&frame, area)?;
    Ok((frame, b.2.max(0.0), b.3.max(0.0)))
}

/// The grid of cells of side `cell.m` over `area` minus `no_fly`, in the
/// frame of [`fit_frame`]. Errors (naming the side as given): more cells than
/// the core's capacity (naming the count, the limit and the smallest cell
/// side that fits), no valid cell.
pub fn rasterise(
    area: &[NamedPolygon],
    no_fly: &[NamedPolygon],
    rotation_deg: f64,
    home_alt_m: f64,
    cell: CellSide,
    max_cells: usize,
) -> Result<Raster> {
    let cell_m = cell.m;
    let (frame, w_m, h_m) = fit_frame(area, rotation_deg, home_alt_m)?;
    let cells =
        |side: f64| -> (f64, f64) { ((w_m / side).ceil().max(1.0), (h_m / side).ceil().max(1.0)) };
    let (w, h) = cells(cell_m);
    if w * h > max_cells as f64 {
        // The smallest side that fits: from sqrt(area / limit) upwards.
        let mut side = ((w_m * h_m) / max_cells as f64).sqrt().max(cell_m);
        for _ in 0..10_000 {
            let (a, b) = cells(side);
            if a * b <= max_cells as f64 {
                break;
            }
            side *= 1.001;
        }
        bail!(
            "the area's bounding box is {w_m:.0} m x {h_m:.0} m: cells of {} m make a {} x {} grid of {} cells, more than the capacity of {max_cells} cells (use a cell side of at least {:.1} m)",
            cell.shown(),
            shown(w),
            shown(h),
            shown(w * h),
            (side * 10.0).ceil() / 10.0
        );
    }
    let (width, height) = (w as u16, h as u16);
    let area_m: Vec<geo::Polygon<f64>> = area.iter().map(|p| project(&frame, &p.polygon)).collect();
    let no_fly_m: Vec<geo::Polygon<f64>> =
        no_fly.iter().map(|p| project(&frame, &p.polygon)).collect();
    let mut valid = Vec::with_capacity(width as usize * height as usize);
    for y in 0..height {
        for x in 0..width {
            let pt = Point::new((x as f64 + 0.5) * cell_m, (y as f64 + 0.5) * cell_m);
            let inside = area_m.iter().any(|p| p.contains(&pt));
            let barred = no_fly_m.iter().any(|p| p.intersects(&pt));
            valid.push(inside && !barred);
        }
    }
    if !valid.iter().any(|&v| v) {
        let zones: Vec<&str> = no_fly.iter().map(|p| p.name.as_str()).collect();
        bail!(
            "no cell centre of the {width} x {height} grid of {} m cells lies in the area{}: the mission would have no valid cell",
            cell.shown(),
            if zones.is_empty() {
                String::new()
            } else {
                format!(" outside the no-fly zones ({})", zones.join(", "))
            }
        );
    }
    Ok(Raster {
        frame,
        width,
        height,
        cell,
        valid,
        extent_m: (w_m, h_m),
    })
}
