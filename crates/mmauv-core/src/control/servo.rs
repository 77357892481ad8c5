//! The point-mass positioning law of Section 3 (eqs. (20)-(23), `docs/model.md` §5): the
//! servo command `w1c` that makes the mass follow a commanded offset `s_c`, in the paper's form
//! or designed on the first-principles slot equation (`docs/model.md` §11).
//!
//! With the offset error `z_s = s - s_c` (`s_c` held over the sample, `s_c_dot = 0`), the
//! paper's desired servo force of eq. (20)
//!
//! ```text
//! w1d = m (k_d s_dot + s r^2 + k_p z_s)
//! ```
//!
//! turns eq. (19) into `z_s'' + k_d z_s' + k_p z_s = 0`, and the command
//!
//! ```text
//! w1c = w1 + T w1d_dot - k_w T (w1 - w1d)
//! ```
//!
//! makes the force error `w1e = w1 - w1d` of the lag (21) decay as `w1e' = -k_w w1e` (eq. (23)).
//! `w1d_dot = m (k_d s_ddot + s_dot r^2 + 2 s r r_dot + k_p s_dot)` with `s_ddot` of eq. (19) at
//! the measured `w1` and `r_dot` of the controller's model.
//!
//! On the first-principles slot `s_ddot = s r^2 - w1/m - a_hull - g sin(theta)`, with the hull's
//! acceleration along the slot `a_hull = u_dot - v r`, the same design ([`ServoLaw::Full`]) adds
//! the feedforward of gravity and of the hull's acceleration:
//!
//! ```text
//! w1d     = m (k_d s_dot + s r^2 + k_p z_s - a_hull - g sin(theta))
//! w1d_dot = m (k_d s_ddot + s_dot r^2 + 2 s r r_dot + k_p s_dot - g cos(theta) r)
//! ```
//!
//! with `a_hull`, `s_ddot` and `r_dot` from the controller's model at the measured state and
//! `a_hull` held over the sample (its derivative is left out).
//!
//! Any controller that commands an offset owns a [`PointMassServo`] and asks it for `w1c`.

use crate::real::Real;
use crate::{Model, State};

/// Gains of the point-mass loop (the paper's values in brackets: nominal / robustness).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoGains<R = f64> {
    /// `k_d`, 1/s: derivative gain of eq. (20) (1; typically 0.5-5).
    pub k_d: R,
    /// `k_p`, 1/s^2: proportional gain of eq. (20) (0.8; typically 0.1-5). With `k_d`, the mass
    /// follows `s_c` as `z_s'' + k_d z_s' + k_p z_s = 0`.
    pub k_p: R,
    /// `k_w`, 1/s: rate at which the servo force error decays, eq. (23) (10 / 15; typically
    /// 1-100).
    pub k_w: R,
}

crate::soa!(ServoGains { k_d, k_p, k_w });

impl ServoGains {
    /// The gains of the paper's nominal experiment (Figs. 2-4).
    pub fn paper_nominal() -> Self {
        ServoGains {
            k_d: 1.0,
            k_p: 0.8,
            k_w: 10.0,
        }
    }
}

/// Which slot equation the servo law is designed on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ServoLaw {
    /// Section 3 on eq. (19), `s_ddot = s r^2 - w1/m`.
    #[default]
    Paper,
    /// Section 3's design on the first-principles slot equation, with the feedforward of
    /// gravity along the slot and of the hull's acceleration.
    Full,
}

/// What the servo law asks for at one sample.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ServoCommand<R = f64> {
    /// Desired servo force `w1d`, N.
    pub w1d: R,
    /// Servo command `w1c` (Section 3), N.
    pub w1c: R,
}

/// What the controller's model says at the sample, for the servo law: the pitch acceleration
/// and, for [`ServoLaw::Full`], the thrust the controller asks for this period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoContext<R = f64> {
    /// `(sin(theta), cos(theta))` of the measured pitch.
    pub trig: (R, R),
    /// `r_dot` of the controller's model at the measured state, rad/s^2.
    pub r_dot: R,
    /// The controller's thrust demand for the period, N.
    pub thrust: R,
}

impl Default for ServoContext {
    fn default() -> Self {
        ServoContext {
            trig: (0.0, 0.0),
            r_dot: 0.0,
            thrust: 0.0,
        }
    }
}

/// The point-mass positioning law of Section 3, on a controller's copy of the model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointMassServo<R = f64> {
    pub(crate) model: Model<R>,
    pub(crate) gains: ServoGains<R>,
    pub(crate) law: ServoLaw,
}

crate::soa!(PointMassServo { model, gains; law });

impl PointMassServo {
    /// The law with `gains` on the controller's `model` (its own copy of the parameters: `m`,
    /// `g` and the lag `T` are the ones it believes).
    pub fn new(model: Model, gains: ServoGains, law: ServoLaw) -> Self {
        PointMassServo { model, gains, law }
    }
}

