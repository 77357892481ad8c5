//! The baseline controllers (`pid`, `lqr`) through the library, `mmauv compare` and
//! `mmauv tune`: what they write, and that they write it the same way every time and for any
//! thread count.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use mmauv::compare::{self, Entry};
use mmauv::tune;

use crate::util::{run, scenario};

/// The issue's acceptance bound: default gains track `paper-nominal` within 0.30 m in both
/// axes after 100 s; and the same on the first-principles plant with the full servo law.
#[test]
fn default_gains_track_the_nominal_dive_within_30_cm_on_both_plants() {
    for kind in ["pid", "lqr"] {
        for (preset, servo) in [("paper-nominal", "paper"), ("rigid-body-nominal", "full")] {
            let s = scenario(
                preset,
                &[&format!("controller={{kind='{kind}',servo='{servo}'}}")],
            );
            let (_, summary, outcome) = run(&s);
            assert!(outcome.divergence.is_none(), "{kind} on {preset}");
            let (ex, ey) = (
                summary.max_abs_ex_settled.unwrap(),
                summary.max_abs_ey_settled.unwrap(),
            );
            assert!(ex < 0.3 && ey < 0.3, "{kind} on {preset}: {ex} m, {ey} m");
            assert!(
                summary.frac_s_saturated.unwrap() < 0.2,
                "{kind} on {preset}"
            );
        }
    }
}

/// Each controller publishes its signals as columns, and the LQR counts its designs: on the
/// dive the path angle changes, so the gain is designed again (and with `reschedule = "fixed"`
/// only once).
#[test]
fn the_baselines_publish_their_signals_and_the_lqr_reschedules_on_the_dive() {
    let (rows, _, _) = run(&scenario("paper-nominal", &["controller={kind='pid'}"]));
    for name in [
        "u_ref",
        "e_u",
        "i_u",
        "e_y",
        "i_y",
        "theta_ref",
        "e_th",
        "i_th",
        "M_c",
    ] {
        assert!(rows.names.contains(&name), "pid lacks {name}");
    }
    // On the level start, theta_ref is the depth loop's offset, nose down while above the path.
    assert!(rows.signal(1, "theta_ref") < 0.0);
    let (rows, summary, _) = run(&scenario("paper-nominal", &["controller={kind='lqr'}"]));
    for name in ["e_at", "e_ct", "e_th", "J", "chi_K"] {
        assert!(rows.names.contains(&name), "lqr lacks {name}");
    }
    let designs = summary.counters["lqr_designs"];
    assert!(designs > 50, "{designs} designs");
    assert_eq!(summary.counters["lqr_failures"], 0);
    let (_, fixed, _) = run(&scenario(
        "paper-nominal",
        &["controller={kind='lqr',reschedule='fixed'}"],
    ));
    assert_eq!(fixed.counters["lqr_designs"], 1);
}

fn read(dir: &Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(name).display()))
}

const SMALL_MC: &str = r#"
name = "tiny-mc"
base = "paper-robustness"
runs = 6
seed = 3
set = ["simulation.duration=150", "simulation.settle_time=50"]
[success]
max_abs_ey_settled = 0.3
[[vary]]
key = "controller.model_error.m11"
uniform = { low = -0.05, high = 0.05 }
[[vary]]
key = "disturbance.surge[0].phase"
uniform = { low = 0.0, high = 6.283185307179586 }
"#;

fn small_campaign(dir: &Path) -> mmauv::campaign::Loaded {
    let path = dir.join("tiny-mc.toml");
    std::fs::write(&path, SMALL_MC).unwrap();
    mmauv::campaign::load(path.to_str().unwrap(), &[]).unwrap()
}

