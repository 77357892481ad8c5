//! Robust gain tuning: what `mmauv tune` does.
//!
//! A tune file names a campaign (its base scenario is the experiment), the controller to start
//! from, the gains to tune with their bounds, the objective and the budget:
//!
//! ```toml
//! name = "paper-robustness-tuned"     # the tuned scenario's name and the output folder
//! campaign = "paper-robustness-mc"    # preset or path; the tuning runs its dispersion
//! runs = 60                           # runs of the tuning campaign per evaluation
//! seed = 7                            # its seed (common random numbers: the same runs each time)
//! verify_runs = 1000                  # the verification campaign, on another seed
//! verify_seed = 1001
//! iterations = 60                     # Nelder-Mead iterations
//! controller = { kind = "backstepping" }   # optional: default the base scenario's controller
//! set = ["simulation.duration=700"]   # optional overrides of the campaign's base scenario
//! [[gain]]
//! keys = ["k_e", "k_z", "k_s"]        # keys of [controller] set to one value (or key = "...")
//! low = 3.0
//! high = 300.0
//! log = true                          # search in log(gain)
//! [objective]                         # J = p<percentile>(metric) + weights * means
//! metric = "max_abs_ey_settled"
//! percentile = 95
//! saturation = 0.5                    # per unit of mean frac_s_saturated
//! contacts = 0.0                      # per mean end-stop contact
//! effort = 0.0                        # per N^2 s of mean int_f2
//! travel = 0.0                        # per metre of mean travel_s (the mass's travel)
//! ```
//!
//! **The optimiser** is argmin's Nelder-Mead, unconstrained, over `z_j = logit(p_j)` where
//! `p_j` is gain `j`'s position within its bounds (in `log(gain)` for `log = true`): every `z`
//! is a gain inside its bounds, and the map is smooth. The initial simplex is the start and one
//! step of `step` (default 1) along each `z_j`.
//!
//! **The objective** is evaluated over a fixed-seed campaign (run `i` draws its values from
//! `(seed, i)` alone, so every evaluation sees the same dispersions: common random numbers),
//! and every statistic is taken over the runs sorted by value, so it does not depend on the
//! thread count or on the order the runs finish in: tuning is deterministic. **Hard constraint:**
//! every run of the tuning campaign meets the campaign's success criterion; an evaluation where
//! some do not costs `1000 (1 + failures / runs)` plus its objective, which Nelder-Mead leaves.
//!
//! [`run`] writes into its folder: `tuned.toml` (the base scenario with the best gains, ready to
//! run), `history.csv` (every evaluation), `convergence.png`/`.svg`, `tune.json`, and the
//! comparison of the starting and the tuned controller ([`crate::compare`]) on the tuning
//! campaign (`compare-tuning/`) and on the verification campaign (`compare-verify/`). The
//! library never prints: progress goes to the [`Progress`] the caller passes.

use std::io::Write;
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::AtomicBool;

use argmin::core::{CostFunction, Error as ArgminError, Executor, State};
use argmin::solver::neldermead::NelderMead;
use serde::Serialize;
use toml::{Table, Value};

use crate::campaign::{self, Campaign, RunStatus};
use crate::compare::{self, CompareError, Entry};
use crate::input::reader::{self, Diagnostics, Problem, Rule, Section};
use crate::outdir::{Holds, OutputDir};
use crate::output::write_atomic;
use crate::scenario::{self, Override, Scenario};

const INTERRUPTED: &str = "interrupted";

/// One tuned gain (or several keys set to one value).
#[derive(Clone, Debug, PartialEq)]
pub struct Gain {
    /// Keys of `[controller]` (dotted for sub-tables), all set to the gain's value.
    pub keys: Vec<String>,
    /// Least value.
    pub low: f64,
    /// Greatest value.
    pub high: f64,
    /// Search in `log(gain)`.
    pub log: bool,
}

impl Gain {
    fn to_unit(&self, g: f64) -> f64 {
        let (u, lo, hi) = if self.log {
            (g.ln(), self.low.ln(), self.high.ln())
        } else {
            (g, self.low, self.high)
        };
        ((u - lo) / (hi - lo)).clamp(1e-6, 1.0 - 1e-6)
    }

    /// `z = logit(p)` of gain value `g`.
    pub fn to_z(&self, g: f64) -> f64 {
        let p = self.to_unit(g);
        (p / (1.0 - p)).ln()
    }

