//! What a run leaves on disk: `timeseries.csv`, `summary.json`, `scenario.toml` and the plots,
//! each written atomically (to a temporary name in the same folder, then renamed into place).
//!
//! `summary.json` is removed first and written last, so its presence means the files beside it
//! are complete and belong to the same run.

use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::metrics::Summary;
use crate::scenario::Scenario;
use crate::sim::{Recorder, Sample};

/// Every sample of a run, kept in memory.
#[derive(Clone, Debug, Default)]
pub struct TimeSeries {
    /// The samples in time order.
    pub samples: Vec<Sample>,
}

impl TimeSeries {
    /// An empty series with room for `n` samples.
    pub fn with_capacity(n: usize) -> Self {
        TimeSeries {
            samples: Vec::with_capacity(n),
        }
    }
}

impl Recorder for TimeSeries {
    #[inline]
    fn record(&mut self, sample: &Sample) {
        self.samples.push(*sample);
    }
}

/// The columns of `timeseries.csv`; the first twenty are the contract of the issue tracker and
/// the README, the rest are the controller's other internal signals.
pub const COLUMNS: [&str; 30] = [
    "t",
    "x",
    "y",
    "theta",
    "u",
    "v",
    "r",
    "s",
    "s_dot",
    "w1",
    "x_d",
    "y_d",
    "ex",
    "ey",
    "e1",
    "e2",
    "F",
    "s_c",
    "w1c",
    "V3",
    "F_cmd",
    "s_raw",
    "z2_1",
    "z2_2",
    "z3",
    "alpha",
    "alpha_dot",
    "A",
    "w1d",
    "at_stop",
];

/// Writes `series` as CSV: one row per sample, shortest round-trip decimal floats, empty fields
/// where a controller has no such signal.
pub fn write_csv<W: Write>(out: W, series: &TimeSeries) -> io::Result<()> {
    let mut w = BufWriter::with_capacity(1 << 16, out);
    w.write_all(COLUMNS.join(",").as_bytes())?;
    w.write_all(b"\n")?;
    let mut buf = ryu::Buffer::new();
    let mut line = Vec::with_capacity(512);
    for s in &series.samples {
        line.clear();
        let [ex, ey] = s.inertial_error();
        let tr = s.command.tracking;
        let mut put = |line: &mut Vec<u8>, v: Option<f64>| {
            if !line.is_empty() {
                line.push(b',');
            }
            if let Some(v) = v {
                if v.is_finite() {
                    line.extend_from_slice(buf.format_finite(v).as_bytes());
                } else {
                    line.extend_from_slice(if v.is_nan() {
                        b"NaN"
                    } else if v > 0.0 {
                        b"inf"
                    } else {
                        b"-inf"
                    });
                }
            }
        };
        put(&mut line, Some(s.t));
        for v in s.state.to_array() {
            put(&mut line, Some(v));
        }
        for v in [s.reference.q[0], s.reference.q[1], ex, ey] {
            put(&mut line, Some(v));
        }
        put(&mut line, tr.map(|t| t.e_q[0]));
        put(&mut line, tr.map(|t| t.e_q[1]));
        put(&mut line, Some(s.applied.thrust));
        put(&mut line, tr.map(|t| t.s_c));
        put(&mut line, Some(s.applied.w1c));
        put(&mut line, tr.map(|t| t.v3));
        put(&mut line, Some(s.command.thrust));
        for v in [
            tr.map(|t| t.s_raw),
            tr.map(|t| t.z2[0]),
            tr.map(|t| t.z2[1]),
            tr.map(|t| t.z3),
            tr.map(|t| t.alpha),
            tr.map(|t| t.alpha_dot),
            tr.map(|t| t.a),
            tr.map(|t| t.w1d),
        ] {
            put(&mut line, v);
        }
        let at_stop = match s.contact {
            mmauv_core::SlotContact::Free => 0.0,
            mmauv_core::SlotContact::Upper => 1.0,
            mmauv_core::SlotContact::Lower => -1.0,
        };
        put(&mut line, Some(at_stop));
        line.push(b'\n');
        w.write_all(&line)?;
    }
    w.flush()
}

/// Writes `bytes` to `path` atomically: a temporary file in the same folder, flushed to disk,
/// then renamed over `path`. On error the temporary file is removed.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut fs::File) -> io::Result<()>,
) -> io::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        write(&mut f)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Why the outputs could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct OutputError {
    /// The file or folder.
    pub path: PathBuf,
    /// The I/O error.
    pub source: io::Error,
}

fn at(path: &Path) -> impl FnOnce(io::Error) -> OutputError + '_ {
    move |source| OutputError {
        path: path.to_path_buf(),
        source,
    }
}

/// Creates `dir` and checks that it can be written to, before any work is done.
pub fn prepare_dir(dir: &Path) -> Result<(), OutputError> {
    fs::create_dir_all(dir).map_err(at(dir))?;
    let probe = dir.join(format!(".mmauv-write-test-{}", std::process::id()));
    fs::write(&probe, b"").map_err(at(dir))?;
    fs::remove_file(&probe).map_err(at(dir))
}

/// Writes a run's files into `dir` (which [`prepare_dir`] made) and returns their paths.
pub fn write_run(
    dir: &Path,
    scenario: &Scenario,
    series: &TimeSeries,
    summary: &Summary,
    plots: bool,
) -> Result<Vec<PathBuf>, OutputError> {
    let summary_path = dir.join("summary.json");
    match fs::remove_file(&summary_path) {
        Err(e) if e.kind() != io::ErrorKind::NotFound => return Err(at(&summary_path)(e)),
        _ => {}
    }
    let mut written = Vec::new();
    let csv = dir.join("timeseries.csv");
    write_atomic(&csv, |f| write_csv(f, series)).map_err(at(&csv))?;
    written.push(csv);
    let toml = dir.join("scenario.toml");
    write_atomic(&toml, |f| f.write_all(scenario.to_toml().as_bytes())).map_err(at(&toml))?;
    written.push(toml);
    if plots {
        written.extend(crate::plot::run_plots(dir, scenario, series)?);
    }
    let json = serde_json::to_string_pretty(summary).map_err(|e| at(&summary_path)(e.into()))?;
    write_atomic(&summary_path, |f| {
        f.write_all(json.as_bytes())?;
        f.write_all(b"\n")
    })
    .map_err(at(&summary_path))?;
    written.push(summary_path);
    Ok(written)
}
