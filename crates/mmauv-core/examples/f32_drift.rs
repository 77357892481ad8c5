//! How far a controller computed in single precision ([`F32`]) drifts from the same controller in
//! `f64`, on the presets' closed loops (`docs/model.md` §15, *Single precision (f32)*).
//!
//! For each case three runs of the same fixed step (`H`, control period = RK4 step, as the
//! presets have it) over `DURATION`:
//!
//! 1. *f64*: plant and controller in `f64`, the simulator's loop (`mmauv::sim`): sample, command,
//!    [`Plant::apply`], [`Plant::step_at`] with the end stops.
//! 2. *deployment*: the same `f64` plant; the controller's law and its reference in [`F32`]. The
//!    measured state and the time are rounded to `f32` going into the controller, its thrust and
//!    servo commands widened back to `f64` for the actuators.
//! 3. *open loop*: the [`F32`] law evaluated on the states of run 1 (its memory, integrators and
//!    gains kept along them), against run 1's `f64` commands.
//!
//! The laws and references are the core's generic types instantiated in [`F32`] (the `f64`
//! parameters converted with [`Soa::gather`]); nothing here re-states their math.
//!
//! `cargo run --release -p mmauv-core --example f32_drift`

use mmauv_core::control::{AlphaDotMode, LqrSchedule, LqrWeights, ServoLaw};
use mmauv_core::reference::{Line, PaperDive, Sine};
use mmauv_core::{
    Backstepping, BacksteppingGains, BacksteppingLaw, Command, Controller, Disturbance,
    DisturbanceTerm, Dynamics, EndStops, F32, Lqr, LqrLaw, Model, ModelError, ModelParams,
    PaperModel, Pid, PidGains, PidLaw, PitchTrig, Plant, Real, RefSample, RigidBody, ServoGains,
    SlotContact, Soa, State, ThrusterLimits,
};

/// Length of every run, s (the presets').
pub const DURATION: f64 = 1000.0;
/// RK4 step and control period, s (the presets').
pub const H: f64 = 0.1;

/// `v` in single precision: each number rounded to the nearest `f32`.
fn single<T: Soa + Copy>(v: T) -> T::Lanes<F32> {
    T::gather::<F32>((), move |_| v)
}

/// A controller's law in any [`Real`], with what it keeps from sample to sample.
#[derive(Clone, Copy, Debug)]
pub enum Law<R = f64> {
    /// [`Backstepping`]'s.
    Backstepping(BacksteppingLaw<R>),
    /// [`Pid`]'s.
    Pid(PidLaw<R>),
    /// [`Lqr`]'s.
    Lqr(LqrLaw<R>),
}

impl<R: Real> Law<R> {
    /// `[thrust demand, s_c, w1c]` at the sample at `t` (each law's `signals`, which its
    /// [`Controller::command_at`] calls).
    fn command(&mut self, t: R, st: &State<R>, rf: &RefSample<R>, trig: (R, R)) -> [R; 3] {
        match self {
            Law::Backstepping(l) => {
                let s = l.signals(t, st, rf, trig);
                [s.f_raw, s.s_c, s.w1c]
            }
            Law::Pid(l) => {
                let s = l.signals(t, st, rf, trig);
                [s.thrust, s.s_c, s.w1c]
            }
            Law::Lqr(l) => {
                let s = l.signals(st, rf, trig);
                [s.thrust, s.s_c, s.w1c]
            }
        }
    }
}

/// The `f64` controller of a case.
#[derive(Clone, Copy, Debug)]
#[allow(clippy::large_enum_variant)] // a few values per case, copied once per run
pub enum Ctl {
    /// Section 2's tracking controller.
    Backstepping(Backstepping),
    /// The cascaded PID baseline.
    Pid(Pid),
    /// The LQR baseline.
    Lqr(Lqr),
}

impl Ctl {
    fn controller(&mut self) -> &mut dyn Controller {
        match self {
            Ctl::Backstepping(c) => c,
            Ctl::Pid(c) => c,
            Ctl::Lqr(c) => c,
        }
    }

    /// Its law, parameters and memory rounded to `f32`.
    fn law_f32(&self) -> Law<F32> {
        match self {
            Ctl::Backstepping(c) => Law::Backstepping(single(*c.law())),
            Ctl::Pid(c) => Law::Pid(single(*c.law())),
            Ctl::Lqr(c) => Law::Lqr(single(*c.law())),
        }
    }
}