    /// The gain value at `z`.
    pub fn from_z(&self, z: f64) -> f64 {
        let p = 1.0 / (1.0 + (-z).exp());
        if self.log {
            (self.low.ln() + p * (self.high.ln() - self.low.ln())).exp()
        } else {
            self.low + p * (self.high - self.low)
        }
    }
}

/// The objective's weights.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Objective {
    /// The metric whose percentile is minimised.
    pub metric: &'static str,
    /// Its percentile, 0 to 100.
    pub percentile: f64,
    /// Weight per unit of mean `frac_s_saturated`.
    pub saturation: f64,
    /// Weight per mean end-stop contact.
    pub contacts: f64,
    /// Weight per N^2 s of mean `int_f2`.
    pub effort: f64,
    /// Weight per metre of mean `travel_s` (the mass's travel).
    pub travel: f64,
}

/// A validated tune file.
#[derive(Clone, Debug)]
pub struct TuneSpec {
    /// Name of the tuned scenario and the default output folder.
    pub name: String,
    /// Free text.
    pub description: String,
    /// The campaign, as loaded (its base is the experiment).
    pub campaign: campaign::Loaded,
    /// The base scenario (the campaign's, with its `set` overrides).
    pub base: Scenario,
    /// The starting controller.
    pub start: Entry,
    /// Runs and seed of the tuning campaign.
    pub runs: u64,
    /// Seed of the tuning campaign.
    pub seed: u64,
    /// Runs of the verification campaign.
    pub verify_runs: u64,
    /// Its seed.
    pub verify_seed: u64,
    /// Nelder-Mead iterations.
    pub iterations: u64,
    /// The initial simplex's step in `z`.
    pub step: f64,
    /// The gains.
    pub gains: Vec<Gain>,
    /// The objective.
    pub objective: Objective,
}

