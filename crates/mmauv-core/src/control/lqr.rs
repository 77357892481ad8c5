//! A linear-quadratic regulator on the paper's model linearised about straight-line tracking,
//! gain-scheduled on the path angle and speed, on the shared point-mass servo
//! (`docs/model.md` §13.3).
//!
//! **State** (the error in the reference's path frame, [`PathErrors`]), inputs and model: with
//! the path angle `chi` and speed `V`, the trim is `theta = chi`, `u = V`, `v = r = s = 0` and
//! the thrust `F0 = X_u V + X_uu V |V|` (the controller's model of eq. (2)). The state is
//!
//! ```text
//! x = [e_at, e_ct, e_th, e_u, v, e_r, s, s_dot]
//!     e_at, e_ct: along- and cross-track errors (m); e_th = theta - chi (rad);
//!     e_u = u - V (m/s); v (m/s); e_r = r - chi_dot (rad/s); s (m), s_dot (m/s)
//! ```
//!
//! and the inputs `[F - F0, s_c]` (N, m). Linearising eqs. (1), (2), (4) and (19) about the trim,
//! with the point-mass servo closing `s'' = -k_d s' - k_p (s - s_c)` (eq. (20)) and so
//! `w1 = -m s''` (eq. (4)):
//!
//! ```text
//! e_at' = e_u                     e_ct' = V e_th + v                 e_th' = e_r
//! m11 e_u' = -(X_u + 2 X_uu V) e_u + (F - F0) - m s''
//! m22 v'   = -Y_v v - m11 V e_r
//! m33 e_r' = (m11 - m22) V v - N_r e_r - m g cos(chi) s
//! s' = s_dot,                     s_dot' = -k_d s_dot - k_p (s - s_c)
//! ```
//!
//! The model is discretised with the zero-order hold over the control period
//! (`A_d = exp(A P)`, `B_d = integral of exp(A tau) B`, from the exponential of the augmented
//! matrix `[[A, B], [0, 0]] P`), and the gain is `K` of the discrete-time Riccati equation
//! ([`super::riccati::dare`]) with the diagonal weights `Q`, `R` ([`LqrWeights`]). The command
//! is `[F - F0, s_c] = -K x`, `s_c` saturated to the slot.
//!
//! **Scheduling.** The linear model depends on the path through `cos(chi)` (the mass's lever)
//! and `V`. The paper's dive changes its slope from 0 to -63 degrees and back, and its speed
//! from 0.010 to 0.022 m/s; a gain designed for level flight would ask the mass for less than
//! half the moment it needs on the steep part. The gain is therefore recomputed at the first
//! sample and whenever the path angle has moved by more than `reschedule` (rad) or the speed by
//! more than the same fraction since the last design ([`Schedule::Recompute`]), or designed once
//! at the first sample ([`Schedule::Fixed`]).

use crate::control::path::{PathErrors, wrap};
use crate::control::riccati::{self, DareError, DareIn, Mat, MatOf};
use crate::control::{
    Command, Controller, GainError, Offset, PointMassServo, ServoGains, ServoLaw, Signal, saturate,
};
use crate::real::{Mask, Real};
use crate::{Model, PitchTrig, RefSample, State};

/// States of the linear model.
pub const NX: usize = 8;
/// Inputs of the linear model.
pub const NU: usize = 2;

/// Diagonal weights of the quadratic cost `sum x^T Q x + u^T R u` over the samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LqrWeights<R = f64> {
    /// Diagonal of `Q` for `[e_at, e_ct, e_th, e_u, v, e_r, s, s_dot]`, in 1/m^2, 1/m^2,
    /// 1/rad^2, s^2/m^2, s^2/m^2, s^2/rad^2, 1/m^2, s^2/m^2 (Bryson's rule: one over the
    /// square of the largest acceptable value). Each `>= 0`.
    pub q: [R; NX],
    /// Diagonal of `R` for `[F - F0, s_c]`, in 1/N^2 and 1/m^2. Each `> 0`.
    pub r: [R; NU],
}

