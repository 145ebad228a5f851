//! Value of Movement: the reporting urgency (SPEC section 8).
//!
//! `VoM(delta, tau)` with `tau = L / n_meetings` (`L` = the agent's lifetime,
//! steps) is evaluated in the overflow-safe form
//! `(2 e^((delta - tau)/T) - e^(-tau/T)) / (1 - e^(-tau/T)) - 1`, clamped to
//! `[-1, 1]`, and is 1 once `delta > tau`. Because `delta` and `L` are whole
//! steps and `n_meetings` is a whole number, `(delta - tau)/T` is
//! `-(L - delta*n) / (n T)` with `L - delta*n` a whole number in `0..=L`: every
//! exponential the VoM needs is an entry of one table `e^(-m / (n T))`,
//! `m = 0..=MAX_STEPS`, built once per mission.

use crate::capacity::MAX_STEPS;
use crate::error::{check_range, Bounds, Error, Param, Result};

/// The VoM of one mission: tables of `e^(-m/(n T))` and `1 / (1 - e^(-m/(n T)))`.
#[derive(Clone)]
pub struct Vom {
    n_meetings: u32,
    /// `n T`, steps: with `n_meetings` it determines every table.
    scale: f32,
    exp_neg: [f32; MAX_STEPS + 1],
    inv_one_minus: [f32; MAX_STEPS + 1],
}

impl Vom {
    /// A placeholder; for statics.
    pub const EMPTY: Vom = Vom {
        n_meetings: 1,
        scale: 0.0,
        exp_neg: [0.0; MAX_STEPS + 1],
        inv_one_minus: [0.0; MAX_STEPS + 1],
    };

    /// Tables for `n_meetings >= 1` reference meetings and update period `t_sys > 0` steps.
    pub fn new(n_meetings: u32, t_sys: f32) -> Result<Vom> {
        if n_meetings == 0 {
            return Err(Error::OutOfRange {
                what: Param::Meetings,
                value: 0.0,
                min: 1.0,
                max: f32::INFINITY,
                bounds: Bounds::Closed,
            });
        }
        check_range(Param::UpdatePeriod, t_sys, 0.0, 1.0e9, Bounds::Open)?;
        let scale = n_meetings as f32 * t_sys;
        let mut v = Vom {
            n_meetings,
            scale,
            exp_neg: [0.0; MAX_STEPS + 1],
            inv_one_minus: [0.0; MAX_STEPS + 1],
        };
        for m in 0..=MAX_STEPS {
            let e = libm::expf(-(m as f32) / scale);
            v.exp_neg[m] = e;
            v.inv_one_minus[m] = 1.0 / (1.0 - e);
        }
        Ok(v)
    }

    /// Reference number of meetings.
    pub fn n_meetings(&self) -> u32 {
        self.n_meetings
    }

    /// What the tables are a function of: `n_meetings` and the bits of
    /// `n T` (steps). Two `Vom`s with the same key have the same tables, so
    /// a [`VomCurve::table`] of one serves the other ([`Vom::EMPTY`], whose
    /// `n T` is 0, has a key of its own: [`Vom::new`] requires `T > 0`).
    #[inline]
    pub(crate) fn key(&self) -> [u32; 2] {
        [self.n_meetings, self.scale.to_bits()]
    }

    /// VoM of an agent of `lifetime` steps (>= 1), `delta` steps after its last exchange.
    #[inline]
    pub fn vom(&self, lifetime: u16, delta: u16) -> f32 {
        self.curve(lifetime).at(self, delta)
    }

    /// The constants of the VoM of an agent of `lifetime` steps, for repeated [`VomCurve::at`].
    #[inline]
    pub fn curve(&self, lifetime: u16) -> VomCurve {
        let l = (lifetime as usize).min(MAX_STEPS);
        VomCurve {
            lifetime: l as u32,
            exp_tau: self.exp_neg[l],
            inv: self.inv_one_minus[l],
        }
    }
}

/// The VoM of one agent (fixed lifetime) as a function of `delta`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VomCurve {
    lifetime: u32,
    /// `e^(-tau/T)`.
    exp_tau: f32,
    /// `1 / (1 - e^(-tau/T))`.
    inv: f32,
}

impl VomCurve {
    /// `VoM(delta)`: 1 once `delta > tau` (and for a lifetime of 0), else the overflow-safe form, clamped.
    #[inline]
    pub fn at(&self, vom: &Vom, delta: u16) -> f32 {
        // Saturating: with a huge `n_meetings` the product is past every lifetime (VoM 1), not wrapped.
        let dn = (delta as u32).saturating_mul(vom.n_meetings);
        if dn > self.lifetime || self.lifetime == 0 {
            return 1.0;
        }
        self.below(vom, (self.lifetime - dn) as usize)
    }

