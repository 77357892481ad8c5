//! A run's tracking errors at a campaign's envelope times, as histogram bins: what each run
//! adds to the campaign's percentile envelope (`campaign::stats::Envelope`).
//!
//! Bins are uniform in `asinh(e / 1e-4 m)` with width 0.01: about 1% of the value for errors
//! above a millimetre, 1 micrometre near zero.

use crate::sim::{Recorder, Sample};

const SCALE: f64 = 1e-4;
const WIDTH: f64 = 0.01;
const HALF: i64 = 1450;
/// Bins of an envelope histogram.
pub const BINS: usize = 2 * HALF as usize + 1;
/// Marks a time a run did not reach.
pub const MISSING: u16 = u16::MAX;

/// The bin of error `e`, m.
pub fn bin(e: f64) -> u16 {
    if !e.is_finite() {
        return if e > 0.0 {
            (BINS - 1) as u16
        } else if e < 0.0 {
            0
        } else {
            MISSING
        };
    }
    let k = (libm::asinh(e / SCALE) / WIDTH)
        .round()
        .clamp(-HALF as f64, HALF as f64) as i64;
    (k + HALF) as u16
}

/// The error at the centre of bin `b`, m.
pub fn bin_value(b: usize) -> f64 {
    SCALE * libm::sinh((b as f64 - HALF as f64) * WIDTH)
}

/// Records a run's errors at the envelope times, as bins: `[ex at each time, ey at each time]`.
pub struct EnvelopeRecorder<'a> {
    times: &'a [f64],
    next: usize,
    /// When the next time is due: `times[next] - 1e-6`, or infinity after the last.
    due: f64,
    /// `2 * times.len()` bins; [`MISSING`] where the run ended before the time.
    pub bins: Vec<u16>,
}

impl<'a> EnvelopeRecorder<'a> {
    /// A recorder for `times`.
    pub fn new(times: &'a [f64]) -> Self {
        EnvelopeRecorder {
            times,
            next: 0,
            due: due(times, 0),
            bins: vec![MISSING; 2 * times.len()],
        }
    }
}

/// When time `next` of `times` is due (to within a microsecond), infinity past the last.
fn due(times: &[f64], next: usize) -> f64 {
    times.get(next).map_or(f64::INFINITY, |t| t - 1e-6)
}

impl EnvelopeRecorder<'_> {
    /// Records the sample at time stamp `t` whose errors `x - x_d`, `y - y_d` are `error`.
    #[inline(always)]
    pub fn record_error(&mut self, t: f64, error: impl Fn() -> [f64; 2]) {
        // The first sample at or after each envelope time (to within a microsecond).
        // One comparison per sample (`t >= due` is false for a NaN `t`, as before).
        while t >= self.due && self.next < self.times.len() {
            let [ex, ey] = error();
            let n = self.times.len();
            self.bins[self.next] = bin(ex);
            self.bins[n + self.next] = bin(ey);
            self.next += 1;
            self.due = due(self.times, self.next);
        }
    }
}

impl Recorder for EnvelopeRecorder<'_> {
    #[inline(always)]
    fn record(&mut self, sample: &Sample) {
        self.record_error(sample.t, || sample.inertial_error());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_cover_the_range_with_small_relative_error() {
        for e in [-3.0, -0.2, -1e-3, 0.0, 2e-5, 0.01, 0.25, 7.0] {
            let back = bin_value(bin(e) as usize);
            assert!((back - e).abs() <= 0.006 * e.abs() + 1e-6, "{e} -> {back}");
        }
        assert_eq!(bin(f64::NAN), MISSING);
        assert_eq!(bin(1e9) as usize, BINS - 1);
        assert_eq!(bin(-1e9), 0);
    }
}
