//! No result lost: output folders used by two processes at once, stale locks, leftovers of a
//! killed process, malformed key paths and thread counts, through real `mmauv` processes.

use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

fn mmauv(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mmauv"))
        .args(args)
        .current_dir(cwd)
        .env_remove("RUST_BACKTRACE")
        .env_remove("RUST_LIB_BACKTRACE")
        .output()
        .expect("the binary runs")
}

fn spawn(args: &[&str], cwd: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_mmauv"))
        .args(args)
        .current_dir(cwd)
        .env_remove("RUST_BACKTRACE")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Waits until `child` holds the lock of `dir` (its PID is in the lock file).
fn wait_for_lock(child: &Child, dir: &Path) {
    let lock = dir.join(".mmauv.lock");
    let me = format!("pid {}:", child.id());
    let started = Instant::now();
    while !std::fs::read_to_string(&lock).is_ok_and(|s| s.starts_with(&me)) {
        assert!(started.elapsed() < Duration::from_secs(60), "no lock taken");
        std::thread::sleep(Duration::from_millis(2));
    }
}

const CAMPAIGN: &str = r#"
name = "lock-mc"
base = "paper-robustness"
runs = 400
seed = 5
set = ["simulation.duration=1000"]
[[vary]]
key = "controller.model_error.m11"
uniform = { low = -0.05, high = 0.05 }
"#;

/// `CAMPAIGN` (as `c.toml`) resumed into `c`, one thread: long enough to be caught writing it.
const RESUME_C: [&str; 8] = [
    "campaign",
    "c.toml",
    "--out",
    "c",
    "--no-plots",
    "--resume",
    "--threads",
    "1",
];

/// Two `mmauv campaign --resume` on one folder at once: the second is refused at once with the
/// first's PID and what to do, and the first's result is the uninterrupted one.
#[test]
fn a_second_campaign_on_a_folder_in_use_is_refused_with_the_holders_pid() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("c.toml"), CAMPAIGN).unwrap();
    let args = RESUME_C;
    let mut first = spawn(&args, dir.path());
    wait_for_lock(&first, &dir.path().join("c"));
    let second = mmauv(&args, dir.path());
    let err = text(&second.stderr);
    assert_eq!(second.status.code(), Some(2), "{err}");
    assert!(
        err.contains("in use by another mmauv")
            && err.contains(&format!("pid {}", first.id()))
            && err.contains("wait for it to finish"),
        "{err}"
    );
    assert!(first.wait().unwrap().success());
    let alone = mmauv(
        &["campaign", "c.toml", "--out", "alone", "--no-plots"],
        dir.path(),
    );
    assert!(alone.status.success());
    for f in ["runs.csv", "aggregate.json"] {
        assert!(
            std::fs::read(dir.path().join("c").join(f)).unwrap()
                == std::fs::read(dir.path().join("alone").join(f)).unwrap(),
            "{f}"
        );
    }
    let journal = std::fs::read_to_string(dir.path().join("c/runs.jsonl")).unwrap();
    assert_eq!(journal.lines().count(), 400, "every run done once");
}

/// A run of `paper-robustness` long enough (20,000 s) to be caught writing `o`.
fn spawn_long_run(cwd: &Path) -> Child {
    spawn(
        &[
            "run",
            "paper-robustness",
            "--out",
            "o",
            "--set",
            "simulation.duration=20000",
            "--no-plots",
        ],
        cwd,
    )
}

/// Two `mmauv run` into one folder at once: the second is refused, so the files beside
/// `summary.json` all come from one run (its scenario hash is that of `scenario.toml`).
#[test]
fn a_second_run_into_a_folder_in_use_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut first = spawn_long_run(dir.path());
    wait_for_lock(&first, &dir.path().join("o"));
    let second = mmauv(&["run", "paper-nominal", "--out", "o"], dir.path());
    assert_eq!(second.status.code(), Some(2), "{}", text(&second.stderr));
    assert!(text(&second.stderr).contains(&format!("pid {}", first.id())));
    assert!(first.wait().unwrap().success());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("o/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["t_end"], 20000.0);
    let toml = std::fs::read_to_string(dir.path().join("o/scenario.toml")).unwrap();
    assert!(toml.contains("duration = 20000.0"));
    assert!(toml.contains("name = \"paper-robustness\""));
}

