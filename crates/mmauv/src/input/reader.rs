//! A checked walk over a parsed TOML tree that collects every problem of a file at once.
//!
//! serde's derive stops at the first error and cannot say "did you mean"; this walker reads each
//! key by name, checks its type and range, remembers which keys it asked for, and at the end of a
//! table reports every key nobody asked for (what `deny_unknown_fields` does, with a
//! suggestion). Problems carry the key path (`controller.k_e`, `disturbance.surge[1].omega`);
//! [`locate`] turns a path into a line and column of the source.

use std::fmt;

use toml::{Table, Value};

use super::Override;

/// One problem found in a scenario or campaign file.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// Key path, e.g. `controller.k_e` or `disturbance.surge[0].omega`.
    pub path: String,
    /// What is wrong and what is allowed.
    pub message: String,
    /// Where the key is: `file:line:column`, `--set`, or nothing when unknown.
    pub location: Option<String>,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.location {
            Some(loc) => write!(f, "{loc}: {}: {}", self.path, self.message),
            None => write!(f, "{}: {}", self.path, self.message),
        }
    }
}

/// Errors and warnings collected while reading.
#[derive(Clone, Debug, Default)]
pub struct Diagnostics {
    /// Problems that make the file unusable.
    pub errors: Vec<Problem>,
    /// Problems worth knowing about that do not stop a run.
    pub warnings: Vec<Problem>,
}

impl Diagnostics {
    /// Records an error at `path`.
    pub fn error(&mut self, path: impl Into<String>, message: impl Into<String>) {
        self.errors.push(Problem {
            path: path.into(),
            message: message.into(),
            location: None,
        });
    }

    /// Records a warning at `path`.
    pub fn warn(&mut self, path: impl Into<String>, message: impl Into<String>) {
        self.warnings.push(Problem {
            path: path.into(),
            message: message.into(),
            location: None,
        });
    }
}

/// A numeric key as its reader declares it: its name and what it is, the unit last (`"the
/// slot length, m"`, [`unit_of`]). The reader's messages say `what`; an axis label takes the
/// unit from the same declaration ([`meaning`]), without reading anything.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Key {
    /// The key, in its table.
    pub name: &'static str,
    /// What it is.
    pub what: &'static str,
}

impl Key {
    /// The key `name`, which is `what`.
    pub const fn new(name: &'static str, what: &'static str) -> Self {
        Key { name, what }
    }
}

/// What the key called `name` among `keys` is.
pub fn meaning(keys: &[Key], name: &str) -> Option<&'static str> {
    keys.iter().find(|k| k.name == name).map(|k| k.what)
}

/// The unit at the end of a key's description, `"the slot length, m"` -> `"m"`: the text after
/// the last comma when it is made of SI unit symbols (`kg`, `m`, `s`, `N`, `rad`, powers and
/// `/`); `None` for a description without one ("a restitution coefficient").
pub fn unit_of(what: &str) -> Option<&str> {
    let (_, unit) = what.rsplit_once(", ")?;
    let symbols = ["kg", "rad", "m", "s", "N", "1"];
    let ok = unit.split([' ', '/']).all(|factor| {
        let base = factor.split('^').next().unwrap_or("");
        let power = factor.split_once('^').map_or("", |(_, p)| p);
        symbols.contains(&base) && power.chars().all(|c| c.is_ascii_digit() || c == '-')
    });
    ok.then_some(unit)
}

/// What a number must satisfy besides being finite.
#[derive(Clone, Copy, Debug)]
pub enum Rule {
    /// Any finite number.
    Finite,
    /// `> 0`.
    Positive,
    /// `>= 0`.
    NonNegative,
    /// `lo <= x <= hi`.
    Between(f64, f64),
    /// `lo < x < hi`.
    Inside(f64, f64),
}

impl Rule {
    fn check(self, x: f64) -> Result<(), String> {
        let ok = match self {
            Rule::Finite => true,
            Rule::Positive => x > 0.0,
            Rule::NonNegative => x >= 0.0,
            Rule::Between(lo, hi) => (lo..=hi).contains(&x),
            Rule::Inside(lo, hi) => x > lo && x < hi,
        };
        if ok { Ok(()) } else { Err(self.describe()) }
    }

