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

use crate::environment::ScenarioEnvironment;
use crate::plants::Stepper;
use crate::scenario::Scenario;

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

/// Time stamps that read back as the decimals they are.
///
/// The simulation computes a sample's time as `index * h` (never accumulated), and that is the
/// time the reference, the controller and the integrator see: `3 * 0.1` is
/// `0.30000000000000004` in binary floating point. What is recorded and printed is that time
/// rounded to the decimals of the step `h` (here one): `0.3`, the double nearest the decimal
/// `3 x 0.1`, so that `t == 0.3` holds where a user expects it. The two differ by at most an ulp
/// or two; nothing simulated changes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeStamps {
    /// `10^d`, with `d` the decimals of the step; `None` when the step has too many (more than
    /// 15) for the rounding to be exact, and times are then kept as computed.
    scale: Option<f64>,
}

impl TimeStamps {
    /// Stamps for a step of `h` seconds.
    pub fn new(h: f64) -> Self {
        TimeStamps {
            scale: decimals(h)
                .filter(|d| *d <= 15)
                .map(|d| libm::pow(10.0, d as f64)),
        }
    }

    /// The stamp of the computed time `t`.
    #[inline]
    pub fn stamp(&self, t: f64) -> f64 {
        match self.scale {
            Some(scale) => {
                let n = t * scale;
                // `round(n) / scale` of two exact doubles is correctly rounded: the double
                // nearest the decimal, as long as `round(n)` is an exact integer.
                if n.abs() < 9.0e15 {
                    round(n) / scale
                } else {
                    t
                }
            }
            None => t,
        }
    }

    /// The scale of the stamps (`10^d` for a step of `d` decimals), if any; for the stamps
    /// computed in lanes ([`crate::batch`]).
    pub(crate) fn scale(&self) -> Option<f64> {
        self.scale
    }
}

/// The time of step `index` of a run with RK4 step `h`, `index * h`: how every part of a run
/// computes its times (not by summing steps, so that they do not drift).
#[inline(always)]
pub fn step_time(index: usize, h: f64) -> f64 {
    step_index(index) * h
}

/// Step `index` as the `f64` that [`step_time`] multiplies by the step: exact for any index
/// of a run (below 2^53).
#[inline(always)]
pub fn step_index(index: usize) -> f64 {
    // `usize as f64` is a sequence of instructions on x86-64 (it has no unsigned conversion
    // before AVX-512); `i64 as f64` is one, and the same value for any index below 2^63.
    debug_assert!(i64::try_from(index).is_ok());
    #[allow(clippy::cast_possible_wrap)] // an index of a run's steps is far below 2^63
    let i = index as i64;
    i as f64
}

/// `x.round()` (half away from zero) for `|x| < 9e15`, without the library call that
/// `f64::round` is on the x86-64 baseline (about 24 instructions of every control sample).
/// `x - trunc(x)` is exact, and so is the integer `trunc(x) +- 1`.
#[inline(always)]
fn round(x: f64) -> f64 {
    debug_assert!(x.abs() < 9.0e15);
    #[allow(clippy::cast_possible_truncation)] // |x| < 9e15 fits an i64 exactly
    let whole = x as i64 as f64;
    let frac = x - whole;
    let n = if frac >= 0.5 {
        whole + 1.0
    } else if frac <= -0.5 {
        whole - 1.0
    } else {
        whole
    };
    // `-0.3` rounds to `-0.0`, as `f64::round` has it (`whole` is `+0.0` there).
    n.copysign(x)
}

