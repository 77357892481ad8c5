//! Several controllers on one scenario, side by side: what `mmauv compare` does.
//!
//! Each [`Entry`] is a full `[controller]` table with a `label`. [`substitute`] puts it into the
//! scenario in place of the scenario's own controller; the keys that belong to the vehicle and
//! the experiment rather than to the law (the point-mass servo `k_d`, `k_p`, `k_w`, `servo` and
//! the controller's `model_error`: [`crate::controllers::SHARED_KEYS`]) are carried over from
//! the scenario's controller unless the entry sets them. [`default_entries`] is the scenario's
//! own controller followed by every other closed-loop kind with its default gains.
//!
//! [`run`] runs each entry into `<out>/<label>/` (as `mmauv run` writes a run) and, with a
//! campaign, runs the campaign with that controller into `<out>/<label>-campaign/` (as `mmauv
//! campaign` writes one); then writes `compare.csv` and `compare.json` (one row per controller:
//! the metrics of [`COMPARED`], or over a campaign their p50, p95 and maximum with the success
//! rate and its 95% Wilson interval) and the overlay plots `compare-path`, `compare-errors` and
//! `compare-actuators` (the base scenario's runs, all controllers on one axis). The library never
//! prints: progress goes to the [`Progress`] the caller passes.

use std::io::Write;
use std::path::Path;
use std::sync::atomic::AtomicBool;

use serde::Serialize;
use toml::{Table, Value};

use crate::buffer::PlotBuffer;
use crate::campaign::{self, Aggregate, CampaignFailure, Progress, SuccessStats};
use crate::controllers;
use crate::input::reader;
use crate::metrics::{Metrics, Status, Summary};
use crate::outdir::{DirError, Holds, OutputDir};
use crate::report;
use crate::scenario::{self, Override, Scenario};

/// The metrics a comparison reports, in the order of `compare.csv`.
pub const COMPARED: [&str; 10] = [
    "max_abs_ex_settled",
    "max_abs_ey_settled",
    "rms_ex_settled",
    "rms_ey_settled",
    "int_f2",
    "travel_s",
    "int_abs_w1",
    "frac_s_saturated",
    "end_stop_contacts",
    "t_converged",
];

/// One controller of a comparison: a label and a full `[controller]` table.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// Names its row, its folder and its line in the plots.
    pub label: String,
    /// The `[controller]` table (with `kind`; without `label`).
    pub table: Table,
}