/// Why tuning could not be done.
#[derive(Debug, thiserror::Error)]
pub enum TuneError {
    /// Bad input.
    #[error("{0}")]
    Input(String),
    /// Stopped by the caller's `stop` flag (Ctrl-C): `tune.json` is not written; stopped during
    /// the search, the folder is left as it was.
    #[error(
        "interrupted: tuning stopped before it finished (tune.json, which vouches for a tuning, is not written; an earlier tuning in the folder is left as it was if the search itself was stopped)"
    )]
    Interrupted,
    /// The comparison of the result failed.
    #[error(transparent)]
    Compare(#[from] CompareError),
    /// An output could not be written.
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
    /// The output folder is refused or cannot be written.
    #[error(transparent)]
    Dir(#[from] crate::outdir::DirError),
    /// The optimiser failed.
    #[error("the optimiser failed: {0}")]
    Optimiser(String),
    /// The worker threads could not be started.
    #[error("cannot start worker threads: {0}")]
    Threads(#[from] rayon::ThreadPoolBuildError),
}

fn problems(origin: &str, text: &str, d: Diagnostics) -> TuneError {
    let list: Vec<Problem> = d
        .errors
        .into_iter()
        .map(|mut p| {
            p.location = reader::locate(text, &p.path).map(|(l, c)| format!("{origin}:{l}:{c}"));
            p
        })
        .collect();
    TuneError::Input(format!(
        "{origin}: {} problem{} found:\n{}",
        list.len(),
        if list.len() == 1 { "" } else { "s" },
        list.iter()
            .map(|p| format!("  {p}"))
            .collect::<Vec<_>>()
            .join("\n")
    ))
}

/// Loads a tune file.
pub fn load(path: &Path) -> Result<TuneSpec, TuneError> {
    // A preset's name, or a file of another kind, is named as such.
    scenario::check_file_kind(path, scenario::InputKind::Tune).map_err(TuneError::Input)?;
    let origin = path.display().to_string();
    let text = crate::input::read_input_file(path)
        .map_err(|e| TuneError::Input(format!("cannot read tune file `{origin}`: {e}")))?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    parse(&text, &origin, &dir)
}

/// Parses a tune file's `text` from `origin`; relative paths are taken from `dir`.
pub fn parse(text: &str, origin: &str, dir: &Path) -> Result<TuneSpec, TuneError> {
    let root: Table = toml::from_str(text).map_err(|e| {
        TuneError::Input(format!(
            "{origin}: not valid TOML: {}",
            e.to_string().trim_end()
        ))
    })?;
    let mut d = Diagnostics::default();
    let mut top = Section::root(&root);
    let name = top.string(&mut d, "name", None).unwrap_or_default();
    let description = top
        .string(&mut d, "description", Some(""))
        .unwrap_or_default();
    let campaign_spec = top.string(&mut d, "campaign", None).unwrap_or_default();
    let runs = top.count(&mut d, "runs", 60, 100_000, "a number of runs");
    let seed = top.count(&mut d, "seed", 7, u64::MAX, "a seed");
    let verify_runs = top.count(&mut d, "verify_runs", 1000, 100_000, "a number of runs");
    let verify_seed = top.count(&mut d, "verify_seed", 1001, u64::MAX, "a seed");
    let iterations = top.count(&mut d, "iterations", 60, 100_000, "a number of iterations");
    let step = top.num(
        &mut d,
        "step",
        Some(1.0),
        Rule::Positive,
        "a step in logit units",
    );
    let overrides = top.overrides(&mut d, "set");
    let start_table = match top.get("controller") {
        None => None,
        Some(Value::Table(t)) => Some(t.clone()),
        Some(v) => {
            d.error(
                "controller",
                format!(
                    "expected a [controller] table, found {} {}",
                    reader::type_name(v),
                    reader::show(v)
                ),
            );
            None
        }
    };
    let mut gains = Vec::new();
    for mut g in top.tables(&mut d, "gain") {
        let path = g.path().to_string();
        let mut keys = Vec::new();
        if let Some(k) = g.string(&mut d, "key", Some("")).filter(|k| !k.is_empty()) {
            keys.push(k);
        }
        if let Some(v) = g.get("keys") {
            match v {
                Value::Array(items) => {
                    for (i, item) in items.iter().enumerate() {
                        match item.as_str() {
                            Some(s) => keys.push(s.to_string()),
                            None => d.error(
                                format!("{path}.keys[{i}]"),
                                "expected a key of [controller]",
                            ),
                        }
                    }
                }
                other => d.error(
                    format!("{path}.keys"),
                    format!(
                        "expected an array of keys, found {}",
                        reader::type_name(other)
                    ),
                ),
            }
        }
        if keys.is_empty() {
            d.error(
                &path,
                "give `key` (a key of [controller], e.g. k_e) or `keys`",
            );
        }
        let low = g.num(
            &mut d,
            "low",
            None,
            Rule::Finite,
            "the least value of the gain",
        );
        let high = g.num(
            &mut d,
            "high",
            None,
            Rule::Finite,
            "the greatest value of the gain",
        );
        let log = g.boolean(&mut d, "log", false);
        g.finish(&mut d);
        if low.is_finite() && high.is_finite() {
            if low >= high {
                d.error(&path, format!("low = {low} must be below high = {high}"));
            } else if log && low <= 0.0 {
                d.error(
                    format!("{path}.low"),
                    format!("= {low}: a log-scale gain needs low > 0"),
                );
            }
        }
        gains.push(Gain {
            keys,
            low,
            high,
            log,
        });
    }
    // One gain per key: a key named twice (by two gains, or twice in one) would be set to one
    // gain's value while the outputs list both ("best: k_e = 20.37, k_e = 248.75").
    let mut named: Vec<(usize, &str)> = Vec::new();
    for (i, g) in gains.iter().enumerate() {
        for (k, key) in g.keys.iter().enumerate() {
            if let Some((j, other, why)) = named
                .iter()
                .find_map(|(j, other)| reader::paths_overlap(other, key).map(|w| (*j, *other, w)))
            {
                let by = if j == i {
                    "this gain".to_string()
                } else {
                    format!("gain[{j}]")
                };
                d.error(
                    format!("gain[{i}].keys[{k}]"),
                    if other == key {
                        format!(
                            "`{key}` is tuned by {by} already: one gain per key (`keys = [...]` in one gain sets several keys to one value)"
                        )
                    } else {
                        format!(
                            "`{key}` overlaps `{other}` of {by}: {why}; tune each value through one key of one gain"
                        )
                    },
                );
            }
            named.push((i, key));
        }
    }
    if gains.is_empty() && d.errors.is_empty() {
        d.error(
            "gain",
            "missing; expected [[gain]] tables naming the gains to tune, with low and high",
        );
    }
    let mut o = top.section(&mut d, "objective");
    let metric_path = o.key_path("metric");
    let metric_name = o
        .string(&mut d, "metric", Some("max_abs_ey_settled"))
        .unwrap_or_default();
    let names = campaign::spec::metric_names();
    let metric = match names.iter().find(|m| **m == metric_name) {
        Some(m) => *m,
        None => {
            d.error(
                metric_path,
                format!(
                    "= {metric_name:?}: not a metric; metrics: {}",
                    names.join(", ")
                ),
            );
            "max_abs_ey_settled"
        }
    };
    let objective = Objective {
        metric,
        percentile: o.num(
            &mut d,
            "percentile",
            Some(95.0),
            Rule::Between(0.0, 100.0),
            "a percentile",
        ),
        saturation: o.num(
            &mut d,
            "saturation",
            Some(0.0),
            Rule::NonNegative,
            "a weight",
        ),
        contacts: o.num(&mut d, "contacts", Some(0.0), Rule::NonNegative, "a weight"),
        effort: o.num(&mut d, "effort", Some(0.0), Rule::NonNegative, "a weight"),
        travel: o.num(&mut d, "travel", Some(0.0), Rule::NonNegative, "a weight"),
    };
    o.finish(&mut d);
    top.finish(&mut d);
    if !name.is_empty() && !scenario::is_folder_name(&name) {
        d.error("name", format!("= {name:?}: expected letters, digits, `-`, `_` and `.`, not starting with `.` (it names the output folder)"));
    }
    for (key, n) in [
        ("runs", runs),
        ("verify_runs", verify_runs),
        ("iterations", iterations),
    ] {
        if n == 0 {
            d.error(key, "= 0: expected at least 1");
        }
    }
    if !d.errors.is_empty() {
        return Err(problems(origin, text, d));
    }
    let campaign_path = dir.join(&campaign_spec);
    let spec = if crate::presets::campaign(&campaign_spec).is_none() && campaign_path.exists() {
        campaign_path.to_string_lossy().into_owned()
    } else {
        campaign_spec.clone()
    };
    let loaded = campaign::load(&spec, &overrides)
        .map_err(|e| TuneError::Input(format!("{origin}: campaign: {e}")))?;
    let base = loaded.campaign.base.clone();
    let start = match start_table {
        Some(t) => Entry::from_table(t, &format!("{origin}: controller"))?,
        None => compare::default_entries(&base).remove(0),
    };
    let start = Entry {
        label: "start".into(),
        table: start.table,
    };
    // The start must be a valid controller, and each gain key one it reads, inside its bounds.
    let spec = TuneSpec {
        name,
        description,
        campaign: loaded,
        base,
        start,
        runs,
        seed,
        verify_runs,
        verify_seed,
        iterations,
        step,
        gains,
        objective,
    };
    let (start_table, _) = compare::substitute(&spec.base, &spec.start)
        .map_err(|e| TuneError::Input(format!("{origin}: controller: {e}")))?;
    let resolved = match start_table.get("controller") {
        Some(Value::Table(t)) => t.clone(),
        _ => Table::new(),
    };
    let mut d = Diagnostics::default();
    for (i, g) in spec.gains.iter().enumerate() {
        for key in &g.keys {
            match lookup(&resolved, key) {
                Some(v) => match v.as_float().or(v.as_integer().map(|i| i as f64)) {
                    Some(x) if x < g.low || x > g.high => d.error(
                        format!("gain[{i}]"),
                        format!("the starting controller's {key} = {x} is outside [low, high] = [{}, {}]", g.low, g.high),
                    ),
                    Some(_) => {}
                    None => d.error(format!("gain[{i}].keys"), format!("controller.{key} is not a number")),
                },
                None => d.error(
                    format!("gain[{i}].keys"),
                    format!(
                        "controller.{key}: the {} controller has no such key",
                        spec.start.table.get("kind").and_then(Value::as_str).unwrap_or("?")
                    ),
                ),
            }
        }
        for probe in [g.low, g.high] {
            if let Err(e) = spec
                .entry_with(&[probe], i)
                .and_then(|e| compare::substitute(&spec.base, &e).map_err(TuneError::from))
            {
                d.error(
                    format!("gain[{i}]"),
                    format!("at {probe} the controller is invalid: {e}"),
                );
                break;
            }
        }
    }
    if !d.errors.is_empty() {
        return Err(problems(origin, text, d));
    }
    Ok(spec)
}

fn lookup<'a>(t: &'a Table, key: &str) -> Option<&'a Value> {
    let mut parts = key.split('.');
    let first = t.get(parts.next()?)?;
    parts.try_fold(first, |v, k| v.as_table()?.get(k))
}