    fn describe(self) -> String {
        match self {
            Rule::Finite => "a finite number".into(),
            Rule::Positive => "a number > 0".into(),
            Rule::NonNegative => "a number >= 0".into(),
            Rule::Between(lo, hi) => format!("a number in [{lo}, {hi}]"),
            Rule::Inside(lo, hi) => format!("a number in ({lo}, {hi})"),
        }
    }
}

/// The TOML type name of a value, for messages.
pub fn type_name(v: &Value) -> &'static str {
    match v {
        Value::String(_) => "a string",
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a float",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a date-time",
        Value::Array(_) => "an array",
        Value::Table(_) => "a table",
    }
}

/// A short rendering of a value for messages.
pub fn show(v: &Value) -> String {
    let s = match v {
        Value::String(s) => format!("{s:?}"),
        Value::Table(_) => "{...}".into(),
        other => other.to_string(),
    };
    if s.len() > 60 {
        format!("{}...", &s[..s.floor_char_boundary(57)])
    } else {
        s
    }
}

/// A number from a TOML value: floats and integers both count.
fn as_number(v: &Value) -> Option<f64> {
    match v {
        Value::Float(x) => Some(*x),
        Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// The number `v` when it is one, finite and within `rule` (what [`check_number`] accepts),
/// without a word about it otherwise.
fn valid_number(v: &Value, rule: Rule) -> Option<f64> {
    as_number(v).filter(|x| x.is_finite() && rule.check(*x).is_ok())
}

/// Checks a number against [`Rule`], recording an error at `path`. Returns it when valid.
pub fn check_number(
    d: &mut Diagnostics,
    path: &str,
    v: &Value,
    rule: Rule,
    what: &str,
) -> Option<f64> {
    let Some(x) = as_number(v) else {
        d.error(
            path,
            format!("expected {what}, found {} {}", type_name(v), show(v)),
        );
        return None;
    };
    if !x.is_finite() {
        d.error(
            path,
            format!("= {x}: expected {what}, and it must be finite"),
        );
        return None;
    }
    match rule.check(x) {
        Ok(()) => Some(x),
        Err(allowed) => {
            d.error(path, format!("= {x}: expected {what}: {allowed}"));
            None
        }
    }
}

/// One table of the file being read.
pub struct Section<'a> {
    path: String,
    table: Option<&'a Table>,
    known: Vec<&'static str>,
    accepted_all: bool,
}

impl<'a> Section<'a> {
    /// The top-level table.
    pub fn root(table: &'a Table) -> Self {
        Section {
            path: String::new(),
            table: Some(table),
            known: Vec::new(),
            accepted_all: false,
        }
    }

    /// A section at `path` that may be missing.
    pub fn new(path: String, table: Option<&'a Table>) -> Self {
        Section {
            path,
            table,
            known: Vec::new(),
            accepted_all: false,
        }
    }

    /// The path of `key` in this section.
    pub fn key_path(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        }
    }

    /// This section's own path.
    pub fn path(&self) -> &str {
        &self.path
    }

    /// True when `key` is present.
    pub fn has(&self, key: &str) -> bool {
        self.table.is_some_and(|t| t.contains_key(key))
    }

    /// The raw value of `key`, marking the key as known.
    pub fn get(&mut self, key: &'static str) -> Option<&'a Value> {
        self.known.push(key);
        self.table.and_then(|t| t.get(key))
    }

    /// A required-or-defaulted number declared as `key`: [`Section::num`] with its name and
    /// what it is.
    pub fn number(
        &mut self,
        d: &mut Diagnostics,
        key: Key,
        default: Option<f64>,
        rule: Rule,
    ) -> f64 {
        self.num(d, key.name, default, rule, key.what)
    }

    /// A required-or-defaulted number. On error, records it and returns NaN (the scenario is
    /// rejected anyway).
    pub fn num(
        &mut self,
        d: &mut Diagnostics,
        key: &'static str,
        default: Option<f64>,
        rule: Rule,
        what: &str,
    ) -> f64 {
        match self.get(key) {
            Some(v) => valid_number(v, rule).unwrap_or_else(|| {
                check_number(d, &self.key_path(key), v, rule, what);
                f64::NAN
            }),
            None => default.unwrap_or_else(|| {
                d.error(self.key_path(key), format!("missing; expected {what}"));
                f64::NAN
            }),
        }
    }

    /// A whole number in `[0, max]` with a default (floats with no fraction are accepted, so that
    /// sweeps that write `3.0` work).
    pub fn count(
        &mut self,
        d: &mut Diagnostics,
        key: &'static str,
        default: u64,
        max: u64,
        what: &str,
    ) -> u64 {
        let Some(v) = self.get(key) else {
            return default;
        };
        let n = match v {
            Value::Integer(i) => u64::try_from(*i).ok(),
            Value::Float(x) if x.fract() == 0.0 && *x >= 0.0 && *x <= max as f64 => Some(*x as u64),
            _ => None,
        };
        match n {
            Some(n) if n <= max => n,
            _ => {
                d.error(
                    self.key_path(key),
                    format!(
                        "= {}: expected {what}, a whole number in [0, {max}]",
                        show(v)
                    ),
                );
                default
            }
        }
    }

    /// A boolean with a default.
    pub fn boolean(&mut self, d: &mut Diagnostics, key: &'static str, default: bool) -> bool {
        match self.get(key) {
            None => default,
            Some(Value::Boolean(b)) => *b,
            Some(v) => {
                d.error(
                    self.key_path(key),
                    format!("expected true or false, found {} {}", type_name(v), show(v)),
                );
                default
            }
        }
    }

    /// A string, required when `default` is `None`.
    pub fn string(
        &mut self,
        d: &mut Diagnostics,
        key: &'static str,
        default: Option<&str>,
    ) -> Option<String> {
        match self.get(key) {
            None => {
                if default.is_none() {
                    d.error(self.key_path(key), "missing; expected a string");
                }
                default.map(str::to_string)
            }
            Some(Value::String(s)) => Some(s.clone()),
            Some(v) => {
                d.error(
                    self.key_path(key),
                    format!("expected a string, found {} {}", type_name(v), show(v)),
                );
                None
            }
        }
    }

    /// An optional array of `KEY=VALUE` override strings (the `set` of a campaign or tune file);
    /// each bad element is reported at its index.
    pub fn overrides(&mut self, d: &mut Diagnostics, key: &'static str) -> Vec<Override> {
        let path = self.key_path(key);
        let mut overrides = Vec::new();
        match self.get(key) {
            None => {}
            Some(Value::Array(items)) => {
                for (i, item) in items.iter().enumerate() {
                    match item.as_str().map(str::parse::<Override>) {
                        Some(Ok(o)) => overrides.push(o),
                        Some(Err(e)) => d.error(format!("{path}[{i}]"), e),
                        None => d.error(format!("{path}[{i}]"), "expected a string KEY=VALUE"),
                    }
                }
            }
            Some(other) => d.error(
                path,
                format!(
                    "expected an array of KEY=VALUE strings, found {}",
                    type_name(other)
                ),
            ),
        }
        overrides
    }

    /// One of the names in `choices`, with a suggestion when it is none of them.
    pub fn choice(
        &mut self,
        d: &mut Diagnostics,
        key: &'static str,
        default: Option<&'static str>,
        choices: &[&'static str],
    ) -> Option<&'static str> {
        let given = self.string(d, key, default)?;
        match choices.iter().find(|c| **c == given) {
            Some(c) => Some(c),
            None => {
                let list = choices
                    .iter()
                    .map(|c| format!("`{c}`"))
                    .collect::<Vec<_>>()
                    .join(", ");
                let hint = suggestion(&given, choices)
                    .map(|s| format!("; did you mean `{s}`?"))
                    .unwrap_or_default();
                d.error(
                    self.key_path(key),
                    format!("= {given:?}: expected one of {list}{hint}"),
                );
                None
            }
        }
    }

    /// A sub-table, which may be missing (then it reads as empty).
    pub fn section(&mut self, d: &mut Diagnostics, key: &'static str) -> Section<'a> {
        let path = self.key_path(key);
        match self.get(key) {
            None => Section::new(path, None),
            Some(Value::Table(t)) => Section::new(path, Some(t)),
            Some(v) => {
                d.error(
                    &path,
                    format!("expected a table, found {} {}", type_name(v), show(v)),
                );
                Section::new(path, None)
            }
        }
    }

    /// An array of tables (e.g. disturbance terms); missing reads as empty.
    pub fn tables(&mut self, d: &mut Diagnostics, key: &'static str) -> Vec<Section<'a>> {
        let path = self.key_path(key);
        match self.get(key) {
            None => Vec::new(),
            Some(Value::Array(items)) => items
                .iter()
                .enumerate()
                .filter_map(|(i, item)| {
                    let item_path = format!("{path}[{i}]");
                    match item {
                        Value::Table(t) => Some(Section::new(item_path, Some(t))),
                        v => {
                            d.error(
                                item_path,
                                format!("expected a table, found {} {}", type_name(v), show(v)),
                            );
                            None
                        }
                    }
                })
                .collect(),
            Some(v) => {
                d.error(
                    path,
                    format!(
                        "expected an array of tables, found {} {}",
                        type_name(v),
                        show(v)
                    ),
                );
                Vec::new()
            }
        }
    }

    /// An array of exactly `N` numbers, each checked against `rule`.
    pub fn numbers<const N: usize>(
        &mut self,
        d: &mut Diagnostics,
        key: &'static str,
        default: Option<[f64; N]>,
        rule: Rule,
        what: &str,
    ) -> [f64; N] {
        let path = self.key_path(key);
        match self.get(key) {
            None => default.unwrap_or_else(|| {
                d.error(path, format!("missing; expected {N} numbers ({what})"));
                [f64::NAN; N]
            }),
            Some(v) => read_row(d, &path, v, rule, what).unwrap_or([f64::NAN; N]),
        }
    }

    /// Marks every key of the table as known (when the table belongs to something that could
    /// not be read, so that its keys are not also reported as unknown).
    pub fn accept_all(&mut self) {
        self.accepted_all = true;
    }

    /// Reports every key of the table that nobody asked for.
    pub fn finish(self, d: &mut Diagnostics) {
        let Some(table) = self.table.filter(|_| !self.accepted_all) else {
            return;
        };
        for key in table.keys() {
            if self.known.contains(&key.as_str()) {
                continue;
            }
            let hint = match suggestion(key, &self.known) {
                Some(s) => format!("did you mean `{s}`?"),
                None if self.known.is_empty() => "this table takes no keys".to_string(),
                None => format!("known keys here: {}", self.known.join(", ")),
            };
            d.error(self.key_path(key), format!("unknown key; {hint}"));
        }
    }
}

/// An array of exactly `N` numbers at `path`.
pub fn read_row<const N: usize>(
    d: &mut Diagnostics,
    path: &str,
    v: &Value,
    rule: Rule,
    what: &str,
) -> Option<[f64; N]> {
    let Value::Array(items) = v else {
        d.error(
            path,
            format!(
                "expected an array of {N} numbers ({what}), found {} {}",
                type_name(v),
                show(v)
            ),
        );
        return None;
    };
    if items.len() != N {
        d.error(
            path,
            format!("expected {N} numbers ({what}), found {}", items.len()),
        );
        return None;
    }
    let mut out = [0.0; N];
    let mut ok = true;
    for (i, item) in items.iter().enumerate() {
        match check_number(d, &format!("{path}[{i}]"), item, rule, "a number") {
            Some(x) => out[i] = x,
            None => ok = false,
        }
    }
    ok.then_some(out)
}

/// The closest of `candidates` to `given`, if close enough to be a likely typo: within an edit
/// distance of a third of its length (at least 1), or very similar by Jaro-Winkler.
pub fn suggestion<'c>(given: &str, candidates: &[&'c str]) -> Option<&'c str> {
    let limit = (given.chars().count() / 3).max(1);
    candidates
        .iter()
        .map(|c| {
            (
                strsim::levenshtein(given, c),
                strsim::jaro_winkler(given, c),
                *c,
            )
        })
        .filter(|(d, jw, _)| *d <= limit || *jw > 0.85)
        .min_by(|a, b| a.0.cmp(&b.0).then(b.1.total_cmp(&a.1)))
        .map(|(_, _, c)| c)
}

