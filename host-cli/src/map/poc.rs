//! A POC map from point features: each GeoJSON Point with properties
//! `weight` (relative, default 1) and `sigma_m` (metres, required) is an
//! isotropic Gaussian centred there. In the mission file's cell units
//! (`poc.components`, density taken at cell centres, a cell's centre at its
//! index: `nartplan_core::poc::gaussian_mixture`) a point at grid metres
//! `(X, Y)` is the component `x = X / cell_m - 0.5`, `y = Y / cell_m - 0.5`,
//! `sigma = sigma_m / cell_m`; the weights carry over unchanged, since every
//! component's density is scaled by the same `cell_m^2`.

use std::path::Path;

use anyhow::{anyhow, bail, Result};
use geojson::{GeoJson, Value as GeoValue};
use nartplan_core::geo::GeoFrame;
use nartplan_core::poc::{
    gaussian_mixture, Gaussian, CENTRE_MAX, SIGMA_MAX, SIGMA_MIN, WEIGHT_MAX,
};
use nartplan_core::{Error, Grid, MAX_CELLS};

use super::area::read_text;
use super::raster::CellSide;
use crate::report::{decimal, shown, shown_f32};

/// Most point features of one `--poc` file: one Gaussian component per
/// cell of the core's capacity ([`nartplan_core::MAX_CELLS`]), what a
/// mission file's size limit allows for
/// ([`crate::input::MISSION_BYTES_PER_CELL`] per cell: a `poc.values`
/// entry or a component). The core itself bounds neither; the C API's
/// `NART_MAX_GAUSSIANS` (8) bounds only `nart_planner_set_poc_gaussians`,
/// not a mission file (a mission reaches the aircraft as its POC map).
pub const MAX_POC_POINTS: usize = nartplan_core::MAX_CELLS;

/// One Gaussian in metres of the grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointSource {
    /// Longitude of the point as the file gives it, degrees.
    pub lon: f64,
    /// Latitude of the point as the file gives it, degrees.
    pub lat: f64,
    /// Centre, grid metres from the corner.
    pub x_m: f64,
    /// Centre, grid metres from the corner.
    pub y_m: f64,
    /// Standard deviation, metres.
    pub sigma_m: f64,
    /// Relative weight.
    pub weight: f64,
}

impl PointSource {
    /// The component in cell-index units of `cell_m`-metre cells.
    pub fn in_cells(&self, cell_m: f64) -> Gaussian {
        Gaussian {
            x: (self.x_m / cell_m - 0.5) as f32,
            y: (self.y_m / cell_m - 0.5) as f32,
            sigma: (self.sigma_m / cell_m) as f32,
            weight: self.weight as f32,
        }
    }
}