crate::soa!(LqrWeights { q, r });

impl LqrWeights {
    /// mmauv's default weights (README, *Controllers compared*): errors of 0.1 m along and
    /// 0.05 m across the path, 0.3 rad of pitch, 0.01 m/s of speed; 1 N of thrust and 0.1 m
    /// of offset.
    pub fn baseline() -> Self {
        LqrWeights {
            q: [100.0, 400.0, 10.0, 1e4, 0.0, 0.0, 0.0, 0.0],
            r: [1.0, 100.0],
        }
    }
}

/// When the gain is designed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Schedule {
    /// At the first sample and whenever the path angle moved by more than this (rad), or the
    /// path speed by more than this fraction, since the last design.
    Recompute(f64),
    /// Once, at the first sample.
    Fixed,
}

/// The discrete-time design at one operating point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LqrDesign {
    /// Path angle of the operating point, rad.
    pub chi: f64,
    /// Path speed, m/s.
    pub speed: f64,
    /// `A_d`.
    pub a: Mat<NX, NX>,
    /// `B_d`.
    pub b: Mat<NX, NU>,
    /// `Q`.
    pub q: Mat<NX, NX>,
    /// `R`.
    pub r: Mat<NU, NU>,
    /// The Riccati solution `P`.
    pub p: Mat<NX, NX>,
    /// The gain `K`.
    pub k: Mat<NU, NX>,
    /// Doubling steps the Riccati solution took.
    pub steps: usize,
}

/// The continuous-time linear model `(A, B)` at path angle `chi` and speed `speed`.
#[inline(always)]
pub fn linear_model<R: Real>(
    model: &Model<R>,
    servo: &ServoGains<R>,
    chi: R,
    speed: R,
) -> (MatOf<R, NX, NX>, MatOf<R, NX, NU>) {
    let p = model.vehicle();
    let m = model.mass();
    let zero = chi.c(0.0);
    let one = zero + 1.0;
    let mut a = [[zero; NX]; NX];
    let mut b = [[zero; NU]; NX];
    let (k_p, k_d) = (servo.k_p, servo.k_d);
    a[0][3] = one;
    a[1][2] = speed;
    a[1][4] = one;
    a[2][5] = one;
    // Surge, with w1 = -m s'' = m (k_d s_dot + k_p s - k_p s_c).
    let d_u = p.x_u + p.x_uu * 2.0 * speed.abs();
    a[3][3] = -d_u / p.m11;
    a[3][6] = m * k_p / p.m11;
    a[3][7] = m * k_d / p.m11;
    b[3][0] = one / p.m11;
    b[3][1] = -m * k_p / p.m11;
    // Heave and pitch at s = 0 (the 2x2 coupling through m s vanishes there).
    a[4][4] = -p.y_v / p.m22;
    a[4][5] = -p.m11 * speed / p.m22;
    a[5][4] = (p.m11 - p.m22) * speed / p.m33;
    a[5][5] = -p.n_r / p.m33;
    a[5][6] = -model.mg * chi.sin_cos().1 / p.m33;
    // The mass under the servo's PD.
    a[6][7] = one;
    a[7][6] = -k_p;
    a[7][7] = -k_d;
    b[7][1] = k_p;
    (a, b)
}

/// The zero-order-hold discretisation of `(a, b)` over `period`.
#[inline(always)]
pub fn discretise<R: Real>(
    a: &MatOf<R, NX, NX>,
    b: &MatOf<R, NX, NU>,
    period: R,
) -> (MatOf<R, NX, NX>, MatOf<R, NX, NU>) {
    const N: usize = NX + NU;
    let mut aug = [[period.c(0.0); N]; N];
    for i in 0..NX {
        for j in 0..NX {
            aug[i][j] = a[i][j] * period;
        }
        for j in 0..NU {
            aug[i][NX + j] = b[i][j] * period;
        }
    }
    let e = riccati::expm(&aug);
    let (mut ad, mut bd) = (*a, *b);
    for i in 0..NX {
        ad[i].copy_from_slice(&e[i][..NX]);
        bd[i].copy_from_slice(&e[i][NX..]);
    }
    (ad, bd)
}

