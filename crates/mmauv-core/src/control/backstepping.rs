//! The backstepping tracking controller (Section 2) on the point-mass positioning law of
//! Section 3 ([`PointMassServo`]), as read in `docs/model.md` §5-§6.
//!
//! At each sample, from the measured state and the reference `q_d, q_d_dot, q_d_ddot`:
//!
//! 1. The controller's own model (its copy of the parameters, possibly wrong, and no knowledge
//!    of `tau_d`) gives `v_dot, r_dot` from the 2x2 solve, hence `w2` (eq. (4)) and
//!    `A = m(g cos(theta) + v_dot + u r)`; `A` is guarded away from zero (`docs/model.md` §6).
//! 2. `e_q = R^T(q - q_d)`, `z1 = nu + k_e M^-1 e_q`, `z2 = z1 - delta`,
//!    `h = -D(nu) nu + w + k_e(nu - R^T q_d_dot)` (eq. (9)) and
//!    `sigma = B^-1 (-h - M^-1 e_q - k_z M^-1 z2)` (`docs/model.md` §6); `F = [1, 0] sigma`
//!    (eq. (11)), `alpha = [0, 1] sigma`, `z3 = r - alpha`.
//! 3. `alpha_dot` analytically by the chain rule (`docs/model.md` §6), then `s` of eq. (14),
//!    saturated to the slot: `s_c`.
//! 4. The point-mass servo command `w1c = w1 + T w1d_dot - k_w T (w1 - w1d)` with `w1d` of
//!    eq. (20) (Section 3, [`PointMassServo`]).

use crate::control::servo::ServoContext;
use crate::control::{
    Command, Controller, Offset, PointMassServo, ServoGains, ServoLaw, Signal, saturate,
};
use crate::real::Real;
use crate::{Model, PitchTrig, RefSample, State};

/// Gains of the tracking controller of Section 2 (the paper's values of Section 4 in brackets:
/// nominal / robustness); the point-mass loop's are [`ServoGains`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BacksteppingGains<R = f64> {
    /// `k_e`, kg/s: position error gain of the virtual velocity `nu^d = -k_e M^-1 e_q`; larger
    /// pulls the position in faster (30 / 100; typically 1-300).
    pub k_e: R,
    /// `k_z`, kg^2/s: damping of the velocity error `z2` (30 / 100; typically 1-300).
    pub k_z: R,
    /// `k_s`, kg m^2/s: damping of the pitch-rate error `z3` in eq. (14) (30 / 100; typically
    /// 1-300).
    pub k_s: R,
    /// `delta = [delta1, delta2]`, m/s: the set error vector of `z2 = z1 - delta`; `delta1` must
    /// be non-zero (`B` invertible) and negative for the loop to work ([-0.01, 0]).
    pub delta: [R; 2],
    /// Least magnitude of `A` used in eq. (14), N: a smaller `|A|` is replaced by `a_min` with
    /// its sign (`A` is about `m g` in normal operation). mmauv's default is `0.1 m g`.
    pub a_min: R,
}

crate::soa!(BacksteppingGains {
    k_e,
    k_z,
    k_s,
    delta,
    a_min
});

impl BacksteppingGains {
    /// The gains of the paper's nominal experiment (Figs. 2-4), with `a_min = 0.1 m g` for a
    /// 1 kg mass.
    pub fn paper_nominal() -> Self {
        BacksteppingGains {
            k_e: 30.0,
            k_z: 30.0,
            k_s: 30.0,
            delta: [-0.01, 0.0],
            a_min: 0.981,
        }
    }
}

/// How `alpha_dot` in eq. (14) is obtained.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AlphaDotMode {
    /// The exact time derivative along the controller's model (`docs/model.md` §6).
    #[default]
    Analytic,
    /// The backward difference of `alpha` between samples (zero at the first sample), as a
    /// Simulink derivative block would give it; adds a delay of about half a sample.
    FiniteDifference,
}

/// Why a set of gains cannot make a controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GainError {
    /// `delta1 = 0` makes `B` singular (`docs/model.md` §6).
    SingularB,
    /// A gain is not a finite number.
    NotFinite(&'static str),
}

