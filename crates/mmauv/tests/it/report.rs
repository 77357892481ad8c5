//! The HTML report: what `run_to_dir` writes, the data it embeds, its size bound, and the
//! comparison page.

use std::path::Path;

use mmauv::Outputs;
use mmauv::core::{Command, PlantInput, RefSample, SlotContact, State};
use mmauv::metrics::Metrics;
use mmauv::report::{self, Page, Run, TrackRecorder};
use mmauv::sim::{self, Recorder, RunInfo, Sample};
use serde_json::Value;

use crate::util::scenario;

/// A run writing `outputs`, into a fresh folder.
fn opts(outputs: Outputs) -> mmauv::RunOptions {
    mmauv::RunOptions {
        outputs,
        force: false,
    }
}

const REPORT_ONLY: Outputs = Outputs {
    plots: false,
    report: true,
};

/// The data object embedded in a report page.
fn data(html: &str) -> Value {
    let start = html
        .find(r#"<script type="application/json" id="mmauv-data">"#)
        .expect("a data element")
        + 48;
    let end = start + html[start..].find("</script>").expect("closed");
    let json = &html[start..end];
    assert!(!json.contains('<'), "a raw < in the data");
    serde_json::from_str(json).expect("the data is JSON")
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn a_run_writes_its_report_before_its_summary_and_the_same_run_gives_the_same_bytes() {
    let s = scenario("paper-robustness", &["simulation.duration=200"]);
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let ra = mmauv::run_to_dir(&s, &a, opts(REPORT_ONLY)).unwrap();
    mmauv::run_to_dir(&s, &b, opts(REPORT_ONLY)).unwrap();
    let names: Vec<String> = ra
        .files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "timeseries.csv",
            "scenario.toml",
            "report.html",
            "summary.json"
        ]
    );
    let html = read(&a.join("report.html"));
    assert_eq!(html, read(&b.join("report.html")), "same run, same bytes");
    assert!(!html.contains("@@MMAUV_") && !html.contains("http://") && !html.contains("https://"));

    let d = data(&html);
    assert_eq!(d["format"], "mmauv-report");
    assert_eq!(
        (d["version"].as_u64(), d["kind"].as_str()),
        (Some(1), Some("run"))
    );
    assert_eq!(d["title"], "Run paper-robustness");
    let run = &d["runs"][0];
    assert_eq!(run["rows"], 2001);
    assert_eq!(run["decimated"], Value::Null);
    assert_eq!(
        run["assumed"],
        serde_json::json!(["vehicle.length", "vehicle.diameter"])
    );
    assert_eq!(run["vehicle"]["length"], 2.0);
    assert_eq!(run["vehicle"]["slot_length"], 0.2);
    assert_eq!(run["scenario_toml"], read(&a.join("scenario.toml")));
    let summary: Value = serde_json::from_str(&read(&a.join("summary.json"))).unwrap();
    assert_eq!(run["summary"], summary);
    // The columns are the CSV's, rounded as FORMAT.md says.
    let mut csv = csv::Reader::from_path(a.join("timeseries.csv")).unwrap();
    let header = csv.headers().unwrap().clone();
    let rows: Vec<csv::StringRecord> = csv.records().map(|r| r.unwrap()).collect();
    let cols = run["columns"].as_object().unwrap();
    let mut names = report::COLUMNS.to_vec();
    names.sort_unstable();
    assert_eq!(
        cols.keys().collect::<Vec<_>>(),
        names.iter().collect::<Vec<_>>()
    );
    assert!(
        html.contains(r#""columns":{"t":[0,0.1,0.2,"#),
        "columns in their order"
    );
    for name in report::COLUMNS {
        let k = header.iter().position(|h| h == name).unwrap();
        let values = cols[name].as_array().unwrap();
        assert_eq!(values.len(), rows.len(), "{name}");
        let peak = rows
            .iter()
            .filter_map(|r| r[k].parse::<f64>().ok())
            .fold(0.0f64, |m, v| m.max(v.abs()));
        for i in [0, 1, 777, 2000] {
            let want: f64 = rows[i][k].parse().unwrap_or(f64::NAN);
            let got = values[i].as_f64().unwrap_or(f64::NAN);
            let tol = match name {
                "t" => 5e-7,
                "at_stop" | "contacts" => 0.0,
                _ => 5.0001e-6 * peak,
            };
            assert!(
                (got - want).abs() <= tol || (want.is_nan() && got.is_nan()),
                "{name}[{i}]: {got} against {want}"
            );
        }
    }
    let contacts = cols["contacts"].as_array().unwrap();
    assert_eq!(
        contacts.last().unwrap().as_u64(),
        summary["end_stop_contacts"].as_u64()
    );
}

#[test]
fn no_report_writes_none_and_removes_an_old_one() {
    let s = scenario("paper-nominal", &["simulation.duration=20"]);
    let dir = tempfile::tempdir().unwrap();
    mmauv::run_to_dir(&s, dir.path(), opts(REPORT_ONLY)).unwrap();
    assert!(dir.path().join("report.html").exists());
    let r = mmauv::run_to_dir(
        &s,
        dir.path(),
        opts(Outputs {
            plots: false,
            report: false,
        }),
    )
    .unwrap();
    assert!(r.report.is_none());
    assert!(!dir.path().join("report.html").exists());
    assert!(dir.path().join("summary.json").exists());
}

#[test]
fn a_diverged_run_is_reported_up_to_its_divergence_with_its_hull_given() {
    let s = scenario(
        "paper-nominal",
        &[
            "controller.k_w=40",
            "vehicle.length=1.2",
            "vehicle.diameter=0.25",
        ],
    );
    let dir = tempfile::tempdir().unwrap();
    let r = mmauv::run_to_dir(&s, dir.path(), opts(REPORT_ONLY)).unwrap();
    let d = data(&read(&dir.path().join("report.html")));
    let run = &d["runs"][0];
    assert_eq!(run["summary"]["status"], "diverged");
    assert_eq!(run["rows"].as_u64(), Some(r.summary.samples));
    assert_eq!(run["assumed"], serde_json::json!([]));
    assert_eq!(
        (
            run["vehicle"]["length"].as_f64(),
            run["vehicle"]["diameter"].as_f64()
        ),
        (Some(1.2), Some(0.25))
    );
    let t = run["columns"]["t"].as_array().unwrap();
    let t_end = t.last().unwrap().as_f64().unwrap();
    assert!((t_end - r.outcome.t_end).abs() < 1e-6, "{t_end}");
}

fn synthetic(t: f64) -> Sample<'static> {
    let state = State {
        x: 0.01 * t,
        y: -2.0 * (0.01 * t).sin(),
        theta: 0.6 * (0.01 * t).cos(),
        u: 0.01 + 1e-3 * (0.9 * t).sin(),
        s: 0.1 * (0.9 * t).sin(),
        ..State::default()
    };
    Sample {
        t,
        state,
        reference: RefSample {
            q: [state.x + 0.1, state.y - 0.2],
            ..RefSample::default()
        },
        e_q: [0.0; 2],
        command: Command::default(),
        applied: PlantInput {
            thrust: 1.0 + 0.5 * (0.01 * t).sin(),
            ..PlantInput::default()
        },
        contact: if state.s > 0.099 {
            SlotContact::Upper
        } else {
            SlotContact::Free
        },
        contacts: (t / 7.0) as u64,
        signals: &[],
    }
}