impl<R: Real> PointMassServo<R> {
    /// The gains.
    pub fn gains(&self) -> &ServoGains<R> {
        &self.gains
    }

    /// The law.
    pub fn law(&self) -> ServoLaw {
        self.law
    }

    /// The hull's acceleration along the slot, `a_hull = u_dot - v r`, of the controller's
    /// first-principles model at `st` (no disturbance, no current).
    #[inline]
    pub fn hull_acceleration(&self, st: &State<R>, sin_theta: R, thrust: R) -> R {
        let (u_dot, _) = self
            .model
            .surge_slot_accel(st, sin_theta, st.u, thrust, thrust.c(0.0));
        u_dot - st.v * st.r
    }

    /// `w1d_dot` of the paper's law, `m(k_d s_ddot + s_dot r^2 + 2 s r r_dot + k_p s_dot)`, the
    /// derivative of eq. (20) with `s_ddot` of eq. (19) at the measured `w1`, `s_c` held
    /// (`s_c_dot = 0`) and `r_dot` of the controller's model (`docs/model.md` §5).
    #[inline]
    pub fn w1d_dot(&self, st: &State<R>, r_dot: R) -> R {
        let g = &self.gains;
        let r2 = st.r * st.r;
        let s_ddot = st.s * r2 - st.w1 * self.model.inv_mass;
        self.model.mass()
            * (g.k_d * s_ddot + st.s_dot * r2 + st.s * 2.0 * st.r * r_dot + g.k_p * st.s_dot)
    }

    /// The command for an offset `s_c` held over the sample.
    #[inline]
    pub fn command_with(&self, st: &State<R>, s_c: R, cx: &ServoContext<R>) -> ServoCommand<R> {
        let g = &self.gains;
        let m = self.model.mass();
        let lag = self.model.params.moving_mass.lag;
        let (w1d, w1d_dot) = match self.law {
            ServoLaw::Paper => (
                m * (g.k_d * st.s_dot + st.s * st.r * st.r + g.k_p * (st.s - s_c)),
                self.w1d_dot(st, cx.r_dot),
            ),
            ServoLaw::Full => {
                let (sn, cs) = cx.trig;
                let gravity = self.model.vehicle().g;
                let a_hull = self.hull_acceleration(st, sn, cx.thrust);
                let r2 = st.r * st.r;
                let s_ddot = st.s * r2 - st.w1 * self.model.inv_mass - a_hull - gravity * sn;
                (
                    m * (g.k_d * st.s_dot + st.s * r2 + g.k_p * (st.s - s_c)
                        - a_hull
                        - gravity * sn),
                    m * (g.k_d * s_ddot
                        + st.s_dot * r2
                        + st.s * 2.0 * st.r * cx.r_dot
                        + g.k_p * st.s_dot
                        - gravity * cs * st.r),
                )
            }
        };
        let w1c = st.w1 + lag * w1d_dot - g.k_w * lag * (st.w1 - w1d);
        ServoCommand { w1d, w1c }
    }

    /// The command for an offset `s_c` with the controller's thrust demand `thrust`, taking
    /// `r_dot` from the model's heave/pitch solve at `st` (no disturbance: the controller does
    /// not know it).
    pub fn command(&self, st: &State<R>, s_c: R, thrust: R) -> ServoCommand<R> {
        self.command_at(st, st.theta.sin_cos(), s_c, thrust)
    }