/// Why a comparison could not be made.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// Bad input: a controller table, a label, a compare file.
    #[error("{0}")]
    Input(String),
    /// Stopped by the caller's `stop` flag (Ctrl-C); the controllers done so far are written in
    /// their folders, `compare.csv` and `compare.json` are not.
    #[error(
        "interrupted: the comparison is not complete (compare.csv and compare.json are not written)"
    )]
    Interrupted,
    /// A campaign could not be run or written.
    #[error(transparent)]
    Campaign(#[from] CampaignFailure),
    /// A run could not be written.
    #[error(transparent)]
    Run(#[from] crate::RunError),
    /// An output could not be written.
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
    /// The output folder is refused or cannot be written.
    #[error(transparent)]
    Dir(#[from] DirError),
}

/// The files [`run`] writes in a comparison's folder beside the controllers' folders (and the
/// overlay plots, [`PLOT_FILES`]).
pub const OWN_FILES: [&str; 3] = ["compare.csv", "compare.json", "report.html"];

/// A label names its controller's folder (and `<label>-campaign/`) in the comparison's folder:
/// a folder name that is none of the comparison's own files, in any case (a case-insensitive
/// file system would take `Compare.csv` for `compare.csv`).
fn check_label(label: &str) -> Result<(), String> {
    if !scenario::is_folder_name(label) {
        return Err(format!(
            "label = {label:?}: expected letters, digits, `-`, `_` and `.`, not starting with `.` (it names a folder)"
        ));
    }
    if let Some(file) = OWN_FILES
        .iter()
        .chain(&PLOT_FILES)
        .find(|f| f.eq_ignore_ascii_case(label))
    {
        return Err(format!(
            "label = {label:?}: the comparison writes its own `{file}` beside the controllers' folders; choose another label"
        ));
    }
    Ok(())
}

/// Checks the labels of a comparison's entries together: each a valid label ([`Entry`]'s
/// readers check that one by one), none given twice, and none the `<label>-campaign` folder of
/// another.
pub fn check_labels(entries: &[Entry]) -> Result<(), CompareError> {
    for (i, e) in entries.iter().enumerate() {
        check_label(&e.label).map_err(CompareError::Input)?;
        if entries[..i].iter().any(|o| o.label == e.label) {
            return Err(CompareError::Input(format!(
                "label `{}` is given twice: give each controller its own label (label=...)",
                e.label
            )));
        }
        if let Some(o) = entries
            .iter()
            .find(|o| format!("{}-campaign", o.label) == e.label)
        {
            return Err(CompareError::Input(format!(
                "label `{}` is the name of controller `{}`'s campaign folder: choose another label",
                e.label, o.label
            )));
        }
    }
    Ok(())
}

impl Entry {
    /// An entry from a `[controller]` table that may carry its `label` (default: its kind).
    pub fn from_table(mut table: Table, what: &str) -> Result<Self, CompareError> {
        let kind = match table.get("kind") {
            Some(Value::String(k)) => k.clone(),
            Some(v) => {
                return Err(CompareError::Input(format!(
                    "{what}.kind: expected a controller kind, found {} {}",
                    reader::type_name(v),
                    reader::show(v)
                )));
            }
            None => {
                return Err(CompareError::Input(format!(
                    "{what}.kind: missing; expected one of {}",
                    controllers::names().join(", ")
                )));
            }
        };
        let label = match table.remove("label") {
            None => kind,
            Some(Value::String(s)) => s,
            Some(v) => {
                return Err(CompareError::Input(format!(
                    "{what}.label: expected a string, found {} {}",
                    reader::type_name(&v),
                    reader::show(&v)
                )));
            }
        };
        check_label(&label).map_err(|e| CompareError::Input(format!("{what}.{e}")))?;
        Ok(Entry { label, table })
    }

    /// An entry from the command line: a kind (`pid`), a kind with `key=value` settings
    /// (`pid,k_py=6,label=stiff`), or an inline TOML table (`{kind='pid', k_py=6}`).
    pub fn parse(spec: &str) -> Result<Self, CompareError> {
        let what = format!("--controller {spec}");
        let spec = spec.trim();
        if spec.starts_with('{') {
            let table: Table = toml::from_str(&format!("c = {spec}"))
                .ok()
                .and_then(|mut t: Table| match t.remove("c") {
                    Some(Value::Table(t)) => Some(t),
                    _ => None,
                })
                .ok_or_else(|| {
                    CompareError::Input(format!(
                        "{what}: not a valid TOML inline table, e.g. {{kind='pid', k_py=6.0}}"
                    ))
                })?;
            return Entry::from_table(table, &what);
        }
        let mut parts = split_top_level(spec).into_iter();
        let kind = parts.next().unwrap_or_default().trim();
        let mut table = Table::new();
        table.insert("kind".into(), Value::from(kind));
        let mut d = scenario::Diagnostics::default();
        for part in parts {
            let o: Override = part
                .parse()
                .map_err(|e| CompareError::Input(format!("{what}: {e}")))?;
            scenario::apply_override(&mut table, &o, &mut d);
        }
        if let Some(p) = d.errors.first() {
            return Err(CompareError::Input(format!(
                "{what}: {}: {}",
                p.path, p.message
            )));
        }
        Entry::from_table(table, &what)
    }
}

/// `text` split at the commas outside brackets, braces and quotes.
fn split_top_level(text: &str) -> Vec<&str> {
    let (mut depth, mut quote, mut start) = (0i32, None, 0);
    let mut out = Vec::new();
    for (i, c) in text.char_indices() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '\'' | '"') => quote = Some(c),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, ',') if depth == 0 => {
                out.push(&text[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(&text[start..]);
    out
}

/// Reads a compare file: `[[controller]]` tables, each a full `[controller]` table with a
/// `label`, and an optional `description`.
pub fn read_file(path: &Path) -> Result<Vec<Entry>, CompareError> {
    // A preset's name, or a file of another kind, is named as such.
    scenario::check_file_kind(path, scenario::InputKind::Compare).map_err(CompareError::Input)?;
    let origin = path.display().to_string();
    let text = crate::input::read_input_file(path)
        .map_err(|e| CompareError::Input(format!("cannot read compare file `{origin}`: {e}")))?;
    parse_file(&text, &origin)
}

/// Parses the text of a compare file from `origin`.
pub fn parse_file(text: &str, origin: &str) -> Result<Vec<Entry>, CompareError> {
    let mut root: Table = toml::from_str(text).map_err(|e| {
        CompareError::Input(format!(
            "{origin}: not valid TOML: {}",
            e.to_string().trim_end()
        ))
    })?;
    root.remove("description");
    let list = match root.remove("controller") {
        Some(Value::Array(items)) if !items.is_empty() => items,
        Some(v) if !matches!(v, Value::Array(_)) => {
            return Err(CompareError::Input(format!(
                "{origin}: controller: expected [[controller]] tables, found {}",
                reader::type_name(&v)
            )));
        }
        _ => {
            return Err(CompareError::Input(format!(
                "{origin}: controller: missing; expected [[controller]] tables, each a [controller] table with a label"
            )));
        }
    };
    if let Some(key) = root.keys().next() {
        return Err(CompareError::Input(format!(
            "{origin}: {key}: unknown key; a compare file has `description` and [[controller]] tables"
        )));
    }
    let entries = list
        .into_iter()
        .enumerate()
        .map(|(i, v)| match v {
            Value::Table(t) => Entry::from_table(t, &format!("{origin}: controller[{i}]")),
            other => Err(CompareError::Input(format!(
                "{origin}: controller[{i}]: expected a table, found {}",
                reader::type_name(&other)
            ))),
        })
        .collect::<Result<Vec<_>, _>>()?;
    check_labels(&entries).map_err(|e| CompareError::Input(format!("{origin}: {e}")))?;
    Ok(entries)
}

/// The scenario's own controller (labelled by its kind) and every other closed-loop kind with
/// its default gains.
pub fn default_entries(scenario: &Scenario) -> Vec<Entry> {
    let own = scenario.controller.kind();
    let mut out = vec![Entry {
        label: own.to_string(),
        table: controller_table(scenario),
    }];
    for kind in controllers::KINDS {
        if kind.closed_loop() && kind.name() != own {
            let mut table = Table::new();
            table.insert("kind".into(), Value::from(kind.name()));
            out.push(Entry {
                label: kind.name().to_string(),
                table,
            });
        }
    }
    out
}

fn scenario_table(scenario: &Scenario) -> Table {
    toml::from_str(&scenario.to_toml()).unwrap_or_default()
}

fn controller_table(scenario: &Scenario) -> Table {
    match scenario_table(scenario).remove("controller") {
        Some(Value::Table(t)) => t,
        _ => Table::new(),
    }
}

/// `scenario` with `entry`'s controller, the shared keys carried over; the resolved tree and
/// the scenario.
pub fn substitute(scenario: &Scenario, entry: &Entry) -> Result<(Table, Scenario), CompareError> {
    let mut root = scenario_table(scenario);
    let own = controller_table(scenario);
    let mut table = entry.table.clone();
    let kind = table
        .get("kind")
        .and_then(Value::as_str)
        .unwrap_or_default();
    if let Some(k) = controllers::find(kind) {
        for key in k.shared_keys() {
            if !table.contains_key(*key)
                && let Some(v) = own.get(*key)
            {
                table.insert((*key).to_string(), v.clone());
            }
        }
    }
    root.insert("controller".into(), Value::Table(table));
    match scenario::from_table(&root, Path::new(".")) {
        Ok((s, _)) => {
            let resolved = scenario_table(&s);
            Ok((resolved, s))
        }
        Err(problems) => Err(CompareError::Input(format!(
            "controller `{}` on scenario `{}`: {} problem{}:\n{}",
            entry.label,
            scenario.name,
            problems.len(),
            if problems.len() == 1 { "" } else { "s" },
            problems
                .iter()
                .map(|p| format!("  {}: {}", p.path, p.message))
                .collect::<Vec<_>>()
                .join("\n")
        ))),
    }
}

/// The warnings of each entry's scenario (a `controller.k_w` that makes the sampled servo
/// unstable, a paper servo on the first-principles plant, ...), prefixed by the entry's label;
/// entries that are invalid are left out (see [`substitute`] for their errors).
pub fn warnings(scenario: &Scenario, entries: &[Entry]) -> Vec<String> {
    let mut out = Vec::new();
    for e in entries {
        let Ok((table, _)) = substitute(scenario, e) else {
            continue;
        };
        if let Ok((_, ws)) = scenario::from_table(&table, Path::new(".")) {
            out.extend(ws.iter().map(|w| format!("controller `{}`: {w}", e.label)));
        }
    }
    out
}

/// The campaign `loaded` with its base replaced by `base` (its `set` overrides still applied)
/// and its name suffixed by `-<label>`.
pub fn campaign_on(
    loaded: &campaign::Loaded,
    base: &Table,
    label: &str,
) -> Result<campaign::Loaded, CompareError> {
    let mut table: Table =
        toml::from_str(&loaded.text).map_err(|e| CompareError::Input(format!("campaign: {e}")))?;
    table.insert("base".into(), Value::Table(base.clone()));
    let name = format!("{}-{label}", loaded.campaign.name);
    table.insert("name".into(), Value::from(name.clone()));
    let text = toml::to_string(&table).map_err(|e| CompareError::Input(e.to_string()))?;
    let campaign = campaign::spec::parse(&text, &name, Path::new("."), &[])
        .map_err(|e| CompareError::Input(format!("campaign with controller `{label}`: {e}")))?;
    let base_toml = campaign.base.to_toml();
    Ok(campaign::Loaded {
        campaign,
        text,
        base_toml,
    })
}

/// Options of [`run`].
#[derive(Clone, Debug)]
pub struct Options {
    /// Worker threads of the campaigns (`None`: one per core; at most
    /// [`campaign::max_threads`], checked before anything runs).
    pub threads: Option<usize>,
    /// Write plots.
    pub plots: bool,
    /// Write `report.html` (the comparison's, and each controller's run's and campaign's).
    pub report: bool,
    /// Write beside files mmauv did not write in the output folder (never over them).
    pub force: bool,
}

/// The overlay plots [`run`] writes.
pub const PLOT_FILES: [&str; 6] = [
    "compare-path.png",
    "compare-path.svg",
    "compare-errors.png",
    "compare-errors.svg",
    "compare-actuators.png",
    "compare-actuators.svg",
];

/// The figures of one controller over a campaign.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CampaignRow {
    /// Runs.
    pub runs: u64,
    /// Runs that reached their end.
    pub ok: u64,
    /// Runs that diverged.
    pub diverged: u64,
    /// The success criterion, count, rate and Wilson interval.
    pub success: SuccessStats,
    /// p50, p95 and maximum (and the rest of [`campaign::stats::MetricStats`]) of each metric of
    /// [`COMPARED`] over the runs that reached their end.
    pub metrics: std::collections::BTreeMap<String, campaign::stats::MetricStats>,
}

/// One controller's row.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    /// Its label.
    pub label: String,
    /// Its kind.
    pub kind: String,
    /// Its folder, relative to the comparison's.
    pub folder: String,
    /// Its resolved `[controller]` table, as TOML.
    pub controller: String,
    /// The base scenario's run.
    pub run: Summary,
    /// Over the campaign, when there is one.
    pub campaign: Option<CampaignRow>,
}

/// `compare.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    /// The scenario's name.
    pub scenario: String,
    /// The campaign's name, when there is one.
    pub campaign: Option<String>,
    /// The metrics compared.
    pub metrics: Vec<String>,
    /// One row per controller.
    pub controllers: Vec<Row>,
}