impl core::fmt::Display for GainError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            GainError::SingularB => {
                write!(
                    f,
                    "delta[0] = 0 makes B singular; the paper uses delta = [-0.01, 0]"
                )
            }
            GainError::NotFinite(name) => write!(f, "gain {name} is not a finite number"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for GainError {}

/// The internal signals of the tracking controller at one sample (Sections 2 and 3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackingSignals<R: Real = f64> {
    /// Body-frame tracking error `e_q = R^T (q - q_d)`, m.
    pub e_q: [R; 2],
    /// `z2 = nu + k_e M^-1 e_q - delta`, m/s.
    pub z2: [R; 2],
    /// `z3 = r - alpha`, rad/s.
    pub z3: R,
    /// Virtual pitch rate `alpha = [0, 1] sigma`, rad/s.
    pub alpha: R,
    /// Its time derivative as used in eq. (14), rad/s^2.
    pub alpha_dot: R,
    /// Lyapunov function `V3`.
    pub v3: R,
    /// `A = m (g cos(theta) + v_dot + u r)` as used in eq. (14), after the guard, N.
    pub a: R,
    /// True when the guard on `A` acted at this sample.
    pub a_guarded: R::Mask,
    /// Thrust demand `F = [1, 0] sigma` of eq. (11), before saturation, N.
    pub f_raw: R,
    /// Point-mass offset demand of eq. (14), before saturation, m.
    pub s_raw: R,
    /// Commanded offset `s_c`, saturated to the slot, m.
    pub s_c: R,
    /// Desired servo force `w1^d` of eq. (20), N.
    pub w1d: R,
    /// Servo command `w1c` of the point-mass law (Section 3), N.
    pub w1c: R,
    /// `(sin(theta), cos(theta))` of the measured pitch.
    pub trig: (R, R),
}

impl Default for TrackingSignals {
    fn default() -> Self {
        TrackingSignals {
            e_q: [0.0; 2],
            z2: [0.0; 2],
            z3: 0.0,
            alpha: 0.0,
            alpha_dot: 0.0,
            v3: 0.0,
            a: 0.0,
            a_guarded: false,
            f_raw: 0.0,
            s_raw: 0.0,
            s_c: 0.0,
            w1d: 0.0,
            w1c: 0.0,
            trig: (0.0, 1.0),
        }
    }
}

/// The signals [`Backstepping`] publishes, in the order of its `timeseries.csv` columns.
pub(super) const SIGNALS: [Signal; 10] = [
    Signal {
        name: "V3",
        unit: "-",
        description: "Lyapunov function V3 = e_q^T e_q / 2 + z2^T M^2 z2 / 2 + m33 z3^2 / 2 (Section 2; mixed units)",
    },
    Signal {
        name: "F_cmd",
        unit: "N",
        description: "thrust demand F = [1, 0] sigma of eq. (11), before the thruster's limits",
    },
    Signal {
        name: "s_raw",
        unit: "m",
        description: "point-mass offset demand of eq. (14), before the slot's limits",
    },
    Signal {
        name: "z2_1",
        unit: "m/s",
        description: "surge component of z2 = nu + k_e M^-1 e_q - delta",
    },
    Signal {
        name: "z2_2",
        unit: "m/s",
        description: "heave component of z2 = nu + k_e M^-1 e_q - delta",
    },
    Signal {
        name: "z3",
        unit: "rad/s",
        description: "pitch-rate error z3 = r - alpha",
    },
    Signal {
        name: "alpha",
        unit: "rad/s",
        description: "virtual pitch rate alpha = [0, 1] sigma",
    },
    Signal {
        name: "alpha_dot",
        unit: "rad/s^2",
        description: "time derivative of alpha as used in eq. (14)",
    },
    Signal {
        name: "A",
        unit: "N",
        description: "A = m (g cos(theta) + v_dot + u r) of eq. (14), after the guard",
    },
    Signal {
        name: "w1d",
        unit: "N",
        description: "desired servo force w1^d of eq. (20)",
    },
];

/// The counters [`Backstepping`] keeps.
pub(super) const COUNTERS: [Signal; 1] = [Signal {
    name: "a_guard_samples",
    unit: "samples",
    description: "samples at which the guard on |A| >= a_min of eq. (14) acted",
}];

/// The tracking controller of Section 2 on the point-mass servo of Section 3: the law
/// ([`BacksteppingLaw`]) with the signals of its last command and its counters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Backstepping {
    pub(crate) law: BacksteppingLaw,
    /// The signals of the last command.
    last: TrackingSignals,
    /// Samples at which the guard on `A` acted.
    guarded: u64,
}

