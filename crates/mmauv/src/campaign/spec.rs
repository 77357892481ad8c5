//! Campaign files: a base scenario and what varies.
//!
//! ```toml
//! name = "paper-robustness-mc"
//! base = "paper-robustness"          # preset, path (relative to this file), or an inline table
//! runs = 1000                        # random draws (per grid point, when there are grid axes)
//! seed = 1
//! set = ["simulation.settle_time=200"]   # fixed overrides of the base, like --set
//! metrics = ["max_abs_ey_settled"]   # shown in plots (runs.csv and aggregate.json have all)
//! [success]                          # a run succeeds when not diverged and each metric <= bound
//! max_abs_ey_settled = 0.3
//! [keep]                             # runs written in full like `mmauv run` output
//! worst = 3
//! by = "max_abs_ey_settled"
//! [[vary]]
//! key = "controller.model_error.m11" # or keys = [...]: the same value for each
//! uniform = { low = -0.05, high = 0.05 }
//! ```
//!
//! Distributions: `uniform = {low, high}`, `normal = {mean, sd, low, high}` (truncated to
//! `[low, high]` when given), `choice = [..]` (any values); sweep axes: `grid = {low, high, n,
//! log}` and `values = [..]`. Grid axes combine as a Cartesian product, the first axis
//! varying slowest; random entries are drawn per run.

use std::path::{Path, PathBuf};

use toml::{Table, Value};

use crate::input::reader::{self, Diagnostics, Problem, Rule, Section};
use crate::metrics::Summary;
use crate::scenario::{self, Override, Scenario};

/// How a varied key takes its values.
#[derive(Clone, Debug, PartialEq)]
pub enum Dist {
    /// Uniform on `[low, high)`.
    Uniform {
        /// Least value.
        low: f64,
        /// Greatest value (excluded).
        high: f64,
    },
    /// Normal, truncated to `[low, high]` by rejection.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        sd: f64,
        /// Least value.
        low: f64,
        /// Greatest value.
        high: f64,
    },
    /// One of the values, each equally likely.
    Choice(Vec<Value>),
    /// A sweep axis: every value in turn.
    Axis(Vec<Value>),
}

/// One `[[vary]]` entry.
#[derive(Clone, Debug, PartialEq)]
pub struct Vary {
    /// Column name in `runs.csv`: the first key.
    pub name: String,
    /// The key paths set to the value.
    pub keys: Vec<String>,
    /// Where the value comes from.
    pub dist: Dist,
}

impl Vary {
    /// True for a sweep axis.
    pub fn is_axis(&self) -> bool {
        matches!(self.dist, Dist::Axis(_))
    }
}