/// A reference in any [`Real`].
#[derive(Clone, Copy, Debug)]
pub enum Path<R = f64> {
    /// Section 4's dive.
    Dive(PaperDive<R>),
    /// A straight line.
    Line(Line<R>),
    /// A depth oscillation around a line.
    Sine(Sine<R>),
}

impl<R: Real> Path<R> {
    fn sample_in(&self, t: R) -> RefSample<R> {
        match self {
            Path::Dive(p) => p.sample_in(t),
            Path::Line(p) => p.sample_in(t),
            Path::Sine(p) => p.sample_in(t),
        }
    }
}

impl Path {
    fn in_f32(&self) -> Path<F32> {
        match self {
            Path::Dive(p) => Path::Dive(single(*p)),
            Path::Line(p) => Path::Line(single(*p)),
            Path::Sine(p) => Path::Sine(single(*p)),
        }
    }
}

/// The plant of a case (always `f64`).
#[derive(Clone, Copy, Debug)]
pub enum Vehicle {
    /// The paper's model.
    Paper(Plant<PaperModel>),
    /// The first-principles model (`docs/model.md` §11).
    RigidBody(Plant<RigidBody>),
}

/// One closed loop: plant, controller, reference, disturbance, from rest at the origin.
#[derive(Clone, Copy, Debug)]
pub struct Case {
    /// Preset (or plant) / controller / reference.
    pub name: &'static str,
    /// The plant.
    pub vehicle: Vehicle,
    /// The controller, in `f64`.
    pub controller: Ctl,
    /// The reference, in `f64`.
    pub path: Path,
    /// `tau_d`, which the plant meets and the controller never sees.
    pub disturbance: Disturbance<'static>,
}

/// What one case measures.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Drift {
    /// Open loop: max |thrust demand f32 - f64| over the run, N.
    pub thrust: f64,
    /// Open loop: max |s_c f32 - f64|, m.
    pub s_c: f64,
    /// Open loop: max |w1c f32 - f64|, N.
    pub w1c: f64,
    /// Open loop: samples whose f32 thrust or w1c differs from the f64 one at all.
    pub differing: usize,
    /// Samples in the run.
    pub samples: usize,
    /// Closed loop: max distance between the deployment's and the f64 run's positions, m.
    pub position: f64,
    /// Closed loop: max |theta deployment - theta f64|, rad.
    pub pitch: f64,
    /// Final tracking error |q - q_d| of the f64 run, m.
    pub final_f64: f64,
    /// Final tracking error of the deployment run, m.
    pub final_f32: f64,
}

/// The three runs of `case`.
pub fn measure(case: &Case) -> Drift {
    match &case.vehicle {
        Vehicle::Paper(p) => run(p, case),
        Vehicle::RigidBody(p) => run(p, case),
    }
}

fn run<D: Dynamics>(plant: &Plant<D>, case: &Case) -> Drift {
    let env = &case.disturbance;
    let path32 = case.path.in_f32();
    let mut ctl = case.controller;
    let (mut open, mut deployed) = (ctl.law_f32(), ctl.law_f32());
    let (mut st, mut st_d) = (State::default(), State::default());
    let (mut contact, mut contact_d) = (SlotContact::Free, SlotContact::Free);
    let samples = (DURATION / H) as usize;
    let mut d = Drift {
        samples,
        ..Drift::default()
    };
    let widen = |c: [F32; 3]| c.map(|x| f64::from(x.0));
    let error = |st: &State, rf: &RefSample| libm::hypot(st.x - rf.q[0], st.y - rf.q[1]);
    for k in 0..samples {
        let t = k as f64 * H;
        let t32 = F32(t as f32);
        // 1. The f64 loop, as the simulator runs it.
        let trig = PitchTrig::of(st.theta);
        let rf = case.path.sample_in(t);
        let cmd = ctl.controller().command_at(t, &st, &rf, &trig);
        // 3. The f32 law on the f64 loop's own state.
        let seen = single(st);
        let [f, s_c, w1c] =
            widen(open.command(t32, &seen, &path32.sample_in(t32), seen.theta.sin_cos()));
        let s_c64 = cmd.offset.map_or(f64::NAN, |o| o.s_c);
        d.thrust = d.thrust.max((f - cmd.thrust).abs());
        d.s_c = d.s_c.max((s_c - s_c64).abs());
        d.w1c = d.w1c.max((w1c - cmd.w1c).abs());
        d.differing += usize::from(f != cmd.thrust || w1c != cmd.w1c);
        plant.step_at(
            &mut st,
            &mut contact,
            &plant.apply(&cmd),
            env,
            (t, H),
            &trig,
        );
        // 2. The deployment: f64 plant, f32 controller.
        let seen = single(st_d);
        let [f, _, w1c] =
            widen(deployed.command(t32, &seen, &path32.sample_in(t32), seen.theta.sin_cos()));
        let cmd_d = Command {
            thrust: f,
            w1c,
            offset: None,
        };
        let trig_d = PitchTrig::of(st_d.theta);
        plant.step_at(
            &mut st_d,
            &mut contact_d,
            &plant.apply(&cmd_d),
            env,
            (t, H),
            &trig_d,
        );
        d.position = d.position.max(libm::hypot(st_d.x - st.x, st_d.y - st.y));
        d.pitch = d.pitch.max((st_d.theta - st.theta).abs());
    }
    let rf = case.path.sample_in(samples as f64 * H);
    d.final_f64 = error(&st, &rf);
    d.final_f32 = error(&st_d, &rf);
    d
}

