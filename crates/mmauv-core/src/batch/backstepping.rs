//! [`Backstepping::compute`] for the lanes: the analytic `alpha_dot` on the paper's point-mass
//! law (Sections 2 and 3), the guard on `A` and the slot's saturation per lane.

use super::trig::sin_cos;
use fearless_simd::prelude::*;

use super::{F, LANES, M, ModelLanes, RefLanes, Simd, StateLanes, lanes, pick, saturate};
use crate::Backstepping;

/// What the lanes' controllers command at a sample, with what the metrics read.
#[derive(Clone, Copy, Debug)]
pub struct CommandLanes<S: Simd> {
    /// Thrust demand `F` of eq. (11), before saturation, N.
    pub thrust: F<S>,
    /// Servo command `w1c`, N.
    pub w1c: F<S>,
    /// Offset demand of eq. (14), before the slot's limits, m.
    pub s_raw: F<S>,
    /// Commanded offset `s_c`, m.
    pub s_c: F<S>,
    /// Body-frame tracking error `e_q = R^T (q - q_d)`, m (the sample's `e_q`: the same
    /// arithmetic as [`crate::State::body_error`]).
    pub e_q: [F<S>; 2],
    /// The lanes where the guard on `|A|` acted.
    pub guarded: M<S>,
    /// `(sin(theta), cos(theta))` of the measured states (for the plant's first RK4 stage,
    /// which starts from the same states).
    pub trig: (F<S>, F<S>),
}

/// Four backstepping controllers, one per lane.
#[derive(Clone, Copy, Debug)]
pub struct BacksteppingLanes<S: Simd> {
    model: ModelLanes<S>,
    lag: F<S>,
    k_e: F<S>,
    k_z: F<S>,
    k_s: F<S>,
    delta: [F<S>; 2],
    a_min: F<S>,
    k_d: F<S>,
    k_p: F<S>,
    k_w: F<S>,
    b_inv_22: F<S>,
    m11_m22: F<S>,
}

impl<S: Simd> BacksteppingLanes<S> {
    /// Four controllers, each of which [`Backstepping::runs_in_lanes`] (others give `None`).
    pub fn new(simd: S, c: &[Backstepping; LANES]) -> Option<Self> {
        if !c.iter().all(Backstepping::runs_in_lanes) {
            return None;
        }
        let f = |g: &dyn Fn(&Backstepping) -> f64| lanes(simd, core::array::from_fn(|j| g(&c[j])));
        Some(BacksteppingLanes {
            model: ModelLanes::new(simd, &c.each_ref().map(|b| &b.model)),
            // The servo's own copy of the model (the same as the controller's).
            lag: f(&|b| b.servo.model.params.moving_mass.lag),
            k_e: f(&|b| b.gains.k_e),
            k_z: f(&|b| b.gains.k_z),
            k_s: f(&|b| b.gains.k_s),
            delta: [f(&|b| b.gains.delta[0]), f(&|b| b.gains.delta[1])],
            a_min: f(&|b| b.gains.a_min),
            k_d: f(&|b| b.servo.gains.k_d),
            k_p: f(&|b| b.servo.gains.k_p),
            k_w: f(&|b| b.servo.gains.k_w),
            b_inv_22: f(&|b| b.b_inv_22),
            m11_m22: f(&|b| b.m11_m22),
        })
    }

