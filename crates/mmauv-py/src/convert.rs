//! Python values to TOML (scenario dicts and `set` overrides), JSON values to Python
//! (summaries, aggregates), and what a `scenario` argument names.

use std::path::{Path, PathBuf};

use mmauv::scenario::{self, Loaded, Origin, Override, Problem as LibProblem, ScenarioError};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use toml::{Table, Value};

use crate::errors::{self, Problem};

/// How deep a dict may nest: far deeper than any scenario, and shallow enough that the
/// recursive conversion cannot exhaust the stack.
const MAX_DEPTH: usize = 32;

/// A value that is not a scenario value: where inside the value (`""`, `".b"`, `"[0].c"`) and
/// why.
pub struct Bad {
    /// The key path below the value given, with its leading `.` or `[`.
    pub inner: String,
    /// The message, as a scenario message: `= VALUE: ...`.
    pub message: String,
}

impl Bad {
    fn here(message: String) -> Self {
        Bad {
            inner: String::new(),
            message,
        }
    }

    fn under(self, part: String) -> Self {
        Bad {
            inner: format!("{part}{}", self.inner),
            message: self.message,
        }
    }
}

/// A Python value as a TOML value.
pub fn to_toml(v: &Bound<'_, PyAny>, depth: usize) -> Result<Value, Bad> {
    if depth > MAX_DEPTH {
        return Err(Bad::here(format!("nested deeper than {MAX_DEPTH} levels")));
    }
    if v.is_instance_of::<PyBool>() {
        return Ok(Value::Boolean(v.is_truthy().unwrap_or(false)));
    }
    if v.is_instance_of::<PyInt>() {
        return v
            .extract::<i64>()
            .map(Value::Integer)
            .map_err(|_| Bad::here(format!("= {}: out of the range of a TOML integer", repr(v))));
    }
    if v.is_instance_of::<PyFloat>() {
        return v
            .extract::<f64>()
            .map(Value::Float)
            .map_err(|e| Bad::here(e.to_string()));
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(Value::String(s.to_string()));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut table = Table::new();
        for (k, item) in d.iter() {
            let Ok(key) = k.extract::<String>() else {
                return Err(Bad::here(format!("the key {} is not a string", repr(&k))));
            };
            let value = to_toml(&item, depth + 1).map_err(|b| b.under(format!(".{key}")))?;
            table.insert(key, value);
        }
        return Ok(Value::Table(table));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        let iter = v.try_iter().map_err(|e| Bad::here(e.to_string()))?;
        for (i, item) in iter.enumerate() {
            let item = item.map_err(|e| Bad::here(e.to_string()))?;
            items.push(to_toml(&item, depth + 1).map_err(|b| b.under(format!("[{i}]")))?);
        }
        return Ok(Value::Array(items));
    }
    if v.hasattr("__fspath__").unwrap_or(false)
        && let Ok(path) = v.extract::<PathBuf>()
    {
        return Ok(Value::String(path.to_string_lossy().into_owned()));
    }
    // numpy scalars and arrays: their Python equivalent.
    if v.hasattr("tolist").unwrap_or(false)
        && let Ok(plain) = v.call_method0("tolist")
        && !plain.is(v)
    {
        return to_toml(&plain, depth + 1);
    }
    Err(Bad::here(format!(
        "= {}: {} is not a scenario value; expected a number, a string, a bool, a list or a dict",
        repr(v),
        type_name(v)
    )))
}

/// Converts a scenario dict to a table, collecting a problem per value that is not a TOML
/// value, with its key path.
fn scenario_table(d: &Bound<'_, PyDict>) -> Result<Table, Vec<LibProblem>> {
    let mut table = Table::new();
    let mut problems = Vec::new();
    for (k, v) in d.iter() {
        let Ok(key) = k.extract::<String>() else {
            problems.push(LibProblem {
                path: String::new(),
                message: format!("the key {} is not a string", repr(&k)),
                location: None,
            });
            continue;
        };
        match to_toml(&v, 0) {
            Ok(value) => {
                table.insert(key, value);
            }
            Err(bad) => problems.push(LibProblem {
                path: format!("{key}{}", bad.inner),
                message: bad.message,
                location: None,
            }),
        }
    }
    if problems.is_empty() {
        Ok(table)
    } else {
        Err(problems)
    }
}

fn repr(v: &Bound<'_, PyAny>) -> String {
    v.repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "?".into())
}

fn type_name(v: &Bound<'_, PyAny>) -> String {
    v.get_type()
        .name()
        .map(|n| format!("a {n}"))
        .unwrap_or_else(|_| "this value".into())
}

