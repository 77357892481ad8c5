//! What a run leaves on disk: `timeseries.csv`, `summary.json`, `scenario.toml` and the plots,
//! each written atomically (to a temporary name in the same folder, then renamed into place).
//!
//! `timeseries.csv` is streamed row by row as the run goes ([`CsvWriter`]), so memory does not
//! grow with the run's length. `summary.json` is removed first and written last, so its presence
//! means the files beside it are complete and belong to the same run.

use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::columns::{Column, Source, columns};
use crate::sim::{Recorder, RunInfo, Sample};

/// Streams a run's samples as CSV: a header of the [`columns`] names, then one row per sample,
/// shortest round-trip decimal floats, empty fields where a column does not apply.
///
/// A write error stops the writing; [`CsvWriter::finish`] reports it.
#[derive(Debug)]
pub struct CsvWriter<W: Write> {
    out: BufWriter<W>,
    columns: Vec<Column>,
    line: Vec<u8>,
    error: Option<io::Error>,
}

impl<W: Write> CsvWriter<W> {
    /// A writer into `out`; the header is written when the run starts.
    pub fn new(out: W) -> Self {
        CsvWriter {
            out: BufWriter::with_capacity(1 << 16, out),
            columns: Vec::new(),
            line: Vec::with_capacity(512),
            error: None,
        }
    }

    /// Flushes and returns the destination, or the first write error.
    pub fn finish(mut self) -> io::Result<W> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.out
            .into_inner()
            .map_err(io::IntoInnerError::into_error)
    }

    fn write_line(&mut self) {
        if self.error.is_none()
            && let Err(e) = self.out.write_all(&self.line)
        {
            self.error = Some(e);
        }
    }
}

/// Appends a CSV field: the shortest decimal that reads back as `v`, `NaN`, `inf`, `-inf`, or
/// nothing for `None`.
fn put(line: &mut Vec<u8>, buf: &mut ryu::Buffer, v: Option<f64>) {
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
}

impl<W: Write> Recorder for CsvWriter<W> {
    fn start(&mut self, run: &RunInfo) {
        self.columns = columns(run.signals);
        self.line.clear();
        let names: Vec<&str> = self.columns.iter().map(|c| c.name).collect();
        self.line.extend_from_slice(names.join(",").as_bytes());
        self.line.push(b'\n');
        self.write_line();
    }

    fn wants_signals(&self) -> bool {
        true
    }

    fn record(&mut self, sample: &Sample) {
        let mut buf = ryu::Buffer::new();
        self.line.clear();
        // What several columns read, once per row.
        let state = sample.state.to_array();
        let inertial = sample.inertial_error();
        for c in &self.columns {
            let value = match c.source {
                Source::State(i) => Some(state[i]),
                Source::Inertial(i) => Some(inertial[i]),
                // A count: written as a whole number.
                Source::Contacts => {
                    self.line.push(b',');
                    let mut digits = itoa::Buffer::new();
                    self.line
                        .extend_from_slice(digits.format(sample.contacts).as_bytes());
                    continue;
                }
                _ => c.value(sample),
            };
            put(&mut self.line, &mut buf, value);
        }
        self.line.push(b'\n');
        self.write_line();
    }
}

/// A file being written under a temporary name in its folder (`.NAME.tmp-PID`), renamed into
/// place by [`AtomicFile::commit`]. Dropped without a commit, the temporary file is removed.
#[derive(Debug)]
pub struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    file: Option<fs::File>,
}

/// The temporary name `path` is written under before it is renamed into place.
pub fn temporary_name(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

impl AtomicFile {
    /// Starts writing `path`.
    pub fn create(path: &Path) -> io::Result<Self> {
        let tmp = temporary_name(path);
        let file = fs::File::create(&tmp)?;
        Ok(AtomicFile {
            path: path.to_path_buf(),
            tmp,
            file: Some(file),
        })
    }

    /// The file being written.
    pub fn file(&mut self) -> &mut fs::File {
        self.file
            .as_mut()
            .expect("an uncommitted atomic file is open")
    }

    /// Flushes the file to disk and renames it into place. On error the temporary file is
    /// removed.
    pub fn commit(mut self) -> io::Result<()> {
        let file = self.file.take();
        let result = file
            .map_or(Ok(()), |f| f.sync_all())
            .and_then(|_| fs::rename(&self.tmp, &self.path));
        if result.is_err() {
            let _ = fs::remove_file(&self.tmp);
        }
        result
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.file().write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.file().flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.file.is_some() {
            self.file = None;
            let _ = fs::remove_file(&self.tmp);
        }
    }
}

/// Writes `path` atomically: a temporary file in the same folder, flushed to disk, then renamed
/// over `path`. On error the temporary file is removed.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut fs::File) -> io::Result<()>,
) -> io::Result<()> {
    let mut f = AtomicFile::create(path)?;
    write(f.file())?;
    f.commit()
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

/// The [`OutputError`] of `path`.
pub fn at(path: &Path) -> impl FnOnce(io::Error) -> OutputError + '_ {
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

/// Removes `path` if it exists.
pub fn remove_if_present(path: &Path) -> Result<(), OutputError> {
    match fs::remove_file(path) {
        Err(e) if e.kind() != io::ErrorKind::NotFound => Err(at(path)(e)),
        _ => Ok(()),
    }
}