/// The law of [`Backstepping`] in any [`Real`] (one run, or one per SIMD lane): its copy of the
/// model, its gains, and what it keeps from sample to sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BacksteppingLaw<R = f64> {
    pub(crate) model: Model<R>,
    pub(crate) gains: BacksteppingGains<R>,
    pub(crate) servo: PointMassServo<R>,
    /// `-1 / (m11 delta1)`: the (2, 2) entry of `B^-1`.
    pub(crate) b_inv_22: R,
    /// `m11 m22`, for `z2^T M S(1) M delta`.
    pub(crate) m11_m22: R,
    /// `(t, alpha)` of the previous sample, for [`AlphaDotMode::FiniteDifference`]; `t` is NaN
    /// before the first.
    pub(crate) previous: [R; 2],
    pub(crate) mode: AlphaDotMode,
}

crate::soa!(BacksteppingLaw { model, gains, servo, b_inv_22, m11_m22, previous; mode });

/// Tracking errors and their frame quantities at one sample.
#[derive(Clone, Copy, Debug)]
struct Errors<R> {
    sn: R,
    cs: R,
    /// `e_q = R^T (q - q_d)`.
    e_q: [R; 2],
    /// `gamma = R^T q_d_dot` (eq. (16)).
    gamma: [R; 2],
    /// `z2 = nu + k_e M^-1 e_q - delta`.
    z2: [R; 2],
}

impl Backstepping {
    /// The signals it publishes ([`Controller::signals`]).
    pub const SIGNALS: &'static [Signal] = &SIGNALS;
    /// The counters it keeps ([`Controller::counters`]).
    pub const COUNTERS: &'static [Signal] = &COUNTERS;

    /// A controller using `model` (its own copy of the parameters, see
    /// `ModelParams::perturbed`), the tracking `gains` and the point-mass loop's `servo` gains.
    pub fn new(
        model: Model,
        gains: BacksteppingGains,
        servo: ServoGains,
        mode: AlphaDotMode,
    ) -> Result<Self, GainError> {
        let named = [
            ("k_e", gains.k_e),
            ("k_z", gains.k_z),
            ("k_s", gains.k_s),
            ("k_d", servo.k_d),
            ("k_p", servo.k_p),
            ("k_w", servo.k_w),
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
            law: BacksteppingLaw {
                model,
                gains,
                servo: PointMassServo::new(model, servo, ServoLaw::Paper),
                b_inv_22: -1.0 / (p.m11 * gains.delta[0]),
                m11_m22: p.m11 * p.m22,
                previous: [f64::NAN, 0.0],
                mode,
            },
            last: TrackingSignals::default(),
            guarded: 0,
        })
    }

    /// The controller with its point-mass servo designed on `law`. With [`ServoLaw::Full`] the
    /// tracking law's `h` of eq. (9) also takes the force the hull feels in surge from the
    /// first-principles slot: `w1 + m g sin(theta)`, the servo force plus the weight of the
    /// mass that the servo passes on to the hull (`docs/model.md` §11; the hull-acceleration
    /// part of that force, a few millimetres of tracking error, is left out).
    pub fn with_servo_law(mut self, law: ServoLaw) -> Self {
        self.law.servo = PointMassServo::new(self.law.model, *self.law.servo.gains(), law);
        self
    }

    /// The tracking gains.
    pub fn gains(&self) -> &BacksteppingGains {
        &self.law.gains
    }

    /// The point-mass servo.
    pub fn servo(&self) -> &PointMassServo {
        &self.law.servo
    }

    /// The internal signals of the last command.
    pub fn tracking(&self) -> &TrackingSignals {
        &self.last
    }

    /// The controller's model.
    pub fn model(&self) -> &Model {
        &self.law.model
    }

    /// How it obtains `alpha_dot`.
    pub fn mode(&self) -> AlphaDotMode {
        self.law.mode
    }

    /// The law, with what it keeps from sample to sample (for the SIMD lanes).
    pub fn law(&self) -> &BacksteppingLaw {
        &self.law
    }

    /// The controller with its law's memory replaced by `law`'s (after the lanes computed it).
    pub fn set_law(&mut self, law: BacksteppingLaw) {
        self.law = law;
    }

    /// Counts one sample's guard on `A` (the lanes compute the law, the run keeps the count).
    pub fn count(&mut self, a_guarded: bool) {
        self.guarded += u64::from(a_guarded);
    }

    /// `sigma = [F, alpha]` of `docs/model.md` §6 at `state` with the interaction forces
    /// `w = [w1, w2]` (exposed for tests of its derivative).
    pub fn sigma(&self, state: &State, reference: &RefSample, w: [f64; 2]) -> [f64; 2] {
        let law = &self.law;
        law.sigma_from(
            state,
            &law.errors(state, crate::math::sin_cos(state.theta), reference),
            w,
        )
    }

    /// The command and all internal signals at one sample.
    pub fn compute(&mut self, t: f64, st: &State, rf: &RefSample) -> Command {
        self.compute_at(t, st, rf, &PitchTrig::of(st.theta))
    }

    /// [`Backstepping::compute`] with `sin` and `cos` of the pitch angle from `trig`
    /// ([`Controller::command_at`]).
    pub fn compute_at(&mut self, t: f64, st: &State, rf: &RefSample, trig: &PitchTrig) -> Command {
        let signals = self.law.signals(t, st, rf, trig.at(st.theta));
        self.count(signals.a_guarded);
        self.last = signals;
        Command {
            thrust: signals.f_raw,
            w1c: signals.w1c,
            offset: Some(Offset {
                demand: signals.s_raw,
                s_c: signals.s_c,
            }),
        }
    }
}

