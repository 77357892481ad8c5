//! The paper's vehicle model: kinematics (1), dynamics (2) with the interaction forces (4), the
//! point mass (19) and the servo lag (21) (`docs/model.md` §2-§5).

use crate::math::sin_cos;
use crate::plant::{Dynamics, DynamicsIn, PlantInput, SlotContact};
use crate::real::Real;
use crate::{EnvSample, Model, State};

/// The paper's model of Section 1, with the readings of `docs/model.md` §3-§4.
///
/// At an end stop the mass rests while the free slot acceleration `s r^2 - w1/m` pushes it
/// outward: `s_ddot = 0`, and the stop's reaction closes the force path, so that the hull feels
/// `-m(s_ddot - s r^2) = m s r^2` in surge instead of `w1` (`docs/model.md` §10).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperModel<R = f64> {
    /// The true parameters.
    pub model: Model<R>,
}

crate::soa!(PaperModel { model });

impl PaperModel {
    /// The model with parameters `model`.
    pub fn new(model: Model) -> Self {
        PaperModel { model }
    }
}

impl<R: Real> DynamicsIn<R> for PaperModel<R> {
    /// The derivative of the state, with `(sin(theta), cos(theta))` of `st` given, for each lane
    /// in its slot mode: `upper` and `lower` are the lanes whose mass touches that end (a stop
    /// holds it while `s r^2 - w1/m` pushes it outward).
    #[inline(always)]
    fn derivative_in(
        &self,
        st: &State<R>,
        (sn, cs): (R, R),
        input: &PlantInput<R>,
        env: &EnvSample<R>,
        [upper, lower]: [R::Mask; 2],
    ) -> State<R> {
        let model = &self.model;
        let p = model.vehicle();
        let m = model.mass();
        let (u_rel, v_rel) = env.relative_velocity(st, (sn, cs));
        let (v_dot, r_dot) = model.heave_pitch_accel(st, (sn, cs), v_rel, env.tau[1], env.tau[2]);
        // Eq. (19): s_ddot = s r^2 - w1/m, unless a stop holds the mass.
        let sr2 = st.s * st.r * st.r;
        let s_ddot_free = sr2 - st.w1 * model.inv_mass;
        let zero = sr2.c(0.0);
        let held = (upper & s_ddot_free.gt(zero)) | (lower & s_ddot_free.lt(zero));
        let s_ddot = R::select(held, zero, s_ddot_free);
        let surge_interaction = R::select(held, m * sr2, st.w1);
        // Eq. (2), surge row.
        let u_dot = (p.m22 * st.v * st.r - (p.x_u + p.x_uu * u_rel.abs()) * u_rel
            + input.thrust
            + surge_interaction
            + env.tau[0])
            * model.inv_m11;
        State {
            // Eq. (1).
            x: cs * st.u - sn * st.v,
            y: sn * st.u + cs * st.v,
            theta: st.r,
            u: u_dot,
            v: v_dot,
            r: r_dot,
            s: st.s_dot,
            s_dot: s_ddot,
            // Eq. (21): T w1_dot + w1 = w1c.
            w1: (input.w1c - st.w1) * model.inv_lag,
        }
    }
}

impl Dynamics for PaperModel {
    #[inline(always)]
    fn derivative(
        &self,
        st: &State,
        input: &PlantInput,
        env: &EnvSample,
        contact: SlotContact,
    ) -> State {
        self.derivative_with_trig(st, sin_cos(st.theta), input, env, contact)
    }

    #[inline(always)]
    fn derivative_with_trig(
        &self,
        st: &State,
        trig: (f64, f64),
        input: &PlantInput,
        env: &EnvSample,
        contact: SlotContact,
    ) -> State {
        self.derivative_in(st, trig, input, env, contact.masks())
    }

