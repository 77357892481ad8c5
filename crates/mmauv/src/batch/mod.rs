//! The batched campaign engine: a campaign's runs advanced several at a time in SIMD lanes
//! ([`mmauv_core::batch`]), each run's results bit-identical to the same run done alone.
//!
//! # Design
//! Each worker thread of a campaign keeps up to four batches ([`x8::Batch`] or [`x4::Batch`]) of
//! `LANES` slots, one per shape of run ([`LaneShape`]: which plant, which law in which mode,
//! which kinds of disturbance terms), and takes runs from a shared queue. A run whose scenario
//! the lanes can compute ([`Lane::new`]: a plant and a controller whose specs give a model and a
//! law in lanes, [`mmauv_core::kinds`]; constant and sine disturbance terms; still water; the
//! campaign's step and control period) takes a free slot of its shape's batch (waiting for the
//! next control sample when that batch is full); any other run, or one of a fifth shape while
//! four batches hold runs, is done at once on the scalar path ([`crate::sim::Simulation`]), by
//! the same worker, which counts why ([`Counts::why`]: the CLI prints the reasons). A slot
//! whose run ends (its duration reached, or diverged) is filled with the next run at the next
//! control sample, so that runs of different lengths, or that diverge early, never hold the
//! others back; slots
//! left empty at the end of the queue compute a copy of a live lane and their results are
//! dropped.
//!
//! The worker runs in the instruction set its [`Isa`] picks ([`work`]), on the lanes that fit
//! it ([`Isa::run_wide`]): eight runs in one 512-bit register per vector on AVX-512, four in one
//! 256-bit register on AVX2, four in two 128-bit registers on the target's baseline (SSE2 on
//! x86-64). `engine.rs` is written once and compiled for each width (the modules [`x4`] and
//! [`x8`], with the lane code and the metrics in lanes of that width); the batch is generic
//! over the instruction set, and each [`x4::Batch::tick`] is compiled for it
//! (`Simd::vectorize`, everything on vectors inlined into it). The same binary runs anywhere
//! and uses the best it can; the results are the same in all of them.
//!
//! The runs' states, current reference samples and [`Metrics`] live in the vectors while the
//! slots stay the same: each run's are loaded when the slots are filled and stored back before
//! they change (a run finishes, or one is put in). At every control sample of the batch:
//! 1. the controllers, in lanes ([`mmauv_core::kinds::AnyLaw::command`]), and the actuators'
//!    saturations ([`Plant::apply`]);
//! 2. the sample is recorded as [`crate::sim::Simulation::record`] does: its time stamp and
//!    [`Metrics`] in lanes (the stamps of [`crate::base::TimeStamps`], `MetricsLanes`), the
//!    envelope ([`EnvelopeRecorder`]) lane by lane; a run at its last sample is finished;
//! 3. each RK4 step of the control period in lanes ([`mmauv_core::rk4_in`] of the lanes'
//!    [`mmauv_core::kinds::AnyModel`], each lane in its own
//!    slot mode), and the divergence check on its end state ([`Limits::admits`]). A lane whose
//!    step meets no end of the slot, free or without end stops, and stays within the limits
//!    ends at that state, in lanes. The others (2.7% of the steps of `paper-robustness-mc`) take
//!    the rest of [`mmauv_core::Plant::step`] lane by lane, given that first RK4 step
//!    ([`mmauv_core::Plant::step_from`], the scalar code: the impact located when the step
//!    would carry the mass past an end of its slot, a mass resting at an end held or
//!    released), and the scalar check and the divergence's record;
//! 4. the next sample's reference: in lanes when every lane's has the same closed form
//!    ([`mmauv_core::kinds::AnyPath`]), else lane by lane (the waypoints' spline, a mix).
//!
//! Everything a lane computes is the scalar path's arithmetic in the scalar path's order, the
//! same generic code (see [`mmauv_core::batch`]), and the bookkeeping around it (times as `index * h`, the end-stop
//! statistics summed per period then per run, the divergence's time and message) is the scalar
//! path's too; `tests/it/batch.rs` compares every record with the scalar path's.

use std::sync::Mutex;

