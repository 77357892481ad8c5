//! Campaigns: determinism across threads, shards and interruptions; failed runs recorded.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use mmauv::campaign::{self, Ended, Options, RunStatus};

/// A small random campaign: 24 runs of 200 s with dispersed model errors, random phases and a
/// random Gauss-Markov term, so that every kind of random number is exercised.
/// Neither plots nor reports: merges that only move data.
const NONE: mmauv::Outputs = mmauv::Outputs {
    plots: false,
    report: false,
};

const RANDOM: &str = r#"
name = "small-mc"
base = "paper-robustness"
runs = 24
seed = 7
set = ["simulation.duration=200", "simulation.settle_time=50",
       "disturbance.heave=[{kind='gauss-markov', sigma=0.05, tau=20.0}]"]
[success]
max_abs_ey_settled = 0.2
[keep]
worst = 1
[[vary]]
key = "controller.model_error.m11"
uniform = { low = -0.05, high = 0.05 }
[[vary]]
key = "disturbance.surge[0].phase"
normal = { mean = 0.0, sd = 1.0, low = -3.0, high = 3.0 }
[[vary]]
key = "controller.k_w"
choice = [10.0, 15.0]
"#;

fn load(text: &str) -> campaign::Loaded {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("c.toml");
    std::fs::write(&path, text).unwrap();
    campaign::load(path.to_str().unwrap(), &[]).unwrap()
}

/// The message of a campaign file `text` that is refused.
fn load_error(text: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("c.toml");
    std::fs::write(&path, text).unwrap();
    campaign::load(path.to_str().unwrap(), &[])
        .unwrap_err()
        .to_string()
}

/// Writes `journal` as the interrupted folder `cut`'s, resumes it, and checks that it finishes
/// as the uninterrupted `whole` did, with a clean journal of all 24 runs (`what` names the
/// case).
fn resumes_to_the_whole(
    c: &campaign::Loaded,
    whole: &Path,
    cut: &Path,
    journal: &[u8],
    what: &str,
) {
    std::fs::write(cut.join("runs.jsonl"), journal).unwrap();
    let resume = Options {
        resume: true,
        ..opts(2, [0, 1])
    };
    campaign::run(c, cut, &resume, &AtomicBool::new(false), &()).unwrap();
    for f in OUTPUTS {
        assert!(read(whole, f) == read(cut, f), "{what}: {f} differs");
    }
    let (records, skipped) = campaign::journal::read(&cut.join("runs.jsonl")).unwrap();
    assert_eq!(
        (records.len(), skipped),
        (24, 0),
        "{what}: the journal is clean after resuming"
    );
}

fn opts(threads: usize, shard: [u64; 2]) -> Options {
    Options {
        threads: Some(threads),
        shard,
        resume: false,
        force: false,
        plots: false,
        report: true,
        engine: campaign::Engine::default(),
    }
}

fn read(dir: &Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(name).display()))
}

// runs.jsonl is the journal, in the order runs finished: not compared.
const OUTPUTS: [&str; 3] = ["runs.csv", "aggregate.json", "report.html"];

