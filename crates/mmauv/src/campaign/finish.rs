//! Finishing a complete campaign from its journal: `runs.csv`, `aggregate.json`, the plots, the
//! worst runs in full and `report.html`; and merging the shard folders of one campaign into its
//! whole.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Serialize;

use super::folder::{Loaded, load_dir, write_identity};
use super::journal;
use super::spec::Campaign;
use super::stats::{self, Envelope, MetricStats};
use super::{CampaignFailure, Progress, io_at};
use crate::metrics::Summary;
use crate::outdir::OutputDir;
use crate::record::{RunRecord, RunStatus};
use crate::{Outputs, RunError, report};

/// Merges the shard folders `dirs` of one campaign into `out` and finishes it.
///
/// The shards are only read (each under a shared lock, so no mmauv writes them meanwhile), never
/// modified. `out` may not be one of them, nor a folder holding a campaign unless `force`; every
/// shard's journal is checked to be complete before anything is written, and a merge that fails
/// removes what it wrote.
pub fn merge(
    dirs: &[PathBuf],
    out: &Path,
    outputs: &Outputs,
    force: bool,
    progress: &dyn Progress,
) -> Result<Aggregate, CampaignFailure> {
    let Some(first) = dirs.first() else {
        return Err(CampaignFailure::Input(
            "merge needs at least one folder".into(),
        ));
    };
    let target = crate::outdir::absolute(out);
    for dir in dirs {
        if crate::outdir::absolute(dir) == target {
            return Err(CampaignFailure::Input(format!(
                "--out {} is one of the shards being merged: a merge never writes into its inputs; choose a new folder",
                out.display()
            )));
        }
    }
    let mut locks = Vec::with_capacity(dirs.len());
    for dir in dirs {
        locks.push(crate::outdir::read_lock(dir)?);
    }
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
    let n = state0.shard[1];
    let journals: Vec<PathBuf> = dirs.iter().map(|d| d.join("runs.jsonl")).collect();
    let total = loaded.campaign.total_runs();
    let keep = |i: u64| i < total && shards_seen.contains(&(i % n));
    // Records of this campaign's shape only: a line edited by hand, or of another campaign,
    // is unreadable as a torn one is, and its run is missing until its shard is resumed.
    let shape = journal::Shape::Of(&loaded.campaign);
    // Every run must be there before anything is written.
    let mut present = std::collections::HashSet::new();
    for path in &journals {
        let skipped = journal::scan_as(path, shape, |r, _| {
            if keep(r.i) {
                present.insert(r.i);
            }
            Ok(())
        })?;
        if skipped > 0 {
            progress.warning(&format!(
                "{}: skipped {skipped} unreadable or repeated line(s)",
                path.display()
            ));
        }
    }
    if (present.len() as u64) < total {
        let missing: Vec<u64> = (0..total)
            .filter(|i| !present.contains(i))
            .take(5)
            .collect();
        return Err(CampaignFailure::Input(format!(
            "the shards hold {} of the {total} runs (missing e.g. {missing:?}): run every shard to its end first (`mmauv campaign ... --shard I/N --resume`)",
            present.len()
        )));
    }
    let existed = out.exists();
    if crate::outdir::holds(out) == Some(crate::outdir::Holds::Campaign) && !force {
        return Err(CampaignFailure::Input(format!(
            "{} holds a campaign: add --force to replace it with the merge (the shards are never touched), or choose another --out",
            out.display()
        )));
    }
    let mut dir = crate::outdir::OutputDir::open(
        out,
        crate::outdir::Holds::Campaign,
        force,
        &super::own_files(outputs.plots),
    )?;
    let result = (|| {
        dir.remove_all_but(&[])?;
        let merged = dir.claim("runs.jsonl")?;
        journal::copy_as(&journals, &merged, shape, keep)?;
        write_identity(&loaded, &loaded.state([0, 1]), &mut dir)?;
        finish(&loaded, &mut dir, outputs)
    })();
    drop(locks);
    if result.is_err() {
        // A failed merge leaves nothing behind: mmauv's files go, and the folder if it made it.
        let _ = dir.remove_all_but(&[]);
        drop(dir);
        if !existed {
            let _ = std::fs::remove_file(out.join(crate::outdir::LOCK));
            let _ = std::fs::remove_file(out.join(crate::outdir::MANIFEST));
            let _ = std::fs::remove_dir(out);
        }
    }
    result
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

/// A campaign's records as its finish uses them: each run's record without its envelope bins,
/// which are summed into the envelope as the records come. Built from the journal
/// ([`Records::read`]), or by the process that ran the campaign as it writes the journal
/// ([`Records::add`] of each line's record): the same either way.
#[derive(Debug)]
pub struct Records {
    records: Vec<RunRecord>,
    envelope: Envelope,
    total: u64,
}

impl Records {
    /// No records yet, for campaign `c`.
    pub fn new(c: &Campaign) -> Self {
        Records {
            records: Vec::new(),
            envelope: Envelope::new(stats::envelope_times(c.base.simulation.duration)),
            total: c.total_runs(),
        }
    }

    /// Adds run `r`'s record as its line of the journal holds it: a metric that is not finite
    /// is missing there, as JSON has no NaN or infinity (and a NaN value of a varied key is
    /// `null` already). Indices beyond the campaign's runs are left out.
    pub fn add(&mut self, mut r: RunRecord) {
        if r.i >= self.total {
            return;
        }
        if r.status == RunStatus::Ok {
            self.envelope.add(&r.env);
        }
        r.env = Vec::new();
        for m in &mut r.metrics {
            *m = m.filter(|x| x.is_finite());
        }
        self.records.push(r);
    }

    /// The records of the journal at `path`, read once.
    pub fn read(c: &Campaign, path: &Path) -> Result<Self, CampaignFailure> {
        let mut records = Records::new(c);
        records.records.reserve(c.total_runs() as usize);
        journal::scan_as(path, journal::Shape::Of(c), |r, _| {
            records.add(r);
            Ok(())
        })?;
        Ok(records)
    }
}

/// Writes a complete campaign's outputs from its journal: `runs.csv` (sorted by index),
/// `aggregate.json`, plots, the worst runs in full and `report.html`, as `outputs` asks (the
/// worst runs get the same outputs). The journal stays as it is: in the order the runs
/// finished.
pub fn finish(
    loaded: &Loaded,
    out: &mut OutputDir,
    outputs: &Outputs,
) -> Result<Aggregate, CampaignFailure> {
    let records = Records::read(&loaded.campaign, &out.path().join("runs.jsonl"))?;
    finish_records(loaded, out, outputs, records)
}

/// [`finish()`] from the journal's `records`, known already.
pub fn finish_records(
    loaded: &Loaded,
    out: &mut OutputDir,
    outputs: &Outputs,
    records: Records,
) -> Result<Aggregate, CampaignFailure> {
    let Outputs { plots, report } = *outputs;
    let dir = out.path().to_path_buf();
    let dir = dir.as_path();
    let c = &loaded.campaign;
    let total = c.total_runs();
    let Records {
        mut records,
        envelope,
        ..
    } = records;
    if (records.len() as u64) < total {
        return Err(CampaignFailure::Input(format!(
            "{}: {} of {total} runs done",
            dir.display(),
            records.len()
        )));
    }
    records.sort_by_key(|r| r.i);

    let count = |s: RunStatus| records.iter().filter(|r| r.status == s).count() as u64;
    let successes = records.iter().filter(|r| r.success(c)).count() as u64;
    let statistics = || -> BTreeMap<String, MetricStats> {
        metric_names(&records)
            .iter()
            .map(|m| {
                let values = records
                    .iter()
                    .filter(|r| r.status == RunStatus::Ok)
                    .filter_map(|r| r.metric(m))
                    .collect();
                (m.to_string(), MetricStats::of(values))
            })
            .collect()
    };

    // The worst runs, run again in full.
    let mut order: Vec<&RunRecord> = records.iter().collect();
    order.sort_by(|a, b| {
        let key = |r: &RunRecord| r.metric(c.keep_by).unwrap_or(f64::INFINITY);
        key(b).total_cmp(&key(a)).then(a.i.cmp(&b.i))
    });
    out.remove("worst")?;
    if c.keep_worst > 0 {
        out.claim("worst")?;
    }
    // The kept runs the report plays, decimated at once for a page of several runs. Each is
    // run again in its own folder, in parallel on the caller's rayon pool.
    let rows = report::rows_per_run(c.keep_worst.min(report::PLAYABLE_RUNS));
    let kept: Vec<(usize, &RunRecord)> = order
        .iter()
        .copied()
        .take(c.keep_worst)
        .enumerate()
        .collect();
    let rerun = |&(rank, r): &(usize, &RunRecord)| -> Result<_, CampaignFailure> {
        let folder = format!("worst/{:02}-run{}", rank + 1, r.i);
        let mut run = None;
        if let (_, Ok(s)) = c.scenario(r.i) {
            let options = crate::RunOptions {
                outputs: *outputs,
                force: false,
            };
            let result =
                crate::run_to_dir(&s, &dir.join(&folder), options).map_err(|e| match e {
                    RunError::Output(e) => CampaignFailure::Io {
                        path: e.path,
                        source: e.source,
                    },
                    RunError::Dir(e) => CampaignFailure::Dir(e),
                    other => CampaignFailure::Input(format!("{folder}: {other}")),
                })?;
            run = result.report.filter(|_| rank < report::PLAYABLE_RUNS);
        }
        if let Some(run) = &mut run {
            run.track.decimate_to(rows);
        }
        let worst = Worst {
            index: r.i,
            value: r.metric(c.keep_by),
            folder,
        };
        Ok((run, worst))
    };
    // `runs.csv` and the statistics meanwhile, on a thread the re-runs leave free.
    let (tables, reruns) = rayon::join(
        || -> Result<_, CampaignFailure> {
            out.write("runs.csv", |f| write_runs_csv(f, c, &records))?;
            Ok(statistics())
        },
        || kept.par_iter().map(rerun).collect::<Result<Vec<_>, _>>(),
    );
    let metrics = tables?;
    let (playable, worst): (Vec<_>, Vec<_>) = reruns?.into_iter().unzip();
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
    let json = serde_json::to_string_pretty(&aggregate).map_err(|e| io_at(&agg_path)(e.into()))?;
    // The plots; the PNGs also embedded in the report.
    let mut images = Vec::new();
    #[cfg(feature = "plots")]
    if plots {
        for name in super::plots::PLOT_FILES {
            out.claim(name)?;
        }
        let mut written =
            super::plots::campaign_plots(dir, c, &records, &envelope).map_err(|e| {
                CampaignFailure::Io {
                    path: e.path,
                    source: e.source,
                }
            })?;
        written.sort();
        images = report::Image::pngs(&written).map_err(|e| CampaignFailure::Read {
            path: e.path,
            source: e.source,
        })?;
    }
    #[cfg(not(feature = "plots"))]
    let _ = (plots, &envelope, &mut images);
    if report {
        let report_path = out.claim("report.html")?;
        super::page::page(c, &aggregate, images, playable)
            .write(&report_path)
            .map_err(|e| CampaignFailure::Io {
                path: e.path,
                source: e.source,
            })?;
    }
    // Last, as summary.json is for a run: its presence says the campaign's outputs are complete.
    out.write("aggregate.json", |f| {
        f.write_all(json.as_bytes())?;
        f.write_all(b"\n")
    })?;
    Ok(aggregate)
}

fn write_runs_csv(f: &mut File, c: &Campaign, records: &[RunRecord]) -> io::Result<()> {
    let mut w = io::BufWriter::new(f);
    let mut header = vec!["index".to_string()];
    // One column per varied key: a tied entry (`keys = [...]`) shows its value under each.
    header.extend(c.vary.iter().flat_map(|v| v.keys.iter().cloned()));
    header.extend(["status".to_string(), "success".to_string()]);
    let names = metric_names(records);
    header.extend(names.iter().cloned());
    header.push("reason".into());
    writeln!(w, "{}", header.join(","))?;
    let mut buf = ryu::Buffer::new();
    for r in records {
        let mut fields = vec![r.i.to_string()];
        for (v, entry) in r.values.iter().zip(&c.vary) {
            let text = match v {
                serde_json::Value::Number(n) => n
                    .as_f64()
                    .map_or(n.to_string(), |x| buf.format(x).to_string()),
                serde_json::Value::String(s) => csv_quote(s),
                other => other.to_string(),
            };
            fields.extend(std::iter::repeat_n(text, entry.keys.len()));
        }
        let status = match r.status {
            RunStatus::Ok => "ok",
            RunStatus::Diverged => "diverged",
            RunStatus::Invalid => "invalid",
        };
        fields.push(status.into());
        fields.push(r.success(c).to_string());
        fields.extend(names.iter().map(|m| match r.metric(m) {
            None => String::new(),
            // Counts as whole numbers (178, not 178.0).
            Some(x) if Summary::is_count(m) && x.fract() == 0.0 && x.abs() < 9e15 => {
                format!("{}", x as i64)
            }
            Some(x) => buf.format(x).to_string(),
        }));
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

/// The metric columns of `records`: every run's metrics, then the counters any of their
/// controllers kept (by name), then [`Summary::TAIL`].
pub fn metric_names(records: &[RunRecord]) -> Vec<String> {
    let counters: std::collections::BTreeSet<&String> =
        records.iter().flat_map(|r| r.counters.keys()).collect();
    Summary::METRICS
        .iter()
        .map(|m| m.to_string())
        .chain(counters.into_iter().cloned())
        .chain(Summary::TAIL.iter().map(|m| m.to_string()))
        .collect()
}
