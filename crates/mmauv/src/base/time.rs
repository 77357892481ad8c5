//! The times of a run: every part computes a step's time as `index * h` ([`step_time`]), never
//! by summing steps, and records it as the decimal it is ([`TimeStamps`]).

/// Time stamps that read back as the decimals they are.
///
/// The simulation computes a sample's time as `index * h` (never accumulated), and that is the
/// time the reference, the controller and the integrator see: `3 * 0.1` is
/// `0.30000000000000004` in binary floating point. What is recorded and printed is that time
/// rounded to the decimals of the step `h` (here one): `0.3`, the double nearest the decimal
/// `3 x 0.1`, so that `t == 0.3` holds where a user expects it. The two differ by at most an ulp
/// or two; nothing simulated changes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeStamps {
    /// `10^d`, with `d` the decimals of the step; `None` when the step has too many (more than
    /// 15) for the rounding to be exact, and times are then kept as computed.
    scale: Option<f64>,
}

impl TimeStamps {
    /// Stamps for a step of `h` seconds.
    pub fn new(h: f64) -> Self {
        TimeStamps {
            scale: decimals(h)
                .filter(|d| *d <= 15)
                .map(|d| libm::pow(10.0, d as f64)),
        }
    }

    /// The stamp of the computed time `t`.
    #[inline]
    pub fn stamp(&self, t: f64) -> f64 {
        match self.scale {
            Some(scale) => {
                let n = t * scale;
                // `round(n) / scale` of two exact doubles is correctly rounded: the double
                // nearest the decimal, as long as `round(n)` is an exact integer.
                if n.abs() < 9.0e15 {
                    round(n) / scale
                } else {
                    t
                }
            }
            None => t,
        }
    }

    /// The scale of the stamps (`10^d` for a step of `d` decimals), if any; for the stamps
    /// computed in lanes ([`crate::batch`]).
    pub(crate) fn scale(&self) -> Option<f64> {
        self.scale
    }
}

/// The time of step `index` of a run with RK4 step `h`, `index * h`: how every part of a run
/// computes its times (not by summing steps, so that they do not drift).
#[inline(always)]
pub fn step_time(index: usize, h: f64) -> f64 {
    step_index(index) * h
}

/// Step `index` as the `f64` that [`step_time`] multiplies by the step: exact for any index
/// of a run (below 2^53).
#[inline(always)]
pub fn step_index(index: usize) -> f64 {
    // `usize as f64` is a sequence of instructions on x86-64 (it has no unsigned conversion
    // before AVX-512); `i64 as f64` is one, and the same value for any index below 2^63.
    debug_assert!(i64::try_from(index).is_ok());
    #[allow(clippy::cast_possible_wrap)] // an index of a run's steps is far below 2^63
    let i = index as i64;
    i as f64
}

/// `x.round()` (half away from zero) for `|x| < 9e15`, without the library call that
/// `f64::round` is on the x86-64 baseline (about 24 instructions of every control sample).
/// `x - trunc(x)` is exact, and so is the integer `trunc(x) +- 1`.
#[inline(always)]
fn round(x: f64) -> f64 {
    debug_assert!(x.abs() < 9.0e15);
    #[allow(clippy::cast_possible_truncation)] // |x| < 9e15 fits an i64 exactly
    let whole = x as i64 as f64;
    let frac = x - whole;
    let n = if frac >= 0.5 {
        whole + 1.0
    } else if frac <= -0.5 {
        whole - 1.0
    } else {
        whole
    };
    // `-0.3` rounds to `-0.0`, as `f64::round` has it (`whole` is `+0.0` there).
    n.copysign(x)
}

/// The decimals of the shortest decimal that reads back as `h` (`0.1` -> 1, `0.025` -> 3,
/// `1e-5` -> 5, `2.0` -> 0).
fn decimals(h: f64) -> Option<u32> {
    if !h.is_finite() {
        return None;
    }
    let mut buf = ryu::Buffer::new();
    let text = buf.format_finite(h);
    let (mantissa, exponent) = match text.split_once(['e', 'E']) {
        Some((m, e)) => (m, e.parse::<i32>().ok()?),
        None => (text, 0),
    };
    let after_point = mantissa
        .split_once('.')
        .map_or(0, |(_, f)| f.trim_end_matches('0').len() as i32);
    u32::try_from((after_point - exponent).max(0)).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stamps' rounding is `f64::round`, bit for bit, over its whole range: halves, the
    /// doubles next to them, signed zeros, and every magnitude up to the limit.
    #[test]
    fn round_is_f64_round() {
        let mut xs = vec![
            0.0, -0.0, 0.3, -0.3, 0.5, -0.5, 1.5, -2.5, 8.99e15, -8.99e15,
        ];
        for k in -2000..2000_i32 {
            let half = f64::from(k) + 0.5;
            xs.extend([half, half.next_up(), half.next_down()]);
        }
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        for i in 0..100_000_u32 {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let u = (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            xs.push(u * 2f64.powi((i % 54) as i32));
        }
        for x in xs.into_iter().filter(|x| x.abs() < 9.0e15) {
            assert_eq!(round(x).to_bits(), x.round().to_bits(), "round({x:e})");
        }
    }

    #[test]
    fn time_stamps_read_back_as_the_decimals_they_are() {
        assert_eq!(decimals(0.1), Some(1));
        assert_eq!(decimals(0.025), Some(3));
        assert_eq!(decimals(1e-5), Some(5));
        assert_eq!(decimals(2.0), Some(0));
        assert_eq!(decimals(1.5e-7), Some(8));
        let s = TimeStamps::new(0.1);
        assert_ne!(3.0 * 0.1, 0.3);
        assert_eq!(s.stamp(3.0 * 0.1), 0.3);
        assert_eq!(s.stamp(39.0 * 0.1), 3.9);
        for k in 0..20_000u32 {
            let t = f64::from(k) * 0.1;
            let stamp = s.stamp(t);
            // The stamp is the double nearest the decimal k/10, within an ulp or two of t.
            assert_eq!(
                stamp,
                format!("{}.{}", k / 10, k % 10).parse::<f64>().unwrap()
            );
            assert!((stamp - t).abs() <= 2.0 * f64::EPSILON * t.max(1.0), "{k}");
        }
        let s = TimeStamps::new(0.05);
        assert_eq!(s.stamp(7.0 * 0.05), 0.35);
        // A step with too many decimals keeps the computed times.
        let odd = TimeStamps::new(1.0 / 3.0);
        assert_eq!(odd.stamp(7.0 * (1.0 / 3.0)), 7.0 * (1.0 / 3.0));
    }
}
