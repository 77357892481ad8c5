//! Campaigns: many runs of one scenario with dispersed parameters, or sweeps over a grid.
//!
//! A campaign ([`spec`]) names a base scenario and what varies. Run `i`'s values come from
//! `(seed, i)` alone (a ChaCha8 stream per run; the grid point is `i / runs`), so any run can be
//! replayed and results are bit-identical for any thread count, sharding or interruption.
//!
//! On disk, a campaign folder holds:
//! - `campaign.toml` (the campaign as given), `base.toml` (the base scenario resolved, with the
//!   fixed overrides applied) and `state.json` (fingerprint, size, shard): what identifies it;
//! - `runs.jsonl`: one line per finished run, appended as runs finish (the journal). An
//!   interrupted campaign resumes from it; shards are merged from theirs.
//! - once complete ([`finish`]): `runs.csv`, `aggregate.json`, the plots, and `worst/` with the
//!   runs kept in full.
//!
//! A run keeps its metrics and a 402-number summary of its error history (the envelope bins),
//! never its time series: memory per run is about 2 KB whatever the run's length; the runs
//! kept in full are run again at the end.

pub mod plots;
pub mod spec;
pub mod stats;

use std::collections::BTreeMap;
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use toml::Value;

use crate::metrics::{Metrics, Summary};
use crate::output::write_atomic;
use crate::scenario::{self, Override, Scenario};
use crate::sim;
pub use spec::{Campaign, CampaignError, Dist, Vary};
use stats::{Envelope, EnvelopeRecorder, MetricStats};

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
    /// Every metric of [`Summary::METRICS`], in that order.
    pub metrics: Vec<Option<f64>>,
    /// Envelope bins ([`stats::EnvelopeRecorder`]).
    pub env: Vec<u16>,
}

impl RunRecord {
    /// The metric called `name`.
    pub fn metric(&self, name: &str) -> Option<f64> {
        let k = Summary::METRICS.iter().position(|m| *m == name)?;
        self.metrics.get(k).copied().flatten()
    }

    /// True when the run meets the campaign's success criterion.
    pub fn success(&self, c: &Campaign) -> bool {
        self.status == RunStatus::Ok
            && c.success
                .iter()
                .all(|(m, bound)| self.metric(m).is_some_and(|v| v <= *bound))
    }
}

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
    /// The values of run `i` for each `[[vary]]` entry, and the seed of its random disturbance
    /// terms.
    pub fn values(&self, i: u64) -> (Vec<Value>, u64) {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(i);
        let mut g = i / self.runs;
        let sizes: Vec<u64> = self
            .vary
            .iter()
            .map(|v| match &v.dist {
                Dist::Axis(values) => values.len() as u64,
                _ => 1,
            })
            .collect();
        let mut axis_index = vec![0u64; sizes.len()];
        for k in (0..sizes.len()).rev() {
            axis_index[k] = g % sizes[k];
            g /= sizes[k];
        }
        let values = self
            .vary
            .iter()
            .zip(axis_index)
            .map(|(v, a)| match &v.dist {
                Dist::Axis(values) => values[a as usize].clone(),
                Dist::Uniform { low, high } => {
                    Value::Float(low + (high - low) * rng.random::<f64>())
                }
                Dist::Normal {
                    mean,
                    sd,
                    low,
                    high,
                } => {
                    let mut x = *mean;
                    for _ in 0..10_000 {
                        let z: f64 = StandardNormal.sample(&mut rng);
                        x = mean + sd * z;
                        if (*low..=*high).contains(&x) {
                            break;
                        }
                    }
                    Value::Float(x.clamp(*low, *high))
                }
                Dist::Choice(values) => values[rng.random_range(0..values.len())].clone(),
            })
            .collect();
        (values, rng.next_u64())
    }

    /// The scenario of run `i`, or why its values make no valid scenario.
    pub fn scenario(&self, i: u64) -> (Vec<Value>, Result<Scenario, String>) {
        let (values, seed) = self.values(i);
        let mut table = self.base_table.clone();
        let mut d = scenario::reader::Diagnostics::default();
        let sets_seed = self
            .vary
            .iter()
            .any(|v| v.keys.iter().any(|k| k == "simulation.seed"));
        if !sets_seed && has_random_terms(&self.base) {
            let o = Override {
                path: "simulation.seed".into(),
                value: Value::Integer((seed >> 1) as i64),
                text: String::new(),
            };
            scenario::apply_override(&mut table, &o, &mut d);
        }
        for (v, value) in self.vary.iter().zip(&values) {
            for key in &v.keys {
                let o = Override {
                    path: key.clone(),
                    value: value.clone(),
                    text: String::new(),
                };
                scenario::apply_override(&mut table, &o, &mut d);
            }
        }
        let result = match scenario::from_table(&table, Path::new(".")) {
            Ok((s, _)) if d.errors.is_empty() => Ok(s),
            Ok(_) => Err(d.errors),
            Err(e) => Err(d.errors.into_iter().chain(e).collect()),
        };
        let result = result.map_err(|problems| {
            problems
                .iter()
                .map(|p| p.to_string())
                .collect::<Vec<_>>()
                .join("; ")
        });
        (values, result)
    }

    /// Runs run `i` (without keeping its time series).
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
                    metrics: vec![None; Summary::METRICS.len()],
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
        let metrics = Summary::METRICS
            .iter()
            .map(|m| summary.as_ref().and_then(|s| s.metric(m)))
            .collect();
        RunRecord {
            i,
            values,
            status,
            reason,
            metrics,
            env: rec.1.bins,
        }
    }
}

