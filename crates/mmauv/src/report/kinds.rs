//! The page of a comparison, its tables and runs, and the cells every page's tables are made of
//! (`FORMAT.md`, "What each kind holds"). A run's page is [`Page::run`]; a campaign's is the
//! campaign's own (`campaign::page`).

use serde::de::{Deserialize, Deserializer, MapAccess, Visitor};
use serde_json::Value;

use super::{Image, Kind, Page, Run, Table, json};
use crate::metrics::Summary;

/// The summary fields of a comparison's first table, in this order.
pub const COMPARE_KEYS: [&str; 15] = [
    "status",
    "max_abs_ex_settled",
    "max_abs_ey_settled",
    "rms_ex_settled",
    "rms_ey_settled",
    "final_ex",
    "final_ey",
    "max_abs_s",
    "frac_s_saturated",
    "end_stop_contacts",
    "time_at_stop",
    "f_min",
    "f_max",
    "frac_f_saturated",
    "diverged_at",
];

/// The campaign statistics shown, in this order.
pub(crate) const STATS: [&str; 7] = ["count", "mean", "min", "p5", "p50", "p95", "max"];

/// A number rounded to 6 significant digits, as a table cell (`null` when not finite).
pub(crate) fn cell(v: Option<f64>) -> Value {
    match v {
        Some(x) if x.is_finite() => Value::from(format!("{x:.5e}").parse::<f64>().unwrap_or(x)),
        _ => Value::Null,
    }
}

/// A JSON value as a table cell: floats to 6 significant digits, the rest as they are.
fn value_cell(v: &Value) -> Value {
    match v {
        Value::Number(n) if n.is_f64() => cell(n.as_f64()),
        other => other.clone(),
    }
}

/// Strings, as a table's header cells.
pub(crate) fn texts(items: &[&str]) -> Vec<String> {
    items.iter().map(|s| s.to_string()).collect()
}

/// At most this many kept runs of a campaign are playable in its page (each kept run has its
/// own `report.html` in its folder).
pub const PLAYABLE_RUNS: usize = 20;

/// The rows each of `runs` playable runs keeps in a campaign's page: all of them
/// ([`super::MAX_ROWS`]) for up to 3 runs, fewer beyond, about 40,000 in all (4 MB), at least
/// 1,001 each.
pub fn rows_per_run(runs: usize) -> usize {
    if runs <= 3 {
        super::MAX_ROWS
    } else {
        (40_000 / runs).clamp(1_001, super::MAX_ROWS)
    }
}

/// The fields of a summary in `summary.json`'s order.
fn summary_fields(summary: &Summary) -> Vec<(String, Value)> {
    struct Fields(Vec<(String, Value)>);
    impl<'de> Deserialize<'de> for Fields {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            struct V;
            impl<'de> Visitor<'de> for V {
                type Value = Fields;
                fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                    f.write_str("an object")
                }
                fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Fields, A::Error> {
                    let mut out = Vec::new();
                    while let Some(kv) = m.next_entry()? {
                        out.push(kv);
                    }
                    Ok(Fields(out))
                }
            }
            d.deserialize_map(V)
        }
    }
    serde_json::from_str::<Fields>(&json(summary)).map_or_else(|_| Vec::new(), |f| f.0)
}

/// A comparison's two tables of its runs' summaries: *Key figures* ([`COMPARE_KEYS`]) and
/// *Every summary field* (collapsed), one column per run.
pub fn compare_tables(runs: &[Run]) -> [Table; 2] {
    let fields: Vec<Vec<(String, Value)>> =
        runs.iter().map(|r| summary_fields(&r.summary)).collect();
    let mut keys: Vec<&str> = Vec::new();
    for f in &fields {
        for (k, v) in f {
            if !keys.contains(&k.as_str()) && !v.is_object() && !v.is_array() {
                keys.push(k);
            }
        }
    }
    let mut columns = vec!["metric".to_string()];
    columns.extend(runs.iter().map(|r| r.label.clone()));
    let row = |key: &str| {
        let mut row: Vec<Value> = vec![key.into()];
        row.extend(fields.iter().map(|f| {
            f.iter()
                .find(|(k, _)| k == key)
                .map_or(Value::Null, |(_, v)| value_cell(v))
        }));
        row
    };
    let key_rows = COMPARE_KEYS
        .iter()
        .filter(|k| keys.contains(k))
        .map(|k| row(k))
        .collect();
    [
        Table {
            title: "Key figures of each run".into(),
            columns: columns.clone(),
            rows: key_rows,
            note: None,
            collapsed: false,
        },
        Table {
            title: "Every summary field of each run".into(),
            columns,
            rows: keys.iter().map(|k| row(k)).collect(),
            note: None,
            collapsed: true,
        },
    ]
}

/// The page of a comparison: `runs` of one scenario (one per controller or setting, 2 to 4,
/// each [`Run::labelled`] with its name), overlaid in the plots and the animation. Its tables
/// are the runs' *Key figures*, then `tables` (the caller's own), then *Every summary field*
/// (collapsed); `images` are shown above the viewer. An empty `title` becomes
/// "Comparison of A, B". Each run's `id` gets its place as a prefix (`01-...`), so that ids
/// stay distinct.
///
/// ```
/// # let loaded = mmauv::scenario::load("paper-nominal", &[]).unwrap();
/// # let s = &loaded.scenario;
/// use mmauv::report::{Run, TrackRecorder, compare};
/// let mut runs = Vec::new();
/// for label in ["backstepping", "again"] {
///     let (mut metrics, mut track) = (mmauv::metrics::Metrics::new(s), TrackRecorder::default());
///     let outcome = mmauv::sim::simulate(s, &mut (&mut metrics, &mut track)).unwrap();
///     let run = Run::new(s, &metrics.summary(&outcome), track.finish());
///     runs.push(run.labelled(label, label));
/// }
/// let html = compare("", Vec::new(), Vec::new(), runs).html();
/// assert!(html.contains("Comparison of backstepping, again"));
/// ```
pub fn compare(title: &str, tables: Vec<Table>, images: Vec<Image>, runs: Vec<Run>) -> Page {
    let [key, every] = compare_tables(&runs);
    let mut all = vec![key];
    all.extend(tables);
    all.push(every);
    let labels: Vec<&str> = runs.iter().map(|r| r.label.as_str()).collect();
    let title = if title.is_empty() {
        format!("Comparison of {}", labels.join(", "))
    } else {
        title.to_string()
    };
    let mut names: Vec<&str> = runs.iter().map(|r| r.name.as_str()).collect();
    names.sort_unstable();
    names.dedup();
    let subtitle = format!("scenario {}", names.join(" / "));
    let runs = runs
        .into_iter()
        .enumerate()
        .map(|(k, r)| {
            let id = format!("{:02}-{}", k + 1, r.id);
            let label = r.label.clone();
            r.labelled(&id, &label)
        })
        .collect();
    Page {
        kind: Kind::Compare,
        title,
        subtitle,
        tables: all,
        images,
        runs,
        overlay: true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_keep_six_significant_digits() {
        assert_eq!(cell(Some(0.123456789)), serde_json::json!(0.123457));
        assert_eq!(cell(Some(f64::NAN)), Value::Null);
        assert_eq!(cell(None), Value::Null);
        assert_eq!(value_cell(&serde_json::json!(216)), serde_json::json!(216));
        assert_eq!(rows_per_run(3), super::super::MAX_ROWS);
        assert_eq!(rows_per_run(10), 4_000);
        assert_eq!(rows_per_run(1000), 1_001);
    }
}