/// A success criterion: the run did not diverge and `metric <= bound` for each entry.
pub type Success = Vec<(&'static str, f64)>;

/// A validated campaign.
#[derive(Clone, Debug)]
pub struct Campaign {
    /// Name, also the default output folder `out/<name>/`.
    pub name: String,
    /// Free text.
    pub description: String,
    /// The base scenario with the campaign's fixed overrides applied, resolved.
    pub base: Scenario,
    /// `base` as a TOML tree, to which each run's values are applied.
    pub base_table: Table,
    /// Random draws per grid point.
    pub runs: u64,
    /// Seed of every random number of the campaign.
    pub seed: u64,
    /// Metrics to plot.
    pub metrics: Vec<&'static str>,
    /// Success criterion.
    pub success: Success,
    /// How many of the worst runs to keep in full.
    pub keep_worst: usize,
    /// The metric that orders them (largest first).
    pub keep_by: &'static str,
    /// The metric of sweep plots and heat maps.
    pub plot_metric: &'static str,
    /// What varies.
    pub vary: Vec<Vary>,
}

impl Campaign {
    /// The sweep axes, in order.
    pub fn axes(&self) -> impl Iterator<Item = &Vary> {
        self.vary.iter().filter(|v| v.is_axis())
    }

    /// Points of the Cartesian product of the sweep axes (1 without axes).
    pub fn grid_points(&self) -> u64 {
        self.axes()
            .map(|v| match &v.dist {
                Dist::Axis(values) => values.len() as u64,
                _ => 1,
            })
            .product()
    }

    /// Runs in the campaign.
    pub fn total_runs(&self) -> u64 {
        self.grid_points() * self.runs
    }
}

/// Why a campaign could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    /// Not readable.
    #[error("{}", scenario::load::unreadable("campaign", path, source, &crate::presets::campaign_names()))]
    Io {
        /// The path.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// Not valid TOML.
    #[error("{origin}: not valid TOML: {message}")]
    Syntax {
        /// Where.
        origin: String,
        /// The parser's message.
        message: String,
    },
    /// Invalid.
    #[error("{origin}: {} problem{} found:\n{}", problems.len(), if problems.len() == 1 { "" } else { "s" }, problems.iter().map(|p| format!("  {p}")).collect::<Vec<_>>().join("\n"))]
    Invalid {
        /// Where.
        origin: String,
        /// Every problem.
        problems: Vec<Problem>,
    },
    /// The base scenario is invalid.
    #[error("base scenario of the campaign: {0}")]
    Base(#[from] scenario::ScenarioError),
}

/// Metrics plotted when the file names none.
pub const DEFAULT_METRICS: [&str; 4] = [
    "max_abs_ex_settled",
    "max_abs_ey_settled",
    "frac_s_saturated",
    "max_abs_s",
];

/// Largest campaign accepted.
pub const MAX_RUNS: u64 = 100_000_000;

/// Every metric a campaign file can name: those of every run, and the counters of every
/// controller kind.
pub fn metric_names() -> Vec<&'static str> {
    let mut names: Vec<&'static str> = Summary::METRICS.to_vec();
    for kind in crate::controllers::kinds() {
        for c in kind.counters() {
            if !names.contains(&c.name) {
                names.push(c.name);
            }
        }
    }
    names.extend(Summary::TAIL);
    names
}

fn metric_name(d: &mut Diagnostics, path: &str, name: &str) -> Option<&'static str> {
    let names = metric_names();
    match names.iter().find(|m| **m == name) {
        Some(m) => Some(m),
        None => {
            let hint = reader::suggestion(name, &names)
                .map(|s| format!("did you mean `{s}`? "))
                .unwrap_or_default();
            d.error(
                path,
                format!(
                    "= {name:?}: not a metric; {hint}metrics: {}",
                    names.join(", ")
                ),
            );
            None
        }
    }
}

