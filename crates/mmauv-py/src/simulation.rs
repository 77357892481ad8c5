//! `mmauv.Simulation`: the closed loop advanced one control period per `step` from Python.

use std::sync::{Arc, Mutex, MutexGuard};

use mmauv::columns::TimeSeries;
use mmauv::core::{Command, SlotContact};
use mmauv::metrics::Metrics;
use mmauv::scenario::{Problem as LibProblem, Scenario};
use mmauv::sim;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert;
use crate::errors::{self, Problem};
use crate::result::{Driver, Entry, Finished, RunResult, divergence_dict, state_dict};

struct Inner {
    scenario: Arc<Scenario>,
    sim: sim::Simulation,
    /// What the steps recorded; taken by the result.
    recorded: Option<(TimeSeries, Metrics)>,
    entries: Vec<Entry>,
    /// The built-in controller's command at the current sample, once asked.
    asked: Option<Command>,
    done: bool,
    result: Option<Py<RunResult>>,
    warnings: Vec<LibProblem>,
}

/// The closed loop of a scenario, advanced one control period at a time.
///
/// ``Simulation(scenario, set=None)`` takes a scenario as ``mmauv.run`` does. At each control
/// sample (``t = k * control_period``) read ``state``, ``reference`` and ``t``, then call
/// ``step(thrust, w1c)`` with your command, or ``step()`` for the scenario's own controller:
/// the sample is recorded and the plant (its thrust limits, servo limit, end stops,
/// disturbance and current) advances one control period with the command held. The last call,
/// at ``t = duration``, records the final sample and advances nothing, as the last row of
/// ``mmauv.run`` does; then ``done`` is true and ``result()`` gives the run as a
/// ``mmauv.Result``. A divergence ends the run too (``status == "diverged"``), never raises.
#[pyclass(frozen, module = "mmauv")]
pub struct Simulation {
    inner: Mutex<Inner>,
}

impl Simulation {
    fn lock(&self) -> MutexGuard<'_, Inner> {
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }
}

fn contact_name(c: SlotContact) -> &'static str {
    match c {
        SlotContact::Free => "free",
        SlotContact::Upper => "upper",
        SlotContact::Lower => "lower",
    }
}

fn finite(name: &str, unit: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        // As Python writes them: nan, inf, -inf.
        let shown = if v.is_nan() {
            "nan".to_string()
        } else {
            v.to_string()
        };
        Err(PyValueError::new_err(format!(
            "{name} = {shown}: expected a finite number, {unit}"
        )))
    }
}

fn command_dict<'py>(py: Python<'py>, c: &Command) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("thrust", c.thrust)?;
    d.set_item("w1c", c.w1c)?;
    d.set_item("s_c", c.offset.map(|o| o.s_c))?;
    Ok(d)
}

impl Inner {
    fn not_done(&self) -> PyResult<()> {
        if self.done {
            Err(PyRuntimeError::new_err(format!(
                "the simulation is over (status {}, t = {} s): read result(), or start a new Simulation",
                self.status(),
                self.sim.t()
            )))
        } else {
            Ok(())
        }
    }

    fn status(&self) -> &'static str {
        if self.sim.divergence().is_some() {
            "diverged"
        } else if self.done {
            "ok"
        } else {
            "running"
        }
    }

    /// Records the current sample with `command` and advances, or ends the run.
    fn step(&mut self, command: Command, entry: Entry) {
        let from_controller = matches!(entry, Entry::Controller);
        self.asked = None;
        self.entries.push(entry);
        if let Some(rec) = self.recorded.as_mut() {
            self.sim.record(&command, from_controller, rec);
        }
        if self.sim.finished() || self.sim.advance(&command).is_err() {
            self.done = true;
        }
    }
}