fn has_random_terms(s: &Scenario) -> bool {
    let d = &s.disturbance;
    [&d.surge, &d.heave, &d.pitch, &s.current.x, &s.current.y]
        .iter()
        .any(|terms| {
            terms
                .iter()
                .any(|t| matches!(t, scenario::Term::GaussMarkov(_)))
        })
}

/// What identifies a campaign folder.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct State {
    /// mmauv's version.
    pub version: String,
    /// FNV-1a of the version, `campaign.toml` and `base.toml`.
    pub fingerprint: String,
    /// Runs in the whole campaign.
    pub total_runs: u64,
    /// `[I, N]`: this folder holds the runs with `i % N == I`.
    pub shard: [u64; 2],
}

fn fnv1a(parts: &[&[u8]]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for part in parts {
        for &b in *part {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
        h = (h ^ 0xff).wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// A campaign loaded for running: the campaign and the texts that identify it.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The campaign.
    pub campaign: Campaign,
    /// The campaign file's text.
    pub text: String,
    /// The resolved base scenario.
    pub base_toml: String,
}

impl Loaded {
    /// The state of a folder holding shard `shard` of this campaign.
    pub fn state(&self, shard: [u64; 2]) -> State {
        let version = env!("CARGO_PKG_VERSION").to_string();
        State {
            fingerprint: fnv1a(&[
                version.as_bytes(),
                self.text.as_bytes(),
                self.base_toml.as_bytes(),
            ]),
            version,
            total_runs: self.campaign.total_runs(),
            shard,
        }
    }
}

/// Campaign presets: TOML files in `campaigns/`, embedded.
pub const PRESETS: &[crate::scenario::presets::Preset] = &[
    crate::scenario::presets::Preset {
        name: "paper-robustness-mc",
        summary: "campaign: Figs. 5-7 with +-5% model errors and random disturbance phases, 1000 runs",
        toml: include_str!("../../../../campaigns/paper-robustness-mc.toml"),
    },
    crate::scenario::presets::Preset {
        name: "paper-region-of-attraction",
        summary: "campaign: Remark 1's region of initial errors that converge, a grid over x(0), y(0), theta(0)",
        toml: include_str!("../../../../campaigns/paper-region-of-attraction.toml"),
    },
    crate::scenario::presets::Preset {
        name: "paper-gain-sweep",
        summary: "campaign: tracking error and actuator use against k_e = k_z = k_s",
        toml: include_str!("../../../../campaigns/paper-gain-sweep.toml"),
    },
];

/// Loads a campaign preset or file; `extra` overrides the base scenario.
pub fn load(spec: &str, extra: &[Override]) -> Result<Loaded, CampaignError> {
    let (text, origin, dir) = match PRESETS.iter().find(|p| p.name == spec) {
        Some(p) => (p.toml.to_string(), p.name.to_string(), PathBuf::from(".")),
        None => {
            let path = PathBuf::from(spec);
            let text =
                crate::scenario::read_input_file(&path).map_err(|source| CampaignError::Io {
                    path: path.clone(),
                    source,
                })?;
            let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
            (text, spec.to_string(), dir)
        }
    };
    let campaign = spec::parse(&text, &origin, &dir, extra)?;
    let base_toml = campaign.base.to_toml();
    Ok(Loaded {
        campaign,
        text,
        base_toml,
    })
}

/// Loads the campaign of a folder written by [`run`] (its `campaign.toml` with `base.toml`).
pub fn load_dir(dir: &Path) -> Result<(Loaded, State), CampaignFailure> {
    let read = |name: &str| {
        fs::read_to_string(dir.join(name)).map_err(|e| {
            CampaignFailure::Input(format!(
                "{} is not a campaign folder: cannot read {name}: {e}",
                dir.display()
            ))
        })
    };
    let (text, base_toml, state) = (
        read("campaign.toml")?,
        read("base.toml")?,
        read("state.json")?,
    );
    let state: State = serde_json::from_str(&state).map_err(|e| {
        CampaignFailure::Input(format!(
            "{}: state.json: {e}",
            dir.join("state.json").display()
        ))
    })?;
    let mut table: toml::Table = toml::from_str(&text).map_err(|e| {
        CampaignFailure::Input(format!("{}: {e}", dir.join("campaign.toml").display()))
    })?;
    let base: toml::Table = toml::from_str(&base_toml)
        .map_err(|e| CampaignFailure::Input(format!("{}: {e}", dir.join("base.toml").display())))?;
    table.insert("base".into(), Value::Table(base));
    table.remove("set");
    let inline = toml::to_string(&table).unwrap_or_default();
    let origin = dir.join("campaign.toml").display().to_string();
    let campaign = spec::parse(&inline, &origin, dir, &[])
        .map_err(|e| CampaignFailure::Input(e.to_string()))?;
    let loaded = Loaded {
        campaign,
        text,
        base_toml,
    };
    if loaded.state(state.shard).fingerprint != state.fingerprint {
        return Err(CampaignFailure::Input(format!(
            "{}: the campaign files do not match their fingerprint (edited, or written by another mmauv version)",
            dir.display()
        )));
    }
    Ok((loaded, state))
}

/// Why a campaign stopped.
#[derive(Debug, thiserror::Error)]
pub enum CampaignFailure {
    /// Bad input: files, options, folders.
    #[error("{0}")]
    Input(String),
    /// Output could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: io::Error,
    },
}

fn io_at(path: &Path) -> impl FnOnce(io::Error) -> CampaignFailure + '_ {
    move |source| CampaignFailure::Io {
        path: path.to_path_buf(),
        source,
    }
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
    /// Show a progress bar (when stderr is a terminal).
    pub progress: bool,
}

