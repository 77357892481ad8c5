//! The paper's model ([`crate::PaperModel`], eqs. (1), (2), (4), (19), (21)) for the lanes, and
//! its RK4 step.

use super::trig::sin_cos;
use fearless_simd::prelude::*;

use super::{EnvLanes, F, LANES, M, ModelLanes, Simd, StateLanes, pick};
use crate::Model;

/// The inputs held over a step, per lane ([`crate::PlantInput`]).
#[derive(Clone, Copy, Debug)]
pub struct InputLanes<S: Simd> {
    /// Thrust `F`, N, within the thruster's limits.
    pub thrust: F<S>,
    /// Servo command `w1c`, N.
    pub w1c: F<S>,
}

/// The disturbance of every lane at the last stage of the last step ([`PaperLanes::rk4`]).
#[derive(Clone, Copy, Debug)]
pub struct EnvCache<S: Simd> {
    t: F<S>,
    tau: [F<S>; 3],
}

impl<S: Simd> EnvCache<S> {
    /// Empty: no time equals NaN.
    pub fn new(simd: S) -> Self {
        EnvCache {
            t: F::splat(simd, f64::NAN),
            tau: [F::splat(simd, 0.0); 3],
        }
    }
}

/// Four parameter sets of the paper's model, one per lane.
#[derive(Clone, Copy, Debug)]
pub struct PaperLanes<S: Simd> {
    model: ModelLanes<S>,
}

impl<S: Simd> PaperLanes<S> {
    /// The models of the runs of a batch (the true parameters of each lane's plant).
    pub fn new(simd: S, models: &[Model; LANES]) -> Self {
        PaperLanes {
            model: ModelLanes::new(simd, &models.each_ref()),
        }
    }

    /// [`crate::PaperModel`]'s derivative in every lane, in still water, with the disturbance
    /// `tau` and each lane's slot mode (`upper`, `lower`: the lanes resting at that end).
    #[inline(always)]
    pub fn derivative(
        &self,
        st: &StateLanes<S>,
        input: &InputLanes<S>,
        tau: &[F<S>; 3],
        upper: M<S>,
        lower: M<S>,
    ) -> StateLanes<S> {
        self.derivative_with_trig(st, sin_cos(st.theta), input, tau, upper, lower)
    }

    /// [`PaperLanes::derivative`] with `(sin(theta), cos(theta))` of the lanes given.
    #[inline(always)]
    fn derivative_with_trig(
        &self,
        st: &StateLanes<S>,
        (sn, cs): (F<S>, F<S>),
        input: &InputLanes<S>,
        tau: &[F<S>; 3],
        upper: M<S>,
        lower: M<S>,
    ) -> StateLanes<S> {
        let m = self.model.mass;
        // Still water: the velocity relative to the water is (u, v) (EnvSample::relative_velocity).
        let (u_rel, v_rel) = (st.u, st.v);
        // Model::heave_pitch_accel.
        let (u, r, s) = (st.u, st.r, st.s);
        let ms = m * s;
        let two_m_sdot_r = 2.0 * m * st.s_dot * r;
        let rhs_v = -self.model.m11 * u * r
            - (self.model.y_v + self.model.y_vv * v_rel.abs()) * v_rel
            - two_m_sdot_r
            + tau[1];
        let tau_r = tau[2] - self.model.restoring * sn;
        let rhs_r = self.model.munk * u * st.v
            - (self.model.n_r + self.model.n_rr * r.abs()) * r
            - s * (self.model.mg * cs + m * u * r + two_m_sdot_r)
            + tau_r;
        let a22 = self.model.m33 + ms * s;
        let inv_det = 1.0 / (self.model.m22 * a22 - ms * ms);
        let v_dot = (a22 * rhs_v - ms * rhs_r) * inv_det;
        let r_dot = (self.model.m22 * rhs_r - ms * rhs_v) * inv_det;
        // Eq. (19), unless a stop holds the mass.
        let sr2 = st.s * st.r * st.r;
        let s_ddot_free = sr2 - st.w1 * self.model.inv_mass;
        let zero = F::splat(st.s.simd, 0.0);
        let held = (upper & s_ddot_free.simd_gt(zero)) | (lower & s_ddot_free.simd_lt(zero));
        let s_ddot = pick(held, zero, s_ddot_free);
        let surge_interaction = pick(held, m * sr2, st.w1);
        // Eq. (2), surge row.
        let u_dot = (self.model.m22 * st.v * st.r
            - (self.model.x_u + self.model.x_uu * u_rel.abs()) * u_rel
            + input.thrust
            + surge_interaction
            + tau[0])
            * self.model.inv_m11;
        StateLanes {
            x: cs * st.u - sn * st.v,
            y: sn * st.u + cs * st.v,
            theta: st.r,
            u: u_dot,
            v: v_dot,
            r: r_dot,
            s: st.s_dot,
            s_dot: s_ddot,
            w1: (input.w1c - st.w1) * self.model.inv_lag,
        }
    }

