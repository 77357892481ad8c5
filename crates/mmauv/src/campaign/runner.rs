//! Running a campaign's runs: each run on its own ([`Campaign::execute`]), and all of a folder's
//! outstanding runs on a rayon pool, each appended to the journal as it finishes ([`run_all`]).

use std::io::{self, Write};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};

use rayon::prelude::*;

use super::finish::Records;
use super::journal;
use super::spec::Campaign;
use super::stats;
use super::{Engine, Progress};
use crate::batch;
use crate::metrics::Metrics;
use crate::record::{EnvelopeRecorder, RunRecord};
use crate::scenario::Scenario;
use crate::sim;

impl Campaign {
    /// Runs run `i` (without keeping its time series): its metrics, counters and envelope bins
    /// at `times`.
    pub fn execute(&self, i: u64, times: &[f64]) -> RunRecord {
        let (values, scenario) = self.prepare(i);
        match scenario {
            Ok(s) => execute_scenario(i, values, &s, times),
            Err(reason) => RunRecord::invalid(i, values, reason, times),
        }
    }

    /// Run `i`'s values (as the journal writes them) and its scenario, or why it has none.
    pub(crate) fn prepare(&self, i: u64) -> (Vec<serde_json::Value>, Result<Scenario, String>) {
        let (values, scenario) = self.scenario(i);
        (values.iter().map(journal::to_json).collect(), scenario)
    }
}

/// Runs `scenario` as run `i` of a campaign, on the scalar path.
pub(crate) fn execute_scenario(
    i: u64,
    values: Vec<serde_json::Value>,
    scenario: &Scenario,
    times: &[f64],
) -> RunRecord {
    let mut rec = (Metrics::new(scenario), EnvelopeRecorder::new(times));
    match sim::simulate(scenario, &mut rec) {
        Ok(outcome) => RunRecord::of_run(i, values, &rec.0, &outcome, rec.1.bins),
        Err(e) => RunRecord::invalid(i, values, e.to_string(), times),
    }
}

/// Why [`run_all`] stopped early.
#[derive(Debug)]
pub enum RunAllError {
    /// The worker threads could not be started.
    Threads(rayon::ThreadPoolBuildError),
    /// A record could not be appended to the journal.
    Journal(io::Error),
}

/// Runs `todo` on `threads` workers (`None`: one per core) with `engine`, appending each record
/// to `journal` as it finishes, and to `records` (when given) once its line is written.
/// Workers stop taking runs once `stop` is set (by the caller, or here by a write error).
/// Returns how many runs were done, and how many of them in SIMD lanes.
#[allow(clippy::too_many_arguments)] // the runs, where they go, and how they are computed
pub fn run_all<W: Write + Send>(
    c: &Campaign,
    todo: &[u64],
    threads: Option<usize>,
    engine: Engine,
    journal: &mut W,
    records: Option<&mut Records>,
    stop: &AtomicBool,
    progress: &dyn Progress,
) -> Result<(u64, batch::Counts), RunAllError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(RunAllError::Threads)?;
    let times = stats::envelope_times(c.base.simulation.duration);
    let sink = Mutex::new((journal, records));
    let failure: Mutex<Option<io::Error>> = Mutex::new(None);
    let ran = AtomicU64::new(0);
    let emit = |record: RunRecord| {
        let written = record.to_line().map_err(io::Error::other).and_then(|line| {
            let mut sink = sink.lock().unwrap_or_else(|e| e.into_inner());
            let (journal, records) = &mut *sink;
            journal.write_all(&line).and_then(|_| journal.flush())?;
            if let Some(records) = records {
                records.add(record);
            }
            Ok(())
        });
        match written {
            Ok(()) => {
                ran.fetch_add(1, Ordering::Relaxed);
                progress.advance(1);
            }
            Err(e) => {
                stop.store(true, Ordering::Relaxed);
                failure
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .get_or_insert(e);
            }
        }
    };
    let counts = pool.install(|| for_each_run(c, todo, engine, &times, stop, &emit));
    match failure.into_inner().unwrap_or_else(|e| e.into_inner()) {
        Some(e) => Err(RunAllError::Journal(e)),
        None => Ok((ran.into_inner(), counts)),
    }
}

/// Computes runs `todo` of `c` with `engine` on the current rayon pool, handing each record to
/// `emit` as it finishes (in no particular order), until `stop` is set. Returns how many runs
/// were done in SIMD lanes and how many on the scalar path.
pub(crate) fn for_each_run(
    c: &Campaign,
    todo: &[u64],
    engine: Engine,
    times: &[f64],
    stop: &AtomicBool,
    emit: &(dyn Fn(RunRecord) + Sync),
) -> batch::Counts {
    let tally = batch::Tally::default();
    match engine {
        Engine::Scalar => {
            let ran = AtomicU64::new(0);
            todo.par_iter().with_max_len(1).for_each(|&i| {
                if stop.load(Ordering::Relaxed) {
                    return;
                }
                emit(c.execute(i, times));
                ran.fetch_add(1, Ordering::Relaxed);
            });
            tally.add(batch::Counts {
                scalar: ran.into_inner(),
                ..batch::Counts::default()
            });
        }
        Engine::Lanes(isa) => {
            let queue = AtomicUsize::new(0);
            let scalar = |i, values, scenario: Result<Scenario, String>| match scenario {
                Ok(s) => execute_scenario(i, values, &s, times),
                Err(reason) => RunRecord::invalid(i, values, reason, times),
            };
            rayon::broadcast(|_| {
                let mut next = || {
                    if stop.load(Ordering::Relaxed) {
                        return None;
                    }
                    todo.get(queue.fetch_add(1, Ordering::Relaxed)).copied()
                };
                let counts = batch::work(
                    isa,
                    batch::Worker {
                        timing: batch::Timing::of(&c.base),
                        times,
                        next: &mut next,
                        prepare: &|i| c.prepare(i),
                        scalar: &scalar,
                        done: &mut |record| emit(record),
                    },
                );
                tally.add(counts);
            });
        }
    }
    tally.total()
}