#[pymethods]
impl Simulation {
    #[new]
    #[pyo3(signature = (scenario = None, set = None))]
    fn new(
        py: Python<'_>,
        scenario: Option<&Bound<'_, PyAny>>,
        set: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let default = pyo3::types::PyString::new(py, "paper-nominal");
        let loaded = convert::load(py, scenario.unwrap_or(default.as_any()), set)?;
        errors::warn_all(py, &loaded.warnings)?;
        let scenario = Arc::new(loaded.scenario);
        let simulation = sim::Simulation::new(&scenario).map_err(|e| {
            errors::scenario_error(py, e.to_string(), vec![Problem::whole(e.to_string())])
        })?;
        let mut recorded = (TimeSeries::default(), Metrics::new(&scenario));
        simulation.start(&mut recorded);
        Ok(Simulation {
            inner: Mutex::new(Inner {
                entries: Vec::with_capacity(simulation.periods() + 1),
                sim: simulation,
                scenario,
                recorded: Some(recorded),
                asked: None,
                done: false,
                result: None,
                warnings: loaded.warnings,
            }),
        })
    }

    /// Records the current sample and advances one control period. ``step()`` uses the
    /// scenario's controller; ``step(thrust, w1c)`` applies your command: thrust ``F`` in N
    /// (the thruster clamps it to its limits) and servo command ``w1c`` in N (eq. (21); clamped
    /// to ``moving_mass.w1_max``). Raises ``RuntimeError`` once the simulation is over and
    /// ``ValueError`` for a command that is not finite.
    #[pyo3(signature = (thrust = None, w1c = None))]
    fn step(&self, thrust: Option<f64>, w1c: Option<f64>) -> PyResult<()> {
        let mut g = self.lock();
        g.not_done()?;
        let (command, entry) = match (thrust, w1c) {
            (None, None) => {
                let command = match g.asked {
                    Some(c) => c,
                    None => g.sim.command(),
                };
                (command, Entry::Controller)
            }
            (Some(thrust), Some(w1c)) => {
                let command = Command {
                    thrust: finite("thrust", "N", thrust)?,
                    w1c: finite("w1c", "N", w1c)?,
                    offset: None,
                };
                let asked = g.asked.is_some();
                (command, Entry::Outside { command, asked })
            }
            _ => {
                return Err(PyTypeError::new_err(
                    "step: give both thrust and w1c (your command), or neither (the scenario's controller)",
                ));
            }
        };
        errors::guarded(|| g.step(command, entry))
    }