/// One evaluation of the objective.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Evaluation {
    /// 1, 2, ... in the order the optimiser asked.
    pub index: u64,
    /// The gains' values.
    pub gains: Vec<f64>,
    /// The objective `J` (with the penalty when some run failed).
    pub objective: f64,
    /// The percentile of the objective's metric.
    pub metric: Option<f64>,
    /// Mean `frac_s_saturated`.
    pub saturation: Option<f64>,
    /// Mean end-stop contacts.
    pub contacts: Option<f64>,
    /// Mean `int_f2`, N^2 s.
    pub effort: Option<f64>,
    /// Mean `travel_s`, m.
    pub travel: Option<f64>,
    /// Runs meeting the success criterion.
    pub successes: u64,
    /// Runs.
    pub runs: u64,
}

/// What tuning reports while it goes.
pub trait Progress: Sync {
    /// An evaluation is done; `best` is the best objective so far.
    fn evaluated(&self, _e: &Evaluation, _best: f64) {}
}

/// Reports nothing.
impl Progress for () {}

impl TuneSpec {
    /// The starting controller with gain `only` (or every gain, for `only = usize::MAX`) set
    /// to `values`.
    fn entry_with(&self, values: &[f64], only: usize) -> Result<Entry, TuneError> {
        let mut table = self.start.table.clone();
        let mut d = Diagnostics::default();
        for (i, g) in self.gains.iter().enumerate() {
            let v = if only == usize::MAX {
                values[i]
            } else if i == only {
                values[0]
            } else {
                continue;
            };
            for key in &g.keys {
                scenario::apply_override(
                    &mut table,
                    &Override {
                        path: key.clone(),
                        value: Value::Float(v),
                        text: format!("{key}={v}"),
                    },
                    &mut d,
                );
            }
        }
        if let Some(p) = d.errors.first() {
            return Err(TuneError::Input(format!("{}: {}", p.path, p.message)));
        }
        Ok(Entry {
            label: "tuned".into(),
            table,
        })
    }

