//! `mmauv.campaign`: a campaign run into a temporary folder, returned as a runs table and the
//! aggregate.

use std::path::Path;

use mmauv::campaign::{self, Ended, RunRecord, RunStatus, finish::metric_names};
use mmauv::scenario::Origin;
use numpy::PyArray1;
use pyo3::exceptions::{PyImportError, PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert::{self, Spec};
use crate::errors;
use crate::watch;

/// A finished campaign: ``runs``, one row per run as ``runs.csv`` has them, and
/// ``aggregate``, the figures of ``aggregate.json``.
#[pyclass(frozen, module = "mmauv")]
pub struct CampaignResult {
    runs: Py<PyDict>,
    aggregate: Py<PyDict>,
    name: String,
    count: usize,
}

#[pymethods]
impl CampaignResult {
    /// The runs table, columns in the order of ``runs.csv``: ``index`` (uint64), one column
    /// per varied key (float64, or objects for non-numeric values), ``status`` (``"ok"``,
    /// ``"diverged"``, ``"invalid"``), ``success`` (bool), every metric (float64, NaN where
    /// it does not apply), ``reason`` (str or None).
    #[getter]
    fn runs(&self, py: Python<'_>) -> Py<PyDict> {
        self.runs.clone_ref(py)
    }

    /// Counts of ok, diverged and invalid runs, the success rate with its 95% Wilson
    /// interval, and count, mean, min, p5, p50, p95, max of every metric over the runs that
    /// reached their end (``aggregate.json``; ``worst`` lists the worst runs by index).
    #[getter]
    fn aggregate(&self, py: Python<'_>) -> Py<PyDict> {
        self.aggregate.clone_ref(py)
    }

    /// The campaign's name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// The runs table as a ``pandas.DataFrame``. Needs pandas.
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pd = py.import("pandas").map_err(|e| {
            PyImportError::new_err(format!(
                "CampaignResult.to_pandas() needs pandas (pip install pandas): {e}"
            ))
        })?;
        pd.call_method1("DataFrame", (self.runs.bind(py),))
    }

    fn __len__(&self) -> usize {
        self.count
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let a = self.aggregate.bind(py);
        let get = |k: &str| {
            a.get_item(k)
                .ok()
                .flatten()
                .map(|v| v.to_string())
                .unwrap_or_default()
        };
        format!(
            "<mmauv.CampaignResult {}: {} runs, {} ok, {} diverged, {} invalid>",
            self.name,
            self.count,
            get("ok"),
            get("diverged"),
            get("invalid")
        )
    }
}

fn load(
    py: Python<'_>,
    spec: &Bound<'_, PyAny>,
    set: Option<&Bound<'_, PyAny>>,
) -> PyResult<campaign::Loaded> {
    let extra = convert::overrides(py, set)?;
    let is_preset = |s: &str| mmauv::presets::campaign(s).is_some();
    let parse = |text: String, origin: &str| {
        // Another kind of input (a scenario's text, say) is named as such, as from a file.
        if let Ok(root) = text.parse::<toml::Table>() {
            campaign::folder::check_kind(&root, Some(&text), &Origin::Text(origin.into()))?;
        }
        campaign::spec::parse(&text, origin, Path::new("."), &extra).map(|c| campaign::Loaded {
            base_toml: c.base.to_toml(),
            campaign: c,
            text,
        })
    };
    let loaded = match convert::spec(py, spec, "campaign", is_preset)? {
        Spec::Named(name) => campaign::load(&name, &extra),
        Spec::Path(path) => campaign::load(&path.to_string_lossy(), &extra),
        Spec::Text(text) => parse(text, "<string>"),
        Spec::Table(table) => {
            let text = toml::to_string(&table).map_err(|e| {
                errors::scenario_error(
                    py,
                    format!("<dict>: {e}"),
                    vec![errors::Problem::whole(e.to_string())],
                )
            })?;
            parse(text, "<dict>")
        }
    };
    loaded.map_err(|e| errors::from_campaign(py, &e))
}

/// Runs `loaded` into `dir` on a thread of its own, the GIL released, while this thread
/// watches for Ctrl-C (which stops the campaign after the runs under way and raises
/// `KeyboardInterrupt`).
fn run_watched(
    py: Python<'_>,
    loaded: &campaign::Loaded,
    dir: &Path,
    opts: &campaign::Options,
) -> PyResult<Result<Ended, campaign::CampaignFailure>> {
    watch::watched(py, |stop| campaign::run(loaded, dir, opts, stop, &()))
}

fn column<'py>(py: Python<'py>, values: Vec<Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyAny>> {
    let np = py.import("numpy")?;
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", "object")?;
    let out = np.call_method("empty", (values.len(),), Some(&kwargs))?;
    for (i, v) in values.into_iter().enumerate() {
        out.set_item(i, v)?;
    }
    Ok(out)
}

