//! Each lane of the math written over [`Real`] is the `f64` code's result for its run, bit for
//! bit, in every instruction set and both widths: the paper's plant (derivative and RK4 step,
//! every slot mode, a sine disturbance), the backstepping law (both `alpha_dot` modes, both
//! servo laws, the guard on `A`), the paper's trajectory and the disturbance terms. Since both
//! are the same generic code this holds by construction; these tests keep it so (no lane may
//! take a fused multiply-add or a different `sin` the scalar code does not).

use crate::control::{AlphaDotMode, ServoGains, ServoLaw};
use crate::plant::{DynamicsIn, rk4_in};
use crate::real::{Real, Soa};
use crate::reference::PaperDive;
use crate::{
    Backstepping, BacksteppingGains, BacksteppingLaw, Controller, Disturbance, DisturbanceTerm,
    Dynamics, EndStops, EnvSample, Environment, Model, ModelError, ModelParams, PaperModel, Plant,
    PlantInput, RefSample, Reference, SlotContact, State, ThrusterLimits,
};

use super::{EnvCache, EnvLanes, OnLanes, Simd, x4, x8};

fn bits(s: &State) -> [u64; 9] {
    s.to_array().map(f64::to_bits)
}

fn model(i: usize) -> Model {
    let f = i as f64;
    let mut p = ModelParams::default();
    p.vehicle.m11 *= 1.0 + 0.01 * f;
    p.vehicle.y_vv *= 1.0 - 0.02 * f;
    p.vehicle.bg = 0.01 * f;
    p.vehicle.hull_mass = 30.0;
    p.moving_mass.mass = 1.0 + 0.1 * f;
    Model::new(p)
}

fn state(i: usize) -> State {
    let f = i as f64;
    State {
        x: 0.3 * f + 0.3 * libm::sin(f),
        y: -0.2 - f,
        theta: 0.1 * f - 0.12,
        u: 0.5 + 0.1 * f,
        v: -0.02 * f,
        r: 0.01 - 0.005 * f,
        s: if i % 4 == 2 {
            0.1
        } else {
            0.04 * (f % 4.0) - 0.06
        },
        s_dot: 0.01 * f,
        w1: 2.0 - f,
    }
}

fn terms(i: usize) -> [DisturbanceTerm; 2] {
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
}

/// The checks on `R`, the vectors of one width in one instruction set.
fn check_all<R: Real>(cx: R::Cx) {
    let n = R::LANES;
    check_plant::<R>(cx, n);
    check_law::<R>(cx, n);
    check_dive::<R>(cx);
}

fn check_plant<R: Real>(cx: R::Cx, n: usize) {
    let contacts = |j: usize| {
        [
            SlotContact::Free,
            SlotContact::Lower,
            SlotContact::Upper,
            SlotContact::Free,
        ][j % 4]
    };
    let input = |j: usize| PlantInput {
        thrust: 30.0 + j as f64,
        w1c: 1.0 - j as f64,
    };
    let all_terms: [[DisturbanceTerm; 2]; 8] = core::array::from_fn(terms);
    let dist = |j: usize| Disturbance {
        surge: &all_terms[j][..1],
        heave: &all_terms[j],
        pitch: &[],
    };
    let env = EnvLanes::<R>::new(cx, |j| [dist(j).surge, dist(j).heave, dist(j).pitch]).unwrap();
    let plant = PaperModel::gather::<R>(cx, |j| PaperModel::new(model(j)));
    let st = State::gather::<R>(cx, state);
    let inp = PlantInput::gather::<R>(cx, input);
    let slot = [
        R::mask_from_fn(cx, |j| contacts(j) == SlotContact::Upper),
        R::mask_from_fn(cx, |j| contacts(j) == SlotContact::Lower),
    ];
    let t = R::from_fn(cx, |j| {
        [0.0, 12.3, 400.1, 999.9][j % 4] + 50.0 * (j / 4) as f64
    });
    let h = R::splat(cx, 0.1);
    let d = plant.derivative_in(&st, st.theta.sin_cos(), &inp, &env.sample(t), slot);
    let mut last = EnvCache::new(cx);
    let next = rk4_in(
        &plant,
        &st,
        st.theta.sin_cos(),
        &inp,
        |ts| env.sample_cached(ts, &mut last),
        slot,
        t,
        h,
    );
    for j in 0..n {
        let scalar = Plant {
            dynamics: PaperModel::new(model(j)),
            thruster: ThrusterLimits {
                f_min: f64::NEG_INFINITY,
                f_max: f64::INFINITY,
            },
            w1_max: f64::INFINITY,
            end_stops: Some(EndStops { restitution: 0.0 }),
        };
        let tj = t.lane(j);
        let sample: EnvSample = dist(j).sample(tj);
        let want = scalar
            .dynamics
            .derivative(&state(j), &input(j), &sample, contacts(j));
        assert_eq!(
            bits(&State::lane(&d, j)),
            bits(&want),
            "derivative, lane {j}"
        );
        let (mut s, mut c) = (state(j), contacts(j));
        let report = scalar.step(&mut s, &mut c, &input(j), &dist(j), tj, 0.1);
        assert_eq!(report.contacts, 0);
        assert_eq!(bits(&State::lane(&next, j)), bits(&s), "step, lane {j}");
    }
}