/// The design's matrices and its Riccati solution, in each lane.
struct Designed<R: Real> {
    a: MatOf<R, NX, NX>,
    b: MatOf<R, NX, NU>,
    q: MatOf<R, NX, NX>,
    r: MatOf<R, NU, NU>,
    sol: DareIn<R, NX, NU>,
}

/// [`design`] in each lane.
#[inline(always)]
fn design_in<R: Real>(
    model: &Model<R>,
    servo: &ServoGains<R>,
    weights: &LqrWeights<R>,
    chi: R,
    speed: R,
    period: R,
) -> Designed<R> {
    let (ac, bc) = linear_model(model, servo, chi, speed);
    let (a, b) = discretise(&ac, &bc, period);
    let zero = chi.c(0.0);
    let mut q = [[zero; NX]; NX];
    for (i, row) in q.iter_mut().enumerate() {
        row[i] = weights.q[i];
    }
    let mut r = [[zero; NU]; NU];
    for (i, row) in r.iter_mut().enumerate() {
        row[i] = weights.r[i];
    }
    let sol = riccati::dare_in(&a, &b, &q, &r);
    Designed { a, b, q, r, sol }
}

/// The LQR design at path angle `chi` and speed `speed` for a control period `period`.
pub fn design(
    model: &Model,
    servo: &ServoGains,
    weights: &LqrWeights,
    chi: f64,
    speed: f64,
    period: f64,
) -> Result<LqrDesign, DareError> {
    design_in(model, servo, weights, chi, speed, period).result(chi, speed)
}

impl Designed<f64> {
    /// The design at `(chi, speed)`, or why the Riccati equation has no solution.
    fn result(self, chi: f64, speed: f64) -> Result<LqrDesign, DareError> {
        let Designed { a, b, q, r, sol } = self;
        let sol = sol.result()?;
        Ok(LqrDesign {
            chi,
            speed,
            a,
            b,
            q,
            r,
            p: sol.p,
            k: sol.k,
            steps: sol.steps,
        })
    }
}

const SIGNALS: [Signal; 8] = [
    Signal {
        name: "e_at",
        unit: "m",
        description: "along-track error, positive ahead of the reference",
    },
    Signal {
        name: "e_ct",
        unit: "m",
        description: "cross-track error, positive above the path",
    },
    Signal {
        name: "e_th",
        unit: "rad",
        description: "pitch error theta - chi_d against the path angle",
    },
    Signal {
        name: "chi_K",
        unit: "rad",
        description: "path angle of the gain in use (its last design)",
    },
    Signal {
        name: "J",
        unit: "-",
        description: "quadratic cost-to-go x^T P x of the gain in use (mixed units)",
    },
    Signal {
        name: "F_cmd",
        unit: "N",
        description: "thrust demand F0 - K_1 x, before the thruster's limits",
    },
    Signal {
        name: "s_raw",
        unit: "m",
        description: "point-mass offset demand -K_2 x, before the slot's limits",
    },
    Signal {
        name: "w1d",
        unit: "N",
        description: "desired servo force w1^d of eq. (20)",
    },
];

const COUNTERS: [Signal; 2] = [
    Signal {
        name: "lqr_designs",
        unit: "samples",
        description: "samples at which the LQR gain was (re)designed",
    },
    Signal {
        name: "lqr_failures",
        unit: "samples",
        description: "designs whose Riccati equation could not be solved (the previous gain was kept)",
    },
];