/// `compare` writes one row per controller and every promised file, the same bytes twice and
/// with 1 or 2 threads, on a scenario and over a campaign.
#[test]
fn compare_writes_what_it_promises_and_is_deterministic() {
    let tmp = tempfile::tempdir().unwrap();
    let s = scenario("paper-robustness", &["simulation.duration=150"]);
    let entries = compare::default_entries(&s);
    assert_eq!(
        entries.iter().map(|e| e.label.as_str()).collect::<Vec<_>>(),
        ["backstepping", "pid", "lqr"]
    );
    let stop = AtomicBool::new(false);
    let c = small_campaign(tmp.path());
    let mut outputs = Vec::new();
    for (k, (threads, campaign)) in [(1, None), (2, None), (1, Some(&c)), (2, Some(&c))]
        .into_iter()
        .enumerate()
    {
        let out = tmp.path().join(format!("out{k}"));
        let opts = compare::Options {
            threads: Some(threads),
            plots: k == 0,
            report: k == 0,
            force: false,
        };
        let cmp = compare::run(&s, &entries, campaign, &out, &opts, &stop, &()).unwrap();
        assert_eq!(cmp.controllers.len(), 3);
        let csv = String::from_utf8(read(&out, "compare.csv")).unwrap();
        assert_eq!(csv.lines().count(), 4, "{csv}");
        let header = csv.lines().next().unwrap();
        if campaign.is_some() {
            for col in [
                "success_rate",
                "success_ci95_low",
                "max_abs_ey_settled_p95",
                "int_f2_p50",
                "travel_s_max",
            ] {
                assert!(header.split(',').any(|h| h == col), "{header} lacks {col}");
            }
            let row = &cmp.controllers[0].campaign.as_ref().unwrap();
            assert_eq!(row.runs, 6);
            assert!(row.success.ci95.is_some());
            assert!(out.join("lqr-campaign/runs.csv").exists());
        } else {
            for col in COLS {
                assert!(header.split(',').any(|h| h == col), "{header} lacks {col}");
            }
        }
        for label in ["backstepping", "pid", "lqr"] {
            for f in ["timeseries.csv", "summary.json", "scenario.toml"] {
                assert!(out.join(label).join(f).exists(), "{label}/{f}");
            }
        }
        if k == 0 {
            for stem in ["compare-path", "compare-errors", "compare-actuators"] {
                assert!(out.join(format!("{stem}.png")).exists(), "{stem}");
            }
        }
        outputs.push((read(&out, "compare.csv"), read(&out, "compare.json")));
    }
    assert_eq!(outputs[0], outputs[1]);
    assert_eq!(outputs[2], outputs[3]);
    // Each controller's run folder is what `mmauv run` writes for the substituted scenario.
    let (_, pid) = compare::substitute(&s, &entries[1]).unwrap();
    let mut again = mmauv::metrics::Metrics::new(&pid);
    let outcome = mmauv::sim::simulate(&pid, &mut again).unwrap();
    let json: mmauv::metrics::Summary =
        serde_json::from_slice(&read(&tmp.path().join("out0/pid"), "summary.json")).unwrap();
    assert_eq!(
        json.max_abs_ey_settled,
        again.summary(&outcome).max_abs_ey_settled
    );
}