    /// The overflow-safe form, clamped, for `m = lifetime - delta * n_meetings` (`0..=lifetime`).
    #[inline(always)]
    fn below(&self, vom: &Vom, m: usize) -> f32 {
        let v = (2.0 * vom.exp_neg[m.min(MAX_STEPS)] - self.exp_tau) * self.inv - 1.0;
        v.clamp(-1.0, 1.0)
    }

    /// Writes `VoM(delta)` ([`VomCurve::at`], the same values bit for bit) for
    /// every `delta` (steps) at which it is below the plateau, `delta * n_meetings <=
    /// lifetime`, into `out[..k]` and returns `k` (0 for a lifetime of 0); every
    /// `delta >= k` has `VoM = 1`. `k <= MAX_STEPS + 1`, so `out` never overflows.
    pub fn table<'t>(&self, vom: &Vom, out: &'t mut [f32; MAX_STEPS + 1]) -> &'t [f32] {
        let k = if self.lifetime == 0 {
            0
        } else {
            (self.lifetime / vom.n_meetings.max(1)) as usize + 1
        };
        let t = &mut out[..k.min(MAX_STEPS + 1)];
        // What `at` computes for each `delta < k` (`delta * n_meetings <=
        // lifetime`): `below` of `m = lifetime - delta * n_meetings`, the
        // entries `lifetime, lifetime - n, ...` of `exp_neg` (the same
        // formula, without a clamp of `m` per entry).
        let step = (vom.n_meetings as usize).max(1);
        let e = &vom.exp_neg[..=(self.lifetime as usize).min(MAX_STEPS)];
        let (exp_tau, inv) = (self.exp_tau, self.inv);
        for (v, &em) in t.iter_mut().zip(e.iter().rev().step_by(step)) {
            *v = ((2.0 * em - exp_tau) * inv - 1.0).clamp(-1.0, 1.0);
        }
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_holds_the_values_below_the_plateau() {
        // n_meetings 4, T_sys 1, lifetime 8: tau = 2. By the formula of SPEC 8,
        // VoM(d) = (2 e^(d - 2) - e^-2) / (1 - e^-2) - 1:
        // d = 0: e^-2 / (1 - e^-2) - 1 = -0.8434824; d = 1: -0.3055995;
        // d = 2 (delta = tau): (2 - e^-2) / (1 - e^-2) - 1 = 1.1565 -> clamped to 1.
        let v = Vom::new(4, 1.0).unwrap();
        let curve = v.curve(8);
        let mut buf = [f32::NAN; MAX_STEPS + 1];
        let t = curve.table(&v, &mut buf);
        assert_eq!(t.len(), 3, "delta 0..=8/4");
        let want = [-0.843_482_4f32, -0.305_599_5, 1.0];
        for (d, (&got, want)) in t.iter().zip(want).enumerate() {
            assert!((got - want).abs() < 1e-5, "VoM({d}) = {got}, want {want}");
            // The same bits as the per-step formula.
            assert_eq!(got.to_bits(), curve.at(&v, d as u16).to_bits());
        }
        // Past the table the VoM is 1.
        assert_eq!(curve.at(&v, 3), 1.0);
        // Lifetime 0: no table, VoM 1 everywhere.
        assert!(v.curve(0).table(&v, &mut buf).is_empty());
        // One meeting and the longest lifetime fill the whole buffer, in bounds.
        let one = Vom::new(1, 1.0).unwrap();
        let full = one.curve(MAX_STEPS as u16);
        let t = full.table(&one, &mut buf);
        assert_eq!(t.len(), MAX_STEPS + 1);
        for (d, &x) in t.iter().enumerate() {
            assert_eq!(x.to_bits(), full.at(&one, d as u16).to_bits(), "delta {d}");
        }
    }

    #[test]
    fn huge_meeting_count_is_past_the_plateau_not_wrapped() {
        // 2 * 2^31 wraps to 0 in u32: delta 2 would read as delta 0. Since
        // delta * n_meetings > lifetime, the VoM is 1 (SPEC 8), and no panic.
        let v = Vom::new(1 << 31, 1.0).unwrap();
        assert_eq!(v.vom(10, 2), 1.0);
        assert_eq!(v.vom(10, u16::MAX), 1.0);
    }
}