/// The internal signals of the last command of [`Lqr`] ([`LqrLaw::signals`], in any [`Real`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LqrSignals<R: Real = f64> {
    /// Along-track error `e_at`, m.
    pub e_at: R,
    /// Cross-track error `e_ct`, m.
    pub e_ct: R,
    /// Pitch error `e_th = theta - chi_d`, rad.
    pub e_th: R,
    /// Path angle of the gain in use (its last design), rad.
    pub chi_k: R,
    /// Cost-to-go `x^T P x` of the gain in use.
    pub cost: R,
    /// Thrust demand `F0 - K_1 x`, N, before the thruster's limits.
    pub thrust: R,
    /// Offset demand `-K_2 x`, m, before the slot's limits.
    pub s_raw: R,
    /// Commanded offset `s_c`, m.
    pub s_c: R,
    /// Desired servo force `w1^d` of eq. (20), N.
    pub w1d: R,
    /// Servo command `w1c` of the point-mass law (Section 3), N.
    pub w1c: R,
    /// True where the gain was (re)designed at this sample (counted in `lqr_designs`).
    pub designed: R::Mask,
    /// True where that design failed and the previous gain was kept (`lqr_failures`).
    pub failed: R::Mask,
}

impl LqrSignals {
    /// The signals before the first command: NaN.
    const NONE: LqrSignals = LqrSignals {
        e_at: f64::NAN,
        e_ct: f64::NAN,
        e_th: f64::NAN,
        chi_k: f64::NAN,
        cost: f64::NAN,
        thrust: f64::NAN,
        s_raw: f64::NAN,
        s_c: f64::NAN,
        w1d: f64::NAN,
        w1c: f64::NAN,
        designed: false,
        failed: false,
    };
}

/// The LQR on the point-mass servo: the law ([`LqrLaw`]) with the signals of its last command
/// and its counters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lqr {
    law: LqrLaw,
    designs: u64,
    failures: u64,
    last: LqrSignals,
}

/// The law of [`Lqr`] in any [`Real`] (one run, or one per SIMD lane): what the design needs
/// (the controller's model, the servo, the weights, the control period), the schedule's
/// tolerance, and the gain in use with the operating point it was designed at.
///
/// The gain is scheduled on each run's own path: every lane keeps its own gain and redesigns
/// it when its own path angle or speed has moved (a campaign varies the model, the weights or
/// the path, so lanes seldom share a design, though on a reference in time they redesign at
/// the same samples). The design ([`design`]: the linear model, its discretisation and the
/// Riccati equation) is written over [`Real`] too: at a sample where some lane needs one, all
/// lanes design in SIMD, each on its own values, and the lanes that needed one take it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LqrLaw<R = f64> {
    pub(crate) model: Model<R>,
    pub(crate) servo: PointMassServo<R>,
    pub(crate) weights: LqrWeights<R>,
    /// The control period the design discretises over, s.
    pub(crate) period: R,
    /// The path angle (rad) or the fraction of speed the path must move by since the last
    /// design for a new one ([`Schedule::Recompute`]); infinite for [`Schedule::Fixed`], which
    /// no move exceeds.
    pub(crate) tolerance: R,
    /// 1 once a gain is in use (from the first sample on), 0 before.
    pub(crate) in_use: R,
    /// Path angle (rad) and speed (m/s) of the gain in use.
    pub(crate) chi_k: R,
    pub(crate) speed_k: R,
    /// The gain in use `K`, zero when no design succeeded yet.
    pub(crate) k: [[R; NX]; NU],
    /// Its Riccati solution `P`, for the cost-to-go.
    pub(crate) p: [[R; NX]; NX],
}

crate::soa!(LqrLaw {
    model,
    servo,
    weights,
    period,
    tolerance,
    in_use,
    chi_k,
    speed_k,
    k,
    p
});

impl Lqr {
    /// The signals it publishes.
    pub const SIGNALS: &'static [Signal] = &SIGNALS;
    /// The counters it keeps.
    pub const COUNTERS: &'static [Signal] = &COUNTERS;

