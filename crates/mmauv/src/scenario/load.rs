//! Loading a scenario: a preset or a file, `--set` overrides, every problem located in the
//! source.

use std::path::{Path, PathBuf};

use toml::{Table, Value};

use super::Scenario;
use crate::input::reader::{self, Diagnostics, Problem};
use crate::input::{Override, read_input_file};
use crate::presets;

/// Where a scenario's text came from.
#[derive(Clone, Debug, PartialEq)]
pub enum Origin {
    /// A file on disk.
    File(PathBuf),
    /// An embedded preset.
    Preset(&'static str),
    /// Text or a tree handed over by a caller rather than read from a file (the Python
    /// module's TOML strings and dicts), named as messages should show it: `<string>`,
    /// `<dict>`.
    Text(String),
}

impl std::fmt::Display for Origin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Origin::File(p) => write!(f, "{}", p.display()),
            Origin::Preset(name) => write!(f, "preset {name}"),
            Origin::Text(name) => write!(f, "{name}"),
        }
    }
}

/// Why a scenario could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// Neither a preset nor a readable file.
    #[error("{}", unreadable("scenario", path, source, &presets::scenario_names()))]
    Io {
        /// The path tried.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Not valid TOML.
    #[error("{origin}: not valid TOML: {message}")]
    Syntax {
        /// Where the text came from.
        origin: Origin,
        /// The parser's message, with line and column.
        message: String,
    },
    /// Valid TOML, but not a valid scenario.
    #[error("{origin}: {} problem{} found:\n{}", problems.len(), if problems.len() == 1 { "" } else { "s" }, list(problems))]
    Invalid {
        /// Where the text came from.
        origin: Origin,
        /// Every problem found.
        problems: Vec<Problem>,
    },
}

/// `; did you mean the preset `P`?` when `path` is not a file and looks like a misspelt preset
/// `P` (a preset of the other kind, named exactly, is [`unreadable`]'s to say).
pub fn preset_hint(path: &Path) -> String {
    let given = path.to_string_lossy();
    if path.exists() {
        return String::new();
    }
    let mut names = presets::scenario_names();
    names.extend(presets::campaign_names());
    reader::suggestion(&given, &names)
        .map(|s| format!("; did you mean the preset `{s}`?"))
        .unwrap_or_default()
}

/// The message for `path`, to be a `what` (`scenario` or `campaign`), that could not be read:
/// that it is a preset of the other kind, when it names one and no file; else the error with
/// [`preset_hint`] and the presets of the kind wanted.
pub fn unreadable(what: &str, path: &Path, source: &std::io::Error, presets: &[&str]) -> String {
    let given = path.to_string_lossy();
    let wanted = if what == "campaign" {
        InputKind::Campaign
    } else {
        InputKind::Scenario
    };
    match preset_kind(&given) {
        Some(kind) if kind != wanted && !path.exists() => wrong_preset(&given, wanted),
        _ => format!(
            "cannot read {what} `{}`: {source}{} ({}presets: {})",
            path.display(),
            preset_hint(path),
            if what == "campaign" { "campaign " } else { "" },
            presets.join(", ")
        ),
    }
}

/// The kinds of TOML input mmauv reads, each by its own command.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputKind {
    /// A scenario (`mmauv run`).
    Scenario,
    /// A campaign (`mmauv campaign`).
    Campaign,
    /// A tune file (`mmauv tune`).
    Tune,
    /// A compare file (`mmauv compare SCENARIO --controller FILE`).
    Compare,
}

impl InputKind {
    /// What `root` is by the keys only that kind has, and the key that tells: a campaign has
    /// `base` or `[[vary]]`, a tune file `[[gain]]`, `[objective]` or `campaign`, a compare file
    /// `[[controller]]` tables, a scenario one of its sections (`[simulation]`, `[vehicle]`,
    /// ..., `[controller]` a table). `None` when nothing tells (let the reader say what is
    /// missing).
    pub fn of(root: &Table) -> Option<(Self, &'static str)> {
        let has = |key: &'static str| root.contains_key(key).then_some(key);
        if let Some(key) = has("base").or_else(|| has("vary")) {
            return Some((InputKind::Campaign, key));
        }
        if let Some(key) = has("gain")
            .or_else(|| has("objective"))
            .or_else(|| has("campaign"))
        {
            return Some((InputKind::Tune, key));
        }
        if let Some(Value::Array(_)) = root.get("controller") {
            return Some((InputKind::Compare, "controller"));
        }
        let sections = [
            "simulation",
            "vehicle",
            "moving_mass",
            "thruster",
            "initial",
            "trajectory",
            "controller",
            "disturbance",
            "current",
        ];
        sections
            .into_iter()
            .find_map(has)
            .map(|key| (InputKind::Scenario, key))
    }

