//! Sufficient statistics of a set of trials and the figures drawn from them.
//!
//! Everything a result reports is a function of integer histograms (steps
//! and exchange counts are integers), so shards merge exactly: the sum of the
//! shards' histograms is the whole run's, and every figure is computed from
//! the histograms the same way.
//!
//! - Fractions (`detected`, `reported`) carry a Wilson score interval at
//!   95 % (`z = 1.959964`).
//! - Means carry a normal interval `mean +- z sd / sqrt(n)` with the sample
//!   standard deviation (`n - 1`); none for fewer than 2 values.
//! - Percentiles are nearest-rank: `p_q` is the smallest value `x` with at
//!   least `ceil(q n)` values `<= x` (so `p50` of an even count is the lower
//!   median), always one of the observed integers.

use std::collections::BTreeMap;

use anyhow::{anyhow, Result};
use serde_json::{json, Map, Value};

use super::TrialResult;

/// The standard normal quantile of 0.975.
pub const Z95: f64 = 1.959964;

/// A histogram of non-negative integers: value -> count.
pub type Histogram = BTreeMap<u32, u64>;

/// Sufficient statistics of a set of trials.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Tally {
    /// Trials counted.
    pub trials: u64,
    /// Detection step (of trials with a detection).
    pub detection: Histogram,
    /// Step at which the report arrived (of reported trials).
    pub report: Histogram,
    /// Report delay, steps: report step minus detection step (of reported trials).
    pub delay: Histogram,
    /// Usable link-steps per trial (of every trial).
    pub exchanges: Histogram,
    /// Replans per trial (of every trial; `--policy replan` only, else empty).
    pub replans: Histogram,
    /// Trials in which some meeting's members computed different plans.
    pub disagreed: u64,
}

/// Values counted (saturating: a histogram read from a file may hold anything).
fn count(h: &Histogram) -> u64 {
    h.values().fold(0u64, |a, &c| a.saturating_add(c))
}

/// Mean and sample standard deviation of a histogram (`None` when empty; sd
/// `None` for one value).
pub fn mean_sd(h: &Histogram) -> Option<(f64, Option<f64>)> {
    let n = count(h);
    if n == 0 {
        return None;
    }
    let sum: f64 = h.iter().map(|(&v, &c)| v as f64 * c as f64).sum();
    let mean = sum / n as f64;
    if n < 2 {
        return Some((mean, None));
    }
    let ss: f64 = h
        .iter()
        .map(|(&v, &c)| (v as f64 - mean) * (v as f64 - mean) * c as f64)
        .sum();
    Some((mean, Some((ss / (n - 1) as f64).sqrt())))
}

/// Nearest-rank percentile `q` in `(0, 1]` of a histogram.
pub fn percentile(h: &Histogram, q: f64) -> Option<u32> {
    let n = count(h);
    if n == 0 {
        return None;
    }
    let rank = ((q * n as f64).ceil() as u64).clamp(1, n);
    let mut seen = 0u64;
    for (&v, &c) in h {
        seen = seen.saturating_add(c);
        if seen >= rank {
            return Some(v);
        }
    }
    h.keys().next_back().copied()
}

/// Wilson score interval at 95 % of `k` successes in `n` trials.
pub fn wilson(k: u64, n: u64) -> Option<(f64, f64)> {
    if n == 0 {
        return None;
    }
    let (n, p) = (n as f64, k as f64 / n as f64);
    let z2 = Z95 * Z95;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / (1.0 + z2 / n);
    Some(((centre - half).max(0.0), (centre + half).min(1.0)))
}

