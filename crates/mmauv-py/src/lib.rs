//! The native module `mmauv._mmauv` of the Python package `mmauv`: the mmauv library's runs,
//! checks, campaigns and steppable simulation, with numpy results.
//!
//! - [`run`] loads a scenario ([`convert::load`]: a preset, a path, TOML text or a dict, with
//!   `set` overrides), runs it with the GIL released into a `TimeSeries` and `Metrics`, and
//!   returns a [`result::RunResult`] whose columns are the recorder's `Vec`s handed to numpy.
//! - [`simulation::Simulation`] is `mmauv::sim::Simulation` stepped from Python.
//! - [`campaign::run`] runs a campaign into a temporary folder and reads its journal back.
//! - [`errors`]: `ScenarioError` with the CLI's messages, `OSError`, panics as `RuntimeError`.

#![forbid(unsafe_code)]

mod campaign;
mod convert;
mod errors;
mod result;
mod simulation;
mod watch;

use std::sync::Arc;

use mmauv::columns::TimeSeries;
use mmauv::metrics::Metrics;
use mmauv::presets;
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::Problem;
use crate::result::{Driver, Finished, RunResult};

/// Runs a scenario to its end and returns a ``mmauv.Result``.
///
/// ``scenario``: a preset name (``mmauv.presets()``), a path to a TOML file, TOML text, or a
/// dict of the same tables. ``set``: overrides, as the CLI's ``--set``:
/// ``{"controller.k_e": 50, "moving_mass.end_stops": False}``. Raises ``mmauv.ScenarioError``
/// when the scenario is not valid; a run that diverges returns a result with
/// ``status == "diverged"``. The GIL is released while the simulation runs; Ctrl-C stops it
/// within a control period and raises ``KeyboardInterrupt``.
#[pyfunction]
#[pyo3(signature = (scenario = None, set = None))]
fn run(
    py: Python<'_>,
    scenario: Option<&Bound<'_, PyAny>>,
    set: Option<&Bound<'_, PyAny>>,
) -> PyResult<RunResult> {
    let default = pyo3::types::PyString::new(py, "paper-nominal");
    let loaded = convert::load(py, scenario.unwrap_or(default.as_any()), set)?;
    errors::warn_all(py, &loaded.warnings)?;
    let scenario = Arc::new(loaded.scenario);
    let s = Arc::clone(&scenario);
    let (done, signals) = py.detach(move || {
        let mut signals = watch::Signals::new();
        let done = errors::guarded(|| {
            let sim = mmauv::sim::Simulation::new(&s)?;
            let mut rec = (TimeSeries::default(), Metrics::new(&s));
            let outcome = sim.run_until(&mut rec, || signals.raised());
            Ok::<_, mmauv::sim::SetupError>(
                outcome.map(|outcome| Finished::new(&s, rec.0, &rec.1, outcome)),
            )
        });
        (done, signals)
    });
    if let Some(e) = signals.caught() {
        return Err(e);
    }
    let done = done?.map_err(|e| {
        errors::scenario_error(py, e.to_string(), vec![Problem::whole(e.to_string())])
    })?;
    // Stopped only on a signal, whose exception is raised above; this is for safety.
    let done = done.ok_or_else(|| PyKeyboardInterrupt::new_err("the run was interrupted"))?;
    RunResult::new(py, scenario, done, &loaded.warnings, Driver::Controller)
}

/// Validates a scenario without running it, as ``mmauv check`` does.
///
/// Returns a dict: ``name``, ``origin``, ``duration``, ``step``, ``control_period`` (s),
/// ``rows`` (samples of a run), ``warnings`` (``Problem`` each, also issued as
/// ``mmauv.ScenarioWarning``), ``scenario`` (the resolved TOML) and ``message`` (the CLI's
/// line). Raises ``mmauv.ScenarioError`` when it is not valid.
#[pyfunction]
#[pyo3(signature = (scenario, set = None))]
fn check<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    set: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let loaded = convert::load(py, scenario, set)?;
    errors::warn_all(py, &loaded.warnings)?;
    let s = &loaded.scenario;
    let rows = s.simulation.periods() + 1;
    let d = PyDict::new(py);
    d.set_item("name", &s.name)?;
    d.set_item("origin", loaded.origin.to_string())?;
    d.set_item("duration", s.simulation.duration)?;
    d.set_item("step", s.simulation.step)?;
    d.set_item("control_period", s.simulation.control_period)?;
    d.set_item("rows", rows)?;
    let warnings: Vec<Problem> = loaded.warnings.iter().map(Problem::from).collect();
    d.set_item("warnings", warnings)?;
    d.set_item("scenario", s.to_toml())?;
    d.set_item(
        "message",
        format!(
            "{}: valid scenario `{}` ({} s, step {} s, control period {} s, {} rows)",
            loaded.origin,
            s.name,
            s.simulation.duration,
            s.simulation.step,
            s.simulation.control_period,
            rows
        ),
    )?;
    Ok(d)
}

