//! How the library's errors reach Python: bad input as `mmauv.ScenarioError` (a `ValueError`)
//! carrying one `Problem` per problem with the CLI's messages, output failures as `OSError`,
//! and a Rust panic (a bug) as a `RuntimeError` rather than a crash.

use std::ffi::CString;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

use mmauv::campaign::{CampaignError, CampaignFailure};
use mmauv::scenario::{Problem as LibProblem, ScenarioError as LibScenarioError};
use pyo3::exceptions::{
    PyKeyboardInterrupt, PyOSError, PyRuntimeError, PyUserWarning, PyValueError,
};
use pyo3::prelude::*;
use pyo3::types::PyList;

pyo3::create_exception!(
    mmauv,
    ScenarioError,
    PyValueError,
    "Bad input: a scenario, campaign or override that mmauv refuses.\n\n\
     ``str(err)`` is the message the ``mmauv`` command line prints; ``err.problems`` lists\n\
     every problem found (a ``Problem`` each: key path, message, location)."
);

pyo3::create_exception!(
    mmauv,
    ScenarioWarning,
    PyUserWarning,
    "A problem in a scenario that does not stop the run (the CLI's ``warning: ...`` lines)."
);

/// One problem of a scenario or campaign, as the CLI lists it.
#[pyclass(frozen, module = "mmauv", get_all)]
#[derive(Clone, Debug)]
pub struct Problem {
    /// Key path, e.g. `controller.k_e` or `disturbance.surge[0].omega` (empty when the
    /// problem is with the whole input, e.g. a file that cannot be read).
    pub path: String,
    /// What is wrong and what is allowed.
    pub message: String,
    /// Where: `file:line:column`, `--set KEY=VALUE` for a value given in `set`, or `None`.
    pub location: Option<String>,
}

impl From<&LibProblem> for Problem {
    fn from(p: &LibProblem) -> Self {
        Problem {
            path: p.path.clone(),
            message: p.message.clone(),
            location: p.location.clone(),
        }
    }
}

impl Problem {
    /// The line the CLI prints for it: `location: path: message`.
    pub fn text(&self) -> String {
        let what = if self.path.is_empty() {
            self.message.clone()
        } else {
            format!("{}: {}", self.path, self.message)
        };
        match &self.location {
            Some(loc) => format!("{loc}: {what}"),
            None => what,
        }
    }

    /// A problem with the whole input.
    pub fn whole(message: String) -> Self {
        Problem {
            path: String::new(),
            message,
            location: None,
        }
    }
}

#[pymethods]
impl Problem {
    fn __str__(&self) -> String {
        self.text()
    }

    fn __repr__(&self) -> String {
        let location = match &self.location {
            Some(loc) => format!("{loc:?}"),
            None => "None".into(),
        };
        format!(
            "Problem(path={:?}, message={:?}, location={location})",
            self.path, self.message
        )
    }
}

/// A `ScenarioError` with `message` and `problems`.
pub fn scenario_error(py: Python<'_>, message: String, problems: Vec<Problem>) -> PyErr {
    let err = ScenarioError::new_err(message);
    let list = PyList::new(py, problems).and_then(|l| err.value(py).setattr("problems", l));
    match list {
        Ok(()) => err,
        Err(e) => e,
    }
}

/// The `ScenarioError` of a library scenario error.
pub fn from_scenario(py: Python<'_>, e: &LibScenarioError) -> PyErr {
    scenario_error(py, e.to_string(), problems_of(e))
}

fn problems_of(e: &LibScenarioError) -> Vec<Problem> {
    match e {
        LibScenarioError::Invalid { problems, .. } => problems.iter().map(Problem::from).collect(),
        other => vec![Problem::whole(other.to_string())],
    }
}

/// The `ScenarioError` of a campaign that cannot be loaded.
pub fn from_campaign(py: Python<'_>, e: &CampaignError) -> PyErr {
    let problems = match e {
        CampaignError::Invalid { problems, .. } => problems.iter().map(Problem::from).collect(),
        CampaignError::Base(inner) => problems_of(inner),
        other => vec![Problem::whole(other.to_string())],
    };
    scenario_error(py, e.to_string(), problems)
}

/// The Python exception of a campaign that stopped.
pub fn from_failure(py: Python<'_>, e: &CampaignFailure) -> PyErr {
    match e {
        CampaignFailure::Input(message) => {
            scenario_error(py, message.clone(), vec![Problem::whole(message.clone())])
        }
        CampaignFailure::Io { path, source } | CampaignFailure::Read { path, source } => {
            os_error(path, source, e.to_string())
        }
        CampaignFailure::Threads(_) => PyRuntimeError::new_err(e.to_string()),
        CampaignFailure::Dir(d) => from_dir(d),
    }
}

/// An `OSError` for an output folder mmauv refused or could not write: the errno's subclass
/// for an I/O error; for a refusal (in use, holding foreign files, the other kind of output) a
/// plain `OSError` with mmauv's message.
pub fn from_dir(e: &mmauv::outdir::DirError) -> PyErr {
    match e {
        mmauv::outdir::DirError::Io { path, source } => os_error(path, source, e.to_string()),
        _ => PyOSError::new_err(e.to_string()),
    }
}

/// An `OSError` (the subclass its errno selects, e.g. `PermissionError`) for `path`.
pub fn os_error(path: &Path, source: &std::io::Error, message: String) -> PyErr {
    match source.raw_os_error() {
        Some(code) => PyOSError::new_err((code, message, path.display().to_string())),
        None => PyOSError::new_err(message),
    }
}

/// The Python exception of a failed `run_to_dir`.
pub fn from_run(py: Python<'_>, e: &mmauv::RunError) -> PyErr {
    match e {
        mmauv::RunError::Output(o) => os_error(&o.path, &o.source, e.to_string()),
        mmauv::RunError::Setup(_) => {
            scenario_error(py, e.to_string(), vec![Problem::whole(e.to_string())])
        }
        mmauv::RunError::NoPlots => PyRuntimeError::new_err(e.to_string()),
        mmauv::RunError::Interrupted => PyKeyboardInterrupt::new_err(e.to_string()),
        mmauv::RunError::Dir(d) => from_dir(d),
    }
}

/// Runs `f`, turning a panic (a bug in mmauv) into a `RuntimeError`.
pub fn guarded<T>(f: impl FnOnce() -> T) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|payload| {
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".into());
        PyRuntimeError::new_err(format!(
            "mmauv internal error (a bug: please report it with the scenario): {what}"
        ))
    })
}

/// Issues each of `warnings` as a `mmauv.ScenarioWarning` (an error if the warnings filter
/// turns them into errors).
pub fn warn_all(py: Python<'_>, warnings: &[LibProblem]) -> PyResult<()> {
    let category = py.get_type::<ScenarioWarning>();
    for w in warnings {
        let text = CString::new(w.to_string().replace('\0', " "))
            .unwrap_or_else(|_| CString::from(c"warning"));
        PyErr::warn(py, category.as_any(), &text, 1)?;
    }
    Ok(())
}
