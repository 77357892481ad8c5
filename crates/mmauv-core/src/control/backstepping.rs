//! The backstepping tracking controller (Section 2) with the point-mass positioning controller
//! (Section 3), as fixed by READING-NOTES 4-7.
//!
//! At each sample, from the measured state and the reference `q_d, q_d_dot, q_d_ddot`:
//!
//! 1. The controller's own model (its copy of the parameters, possibly wrong, and no knowledge
//!    of `tau_d`) gives `v_dot, r_dot` from the 2x2 solve, hence `w2` (eq. (4)) and
//!    `A = m(g cos(theta) + v_dot + u r)`; `A` is guarded away from zero (READING-NOTES 6).
//! 2. `e_q = R^T(q - q_d)`, `z1 = nu + k_e M^-1 e_q`, `z2 = z1 - delta`,
//!    `h = -D(nu) nu + w + k_e(nu - R^T q_d_dot)` (eq. (9)) and
//!    `sigma = B^-1 (-h - M^-1 e_q - k_z M^-1 z2)` (READING-NOTES 4); `F = [1, 0] sigma`
//!    (eq. (11)), `alpha = [0, 1] sigma`, `z3 = r - alpha`.
//! 3. `alpha_dot` analytically by the chain rule (READING-NOTES 5), then `s` of eq. (14),
//!    saturated to the slot: `s_c`.
//! 4. The point-mass servo command `w1c = w1 + T w1d_dot - k_w T (w1 - w1d)` with `w1d` of
//!    eq. (20) (Section 3, READING-NOTES 7).

use crate::control::{Command, Controller, TrackingSignals, saturate};
use crate::math::sin_cos;
use crate::{Model, RefSample, State};

/// Gains of the tracking and point-mass controllers (the paper's values of Section 4 in
/// brackets: nominal / robustness).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BacksteppingGains {
    /// `k_e`, kg/s: position error gain of the virtual velocity `nu^d = -k_e M^-1 e_q`; larger
    /// pulls the position in faster (30 / 100; typically 1-300).
    pub k_e: f64,
    /// `k_z`, kg^2/s: damping of the velocity error `z2` (30 / 100; typically 1-300).
    pub k_z: f64,
    /// `k_s`, kg m^2/s: damping of the pitch-rate error `z3` in eq. (14) (30 / 100; typically
    /// 1-300).
    pub k_s: f64,
    /// `k_d`, 1/s: derivative gain of the point-mass loop, eq. (20) (1; typically 0.5-5).
    pub k_d: f64,
    /// `k_p`, 1/s^2: proportional gain of the point-mass loop, eq. (20) (0.8; typically
    /// 0.1-5). With `k_d`, the mass follows `s_c` as `z_s'' + k_d z_s' + k_p z_s = 0`.
    pub k_p: f64,
    /// `k_w`, 1/s: rate at which the servo force error decays, eq. (23) (10 / 15; typically
    /// 1-100).
    pub k_w: f64,
    /// `delta = [delta1, delta2]`, m/s: the set error vector of `z2 = z1 - delta`; `delta1` must
    /// be non-zero (`B` invertible) and negative for the loop to work ([-0.01, 0]).
    pub delta: [f64; 2],
    /// Least magnitude of `A` used in eq. (14), N: a smaller `|A|` is replaced by `a_min` with
    /// its sign (`A` is about `m g` in normal operation). mmauv's default is `0.1 m g`.
    pub a_min: f64,
}

impl BacksteppingGains {
    /// The gains of the paper's nominal experiment (Figs. 2-4), with `a_min = 0.1 m g` for a
    /// 1 kg mass.
    pub fn paper_nominal() -> Self {
        BacksteppingGains {
            k_e: 30.0,
            k_z: 30.0,
            k_s: 30.0,
            k_d: 1.0,
            k_p: 0.8,
            k_w: 10.0,
            delta: [-0.01, 0.0],
            a_min: 0.981,
        }
    }
}