/// The overrides of a `set` dict (`{"controller.k_e": 50}`), located as the CLI's
/// `--set controller.k_e=50`.
pub fn overrides(py: Python<'_>, set: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<Override>> {
    let Some(set) = set else {
        return Ok(Vec::new());
    };
    if set.is_none() {
        return Ok(Vec::new());
    }
    let Ok(d) = set.cast::<PyDict>() else {
        return Err(PyTypeError::new_err(format!(
            "set: expected a dict of key paths to values, e.g. {{\"controller.k_e\": 50}}, found {}",
            type_name(set)
        )));
    };
    let mut out = Vec::new();
    let mut problems = Vec::new();
    for (k, v) in d.iter() {
        let Ok(path) = k.extract::<String>() else {
            problems.push(Problem::whole(format!(
                "set: the key {} is not a string; expected a key path such as \"controller.k_e\"",
                repr(&k)
            )));
            continue;
        };
        match to_toml(&v, 0) {
            // The check of `--set`'s key paths, with its message.
            Ok(value) => {
                let text = format!("{path}={value}");
                match Override::new(&path, value, text) {
                    Ok(o) => out.push(o),
                    Err(message) => problems.push(Problem::whole(message)),
                }
            }
            Err(bad) => problems.push(Problem {
                path: format!("{path}{}", bad.inner),
                message: bad.message,
                location: Some(format!("--set {path}={}", repr(&v))),
            }),
        }
    }
    if problems.is_empty() {
        Ok(out)
    } else {
        let n = problems.len();
        let lines: Vec<String> = problems.iter().map(|p| format!("  {}", p.text())).collect();
        Err(errors::scenario_error(
            py,
            format!(
                "set: {n} problem{} found:\n{}",
                if n == 1 { "" } else { "s" },
                lines.join("\n")
            ),
            problems,
        ))
    }
}

/// What a `scenario` (or campaign) argument is.
pub enum Spec {
    /// A preset name or a path, as the CLI takes them.
    Named(String),
    /// A path given as a path (`pathlib.Path`): never a preset.
    Path(PathBuf),
    /// TOML text.
    Text(String),
    /// A dict, converted.
    Table(Table),
}

/// Reads a `scenario` argument: a dict is a tree; a path-like object is a path; a string is a
/// preset name if it names one (`is_preset`), a path if a file of that name exists, TOML text if
/// it holds a newline or `=`, and a path otherwise (so a mistyped name fails with the list of
/// presets).
pub fn spec(
    py: Python<'_>,
    v: &Bound<'_, PyAny>,
    what: &str,
    is_preset: impl Fn(&str) -> bool,
) -> PyResult<Spec> {
    if let Ok(d) = v.cast::<PyDict>() {
        return match scenario_table(d) {
            Ok(t) => Ok(Spec::Table(t)),
            Err(problems) => {
                let e = ScenarioError::Invalid {
                    origin: Origin::Text("<dict>".into()),
                    problems,
                };
                Err(errors::from_scenario(py, &e))
            }
        };
    }
    if let Ok(s) = v.cast::<PyString>() {
        let s = s.to_string();
        if is_preset(&s) || Path::new(&s).is_file() {
            return Ok(Spec::Named(s));
        }
        if s.contains('\n') || s.contains('=') {
            return Ok(Spec::Text(s));
        }
        return Ok(Spec::Named(s));
    }
    if v.hasattr("__fspath__").unwrap_or(false) {
        return Ok(Spec::Path(v.extract()?));
    }
    Err(PyTypeError::new_err(format!(
        "{what}: expected a preset name, a path, a TOML string or a dict, found {}",
        type_name(v)
    )))
}

/// Loads a scenario argument with `set` applied; a `ScenarioError` when it is not valid.
pub fn load(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    set: Option<&Bound<'_, PyAny>>,
) -> PyResult<Loaded> {
    let overrides = overrides(py, set)?;
    let spec = spec(py, scenario, "scenario", |s| {
        mmauv::presets::scenario(s).is_some()
    })?;
    let loaded = match spec {
        Spec::Named(name) => scenario::load(&name, &overrides),
        Spec::Path(path) => load_path(&path, &overrides),
        Spec::Text(text) => scenario::parse(
            &text,
            Origin::Text("<string>".into()),
            Path::new("."),
            &overrides,
        ),
        Spec::Table(table) => scenario::parse_table(
            table,
            Origin::Text("<dict>".into()),
            Path::new("."),
            &overrides,
        ),
    };
    loaded.map_err(|e| errors::from_scenario(py, &e))
}

/// A scenario file (never a preset), its CSV tables relative to its folder.
fn load_path(path: &Path, overrides: &[Override]) -> Result<Loaded, ScenarioError> {
    let text = mmauv::input::read_input_file(path).map_err(|source| ScenarioError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    scenario::parse(&text, Origin::File(path.to_path_buf()), &base, overrides)
}

/// A JSON value as a Python object (numbers stay exact: integers as `int`, others as `float`).
pub fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value as J;
    Ok(match v {
        J::Null => py.None().into_bound(py),
        J::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        J::Number(n) => match (n.as_u64(), n.as_i64()) {
            (Some(u), _) => u.into_pyobject(py)?.into_any(),
            (None, Some(i)) => i.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        J::String(s) => PyString::new(py, s).into_any(),
        J::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(json_to_py(py, item)?)?;
            }
            list.into_any()
        }
        J::Object(map) => {
            let d = PyDict::new(py);
            for (k, item) in map {
                d.set_item(k, json_to_py(py, item)?)?;
            }
            d.into_any()
        }
    })
}

/// A serialisable value as a Python object, through JSON.
pub fn to_py<'py>(py: Python<'py>, v: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let json = serde_json::to_value(v)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    json_to_py(py, &json)
}
