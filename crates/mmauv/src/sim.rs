//! Simulation runs: a [`Scenario`] turned into a closed loop of `mmauv-core` parts and run.
//!
//! The loop (READING-NOTES 8): at each control sample `t_k = k n h` (`n` RK4 steps of `h` per
//! control period; times are computed as `index * h`, never accumulated), sample the reference,
//! ask the controller for a command, saturate the thrust, hand everything to the [`Recorder`],
//! then advance the plant `n` RK4 steps with the command held. The last sample, at `t =
//! duration`, is recorded with the command the controller would give there.
//!
//! After every step the state is checked ([`Limits`]); a non-finite or impossible state stops
//! the run with a [`Divergence`] naming the time and the state, and what was recorded until
//! then is kept.

use mmauv_core::control::InputSchedule;
use mmauv_core::reference::{Line, PaperDive, Sine, Waypoints, natural_spline_second_derivatives};
use mmauv_core::{
    Backstepping, Command, Controller, DisturbanceTerm, EndStops, EnvSample, Environment, Model,
    OpenLoop, Plant, PlantInput, RefSample, Reference, SlotContact, State,
};

use crate::noise::{self, Path};
use crate::scenario::{ControllerSpec, OpenLoopSpec, Scenario, Term, Trajectory};

/// Everything known at one control sample.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// Measured state.
    pub state: State,
    /// Reference at `t`.
    pub reference: RefSample,
    /// The controller's command (thrust before saturation).
    pub command: Command,
    /// What the actuators apply over the coming period (thrust saturated).
    pub applied: PlantInput,
    /// Slot contact at `t`.
    pub contact: SlotContact,
}

impl Sample {
    /// Inertial tracking errors `q - q_d`, m.
    #[inline]
    pub fn inertial_error(&self) -> [f64; 2] {
        [
            self.state.x - self.reference.q[0],
            self.state.y - self.reference.q[1],
        ]
    }
}

/// Receives every control sample of a run. `()` records nothing and costs nothing.
pub trait Recorder {
    /// Called once per control sample, in time order.
    fn record(&mut self, sample: &Sample);
}

impl Recorder for () {
    #[inline(always)]
    fn record(&mut self, _sample: &Sample) {}
}

impl<A: Recorder, B: Recorder> Recorder for (A, B) {
    #[inline(always)]
    fn record(&mut self, sample: &Sample) {
        self.0.record(sample);
        self.1.record(sample);
    }
}

impl<R: Recorder + ?Sized> Recorder for &mut R {
    #[inline(always)]
    fn record(&mut self, sample: &Sample) {
        (**self).record(sample);
    }
}

/// Bounds no real vehicle of this kind reaches; beyond them a run is declared diverged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Largest `|x|`, `|y|`, m.
    pub position: f64,
    /// Largest `|u|`, `|v|`, m/s.
    pub speed: f64,
    /// Largest `|r|`, rad/s.
    pub pitch_rate: f64,
    /// Largest `|s|` as a multiple of the slot length (only reachable without end stops).
    pub slot_lengths: f64,
    /// Largest `|s_dot|`, m/s.
    pub slot_speed: f64,
    /// Largest `|w1|`, N.
    pub force: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            position: 1e6,
            speed: 100.0,
            pitch_rate: 100.0,
            slot_lengths: 1e3,
            slot_speed: 1e3,
            force: 1e7,
        }
    }
}

impl Limits {
    /// Why `st` is not a state a vehicle can be in, if it is not.
    pub fn violation(&self, st: &State, slot_length: f64) -> Option<String> {
        if let Some(i) = st.to_array().iter().position(|v| !v.is_finite()) {
            return Some(format!("{} is not finite", State::NAMES[i]));
        }
        let checks = [
            ("|x|", st.x.abs(), self.position, "m"),
            ("|y|", st.y.abs(), self.position, "m"),
            ("|u|", st.u.abs(), self.speed, "m/s"),
            ("|v|", st.v.abs(), self.speed, "m/s"),
            ("|r|", st.r.abs(), self.pitch_rate, "rad/s"),
            ("|s|", st.s.abs(), self.slot_lengths * slot_length, "m"),
            ("|s_dot|", st.s_dot.abs(), self.slot_speed, "m/s"),
            ("|w1|", st.w1.abs(), self.force, "N"),
        ];
        checks
            .iter()
            .find(|(_, value, limit, _)| value > limit)
            .map(|(name, value, limit, unit)| {
                format!("{name} = {value:.6e} {unit} exceeds {limit:e} {unit}")
            })
    }
}