    /// [`Backstepping::compute`] in every lane, from the measured states and the references at
    /// the sample.
    #[inline(always)]
    pub fn command(&self, st: &StateLanes<S>, rf: &RefLanes<S>) -> CommandLanes<S> {
        let zero = F::splat(st.x.simd, 0.0);
        let m = self.model.mass;
        // Backstepping::errors.
        let (sn, cs) = sin_cos(st.theta);
        let ex = st.x - rf.q[0];
        let ey = st.y - rf.q[1];
        let e_q = [cs * ex + sn * ey, -sn * ex + cs * ey];
        let gamma = [
            cs * rf.q_dot[0] + sn * rf.q_dot[1],
            -sn * rf.q_dot[0] + cs * rf.q_dot[1],
        ];
        let k_e = self.k_e;
        let z2 = [
            st.u + k_e * e_q[0] * self.model.inv_m11 - self.delta[0],
            st.v + k_e * e_q[1] * self.model.inv_m22 - self.delta[1],
        ];
        // Model::heave_pitch_accel on the controller's model, without tau_d.
        let (u, r, s) = (st.u, st.r, st.s);
        let v_rel = st.v;
        let ms = m * s;
        let two_m_sdot_r = 2.0 * m * st.s_dot * r;
        let rhs_v = -self.model.m11 * u * r
            - (self.model.y_v + self.model.y_vv * v_rel.abs()) * v_rel
            - two_m_sdot_r
            + zero;
        let tau_r = zero - self.model.restoring * sn;
        let rhs_r = self.model.munk * u * st.v
            - (self.model.n_r + self.model.n_rr * r.abs()) * r
            - s * (self.model.mg * cs + m * u * r + two_m_sdot_r)
            + tau_r;
        let a22 = self.model.m33 + ms * s;
        let inv_det = 1.0 / (self.model.m22 * a22 - ms * ms);
        let v_dot = (a22 * rhs_v - ms * rhs_r) * inv_det;
        let r_dot = (self.model.m22 * rhs_r - ms * rhs_v) * inv_det;
        // w2, A and its guard.
        let w2 = -m * (2.0 * st.s_dot * st.r + st.s * r_dot);
        let a_model = m * (self.model.g * cs + v_dot + st.u * st.r);
        let guarded = a_model.abs().simd_lt(self.a_min);
        let a = pick(
            guarded,
            pick(a_model.simd_lt(zero), -self.a_min, self.a_min),
            a_model,
        );
        // sigma (ServoLaw::Paper: the surge interaction is w1).
        let w = [st.w1, w2];
        let h = [
            -(self.model.x_u + self.model.x_uu * st.u.abs()) * st.u
                + w[0]
                + k_e * (st.u - gamma[0]),
            -(self.model.y_v + self.model.y_vv * st.v.abs()) * st.v
                + w[1]
                + k_e * (st.v - gamma[1]),
        ];
        let c = [
            -h[0] - (e_q[0] + self.k_z * z2[0]) * self.model.inv_m11,
            -h[1] - (e_q[1] + self.k_z * z2[1]) * self.model.inv_m22,
        ];
        let alpha = self.b_inv_22 * c[1];
        let f_raw = c[0] - self.model.m22 * self.delta[1] * alpha;
        let z3 = st.r - alpha;
        // The analytic alpha_dot.
        let e2_dot = -e_q[0] * st.r + st.v - gamma[1];
        let gamma2_dot = -gamma[0] * st.r + (-sn * rf.q_ddot[0] + cs * rf.q_ddot[1]);
        let h2_dot = -(self.model.y_v + 2.0 * self.model.y_vv * st.v.abs()) * v_dot
            + k_e * (v_dot - gamma2_dot);
        let z2_2_dot = v_dot + k_e * e2_dot * self.model.inv_m22;
        let c2_dot = -h2_dot - (e2_dot + self.k_z * z2_2_dot) * self.model.inv_m22;
        let alpha_dot = self.b_inv_22 * c2_dot;
        // Eq. (14).
        let h1 = self.model.munk * st.u * st.v
            - (self.model.n_r + self.model.n_rr * st.r.abs()) * st.r
            + st.s * w2;
        let cross = self.m11_m22 * (self.delta[0] * z2[1] - self.delta[1] * z2[0]);
        let s_raw = (h1 - self.model.m33 * alpha_dot - cross + self.k_s * z3) / a;
        let s_c = saturate(s_raw, -self.model.half_slot, self.model.half_slot);
        // PointMassServo::command_with, ServoLaw::Paper.
        let w1d = m * (self.k_d * st.s_dot + st.s * st.r * st.r + self.k_p * (st.s - s_c));
        let r2 = st.r * st.r;
        let s_ddot = st.s * r2 - st.w1 * self.model.inv_mass;
        let w1d_dot = m
            * (self.k_d * s_ddot + st.s_dot * r2 + 2.0 * st.s * st.r * r_dot + self.k_p * st.s_dot);
        let lag = self.lag;
        let w1c = st.w1 + lag * w1d_dot - self.k_w * lag * (st.w1 - w1d);
        CommandLanes {
            thrust: f_raw,
            w1c,
            s_raw,
            s_c,
            e_q,
            guarded,
            trig: (sn, cs),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{AlphaDotMode, BacksteppingGains, Controller, ServoGains};
    use crate::reference::{PaperDive, Reference};
    use crate::{Model, ModelError, ModelParams, State};

    /// Each lane commands what its scalar controller commands, bit for bit, including a lane
    /// whose guard on `A` acts and lanes whose offset demand saturates.
    #[test]
    fn lanes_command_as_the_scalar_controllers_do() {
        crate::batch::on_every_isa!(check);
    }

    fn check<S: Simd>(simd: S) {
        let controllers: [Backstepping; LANES] = core::array::from_fn(|i| {
            let f = i as f64;
            let error = ModelError {
                m11: 0.05 - 0.02 * f,
                y_vv: -0.03 * f,
                n_rr: 0.01 * f,
                ..ModelError::default()
            };
            let mut params = ModelParams::default();
            params.vehicle.bg = 0.005 * f;
            params.vehicle.hull_mass = 20.0;
            let gains = BacksteppingGains {
                k_e: 30.0 + 20.0 * f,
                delta: [-0.01, 0.002 * f],
                a_min: if i == 3 { 1e6 } else { 0.981 },
                ..BacksteppingGains::paper_nominal()
            };
            Backstepping::new(
                Model::new(params.perturbed(&error)),
                gains,
                ServoGains::paper_nominal(),
                AlphaDotMode::Analytic,
            )
            .unwrap()
        });
        let lanes = BacksteppingLanes::new(simd, &controllers).unwrap();
        let reference = PaperDive::default();
        for step in 0..50 {
            let times: [f64; LANES] = core::array::from_fn(|j| 7.3 * (step * LANES + j) as f64);
            let states: [State; LANES] = core::array::from_fn(|j| {
                let f = (step * LANES + j) as f64;
                State {
                    x: 0.01 * times[j] + 0.3 * libm::sin(f),
                    y: -0.2 - libm::cos(0.7 * f),
                    theta: 0.4 * libm::sin(0.3 * f),
                    u: 0.3 + 0.1 * libm::cos(f),
                    v: 0.05 * libm::sin(2.0 * f),
                    r: 0.02 * libm::cos(1.3 * f),
                    s: 0.08 * libm::sin(0.9 * f),
                    s_dot: 0.01 * libm::cos(0.2 * f),
                    w1: libm::sin(1.7 * f),
                }
            });
            let refs = times.map(|t| reference.sample(t));
            let out = lanes.command(
                &StateLanes::from_states(simd, states.each_ref()),
                &RefLanes::from_samples(simd, refs.each_ref()),
            );
            for j in 0..LANES {
                let mut c = controllers[j];
                let cmd = c.command(times[j], &states[j], &refs[j]);
                let o = cmd.offset.unwrap();
                let lane = |v: F<S>| v[j].to_bits();
                assert_eq!(lane(out.thrust), cmd.thrust.to_bits(), "thrust {step} {j}");
                assert_eq!(lane(out.w1c), cmd.w1c.to_bits(), "w1c {step} {j}");
                assert_eq!(lane(out.s_raw), o.demand.to_bits(), "s_raw {step} {j}");
                assert_eq!(lane(out.s_c), o.s_c.to_bits(), "s_c {step} {j}");
                let e_q = states[j].body_error(refs[j].q);
                assert_eq!(lane(out.e_q[0]), e_q[0].to_bits());
                assert_eq!(lane(out.e_q[1]), e_q[1].to_bits());
                let mut counts = [0];
                c.read_counters(&mut counts);
                assert_eq!(super::super::is_set(out.guarded, j), counts[0] == 1);
            }
        }
    }
}
