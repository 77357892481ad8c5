//! Sampled controllers.
//!
//! A [`Controller`] is asked for a [`Command`] once per control sample, from the measured state
//! and the reference at that instant; the command is then held over the control period
//! (READING-NOTES 8). It is never evaluated inside the plant's right-hand side.
//!
//! - [`Backstepping`]: the tracking controller of Section 2 with the point-mass positioning
//!   controller of Section 3.
//! - [`OpenLoop`]: prescribed `F(t)` and `w1c(t)`, to validate the plant against recorded data.

mod backstepping;
mod open_loop;

pub use backstepping::{AlphaDotMode, Backstepping, BacksteppingGains, GainError};
pub use open_loop::{InputSchedule, OpenLoop};

use crate::{RefSample, State};

/// What a controller asks of the actuators for the coming control period.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Command {
    /// Thrust demand `F`, N, before the thruster's saturation (the plant applies
    /// `sat(F)` on `[f_min, f_max]`).
    pub thrust: f64,
    /// Servo command `w1c` of eq. (21), N.
    pub w1c: f64,
    /// The controller's internal signals, for logging; `None` for controllers without them.
    pub tracking: Option<TrackingSignals>,
}

/// The internal signals of the tracking controller at one sample (Sections 2 and 3).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrackingSignals {
    /// Body-frame tracking error `e_q = R^T (q - q_d)`, m.
    pub e_q: [f64; 2],
    /// `z2 = nu + k_e M^-1 e_q - delta`, m/s.
    pub z2: [f64; 2],
    /// `z3 = r - alpha`, rad/s.
    pub z3: f64,
    /// Virtual pitch rate `alpha = [0, 1] sigma`, rad/s.
    pub alpha: f64,
    /// Its time derivative as used in eq. (14), rad/s^2.
    pub alpha_dot: f64,
    /// Lyapunov function `V3`.
    pub v3: f64,
    /// `A = m (g cos(theta) + v_dot + u r)` as used in eq. (14), after the guard, N.
    pub a: f64,
    /// True when the guard on `A` acted at this sample.
    pub a_guarded: bool,
    /// Thrust demand `F = [1, 0] sigma` of eq. (11), before saturation, N.
    pub f_raw: f64,
    /// Point-mass offset demand of eq. (14), before saturation, m.
    pub s_raw: f64,
    /// Commanded offset `s_c`, saturated to the slot, m.
    pub s_c: f64,
    /// Desired servo force `w1^d` of eq. (20), N.
    pub w1d: f64,
}

/// A sampled controller.
pub trait Controller {
    /// The command for the control period starting at `t` (s), from the measured `state` and
    /// the reference sampled at `t`.
    fn command(&mut self, t: f64, state: &State, reference: &RefSample) -> Command;
}

/// `sat(a)` of Remark 1: `a` clamped to `[lo, hi]`. A NaN stays NaN, so that a diverging
/// simulation is detected rather than hidden.
#[inline(always)]
pub fn saturate(a: f64, lo: f64, hi: f64) -> f64 {
    if a < lo {
        lo
    } else if a > hi {
        hi
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saturation_is_the_function_of_remark_1() {
        assert_eq!(saturate(-1.0, 0.0, 500.0), 0.0);
        assert_eq!(saturate(42.0, 0.0, 500.0), 42.0);
        assert_eq!(saturate(501.0, 0.0, 500.0), 500.0);
        assert!(saturate(f64::NAN, 0.0, 1.0).is_nan());
    }
}