fn f(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

fn interval(ci: Option<(f64, f64)>) -> Value {
    ci.map_or(Value::Null, |(lo, hi)| json!([f(lo), f(hi)]))
}

fn mean_interval(h: &Histogram) -> Value {
    match mean_sd(h) {
        Some((m, Some(sd))) => {
            let half = Z95 * sd / (count(h) as f64).sqrt();
            json!([f(m - half), f(m + half)])
        }
        _ => Value::Null,
    }
}

fn hist_json(h: &Histogram) -> Value {
    Value::Array(h.iter().map(|(&v, &c)| json!([v, c])).collect())
}

fn hist_from(v: Option<&Value>, key: &str) -> Result<Histogram> {
    let bad = || anyhow!("\"histograms\".\"{key}\" is not a list of [value, count] pairs");
    let mut h = Histogram::new();
    for pair in v.and_then(Value::as_array).ok_or_else(bad)? {
        let p = pair.as_array().filter(|p| p.len() == 2).ok_or_else(bad)?;
        let value = p[0]
            .as_u64()
            .and_then(|x| u32::try_from(x).ok())
            .ok_or_else(bad)?;
        let c = p[1].as_u64().ok_or_else(bad)?;
        let slot = h.entry(value).or_insert(0);
        *slot = slot.saturating_add(c);
    }
    Ok(h)
}

fn add(h: &mut Histogram, v: u32) {
    *h.entry(v).or_insert(0) += 1;
}

impl Tally {
    /// Counts one trial.
    pub fn add(&mut self, r: &TrialResult) {
        self.trials += 1;
        add(&mut self.exchanges, r.exchanges);
        if let Some(d) = r.detection {
            add(&mut self.detection, d as u32);
            if let Some(rep) = r.report {
                add(&mut self.report, rep as u32);
                add(&mut self.delay, rep.saturating_sub(d) as u32);
            }
        }
        if let Some(rp) = r.replan {
            add(&mut self.replans, rp.replans);
            self.disagreed += u64::from(rp.disagreed);
        }
    }

    /// Adds another tally (a shard).
    pub fn merge(&mut self, o: &Tally) {
        self.trials = self.trials.saturating_add(o.trials);
        for (mine, theirs) in [
            (&mut self.detection, &o.detection),
            (&mut self.report, &o.report),
            (&mut self.delay, &o.delay),
            (&mut self.exchanges, &o.exchanges),
            (&mut self.replans, &o.replans),
        ] {
            for (&v, &c) in theirs {
                let slot = mine.entry(v).or_insert(0);
                *slot = slot.saturating_add(c);
            }
        }
        self.disagreed = self.disagreed.saturating_add(o.disagreed);
    }

    /// Checks that every step a tally holds (detection, report, delay) lies
    /// in a run of `steps` steps (`0..steps`): a shard read from a file is
    /// checked against its header's `steps`.
    pub fn check_steps(&self, steps: u64) -> Result<()> {
        for (key, h) in [
            ("detection_step", &self.detection),
            ("report_step", &self.report),
            ("report_delay", &self.delay),
        ] {
            if let Some((&v, _)) = h.last_key_value() {
                if u64::from(v) >= steps {
                    return Err(anyhow!(
                        "\"histograms\".\"{key}\" holds step {v}, past the run's {steps} steps (at most {})",
                        steps.saturating_sub(1)
                    ));
                }
            }
        }
        Ok(())
    }

    /// Trials with a detection.
    pub fn detected(&self) -> u64 {
        count(&self.detection)
    }

    /// Trials whose detection was reported.
    pub fn reported(&self) -> u64 {
        count(&self.report)
    }

    /// `k / trials` (NaN without trials).
    fn fraction(&self, k: u64) -> f64 {
        k as f64 / self.trials as f64
    }

    /// Fraction of trials detected by step `s` (inclusive) and reported by step `s`.
    pub fn curves(&self, steps: usize) -> (Vec<f64>, Vec<f64>) {
        let cum = |h: &Histogram| {
            let mut acc = 0u64;
            (0..steps)
                .map(|s| {
                    acc += h.get(&(s as u32)).copied().unwrap_or(0);
                    self.fraction(acc)
                })
                .collect::<Vec<f64>>()
        };
        (cum(&self.detection), cum(&self.report))
    }

    /// The FORMATS keys of a result (without `trials`, `policy`, `replans`,
    /// `plans_agree`), with the intervals and the conditional fraction.
    pub fn summary(&self, out: &mut Map<String, Value>) {
        let (det, rep) = (self.detected(), self.reported());
        let mean = |h: &Histogram| mean_sd(h).map_or(Value::Null, |(m, _)| f(m));
        let pct = |h: &Histogram, q| percentile(h, q).map_or(Value::Null, Value::from);
        out.insert("detected".into(), f(self.fraction(det)));
        out.insert(
            "detection_step".into(),
            json!({"mean": mean(&self.detection), "p50": pct(&self.detection, 0.5), "p90": pct(&self.detection, 0.9)}),
        );
        out.insert("reported".into(), f(self.fraction(rep)));
        out.insert(
            "report_delay".into(),
            json!({"mean": mean(&self.delay), "p90": pct(&self.delay, 0.9)}),
        );
        out.insert("exchanges".into(), mean(&self.exchanges));
        out.insert("detected_ci95".into(), interval(wilson(det, self.trials)));
        out.insert(
            "detection_step_mean_ci95".into(),
            mean_interval(&self.detection),
        );
        out.insert("reported_ci95".into(), interval(wilson(rep, self.trials)));
        out.insert(
            "reported_given_detected".into(),
            if det == 0 {
                Value::Null
            } else {
                f(rep as f64 / det as f64)
            },
        );
        out.insert(
            "reported_given_detected_ci95".into(),
            interval(wilson(rep, det)),
        );
        out.insert("report_delay_mean_ci95".into(), mean_interval(&self.delay));
        out.insert("exchanges_ci95".into(), mean_interval(&self.exchanges));
    }

    /// The replan figures (`--policy replan`): `replans` (mean per trial),
    /// `plans_agree` (no trial disagreed), `replans_ci95` and
    /// `disagreeing_trials`.
    pub fn replan_summary(&self, out: &mut Map<String, Value>) {
        out.insert(
            "replans".into(),
            mean_sd(&self.replans).map_or(Value::Null, |(m, _)| f(m)),
        );
        out.insert("plans_agree".into(), Value::Bool(self.disagreed == 0));
        out.insert("replans_ci95".into(), mean_interval(&self.replans));
        out.insert("disagreeing_trials".into(), Value::from(self.disagreed));
    }

    /// The histograms as JSON (`[[value, count], ...]` each), for shards;
    /// with `replan` (`--policy replan`) also `replans` and the count
    /// `disagreed`.
    pub fn histograms_json(&self, replan: bool) -> Value {
        let mut v = json!({
            "trials": self.trials,
            "detection_step": hist_json(&self.detection),
            "report_step": hist_json(&self.report),
            "report_delay": hist_json(&self.delay),
            "exchanges": hist_json(&self.exchanges),
        });
        if replan {
            if let Some(o) = v.as_object_mut() {
                o.insert("replans".into(), hist_json(&self.replans));
                o.insert("disagreed".into(), Value::from(self.disagreed));
            }
        }
        v
    }

    /// Reads [`Tally::histograms_json`] back.
    pub fn from_histograms_json(v: &Value) -> Result<Tally> {
        let t = Tally {
            trials: v
                .get("trials")
                .and_then(Value::as_u64)
                .ok_or_else(|| anyhow!("\"histograms\" has no integer \"trials\""))?,
            detection: hist_from(v.get("detection_step"), "detection_step")?,
            report: hist_from(v.get("report_step"), "report_step")?,
            delay: hist_from(v.get("report_delay"), "report_delay")?,
            exchanges: hist_from(v.get("exchanges"), "exchanges")?,
            replans: match v.get("replans") {
                None => Histogram::new(),
                r => hist_from(r, "replans")?,
            },
            disagreed: match v.get("disagreed") {
                None => 0,
                Some(d) => d
                    .as_u64()
                    .ok_or_else(|| anyhow!("\"histograms\".\"disagreed\" is not an integer"))?,
            },
        };
        let replan = v.get("replans").is_some();
        if count(&t.exchanges) != t.trials
            || (replan && count(&t.replans) != t.trials)
            || t.disagreed > t.trials
            || t.detected() > t.trials
            || t.reported() > t.detected()
            || count(&t.delay) != t.reported()
        {
            return Err(anyhow!(
                "\"histograms\" are inconsistent (counts do not add up to the trials)"
            ));
        }
        Ok(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hist(values: &[u32]) -> Histogram {
        let mut h = Histogram::new();
        for &v in values {
            add(&mut h, v);
        }
        h
    }

    #[test]
    fn nearest_rank_percentiles() {
        // 1..=10: p50 = the 5th value, p90 = the 9th.
        let h = hist(&(1..=10).collect::<Vec<_>>());
        assert_eq!(percentile(&h, 0.5), Some(5));
        assert_eq!(percentile(&h, 0.9), Some(9));
        // 3, 3, 8: p50 rank ceil(1.5) = 2 -> 3; p90 rank ceil(2.7) = 3 -> 8.
        let h = hist(&[8, 3, 3]);
        assert_eq!(percentile(&h, 0.5), Some(3));
        assert_eq!(percentile(&h, 0.9), Some(8));
        assert_eq!(percentile(&Histogram::new(), 0.5), None);
    }

    #[test]
    fn mean_and_sd_of_a_histogram() {
        // 2, 4, 4, 6: mean 4, squares 4 + 0 + 0 + 4 = 8, sd = sqrt(8 / 3).
        let (m, sd) = mean_sd(&hist(&[2, 4, 4, 6])).unwrap();
        assert_eq!(m, 4.0);
        assert!((sd.unwrap() - (8.0f64 / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(mean_sd(&hist(&[7])), Some((7.0, None)));
    }

    #[test]
    fn wilson_interval() {
        // 5 of 10: centre exactly 1/2, half-width z sqrt(0.025 + z^2/400) / (1 + z^2/10).
        let (lo, hi) = wilson(5, 10).unwrap();
        let z = Z95;
        let half = z * (0.025 + z * z / 400.0).sqrt() / (1.0 + z * z / 10.0);
        assert!((lo - (0.5 - half)).abs() < 1e-12 && (hi - (0.5 + half)).abs() < 1e-12);
        assert!((lo - 0.2366).abs() < 1e-4, "{lo}");
        // 0 of 20: lower bound 0, upper z^2/n / (1 + z^2/n).
        let (lo, hi) = wilson(0, 20).unwrap();
        assert_eq!(lo, 0.0);
        assert!((hi - (z * z / 20.0) / (1.0 + z * z / 20.0)).abs() < 1e-12);
    }

    #[test]
    fn merged_tallies_equal_the_whole() {
        let results = [
            (Some(3), Some(5), 2),
            (None, None, 0),
            (Some(7), None, 1),
            (Some(1), Some(1), 4),
        ];
        let mut whole = Tally::default();
        let mut parts = [Tally::default(), Tally::default()];
        for (t, &(d, r, e)) in results.iter().enumerate() {
            let tr = TrialResult {
                target: None,
                detection: d,
                report: r,
                exchanges: e,
                replan: None,
            };
            whole.add(&tr);
            parts[t % 2].add(&tr);
        }
        let mut merged = Tally::default();
        for p in &parts {
            let back = Tally::from_histograms_json(&p.histograms_json(false)).unwrap();
            merged.merge(&back);
        }
        assert_eq!(merged, whole);
        assert_eq!(whole.detected(), 3);
        assert_eq!(whole.reported(), 2);
        assert_eq!(whole.delay, hist(&[2, 0]));
    }
}
