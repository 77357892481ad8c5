//! Simulation runs: a [`Scenario`] turned into a closed loop of `mmauv-core` parts.
//!
//! [`Simulation`] is the steppable closed loop (`docs/model.md` §7): at each control sample
//! `t_k = k n h` (`n` RK4 steps of `h` per control period; times are computed as `index * h`,
//! never accumulated) the reference is sampled, the controller asked for a [`Command`] (or a
//! command given from outside: a controller written elsewhere, or Python), the sample handed to
//! a [`Recorder`], and the plant advanced `n` RK4 steps with the command held
//! ([`Simulation::advance`]). [`Simulation::run`] is that loop to the end; the last sample, at
//! `t = duration`, is recorded with the command the controller would give there.
//!
//! After every RK4 step the state is checked ([`Limits`]); a non-finite or impossible state
//! stops the run with a [`Divergence`] naming the time and the state, and what was recorded until
//! then is kept.

use mmauv_core::{
    Command, Controller, PitchTrig, PlantInput, RefSample, Reference, Signal, SlotContact, State,
};

pub use crate::base::SetupError;
use crate::base::{Limits, TimeStamps};
use crate::environment::ScenarioEnvironment;
use crate::plants::Stepper;
use crate::scenario::Scenario;

/// [`crate::base::step_time`], by the name the batch engine's tests still use.
#[doc(hidden)]
pub use crate::base::step_time;

/// Everything known at one control sample.
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a> {
    /// Time stamp, s: the sample's time as the decimal it is (`0.3`, not the
    /// `0.30000000000000004` that `3 * 0.1` computes; see [`TimeStamps`]).
    pub t: f64,
    /// Measured state.
    pub state: State,
    /// Reference at `t`.
    pub reference: RefSample,
    /// Body-frame tracking error `e_q = R^T (q - q_d)`, m.
    pub e_q: [f64; 2],
    /// The command (thrust before saturation).
    pub command: Command,
    /// What the actuators apply over the coming period (thrust saturated).
    pub applied: PlantInput,
    /// Slot contact at `t`.
    pub contact: SlotContact,
    /// Impacts of the mass on the ends of its slot from the start to `t`.
    pub contacts: u64,
    /// The controller's signals ([`RunInfo::signals`]) at this sample when the recorder asked
    /// for them ([`Recorder::wants_signals`]), NaN when the command did not come from the
    /// scenario's controller; empty otherwise.
    pub signals: &'a [f64],
}

impl Sample<'_> {
    /// Inertial tracking errors `q - q_d`, m.
    #[inline]
    pub fn inertial_error(&self) -> [f64; 2] {
        [
            self.state.x - self.reference.q[0],
            self.state.y - self.reference.q[1],
        ]
    }
}

/// What a run will record, told to a [`Recorder`] before its first sample.
#[derive(Clone, Copy, Debug)]
pub struct RunInfo<'a> {
    /// The controller's signals, in the order of [`Sample::signals`].
    pub signals: &'a [Signal],
    /// The samples the run has when it reaches its end.
    pub samples: usize,
}

/// Receives every control sample of a run. `()` records nothing and costs nothing.
pub trait Recorder {
    /// Called once before the first sample.
    fn start(&mut self, _run: &RunInfo) {}

    /// True when samples must carry the controller's signals (they are read from the
    /// controller only then).
    fn wants_signals(&self) -> bool {
        false
    }

    /// Called once per control sample, in time order.
    fn record(&mut self, sample: &Sample);
}

impl Recorder for () {
    #[inline(always)]
    fn record(&mut self, _sample: &Sample) {}
}

impl<A: Recorder, B: Recorder> Recorder for (A, B) {
    fn start(&mut self, run: &RunInfo) {
        self.0.start(run);
        self.1.start(run);
    }

    #[inline(always)]
    fn wants_signals(&self) -> bool {
        self.0.wants_signals() || self.1.wants_signals()
    }

    #[inline(always)]
    fn record(&mut self, sample: &Sample) {
        self.0.record(sample);
        self.1.record(sample);
    }
}

impl<A: Recorder, B: Recorder, C: Recorder> Recorder for (A, B, C) {
    fn start(&mut self, run: &RunInfo) {
        self.0.start(run);
        self.1.start(run);
        self.2.start(run);
    }

    #[inline(always)]
    fn wants_signals(&self) -> bool {
        self.0.wants_signals() || self.1.wants_signals() || self.2.wants_signals()
    }

    #[inline(always)]
    fn record(&mut self, sample: &Sample) {
        self.0.record(sample);
        self.1.record(sample);
        self.2.record(sample);
    }
}

/// `None` records nothing (a recorder that is optional at run time).
impl<R: Recorder> Recorder for Option<R> {
    fn start(&mut self, run: &RunInfo) {
        if let Some(r) = self {
            r.start(run);
        }
    }