/// How [`run`] ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Ended {
    /// Every run of the campaign (or shard) is done; for a whole campaign the outputs are
    /// written.
    Complete {
        /// Runs done in this call.
        ran: u64,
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

/// Visits each record of a journal once, streaming: the first line of an index wins, and lines
/// that do not parse (a line torn by a crash while it was written) are skipped and counted.
/// `visit` gets the record and its raw line. Returns the number of lines skipped.
pub fn scan_journal(
    path: &Path,
    mut visit: impl FnMut(RunRecord, &[u8]) -> Result<(), CampaignFailure>,
) -> Result<usize, CampaignFailure> {
    let file = match File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(0),
        Err(e) => {
            return Err(CampaignFailure::Input(format!(
                "cannot read {}: {e}",
                path.display()
            )));
        }
    };
    let mut seen = std::collections::HashSet::new();
    let mut skipped = 0;
    for line in BufReader::new(file).split(b'\n') {
        let line = line
            .map_err(|e| CampaignFailure::Input(format!("cannot read {}: {e}", path.display())))?;
        if line.is_empty() {
            continue;
        }
        match serde_json::from_slice::<RunRecord>(&line) {
            Ok(r) if seen.insert(r.i) => visit(r, &line)?,
            Ok(_) => skipped += 1,
            Err(_) => skipped += 1,
        }
    }
    Ok(skipped)
}

