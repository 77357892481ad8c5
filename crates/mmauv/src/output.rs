//! What a run leaves on disk: `timeseries.csv`, `summary.json`, `scenario.toml` and the plots,
//! each written atomically (to a temporary name in the same folder, then renamed into place).
//!
//! `timeseries.csv` is streamed as the run goes ([`CsvWriter`]), a block of rows at a time, so
//! memory does not grow with the run's length. `summary.json` is removed first and written last,
//! so its presence means the files beside it are complete and belong to the same run.

use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use crate::columns::{Column, Source, columns};
use crate::sim::{Recorder, RunInfo, Sample};

/// Rows a [`CsvWriter`] keeps before it writes them.
const BLOCK_ROWS: usize = 2048;
/// Rows one task formats: a block is formatted by several, in parallel (rayon's pool).
const TASK_ROWS: usize = 256;

/// Streams a run's samples as CSV: a header of the [`columns`] names, then one row per sample,
/// shortest round-trip decimal floats, empty fields where a column does not apply.
///
/// The rows' values are kept for a block of 2048 rows (`BLOCK_ROWS`), then formatted in parallel
/// (formatting the numbers is most of what a run with its CSV costs) and written in order.
/// A write error stops the writing; [`CsvWriter::finish`] reports it.
#[derive(Debug)]
pub struct CsvWriter<W: Write> {
    out: BufWriter<W>,
    columns: Vec<Column>,
    /// The fields of the rows not written yet, row after row.
    fields: Vec<Field>,
    error: Option<io::Error>,
}

/// One field of a row.
#[derive(Clone, Copy, Debug)]
enum Field {
    /// A column that does not apply: nothing between the commas.
    Empty,
    /// A number: its shortest round-trip decimal, `NaN`, `inf` or `-inf`.
    Number(f64),
    /// A count, as a whole number.
    Count(u64),
}

impl<W: Write> CsvWriter<W> {
    /// A writer into `out`; the header is written when the run starts.
    pub fn new(out: W) -> Self {
        CsvWriter {
            out: BufWriter::with_capacity(1 << 16, out),
            columns: Vec::new(),
            fields: Vec::new(),
            error: None,
        }
    }

    /// Writes the rows kept, flushes and returns the destination, or the first write error.
    pub fn finish(mut self) -> io::Result<W> {
        self.write_rows();
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.out
            .into_inner()
            .map_err(io::IntoInnerError::into_error)
    }

    fn write(&mut self, bytes: &[u8]) {
        if self.error.is_none()
            && let Err(e) = self.out.write_all(bytes)
        {
            self.error = Some(e);
        }
    }

    /// Formats the rows kept, [`TASK_ROWS`] to a task, and writes them in order.
    fn write_rows(&mut self) {
        let n = self.columns.len();
        if self.fields.is_empty() || n == 0 {
            return;
        }
        let text: Vec<Vec<u8>> = self
            .fields
            .par_chunks(TASK_ROWS * n)
            .map(|rows| format_rows(rows, n))
            .collect();
        self.fields.clear();
        for t in &text {
            self.write(t);
        }
    }
}

/// The CSV text of `fields`, rows of `n` fields.
fn format_rows(fields: &[Field], n: usize) -> Vec<u8> {
    let mut text = Vec::with_capacity(fields.len() * 20);
    let mut number = ryu::Buffer::new();
    let mut count = itoa::Buffer::new();
    for row in fields.chunks_exact(n) {
        for (k, field) in row.iter().enumerate() {
            if k > 0 {
                text.push(b',');
            }
            match *field {
                Field::Empty => {}
                Field::Count(c) => text.extend_from_slice(count.format(c).as_bytes()),
                // (`ryu` writes the non-finite ones as `NaN`, `inf` and `-inf`.)
                Field::Number(v) => text.extend_from_slice(number.format(v).as_bytes()),
            }
        }
        text.push(b'\n');
    }
    text
}

impl<W: Write> Recorder for CsvWriter<W> {
    fn start(&mut self, run: &RunInfo) {
        self.columns = columns(run.signals);
        self.fields = Vec::with_capacity(BLOCK_ROWS.min(run.samples) * self.columns.len());
        let names: Vec<&str> = self.columns.iter().map(|c| c.name).collect();
        let header = names.join(",") + "\n";
        self.write(header.as_bytes());
    }

    fn wants_signals(&self) -> bool {
        true
    }

    fn record(&mut self, sample: &Sample) {
        // What several columns read, once per row.
        let state = sample.state.to_array();
        let inertial = sample.inertial_error();
        for c in &self.columns {
            self.fields.push(match c.source {
                Source::State(i) => Field::Number(state[i]),
                Source::Inertial(i) => Field::Number(inertial[i]),
                Source::Contacts => Field::Count(sample.contacts),
                _ => c.value(sample).map_or(Field::Empty, Field::Number),
            });
        }
        if self.fields.len() >= BLOCK_ROWS * self.columns.len() {
            self.write_rows();
        }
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
    /// Starts writing `path`. The temporary file is made new (never through a link of that
    /// name: one left there, a killed process's of the same PID, is removed first).
    pub fn create(path: &Path) -> io::Result<Self> {
        let tmp = temporary_name(path);
        let create = || fs::File::create_new(&tmp);
        let file = match create() {
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
                fs::remove_file(&tmp)?;
                create()?
            }
            made => made?,
        };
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

impl AtomicFile {
    /// [`AtomicFile::commit`], but never over an existing file: `AlreadyExists` if `path` exists
    /// (also one made meanwhile). The file is linked into place, where the file system has hard
    /// links; where it has none, renamed after a check that `path` is free.
    pub fn commit_new(mut self) -> io::Result<()> {
        let file = self.file.take();
        let result = file.map_or(Ok(()), |f| f.sync_all()).and_then(|_| {
            match fs::hard_link(&self.tmp, &self.path) {
                Ok(()) => Ok(()),
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => Err(e),
                Err(_) if fs::symlink_metadata(&self.path).is_ok() => Err(io::Error::new(
                    io::ErrorKind::AlreadyExists,
                    "the file exists",
                )),
                Err(_) => fs::rename(&self.tmp, &self.path),
            }
        });
        let _ = fs::remove_file(&self.tmp);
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
