//! Each lane of the PID ([`PidLaw`]) and of the LQR ([`LqrLaw`]) is the scalar controller's
//! result for its run, bit for bit, in every instruction set and both widths, with different
//! parameters in every lane: the path frame (a reference standing still among them), the
//! anti-windup of each integrator (the thrust above and below its limits, the slot at both
//! ends, the pitch offset at `theta_max`), the guard on `cos(theta)`, time steps of zero, both
//! servo laws; the LQR's schedule (lanes redesigning at different samples, a fixed gain, a
//! design that fails) and its cost-to-go.

use crate::control::riccati::Mat;
use crate::control::{LqrSchedule, LqrWeights, PidIntegrators, PidSignals, ServoGains, ServoLaw};
use crate::real::{Real, Soa};
use crate::{
    Controller, Lqr, LqrLaw, Model, ModelError, ModelParams, Pid, PidGains, PidLaw, RefSample,
    State, ThrusterLimits,
};

use super::{Isa, OnLanes, Simd, x4, x8};

/// Samples compared per law.
const STEPS: usize = 40;

fn model(j: usize) -> Model {
    let f = j as f64;
    let error = ModelError {
        m11: 0.04 - 0.01 * f,
        x_u: 0.02 * f,
        y_vv: -0.03 * f,
        n_r: 0.01 * f,
        mass: 0.01 * f,
        ..ModelError::default()
    };
    let mut p = ModelParams::default();
    p.moving_mass.slot_length = 0.2 + 0.01 * f;
    Model::new(p.perturbed(&error))
}

/// The reference of lane `j` at sample `step`: a path whose angle and speed change from
/// sample to sample, standing still now and then.
fn reference(step: usize, j: usize) -> RefSample {
    let (k, f) = (step as f64, j as f64);
    let chi = -0.7 * libm::sin(0.15 * k + f);
    let speed = if (step + 3 * j) % 11 == 5 {
        0.0
    } else {
        0.012 + 0.002 * f + 0.004 * libm::sin(0.1 * k)
    };
    RefSample {
        q: [0.3 * k + 0.1 * f, -0.2 - 0.05 * k],
        q_dot: [speed * libm::cos(chi), speed * libm::sin(chi)],
        q_ddot: [1e-4 * f - 2e-4, -3e-4 * libm::cos(0.2 * k)],
    }
}

/// The measured state of lane `j` at sample `step`, near its reference or far from it: far
/// behind or ahead (the thrust beyond its limits), far above or below (the slot at its ends,
/// the pitch offset at `theta_max`), pointing straight down (the guard on `cos(theta)`) or
/// turned more than half a turn (the wrap of the pitch error).
fn state(step: usize, j: usize) -> State {
    let (k, f) = (step as f64, j as f64);
    let q = reference(step, j).q;
    let wave = libm::sin(0.7 * k + 1.3 * f);
    let (ex, ey) = match (step + j) % 6 {
        0 => (-1e3, 0.5 * wave),
        1 => (0.02 * wave, 0.01 * f - 0.03),
        2 => (60.0, -3.0),
        3 => (0.3 * wave, 2.5 + wave),
        _ => (0.05 * wave, -0.02 * wave),
    };
    let theta = match (step + 2 * j) % 9 {
        0 => -core::f64::consts::FRAC_PI_2,
        4 => 3.5 + 0.1 * f,
        _ => 0.6 * libm::sin(0.3 * k + f),
    };
    State {
        x: q[0] + ex,
        y: q[1] + ey,
        theta,
        u: 0.01 + 0.005 * wave,
        v: -0.002 * f,
        r: 0.01 * wave,
        s: 0.05 * libm::cos(k + f),
        s_dot: 0.003 * wave,
        w1: 0.5 - 0.1 * f,
    }
}

/// The times of lane `j`'s samples: steps of its own length, and now and then none (the same
/// time twice).
fn times(j: usize) -> [f64; STEPS] {
    let mut t = [0.0; STEPS];
    let mut now = 0.05 * j as f64;
    for (step, t) in t.iter_mut().enumerate() {
        if !(3 * step + j).is_multiple_of(7) {
            now += 0.1 + 0.01 * j as f64;
        }
        *t = now;
    }
    t
}