/// Parses campaign `text` from `origin` (a file path or preset name); relative paths are taken
/// from `dir`; `extra` are command-line overrides of the base scenario.
pub fn parse(
    text: &str,
    origin: &str,
    dir: &Path,
    extra: &[Override],
) -> Result<Campaign, CampaignError> {
    let root: Table = toml::from_str(text).map_err(|e| CampaignError::Syntax {
        origin: origin.into(),
        message: e.to_string().trim_end().to_string(),
    })?;
    let mut d = Diagnostics::default();
    let mut top = Section::root(&root);
    let name = top.string(&mut d, "name", None).unwrap_or_default();
    let description = top
        .string(&mut d, "description", Some(""))
        .unwrap_or_default();
    let runs_given = top.has("runs");
    let runs = top.count(&mut d, "runs", 1, MAX_RUNS, "a number of runs");
    let seed = top.count(&mut d, "seed", 0, u64::MAX, "a seed");

    // The base scenario, then the fixed overrides.
    let mut overrides = top.overrides(&mut d, "set");
    overrides.extend(extra.iter().cloned());
    let base = match top.get("base") {
        Some(Value::String(spec)) => {
            let candidate = dir.join(spec);
            let spec = if crate::presets::scenario(spec).is_none() && candidate.exists() {
                candidate.to_string_lossy().into_owned()
            } else {
                spec.clone()
            };
            Some(scenario::load(&spec, &overrides))
        }
        Some(Value::Table(t)) => {
            let text = toml::to_string(t).unwrap_or_default();
            Some(scenario::parse(
                &text,
                scenario::Origin::Preset("base"),
                dir,
                &overrides,
            ))
        }
        Some(other) => {
            d.error(
                "base",
                format!(
                    "expected a preset name, a scenario path or a table, found {}",
                    reader::type_name(other)
                ),
            );
            None
        }
        None => {
            d.error(
                "base",
                "missing; expected a preset name or the path of a scenario file",
            );
            None
        }
    };

    let mut metrics = Vec::new();
    if let Some(v) = top.get("metrics") {
        match v {
            Value::Array(items) => {
                for (i, item) in items.iter().enumerate() {
                    let path = format!("metrics[{i}]");
                    match item.as_str() {
                        Some(s) => metrics.extend(metric_name(&mut d, &path, s)),
                        None => d.error(path, "expected a metric name"),
                    }
                }
            }
            other => d.error(
                "metrics",
                format!(
                    "expected an array of metric names, found {}",
                    reader::type_name(other)
                ),
            ),
        }
    } else {
        metrics.extend(DEFAULT_METRICS);
    }

    let mut success = Vec::new();
    match top.get("success") {
        None => {}
        Some(Value::Table(t)) => {
            for (key, v) in t {
                let path = format!("success.{key}");
                if let Some(m) = metric_name(&mut d, &path, key)
                    && let Some(bound) =
                        reader::check_number(&mut d, &path, v, Rule::Finite, "an upper bound")
                {
                    success.push((m, bound));
                }
            }
        }
        Some(other) => d.error(
            "success",
            format!(
                "expected a table of metric = upper bound, found {}",
                reader::type_name(other)
            ),
        ),
    }

    let mut keep = top.section(&mut d, "keep");
    let keep_worst = keep.count(&mut d, "worst", 0, 1000, "a number of runs") as usize;
    let by = keep.string(
        &mut d,
        "by",
        Some(success.first().map_or("max_abs_ey_settled", |s| s.0)),
    );
    let keep_path = keep.key_path("by");
    let keep_by = by
        .and_then(|b| metric_name(&mut d, &keep_path, &b))
        .unwrap_or("max_abs_ey_settled");
    keep.finish(&mut d);

    let mut plot = top.section(&mut d, "plot");
    let default_plot = success
        .first()
        .map(|s| s.0)
        .or(metrics.first().copied())
        .unwrap_or("max_abs_ey_settled");
    let plot_path = plot.key_path("metric");
    let plot_metric = plot
        .string(&mut d, "metric", Some(default_plot))
        .and_then(|m| metric_name(&mut d, &plot_path, &m))
        .unwrap_or(default_plot);
    plot.finish(&mut d);

    let mut vary: Vec<Vary> = Vec::new();
    let mut entry_of: Vec<usize> = Vec::new();
    for (k, mut v) in top.tables(&mut d, "vary").into_iter().enumerate() {
        if let Some(entry) = read_vary(&mut v, &mut d) {
            // One entry per key: a key in two entries would take only the later value, and
            // runs.csv would show a value that was never applied. The same holds for two
            // spellings of one key (`[0]` and `[00]`) and for a table and a key inside it
            // (`controller` and `controller.k_e`): the later one replaces (part of) the other.
            for key in &entry.keys {
                let earlier = vary.iter().zip(&entry_of).find_map(|(e, j)| {
                    e.keys.iter().find_map(|other| {
                        reader::paths_overlap(other, key).map(|why| (j, other, why))
                    })
                });
                match earlier {
                    Some((j, other, _)) if other == key => d.error(
                        format!("vary[{k}]"),
                        format!(
                            "`{key}` is varied by vary[{j}] already: one entry per key (use `keys = [...]` in one entry to give several keys one value)"
                        ),
                    ),
                    Some((j, other, why)) => d.error(
                        format!("vary[{k}]"),
                        format!(
                            "`{key}` overlaps `{other}` of vary[{j}]: {why}, so each run would take one entry's value where runs.csv lists both; vary each value through one key of one entry"
                        ),
                    ),
                    None => {}
                }
            }
            vary.push(entry);
            entry_of.push(k);
        }
        v.finish(&mut d);
    }
    top.finish(&mut d);

    if !name.is_empty() && !scenario::is_folder_name(&name) {
        d.error("name", format!("= {name:?}: expected letters, digits, `-`, `_` and `.`, not starting with `.` (it names the output folder)"));
    }
    let has_axes = vary.iter().any(Vary::is_axis);
    if !runs_given && !has_axes {
        d.error(
            "runs",
            "missing; expected the number of runs (a campaign without grid axes needs it)",
        );
    }
    if runs == 0 {
        d.error("runs", "= 0: expected at least 1");
    }
    // Every problem of the file is reported at once: the base's own (located in the base's
    // file), the campaign file's, and the probes of its entries when the base is valid.
    let mut base_problems: Vec<Problem> = Vec::new();
    let base = match base {
        Some(Ok(loaded)) => Some(loaded.scenario),
        Some(Err(scenario::ScenarioError::Invalid { problems, .. })) => {
            base_problems = problems
                .into_iter()
                .map(|p| Problem {
                    message: format!("(in the base scenario) {}", p.message),
                    ..p
                })
                .collect();
            None
        }
        Some(Err(e)) if d.errors.is_empty() => return Err(CampaignError::Base(e)),
        Some(Err(e)) => {
            d.error("base", e.to_string());
            None
        }
        None => None,
    };
    let invalid = |d: Diagnostics, base_problems: Vec<Problem>| CampaignError::Invalid {
        origin: origin.into(),
        problems: d
            .errors
            .into_iter()
            .map(|mut p| {
                p.location =
                    reader::locate(text, &p.path).map(|(l, c)| format!("{origin}:{l}:{c}"));
                p
            })
            .chain(base_problems)
            .collect(),
    };
    let Some(base) = base else {
        return Err(invalid(d, base_problems));
    };
    // The base as a tree, and each varied key tried at its extreme values on it.
    let base_table: Table = toml::from_str(&base.to_toml()).map_err(|e| CampaignError::Syntax {
        origin: origin.into(),
        message: e.to_string(),
    })?;
    // Count the runs first: probing a sweep of too many runs would only waste time (every
    // probe is a full scenario check).
    let total = vary
        .iter()
        .filter_map(|v| match &v.dist {
            Dist::Axis(values) => Some(values.len() as f64),
            _ => None,
        })
        .product::<f64>()
        * runs as f64;
    if total > MAX_RUNS as f64 {
        d.error(
            "runs",
            format!("the campaign has {total:.3e} runs; at most {MAX_RUNS:.0e}"),
        );
        return Err(invalid(d, base_problems));
    }
    for (i, v) in vary.iter().enumerate() {
        let i = entry_of[i];
        for value in v.probe_values() {
            let mut t = base_table.clone();
            let mut dd = Diagnostics::default();
            for key in &v.keys {
                scenario::apply_override(
                    &mut t,
                    &Override {
                        path: key.clone(),
                        value: value.clone(),
                        text: format!("{key}={value}"),
                    },
                    &mut dd,
                );
            }
            let errors = match scenario::from_table(&t, dir) {
                Ok(_) => dd.errors,
                Err(mut e) => {
                    dd.errors.append(&mut e);
                    dd.errors
                }
            };
            if let Some(p) = errors.first() {
                let hint = if v.draws_fractions() {
                    " (this entry draws values between its bounds, fractions included; a key that takes whole numbers needs `values` or `choice`)"
                } else {
                    ""
                };
                d.error(
                    format!("vary[{i}]"),
                    format!(
                        "with {} = {value} the scenario is invalid: {}: {}{hint}",
                        v.name, p.path, p.message
                    ),
                );
                break;
            }
        }
    }
    if !d.errors.is_empty() {
        return Err(invalid(d, base_problems));
    }
    Ok(Campaign {
        name,
        description,
        base,
        base_table,
        runs,
        seed,
        metrics,
        success,
        keep_worst,
        keep_by,
        plot_metric,
        vary,
    })
}

