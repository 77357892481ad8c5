//! Desired trajectories `q_d(t) = [x_d, y_d]` with their first two time derivatives, as the
//! controller needs them (Section 2 uses `q_d_dot`; `docs/model.md` §6 adds `q_d_ddot`).
//!
//! - [`PaperDive`]: the path of Section 4 in the general form of `docs/model.md` §8.
//! - [`Line`] and [`Sine`]: a straight line, and a depth oscillation around one.
//! - [`Waypoints`]: a natural cubic spline through `(t, x, y)` points.

mod line;
mod paper_dive;
mod waypoints;

pub use line::{Line, Sine};
pub use paper_dive::PaperDive;
pub use waypoints::{Waypoints, natural_spline_second_derivatives};

/// The reference at one instant, in the inertial frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefSample<R = f64> {
    /// `q_d = [x_d, y_d]`, m.
    pub q: [R; 2],
    /// `q_d_dot`, m/s.
    pub q_dot: [R; 2],
    /// `q_d_ddot`, m/s^2.
    pub q_ddot: [R; 2],
}

crate::soa!(RefSample { q, q_dot, q_ddot });

impl Default for RefSample {
    fn default() -> Self {
        RefSample {
            q: [0.0; 2],
            q_dot: [0.0; 2],
            q_ddot: [0.0; 2],
        }
    }
}

impl RefSample {
    /// The sample from `[value, rate, acceleration]` of `x_d` and of `y_d`.
    #[inline]
    pub fn from_axes(x: [f64; 3], y: [f64; 3]) -> Self {
        RefSample {
            q: [x[0], y[0]],
            q_dot: [x[1], y[1]],
            q_ddot: [x[2], y[2]],
        }
    }
}

/// A desired trajectory.
pub trait Reference {
    /// The reference at time `t`, s.
    fn sample(&self, t: f64) -> RefSample;
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Central differences of `q` and `q_dot` against the analytic derivatives, at `t`.
    pub(crate) fn assert_derivatives_match(r: &impl Reference, t: f64, tol: f64) {
        let eps = 1e-4;
        let (a, b, c) = (r.sample(t - eps), r.sample(t), r.sample(t + eps));
        for i in 0..2 {
            let dq = (c.q[i] - a.q[i]) / (2.0 * eps);
            let ddq = (c.q_dot[i] - a.q_dot[i]) / (2.0 * eps);
            assert!(
                (dq - b.q_dot[i]).abs() < tol,
                "q_dot[{i}] at {t}: fd {dq} vs {}",
                b.q_dot[i]
            );
            assert!(
                (ddq - b.q_ddot[i]).abs() < tol,
                "q_ddot[{i}] at {t}: fd {ddq} vs {}",
                b.q_ddot[i]
            );
        }
    }
}