/// The 1-based line and column of the key at `path` (`a.b[2].c`) in TOML `source`, if found.
pub fn locate(source: &str, path: &str) -> Option<(usize, usize)> {
    use toml::de::{DeTable, DeValue};
    let root = DeTable::parse(source).ok()?;
    let mut table = root.get_ref();
    let mut span = None;
    let mut value: Option<&DeValue> = None;
    for part in split_path(path) {
        match part {
            PathPart::Key(k) => {
                let t = match value {
                    None => table,
                    Some(DeValue::Table(t)) => t,
                    Some(_) => return None,
                };
                let (key, v) = t.iter().find(|(key, _)| key.get_ref().as_ref() == k)?;
                span = Some(key.span());
                value = Some(v.get_ref());
                if let DeValue::Table(t) = v.get_ref() {
                    table = t;
                }
            }
            PathPart::Index(i) => {
                let Some(DeValue::Array(items)) = value else {
                    return None;
                };
                let item = items.get(i)?;
                span = Some(item.span());
                value = Some(item.get_ref());
            }
        }
    }
    let offset = span?.start;
    let before = &source[..offset.min(source.len())];
    let line = before.matches('\n').count() + 1;
    let col = before
        .rfind('\n')
        .map_or(before.len(), |nl| before.len() - nl - 1)
        + 1;
    Some((line, col))
}