/// A run of a million samples (1e6 steps of 0.1 s) keeps the report within its size budget.
#[test]
fn a_million_sample_run_stays_within_the_size_budget() {
    let n = 1_000_001;
    let mut rec = TrackRecorder::default();
    rec.start(&RunInfo {
        signals: &[],
        samples: n,
    });
    for i in 0..n {
        rec.record(&synthetic(i as f64 * 0.1));
    }
    let track = rec.finish();
    assert!(track.len() <= report::MAX_ROWS && track.len() > report::MAX_ROWS / 2);
    assert_eq!(track.samples(), n);
    let t = track.column("t").unwrap();
    assert_eq!(*t.last().unwrap(), 100_000.0);
    let s = scenario("paper-nominal", &[]);
    let summary = Metrics::new(&s).summary(&sim::simulate(&s, &mut ()).unwrap());
    let html = Page::run(Run::new(&s, &summary, track)).html();
    assert!(html.len() < 2_000_000, "{} bytes", html.len());
    let d = data(&html);
    let dec = &d["runs"][0]["decimated"];
    assert_eq!(dec["rows_in"].as_u64(), Some(n as u64));
    assert!(dec["stride"].as_u64().unwrap().is_power_of_two());
}

#[test]
fn a_comparison_overlays_its_runs_with_their_key_figures() {
    let mut runs = Vec::new();
    for (label, k) in [("k = 30", "30"), ("k = 100", "100")] {
        let s = scenario(
            "paper-nominal",
            &[
                "simulation.duration=50",
                &format!("controller.k_e={k}"),
                &format!("controller.k_z={k}"),
            ],
        );
        let mut rec = (Metrics::new(&s), TrackRecorder::default());
        let outcome = sim::simulate(&s, &mut rec).unwrap();
        let run = Run::new(&s, &rec.0.summary(&outcome), rec.1.finish());
        runs.push(run.labelled(label, label));
    }
    let extra = report::Table {
        title: "Tuning".into(),
        columns: vec!["gain".into(), "value".into()],
        rows: vec![vec!["k".into(), 30.into()]],
        note: None,
        collapsed: false,
    };
    let page = report::compare("", vec![extra], Vec::new(), runs);
    let d = data(&page.html());
    assert_eq!(d["kind"], "compare");
    assert_eq!(d["overlay"], true);
    assert_eq!(d["title"], "Comparison of k = 30, k = 100");
    assert_eq!(d["subtitle"], "scenario paper-nominal");
    let ids: Vec<&str> = d["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["id"].as_str().unwrap())
        .collect();
    assert_eq!(ids, ["01-k = 30", "02-k = 100"]);
    let titles: Vec<&str> = d["tables"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["title"].as_str().unwrap())
        .collect();
    assert_eq!(
        titles,
        [
            "Key figures of each run",
            "Tuning",
            "Every summary field of each run"
        ]
    );
    let key = &d["tables"][0];
    assert_eq!(
        key["columns"],
        serde_json::json!(["metric", "k = 30", "k = 100"])
    );
    let first: Vec<&str> = key["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r[0].as_str().unwrap())
        .collect();
    assert_eq!(
        first[..3],
        ["status", "max_abs_ex_settled", "max_abs_ey_settled"]
    );
    assert!(!first.contains(&"t_end"));
    assert_eq!(key["rows"][0], serde_json::json!(["status", "ok", "ok"]));
    let every = &d["tables"][2];
    assert_eq!(every["collapsed"], true);
    assert_eq!(every["rows"][0][0], "status");
    assert_eq!(every["rows"][1][0], "t_end");
    assert_eq!(every["rows"][1][1], 50.0);
}
