//! The plant state (`docs/model.md` §4).

use crate::real::Real;

/// The nine states of the vehicle and its moving mass, in the paper's notation.
///
/// SNAME users know `x, y, theta, u, v, r` as `x`, `-z`, `theta`, `u`, `w`, `q`: `y` here is
/// height (gravity along `-y`), so diving means `y` decreasing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State<R = f64> {
    /// Inertial horizontal position of the centre of buoyancy, m.
    pub x: R,
    /// Inertial height of the centre of buoyancy, m (up is positive).
    pub y: R,
    /// Pitch angle, rad, counter-clockwise positive (nose up).
    pub theta: R,
    /// Surge velocity in the body frame, m/s.
    pub u: R,
    /// Heave velocity in the body frame, m/s.
    pub v: R,
    /// Pitch rate, rad/s.
    pub r: R,
    /// Offset of the point mass from the centre of buoyancy along the body x axis, m.
    pub s: R,
    /// Velocity of the point mass along the slot, m/s.
    pub s_dot: R,
    /// Servo force on the point mass, the interaction force of eq. (4), N (a state through the
    /// lag of eq. (21)).
    pub w1: R,
}

crate::soa!(State {
    x,
    y,
    theta,
    u,
    v,
    r,
    s,
    s_dot,
    w1
});

impl Default for State {
    fn default() -> Self {
        State::from_array([0.0; 9])
    }
}

impl State {
    /// Number of states.
    pub const LEN: usize = 9;
    /// State names as used in files and outputs, in the order of [`State::to_array`].
    pub const NAMES: [&'static str; 9] = ["x", "y", "theta", "u", "v", "r", "s", "s_dot", "w1"];

    /// True when every state is finite.
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|v| v.is_finite())
    }

    /// The tracking error in the body frame, `e_q = R^T(theta) (q - q_d)` (Section 2), m, for
    /// the desired position `q_d = [x_d, y_d]`.
    #[inline]
    pub fn body_error(&self, q_d: [f64; 2]) -> [f64; 2] {
        self.body_error_at(&PitchTrig::of(self.theta), q_d)
    }

    /// [`State::body_error`] with `sin` and `cos` of the pitch angle taken from `trig` (when it
    /// holds them for this state's `theta`).
    #[inline]
    pub fn body_error_at(&self, trig: &PitchTrig, q_d: [f64; 2]) -> [f64; 2] {
        self.body_error_with(trig.at(self.theta), q_d)
    }
}

impl<R: Real> State<R> {
    /// The states as an array in the order of [`State::NAMES`].
    #[inline(always)]
    pub fn to_array(&self) -> [R; 9] {
        [
            self.x, self.y, self.theta, self.u, self.v, self.r, self.s, self.s_dot, self.w1,
        ]
    }

    /// The inverse of [`State::to_array`].
    #[inline(always)]
    pub fn from_array(a: [R; 9]) -> Self {
        let [x, y, theta, u, v, r, s, s_dot, w1] = a;
        State {
            x,
            y,
            theta,
            u,
            v,
            r,
            s,
            s_dot,
            w1,
        }
    }

    /// `x + a k`, state by state (an RK4 stage's `x + a k`).
    #[inline(always)]
    pub fn axpy(&self, a: R, k: &State<R>) -> State<R> {
        let (mut x, k) = (self.to_array(), k.to_array());
        for i in 0..9 {
            x[i] += a * k[i];
        }
        State::from_array(x)
    }

    /// `e_q = R^T(theta) (q - q_d)` with `(sin(theta), cos(theta))` given.
    #[inline(always)]
    pub fn body_error_with(&self, (sn, cs): (R, R), q_d: [R; 2]) -> [R; 2] {
        let ex = self.x - q_d[0];
        let ey = self.y - q_d[1];
        [cs * ex + sn * ey, -sn * ex + cs * ey]
    }
}

/// `sin` and `cos` of a pitch angle, kept with the angle.
///
/// Several parts of one control sample need them at the same state: the controller, the
/// recorded tracking error and the first RK4 stage. The simulation computes them once per
/// sample and hands them to each. [`PitchTrig::at`] returns the kept values only for the very
/// angle they were computed at (bit for bit), and computes them afresh for any other angle,
/// so a `PitchTrig` never gives stale values: the results are the same with or without it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PitchTrig {
    theta: f64,
    sin: f64,
    cos: f64,
}

impl PitchTrig {
    /// `sin` and `cos` of `theta`.
    #[inline(always)]
    pub fn of(theta: f64) -> Self {
        let (sin, cos) = crate::math::sin_cos(theta);
        PitchTrig { theta, sin, cos }
    }

    /// `(sin(theta), cos(theta))`: the kept values when `theta` is the angle they were
    /// computed at, computed now otherwise.
    #[inline(always)]
    pub fn at(&self, theta: f64) -> (f64, f64) {
        if theta.to_bits() == self.theta.to_bits() {
            (self.sin, self.cos)
        } else {
            crate::math::sin_cos(theta)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_round_trip_keeps_every_state_in_its_named_place() {
        let a = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0];
        let st = State::from_array(a);
        assert_eq!(st.to_array(), a);
        assert_eq!((st.theta, st.r, st.w1), (3.0, 6.0, 9.0));
        assert_eq!(State::NAMES[7], "s_dot");
    }

    #[test]
    fn the_body_error_rotates_the_inertial_error_into_the_body_frame() {
        // Nose up by 90 degrees: the body x axis points up, so an error straight up is all surge.
        let st = State {
            y: 1.0,
            theta: core::f64::consts::FRAC_PI_2,
            ..State::default()
        };
        let [e1, e2] = st.body_error([0.0, 0.0]);
        assert!((e1 - 1.0).abs() < 1e-15 && e2.abs() < 1e-15, "{e1} {e2}");
    }

    #[test]
    fn pitch_trig_gives_its_values_only_at_its_own_angle() {
        let t = PitchTrig::of(0.3);
        assert_eq!(t.at(0.3), crate::math::sin_cos(0.3));
        // Any other angle, even the next double or the other zero, is computed afresh.
        let next = f64::from_bits(0.3f64.to_bits() + 1);
        assert_eq!(t.at(next), crate::math::sin_cos(next));
        assert_ne!(t.at(next).0.to_bits(), t.at(0.3).0.to_bits());
        let zero = PitchTrig::of(0.0);
        assert_eq!(zero.at(-0.0).0.to_bits(), (-0.0f64).to_bits());
        // A NaN angle gives NaN either way.
        assert!(PitchTrig::of(f64::NAN).at(f64::NAN).0.is_nan());
    }

    #[test]
    fn non_finite_states_are_detected() {
        let mut st = State::default();
        assert!(st.is_finite());
        st.v = f64::NAN;
        assert!(!st.is_finite());
    }
}