    /// The starting gains (from the starting controller, resolved).
    pub fn start_gains(&self) -> Vec<f64> {
        let resolved = compare::substitute(&self.base, &self.start)
            .ok()
            .and_then(|(t, _)| t.get("controller").and_then(Value::as_table).cloned())
            .unwrap_or_default();
        self.gains
            .iter()
            .map(|g| {
                lookup(&resolved, &g.keys[0])
                    .and_then(|v| v.as_float().or(v.as_integer().map(|i| i as f64)))
                    .unwrap_or(0.5 * (g.low + g.high))
            })
            .collect()
    }

    /// The campaign with `runs` runs on `seed`, as loaded (its base still the campaign's).
    pub fn campaign_on_seed(&self, runs: u64, seed: u64) -> Result<campaign::Loaded, TuneError> {
        let mut table: Table = toml::from_str(&self.campaign.text)
            .map_err(|e| TuneError::Input(format!("campaign: {e}")))?;
        table.insert("runs".into(), Value::Integer(runs as i64));
        table.insert("seed".into(), Value::Integer(seed as i64));
        table.insert(
            "base".into(),
            Value::Table(toml::from_str(&self.base.to_toml()).unwrap_or_default()),
        );
        table.remove("set");
        let text = toml::to_string(&table).map_err(|e| TuneError::Input(e.to_string()))?;
        let c = campaign::spec::parse(&text, &self.campaign.campaign.name, Path::new("."), &[])
            .map_err(|e| TuneError::Input(format!("campaign: {e}")))?;
        let base_toml = c.base.to_toml();
        Ok(campaign::Loaded {
            campaign: c,
            text,
            base_toml,
        })
    }
}

/// Runs every run of `c` on `pool` (metrics only, in SIMD lanes where they can be: the same
/// records either way) and returns the records in index order.
fn evaluate_runs(c: &Campaign, pool: &rayon::ThreadPool) -> Vec<campaign::RunRecord> {
    let indices: Vec<u64> = (0..c.total_runs()).collect();
    let records = Mutex::new(Vec::with_capacity(indices.len()));
    let emit = |r| records.lock().unwrap_or_else(|e| e.into_inner()).push(r);
    let never = AtomicBool::new(false);
    pool.install(|| {
        campaign::runner::for_each_run(c, &indices, campaign::Engine::default(), &[], &never, &emit)
    });
    let mut records = records.into_inner().unwrap_or_else(|e| e.into_inner());
    records.sort_unstable_by_key(|r| r.i);
    records
}

