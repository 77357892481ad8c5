//! The desired trajectory of Section 4.

use super::{RefSample, Reference};
use crate::real::{Mask, Real};

/// Section 4's path in the general form of `docs/model.md` §8: a constant-speed advance in `x`
/// with a smooth dive of depth `2 a` in `y`:
///
/// ```text
/// x_d = x0 + speed t
/// y_d = y0                                     t <= t1
///     = y0 - a (1 - cos(omega (t - t1)))       t1 < t <= t1 + pi/omega
///     = y0 - 2 a                               t > t1 + pi/omega
/// ```
///
/// The paper prints `2 cos(0.01 t) - 2.2` for the middle piece, which jumps by about 4 m at both
/// ends; the shifted cosine is continuous with zero slope at the joints (`docs/model.md` §8). Its
/// second derivative jumps by `a omega^2` at the joints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperDive<R = f64> {
    /// `x_d(0)`, m (paper: 0.1).
    pub x0: R,
    /// `x_d_dot`, m/s (paper: 0.01).
    pub speed: R,
    /// Height before the dive, m (paper: -0.2).
    pub y0: R,
    /// Half the dive depth `a`, m (paper: 2).
    pub amplitude: R,
    /// Angular frequency of the dive, rad/s (paper: 0.01).
    pub omega: R,
    /// Start of the dive `t1`, s (paper: 300).
    pub t_start: R,
}

impl Default for PaperDive {
    /// The paper's trajectory.
    fn default() -> Self {
        PaperDive {
            x0: 0.1,
            speed: 0.01,
            y0: -0.2,
            amplitude: 2.0,
            omega: 0.01,
            t_start: 300.0,
        }
    }
}

crate::soa!(PaperDive {
    x0,
    speed,
    y0,
    amplitude,
    omega,
    t_start
});

impl<R: Real> PaperDive<R> {
    /// The sample at time `t`, each lane at its own: the pieces selected per lane, `sin_cos`
    /// computed only when a lane is in the dive (lanes outside it take an argument of the fast
    /// path, and their values are dropped).
    #[inline(always)]
    pub fn sample_in(&self, t: R) -> RefSample<R> {
        let zero = t.c(0.0);
        let tau = t - self.t_start;
        let before = tau.le(zero);
        let dive = !before & tau.le(t.c(core::f64::consts::PI) / self.omega);
        let (a, w) = (self.amplitude, self.omega);
        let level = R::select(before, self.y0, self.y0 - a * 2.0);
        let y = if dive.any() {
            // `libm::sincos` returns exactly `libm::sin` and `libm::cos` (the same kernels; below
            // 2^-26 `sin` returns `x`, which `k_sin` rounds to as well), with one reduction.
            let (sn, cs) = R::select(dive, w * tau, t.c(0.5)).sin_cos();
            [
                R::select(dive, self.y0 - a * (t.c(1.0) - cs), level),
                R::select(dive, -a * w * sn, zero),
                R::select(dive, -a * w * w * cs, zero),
            ]
        } else {
            [level, zero, zero]
        };
        RefSample {
            q: [self.x0 + self.speed * t, y[0]],
            q_dot: [self.speed, y[1]],
            q_ddot: [zero, y[2]],
        }
    }
}

impl Reference for PaperDive {
    fn sample(&self, t: f64) -> RefSample {
        self.sample_in(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::tests::assert_derivatives_match;

    #[test]
    fn paper_trajectory_values_at_key_times() {
        let r = PaperDive::default();
        let s0 = r.sample(0.0);
        assert_eq!(s0.q, [0.1, -0.2]);
        // The initial errors of Section 4: x_e(0) = -0.1 m, y_e(0) = 0.2 m for a vehicle at 0.
        assert_eq!([0.0 - s0.q[0], 0.0 - s0.q[1]], [-0.1, 0.2]);
        let mid = r.sample(300.0 + 50.0 * core::f64::consts::PI);
        assert!((mid.q[1] - (-2.2)).abs() < 1e-12);
        assert_eq!(r.sample(1000.0).q, [10.1, -4.2]);
    }

    #[test]
    fn paper_trajectory_is_continuous_with_zero_slope_at_the_joints() {
        let r = PaperDive::default();
        let t2 = 300.0 + 100.0 * core::f64::consts::PI;
        for t in [300.0, t2] {
            let (a, b) = (r.sample(t - 1e-9), r.sample(t + 1e-9));
            assert!((a.q[1] - b.q[1]).abs() < 1e-9);
            assert!((a.q_dot[1] - b.q_dot[1]).abs() < 1e-9);
        }
    }

    #[test]
    fn paper_trajectory_peak_speed_is_below_the_papers_bound() {
        // Section 4: sqrt(x_d_dot^2 + y_d_dot^2) < 0.025 m/s; the peak is sqrt(0.01^2 + 0.02^2).
        let r = PaperDive::default();
        let peak = (0..=10000)
            .map(|i| {
                let s = r.sample(i as f64 * 0.1);
                libm::sqrt(s.q_dot[0] * s.q_dot[0] + s.q_dot[1] * s.q_dot[1])
            })
            .fold(0.0, f64::max);
        assert!(peak < 0.025);
        assert!((peak - libm::sqrt(0.0005)).abs() < 1e-6);
    }

    #[test]
    fn paper_trajectory_derivatives_match_finite_differences() {
        let r = PaperDive::default();
        for t in [10.0, 320.0, 400.0, 550.0, 700.0] {
            assert_derivatives_match(&r, t, 1e-7);
        }
    }
}