/// The decimals of the shortest decimal that reads back as `h` (`0.1` -> 1, `0.025` -> 3,
/// `1e-5` -> 5, `2.0` -> 0).
fn decimals(h: f64) -> Option<u32> {
    if !h.is_finite() {
        return None;
    }
    let mut buf = ryu::Buffer::new();
    let text = buf.format_finite(h);
    let (mantissa, exponent) = match text.split_once(['e', 'E']) {
        Some((m, e)) => (m, e.parse::<i32>().ok()?),
        None => (text, 0),
    };
    let after_point = mantissa
        .split_once('.')
        .map_or(0, |(_, f)| f.trim_end_matches('0').len() as i32);
    u32::try_from((after_point - exponent).max(0)).ok()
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
    /// True when `st` is a state a vehicle can be in: exactly when [`Limits::violation`] is
    /// `None`, checked without building its message (the check after every RK4 step).
    #[inline(always)]
    pub fn admits(&self, st: &State, slot_length: f64) -> bool {
        // `a <= b` is false for a NaN, and an infinity exceeds every finite limit, so this is
        // "finite and within the limits" (the limits are finite or infinite, never NaN).
        let within = |value: f64, limit: f64| value.abs() <= limit && value.is_finite();
        within(st.x, self.position)
            & within(st.y, self.position)
            & st.theta.is_finite()
            & within(st.u, self.speed)
            & within(st.v, self.speed)
            & within(st.r, self.pitch_rate)
            & within(st.s, self.slot_lengths * slot_length)
            & within(st.s_dot, self.slot_speed)
            & within(st.w1, self.force)
    }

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

/// Why a scenario could not be turned into a closed loop (validation prevents all of these).
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    /// The controller's gains are unusable.
    #[error("controller: {0}")]
    Gains(#[from] mmauv_core::control::GainError),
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
        let controller = scenario.controller.build(scenario)?;
        Ok(Simulation::with_controller(scenario, controller))
    }

    /// The closed loop of `scenario` with another `controller` (a law written outside the
    /// scenario files), at `t = 0`.
    pub fn with_controller(scenario: &Scenario, controller: Box<dyn Controller + Send>) -> Self {
        let sim = &scenario.simulation;
        let reference = scenario.trajectory.build();
        let current = reference.sample(0.0);
        Simulation {
            plant: scenario.plant.build(scenario),
            signals: vec![f64::NAN; controller.signals().len()],
            controller,
            reference,
            env: ScenarioEnvironment::new(scenario),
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The stamps' rounding is `f64::round`, bit for bit, over its whole range: halves, the
    /// doubles next to them, signed zeros, and every magnitude up to the limit.
    #[test]
    fn round_is_f64_round() {
        let mut xs = vec![
            0.0, -0.0, 0.3, -0.3, 0.5, -0.5, 1.5, -2.5, 8.99e15, -8.99e15,
        ];
        for k in -2000..2000_i32 {
            let half = f64::from(k) + 0.5;
            xs.extend([half, half.next_up(), half.next_down()]);
        }
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        for i in 0..100_000_u32 {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let u = (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            xs.push(u * 2f64.powi((i % 54) as i32));
        }
        for x in xs.into_iter().filter(|x| x.abs() < 9.0e15) {
            assert_eq!(round(x).to_bits(), x.round().to_bits(), "round({x:e})");
        }
    }

    #[test]
    fn time_stamps_read_back_as_the_decimals_they_are() {
        assert_eq!(decimals(0.1), Some(1));
        assert_eq!(decimals(0.025), Some(3));
        assert_eq!(decimals(1e-5), Some(5));
        assert_eq!(decimals(2.0), Some(0));
        assert_eq!(decimals(1.5e-7), Some(8));
        let s = TimeStamps::new(0.1);
        assert_ne!(3.0 * 0.1, 0.3);
        assert_eq!(s.stamp(3.0 * 0.1), 0.3);
        assert_eq!(s.stamp(39.0 * 0.1), 3.9);
        for k in 0..20_000u32 {
            let t = f64::from(k) * 0.1;
            let stamp = s.stamp(t);
            // The stamp is the double nearest the decimal k/10, within an ulp or two of t.
            assert_eq!(
                stamp,
                format!("{}.{}", k / 10, k % 10).parse::<f64>().unwrap()
            );
            assert!((stamp - t).abs() <= 2.0 * f64::EPSILON * t.max(1.0), "{k}");
        }
        let s = TimeStamps::new(0.05);
        assert_eq!(s.stamp(7.0 * 0.05), 0.35);
        // A step with too many decimals keeps the computed times.
        let odd = TimeStamps::new(1.0 / 3.0);
        assert_eq!(odd.stamp(7.0 * (1.0 / 3.0)), 7.0 * (1.0 / 3.0));
    }
}
