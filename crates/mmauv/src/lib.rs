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
//! - [`compare`]: several controllers on one scenario (or campaign), side by side; [`tune`]:
//!   robust gain tuning by Nelder-Mead over a fixed-seed campaign.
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
pub mod base;
pub mod batch;
pub mod buffer;
pub mod campaign;
pub mod columns;
pub mod compare;
pub mod controllers;
pub mod environment;
pub mod input;
pub mod metrics;
pub mod noise;
pub mod outdir;
pub mod output;
pub mod plants;
#[cfg(feature = "plots")]
pub mod plot;
pub mod presets;
pub mod record;
pub mod report;
pub mod scenario;
pub mod sim;
pub mod trajectories;
pub mod tune;

use std::io::Write;
use std::path::{Path, PathBuf};

pub use mmauv_core as core;

use buffer::PlotBuffer;
use metrics::{Metrics, Summary};
use outdir::{DirError, Holds, OutputDir};
use output::{CsvWriter, OutputError, at};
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
    /// The output folder cannot take the run.
    #[error(transparent)]
    Dir(#[from] DirError),
    /// The outputs could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Plots were asked of a build without the `plots` feature.
    #[error("this build of mmauv has no plots (the `plots` feature is off); run without them")]
    NoPlots,
    /// The caller stopped the run before its end ([`run_to_dir_until`]): nothing of it was
    /// written.
    #[error("the run was interrupted: none of its files were written")]
    Interrupted,
}

/// What a run, a campaign or a merge writes besides its data files (`timeseries.csv`,
/// `scenario.toml`, `summary.json`; `runs.csv`, `aggregate.json`, ...).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Outputs {
    /// The plots, PNG and SVG (the `plots` feature).
    pub plots: bool,
    /// `report.html`, the self-contained HTML report ([`report`]).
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

/// How [`run_to_dir`] writes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RunOptions {
    /// What it writes besides the data files.
    pub outputs: Outputs,
    /// Write into a folder that holds files mmauv did not write (beside them, never over them).
    pub force: bool,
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
    /// The files of an earlier run in the folder that this run replaced or removed.
    pub replaced: Vec<String>,
    /// Temporary files of an interrupted mmauv that were cleared from the folder.
    pub leftovers: Vec<String>,
    /// The run as its report plays it, when the report was written: what a campaign's or a
    /// comparison's page shows of it (`campaign::page`, [`report::compare`]).
    pub report: Option<report::Run>,
}

/// True when this build draws plots (the `plots` feature).
pub const HAS_PLOTS: bool = cfg!(feature = "plots");

/// Runs `scenario` and writes its outputs into `dir` (created if needed): `timeseries.csv`
/// streamed as the run goes, `scenario.toml`, the plots and `report.html` as asked, and
/// `summary.json` last, so that its presence means every file beside it is complete and belongs
/// to the same run.
///
/// The folder is locked for the whole write ([`outdir::OutputDir`]): a second mmauv on it is
/// refused. An earlier run of mmauv's in the folder is replaced whole (none of its files stay
/// beside the new ones); a folder with files mmauv did not write is refused unless
/// `options.force`, and those files are never touched. A run that diverges writes everything
/// up to the divergence and says so in `summary.json`.
pub fn run_to_dir(
    scenario: &Scenario,
    dir: &Path,
    options: RunOptions,
) -> Result<RunResult, RunError> {
    run_to_dir_with(scenario, dir, options, |simulation, recorder| {
        simulation.run(recorder)
    })
}

/// [`run_to_dir`] with the closed loop driven by the caller: `drive` gets the scenario's
/// [`Simulation`] at `t = 0` and the recorder that writes the outputs, drives the loop
/// ([`Simulation::start`], then [`Simulation::record`] and [`Simulation::advance`] per sample,
/// or [`Simulation::run`]) and returns its [`Simulation::outcome`]. This is how a run whose
/// commands came from outside (the Python module's `Simulation.step`) is written, by replaying
/// its commands.
pub fn run_to_dir_with(
    scenario: &Scenario,
    dir: &Path,
    options: RunOptions,
    drive: impl FnOnce(Simulation, &mut dyn sim::Recorder) -> Outcome,
) -> Result<RunResult, RunError> {
    run_to_dir_until(scenario, dir, options, |simulation, recorder| {
        Some(drive(simulation, recorder))
    })
}