/// The paper's plant with the preset's actuators: thrust in `[0, 500]` N, servo limit `w1_max`,
/// inelastic end stops.
fn plant<D>(dynamics: D, w1_max: f64) -> Plant<D> {
    Plant {
        dynamics,
        thruster: ThrusterLimits::default(),
        w1_max,
        end_stops: Some(EndStops { restitution: 0.0 }),
    }
}

/// `paper-robustness`'s "5% model inaccuracies".
const FIVE_PERCENT: ModelError = ModelError {
    m11: 0.05,
    m22: -0.05,
    m33: 0.05,
    x_u: -0.05,
    x_uu: 0.05,
    y_v: 0.05,
    y_vv: -0.05,
    n_r: -0.05,
    n_rr: 0.05,
    g: 0.0,
    mass: 0.0,
    lag: 0.0,
};

/// `paper-robustness`'s `tau_d = [0.05 sin(0.05 t), 0.05 cos(0.03 t), 0.02 sin(0.04 t)]`.
const SURGE: [DisturbanceTerm; 1] = [DisturbanceTerm::Sine {
    amplitude: 0.05,
    omega: 0.05,
    phase: 0.0,
}];
const HEAVE: [DisturbanceTerm; 1] = [DisturbanceTerm::Sine {
    amplitude: 0.05,
    omega: 0.03,
    phase: core::f64::consts::FRAC_PI_2,
}];
const PITCH: [DisturbanceTerm; 1] = [DisturbanceTerm::Sine {
    amplitude: 0.02,
    omega: 0.04,
    phase: 0.0,
}];
const ROBUSTNESS: Disturbance<'static> = Disturbance {
    surge: &SURGE,
    heave: &HEAVE,
    pitch: &PITCH,
};
const STILL: Disturbance<'static> = Disturbance {
    surge: &[],
    heave: &[],
    pitch: &[],
};

/// The backstepping controller on the controller's `model`, with its tracking `gains`, the
/// `servo` gains, the `alpha_dot` `mode` and the servo `law`.
fn backstepping(
    model: Model,
    gains: BacksteppingGains,
    servo: ServoGains,
    mode: AlphaDotMode,
    law: ServoLaw,
) -> Ctl {
    Ctl::Backstepping(
        Backstepping::new(model, gains, servo, mode)
            .expect("the presets' gains")
            .with_servo_law(law),
    )
}

/// The paper's gains with `k_e`, `k_z`, `k_s` replaced.
fn gains(k_e: f64, k_z: f64, k_s: f64) -> BacksteppingGains {
    BacksteppingGains {
        k_e,
        k_z,
        k_s,
        ..BacksteppingGains::paper_nominal()
    }
}

