//! `mmauv.Result`: a finished run as numpy arrays, its summary and its resolved scenario.

use std::path::PathBuf;
use std::sync::Arc;

use mmauv::columns::TimeSeries;
use mmauv::core::{Command, State};
use mmauv::metrics::Summary;
use mmauv::scenario::{Problem as LibProblem, Scenario};
use mmauv::sim::{Divergence, Outcome, Recorder, Simulation};
use numpy::PyArray1;
use pyo3::exceptions::PyImportError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert;
use crate::errors::{self, Problem};
use crate::watch;

/// One control sample of a run driven through `Simulation.step`, kept so that the run can be
/// replayed exactly (to write its files).
#[derive(Clone, Copy, Debug)]
pub enum Entry {
    /// `step()`: the scenario's controller gave the command.
    Controller,
    /// `step(thrust, w1c)`: the command came from Python; `asked` when the built-in controller
    /// was asked at this sample all the same (`controller_command()`), which a stateful
    /// controller remembers.
    Outside {
        /// The command applied.
        command: Command,
        /// Whether the built-in controller was asked at this sample.
        asked: bool,
    },
}

/// How a result's run is made again.
#[derive(Clone, Debug)]
pub enum Driver {
    /// The scenario's own controller throughout (`mmauv.run`).
    Controller,
    /// The samples of a `Simulation`, in order.
    Steps(Arc<Vec<Entry>>),
}

impl Driver {
    /// Drives `sim` into `recorder` as the original run went; `None` when `stop` says so before
    /// the end (asked once per control sample).
    pub fn drive(
        &self,
        sim: Simulation,
        recorder: &mut dyn Recorder,
        stop: impl FnMut() -> bool,
    ) -> Option<Outcome> {
        match self {
            Driver::Controller => sim.run_until(recorder, stop),
            Driver::Steps(entries) => replay(sim, recorder, entries, stop),
        }
    }
}

fn replay(
    mut sim: Simulation,
    recorder: &mut dyn Recorder,
    entries: &[Entry],
    mut stop: impl FnMut() -> bool,
) -> Option<Outcome> {
    sim.start(recorder);
    for entry in entries {
        if stop() {
            return None;
        }
        let (command, from_controller) = match *entry {
            Entry::Controller => (sim.command(), true),
            Entry::Outside { command, asked } => {
                if asked {
                    sim.command();
                }
                (command, false)
            }
        };
        sim.record(&command, from_controller, recorder);
        if sim.finished() || sim.advance(&command).is_err() {
            break;
        }
    }
    Some(sim.outcome())
}

/// The state as a dict of the paper's names.
pub fn state_dict<'py>(py: Python<'py>, st: &State) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, v) in State::NAMES.iter().zip(st.to_array()) {
        d.set_item(name, v)?;
    }
    Ok(d)
}

/// A divergence as a dict: `t`, `reason`, `state`, `message`.
pub fn divergence_dict<'py>(py: Python<'py>, d: &Divergence) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("t", d.t)?;
    out.set_item("reason", &d.reason)?;
    out.set_item("state", state_dict(py, &d.state)?)?;
    out.set_item("message", format!("the simulation {d}"))?;
    Ok(out)
}

/// A finished run: ``timeseries`` (one numpy array per column of ``timeseries.csv``),
/// ``summary`` (the figures of ``summary.json``), ``scenario`` (the resolved TOML) and how it
/// ended.
#[pyclass(frozen, module = "mmauv", name = "Result")]
pub struct RunResult {
    timeseries: Py<PyDict>,
    units: Py<PyDict>,
    summary: Py<PyDict>,
    divergence: Option<Py<PyDict>>,
    warnings: Py<PyList>,
    status: &'static str,
    rows: usize,
    t_end: f64,
    scenario: Arc<Scenario>,
    toml: String,
    driver: Driver,
}

/// What a run leaves to make its result.
pub struct Finished {
    /// The columns.
    pub series: TimeSeries,
    /// The summary, with the scenario's SHA-256 set.
    pub summary: Summary,
    /// How it ended.
    pub outcome: Outcome,
    /// The resolved scenario, its TOML.
    pub toml: String,
}

impl Finished {
    /// Finishes a run of `scenario` recorded into `series` and `metrics`.
    pub fn new(
        scenario: &Scenario,
        series: TimeSeries,
        metrics: &mmauv::metrics::Metrics,
        outcome: Outcome,
    ) -> Self {
        let mut summary = metrics.summary(&outcome);
        summary.scenario_sha256 = Some(scenario.sha256());
        Finished {
            series,
            summary,
            outcome,
            toml: scenario.to_toml(),
        }
    }
}