/// [`run_to_dir_with`] whose `drive` may give up before the run's end, returning `None` (the
/// Python module's Ctrl-C): then [`RunError::Interrupted`], and nothing of the run is written.
/// The CSV's temporary file is removed and the folder is left as a run stopped at that point
/// leaves it: the earlier run's files, removed before the run began (`summary.json` first), are
/// gone, and the folder holds no file of mmauv's.
pub fn run_to_dir_until(
    scenario: &Scenario,
    dir: &Path,
    options: RunOptions,
    drive: impl FnOnce(Simulation, &mut dyn sim::Recorder) -> Option<Outcome>,
) -> Result<RunResult, RunError> {
    let Outputs {
        plots,
        report: with_report,
    } = options.outputs;
    if plots && !HAS_PLOTS {
        return Err(RunError::NoPlots);
    }
    let simulation = Simulation::new(scenario)?;
    let names = ["timeseries.csv", "scenario.toml", "summary.json"].into_iter();
    let names = names.chain(with_report.then_some("report.html"));
    #[cfg(feature = "plots")]
    let names = names.chain(plots.then_some(plot::RUN_PLOT_FILES).into_iter().flatten());
    let names: Vec<&str> = names.collect();
    let mut out = OutputDir::open(dir, Holds::Run, options.force, &names)?;
    let leftovers = out.removed().to_vec();
    let replaced: Vec<String> = out.own().map(str::to_string).collect();
    // summary.json first, so that it never vouches for a mix; then the rest of the earlier run.
    out.remove("summary.json")?;
    out.remove_all_but(&[])?;
    let csv_file = out.create("timeseries.csv")?;
    let mut recorder = (
        CsvWriter::new(csv_file),
        Metrics::new(scenario),
        (
            plots.then(|| PlotBuffer::for_run(&scenario.simulation)),
            with_report.then(TrackRecorder::default),
        ),
    );
    // Dropped on `None`, the CSV writer removes its temporary file.
    let outcome = drive(simulation, &mut recorder).ok_or(RunError::Interrupted)?;
    let (csv, metrics, (buffer, track)) = recorder;
    let csv_path = dir.join("timeseries.csv");
    let csv = csv.finish().map_err(at(&csv_path))?;
    std::thread::scope(|scope| {
        // The CSV (several MB for a 1000 s run) reaches the disk while the rest is written, and
        // before summary.json; an early return waits for it all the same (the scope joins).
        let csv_committed = scope.spawn(|| csv.commit());
        let mut files = vec![csv_path.clone()];
        files.push(out.write("scenario.toml", |f| {
            f.write_all(scenario.to_toml().as_bytes())
        })?);
        #[cfg(feature = "plots")]
        if let Some(buffer) = &buffer {
            for name in plot::RUN_PLOT_FILES {
                out.claim(name)?;
            }
            files.extend(plot::run_plots(dir, scenario, buffer)?);
        }
        #[cfg(not(feature = "plots"))]
        let _ = buffer;
        let mut summary = metrics.summary(&outcome);
        summary.scenario_sha256 = Some(scenario.sha256());
        let mut report = track.map(|track| report::Run::new(scenario, &summary, track.finish()));
        if let Some(run) = report.take() {
            let report_path = out.claim("report.html")?;
            let mut page = report::Page::run(run);
            page.write(&report_path)?;
            files.push(report_path);
            // The run, with its track's JSON written (a campaign's page shows it again).
            report = page.runs.pop();
        }
        csv_committed
            .join()
            .unwrap_or_else(|_| Err(std::io::Error::other("the thread committing it panicked")))
            .map_err(at(&csv_path))?;
        let json = serde_json::to_string_pretty(&summary)
            .map_err(|e| at(&dir.join("summary.json"))(e.into()))?;
        files.push(out.write("summary.json", |f| {
            f.write_all(json.as_bytes())?;
            f.write_all(b"\n")
        })?);
        Ok(RunResult {
            outcome,
            summary,
            files,
            replaced,
            leftovers,
            report,
        })
    })
}