/// The objective of the records of one evaluation.
pub fn objective(
    obj: &Objective,
    c: &Campaign,
    records: &[campaign::RunRecord],
    index: u64,
    gains: Vec<f64>,
) -> Evaluation {
    let ok: Vec<&campaign::RunRecord> = records
        .iter()
        .filter(|r| r.status == RunStatus::Ok)
        .collect();
    let values = |m: &str| -> Vec<f64> { ok.iter().filter_map(|r| r.metric(m)).collect() };
    let mean = |m: &str| campaign::stats::MetricStats::of(values(m)).mean;
    let mut sorted = values(obj.metric);
    sorted.sort_by(f64::total_cmp);
    let metric = campaign::stats::quantile(&sorted, obj.percentile / 100.0);
    let saturation = mean("frac_s_saturated");
    let contacts = mean("end_stop_contacts");
    let effort = mean("int_f2");
    let travel = mean("travel_s");
    let successes = records.iter().filter(|r| r.success(c)).count() as u64;
    let runs = records.len() as u64;
    let mut j = metric.unwrap_or(1e3)
        + obj.saturation * saturation.unwrap_or(1.0)
        + obj.contacts * contacts.unwrap_or(0.0)
        + obj.effort * effort.unwrap_or(0.0)
        + obj.travel * travel.unwrap_or(0.0);
    if successes < runs || !j.is_finite() {
        let penalty = 1e3 * (1.0 + (runs - successes) as f64 / runs.max(1) as f64);
        j = penalty + if j.is_finite() { j } else { 1e3 };
    }
    Evaluation {
        index,
        gains,
        objective: j,
        metric,
        saturation,
        contacts,
        effort,
        travel,
        successes,
        runs,
    }
}

struct Problem_<'a> {
    spec: &'a TuneSpec,
    loaded: &'a campaign::Loaded,
    pool: &'a rayon::ThreadPool,
    history: Mutex<Vec<Evaluation>>,
    progress: &'a dyn Progress,
    stop: &'a AtomicBool,
    /// The starting point in `z` and the starting gains exactly (the logit map's round trip
    /// is not exact to the last bit).
    start: (Vec<f64>, Vec<f64>),
}

impl Problem_<'_> {
    fn evaluate(&self, gains: Vec<f64>) -> Result<Evaluation, TuneError> {
        let entry = self.spec.entry_with(&gains, usize::MAX)?;
        let (table, _) = compare::substitute(&self.spec.base, &entry)?;
        let c = compare::campaign_on(self.loaded, &table, "tune")?;
        let records = evaluate_runs(&c.campaign, self.pool);
        let mut h = self.history.lock().unwrap_or_else(|e| e.into_inner());
        let e = objective(
            &self.spec.objective,
            &c.campaign,
            &records,
            h.len() as u64 + 1,
            gains,
        );
        let best = h.iter().map(|e| e.objective).fold(e.objective, f64::min);
        self.progress.evaluated(&e, best);
        h.push(e.clone());
        Ok(e)
    }
}

impl CostFunction for Problem_<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, z: &Self::Param) -> Result<f64, ArgminError> {
        if self.stop.load(std::sync::atomic::Ordering::Relaxed) {
            return Err(ArgminError::msg(INTERRUPTED));
        }
        let gains = if *z == self.start.0 {
            self.start.1.clone()
        } else {
            self.spec
                .gains
                .iter()
                .zip(z)
                .map(|(g, z)| g.from_z(*z))
                .collect()
        };
        self.evaluate(gains)
            .map(|e| e.objective)
            .map_err(|e| ArgminError::msg(e.to_string()))
    }
}

/// What tuning found (`tune.json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Outcome {
    /// The tuned scenario's name.
    pub name: String,
    /// The gains' keys.
    pub keys: Vec<Vec<String>>,
    /// The starting evaluation.
    pub start: Evaluation,
    /// The best evaluation.
    pub best: Evaluation,
    /// Evaluations made.
    pub evaluations: u64,
    /// Nelder-Mead iterations made.
    pub iterations: u64,
    /// Why it stopped.
    pub termination: String,
    /// The objective.
    pub objective: Objective,
    /// Tuning campaign: runs and seed.
    pub tuning: [u64; 2],
    /// Verification campaign: runs and seed.
    pub verification: [u64; 2],
    /// The comparison on the tuning campaign.
    pub compare_tuning: compare::Comparison,
    /// The comparison on the verification campaign.
    pub compare_verify: compare::Comparison,
}