/// Where and how a run diverged.
#[derive(Clone, Debug, PartialEq)]
pub struct Divergence {
    /// Time of the first bad state, s.
    pub t: f64,
    /// The bad state.
    pub state: State,
    /// What is wrong with it.
    pub reason: String,
}

impl std::fmt::Display for Divergence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let st = self
            .state
            .to_array()
            .iter()
            .zip(State::NAMES)
            .map(|(v, n)| format!("{n}={v:.6e}"))
            .collect::<Vec<_>>()
            .join(" ");
        write!(
            f,
            "diverged at t = {} s: {} (state: {st})",
            self.t, self.reason
        )
    }
}

/// What the plant's end stops did over a run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StopStats {
    /// Impacts of the mass on an end of the slot.
    pub contacts: u64,
    /// Time the mass rested at an end, s.
    pub time_at_stop: f64,
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// `None` when the run reached its end.
    pub divergence: Option<Divergence>,
    /// Time of the last recorded sample, s.
    pub t_end: f64,
    /// Samples recorded.
    pub samples: usize,
    /// End-stop statistics.
    pub stops: StopStats,
}

/// Storage for a waypoint spline's second derivatives.
struct SplineData {
    t: Vec<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    mx: Vec<f64>,
    my: Vec<f64>,
}

impl SplineData {
    fn new(rows: &[[f64; 3]]) -> Self {
        let column = |i: usize| rows.iter().map(|r| r[i]).collect::<Vec<_>>();
        let (t, x, y) = (column(0), column(1), column(2));
        let mut mx = vec![0.0; t.len()];
        let mut my = vec![0.0; t.len()];
        let mut scratch = vec![0.0; t.len()];
        natural_spline_second_derivatives(&t, &x, &mut mx, &mut scratch);
        natural_spline_second_derivatives(&t, &y, &mut my, &mut scratch);
        SplineData { t, x, y, mx, my }
    }

    fn spline(&self) -> Waypoints<'_> {
        Waypoints {
            t: &self.t,
            x: &self.x,
            y: &self.y,
            mx: &self.mx,
            my: &self.my,
        }
    }
}

/// The scenario's reference, one variant per trajectory kind.
enum AnyReference<'a> {
    PaperDive(PaperDive),
    Line(Line),
    Sine(Sine),
    Waypoints(Waypoints<'a>),
}

impl Reference for AnyReference<'_> {
    #[inline]
    fn sample(&self, t: f64) -> RefSample {
        match self {
            AnyReference::PaperDive(r) => r.sample(t),
            AnyReference::Line(r) => r.sample(t),
            AnyReference::Sine(r) => r.sample(t),
            AnyReference::Waypoints(r) => r.sample(t),
        }
    }
}

/// The scenario's controller, one variant per controller kind.
#[allow(clippy::large_enum_variant)] // one per run, on the stack; a box would only add an indirection
enum AnyController<'a> {
    Backstepping(Backstepping),
    OpenLoop(OpenLoop<'a>),
}

impl Controller for AnyController<'_> {
    #[inline]
    fn command(&mut self, t: f64, state: &State, reference: &RefSample) -> Command {
        match self {
            AnyController::Backstepping(c) => c.command(t, state, reference),
            AnyController::OpenLoop(c) => c.command(t, state, reference),
        }
    }
}

/// Why a scenario could not be turned into a closed loop (validation prevents all of these).
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    /// The controller's gains are unusable.
    #[error("controller: {0}")]
    Gains(#[from] mmauv_core::control::GainError),
}

/// Runs `scenario` to its end or to divergence, feeding every sample to `recorder`.
pub fn simulate<R: Recorder>(scenario: &Scenario, recorder: &mut R) -> Result<Outcome, SetupError> {
    let plant = Plant {
        model: Model::new(scenario.model),
        thruster: scenario.thruster,
        end_stops: scenario.end_stops.then_some(EndStops {
            restitution: scenario.restitution,
        }),
    };
    let spline = match &scenario.trajectory {
        Trajectory::Waypoints(rows) => Some(SplineData::new(rows)),
        _ => None,
    };
    let reference = match (&scenario.trajectory, &spline) {
        (Trajectory::PaperDive(r), _) => AnyReference::PaperDive(*r),
        (Trajectory::Line(r), _) => AnyReference::Line(*r),
        (Trajectory::Sine(r), _) => AnyReference::Sine(*r),
        (Trajectory::Waypoints(_), Some(data)) => AnyReference::Waypoints(data.spline()),
        (Trajectory::Waypoints(_), None) => unreachable!("spline data is built for waypoints"),
    };
    let mut controller = match &scenario.controller {
        ControllerSpec::Backstepping(b) => AnyController::Backstepping(Backstepping::new(
            Model::new(scenario.model.perturbed(&b.model_error)),
            b.gains,
            b.alpha_dot,
        )?),
        ControllerSpec::OpenLoop(OpenLoopSpec::Constant { thrust, w1c }) => {
            AnyController::OpenLoop(OpenLoop {
                schedule: InputSchedule::Constant {
                    thrust: *thrust,
                    w1c: *w1c,
                },
            })
        }
        ControllerSpec::OpenLoop(OpenLoopSpec::Table(rows)) => AnyController::OpenLoop(OpenLoop {
            schedule: InputSchedule::Table(rows),
        }),
    };
    let env = ScenarioEnvironment::new(scenario);
    Ok(run_loop(
        &plant,
        &mut controller,
        &reference,
        &env,
        scenario,
        recorder,
    ))
}