/// The lock is on the folder itself: a lock file removed by hand during a run or a campaign
/// lets no second writer in, so nothing is mixed and no run is done twice.
#[test]
fn a_lock_file_deleted_by_hand_lets_no_second_writer_in() {
    let dir = tempfile::tempdir().unwrap();
    let mut run = spawn_long_run(dir.path());
    wait_for_lock(&run, &dir.path().join("o"));
    std::fs::remove_file(dir.path().join("o/.mmauv.lock")).unwrap();
    let second = mmauv(&["run", "paper-nominal", "--out", "o"], dir.path());
    assert_eq!(second.status.code(), Some(2), "{}", text(&second.stderr));
    assert!(text(&second.stderr).contains("in use by another mmauv"));

    std::fs::write(dir.path().join("c.toml"), CAMPAIGN).unwrap();
    let args = RESUME_C;
    let mut campaign = spawn(&args, dir.path());
    wait_for_lock(&campaign, &dir.path().join("c"));
    std::fs::remove_file(dir.path().join("c/.mmauv.lock")).unwrap();
    let again = mmauv(&args, dir.path());
    assert_eq!(again.status.code(), Some(2), "{}", text(&again.stderr));
    assert!(text(&again.stderr).contains("in use by another mmauv"));

    assert!(run.wait().unwrap().success());
    let toml = std::fs::read_to_string(dir.path().join("o/scenario.toml")).unwrap();
    assert!(toml.contains("name = \"paper-robustness\"") && toml.contains("duration = 20000.0"));
    assert!(campaign.wait().unwrap().success());
    let journal = std::fs::read_to_string(dir.path().join("c/runs.jsonl")).unwrap();
    assert_eq!(journal.lines().count(), 400, "every run done once");
}

/// A lock file that is a symbolic link to someone's file: the run is refused with exit 2 and
/// the file it points to is untouched.
#[cfg(unix)]
#[test]
fn a_lock_file_that_is_a_link_is_refused_and_its_target_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let victim = dir.path().join("thesis.txt");
    std::fs::write(&victim, "years of work").unwrap();
    std::fs::create_dir(dir.path().join("o")).unwrap();
    std::os::unix::fs::symlink(&victim, dir.path().join("o/.mmauv.lock")).unwrap();
    let out = mmauv(
        &["run", "paper-nominal", "--out", "o", "--no-plots"],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("is a symbolic link"),
        "{}",
        text(&out.stderr)
    );
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "years of work");
    let mut left: Vec<String> = std::fs::read_dir(dir.path().join("o"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(left, [".mmauv.lock"], "nothing written beside it");
}

/// A lock file left by a killed mmauv is taken over: the OS released its lock, and the PID it
/// names is overwritten. A killed run's temporary files are removed by the next run there.
#[test]
fn a_killed_runs_lock_and_temporary_files_are_taken_over() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let mut child = spawn(
        &[
            "run",
            "paper-nominal",
            "--out",
            "o",
            "--set",
            "simulation.duration=100000",
            "--no-plots",
        ],
        dir.path(),
    );
    wait_for_lock(&child, &out);
    let tmp_csv = out.join(format!(".timeseries.csv.tmp-{}", child.id()));
    let started = Instant::now();
    while !tmp_csv.exists() {
        assert!(started.elapsed() < Duration::from_secs(60));
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(tmp_csv.exists(), "the killed run's temporary file is there");
    let again = mmauv(
        &["run", "paper-nominal", "--out", "o", "--no-plots"],
        dir.path(),
    );
    assert!(again.status.success(), "{}", text(&again.stderr));
    assert!(
        text(&again.stderr).contains("left in") && text(&again.stderr).contains(".tmp-"),
        "{}",
        text(&again.stderr)
    );
    assert!(!tmp_csv.exists());
    let lock = std::fs::read_to_string(out.join(".mmauv.lock")).unwrap();
    assert!(!lock.contains(&format!("pid {}:", child.id())), "{lock}");
    // A lock file naming a process that holds no lock (here a made-up one) is no obstacle.
    std::fs::write(out.join(".mmauv.lock"), "pid 999999: mmauv run elsewhere\n").unwrap();
    assert!(
        mmauv(&["run", "--out", "o", "--no-plots"], dir.path())
            .status
            .success()
    );
}

/// Key paths with empty parts, and thread counts far beyond the machine, are refused at once
/// with exit code 2.
#[test]
fn malformed_key_paths_and_absurd_thread_counts_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    for path in ["controller..k_e", ".controller.k_e", "controller.k_e."] {
        let out = mmauv(
            &["check", "paper-nominal", "--set", &format!("{path}=5")],
            dir.path(),
        );
        assert_eq!(out.status.code(), Some(2), "{path}");
        assert!(
            text(&out.stderr).contains("dot"),
            "{path}: {}",
            text(&out.stderr)
        );
    }
    for n in ["5000", "100000000"] {
        let started = Instant::now();
        let out = mmauv(
            &[
                "campaign",
                "paper-robustness-mc",
                "--threads",
                n,
                "--out",
                "t",
            ],
            dir.path(),
        );
        assert_eq!(out.status.code(), Some(2), "{n}");
        assert!(text(&out.stderr).contains(&format!("--threads {n}")));
        assert!(started.elapsed() < Duration::from_secs(10));
        assert!(!dir.path().join("t").exists());
    }
}

