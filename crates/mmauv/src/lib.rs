//! mmauv: simulation, scenarios, outputs and plots for autonomous underwater vehicles steered
//! by an internal moving mass, after "Tracking Control of Autonomous Underwater Vehicles with
//! Internal Moving Mass". The vehicle math lives in [`mmauv_core`] (`no_std`); this crate
//! builds runs of it.
//!
//! - [`scenario`]: TOML scenario files and presets, validated into a [`scenario::Scenario`].
//! - [`sim`]: [`sim::simulate`] runs a scenario's closed loop, feeding each control sample to a
//!   [`sim::Recorder`] (`()` records nothing).
//! - [`metrics`]: a recorder that accumulates the figures of `summary.json`.
//! - [`output`]: the time series, CSV and atomic file writing; [`plot`]: PNG and SVG plots.
//! - [`run_to_dir`]: all of it for one scenario, as `mmauv run` does.
//! - [`campaign`]: Monte Carlo campaigns and sweeps over many runs, in parallel, shardable and
//!   resumable; [`noise`]: the random disturbance terms they disperse.
//!
//! ```
//! let loaded = mmauv::scenario::load("paper-nominal", &[]).unwrap();
//! let mut metrics = mmauv::metrics::Metrics::new(&loaded.scenario);
//! let outcome = mmauv::sim::simulate(&loaded.scenario, &mut metrics).unwrap();
//! let summary = metrics.summary(&outcome);
//! assert!(outcome.divergence.is_none());
//! assert!(summary.max_abs_ey_settled.unwrap() < 0.5);
//! ```

pub mod campaign;
pub mod metrics;
pub mod noise;
pub mod output;
pub mod plot;
pub mod scenario;
pub mod sim;

use std::path::{Path, PathBuf};

pub use mmauv_core as core;

use metrics::{Metrics, Summary};
use output::{OutputError, TimeSeries};
use scenario::Scenario;
use sim::{Outcome, SetupError};

/// Why a run could not be completed (a diverged run is a completed run: see
/// [`Outcome::divergence`]).
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scenario could not be turned into a closed loop.
    #[error(transparent)]
    Setup(#[from] SetupError),
    /// The outputs could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// A finished run.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// How it ended.
    pub outcome: Outcome,
    /// Its figures.
    pub summary: Summary,
    /// The files written.
    pub files: Vec<PathBuf>,
}

/// Runs `scenario` and writes its outputs into `dir` (created if needed, and checked for
/// writing before the run starts).
pub fn run_to_dir(scenario: &Scenario, dir: &Path, plots: bool) -> Result<RunResult, RunError> {
    output::prepare_dir(dir)?;
    let rows = scenario.simulation.periods() + 1;
    let mut recorder = (TimeSeries::with_capacity(rows), Metrics::new(scenario));
    let outcome = sim::simulate(scenario, &mut recorder)?;
    let (series, metrics) = recorder;
    let summary = metrics.summary(&outcome);
    let files = output::write_run(dir, scenario, &series, &summary, plots)?;
    Ok(RunResult {
        outcome,
        summary,
        files,
    })
}