    /// An LQR designed on `model` (the controller's copy of the parameters) with the servo's
    /// gains, for the control `period` (s).
    pub fn new(
        model: Model,
        weights: LqrWeights,
        schedule: Schedule,
        servo: ServoGains,
        law: ServoLaw,
        period: f64,
    ) -> Result<Self, GainError> {
        let named = [
            ("q", weights.q.iter().fold(0.0, |a, v| a + v)),
            ("r", weights.r.iter().fold(0.0, |a, v| a + v)),
            ("k_d", servo.k_d),
            ("k_p", servo.k_p),
            ("k_w", servo.k_w),
            ("control_period", period),
        ];
        if let Some((name, _)) = named.iter().find(|(_, v)| !v.is_finite()) {
            return Err(GainError::NotFinite(name));
        }
        Ok(Lqr {
            law: LqrLaw {
                model,
                servo: PointMassServo::new(model, servo, law),
                weights,
                period,
                tolerance: match schedule {
                    Schedule::Recompute(tol) => tol,
                    Schedule::Fixed => f64::INFINITY,
                },
                in_use: 0.0,
                chi_k: 0.0,
                speed_k: 0.0,
                k: [[0.0; NX]; NU],
                p: [[0.0; NX]; NX],
            },
            designs: 0,
            failures: 0,
            last: LqrSignals::NONE,
        })
    }

    /// The design at a path angle and speed, with this controller's model, weights and period.
    pub fn design_at(&self, chi: f64, speed: f64) -> Result<LqrDesign, DareError> {
        self.law.design_at(chi, speed)
    }

    /// The law, with the gain in use (for the SIMD lanes).
    pub fn law(&self) -> &LqrLaw {
        &self.law
    }

    /// The controller with its law's gain replaced by `law`'s (after the lanes computed it).
    pub fn set_law(&mut self, law: LqrLaw) {
        self.law = law;
    }

    /// Counts one sample's design and its failure (the lanes compute the law, the run keeps
    /// the counts).
    pub fn count(&mut self, designed: bool, failed: bool) {
        self.designs += u64::from(designed);
        self.failures += u64::from(failed);
    }

    /// The internal signals of the last command.
    pub fn last(&self) -> &LqrSignals {
        &self.last
    }
}

impl LqrLaw {
    /// The design at a path angle and speed, with this law's model, weights and period.
    pub fn design_at(&self, chi: f64, speed: f64) -> Result<LqrDesign, DareError> {
        self.designed(chi, speed).result(chi, speed)
    }
}

/// `a[0] b[0] + a[1] b[1] + ...`, added in that order (as `Iterator::sum`, whose `-0.0` start
/// adds nothing).
#[inline(always)]
fn dot<R: Real, const N: usize>(a: &[R; N], b: &[R; N]) -> R {
    let mut acc = a[0] * b[0];
    for i in 1..N {
        acc += a[i] * b[i];
    }
    acc
}

impl<R: Real> LqrLaw<R> {
    /// The design at `(chi, speed)` with this law's model, servo, weights and period.
    #[inline(always)]
    fn designed(&self, chi: R, speed: R) -> Designed<R> {
        design_in(
            &self.model,
            &self.servo.gains,
            &self.weights,
            chi,
            speed,
            self.period,
        )
    }

    /// Where the gain must be (re)designed for the path `pe`: before the first design, and
    /// where the path angle has moved by more than the tolerance or the speed by more than
    /// that fraction of it (at least 1e-6 m/s of it) since the last design.
    #[inline(always)]
    pub fn needs_design(&self, pe: &PathErrors<R>) -> R::Mask {
        let tol = self.tolerance;
        let v0 = self.speed_k.abs();
        // f64::max(|v0|, 1e-6), which gives 1e-6 for a NaN |v0| as well.
        let v0 = R::select(v0.gt(v0.c(1e-6)), v0, v0.c(1e-6));
        self.in_use.eq(tol.c(0.0))
            | (pe.chi - self.chi_k).abs().gt(tol)
            | (pe.speed - self.speed_k).abs().gt(tol * v0)
    }