/// How `alpha_dot` in eq. (14) is obtained.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AlphaDotMode {
    /// The exact time derivative along the controller's model (READING-NOTES 5).
    #[default]
    Analytic,
    /// The backward difference of `alpha` between samples (zero at the first sample), as a
    /// Simulink derivative block would give it; adds a delay of about half a sample.
    FiniteDifference,
}

/// Why a set of gains cannot make a controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GainError {
    /// `delta1 = 0` makes `B` singular (READING-NOTES 4).
    SingularB,
    /// A gain is not a finite number.
    NotFinite(&'static str),
}

impl core::fmt::Display for GainError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            GainError::SingularB => {
                write!(f, "delta[0] = 0 makes B singular; the paper uses delta = [-0.01, 0]")
            }
            GainError::NotFinite(name) => write!(f, "gain {name} is not a finite number"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for GainError {}

/// The tracking controller of Sections 2 and 3.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Backstepping {
    model: Model,
    gains: BacksteppingGains,
    mode: AlphaDotMode,
    /// `-1 / (m11 delta1)`: the (2, 2) entry of `B^-1`.
    b_inv_22: f64,
    /// `m11 m22`, for `z2^T M S(1) M delta`.
    m11_m22: f64,
    /// `(t, alpha)` of the previous sample, for [`AlphaDotMode::FiniteDifference`].
    previous: Option<(f64, f64)>,
}

/// Tracking errors and their frame quantities at one sample.
#[derive(Clone, Copy, Debug)]
struct Errors {
    sn: f64,
    cs: f64,
    /// `e_q = R^T (q - q_d)`.
    e_q: [f64; 2],
    /// `gamma = R^T q_d_dot` (eq. (16)).
    gamma: [f64; 2],
    /// `z2 = nu + k_e M^-1 e_q - delta`.
    z2: [f64; 2],
}

impl Backstepping {
    /// A controller using `model` (its own copy of the parameters, see
    /// `ModelParams::perturbed`) and `gains`.
    pub fn new(
        model: Model,
        gains: BacksteppingGains,
        mode: AlphaDotMode,
    ) -> Result<Self, GainError> {
        let named = [
            ("k_e", gains.k_e),
            ("k_z", gains.k_z),
            ("k_s", gains.k_s),
            ("k_d", gains.k_d),
            ("k_p", gains.k_p),
            ("k_w", gains.k_w),
            ("delta[0]", gains.delta[0]),
            ("delta[1]", gains.delta[1]),
            ("a_min", gains.a_min),
        ];
        if let Some((name, _)) = named.iter().find(|(_, v)| !v.is_finite()) {
            return Err(GainError::NotFinite(name));
        }
        if gains.delta[0] == 0.0 {
            return Err(GainError::SingularB);
        }
        let p = model.vehicle();
        Ok(Backstepping {
            model,
            gains,
            mode,
            b_inv_22: -1.0 / (p.m11 * gains.delta[0]),
            m11_m22: p.m11 * p.m22,
            previous: None,
        })
    }

    /// The gains.
    pub fn gains(&self) -> &BacksteppingGains {
        &self.gains
    }