/// Options of [`run`].
#[derive(Clone, Debug)]
pub struct Options {
    /// Worker threads (`None`: one per core; at most [`campaign::max_threads`], checked before
    /// anything runs).
    pub threads: Option<usize>,
    /// Write plots.
    pub plots: bool,
    /// Write the comparisons' `report.html`.
    pub report: bool,
    /// Write beside files mmauv did not write in the output folder (never over them).
    pub force: bool,
}

/// The files and folders [`run`] writes: the tuned scenario, the history, the convergence plot,
/// the two comparisons and `tune.json` (last).
pub const OWN_FILES: [&str; 7] = [
    "tuned.toml",
    "history.csv",
    "convergence.png",
    "convergence.svg",
    "compare-tuning",
    "compare-verify",
    "tune.json",
];

/// Tunes, then writes the outputs into `out` (see the module's documentation).
pub fn run(
    spec: &TuneSpec,
    out: &Path,
    opts: &Options,
    stop: &AtomicBool,
    progress: &dyn Progress,
    campaign_progress: &dyn campaign::Progress,
) -> Result<Outcome, TuneError> {
    if opts.plots && !crate::HAS_PLOTS {
        return Err(TuneError::Input(
            "this build of mmauv has no plots (the `plots` feature is off); run without them"
                .into(),
        ));
    }
    // The threads of the search and of the comparisons after it, checked before either.
    campaign::check_threads(opts.threads).map_err(CompareError::from)?;
    // The folder is locked now, and an earlier tuning there replaced only once this one has
    // finished: an interrupted tuning leaves the folder as it was.
    let mut dir = OutputDir::open(out, Holds::Tuning, opts.force, &OWN_FILES)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.unwrap_or(0))
        .build()?;
    let loaded = spec.campaign_on_seed(spec.runs, spec.seed)?;
    let start_gains = spec.start_gains();
    let z0: Vec<f64> = spec
        .gains
        .iter()
        .zip(&start_gains)
        .map(|(g, v)| g.to_z(*v))
        .collect();
    let problem = Problem_ {
        spec,
        loaded: &loaded,
        pool: &pool,
        history: Mutex::new(Vec::new()),
        progress,
        stop,
        start: (z0.clone(), start_gains),
    };
    let mut simplex = vec![z0.clone()];
    for j in 0..z0.len() {
        let mut z = z0.clone();
        // Step towards the middle of the bounds, so that a start near a bound moves inward.
        z[j] += if z0[j] > 0.0 { -spec.step } else { spec.step };
        simplex.push(z);
    }
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(1e-6)
        .map_err(|e| TuneError::Optimiser(e.to_string()))?;
    let mut result = Executor::new(problem, solver)
        .configure(|s| s.max_iters(spec.iterations))
        .run()
        .map_err(|e| {
            if stop.load(std::sync::atomic::Ordering::Relaxed) {
                TuneError::Interrupted
            } else {
                TuneError::Optimiser(e.to_string())
            }
        })?;
    let iterations = result.state().get_iter();
    let termination = format!("{:?}", result.state().get_termination_status());
    let history = result
        .problem
        .take_problem()
        .map(|p| p.history.into_inner().unwrap_or_else(|e| e.into_inner()))
        .unwrap_or_default();
    let start = history
        .first()
        .cloned()
        .ok_or_else(|| TuneError::Optimiser("no evaluation was made".into()))?;
    // The best: lowest objective, the earliest of equals.
    let best = history
        .iter()
        .fold(&start, |b, e| if e.objective < b.objective { e } else { b })
        .clone();
    let tuned_entry = spec.entry_with(&best.gains, usize::MAX)?;
    let (_, mut tuned) = compare::substitute(&spec.base, &tuned_entry)?;
    tuned.name = spec.name.clone();
    tuned.description = format!(
        "{} tuned by `mmauv tune` on {} runs of {} (seed {}): {}",
        spec.base.name,
        spec.runs,
        spec.campaign.campaign.name,
        spec.seed,
        if spec.description.is_empty() {
            "see tune.json"
        } else {
            &spec.description
        }
    );
    // tune.json (which vouches for the rest) first, then the rest of an earlier tuning.
    dir.remove("tune.json")?;
    dir.remove_all_but(&[])?;
    dir.write("tuned.toml", |f| f.write_all(tuned.to_toml().as_bytes()))?;
    let history_path = dir.claim("history.csv")?;
    write_history(spec, &history, &history_path)?;
    #[cfg(feature = "plots")]
    if opts.plots {
        dir.claim("convergence.png")?;
        dir.claim("convergence.svg")?;
        convergence_plot(spec, &history, out)?;
    }
    let entries = [
        Entry {
            label: "start".into(),
            table: spec.start.table.clone(),
        },
        tuned_entry,
    ];
    let copts = compare::Options {
        threads: opts.threads,
        plots: opts.plots,
        report: opts.report,
        force: false,
    };
    let compare_tuning = compare::run(
        &spec.base,
        &entries,
        Some(&loaded),
        &dir.claim("compare-tuning")?,
        &copts,
        stop,
        campaign_progress,
    )?;
    let verify = spec.campaign_on_seed(spec.verify_runs, spec.verify_seed)?;
    let compare_verify = compare::run(
        &spec.base,
        &entries,
        Some(&verify),
        &dir.claim("compare-verify")?,
        &copts,
        stop,
        campaign_progress,
    )?;
    let outcome = Outcome {
        name: spec.name.clone(),
        keys: spec.gains.iter().map(|g| g.keys.clone()).collect(),
        start,
        best,
        evaluations: history.len() as u64,
        iterations,
        termination,
        objective: spec.objective.clone(),
        tuning: [spec.runs, spec.seed],
        verification: [spec.verify_runs, spec.verify_seed],
        compare_tuning,
        compare_verify,
    };
    let json = serde_json::to_string_pretty(&outcome).unwrap_or_default();
    dir.write("tune.json", |f| {
        f.write_all(json.as_bytes())?;
        f.write_all(b"\n")
    })?;
    Ok(outcome)
}