use mmauv_core::batch::{Isa, MAX_TERMS, OnWidths, Simd};
use mmauv_core::kinds::Shape;
use mmauv_core::{
    AnyLaw, AnyModel, AnyPath, DisturbanceTerm, Dynamics, InLanes, Plant, PlantInput, RefSample,
    Reference, SlotContact, State,
};

use crate::base::{Limits, TimeStamps, step_time};
use crate::environment::{ScenarioEnvironment, Term};
use crate::metrics::Metrics;
use crate::plants;
use crate::record::{EnvelopeRecorder, RunRecord};
use crate::scenario::Scenario;
use crate::sim::{Divergence, Outcome, StopStats};

/// The engine for one number of lanes ([`mmauv_core::batch::x4`], [`mmauv_core::batch::x8`]):
/// `engine.rs` compiled once per width, with that width's lane code and metrics in lanes.
macro_rules! width {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[path = "."]
        // The same files in each width's module, on purpose.
        #[allow(clippy::duplicate_mod)]
        pub mod $name {
            use crate::metrics::$name::{MetricsLanes, SampleLanes};
            use mmauv_core::batch::$name as width;

            mod engine;
            pub use engine::Batch;
            pub(super) use engine::work;
        }
    };
}

width!(
    /// Four runs at a time (AVX2, the baseline).
    x4
);
width!(
    /// Eight runs at a time (AVX-512).
    x8
);

/// The RK4 step and the RK4 steps per control period every lane of a batch shares (a run with
/// others goes to the scalar path).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// RK4 step `h`, s.
    pub step: f64,
    /// RK4 steps per control period.
    pub substeps: usize,
}

impl Timing {
    /// The timing of `s`.
    pub fn of(s: &Scenario) -> Self {
        Timing {
            step: s.simulation.step,
            substeps: s.simulation.substeps(),
        }
    }
}

/// One run in a slot of a batch: everything the scalar [`crate::sim::Simulation`] keeps, with
/// the plant and environment kept for the steps the lanes hand back to the scalar code.
pub struct Lane<'t> {
    i: u64,
    values: Vec<serde_json::Value>,
    shape: LaneShape,
    controller: Box<dyn InLanes>,
    terms: [Vec<DisturbanceTerm>; 3],
    plant: Plant<AnyModel>,
    env: ScenarioEnvironment,
    reference: Box<dyn Reference + Send>,
    /// The reference, when the lanes can sample it.
    path: Option<AnyPath>,
    recorders: (Metrics, EnvelopeRecorder<'t>),
    limits: Limits,
    slot_length: f64,
    h: f64,
    substeps: usize,
    periods: usize,
    k: usize,
    /// The current reference sample and the state: while the batch's vectors live, theirs are
    /// the run's, and these are stored back before the slots change.
    current: RefSample,
    state: State,
    contact: SlotContact,
    stops: StopStats,
    samples: usize,
    t_end: f64,
    stamps: TimeStamps,
    divergence: Option<Divergence>,
}

impl<'t> Lane<'t> {
    /// Run `i` of scenario `s` in lanes of `timing`, or why the lanes cannot compute it (it
    /// then runs on the scalar path), with its values back.
    pub fn new(
        i: u64,
        values: Vec<serde_json::Value>,
        s: &Scenario,
        timing: Timing,
        times: &'t [f64],
    ) -> Result<Self, (Vec<serde_json::Value>, String)> {
        let setup = s.setup();
        let Some(dynamics) = s.plant.lanes(&setup) else {
            let kind = s.plant.kind();
            return Err((
                values,
                format!("a plant (`{kind}`) without a model in lanes"),
            ));
        };
        let Some(controller) = s.controller.lanes(&setup) else {
            let kind = s.controller.kind();
            return Err((
                values,
                format!("a controller (`{kind}`) without a law in lanes"),
            ));
        };
        let terms = match lane_terms(s) {
            Ok(terms) => terms,
            Err(reason) => return Err((values, reason.into())),
        };
        if Timing::of(s) != timing {
            return Err((values, "a step or control period of its own".into()));
        }
        let reference = s.trajectory.build();
        let current = reference.sample(0.0);
        Ok(Lane {
            i,
            values,
            shape: LaneShape::of(&dynamics, &controller.law(), &terms),
            controller,
            terms,
            plant: plants::plant(&setup, dynamics),
            env: s.environment(),
            reference,
            path: s.trajectory.lanes(),
            recorders: (Metrics::new(s), EnvelopeRecorder::new(times)),
            limits: Limits::default(),
            slot_length: 2.0 * dynamics.half_slot(),
            h: s.simulation.step,
            substeps: s.simulation.substeps(),
            periods: s.simulation.periods(),
            k: 0,
            current,
            state: s.initial,
            contact: SlotContact::Free,
            stops: StopStats::default(),
            samples: 0,
            t_end: 0.0,
            stamps: TimeStamps::new(s.simulation.step),
            divergence: None,
        })
    }

