//! mmauv's TOML input, below everything that reads it (scenarios, their kinds, campaigns, tune
//! and compare files):
//! - [`reader`]: the checked walk over a TOML tree that reports every problem of a file at once
//!   ([`Section`](reader::Section), [`Diagnostics`](reader::Diagnostics),
//!   [`Problem`](reader::Problem));
//! - [`tables`]: time tables given inline or as CSV files;
//! - `write`: the values a resolved file is written with;
//! - [`Override`]: a `--set KEY=VALUE`; [`ReadContext`]: what a kind's reader gets besides its
//!   table; [`read_input_file`]: reading an input file, bounded.

pub mod reader;
pub mod tables;
pub(crate) mod write;

use std::path::Path;

use mmauv_core::ModelParams;
use toml::{Table, Value};

/// A `--set KEY=VALUE` override.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// Key path, e.g. `controller.k_e` or `disturbance.surge[0].phase`.
    pub path: String,
    /// The value.
    pub value: Value,
    /// The text as given, for messages.
    pub text: String,
}

impl std::str::FromStr for Override {
    type Err = String;

    /// `KEY=VALUE`, VALUE a TOML value (`30`, `false`, `[-0.02, 0.0]`, `"line"`); a VALUE that is
    /// not valid TOML is taken as a string, so `trajectory.kind=line` works unquoted.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let Some((key, value)) = s.split_once('=') else {
            return Err(format!("`{s}`: expected KEY=VALUE, e.g. controller.k_e=50"));
        };
        let value = value.trim();
        let parsed = toml::from_str::<Table>(&format!("v = {value}"))
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| Value::String(value.to_string()));
        Override::new(key.trim(), parsed, s.to_string())
    }
}

impl Override {
    /// The override of the key path `path` with `value`, `text` the way it was given (`KEY=VALUE`,
    /// for messages), the key path checked: the one check of every override, from `--set` and
    /// from the Python module's `set` dicts alike, so that both refuse the same keys with the
    /// same message. The error is the message, e.g. "`controller..k_e=5`: key path
    /// `controller..k_e` has two dots in a row: ...".
    pub fn new(path: &str, value: Value, text: String) -> Result<Self, String> {
        if path.is_empty() {
            return Err(format!("`{text}`: the key before `=` is empty"));
        }
        reader::check_path(path).map_err(|why| format!("`{text}`: {why}"))?;
        Ok(Override {
            path: path.to_string(),
            value,
            text,
        })
    }
}

/// What a kind's reader may need besides its own table.
#[derive(Clone, Copy, Debug)]
pub struct ReadContext<'a> {
    /// The true vehicle's parameters, as read so far (for defaults that depend on them, such
    /// as `a_min = 0.1 m g`).
    pub model: &'a ModelParams,
    /// The folder relative paths (CSV tables) are taken from.
    pub base: &'a Path,
}

/// The largest scenario, campaign or table file read, bytes.
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// Reads an input file (scenario, campaign) as text, refusing what is not a regular file (a
/// device such as `/dev/zero` or a pipe would be read without end) and files over
/// [`MAX_INPUT_BYTES`].
pub fn read_input_file(path: &Path) -> std::io::Result<String> {
    check_input_file(path)?;
    std::fs::read_to_string(path)
}

/// Fails unless `path` is a regular file of at most [`MAX_INPUT_BYTES`].
pub fn check_input_file(path: &Path) -> std::io::Result<()> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a regular file",
        ));
    }
    if meta.len() > MAX_INPUT_BYTES {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!(
                "{} bytes is larger than {MAX_INPUT_BYTES} bytes",
                meta.len()
            ),
        ));
    }
    Ok(())
}