/// Reads a whole journal into memory (for tools and tests; campaigns stream it).
pub fn read_journal(path: &Path) -> Result<(BTreeMap<u64, RunRecord>, usize), CampaignFailure> {
    let mut records = BTreeMap::new();
    let skipped = scan_journal(path, |r, _| {
        records.insert(r.i, r);
        Ok(())
    })?;
    Ok((records, skipped))
}

/// Copies the records of the journals `from` that `keep` accepts into a new journal at `to`,
/// each index once, without torn lines. Returns the indices copied.
fn copy_journal(
    from: &[PathBuf],
    to: &Path,
    mut keep: impl FnMut(u64) -> bool,
) -> Result<std::collections::HashSet<u64>, CampaignFailure> {
    let mut copied = std::collections::HashSet::new();
    write_atomic(to, |f| {
        let mut w = io::BufWriter::new(f);
        for path in from {
            let skipped = scan_journal(path, |r, line| {
                if keep(r.i) && copied.insert(r.i) {
                    w.write_all(line)
                        .and_then(|_| w.write_all(b"\n"))
                        .map_err(io_at(to))?;
                }
                Ok(())
            })
            .map_err(|e| io::Error::other(e.to_string()))?;
            if skipped > 0 {
                eprintln!(
                    "warning: {}: skipped {skipped} unreadable or repeated line(s)",
                    path.display()
                );
            }
        }
        w.flush()
    })
    .map_err(io_at(to))?;
    Ok(copied)
}