#[test]
fn results_are_identical_for_any_thread_count_and_sharding() {
    let c = load(RANDOM);
    let tmp = tempfile::tempdir().unwrap();
    let stop = AtomicBool::new(false);
    let one = tmp.path().join("one");
    let two = tmp.path().join("two");
    campaign::run(&c, &one, &opts(1, [0, 1]), &stop, &()).unwrap();
    campaign::run(&c, &two, &opts(2, [0, 1]), &stop, &()).unwrap();
    let shards: Vec<_> = (0..3)
        .map(|i| tmp.path().join(format!("shard{i}")))
        .collect();
    for (i, dir) in shards.iter().enumerate() {
        let ended = campaign::run(&c, dir, &opts(2, [i as u64, 3]), &stop, &()).unwrap();
        assert!(matches!(
            ended,
            Ended::Complete {
                aggregate: None,
                ..
            }
        ));
    }
    let merged = tmp.path().join("merged");
    let outputs = mmauv::Outputs {
        plots: false,
        report: true,
    };
    campaign::merge(&shards, &merged, &outputs, false, &()).unwrap();
    for f in OUTPUTS {
        let reference = read(&one, f);
        assert!(reference == read(&two, f), "{f}: 1 vs 2 threads");
        assert!(
            reference == read(&merged, f),
            "{f}: unsharded vs 3 merged shards"
        );
    }
    // The kept worst run was run again in full, and is playable in the campaign's report.
    let worst: Vec<_> = std::fs::read_dir(one.join("worst")).unwrap().collect();
    assert_eq!(worst.len(), 1);
    let folder = worst[0].as_ref().unwrap().path();
    assert!(folder.join("report.html").exists());
    let html = String::from_utf8(read(&one, "report.html")).unwrap();
    let at = html.find(r#"id="mmauv-data">"#).unwrap() + 16;
    let json = &html[at..at + html[at..].find("</script>").unwrap()];
    let data: serde_json::Value = serde_json::from_str(json).unwrap();
    assert_eq!(data["kind"], "campaign");
    let titles: Vec<&str> = data["tables"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["title"].as_str().unwrap())
        .collect();
    assert_eq!(
        titles,
        [
            "Outcome",
            "Kept runs (worst by max_abs_ey_settled), playable below",
            "Chosen metrics over the 24 runs",
            "Every metric over the 24 runs"
        ]
    );
    let run = &data["runs"][0];
    let name = folder.file_name().unwrap().to_string_lossy().into_owned();
    assert_eq!(run["id"], name.as_str());
    let index = name.split("-run").nth(1).unwrap();
    assert!(
        run["label"]
            .as_str()
            .unwrap()
            .starts_with(&format!("worst #1: run {index} (max_abs_ey_settled = ")),
        "{}",
        run["label"]
    );
    assert_eq!(run["rows"], 2001);
    assert_eq!(data["images"], serde_json::json!([]), "no plots asked");
}

#[test]
fn each_runs_values_come_from_the_seed_and_its_index_alone() {
    let c = load(RANDOM).campaign;
    let forward: Vec<_> = (0..24).map(|i| c.values(i)).collect();
    let backward: Vec<_> = (0..24).rev().map(|i| c.values(i)).collect();
    assert!(forward.iter().eq(backward.iter().rev()));
    assert_ne!(forward[0], forward[1]);
    let reseeded = load(&RANDOM.replace("seed = 7", "seed = 8")).campaign;
    assert_ne!(reseeded.values(0), forward[0]);
    // The truncated normal stays in its interval.
    for (values, _) in &forward {
        let phase = values[1].as_float().unwrap();
        assert!((-3.0..=3.0).contains(&phase));
    }
}

/// An interrupted campaign resumes without redoing or duplicating runs and ends identical to an
/// uninterrupted one, also when the journal's last line was torn by a crash.
#[test]
fn an_interrupted_campaign_resumes_to_the_uninterrupted_result() {
    let c = load(RANDOM);
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    campaign::run(&c, &whole, &opts(2, [0, 1]), &AtomicBool::new(false), &()).unwrap();

    let cut = tmp.path().join("cut");
    // Stopped before it starts: nothing done, the folder is a campaign folder.
    let ended = campaign::run(&c, &cut, &opts(2, [0, 1]), &AtomicBool::new(true), &()).unwrap();
    assert_eq!(ended, Ended::Interrupted { done: 0, total: 24 });
    // Part of the journal, as a crash would leave it: ten whole lines and a torn one.
    let journal = read(&whole, "runs.jsonl");
    let lines: Vec<&[u8]> = journal
        .split(|b| *b == b'\n')
        .filter(|l| !l.is_empty())
        .collect();
    let mut partial: Vec<u8> = Vec::new();
    for l in lines.iter().step_by(2).take(10) {
        partial.extend_from_slice(l);
        partial.push(b'\n');
    }
    partial.extend_from_slice(&lines[1][..lines[1].len() / 2]);
    std::fs::write(cut.join("runs.jsonl"), &partial).unwrap();

    let again = campaign::run(&c, &cut, &opts(2, [0, 1]), &AtomicBool::new(false), &());
    assert!(again.unwrap_err().to_string().contains("--resume"));
    let resume = Options {
        resume: true,
        ..opts(2, [0, 1])
    };
    match campaign::run(&c, &cut, &resume, &AtomicBool::new(false), &()).unwrap() {
        Ended::Complete { ran, .. } => assert_eq!(ran, 14),
        other => panic!("{other:?}"),
    }
    for f in OUTPUTS {
        assert!(
            read(&whole, f) == read(&cut, f),
            "{f} differs after resuming"
        );
    }
    // Resuming a complete campaign runs nothing and changes nothing.
    match campaign::run(&c, &cut, &resume, &AtomicBool::new(false), &()).unwrap() {
        Ended::Complete { ran, .. } => assert_eq!(ran, 0),
        other => panic!("{other:?}"),
    }
    assert!(read(&whole, "runs.csv") == read(&cut, "runs.csv"));
    // Another campaign cannot resume this folder.
    let other = load(&RANDOM.replace("seed = 7", "seed = 9"));
    let err = campaign::run(&other, &cut, &resume, &AtomicBool::new(false), &()).unwrap_err();
    assert!(err.to_string().contains("different campaign"), "{err}");
}

#[test]
fn diverged_and_invalid_runs_are_recorded_with_their_reason() {
    let text = r#"
name = "failures"
base = "paper-nominal"
set = ["simulation.duration=30"]
[success]
max_abs_ey = 1.0
[[vary]]
key = "controller.k_w"
values = [10.0, 40.0]
[[vary]]
key = "moving_mass.mass"
normal = { mean = 1.0, sd = 3.0 }
runs = 4
"#;
    // `runs` must come before the tables in TOML: move it up.
    let text = text
        .replace("runs = 4\n", "")
        .replace("[success]", "runs = 4\n[success]");
    let c = load(&text);
    let tmp = tempfile::tempdir().unwrap();
    let ended = campaign::run(
        &c,
        tmp.path(),
        &opts(2, [0, 1]),
        &AtomicBool::new(false),
        &(),
    )
    .unwrap();
    let Ended::Complete {
        aggregate: Some(a), ..
    } = ended
    else {
        panic!("{ended:?}")
    };
    assert_eq!(a.runs, 8);
    assert!(a.diverged > 0, "{a:?}");
    assert!(a.invalid > 0, "{a:?}");
    assert_eq!(a.ok + a.diverged + a.invalid, 8);
    let (records, _) = campaign::journal::read(&tmp.path().join("runs.jsonl")).unwrap();
    for r in records.values() {
        match r.status {
            RunStatus::Ok => assert!(r.reason.is_none()),
            RunStatus::Diverged => assert!(r.reason.as_ref().unwrap().contains("diverged at t = ")),
            RunStatus::Invalid => assert!(r.reason.as_ref().unwrap().contains("moving_mass.mass")),
        }
    }
    // The finish of the process that ran them (records kept as they were written) and a
    // finish from the journal (resuming the complete campaign) write the same files.
    let written = OUTPUTS.map(|f| read(tmp.path(), f));
    let resume = Options {
        resume: true,
        ..opts(2, [0, 1])
    };
    campaign::run(&c, tmp.path(), &resume, &AtomicBool::new(false), &()).unwrap();
    for (f, bytes) in OUTPUTS.iter().zip(&written) {
        assert!(read(tmp.path(), f) == *bytes, "{f} differs when read back");
    }
    let csv = String::from_utf8(read(tmp.path(), "runs.csv")).unwrap();
    assert_eq!(csv.lines().count(), 9);
    assert!(
        csv.lines()
            .next()
            .unwrap()
            .starts_with("index,controller.k_w,moving_mass.mass,status,success,")
    );
}

#[test]
fn bad_campaign_files_name_the_key() {
    let cases = [
        ("base = 'nope'", "nope"),
        (
            "base = 'paper-nominal'\n[[vary]]\nkey = 'controller.k_ee'\nvalues = [1.0]",
            "did you mean `k_e`?",
        ),
        (
            "base = 'paper-nominal'\n[[vary]]\nkey = 'controller.k_e'\nvalues = [-1.0]",
            "vary[0]",
        ),
        (
            "base = 'paper-nominal'\n[[vary]]\nkey = 'controller.k_e'\nuniform = { low = 2.0, high = 1.0 }\ngrid = { low = 1.0, high = 2.0, n = 3 }",
            "exactly one of",
        ),
        (
            "base = 'paper-nominal'\nruns = 10\n[success]\nmax_abs_exx = 0.1",
            "did you mean `max_abs_ex`?",
        ),
        ("base = 'paper-nominal'", "runs: missing"),
        (
            "base = 'paper-nominal'\nruns = 2\ncolour = 1",
            "colour: unknown key",
        ),
        (
            "base = 'paper-nominal'\nruns = 2\nset = ['controller.k_e=-4']",
            "controller.k_e",
        ),
        // Specs that say two things.
        (
            "base = 'paper-nominal'\nruns = 2\n[[vary]]\nkey = 'controller.k_e'\nvalues = [20.0, 30.0]\n[[vary]]\nkeys = ['controller.k_z', 'controller.k_e']\nuniform = { low = 10.0, high = 40.0 }",
            "vary[1]: `controller.k_e` is varied by vary[0] already",
        ),
        (
            "base = 'paper-nominal'\nruns = 2\n[[vary]]\nkey = 'controller.k_e'\nkeys = ['controller.k_z']\nvalues = [20.0]",
            "either `key` or `keys`, not both",
        ),
        (
            "base = 'paper-nominal'\nruns = 2\n[[vary]]\nkeys = ['controller.k_e', 'controller.k_e']\nvalues = [20.0]",
            "listed twice",
        ),
        (
            "base = 'paper-nominal'\nruns = 2\n[[vary]]\nkey = 'simulation.seed'\nuniform = { low = 0.0, high = 100.0 }",
            "whole numbers needs `values` or `choice`",
        ),
        (
            "base = 'paper-nominal'\nruns = 2\n[[vary]]\nkey = 'controller..k_e'\nvalues = [20.0]",
            "two dots in a row",
        ),
        (
            "base = 'paper-nominal'\nruns = 2\nset = ['.controller.k_e=20']",
            "leading dot",
        ),
    ];
    for (body, word) in cases {
        let err = load_error(&format!("name = 'bad'\n{body}\n"));
        assert!(err.contains(word), "`{body}`: `{err}` lacks `{word}`");
    }
}

/// `[[vary]]` keys that set (part of) one value twice are refused when the campaign is read,
/// naming both keys and why they overlap: a table and one of its own keys, one key spelt two
/// ways (`[0]` and `[00]`), in two entries or in one. Otherwise each run takes only one of the
/// values, and runs.csv lists the other, which no run used.
#[test]
fn overlapping_vary_keys_are_refused_naming_both() {
    let cases = [
        (
            "[[vary]]\nkey = 'controller.model_error'\nchoice = [{ m11 = 0.01 }, { m11 = 0.02 }]\n[[vary]]\nkey = 'controller.model_error.m11'\nuniform = { low = -0.05, high = 0.05 }",
            "vary[1]: `controller.model_error.m11` overlaps `controller.model_error` of vary[0]: `controller.model_error` holds `controller.model_error.m11`",
        ),
        (
            "[[vary]]\nkey = 'controller.k_e'\nuniform = { low = 10.0, high = 30.0 }\n[[vary]]\nkey = 'controller'\nchoice = [{ kind = 'backstepping' }]",
            "vary[1]: `controller` overlaps `controller.k_e` of vary[0]: `controller` holds `controller.k_e`",
        ),
        (
            "[[vary]]\nkey = 'disturbance.surge[0].phase'\nuniform = { low = 0.0, high = 1.0 }\n[[vary]]\nkey = 'disturbance.surge[00].phase'\nuniform = { low = 2.0, high = 3.0 }",
            "vary[1]: `disturbance.surge[00].phase` overlaps `disturbance.surge[0].phase` of vary[0]: `disturbance.surge[0].phase` and `disturbance.surge[00].phase` are one key, disturbance.surge[0].phase",
        ),
        (
            "[[vary]]\nkeys = ['disturbance.surge[0].phase', 'disturbance.surge[000].phase']\nuniform = { low = 0.0, high = 1.0 }",
            "vary[0].keys[1]: `disturbance.surge[0].phase` and `disturbance.surge[000].phase` are one key",
        ),
        (
            "[[vary]]\nkeys = ['controller.model_error.m11', 'controller.model_error']\nvalues = [0.01]",
            "vary[0].keys[1]: `controller.model_error` holds `controller.model_error.m11`",
        ),
    ];
    for (body, word) in cases {
        let err = load_error(&format!(
            "name = 'overlap'\nbase = 'paper-robustness'\nruns = 2\n{body}\n"
        ));
        assert!(err.contains(word), "`{body}`: `{err}` lacks `{word}`");
    }
    // Keys that only look alike are kept apart: other items, other keys of one table.
    let text = "name = 'apart'\nbase = 'paper-robustness'\nruns = 2\n[[vary]]\nkey = 'controller.model_error.m11'\nvalues = [0.01]\n[[vary]]\nkey = 'controller.model_error.m22'\nvalues = [0.01]\n[[vary]]\nkey = 'disturbance.surge[0].phase'\nvalues = [0.5]\n";
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("c.toml");
    std::fs::write(&path, text).unwrap();
    campaign::load(path.to_str().unwrap(), &[]).unwrap();
}

/// Every record a campaign writes has the shape its journal reader asks of a record of that
/// campaign (values of every kind, ok, diverged and invalid runs): none is ever dropped.
#[test]
fn every_record_a_campaign_writes_has_its_shape() {
    let text = r#"
name = "shapes"
base = "paper-nominal"
runs = 4
set = ["simulation.duration=30"]
[[vary]]
key = "controller.k_w"
values = [10.0, 40.0]
[[vary]]
key = "moving_mass.mass"
normal = { mean = 1.0, sd = 3.0 }
[[vary]]
key = "simulation.seed"
choice = [1, 2]
[[vary]]
key = "controller.model_error"
choice = [{ m11 = 0.01 }, { m11 = -0.01 }]
"#;
    for c in [load(text), load(RANDOM)] {
        let tmp = tempfile::tempdir().unwrap();
        campaign::run(
            &c,
            tmp.path(),
            &opts(2, [0, 1]),
            &AtomicBool::new(false),
            &(),
        )
        .unwrap();
        let journal = tmp.path().join("runs.jsonl");
        let mut statuses = std::collections::BTreeSet::new();
        let skipped = campaign::journal::scan_as(
            &journal,
            campaign::journal::Shape::Of(&c.campaign),
            |r, _| {
                statuses.insert(format!("{:?}", r.status));
                Ok(())
            },
        )
        .unwrap();
        assert_eq!(skipped, 0, "{}", c.campaign.name);
        if c.campaign.name == "shapes" {
            assert_eq!(
                statuses.len(),
                3,
                "ok, diverged and invalid runs: {statuses:?}"
            );
        }
    }
}

/// A journal line of the wrong shape (edited by hand, or from another campaign) is read as an
/// unreadable line: dropped, and its run done again on resume, so that runs.csv and the
/// statistics are those of the runs the campaign made.
#[test]
fn a_record_of_the_wrong_shape_is_dropped_and_its_run_done_again() {
    use serde_json::{Value, json};
    let c = load(RANDOM);
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    campaign::run(&c, &whole, &opts(2, [0, 1]), &AtomicBool::new(false), &()).unwrap();
    let journal = String::from_utf8(read(&whole, "runs.jsonl")).unwrap();
    let lines: Vec<&str> = journal.lines().collect();
    type Forge = fn(&mut Value);
    let forgeries: [(&str, Forge); 11] = [
        ("a string for a value", |r| r["values"][0] = json!("big")),
        ("a value no run drew", |r| r["values"][0] = json!(0.0123)),
        ("a value too few", |r| {
            r["values"].as_array_mut().unwrap().pop();
        }),
        ("a value too many", |r| {
            r["values"].as_array_mut().unwrap().push(json!(1.0))
        }),
        ("no metrics", |r| r["metrics"] = json!([])),
        ("a metric too few", |r| {
            r["metrics"].as_array_mut().unwrap().pop();
        }),
        ("ok with a reason", |r| r["reason"] = json!("no reason")),
        ("invalid with metrics", |r| {
            r["status"] = json!("invalid");
            r["reason"] = json!("forged");
        }),
        ("a counter of no controller", |r| {
            r["counters"] = json!({ "forged": 3 })
        }),
        ("an envelope cut short", |r| {
            r["env"].as_array_mut().unwrap().truncate(10)
        }),
        ("an index of no run", |r| r["i"] = json!(24)),
    ];
    for (what, forge) in forgeries {
        let cut = tmp.path().join(what.replace(' ', "-"));
        campaign::run(&c, &cut, &opts(1, [0, 1]), &AtomicBool::new(true), &()).unwrap();
        let mut text = String::new();
        for (k, line) in lines.iter().enumerate() {
            if k == 3 {
                let mut r: Value = serde_json::from_str(line).unwrap();
                forge(&mut r);
                text.push_str(&serde_json::to_string(&r).unwrap());
            } else {
                text.push_str(line);
            }
            text.push('\n');
        }
        resumes_to_the_whole(&c, &whole, &cut, text.as_bytes(), what);
    }
}

#[test]
fn the_presets_load_and_have_the_advertised_sizes() {
    let sizes = [
        ("paper-robustness-mc", 1000),
        ("paper-region-of-attraction", 1875),
        ("paper-gain-sweep", 41),
    ];
    for (name, runs) in sizes {
        let c = campaign::load(name, &[]).unwrap().campaign;
        assert_eq!(c.total_runs(), runs, "{name}");
    }
}

/// FINDINGS.md 3: a sweep of too many runs is refused before any of its values is probed.
#[test]
fn a_huge_sweep_is_refused_at_once() {
    let axis = |k: &str| {
        format!(
            "[[vary]]\nkey = \"controller.{k}\"\ngrid = {{ low = 1.0, high = 2.0, n = 100000 }}\n"
        )
    };
    let text = format!(
        "name = \"g\"\nbase = \"paper-nominal\"\n{}{}{}",
        axis("k_e"),
        axis("k_z"),
        axis("k_s")
    );
    let start = std::time::Instant::now();
    let err = mmauv::campaign::spec::parse(&text, "g", std::path::Path::new("."), &[])
        .expect_err("1e15 runs is too many");
    assert!(err.to_string().contains("at most 1e8"), "{err}");
    assert!(start.elapsed().as_secs_f64() < 1.0, "{:?}", start.elapsed());
}

/// A campaign's name names its output folder: `..`, a hidden name or a path is refused, with
/// the same rule as a scenario's name.
#[test]
fn campaign_names_must_make_a_folder_name() {
    for bad in ["..", ".hidden", "a/b", "with space"] {
        let text = format!("name = {bad:?}\nbase = \"paper-nominal\"\nruns = 2\n");
        let err = mmauv::campaign::spec::parse(&text, "c", std::path::Path::new("."), &[])
            .expect_err(bad);
        assert!(
            err.to_string().contains("it names the output folder"),
            "{bad:?}: {err}"
        );
    }
    let ok = "name = \"my-mc_1.0\"\nbase = \"paper-nominal\"\nruns = 2\n";
    mmauv::campaign::spec::parse(ok, "c", std::path::Path::new("."), &[]).unwrap();
}

/// Every way a journal can end after a crash resumes to the uninterrupted result: a torn last
/// record, a whole last record without its newline, trailing garbage with or without a
/// newline, and blank lines. Appending then always starts on a fresh line.
#[test]
fn every_ending_of_a_journal_resumes_to_the_same_result() {
    let c = load(RANDOM);
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    campaign::run(&c, &whole, &opts(2, [0, 1]), &AtomicBool::new(false), &()).unwrap();
    let journal = read(&whole, "runs.jsonl");
    let lines: Vec<&[u8]> = journal
        .split(|b| *b == b'\n')
        .filter(|l| !l.is_empty())
        .collect();
    let head = |n: usize| -> Vec<u8> {
        let mut v = Vec::new();
        for l in &lines[..n] {
            v.extend_from_slice(l);
            v.push(b'\n');
        }
        v
    };
    let endings: Vec<(&str, Vec<u8>)> = vec![
        ("torn record", [head(8), lines[8][..40].to_vec()].concat()),
        ("no final newline", head(9)[..head(9).len() - 1].to_vec()),
        (
            "trailing garbage",
            [head(9), b"}}not json".to_vec()].concat(),
        ),
        (
            "trailing garbage line",
            [head(9), b"#!@\n".to_vec()].concat(),
        ),
        (
            "blank lines",
            [head(5), b"\n\n".to_vec(), head(9)[..].to_vec()].concat(),
        ),
        (
            "a record twice",
            [head(9), lines[3].to_vec(), b"\n".to_vec()].concat(),
        ),
    ];
    for (what, bytes) in endings {
        let cut = tmp.path().join(what.replace(' ', "-"));
        campaign::run(&c, &cut, &opts(1, [0, 1]), &AtomicBool::new(true), &()).unwrap();
        resumes_to_the_whole(&c, &whole, &cut, &bytes, what);
    }
}

/// `merge` never modifies or deletes its inputs: an --out that is a shard (however spelt) is
/// refused, even with --force; a folder holding a campaign needs --force; a merge of incomplete
/// shards writes nothing at all; and the shards' files are byte for byte what they were.
#[test]
fn merge_never_touches_its_inputs_and_a_failed_merge_leaves_nothing() {
    let c = load(RANDOM);
    let tmp = tempfile::tempdir().unwrap();
    let stop = AtomicBool::new(false);
    let shards: Vec<_> = (0..2)
        .map(|i| tmp.path().join(format!("shard-{i}")))
        .collect();
    for (i, dir) in shards.iter().enumerate() {
        campaign::run(&c, dir, &opts(1, [i as u64, 2]), &stop, &()).unwrap();
    }
    let snapshot = |dirs: &[std::path::PathBuf]| -> Vec<Vec<u8>> {
        dirs.iter()
            .flat_map(|d| {
                ["runs.jsonl", "state.json", "campaign.toml", "base.toml"].map(|f| read(d, f))
            })
            .collect()
    };
    let before = snapshot(&shards);
    let spelt_otherwise = tmp.path().join("shard-0/../shard-0/.");
    for out in [shards[0].clone(), spelt_otherwise] {
        for force in [false, true] {
            let err = campaign::merge(&shards, &out, &NONE, force, &()).unwrap_err();
            assert!(err.to_string().contains("one of the shards"), "{err}");
        }
    }
    // Incomplete: only one shard. Nothing is written, not even the folder.
    let out = tmp.path().join("merged");
    let err = campaign::merge(&shards[..1], &out, &NONE, false, &()).unwrap_err();
    assert!(err.to_string().contains("12 of the 24 runs"), "{err}");
    assert!(!out.exists());
    // A folder holding a campaign (here a finished one) needs --force; the merge then
    // replaces it.
    let other = tmp.path().join("other");
    campaign::run(&c, &other, &opts(2, [0, 1]), &stop, &()).unwrap();
    let err = campaign::merge(&shards, &other, &NONE, false, &()).unwrap_err();
    assert!(err.to_string().contains("holds a campaign"), "{err}");
    assert!(
        other.join("runs.jsonl").exists(),
        "a refused merge deleted the folder's journal"
    );
    campaign::merge(&shards, &other, &NONE, true, &()).unwrap();
    campaign::merge(&shards, &out, &NONE, false, &()).unwrap();
    assert!(read(&out, "runs.csv") == read(&other, "runs.csv"));
    // A merge into a folder with someone else's files is refused, and they stay.
    let mixed = tmp.path().join("mixed");
    std::fs::create_dir_all(&mixed).unwrap();
    std::fs::write(mixed.join("notes.txt"), "mine").unwrap();
    assert!(campaign::merge(&shards, &mixed, &NONE, false, &()).is_err());
    assert_eq!(
        std::fs::read_to_string(mixed.join("notes.txt")).unwrap(),
        "mine"
    );
    assert_eq!(snapshot(&shards), before, "the shards changed");
}

/// A campaign started into a folder that holds someone else's files is refused, and with
/// --force it writes beside them but never over them: a user's `worst/` or `runs.csv` stays.
#[test]
fn a_campaign_never_deletes_or_overwrites_files_it_did_not_write() {
    let c = load(RANDOM);
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("c");
    std::fs::create_dir_all(dir.join("worst")).unwrap();
    std::fs::write(dir.join("worst/mine.txt"), "mine").unwrap();
    std::fs::write(dir.join("notes.txt"), "notes").unwrap();
    let stop = AtomicBool::new(false);
    let err = campaign::run(&c, &dir, &opts(2, [0, 1]), &stop, &()).unwrap_err();
    assert!(err.to_string().contains("did not write"), "{err}");
    let forced = Options {
        force: true,
        ..opts(2, [0, 1])
    };
    let err = campaign::run(&c, &dir, &forced, &stop, &()).unwrap_err();
    assert!(err.to_string().contains("worst"), "{err}");
    std::fs::remove_dir_all(dir.join("worst")).unwrap();
    campaign::run(&c, &dir, &forced, &stop, &()).unwrap();
    assert_eq!(
        std::fs::read_to_string(dir.join("notes.txt")).unwrap(),
        "notes"
    );
    assert!(dir.join("worst").is_dir() && dir.join("runs.csv").exists());
    // Leftover temporary files of a killed mmauv are cleared on the next resume.
    std::fs::write(dir.join(".runs.csv.tmp-424242"), "half").unwrap();
    let resume = Options {
        resume: true,
        ..forced
    };
    campaign::run(&c, &dir, &resume, &stop, &()).unwrap();
    assert!(!dir.join(".runs.csv.tmp-424242").exists());
    assert_eq!(
        std::fs::read_to_string(dir.join("notes.txt")).unwrap(),
        "notes"
    );
}

/// Every file under `dir` (relative path, contents), the lock file aside, in order.
fn tree(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                todo.push(path);
            } else if path.file_name().unwrap() != ".mmauv.lock" {
                let name = path.strip_prefix(dir).unwrap().display().to_string();
                files.push((name, std::fs::read(&path).unwrap()));
            }
        }
    }
    files.sort();
    files
}