    /// `Simulation::time`: the current sample's time as computed, `index * h`.
    #[inline]
    fn time(&self) -> f64 {
        step_time(self.k * self.substeps, self.h)
    }

    /// The rest of `Simulation::record` of the current sample, at time stamp `t` with errors
    /// `x - x_d`, `y - y_d` of `error`, after its [`Metrics`] were recorded in lanes.
    #[inline(always)]
    fn record(&mut self, t: f64, error: impl Fn() -> [f64; 2]) {
        self.recorders.1.record_error(t, error);
        self.samples += 1;
        self.t_end = t;
    }

    /// The rest of `Plant::step` after its first RK4 step `next` (from `self.state` in
    /// `self.contact`, computed in lanes: `Plant::step_from`), and the divergence check after
    /// the step: `false` when the run diverged. `next_admitted` is [`Limits::admits`] of
    /// `next`, computed in lanes: the step's state when it met no end of the slot.
    #[inline(always)]
    fn after_step(
        &mut self,
        next: State,
        next_admitted: bool,
        input: &PlantInput,
        step: usize,
        period: &mut StopStats,
    ) -> bool {
        let t = step_time(step, self.h);
        let report = self.plant.step_from(
            &mut self.state,
            &mut self.contact,
            input,
            &self.env,
            t,
            self.h,
            next,
        );
        period.contacts += u64::from(report.contacts);
        period.time_at_stop += report.time_at_stop;
        // Without an impact, `step_from` ends at `next` itself.
        let admitted = if report.contacts == 0 {
            debug_assert_eq!(
                self.state.to_array().map(f64::to_bits),
                next.to_array().map(f64::to_bits)
            );
            next_admitted
        } else {
            self.limits.admits(&self.state, self.slot_length)
        };
        if admitted {
            return true;
        }
        let reason = self
            .limits
            .violation(&self.state, self.slot_length)
            .unwrap_or_default();
        self.divergence = Some(Divergence {
            t: self.stamps.stamp(step_time(step + 1, self.h)),
            state: self.state,
            reason,
        });
        false
    }

    /// The run's record, once it has ended.
    fn finish(self) -> RunRecord {
        let outcome = Outcome {
            divergence: self.divergence,
            t_end: self.t_end,
            samples: self.samples,
            stops: self.stops,
            counters: {
                let names = self.controller.counters();
                let mut counts = vec![0; names.len()];
                self.controller.read_counters(&mut counts);
                names.iter().map(|c| c.name).zip(counts).collect()
            },
        };
        let (metrics, envelope) = self.recorders;
        RunRecord::of_run(self.i, self.values, &metrics, &outcome, envelope.bins)
    }
}

/// The scenario's disturbance as the lanes take it: constant and sine terms only, at most
/// [`MAX_TERMS`] per channel, and no current; else why not.
fn lane_terms(s: &Scenario) -> Result<[Vec<DisturbanceTerm>; 3], &'static str> {
    let (d, c) = (&s.disturbance, &s.current);
    if !c.x.is_empty() || !c.y.is_empty() {
        return Err("a water current");
    }
    let fixed = |terms: &[Term]| -> Result<Vec<DisturbanceTerm>, &'static str> {
        if terms.len() > MAX_TERMS {
            return Err("more than 4 terms in a disturbance channel");
        }
        terms
            .iter()
            .map(|t| match t {
                Term::Fixed(f) => Ok(*f),
                Term::GaussMarkov(_) => Err("a Gauss-Markov disturbance term"),
            })
            .collect()
    };
    Ok([fixed(&d.surge)?, fixed(&d.heave)?, fixed(&d.pitch)?])
}

