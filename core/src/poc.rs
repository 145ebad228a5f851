//! Prior probability of containment (POC) maps (SPEC sections 2 and 15).

use crate::capacity::MAX_CELLS;
use crate::error::{check_range, Bounds, Error, Param, Result};
use crate::grid::Grid;

/// Tolerance on `sum POC <= 1`, for the rounding of the values of generated
/// or rescaled maps (each value is rounded to f32: relative 6e-8). The sum
/// itself is taken in fixed point, to within 4e-9
/// ([`check_total_at_most_one`]), so the rounding of a long f32 sum does not
/// count against the map.
pub const TOTAL_TOLERANCE: f32 = 1e-5;

/// Smallest standard deviation of a Gaussian component, cells. Below it the
/// density at a cell centre is `exp(-d^2 / 2 sigma^2)` of a cell distance
/// `d >= 0.5` at most `e^-125000`: 0 in f32 for every cell but one at the
/// exact centre, and `sigma^2` itself nears the f32 underflow (1e-45 gives
/// a NaN weight). A thousandth of a cell is far below any real sighting's spread.
pub const SIGMA_MIN: f32 = 1e-3;
/// Largest standard deviation of a Gaussian component, cells: 10^4 cells is
/// 300 times the largest grid side (32 cells), flat over the grid already.
pub const SIGMA_MAX: f32 = 1e4;
/// Largest weight of a Gaussian component (weights are relative).
pub const WEIGHT_MAX: f32 = 1e6;
/// Largest `|x|`, `|y|` of a Gaussian component's centre, cells.
pub const CENTRE_MAX: f32 = 1e6;

/// One isotropic Gaussian of a POC mixture, in cell units: the centre of
/// cell `(x, y)` is the point `(x, y)` (resolved: "centred at cell (4, 4)" is `x = y = 4.0`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gaussian {
    /// Centre x, cells.
    pub x: f32,
    /// Centre y, cells.
    pub y: f32,
    /// Standard deviation, cells.
    pub sigma: f32,
    /// Mixture weight (relative).
    pub weight: f32,
}

/// The paper's environment B (ours: SPEC section 15): centres (4, 4), (11, 6), (6, 12).
pub const ENV_B_COMPONENTS: [Gaussian; 3] = [
    Gaussian {
        x: 4.0,
        y: 4.0,
        sigma: 1.5,
        weight: 0.40,
    },
    Gaussian {
        x: 11.0,
        y: 6.0,
        sigma: 2.0,
        weight: 0.35,
    },
    Gaussian {
        x: 6.0,
        y: 12.0,
        sigma: 1.5,
        weight: 0.25,
    },
];

/// A POC total: in `(0, 1]` (0 is a map with no mass, [`Error::PocNoMass`]).
fn check_total(total: f32) -> Result<f32> {
    if total == 0.0 {
        return Err(Error::PocNoMass);
    }
    check_range(Param::PocTotal, total, 0.0, 1.0, Bounds::OpenMin)
}

/// The bounds of a POC total, `[0, 1]` ([`Error::OutOfRange`] on
/// [`Param::PocTotal`]; NaN is out of range): what a setting may hold
/// before the map is made, when a total of 0 is refused as a map with no
/// mass ([`Error::PocNoMass`]).
pub fn check_total_bounds(total: f32) -> Result<f32> {
    check_range(Param::PocTotal, total, 0.0, 1.0, Bounds::Closed)
}

/// One POC value, of cell `(x, y)`: finite and non-negative, probability
/// units ([`Error::InvalidPoc`] naming the cell otherwise).
pub fn check_value(x: u16, y: u16, value: f32) -> Result<f32> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(Error::InvalidPoc { x, y, value })
    }
}

