//! mmauv: simulation, scenarios, outputs, plots and campaigns for autonomous underwater vehicles
//! steered by an internal moving mass, after "Tracking Control of Autonomous Underwater Vehicles
//! with Internal Moving Mass". The vehicle math lives in [`mmauv_core`] (`no_std`); this crate
//! builds runs of it. It never prints: warnings and progress are returned, or reported to an
//! observer the caller passes (the `mmauv` command line is the crate `mmauv-cli`).
//!
//! - [`scenario`]: TOML scenario files and presets, validated into a [`scenario::Scenario`].
//! - [`controllers`], [`trajectories`], [`plants`]: one home per kind a scenario can name
//!   (`controller.kind`, `trajectory.kind`, `vehicle.model`), each with its spec, reader,
//!   checks, writer and builder.
//! - [`sim`]: [`sim::Simulation`], the steppable closed loop; [`sim::simulate`] runs it to the
//!   end, feeding each control sample to a [`sim::Recorder`] (`()` records nothing).
//! - [`metrics`]: a recorder that accumulates the figures of `summary.json`.
//! - [`columns`]: the columns of a run's time series and [`columns::TimeSeries`], a recorder
//!   that keeps them in memory; [`output`]: streaming CSV and atomic file writing;
//!   [`buffer`]: the bounded buffer the plots are drawn from; `plot` (feature `plots`, on by
//!   default): PNG and SVG plots.
//! - [`report`]: the self-contained HTML report (`report.html`) that plays a run's motion
//!   beside its plots, for a run, a campaign or a comparison; `animate` (feature `plots`): the
//!   same scene as an animated GIF.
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
#![deny(clippy::print_stdout, clippy::print_stderr)]

#[cfg(feature = "plots")]
pub mod animate;
pub mod buffer;
pub mod campaign;
pub mod columns;
pub mod controllers;
pub mod environment;
pub mod metrics;
pub mod noise;
pub mod output;
pub mod plants;
#[cfg(feature = "plots")]
pub mod plot;
pub mod report;
pub mod scenario;
pub mod sim;
pub mod trajectories;

use std::io::Write;
use std::path::{Path, PathBuf};

pub use mmauv_core as core;

use buffer::PlotBuffer;
use metrics::{Metrics, Summary};
use output::{AtomicFile, CsvWriter, OutputError, at};
use report::TrackRecorder;
use scenario::Scenario;
use sim::{Outcome, SetupError, Simulation};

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
    /// Plots were asked of a build without the `plots` feature.
    #[error("this build of mmauv has no plots (the `plots` feature is off); run without them")]
    NoPlots,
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
    /// The run as its report plays it, when the report was written: what a campaign's or a
    /// comparison's page shows of it ([`report::campaign`], [`report::compare`]).
    pub report: Option<report::Run>,
}

/// True when this build draws plots (the `plots` feature).
pub const HAS_PLOTS: bool = cfg!(feature = "plots");

/// What [`run_to_dir`] writes besides `timeseries.csv`, `scenario.toml` and `summary.json`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Outputs {
    /// The plots, PNG and SVG (the `plots` feature).
    pub plots: bool,
    /// `report.html`, the run's self-contained HTML report ([`report`]).
    pub report: bool,
}

impl Default for Outputs {
    /// Everything this build can write.
    fn default() -> Self {
        Outputs {
            plots: HAS_PLOTS,
            report: true,
        }
    }
}

/// Runs `scenario` and writes its outputs into `dir` (created if needed, and checked for
/// writing before the run starts): `timeseries.csv` streamed as the run goes, `scenario.toml`,
/// the plots and `report.html` as `outputs` asks, and `summary.json` last. A run that diverges
/// writes everything up to the divergence and says so in `summary.json`.
pub fn run_to_dir(
    scenario: &Scenario,
    dir: &Path,
    outputs: &Outputs,
) -> Result<RunResult, RunError> {
    let Outputs {
        plots,
        report: with_report,
    } = *outputs;
    if plots && !HAS_PLOTS {
        return Err(RunError::NoPlots);
    }
    output::prepare_dir(dir)?;
    let summary_path = dir.join("summary.json");
    output::remove_if_present(&summary_path)?;
    let report_path = dir.join("report.html");
    if !with_report {
        // A report left from an earlier run would not be of this one.
        output::remove_if_present(&report_path)?;
    }
    let csv_path = dir.join("timeseries.csv");
    let csv_file = AtomicFile::create(&csv_path).map_err(at(&csv_path))?;
    let simulation = Simulation::new(scenario)?;
    let mut recorder = (
        CsvWriter::new(csv_file),
        Metrics::new(scenario),
        (
            plots.then(PlotBuffer::default),
            with_report.then(TrackRecorder::default),
        ),
    );
    let outcome = simulation.run(&mut recorder);
    let (csv, metrics, (buffer, track)) = recorder;
    csv.finish()
        .and_then(AtomicFile::commit)
        .map_err(at(&csv_path))?;
    let mut files = vec![csv_path];
    let toml_path = dir.join("scenario.toml");
    output::write_atomic(&toml_path, |f| f.write_all(scenario.to_toml().as_bytes()))
        .map_err(at(&toml_path))?;
    files.push(toml_path);
    #[cfg(feature = "plots")]
    if let Some(buffer) = &buffer {
        files.extend(plot::run_plots(dir, scenario, buffer)?);
    }
    #[cfg(not(feature = "plots"))]
    let _ = buffer;
    let mut summary = metrics.summary(&outcome);
    summary.scenario_sha256 = Some(scenario.sha256());
    let report = track.map(|track| report::Run::new(scenario, &summary, track.finish()));
    if let Some(run) = &report {
        report::Page::run(run.clone()).write(&report_path)?;
        files.push(report_path);
    }
    let json = serde_json::to_string_pretty(&summary).map_err(|e| at(&summary_path)(e.into()))?;
    output::write_atomic(&summary_path, |f| {
        f.write_all(json.as_bytes())?;
        f.write_all(b"\n")
    })
    .map_err(at(&summary_path))?;
    files.push(summary_path);
    Ok(RunResult {
        outcome,
        summary,
        files,
        report,
    })
}