/// `mmauv` with `args` in `cwd`, killed if it takes longer than `limit` (an argument that
/// makes it hang fails the test instead of hanging it).
fn mmauv_within(args: &[&std::ffi::OsStr], cwd: &Path, limit: Duration) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mmauv"))
        .args(args)
        .current_dir(cwd)
        .env_remove("RUST_BACKTRACE")
        .env_remove("RUST_LIB_BACKTRACE")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let started = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{args:?} still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

/// A campaign of three short runs, and a tune file of one gain over it.
fn tiny_campaign_and_tune(dir: &Path) {
    std::fs::write(
        dir.join("c.toml"),
        r#"
name = "tiny"
base = "paper-nominal"
runs = 3
seed = 1
set = ["simulation.duration=20", "simulation.settle_time=10"]
[[vary]]
key = "controller.k_w"
uniform = { low = 10.0, high = 20.0 }
"#,
    )
    .unwrap();
    std::fs::write(
        dir.join("t.toml"),
        "name = 'tt'\ncampaign = 'c.toml'\nruns = 2\nverify_runs = 2\niterations = 1\n[[gain]]\nkey = 'k_e'\nlow = 5.0\nhigh = 100.0\n",
    )
    .unwrap();
}

/// Every command's `--threads` is checked the one way `campaign --threads` is, before any
/// work starts: `tune` neither hangs spawning the threads nor fails after the whole tuning,
/// `compare` not after its first controller; exit 2, the value and the range named, nothing
/// written.
#[test]
fn every_commands_threads_are_checked_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    tiny_campaign_and_tune(dir.path());
    let commands: [&[&str]; 4] = [
        &["campaign", "c.toml"],
        &[
            "compare",
            "paper-nominal",
            "--set",
            "simulation.duration=20",
        ],
        &[
            "compare",
            "paper-nominal",
            "--set",
            "simulation.duration=20",
            "--campaign",
            "c.toml",
            "--controller",
            "backstepping",
            "--controller",
            "backstepping,k_e=30,label=stiff",
        ],
        &["tune", "t.toml"],
    ];
    for command in commands {
        for n in ["0", "5000", "100000000"] {
            let mut args: Vec<&std::ffi::OsStr> = command.iter().map(|a| a.as_ref()).collect();
            args.extend(["--threads", n, "--out", "t", "--no-plots"].map(std::ffi::OsStr::new));
            let out = mmauv_within(&args, dir.path(), Duration::from_secs(30));
            let err = text(&out.stderr);
            assert_eq!(
                out.status.code(),
                Some(2),
                "{command:?} --threads {n}: {err}"
            );
            assert!(
                err.contains(&format!("--threads {n}: expected 1 to ")),
                "{command:?} --threads {n}: {err}"
            );
            assert!(
                !dir.path().join("t").exists(),
                "{command:?} --threads {n} wrote"
            );
        }
    }
}