/// The fields of mixture components, each in its range: `sigma` in
/// `[SIGMA_MIN, SIGMA_MAX]` cells, `weight` in `[0, WEIGHT_MAX]`, the centre
/// within `CENTRE_MAX` cells of the origin ([`Error::OutOfRange`] naming the
/// component and field; NaN and the infinities are out of range).
pub fn check_components(components: &[Gaussian]) -> Result<()> {
    for (k, g) in components.iter().enumerate() {
        let k = k.min(u16::MAX as usize) as u16;
        check_range(
            Param::GaussianSigma(k),
            g.sigma,
            SIGMA_MIN,
            SIGMA_MAX,
            Bounds::Closed,
        )?;
        check_range(
            Param::GaussianWeight(k),
            g.weight,
            0.0,
            WEIGHT_MAX,
            Bounds::Closed,
        )?;
        check_range(
            Param::GaussianCentre(k),
            g.x,
            -CENTRE_MAX,
            CENTRE_MAX,
            Bounds::Closed,
        )?;
        check_range(
            Param::GaussianCentre(k),
            g.y,
            -CENTRE_MAX,
            CENTRE_MAX,
            Bounds::Closed,
        )?;
    }
    Ok(())
}

/// Fills `out[c]` with `total / |VC|` on valid cells, 0 elsewhere.
pub fn uniform(grid: &Grid, total: f32, out: &mut [f32; MAX_CELLS]) -> Result<()> {
    check_total(total)?;
    let v = total / grid.n_valid() as f32;
    for (c, p) in out.iter_mut().enumerate() {
        *p = if c < grid.len() && grid.is_valid(c as u16) {
            v
        } else {
            0.0
        };
    }
    Ok(())
}

/// Fills `out` with the mixture density at valid cell centres, scaled so the map sums to `total`.
pub fn gaussian_mixture(
    grid: &Grid,
    components: &[Gaussian],
    total: f32,
    out: &mut [f32; MAX_CELLS],
) -> Result<()> {
    check_total(total)?;
    check_components(components)?;
    // A component of positive weight must add something to some valid cell.
    for (k, g) in components.iter().enumerate() {
        if g.weight == 0.0 {
            continue;
        }
        let reaches = (0..grid.len())
            .filter(|&c| grid.is_valid(c as u16))
            .any(|c| density(grid, c as u16, g) > 0.0);
        if !reaches {
            return Err(Error::ComponentOffGrid {
                component: k.min(u16::MAX as usize) as u16,
                x: g.x,
                y: g.y,
                sigma: g.sigma,
            });
        }
    }
    let mut sum = 0.0f32;
    for (c, p) in out.iter_mut().enumerate() {
        *p = 0.0;
        if c >= grid.len() || !grid.is_valid(c as u16) {
            continue;
        }
        for g in components {
            *p += density(grid, c as u16, g);
        }
        sum += *p;
    }
    // Every component of positive weight reaches the grid (checked above),
    // so the sum is 0 only when every weight is.
    if sum.is_nan() || sum <= 0.0 {
        return Err(Error::PocNoMass);
    }
    let scale = check_scale(sum, total)?;
    out.iter_mut().for_each(|p| *p *= scale);
    Ok(())
}

/// Component `g`'s weighted density at the centre of cell `c`.
fn density(grid: &Grid, c: u16, g: &Gaussian) -> f32 {
    let (x, y) = grid.xy(c);
    let dx = x as f32 - g.x;
    let dy = y as f32 - g.y;
    let s2 = g.sigma * g.sigma;
    g.weight / (2.0 * core::f32::consts::PI * s2) * libm::expf(-(dx * dx + dy * dy) / (2.0 * s2))
}

/// The factor `total / sum` that rescales a map of sum `sum > 0` to `total`,
/// or [`Error::OutOfRange`] naming [`Param::PocValues`] when it is not finite:
/// the sum overflowed f32 (values near `f32::MAX`) or is so small
/// (`< total / f32::MAX`, subnormal values) that the factor overflows.
fn check_scale(sum: f32, total: f32) -> Result<f32> {
    let scale = total / sum;
    if sum.is_finite() && scale.is_finite() {
        Ok(scale)
    } else {
        Err(Error::OutOfRange {
            what: Param::PocValues,
            value: sum,
            min: total / f32::MAX,
            max: f32::MAX,
            bounds: Bounds::Closed,
        })
    }
}

