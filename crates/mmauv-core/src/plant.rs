//! The plant: the vehicle with its moving mass, its thruster and the ends of the slot.
//!
//! [`Plant::derivative`] is the right-hand side of kinematics (1), dynamics (2) with the
//! interaction forces (4), the point mass (19) and the servo lag (21) (READING-NOTES 3).
//! [`Plant::step`] advances it by one classic RK4 step with the inputs held, locating any
//! contact of the mass with an end of the slot inside the step.
//!
//! # End stops
//! The paper's model lets `s` run anywhere; a real mass stops at `s = +-l/2` (READING-NOTES 10).
//! With [`EndStops`] the plant is hybrid:
//! - *Free*: the equations above.
//! - *Impact*: when a step would carry `s` past an end, the crossing time is located inside the
//!   step (Illinois regula falsi on the RK4 solution as a function of the step length, to
//!   1e-13 m), the state is advanced to it, `s` is set to the end exactly and the slot velocity
//!   becomes `-e s_dot` with the restitution coefficient `e` (0: inelastic, the default). A
//!   rebound slower than [`EndStops::REST_SPEED`], or more than [`EndStops::MAX_BOUNCES`] impacts
//!   in one step, ends in contact. The rest of the step is integrated in the new mode. A mass
//!   released from one end and thrown against the other within a step is handled the same way.
//! - *Contact*: the mass rests at the end while the free slot acceleration `s r^2 - w1/m` pushes
//!   it outward: `s_ddot = 0`, and the stop's reaction closes the force path, so that the hull
//!   feels `-m(s_ddot - s r^2) = m s r^2` in surge instead of `w1`. The mass leaves the stop as
//!   soon as the free acceleration points inward.
//!
//! Without end stops the plant is the paper's model exactly.

use crate::math::sin_cos;
use crate::rk4::rk4;
use crate::{EnvSample, Environment, Model, State, ThrusterLimits};

/// The inputs held over a step (zero-order hold, READING-NOTES 8).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlantInput {
    /// Thrust `F` applied by the thruster, N (already within the thruster's limits; see
    /// [`Plant::saturate_thrust`]).
    pub thrust: f64,
    /// Servo command `w1c` of eq. (21), N.
    pub w1c: f64,
}

/// Where the point mass is with respect to the ends of its slot.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SlotContact {
    /// Not touching an end.
    #[default]
    Free,
    /// Resting against the end at `s = +l/2`.
    Upper,
    /// Resting against the end at `s = -l/2`.
    Lower,
}

/// The physical ends of the slot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EndStops {
    /// Coefficient of restitution `e` in `[0, 1]`: the slot velocity after an impact is `-e`
    /// times the velocity before it. 0 is an inelastic stop.
    pub restitution: f64,
}

impl EndStops {
    /// A rebound slower than this (m/s) ends in contact.
    pub const REST_SPEED: f64 = 1e-4;
    /// After this many impacts within one step the next one is taken as inelastic.
    pub const MAX_BOUNCES: u32 = 16;
}

/// What happened at the end stops during a step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepReport {
    /// Impacts of the mass on an end of the slot.
    pub contacts: u32,
    /// Time the mass spent at an end, s: the length of every (sub)step that began with the mass
    /// resting there, whether it stayed for all of it or was released during it (resolution: one
    /// step).
    pub time_at_stop: f64,
}

/// The vehicle, its thruster and its slot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plant {
    /// The true parameters.
    pub model: Model,
    /// Thrust limits.
    pub thruster: ThrusterLimits,
    /// The ends of the slot; `None` is the paper's unconstrained model.
    pub end_stops: Option<EndStops>,
}

/// Tolerance on `s` when locating an impact, m.
const IMPACT_TOL: f64 = 1e-13;
/// Impacts handled within one step before the mass is simply kept at the end it reached.
const MAX_EVENTS_PER_STEP: usize = 4 * EndStops::MAX_BOUNCES as usize;
/// Iteration limit of the impact search.
const IMPACT_MAX_ITER: usize = 100;