/// Runs (or resumes) `loaded` into `dir`, then, for a whole campaign, [`finish`]es it. Sets of
/// finished runs are appended to `runs.jsonl` as they finish; when `stop` becomes true, workers
/// stop taking new runs and the call returns [`Ended::Interrupted`].
pub fn run(
    loaded: &Loaded,
    dir: &Path,
    opts: &Options,
    stop: &AtomicBool,
) -> Result<Ended, CampaignFailure> {
    let c = &loaded.campaign;
    let state = loaded.state(opts.shard);
    let [shard, shards] = opts.shard;
    let journal_path = dir.join("runs.jsonl");
    let state_path = dir.join("state.json");
    if state_path.exists() && !opts.force {
        let existing: Option<State> = fs::read_to_string(&state_path)
            .ok()
            .and_then(|s| serde_json::from_str(&s).ok());
        if !opts.resume {
            return Err(CampaignFailure::Input(format!(
                "{} already holds a campaign: add --resume to continue it, --force to start it again, or choose another --out",
                dir.display()
            )));
        }
        if existing.as_ref() != Some(&state) {
            return Err(CampaignFailure::Input(format!(
                "{} holds a different campaign (or shard) than the one given: cannot resume it",
                dir.display()
            )));
        }
    }
    if !state_path.exists() && journal_path.exists() && !opts.force {
        return Err(CampaignFailure::Input(format!(
            "{} holds a runs.jsonl without its state.json: not a folder this campaign can continue; use --force to start again or choose another --out",
            dir.display()
        )));
    }
    fs::create_dir_all(dir).map_err(io_at(dir))?;
    if opts.force {
        for name in ["runs.jsonl", "runs.csv", "aggregate.json", "state.json"] {
            let _ = fs::remove_file(dir.join(name));
        }
        let _ = fs::remove_dir_all(dir.join("worst"));
    }
    for (name, text) in [
        ("campaign.toml", loaded.text.as_str()),
        ("base.toml", loaded.base_toml.as_str()),
    ] {
        let path = dir.join(name);
        write_atomic(&path, |f| f.write_all(text.as_bytes())).map_err(io_at(&path))?;
    }
    let state_json = serde_json::to_string_pretty(&state).unwrap_or_default();
    write_atomic(&state_path, |f| f.write_all(state_json.as_bytes()))
        .map_err(io_at(&state_path))?;

    // What the journal holds already; a torn or repeated line is dropped by rewriting it.
    let mut done = std::collections::HashSet::new();
    let skipped = scan_journal(&journal_path, |r, _| {
        done.insert(r.i);
        Ok(())
    })?;
    if skipped > 0 {
        eprintln!(
            "warning: {}: {skipped} unreadable or repeated line(s) (a run cut short) are dropped; those runs are done again",
            journal_path.display()
        );
        let tmp = dir.join(".runs.jsonl.clean");
        copy_journal(std::slice::from_ref(&journal_path), &tmp, |_| true)?;
        fs::rename(&tmp, &journal_path).map_err(io_at(&journal_path))?;
    }
    let mine: Vec<u64> = (0..c.total_runs())
        .filter(|i| i % shards == shard)
        .collect();
    let todo: Vec<u64> = mine.iter().copied().filter(|i| !done.contains(i)).collect();
    let journal = OpenOptions::new()
        .create(true)
        .append(true)
        .open(&journal_path)
        .map_err(io_at(&journal_path))?;
    let journal = Mutex::new(io::BufWriter::new(journal));
    let times = stats::envelope_times(c.base.simulation.duration);
    let bar = progress_bar(todo.len() as u64, opts.progress);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.unwrap_or(0))
        .build()
        .map_err(|e| CampaignFailure::Input(format!("cannot start worker threads: {e}")))?;
    let write_error: Mutex<Option<io::Error>> = Mutex::new(None);
    let ran = std::sync::atomic::AtomicU64::new(0);
    pool.install(|| {
        todo.par_iter().with_max_len(1).for_each(|&i| {
            if stop.load(Ordering::Relaxed) {
                return;
            }
            let record = c.execute(i, &times);
            let mut line = serde_json::to_vec(&record).unwrap_or_default();
            line.push(b'\n');
            let mut j = journal.lock().unwrap_or_else(|e| e.into_inner());
            if let Err(e) = j.write_all(&line).and_then(|_| j.flush()) {
                stop.store(true, Ordering::Relaxed);
                write_error
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .get_or_insert(e);
            }
            drop(j);
            ran.fetch_add(1, Ordering::Relaxed);
            bar.inc(1);
        });
    });
    bar.finish_and_clear();
    let journal = journal.into_inner().unwrap_or_else(|e| e.into_inner());
    let file = journal
        .into_inner()
        .map_err(|e| io_at(&journal_path)(e.into_error()))?;
    file.sync_all().map_err(io_at(&journal_path))?;
    if let Some(e) = write_error.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(io_at(&journal_path)(e));
    }
    let ran = ran.into_inner();
    let done_now = (mine.len() - todo.len()) as u64 + ran;
    if done_now < mine.len() as u64 {
        return Ok(Ended::Interrupted {
            done: done_now,
            total: mine.len() as u64,
        });
    }
    if shards > 1 {
        return Ok(Ended::Complete {
            ran,
            aggregate: None,
        });
    }
    let aggregate = finish(loaded, dir, opts.plots)?;
    Ok(Ended::Complete {
        ran,
        aggregate: Some(aggregate),
    })
}

fn progress_bar(len: u64, show: bool) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    let target = if show && io::stderr().is_terminal() {
        indicatif::ProgressDrawTarget::stderr()
    } else {
        indicatif::ProgressDrawTarget::hidden()
    };
    let bar = indicatif::ProgressBar::with_draw_target(Some(len), target);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{elapsed_precise} [{wide_bar}] {pos}/{len} runs, {per_sec}, {eta} left",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