/// A campaign started with --force in the folder of another one (whose outputs are removed
/// while the new runs compute) leaves exactly what it leaves in a new folder: nothing of the
/// other campaign, its plots and worst runs' folders included, and the same bytes (the journal as a
/// set of lines, in completion order).
#[test]
fn a_forced_campaign_leaves_nothing_of_the_one_before() {
    let keep_two = RANDOM.replace("worst = 1", "worst = 2");
    let before = load(&keep_two.replace("seed = 7", "seed = 8"));
    let c = load(RANDOM);
    let tmp = tempfile::tempdir().unwrap();
    let (fresh, forced) = (tmp.path().join("fresh"), tmp.path().join("forced"));
    let stop = AtomicBool::new(false);
    let with_report = opts(2, [0, 1]);
    // The one before with plots (when this build has them), which the new one does not write.
    let with_plots = Options {
        plots: mmauv::HAS_PLOTS,
        ..with_report
    };
    campaign::run(&before, &forced, &with_plots, &stop, &()).unwrap();
    let force = Options {
        force: true,
        ..with_report
    };
    campaign::run(&c, &forced, &force, &stop, &()).unwrap();
    campaign::run(&c, &fresh, &with_report, &stop, &()).unwrap();
    let sorted_journal = |files: Vec<(String, Vec<u8>)>| -> Vec<(String, Vec<u8>)> {
        files
            .into_iter()
            .map(|(name, bytes)| {
                if name != "runs.jsonl" {
                    return (name, bytes);
                }
                let mut lines: Vec<&[u8]> = bytes.split(|b| *b == b'\n').collect();
                lines.sort();
                (name, lines.join(&b'\n'))
            })
            .collect()
    };
    let (want, got) = (sorted_journal(tree(&fresh)), sorted_journal(tree(&forced)));
    let names = |t: &[(String, Vec<u8>)]| t.iter().map(|f| f.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(&got), names(&want));
    for ((name, a), (_, b)) in want.iter().zip(&got) {
        assert!(a == b, "{name} differs after --force over another campaign");
    }
}