    #[inline(always)]
    fn wants_signals(&self) -> bool {
        self.as_ref().is_some_and(R::wants_signals)
    }

    #[inline(always)]
    fn record(&mut self, sample: &Sample) {
        if let Some(r) = self {
            r.record(sample);
        }
    }
}

impl<R: Recorder + ?Sized> Recorder for &mut R {
    fn start(&mut self, run: &RunInfo) {
        (**self).start(run);
    }

    #[inline(always)]
    fn wants_signals(&self) -> bool {
        (**self).wants_signals()
    }

    #[inline(always)]
    fn record(&mut self, sample: &Sample) {
        (**self).record(sample);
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

impl std::error::Error for Divergence {}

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
    /// The controller's counters ([`Controller::counters`]) at the end.
    pub counters: Vec<(&'static str, u64)>,
}

/// A scenario's closed loop, advanced one control period at a time.
pub struct Simulation {
    plant: Box<dyn Stepper>,
    controller: Box<dyn Controller + Send>,
    reference: Box<dyn Reference + Send>,
    env: ScenarioEnvironment,
    limits: Limits,
    h: f64,
    substeps: usize,
    periods: usize,
    /// Index of the current control sample.
    k: usize,
    /// The reference at the current sample.
    current: RefSample,
    state: State,
    /// `sin` and `cos` of the state's pitch angle: computed once per sample for the controller,
    /// the recorded tracking error and the first RK4 stage.
    trig: PitchTrig,
    contact: SlotContact,
    stops: StopStats,
    divergence: Option<Divergence>,
    samples: usize,
    t_end: f64,
    signals: Vec<f64>,
    stamps: TimeStamps,
}

impl std::fmt::Debug for Simulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("t", &self.t())
            .field("state", &self.state)
            .field("contact", &self.contact)
            .field("divergence", &self.divergence)
            .finish_non_exhaustive()
    }
}

impl Simulation {
    /// The closed loop of `scenario` with its own controller, at `t = 0`.
    pub fn new(scenario: &Scenario) -> Result<Self, SetupError> {
        let controller = scenario.controller.build(&scenario.setup())?;
        Ok(Simulation::with_controller(scenario, controller))
    }

    /// The closed loop of `scenario` with another `controller` (a law written outside the
    /// scenario files), at `t = 0`.
    pub fn with_controller(scenario: &Scenario, controller: Box<dyn Controller + Send>) -> Self {
        let sim = &scenario.simulation;
        let reference = scenario.trajectory.build();
        let current = reference.sample(0.0);
        Simulation {
            plant: scenario.plant.build(&scenario.setup()),
            signals: vec![f64::NAN; controller.signals().len()],
            controller,
            reference,
            env: scenario.environment(),
            limits: Limits::default(),
            h: sim.step,
            substeps: sim.substeps(),
            periods: sim.periods(),
            k: 0,
            current,
            state: scenario.initial,
            trig: PitchTrig::of(scenario.initial.theta),
            contact: SlotContact::Free,
            stops: StopStats::default(),
            divergence: None,
            samples: 0,
            t_end: 0.0,
            stamps: TimeStamps::new(sim.step),
        }
    }

    /// Time stamp of the current sample, s ([`TimeStamps`]).
    #[inline]
    pub fn t(&self) -> f64 {
        self.stamps.stamp(self.time())
    }

    /// Time of the current sample as the simulation computes it, `index * h`: what the
    /// reference, the controller and the integrator see.
    #[inline]
    fn time(&self) -> f64 {
        step_time(self.k * self.substeps, self.h)
    }

    /// Index of the current control sample (0 at the start, [`Simulation::periods`] at the end).
    pub fn index(&self) -> usize {
        self.k
    }

    /// Control periods in the run.
    pub fn periods(&self) -> usize {
        self.periods
    }

    /// The state at the current sample.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Where the mass is with respect to the ends of its slot.
    pub fn contact(&self) -> SlotContact {
        self.contact
    }

    /// The reference at the current sample.
    pub fn reference(&self) -> &RefSample {
        &self.current
    }

    /// True at the last sample, or after a divergence: nothing more to advance.
    pub fn finished(&self) -> bool {
        self.k >= self.periods || self.divergence.is_some()
    }

    /// The divergence that stopped the run, if one did.
    pub fn divergence(&self) -> Option<&Divergence> {
        self.divergence.as_ref()
    }