impl<R: Real> BacksteppingLaw<R> {
    fn errors(&self, st: &State<R>, (sn, cs): (R, R), rf: &RefSample<R>) -> Errors<R> {
        let e_q = st.body_error_with((sn, cs), rf.q);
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

    fn sigma_from(&self, st: &State<R>, err: &Errors<R>, w: [R; 2]) -> [R; 2] {
        let p = self.model.vehicle();
        let g = &self.gains;
        let (inv_m11, inv_m22) = (self.model.inv_m11, self.model.inv_m22);
        // h of eq. (9), with D(nu) of `docs/model.md` §3.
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

    /// `alpha_dot`: the time derivative of `alpha = [0, 1] sigma` by the chain rule through
    /// `e_q` (eq. (6)), `theta`, `v` and the reference, with `w` held constant and `v_dot` the
    /// model's heave acceleration (`docs/model.md` §6). `alpha` depends on `v` and not on `u`, so
    /// neither `F` nor `u_dot` enters.
    fn alpha_dot_from(&self, st: &State<R>, err: &Errors<R>, rf: &RefSample<R>, v_dot: R) -> R {
        let p = self.model.vehicle();
        let g = &self.gains;
        let inv_m22 = self.model.inv_m22;
        // Eq. (6): e_q_dot = -S(1) e_q r + nu - R^T q_d_dot.
        let e2_dot = -err.e_q[0] * st.r + st.v - err.gamma[1];
        // gamma_dot = -S(1) gamma r + R^T q_d_ddot.
        let gamma2_dot = -err.gamma[0] * st.r + (-err.sn * rf.q_ddot[0] + err.cs * rf.q_ddot[1]);
        // d/dt (Y_v + Y_vv |v|) v = (Y_v + 2 Y_vv |v|) v_dot.
        let h2_dot = -(p.y_v + p.y_vv * 2.0 * st.v.abs()) * v_dot + g.k_e * (v_dot - gamma2_dot);
        let z2_2_dot = v_dot + g.k_e * e2_dot * inv_m22;
        let c2_dot = -h2_dot - (e2_dot + g.k_z * z2_2_dot) * inv_m22;
        self.b_inv_22 * c2_dot
    }

    /// The law at one sample at time `t`, from the measured state `st`, with `(sin(theta),
    /// cos(theta))` of it in `(sn, cs)`, and the reference `rf`: the command and every internal
    /// signal (Sections 2 and 3). Keeps `(t, alpha)` for the next sample's finite difference.
    #[inline(always)]
    pub fn signals(
        &mut self,
        t: R,
        st: &State<R>,
        rf: &RefSample<R>,
        (sn, cs): (R, R),
    ) -> TrackingSignals<R> {
        let p = *self.model.vehicle();
        let g = self.gains;
        let m = self.model.mass();
        let zero = t.c(0.0);
        let err = self.errors(st, (sn, cs), rf);
        // Remark 3 (`docs/model.md` §6): the controller's model, without tau_d.
        let (v_dot, r_dot) = self
            .model
            .heave_pitch_accel(st, (err.sn, err.cs), st.v, zero, zero);
        // Eq. (4) and Section 2: w2, and A of w3 = -s A + s w2.
        let w2 = -m * (st.s_dot * 2.0 * st.r + st.s * r_dot);
        let a_model = m * (p.g * err.cs + v_dot + st.u * st.r);
        let a_guarded = a_model.abs().lt(g.a_min);
        let a = R::select(
            a_guarded,
            R::select(a_model.lt(zero), -g.a_min, g.a_min),
            a_model,
        );
        let w_surge = match self.servo.law() {
            ServoLaw::Paper => st.w1,
            ServoLaw::Full => st.w1 + self.model.mg * err.sn,
        };
        let [f_raw, alpha] = self.sigma_from(st, &err, [w_surge, w2]);
        let z3 = st.r - alpha;
        let alpha_dot = match self.mode {
            AlphaDotMode::Analytic => self.alpha_dot_from(st, &err, rf, v_dot),
            AlphaDotMode::FiniteDifference => {
                // No previous sample: its time is NaN, and `t > NaN` is false.
                let [t0, alpha0] = self.previous;
                R::select(t.gt(t0), (alpha - alpha0) / (t - t0), zero)
            }
        };
        self.previous = [t, alpha];
        // Eq. (14), with h1 = (m11 - m22) u v - N_r r - N_rr |r| r + w3' and w3' = s w2, and
        // z2^T M S(1) M delta = m11 m22 (delta1 z2_2 - delta2 z2_1).
        let h1 = self.model.munk * st.u * st.v - (p.n_r + p.n_rr * st.r.abs()) * st.r + st.s * w2;
        let cross = self.m11_m22 * (g.delta[0] * err.z2[1] - g.delta[1] * err.z2[0]);
        let s_raw = (h1 - p.m33 * alpha_dot - cross + g.k_s * z3) / a;
        let half = self.model.half_slot;
        let s_c = saturate(s_raw, -half, half);
        let servo = self.servo.command_with(
            st,
            s_c,
            &ServoContext {
                trig: (err.sn, err.cs),
                r_dot,
                thrust: f_raw,
            },
        );
        let v3 = (err.e_q[0] * err.e_q[0] + err.e_q[1] * err.e_q[1]) * 0.5
            + (sq(p.m11 * err.z2[0]) + sq(p.m22 * err.z2[1])) * 0.5
            + p.m33 * 0.5 * z3 * z3;
        TrackingSignals {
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
            w1d: servo.w1d,
            w1c: servo.w1c,
            trig: (err.sn, err.cs),
        }
    }
}

impl Controller for Backstepping {
    #[inline]
    fn command(&mut self, t: f64, state: &State, reference: &RefSample) -> Command {
        self.compute(t, state, reference)
    }

    #[inline]
    fn command_at(
        &mut self,
        t: f64,
        state: &State,
        reference: &RefSample,
        trig: &PitchTrig,
    ) -> Command {
        self.compute_at(t, state, reference, trig)
    }

    fn signals(&self) -> &'static [Signal] {
        &SIGNALS
    }

    fn read_signals(&self, out: &mut [f64]) {
        let l = &self.last;
        let values = [
            l.v3,
            l.f_raw,
            l.s_raw,
            l.z2[0],
            l.z2[1],
            l.z3,
            l.alpha,
            l.alpha_dot,
            l.a,
            l.w1d,
        ];
        out.copy_from_slice(&values);
    }

    fn counters(&self) -> &'static [Signal] {
        &COUNTERS
    }

