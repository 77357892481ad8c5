//! The first-principles vehicle (`docs/model.md` §11): a neutrally buoyant rigid hull with a
//! point mass sliding along its body x axis, from Lagrange's equations in `x, y, theta, s`
//! (derived symbolically in `validation/derive_rigid_body.py`).
//!
//! Heave and pitch are the paper's eqs. (2) and (4). Surge and the slot are coupled, because the
//! mass's own equation feels the hull's acceleration and gravity along the slot:
//!
//! ```text
//! m11 u_dot + m s_ddot = m22 v r + m s r^2 + F - (X_u + X_uu |u|) u + tau1
//! m u_dot + m s_ddot   = m v r + m s r^2 - w1 - m g sin(theta)
//! ```
//!
//! that is `s_ddot = s r^2 - w1/m - (u_dot - v r) - g sin(theta)` where the paper's eq. (19)
//! has `s r^2 - w1/m`; the servo pushes the mass with `-w1`. The 4x4 mass matrix of
//! `(u_dot, v_dot, r_dot, s_ddot)` is `[[m11, 0, 0, m], [0, m22, m s, 0], [0, m s, m33 + m s^2,
//! 0], [m, 0, 0, m]]`: two 2x2 blocks, each solved exactly ([`crate::Model::surge_slot_accel`],
//! [`crate::Model::heave_pitch_accel`]).
//!
//! At an end stop the mass rests while the free slot acceleration pushes it outward: then
//! `s_ddot = 0` and the surge row alone gives `u_dot`. An impact is an impulse between hull and
//! mass along the slot: the surge momentum `m11 u + m s_dot` is kept, so the hull's `u` jumps by
//! `-m / m11` times the change of `s_dot`.
//!
//! The derivative is written once over [`Real`] ([`DynamicsIn`]): the `f64` instance is the
//! scalar path's [`Dynamics`], the SIMD vectors' the lanes'. The impact stays in `f64`
//! ([`Dynamics::impact`]): the lanes hand a step that reaches an end to the scalar code
//! ([`crate::Plant::step_from`]).

use crate::math::sin_cos;
use crate::plant::{Dynamics, DynamicsIn, PlantInput, SlotContact};
use crate::real::Real;
use crate::{EnvSample, Model, State};

/// The first-principles model, with the true parameters `model`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidBody<R = f64> {
    /// The true parameters.
    pub model: Model<R>,
}

crate::soa!(RigidBody { model });

impl RigidBody {
    /// The model with parameters `model` (which needs `m11 > m` and `m22 > m`).
    pub fn new(model: Model) -> Self {
        RigidBody { model }
    }
}

impl<R: Real> DynamicsIn<R> for RigidBody<R> {
    /// The derivative of the state, with `(sin(theta), cos(theta))` of `st` given, for each lane
    /// in its slot mode: `upper` and `lower` are the lanes whose mass touches that end (a stop
    /// holds it while the free slot acceleration pushes it outward; then `s_ddot = 0` and the
    /// surge row alone gives `u_dot`).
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
        let (u_rel, v_rel) = env.relative_velocity(st, (sn, cs));
        let (v_dot, r_dot) = model.heave_pitch_accel(st, (sn, cs), v_rel, env.tau[1], env.tau[2]);
        let (r1, r2) = model.surge_slot_rhs(st, sn, u_rel, input.thrust, env.tau[0]);
        let u_free = (r1 - r2) * model.inv_m11_hull;
        let s_free = r2 * model.inv_mass - u_free;
        let zero = s_free.c(0.0);
        let held = (upper & s_free.gt(zero)) | (lower & s_free.lt(zero));
        State {
            x: cs * st.u - sn * st.v,
            y: sn * st.u + cs * st.v,
            theta: st.r,
            u: R::select(held, r1 * model.inv_m11, u_free),
            v: v_dot,
            r: r_dot,
            s: st.s_dot,
            s_dot: R::select(held, zero, s_free),
            w1: (input.w1c - st.w1) * model.inv_lag,
        }
    }
}

impl Dynamics for RigidBody {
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