    /// Designs the gain of the lanes in `at` at their path angle `chi` and speed `speed`, on
    /// their own model, weights and period; a lane whose design failed keeps its gain (zero,
    /// at this operating point, if it had none). The lanes where the design failed.
    #[cold]
    #[inline(never)]
    fn redesign(&mut self, at: R::Mask, chi: R, speed: R) -> R::Mask {
        R::vectorize(
            chi.cx(),
            #[inline(always)]
            || {
                let sol = self.designed(chi, speed).sol;
                let (zero, solved) = (chi.c(0.0), sol.solved());
                let take = at & (solved | self.in_use.eq(zero));
                for (row, new) in self.k.iter_mut().zip(&sol.k) {
                    for (x, &v) in row.iter_mut().zip(new) {
                        *x = R::select(take, R::select(solved, v, zero), *x);
                    }
                }
                for (row, new) in self.p.iter_mut().zip(&sol.p) {
                    for (x, &v) in row.iter_mut().zip(new) {
                        *x = R::select(take, R::select(solved, v, zero), *x);
                    }
                }
                self.in_use = R::select(take, zero + 1.0, self.in_use);
                self.chi_k = R::select(take, chi, self.chi_k);
                self.speed_k = R::select(take, speed, self.speed_k);
                at & !solved
            },
        )
    }

    /// The law at one sample, from the measured state `st` with `(sin(theta), cos(theta))` of
    /// it in `trig`, and the reference `rf`: the gain (re)designed where the schedule asks for
    /// it, then the command `[F - F0, s_c] = -K x` and every internal signal.
    #[inline(always)]
    pub fn signals(&mut self, st: &State<R>, rf: &RefSample<R>, trig: (R, R)) -> LqrSignals<R> {
        let pe = PathErrors::with_trig(st, trig, rf);
        let designed = self.needs_design(&pe);
        let failed = if designed.any() {
            self.redesign(designed, pe.chi, pe.speed)
        } else {
            designed
        };
        let e_th = wrap(st.theta - pe.chi);
        let x = [
            pe.along,
            pe.cross,
            e_th,
            st.u - pe.speed,
            st.v,
            st.r - pe.chi_dot,
            st.s,
            st.s_dot,
        ];
        let u: [R; NU] = core::array::from_fn(
            #[inline(always)]
            |i| -dot(&self.k[i], &x),
        );
        let v = self.model.vehicle();
        let trim = (v.x_u + v.x_uu * pe.speed.abs()) * pe.speed;
        let thrust = trim + u[0];
        let half = self.model.half_slot;
        let s_c = saturate(u[1], -half, half);
        let servo = self.servo.command_at(st, trig, s_c, thrust);
        let px: [R; NX] = core::array::from_fn(
            #[inline(always)]
            |i| dot(&self.p[i], &x),
        );
        LqrSignals {
            e_at: pe.along,
            e_ct: pe.cross,
            e_th,
            chi_k: self.chi_k,
            cost: dot(&x, &px),
            thrust,
            s_raw: u[1],
            s_c,
            w1d: servo.w1d,
            w1c: servo.w1c,
            designed,
            failed,
        }
    }
}

impl Controller for Lqr {
    fn command(&mut self, t: f64, st: &State, rf: &RefSample) -> Command {
        self.command_at(t, st, rf, &PitchTrig::of(st.theta))
    }

    fn command_at(&mut self, _t: f64, st: &State, rf: &RefSample, trig: &PitchTrig) -> Command {
        let s = self.law.signals(st, rf, trig.at(st.theta));
        self.count(s.designed, s.failed);
        self.last = s;
        Command {
            thrust: s.thrust,
            w1c: s.w1c,
            offset: Some(Offset {
                demand: s.s_raw,
                s_c: s.s_c,
            }),
        }
    }

