//! More of the math written over [`Real`], lane by lane against the `f64` code, bit for bit, in
//! every instruction set and both widths: the first-principles plant ([`RigidBody`]: derivative
//! and RK4 step in every slot mode, the mass held at an end and released from it, with a sine
//! disturbance in still water and with a current in some lanes) and the references [`Line`] and
//! [`Sine`]. The structure is that of `tests.rs`.

use crate::plant::{DynamicsIn, rk4_in};
use crate::real::{Real, Soa};
use crate::reference::{Line, Sine};
use crate::{
    Disturbance, DisturbanceTerm, Dynamics, EndStops, EnvSample, Environment, Model, ModelParams,
    Plant, PlantInput, RefSample, Reference, RigidBody, SlotContact, State, ThrusterLimits,
};

use super::{EnvCache, EnvLanes, OnLanes, Simd, x4, x8};

fn bits(s: &State) -> [u64; 9] {
    s.to_array().map(f64::to_bits)
}

fn ref_bits(r: &RefSample) -> [[u64; 2]; 3] {
    [r.q, r.q_dot, r.q_ddot].map(|v| v.map(f64::to_bits))
}

/// Lane `i`'s true parameters: each lane its own surge mass, damping, point mass and restoring
/// moment (`m11 > m` throughout, as the rigid body needs).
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

/// Lane `j`'s slot mode, and the state's `(s, w1)` that go with it: free, held at an end by a
/// servo force pushing outward (lanes 1, 2, 6, 7), or at an end and released by one pulling
/// inward (lanes 3, 4). No lane reaches the other end within a step.
fn slot(j: usize) -> (SlotContact, f64, f64) {
    use SlotContact::{Free, Lower, Upper};
    [
        (Free, -0.06, 2.0),
        (Lower, -0.1, 6.0),
        (Upper, 0.1, -8.0),
        (Upper, 0.1, 3.0),
        (Lower, -0.1, -5.0),
        (Free, 0.0, 0.5),
        (Upper, 0.1, -12.0),
        (Lower, -0.1, 4.0),
    ][j % 8]
}

fn state(j: usize) -> State {
    let f = j as f64;
    let (contact, s, w1) = slot(j);
    State {
        x: 0.3 * f + 0.3 * libm::sin(f),
        y: -0.2 - f,
        theta: 0.1 * f - 0.12,
        u: 0.5 + 0.1 * f,
        v: -0.02 * f,
        r: 0.01 - 0.005 * f,
        s,
        s_dot: if contact == SlotContact::Free {
            0.01 * f
        } else {
            0.0
        },
        w1,
    }
}

fn input(j: usize) -> PlantInput {
    PlantInput {
        thrust: 30.0 + j as f64,
        w1c: state(j).w1 + 1.0 - j as f64 * 0.5,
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

/// A disturbance and a constant current: an [`Environment`] the lanes take sample by sample.
struct Flow<'a> {
    disturbance: Disturbance<'a>,
    current: [f64; 2],
}

impl Environment for Flow<'_> {
    fn sample(&self, t: f64) -> EnvSample {
        EnvSample {
            current: self.current,
            ..self.disturbance.sample(t)
        }
    }
}

/// Lane `j`'s current: still water in every third lane, so that lanes of both kinds share a
/// vector.
fn current(j: usize) -> [f64; 2] {
    if j.is_multiple_of(3) {
        [0.0, 0.0]
    } else {
        [0.05 * j as f64 - 0.2, 0.01 * j as f64]
    }
}

/// The checks on `R`, the vectors of one width in one instruction set.
fn check_all<R: Real>(cx: R::Cx) {
    check_rigid_body::<R>(cx);
    check_line::<R>(cx);
    check_sine::<R>(cx);
}

fn check_rigid_body<R: Real>(cx: R::Cx) {
    let all_terms: [[DisturbanceTerm; 2]; 8] = core::array::from_fn(terms);
    let dist = |j: usize| Disturbance {
        surge: &all_terms[j][..1],
        heave: &all_terms[j],
        pitch: &all_terms[j][1..],
    };
    // A sine disturbance in still water, in the lanes' own disturbance code.
    let env = EnvLanes::<R>::new(cx, |j| [dist(j).surge, dist(j).heave, dist(j).pitch]).unwrap();
    let mut last = EnvCache::new(cx);
    check_rigid_body_in::<R, _>(
        cx,
        "still water",
        |ts| env.sample_cached(ts, &mut last),
        &dist,
    );
    // A current in some lanes: the environment sampled per lane, the plant in lanes.
    let flow = |j: usize| Flow {
        disturbance: dist(j),
        current: current(j),
    };
    check_rigid_body_in::<R, _>(
        cx,
        "current",
        |ts: R| EnvSample::gather::<R>(cx, |j| flow(j).sample(ts.lane(j))),
        flow,
    );
}