/// Merges the shard folders `dirs` of one campaign into `out` and finishes it.
pub fn merge(dirs: &[PathBuf], out: &Path, plots: bool) -> Result<Aggregate, CampaignFailure> {
    let Some(first) = dirs.first() else {
        return Err(CampaignFailure::Input(
            "merge needs at least one folder".into(),
        ));
    };
    let (loaded, state0) = load_dir(first)?;
    let mut shards_seen = Vec::new();
    for dir in dirs {
        let (other, state) = load_dir(dir)?;
        let same = other.text == loaded.text
            && other.base_toml == loaded.base_toml
            && state.version == state0.version;
        if !same || state.shard[1] != state0.shard[1] {
            return Err(CampaignFailure::Input(format!(
                "{} holds a different campaign, version or shard count than {}",
                dir.display(),
                first.display()
            )));
        }
        if shards_seen.contains(&state.shard[0]) {
            return Err(CampaignFailure::Input(format!(
                "shard {}/{} is given twice ({})",
                state.shard[0],
                state.shard[1],
                dir.display()
            )));
        }
        shards_seen.push(state.shard[0]);
    }
    fs::create_dir_all(out).map_err(io_at(out))?;
    let n = state0.shard[1];
    let journals: Vec<PathBuf> = dirs.iter().map(|d| d.join("runs.jsonl")).collect();
    let total = loaded.campaign.total_runs();
    let merged = out.join("runs.jsonl");
    let copied = copy_journal(&journals, &merged, |i| {
        i < total && shards_seen.contains(&(i % n))
    })?;
    if (copied.len() as u64) < total {
        let _ = fs::remove_file(&merged);
        let missing: Vec<u64> = (0..total).filter(|i| !copied.contains(i)).take(5).collect();
        return Err(CampaignFailure::Input(format!(
            "the shards hold {} of the {total} runs (missing e.g. {missing:?}): run every shard to its end first (`mmauv campaign ... --shard I/N --resume`)",
            copied.len()
        )));
    }
    for (name, text) in [
        ("campaign.toml", loaded.text.as_str()),
        ("base.toml", loaded.base_toml.as_str()),
    ] {
        let path = out.join(name);
        write_atomic(&path, |f| f.write_all(text.as_bytes())).map_err(io_at(&path))?;
    }
    let state = loaded.state([0, 1]);
    let state_path = out.join("state.json");
    let json = serde_json::to_string_pretty(&state).unwrap_or_default();
    write_atomic(&state_path, |f| f.write_all(json.as_bytes())).map_err(io_at(&state_path))?;
    finish(&loaded, out, plots)
}

/// `aggregate.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Aggregate {
    /// Campaign name.
    pub name: String,
    /// Runs.
    pub runs: u64,
    /// Runs that reached their end.
    pub ok: u64,
    /// Runs that diverged.
    pub diverged: u64,
    /// Runs whose values made an invalid scenario.
    pub invalid: u64,
    /// The success criterion, the count and rate of runs meeting it, with the 95% Wilson
    /// interval.
    pub success: SuccessStats,
    /// Statistics of each metric over the runs that reached their end.
    pub metrics: BTreeMap<String, MetricStats>,
    /// The runs kept in full, worst first.
    pub worst: Vec<Worst>,
}

/// Success statistics.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SuccessStats {
    /// `metric <= bound` for each entry, and not diverged.
    pub criterion: BTreeMap<String, f64>,
    /// Runs meeting it.
    pub count: u64,
    /// Their fraction.
    pub rate: f64,
    /// 95% Wilson score interval of the rate.
    pub ci95: Option<[f64; 2]>,
}

/// A run kept in full.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Worst {
    /// Run index.
    pub index: u64,
    /// The ordering metric's value.
    pub value: Option<f64>,
    /// Its folder, relative to the campaign folder.
    pub folder: String,
}