impl Comparison {
    /// The value of `metric` for `row`: the run's, or over a campaign its `stat` (`"p50"`,
    /// `"p95"`, `"max"`, `"mean"`).
    pub fn value(row: &Row, metric: &str, stat: &str) -> Option<f64> {
        match &row.campaign {
            None => row.run.metric(metric),
            Some(c) => c.metrics.get(metric).and_then(|s| match stat {
                "p50" => s.p50,
                "p95" => s.p95,
                "max" => s.max,
                "mean" => s.mean,
                "min" => s.min,
                "p5" => s.p5,
                _ => None,
            }),
        }
    }
}

/// Runs every entry on `scenario` (and over `campaign` when given) into `out`.
pub fn run(
    scenario: &Scenario,
    entries: &[Entry],
    campaign: Option<&campaign::Loaded>,
    out: &Path,
    opts: &Options,
    stop: &AtomicBool,
    progress: &dyn Progress,
) -> Result<Comparison, CompareError> {
    if entries.is_empty() {
        return Err(CompareError::Input("no controller to compare".into()));
    }
    // The campaigns' threads, checked before the first controller runs.
    campaign::check_threads(opts.threads)?;
    if opts.plots && !crate::HAS_PLOTS {
        return Err(CompareError::Input(
            "this build of mmauv has no plots (the `plots` feature is off); run without them"
                .into(),
        ));
    }
    check_labels(entries)?;
    // Every controller and every campaign is checked before anything runs or is written.
    let mut prepared = Vec::new();
    for e in entries {
        let (table, s) = substitute(scenario, e)?;
        let c = campaign
            .map(|c| campaign_on(c, &table, &e.label))
            .transpose()?;
        prepared.push((e, table, s, c));
    }
    // The folder is the comparison's ([`OutputDir`]): an earlier comparison there is replaced
    // whole, `compare.json` (which vouches for the rest) first.
    let mut names = OWN_FILES.to_vec();
    if opts.plots {
        names.extend(PLOT_FILES);
    }
    let campaign_folders: Vec<String> = entries
        .iter()
        .map(|e| format!("{}-campaign", e.label))
        .collect();
    names.extend(entries.iter().map(|e| e.label.as_str()));
    if campaign.is_some() {
        names.extend(campaign_folders.iter().map(String::as_str));
    }
    let mut dir = OutputDir::open(out, Holds::Comparison, opts.force, &names)?;
    dir.remove("compare.json")?;
    dir.remove_all_but(&[])?;
    let mut rows = Vec::new();
    let mut buffers = Vec::new();
    let mut played = Vec::new();
    if campaign.is_none() {
        progress.start(entries.len() as u64);
    }
    for (e, table, s, c) in &prepared {
        if stop.load(std::sync::atomic::Ordering::Relaxed) {
            return Err(CompareError::Interrupted);
        }
        let run_dir = dir.claim(&e.label)?;
        // With `force`, beside a user's files left in the controller's folder.
        let run_options = crate::RunOptions {
            outputs: crate::Outputs {
                plots: opts.plots,
                report: opts.report,
            },
            force: opts.force,
        };
        let result = crate::run_to_dir(s, &run_dir, run_options)?;
        if let Some(mut run) = result.report {
            run.id.clone_from(&e.label);
            run.label.clone_from(&e.label);
            played.push(run);
        }
        let mut rec = (Metrics::new(s), PlotBuffer::default());
        crate::sim::simulate(s, &mut rec).map_err(crate::RunError::from)?;
        buffers.push((e.label.clone(), rec.1));
        let campaign_row = match c {
            None => {
                progress.advance(1);
                None
            }
            Some(loaded) => {
                let copts = campaign::Options {
                    threads: opts.threads,
                    shard: [0, 1],
                    resume: false,
                    force: opts.force,
                    plots: opts.plots,
                    report: opts.report,
                    engine: campaign::Engine::default(),
                };
                let campaign_dir = dir.claim(&format!("{}-campaign", e.label))?;
                let ended = campaign::run(loaded, &campaign_dir, &copts, stop, progress)?;
                match ended {
                    campaign::Ended::Complete {
                        aggregate: Some(a),
                        ran,
                        fallback,
                        ..
                    } => {
                        if !fallback.is_empty() {
                            let n: u64 = fallback.values().sum();
                            progress.warning(&format!(
                                "controller `{}`: {n} of {ran} runs on the scalar path (the same results, slower): {}",
                                e.label,
                                campaign::fallback_note(&fallback)
                            ));
                        }
                        Some(campaign_row(&a))
                    }
                    _ => return Err(CompareError::Interrupted),
                }
            }
        };
        let controller = match table.get("controller") {
            Some(Value::Table(t)) => toml::to_string(t).unwrap_or_default(),
            _ => String::new(),
        };
        rows.push(Row {
            label: e.label.clone(),
            kind: s.controller.kind().to_string(),
            folder: e.label.clone(),
            controller,
            run: result.summary,
            campaign: campaign_row,
        });
    }
    if campaign.is_none() {
        progress.finish();
    }
    let comparison = Comparison {
        scenario: scenario.name.clone(),
        campaign: campaign.map(|c| c.campaign.name.clone()),
        metrics: COMPARED.iter().map(|m| m.to_string()).collect(),
        controllers: rows,
    };
    let mut images = Vec::new();
    #[cfg(feature = "plots")]
    if opts.plots {
        for name in PLOT_FILES {
            dir.claim(name)?;
        }
        images = report::Image::pngs(&plots(out, scenario, &buffers)?)?;
    }
    #[cfg(not(feature = "plots"))]
    let _ = (&buffers, &mut images);
    if opts.report {
        let (columns, cells) = csv_rows(&comparison);
        let table = report::Table {
            title: match &comparison.campaign {
                Some(c) => format!("Over the campaign {c} (compare.csv)"),
                None => "The controllers compared (compare.csv)".into(),
            },
            columns,
            rows: cells
                .into_iter()
                .map(|row| row.into_iter().map(cell).collect())
                .collect(),
            note: None,
            collapsed: false,
        };
        let title = format!("{}: controllers compared", scenario.name);
        let path = dir.claim("report.html")?;
        report::compare(&title, vec![table], images, played).write(&path)?;
    }
    write_outputs(&comparison, &mut dir)?;
    Ok(comparison)
}

