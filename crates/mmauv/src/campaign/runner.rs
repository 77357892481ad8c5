//! Running a campaign's runs: each run on its own ([`Campaign::execute`]), and all of a folder's
//! outstanding runs on a rayon pool, each appended to the journal as it finishes ([`run_all`]).

use std::io::{self, Write};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use rayon::prelude::*;
use toml::Value;

use super::Progress;
use super::journal::{RunRecord, RunStatus};
use super::spec::Campaign;
use super::stats::{self, EnvelopeRecorder};
use crate::metrics::Metrics;
use crate::sim;

fn to_json(v: &Value) -> serde_json::Value {
    match v {
        Value::Float(x) => serde_json::json!(x),
        Value::Integer(i) => serde_json::json!(i),
        Value::Boolean(b) => serde_json::json!(b),
        Value::String(s) => serde_json::json!(s),
        other => serde_json::Value::String(other.to_string()),
    }
}

impl Campaign {
    /// Runs run `i` (without keeping its time series): its metrics, counters and envelope bins
    /// at `times`.
    pub fn execute(&self, i: u64, times: &[f64]) -> RunRecord {
        let (values, scenario) = self.scenario(i);
        let values = values.iter().map(to_json).collect();
        let scenario = match scenario {
            Ok(s) => s,
            Err(reason) => {
                return RunRecord {
                    i,
                    values,
                    status: RunStatus::Invalid,
                    reason: Some(reason),
                    metrics: RunRecord::metrics_of(None),
                    counters: Default::default(),
                    env: vec![stats::MISSING; 2 * times.len()],
                };
            }
        };
        let mut rec = (Metrics::new(&scenario), EnvelopeRecorder::new(times));
        let (status, reason, summary) = match sim::simulate(&scenario, &mut rec) {
            Ok(outcome) => {
                let summary = rec.0.summary(&outcome);
                match &outcome.divergence {
                    Some(d) => (RunStatus::Diverged, Some(d.to_string()), Some(summary)),
                    None => (RunStatus::Ok, None, Some(summary)),
                }
            }
            Err(e) => (RunStatus::Invalid, Some(e.to_string()), None),
        };
        RunRecord {
            i,
            values,
            status,
            reason,
            metrics: RunRecord::metrics_of(summary.as_ref()),
            counters: summary.map(|s| s.counters).unwrap_or_default(),
            env: rec.1.bins,
        }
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

/// Runs `todo` on `threads` workers (`None`: one per core), appending each record to `journal`
/// as it finishes. Workers stop taking runs once `stop` is set (by the caller, or here by a
/// write error). Returns how many runs were done.
pub fn run_all<W: Write + Send>(
    c: &Campaign,
    todo: &[u64],
    threads: Option<usize>,
    journal: &mut W,
    stop: &AtomicBool,
    progress: &dyn Progress,
) -> Result<u64, RunAllError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(RunAllError::Threads)?;
    let times = stats::envelope_times(c.base.simulation.duration);
    let journal = Mutex::new(journal);
    let failure: Mutex<Option<io::Error>> = Mutex::new(None);
    let ran = AtomicU64::new(0);
    pool.install(|| {
        todo.par_iter().with_max_len(1).for_each(|&i| {
            if stop.load(Ordering::Relaxed) {
                return;
            }
            let record = c.execute(i, &times);
            let written = record.to_line().map_err(io::Error::other).and_then(|line| {
                let mut j = journal.lock().unwrap_or_else(|e| e.into_inner());
                j.write_all(&line).and_then(|_| j.flush())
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
        });
    });
    match failure.into_inner().unwrap_or_else(|e| e.into_inner()) {
        Some(e) => Err(RunAllError::Journal(e)),
        None => Ok(ran.into_inner()),
    }
}