    /// [`PointMassServo::command`] with `(sin(theta), cos(theta))` of the measured pitch given.
    #[inline]
    pub fn command_at(&self, st: &State<R>, trig: (R, R), s_c: R, thrust: R) -> ServoCommand<R> {
        let zero = thrust.c(0.0);
        let (_, r_dot) = self.model.heave_pitch_accel(st, trig, st.v, zero, zero);
        self.command_with(
            st,
            s_c,
            &ServoContext {
                trig,
                r_dot,
                thrust,
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::sin_cos;
    use crate::plant::{Dynamics, PaperModel, PlantInput, RigidBody, SlotContact};
    use crate::{EnvSample, ModelParams};
    use proptest::prelude::*;

    fn servo(law: ServoLaw) -> (PointMassServo, Model) {
        let model = Model::new(ModelParams::default());
        (
            PointMassServo::new(model, ServoGains::paper_nominal(), law),
            model,
        )
    }

    fn shifted(st: &State, d: &State, eps: f64) -> State {
        let (a, b) = (st.to_array(), d.to_array());
        State::from_array(core::array::from_fn(|i| a[i] + eps * b[i]))
    }

    fn typical() -> State {
        State {
            theta: 0.2,
            u: 0.1,
            v: -0.05,
            r: 0.03,
            s: 0.04,
            s_dot: 0.01,
            w1: 0.5,
            ..State::default()
        }
    }

    /// Section 3, eq. (23): with w1c as designed, the servo force error obeys w1e_dot = -k_w w1e
    /// under the lag of eq. (21), exactly, on the plant each law is designed on.
    #[test]
    fn the_servo_command_makes_the_force_error_decay_at_rate_k_w() {
        for law in [ServoLaw::Paper, ServoLaw::Full] {
            let (servo, model) = servo(law);
            let st = typical();
            let thrust = 3.0;
            let env = EnvSample::default();
            let cmd = servo.command(&st, -0.02, thrust);
            let input = PlantInput {
                thrust,
                w1c: cmd.w1c,
            };
            let flow = match law {
                ServoLaw::Paper => {
                    PaperModel::new(model).derivative(&st, &input, &env, SlotContact::Free)
                }
                ServoLaw::Full => {
                    RigidBody::new(model).derivative(&st, &input, &env, SlotContact::Free)
                }
            };
            // w1d_dot along the flow with a_hull held: a central difference of w1d with the
            // hull's acceleration frozen at the sample's value.
            let eps = 1e-6;
            let a0 = servo.hull_acceleration(&st, sin_cos(st.theta).0, thrust);
            let w1d = |x: &State| match law {
                ServoLaw::Paper => servo.command(x, -0.02, thrust).w1d,
                ServoLaw::Full => {
                    let sn = sin_cos(x.theta).0;
                    let m = 1.0;
                    let g = servo.gains();
                    m * (g.k_d * x.s_dot + x.s * x.r * x.r + g.k_p * (x.s + 0.02) - a0 - 9.81 * sn)
                }
            };
            let w1d_dot =
                (w1d(&shifted(&st, &flow, eps)) - w1d(&shifted(&st, &flow, -eps))) / (2.0 * eps);
            let w1e_dot = flow.w1 - w1d_dot;
            let k_w = servo.gains().k_w;
            assert!(
                (w1e_dot + k_w * (st.w1 - cmd.w1d)).abs() < 1e-7,
                "{law:?}: {w1e_dot} vs {}",
                -k_w * (st.w1 - cmd.w1d)
            );
        }
    }

    /// The full law on the first-principles plant makes the offset error obey
    /// `z_s'' + k_d z_s' + k_p z_s = -(w1 - w1d)/m` exactly at the sample (the PD of eq. (20)
    /// with the gravity and hull-acceleration terms cancelled).
    #[test]
    fn the_full_law_cancels_gravity_and_the_hulls_acceleration() {
        let (servo, model) = servo(ServoLaw::Full);
        let st = typical();
        let (thrust, s_c) = (3.0, -0.02);
        let cmd = servo.command(&st, s_c, thrust);
        let flow = RigidBody::new(model).derivative(
            &st,
            &PlantInput {
                thrust,
                w1c: cmd.w1c,
            },
            &EnvSample::default(),
            SlotContact::Free,
        );
        let g = servo.gains();
        let z = st.s - s_c;
        let lhs = flow.s_dot + g.k_d * st.s_dot + g.k_p * z;
        assert!((lhs + (st.w1 - cmd.w1d) / 1.0).abs() < 1e-12, "{lhs}");
    }

    proptest! {
        /// `docs/model.md` §5: w1d_dot is the time derivative of w1d of eq. (20) along the plant's
        /// own flow (exact model, no disturbance, s_c held).
        #[test]
        fn w1d_dot_matches_a_central_difference_along_the_plant(
            theta in -0.9..0.9f64, u in -0.4..0.4f64, v in -0.3..0.3f64, r in -0.2..0.2f64,
            s in -0.1..0.1f64, s_dot in -0.05..0.05f64, w1 in -3.0..3.0f64, w1c in -5.0..5.0f64,
        ) {
            let (servo, model) = servo(ServoLaw::Paper);
            let st = State { theta, u, v, r, s, s_dot, w1, ..State::default() };
            let input = PlantInput { thrust: 3.0, w1c };
            let flow = PaperModel::new(model).derivative(&st, &input, &EnvSample::default(), SlotContact::Free);
            let s_c = 0.03;
            let cx = ServoContext { r_dot: 0.0, ..ServoContext::default() };
            let w1d = |x: &State| servo.command_with(x, s_c, &cx).w1d;
            let eps = 1e-6;
            let fd = (w1d(&shifted(&st, &flow, eps)) - w1d(&shifted(&st, &flow, -eps))) / (2.0 * eps);
            let analytic = servo.w1d_dot(&st, flow.r);
            prop_assert!((fd - analytic).abs() <= 1e-6 * (1.0 + analytic.abs()), "fd {fd} analytic {analytic}");
        }
    }

    /// Eq. (20) with the mass on target and at rest, no pitch rate: nothing to do.
    #[test]
    fn a_mass_at_rest_on_target_needs_no_force() {
        let (servo, _) = servo(ServoLaw::Paper);
        let st = State {
            s: 0.05,
            ..State::default()
        };
        assert_eq!(
            servo.command(&st, 0.05, 0.0),
            ServoCommand { w1d: 0.0, w1c: 0.0 }
        );
    }
}