fn campaign_row(a: &Aggregate) -> CampaignRow {
    CampaignRow {
        runs: a.runs,
        ok: a.ok,
        diverged: a.diverged,
        success: a.success.clone(),
        metrics: COMPARED
            .iter()
            .filter_map(|m| a.metrics.get(*m).map(|s| (m.to_string(), s.clone())))
            .collect(),
    }
}

/// The header and rows of `compare.csv`.
pub fn csv_rows(c: &Comparison) -> (Vec<String>, Vec<Vec<String>>) {
    let mut buf = ryu::Buffer::new();
    let mut num = |v: Option<f64>| v.map_or(String::new(), |x| buf.format(x).to_string());
    let campaign = c.campaign.is_some();
    let mut header: Vec<String> = vec!["label".into(), "kind".into()];
    if campaign {
        header.extend(
            [
                "runs",
                "ok",
                "diverged",
                "success",
                "success_rate",
                "success_ci95_low",
                "success_ci95_high",
            ]
            .map(String::from),
        );
        for m in COMPARED {
            for stat in ["p50", "p95", "max"] {
                header.push(format!("{m}_{stat}"));
            }
        }
    } else {
        header.push("status".into());
        header.extend(COMPARED.iter().map(|m| m.to_string()));
    }
    let rows = c
        .controllers
        .iter()
        .map(|r| {
            let mut f = vec![r.label.clone(), r.kind.clone()];
            match &r.campaign {
                Some(cr) => {
                    f.push(cr.runs.to_string());
                    f.push(cr.ok.to_string());
                    f.push(cr.diverged.to_string());
                    f.push(cr.success.count.to_string());
                    f.push(num(Some(cr.success.rate)));
                    f.push(num(cr.success.ci95.map(|c| c[0])));
                    f.push(num(cr.success.ci95.map(|c| c[1])));
                    for m in COMPARED {
                        for stat in ["p50", "p95", "max"] {
                            f.push(num(Comparison::value(r, m, stat)));
                        }
                    }
                }
                None => {
                    f.push(
                        match r.run.status {
                            Status::Ok => "ok",
                            Status::Diverged => "diverged",
                        }
                        .into(),
                    );
                    for m in COMPARED {
                        f.push(num(r.run.metric(m)));
                    }
                }
            }
            f
        })
        .collect();
    (header, rows)
}