/// Rescales a table `values` (checked by [`validate_values`], which gave its
/// sum `sum`) to `total` when one is given. Errors: [`Error::PocNoMass`] when
/// the table (or the total) is 0; [`Error::OutOfRange`] on
/// [`Param::PocTotal`] for a total outside `(0, 1]`, on
/// [`Param::PocValues`] when the rescale factor is not finite.
pub fn rescale_table(values: &mut [f32], sum: f32, total: Option<f32>) -> Result<()> {
    if let Some(t) = total {
        check_total(t)?;
    }
    if sum.is_nan() || sum <= 0.0 {
        return Err(Error::PocNoMass);
    }
    if let Some(t) = total {
        let scale = check_scale(sum, t)?;
        values.iter_mut().for_each(|p| *p *= scale);
    }
    Ok(())
}

/// Checks that `values` (finite and non-negative, as [`check_value`]
/// accepts) sum to at most `1 + TOTAL_TOLERANCE`, else
/// [`Error::PocTotalAboveOne`] with their sum (in f32, for the message).
///
/// The check sees the values' true total, not the rounding of a long f32
/// sum: adding 700 or more values of a uniform map of total 1 in f32 rounds
/// the sum above `1 + 1e-5` by itself, although the values (`1 / n` each,
/// rounded) add up to 1 within 6e-8. Each value is taken in fixed point, in
/// units of 2^-40 (the product by 2^40 is exact in f32; the conversion cuts
/// less than one unit), and the units are added in a `u64`: exact, and
/// [`MAX_CELLS`] cuts move the total by less than 4e-9, far below the
/// tolerance. (Integers rather than f64: a Cortex-M4 has no double-precision
/// unit, and its software f64 addition would cost the library 0.9 KB.)
pub fn check_total_at_most_one(values: impl Iterator<Item = f32>) -> Result<()> {
    /// 2^40: one unit of the fixed-point sum is 2^-40.
    const UNIT: f32 = (1u64 << 40) as f32;
    // `1 + TOTAL_TOLERANCE` in units (exact: a product by a power of two).
    let limit = ((1.0 + TOTAL_TOLERANCE) * UNIT) as u64;
    let (mut units, mut sum) = (0u64, 0.0f32);
    for v in values {
        // A value far above 1 saturates the conversion and the sum: refused.
        units = units.saturating_add((v * UNIT) as u64);
        sum += v;
    }
    if units <= limit {
        Ok(())
    } else {
        Err(Error::PocTotalAboveOne { total: sum })
    }
}

/// Checks that every valid cell's value is finite and non-negative; values on
/// invalid cells are set to 0. Returns the sum (not checked against 1).
pub fn validate_values(grid: &Grid, poc: &mut [f32]) -> Result<f32> {
    if poc.len() < grid.len() {
        return Err(Error::CellCountMismatch {
            expected: grid.len(),
            got: poc.len(),
        });
    }
    let mut sum = 0.0f32;
    for (c, p) in poc.iter_mut().enumerate().take(grid.len()) {
        if !grid.is_valid(c as u16) {
            *p = 0.0;
            continue;
        }
        let (x, y) = grid.xy(c as u16);
        sum += check_value(x, y, *p)?;
    }
    Ok(sum)
}

/// Checks a POC map (indexed by cell) as [`validate_values`] does, that it
/// sums to at most 1 (plus [`TOTAL_TOLERANCE`], the sum taken in fixed point by
/// [`check_total_at_most_one`]) and that it holds some mass
/// ([`Error::PocNoMass`]: a tiny total spread over many cells can round every
/// value to 0, a map no message could carry). Returns the sum in f32 (the
/// values added in cell order, as the planner adds them).
pub fn validate(grid: &Grid, poc: &mut [f32]) -> Result<f32> {
    let sum = validate_values(grid, poc)?;
    // `validate_values` set the invalid cells to 0.
    check_total_at_most_one(poc.iter().take(grid.len()).copied())?;
    if sum <= 0.0 {
        return Err(Error::PocNoMass);
    }
    Ok(sum)
}