/// A comparison's folder is the comparison's: a second comparison there replaces the first
/// whole (no controller folder of the first is left), a user's file inside a controller's
/// folder is kept and written beside (it refuses nothing: mmauv never touches it), a folder
/// with someone else's files is refused unless forced, and those files are never touched.
#[test]
fn a_comparison_replaces_its_own_folder_whole_and_never_a_users_file() {
    let tmp = tempfile::tempdir().unwrap();
    let s = scenario("paper-nominal", &["simulation.duration=20"]);
    let entries = compare::default_entries(&s);
    let stop = AtomicBool::new(false);
    let out = tmp.path().join("cmp");
    let opts = compare::Options {
        threads: Some(1),
        plots: false,
        report: false,
        force: false,
    };
    compare::run(&s, &entries, None, &out, &opts, &stop, &()).unwrap();
    assert!(out.join("lqr/summary.json").exists());
    let pid_summary = read(&out, "pid/summary.json");
    std::fs::write(out.join("pid/my-notes.txt"), "mine").unwrap();
    // Only two of the three: the third's folder goes; the user's file stays beside the new run.
    compare::run(&s, &entries[..2], None, &out, &opts, &stop, &()).unwrap();
    assert!(
        !out.join("lqr").exists(),
        "the earlier comparison's folder is left"
    );
    let csv = String::from_utf8(read(&out, "compare.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "{csv}");
    assert_eq!(
        std::fs::read_to_string(out.join("pid/my-notes.txt")).unwrap(),
        "mine",
        "a user's file inside a controller's folder"
    );
    assert!(
        read(&out, "pid/summary.json") == pid_summary,
        "the run written again"
    );
    let forced = compare::Options {
        force: true,
        ..opts
    };
    let mine = tmp.path().join("mine");
    std::fs::create_dir_all(&mine).unwrap();
    std::fs::write(mine.join("notes.txt"), "notes").unwrap();
    let err = compare::run(&s, &entries, None, &mine, &opts, &stop, &()).unwrap_err();
    assert!(err.to_string().contains("did not write"), "{err}");
    compare::run(&s, &entries, None, &mine, &forced, &stop, &()).unwrap();
    assert_eq!(
        std::fs::read_to_string(mine.join("notes.txt")).unwrap(),
        "notes"
    );
}

const COLS: [&str; 12] = [
    "label",
    "kind",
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

/// The servo and the model errors are the experiment's: a substituted controller takes them
/// over from the scenario's own, unless it sets them.
#[test]
fn substitution_carries_the_servo_and_the_model_errors_over() {
    let s = scenario("rigid-body-robustness", &[]);
    let (table, _) = compare::substitute(&s, &Entry::parse("pid").unwrap()).unwrap();
    let c = table["controller"].as_table().unwrap();
    assert_eq!(c["servo"].as_str(), Some("full"));
    assert_eq!(c["model_error"]["m11"].as_float(), Some(0.05));
    let (table, _) =
        compare::substitute(&s, &Entry::parse("lqr,servo=paper,k_p=2.0").unwrap()).unwrap();
    let c = table["controller"].as_table().unwrap();
    assert_eq!(c["servo"].as_str(), Some("paper"));
    assert_eq!(c["k_p"].as_float(), Some(2.0));
    let e = compare::substitute(&s, &Entry::parse("pid,k_py=-1").unwrap()).unwrap_err();
    assert!(e.to_string().contains("controller.k_py: = -1"), "{e}");
    let e = Entry::parse("{kind='pid', label='has space'}").unwrap_err();
    assert!(e.to_string().contains("label"), "{e}");
    let entries = compare::parse_file(
        "[[controller]]\nlabel = 'a'\nkind = 'pid'\n[[controller]]\nlabel = 'b'\nkind = 'lqr'\nr = [1.0, 300.0]\n",
        "f.toml",
    )
    .unwrap();
    assert_eq!(entries[1].label, "b");
    assert!(
        compare::parse_file("[[controller]]\nkind = 3\n", "f.toml")
            .unwrap_err()
            .to_string()
            .contains("f.toml: controller[0].kind")
    );
}

/// Labels that would name one of the comparison's own files are refused as the entries are
/// read, from the command line or a compare file, and by `compare::run` for entries built by
/// hand, before anything is written.
#[test]
fn compare_labels_that_name_its_own_files_are_refused_when_read() {
    for label in [
        "compare.csv",
        "compare.json",
        "report.html",
        "compare-actuators.svg",
        "REPORT.html",
    ] {
        let e = Entry::parse(&format!("pid,label={label}")).unwrap_err();
        assert!(e.to_string().contains(&format!("label = {label:?}")), "{e}");
        let file = format!("[[controller]]\nkind = 'pid'\nlabel = '{label}'\n");
        let e = compare::parse_file(&file, "f.toml").unwrap_err();
        assert!(e.to_string().contains("f.toml: controller[0].label"), "{e}");
    }
    let e = compare::parse_file(
        "[[controller]]\nkind = 'pid'\nlabel = 'a-campaign'\n[[controller]]\nkind = 'lqr'\nlabel = 'a'\n",
        "f.toml",
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .contains("f.toml: label `a-campaign` is the name of controller `a`'s campaign folder"),
        "{e}"
    );
    let tmp = tempfile::tempdir().unwrap();
    let s = scenario("paper-nominal", &["simulation.duration=20"]);
    let by_hand = Entry {
        label: "compare.csv".into(),
        table: compare::default_entries(&s).remove(0).table,
    };
    let out = tmp.path().join("cmp");
    let opts = compare::Options {
        threads: None,
        plots: false,
        report: false,
        force: false,
    };
    let e = compare::run(
        &s,
        &[by_hand],
        None,
        &out,
        &opts,
        &AtomicBool::new(false),
        &(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("compare.csv"), "{e}");
    assert!(!out.exists());
}

/// `compare::run` and `tune::run` check their worker threads as a campaign does, before any
/// run: at once, nothing written.
#[test]
fn compare_and_tune_check_their_threads_before_any_run() {
    let tmp = tempfile::tempdir().unwrap();
    let s = scenario("paper-nominal", &["simulation.duration=20"]);
    let c = small_campaign(tmp.path());
    let path = tmp.path().join("t.toml");
    std::fs::write(&path, SMALL_TUNE).unwrap();
    let spec = tune::load(&path).unwrap();
    let stop = AtomicBool::new(false);
    for n in [0, 5000, 100_000_000] {
        let started = std::time::Instant::now();
        let out = tmp.path().join("out");
        let copts = compare::Options {
            threads: Some(n),
            plots: false,
            report: false,
            force: false,
        };
        let entries = compare::default_entries(&s);
        for campaign in [None, Some(&c)] {
            let e = compare::run(&s, &entries, campaign, &out, &copts, &stop, &()).unwrap_err();
            assert!(
                e.to_string()
                    .contains(&format!("--threads {n}: expected 1 to")),
                "{e}"
            );
        }
        let topts = tune::Options {
            threads: Some(n),
            plots: false,
            report: false,
            force: false,
        };
        let e = tune::run(&spec, &out, &topts, &stop, &(), &()).unwrap_err();
        assert!(
            e.to_string()
                .contains(&format!("--threads {n}: expected 1 to")),
            "{e}"
        );
        assert!(!out.exists(), "--threads {n} wrote");
        assert!(started.elapsed().as_secs() < 5);
    }
}

const SMALL_TUNE: &str = r#"
name = "tiny-tune"
campaign = "tiny-mc.toml"
runs = 4
seed = 5
verify_runs = 6
verify_seed = 99
iterations = 4
set = ["simulation.duration=120"]
[[gain]]
keys = ["k_e", "k_z", "k_s"]
low = 10.0
high = 300.0
log = true
[[gain]]
key = "k_p"
low = 0.2
high = 5.0
[objective]
metric = "max_abs_ey_settled"
saturation = 0.2
"#;

/// `tune` writes the tuned scenario (which loads and runs), the history, the plot, tune.json and
/// both comparisons; the same bytes with 1 and 2 threads; and its best is no worse than its
/// start.
#[test]
fn tune_writes_what_it_promises_and_is_deterministic() {
    let tmp = tempfile::tempdir().unwrap();
    small_campaign(tmp.path());
    let path = tmp.path().join("t.toml");
    std::fs::write(&path, SMALL_TUNE).unwrap();
    let spec = tune::load(&path).unwrap();
    assert_eq!(spec.start_gains(), [100.0, 0.8]);
    let stop = AtomicBool::new(false);
    let mut outputs = Vec::new();
    for threads in [1, 2] {
        let out = tmp.path().join(format!("t{threads}"));
        let opts = tune::Options {
            threads: Some(threads),
            plots: threads == 1,
            report: threads == 1,
            force: false,
        };
        let o = tune::run(&spec, &out, &opts, &stop, &(), &()).unwrap();
        assert!(o.best.objective <= o.start.objective);
        assert_eq!(o.start.gains, [100.0, 0.8]);
        assert!(o.evaluations >= 3);
        let history = String::from_utf8(read(&out, "history.csv")).unwrap();
        assert_eq!(history.lines().count() as u64, o.evaluations + 1);
        assert!(
            history.starts_with("evaluation,k_e=k_z=k_s,k_p,objective"),
            "{history}"
        );
        let tuned = mmauv::scenario::load(out.join("tuned.toml").to_str().unwrap(), &[])
            .unwrap()
            .scenario;
        assert_eq!(tuned.name, "tiny-tune");
        let t = toml::from_str::<toml::Table>(&tuned.to_toml()).unwrap();
        assert_eq!(t["controller"]["k_e"].as_float(), Some(o.best.gains[0]));
        assert_eq!(t["controller"]["k_s"].as_float(), Some(o.best.gains[0]));
        assert_eq!(t["controller"]["k_p"].as_float(), Some(o.best.gains[1]));
        assert_eq!(
            o.compare_verify.controllers[1]
                .campaign
                .as_ref()
                .unwrap()
                .runs,
            6
        );
        for f in [
            "tune.json",
            "compare-tuning/compare.csv",
            "compare-verify/compare.json",
        ] {
            assert!(out.join(f).exists(), "{f}");
        }
        if threads == 1 {
            assert!(out.join("convergence.png").exists());
        }
        outputs.push((
            read(&out, "history.csv"),
            read(&out, "tuned.toml"),
            read(&out, "tune.json"),
        ));
    }
    assert_eq!(outputs[0], outputs[1]);
}

#[test]
fn tune_files_with_problems_name_the_key() {
    let tmp = tempfile::tempdir().unwrap();
    small_campaign(tmp.path());
    for (text, expected) in [
        (
            SMALL_TUNE.replace("key = \"k_p\"", "key = \"k_q\""),
            "controller.k_q: the backstepping controller has no such key",
        ),
        (
            SMALL_TUNE.replace("low = 0.2", "low = 2.0"),
            "gain[1]: the starting controller's k_p = 0.8 is outside",
        ),
        (
            SMALL_TUNE.replace("iterations = 4", "iterations = -4"),
            "iterations: = -4",
        ),
        (
            SMALL_TUNE.replace("saturation = 0.2", "saturatoin = 0.2"),
            "objective.saturatoin: unknown key",
        ),
        (
            SMALL_TUNE.replace("low = 10.0", "low = -10.0"),
            "a log-scale gain needs low > 0",
        ),
    ] {
        let path = tmp.path().join("bad.toml");
        std::fs::write(&path, &text).unwrap();
        let e = tune::load(&path).unwrap_err().to_string();
        assert!(e.contains(expected), "expected {expected:?} in\n{e}");
    }
}

/// A tune file that names one gain twice (in two gains, or twice in one) is refused when it is
/// read, naming the gain: the tuning would set the key to one value and report two.
#[test]
fn a_tune_file_naming_a_gain_twice_is_refused_naming_it() {
    let tmp = tempfile::tempdir().unwrap();
    small_campaign(tmp.path());
    for (text, expected) in [
        (
            SMALL_TUNE.replace("key = \"k_p\"", "key = \"k_e\""),
            "gain[1].keys[0]: `k_e` is tuned by gain[0] already",
        ),
        (
            SMALL_TUNE.replace("[\"k_e\", \"k_z\", \"k_s\"]", "[\"k_e\", \"k_z\", \"k_e\"]"),
            "gain[0].keys[2]: `k_e` is tuned by this gain already",
        ),
    ] {
        let path = tmp.path().join("twice.toml");
        std::fs::write(&path, &text).unwrap();
        let e = tune::load(&path).unwrap_err().to_string();
        assert!(e.contains(expected), "expected {expected:?} in\n{e}");
    }
}

/// The bounded map of the optimiser: inside the bounds for any z, and a round trip.
#[test]
fn the_logit_map_keeps_gains_inside_their_bounds() {
    let g = tune::Gain {
        keys: vec!["k_e".into()],
        low: 3.0,
        high: 300.0,
        log: true,
    };
    for z in [-50.0, -3.0, 0.0, 2.5, 50.0] {
        let v = g.from_z(z);
        assert!((3.0..=300.0).contains(&v), "{z} -> {v}");
    }
    assert!((g.from_z(g.to_z(100.0)) - 100.0).abs() < 1e-9);
    assert!((g.from_z(0.0) - 30.0).abs() < 1e-9, "log midpoint");
}
