//! What a campaign keeps of a run, below both the campaign runner and the batched engine
//! ([`crate::batch`]) that make it: the [`RunRecord`] (a line of a campaign's `runs.jsonl`) and
//! the [`EnvelopeRecorder`] of its error history.

pub mod envelope;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

pub use envelope::EnvelopeRecorder;

use crate::metrics::{Metrics, Summary};
use crate::sim::Outcome;

/// How a run of a campaign ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RunStatus {
    /// Reached its end.
    Ok,
    /// Diverged (see `reason`).
    Diverged,
    /// Its drawn values made an invalid scenario (see `reason`).
    Invalid,
}

/// One finished run, as a line of `runs.jsonl`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Run index.
    pub i: u64,
    /// The values of the varied keys, in the order of the `[[vary]]` entries.
    pub values: Vec<serde_json::Value>,
    /// How it ended.
    pub status: RunStatus,
    /// Why it diverged or was invalid.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// Every metric of [`Summary::METRICS`] then [`Summary::TAIL`], in that order.
    pub metrics: Vec<Option<f64>>,
    /// The controller's counters by name.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub counters: BTreeMap<String, u64>,
    /// Envelope bins ([`EnvelopeRecorder`]).
    pub env: Vec<u16>,
}

impl RunRecord {
    /// The metric called `name`: one of every run's, or a counter of its controller.
    pub fn metric(&self, name: &str) -> Option<f64> {
        match Summary::METRICS
            .iter()
            .chain(&Summary::TAIL)
            .position(|m| *m == name)
        {
            Some(k) => self.metrics.get(k).copied().flatten(),
            None => self.counters.get(name).map(|n| *n as f64),
        }
    }

    /// The metrics of `summary` in the record's order.
    pub fn metrics_of(summary: Option<&Summary>) -> Vec<Option<f64>> {
        Summary::METRICS
            .iter()
            .chain(&Summary::TAIL)
            .map(|m| summary.and_then(|s| s.metric(m)))
            .collect()
    }

    /// The line of the journal: the record as JSON and a newline.
    pub fn to_line(&self) -> Result<Vec<u8>, serde_json::Error> {
        let mut line = serde_json::to_vec(self)?;
        line.push(b'\n');
        Ok(line)
    }
}

impl RunRecord {
    /// The record of run `i`, which ended with `outcome`, from its recorders.
    pub(crate) fn of_run(
        i: u64,
        values: Vec<serde_json::Value>,
        metrics: &Metrics,
        outcome: &Outcome,
        env: Vec<u16>,
    ) -> RunRecord {
        let summary = metrics.summary(outcome);
        let (status, reason) = match &outcome.divergence {
            Some(d) => (RunStatus::Diverged, Some(d.to_string())),
            None => (RunStatus::Ok, None),
        };
        RunRecord {
            i,
            values,
            status,
            reason,
            metrics: RunRecord::metrics_of(Some(&summary)),
            counters: summary.counters,
            env,
        }
    }

    /// The record of run `i`, whose values make no valid scenario (`reason`).
    pub(crate) fn invalid(
        i: u64,
        values: Vec<serde_json::Value>,
        reason: String,
        times: &[f64],
    ) -> RunRecord {
        RunRecord {
            i,
            values,
            status: RunStatus::Invalid,
            reason: Some(reason),
            metrics: RunRecord::metrics_of(None),
            counters: Default::default(),
            env: vec![envelope::MISSING; 2 * times.len()],
        }
    }
}
