//! The reference seen in its own path frame: the path angle, the speed along the path and the
//! along-track and cross-track errors, shared by the baseline controllers ([`super::Pid`],
//! [`super::Lqr`]).
//!
//! With the desired velocity `q_d_dot = V [cos(chi_d), sin(chi_d)]` (`V = |q_d_dot|`, `chi_d` the
//! path angle, positive climbing), the tangent is `t = [cos(chi_d), sin(chi_d)]` and the normal
//! `n = [-sin(chi_d), cos(chi_d)]` (to the left of the tangent: up on a level path). The
//! errors are `e_at = t . (q - q_d)` (positive ahead of the reference) and
//! `e_ct = n . (q - q_d)` (positive above the path; `y - y_d` on a level path).
//! The path angle turns at `chi_d_dot = (x_d' y_d'' - y_d' x_d'') / V^2`.

use crate::real::Real;
use crate::{RefSample, State};

/// Below this speed, m/s, the reference is taken as standing still: level path, no turn.
pub const STILL: f64 = 1e-9;

/// The reference in its path frame and the vehicle's errors in it, in any [`Real`] (one run,
/// or one per SIMD lane).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PathErrors<R = f64> {
    /// Path angle `chi_d = atan2(y_d', x_d')`, rad (0 for a reference standing still).
    pub chi: R,
    /// `(sin(chi_d), cos(chi_d))`.
    pub trig: (R, R),
    /// Speed along the path `V = |q_d_dot|`, m/s.
    pub speed: R,
    /// Turn rate of the path `chi_d_dot`, rad/s.
    pub chi_dot: R,
    /// Along-track error `e_at`, m (positive ahead).
    pub along: R,
    /// Cross-track error `e_ct`, m (positive above the path).
    pub cross: R,
    /// Its rate `n . (q_dot - q_d_dot)` from the measured velocity (eq. (1)), m/s.
    pub cross_dot: R,
    /// Along-track speed of the vehicle `t . q_dot`, m/s.
    pub along_speed: R,
}

impl<R: Real> PathErrors<R> {
    /// The errors of `st` against the reference `rf`.
    #[inline(always)]
    pub fn new(st: &State<R>, rf: &RefSample<R>) -> Self {
        Self::with_trig(st, st.theta.sin_cos(), rf)
    }

    /// [`PathErrors::new`] with `(sin(theta), cos(theta))` of the measured pitch given.
    #[inline(always)]
    pub fn with_trig(st: &State<R>, (sn, cs): (R, R), rf: &RefSample<R>) -> Self {
        let [xd, yd] = rf.q_dot;
        let speed = per_lane2(xd, yd, libm::hypot);
        // Both arms, each lane taking its own: for a reference standing still the angle's
        // arm is unused (and may divide by zero).
        let moving = speed.gt(speed.c(STILL));
        let zero = speed.c(0.0);
        let chi = R::select(moving, per_lane2(yd, xd, libm::atan2), zero);
        let chi_dot = R::select(
            moving,
            (xd * rf.q_ddot[1] - yd * rf.q_ddot[0]) / (speed * speed),
            zero,
        );
        let (sc, cc) = chi.sin_cos();
        let (ex, ey) = (st.x - rf.q[0], st.y - rf.q[1]);
        // Eq. (1): q_dot = R(theta) nu.
        let qx = cs * st.u - sn * st.v;
        let qy = sn * st.u + cs * st.v;
        PathErrors {
            chi,
            trig: (sc, cc),
            speed,
            chi_dot,
            along: cc * ex + sc * ey,
            cross: -sc * ex + cc * ey,
            cross_dot: -sc * (qx - xd) + cc * (qy - yd),
            along_speed: cc * qx + sc * qy,
        }
    }
}

/// `a` wrapped into `(-pi, pi]`, rad.
#[inline(always)]
pub fn wrap<R: Real>(a: R) -> R {
    use core::f64::consts::PI;
    let two_pi = 2.0 * PI;
    let w = a - per_lane((a + PI) / two_pi, libm::floor) * two_pi;
    R::select(w.le(w.c(-PI)), w + two_pi, w)
}

/// `f` of each lane of `x`: the scalar function lane by lane (`libm`'s, as the `f64` code
/// calls it; for `f64` it is the call itself). For the functions [`Real`] does not vectorise.
#[inline(always)]
pub(crate) fn per_lane<R: Real>(x: R, f: impl Fn(f64) -> f64) -> R {
    R::from_fn(x.cx(), |j| f(x.lane(j)))
}

/// `f` of each lane of `x` and `y` ([`per_lane`] for two arguments).
#[inline(always)]
pub(crate) fn per_lane2<R: Real>(x: R, y: R, f: impl Fn(f64, f64) -> f64) -> R {
    R::from_fn(x.cx(), |j| f(x.lane(j), y.lane(j)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_on_a_level_path_are_the_inertial_ones() {
        let rf = RefSample {
            q: [1.0, -0.2],
            q_dot: [0.01, 0.0],
            q_ddot: [0.0, 0.0],
        };
        let st = State {
            x: 0.9,
            y: 0.1,
            u: 0.02,
            ..State::default()
        };
        let p = PathErrors::new(&st, &rf);
        assert_eq!(p.chi, 0.0);
        assert!((p.along + 0.1).abs() < 1e-15 && (p.cross - 0.3).abs() < 1e-15);
        assert!((p.along_speed - 0.02).abs() < 1e-15 && p.cross_dot.abs() < 1e-15);
    }

    #[test]
    fn a_diving_path_turns_the_frame_nose_down() {
        // Diving at 45 degrees, curving towards level (y_d'' > 0): chi = -pi/4, chi_dot > 0.
        let rf = RefSample {
            q: [0.0, 0.0],
            q_dot: [0.01, -0.01],
            q_ddot: [0.0, 1e-4],
        };
        let st = State {
            y: 1.0,
            ..State::default()
        };
        let p = PathErrors::new(&st, &rf);
        assert!((p.chi + core::f64::consts::FRAC_PI_4).abs() < 1e-15);
        assert!((p.chi_dot - 0.01 * 1e-4 / 2e-4).abs() < 1e-15);
        // One metre above the origin: above the path (cross > 0) and ahead of it (along < 0
        // would be behind: moving down the path is ahead, up is behind).
        assert!((p.cross - core::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15);
        assert!((p.along + core::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15);
        assert_eq!(PathErrors::new(&st, &RefSample::default()).chi, 0.0);
    }

    #[test]
    fn wrap_keeps_angles_in_the_half_open_interval() {
        use core::f64::consts::PI;
        for (a, w) in [
            (0.1, 0.1),
            (PI, PI),
            (-PI, PI),
            (3.0 * PI, PI),
            (2.0 * PI + 0.5, 0.5),
        ] {
            assert!((wrap(a) - w).abs() < 1e-12, "{a} -> {}", wrap(a));
        }
    }
}