/// Every case: the presets `mmauv presets` lists (their plant, controller, reference and
/// disturbance; `rigid-body-paper-servo`, which loses the vehicle in `f64` already, left out),
/// `paper-nominal` in the other `alpha_dot` mode, and the paper's plant with the PID and LQR
/// baselines and on a line and a sine.
pub fn cases() -> Vec<Case> {
    use AlphaDotMode::{Analytic, FiniteDifference};
    let exact = Model::new(ModelParams::default());
    let off = Model::new(ModelParams::default().perturbed(&FIVE_PERCENT));
    let paper = Vehicle::Paper(plant(PaperModel::new(exact), f64::INFINITY));
    let rigid = Vehicle::RigidBody(plant(RigidBody::new(exact), 20.0));
    let dive = Path::Dive(PaperDive::default());
    let line = Path::Line(Line {
        x0: 0.1,
        y0: -0.2,
        vx: 0.01,
        vy: -0.002,
    });
    let sine = Path::Sine(Sine {
        line: Line {
            x0: 0.1,
            y0: -0.2,
            vx: 0.01,
            vy: 0.0,
        },
        amplitude: 0.5,
        omega: 0.02,
        phase: 0.0,
    });
    let nominal = ServoGains::paper_nominal();
    let robust = ServoGains {
        k_w: 15.0,
        ..nominal
    };
    let tuned_servo = ServoGains {
        k_d: 6.549034639695908,
        k_p: 9.996830410891542,
        k_w: 15.0,
    };
    let k30 = gains(30.0, 30.0, 30.0);
    let k100 = gains(100.0, 100.0, 100.0);
    let tuned = gains(299.70295892149113, 299.7610073585057, 112.46756446459969);
    let bs = |model, gains, servo, mode, law| backstepping(model, gains, servo, mode, law);
    let pid = Ctl::Pid(
        Pid::new(
            exact,
            ThrusterLimits::default(),
            PidGains::baseline(),
            nominal,
            ServoLaw::Paper,
        )
        .expect("baseline gains"),
    );
    let lqr = Ctl::Lqr(
        Lqr::new(
            exact,
            LqrWeights::baseline(),
            LqrSchedule::Recompute(0.02),
            nominal,
            ServoLaw::Paper,
            H,
        )
        .expect("baseline weights"),
    );
    let case = |name, vehicle, controller, path, disturbance| Case {
        name,
        vehicle,
        controller,
        path,
        disturbance,
    };
    let (p, f) = (ServoLaw::Paper, ServoLaw::Full);
    vec![
        case(
            "paper-nominal (analytic)",
            paper,
            bs(exact, k30, nominal, Analytic, p),
            dive,
            STILL,
        ),
        case(
            "paper-nominal (finite-diff)",
            paper,
            bs(exact, k30, nominal, FiniteDifference, p),
            dive,
            STILL,
        ),
        case(
            "paper-robustness (analytic)",
            paper,
            bs(off, k100, robust, Analytic, p),
            dive,
            ROBUSTNESS,
        ),
        case(
            "paper-robustness (finite-diff)",
            paper,
            bs(off, k100, robust, FiniteDifference, p),
            dive,
            ROBUSTNESS,
        ),
        case(
            "paper-robustness-tuned",
            paper,
            bs(off, tuned, tuned_servo, Analytic, p),
            dive,
            ROBUSTNESS,
        ),
        case(
            "rigid-body-nominal",
            rigid,
            bs(exact, k30, nominal, Analytic, f),
            dive,
            STILL,
        ),
        case(
            "rigid-body-robustness",
            rigid,
            bs(off, k100, robust, Analytic, f),
            dive,
            ROBUSTNESS,
        ),
        case("paper / pid / dive", paper, pid, dive, STILL),
        case("paper / lqr / dive", paper, lqr, dive, STILL),
        case(
            "paper / backstepping / line",
            paper,
            bs(exact, k30, nominal, Analytic, p),
            line,
            STILL,
        ),
        case(
            "paper / backstepping / sine",
            paper,
            bs(exact, k30, nominal, Analytic, p),
            sine,
            STILL,
        ),
        case("paper / pid / sine", paper, pid, sine, STILL),
        case("paper / lqr / line", paper, lqr, line, STILL),
    ]
}

#[allow(dead_code)] // the test includes this file for its cases and measurement
fn main() {
    println!(
        "{:<31} {:>9} {:>9} {:>9} {:>9} {:>9} {:>11} {:>11} {:>6}",
        "case", "dF N", "ds_c m", "dw1c N", "dq m", "dth rad", "|e(T)|f64", "|e(T)|f32", "differ"
    );
    for case in cases() {
        let d = measure(&case);
        println!(
            "{:<31} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>11.4e} {:>11.4e} {:>5.1}%",
            case.name,
            d.thrust,
            d.s_c,
            d.w1c,
            d.position,
            d.pitch,
            d.final_f64,
            d.final_f32,
            100.0 * d.differing as f64 / d.samples as f64
        );
    }
}
