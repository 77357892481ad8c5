//! A campaign's page in `report.html` (`FORMAT.md`, "What each kind holds"): its outcome, the
//! statistics of its metrics, its plots and its kept runs, playable.

use serde_json::Value;

use super::{Aggregate, Campaign};
use crate::report::{Image, Kind, PLAYABLE_RUNS, Page, Run, STATS, Table, cell, texts};

/// The page of a finished campaign: its aggregate tables, its plots (`images`) and its kept
/// runs, `kept[k]` being the run of `aggregate.worst[k]` (`None` when that run's values made no
/// valid scenario; runs beyond [`PLAYABLE_RUNS`] are left out).
pub fn page(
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

/// `v` with `sig` significant digits as C's and Python's `%g` writes it (exponent form below
/// 1e-4 and from 10^sig on, trailing zeros removed).
fn g(v: f64, sig: usize) -> String {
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
}