fn pid(j: usize, law: ServoLaw) -> Pid {
    let f = j as f64;
    let gains = PidGains {
        k_x: 0.05 + 0.02 * f,
        k_pu: 200.0 + 50.0 * f,
        k_iu: 50.0 + 20.0 * f,
        k_py: 4.0 + f,
        k_iy: 0.02 + 0.05 * f,
        k_dy: 0.5 * f,
        theta_max: 0.5 - 0.03 * f,
        k_pth: 4.0 + 0.5 * f,
        k_ith: 0.05 + 0.1 * f,
        k_dth: 40.0 - 3.0 * f,
    };
    let thruster = ThrusterLimits {
        f_min: [0.0, -1.0, 0.5, 0.0][j % 4],
        f_max: [500.0, 3.0, 1.5, 20.0][j % 4] + f,
    };
    Pid::new(model(j), thruster, gains, ServoGains::paper_nominal(), law).unwrap()
}

fn check_pid<R: Real>(cx: R::Cx) {
    let n = R::LANES;
    let t_of: [[f64; STEPS]; 8] = core::array::from_fn(times);
    // Samples at which an integrator held, and at which it moved, with time advancing.
    let (mut held, mut moved) = ([0; 3], [0; 3]);
    for law in [ServoLaw::Paper, ServoLaw::Full] {
        let mut scalar: [Pid; 8] = core::array::from_fn(|j| pid(j, law));
        let mut lanes = PidLaw::gather::<R>(cx, |j| *scalar[j].law());
        for step in 0..STEPS {
            let t = R::from_fn(cx, |j| t_of[j][step]);
            let st = State::gather::<R>(cx, |j| state(step, j));
            let rf = RefSample::gather::<R>(cx, |j| reference(step, j));
            let got = lanes.signals(t, &st, &rf, st.theta.sin_cos());
            for (j, c) in scalar.iter_mut().enumerate().take(n) {
                let before = *c.integrators();
                let cmd = c.command(t.lane(j), &State::lane(&st, j), &RefSample::lane(&rf, j));
                let want = *c.last();
                let b = |x: R| x.lane(j).to_bits();
                let at = format!("lane {j}, step {step}, {law:?}");
                assert_eq!(b(got.thrust), cmd.thrust.to_bits(), "thrust, {at}");
                assert_eq!(b(got.w1c), cmd.w1c.to_bits(), "w1c, {at}");
                let offset = cmd.offset.unwrap();
                assert_eq!(b(got.s_raw), offset.demand.to_bits(), "s_raw, {at}");
                assert_eq!(b(got.s_c), offset.s_c.to_bits(), "s_c, {at}");
                let fields = |s: &PidSignals| {
                    [
                        s.u_ref,
                        s.e_u,
                        s.e_y,
                        s.theta_ref,
                        s.e_th,
                        s.moment,
                        s.thrust,
                        s.s_raw,
                        s.s_c,
                        s.w1d,
                        s.w1c,
                    ]
                    .map(f64::to_bits)
                };
                assert_eq!(fields(&PidSignals::lane(&got, j)), fields(&want), "{at}");
                let after = *c.integrators();
                let ints = |i: &PidIntegrators| [i.i_u, i.i_y, i.i_th];
                let lane = PidLaw::lane::<R>(&lanes, j);
                assert_eq!(
                    ints(&lane.integ).map(f64::to_bits),
                    ints(&after).map(f64::to_bits),
                    "integrators, {at}"
                );
                assert_eq!(lane.previous.to_bits(), c.law().previous.to_bits());
                if step > 0 && t_of[j][step] > t_of[j][step - 1] {
                    for (k, (a, b)) in ints(&after).into_iter().zip(ints(&before)).enumerate() {
                        if a == b {
                            held[k] += 1;
                        } else {
                            moved[k] += 1;
                        }
                    }
                }
            }
        }
    }
    // The anti-windup acted on every integrator, and each integrated elsewhere.
    assert!(
        held.iter().chain(&moved).all(|&c| c > 0),
        "held {held:?}, moved {moved:?}"
    );
}

fn lqr(j: usize, law: ServoLaw) -> Lqr {
    let f = j as f64;
    let base = LqrWeights::baseline();
    let weights = LqrWeights {
        q: core::array::from_fn(|i| base.q[i] * (1.0 + 0.3 * f) + 0.1 * (i % 3) as f64),
        // Lane 3's R is singular: its designs fail, and it runs on a zero gain.
        r: if j == 3 {
            [1.0, 0.0]
        } else {
            [base.r[0] * (1.0 + 0.5 * f), base.r[1] / (1.0 + f)]
        },
    };
    let schedule = match j % 3 {
        0 => LqrSchedule::Recompute(0.02),
        1 => LqrSchedule::Recompute(0.1 + 0.05 * f),
        _ => LqrSchedule::Fixed,
    };
    let period = [0.1, 0.2, 0.05, 0.1][j % 4];
    let servo = ServoGains {
        k_p: 0.8 + 0.1 * f,
        ..ServoGains::paper_nominal()
    };
    Lqr::new(model(j), weights, schedule, servo, law, period).unwrap()
}

