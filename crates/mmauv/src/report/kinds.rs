//! The pages of a campaign and of a comparison: their tables and runs (`FORMAT.md`, "What each
//! kind holds"). A run's page is [`Page::run`].

use serde::de::{Deserialize, Deserializer, MapAccess, Visitor};
use serde_json::Value;

use super::{Image, Kind, Page, Run, Table, json};
use crate::campaign::{Aggregate, Campaign};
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
const STATS: [&str; 7] = ["count", "mean", "min", "p5", "p50", "p95", "max"];

/// A number rounded to 6 significant digits, as a table cell (`null` when not finite).
fn cell(v: Option<f64>) -> Value {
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

/// `v` with `sig` significant digits as C's and Python's `%g` writes it (exponent form below
/// 1e-4 and from 10^sig on, trailing zeros removed).
pub(crate) fn g(v: f64, sig: usize) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let p = sig.max(1);
    let e_form = format!("{v:.*e}", p - 1);
    let (mantissa, exp) = e_form.split_once('e').unwrap_or((&e_form, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    let trim = |s: &str| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s.to_string()
        }
    };
    if exp < -4 || exp >= p as i32 {
        let sign = if exp < 0 { '-' } else { '+' };
        format!("{}e{sign}{:02}", trim(mantissa), exp.abs())
    } else {
        trim(&format!("{v:.*}", (p as i32 - 1 - exp).max(0) as usize))
    }
}

fn texts(items: &[&str]) -> Vec<String> {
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

/// The page of a finished campaign: its aggregate tables, its plots (`images`) and its kept
/// runs, `kept[k]` being the run of `aggregate.worst[k]` (`None` when that run's values made no
/// valid scenario; runs beyond [`PLAYABLE_RUNS`] are left out).
pub fn campaign(
    c: &Campaign,
    aggregate: &Aggregate,
    images: Vec<Image>,
    kept: Vec<Option<Run>>,
) -> Page {
    let a = aggregate;
    let by = c.keep_by;
    let s = &a.success;
    let criterion = if s.criterion.is_empty() {
        "none".to_string()
    } else {
        s.criterion
            .iter()
            .map(|(m, b)| format!("{m} \u{2264} {}", ryu::Buffer::new().format(*b)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let interval = s.ci95.map_or("n/a".to_string(), |[lo, hi]| {
        format!("[{}, {}]", g(lo, 4), g(hi, 4))
    });
    let outcome = vec![
        vec!["runs".into(), a.runs.into()],
        vec!["ok".into(), a.ok.into()],
        vec!["diverged".into(), a.diverged.into()],
        vec!["invalid".into(), a.invalid.into()],
        vec!["success criterion".into(), criterion.into()],
        vec!["successful runs".into(), s.count.into()],
        vec!["success rate".into(), cell(Some(s.rate))],
        vec!["95% interval (Wilson)".into(), interval.into()],
    ];
    let mut tables = vec![Table {
        title: "Outcome".into(),
        columns: texts(&["", "value"]),
        rows: outcome,
        note: None,
        collapsed: false,
    }];
    if !a.worst.is_empty() {
        tables.push(Table {
            title: format!("Kept runs (worst by {by}), playable below"),
            columns: texts(&["rank", "run", by, "folder"]),
            rows: a
                .worst
                .iter()
                .enumerate()
                .map(|(k, w)| {
                    vec![
                        (k + 1).into(),
                        w.index.into(),
                        cell(w.value),
                        w.folder.as_str().into(),
                    ]
                })
                .collect(),
            note: (a.worst.len() > PLAYABLE_RUNS).then(|| {
                format!(
                    "the first {PLAYABLE_RUNS} are playable here; every kept run has its own report.html in its folder"
                )
            }),
            collapsed: false,
        });
    }
    let stats_row = |m: &str| {
        let st = &a.metrics[m];
        let mut row: Vec<Value> = vec![m.into(), st.count.into()];
        row.extend(
            [st.mean, st.min, st.p5, st.p50, st.p95, st.max]
                .into_iter()
                .map(cell),
        );
        row
    };
    let columns = || {
        let mut c = vec!["metric".to_string()];
        c.extend(texts(&STATS));
        c
    };
    let chosen: Vec<&str> = c
        .metrics
        .iter()
        .copied()
        .filter(|m| a.metrics.contains_key(*m))
        .collect();
    if !chosen.is_empty() {
        tables.push(Table {
            title: format!("Chosen metrics over the {} runs", a.runs),
            columns: columns(),
            rows: chosen.iter().map(|m| stats_row(m)).collect(),
            note: None,
            collapsed: false,
        });
    }
    tables.push(Table {
        title: format!("Every metric over the {} runs", a.runs),
        columns: columns(),
        rows: a.metrics.keys().map(|m| stats_row(m)).collect(),
        note: Some("p5, p50, p95: the 5th, 50th and 95th percentiles".into()),
        collapsed: !chosen.is_empty(),
    });
    let runs = a
        .worst
        .iter()
        .zip(kept)
        .enumerate()
        .filter_map(|(k, (w, run))| {
            let id = w.folder.rsplit('/').next().unwrap_or(&w.folder);
            let value = w.value.map_or("n/a".to_string(), |v| g(v, 4));
            let label = format!("worst #{}: run {} ({by} = {value})", k + 1, w.index);
            Some(run?.labelled(id, &label))
        })
        .take(PLAYABLE_RUNS)
        .collect();
    Page {
        kind: Kind::Campaign,
        title: format!("Campaign {}", a.name),
        subtitle: c.description.clone(),
        tables,
        images,
        runs,
        overlay: false,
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
    fn g_writes_as_percent_g_does() {
        // Python: [f"{v:.4g}" for v in ...]
        let cases = [
            (0.99617, "0.9962"),
            (1.0, "1"),
            (0.0, "0"),
            (123456.0, "1.235e+05"),
            (1234.0, "1234"),
            (0.00012345, "0.0001234"),
            (0.000012345, "1.234e-05"),
            (-2.5, "-2.5"),
            (0.23104, "0.231"),
        ];
        for (v, want) in cases {
            assert_eq!(g(v, 4), want, "{v}");
        }
    }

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
