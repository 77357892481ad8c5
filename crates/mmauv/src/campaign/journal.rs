//! The journal `runs.jsonl`: one [`RunRecord`] per line, appended as runs finish, streamed when
//! read. A line torn by a crash while it was written is skipped (and that run done again); the
//! first line of an index wins.
//!
//! A line is read as a record only when it has the shape a campaign writes ([`Shape`]); any
//! other line (torn, edited by hand, from another campaign) is unreadable like a torn one:
//! skipped, counted, and its run done again on resume.

use std::collections::{BTreeMap, HashSet};
use std::fs::File;
use std::io::{self, BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

use toml::Value;

use super::spec::Campaign;
use super::{CampaignFailure, io_at, stats};
use crate::metrics::Summary;
use crate::record::envelope::{BINS, MISSING};
use crate::record::{RunRecord, RunStatus};

/// A varied key's value as the journal writes it.
pub(crate) fn to_json(v: &Value) -> serde_json::Value {
    match v {
        Value::Float(x) => serde_json::json!(x),
        Value::Integer(i) => serde_json::json!(i),
        Value::Boolean(b) => serde_json::json!(b),
        Value::String(s) => serde_json::json!(s),
        other => serde_json::Value::String(other.to_string()),
    }
}

/// What a line of a journal must be to be read as a record: the shape of what a campaign
/// writes ([`Campaign::execute`]). A line of another shape is unreadable, as a torn line is.
///
/// Every record ([`Shape::Any`]) has:
/// - `metrics`: one number or `null` for each of [`Summary::METRICS`] then [`Summary::TAIL`],
///   no more and no fewer;
/// - `counters`: whole numbers, each named as a counter of some controller kind;
/// - `env`: two envelope bins per envelope time ([`stats::ENVELOPE_INTERVALS`] + 1 times),
///   each a bin below [`BINS`] or [`MISSING`];
/// - `status` `ok` without a `reason`, or `diverged` or `invalid` with one; an `invalid` run
///   has no metric, no counter and every bin missing (it never ran).
///
/// A record of campaign `c` ([`Shape::Of`]) has besides:
/// - `i`: one of the campaign's run indices (below [`Campaign::total_runs`]);
/// - `values`: exactly run `i`'s values of the `[[vary]]` entries, as the campaign draws
///   them from `(seed, i)` ([`Campaign::values`]): a record whose values differ is not one of
///   this campaign's runs, and `runs.csv` would list values that no run used.
#[derive(Clone, Copy, Debug)]
pub enum Shape<'c> {
    /// The shape of a record of any campaign.
    Any,
    /// The shape of a record of this campaign.
    Of(&'c Campaign),
}

impl Shape<'_> {
    /// True when `r` has this shape.
    pub fn admits(&self, r: &RunRecord) -> bool {
        r.has_own_shape()
            && match self {
                Shape::Any => true,
                Shape::Of(c) => {
                    r.i < c.total_runs()
                        && r.values.len() == c.vary.len()
                        && c.values(r.i)
                            .0
                            .iter()
                            .map(to_json)
                            .eq(r.values.iter().cloned())
                }
            }
    }
}

impl RunRecord {
    /// The campaign-independent part of [`Shape`].
    fn has_own_shape(&self) -> bool {
        let env_len = 2 * (stats::ENVELOPE_INTERVALS + 1);
        let bins_ok = self.env.len() == env_len
            && self
                .env
                .iter()
                .all(|&b| b == MISSING || (b as usize) < BINS);
        let metrics_ok = self.metrics.len() == Summary::METRICS.len() + Summary::TAIL.len();
        let counters_ok = self.counters.keys().all(|name| is_counter(name));
        let status_ok = match self.status {
            RunStatus::Ok => self.reason.is_none(),
            RunStatus::Diverged => self.reason.is_some(),
            RunStatus::Invalid => {
                self.reason.is_some()
                    && self.metrics.iter().all(Option::is_none)
                    && self.counters.is_empty()
                    && self.env.iter().all(|&b| b == MISSING)
            }
        };
        bins_ok && metrics_ok && counters_ok && status_ok
    }
}

/// True when `name` is a counter of some controller kind.
fn is_counter(name: &str) -> bool {
    crate::controllers::kinds().any(|k| k.counters().iter().any(|c| c.name == name))
}

/// Visits each record of a journal once, streaming: the first line of an index wins, and lines
/// that do not parse (a line torn by a crash while it was written) or have another shape than
/// every record has ([`Shape::Any`]) are skipped and counted. `visit` gets the record and its
/// raw line. Returns the number of lines skipped.
pub fn scan(
    path: &Path,
    visit: impl FnMut(RunRecord, &[u8]) -> Result<(), CampaignFailure>,
) -> Result<usize, CampaignFailure> {
    scan_as(path, Shape::Any, visit)
}