fn check_lqr<R: Real>(cx: R::Cx) {
    let n = R::LANES;
    for law in [ServoLaw::Paper, ServoLaw::Full] {
        let mut scalar: [Lqr; 8] = core::array::from_fn(|j| lqr(j, law));
        let mut lanes = LqrLaw::gather::<R>(cx, |j| *scalar[j].law());
        for step in 0..STEPS {
            let st = State::gather::<R>(cx, |j| state(step, j));
            let rf = RefSample::gather::<R>(cx, |j| reference(step, j));
            let got = lanes.signals(&st, &rf, st.theta.sin_cos());
            for (j, c) in scalar.iter_mut().enumerate().take(n) {
                let cmd = c.command(
                    0.1 * step as f64,
                    &State::lane(&st, j),
                    &RefSample::lane(&rf, j),
                );
                let want = *c.last();
                let b = |x: R| x.lane(j).to_bits();
                let at = format!("lane {j}, step {step}, {law:?}");
                assert_eq!(b(got.thrust), cmd.thrust.to_bits(), "thrust, {at}");
                assert_eq!(b(got.w1c), cmd.w1c.to_bits(), "w1c, {at}");
                let offset = cmd.offset.unwrap();
                assert_eq!(b(got.s_raw), offset.demand.to_bits(), "s_raw, {at}");
                assert_eq!(b(got.s_c), offset.s_c.to_bits(), "s_c, {at}");
                let values = [
                    (got.e_at, want.e_at),
                    (got.e_ct, want.e_ct),
                    (got.e_th, want.e_th),
                    (got.chi_k, want.chi_k),
                    (got.cost, want.cost),
                    (got.w1d, want.w1d),
                ];
                for (i, (g, w)) in values.into_iter().enumerate() {
                    assert_eq!(b(g), w.to_bits(), "signal {i}, {at}");
                }
                assert_eq!(
                    R::mask_lane(got.designed, j),
                    want.designed,
                    "designed, {at}"
                );
                assert_eq!(R::mask_lane(got.failed, j), want.failed, "failed, {at}");
                assert_eq!(LqrLaw::lane::<R>(&lanes, j), *c.law(), "gain, {at}");
            }
        }
        // Lanes redesigned beyond their first sample, the fixed ones did not; designs failed
        // where the path stood still (nothing steers the cross-track error then), and all of
        // lane 3's.
        for (j, c) in scalar.iter().enumerate().take(n) {
            let mut count = [0; 2];
            c.read_counters(&mut count);
            let [designs, failures] = count;
            match j {
                3 => assert!(designs > 3 && failures == designs, "lane 3: {count:?}"),
                _ if j % 3 == 2 => assert_eq!(count, [1, 0], "lane {j}"),
                _ => assert!(
                    designs > 3 && 0 < failures && failures < designs,
                    "lane {j}: {count:?}"
                ),
            }
        }
    }
}

struct PidOp;

impl OnLanes for PidOp {
    type Output = ();
    fn run<S: Simd>(self, simd: S) {
        check_pid::<x4::F<S>>(simd);
        check_pid::<x8::F<S>>(simd);
    }
}

struct LqrOp;

impl OnLanes for LqrOp {
    type Output = ();
    fn run<S: Simd>(self, simd: S) {
        check_lqr::<x4::F<S>>(simd);
        check_lqr::<x8::F<S>>(simd);
    }
}

#[test]
fn pid_lanes_compute_what_the_scalar_pid_computes_in_every_instruction_set() {
    for isa in [Isa::Best, Isa::Avx2, Isa::Baseline] {
        isa.run(PidOp);
    }
}

#[test]
fn lqr_lanes_compute_what_the_scalar_lqr_computes_in_every_instruction_set() {
    for isa in [Isa::Best, Isa::Avx2, Isa::Baseline] {
        isa.run(LqrOp);
    }
}