    /// The controller's signals (the names of [`Sample::signals`]).
    pub fn signals(&self) -> &'static [Signal] {
        self.controller.signals()
    }

    /// What the actuators apply for `command`.
    pub fn apply(&self, command: &Command) -> PlantInput {
        self.plant.apply(command)
    }

    /// The scenario's controller's command at the current sample.
    pub fn command(&mut self) -> Command {
        self.controller
            .command_at(self.time(), &self.state, &self.current, &self.trig)
    }

    /// Hands the current sample with `command` to `recorder`. `from_controller` says whether the
    /// command is the scenario controller's (its signals are recorded) or came from outside
    /// (they are NaN).
    pub fn record<R: Recorder + ?Sized>(
        &mut self,
        command: &Command,
        from_controller: bool,
        recorder: &mut R,
    ) {
        let signals: &[f64] = if recorder.wants_signals() {
            if from_controller {
                self.controller.read_signals(&mut self.signals);
            } else {
                self.signals.fill(f64::NAN);
            }
            &self.signals
        } else {
            &[]
        };
        let t = self.t();
        recorder.record(&Sample {
            t,
            state: self.state,
            reference: self.current,
            e_q: self.state.body_error_at(&self.trig, self.current.q),
            command: *command,
            applied: self.plant.apply(command),
            contact: self.contact,
            contacts: self.stops.contacts,
            signals,
        });
        self.samples += 1;
        self.t_end = t;
    }

    /// Advances one control period holding `command` (as the actuators apply it). On a
    /// divergence the state is the first bad one, and the simulation is finished.
    pub fn advance(&mut self, command: &Command) -> Result<(), Divergence> {
        if let Some(d) = &self.divergence {
            return Err(d.clone());
        }
        if self.k >= self.periods {
            return Ok(());
        }
        let applied = self.plant.apply(command);
        let done = self.plant.advance(
            &mut self.state,
            &mut self.contact,
            &applied,
            &self.env,
            self.k * self.substeps,
            self.substeps,
            self.h,
            &self.limits,
            &self.trig,
        );
        self.trig = PitchTrig::of(self.state.theta);
        self.stops.contacts += done.contacts;
        self.stops.time_at_stop += done.time_at_stop;
        if let Some((step, reason)) = done.diverged {
            let d = Divergence {
                t: self.stamps.stamp(step_time(step, self.h)),
                state: self.state,
                reason,
            };
            self.divergence = Some(d.clone());
            return Err(d);
        }
        self.k += 1;
        self.current = self.reference.sample(self.time());
        Ok(())
    }

    /// Tells `recorder` what the run will record ([`Recorder::start`]): what [`Simulation::run`]
    /// does before its first sample, and what a caller driving the loop itself with
    /// [`Simulation::record`] and [`Simulation::advance`] does first.
    pub fn start<R: Recorder + ?Sized>(&self, recorder: &mut R) {
        recorder.start(&RunInfo {
            signals: self.controller.signals(),
            samples: self.periods + 1,
        });
    }

    /// Runs to the end (or to divergence) with the scenario's controller, feeding every sample
    /// to `recorder`.
    pub fn run<R: Recorder + ?Sized>(self, recorder: &mut R) -> Outcome {
        let Ok(outcome) = self.drive(recorder, || None::<std::convert::Infallible>);
        outcome
    }

    /// [`Simulation::run`] that gives up when `stop` says so, asked before each control sample
    /// (a caller watching for Ctrl-C): `None` then. Otherwise the same loop, so the same
    /// records bit for bit.
    pub fn run_until<R: Recorder + ?Sized>(
        self,
        recorder: &mut R,
        mut stop: impl FnMut() -> bool,
    ) -> Option<Outcome> {
        self.drive(recorder, || stop().then_some(())).ok()
    }

    /// The loop of [`Simulation::run`] and [`Simulation::run_until`], written once: `stop`
    /// ends it early with its value.
    fn drive<R: Recorder + ?Sized, E>(
        mut self,
        recorder: &mut R,
        mut stop: impl FnMut() -> Option<E>,
    ) -> Result<Outcome, E> {
        self.start(recorder);
        loop {
            if let Some(e) = stop() {
                return Err(e);
            }
            let command = self.command();
            self.record(&command, true, recorder);
            if self.k >= self.periods || self.advance(&command).is_err() {
                break;
            }
        }
        Ok(self.outcome())
    }

    /// How the run stands: its divergence, last sample, end stops and the controller's counters.
    pub fn outcome(&self) -> Outcome {
        let names = self.controller.counters();
        let mut counts = vec![0; names.len()];
        self.controller.read_counters(&mut counts);
        Outcome {
            divergence: self.divergence.clone(),
            t_end: self.t_end,
            samples: self.samples,
            stops: self.stops,
            counters: names.iter().map(|c| c.name).zip(counts).collect(),
        }
    }
}

/// Runs `scenario` to its end or to divergence, feeding every sample to `recorder`.
pub fn simulate<R: Recorder + ?Sized>(
    scenario: &Scenario,
    recorder: &mut R,
) -> Result<Outcome, SetupError> {
    Ok(Simulation::new(scenario)?.run(recorder))
}