/// Worker threads are checked against the machine at once, not after spawning them.
#[test]
fn absurd_thread_counts_are_refused_at_once() {
    let c = load(RANDOM);
    let tmp = tempfile::tempdir().unwrap();
    for n in [0, 5000, 100_000_000] {
        let started = std::time::Instant::now();
        let err = campaign::run(
            &c,
            tmp.path(),
            &opts(n, [0, 1]),
            &AtomicBool::new(false),
            &(),
        )
        .unwrap_err();
        assert!(err.to_string().contains(&format!("--threads {n}")), "{err}");
        assert!(started.elapsed().as_secs() < 5);
    }
    assert!(!tmp.path().join("state.json").exists());
}

/// A user's file inside a kept run blocks nothing and is never lost: `--resume` of the finished
/// campaign goes on, `--force` runs it again beside the file, and so does a forced merge over it
/// (the old campaign is not removed first only to fail). Folders inside another output folder,
/// a kept run or a shard, are refused to a run or a merge of their own before anything is
/// written.
#[test]
fn a_users_file_inside_a_kept_run_is_kept_and_blocks_nothing() {
    let c = load(RANDOM);
    let tmp = tempfile::tempdir().unwrap();
    let stop = AtomicBool::new(false);
    let (dir, fresh) = (tmp.path().join("c"), tmp.path().join("fresh"));
    campaign::run(&c, &dir, &opts(2, [0, 1]), &stop, &()).unwrap();
    campaign::run(&c, &fresh, &opts(2, [0, 1]), &stop, &()).unwrap();
    let kept = std::fs::read_dir(dir.join("worst"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.is_dir())
        .expect("a kept run");
    let notes = kept.join("notes.txt");
    std::fs::write(&notes, "mine").unwrap();
    let resume = Options {
        resume: true,
        ..opts(2, [0, 1])
    };
    let forced = Options {
        force: true,
        ..opts(2, [0, 1])
    };
    match campaign::run(&c, &dir, &resume, &stop, &()).unwrap() {
        Ended::Complete { ran, .. } => assert_eq!(ran, 0),
        other => panic!("{other:?}"),
    }
    campaign::run(&c, &dir, &forced, &stop, &()).unwrap();
    assert_eq!(std::fs::read_to_string(&notes).unwrap(), "mine");
    assert!(read(&dir, "runs.csv") == read(&fresh, "runs.csv"));
    assert!(
        kept.join("summary.json").exists(),
        "the kept run, beside the notes"
    );

    let shards: Vec<_> = (0..2)
        .map(|i| tmp.path().join(format!("shard-{i}")))
        .collect();
    for (i, shard) in shards.iter().enumerate() {
        campaign::run(&c, shard, &opts(1, [i as u64, 2]), &stop, &()).unwrap();
    }
    campaign::merge(&shards, &dir, &NONE, true, &()).unwrap();
    assert_eq!(std::fs::read_to_string(&notes).unwrap(), "mine");
    assert!(read(&dir, "runs.csv") == read(&fresh, "runs.csv"));

    let inside_shard = shards[0].join("merged");
    for force in [false, true] {
        let err = campaign::merge(&shards, &inside_shard, &NONE, force, &()).unwrap_err();
        assert!(err.to_string().contains("is inside"), "{err}");
    }
    assert!(!inside_shard.exists());
    let s = crate::util::scenario("paper-nominal", &["simulation.duration=5"]);
    for inside in [kept.clone(), dir.join("worst/new")] {
        let options = mmauv::RunOptions {
            outputs: NONE,
            force: true,
        };
        let err = mmauv::run_to_dir(&s, &inside, options).unwrap_err();
        assert!(
            err.to_string()
                .contains("holds a campaign written by mmauv"),
            "{err}"
        );
    }
    assert!(!dir.join("worst/new").exists());
    assert_eq!(std::fs::read_to_string(&notes).unwrap(), "mine");
    assert!(kept.join("summary.json").exists());
}

/// A campaign whose runs end before `settle_time` (so no run has a `_settled` metric) draws its
/// plots with those panels empty instead of panicking in the plotting library.
#[test]
fn a_campaign_without_settled_metrics_draws_its_plots() {
    let c = load(
        r#"
name = "unsettled"
base = "paper-nominal"
runs = 3
seed = 1
set = ["simulation.duration=20"]
[[vary]]
key = "controller.k_w"
uniform = { low = 10.0, high = 20.0 }
"#,
    );
    let tmp = tempfile::tempdir().unwrap();
    let with_plots = Options {
        plots: mmauv::HAS_PLOTS,
        ..opts(1, [0, 1])
    };
    campaign::run(&c, tmp.path(), &with_plots, &AtomicBool::new(false), &()).unwrap();
    assert!(!mmauv::HAS_PLOTS || tmp.path().join("histograms.png").exists());
}

/// A merge reads its shards' records with the campaign's shape: a record edited to values no
/// run drew is unreadable, so the merge says the run is missing (writing nothing) instead of
/// listing those values, and the shard's resume does the run again.
#[test]
fn a_merge_drops_a_shard_record_of_another_shape() {
    let c = load(RANDOM);
    let tmp = tempfile::tempdir().unwrap();
    let stop = AtomicBool::new(false);
    let whole = tmp.path().join("whole");
    campaign::run(&c, &whole, &opts(2, [0, 1]), &stop, &()).unwrap();
    let shards: Vec<_> = (0..2)
        .map(|i| tmp.path().join(format!("shard-{i}")))
        .collect();
    for (i, dir) in shards.iter().enumerate() {
        campaign::run(&c, dir, &opts(1, [i as u64, 2]), &stop, &()).unwrap();
    }
    let journal = shards[0].join("runs.jsonl");
    let text = std::fs::read_to_string(&journal).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut r: serde_json::Value = serde_json::from_str(&lines[0]).unwrap();
    r["values"][0] = serde_json::json!(0.0123);
    lines[0] = serde_json::to_string(&r).unwrap();
    std::fs::write(&journal, lines.join("\n") + "\n").unwrap();
    let out = tmp.path().join("merged");
    let err = campaign::merge(&shards, &out, &NONE, false, &()).unwrap_err();
    assert!(err.to_string().contains("23 of the 24 runs"), "{err}");
    assert!(!out.exists());
    let resume = Options {
        resume: true,
        ..opts(1, [0, 2])
    };
    campaign::run(&c, &shards[0], &resume, &stop, &()).unwrap();
    campaign::merge(&shards, &out, &NONE, false, &()).unwrap();
    assert!(read(&out, "runs.csv") == read(&whole, "runs.csv"));
}