/// Writes a complete campaign's outputs from its journal: `runs.csv` (sorted by index),
/// `aggregate.json`, plots, and the worst runs in full. The journal stays as it is: in the
/// order the runs finished.
pub fn finish(loaded: &Loaded, dir: &Path, plots: bool) -> Result<Aggregate, CampaignFailure> {
    let c = &loaded.campaign;
    let total = c.total_runs();
    // One pass over the journal: the envelope is summed as records come, and each record keeps
    // its metrics but not its envelope bins.
    let mut envelope = Envelope::new(stats::envelope_times(c.base.simulation.duration));
    let mut records: Vec<RunRecord> = Vec::with_capacity(total as usize);
    scan_journal(&dir.join("runs.jsonl"), |mut r, _| {
        if r.i < total {
            if r.status == RunStatus::Ok {
                envelope.add(&r.env);
            }
            r.env = Vec::new();
            records.push(r);
        }
        Ok(())
    })?;
    if (records.len() as u64) < total {
        return Err(CampaignFailure::Input(format!(
            "{}: {} of {total} runs done",
            dir.display(),
            records.len()
        )));
    }
    records.sort_by_key(|r| r.i);

    let csv_path = dir.join("runs.csv");
    write_atomic(&csv_path, |f| write_runs_csv(f, c, &records)).map_err(io_at(&csv_path))?;

    let count = |s: RunStatus| records.iter().filter(|r| r.status == s).count() as u64;
    let successes = records.iter().filter(|r| r.success(c)).count() as u64;
    let metrics = Summary::METRICS
        .iter()
        .map(|m| {
            let values = records
                .iter()
                .filter(|r| r.status == RunStatus::Ok)
                .filter_map(|r| r.metric(m))
                .collect();
            (m.to_string(), MetricStats::of(values))
        })
        .collect();

    // The worst runs, run again in full.
    let mut order: Vec<&RunRecord> = records.iter().collect();
    order.sort_by(|a, b| {
        let key = |r: &RunRecord| r.metric(c.keep_by).unwrap_or(f64::INFINITY);
        key(b).total_cmp(&key(a)).then(a.i.cmp(&b.i))
    });
    let worst_dir = dir.join("worst");
    let _ = fs::remove_dir_all(&worst_dir);
    let mut worst = Vec::new();
    for (rank, r) in order.iter().take(c.keep_worst).enumerate() {
        let folder = format!("worst/{:02}-run{}", rank + 1, r.i);
        if let (_, Ok(s)) = c.scenario(r.i) {
            crate::run_to_dir(&s, &dir.join(&folder), plots)
                .map_err(|e| CampaignFailure::Input(e.to_string()))?;
        }
        worst.push(Worst {
            index: r.i,
            value: r.metric(c.keep_by),
            folder,
        });
    }
    let aggregate = Aggregate {
        name: c.name.clone(),
        runs: total,
        ok: count(RunStatus::Ok),
        diverged: count(RunStatus::Diverged),
        invalid: count(RunStatus::Invalid),
        success: SuccessStats {
            criterion: c.success.iter().map(|(m, b)| (m.to_string(), *b)).collect(),
            count: successes,
            rate: successes as f64 / total.max(1) as f64,
            ci95: stats::wilson(successes, total),
        },
        metrics,
        worst,
    };
    let agg_path = dir.join("aggregate.json");
    let json = serde_json::to_string_pretty(&aggregate).unwrap_or_default();
    write_atomic(&agg_path, |f| {
        f.write_all(json.as_bytes())?;
        f.write_all(b"\n")
    })
    .map_err(io_at(&agg_path))?;
    if plots {
        plots::campaign_plots(dir, c, &records, &envelope).map_err(|e| CampaignFailure::Io {
            path: e.path,
            source: e.source,
        })?;
    }
    Ok(aggregate)
}

fn write_runs_csv(f: &mut File, c: &Campaign, records: &[RunRecord]) -> io::Result<()> {
    let mut w = io::BufWriter::new(f);
    let mut header = vec!["index".to_string()];
    header.extend(c.vary.iter().map(|v| v.name.clone()));
    header.extend(["status".to_string(), "success".to_string()]);
    header.extend(Summary::METRICS.iter().map(|m| m.to_string()));
    header.push("reason".into());
    writeln!(w, "{}", header.join(","))?;
    let mut buf = ryu::Buffer::new();
    for r in records {
        let mut fields = vec![r.i.to_string()];
        fields.extend(r.values.iter().map(|v| {
            match v {
                serde_json::Value::Number(n) => n
                    .as_f64()
                    .map_or(n.to_string(), |x| buf.format(x).to_string()),
                serde_json::Value::String(s) => csv_quote(s),
                other => other.to_string(),
            }
        }));
        let status = match r.status {
            RunStatus::Ok => "ok",
            RunStatus::Diverged => "diverged",
            RunStatus::Invalid => "invalid",
        };
        fields.push(status.into());
        fields.push(r.success(c).to_string());
        fields.extend(
            r.metrics
                .iter()
                .map(|m| m.map_or(String::new(), |x| buf.format(x).to_string())),
        );
        fields.push(r.reason.as_deref().map(csv_quote).unwrap_or_default());
        writeln!(w, "{}", fields.join(","))?;
    }
    w.flush()
}

fn csv_quote(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}