/// The presets, scenarios then campaigns, as ``{name: one-line summary}`` (``mmauv presets``).
#[pyfunction(name = "presets")]
fn list_presets(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    for p in presets::SCENARIOS.iter().chain(presets::CAMPAIGNS) {
        d.set_item(p.name, p.summary)?;
    }
    Ok(d)
}

/// The TOML text of the preset ``name``, to copy and edit (``mmauv show``). Raises
/// ``mmauv.ScenarioError`` for an unknown name.
#[pyfunction]
fn show(py: Python<'_>, name: &str) -> PyResult<&'static str> {
    match presets::scenario(name).or_else(|| presets::campaign(name)) {
        Some(p) => Ok(p.toml),
        None => {
            let all: Vec<&str> = presets::SCENARIOS
                .iter()
                .chain(presets::CAMPAIGNS)
                .map(|p| p.name)
                .collect();
            let message = format!("no preset `{name}`; presets: {}", all.join(", "));
            Err(errors::scenario_error(
                py,
                message.clone(),
                vec![Problem::whole(message)],
            ))
        }
    }
}

/// Runs a campaign and returns a ``mmauv.CampaignResult`` (``runs`` table and
/// ``aggregate``).
///
/// ``spec``: a campaign preset name, a path to a campaign TOML file, TOML text or a dict.
/// ``set`` overrides keys of the base scenario, as ``mmauv campaign --set``. ``threads``:
/// worker threads (``None``: one per core); results are identical for any number. The runs go
/// into a temporary folder that is removed afterwards (use the ``mmauv campaign`` command to
/// keep the files and plots). The GIL is released while they run; Ctrl-C stops the campaign
/// after the runs under way and raises ``KeyboardInterrupt``.
#[pyfunction(name = "campaign")]
#[pyo3(signature = (spec, set = None, threads = None))]
fn run_campaign(
    py: Python<'_>,
    spec: &Bound<'_, PyAny>,
    set: Option<&Bound<'_, PyAny>>,
    threads: Option<usize>,
) -> PyResult<campaign::CampaignResult> {
    campaign::run(py, spec, set, threads)
}

/// For BENCHMARKS.md only (not API): seconds per call of what ``run`` does in Rust alone,
/// GIL released: load the preset ``name``, simulate it with ``record`` (the time series and
/// metrics ``run`` records, the summary, its SHA-256 and resolved TOML) or with no recorder;
/// ``set``: ``KEY=VALUE`` overrides as the CLI's.
#[pyfunction]
#[pyo3(signature = (name, repeat, record = true, set = Vec::new()))]
fn _bench_library(
    py: Python<'_>,
    name: &str,
    repeat: usize,
    record: bool,
    set: Vec<String>,
) -> PyResult<Vec<f64>> {
    let name = name.to_string();
    let overrides = set
        .iter()
        .map(|s| s.parse::<mmauv::scenario::Override>())
        .collect::<Result<Vec<_>, _>>()
        .map_err(pyo3::exceptions::PyValueError::new_err)?;
    let times = py.detach(move || {
        errors::guarded(move || {
            let mut times = Vec::with_capacity(repeat);
            for _ in 0..repeat {
                let started = std::time::Instant::now();
                let Ok(loaded) = mmauv::scenario::load(&name, &overrides) else {
                    return Err(format!("cannot load {name}"));
                };
                let s = loaded.scenario;
                let sim = mmauv::sim::Simulation::new(&s).map_err(|e| e.to_string())?;
                if record {
                    let mut rec = (TimeSeries::default(), Metrics::new(&s));
                    let outcome = sim.run(&mut rec);
                    std::hint::black_box(Finished::new(&s, rec.0, &rec.1, outcome));
                } else {
                    std::hint::black_box(sim.run(&mut ()));
                }
                times.push(started.elapsed().as_secs_f64());
            }
            Ok(times)
        })
    })?;
    times.map_err(pyo3::exceptions::PyValueError::new_err)
}

/// The native part of the ``mmauv`` package.
#[pymodule]
fn _mmauv(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    // numpy's C API, fetched now. Fetched on the first array instead, it runs Python code
    // (numpy's version check), where a Ctrl-C pending since a run makes it fail, and rust-numpy
    // panics on that (a `PanicException` in place of the `KeyboardInterrupt`).
    numpy::get_array_module(py)?;
    drop(numpy::PyArray1::<f64>::from_vec(py, Vec::new()));
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("STATE_NAMES", mmauv::core::State::NAMES.to_vec())?;
    m.add("ScenarioError", py.get_type::<errors::ScenarioError>())?;
    m.add("ScenarioWarning", py.get_type::<errors::ScenarioWarning>())?;
    m.add_class::<Problem>()?;
    m.add_class::<RunResult>()?;
    m.add_class::<simulation::Simulation>()?;
    m.add_class::<campaign::CampaignResult>()?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(list_presets, m)?)?;
    m.add_function(wrap_pyfunction!(show, m)?)?;
    m.add_function(wrap_pyfunction!(run_campaign, m)?)?;
    m.add_function(wrap_pyfunction!(_bench_library, m)?)?;
    Ok(())
}