    /// One classic RK4 step of length `h` from `t` in every lane ([`crate::rk4::rk4`]: stage
    /// times `t`, `t + h/2` twice, `t + h`), each lane in its slot mode, ignoring the stops.
    /// `trig`, when given, is `(sin(theta), cos(theta))` of `st` (computed already for the
    /// controller at the same state). `last` holds the disturbance at the last stage of the
    /// previous step: when that time is this step's start, exactly (`k h + h == (k + 1) h` for
    /// most `k`), the sample is reused, since it depends on the time alone.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // the step's full context, as `Plant::step` has it
    pub fn rk4(
        &self,
        st: &StateLanes<S>,
        trig: Option<(F<S>, F<S>)>,
        input: &InputLanes<S>,
        env: &EnvLanes<S>,
        last: &mut EnvCache<S>,
        upper: M<S>,
        lower: M<S>,
        t: F<S>,
        h: F<S>,
    ) -> StateLanes<S> {
        let half = 0.5 * h;
        let trig = trig.unwrap_or_else(|| sin_cos(st.theta));
        let tau_start = if t.simd_eq(last.t).all_true() {
            last.tau
        } else {
            env.tau(t)
        };
        let k1 = self.derivative_with_trig(st, trig, input, &tau_start, upper, lower);
        let tau_mid = env.tau(t + half);
        let k2 = self.derivative(&st.axpy(half, &k1), input, &tau_mid, upper, lower);
        let k3 = self.derivative(&st.axpy(half, &k2), input, &tau_mid, upper, lower);
        let t_end = t + h;
        let tau_end = env.tau(t_end);
        *last = EnvCache {
            t: t_end,
            tau: tau_end,
        };
        let k4 = self.derivative(&st.axpy(h, &k3), input, &tau_end, upper, lower);
        let sixth = h / 6.0;
        let combine =
            |x: F<S>, a: F<S>, b: F<S>, c: F<S>, d: F<S>| x + sixth * (a + 2.0 * (b + c) + d);
        StateLanes {
            x: combine(st.x, k1.x, k2.x, k3.x, k4.x),
            y: combine(st.y, k1.y, k2.y, k3.y, k4.y),
            theta: combine(st.theta, k1.theta, k2.theta, k3.theta, k4.theta),
            u: combine(st.u, k1.u, k2.u, k3.u, k4.u),
            v: combine(st.v, k1.v, k2.v, k3.v, k4.v),
            r: combine(st.r, k1.r, k2.r, k3.r, k4.r),
            s: combine(st.s, k1.s, k2.s, k3.s, k4.s),
            s_dot: combine(st.s_dot, k1.s_dot, k2.s_dot, k3.s_dot, k4.s_dot),
            w1: combine(st.w1, k1.w1, k2.w1, k3.w1, k4.w1),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::{Dynamics, PaperModel, PlantInput, SlotContact};
    use crate::{DisturbanceTerm, EnvSample, Environment, ModelParams, State};

    fn bits(s: &State) -> [u64; 9] {
        s.to_array().map(f64::to_bits)
    }

    fn model(i: usize) -> Model {
        let mut p = ModelParams::default();
        p.vehicle.m11 *= 1.0 + 0.01 * i as f64;
        p.vehicle.y_vv *= 1.0 - 0.02 * i as f64;
        p.vehicle.bg = 0.01 * i as f64;
        p.vehicle.hull_mass = 30.0;
        p.moving_mass.mass = 1.0 + 0.1 * i as f64;
        Model::new(p)
    }

    fn state(i: usize) -> State {
        let f = i as f64;
        State {
            x: 0.3 * f,
            y: -0.2 - f,
            theta: 0.1 * f - 0.12,
            u: 0.5 + 0.1 * f,
            v: -0.02 * f,
            r: 0.01 - 0.005 * f,
            s: if i == 2 { 0.1 } else { 0.04 * f - 0.06 },
            s_dot: 0.01 * f,
            w1: 2.0 - f,
        }
    }

    /// Each lane's derivative and RK4 step are the scalar plant's, bit for bit, in every slot
    /// mode and with a sine disturbance.
    #[test]
    fn lanes_step_as_the_scalar_plant_does() {
        crate::batch::on_every_isa!(check);
    }

    fn check<S: Simd>(simd: S) {
        let models: [Model; LANES] = core::array::from_fn(model);
        let states: [State; LANES] = core::array::from_fn(|i| state(i % 4));
        let contacts: [SlotContact; LANES] = core::array::from_fn(|j| {
            [
                SlotContact::Free,
                SlotContact::Lower,
                SlotContact::Upper,
                SlotContact::Free,
            ][j % 4]
        });
        let inputs: [PlantInput; LANES] = core::array::from_fn(|i| PlantInput {
            thrust: 30.0 + i as f64,
            w1c: 1.0 - i as f64,
        });
        let terms: [[DisturbanceTerm; 2]; LANES] = core::array::from_fn(|i| {
            [
                DisturbanceTerm::Sine {
                    amplitude: 0.05,
                    omega: 0.05,
                    phase: i as f64,
                },
                DisturbanceTerm::Constant {
                    value: 0.01 * i as f64,
                },
            ]
        });
        let dist: [crate::Disturbance; LANES] = core::array::from_fn(|i| crate::Disturbance {
            surge: &terms[i][..1],
            heave: &terms[i],
            pitch: &[],
        });
        let lanes = PaperLanes::new(simd, &models);
        let env = EnvLanes::new(
            simd,
            &core::array::from_fn(|i| [dist[i].surge, dist[i].heave, dist[i].pitch]),
        )
        .unwrap();
        let mask = |c: SlotContact| super::super::mask(simd, contacts.map(|x| x == c));
        let st = StateLanes::from_states(simd, states.each_ref());
        let input = InputLanes {
            thrust: super::super::lanes(simd, inputs.map(|i| i.thrust)),
            w1c: super::super::lanes(simd, inputs.map(|i| i.w1c)),
        };
        let t = super::super::lanes(simd, core::array::from_fn(|j| [0.0, 12.3, 400.1, 999.9][j % 4] + 50.0 * (j / 4) as f64));
        let h = F::splat(simd, 0.1);
        let tau = env.tau(t);
        let d = lanes
            .derivative(
                &st,
                &input,
                &tau,
                mask(SlotContact::Upper),
                mask(SlotContact::Lower),
            )
            .to_states();
        let next = lanes
            .rk4(
                &st,
                None,
                &input,
                &env,
                &mut EnvCache::new(simd),
                mask(SlotContact::Upper),
                mask(SlotContact::Lower),
                t,
                h,
            )
            .to_states();
        for j in 0..LANES {
            let plant = crate::Plant {
                dynamics: PaperModel::new(models[j]),
                thruster: crate::ThrusterLimits {
                    f_min: f64::NEG_INFINITY,
                    f_max: f64::INFINITY,
                },
                w1_max: f64::INFINITY,
                end_stops: Some(crate::EndStops { restitution: 0.0 }),
            };
            let tj = t[j];
            let sample: EnvSample = dist[j].sample(tj);
            let scalar = plant
                .dynamics
                .derivative(&states[j], &inputs[j], &sample, contacts[j]);
            assert_eq!(bits(&d[j]), bits(&scalar), "derivative, lane {j}");
            // A step without an impact is the RK4 step in the lane's slot mode.
            let mut s = states[j];
            let mut c = contacts[j];
            let report = plant.step(&mut s, &mut c, &inputs[j], &dist[j], tj, 0.1);
            assert_eq!(report.contacts, 0);
            assert_eq!(bits(&next[j]), bits(&s), "step, lane {j}");
        }
    }
}
