//! The point-mass positioning law of Section 3 (eqs. (20)-(23), `docs/model.md` §5): the
//! servo command `w1c` that makes the mass follow a commanded offset `s_c`.
//!
//! With the offset error `z_s = s - s_c` (`s_c` held over the sample, `s_c_dot = 0`), the
//! desired servo force of eq. (20)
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
//! Any controller that commands an offset owns a [`PointMassServo`] and asks it for `w1c`.

use crate::{Model, State};

/// Gains of the point-mass loop (the paper's values in brackets: nominal / robustness).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoGains {
    /// `k_d`, 1/s: derivative gain of eq. (20) (1; typically 0.5-5).
    pub k_d: f64,
    /// `k_p`, 1/s^2: proportional gain of eq. (20) (0.8; typically 0.1-5). With `k_d`, the mass
    /// follows `s_c` as `z_s'' + k_d z_s' + k_p z_s = 0`.
    pub k_p: f64,
    /// `k_w`, 1/s: rate at which the servo force error decays, eq. (23) (10 / 15; typically
    /// 1-100).
    pub k_w: f64,
}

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

/// What the servo law asks for at one sample.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ServoCommand {
    /// Desired servo force `w1d` of eq. (20), N.
    pub w1d: f64,
    /// Servo command `w1c` (Section 3), N.
    pub w1c: f64,
}

/// The point-mass positioning law of Section 3, on a controller's copy of the model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointMassServo {
    model: Model,
    gains: ServoGains,
}

impl PointMassServo {
    /// The law with `gains` on the controller's `model` (its own copy of the parameters: `m`
    /// and the lag `T` are the ones it believes).
    pub fn new(model: Model, gains: ServoGains) -> Self {
        PointMassServo { model, gains }
    }

    /// The gains.
    pub fn gains(&self) -> &ServoGains {
        &self.gains
    }

    /// `w1d_dot = m(k_d s_ddot + s_dot r^2 + 2 s r r_dot + k_p s_dot)`, the derivative of eq. (20)
    /// with `s_ddot` of eq. (19) at the measured `w1`, `s_c` held (`s_c_dot = 0`) and `r_dot` of
    /// the controller's model (`docs/model.md` §5).
    #[inline]
    pub fn w1d_dot(&self, st: &State, r_dot: f64) -> f64 {
        let g = &self.gains;
        let r2 = st.r * st.r;
        let s_ddot = st.s * r2 - st.w1 * self.model.inv_mass;
        self.model.mass()
            * (g.k_d * s_ddot + st.s_dot * r2 + 2.0 * st.s * st.r * r_dot + g.k_p * st.s_dot)
    }

    /// The command for an offset `s_c` held over the sample, with `r_dot` the pitch
    /// acceleration of the controller's model at `st` (a controller that has it already passes
    /// it; see [`PointMassServo::command`] otherwise).
    #[inline]
    pub fn command_with(&self, st: &State, s_c: f64, r_dot: f64) -> ServoCommand {
        let g = &self.gains;
        let lag = self.model.params.moving_mass.lag;
        let w1d =
            self.model.mass() * (g.k_d * st.s_dot + st.s * st.r * st.r + g.k_p * (st.s - s_c));
        let w1c = st.w1 + lag * self.w1d_dot(st, r_dot) - g.k_w * lag * (st.w1 - w1d);
        ServoCommand { w1d, w1c }
    }

    /// The command for an offset `s_c`, with `r_dot` from the model's heave/pitch solve at `st`
    /// (no disturbance: the controller does not know it).
    pub fn command(&self, st: &State, s_c: f64) -> ServoCommand {
        let (_, r_dot) =
            self.model
                .heave_pitch_accel(st, crate::math::cos(st.theta), st.v, 0.0, 0.0);
        self.command_with(st, s_c, r_dot)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::{Dynamics, PaperModel, PlantInput, SlotContact};
    use crate::{EnvSample, ModelParams};
    use proptest::prelude::*;

    fn servo() -> (PointMassServo, PaperModel) {
        let model = Model::new(ModelParams::default());
        (
            PointMassServo::new(model, ServoGains::paper_nominal()),
            PaperModel::new(model),
        )
    }

    fn shifted(st: &State, d: &State, eps: f64) -> State {
        let (a, b) = (st.to_array(), d.to_array());
        State::from_array(core::array::from_fn(|i| a[i] + eps * b[i]))
    }

    /// Section 3, eq. (23): with w1c as designed, the servo force error obeys w1e_dot = -k_w w1e
    /// under the lag of eq. (21), exactly.
    #[test]
    fn the_servo_command_makes_the_force_error_decay_at_rate_k_w() {
        let (servo, plant) = servo();
        let st = State {
            theta: 0.2,
            u: 0.1,
            v: -0.05,
            r: 0.03,
            s: 0.04,
            s_dot: 0.01,
            w1: 0.5,
            ..State::default()
        };
        let env = EnvSample::default();
        let r_dot = plant
            .derivative(&st, &PlantInput::default(), &env, SlotContact::Free)
            .r;
        let cmd = servo.command(&st, -0.02);
        assert_eq!(cmd, servo.command_with(&st, -0.02, r_dot));
        let flow = plant.derivative(
            &st,
            &PlantInput {
                thrust: 0.0,
                w1c: cmd.w1c,
            },
            &env,
            SlotContact::Free,
        );
        let w1e_dot = flow.w1 - servo.w1d_dot(&st, flow.r);
        let k_w = servo.gains().k_w;
        assert!(
            (w1e_dot + k_w * (st.w1 - cmd.w1d)).abs() < 1e-12,
            "{w1e_dot} vs {}",
            -k_w * (st.w1 - cmd.w1d)
        );
    }

    proptest! {
        /// `docs/model.md` §5: w1d_dot is the time derivative of w1d of eq. (20) along the plant's
        /// own flow (exact model, no disturbance, s_c held).
        #[test]
        fn w1d_dot_matches_a_central_difference_along_the_plant(
            theta in -0.9..0.9f64, u in -0.4..0.4f64, v in -0.3..0.3f64, r in -0.2..0.2f64,
            s in -0.1..0.1f64, s_dot in -0.05..0.05f64, w1 in -3.0..3.0f64, w1c in -5.0..5.0f64,
        ) {
            let (servo, plant) = servo();
            let st = State { theta, u, v, r, s, s_dot, w1, ..State::default() };
            let input = PlantInput { thrust: 3.0, w1c };
            let flow = plant.derivative(&st, &input, &EnvSample::default(), SlotContact::Free);
            let s_c = 0.03;
            let w1d = |x: &State| servo.command_with(x, s_c, 0.0).w1d;
            let eps = 1e-6;
            let fd = (w1d(&shifted(&st, &flow, eps)) - w1d(&shifted(&st, &flow, -eps))) / (2.0 * eps);
            let analytic = servo.w1d_dot(&st, flow.r);
            prop_assert!((fd - analytic).abs() <= 1e-6 * (1.0 + analytic.abs()), "fd {fd} analytic {analytic}");
        }
    }

    /// Eq. (20) with the mass on target and at rest, no pitch rate: nothing to do.
    #[test]
    fn a_mass_at_rest_on_target_needs_no_force() {
        let (servo, _) = servo();
        let st = State {
            s: 0.05,
            ..State::default()
        };
        assert_eq!(
            servo.command(&st, 0.05),
            ServoCommand { w1d: 0.0, w1c: 0.0 }
        );
    }
}