    fn read_counters(&self, out: &mut [u64]) {
        out.copy_from_slice(&[self.guarded]);
    }
}

#[inline(always)]
fn sq<R: Real>(x: R) -> R {
    x * x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::sin_cos;
    use crate::reference::{Line, Reference, Sine};
    use crate::{ModelError, ModelParams};
    use proptest::prelude::*;

    /// A reference with non-zero velocity and acceleration in both axes' frame components.
    fn wavy() -> Sine {
        Sine {
            line: Line {
                x0: 0.1,
                y0: -0.2,
                vx: 0.012,
                vy: -0.004,
            },
            amplitude: 0.8,
            omega: 0.03,
            phase: 0.4,
        }
    }

    fn controller(error: &ModelError, gains: BacksteppingGains) -> Backstepping {
        let model = Model::new(ModelParams::default().perturbed(error));
        Backstepping::new(
            model,
            gains,
            ServoGains::paper_nominal(),
            AlphaDotMode::Analytic,
        )
        .unwrap()
    }

    fn gains(k: f64, delta2: f64) -> BacksteppingGains {
        BacksteppingGains {
            k_e: k,
            k_z: 0.7 * k,
            k_s: 1.3 * k,
            delta: [-0.01, delta2],
            ..BacksteppingGains::paper_nominal()
        }
    }

    prop_compose! {
        fn state_near(rf: RefSample)(
            ex in -1.0..1.0f64, ey in -1.0..1.0f64, theta in -0.9..0.9f64,
            u in -0.4..0.4f64, v in -0.3..0.3f64, r in -0.2..0.2f64,
            s in -0.1..0.1f64, s_dot in -0.05..0.05f64, w1 in -3.0..3.0f64,
        ) -> State {
            State { x: rf.q[0] + ex, y: rf.q[1] + ey, theta, u, v, r, s, s_dot, w1 }
        }
    }

    prop_compose! {
        fn model_error()(e in proptest::array::uniform9(-0.1..0.1f64)) -> ModelError {
            ModelError {
                m11: e[0], m22: e[1], m33: e[2], x_u: e[3], x_uu: e[4],
                y_v: e[5], y_vv: e[6], n_r: e[7], n_rr: e[8], ..ModelError::default()
            }
        }
    }

    fn scenario() -> impl Strategy<Value = (f64, State, ModelError, f64, f64)> {
        (0.0..800.0f64, 10.0..150.0f64, -0.01..0.01f64, model_error()).prop_flat_map(
            |(t, k, delta2, e)| {
                (
                    Just(t),
                    state_near(wavy().sample(t)),
                    Just(e),
                    Just(k),
                    Just(delta2),
                )
            },
        )
    }

    /// The controller's design model of eq. (5) with `w = [w1, w2]` frozen and `r_dot` given:
    /// the vector field along which `alpha_dot` and eq. (15) are exact.
    fn design_flow(c: &Backstepping, st: &State, w: [f64; 2], thrust: f64, r_dot: f64) -> State {
        let p = c.model().vehicle();
        let (sn, cs) = sin_cos(st.theta);
        State {
            x: cs * st.u - sn * st.v,
            y: sn * st.u + cs * st.v,
            theta: st.r,
            u: (p.m22 * st.v * st.r - (p.x_u + p.x_uu * st.u.abs()) * st.u + thrust + w[0]) / p.m11,
            v: (-p.m11 * st.u * st.r - (p.y_v + p.y_vv * st.v.abs()) * st.v + w[1]) / p.m22,
            r: r_dot,
            ..State::default()
        }
    }

    fn shifted(st: &State, d: &State, eps: f64) -> State {
        let (a, b) = (st.to_array(), d.to_array());
        State::from_array(core::array::from_fn(|i| a[i] + eps * b[i]))
    }

    /// `w2` of the controller's model at `st`.
    fn model_w2(c: &Backstepping, st: &State) -> f64 {
        let (_, r_dot) = c
            .model()
            .heave_pitch_accel(st, sin_cos(st.theta), st.v, 0.0, 0.0);
        -c.model().mass() * (2.0 * st.s_dot * st.r + st.s * r_dot)
    }

    proptest! {
        /// `docs/model.md` §6: the analytic alpha_dot is the time derivative of alpha = [0, 1] sigma
        /// along the flow (w held), checked by a central difference with a moving reference.
        #[test]
        fn alpha_dot_matches_a_central_difference_along_the_flow((t, st, e, k, delta2) in scenario()) {
            let reference = wavy();
            let mut c = controller(&e, gains(k, delta2));
            let w = [st.w1, model_w2(&c, &st)];
            let signals = { c.compute(t, &st, &reference.sample(t)); *c.tracking() };
            let flow = design_flow(&c, &st, w, signals.f_raw, 0.0);
            let eps = 1e-5;
            let alpha = |sign: f64| {
                c.sigma(&shifted(&st, &flow, sign * eps), &reference.sample(t + sign * eps), w)[1]
            };
            let fd = (alpha(1.0) - alpha(-1.0)) / (2.0 * eps);
            prop_assert!((fd - signals.alpha_dot).abs() <= 1e-6 * (1.0 + signals.alpha_dot.abs()),
                "fd {fd} analytic {}", signals.alpha_dot);
            prop_assert_eq!(c.sigma(&st, &reference.sample(t), w)[1], signals.alpha);
        }

        /// Eqs. (12)-(15): with F = [1, 0] sigma and s of eq. (14), both unsaturated, the
        /// Lyapunov function V3 decreases along the design model exactly as eq. (15) says:
        /// V3_dot = -k_e e^T M^-1 e - k_z z2^T z2 - k_s z3^2 + e^T delta - e^T gamma.
        #[test]
        fn v3_obeys_eq_15_along_the_design_model((t, st, e, k, delta2) in scenario()) {
            let reference = wavy();
            let g = gains(k, delta2);
            let mut c = controller(&e, g);
            let p = *c.model().vehicle();
            let w = [st.w1, model_w2(&c, &st)];
            let rf = reference.sample(t);
            let sig = { c.compute(t, &st, &rf); *c.tracking() };
            // m33 r_dot = h1 - s A with s = s_raw (eq. (14)) and A, w3' = s w2 frozen.
            let h1 = (p.m11 - p.m22) * st.u * st.v - (p.n_r + p.n_rr * st.r.abs()) * st.r + st.s * w[1];
            let r_dot = (h1 - sig.s_raw * sig.a) / p.m33;
            let flow = design_flow(&c, &st, w, sig.f_raw, r_dot);
            let v3 = |x: &State, t: f64| {
                let rf = reference.sample(t);
                let (sn, cs) = sin_cos(x.theta);
                let (ex, ey) = (x.x - rf.q[0], x.y - rf.q[1]);
                let e_q = [cs * ex + sn * ey, -sn * ex + cs * ey];
                let z2 = [x.u + g.k_e * e_q[0] / p.m11 - g.delta[0], x.v + g.k_e * e_q[1] / p.m22 - g.delta[1]];
                let z3 = x.r - c.sigma(x, &rf, w)[1];
                0.5 * (e_q[0] * e_q[0] + e_q[1] * e_q[1])
                    + 0.5 * ((p.m11 * z2[0]).powi(2) + (p.m22 * z2[1]).powi(2))
                    + 0.5 * p.m33 * z3 * z3
            };
            let eps = 1e-5;
            let fd = (v3(&shifted(&st, &flow, eps), t + eps) - v3(&shifted(&st, &flow, -eps), t - eps)) / (2.0 * eps);
            let [e1, e2] = sig.e_q;
            let (sn, cs) = sin_cos(st.theta);
            let gamma = [cs * rf.q_dot[0] + sn * rf.q_dot[1], -sn * rf.q_dot[0] + cs * rf.q_dot[1]];
            let expected = -g.k_e * (e1 * e1 / p.m11 + e2 * e2 / p.m22)
                - g.k_z * (sig.z2[0] * sig.z2[0] + sig.z2[1] * sig.z2[1])
                - g.k_s * sig.z3 * sig.z3
                + e1 * (g.delta[0] - gamma[0])
                + e2 * (g.delta[1] - gamma[1]);
            prop_assert!((fd - expected).abs() <= 1e-5 * (1.0 + expected.abs()), "fd {fd} eq. (15) {expected}");
            prop_assert!((sig.v3 - v3(&st, t)).abs() <= 1e-9 * (1.0 + sig.v3));
        }
    }

    #[test]
    fn delta1_zero_is_rejected_because_b_is_singular() {
        let g = BacksteppingGains {
            delta: [0.0, 0.0],
            ..BacksteppingGains::paper_nominal()
        };
        let model = Model::new(ModelParams::default());
        assert_eq!(
            Backstepping::new(
                model,
                g,
                ServoGains::paper_nominal(),
                AlphaDotMode::Analytic
            ),
            Err(GainError::SingularB)
        );
        let g = BacksteppingGains {
            k_s: f64::NAN,
            ..BacksteppingGains::paper_nominal()
        };
        assert_eq!(
            Backstepping::new(
                model,
                g,
                ServoGains::paper_nominal(),
                AlphaDotMode::Analytic
            ),
            Err(GainError::NotFinite("k_s"))
        );
    }

    /// `docs/model.md` §6: pointing straight down, g cos(theta) vanishes and A = m(v_dot + u r) is
    /// near zero; the guard replaces it by a_min with A's sign and says so.
    #[test]
    fn the_guard_keeps_a_away_from_zero_with_its_sign() {
        let mut c = controller(&ModelError::default(), BacksteppingGains::paper_nominal());
        let rf = RefSample::default();
        let st = State {
            theta: -core::f64::consts::FRAC_PI_2,
            u: 0.01,
            r: 0.01,
            ..State::default()
        };
        let sig = {
            c.compute(0.0, &st, &rf);
            *c.tracking()
        };
        assert!(sig.a_guarded);
        assert_eq!(sig.a.abs(), 0.981);
        let st = State {
            theta: -core::f64::consts::FRAC_PI_2,
            u: 0.01,
            r: -0.01,
            ..State::default()
        };
        let sig = {
            c.compute(0.0, &st, &rf);
            *c.tracking()
        };
        assert!(sig.a_guarded && sig.a == -0.981, "A = {}", sig.a);
        let sig = {
            c.compute(0.0, &State::default(), &rf);
            *c.tracking()
        };
        assert!(!sig.a_guarded);
        assert!((sig.a - 9.81).abs() < 1e-12);
    }

    /// Remark 1: the commanded offset is saturated to the slot; the raw demand is kept for logs.
    #[test]
    fn a_large_error_saturates_s_c_to_the_slot() {
        let mut c = controller(&ModelError::default(), BacksteppingGains::paper_nominal());
        let st = State {
            y: 5.0,
            ..State::default()
        };
        let sig = {
            c.compute(0.0, &st, &RefSample::default());
            *c.tracking()
        };
        assert!(sig.s_raw.abs() > 0.1, "s_raw {}", sig.s_raw);
        assert_eq!(sig.s_c.abs(), 0.1);
        assert_eq!(sig.s_c.signum(), sig.s_raw.signum());
    }

    /// The paper's initial condition: at rest at the origin with the reference at (0.1, -0.2),
    /// so the target is ahead (thrust demand positive) and below (the demanded pitch rate alpha
    /// is nose-down, negative, and the pitch-rate error z3 = r - alpha positive).
    #[test]
    fn the_first_command_of_the_paper_run_points_the_right_way() {
        let mut c = controller(&ModelError::default(), BacksteppingGains::paper_nominal());
        let rf = crate::reference::PaperDive::default().sample(0.0);
        let cmd = c.command(0.0, &State::default(), &rf);
        let sig = *c.tracking();
        assert_eq!(sig.e_q, [-0.1, 0.2]);
        assert!(cmd.thrust > 0.0, "F = {}", cmd.thrust);
        assert!(sig.alpha < 0.0, "alpha = {}", sig.alpha);
        assert!(sig.z3 > 0.0);
    }

    /// The published signals are the internal ones, in the order of their names, and the
    /// counter counts the samples at which the guard on A acted.
    #[test]
    fn signals_and_counters_are_published_by_name() {
        let mut c = controller(&ModelError::default(), BacksteppingGains::paper_nominal());
        let rf = crate::reference::PaperDive::default().sample(0.0);
        let cmd = c.command(0.0, &State::default(), &rf);
        let sig = *c.tracking();
        let mut values = [0.0; 10];
        c.read_signals(&mut values);
        let names: [&str; 10] = core::array::from_fn(|i| c.signals()[i].name);
        let expected = [
            ("V3", sig.v3),
            ("F_cmd", sig.f_raw),
            ("s_raw", sig.s_raw),
            ("z2_1", sig.z2[0]),
            ("z2_2", sig.z2[1]),
            ("z3", sig.z3),
            ("alpha", sig.alpha),
            ("alpha_dot", sig.alpha_dot),
            ("A", sig.a),
            ("w1d", sig.w1d),
        ];
        assert_eq!(names, expected.map(|e| e.0));
        assert_eq!(values, expected.map(|e| e.1));
        assert_eq!(cmd.thrust, sig.f_raw);
        assert_eq!(
            cmd.offset.map(|o| (o.demand, o.s_c)),
            Some((sig.s_raw, sig.s_c))
        );
        let down = State {
            theta: -core::f64::consts::FRAC_PI_2,
            u: 0.01,
            r: 0.01,
            ..State::default()
        };
        c.command(0.1, &down, &rf);
        c.command(0.2, &down, &rf);
        let mut count = [0];
        c.read_counters(&mut count);
        assert_eq!(c.counters()[0].name, "a_guard_samples");
        assert_eq!(count, [2]);
    }

    #[test]
    fn finite_difference_alpha_dot_is_the_backward_quotient() {
        let model = Model::new(ModelParams::default());
        let mut c = Backstepping::new(
            model,
            BacksteppingGains::paper_nominal(),
            ServoGains::paper_nominal(),
            AlphaDotMode::FiniteDifference,
        )
        .unwrap();
        let r = crate::reference::PaperDive::default();
        let st = State::default();
        let a0 = {
            c.compute(0.0, &st, &r.sample(0.0));
            *c.tracking()
        };
        assert_eq!(a0.alpha_dot, 0.0);
        let st1 = State { y: -0.01, ..st };
        let a1 = {
            c.compute(0.1, &st1, &r.sample(0.1));
            *c.tracking()
        };
        assert!((a1.alpha_dot - (a1.alpha - a0.alpha) / 0.1).abs() < 1e-12);
    }
}
