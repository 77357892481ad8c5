//! Scenario files: the contract with users.
//!
//! A scenario is a TOML file (or an embedded preset, [`crate::presets`]) that says everything a run
//! needs: simulation settings, vehicle, moving mass, thruster, initial state, trajectory,
//! controller and disturbance. One module per concern:
//! - [`Scenario`] and its parts (this file): the typed, validated scenario;
//! - [`load`](mod@load): reading a preset or file, `--set` overrides ([`Override`]), locating
//!   problems in the source, [`ScenarioError`];
//! - `read`: the common sections into a [`Scenario`], each kind's table to its own reader, with
//!   the checked walk over a TOML tree that reports every problem at once
//!   ([`crate::input::reader`]); each number's key is declared once, with what it is
//!   ([`crate::input::reader::Key`], [`Scenario::meaning`]);
//! - `validate`: checks between fields;
//! - `write`: the fully resolved scenario back as TOML ([`Scenario::to_toml`]), so that any run
//!   can be repeated.
//!
//! What depends on a *kind* (which trajectory, which controller, which plant model) lives in
//! that kind's own home: [`crate::trajectories`], [`crate::controllers`], [`crate::plants`],
//! each with its spec, reader, checks, writer and builder.
//!
//! The keys and their defaults are documented in the README's scenario reference.

pub mod load;
mod read;
mod validate;
pub(crate) mod write;

use std::sync::Arc;

use mmauv_core::{EndStops, ModelParams, State, ThrusterLimits};

use crate::base::Setup;
use crate::controllers::ControllerSpec;
use crate::environment::{CurrentSpec, DisturbanceSpec, ScenarioEnvironment, Term};
use crate::plants::PlantSpec;
use crate::trajectories::TrajectorySpec;

pub use crate::input::Override;
pub use crate::input::reader::{Diagnostics, Problem};
pub use load::{
    InputKind, Loaded, MAX_PATH_PARTS, Origin, ScenarioError, apply_override, check_file_kind,
    from_table, kind_problem, load, parse, parse_table,
};
pub use validate::{MAX_NOISE_POINTS, MAX_STEPS, RK4_STABILITY_LIMIT, is_folder_name};

/// Time settings of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulationSettings {
    /// Simulated time, s.
    pub duration: f64,
    /// RK4 step `h`, s.
    pub step: f64,
    /// Control period, s: an integer multiple of `step`; the controller is sampled at its start
    /// and held over it.
    pub control_period: f64,
    /// Metrics with the `_settled` suffix use only samples with `t > settle_time`, s.
    pub settle_time: f64,
    /// Seed of the random disturbance terms.
    pub seed: u64,
    /// Half-width of the band, m, that `t_converged` measures entry into: both inertial
    /// errors within it for the rest of the run.
    pub convergence_band: f64,
}

impl SimulationSettings {
    /// RK4 steps per control period.
    pub fn substeps(&self) -> usize {
        (self.control_period / self.step).round() as usize
    }

    /// Control periods in the run (the time series has one more row: both ends).
    pub fn periods(&self) -> usize {
        (self.duration / self.control_period).round() as usize
    }
}

/// The hull's outline: what the report's animation and `mmauv animate` draw. It does not enter
/// the dynamics (the masses, inertia and damping of `[vehicle]` are given directly).
#[derive(Clone, Debug, PartialEq)]
pub struct Hull {
    /// Hull length, m (`vehicle.length`).
    pub length: f64,
    /// Hull diameter, m (`vehicle.diameter`).
    pub diameter: f64,
    /// The keys of the two that the scenario did not give, so that their defaults were taken
    /// (`"vehicle.length"`, `"vehicle.diameter"`): a drawing says its hull is assumed. Not
    /// written to `scenario.toml`, which states both.
    pub assumed: Vec<&'static str>,
}

impl Hull {
    /// `vehicle.length` when not given, m (the paper gives no hull dimensions).
    pub const DEFAULT_LENGTH: f64 = 2.0;
    /// `vehicle.diameter` when not given, m.
    pub const DEFAULT_DIAMETER: f64 = 0.4;
}

/// A validated scenario.
///
/// Two scenarios are equal when their resolved TOML ([`Scenario::to_toml`]) is: the writer is
/// exhaustive, so that is every parameter.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Name, also the default output folder `out/<name>/`.
    pub name: String,
    /// Free text.
    pub description: String,
    /// Time settings.
    pub simulation: SimulationSettings,
    /// The true vehicle's parameters (the plant's).
    pub model: ModelParams,
    /// The vehicle model (`vehicle.model`).
    pub plant: Arc<dyn PlantSpec>,
    /// True when the slot has physical ends.
    pub end_stops: bool,
    /// Restitution coefficient of the ends.
    pub restitution: f64,
    /// The servo's force limit: the largest `|w1c|` it accepts, N (`inf`: none, the paper).
    pub w1_max: f64,
    /// Thrust limits.
    pub thruster: ThrusterLimits,
    /// The hull's outline, for drawing only.
    pub hull: Hull,
    /// Initial state.
    pub initial: State,
    /// Desired trajectory (`trajectory.kind`).
    pub trajectory: Arc<dyn TrajectorySpec>,
    /// Controller (`controller.kind`).
    pub controller: Arc<dyn ControllerSpec>,
    /// Disturbance.
    pub disturbance: DisturbanceSpec,
    /// Water current.
    pub current: CurrentSpec,
}

impl PartialEq for Scenario {
    fn eq(&self, other: &Self) -> bool {
        self.to_toml() == other.to_toml()
    }
}

impl Scenario {
    /// The fully resolved scenario as TOML: every default filled in, CSV tables inlined.
    pub fn to_toml(&self) -> String {
        write::to_toml(self)
    }

    /// The SHA-256 of [`Scenario::to_toml`], as 64 hexadecimal digits: what identifies the run
    /// in `summary.json`.
    pub fn sha256(&self) -> String {
        use sha2::Digest;
        let digest = sha2::Sha256::digest(self.to_toml().as_bytes());
        digest.iter().map(|b| format!("{b:02x}")).collect()
    }

    /// What its kinds build from: the vehicle, its actuators and end stops, and the timing.
    pub fn setup(&self) -> Setup {
        Setup {
            model: self.model,
            thruster: self.thruster,
            w1_max: self.w1_max,
            end_stops: self.end_stops.then_some(EndStops {
                restitution: self.restitution,
            }),
            step: self.simulation.step,
            control_period: self.simulation.control_period,
        }
    }

    /// The scenario's disturbance and current for a run, its random terms drawn from
    /// `simulation.seed`.
    pub fn environment(&self) -> ScenarioEnvironment {
        let sim = &self.simulation;
        ScenarioEnvironment::new(&self.disturbance, &self.current, sim.duration, sim.seed)
    }

    /// What the number at key path `path` is (`"the slot length, m"`, with the unit last:
    /// [`crate::input::reader::unit_of`]), from where its key is declared: the common
    /// sections' readers, and this scenario's kinds for `[vehicle]`'s model keys,
    /// `[trajectory]` and `[controller]`; an item of an array is what its array is. `None` for
    /// a path that is no number of the scenario.
    pub fn meaning(&self, path: &str) -> Option<&'static str> {
        read::meaning(self, path)
    }

    /// True when any disturbance or current term is random.
    pub fn has_random_terms(&self) -> bool {
        let (d, c) = (&self.disturbance, &self.current);
        [&d.surge, &d.heave, &d.pitch, &c.x, &c.y]
            .iter()
            .any(|terms| terms.iter().any(|t| matches!(t, Term::GaussMarkov(_))))
    }
}

#[cfg(test)]
mod tests;