fn write_history(spec: &TuneSpec, history: &[Evaluation], path: &Path) -> Result<(), TuneError> {
    let mut buf = ryu::Buffer::new();
    let mut num = |v: Option<f64>| v.map_or(String::new(), |x| buf.format(x).to_string());
    let mut lines = Vec::new();
    let mut header = vec!["evaluation".to_string()];
    header.extend(spec.gains.iter().map(|g| g.keys.join("=")));
    header.extend(
        [
            "objective",
            "metric",
            "mean_frac_s_saturated",
            "mean_end_stop_contacts",
            "mean_int_f2",
            "mean_travel_s",
            "successes",
            "runs",
            "best_so_far",
        ]
        .map(String::from),
    );
    lines.push(header.join(","));
    let mut best = f64::INFINITY;
    for e in history {
        best = best.min(e.objective);
        let mut f = vec![e.index.to_string()];
        f.extend(e.gains.iter().map(|g| num(Some(*g))));
        f.push(num(Some(e.objective)));
        f.push(num(e.metric));
        f.push(num(e.saturation));
        f.push(num(e.contacts));
        f.push(num(e.effort));
        f.push(num(e.travel));
        f.push(e.successes.to_string());
        f.push(e.runs.to_string());
        f.push(num(Some(best)));
        lines.push(f.join(","));
    }
    write_atomic(path, |f| {
        for l in &lines {
            writeln!(f, "{l}")?;
        }
        Ok(())
    })
    .map_err(|source| {
        TuneError::Output(crate::output::OutputError {
            path: path.to_path_buf(),
            source,
        })
    })
}

#[cfg(feature = "plots")]
fn convergence_plot(spec: &TuneSpec, history: &[Evaluation], out: &Path) -> Result<(), TuneError> {
    use crate::plot::colors::{BLUE, VERMILLION};
    use crate::plot::{Figure, Panel, Series, save};
    // Penalised evaluations (some run failed) are left out of the axes; the best so far is
    // drawn over every evaluation.
    let feasible: Vec<(f64, f64)> = history
        .iter()
        .filter(|e| e.successes == e.runs)
        .map(|e| (e.index as f64, e.objective))
        .collect();
    let mut best = f64::INFINITY;
    let best_line: Vec<(f64, f64)> = history
        .iter()
        .filter_map(|e| {
            best = best.min(e.objective);
            (best < 1e3).then_some((e.index as f64, best))
        })
        .collect();
    let fig = Figure {
        title: format!("{}: Nelder-Mead convergence", spec.name),
        size: (1400, 700),
        panels: vec![Panel {
            x_label: "evaluation".into(),
            y_label: format!(
                "J = p{} {} + weights (m)",
                spec.objective.percentile, spec.objective.metric
            ),
            series: vec![
                Series::line("each evaluation (every run succeeds)", BLUE, feasible),
                Series::line("best so far", VERMILLION, best_line),
            ],
            ..Panel::default()
        }],
    };
    save(&fig, out, "convergence")?;
    Ok(())
}