/// The components of `points` (read from `name` by [`load_points`], point
/// `i` from feature `i`) in cells of side `cell.m`, each checked against
/// the core's ranges (`nartplan_core::poc::check_components`, the same `f32`
/// tests in the same order), so that a field out of range is named as the
/// user wrote it: the feature, and its `sigma_m` with the range in metres on
/// this grid ([`SIGMA_MIN`]..=[`SIGMA_MAX`] cells), its `weight` with the
/// range `0..=`[`WEIGHT_MAX`], or its position with the [`CENTRE_MAX`]
/// cells a centre may lie from cell `(0, 0)`. The grid is named by its side
/// as given.
pub fn components(points: &[PointSource], cell: CellSide, name: &str) -> Result<Vec<Gaussian>> {
    let cell_m = cell.m;
    let (lo, hi) = (decimal(SIGMA_MIN), decimal(SIGMA_MAX));
    let cell_d = decimal(cell_m as f32);
    let grid = cell.shown();
    // The bounds in metres, shown to f32 precision (0.0333, not 0.033299999999999996).
    let metres = |cells: f64| shown(decimal((cells * cell_d) as f32));
    let mut out = Vec::with_capacity(points.len());
    for (i, q) in points.iter().enumerate() {
        let g = q.in_cells(cell_m);
        let what = format!("{name} feature {i}");
        let sigma_out = if g.sigma < SIGMA_MIN {
            Some(("below", lo))
        } else if g.sigma > SIGMA_MAX {
            Some(("above", hi))
        } else {
            None
        };
        if let Some((side, bound)) = sigma_out {
            bail!(
                "{what}: sigma_m {} m is {side} {} m ({} cells of the {} m grid): \
                 sigma_m must be in {}..{} m on this grid",
                shown(q.sigma_m),
                metres(bound),
                shown(bound),
                grid,
                metres(lo),
                metres(hi)
            );
        }
        // `load_points` refused a negative weight; the core's upper bound, on the f32.
        if g.weight > WEIGHT_MAX {
            bail!(
                "{what}: weight {} is above {}: weight must be in 0..{} \
                 (weights are relative: scale every point's down by the same factor)",
                shown(q.weight),
                shown_f32(WEIGHT_MAX),
                shown_f32(WEIGHT_MAX)
            );
        }
        if !(g.x.abs() <= CENTRE_MAX && g.y.abs() <= CENTRE_MAX) {
            bail!(
                "{what}: the point at [{}, {}] (lon, lat) lies more than {} cells \
                 ({} m on the {} m grid) from the centre of cell (0, 0) along a grid axis, \
                 farther than a component's centre may be: give points near the area",
                shown(q.lon),
                shown(q.lat),
                shown_f32(CENTRE_MAX),
                metres(decimal(CENTRE_MAX)),
                grid
            );
        }
        out.push(g);
    }
    Ok(out)
}

/// Checks that every component of `comps` (from `points`, read from `name`,
/// by [`components`]) with a positive weight adds something to a valid cell
/// of `grid`, by the core's own test (`nartplan_core::poc::gaussian_mixture`:
/// the density at some valid cell centre is above 0 in `f32`), so that a
/// point too far from every valid cell for its spread is named as the user
/// wrote it: the feature, its position (lon, lat) and its `sigma_m`, on
/// the grid of side `cell` as given. Any other error of the mixture is left
/// to the mission's own build to name; `grid` asks this only when that build
/// fails.
pub fn check_reach(
    points: &[PointSource],
    comps: &[Gaussian],
    grid: &Grid,
    name: &str,
    cell: CellSide,
) -> Result<()> {
    let mut scratch = Box::new([0.0f32; MAX_CELLS]);
    // The total only scales the map, after the test: 1 is as good as any.
    match gaussian_mixture(grid, comps, 1.0, &mut scratch) {
        Err(Error::ComponentOffGrid { component, .. }) => {
            let i = usize::from(component);
            let Some(q) = points.get(i) else {
                return Ok(());
            };
            bail!(
                "{name} feature {i}: the point at [{}, {}] (lon, lat) with sigma_m {} m \
                 contributes nothing to the grid: it is too far from every valid cell centre \
                 of the {} m grid for its sigma_m (the POC is taken at cell centres): \
                 give a larger sigma_m, or a point nearer a valid cell",
                shown(q.lon),
                shown(q.lat),
                shown(q.sigma_m),
                cell.shown()
            )
        }
        _ => Ok(()),
    }
}

/// Reads the point features of a GeoJSON file into the frame's metres.
pub fn load_points(path: &Path, frame: &GeoFrame) -> Result<Vec<PointSource>> {
    let name = path.display().to_string();
    let text = read_text(path, "POC file")?;
    parse_points(&text, &name, frame)
}

