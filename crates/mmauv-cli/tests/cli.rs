//! The `mmauv` binary: output files, exit codes and messages.

use std::path::Path;
use std::process::{Command, Output};

fn mmauv(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mmauv"))
        .args(args)
        .current_dir(cwd)
        .env_remove("RUST_BACKTRACE")
        .env_remove("RUST_LIB_BACKTRACE")
        .output()
        .expect("the binary runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

const CONTRACT: &str = "t,x,y,theta,u,v,r,s,s_dot,w1,x_d,y_d,ex,ey,e1,e2,F,s_c,w1c,V3";

#[test]
fn run_writes_every_output_and_each_parses() {
    let dir = tempfile::tempdir().unwrap();
    let out = mmauv(&["run"], dir.path());
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("paper-nominal: ok") && stdout.contains("max |x - x_d|"),
        "{stdout}"
    );
    let run = dir.path().join("out/paper-nominal");

    let mut rdr = csv::Reader::from_path(run.join("timeseries.csv")).unwrap();
    let header: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(header[..20].join(","), CONTRACT);
    let rows: Vec<csv::StringRecord> = rdr.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 10001);
    assert_eq!(&rows[0][0], "0.0");
    assert_eq!(rows[10000][0].parse::<f64>().unwrap(), 1000.0);
    for row in [&rows[0], &rows[5000], &rows[10000]] {
        for field in row.iter() {
            field.parse::<f64>().unwrap();
        }
    }

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "ok");
    assert_eq!(summary["t_end"], 1000.0);
    for key in [
        "max_abs_ex",
        "max_abs_ey",
        "rms_ex",
        "rms_ey",
        "max_abs_e2",
        "max_abs_ex_settled",
        "max_abs_ey_settled",
        "rms_ex_settled",
        "rms_ey_settled",
        "max_abs_e2_settled",
        "max_abs_s",
        "f_min",
        "f_max",
        "frac_f_saturated",
        "frac_s_saturated",
        "end_stop_contacts",
        "a_guard_samples",
    ] {
        assert!(summary[key].is_number(), "summary.json lacks {key}");
    }

    let resolved = std::fs::read_to_string(run.join("scenario.toml")).unwrap();
    let again = mmauv::scenario::parse(
        &resolved,
        mmauv::scenario::Origin::Preset("x"),
        Path::new("."),
        &[],
    )
    .unwrap();
    assert_eq!(
        again.scenario,
        mmauv::scenario::load("paper-nominal", &[])
            .unwrap()
            .scenario
    );

    for stem in ["trajectory", "errors", "mass", "thrust"] {
        let png = image::open(run.join(format!("{stem}.png"))).unwrap();
        assert!(png.width() >= 1000 && png.height() >= 600, "{stem}.png");
        let svg = std::fs::read_to_string(run.join(format!("{stem}.svg"))).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{stem}.svg"
        );
    }
    let report = std::fs::read_to_string(run.join("report.html")).unwrap();
    assert!(
        report.starts_with("<!doctype html>"),
        "report.html is a page"
    );
    assert!(
        report.contains(
            r#"<script type="application/json" id="mmauv-data">{"format":"mmauv-report""#
        ),
        "report.html holds its data"
    );
    assert!(
        (500_000..2_000_000).contains(&report.len()),
        "report.html: {} bytes",
        report.len()
    );
    assert!(stdout.contains("report.html summary.json"), "{stdout}");
    // Nothing temporary is left behind: the hidden files are the folder's lock and the list of
    // files mmauv wrote there.
    let mut hidden: Vec<String> = std::fs::read_dir(&run)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    hidden.sort();
    assert_eq!(hidden, [".mmauv-files", ".mmauv.lock"]);
}

