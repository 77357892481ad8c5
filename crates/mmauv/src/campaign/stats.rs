//! Statistics of a campaign: percentiles of metrics, the success rate with its confidence
//! interval, and the percentile envelope of the tracking errors over time.
//!
//! The envelope is kept as histograms: at each of a fixed set of times, each run adds one count
//! to the bin of its `x - x_d` and of its `y - y_d`. Counts add up in any order, so the envelope
//! is the same for any thread count, sharding or resumption, and its memory does not grow with
//! the number of runs. Bins are uniform in `asinh(e / 1e-4 m)` with width 0.01: about 1% of the
//! value for errors above a millimetre, 1 micrometre near zero.

use serde::Serialize;

use crate::record::envelope::{BINS, MISSING, bin_value};

/// Number of envelope times over the base scenario's duration (plus the start).
pub const ENVELOPE_INTERVALS: usize = 200;
/// The envelope times for a run of `duration` seconds.
pub fn envelope_times(duration: f64) -> Vec<f64> {
    (0..=ENVELOPE_INTERVALS)
        .map(|j| duration * j as f64 / ENVELOPE_INTERVALS as f64)
        .collect()
}

/// Envelope histograms summed over runs.
#[derive(Clone, Debug, PartialEq)]
pub struct Envelope {
    /// The times, s.
    pub times: Vec<f64>,
    /// `counts[signal][time][bin]`, signal 0 `x - x_d`, 1 `y - y_d`.
    counts: Vec<Vec<Vec<u32>>>,
}

impl Envelope {
    /// An empty envelope over `times`.
    pub fn new(times: Vec<f64>) -> Self {
        let n = times.len();
        Envelope {
            times,
            counts: vec![vec![vec![0; BINS]; n]; 2],
        }
    }

    /// Adds one run's bins (as recorded by [`crate::record::EnvelopeRecorder`]).
    pub fn add(&mut self, bins: &[u16]) {
        let n = self.times.len();
        for signal in 0..2 {
            for j in 0..n {
                match bins.get(signal * n + j) {
                    Some(&b) if b != MISSING && (b as usize) < BINS => {
                        self.counts[signal][j][b as usize] += 1
                    }
                    _ => {}
                }
            }
        }
    }

    /// The `q`-quantile (0 to 1) of `signal` at each time, `NaN` where no run reached it.
    pub fn quantile(&self, signal: usize, q: f64) -> Vec<f64> {
        self.counts[signal]
            .iter()
            .map(|hist| {
                let total: u64 = hist.iter().map(|&c| c as u64).sum();
                if total == 0 {
                    return f64::NAN;
                }
                let target = (q * total as f64).ceil().max(1.0) as u64;
                let mut seen = 0;
                for (b, &c) in hist.iter().enumerate() {
                    seen += c as u64;
                    if seen >= target {
                        return bin_value(b);
                    }
                }
                bin_value(BINS - 1)
            })
            .collect()
    }
}

/// Summary statistics of one metric over runs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MetricStats {
    /// Runs with a value.
    pub count: usize,
    /// Mean.
    pub mean: Option<f64>,
    /// Least value.
    pub min: Option<f64>,
    /// 5th percentile.
    pub p5: Option<f64>,
    /// Median.
    pub p50: Option<f64>,
    /// 95th percentile.
    pub p95: Option<f64>,
    /// Greatest value.
    pub max: Option<f64>,
}

/// The `q`-quantile of sorted `v` by linear interpolation between order statistics (NumPy's
/// default, "type 7").
pub fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let h = q * (sorted.len() - 1) as f64;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    Some(sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo]))
}

impl MetricStats {
    /// Statistics of `values` (any order).
    pub fn of(mut values: Vec<f64>) -> Self {
        values.sort_by(f64::total_cmp);
        let n = values.len();
        // Summed in sorted order, so the mean does not depend on the order runs finished in.
        let mean = (n > 0).then(|| values.iter().sum::<f64>() / n as f64);
        MetricStats {
            count: n,
            mean,
            min: values.first().copied(),
            p5: quantile(&values, 0.05),
            p50: quantile(&values, 0.5),
            p95: quantile(&values, 0.95),
            max: values.last().copied(),
        }
    }
}

/// The Wilson score interval at 95% for `k` successes in `n` trials.
pub fn wilson(k: u64, n: u64) -> Option<[f64; 2]> {
    if n == 0 {
        return None;
    }
    let z = 1.959_963_984_540_054_f64;
    let (n, p) = (n as f64, k as f64 / n as f64);
    let denom = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / denom;
    let half = z / denom * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt();
    // At the ends the interval touches 0 or 1 exactly (rounding would leave 1 - 1e-16).
    let lo = if k == 0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let hi = if k as f64 == n {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    Some([lo, hi])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::envelope::bin;

    #[test]
    fn quantiles_interpolate_like_numpy() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&v, 0.0), Some(1.0));
        assert_eq!(quantile(&v, 0.5), Some(2.5));
        // numpy.percentile([1, 2, 3, 4], 95) = 3.8499999999999996.
        assert_eq!(quantile(&v, 0.95), Some(3.8499999999999996));
        assert_eq!(quantile(&[], 0.5), None);
        let s = MetricStats::of(vec![4.0, 1.0, 3.0, 2.0]);
        assert_eq!(
            (s.count, s.mean, s.min, s.max),
            (4, Some(2.5), Some(1.0), Some(4.0))
        );
    }

    #[test]
    fn the_wilson_interval_matches_scipy() {
        // scipy.stats.binomtest(950, 1000).proportion_ci(method='wilson'):
        // (0.9346861797557491, 0.9618697376072511); for 10 of 10: (0.7224672001371109, 1.0).
        let [lo, hi] = wilson(950, 1000).unwrap();
        assert!((lo - 0.9346861797557491).abs() < 1e-12 && (hi - 0.9618697376072511).abs() < 1e-12);
        let [lo, hi] = wilson(10, 10).unwrap();
        assert!((lo - 0.7224672001371109).abs() < 1e-12 && hi == 1.0);
        assert_eq!(wilson(0, 0), None);
    }

    #[test]
    fn envelope_quantiles_come_from_the_summed_histograms() {
        let times = vec![0.0, 1.0];
        let mut env = Envelope::new(times);
        for k in 0..100 {
            let e = k as f64 / 100.0;
            env.add(&[bin(e), bin(e), bin(-e), MISSING]);
        }
        let p50 = env.quantile(0, 0.5);
        assert!((p50[0] - 0.49).abs() < 0.03, "{p50:?}");
        let low = env.quantile(1, 0.05);
        assert!((low[0] + 0.95).abs() < 0.05, "{low:?}");
        assert!(env.quantile(1, 0.5)[1].is_nan());
    }
}