    #[inline(always)]
    fn half_slot(&self) -> f64 {
        self.model.half_slot
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::{EndStops, Plant};
    use crate::{ModelParams, ThrusterLimits, VehicleParams};

    fn plant(end_stops: Option<EndStops>) -> Plant<PaperModel> {
        Plant {
            dynamics: PaperModel::new(Model::new(ModelParams::default())),
            thruster: ThrusterLimits::default(),
            w1_max: f64::INFINITY,
            end_stops,
        }
    }

    #[test]
    fn kinematics_rotate_body_velocity_into_the_inertial_frame() {
        let p = plant(None);
        let st = State {
            theta: core::f64::consts::FRAC_PI_2,
            u: 1.0,
            v: 0.5,
            r: 0.2,
            ..State::default()
        };
        let d = p.derivative(
            &st,
            &PlantInput::default(),
            &EnvSample::default(),
            SlotContact::Free,
        );
        // Pointing straight up: surge is +y, heave is -x.
        assert!((d.x + 0.5).abs() < 1e-15);
        assert!((d.y - 1.0).abs() < 1e-15);
        assert_eq!(d.theta, 0.2);
    }

    #[test]
    fn surge_row_of_eq_2_with_thrust_servo_force_and_disturbance() {
        let p = plant(None);
        let st = State {
            u: -0.3,
            v: 0.2,
            r: 0.1,
            w1: 2.0,
            ..State::default()
        };
        let env = EnvSample {
            tau: [0.5, 0.0, 0.0],
            current: [0.0; 2],
        };
        let input = PlantInput {
            thrust: 40.0,
            w1c: 3.0,
        };
        let d = p.derivative(&st, &input, &env, SlotContact::Free);
        let v = VehicleParams::default();
        let expected =
            (v.m22 * 0.2 * 0.1 - v.x_u * -0.3 - v.x_uu * 0.3 * -0.3 + 40.0 + 2.0 + 0.5) / v.m11;
        assert!((d.u - expected).abs() < 1e-15);
        // Eq. (21): w1_dot = (w1c - w1) / T.
        assert!((d.w1 - (3.0 - 2.0) / 0.1).abs() < 1e-12);
        // Eq. (19): s_ddot = s r^2 - w1 / m.
        assert_eq!(d.s_dot, -2.0);
    }

    #[test]
    fn damping_acts_on_the_velocity_relative_to_the_current() {
        let p = plant(None);
        // Moving with a current of the same velocity: no damping in surge or heave.
        let st = State {
            theta: 0.4,
            u: 0.3,
            v: -0.1,
            ..State::default()
        };
        let (sn, cs) = sin_cos(st.theta);
        let current = [cs * st.u - sn * st.v, sn * st.u + cs * st.v];
        let env = EnvSample {
            tau: [0.0; 3],
            current,
        };
        let d = p.derivative(&st, &PlantInput::default(), &env, SlotContact::Free);
        assert!(d.u.abs() < 1e-15, "u_dot {}", d.u);
        // Heave still feels the Coriolis term -m11 u r = 0 here and gravity via s = 0: nothing.
        assert!(d.v.abs() < 1e-15, "v_dot {}", d.v);
    }

    /// Kinetic energy of the hull `1/2 (m11 u^2 + m22 v^2 + m33 r^2)`: the total energy when the
    /// mass sits at the centre at rest.
    fn hull_energy(p: &VehicleParams, st: &State) -> f64 {
        0.5 * (p.m11 * st.u * st.u + p.m22 * st.v * st.v + p.m33 * st.r * st.r)
    }

    proptest::proptest! {
        /// The heave/pitch mass matrix is symmetric positive definite for any offset, whenever
        /// the heave mass exceeds the point mass it contains.
        #[test]
        fn the_heave_pitch_mass_matrix_is_positive_definite(
            s in -10.0..10.0f64, m in 0.001..200.0f64, m33 in 1.0..500.0f64
        ) {
            let mut params = ModelParams::default();
            params.moving_mass.mass = m;
            params.vehicle.m33 = m33;
            let a = Model::new(params).heave_pitch_mass_matrix(s);
            proptest::prop_assert_eq!(a[0][1], a[1][0]);
            proptest::prop_assert!(a[0][0] > 0.0);
            proptest::prop_assert!(a[0][0] * a[1][1] - a[0][1] * a[1][0] > 0.0);
        }

        /// With thrust, servo, disturbance and current off and the mass at rest at the centre,
        /// the Coriolis and Munk terms of eq. (2) exchange energy without creating any, and the
        /// hull energy falls at exactly the damping power.
        #[test]
        fn energy_falls_at_the_damping_power_with_all_inputs_off(
            theta in -3.0..3.0f64, u in -2.0..2.0f64, v in -2.0..2.0f64, r in -1.0..1.0f64
        ) {
            let p = plant(None);
            let v_p = *p.dynamics.model.vehicle();
            let st = State { theta, u, v, r, ..State::default() };
            let d = p.derivative(&st, &PlantInput::default(), &EnvSample::default(), SlotContact::Free);
            let power = v_p.m11 * u * d.u + v_p.m22 * v * d.v + v_p.m33 * r * d.r;
            let damping = (v_p.x_u + v_p.x_uu * u.abs()) * u * u
                + (v_p.y_v + v_p.y_vv * v.abs()) * v * v
                + (v_p.n_r + v_p.n_rr * r.abs()) * r * r;
            proptest::prop_assert!((power + damping).abs() <= 1e-12 * (1.0 + damping));
            proptest::prop_assert!(power <= 0.0);
            proptest::prop_assert_eq!((d.s, d.s_dot, d.w1), (0.0, 0.0, 0.0));
        }

        /// The same along RK4 trajectories: the energy never rises from one step to the next.
        #[test]
        fn energy_never_rises_along_an_unforced_run(
            u in -1.0..1.0f64, v in -1.0..1.0f64, r in -0.5..0.5f64
        ) {
            let p = plant(None);
            let mut st = State { u, v, r, ..State::default() };
            let mut contact = SlotContact::Free;
            let mut e = hull_energy(p.dynamics.model.vehicle(), &st);
            for i in 0..2000 {
                p.step(&mut st, &mut contact, &PlantInput::default(), &(), i as f64 * 0.1, 0.1);
                let next = hull_energy(p.dynamics.model.vehicle(), &st);
                proptest::prop_assert!(next <= e * (1.0 + 1e-14), "step {i}: {e} -> {next}");
                e = next;
            }
            proptest::prop_assert!(e < 1e-3 * (0.5 * 215.0 * u * u + 0.5 * 265.0 * v * v + 40.0 * r * r) + 1e-12);
        }
    }

    /// What the paper leaves out: the model of eqs. (2), (4) and (19) is not passive while the
    /// mass moves. Take the mechanical energy of hull and mass (the mass moves at
    /// `[u + s_dot, v + s r]` in the body frame),
    /// `E = 1/2 m11 u^2 + m u s_dot + 1/2 m s_dot^2 + 1/2 [v r] A(s) [v r]^T + m g s sin(theta)`
    /// with `A(s)` the heave/pitch mass matrix. Along the unforced model (`F = w1 = w1c = tau =
    /// 0`, no damping) its rate is `m s_dot (u_dot - v r + g sin(theta))`: eq. (19) leaves the
    /// hull's acceleration `u_dot - v r` and gravity along the slot out of the mass's own
    /// equation, and the force they would take is missing power (`docs/model.md` §10.7). With the
    /// mass at rest in the slot the rate is zero; moving, the energy grows or falls with no input.
    #[test]
    fn paper_model_is_not_passive_with_the_mass_off_centre() {
        let mut params = ModelParams::default();
        let v = &mut params.vehicle;
        (v.x_u, v.x_uu, v.y_v, v.y_vv, v.n_r, v.n_rr) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let p = Plant {
            dynamics: PaperModel::new(Model::new(params)),
            thruster: ThrusterLimits::default(),
            w1_max: f64::INFINITY,
            end_stops: None,
        };
        let (m, g, m11) = (1.0, 9.81, 215.0);
        let energy_rate = |st: &State| {
            let d = p.derivative(
                st,
                &PlantInput::default(),
                &EnvSample::default(),
                SlotContact::Free,
            );
            let a = p.dynamics.model.heave_pitch_mass_matrix(st.s);
            let da = [
                [0.0, m * st.s_dot],
                [m * st.s_dot, 2.0 * m * st.s * st.s_dot],
            ];
            let (vr, vr_dot) = ([st.v, st.r], [d.v, d.r]);
            let quad = |mat: [[f64; 2]; 2], x: [f64; 2], y: [f64; 2]| {
                x[0] * (mat[0][0] * y[0] + mat[0][1] * y[1])
                    + x[1] * (mat[1][0] * y[0] + mat[1][1] * y[1])
            };
            let rate = m11 * st.u * d.u
                + m * (d.u * st.s_dot + st.u * d.s_dot)
                + m * st.s_dot * d.s_dot
                + quad(a, vr, vr_dot)
                + 0.5 * quad(da, vr, vr)
                + m * g
                    * (st.s_dot * crate::math::sin(st.theta)
                        + st.s * crate::math::cos(st.theta) * st.r);
            (rate, d.u)
        };
        let st = State {
            theta: 0.3,
            u: 0.5,
            v: 0.2,
            r: 0.4,
            s: -0.05,
            s_dot: 0.02,
            ..State::default()
        };
        let (rate, u_dot) = energy_rate(&st);
        let predicted = m * st.s_dot * (u_dot - st.v * st.r + g * crate::math::sin(st.theta));
        assert!(
            (rate - predicted).abs() < 1e-12,
            "dE/dt {rate} vs {predicted}"
        );
        assert!(rate > 1e-3, "energy grows with no input: {rate}");
        let backwards = State { s_dot: -0.02, ..st };
        assert!(energy_rate(&backwards).0 < -1e-3);
        let resting = State { s_dot: 0.0, ..st };
        assert!(energy_rate(&resting).0.abs() < 1e-12);
    }
}
