//! Plant kinds: what `vehicle.model` can name, one home per model (its spec, reader, checks,
//! writer and builder). Adding a model is its [`mmauv_core::Dynamics`] in `mmauv-core`, its
//! module here and one line in [`KINDS`].
//!
//! - [`paper`]: the paper's model (the default).
//! - [`rigid_body`]: the first-principles model.
//!
//! The keys every model shares (`[vehicle]` masses and damping, `[moving_mass]`, `[thruster]`,
//! end stops) are read by [`crate::scenario`]; a kind reads only its own. Its builder returns a
//! [`Stepper`]: `mmauv-core`'s integrator ([`Plant::step`]) over the model, monomorphised, that
//! the simulation drives one control period at a time.

pub mod paper;
pub mod rigid_body;

use std::any::Any;
use std::fmt::Debug;
use std::sync::Arc;

use mmauv_core::{AnyModel, Command, Dynamics, PitchTrig, Plant, PlantInput, SlotContact, State};
use toml::Table;

use crate::base::{CheckContext, Limits, Setup};
use crate::environment::ScenarioEnvironment;
use crate::input::reader::{Diagnostics, Section};

/// A vehicle model, as scenario files name it.
pub trait PlantKind: Sync {
    /// The `vehicle.model` name.
    fn name(&self) -> &'static str;
    /// One line on what it is.
    fn description(&self) -> &'static str;
    /// What the number at `key` of its own keys of `[vehicle]` is (`"a mass, kg"`; an array's, for its
    /// items), as the kind's reader declares it; `None` for any other key.
    fn meaning(&self, _key: &str) -> Option<&'static str> {
        None
    }
    /// Reads the model's own keys of `[vehicle]` (its `model` is read already).
    fn read(&self, sec: &mut Section, d: &mut Diagnostics) -> Arc<dyn PlantSpec>;
}

/// A vehicle model as a scenario specifies it.
pub trait PlantSpec: Debug + Send + Sync + 'static {
    /// The kind's name.
    fn kind(&self) -> &'static str;
    /// Checks against the rest of the scenario.
    fn check(&self, _cx: &CheckContext, _d: &mut Diagnostics) {}
    /// Writes the model's own keys into the resolved `[vehicle]` table (after `model`).
    fn write(&self, _table: &mut Table) {}
    /// The plant, ready to run.
    fn build(&self, setup: &Setup) -> Box<dyn Stepper>;
    /// The model as the batched campaign engine ([`crate::batch`]) computes it in SIMD lanes
    /// ([`mmauv_core::kinds`]). Kinds without one (`None`, the default) run on the scalar path.
    fn lanes(&self, _setup: &Setup) -> Option<AnyModel> {
        None
    }
    /// The spec as `Any`, to reach the kind's own type.
    fn as_any(&self) -> &dyn Any;
}

/// The kind a scenario gets when it names none.
pub const DEFAULT: &str = "paper";

/// Every plant kind.
pub const KINDS: &[&dyn PlantKind] = &[&paper::KIND, &rigid_body::KIND];

/// The kind called `name`.
pub fn find(name: &str) -> Option<&'static dyn PlantKind> {
    KINDS.iter().copied().find(|k| k.name() == name)
}

/// The names of every kind.
pub fn names() -> Vec<&'static str> {
    KINDS.iter().map(|k| k.name()).collect()
}

/// What one control period did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Advanced {
    /// Impacts on the ends of the slot.
    pub contacts: u64,
    /// Time at a stop, s.
    pub time_at_stop: f64,
    /// The step (counted from the start of the run) after which the state became impossible,
    /// and what is wrong with it.
    pub diverged: Option<(usize, String)>,
}

/// A plant ready to run, advanced one control period at a time.
pub trait Stepper: Send {
    /// What the actuators apply for a controller's `command`.
    fn apply(&self, command: &Command) -> PlantInput;

    /// Advances `state` by `steps` RK4 steps of `h` from step index `first_step` with `input`
    /// held, checking the state against `limits` after each step (stopping at the first bad
    /// one). `trig` has `sin` and `cos` of the pitch angle at the start ([`Plant::step_at`]).
    #[allow(clippy::too_many_arguments)] // the period's whole context
    fn advance(
        &self,
        state: &mut State,
        contact: &mut SlotContact,
        input: &PlantInput,
        env: &ScenarioEnvironment,
        first_step: usize,
        steps: usize,
        h: f64,
        limits: &Limits,
        trig: &PitchTrig,
    ) -> Advanced;
}

impl<D: Dynamics + Send + Sync> Stepper for Plant<D> {
    #[inline]
    fn apply(&self, command: &Command) -> PlantInput {
        Plant::apply(self, command)
    }

    fn advance(
        &self,
        state: &mut State,
        contact: &mut SlotContact,
        input: &PlantInput,
        env: &ScenarioEnvironment,
        first_step: usize,
        steps: usize,
        h: f64,
        limits: &Limits,
        trig: &PitchTrig,
    ) -> Advanced {
        let mut out = Advanced::default();
        let slot_length = 2.0 * self.dynamics.half_slot();
        for j in 0..steps {
            let step = first_step + j;
            let t = crate::base::step_time(step, h);
            let report = match j {
                0 => self.step_at(state, contact, input, env, (t, h), trig),
                _ => self.step(state, contact, input, env, t, h),
            };
            out.contacts += u64::from(report.contacts);
            out.time_at_stop += report.time_at_stop;
            if !limits.admits(state, slot_length) {
                let reason = limits.violation(state, slot_length);
                out.diverged = Some((step + 1, reason.unwrap_or_default()));
                break;
            }
        }
        out
    }
}

/// The plant of `setup` over `dynamics`: its thruster and end stops.
pub fn plant<D>(setup: &Setup, dynamics: D) -> Plant<D> {
    Plant {
        dynamics,
        thruster: setup.thruster,
        w1_max: setup.w1_max,
        end_stops: setup.end_stops,
    }
}