/// A cell of the report's table from a cell of `compare.csv`: a number where it is one.
fn cell(text: String) -> serde_json::Value {
    match text.parse::<f64>() {
        Ok(x) if x.is_finite() => serde_json::json!(x),
        _ if text.is_empty() => serde_json::Value::Null,
        _ => serde_json::Value::String(text),
    }
}

/// `compare.csv`, then `compare.json`, last.
fn write_outputs(c: &Comparison, dir: &mut OutputDir) -> Result<(), CompareError> {
    let (header, rows) = csv_rows(c);
    dir.write("compare.csv", |f| {
        let mut w = std::io::BufWriter::new(f);
        writeln!(w, "{}", header.join(","))?;
        for r in &rows {
            writeln!(w, "{}", r.join(","))?;
        }
        w.flush()
    })?;
    let json = serde_json::to_string_pretty(c).map_err(|e| DirError::Io {
        path: dir.path().join("compare.json"),
        source: e.into(),
    })?;
    dir.write("compare.json", |f| {
        f.write_all(json.as_bytes())?;
        f.write_all(b"\n")
    })?;
    Ok(())
}

/// The overlay plots: `compare-path`, `compare-errors`, `compare-actuators`.
#[cfg(feature = "plots")]
pub fn plots(
    out: &Path,
    scenario: &Scenario,
    runs: &[(String, PlotBuffer)],
) -> Result<Vec<std::path::PathBuf>, crate::output::OutputError> {
    use crate::buffer::Channel;
    use crate::plot::colors::{BLUE, GREEN, GREY, ORANGE, PURPLE, SKY, VERMILLION};
    use crate::plot::{Figure, Panel, Series, save};
    const COLORS: [plotters::style::RGBColor; 6] = [BLUE, VERMILLION, GREEN, ORANGE, PURPLE, SKY];
    let color = |i: usize| COLORS[i % COLORS.len()];
    let name = &scenario.name;
    let time = "t (s)".to_string();
    let mut written = Vec::new();
    let mut path = vec![];
    if let Some((_, first)) = runs.first() {
        path.push(Series::dashed("desired q_d", GREY, first.desired_path()));
    }
    for (i, (label, b)) in runs.iter().enumerate() {
        path.push(Series::line(label, color(i), b.path()));
    }
    let fig = Figure {
        title: format!("{name}: trajectories of the controllers compared"),
        size: (1400, 800),
        panels: vec![Panel {
            x_label: "x (m)".into(),
            y_label: "y (m), up".into(),
            series: path,
            equal_aspect: true,
            ..Panel::default()
        }],
    };
    written.extend(save(&fig, out, "compare-path")?);
    let lines = |ch: Channel| -> Vec<Series> {
        runs.iter()
            .enumerate()
            .map(|(i, (label, b))| Series::line(label, color(i), b.points(ch)))
            .collect()
    };
    let fig = Figure {
        title: format!("{name}: tracking errors of the controllers compared"),
        size: (1400, 900),
        panels: vec![
            Panel {
                x_label: time.clone(),
                y_label: "x - x_d (m)".into(),
                series: lines(Channel::Ex),
                ..Panel::default()
            },
            Panel {
                x_label: time.clone(),
                y_label: "y - y_d (m)".into(),
                series: lines(Channel::Ey),
                ..Panel::default()
            },
        ],
    };
    written.extend(save(&fig, out, "compare-errors")?);
    let half = 0.5 * scenario.model.moving_mass.slot_length;
    let fig = Figure {
        title: format!("{name}: point mass and thrust of the controllers compared"),
        size: (1400, 1000),
        panels: vec![
            Panel {
                x_label: time.clone(),
                y_label: "offset s (m)".into(),
                series: lines(Channel::S),
                hlines: vec![
                    (half, "slot ends ±l/2".into()),
                    (-half, "slot ends ±l/2".into()),
                ],
                ..Panel::default()
            },
            Panel {
                x_label: time,
                y_label: "F applied (N)".into(),
                series: lines(Channel::F),
                ..Panel::default()
            },
        ],
    };
    written.extend(save(&fig, out, "compare-actuators")?);
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_split_at_top_level_commas_only() {
        assert_eq!(
            split_top_level("lqr,r=[1.0,300.0],model_error={m11=0.05,m22=0.0},label='a,b'"),
            [
                "lqr",
                "r=[1.0,300.0]",
                "model_error={m11=0.05,m22=0.0}",
                "label='a,b'"
            ]
        );
        assert_eq!(split_top_level("pid"), ["pid"]);
    }

    #[test]
    fn the_three_command_line_forms_make_the_same_entry() {
        let a = Entry::parse("pid,k_py=6.0,label=stiff").unwrap();
        let b = Entry::parse("{kind='pid', k_py=6.0, label='stiff'}").unwrap();
        assert_eq!(a, b);
        assert_eq!(a.label, "stiff");
        assert_eq!(a.table.get("k_py").and_then(Value::as_float), Some(6.0));
        assert!(!a.table.contains_key("label"));
        let c = Entry::parse("lqr,model_error.m11=0.05").unwrap();
        assert_eq!(c.label, "lqr");
        assert_eq!(c.table["model_error"]["m11"].as_float(), Some(0.05));
        for bad in ["{kind='pid'", "pid,=3", "{label='x'}", "pid,label=../up"] {
            assert!(Entry::parse(bad).is_err(), "{bad}");
        }
    }
}