/// [`RigidBody`]'s derivative and RK4 step in lanes against the scalar derivative and
/// [`Plant::step`] (with end stops, and no impact in the step) of each lane's run, with the
/// environment `env` in lanes and `scalar_env(j)` for lane `j`.
fn check_rigid_body_in<R: Real, E: Environment>(
    cx: R::Cx,
    what: &str,
    mut env: impl FnMut(R) -> EnvSample<R>,
    scalar_env: impl Fn(usize) -> E,
) {
    let n = R::LANES;
    let plant = RigidBody::gather::<R>(cx, |j| RigidBody::new(model(j)));
    let st = State::gather::<R>(cx, state);
    let inp = PlantInput::gather::<R>(cx, input);
    let modes = [
        R::mask_from_fn(cx, |j| slot(j).0 == SlotContact::Upper),
        R::mask_from_fn(cx, |j| slot(j).0 == SlotContact::Lower),
    ];
    let t = R::from_fn(cx, |j| {
        [0.0, 12.3, 400.1, 999.9][j % 4] + 50.0 * (j / 4) as f64
    });
    let h = R::splat(cx, 0.1);
    let d = plant.derivative_in(&st, st.theta.sin_cos(), &inp, &env(t), modes);
    let next = rk4_in(&plant, &st, st.theta.sin_cos(), &inp, env, modes, t, h);
    for j in 0..n {
        let scalar = Plant {
            dynamics: RigidBody::new(model(j)),
            thruster: ThrusterLimits {
                f_min: f64::NEG_INFINITY,
                f_max: f64::INFINITY,
            },
            w1_max: f64::INFINITY,
            end_stops: Some(EndStops { restitution: 0.0 }),
        };
        let tj = t.lane(j);
        let contact = slot(j).0;
        let want =
            scalar
                .dynamics
                .derivative(&state(j), &input(j), &scalar_env(j).sample(tj), contact);
        assert_eq!(
            bits(&State::lane(&d, j)),
            bits(&want),
            "derivative, lane {j}, {what}"
        );
        let (mut s, mut c) = (state(j), contact);
        let report = scalar.step(&mut s, &mut c, &input(j), &scalar_env(j), tj, 0.1);
        assert_eq!(report.contacts, 0, "an impact in lane {j}, {what}");
        assert_eq!(
            bits(&State::lane(&next, j)),
            bits(&s),
            "step, lane {j}, {what}"
        );
    }
}

/// Times for the references: ordinary ones, large ones (`sin`'s argument reduction), zeros of
/// both signs and the non-finite.
const TIMES: [f64; 12] = [
    0.0,
    -0.0,
    12.3,
    450.0,
    -5.0,
    1e6,
    3.5e9,
    1e-300,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    7777.7,
];

fn line(j: usize) -> Line {
    let f = j as f64;
    Line {
        x0: 0.1 * f - 0.2,
        y0: -1.0 - 0.3 * f,
        vx: 0.02 + 0.001 * f,
        vy: if j.is_multiple_of(3) { 0.0 } else { -0.01 * f },
    }
}

fn sine(j: usize) -> Sine {
    let f = j as f64;
    Sine {
        line: line(j),
        amplitude: if j % 4 == 3 { 0.0 } else { 0.5 + 0.1 * f },
        omega: if j % 5 == 4 { 0.0 } else { 0.05 * (1.0 + f) },
        phase: 0.3 * f - 1.0,
    }
}

/// Each lane's sample of `lanes` (gathered from `of`) at its own time, against `of(j)`'s
/// scalar sample, at every lane's turn of [`TIMES`].
fn check_reference<R: Real, T: Reference>(
    what: &str,
    cx: R::Cx,
    of: impl Fn(usize) -> T,
    sample_in: impl Fn(R) -> RefSample<R>,
) {
    for k in 0..TIMES.len() {
        let t = R::from_fn(cx, |j| TIMES[(k + j) % TIMES.len()]);
        let got = sample_in(t);
        for j in 0..R::LANES {
            let want = of(j).sample(t.lane(j));
            assert_eq!(
                ref_bits(&RefSample::lane(&got, j)),
                ref_bits(&want),
                "{what} at {}, lane {j}",
                t.lane(j)
            );
        }
    }
}

fn check_line<R: Real>(cx: R::Cx) {
    let lanes = Line::gather::<R>(cx, line);
    check_reference::<R, _>("line", cx, line, |t| lanes.sample_in(t));
}

fn check_sine<R: Real>(cx: R::Cx) {
    let lanes = Sine::gather::<R>(cx, sine);
    check_reference::<R, _>("sine", cx, sine, |t| lanes.sample_in(t));
}

#[test]
fn rigid_body_line_and_sine_lanes_compute_what_the_scalar_code_computes_in_every_instruction_set() {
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
fn the_scalar_rigid_body_line_and_sine_are_the_f64_instance_of_the_same_math() {
    check_all::<f64>(());
}

/// The slot modes of [`slot`] are what they say for the rigid body: the held lanes' mass stays
/// at its end for the step, the released ones' leaves it, so both arms of the stop's `select`
/// are taken by the tests above.
#[test]
fn the_test_lanes_hold_and_release_the_mass_as_described() {
    for j in 0..8 {
        let (contact, s0, _) = slot(j);
        let d = RigidBody::new(model(j)).derivative(
            &state(j),
            &input(j),
            &EnvSample::default(),
            contact,
        );
        let held = d.s_dot == 0.0 && contact != SlotContact::Free;
        assert_eq!(
            held,
            [1, 2, 6, 7].contains(&j),
            "lane {j}: s_ddot {}",
            d.s_dot
        );
        if contact != SlotContact::Free {
            assert_eq!(s0.abs(), 0.1);
        }
    }
}