fn controller(i: usize, mode: AlphaDotMode, law: ServoLaw) -> Backstepping {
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
        a_min: if i % 4 == 3 { 1e6 } else { 0.981 },
        ..BacksteppingGains::paper_nominal()
    };
    Backstepping::new(
        Model::new(params.perturbed(&error)),
        gains,
        ServoGains::paper_nominal(),
        mode,
    )
    .unwrap()
    .with_servo_law(law)
}

fn check_law<R: Real>(cx: R::Cx, n: usize) {
    let reference = PaperDive::default();
    for mode in [AlphaDotMode::Analytic, AlphaDotMode::FiniteDifference] {
        for law in [ServoLaw::Paper, ServoLaw::Full] {
            let mut scalar: [Backstepping; 8] = core::array::from_fn(|i| controller(i, mode, law));
            let mut lanes = BacksteppingLaw::gather::<R>(cx, |j| *scalar[j].law());
            for step in 0..30 {
                let t = R::from_fn(cx, |j| 7.3 * (step * n + j) as f64);
                let st = State::gather::<R>(cx, |j| {
                    let f = (step * n + j) as f64;
                    State {
                        theta: 0.4 * libm::sin(0.3 * f),
                        ..state(j + step)
                    }
                });
                let rf = RefSample::gather::<R>(cx, |j| reference.sample(t.lane(j)));
                let got = lanes.signals(t, &st, &rf, st.theta.sin_cos());
                for (j, c) in scalar.iter_mut().enumerate().take(n) {
                    let cmd = c.command(t.lane(j), &State::lane(&st, j), &RefSample::lane(&rf, j));
                    let want = c.tracking();
                    let b = |x: R| x.lane(j).to_bits();
                    assert_eq!(
                        b(got.f_raw),
                        cmd.thrust.to_bits(),
                        "F, lane {j}, {mode:?} {law:?}"
                    );
                    assert_eq!(b(got.w1c), cmd.w1c.to_bits(), "w1c, lane {j}");
                    assert_eq!(b(got.s_raw), want.s_raw.to_bits(), "s_raw, lane {j}");
                    assert_eq!(b(got.s_c), want.s_c.to_bits(), "s_c, lane {j}");
                    assert_eq!(b(got.alpha_dot), want.alpha_dot.to_bits(), "alpha_dot {j}");
                    assert_eq!(b(got.v3), want.v3.to_bits(), "V3, lane {j}");
                    assert_eq!([b(got.e_q[0]), b(got.e_q[1])], want.e_q.map(f64::to_bits));
                    assert_eq!(R::mask_lane(got.a_guarded, j), want.a_guarded, "guard {j}");
                }
            }
        }
    }
}

fn check_dive<R: Real>(cx: R::Cx) {
    let base = PaperDive::default();
    let length = core::f64::consts::PI / base.omega;
    let times = [
        0.0,
        299.999,
        300.0,
        300.0 + 1e-9,
        450.0,
        300.0 + length,
        300.0 + length + 1e-9,
        2000.0,
        -5.0,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    let dives = |j: usize| PaperDive {
        x0: 0.1 + 0.01 * j as f64,
        omega: 0.01 * (1.0 + 0.1 * j as f64),
        ..base
    };
    let lanes = PaperDive::gather::<R>(cx, dives);
    for k in 0..times.len() {
        let t = R::from_fn(cx, |j| times[(k + j) % times.len()]);
        let got = lanes.sample_in(t);
        for j in 0..R::LANES {
            let want = dives(j).sample(t.lane(j));
            let got = RefSample::lane(&got, j);
            let b = |r: &RefSample| [r.q, r.q_dot, r.q_ddot].map(|v| v.map(f64::to_bits));
            assert_eq!(b(&got), b(&want), "dive at {}, lane {j}", t.lane(j));
        }
    }
}

#[test]
fn lanes_compute_what_the_scalar_code_computes_in_every_instruction_set() {
    struct Op;
    impl OnLanes for Op {
        type Output = ();
        fn run<S: Simd>(self, simd: S) {
            check_all::<x4::F<S>>(simd);
            check_all::<x8::F<S>>(simd);
        }
    }
    super::Isa::Best.run(Op);
    super::Isa::Avx2.run(Op);
    super::Isa::Baseline.run(Op);
}

#[test]
fn the_scalar_code_is_the_f64_instance_of_the_same_math() {
    check_all::<f64>(());
}