/// Checks the form of a key path such as `controller.k_e` or `disturbance.surge[0].phase`:
/// names of letters, digits, `_` and `-` separated by single dots, each optionally followed by
/// `[N]` indices. Says what is wrong otherwise (an empty part, a stray bracket).
pub fn check_path(path: &str) -> Result<(), String> {
    if path.is_empty() {
        return Err("the key path is empty".into());
    }
    for (k, segment) in path.split('.').enumerate() {
        if segment.is_empty() {
            let where_ = if k == 0 {
                "a leading dot".to_string()
            } else if path.ends_with('.') && k == path.split('.').count() - 1 {
                "a trailing dot".to_string()
            } else {
                "two dots in a row".to_string()
            };
            return Err(format!(
                "key path `{path}` has {where_}: expected names separated by single dots, e.g. controller.k_e"
            ));
        }
        let (name, mut rest) = match segment.find('[') {
            Some(i) => (&segment[..i], &segment[i..]),
            None => (segment, ""),
        };
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            return Err(format!(
                "key path `{path}`: `{segment}` is not a key name (letters, digits, `_` and `-`, then optional [N] indices)"
            ));
        }
        while !rest.is_empty() {
            let ok = rest
                .strip_prefix('[')
                .and_then(|r| r.split_once(']'))
                .filter(|(n, _)| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()));
            match ok {
                Some((_, after)) => rest = after,
                None => {
                    return Err(format!(
                        "key path `{path}`: `{segment}` has a malformed index; expected [N] with N a whole number"
                    ));
                }
            }
        }
    }
    Ok(())
}

