//! Campaigns: many runs of one scenario with dispersed parameters, or sweeps over a grid.
//!
//! A campaign ([`spec`]) names a base scenario and what varies. Split by job:
//! - [`draws`]: run `i`'s values and scenario from `(seed, i)` alone, so any run can be
//!   replayed and results are bit-identical for any thread count, sharding or interruption;
//! - [`runner`]: each run ([`Campaign::execute`]: metrics and envelope bins, no time series) and
//!   all of a folder's outstanding runs on a rayon pool;
//! - [`journal`]: `runs.jsonl`, one [`RunRecord`] per line, appended as runs finish;
//! - [`folder`]: what identifies a campaign folder, and loading campaigns;
//! - [`finish`](mod@finish): `runs.csv`, `aggregate.json`, the plots, the worst runs in full and
//!   `report.html`; merging shards.
//!
//! On disk, a campaign folder holds:
//! - `campaign.toml` (the campaign as given), `base.toml` (the base scenario resolved, with the
//!   fixed overrides applied) and `state.json` (fingerprint, size, shard): what identifies it;
//! - `runs.jsonl`: the journal. An interrupted campaign resumes from it; shards are merged from
//!   theirs.
//! - once complete: `runs.csv`, `aggregate.json`, the plots, `report.html`, and `worst/` with
//!   the runs kept in full.
//!
//! A run keeps its metrics and a 402-number summary of its error history (the envelope bins),
//! never its time series: memory per run is about 2 KB whatever the run's length; the runs
//! kept in full are run again at the end. The library never prints: progress and warnings go
//! to the [`Progress`] the caller passes.

pub mod draws;
pub mod finish;
pub mod folder;
pub mod journal;
pub mod page;
#[cfg(feature = "plots")]
pub mod plots;
pub mod runner;
pub mod spec;
pub mod stats;

pub use mmauv_core::batch::Isa;
use std::collections::HashSet;
use std::fs::OpenOptions;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

pub use crate::record::{RunRecord, RunStatus};
pub use finish::{Aggregate, Records, SuccessStats, Worst, finish, finish_records, merge};
pub use folder::{Loaded, State, load, load_dir};
pub use spec::{Campaign, CampaignError, Dist, Vary};

use runner::RunAllError;

impl RunRecord {
    /// True when the run meets the campaign's success criterion.
    pub fn success(&self, c: &Campaign) -> bool {
        self.status == RunStatus::Ok
            && c.success
                .iter()
                .all(|(m, bound)| self.metric(m).is_some_and(|v| v <= *bound))
    }
}

/// The files and folders a campaign writes in its folder, with its plots when `plots`.
pub fn own_files(plots: bool) -> Vec<&'static str> {
    let names = OWN_FILES.iter();
    #[cfg(feature = "plots")]
    let names = names.chain(
        plots
            .then_some(plots::PLOT_FILES.iter())
            .into_iter()
            .flatten(),
    );
    #[cfg(not(feature = "plots"))]
    let _ = plots;
    names.copied().collect()
}

/// The files and folders a campaign writes in its folder (besides its plots).
pub const OWN_FILES: [&str; 8] = [
    "campaign.toml",
    "base.toml",
    "state.json",
    "runs.jsonl",
    "runs.csv",
    "aggregate.json",
    "report.html",
    "worst",
];