/// One channel of the scenario's environment: deterministic terms and drawn noise paths.
struct Channel {
    fixed: Vec<DisturbanceTerm>,
    random: Vec<Path>,
}

impl Channel {
    fn new(terms: &[Term], duration: f64, seed: u64, channel: u64) -> Self {
        let mut fixed = Vec::new();
        let mut random = Vec::new();
        for (i, term) in terms.iter().enumerate() {
            match term {
                Term::Fixed(t) => fixed.push(*t),
                Term::GaussMarkov(g) => random.push(g.draw(
                    duration,
                    noise::mix(noise::mix(seed) ^ (channel << 32) ^ i as u64),
                )),
            }
        }
        Channel { fixed, random }
    }

    #[inline(always)]
    fn at(&self, t: f64) -> f64 {
        let fixed: f64 = self.fixed.iter().map(|term| term.value(t)).sum();
        fixed + self.random.iter().map(|p| p.at(t)).sum::<f64>()
    }
}

/// The scenario's disturbance and current (what the controller never sees).
struct ScenarioEnvironment {
    tau: [Channel; 3],
    current: [Channel; 2],
}

impl ScenarioEnvironment {
    fn new(s: &Scenario) -> Self {
        let (d, c) = (&s.disturbance, &s.current);
        let (t, seed) = (s.simulation.duration, s.simulation.seed);
        let tau = [
            Channel::new(&d.surge, t, seed, 0),
            Channel::new(&d.heave, t, seed, 1),
            Channel::new(&d.pitch, t, seed, 2),
        ];
        let current = [
            Channel::new(&c.x, t, seed, 3),
            Channel::new(&c.y, t, seed, 4),
        ];
        ScenarioEnvironment { tau, current }
    }
}

impl Environment for ScenarioEnvironment {
    #[inline(always)]
    fn sample(&self, t: f64) -> EnvSample {
        EnvSample {
            tau: [self.tau[0].at(t), self.tau[1].at(t), self.tau[2].at(t)],
            current: [self.current[0].at(t), self.current[1].at(t)],
        }
    }
}

/// The closed loop of READING-NOTES 8.
fn run_loop<C: Controller, F: Reference, E: Environment, R: Recorder>(
    plant: &Plant,
    controller: &mut C,
    reference: &F,
    env: &E,
    scenario: &Scenario,
    recorder: &mut R,
) -> Outcome {
    let sim = &scenario.simulation;
    let h = sim.step;
    let substeps = sim.substeps();
    let periods = sim.periods();
    let limits = Limits::default();
    let slot_length = scenario.model.moving_mass.slot_length;
    let mut state = scenario.initial;
    let mut contact = SlotContact::Free;
    let mut stops = StopStats::default();
    let mut t_end = 0.0;
    for k in 0..=periods {
        let first_step = k * substeps;
        let t = first_step as f64 * h;
        let rf = reference.sample(t);
        let command = controller.command(t, &state, &rf);
        let applied = PlantInput {
            thrust: plant.saturate_thrust(command.thrust),
            w1c: command.w1c,
        };
        recorder.record(&Sample {
            t,
            state,
            reference: rf,
            command,
            applied,
            contact,
        });
        t_end = t;
        if k == periods {
            break;
        }
        for j in 0..substeps {
            let step = first_step + j;
            let report = plant.step(&mut state, &mut contact, &applied, env, step as f64 * h, h);
            stops.contacts += u64::from(report.contacts);
            stops.time_at_stop += report.time_at_stop;
            if let Some(reason) = limits.violation(&state, slot_length) {
                return Outcome {
                    divergence: Some(Divergence {
                        t: (step + 1) as f64 * h,
                        state,
                        reason,
                    }),
                    t_end,
                    samples: k + 1,
                    stops,
                };
            }
        }
    }
    Outcome {
        divergence: None,
        t_end,
        samples: periods + 1,
        stops,
    }
}
