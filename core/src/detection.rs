//! Detection gains and detection probability (SPEC section 5).

use crate::capacity::MAX_VISITS;
use crate::error::{check_range, Bounds, Param, Result};

/// The sensor: `pod` and the table `(1 - pod)^k` for every possible visit count.
///
/// The gain of a visit to a cell already visited `k` times is
/// `pod * (1 - pod)^k * POC(c)`; the detection probability after `v` visits is
/// `1 - (1 - pod)^v`. Both read the same table, so the planner, the metrics and
/// every target agree to the bit.
#[derive(Clone)]
pub struct Sensor {
    pod: f32,
    miss_pow: [f32; MISS_ENTRIES],
}

/// The table of `(1 - pod)^k` is read at a visit count masked into it
/// ([`Sensor::visit_gain`]) instead of clamped to [`MAX_VISITS`]: on
/// bare-metal targets, where that saves about 3 of 18 instructions per visit
/// of an evaluation's gains on the Cortex-M4, for 508 bytes per sensor with
/// the `small` capacities (hosts keep the clamp and their table's size).
const MASKED: bool = cfg!(target_os = "none");

/// Entries of a [`Sensor`]'s table: one per visit count `0..=MAX_VISITS`,
/// and with [`MASKED`] as many more, holding the value of `MAX_VISITS`, as
/// make a power of two (so a masked count below it reads the clamped count's
/// entry).
const MISS_ENTRIES: usize = if MASKED {
    (MAX_VISITS + 1).next_power_of_two()
} else {
    MAX_VISITS + 1
};

impl Sensor {
    /// A placeholder sensor (`pod = 1`); for statics.
    pub const EMPTY: Sensor = Sensor {
        pod: 1.0,
        miss_pow: [0.0; MISS_ENTRIES],
    };

    /// A sensor with probability of detection `pod` in (0, 1].
    pub fn new(pod: f32) -> Result<Sensor> {
        check_range(Param::Pod, pod, 0.0, 1.0, Bounds::OpenMin)?;
        let mut s = Sensor {
            pod,
            miss_pow: [0.0; MISS_ENTRIES],
        };
        let miss = 1.0 - pod;
        for (k, p) in s.miss_pow.iter_mut().enumerate() {
            *p = libm::powf(miss, k.min(MAX_VISITS) as f32);
        }
        Ok(s)
    }

    /// Probability of detection per visit.
    pub fn pod(&self) -> f32 {
        self.pod
    }

    /// Gain of a visit to a cell of prior `poc` already visited `k` times.
    #[inline]
    pub fn gain(&self, k: u16, poc: f32) -> f32 {
        self.pod * self.miss_pow[(k as usize).min(MAX_VISITS)] * poc
    }

    /// [`Sensor::gain`] for a visit count of one plan's visits, `k <
    /// MAX_VISITS` (a plan has at most `MAX_VISITS` visits; the evaluator's
    /// gains): the same value, read without clamping `k` on bare-metal
    /// targets ([`MASKED`]; there a count of 2^9 or more with the `small`
    /// capacities, 2^14 with the default ones, would wrap).
    #[inline(always)]
    pub(crate) fn visit_gain(&self, k: u16, poc: f32) -> f32 {
        let i = if MASKED {
            k as usize & (MISS_ENTRIES - 1)
        } else {
            (k as usize).min(MAX_VISITS)
        };
        self.pod * self.miss_pow.get(i).copied().unwrap_or(0.0) * poc
    }

    /// `pod * (1 - pod)^k` into `out[k]` for every index `k` of `out` (`k`
    /// at most [`MAX_VISITS`]): the gain of a visit per unit of POC,
    /// [`Sensor::gain`]'s first product, so that `out[k] * poc` is `gain(k,
    /// poc)` bit for bit (the gains' tables of the chain's repair and of the
    /// incremental evaluator).
    pub(crate) fn fill_gain_per_poc(&self, out: &mut [f32]) {
        for (k, g) in out.iter_mut().enumerate() {
            *g = self.pod * self.miss(k as u16);
        }
    }

    /// `(1 - pod)^v`: the probability that `v` visits all missed (the table every gain reads).
    #[inline]
    pub fn miss(&self, v: u16) -> f32 {
        self.miss_pow[(v as usize).min(MAX_VISITS)]
    }

    /// `P_detect` after `v` visits: `1 - (1 - pod)^v`.
    #[inline]
    pub fn p_detect(&self, v: u16) -> f32 {
        1.0 - self.miss_pow[(v as usize).min(MAX_VISITS)]
    }
}