/// Why a campaign stopped.
#[derive(Debug, thiserror::Error)]
pub enum CampaignFailure {
    /// Bad input: files, options, folders that hold something else.
    #[error("{0}")]
    Input(String),
    /// A file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: io::Error,
    },
    /// A file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The error.
        source: io::Error,
    },
    /// The worker threads could not be started.
    #[error("cannot start worker threads: {0}")]
    Threads(#[from] rayon::ThreadPoolBuildError),
    /// The output folder cannot take the campaign.
    #[error(transparent)]
    Dir(#[from] crate::outdir::DirError),
}

pub(crate) fn io_at(path: &Path) -> impl FnOnce(io::Error) -> CampaignFailure + '_ {
    move |source| CampaignFailure::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// What a campaign reports while it goes: the caller shows it (a progress bar, a log) or not.
/// Calls come from the worker threads.
pub trait Progress: Sync {
    /// `total` runs are about to be done.
    fn start(&self, _total: u64) {}
    /// `n` more runs are done.
    fn advance(&self, _n: u64) {}
    /// The runs are done (or stopped).
    fn finish(&self) {}
    /// Something worth knowing that does not stop the campaign.
    fn warning(&self, _message: &str) {}
}

/// Reports nothing.
impl Progress for () {}

/// Why runs were left to the scalar path ([`Ended::Complete`]'s `fallback`), for a person: "3
/// with a water current, 1 with a controller (`python`) without a law in lanes"; empty when
/// none was.
pub fn fallback_note(fallback: &std::collections::BTreeMap<String, u64>) -> String {
    fallback
        .iter()
        .map(|(reason, n)| format!("{n} with {reason}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Options of [`run`].
#[derive(Clone, Debug)]
pub struct Options {
    /// Worker threads (`None`: one per core).
    pub threads: Option<usize>,
    /// `[I, N]`: run only the runs with `i % N == I`.
    pub shard: [u64; 2],
    /// Continue the campaign in the folder (or start it there if the folder holds none: a
    /// scheduler can retry a shard with the same command).
    pub resume: bool,
    /// Discard what the folder holds and start again.
    pub force: bool,
    /// Write plots.
    pub plots: bool,
    /// Write `report.html` (the campaign's and each kept run's).
    pub report: bool,
    /// How the runs are computed.
    pub engine: Engine,
}

/// How a campaign's runs are computed. The results are the same either way, bit for bit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Engine {
    /// Four runs at a time in SIMD lanes of the instruction set where the lanes can compute
    /// them ([`crate::batch`]), the others on the scalar path.
    Lanes(Isa),
    /// Every run on its own ([`crate::sim::Simulation`]).
    Scalar,
}

impl Default for Engine {
    /// In lanes, in the best instruction set the CPU has.
    fn default() -> Self {
        Engine::Lanes(Isa::Best)
    }
}

/// How [`run`] ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Ended {
    /// Every run of the campaign (or shard) is done; for a whole campaign the outputs are
    /// written.
    Complete {
        /// Runs done in this call.
        ran: u64,
        /// How many of them were done in SIMD lanes ([`Engine::Lanes`]); the others on the
        /// scalar path.
        in_lanes: u64,
        /// Why the lanes left runs to the scalar path, with how many for each reason (empty
        /// for [`Engine::Scalar`], which was asked for).
        fallback: std::collections::BTreeMap<String, u64>,
        /// The aggregate (for a whole campaign).
        aggregate: Option<Aggregate>,
    },
    /// Stopped by the `stop` flag; the finished runs are in the journal.
    Interrupted {
        /// Runs done so far in the folder.
        done: u64,
        /// Runs of the folder in all.
        total: u64,
    },
}

/// Runs (or resumes) `loaded` into `dir`, then, for a whole campaign, [`finish()`]es it. Runs are
/// appended to `runs.jsonl` as they finish; when `stop` becomes true, workers stop taking new
/// runs and the call returns [`Ended::Interrupted`].
pub fn run(
    loaded: &Loaded,
    dir: &Path,
    opts: &Options,
    stop: &AtomicBool,
    progress: &dyn Progress,
) -> Result<Ended, CampaignFailure> {
    if opts.plots && !crate::HAS_PLOTS {
        return Err(CampaignFailure::Input(
            "this build of mmauv has no plots (the `plots` feature is off); run without them"
                .into(),
        ));
    }
    let c = &loaded.campaign;
    let threads = check_threads(opts.threads)?;
    let state = loaded.state(opts.shard);
    let [shard, shards] = opts.shard;
    let mut out = folder::prepare(loaded, &state, dir, opts)?;
    for name in out.removed() {
        progress.warning(&format!(
            "{}: removed {name}, left by an interrupted mmauv",
            dir.display()
        ));
    }

    // What the journal holds already. A torn or repeated line, or one that is not a record of
    // this campaign (`journal::Shape`), is dropped, and a journal that does not end with a
    // newline is mended, by rewriting it, so that appending always starts on a fresh line.
    let journal_path = out.claim("runs.jsonl")?;
    let mut done = HashSet::new();
    // A whole campaign keeps its records for the finish as they are read and written, instead
    // of reading the journal back.
    let mut records = (shards == 1).then(|| Records::new(c));
    let shape = journal::Shape::Of(c);
    let skipped = journal::scan_as(&journal_path, shape, |r, _| {
        done.insert(r.i);
        if let Some(records) = &mut records {
            records.add(r);
        }
        Ok(())
    })?;
    if skipped > 0 {
        progress.warning(&format!(
            "{}: {skipped} unreadable or repeated line(s) (a run cut short, or a line that is not a record of this campaign) are dropped; those runs are done again",
            journal_path.display()
        ));
    }
    if skipped > 0 || !journal::ends_with_newline(&journal_path)? {
        journal::copy_as(
            std::slice::from_ref(&journal_path),
            &journal_path,
            shape,
            |_| true,
        )?;
    }
    let mine: Vec<u64> = (0..c.total_runs())
        .filter(|i| i % shards == shard)
        .collect();
    let todo: Vec<u64> = mine.iter().copied().filter(|i| !done.contains(i)).collect();
    let file = OpenOptions::new()
        .create(true)
        .append(true)
        .open(&journal_path)
        .map_err(io_at(&journal_path))?;
    let mut writer = io::BufWriter::new(file);
    progress.start(todo.len() as u64);
    let threads = threads.map(|n| n.min(todo.len().max(1)));
    let ran = runner::run_all(
        c,
        &todo,
        threads,
        opts.engine,
        &mut writer,
        records.as_mut(),
        stop,
        progress,
    );
    progress.finish();
    let (ran, counts) = match ran {
        Ok(ran) => ran,
        Err(RunAllError::Threads(e)) => return Err(CampaignFailure::Threads(e)),
        Err(RunAllError::Journal(e)) => return Err(io_at(&journal_path)(e)),
    };
    let file = writer
        .into_inner()
        .map_err(|e| io_at(&journal_path)(e.into_error()))?;
    file.sync_all().map_err(io_at(&journal_path))?;
    drop(file);
    out.settle()?;
    let done_now = (mine.len() - todo.len()) as u64 + ran;
    if done_now < mine.len() as u64 {
        return Ok(Ended::Interrupted {
            done: done_now,
            total: mine.len() as u64,
        });
    }
    let Some(records) = records else {
        return Ok(Ended::Complete {
            ran,
            in_lanes: counts.lanes,
            fallback: counts.why,
            aggregate: None,
        });
    };
    let outputs = crate::Outputs {
        plots: opts.plots,
        report: opts.report,
    };
    // The worst runs are run again in parallel, on one thread more than the runs had: each
    // waits on the disk for a good part of its time (a file's fsync before its rename), and
    // the extra thread computes meanwhile.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.unwrap_or_else(cores) + 1)
        .build()
        .map_err(CampaignFailure::Threads)?;
    let aggregate = pool.install(|| finish_records(loaded, &mut out, &outputs, records))?;
    Ok(Ended::Complete {
        ran,
        in_lanes: counts.lanes,
        fallback: counts.why,
        aggregate: Some(aggregate),
    })
}

/// The cores of this machine (1 when it cannot tell).
fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// The most worker threads accepted: more than this gains nothing on any machine mmauv runs on,
/// and starting thousands of threads takes long.
pub fn max_threads() -> usize {
    (4 * cores()).max(64)
}

/// Checks a worker-thread count against the machine: the one check of every command's
/// `--threads` (campaigns, comparisons, tunings), made before any work starts.
pub fn check_threads(threads: Option<usize>) -> Result<Option<usize>, CampaignFailure> {
    match threads {
        Some(n) if n == 0 || n > max_threads() => Err(CampaignFailure::Input(format!(
            "--threads {n}: expected 1 to {} worker threads (this machine has {} core{}; more threads than a few per core only add overhead)",
            max_threads(),
            cores(),
            if cores() == 1 { "" } else { "s" }
        ))),
        other => Ok(other),
    }
}