/// [`scan`], reading as records only the lines of `shape`.
pub fn scan_as(
    path: &Path,
    shape: Shape,
    visit: impl FnMut(RunRecord, &[u8]) -> Result<(), CampaignFailure>,
) -> Result<usize, CampaignFailure> {
    let file = match File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(0),
        Err(source) => {
            return Err(CampaignFailure::Read {
                path: path.to_path_buf(),
                source,
            });
        }
    };
    scan_reader(BufReader::new(file), path, shape, visit)
}

/// Lines [`scan_reader`] reads and parses at a time, in parallel on the current rayon pool.
const SCAN_BATCH: usize = 256;

/// [`scan_as`] over any reader (`path` names it in errors). The lines are parsed (and their
/// shape checked) a batch at a time in parallel and visited in order, so that the result is
/// that of parsing them one by one (a campaign's finish reads its whole journal while the other
/// cores would idle).
pub fn scan_reader(
    reader: impl BufRead,
    path: &Path,
    shape: Shape,
    mut visit: impl FnMut(RunRecord, &[u8]) -> Result<(), CampaignFailure>,
) -> Result<usize, CampaignFailure> {
    use rayon::prelude::*;
    let mut seen = HashSet::new();
    let mut skipped = 0;
    let mut lines = reader.split(b'\n');
    loop {
        let batch = lines
            .by_ref()
            .take(SCAN_BATCH)
            .collect::<Result<Vec<_>, _>>()
            .map_err(|source| CampaignFailure::Read {
                path: path.to_path_buf(),
                source,
            })?;
        if batch.is_empty() {
            return Ok(skipped);
        }
        let parsed: Vec<_> = batch
            .par_iter()
            .map(|line| {
                serde_json::from_slice::<RunRecord>(line)
                    .ok()
                    .filter(|r| shape.admits(r))
            })
            .collect();
        for (line, record) in batch.iter().zip(parsed) {
            if line.is_empty() {
                continue;
            }
            match record {
                Some(r) if seen.insert(r.i) => visit(r, line)?,
                _ => skipped += 1,
            }
        }
    }
}

/// True when the journal at `path` is empty, missing, or ends with a newline.
pub fn ends_with_newline(path: &Path) -> Result<bool, CampaignFailure> {
    use std::io::{Read, Seek, SeekFrom};
    let mut f = match File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(true),
        Err(source) => {
            return Err(CampaignFailure::Read {
                path: path.to_path_buf(),
                source,
            });
        }
    };
    let read = |source| CampaignFailure::Read {
        path: path.to_path_buf(),
        source,
    };
    let len = f.metadata().map_err(read)?.len();
    if len == 0 {
        return Ok(true);
    }
    f.seek(SeekFrom::End(-1)).map_err(read)?;
    let mut last = [0u8];
    f.read_exact(&mut last).map_err(read)?;
    Ok(last[0] == b'\n')
}

/// Reads a whole journal into memory (for tools and tests; campaigns stream it).
pub fn read(path: &Path) -> Result<(BTreeMap<u64, RunRecord>, usize), CampaignFailure> {
    let mut records = BTreeMap::new();
    let skipped = scan(path, |r, _| {
        records.insert(r.i, r);
        Ok(())
    })?;
    Ok((records, skipped))
}

/// Copies the records of the journals `from` that `keep` accepts into a new journal at `to`
/// (written atomically), each index once, without torn lines (nor lines of another shape than
/// every record has). Returns the indices copied and, per journal, the lines skipped.
pub fn copy(
    from: &[PathBuf],
    to: &Path,
    keep: impl FnMut(u64) -> bool,
) -> Result<(HashSet<u64>, Vec<usize>), CampaignFailure> {
    copy_as(from, to, Shape::Any, keep)
}

/// [`copy`], copying only the records of `shape`.
pub fn copy_as(
    from: &[PathBuf],
    to: &Path,
    shape: Shape,
    mut keep: impl FnMut(u64) -> bool,
) -> Result<(HashSet<u64>, Vec<usize>), CampaignFailure> {
    let mut copied = HashSet::new();
    let mut skipped = Vec::with_capacity(from.len());
    let mut failure = None;
    crate::output::write_atomic(to, |f| {
        let mut w = io::BufWriter::new(f);
        for path in from {
            let scanned = scan_as(path, shape, |r, line| {
                if keep(r.i) && copied.insert(r.i) {
                    w.write_all(line)
                        .and_then(|_| w.write_all(b"\n"))
                        .map_err(io_at(to))?;
                }
                Ok(())
            });
            match scanned {
                Ok(n) => skipped.push(n),
                Err(e) => {
                    failure = Some(e);
                    return Err(io::Error::other("reading a journal failed"));
                }
            }
        }
        w.flush()
    })
    .map_err(|e| failure.take().unwrap_or_else(|| io_at(to)(e)))?;
    Ok((copied, skipped))
}