    /// The stop's impulse changes the slot velocity and, in reaction, the hull's surge velocity:
    /// `m11 u + m s_dot` is the same before and after.
    #[inline]
    fn impact(&self, st: &mut State, s_dot_after: f64) {
        let jump = s_dot_after - st.s_dot;
        st.u -= self.model.mass() * jump * self.model.inv_m11;
        st.s_dot = s_dot_after;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{cos, sin};
    use crate::plant::{EndStops, PaperModel, Plant};
    use crate::{ModelParams, ThrusterLimits};
    use proptest::prelude::*;

    fn model(params: ModelParams) -> Model {
        Model::new(params)
    }

    fn undamped() -> ModelParams {
        let mut p = ModelParams::default();
        let v = &mut p.vehicle;
        (v.x_u, v.x_uu, v.y_v, v.y_vv, v.n_r, v.n_rr) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        p
    }

    /// The mechanical energy of hull and mass: kinetic (the mass moves at `[u + s_dot, v + s r]`
    /// in the body frame; `m11`, `m22` contain it) and potential (the mass's weight at its
    /// place; the hull's weight `hull_mass g` at `bg` below the centre of buoyancy, where
    /// buoyancy balances both).
    fn energy(p: &ModelParams, st: &State) -> f64 {
        let v = &p.vehicle;
        let m = p.moving_mass.mass;
        let kinetic = 0.5 * (v.m11 - m) * st.u * st.u
            + 0.5 * (v.m22 - m) * st.v * st.v
            + 0.5 * v.m33 * st.r * st.r
            + 0.5 * m * ((st.u + st.s_dot).powi(2) + (st.v + st.s * st.r).powi(2));
        let potential = m * v.g * st.s * sin(st.theta) - v.hull_mass * v.g * v.bg * cos(st.theta);
        kinetic + potential
    }

    fn energy_rate(p: &ModelParams, st: &State, input: &PlantInput, env: &EnvSample) -> f64 {
        let d = RigidBody::new(model(*p)).derivative(st, input, env, SlotContact::Free);
        let eps = 1e-6;
        let shift = |e: f64| {
            let (a, b) = (st.to_array(), d.to_array());
            State::from_array(core::array::from_fn(|i| a[i] + e * b[i]))
        };
        (energy(p, &shift(eps)) - energy(p, &shift(-eps))) / (2.0 * eps)
    }

    proptest! {
        /// `docs/model.md` §11: with the inputs and the damping off, the first-principles model
        /// keeps its energy exactly (here to the accuracy of a central difference), with or
        /// without a restoring moment.
        #[test]
        fn energy_is_kept_with_the_inputs_off(
            theta in -1.2..1.2f64, u in -0.5..0.5f64, v in -0.3..0.3f64, r in -0.3..0.3f64,
            s in -0.1..0.1f64, s_dot in -0.2..0.2f64, bg in 0.0..0.05f64,
        ) {
            let mut p = undamped();
            p.vehicle.bg = bg;
            p.vehicle.hull_mass = 180.0;
            let st = State { theta, u, v, r, s, s_dot, ..State::default() };
            let rate = energy_rate(&p, &st, &PlantInput::default(), &EnvSample::default());
            prop_assert!(rate.abs() < 1e-7, "dE/dt = {rate}");
        }

        /// With the inputs on: the power the thrust, the servo and the disturbance put in equals
        /// the rate of change of the energy plus the power the damping takes out,
        /// `dE/dt = F u - w1 s_dot + tau . [u, v, r] - D`.
        #[test]
        fn power_in_is_the_energy_rate_plus_the_damping(
            theta in -1.2..1.2f64, u in -0.5..0.5f64, v in -0.3..0.3f64, r in -0.3..0.3f64,
            s in -0.1..0.1f64, s_dot in -0.2..0.2f64, w1 in -5.0..5.0f64,
            thrust in 0.0..50.0f64, tau in proptest::array::uniform3(-1.0..1.0f64),
        ) {
            let p = ModelParams::default();
            let st = State { theta, u, v, r, s, s_dot, w1, ..State::default() };
            let input = PlantInput { thrust, w1c: 0.3 };
            let env = EnvSample { tau, current: [0.0; 2] };
            let rate = energy_rate(&p, &st, &input, &env);
            let q = &p.vehicle;
            let damping = (q.x_u + q.x_uu * u.abs()) * u * u
                + (q.y_v + q.y_vv * v.abs()) * v * v
                + (q.n_r + q.n_rr * r.abs()) * r * r;
            let power = thrust * u - w1 * s_dot + tau[0] * u + tau[1] * v + tau[2] * r;
            prop_assert!((power - (rate + damping)).abs() < 1e-6 * (1.0 + power.abs()),
                "power in {power}, dE/dt {rate}, damping {damping}");
        }

        /// The 4x4 mass matrix of `(u_dot, v_dot, r_dot, s_ddot)` is symmetric positive
        /// definite whenever `m11 > m` and `m22 > m`: every leading minor of its two blocks is
        /// positive.
        #[test]
        fn the_mass_matrix_is_symmetric_positive_definite(
            s in -10.0..10.0f64, m in 0.001..100.0f64, extra in 0.001..300.0f64, m33 in 0.1..500.0f64,
        ) {
            let (m11, m22) = (m + extra, m + 0.5 * extra);
            let a = [
                [m11, 0.0, 0.0, m],
                [0.0, m22, m * s, 0.0],
                [0.0, m * s, m33 + m * s * s, 0.0],
                [m, 0.0, 0.0, m],
            ];
            for (i, row) in a.iter().enumerate() {
                for (j, x) in row.iter().enumerate() {
                    prop_assert_eq!(*x, a[j][i]);
                }
            }
            // Sylvester's criterion on the permuted blocks (u, s) and (v, r).
            prop_assert!(m11 > 0.0 && m11 * m - m * m > 0.0);
            prop_assert!(m22 > 0.0 && m22 * (m33 + m * s * s) - m * s * m * s > 0.0);
        }
    }

    /// The coupled solve satisfies all four rows as written, and the slot row is the law of
    /// `docs/model.md` §11.
    #[test]
    fn the_accelerations_satisfy_the_four_rows() {
        let mut p = ModelParams::default();
        p.vehicle.bg = 0.02;
        p.vehicle.hull_mass = 150.0;
        let mdl = model(p);
        let st = State {
            theta: 0.4,
            u: 0.3,
            v: -0.1,
            r: 0.05,
            s: 0.06,
            s_dot: -0.02,
            w1: 1.5,
            ..State::default()
        };
        let (thrust, tau) = (12.0, [0.2, -0.1, 0.05]);
        let d = RigidBody::new(mdl).derivative(
            &st,
            &PlantInput { thrust, w1c: 0.0 },
            &EnvSample {
                tau,
                current: [0.0; 2],
            },
            SlotContact::Free,
        );
        let q = &p.vehicle;
        let (m, g) = (1.0, q.g);
        let (sn, cs) = (sin(st.theta), cos(st.theta));
        let surge = q.m11 * d.u + m * d.s_dot
            - (q.m22 * st.v * st.r + m * st.s * st.r * st.r + thrust
                - (q.x_u + q.x_uu * st.u.abs()) * st.u
                + tau[0]);
        let slot =
            m * d.u + m * d.s_dot - (m * st.v * st.r + m * st.s * st.r * st.r - st.w1 - m * g * sn);
        let heave = q.m22 * d.v + m * st.s * d.r
            - (-q.m11 * st.u * st.r
                - (q.y_v + q.y_vv * st.v.abs()) * st.v
                - 2.0 * m * st.s_dot * st.r
                + tau[1]);
        let pitch = m * st.s * d.v + (q.m33 + m * st.s * st.s) * d.r
            - ((q.m11 - q.m22) * st.u * st.v
                - (q.n_r + q.n_rr * st.r.abs()) * st.r
                - m * g * st.s * cs
                - m * st.s * st.u * st.r
                - 2.0 * m * st.s * st.s_dot * st.r
                - q.hull_mass * g * q.bg * sn
                + tau[2]);
        for (name, residual) in [
            ("surge", surge),
            ("slot", slot),
            ("heave", heave),
            ("pitch", pitch),
        ] {
            assert!(residual.abs() < 1e-12, "{name} row: {residual}");
        }
        let law = st.s * st.r * st.r - st.w1 / m - (d.u - st.v * st.r) - g * sn;
        assert!((d.s_dot - law).abs() < 1e-12);
    }

    /// Heave and pitch are the paper's; what differs is the slot, by exactly the hull's
    /// acceleration and gravity along it, and surge through it.
    #[test]
    fn heave_and_pitch_are_the_papers_and_the_slot_differs_by_gravity_and_the_hull() {
        let mdl = model(ModelParams::default());
        let st = State {
            theta: -0.5,
            u: 0.2,
            v: 0.05,
            r: -0.04,
            s: 0.03,
            s_dot: 0.01,
            w1: -0.7,
            ..State::default()
        };
        let input = PlantInput {
            thrust: 5.0,
            w1c: 0.1,
        };
        let env = EnvSample::default();
        let rb = RigidBody::new(mdl).derivative(&st, &input, &env, SlotContact::Free);
        let paper = PaperModel::new(mdl).derivative(&st, &input, &env, SlotContact::Free);
        assert_eq!(
            (rb.v, rb.r, rb.w1, rb.x, rb.y),
            (paper.v, paper.r, paper.w1, paper.x, paper.y)
        );
        let omitted = -(rb.u - st.v * st.r) - 9.81 * sin(st.theta);
        assert!((rb.s_dot - (paper.s_dot + omitted)).abs() < 1e-12);
    }

    /// At a stop the mass rests while pushed outward, the hull's surge then obeys its row alone,
    /// and an impact keeps the surge momentum `m11 u + m s_dot`.
    #[test]
    fn at_a_stop_the_mass_rests_and_an_impact_keeps_the_surge_momentum() {
        let mdl = model(ModelParams::default());
        let plant = Plant {
            dynamics: RigidBody::new(mdl),
            thruster: ThrusterLimits::default(),
            w1_max: f64::INFINITY,
            end_stops: Some(EndStops { restitution: 0.0 }),
        };
        // Nose down, no servo force: gravity slides the mass forward onto the upper stop.
        let mut st = State {
            theta: -0.3,
            s: 0.09,
            s_dot: 0.05,
            ..State::default()
        };
        let mut contact = SlotContact::Free;
        let input = PlantInput::default();
        let momentum = |x: &State| 215.0 * x.u + 1.0 * x.s_dot;
        let mut impacts = 0;
        for i in 0..5 {
            let before = momentum(&st);
            let rep = plant.step(&mut st, &mut contact, &input, &(), i as f64 * 0.1, 0.1);
            impacts += rep.contacts;
            assert!(st.s <= 0.1);
            if rep.contacts > 0 {
                // Between impacts the only surge force is gravity's pull through the slot on
                // the mass, small over one step; the impact itself changes nothing.
                assert!(
                    (momentum(&st) - before).abs() < 0.1,
                    "{before} -> {}",
                    momentum(&st)
                );
            }
        }
        assert_eq!(impacts, 1);
        assert_eq!((st.s, st.s_dot, contact), (0.1, 0.0, SlotContact::Upper));
        let mut hit = State {
            u: 0.2,
            s_dot: 0.3,
            ..State::default()
        };
        let p0 = momentum(&hit);
        plant.dynamics.impact(&mut hit, 0.0);
        assert_eq!(hit.s_dot, 0.0);
        assert!((momentum(&hit) - p0).abs() < 1e-15);
        let held = plant.derivative(&st, &input, &EnvSample::default(), contact);
        assert_eq!((held.s, held.s_dot), (0.0, 0.0));
    }

    /// `docs/model.md` §11.6: with a restoring moment, the mass held at `s` balances the hull at
    /// the pitch where `m g s cos(theta) = -hull_mass g bg sin(theta)`, the servo carrying the
    /// mass's weight along the slot, `w1 = -m g sin(theta)`. So the largest pitch the mass can
    /// hold is `atan(m l / (2 hull_mass bg))`: 0.0555 rad for 1 kg in a 0.2 m slot against 180 kg
    /// at 1 cm.
    #[test]
    fn the_held_mass_balances_the_restoring_moment_at_its_pitch() {
        let mut p = ModelParams::default();
        (p.vehicle.bg, p.vehicle.hull_mass) = (0.01, 180.0);
        let mdl = model(p);
        let (m, g, half) = (1.0, 9.81, 0.1);
        let theta_max = libm::atan(m * 2.0 * half / (2.0 * 180.0 * 0.01));
        assert!((theta_max - 0.0555).abs() < 5e-5, "{theta_max}");
        for theta in [-theta_max, -0.03, 0.02, theta_max] {
            let s = -180.0 * 0.01 * libm::tan(theta) / m;
            assert!(s.abs() <= half + 1e-12);
            let st = State {
                theta,
                s,
                w1: -m * g * sin(theta),
                ..State::default()
            };
            let input = PlantInput {
                thrust: 0.0,
                w1c: st.w1,
            };
            let d = RigidBody::new(mdl).derivative(
                &st,
                &input,
                &EnvSample::default(),
                SlotContact::Free,
            );
            for (name, v) in [
                ("u", d.u),
                ("v", d.v),
                ("r", d.r),
                ("s_ddot", d.s_dot),
                ("w1", d.w1),
            ] {
                assert!(v.abs() < 1e-12, "theta {theta}: {name}_dot = {v}");
            }
        }
    }
}