    /// Its name in messages: "a scenario", "a campaign", "a tune file", "a compare file".
    pub fn name(self) -> &'static str {
        match self {
            InputKind::Scenario => "a scenario",
            InputKind::Campaign => "a campaign",
            InputKind::Tune => "a tune file",
            InputKind::Compare => "a compare file",
        }
    }

    /// The command that takes the file `file` of this kind, `file` quoted for a POSIX shell.
    fn command(self, file: &str) -> String {
        let file = shell_quote(file);
        match self {
            InputKind::Scenario => format!("mmauv run {file}"),
            InputKind::Campaign => format!("mmauv campaign {file}"),
            InputKind::Tune => format!("mmauv tune {file}"),
            InputKind::Compare => format!("mmauv compare SCENARIO --controller {file}"),
        }
    }
}

/// `word` as one word for a POSIX shell: unchanged when it is safe, else in single quotes (for
/// the commands messages suggest).
pub fn shell_quote(word: &str) -> String {
    let safe = !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c));
    if safe {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

/// Which kind of preset `name` is, if it is one.
fn preset_kind(name: &str) -> Option<InputKind> {
    if presets::scenario(name).is_some() {
        Some(InputKind::Scenario)
    } else if presets::campaign(name).is_some() {
        Some(InputKind::Campaign)
    } else {
        None
    }
}

/// "`NAME` is a scenario preset, not a campaign: run it with `mmauv run NAME`" for a preset
/// `name` given where `expected` was wanted.
fn wrong_preset(name: &str, expected: InputKind) -> String {
    let kind = preset_kind(name).unwrap_or(InputKind::Scenario);
    format!(
        "`{name}` is {} preset, not {}: run it with `{}`",
        kind.name(),
        expected.name(),
        kind.command(name)
    )
}

/// For the readers of other kinds of input files (`mmauv tune`'s, `mmauv compare
/// --controller`'s): the message when `path` is no file but names a preset, or is a file of
/// another kind ([`kind_problem`]); `Ok` otherwise, for the reader to read it (and say what
/// else is wrong).
pub fn check_file_kind(path: &Path, expected: InputKind) -> Result<(), String> {
    if !path.exists() {
        return match preset_kind(&path.to_string_lossy()) {
            Some(_) => Err(wrong_preset(&path.to_string_lossy(), expected)),
            None => Ok(()),
        };
    }
    let Some(root) = read_input_file(path)
        .ok()
        .and_then(|text| Some((text.parse::<Table>().ok()?, text)))
    else {
        return Ok(());
    };
    let origin = Origin::File(path.to_path_buf());
    match kind_problem(&root.0, Some(&root.1), &origin, expected) {
        Some(p) => Err(ScenarioError::Invalid {
            origin,
            problems: vec![p],
        }
        .to_string()),
        None => Ok(()),
    }
}

/// The problem of a tree `root` (from `text`, when it has one, read from `origin`) that is of
/// another kind than `expected`: at the key that tells, what it is, what was expected and
/// the command that takes it. `None` when it is of the kind expected, or nothing tells.
pub fn kind_problem(
    root: &Table,
    text: Option<&str>,
    origin: &Origin,
    expected: InputKind,
) -> Option<Problem> {
    let (kind, key) = InputKind::of(root).filter(|(kind, _)| *kind != expected)?;
    let run = match origin {
        Origin::File(path) => format!(
            ": run it with `{}`",
            kind.command(&path.display().to_string())
        ),
        Origin::Preset(_) | Origin::Text(_) => String::new(),
    };
    let but = if expected == InputKind::Campaign && kind == InputKind::Scenario {
        ", or name it as a campaign's `base`"
    } else {
        ""
    };
    let shown = if matches!(root.get(key), Some(Value::Table(_))) {
        format!("[{key}]")
    } else if matches!(root.get(key), Some(Value::Array(a)) if a.iter().all(Value::is_table)) {
        format!("[[{key}]]")
    } else {
        format!("`{key}`")
    };
    Some(Problem {
        path: key.to_string(),
        message: format!(
            "this is {} (it has {shown}), not {}{run}{but}",
            kind.name(),
            expected.name()
        ),
        location: text
            .and_then(|text| reader::locate(text, key))
            .map(|(line, col)| format!("{}:{line}:{col}", located(origin))),
    })
}

/// How a location names `origin`: the file's path, the preset's or the text's name.
fn located(origin: &Origin) -> String {
    match origin {
        Origin::File(path) => path.display().to_string(),
        Origin::Preset(name) => name.to_string(),
        Origin::Text(name) => name.clone(),
    }
}

fn list(problems: &[Problem]) -> String {
    problems
        .iter()
        .map(|p| format!("  {p}"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// A loaded scenario with the warnings found on the way.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The scenario.
    pub scenario: Scenario,
    /// Problems that do not stop a run.
    pub warnings: Vec<Problem>,
    /// Where it came from.
    pub origin: Origin,
}

/// Loads `spec` (a preset name or a path to a TOML file) with `overrides` applied.
pub fn load(spec: &str, overrides: &[Override]) -> Result<Loaded, ScenarioError> {
    let (text, origin, base) = match presets::scenario(spec) {
        Some(preset) => (
            preset.toml.to_string(),
            Origin::Preset(preset.name),
            PathBuf::from("."),
        ),
        None => {
            let path = PathBuf::from(spec);
            let text = read_input_file(&path).map_err(|source| ScenarioError::Io {
                path: path.clone(),
                source,
            })?;
            let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
            (text, Origin::File(path), base)
        }
    };
    parse(&text, origin, &base, overrides)
}

/// Parses scenario `text` from `origin`; relative CSV paths are taken from `base`.
pub fn parse(
    text: &str,
    origin: Origin,
    base: &Path,
    overrides: &[Override],
) -> Result<Loaded, ScenarioError> {
    let root: Table = toml::from_str(text).map_err(|e| ScenarioError::Syntax {
        origin: origin.clone(),
        message: e.to_string().trim_end().to_string(),
    })?;
    resolve(root, Some(text), origin, base, overrides)
}

/// [`parse`] for a tree a caller built rather than text (the Python module's dicts): the same
/// overrides, checks and messages, but problems are located only when an override set their
/// key (a tree has no lines to point at).
pub fn parse_table(
    root: Table,
    origin: Origin,
    base: &Path,
    overrides: &[Override],
) -> Result<Loaded, ScenarioError> {
    resolve(root, None, origin, base, overrides)
}

/// Applies `overrides` to `root`, reads and validates it, and locates every problem: at its
/// override, or else at its line in `text` when there is one.
fn resolve(
    mut root: Table,
    text: Option<&str>,
    origin: Origin,
    base: &Path,
    overrides: &[Override],
) -> Result<Loaded, ScenarioError> {
    if let Some(p) = kind_problem(&root, text, &origin, InputKind::Scenario) {
        return Err(ScenarioError::Invalid {
            origin,
            problems: vec![p],
        });
    }
    let mut d = Diagnostics::default();
    // An override that changes a table's kind (`trajectory.kind`, `controller.kind`) starts the
    // table afresh: the base's other keys there belong to the kind it replaces. Such overrides
    // go first, so that keys set for the new kind are kept, in any order on the command line.
    let changes_kind = |o: &Override| {
        KIND_TABLES.iter().any(|t| {
            o.path == format!("{t}.kind")
                && root
                    .get(*t)
                    .and_then(|v| v.get("kind"))
                    .is_none_or(|k| *k != o.value)
        })
    };
    let (kinds, rest): (Vec<&Override>, Vec<&Override>) =
        overrides.iter().partition(|o| changes_kind(o));
    for o in &kinds {
        if let Some((table, _)) = o.path.split_once('.') {
            root.insert(table.to_string(), Value::Table(Table::new()));
        }
    }
    for o in kinds.iter().chain(&rest) {
        apply_override(&mut root, o, &mut d);
    }
    let checked = from_table(&root, base);
    let (scenario, warnings) = match checked {
        Ok((scenario, warnings)) => (Some(scenario), warnings),
        Err(errors) => {
            d.errors.extend(errors);
            (None, Vec::new())
        }
    };
    d.warnings.extend(warnings);
    let locate = |mut p: Problem| {
        // A key of a table whose kind an override changed is that override's doing.
        let by_kind = || {
            kinds.iter().rev().find(|o| {
                o.path
                    .split_once('.')
                    .is_some_and(|(table, _)| p.path.starts_with(&format!("{table}.")))
            })
        };
        let set = overrides
            .iter()
            .rev()
            .find(|o| covers(&o.path, &p.path))
            .or_else(|| by_kind().copied());
        p.location = match set {
            Some(o) => Some(format!("--set {}", o.text)),
            None => text
                .and_then(|text| reader::locate(text, &p.path))
                .map(|(line, col)| format!("{}:{line}:{col}", located(&origin))),
        };
        p
    };
    match scenario {
        Some(scenario) if d.errors.is_empty() => {
            let warnings = d.warnings.into_iter().map(locate).collect();
            Ok(Loaded {
                scenario,
                warnings,
                origin,
            })
        }
        _ => {
            let problems = d.errors.into_iter().map(locate).collect();
            Err(ScenarioError::Invalid { origin, problems })
        }
    }
}

/// The tables whose keys depend on their `kind`.
const KIND_TABLES: [&str; 2] = ["trajectory", "controller"];

/// Reads and validates a parsed scenario tree: the scenario and its warnings, or every error.
/// Problems carry key paths but no locations (see [`parse`] for those). Relative CSV paths are
/// taken from `base`.
pub fn from_table(root: &Table, base: &Path) -> Result<(Scenario, Vec<Problem>), Vec<Problem>> {
    let mut d = Diagnostics::default();
    let scenario = super::read::read(root, base, &mut d);
    match scenario {
        Some(scenario) if d.errors.is_empty() => {
            super::validate::validate(&scenario, &mut d);
            if d.errors.is_empty() {
                Ok((scenario, d.warnings))
            } else {
                Err(d.errors)
            }
        }
        _ => Err(d.errors),
    }
}

/// True when a problem at `problem` concerns the key set by an override at `set`.
fn covers(set: &str, problem: &str) -> bool {
    problem == set
        || problem
            .strip_prefix(set)
            .is_some_and(|rest| rest.starts_with('.') || rest.starts_with('['))
}

/// The most parts a key path may have: the deepest scenario key (`disturbance.surge[0].phase`)
/// has four. Deeper paths are refused before the recursive walk below, which would otherwise
/// overflow the stack at some ten thousand parts.
pub const MAX_PATH_PARTS: usize = 16;

/// Puts an override's value into the tree, creating tables on the way.
pub fn apply_override(root: &mut Table, o: &Override, d: &mut Diagnostics) {
    let parts = reader::split_path(&o.path);
    let set = if parts.len() > MAX_PATH_PARTS {
        Err(format!(
            "a key path of {} parts is deeper than any scenario key (at most {MAX_PATH_PARTS})",
            parts.len()
        ))
    } else {
        set_in_table(root, &parts, o.value.clone())
    };
    if let Err(why) = set {
        d.errors.push(Problem {
            path: o.path.clone(),
            message: why,
            location: Some(format!("--set {}", o.text)),
        });
    }
}

fn set_in_table(table: &mut Table, parts: &[reader::PathPart], value: Value) -> Result<(), String> {
    let Some((reader::PathPart::Key(key), rest)) = parts.split_first() else {
        return Err("expected a key path such as controller.k_e".into());
    };
    if rest.is_empty() {
        table.insert(key.to_string(), value);
        return Ok(());
    }
    if let (Some(reader::PathPart::Index(i)), false) = (rest.first(), table.contains_key(*key)) {
        return Err(format!("`{key}` is not set, so it has no item [{i}]"));
    }
    let slot = table
        .entry(key.to_string())
        .or_insert_with(|| Value::Table(Table::new()));
    set_in_value(slot, rest, value)
}

fn set_in_value(slot: &mut Value, parts: &[reader::PathPart], value: Value) -> Result<(), String> {
    match (parts.first(), slot) {
        (None, slot) => {
            *slot = value;
            Ok(())
        }
        (Some(reader::PathPart::Key(_)), Value::Table(t)) => set_in_table(t, parts, value),
        (Some(reader::PathPart::Index(i)), Value::Array(items)) => {
            let n = items.len();
            let item = items
                .get_mut(*i)
                .ok_or_else(|| format!("index [{i}] is out of range: the array has {n} items"))?;
            set_in_value(item, &parts[1..], value)
        }
        (Some(_), other) => Err(format!("cannot go into {} here", reader::type_name(other))),
    }
}