impl Plant {
    /// The thrust the thruster delivers for a command `f`: `sat(f)` on `[f_min, f_max]`
    /// (Remark 1).
    #[inline(always)]
    pub fn saturate_thrust(&self, f: f64) -> f64 {
        crate::saturate(f, self.thruster.f_min, self.thruster.f_max)
    }

    /// The time derivative of the state (eqs. (1), (2), (4), (19), (21)) under held `input`,
    /// environment `env` and slot `contact`.
    #[inline(always)]
    pub fn derivative(
        &self,
        st: &State,
        input: &PlantInput,
        env: &EnvSample,
        contact: SlotContact,
    ) -> State {
        let model = &self.model;
        let p = model.vehicle();
        let m = model.mass();
        let (sn, cs) = sin_cos(st.theta);
        // Velocity relative to the water (the current is inertial; damping sees the relative
        // velocity). With no current this is (u, v) exactly.
        let [cx, cy] = env.current;
        let u_rel = st.u - (cs * cx + sn * cy);
        let v_rel = st.v - (cs * cy - sn * cx);
        let (v_dot, r_dot) = model.heave_pitch_accel(st, cs, v_rel, env.tau[1], env.tau[2]);
        // Eq. (19): s_ddot = s r^2 - w1/m, unless a stop holds the mass.
        let sr2 = st.s * st.r * st.r;
        let s_ddot_free = sr2 - st.w1 * model.inv_mass;
        let (s_ddot, surge_interaction) = match contact {
            SlotContact::Upper if s_ddot_free > 0.0 => (0.0, m * sr2),
            SlotContact::Lower if s_ddot_free < 0.0 => (0.0, m * sr2),
            _ => (s_ddot_free, st.w1),
        };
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

    /// One RK4 step of length `h` from time `t` in a fixed contact mode, ignoring the stops.
    #[inline(always)]
    fn rk4_step<E: Environment>(
        &self,
        st: &State,
        contact: SlotContact,
        input: &PlantInput,
        env: &E,
        t: f64,
        h: f64,
    ) -> State {
        let f = |ts: f64, x: &[f64; 9]| {
            self.derivative(&State::from_array(*x), input, &env.sample(ts), contact)
                .to_array()
        };
        State::from_array(rk4(f, t, &st.to_array(), h))
    }

    /// Advances `st` from `t` by `h` with `input` held, handling the end stops; `contact`
    /// carries the slot mode from step to step.
    #[inline]
    pub fn step<E: Environment>(
        &self,
        st: &mut State,
        contact: &mut SlotContact,
        input: &PlantInput,
        env: &E,
        t: f64,
        h: f64,
    ) -> StepReport {
        let mut report = StepReport::default();
        let Some(stops) = self.end_stops else {
            *st = self.rk4_step(st, SlotContact::Free, input, env, t, h);
            return report;
        };
        let half = self.model.half_slot;
        let (mut t0, mut remaining) = (t, h);
        for _ in 0..MAX_EVENTS_PER_STEP {
            let next = self.rk4_step(st, *contact, input, env, t0, remaining);
            // An end the mass would pass (not the one it rests at: its acceleration is clamped
            // there, so it cannot pass it).
            let side = match *contact {
                SlotContact::Upper if next.s < -half => Some(-1.0),
                SlotContact::Lower if next.s > half => Some(1.0),
                SlotContact::Free if next.s > half => Some(1.0),
                SlotContact::Free if next.s < -half => Some(-1.0),
                _ => None,
            };
            let Some(side) = side else {
                if *contact != SlotContact::Free {
                    // The (sub)step began at the end; the mass was held for all of it, or
                    // released during it.
                    report.time_at_stop += remaining;
                    if next.s != st.s || next.s_dot != 0.0 {
                        *contact = SlotContact::Free;
                    }
                }
                *st = next;
                return report;
            };
            let tau = self.locate_impact(st, *contact, side, next.s, input, env, t0, remaining);
            // (A mass that crosses to the other end left its own end at once: no time at a stop.)
            let mut hit = self.rk4_step(st, *contact, input, env, t0, tau);
            report.contacts += 1;
            let e = if report.contacts > EndStops::MAX_BOUNCES {
                0.0
            } else {
                stops.restitution
            };
            hit.s = side * half;
            hit.s_dot *= -e;
            *contact = SlotContact::Free;
            if hit.s_dot.abs() <= EndStops::REST_SPEED {
                hit.s_dot = 0.0;
                *contact = if side > 0.0 {
                    SlotContact::Upper
                } else {
                    SlotContact::Lower
                };
            }
            *st = hit;
            t0 += tau;
            remaining -= tau;
            if remaining <= 0.0 {
                return report;
            }
        }
        // Forces so large that the mass crosses the slot over and over within one step: keep it
        // at the end it reached, at rest, for the rest of the step.
        report.time_at_stop += remaining;
        report
    }

    /// The time `tau` in `[0, h]` after which the RK4 solution from `st` in slot mode `contact`
    /// reaches the end `side * l/2` (`s_end` is `s` after the whole step, beyond that end).
    #[allow(clippy::too_many_arguments)] // the step's full context; a struct would only rename it
    fn locate_impact<E: Environment>(
        &self,
        st: &State,
        contact: SlotContact,
        side: f64,
        s_end: f64,
        input: &PlantInput,
        env: &E,
        t: f64,
        h: f64,
    ) -> f64 {
        let half = self.model.half_slot;
        let g = |tau: f64| side * self.rk4_step(st, contact, input, env, t, tau).s - half;
        let (mut a, mut fa) = (0.0, side * st.s - half);
        if fa >= 0.0 {
            return 0.0;
        }
        let (mut b, mut fb) = (h, side * s_end - half);
        let mut c = b;
        let mut last = 0i8;
        for _ in 0..IMPACT_MAX_ITER {
            c = (a * fb - b * fa) / (fb - fa);
            let fc = g(c);
            if fc.abs() <= IMPACT_TOL {
                break;
            }
            if fc > 0.0 {
                (b, fb) = (c, fc);
                if last < 0 {
                    fa *= 0.5;
                }
                last = -1;
            } else {
                (a, fa) = (c, fc);
                if last > 0 {
                    fb *= 0.5;
                }
                last = 1;
            }
        }
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ModelParams, VehicleParams};

    fn plant(end_stops: Option<EndStops>) -> Plant {
        Plant {
            model: Model::new(ModelParams::default()),
            thruster: ThrusterLimits::default(),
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

    #[test]
    fn thrust_saturates_to_the_thruster_limits() {
        let p = plant(None);
        assert_eq!(p.saturate_thrust(-3.0), 0.0);
        assert_eq!(p.saturate_thrust(250.0), 250.0);
        assert_eq!(p.saturate_thrust(900.0), 500.0);
    }

    /// A servo pushing the mass outward hard: it must stop exactly at the end and stay there,
    /// with one contact counted and the hull feeling `m s r^2` instead of `w1`.
    #[test]
    fn an_inelastic_stop_halts_the_mass_at_the_end_of_the_slot() {
        let p = plant(Some(EndStops { restitution: 0.0 }));
        let mut st = State {
            s: 0.05,
            s_dot: 0.2,
            w1: -5.0,
            ..State::default()
        };
        let mut contact = SlotContact::Free;
        let input = PlantInput {
            thrust: 0.0,
            w1c: -5.0,
        };
        let mut contacts = 0;
        let mut at_stop = 0.0;
        for i in 0..20 {
            let rep = p.step(&mut st, &mut contact, &input, &(), i as f64 * 0.1, 0.1);
            contacts += rep.contacts;
            at_stop += rep.time_at_stop;
            assert!(st.s <= 0.1, "s = {} beyond the end", st.s);
        }
        assert_eq!(contacts, 1);
        assert_eq!(st.s, 0.1);
        assert_eq!(st.s_dot, 0.0);
        assert_eq!(contact, SlotContact::Upper);
        // It arrives after about 0.107 s (0.05 m at 0.2 m/s accelerating at 5 m/s^2).
        assert!(
            (at_stop - (2.0 - 0.107)).abs() < 0.002,
            "time at stop {at_stop}"
        );
        let env = EnvSample::default();
        let held = State { r: 0.3, ..st };
        let d = p.derivative(&held, &input, &env, contact);
        assert_eq!(d.s_dot, 0.0);
        let free = p.derivative(&held, &input, &env, SlotContact::Free);
        assert!((d.u - free.u - (0.1 * 0.09 + 5.0) / 215.0).abs() < 1e-15);
    }

    #[test]
    fn the_mass_leaves_the_stop_when_the_servo_pulls_it_back() {
        let p = plant(Some(EndStops { restitution: 0.0 }));
        let mut st = State {
            s: -0.1,
            w1: 3.0,
            ..State::default()
        };
        let mut contact = SlotContact::Lower;
        let input = PlantInput {
            thrust: 0.0,
            w1c: -3.0,
        };
        let mut released_at = None;
        for i in 0..3 {
            p.step(&mut st, &mut contact, &input, &(), i as f64 * 0.1, 0.1);
            assert!(st.s >= -0.1);
            if contact == SlotContact::Free && released_at.is_none() {
                released_at = Some(i);
            }
        }
        // w1 decays from +3 (pushing outward) through 0 near t = T ln 2 ~ 0.07 s.
        assert_eq!(released_at, Some(0));
        assert!(st.s > -0.1 && st.s_dot > 0.0);
    }

    /// A force so large that the mass, released from one end, crosses the whole slot within a
    /// step: it must stop at the other end, not pass it.
    #[test]
    fn a_mass_thrown_from_one_end_to_the_other_stops_at_the_far_end() {
        let p = plant(Some(EndStops { restitution: 0.0 }));
        let mut st = State {
            s: 0.1,
            w1: 500.0,
            ..State::default()
        };
        let mut contact = SlotContact::Upper;
        let input = PlantInput {
            thrust: 0.0,
            w1c: 500.0,
        };
        let rep = p.step(&mut st, &mut contact, &input, &(), 0.0, 0.1);
        assert_eq!(rep.contacts, 1);
        assert_eq!((st.s, st.s_dot), (-0.1, 0.0));
        assert_eq!(contact, SlotContact::Lower);
        // 0.2 m at 500 m/s^2 takes sqrt(0.2 / 250) = 0.028 s; the rest of the step is at the stop.
        assert!((rep.time_at_stop - (0.1 - 0.2f64.sqrt() / 250f64.sqrt())).abs() < 1e-3);
    }

    #[test]
    fn a_restitution_coefficient_reverses_the_slot_velocity() {
        let p = plant(Some(EndStops { restitution: 0.5 }));
        let mut st = State {
            s: 0.09,
            s_dot: 0.4,
            ..State::default()
        };
        let mut contact = SlotContact::Free;
        let rep = p.step(&mut st, &mut contact, &PlantInput::default(), &(), 0.0, 0.1);
        assert_eq!(rep.contacts, 1);
        assert_eq!(contact, SlotContact::Free);
        // No servo force: it hits at 0.025 s, bounces at 0.2 m/s and travels 0.075 s back (up to
        // the tiny centrifugal s r^2 of the pitch rate that gravity on the offset mass starts).
        assert!((st.s_dot + 0.2).abs() < 1e-6, "s_dot {}", st.s_dot);
        assert!((st.s - (0.1 - 0.2 * 0.075)).abs() < 1e-6, "s {}", st.s);
    }

    #[test]
    fn without_stops_or_contact_the_step_is_plain_rk4() {
        let with = plant(Some(EndStops { restitution: 0.0 }));
        let without = plant(None);
        let st0 = State {
            theta: 0.1,
            u: 0.2,
            s: 0.01,
            w1: 0.3,
            ..State::default()
        };
        let input = PlantInput {
            thrust: 10.0,
            w1c: 0.1,
        };
        let (mut a, mut b) = (st0, st0);
        let (mut ca, mut cb) = (SlotContact::Free, SlotContact::Free);
        with.step(&mut a, &mut ca, &input, &(), 0.0, 0.1);
        without.step(&mut b, &mut cb, &input, &(), 0.0, 0.1);
        assert_eq!(a, b);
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
            let v_p = *p.model.vehicle();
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
            let mut e = hull_energy(p.model.vehicle(), &st);
            for i in 0..2000 {
                p.step(&mut st, &mut contact, &PlantInput::default(), &(), i as f64 * 0.1, 0.1);
                let next = hull_energy(p.model.vehicle(), &st);
                proptest::prop_assert!(next <= e * (1.0 + 1e-14), "step {i}: {e} -> {next}");
                e = next;
            }
            proptest::prop_assert!(e < 1e-3 * (0.5 * 215.0 * u * u + 0.5 * 265.0 * v * v + 40.0 * r * r) + 1e-12);
        }
    }

    /// What the paper leaves out: with the mass off the centre the model of eqs. (2), (4) and
    /// (19) is not passive. Take the energy of hull and mass,
    /// `E = 1/2 m11 u^2 + 1/2 [v r] A(s) [v r]^T + 1/2 m s_dot^2 + m g s sin(theta)`
    /// with `A(s)` the heave/pitch mass matrix; along the unforced model (`F = w1 = tau = 0`,
    /// no damping) its rate is `-m s_dot v r - m s u r^2 + m g s_dot sin(theta)`, because eq.
    /// (19) leaves the hull's acceleration `u_dot - v r` and gravity along the slot out of the
    /// mass's own equation. For `s u < 0` the energy grows with no input at all.
    #[test]
    fn paper_model_is_not_passive_with_the_mass_off_centre() {
        let mut params = ModelParams::default();
        let v = &mut params.vehicle;
        (v.x_u, v.x_uu, v.y_v, v.y_vv, v.n_r, v.n_rr) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let p = Plant {
            model: Model::new(params),
            thruster: ThrusterLimits::default(),
            end_stops: None,
        };
        let (m, g) = (1.0, 9.81);
        let energy_rate = |st: &State| {
            let d = p.derivative(
                st,
                &PlantInput::default(),
                &EnvSample::default(),
                SlotContact::Free,
            );
            let a = p.model.heave_pitch_mass_matrix(st.s);
            let da = [
                [0.0, m * st.s_dot],
                [m * st.s_dot, 2.0 * m * st.s * st.s_dot],
            ];
            let (vr, vr_dot) = ([st.v, st.r], [d.v, d.r]);
            let quad = |mat: [[f64; 2]; 2], x: [f64; 2], y: [f64; 2]| {
                x[0] * (mat[0][0] * y[0] + mat[0][1] * y[1])
                    + x[1] * (mat[1][0] * y[0] + mat[1][1] * y[1])
            };
            215.0 * st.u * d.u
                + quad(a, vr, vr_dot)
                + 0.5 * quad(da, vr, vr)
                + m * st.s_dot * d.s_dot
                + m * g
                    * (st.s_dot * crate::math::sin(st.theta)
                        + st.s * crate::math::cos(st.theta) * st.r)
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
        let predicted = -m * st.s_dot * st.v * st.r - m * st.s * st.u * st.r * st.r
            + m * g * st.s_dot * crate::math::sin(st.theta);
        let rate = energy_rate(&st);
        assert!(
            (rate - predicted).abs() < 1e-12,
            "dE/dt {rate} vs {predicted}"
        );
        let resting = State { s_dot: 0.0, ..st };
        assert!(
            energy_rate(&resting) > 0.0,
            "energy grows with no input: {}",
            energy_rate(&resting)
        );
    }
}