    /// The controller's model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    fn errors(&self, st: &State, rf: &RefSample) -> Errors {
        let (sn, cs) = sin_cos(st.theta);
        let ex = st.x - rf.q[0];
        let ey = st.y - rf.q[1];
        let e_q = [cs * ex + sn * ey, -sn * ex + cs * ey];
        let gamma = [
            cs * rf.q_dot[0] + sn * rf.q_dot[1],
            -sn * rf.q_dot[0] + cs * rf.q_dot[1],
        ];
        let k_e = self.gains.k_e;
        let z2 = [
            st.u + k_e * e_q[0] * self.model.inv_m11 - self.gains.delta[0],
            st.v + k_e * e_q[1] * self.model.inv_m22 - self.gains.delta[1],
        ];
        Errors {
            sn,
            cs,
            e_q,
            gamma,
            z2,
        }
    }

    fn sigma_from(&self, st: &State, err: &Errors, w: [f64; 2]) -> [f64; 2] {
        let p = self.model.vehicle();
        let g = &self.gains;
        let (inv_m11, inv_m22) = (self.model.inv_m11, self.model.inv_m22);
        // h of eq. (9), with D(nu) of READING-NOTES 2.
        let h = [
            -(p.x_u + p.x_uu * st.u.abs()) * st.u + w[0] + g.k_e * (st.u - err.gamma[0]),
            -(p.y_v + p.y_vv * st.v.abs()) * st.v + w[1] + g.k_e * (st.v - err.gamma[1]),
        ];
        // c = -h - M^-1 e_q - k_z M^-1 z2, then sigma = B^-1 c with
        // B^-1 = [[1, m22 delta2 / (m11 delta1)], [0, -1 / (m11 delta1)]].
        let c = [
            -h[0] - (err.e_q[0] + g.k_z * err.z2[0]) * inv_m11,
            -h[1] - (err.e_q[1] + g.k_z * err.z2[1]) * inv_m22,
        ];
        let alpha = self.b_inv_22 * c[1];
        [c[0] - p.m22 * g.delta[1] * alpha, alpha]
    }

    /// `sigma = [F, alpha]` of READING-NOTES 4 at `state` with the interaction forces
    /// `w = [w1, w2]` (exposed for tests of its derivative).
    pub fn sigma(&self, state: &State, reference: &RefSample, w: [f64; 2]) -> [f64; 2] {
        self.sigma_from(state, &self.errors(state, reference), w)
    }

    /// `alpha_dot`: the time derivative of `alpha = [0, 1] sigma` by the chain rule through
    /// `e_q` (eq. (6)), `theta`, `v` and the reference, with `w` held constant and `v_dot` the
    /// model's heave acceleration (READING-NOTES 5). `alpha` depends on `v` and not on `u`, so
    /// neither `F` nor `u_dot` enters.
    fn alpha_dot_from(&self, st: &State, err: &Errors, rf: &RefSample, v_dot: f64) -> f64 {
        let p = self.model.vehicle();
        let g = &self.gains;
        let inv_m22 = self.model.inv_m22;
        // Eq. (6): e_q_dot = -S(1) e_q r + nu - R^T q_d_dot.
        let e2_dot = -err.e_q[0] * st.r + st.v - err.gamma[1];
        // gamma_dot = -S(1) gamma r + R^T q_d_ddot.
        let gamma2_dot =
            -err.gamma[0] * st.r + (-err.sn * rf.q_ddot[0] + err.cs * rf.q_ddot[1]);
        // d/dt (Y_v + Y_vv |v|) v = (Y_v + 2 Y_vv |v|) v_dot.
        let h2_dot =
            -(p.y_v + 2.0 * p.y_vv * st.v.abs()) * v_dot + g.k_e * (v_dot - gamma2_dot);
        let z2_2_dot = v_dot + g.k_e * e2_dot * inv_m22;
        let c2_dot = -h2_dot - (e2_dot + g.k_z * z2_2_dot) * inv_m22;
        self.b_inv_22 * c2_dot
    }

    /// `w1d_dot = m(k_d s_ddot + s_dot r^2 + 2 s r r_dot + k_p s_dot)`, the derivative of eq. (20)
    /// with `s_ddot` of eq. (19) at the measured `w1`, `s_c` held (`s_c_dot = 0`) and `r_dot` of
    /// the controller's model (READING-NOTES 7).
    pub fn w1d_dot(&self, st: &State, r_dot: f64) -> f64 {
        let g = &self.gains;
        let r2 = st.r * st.r;
        let s_ddot = st.s * r2 - st.w1 * self.model.inv_mass;
        self.model.mass()
            * (g.k_d * s_ddot + st.s_dot * r2 + 2.0 * st.s * st.r * r_dot + g.k_p * st.s_dot)
    }

    /// The servo command of Section 3 for a commanded offset `s_c`, with `r_dot` of the
    /// controller's model: returns `(w1d, w1c)` with `w1d = m(k_d s_dot + s r^2 + k_p (s - s_c))`
    /// (eq. (20)) and `w1c = w1 + T w1d_dot - k_w T (w1 - w1d)`.
    pub fn point_mass_command(&self, st: &State, s_c: f64, r_dot: f64) -> (f64, f64) {
        let g = &self.gains;
        let lag = self.model.params.moving_mass.lag;
        let w1d = self.model.mass() * (g.k_d * st.s_dot + st.s * st.r * st.r + g.k_p * (st.s - s_c));
        let w1c = st.w1 + lag * self.w1d_dot(st, r_dot) - g.k_w * lag * (st.w1 - w1d);
        (w1d, w1c)
    }

    /// The command and all internal signals at one sample.
    pub fn compute(&mut self, t: f64, st: &State, rf: &RefSample) -> Command {
        let p = *self.model.vehicle();
        let g = self.gains;
        let m = self.model.mass();
        let err = self.errors(st, rf);
        // READING-NOTES 6: the controller's model, without tau_d.
        let (v_dot, r_dot) = self.model.heave_pitch_accel(st, err.cs, st.v, 0.0, 0.0);
        // Eq. (4) and Section 2: w2, and A of w3 = -s A + s w2.
        let w2 = -m * (2.0 * st.s_dot * st.r + st.s * r_dot);
        let a_model = m * (p.g * err.cs + v_dot + st.u * st.r);
        let a_guarded = a_model.abs() < g.a_min;
        let a = if a_guarded {
            if a_model < 0.0 { -g.a_min } else { g.a_min }
        } else {
            a_model
        };
        let [f_raw, alpha] = self.sigma_from(st, &err, [st.w1, w2]);
        let z3 = st.r - alpha;
        let alpha_dot = match self.mode {
            AlphaDotMode::Analytic => self.alpha_dot_from(st, &err, rf, v_dot),
            AlphaDotMode::FiniteDifference => match self.previous {
                Some((t0, alpha0)) if t > t0 => (alpha - alpha0) / (t - t0),
                _ => 0.0,
            },
        };
        self.previous = Some((t, alpha));
        // Eq. (14), with h1 = (m11 - m22) u v - N_r r - N_rr |r| r + w3' and w3' = s w2, and
        // z2^T M S(1) M delta = m11 m22 (delta1 z2_2 - delta2 z2_1).
        let h1 = self.model.munk * st.u * st.v - (p.n_r + p.n_rr * st.r.abs()) * st.r + st.s * w2;
        let cross = self.m11_m22 * (g.delta[0] * err.z2[1] - g.delta[1] * err.z2[0]);
        let s_raw = (h1 - p.m33 * alpha_dot - cross + g.k_s * z3) / a;
        let half = self.model.half_slot;
        let s_c = saturate(s_raw, -half, half);
        let (w1d, w1c) = self.point_mass_command(st, s_c, r_dot);
        let v3 = 0.5 * (err.e_q[0] * err.e_q[0] + err.e_q[1] * err.e_q[1])
            + 0.5 * (sq(p.m11 * err.z2[0]) + sq(p.m22 * err.z2[1]))
            + 0.5 * p.m33 * z3 * z3;
        Command {
            thrust: f_raw,
            w1c,
            tracking: Some(TrackingSignals {
                e_q: err.e_q,
                z2: err.z2,
                z3,
                alpha,
                alpha_dot,
                v3,
                a,
                a_guarded,
                f_raw,
                s_raw,
                s_c,
                w1d,
            }),
        }
    }
}

impl Controller for Backstepping {
    #[inline]
    fn command(&mut self, t: f64, state: &State, reference: &RefSample) -> Command {
        self.compute(t, state, reference)
    }
}

#[inline(always)]
fn sq(x: f64) -> f64 {
    x * x
}