impl RunResult {
    /// The result of `done`, a run of `scenario` driven by `driver`.
    pub fn new(
        py: Python<'_>,
        scenario: Arc<Scenario>,
        done: Finished,
        warnings: &[LibProblem],
        driver: Driver,
    ) -> PyResult<Self> {
        let rows = done.series.len();
        let (columns, data) = done.series.into_data();
        let timeseries = PyDict::new(py);
        let units = PyDict::new(py);
        for (c, values) in columns.iter().zip(data) {
            // The Vec becomes the array's buffer: no copy.
            timeseries.set_item(c.name, PyArray1::from_vec(py, values))?;
            units.set_item(c.name, c.unit)?;
        }
        let summary = convert::to_py(py, &done.summary)?
            .cast_into::<PyDict>()
            .map_err(PyErr::from)?;
        let divergence = match &done.outcome.divergence {
            Some(d) => Some(divergence_dict(py, d)?.unbind()),
            None => None,
        };
        let warnings = PyList::new(py, warnings.iter().map(Problem::from))?;
        Ok(RunResult {
            timeseries: timeseries.unbind(),
            units: units.unbind(),
            summary: summary.unbind(),
            status: if divergence.is_some() {
                "diverged"
            } else {
                "ok"
            },
            divergence,
            warnings: warnings.unbind(),
            rows,
            t_end: done.outcome.t_end,
            scenario,
            toml: done.toml,
            driver,
        })
    }
}

#[pymethods]
impl RunResult {
    /// One numpy array (float64) per column of ``timeseries.csv``, in its order, keyed by the
    /// column names (``t``, ``x``, ``y``, ``theta``, ..., ``F``, ``s_c``, ``w1c``, the
    /// controller's signals, ``at_stop``, ``contacts``). NaN where a column does not apply.
    #[getter]
    fn timeseries(&self, py: Python<'_>) -> Py<PyDict> {
        self.timeseries.clone_ref(py)
    }

    /// The SI unit of each column, keyed like ``timeseries``.
    #[getter]
    fn units(&self, py: Python<'_>) -> Py<PyDict> {
        self.units.clone_ref(py)
    }

    /// The figures of ``summary.json`` (``None`` where a metric does not apply).
    #[getter]
    fn summary(&self, py: Python<'_>) -> Py<PyDict> {
        self.summary.clone_ref(py)
    }

    /// ``"ok"`` (the run reached its end) or ``"diverged"``.
    #[getter]
    fn status(&self) -> &'static str {
        self.status
    }

    /// Where and how the run diverged (``t``, ``reason``, ``state``, ``message``), or ``None``.
    #[getter]
    fn divergence(&self, py: Python<'_>) -> Option<Py<PyDict>> {
        self.divergence.as_ref().map(|d| d.clone_ref(py))
    }

    /// The resolved scenario as TOML: every default filled in (``scenario.toml``).
    #[getter]
    fn scenario(&self) -> &str {
        &self.toml
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.scenario.name
    }

    /// The scenario's warnings (``Problem`` each); they were also issued as
    /// ``mmauv.ScenarioWarning``.
    #[getter]
    fn warnings(&self, py: Python<'_>) -> Py<PyList> {
        self.warnings.clone_ref(py)
    }

    /// The time series as a ``pandas.DataFrame`` (one column per CSV column; the units in
    /// ``df.attrs["units"]``). Needs pandas.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pd = py.import("pandas").map_err(|e| {
            PyImportError::new_err(format!(
                "Result.to_pandas() needs pandas (pip install pandas): {e}"
            ))
        })?;
        let df = pd.call_method1("DataFrame", (self.timeseries.bind(py),))?;
        df.getattr("attrs")?
            .set_item("units", self.units.bind(py).copy()?)?;
        Ok(df)
    }

    /// Writes the files ``mmauv run`` writes into ``dir`` (created if needed):
    /// ``timeseries.csv``, ``scenario.toml``, the plots when ``plots``, ``report.html`` when
    /// ``report``, and ``summary.json``
    /// last; returns their paths. The run is made again (it is deterministic: the files hold
    /// exactly this result). The folder rules are ``mmauv run``'s: an earlier run of mmauv's
    /// there is replaced whole, a folder holding files mmauv did not write is refused unless
    /// ``force`` (and those files are never touched), and a folder another mmauv is writing is
    /// refused. Raises ``OSError`` when ``dir`` cannot be written or is refused. The GIL is
    /// released meanwhile; Ctrl-C stops the run within a control period and raises
    /// ``KeyboardInterrupt``, having written none of its files (the earlier run's there are
    /// removed before the run begins).
    #[pyo3(signature = (dir, plots = true, report = true, force = false))]
    fn write(
        &self,
        py: Python<'_>,
        dir: PathBuf,
        plots: bool,
        report: bool,
        force: bool,
    ) -> PyResult<Vec<PathBuf>> {
        let scenario = Arc::clone(&self.scenario);
        let driver = self.driver.clone();
        let options = mmauv::RunOptions {
            outputs: mmauv::Outputs { plots, report },
            force,
        };
        let (written, signals) = py.detach(|| {
            let mut signals = watch::Signals::new();
            let written = errors::guarded(|| {
                mmauv::run_to_dir_until(&scenario, &dir, options, |sim, rec| {
                    driver.drive(sim, rec, || signals.raised())
                })
            });
            (written, signals)
        });
        if let Some(e) = signals.caught() {
            return Err(e);
        }
        let written = written?;
        match written {
            Ok(r) => Ok(r.files),
            Err(e) => Err(errors::from_run(py, &e)),
        }
    }

    fn __len__(&self) -> usize {
        self.rows
    }

    fn __repr__(&self) -> String {
        format!(
            "<mmauv.Result {}: {}, {} samples to t = {} s>",
            self.scenario.name, self.status, self.rows, self.t_end
        )
    }
}
