//! Finishing a complete campaign from its journal: `runs.csv`, `aggregate.json`, the plots, the
//! worst runs in full and `report.html`; and merging the shard folders of one campaign into its
//! whole.

use std::collections::BTreeMap;
use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::folder::{Loaded, load_dir, write_identity};
use super::journal::{self, RunRecord, RunStatus};
use super::spec::Campaign;
use super::stats::{self, Envelope, MetricStats};
use super::{CampaignFailure, Progress, io_at};
use crate::metrics::Summary;
use crate::output::write_atomic;
use crate::{Outputs, RunError, report};

/// Merges the shard folders `dirs` of one campaign into `out` and finishes it.
pub fn merge(
    dirs: &[PathBuf],
    out: &Path,
    outputs: &Outputs,
    progress: &dyn Progress,
) -> Result<Aggregate, CampaignFailure> {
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
    let (copied, skipped) = journal::copy(&journals, &merged, |i| {
        i < total && shards_seen.contains(&(i % n))
    })?;
    for (path, skipped) in journals.iter().zip(skipped) {
        if skipped > 0 {
            progress.warning(&format!(
                "{}: skipped {skipped} unreadable or repeated line(s)",
                path.display()
            ));
        }
    }
    if (copied.len() as u64) < total {
        let _ = fs::remove_file(&merged);
        let missing: Vec<u64> = (0..total).filter(|i| !copied.contains(i)).take(5).collect();
        return Err(CampaignFailure::Input(format!(
            "the shards hold {} of the {total} runs (missing e.g. {missing:?}): run every shard to its end first (`mmauv campaign ... --shard I/N --resume`)",
            copied.len()
        )));
    }
    write_identity(&loaded, &loaded.state([0, 1]), out)?;
    finish(&loaded, out, outputs)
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
/// `aggregate.json`, plots, the worst runs in full and `report.html`, as `outputs` asks (the
/// worst runs get the same outputs). The journal stays as it is: in the order the runs
/// finished.
pub fn finish(
    loaded: &Loaded,
    dir: &Path,
    outputs: &Outputs,
) -> Result<Aggregate, CampaignFailure> {
    let Outputs { plots, report } = *outputs;
    let c = &loaded.campaign;
    let total = c.total_runs();
    // One pass over the journal: the envelope is summed as records come, and each record keeps
    // its metrics but not its envelope bins.
    let mut envelope = Envelope::new(stats::envelope_times(c.base.simulation.duration));
    let mut records: Vec<RunRecord> = Vec::with_capacity(total as usize);
    journal::scan(&dir.join("runs.jsonl"), |mut r, _| {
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
    let metrics = metric_names(&records)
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
    // The kept runs the report plays, decimated at once for a page of several runs.
    let mut playable = Vec::new();
    let rows = report::rows_per_run(c.keep_worst.min(report::PLAYABLE_RUNS));
    for (rank, r) in order.iter().take(c.keep_worst).enumerate() {
        let folder = format!("worst/{:02}-run{}", rank + 1, r.i);
        let mut run = None;
        if let (_, Ok(s)) = c.scenario(r.i) {
            let result =
                crate::run_to_dir(&s, &dir.join(&folder), outputs).map_err(|e| match e {
                    RunError::Output(e) => CampaignFailure::Io {
                        path: e.path,
                        source: e.source,
                    },
                    other => CampaignFailure::Input(format!("{folder}: {other}")),
                })?;
            run = result.report.filter(|_| rank < report::PLAYABLE_RUNS);
        }
        if let Some(run) = &mut run {
            run.track.decimate_to(rows);
        }
        playable.push(run);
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
    let json = serde_json::to_string_pretty(&aggregate).map_err(|e| io_at(&agg_path)(e.into()))?;
    write_atomic(&agg_path, |f| {
        f.write_all(json.as_bytes())?;
        f.write_all(b"\n")
    })
    .map_err(io_at(&agg_path))?;
    // The PNG plots, embedded in the report.
    let mut images = Vec::new();
    #[cfg(feature = "plots")]
    if plots {
        let mut written =
            super::plots::campaign_plots(dir, c, &records, &envelope).map_err(|e| {
                CampaignFailure::Io {
                    path: e.path,
                    source: e.source,
                }
            })?;
        written.retain(|p| p.extension().is_some_and(|e| e == "png"));
        written.sort();
        for png in written {
            let bytes = fs::read(&png).map_err(|source| CampaignFailure::Read {
                path: png.clone(),
                source,
            })?;
            let title = png.file_stem().map(|s| s.to_string_lossy().into_owned());
            images.push(report::Image::png(&title.unwrap_or_default(), &bytes));
        }
    }
    #[cfg(not(feature = "plots"))]
    let _ = (plots, &envelope, &mut images);
    let report_path = dir.join("report.html");
    let failed = |e: crate::output::OutputError| CampaignFailure::Io {
        path: e.path,
        source: e.source,
    };
    if report {
        report::campaign(c, &aggregate, images, playable)
            .write(&report_path)
            .map_err(failed)?;
    } else {
        // A report left from an earlier finish would not be of this one.
        crate::output::remove_if_present(&report_path).map_err(failed)?;
    }
    Ok(aggregate)
}

fn write_runs_csv(f: &mut File, c: &Campaign, records: &[RunRecord]) -> io::Result<()> {
    let mut w = io::BufWriter::new(f);
    let mut header = vec!["index".to_string()];
    header.extend(c.vary.iter().map(|v| v.name.clone()));
    header.extend(["status".to_string(), "success".to_string()]);
    header.extend(metric_names(records));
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
        fields.extend(metric_names(records).iter().map(|m| {
            r.metric(m)
                .map_or(String::new(), |x| buf.format(x).to_string())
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
