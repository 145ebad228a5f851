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
use nartplan_core::poc::{Gaussian, SIGMA_MAX, SIGMA_MIN};

use super::area::read_text;
use crate::report::{decimal, shown};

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
/// `i` from feature `i`) in cells of `cell_m` metres, each checked against
/// the core's range of `sigma` in cells ([`SIGMA_MIN`]..=[`SIGMA_MAX`],
/// `nartplan_core::poc::check_components`, the same `f32` test), so that a
/// spread out of range is named as the user wrote it: the feature, its
/// `sigma_m` and the range in metres on this grid.
pub fn components(points: &[PointSource], cell_m: f64, name: &str) -> Result<Vec<Gaussian>> {
    let cell = cell_m as f32;
    let (lo, hi) = (decimal(SIGMA_MIN), decimal(SIGMA_MAX));
    let cell_d = decimal(cell);
    // The bounds in metres, shown to f32 precision (0.0333, not 0.033299999999999996).
    let metres = |cells: f64| shown(decimal((cells * cell_d) as f32));
    points
        .iter()
        .enumerate()
        .map(|(i, q)| {
            let g = q.in_cells(cell_m);
            let (side, bound) = if g.sigma < SIGMA_MIN {
                ("below", lo)
            } else if g.sigma > SIGMA_MAX {
                ("above", hi)
            } else {
                return Ok(g);
            };
            bail!(
                "{name} feature {i}: sigma_m {} m is {side} {} m ({} cells of the {} m grid): \
                 sigma_m must be in {}..{} m on this grid",
                shown(q.sigma_m),
                metres(bound),
                shown(bound),
                shown(cell_d),
                metres(lo),
                metres(hi)
            )
        })
        .collect()
}

/// Reads the point features of a GeoJSON file into the frame's metres.
pub fn load_points(path: &Path, frame: &GeoFrame) -> Result<Vec<PointSource>> {
    let name = path.display().to_string();
    let text = read_text(path, "POC file")?;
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
            x_m: 500.0,
            y_m: 500.0,
            sigma_m,
            weight: 1.0,
        }
    }

    /// The core takes sigma in 0.001..=10000 cells: on a 200 m grid,
    /// 0.2 m to 2,000 km, both ends allowed.
    #[test]
    fn a_spread_out_of_the_cores_range_is_named_in_metres() {
        let ok = components(&[point(0.2), point(2.0e6)], 200.0, "p.geojson").unwrap();
        assert_eq!(ok.len(), 2);
        let e = components(&[point(400.0), point(0.15)], 200.0, "p.geojson")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "p.geojson feature 1: sigma_m 0.15 m is below 0.2 m (0.001 cells of the 200 m grid): \
             sigma_m must be in 0.2..2000000 m on this grid"
        );
        let e = components(&[point(2.5e6)], 200.0, "p.geojson")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "p.geojson feature 0: sigma_m 2500000 m is above 2000000 m (10000 cells of the 200 m grid): \
             sigma_m must be in 0.2..2000000 m on this grid"
        );
        // 12.5 m cells: 0.0125 m to 125 km.
        let e = components(&[point(0.01)], 12.5, "p.geojson")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "p.geojson feature 0: sigma_m 0.01 m is below 0.0125 m (0.001 cells of the 12.5 m grid): \
             sigma_m must be in 0.0125..125000 m on this grid"
        );
    }
}