    /// The scenario's controller's command at the current sample, without advancing:
    /// ``{"thrust": F (N, before the thruster's limits), "w1c": N, "s_c": m or None}``. The
    /// controller is asked once per sample: asking again, or ``step()`` after it, uses the
    /// same command (a stateful controller, e.g. ``alpha_dot = "finite-difference"``, sees
    /// each sample once).
    fn controller_command<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let mut g = self.lock();
        g.not_done()?;
        let command = match g.asked {
            Some(c) => c,
            None => {
                let c = errors::guarded(|| g.sim.command())?;
                g.asked = Some(c);
                c
            }
        };
        command_dict(py, &command)
    }

    /// The run so far as a ``mmauv.Result`` (like ``mmauv.run``'s), once ``done``. Commands
    /// given to ``step(thrust, w1c)`` have NaN in the controller's signal columns and in
    /// ``s_c``. ``write(dir)`` on it replays the same commands.
    fn result(&self, py: Python<'_>) -> PyResult<Py<RunResult>> {
        let mut g = self.lock();
        if let Some(r) = &g.result {
            return Ok(r.clone_ref(py));
        }
        if !g.done {
            return Err(PyRuntimeError::new_err(format!(
                "the simulation is at t = {} s of {} s: step it to the end first (while not sim.done: sim.step(...))",
                g.sim.t(),
                g.scenario.simulation.duration
            )));
        }
        let Some((series, metrics)) = g.recorded.take() else {
            return Err(PyRuntimeError::new_err("the result was already taken"));
        };
        let outcome = g.sim.outcome();
        let finished = Finished::new(&g.scenario, series, &metrics, outcome);
        let driver = Driver::Steps(Arc::new(std::mem::take(&mut g.entries)));
        let result = RunResult::new(py, Arc::clone(&g.scenario), finished, &g.warnings, driver)?;
        let result = Py::new(py, result)?;
        g.result = Some(result.clone_ref(py));
        Ok(result)
    }

    /// Time of the current sample, s.
    #[getter]
    fn t(&self) -> f64 {
        self.lock().sim.t()
    }

    /// Index of the current control sample (0 at the start, ``periods`` at the end).
    #[getter]
    fn index(&self) -> usize {
        self.lock().sim.index()
    }

    /// Control periods in the run (the run has ``periods + 1`` samples).
    #[getter]
    fn periods(&self) -> usize {
        self.lock().sim.periods()
    }

    /// The plant's state at the current sample: ``x, y`` (m), ``theta`` (rad), ``u, v``
    /// (m/s), ``r`` (rad/s), ``s`` (m), ``s_dot`` (m/s), ``w1`` (N). After a divergence, the
    /// first bad state.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let st = *self.lock().sim.state();
        state_dict(py, &st)
    }

    /// The reference at the current sample: ``x_d, y_d`` (m), ``x_d_dot, y_d_dot`` (m/s),
    /// ``x_d_ddot, y_d_ddot`` (m/s^2).
    #[getter]
    fn reference<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = *self.lock().sim.reference();
        let d = PyDict::new(py);
        d.set_item("x_d", r.q[0])?;
        d.set_item("y_d", r.q[1])?;
        d.set_item("x_d_dot", r.q_dot[0])?;
        d.set_item("y_d_dot", r.q_dot[1])?;
        d.set_item("x_d_ddot", r.q_ddot[0])?;
        d.set_item("y_d_ddot", r.q_ddot[1])?;
        Ok(d)
    }

    /// Where the mass is: ``"free"``, or resting at the ``"upper"`` (``s = l/2``) or
    /// ``"lower"`` end of its slot.
    #[getter]
    fn contact(&self) -> &'static str {
        contact_name(self.lock().sim.contact())
    }

    /// ``"running"``, ``"ok"`` (the last sample is recorded) or ``"diverged"``.
    #[getter]
    fn status(&self) -> &'static str {
        self.lock().status()
    }

    /// True once the run is over: its last sample recorded, or diverged.
    #[getter]
    fn done(&self) -> bool {
        self.lock().done
    }

    /// Where and how the run diverged (``t``, ``reason``, ``state``, ``message``), or ``None``.
    #[getter]
    fn divergence<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let d = self.lock().sim.divergence().cloned();
        d.map(|d| divergence_dict(py, &d)).transpose()
    }

    /// The resolved scenario as TOML.
    #[getter]
    fn scenario(&self) -> String {
        self.lock().scenario.to_toml()
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.lock().scenario.name.clone()
    }

    /// Control period, s.
    #[getter]
    fn control_period(&self) -> f64 {
        self.lock().scenario.simulation.control_period
    }

    /// Simulated time of the whole run, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.lock().scenario.simulation.duration
    }

    /// The thruster's limits ``(f_min, f_max)``, N.
    #[getter]
    fn thrust_limits(&self) -> (f64, f64) {
        let t = self.lock().scenario.thruster;
        (t.f_min, t.f_max)
    }

    /// The servo's limit on ``|w1c|``, N (``inf``: none).
    #[getter]
    fn w1_max(&self) -> f64 {
        self.lock().scenario.w1_max
    }

    /// The names of the controller's signals (columns of the result after ``w1c``).
    #[getter]
    fn signals(&self) -> Vec<&'static str> {
        self.lock().sim.signals().iter().map(|s| s.name).collect()
    }

    fn __repr__(&self) -> String {
        let g = self.lock();
        format!(
            "<mmauv.Simulation {}: {}, t = {} s of {} s>",
            g.scenario.name,
            g.status(),
            g.sim.t(),
            g.scenario.simulation.duration
        )
    }
}