/// The point features of GeoJSON text (errors name the file `name`) in the
/// frame's metres.
pub fn parse_points(text: &str, name: &str, frame: &GeoFrame) -> Result<Vec<PointSource>> {
    let gj: GeoJson = text
        .parse()
        .map_err(|e| anyhow!("{name}: not GeoJSON: {e}"))?;
    let features = match gj {
        GeoJson::FeatureCollection(fc) => fc.features,
        GeoJson::Feature(f) => vec![f],
        GeoJson::Geometry(_) => {
            bail!("{name}: a bare geometry has no `sigma_m`: give Point features with properties `weight` and `sigma_m`")
        }
    };
    if features.len() > MAX_POC_POINTS {
        bail!(
            "{name}: {} point features, more than the {MAX_POC_POINTS} Gaussian components a mission's POC may hold \
             (one per cell of the core's capacity): merge nearby points, or give fewer",
            features.len()
        );
    }
    let mut out = Vec::new();
    for (i, f) in features.iter().enumerate() {
        let what = format!("{name} feature {i}");
        let g = f
            .geometry
            .as_ref()
            .ok_or_else(|| anyhow!("{what}: has no geometry"))?;
        let p = match &g.value {
            GeoValue::Point(p) if p.len() >= 2 => p,
            other => bail!("{what}: a {} is not a Point", other.type_name()),
        };
        let (lon, lat) = (p[0], p[1]);
        if !(-90.0..=90.0).contains(&lat) || !(-180.0..=180.0).contains(&lon) {
            bail!(
                "{what}: [{}, {}] is not a longitude, latitude in degrees",
                shown(lon),
                shown(lat)
            );
        }
        let prop = |k: &str| f.properties.as_ref().and_then(|m| m.get(k));
        let num = |k: &str| -> Result<Option<f64>> {
            match prop(k) {
                None => Ok(None),
                Some(v) => v
                    .as_f64()
                    .map(Some)
                    .ok_or_else(|| anyhow!("{what}: property `{k}` must be a number, got {v}")),
            }
        };
        let sigma_m = num("sigma_m")?
            .ok_or_else(|| anyhow!("{what}: property `sigma_m` (metres) is required"))?;
        if !(sigma_m.is_finite() && sigma_m > 0.0) {
            bail!(
                "{what}: sigma_m = {} must be a positive number of metres",
                shown(sigma_m)
            );
        }
        let weight = num("weight")?.unwrap_or(1.0);
        if !(weight.is_finite() && weight >= 0.0) {
            bail!("{what}: weight = {} must be a number >= 0", shown(weight));
        }
        let (x_m, y_m) = frame.latlon_to_grid(lat, lon);
        out.push(PointSource {
            lon,
            lat,
            x_m,
            y_m,
            sigma_m,
            weight,
        });
    }
    if out.is_empty() {
        bail!("{name}: no Point feature");
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(sigma_m: f64) -> PointSource {
        PointSource {
            lon: 0.0045,
            lat: 0.0045,
            x_m: 500.0,
            y_m: 500.0,
            sigma_m,
            weight: 1.0,
        }
    }

    /// The error of [`components`] for `points` on cells of `side` metres.
    fn refused(points: &[PointSource], side: f64) -> String {
        components(points, CellSide::new(side), "p.geojson")
            .unwrap_err()
            .to_string()
    }

    /// The core takes sigma in 0.001..=10000 cells: on a 200 m grid,
    /// 0.2 m to 2,000 km, both ends allowed.
    #[test]
    fn a_spread_out_of_the_cores_range_is_named_in_metres() {
        let ok = components(
            &[point(0.2), point(2.0e6)],
            CellSide::new(200.0),
            "p.geojson",
        )
        .unwrap();
        assert_eq!(ok.len(), 2);
        let e = refused(&[point(400.0), point(0.15)], 200.0);
        assert_eq!(
            e,
            "p.geojson feature 1: sigma_m 0.15 m is below 0.2 m (0.001 cells of the 200 m grid): \
             sigma_m must be in 0.2..2000000 m on this grid"
        );
        let e = refused(&[point(2.5e6)], 200.0);
        assert_eq!(
            e,
            "p.geojson feature 0: sigma_m 2500000 m is above 2000000 m (10000 cells of the 200 m grid): \
             sigma_m must be in 0.2..2000000 m on this grid"
        );
        // 12.5 m cells: 0.0125 m to 125 km.
        let e = refused(&[point(0.01)], 12.5);
        assert_eq!(
            e,
            "p.geojson feature 0: sigma_m 0.01 m is below 0.0125 m (0.001 cells of the 12.5 m grid): \
             sigma_m must be in 0.0125..125000 m on this grid"
        );
    }

    /// The grid is named by its side as given: 200.00000001 m is 200 in
    /// f32, so the bounds are those of a 200 m grid, but the message says
    /// what the user wrote.
    #[test]
    fn the_grid_is_named_by_its_side_as_given() {
        let e = refused(&[point(0.1)], 200.00000001);
        assert_eq!(
            e,
            "p.geojson feature 0: sigma_m 0.1 m is below 0.2 m (0.001 cells of the 200.00000001 m grid): \
             sigma_m must be in 0.2..2000000 m on this grid"
        );
    }

    fn at(x_m: f64, y_m: f64, sigma_m: f64, weight: f64) -> PointSource {
        PointSource {
            lon: -9.25,
            lat: 38.5,
            x_m,
            y_m,
            sigma_m,
            weight,
        }
    }

    /// The core takes weights in 0..=1e6 (relative): 1e6 itself passes,
    /// 1e7 is named with the feature and the range.
    #[test]
    fn a_weight_out_of_the_cores_range_is_named() {
        let ok = components(
            &[at(500.0, 500.0, 400.0, 1e6)],
            CellSide::new(200.0),
            "p.geojson",
        )
        .unwrap();
        assert_eq!(ok[0].weight, 1e6);
        let e = refused(
            &[at(500.0, 500.0, 400.0, 1.0), at(500.0, 500.0, 400.0, 1e7)],
            200.0,
        );
        assert_eq!(
            e,
            "p.geojson feature 1: weight 10000000 is above 1000000: weight must be in 0..1000000 \
             (weights are relative: scale every point's down by the same factor)"
        );
    }

    /// A centre may lie at most 1e6 cells from cell (0, 0)'s centre: on a
    /// 1 cm grid, 10 km. A point 20 km east is x = 2,000,000 - 0.5 cells.
    #[test]
    fn a_point_too_far_for_a_centre_is_named_by_its_position() {
        let e = refused(&[at(20_000.0, 0.3, 1.0, 1.0)], 0.01);
        assert_eq!(
            e,
            "p.geojson feature 0: the point at [-9.25, 38.5] (lon, lat) lies more than 1000000 cells \
             (10000 m on the 0.01 m grid) from the centre of cell (0, 0) along a grid axis, \
             farther than a component's centre may be: give points near the area"
        );
    }

    /// Two 200 m cells side by side, centres at x = 100 m and 300 m. A
    /// point at 200 m with sigma_m 0.2 m (0.001 cells) is 100 m = 500
    /// sigmas from both centres: its density there, exp(-125000), is 0 in
    /// f32. At 100 m, on a centre, it reaches its cell; a weight of 0 adds
    /// nothing anywhere and is not asked to.
    #[test]
    fn a_point_that_reaches_no_valid_cell_is_named_as_written() {
        let grid = Grid::new(2, 1, 200.0, None).unwrap();
        let pts = [
            at(100.0, 100.0, 0.2, 1.0),
            at(200.0, 100.0, 0.2, 0.0),
            at(200.0, 100.0, 0.2, 1.0),
        ];
        let comps = components(&pts, CellSide::new(200.0), "p.geojson").unwrap();
        check_reach(
            &pts[..2],
            &comps[..2],
            &grid,
            "p.geojson",
            CellSide::new(200.0),
        )
        .unwrap();
        let e = check_reach(&pts, &comps, &grid, "p.geojson", CellSide::new(200.0))
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "p.geojson feature 2: the point at [-9.25, 38.5] (lon, lat) with sigma_m 0.2 m \
             contributes nothing to the grid: it is too far from every valid cell centre of the \
             200 m grid for its sigma_m (the POC is taken at cell centres): give a larger \
             sigma_m, or a point nearer a valid cell"
        );
        // Only valid cells count: with cell (0, 0) invalid, the point on its
        // centre reaches nothing either.
        let right = Grid::new(2, 1, 200.0, Some(&[false, true])).unwrap();
        let e = check_reach(
            &pts[..1],
            &comps[..1],
            &right,
            "p.geojson",
            CellSide::new(200.0),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("p.geojson feature 0: the point at [-9.25, 38.5]"),
            "{e}"
        );
    }
}