#[test]
fn the_scalar_pid_and_lqr_are_the_f64_instances_of_their_laws() {
    check_pid::<f64>(());
    check_lqr::<f64>(());
}

/// Lane `j`'s Riccati problem: the textbook plant with its own weights and sampling, or one
/// that fails (an unstabilisable mode, a singular `R`, an entry that overflows), so that lanes of
/// one batch converge after different numbers of doublings or fail for different reasons.
type Problem = (Mat<3, 3>, Mat<3, 1>, Mat<3, 3>, Mat<1, 1>);

fn dare_problem(j: usize) -> Problem {
    let f = j as f64;
    let h = 0.05 + 0.02 * f;
    let mut a = [[1.0, h, 0.0], [0.0, 1.0, h], [0.0, 0.0, 0.5 + 0.05 * f]];
    let b = [[0.0], [0.0], [0.5]];
    let q = [[1.0 + f, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.01 * f]];
    let mut r = [[0.01 * (1.0 + f)]];
    match j {
        3 => a[1] = [0.0, 0.0, 0.0], // the first state is not steered: no convergence
        5 => r = [[0.0]],
        6 => a[0][0] = 1e200, // overflows in the doubling
        _ => {}
    }
    (a, b, q, r)
}

fn check_dare<R: Real>(cx: R::Cx) {
    use crate::control::riccati::{DareError, DareIn, dare, dare_in};
    let lanes = |f: &dyn Fn(usize) -> f64| R::from_fn(cx, f);
    let of = |f: &dyn Fn(&Problem) -> f64| lanes(&|j| f(&dare_problem(j)));
    let a: [[R; 3]; 3] = core::array::from_fn(|i| core::array::from_fn(|k| of(&|p| p.0[i][k])));
    let b: [[R; 1]; 3] = core::array::from_fn(|i| [of(&|p| p.1[i][0])]);
    let q: [[R; 3]; 3] = core::array::from_fn(|i| core::array::from_fn(|k| of(&|p| p.2[i][k])));
    let r: [[R; 1]; 1] = [[of(&|p| p.3[0][0])]];
    let got = dare_in(&a, &b, &q, &r);
    let mut steps = Vec::new();
    let mut errors = Vec::new();
    for j in 0..R::LANES {
        let (a, b, q, r) = dare_problem(j);
        let lane = |m: &[[R; 3]; 3]| m.map(|row| row.map(|x| x.lane(j)));
        let one = DareIn::<f64, 3, 1> {
            p: lane(&got.p),
            k: [got.k[0].map(|x| x.lane(j))],
            steps: got.steps.lane(j),
            status: got.status.lane(j),
        };
        match (one.result(), dare(&a, &b, &q, &r)) {
            (Ok(g), Ok(w)) => {
                assert_eq!(g.steps, w.steps, "lane {j}");
                let bits = |m: &[f64]| m.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(g.p.as_flattened()),
                    bits(w.p.as_flattened()),
                    "P, lane {j}"
                );
                assert_eq!(
                    bits(g.k.as_flattened()),
                    bits(w.k.as_flattened()),
                    "K, lane {j}"
                );
                steps.push(w.steps);
            }
            (Err(g), Err(w)) => {
                assert_eq!(g, w, "lane {j}");
                errors.push((j, w));
            }
            (g, w) => panic!("lane {j}: {g:?} in lanes, {w:?} alone"),
        }
    }
    // In eight lanes: the converged ones took different numbers of doublings, and each
    // failure is there for its own reason.
    if R::LANES == 8 {
        steps.sort_unstable();
        steps.dedup();
        assert!(steps.len() > 1, "{steps:?}");
        assert_eq!(
            errors,
            [
                (3, DareError::NoConvergence),
                (5, DareError::Singular),
                (6, DareError::NotFinite)
            ]
        );
    }
}

struct DareOp;

impl OnLanes for DareOp {
    type Output = ();
    fn run<S: Simd>(self, simd: S) {
        check_dare::<x4::F<S>>(simd);
        check_dare::<x8::F<S>>(simd);
    }
}

/// Each lane of the Riccati solver stops where its own `f64` doubling stops, with the same
/// solution bit for bit, or fails for the same reason, whatever the other lanes do.
#[test]
fn riccati_lanes_solve_what_the_scalar_doubling_solves_in_every_instruction_set() {
    for isa in [Isa::Best, Isa::Avx2, Isa::Baseline] {
        isa.run(DareOp);
    }
}