fn runs_table<'py>(
    py: Python<'py>,
    c: &campaign::Campaign,
    records: &[RunRecord],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let index: Vec<u64> = records.iter().map(|r| r.i).collect();
    d.set_item("index", PyArray1::from_vec(py, index))?;
    for (k, vary) in c.vary.iter().enumerate() {
        let values: Vec<&serde_json::Value> = records.iter().map(|r| &r.values[k]).collect();
        if values.iter().all(|v| v.is_number()) {
            let xs: Vec<f64> = values
                .iter()
                .map(|v| v.as_f64().unwrap_or(f64::NAN))
                .collect();
            d.set_item(&vary.name, PyArray1::from_vec(py, xs))?;
        } else {
            let objs = values
                .iter()
                .map(|v| convert::json_to_py(py, v))
                .collect::<PyResult<Vec<_>>>()?;
            d.set_item(&vary.name, column(py, objs)?)?;
        }
    }
    let status = records
        .iter()
        .map(|r| {
            let s = match r.status {
                RunStatus::Ok => "ok",
                RunStatus::Diverged => "diverged",
                RunStatus::Invalid => "invalid",
            };
            Ok(pyo3::types::PyString::new(py, s).into_any())
        })
        .collect::<PyResult<Vec<_>>>()?;
    d.set_item("status", column(py, status)?)?;
    let success: Vec<bool> = records.iter().map(|r| r.success(c)).collect();
    d.set_item("success", PyArray1::from_vec(py, success))?;
    for m in metric_names(records) {
        let xs: Vec<f64> = records
            .iter()
            .map(|r| r.metric(&m).unwrap_or(f64::NAN))
            .collect();
        d.set_item(&m, PyArray1::from_vec(py, xs))?;
    }
    let reasons = records
        .iter()
        .map(|r| match &r.reason {
            Some(s) => Ok(pyo3::types::PyString::new(py, s).into_any()),
            None => Ok(py.None().into_bound(py)),
        })
        .collect::<PyResult<Vec<_>>>()?;
    d.set_item("reason", column(py, reasons)?)?;
    Ok(d)
}

/// Runs a campaign (see the Python docstring in `lib.rs`).
pub fn run(
    py: Python<'_>,
    spec: &Bound<'_, PyAny>,
    set: Option<&Bound<'_, PyAny>>,
    threads: Option<usize>,
) -> PyResult<CampaignResult> {
    if threads == Some(0) {
        return Err(PyValueError::new_err("threads = 0: expected at least 1"));
    }
    let loaded = load(py, spec, set)?;
    let tmp = tempfile::Builder::new()
        .prefix("mmauv-campaign-")
        .tempdir()
        .map_err(|e| {
            errors::os_error(
                &std::env::temp_dir(),
                &e,
                format!("cannot make a temporary folder: {e}"),
            )
        })?;
    let opts = campaign::Options {
        threads,
        shard: [0, 1],
        resume: false,
        force: false,
        plots: false,
        report: false,
        engine: campaign::Engine::default(),
    };
    let ended = run_watched(py, &loaded, tmp.path(), &opts)?;
    let aggregate = match ended {
        Ok(Ended::Complete {
            aggregate: Some(a), ..
        }) => a,
        Ok(Ended::Interrupted { .. }) => {
            return Err(PyKeyboardInterrupt::new_err("the campaign was interrupted"));
        }
        Ok(Ended::Complete {
            aggregate: None, ..
        }) => return Err(PyRuntimeError::new_err("the campaign has no aggregate")),
        Err(e) => return Err(errors::from_failure(py, &e)),
    };
    let journal = tmp.path().join("runs.jsonl");
    let (records, _) = py
        .detach(|| campaign::journal::read(&journal))
        .map_err(|e| errors::from_failure(py, &e))?;
    let records: Vec<RunRecord> = records.into_values().collect();
    let c = &loaded.campaign;
    let runs = runs_table(py, c, &records)?;
    let agg = convert::to_py(py, &aggregate)?
        .cast_into::<PyDict>()
        .map_err(PyErr::from)?;
    // The kept runs were written into the temporary folder, which is gone: keep their index
    // and value only.
    if let Some(worst) = agg.get_item("worst")?
        && let Ok(list) = worst.cast::<PyList>()
    {
        for w in list.iter() {
            if let Ok(w) = w.cast::<PyDict>() {
                w.del_item("folder").ok();
            }
        }
    }
    Ok(CampaignResult {
        runs: runs.unbind(),
        aggregate: agg.unbind(),
        name: c.name.clone(),
        count: records.len(),
    })
}