/// What runs must share to share a batch: their plant's and their controller's law's variant
/// and mode (the `alpha_dot` mode, the servo law), and the kinds of their disturbance terms in
/// their places.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LaneShape {
    plant: Shape,
    law: Shape,
    terms: [Vec<u8>; 3],
}

impl LaneShape {
    fn of(plant: &AnyModel, law: &AnyLaw, terms: &[Vec<DisturbanceTerm>; 3]) -> Self {
        let kind = |t: &DisturbanceTerm| match t {
            DisturbanceTerm::Constant { .. } => 0,
            DisturbanceTerm::Sine { .. } => 1,
        };
        LaneShape {
            plant: plant.shape(),
            law: law.shape(),
            terms: terms.each_ref().map(|c| c.iter().map(kind).collect()),
        }
    }
}
/// What one worker did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// Runs done in SIMD lanes.
    pub lanes: u64,
    /// Runs done on the scalar path.
    pub scalar: u64,
    /// Why runs were done on the scalar path, and how many for each reason (none for the
    /// scalar engine, which was asked for).
    pub why: std::collections::BTreeMap<String, u64>,
}

impl Counts {
    /// One more run on the scalar path, for `reason`.
    pub fn fell_back(&mut self, reason: String) {
        self.scalar += 1;
        *self.why.entry(reason).or_default() += 1;
    }
}

/// One worker's part of a campaign, for [`work`].
pub struct Worker<'a> {
    /// The step and period every lane shares.
    pub timing: Timing,
    /// The envelope's times.
    pub times: &'a [f64],
    /// The next run index (`None`: no more, or stop).
    pub next: &'a mut dyn FnMut() -> Option<u64>,
    /// Run `i`'s drawn values and scenario.
    pub prepare: &'a dyn Fn(u64) -> (Vec<serde_json::Value>, Result<Scenario, String>),
    /// Runs one on the scalar path.
    pub scalar: &'a dyn Fn(u64, Vec<serde_json::Value>, Result<Scenario, String>) -> RunRecord,
    /// Takes each finished record.
    pub done: &'a mut dyn FnMut(RunRecord),
}

/// Runs the queue's runs in one worker, in SIMD lanes of instruction set `isa` (eight at a
/// time on AVX-512, four elsewhere: [`Isa::run_wide`]), the runs the lanes cannot compute on
/// the scalar path.
pub fn work(isa: Isa, worker: Worker<'_>) -> Counts {
    isa.run_wide(worker)
}

impl OnWidths for Worker<'_> {
    type Output = Counts;

    fn x4<S: Simd>(self, simd: S) -> Counts {
        x4::work(simd, self)
    }

    fn x8<S: Simd>(self, simd: S) -> Counts {
        x8::work(simd, self)
    }
}

/// Counts summed over workers.
#[derive(Debug, Default)]
pub struct Tally(Mutex<Counts>);

impl Tally {
    /// Adds a worker's counts.
    pub fn add(&self, c: Counts) {
        let mut t = self.0.lock().unwrap_or_else(|e| e.into_inner());
        t.lanes += c.lanes;
        t.scalar += c.scalar;
        for (reason, n) in c.why {
            *t.why.entry(reason).or_default() += n;
        }
    }

    /// The sum.
    pub fn total(&self) -> Counts {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }
}

/// Runs the test function `$f::<S>(simd)` in every instruction set [`Isa`] offers on this CPU.
#[cfg(test)]
macro_rules! on_every_isa {
    ($f:ident) => {{
        struct Op;
        impl mmauv_core::batch::OnLanes for Op {
            type Output = ();
            fn run<S: mmauv_core::batch::Simd>(self, simd: S) {
                $f(simd)
            }
        }
        mmauv_core::batch::Isa::Best.run(Op);
        mmauv_core::batch::Isa::Avx2.run(Op);
        mmauv_core::batch::Isa::Baseline.run(Op);
    }};
}
#[cfg(test)]
pub(crate) use on_every_isa;
