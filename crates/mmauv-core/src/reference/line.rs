//! Straight lines, and depth oscillations around them.

use super::{RefSample, Reference};
use crate::real::Real;

/// `q_d = [x0 + vx t, y0 + vy t]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Line<R = f64> {
    /// `x_d(0)`, m.
    pub x0: R,
    /// `y_d(0)`, m.
    pub y0: R,
    /// Horizontal velocity, m/s.
    pub vx: R,
    /// Vertical velocity, m/s (negative dives).
    pub vy: R,
}

crate::soa!(Line { x0, y0, vx, vy });

impl<R: Real> Line<R> {
    /// The sample at time `t`, each lane at its own.
    #[inline(always)]
    pub fn sample_in(&self, t: R) -> RefSample<R> {
        let zero = t.c(0.0);
        RefSample {
            q: [self.x0 + self.vx * t, self.y0 + self.vy * t],
            q_dot: [self.vx, self.vy],
            q_ddot: [zero, zero],
        }
    }
}

impl Reference for Line {
    fn sample(&self, t: f64) -> RefSample {
        self.sample_in(t)
    }
}

/// A [`Line`] with a depth oscillation `amplitude * sin(omega t + phase)` added to `y_d`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sine<R = f64> {
    /// The line oscillated around.
    pub line: Line<R>,
    /// Amplitude, m.
    pub amplitude: R,
    /// Angular frequency, rad/s.
    pub omega: R,
    /// Phase, rad.
    pub phase: R,
}

crate::soa!(Sine {
    line,
    amplitude,
    omega,
    phase
});

impl<R: Real> Sine<R> {
    /// The sample at time `t`, each lane at its own (`sin_cos` by `libm`'s algorithm in every
    /// lane).
    #[inline(always)]
    pub fn sample_in(&self, t: R) -> RefSample<R> {
        let mut out = self.line.sample_in(t);
        let (sn, cs) = (self.omega * t + self.phase).sin_cos();
        let (a, w) = (self.amplitude, self.omega);
        out.q[1] += a * sn;
        out.q_dot[1] += a * w * cs;
        out.q_ddot[1] = out.q_ddot[1] - a * w * w * sn;
        out
    }
}

impl Reference for Sine {
    fn sample(&self, t: f64) -> RefSample {
        self.sample_in(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::tests::assert_derivatives_match;

    #[test]
    fn a_line_moves_at_constant_velocity() {
        let l = Line {
            x0: 1.0,
            y0: -2.0,
            vx: 0.5,
            vy: -0.1,
        };
        let s = l.sample(10.0);
        assert_eq!(s.q, [6.0, -3.0]);
        assert_eq!(s.q_dot, [0.5, -0.1]);
        assert_eq!(s.q_ddot, [0.0, 0.0]);
    }

    #[test]
    fn sine_derivatives_match_finite_differences() {
        let s = Sine {
            line: Line {
                x0: 0.0,
                y0: -1.0,
                vx: 0.02,
                vy: 0.0,
            },
            amplitude: 0.5,
            omega: 0.05,
            phase: 0.3,
        };
        for t in [0.0, 13.0, 77.0, 400.0] {
            assert_derivatives_match(&s, t, 1e-8);
        }
        assert!((s.sample(0.0).q[1] - (-1.0 + 0.5 * libm::sin(0.3))).abs() < 1e-15);
    }
}