    fn signals(&self) -> &'static [Signal] {
        &SIGNALS
    }

    fn read_signals(&self, out: &mut [f64]) {
        let l = &self.last;
        out.copy_from_slice(&[
            l.e_at, l.e_ct, l.e_th, l.chi_k, l.cost, l.thrust, l.s_raw, l.w1d,
        ]);
    }

    fn counters(&self) -> &'static [Signal] {
        &COUNTERS
    }

    fn read_counters(&self, out: &mut [u64]) {
        out.copy_from_slice(&[self.designs, self.failures]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ModelParams;
    use crate::control::riccati::{add, max_abs, mul, residual};

    fn model() -> Model {
        Model::new(ModelParams::default())
    }

    fn rho<const N: usize>(m: &Mat<N, N>) -> f64 {
        crate::control::riccati::tests_support::spectral_radius(m)
    }

    /// The linear model's columns are the derivatives of the paper's plant along the trim:
    /// central differences of the nonlinear right-hand side (with the servo's PD standing in
    /// for the servo) against `A`.
    #[test]
    fn the_linear_model_matches_finite_differences_of_the_plant() {
        let model = model();
        let servo = ServoGains::paper_nominal();
        let (chi, speed) = (-0.6, 0.02);
        let (a, b) = linear_model(&model, &servo, chi, speed);
        // The nonlinear error dynamics at error x and input u, with the reference moving at
        // `speed` along `chi` in a straight line.
        let f = |x: &[f64; NX], u: &[f64; NU]| -> [f64; NX] {
            let p = model.vehicle();
            let m = model.mass();
            let theta = chi + x[2];
            let (uu, v, r, s, sd) = (speed + x[3], x[4], x[5], x[6], x[7]);
            let (sn, cs) = (libm::sin(x[2]), libm::cos(x[2]));
            let s_ddot = -servo.k_d * sd - servo.k_p * (s - u[1]);
            let w1 = -m * (s_ddot - s * r * r);
            let f0 = (p.x_u + p.x_uu * speed) * speed;
            let u_dot = (p.m22 * v * r - (p.x_u + p.x_uu * uu.abs()) * uu + f0 + u[0] + w1) / p.m11;
            let st = State {
                theta,
                u: uu,
                v,
                r,
                s,
                s_dot: sd,
                ..State::default()
            };
            let (v_dot, r_dot) =
                model.heave_pitch_accel(&st, (libm::sin(theta), libm::cos(theta)), v, 0.0, 0.0);
            [
                uu * cs - v * sn - speed,
                uu * sn + v * cs,
                r,
                u_dot,
                v_dot,
                r_dot,
                sd,
                s_ddot,
            ]
        };
        let eps = 1e-7;
        for j in 0..NX {
            let mut xp = [0.0; NX];
            let mut xm = [0.0; NX];
            xp[j] = eps;
            xm[j] = -eps;
            let (fp, fm) = (f(&xp, &[0.0; NU]), f(&xm, &[0.0; NU]));
            for i in 0..NX {
                let fd = (fp[i] - fm[i]) / (2.0 * eps);
                assert!(
                    (fd - a[i][j]).abs() < 1e-6,
                    "A[{i}][{j}]: fd {fd} vs {}",
                    a[i][j]
                );
            }
        }
        for j in 0..NU {
            let mut up = [0.0; NU];
            let mut um = [0.0; NU];
            up[j] = eps;
            um[j] = -eps;
            let (fp, fm) = (f(&[0.0; NX], &up), f(&[0.0; NX], &um));
            for i in 0..NX {
                let fd = (fp[i] - fm[i]) / (2.0 * eps);
                assert!(
                    (fd - b[i][j]).abs() < 1e-6,
                    "B[{i}][{j}]: fd {fd} vs {}",
                    b[i][j]
                );
            }
        }
    }

    /// The design solves the DARE, with a symmetric P and a stabilising gain, on the level
    /// path and on the steepest part of the dive.
    #[test]
    fn designs_are_riccati_solutions_with_stable_closed_loops() {
        let model = model();
        for (chi, speed) in [(0.0, 0.01), (-1.107, 0.0224), (0.5, 0.015)] {
            let d = design(
                &model,
                &ServoGains::paper_nominal(),
                &LqrWeights::baseline(),
                chi,
                speed,
                0.1,
            )
            .unwrap();
            let res = residual(&d.a, &d.b, &d.q, &d.r, &d.p).unwrap();
            assert!(
                max_abs(&res) < 1e-8 * max_abs(&d.p),
                "residual {}",
                max_abs(&res)
            );
            for i in 0..NX {
                for j in 0..NX {
                    assert_eq!(d.p[i][j], d.p[j][i]);
                }
            }
            let cl = add(&d.a, &mul(&d.b, &d.k).map(|row| row.map(|v| -v)));
            let r = rho(&cl);
            assert!(r < 1.0, "spectral radius {r} at chi {chi}");
            // The open loop has the along-track integrator (an eigenvalue at 1).
            assert!(rho(&d.a) >= 1.0 - 1e-9);
        }
    }

    /// Above the path the offset demand is forward (nose down); behind the reference the
    /// thrust rises above trim.
    #[test]
    fn the_gain_points_the_right_way() {
        let mut c = Lqr::new(
            model(),
            LqrWeights::baseline(),
            Schedule::Recompute(0.02),
            ServoGains::paper_nominal(),
            ServoLaw::Paper,
            0.1,
        )
        .unwrap();
        let rf = RefSample {
            q: [0.0, 0.0],
            q_dot: [0.01, 0.0],
            q_ddot: [0.0, 0.0],
        };
        let cmd = c.command(
            0.0,
            &State {
                y: 0.05,
                u: 0.01,
                ..State::default()
            },
            &rf,
        );
        assert!(cmd.offset.unwrap().demand > 0.0, "{cmd:?}");
        let cmd = c.command(
            0.1,
            &State {
                x: -0.05,
                u: 0.01,
                ..State::default()
            },
            &rf,
        );
        assert!(cmd.thrust > 0.71, "{cmd:?}");
        let mut n = [0; 2];
        c.read_counters(&mut n);
        assert_eq!(n, [1, 0]);
        // A steeper path: a new design.
        let steep = RefSample {
            q_dot: [0.01, -0.01],
            ..rf
        };
        c.command(0.2, &State::default(), &steep);
        c.read_counters(&mut n);
        assert_eq!(n, [2, 0]);
    }

    /// Pinned against scipy: `cargo run --release --example lqr_design > lqr.json &&
    /// validation/lqr_check.py lqr.json --pin` prints `K` of `scipy.linalg.solve_discrete_are`
    /// for the level path at 0.01 m/s, period 0.1 s, default weights, the paper's parameters and
    /// servo gains (scipy 1.17.1; mmauv's solution agreed with it to 6e-14 relative).
    #[test]
    fn regress_the_level_gain_matches_scipy() {
        let d = design(
            &model(),
            &ServoGains::paper_nominal(),
            &LqrWeights::baseline(),
            0.0,
            0.01,
            0.1,
        )
        .unwrap();
        for (i, row) in SCIPY_K.iter().enumerate() {
            for (j, want) in row.iter().enumerate() {
                let got = d.k[i][j];
                assert!(
                    (got - want).abs() <= 1e-7 * want.abs().max(1e-3),
                    "K[{i}][{j}] = {got:e}, scipy {want:e}"
                );
            }
        }
    }

    const SCIPY_K: [[f64; NX]; NU] = [
        [
            9.843887359577854,
            -0.12503566160882948,
            -0.042926693513941794,
            65.90225677180123,
            -0.32951898965005283,
            -0.06094522704408818,
            0.08617167049170889,
            0.2733726699488468,
        ],
        [
            -0.00597412160378183,
            -1.9894118562893073,
            -0.6452995678895626,
            -0.07172059777620686,
            -5.2344797739542965,
            -0.9049833643526219,
            0.1380262788646782,
            0.13152680251310384,
        ],
    ];
}