/// One component of a key path.
#[derive(Clone, Debug, PartialEq)]
pub enum PathPart<'p> {
    /// A table key.
    Key(&'p str),
    /// An array index.
    Index(usize),
}

/// Splits `a.b[2].c` into its parts; a malformed index reads as a key.
pub fn split_path(path: &str) -> Vec<PathPart<'_>> {
    let mut parts = Vec::new();
    for segment in path.split('.') {
        let (name, mut rest) = match segment.find('[') {
            Some(i) => (&segment[..i], &segment[i..]),
            None => (segment, ""),
        };
        if !name.is_empty() {
            parts.push(PathPart::Key(name));
        }
        while let Some(inner) = rest.strip_prefix('[') {
            let Some(end) = inner.find(']') else {
                parts.push(PathPart::Key(rest));
                break;
            };
            match inner[..end].parse() {
                Ok(i) => parts.push(PathPart::Index(i)),
                Err(_) => parts.push(PathPart::Key(&rest[..end + 2])),
            }
            rest = &inner[end + 1..];
        }
    }
    parts
}

/// A key path (of [`check_path`]'s form) in one spelling: its parts, each index written
/// without leading zeros, so that `surge[00].phase` and `surge[0].phase` compare equal (both
/// set the same item). A malformed index is kept as written.
pub fn normal_path(path: &str) -> Vec<String> {
    let mut parts = Vec::new();
    for segment in path.split('.') {
        let (name, mut rest) = match segment.find('[') {
            Some(i) => (&segment[..i], &segment[i..]),
            None => (segment, ""),
        };
        parts.push(name.to_string());
        while let Some((index, after)) = rest
            .strip_prefix('[')
            .and_then(|r| r.split_once(']'))
            .filter(|(n, _)| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
        {
            let digits = index.trim_start_matches('0');
            parts.push(format!(
                "[{}]",
                if digits.is_empty() { "0" } else { digits }
            ));
            rest = after;
        }
        if !rest.is_empty() {
            parts.push(rest.to_string());
        }
    }
    parts
}

/// Why key paths `a` and `b` set (part of) the same value, if they do: the same key spelt two
/// ways, or one a table or array holding the other (`controller` holds `controller.k_e`).
pub fn paths_overlap(a: &str, b: &str) -> Option<String> {
    let (na, nb) = (normal_path(a), normal_path(b));
    let show = |p: &[String]| {
        p.iter()
            .enumerate()
            .map(|(k, s)| {
                if k == 0 || s.starts_with('[') {
                    s.clone()
                } else {
                    format!(".{s}")
                }
            })
            .collect::<String>()
    };
    if na == nb {
        Some(if a == b {
            format!("`{a}` is named twice")
        } else {
            format!("`{a}` and `{b}` are one key, {}", show(&na))
        })
    } else if nb.starts_with(&na) {
        Some(format!("`{a}` holds `{b}`"))
    } else if na.starts_with(&nb) {
        Some(format!("`{b}` holds `{a}`"))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn key_paths_overlap_when_one_holds_the_other_or_both_are_one() {
        assert_eq!(
            normal_path("disturbance.surge[007][0].phase"),
            ["disturbance", "surge", "[7]", "[0]", "phase"]
        );
        assert!(
            paths_overlap("a.b[0]", "a.b[00]")
                .unwrap()
                .contains("one key, a.b[0]")
        );
        assert!(paths_overlap("a.b", "a.b").unwrap().contains("named twice"));
        assert!(
            paths_overlap("controller", "controller.k_e")
                .unwrap()
                .contains("holds")
        );
        assert!(
            paths_overlap("controller.k_e", "controller")
                .unwrap()
                .contains("holds")
        );
        assert!(paths_overlap("a.b", "a.b[1].c").is_some());
        assert_eq!(paths_overlap("controller.k_e", "controller.k_ez"), None);
        assert_eq!(paths_overlap("a.b[1]", "a.b[10]"), None);
        assert_eq!(paths_overlap("a.b[0].c", "a.b[0].d"), None);
    }

    #[test]
    fn units_are_read_from_the_end_of_a_description() {
        assert_eq!(unit_of("the slot length, m"), Some("m"));
        assert_eq!(unit_of("a damping coefficient, kg m^2/s"), Some("kg m^2/s"));
        assert_eq!(
            unit_of("the gravitational acceleration, m/s^2"),
            Some("m/s^2")
        );
        assert_eq!(unit_of("a gain, 1/s"), Some("1/s"));
        assert_eq!(unit_of("a restitution coefficient"), None);
        assert_eq!(unit_of("a limit, N: a number > 0, or inf for none"), None);
    }

    use super::*;

    fn parse(s: &str) -> Table {
        toml::from_str(s).unwrap()
    }

    #[test]
    fn numbers_are_checked_for_type_finiteness_and_range() {
        let t = parse("a = 1\nb = -2.0\nc = 'x'\nd = inf\ne = nan\n");
        let mut d = Diagnostics::default();
        let mut s = Section::root(&t);
        assert_eq!(s.num(&mut d, "a", None, Rule::Positive, "a mass, kg"), 1.0);
        assert!(
            s.num(&mut d, "b", None, Rule::Positive, "a mass, kg")
                .is_nan()
        );
        assert!(s.num(&mut d, "c", None, Rule::Finite, "a gain").is_nan());
        assert!(s.num(&mut d, "d", None, Rule::Finite, "a gain").is_nan());
        assert!(s.num(&mut d, "e", None, Rule::Finite, "a gain").is_nan());
        assert_eq!(s.num(&mut d, "f", Some(7.0), Rule::Finite, "a gain"), 7.0);
        assert!(s.num(&mut d, "g", None, Rule::Finite, "a gain").is_nan());
        s.finish(&mut d);
        let msgs: Vec<String> = d.errors.iter().map(|p| p.to_string()).collect();
        assert_eq!(msgs.len(), 5, "{msgs:#?}");
        assert_eq!(msgs[0], "b: = -2: expected a mass, kg: a number > 0");
        assert!(msgs[1].starts_with("c: expected a gain, found a string \"x\""));
        assert!(msgs[2].contains("= inf") && msgs[2].contains("finite"));
        assert!(msgs[3].contains("= NaN") && msgs[3].contains("finite"));
        assert_eq!(msgs[4], "g: missing; expected a gain");
    }

    #[test]
    fn unknown_keys_get_a_suggestion() {
        let t = parse("[controller]\nk_ee = 3\nzzz = 1\n");
        let mut d = Diagnostics::default();
        let mut root = Section::root(&t);
        let mut c = root.section(&mut d, "controller");
        c.num(&mut d, "k_e", Some(1.0), Rule::Positive, "a gain");
        c.num(&mut d, "k_z", Some(1.0), Rule::Positive, "a gain");
        c.finish(&mut d);
        root.finish(&mut d);
        assert_eq!(d.errors.len(), 2);
        assert_eq!(d.errors[0].path, "controller.k_ee");
        assert!(d.errors[0].message.contains("did you mean `k_e`?"));
        assert_eq!(d.errors[1].path, "controller.zzz");
        assert!(d.errors[1].message.contains("known keys here: k_e, k_z"));
    }

    #[test]
    fn suggestions_catch_common_typos_and_nothing_else() {
        let keys = [
            "k_e",
            "k_z",
            "k_s",
            "delta",
            "settle_time",
            "control_period",
        ];
        assert_eq!(suggestion("kee", &keys), Some("k_e"));
        assert_eq!(suggestion("k_ee", &keys), Some("k_e"));
        assert_eq!(suggestion("detla", &keys), Some("delta"));
        assert_eq!(suggestion("settletime", &keys), Some("settle_time"));
        assert_eq!(suggestion("controlperiod", &keys), Some("control_period"));
        assert_eq!(suggestion("colour", &keys), None);
    }

    #[test]
    fn choices_name_the_allowed_values() {
        let t = parse("kind = 'paper-dve'\n");
        let mut d = Diagnostics::default();
        let mut s = Section::root(&t);
        assert_eq!(
            s.choice(&mut d, "kind", None, &["paper-dive", "line"]),
            None
        );
        assert!(
            d.errors[0]
                .message
                .contains("expected one of `paper-dive`, `line`")
        );
        assert!(d.errors[0].message.contains("did you mean `paper-dive`?"));
    }

    #[test]
    fn paths_are_located_in_the_source() {
        let src = "name = 'x'\n\n[controller]\nk_e = 30.0\n\n[disturbance]\nsurge = [\n  { kind = 'sine', omega = 1.0 },\n  { kind = 'constant', value = 2 },\n]\n";
        assert_eq!(locate(src, "name"), Some((1, 1)));
        assert_eq!(locate(src, "controller.k_e"), Some((4, 1)));
        assert_eq!(locate(src, "disturbance.surge[1]"), Some((9, 3)));
        assert_eq!(locate(src, "disturbance.surge[1].value"), Some((9, 24)));
        assert_eq!(locate(src, "controller.nothing"), None);
    }

    #[test]
    fn malformed_key_paths_are_refused_with_what_is_wrong() {
        for good in [
            "controller.k_e",
            "disturbance.surge[0].phase",
            "x[0][1]",
            "a-b.c_d",
        ] {
            assert_eq!(check_path(good), Ok(()), "{good}");
        }
        for (bad, words) in [
            ("controller..k_e", "two dots"),
            (".controller.k_e", "leading dot"),
            ("controller.k_e.", "trailing dot"),
            ("", "empty"),
            ("surge[x].phase", "malformed index"),
            ("surge[0.phase", "malformed index"),
            ("k e", "not a key name"),
        ] {
            let err = check_path(bad).unwrap_err();
            assert!(err.contains(words), "{bad}: {err}");
        }
    }

    #[test]
    fn key_paths_split_into_keys_and_indices() {
        use PathPart::*;
        assert_eq!(
            split_path("a.b[2].c"),
            vec![Key("a"), Key("b"), Index(2), Key("c")]
        );
        assert_eq!(split_path("x[0][1]"), vec![Key("x"), Index(0), Index(1)]);
        assert_eq!(split_path("k_e"), vec![Key("k_e")]);
    }
}