#[test]
fn a_bad_scenario_exits_2_names_the_key_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("bad.toml"),
        "name = 'bad'\n[controller]\nk_e = -30\n[vehicle]\nm11 = 'heavy'\n",
    )
    .unwrap();
    let out = mmauv(&["run", "bad.toml", "--out", "results"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(err.contains("2 problems"), "{err}");
    assert!(err.contains("bad.toml:3:1: controller.k_e: = -30"), "{err}");
    assert!(
        err.contains("bad.toml:5:1: vehicle.m11: expected a mass, kg, found a string"),
        "{err}"
    );
    assert!(
        !err.contains("stack backtrace") && !err.contains("panicked"),
        "{err}"
    );
    assert!(!dir.path().join("results").exists());
    assert!(!dir.path().join("out").exists());

    let out = mmauv(&["run", "--set", "controller.k_ee=3"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(
        err.contains("--set controller.k_ee=3: controller.k_ee: unknown key; did you mean `k_e`?"),
        "{err}"
    );

    let out = mmauv(&["run", "--set", "controller.k_e"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("expected KEY=VALUE"));

    let out = mmauv(&["run", "no-such.toml"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("presets: paper-nominal"));
}

#[test]
fn show_then_run_of_the_printed_toml_gives_the_presets_result() {
    let dir = tempfile::tempdir().unwrap();
    for preset in ["paper-nominal", "paper-robustness"] {
        let shown = mmauv(&["show", preset], dir.path());
        assert!(shown.status.success());
        let file = format!("{preset}.toml");
        std::fs::write(dir.path().join(&file), &shown.stdout).unwrap();
        let a = mmauv(&["run", preset, "--out", "a", "--no-plots"], dir.path());
        let b = mmauv(&["run", &file, "--out", "b", "--no-plots"], dir.path());
        assert!(a.status.success() && b.status.success());
        for f in [
            "timeseries.csv",
            "summary.json",
            "scenario.toml",
            "report.html",
        ] {
            let (x, y) = (
                std::fs::read(dir.path().join("a").join(f)).unwrap(),
                std::fs::read(dir.path().join("b").join(f)).unwrap(),
            );
            assert!(x == y, "{preset}: {f} differs");
        }
    }
}

#[test]
fn a_diverged_run_exits_1_and_still_writes_its_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let out = mmauv(
        &[
            "run",
            "--set",
            "controller.k_w=40",
            "--out",
            "d",
            "--no-plots",
        ],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("warning: --set controller.k_w=40") && err.contains("unstable"),
        "{err}"
    );
    assert!(
        err.contains("error: the simulation diverged at t = "),
        "{err}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("d/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["status"], "diverged");
    assert!(summary["divergence"].as_str().unwrap().contains("state:"));
    let rows = csv::Reader::from_path(dir.path().join("d/timeseries.csv"))
        .unwrap()
        .records()
        .count();
    assert_eq!(rows as u64, summary["samples"].as_u64().unwrap());
}

#[test]
fn presets_check_and_help_answer() {
    let dir = tempfile::tempdir().unwrap();
    let out = mmauv(&["presets"], dir.path());
    assert!(text(&out.stdout).contains("paper-robustness"));
    let out = mmauv(
        &[
            "check",
            "paper-robustness",
            "--set",
            "simulation.duration=50",
        ],
        dir.path(),
    );
    assert!(out.status.success());
    assert!(text(&out.stdout).contains("valid scenario `paper-robustness`"));
    let out = mmauv(&["show", "nope"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    let out = mmauv(&["frobnicate"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    let out = mmauv(
        &["check", "paper-nominal", "--set", "simulation.step=0.0"],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("simulation.step"));
    assert!(!dir.path().join("out").exists(), "check writes nothing");
}

#[test]
fn an_unwritable_output_location_is_reported_before_the_run() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("file"), "").unwrap();
    let out = mmauv(&["run", "--out", "file/sub", "--no-plots"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(err.contains("cannot write file/sub"), "{err}");
}

#[test]
fn no_report_skips_the_report_and_animate_draws_a_gif_of_a_stretch() {
    let dir = tempfile::tempdir().unwrap();
    let args = ["run", "paper-robustness", "--set", "simulation.duration=60"];
    let out = mmauv(
        &[&args[..], &["--out", "r", "--no-plots", "--no-report"]].concat(),
        dir.path(),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let run = dir.path().join("r");
    assert!(run.join("summary.json").exists() && !run.join("report.html").exists());

    let out = mmauv(
        &[
            "animate", "r", "--from", "20", "--to", "30", "--fps", "10", "--size", "300x200",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("51 frames, 5.1 s at 10 frames a second, x2"),
        "{}",
        text(&out.stdout)
    );
    let gif = std::fs::read(run.join("animation.gif")).unwrap();
    assert!(
        gif.starts_with(b"GIF89a") && gif.ends_with(b";"),
        "a whole GIF"
    );
    assert_eq!(&gif[6..10], &[44, 1, 200, 0], "300 x 200 px");
    let again = mmauv(
        &[
            "animate", "r", "--from", "20", "--to", "30", "--fps", "10", "--size", "300x200",
            "--out", "b.gif",
        ],
        dir.path(),
    );
    assert!(again.status.success());
    assert!(
        std::fs::read(dir.path().join("b.gif")).unwrap() == gif,
        "the same bytes every time"
    );
    // The GIF is the run folder's (its manifest lists it) and replaces only an animation there;
    // outside an output folder of mmauv's it is only ever a new file.
    let manifest = std::fs::read_to_string(run.join(".mmauv-files")).unwrap();
    assert!(manifest.lines().any(|l| l == "animation.gif"), "{manifest}");
    std::fs::write(dir.path().join("thesis.txt"), "years of work").unwrap();
    let summary = std::fs::read(run.join("summary.json")).unwrap();
    for (out_to, says) in [
        (
            "thesis.txt",
            "thesis.txt exists, and mmauv replaces a file only in an output folder",
        ),
        ("b.gif", "b.gif exists"),
        (
            "r/summary.json",
            "r/summary.json is a file of the run mmauv wrote in that folder",
        ),
    ] {
        let out = mmauv(
            &[
                "animate", "r", "--from", "20", "--to", "21", "--out", out_to,
            ],
            dir.path(),
        );
        assert_eq!(out.status.code(), Some(2), "{out_to}");
        assert!(
            text(&out.stderr).contains(says),
            "{out_to}: {}",
            text(&out.stderr)
        );
    }
    assert_eq!(
        std::fs::read_to_string(dir.path().join("thesis.txt")).unwrap(),
        "years of work"
    );
    assert_eq!(std::fs::read(run.join("summary.json")).unwrap(), summary);
    assert_eq!(std::fs::read(dir.path().join("b.gif")).unwrap(), gif);
    let out = mmauv(&["animate", "r", "--from", "20", "--to", "21"], dir.path());
    assert!(
        out.status.success(),
        "an animation replaces an animation: {}",
        text(&out.stderr)
    );

    for (bad, says) in [
        (&["--from", "30", "--to", "20"][..], "expected from < to"),
        (
            &["--from", "20", "--to", "90"][..],
            "the run spans t = 0 to 60 s",
        ),
        (&["--from", "0", "--to", "10", "--fps", "0"][..], "--fps 0"),
        (
            &["--from", "0", "--to", "10", "--size", "big"][..],
            "--size big",
        ),
        (
            &["--from", "0", "--to", "60", "--fps", "50", "--speed", "0.1"][..],
            "at most 3000",
        ),
    ] {
        let out = mmauv(&[&["animate", "r"][..], bad].concat(), dir.path());
        assert_eq!(out.status.code(), Some(2), "{bad:?}");
        assert!(
            text(&out.stderr).contains(says),
            "{bad:?}: {}",
            text(&out.stderr)
        );
    }
    let out = mmauv(
        &["animate", "nowhere", "--from", "0", "--to", "1"],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("cannot read nowhere/scenario.toml"),
        "{}",
        text(&out.stderr)
    );
}

const SMALL_CAMPAIGN: &str = r#"
name = "cli-mc"
base = "paper-robustness"
runs = 120
seed = 3
set = ["simulation.duration=400"]
[success]
max_abs_ey_settled = 0.25
[keep]
worst = 1
[[vary]]
key = "controller.model_error.x_u"
uniform = { low = -0.05, high = 0.05 }
[[vary]]
key = "disturbance.heave[0].phase"
uniform = { low = 0.0, high = 6.283185307179586 }
"#;

fn same_outputs(a: &Path, b: &Path) {
    // runs.jsonl is the journal, in the order runs finished: not compared.
    for f in [
        "runs.csv",
        "aggregate.json",
        "envelope.svg",
        "histograms.svg",
        // with the PNG plots embedded and the kept run playable
        "report.html",
    ] {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(
            x == y,
            "{f} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
    // The kept run, written again in full.
    let worst = |d: &Path| {
        let mut runs: Vec<_> = std::fs::read_dir(d.join("worst"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        runs.sort();
        runs
    };
    let (wa, wb) = (worst(a), worst(b));
    assert_eq!(wa.len(), 1);
    assert_eq!(wa[0].file_name(), wb[0].file_name());
    for f in ["report.html", "summary.json", "mass.png"] {
        let (x, y) = (
            std::fs::read(wa[0].join(f)).unwrap(),
            std::fs::read(wb[0].join(f)).unwrap(),
        );
        assert!(x == y, "worst run's {f} differs");
    }
}

#[test]
fn campaigns_give_the_same_result_for_threads_and_merged_shards() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("c.toml"), SMALL_CAMPAIGN).unwrap();
    let ok = |args: &[&str]| {
        let out = mmauv(args, dir.path());
        assert!(out.status.success(), "{args:?}: {}", text(&out.stderr));
        out
    };
    let one = ok(&["campaign", "c.toml", "--threads", "1", "--out", "one"]);
    assert!(
        text(&one.stdout).contains("success (max_abs_ey_settled <= 0.25)"),
        "{}",
        text(&one.stdout)
    );
    ok(&["campaign", "c.toml", "--threads", "2", "--out", "two"]);
    // Shard 0 by index, shard 1 from the scheduler's variable as in a Slurm job array.
    ok(&["campaign", "c.toml", "--shard", "0/2", "--out", "s0"]);
    let s1 = Command::new(env!("CARGO_BIN_EXE_mmauv"))
        .args(["campaign", "c.toml", "--shard", "env/2", "--out", "s1"])
        .current_dir(dir.path())
        .env("SLURM_ARRAY_TASK_ID", "1")
        .env_remove("JOB_COMPLETION_INDEX")
        .output()
        .unwrap();
    assert!(s1.status.success(), "{}", text(&s1.stderr));
    let merged = ok(&["merge", "s0", "s1", "--out", "merged"]);
    assert!(text(&merged.stdout).contains("cli-mc: 120 runs"));
    same_outputs(&dir.path().join("one"), &dir.path().join("two"));
    same_outputs(&dir.path().join("one"), &dir.path().join("merged"));

    // Merging an incomplete set of shards is refused.
    let out = mmauv(&["merge", "s0", "--out", "half"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("60 of the 120 runs"),
        "{}",
        text(&out.stderr)
    );
    // Running again into a campaign folder needs --resume or --force.
    let out = mmauv(&["campaign", "c.toml", "--out", "one"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("--resume"));
    let out = mmauv(&["campaign", "c.toml", "--shard", "2/2"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("0 <= I < N"));
}

/// A campaign killed mid-run (SIGKILL: no chance to clean up) resumes to exactly the result of
/// an uninterrupted one; one stopped by Ctrl-C (SIGINT) exits 130 after saving its runs.
#[test]
fn a_killed_campaign_resumes_to_the_uninterrupted_result() {
    let dir = tempfile::tempdir().unwrap();
    let long = SMALL_CAMPAIGN
        .replace("runs = 120", "runs = 600")
        .replace("duration=400", "duration=1000");
    std::fs::write(dir.path().join("c.toml"), &long).unwrap();
    let whole = mmauv(
        &["campaign", "c.toml", "--out", "whole", "--no-plots"],
        dir.path(),
    );
    assert!(whole.status.success(), "{}", text(&whole.stderr));

    for signal in ["KILL", "INT"] {
        let out = format!("cut-{signal}");
        let mut child = Command::new(env!("CARGO_BIN_EXE_mmauv"))
            .args(["campaign", "c.toml", "--out", &out, "--no-plots"])
            .current_dir(dir.path())
            .env_remove("RUST_BACKTRACE")
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let journal = dir.path().join(&out).join("runs.jsonl");
        let lines = || {
            std::fs::read(&journal)
                .map(|b| b.iter().filter(|c| **c == b'\n').count())
                .unwrap_or(0)
        };
        let started = std::time::Instant::now();
        while lines() < 20 && started.elapsed().as_secs() < 60 {
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        let killed = Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let status = child.wait().unwrap();
        let done = lines();
        assert!(
            done < 600,
            "{signal}: the campaign finished before it could be interrupted"
        );
        if signal == "INT" {
            assert_eq!(status.code(), Some(130));
            let mut err = String::new();
            std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
            assert!(err.contains("--resume"), "{err}");
        }
        let resumed = mmauv(
            &[
                "campaign",
                "c.toml",
                "--out",
                &out,
                "--no-plots",
                "--resume",
            ],
            dir.path(),
        );
        assert!(
            resumed.status.success(),
            "{signal}: {}",
            text(&resumed.stderr)
        );
        for f in ["runs.csv", "aggregate.json"] {
            let (x, y) = (
                std::fs::read(dir.path().join("whole").join(f)).unwrap(),
                std::fs::read(dir.path().join(&out).join(f)).unwrap(),
            );
            assert!(
                x == y,
                "{signal}: {f} differs after resuming from {done} runs"
            );
        }
    }
}

/// One bad input per check of the scenario reader, through the command line: exit code 2, the
/// key named with its line, nothing written.
#[test]
fn every_kind_of_bad_scenario_exits_2_and_names_its_key() {
    let cases: &[(&str, &str)] = &[
        ("[vehicle]\nm11 = -215", "vehicle.m11"),
        ("[vehicle]\nm22 = 0.5", "vehicle.m22"),
        ("[vehicle]\nn_rr = nan", "vehicle.n_rr"),
        ("[moving_mass]\nlag = 0.01", "moving_mass.lag"),
        ("[moving_mass]\nslot_length = 0", "moving_mass.slot_length"),
        ("[thruster]\nf_min = 10\nf_max = 5", "thruster.f_min"),
        (
            "[simulation]\ncontrol_period = 0.25",
            "simulation.control_period",
        ),
        ("[simulation]\nduration = 1e13", "simulation.duration"),
        ("[simulation]\nstep = inf", "simulation.step"),
        ("[initial]\ns = 0.2", "initial.s"),
        ("[controller]\ndelta = [0.0, 0.0]", "controller.delta"),
        ("[controller]\nk_e = 'fast'", "controller.k_e"),
        ("[controller]\nkp = 1", "controller.kp"),
        (
            "[trajectory]\nkind = 'waypoints'\npoints = [[0, 0, 0], [0, 1, 1]]",
            "trajectory.points",
        ),
        ("[trajectory]\nkind = 'circle'", "trajectory.kind"),
        (
            "[disturbance]\nsurge = [{ kind = 'sine', amplitude = 1, omega = 'x' }]",
            "disturbance.surge[0].omega",
        ),
        ("[current]\nz = []", "current.z"),
        ("nmae = 'typo'", "nmae"),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (body, key) in cases {
        std::fs::write(
            dir.path().join("bad.toml"),
            format!("name = 'bad'\n{body}\n"),
        )
        .unwrap();
        for args in [
            &["check", "bad.toml"][..],
            &["run", "bad.toml", "--out", "o"],
        ] {
            let cmd = args[0];
            let out = mmauv(args, dir.path());
            assert_eq!(out.status.code(), Some(2), "{cmd} `{body}`");
            let err = text(&out.stderr);
            assert!(
                err.contains("bad.toml:") && err.contains(&format!(": {key}:")),
                "{cmd} `{body}`: {err}"
            );
            assert!(!err.contains("panicked"), "{err}");
        }
        assert!(!dir.path().join("o").exists(), "`{body}` wrote output");
    }
}

/// A folder in the way of a file mmauv must write, which mmauv did not write itself: the run is
/// refused before it starts, with exit code 2 and the name, with or without --force, and the
/// folder is left as it was (mmauv never replaces what it did not write).
#[test]
fn a_foreign_file_in_the_way_is_refused_and_left_alone() {
    let dir = tempfile::tempdir().unwrap();
    let run_dir = dir.path().join("o");
    std::fs::create_dir_all(run_dir.join("timeseries.csv")).unwrap();
    let names = || {
        let mut v: Vec<String> = std::fs::read_dir(&run_dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    for args in [
        &["run", "--out", "o"][..],
        &["run", "--out", "o", "--force"],
    ] {
        let out = mmauv(args, dir.path());
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = text(&out.stderr);
        assert!(err.contains("timeseries.csv"), "{err}");
        assert_eq!(names(), ["timeseries.csv"], "{args:?}");
    }
}

/// A run over an earlier run replaces it whole and says so: nothing of the earlier run is left
/// beside the new one (here its plots, which the second run does not write).
#[test]
fn a_run_over_an_earlier_run_replaces_it_whole_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    assert!(mmauv(&["run", "--out", "o"], dir.path()).status.success());
    assert!(dir.path().join("o/mass.png").exists());
    let out = mmauv(&["run", "--out", "o", "--no-plots"], dir.path());
    assert!(out.status.success());
    assert!(
        text(&out.stdout).contains("replacing the earlier run"),
        "{}",
        text(&out.stdout)
    );
    assert!(!dir.path().join("o/mass.png").exists());
    assert!(dir.path().join("o/summary.json").exists());
}

/// A reader that goes away (`mmauv run | true`) ends the printing, not the program: no panic,
/// the command's own exit code, and the outputs written.
#[test]
fn a_closed_stdout_is_not_a_crash() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_mmauv"))
        .args(["run", "--out", "o", "--no-plots"])
        .current_dir(dir.path())
        .env_remove("RUST_BACKTRACE")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(!text(&out.stderr).contains("panicked"));
    assert!(dir.path().join("o/summary.json").exists());
}

/// Starts the campaign `args` in `dir`, interrupts it with SIGINT once its folder `out` holds
/// some runs, checks exit code 130 and returns the resume command it printed.
fn interrupted_hint(dir: &Path, args: &[&str], out: &str) -> String {
    let child = Command::new(env!("CARGO_BIN_EXE_mmauv"))
        .args(args)
        .current_dir(dir)
        .env_remove("RUST_BACKTRACE")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let journal = dir.join(out).join("runs.jsonl");
    let started = std::time::Instant::now();
    while std::fs::read(&journal).map_or(0, |b| b.len()) < 5000 {
        assert!(started.elapsed().as_secs() < 60);
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130));
    let err = text(&out.stderr);
    err.lines()
        .find_map(|l| l.split_once("Continue with: ").map(|(_, c)| c.to_string()))
        .unwrap_or_else(|| panic!("no resume command in {err}"))
}

/// Runs the resume command `hint` in a POSIX shell as it is (with this build's binary), which
/// must finish the campaign.
fn resume_in_shell(dir: &Path, hint: &str) {
    let resumed = Command::new("sh")
        .args([
            "-c",
            &hint.replacen("mmauv", env!("CARGO_BIN_EXE_mmauv"), 1),
        ])
        .current_dir(dir)
        .env_remove("RUST_BACKTRACE")
        .output()
        .unwrap();
    assert!(resumed.status.success(), "{}", text(&resumed.stderr));
}

/// The resume command printed after Ctrl-C keeps every option the campaign was started with
/// (shard, --set, threads, --no-plots), and pasted into a shell it finishes the campaign.
#[test]
fn the_resume_hint_after_ctrl_c_is_the_whole_command() {
    let dir = tempfile::tempdir().unwrap();
    let long = SMALL_CAMPAIGN.replace("runs = 120", "runs = 2000");
    std::fs::write(dir.path().join("c.toml"), &long).unwrap();
    let args = [
        "campaign",
        "c.toml",
        "--shard",
        "1/2",
        "--threads",
        "1",
        "--set",
        "controller.k_w=14.0",
        "--set",
        "trajectory.x0=0.2",
        "--no-plots",
    ];
    let hint = interrupted_hint(dir.path(), &args, "out/cli-mc-shard1of2");
    for part in [
        "--shard 1/2",
        "--threads 1",
        "--set controller.k_w=14.0",
        "--set trajectory.x0=0.2",
        "--no-plots",
        "--out out/cli-mc-shard1of2",
        "--resume",
    ] {
        assert!(hint.contains(part), "`{hint}` lacks `{part}`");
    }
    resume_in_shell(dir.path(), &hint);
}

/// A campaign named after `--` (here a file whose name starts with a dash, and needs quoting):
/// the resume command printed after Ctrl-C puts the options it adds before the `--`, and pasted
/// into a shell as it is, it finishes the campaign.
#[test]
fn the_resume_hint_after_ctrl_c_works_after_a_double_dash() {
    let dir = tempfile::tempdir().unwrap();
    let long = SMALL_CAMPAIGN.replace("runs = 120", "runs = 2000");
    std::fs::write(dir.path().join("-my campaign.toml"), &long).unwrap();
    let args = [
        "campaign",
        "--threads",
        "1",
        "--no-plots",
        "--no-report",
        "--",
        "-my campaign.toml",
    ];
    let hint = interrupted_hint(dir.path(), &args, "out/cli-mc");
    assert_eq!(
        hint,
        "mmauv campaign --threads 1 --no-plots --no-report --out out/cli-mc --resume -- '-my campaign.toml'"
    );
    resume_in_shell(dir.path(), &hint);
    assert!(dir.path().join("out/cli-mc/aggregate.json").exists());
}

/// A preset or a file of the wrong kind: a scenario given to `campaign`, a campaign to `run`,
/// `compare` or `tune`, a tune file to `compare --controller`, ...: the message says what was
/// given and what was expected (and the command that takes it), exit code 2, nothing written.
#[test]
fn the_wrong_kind_of_preset_or_file_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let show = |name: &str| text(&mmauv(&["show", name], dir.path()).stdout);
    std::fs::write(dir.path().join("s.toml"), show("paper-nominal")).unwrap();
    std::fs::write(dir.path().join("c.toml"), show("paper-robustness-mc")).unwrap();
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    std::fs::copy(
        repo.join("tune/paper-robustness-backstepping.toml"),
        dir.path().join("t.toml"),
    )
    .unwrap();
    std::fs::copy(
        repo.join("compare/paper-robustness-controllers.toml"),
        dir.path().join("k.toml"),
    )
    .unwrap();
    std::fs::write(dir.path().join("my c.toml"), show("paper-robustness-mc")).unwrap();
    let cases: [(&[&str], &str); 13] = [
        (
            &["campaign", "paper-nominal"],
            "`paper-nominal` is a scenario preset, not a campaign: run it with `mmauv run paper-nominal`",
        ),
        (
            &["run", "paper-robustness-mc"],
            "`paper-robustness-mc` is a campaign preset, not a scenario: run it with `mmauv campaign paper-robustness-mc`",
        ),
        (
            &["compare", "paper-robustness-mc"],
            "`paper-robustness-mc` is a campaign preset, not a scenario",
        ),
        (
            &["compare", "paper-nominal", "--campaign", "paper-nominal"],
            "`paper-nominal` is a scenario preset, not a campaign",
        ),
        (
            &["tune", "paper-nominal"],
            "`paper-nominal` is a scenario preset, not a tune file: run it with `mmauv run paper-nominal`",
        ),
        (
            &["tune", "paper-robustness-mc"],
            "`paper-robustness-mc` is a campaign preset, not a tune file",
        ),
        (
            &["run", "c.toml"],
            "c.toml: 1 problem found:\n  c.toml:6:1: base: this is a campaign (it has `base`), not a scenario: run it with `mmauv campaign c.toml`",
        ),
        (
            &["run", "my c.toml"],
            "not a scenario: run it with `mmauv campaign 'my c.toml'`",
        ),
        (
            &["campaign", "s.toml"],
            "s.toml: 1 problem found:\n  s.toml:7:2: simulation: this is a scenario (it has [simulation]), not a campaign: run it with `mmauv run s.toml`, or name it as a campaign's `base`",
        ),
        (
            &["tune", "c.toml"],
            "this is a campaign (it has `base`), not a tune file: run it with `mmauv campaign c.toml`",
        ),
        (
            &["run", "t.toml"],
            "this is a tune file (it has [[gain]]), not a scenario: run it with `mmauv tune t.toml`",
        ),
        (
            &["compare", "paper-nominal", "--controller", "t.toml"],
            "this is a tune file (it has [[gain]]), not a compare file: run it with `mmauv tune t.toml`",
        ),
        (
            &["campaign", "k.toml"],
            "this is a compare file (it has [[controller]]), not a campaign: run it with `mmauv compare SCENARIO --controller k.toml`",
        ),
    ];
    for (args, expected) in cases {
        let mut all = args.to_vec();
        all.extend(["--out", "o"]);
        let out = mmauv(&all, dir.path());
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(expected),
            "{args:?}: `{err}` lacks `{expected}`"
        );
        assert!(!err.contains("did you mean"), "{args:?}: {err}");
        assert!(!err.contains("unknown key"), "{args:?}: {err}");
        assert!(
            !err.contains("No such file"),
            "{args:?}: a preset is no missing file: {err}"
        );
        assert!(!dir.path().join("o").exists(), "{args:?}");
    }
}

/// Small things a newcomer meets first: a misspelt preset gets a suggestion; `check` checks a
/// campaign file without running it, all its problems at once; counts print as whole numbers
/// and times as the decimals they are; a tied `keys` entry shows every key in runs.csv.
#[test]
fn the_first_hour_has_no_stumbles() {
    let dir = tempfile::tempdir().unwrap();
    let out = mmauv(&["run", "paper-nomnal"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("did you mean the preset `paper-nominal`?"));
    let out = mmauv(&["show", "paper-robustnes-mc"], dir.path());
    assert!(text(&out.stderr).contains("`paper-robustness-mc`"));

    std::fs::write(
        dir.path().join("c.toml"),
        "name = 'bad'\nbase = 'paper-nominal'\nruns = 10\nmetrics = ['max_abs_eyy']\n\
         [[vary]]\nkey = 'controller.k_e'\nvalues = [-1.0]\n",
    )
    .unwrap();
    let out = mmauv(&["check", "c.toml"], dir.path());
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        err.contains("2 problems") && err.contains("max_abs_eyy") && err.contains("vary[0]"),
        "{err}"
    );
    let out = mmauv(&["check", "paper-gain-sweep"], dir.path());
    assert!(
        text(&out.stdout).contains("41 runs"),
        "{}",
        text(&out.stdout)
    );
    assert!(!dir.path().join("out").exists(), "check ran something");

    std::fs::write(
        dir.path().join("tied.toml"),
        "name = 'tied'\nbase = 'paper-nominal'\nset = ['simulation.duration=40']\n\
         metrics = ['end_stop_contacts']\n\
         [[vary]]\nkeys = ['controller.k_e', 'controller.k_z']\nvalues = [20.0, 40.0]\n",
    )
    .unwrap();
    let out = mmauv(
        &["campaign", "tied.toml", "--out", "t", "--no-plots"],
        dir.path(),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let table = text(&out.stdout);
    let counts = table
        .lines()
        .find(|l| l.trim_start().starts_with("end_stop_contacts"))
        .unwrap_or_else(|| panic!("{table}"));
    assert!(!counts.contains(".0000"), "counts printed as {counts}");
    let csv = std::fs::read_to_string(dir.path().join("t/runs.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(&header[1..3], ["controller.k_e", "controller.k_z"]);
    let row: Vec<&str> = csv.lines().nth(2).unwrap().split(',').collect();
    assert_eq!(&row[1..3], ["40.0", "40.0"]);
    let contacts = header
        .iter()
        .position(|h| *h == "end_stop_contacts")
        .unwrap();
    assert!(!row[contacts].contains('.'), "a count as {}", row[contacts]);

    assert!(
        mmauv(&["run", "--out", "o", "--no-plots"], dir.path())
            .status
            .success()
    );
    let ts = std::fs::read_to_string(dir.path().join("o/timeseries.csv")).unwrap();
    let t: Vec<&str> = ts
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(&t[..5], ["0.0", "0.1", "0.2", "0.3", "0.4"]);
    assert!(
        t.iter().all(|t| t.len() <= 6),
        "a time stamp with float noise"
    );
}

#[test]
fn compare_writes_its_table_and_refuses_bad_controllers_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = mmauv(
        &[
            "compare",
            "paper-nominal",
            "--set",
            "simulation.duration=60",
            "--set",
            "simulation.settle_time=30",
            "--controller",
            "pid",
            "--controller",
            "lqr,r=[1.0,300.0],label=lqr-soft",
            "--out",
            "cmp",
            "--no-plots",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let csv = std::fs::read_to_string(dir.path().join("cmp/compare.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "{csv}");
    assert!(csv.contains("\nlqr-soft,lqr,ok,"), "{csv}");
    assert!(text(&out.stdout).contains("lqr-soft"));
    let cases: [(&[&str], &str); 5] = [
        (&["--controller", "pid,k_py=-1"], "controller.k_py: = -1"),
        (
            &["--controller", "pdi"],
            "controller.kind: = \"pdi\": expected one of",
        ),
        (
            &["--controller", "pid", "--controller", "pid"],
            "label `pid` is given twice",
        ),
        (
            &["--controller", "missing.toml"],
            "cannot read compare file `missing.toml`",
        ),
        (&["--campaign", "no-such-campaign"], "no-such-campaign"),
    ];
    for (args, expected) in cases {
        let mut all = vec!["compare", "paper-nominal", "--out", "bad"];
        all.extend_from_slice(args);
        let out = mmauv(&all, dir.path());
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            text(&out.stderr)
        );
        let err = text(&out.stderr);
        assert!(
            err.contains(expected),
            "{args:?}: expected {expected:?} in {err}"
        );
        assert!(!dir.path().join("bad").exists(), "{args:?} wrote something");
    }
}

#[test]
fn tune_refuses_a_bad_tune_file_with_exit_2_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("t.toml"),
        "name = 't'\ncampaign = 'paper-robustness-mc'\n[[gain]]\nkey = 'k_e'\nlow = 300.0\nhigh = 3.0\n",
    )
    .unwrap();
    let out = mmauv(&["tune", "t.toml", "--out", "tuned"], dir.path());
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(
        err.contains("t.toml:3:1: gain[0]: low = 300 must be below high = 3"),
        "{err}"
    );
    assert!(!dir.path().join("tuned").exists());
}