/// A compare label that names one of the comparison's own files (or another controller's
/// campaign folder) is refused when the entries are read, before anything runs: exit 2, the
/// label and the file named, nothing written.
#[test]
fn compare_labels_that_name_its_own_files_are_refused_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    tiny_campaign_and_tune(dir.path());
    std::fs::write(
        dir.path().join("clash.toml"),
        "[[controller]]\nkind = 'pid'\nlabel = 'stiff-campaign'\n[[controller]]\nkind = 'lqr'\nlabel = 'stiff'\n",
    )
    .unwrap();
    let cases: [(&str, &str); 7] = [
        ("pid,label=compare.csv", "`compare.csv`"),
        ("pid,label=compare.json", "`compare.json`"),
        ("pid,label=report.html", "`report.html`"),
        ("pid,label=compare-path.png", "`compare-path.png`"),
        ("pid,label=compare-errors.svg", "`compare-errors.svg`"),
        ("pid,label=Compare.CSV", "`compare.csv`"),
        (
            "clash.toml",
            "label `stiff-campaign` is the name of controller `stiff`'s campaign folder",
        ),
    ];
    for (controller, expected) in cases {
        let started = Instant::now();
        let args = [
            "compare",
            "paper-nominal",
            "--campaign",
            "c.toml",
            "--controller",
            controller,
            "--out",
            "cmp",
        ]
        .map(std::ffi::OsStr::new);
        let out = mmauv_within(&args, dir.path(), Duration::from_secs(60));
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{controller}: {err}");
        assert!(
            err.contains(expected),
            "{controller}: expected {expected:?} in {err}"
        );
        assert!(
            !dir.path().join("cmp").exists(),
            "{controller}: something ran or was written"
        );
        assert!(started.elapsed() < Duration::from_secs(10), "{controller}");
    }
}

/// An `--out` path that is not UTF-8 is an ordinary path to every command that writes a folder:
/// written there, never a panic (the holder's command line goes into the lock file lossily).
#[test]
fn a_non_utf8_out_path_is_written_not_a_panic() {
    use std::os::unix::ffi::OsStrExt;
    let dir = tempfile::tempdir().unwrap();
    tiny_campaign_and_tune(dir.path());

    let commands: [&[&str]; 5] = [
        &["run", "paper-nominal", "--set", "simulation.duration=20"],
        &["campaign", "c.toml"],
        &[
            "compare",
            "paper-nominal",
            "--set",
            "simulation.duration=20",
        ],
        &["tune", "t.toml"],
        &["merge", "shard-0", "shard-1"],
    ];
    for i in 0..2 {
        let shard = format!("{i}/2");
        let out = format!("shard-{i}");
        let args = [
            "campaign",
            "c.toml",
            "--shard",
            &shard,
            "--out",
            &out,
            "--no-plots",
        ];
        assert!(mmauv(&args, dir.path()).status.success());
    }
    for (i, command) in commands.into_iter().enumerate() {
        let name = [b"out-\xff-".as_slice(), i.to_string().as_bytes()].concat();
        let bad = std::ffi::OsStr::from_bytes(&name);
        let mut args: Vec<&std::ffi::OsStr> = command.iter().map(|a| a.as_ref()).collect();
        args.extend([
            std::ffi::OsStr::new("--out"),
            bad,
            std::ffi::OsStr::new("--no-plots"),
        ]);
        let out = mmauv_within(&args, dir.path(), Duration::from_secs(120));
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{command:?}: {err}");
        assert!(!err.contains("panicked"), "{command:?}: {err}");
        assert!(
            dir.path().join(bad).join(".mmauv-files").exists(),
            "{command:?}"
        );
    }
}

/// A tuning killed in the moment one of its comparison's run folders held its lock but not yet
/// its manifest (here made by hand: the folder emptied but for the lock file) is mmauv's state,
/// not a user's: the next tuning into the folder, forced or not, runs to its end.
#[test]
fn a_tuning_killed_before_a_run_folders_manifest_is_taken_over() {
    let dir = tempfile::tempdir().unwrap();
    tiny_campaign_and_tune(dir.path());
    let args = ["tune", "t.toml", "--out", "t", "--no-plots", "--no-report"];
    assert!(mmauv(&args, dir.path()).status.success());
    for force in [false, true] {
        let run = dir.path().join("t/compare-tuning/start");
        for entry in std::fs::read_dir(&run).unwrap() {
            let path = entry.unwrap().path();
            if path.file_name().unwrap() != ".mmauv.lock" {
                std::fs::remove_file(path).unwrap();
            }
        }
        let mut again = args.to_vec();
        if force {
            again.push("--force");
        }
        let out = mmauv(&again, dir.path());
        assert!(out.status.success(), "force {force}: {}", text(&out.stderr));
        assert!(run.join("summary.json").exists());
    }
}