impl Vary {
    /// Values that exercise the entry before any run: its extremes, and for the continuous
    /// distributions a value with a fractional part, which catches keys that take whole numbers
    /// only (a draw would be refused there in almost every run).
    fn probe_values(&self) -> Vec<Value> {
        // An irrational-looking fraction of the range: not a whole number for any sane bounds.
        const INSIDE: f64 = 0.3718;
        match &self.dist {
            Dist::Uniform { low, high } => vec![
                Value::Float(*low),
                Value::Float(*high),
                Value::Float(low + INSIDE * (high - low)),
            ],
            Dist::Normal {
                mean,
                sd,
                low,
                high,
            } => [*mean, *low, *high, (mean + INSIDE * sd).clamp(*low, *high)]
                .into_iter()
                .filter(|v| v.is_finite())
                .map(Value::Float)
                .collect(),
            Dist::Choice(values) | Dist::Axis(values) => values.clone(),
        }
    }

    /// True for the continuous distributions, whose draws have fractional parts.
    fn draws_fractions(&self) -> bool {
        matches!(self.dist, Dist::Uniform { .. } | Dist::Normal { .. })
    }
}

fn read_vary(v: &mut Section, d: &mut Diagnostics) -> Option<Vary> {
    let path = v.path().to_string();
    let mut keys = Vec::new();
    if let Some(k) = v.string(d, "key", Some("")).filter(|k| !k.is_empty()) {
        keys.push(k);
    }
    match v.get("keys") {
        Some(Value::Array(items)) => {
            for (i, item) in items.iter().enumerate() {
                match item.as_str() {
                    Some(s) => keys.push(s.to_string()),
                    None => d.error(format!("{path}.keys[{i}]"), "expected a key path string"),
                }
            }
        }
        Some(other) => d.error(
            format!("{path}.keys"),
            format!(
                "expected an array of key paths, found {}",
                reader::type_name(other)
            ),
        ),
        None => {}
    }
    if keys.is_empty() {
        d.error(
            &path,
            "give `key` (a scenario key path such as controller.k_e) or `keys`",
        );
    }
    if v.has("key") && v.has("keys") {
        d.error(
            &path,
            "give either `key` or `keys`, not both (`keys` ties several keys to one value)",
        );
    }
    for (i, key) in keys.iter().enumerate() {
        if let Err(why) = reader::check_path(key) {
            d.error(format!("{path}.keys[{i}]"), why);
        } else if keys[..i].contains(key) {
            d.error(
                format!("{path}.keys[{i}]"),
                format!("`{key}` is listed twice"),
            );
        } else if let Some(why) = keys[..i]
            .iter()
            .find_map(|other| reader::paths_overlap(other, key))
        {
            d.error(
                format!("{path}.keys[{i}]"),
                format!("{why}: each key of an entry must set a value of its own, or one replaces (part of) the other"),
            );
        }
    }
    let forms = ["uniform", "normal", "choice", "grid", "values"];
    let given: Vec<&str> = forms.iter().copied().filter(|f| v.has(f)).collect();
    for f in forms {
        v.get(f);
    }
    if given.len() != 1 {
        d.error(
            &path,
            format!(
                "give exactly one of uniform, normal, choice, grid, values (found {})",
                if given.is_empty() {
                    "none".into()
                } else {
                    given.join(", ")
                }
            ),
        );
        return None;
    }
    let dist = match given[0] {
        "uniform" => {
            let mut t = v.section(d, "uniform");
            let low = t.num(d, "low", None, Rule::Finite, "a number");
            let high = t.num(d, "high", None, Rule::Finite, "a number");
            t.finish(d);
            if low >= high {
                d.error(
                    format!("{path}.uniform"),
                    format!("low = {low} must be below high = {high}"),
                );
            }
            Dist::Uniform { low, high }
        }
        "normal" => {
            let mut t = v.section(d, "normal");
            let mean = t.num(d, "mean", None, Rule::Finite, "a number");
            let sd = t.num(d, "sd", None, Rule::Positive, "a standard deviation");
            let low = t.num(d, "low", Some(f64::NEG_INFINITY), Rule::Finite, "a number");
            let high = t.num(d, "high", Some(f64::INFINITY), Rule::Finite, "a number");
            t.finish(d);
            if low >= high {
                d.error(
                    format!("{path}.normal"),
                    format!("low = {low} must be below high = {high}"),
                );
            } else if (low - mean) / sd > 5.0 || (mean - high) / sd > 5.0 {
                d.error(format!("{path}.normal"), "the interval [low, high] lies more than 5 sd from the mean: draws would almost never fall in it");
            }
            Dist::Normal {
                mean,
                sd,
                low,
                high,
            }
        }
        "grid" => {
            let mut t = v.section(d, "grid");
            let low = t.num(d, "low", None, Rule::Finite, "a number");
            let high = t.num(d, "high", None, Rule::Finite, "a number");
            let n = t.count(d, "n", 0, 100_000, "a number of points");
            let log = t.boolean(d, "log", false);
            t.finish(d);
            if n < 2 {
                d.error(
                    format!("{path}.grid.n"),
                    format!("= {n}: expected at least 2 points"),
                );
                return None;
            }
            if log && (low <= 0.0 || high <= 0.0) {
                d.error(
                    format!("{path}.grid"),
                    "a log grid needs low > 0 and high > 0",
                );
                return None;
            }
            let values = (0..n)
                .map(|i| {
                    let f = i as f64 / (n - 1) as f64;
                    let x = if log {
                        low * libm::pow(high / low, f)
                    } else {
                        low + f * (high - low)
                    };
                    // Round away the last bits of the arithmetic so files show 0.3, not 0.30000000000000004.
                    Value::Float(format!("{x:.12e}").parse().unwrap_or(x))
                })
                .collect();
            Dist::Axis(values)
        }
        form => {
            let list = match v.get(if form == "choice" { "choice" } else { "values" }) {
                Some(Value::Array(items)) if !items.is_empty() => items.clone(),
                _ => {
                    d.error(
                        format!("{path}.{form}"),
                        "expected a non-empty array of values",
                    );
                    return None;
                }
            };
            if form == "choice" {
                Dist::Choice(list)
            } else {
                Dist::Axis(list)
            }
        }
    };
    Some(Vary {
        name: keys.first().cloned().unwrap_or_default(),
        keys,
        dist,
    })
}
