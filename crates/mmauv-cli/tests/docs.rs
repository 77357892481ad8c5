//! The examples of the README and ARCHITECTURE.md, run as written, and the README's figures
//! checked against what they give ([`figures`]), so that the docs cannot drift from the code.
//!
//! - Every `sh`, `bash` and `console` code block is run by bash, in a scratch folder that links
//!   the repository's input folders ([`INPUT_FOLDERS`]), with `cargo run --release --`
//!   and `mmauv` both calling the binary under test. Bash parses the lines, so an example that
//!   brace expansion, globbing or word splitting would break fails here as it would for a user;
//!   `failglob` makes an unquoted `[0]` that matches no file an error rather than a lucky pass.
//!   Commands this test does not run are listed in [`NOT_RUN`] with the reason; any other
//!   command fails the test.
//! - Every `toml` block with a `name` is run: with `mmauv tune` when it has `[[gain]]` entries
//!   (with its `runs`, `verify_runs` and `iterations` made small), with `mmauv campaign` when it
//!   has `[[vary]]` entries, else with `mmauv run`. A first line `# NAME.toml` names the file,
//!   so that the text's commands can use it.
//! - The `yaml` block's (Kubernetes) `mmauv` command is run for one index.
//! - Inline commands in the text (a code span starting with `mmauv ` or `cargo run --release`)
//!   are run after the blocks, in the order they appear, unless they hold a placeholder
//!   (`<name>`, `...`, or a word in capitals such as `DIR`) or are a subcommand's name alone
//!   (`mmauv campaign`): those are synopses. A command the blocks ran already is not run again.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

#[path = "docs/figures.rs"]
mod figures;

/// Commands the blocks hold that this test does not run, and why.
const NOT_RUN: &[(&str, &str)] = &[
    ("cargo test", "the test command itself: it runs this test"),
    (
        "cargo install",
        "puts the binary on PATH; .ci/run builds the same binary",
    ),
    ("cargo bench", "benchmarks, measured for BENCHMARKS.md"),
    (
        "pip install",
        "the Python module: .ci/run's Python step installs it as written, and its \
         test_readme.py runs the README's Python examples",
    ),
    (
        "scripts/docs-images",
        "rewrites the repository's docs/img/ (and needs Chromium); run by hand when the pictures change",
    ),
    (
        "cd crates/mmauv-py",
        "the Python module's development loop (.ci/run's Python step)",
    ),
];

/// The repository's folders of input files the examples name.
const INPUT_FOLDERS: [&str; 5] = ["scenarios", "campaigns", "examples", "compare", "tune"];

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A fenced code block: where it starts, its language and its text.
struct Block {
    file: &'static str,
    line: usize,
    lang: String,
    text: String,
}

fn blocks(file: &'static str) -> Vec<Block> {
    let text = std::fs::read_to_string(repo().join(file)).unwrap();
    let mut out = Vec::new();
    let mut open: Option<Block> = None;
    for (i, line) in text.lines().enumerate() {
        match (&mut open, line.strip_prefix("```")) {
            (None, Some(lang)) => {
                open = Some(Block {
                    file,
                    line: i + 1,
                    lang: lang.trim().to_string(),
                    text: String::new(),
                });
            }
            (Some(_), Some(_)) => out.extend(open.take()),
            (Some(b), None) => {
                b.text.push_str(line);
                b.text.push('\n');
            }
            (None, None) => {}
        }
    }
    assert!(open.is_none(), "{file}: a code block is not closed");
    out
}

/// The inline code spans outside code blocks, with the line each starts on (a span may cross
/// a line break, as Markdown allows).
fn inline_spans(file: &str) -> Vec<(usize, String)> {
    let text = std::fs::read_to_string(repo().join(file)).unwrap();
    let mut prose = String::new();
    let mut lines = Vec::new();
    let mut fenced = false;
    for (i, line) in text.lines().enumerate() {
        if line.starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if !fenced {
            prose.push_str(line);
            prose.push('\n');
            lines.extend(std::iter::repeat_n(i + 1, line.len() + 1));
        }
    }
    let mut out = Vec::new();
    let mut rest = prose.as_str();
    let mut offset = 0;
    while let Some(start) = rest.find('`') {
        let after = &rest[start + 1..];
        let Some(len) = after.find('`') else { break };
        let span = after[..len]
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ");
        out.push((lines[offset + start], span));
        offset += start + len + 2;
        rest = &after[len + 1..];
    }
    out
}

/// A scratch folder with the repository's input folders linked in.
fn workdir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for name in INPUT_FOLDERS {
        let target = repo().join(name);
        assert!(target.is_dir(), "{name}/ is not in the repository");
        std::os::unix::fs::symlink(target.canonicalize().unwrap(), dir.path().join(name)).unwrap();
    }
    dir
}

/// The shell form of a block: `cargo run --release` becomes the binary under test, and the
/// commands of [`NOT_RUN`] become comments. Panics on a command it does not know.
fn script(block: &Block) -> String {
    let mut out = String::new();
    let mut continued = false;
    for line in block.text.lines() {
        let code = line.trim_start();
        let was_continued = continued;
        continued = code.ends_with('\\');
        if was_continued || code.is_empty() || code.starts_with('#') {
            out.push_str(line);
        } else if let Some(rest) = code.strip_prefix("cargo run --release") {
            let rest = rest.strip_prefix(" --").unwrap_or(rest);
            out.push_str("mmauv");
            out.push_str(rest);
        } else if code.starts_with("mmauv ") || code == "mmauv" {
            out.push_str(line);
        } else if let Some((_, why)) = NOT_RUN.iter().find(|(c, _)| code.starts_with(c)) {
            out.push_str(&format!("# not run: {why}"));
            continued = false;
        } else {
            panic!(
                "{}:{}: the example runs `{code}`, which this test neither runs nor lists in NOT_RUN",
                block.file, block.line
            );
        }
        out.push('\n');
    }
    out
}

fn bash(dir: &Path, script: &str, env: &[(&str, &str)]) -> Output {
    let prelude = format!(
        "set -euo pipefail\nshopt -s failglob\nmmauv() {{ '{}' \"$@\"; }}\n",
        env!("CARGO_BIN_EXE_mmauv")
    );
    let mut cmd = Command::new("bash");
    cmd.arg("-c")
        .arg(prelude + script)
        .current_dir(dir)
        .env_remove("RUST_BACKTRACE")
        .env_remove("RUST_LIB_BACKTRACE");
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.output().expect("bash runs")
}

fn check(out: &Output, what: &str) {
    assert!(
        out.status.success(),
        "{what} failed ({}):\nstdout:\n{}\nstderr:\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A command line without its comment and extra spaces.
fn normalise(line: &str) -> String {
    let code = line.split(" #").next().unwrap_or(line);
    code.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// True for an inline command that is a synopsis rather than something to run.
fn is_synopsis(command: &str) -> bool {
    // A subcommand's name alone (`mmauv campaign runs ...`), where it needs an argument.
    let name_only = matches!(
        command.split(' ').collect::<Vec<_>>().as_slice(),
        [
            "mmauv",
            "campaign" | "merge" | "show" | "check" | "compare" | "tune" | "animate"
        ]
    );
    name_only
        || command.contains('<')
        || command.contains("...")
        || command
            .split(|c: char| !c.is_ascii_alphanumeric() && c != '_')
            .any(|w| w.len() >= 2 && w.chars().all(|c| c.is_ascii_uppercase() || c == '_'))
}

#[test]
fn every_example_of_the_readme_and_the_architecture_runs_as_written() {
    let dir = workdir();
    let mut ran = 0;
    // Each command once: the text mentions again what a block already ran.
    let mut done: Vec<String> = Vec::new();
    for file in ["README.md", "ARCHITECTURE.md"] {
        for block in blocks(file) {
            let at = format!("{}:{} ({})", block.file, block.line, block.lang);
            match block.lang.as_str() {
                "sh" | "bash" | "console" => {
                    let script = script(&block);
                    done.extend(script.lines().map(normalise));
                    if script.contains("SLURM_ARRAY_TASK_ID") {
                        // A job array: every task, as the scheduler would start them.
                        for task in 0..8 {
                            let task = task.to_string();
                            let env = [
                                ("SLURM_ARRAY_TASK_ID", task.as_str()),
                                ("SLURM_CPUS_PER_TASK", "2"),
                            ];
                            check(&bash(dir.path(), &script, &env), &at);
                        }
                    } else {
                        check(&bash(dir.path(), &script, &[]), &at);
                    }
                    ran += 1;
                }
                "toml" if block.text.contains("name =") => {
                    // A campaign file is run as a campaign, a scenario as a run.
                    // Saved under the name its first line gives (`# my-mc.toml`), for the
                    // text's commands that use it.
                    let name = block
                        .text
                        .lines()
                        .next()
                        .and_then(|l| l.strip_prefix("# "))
                        .filter(|n| n.ends_with(".toml") && !n.contains(' '))
                        .map_or_else(|| format!("example-{}.toml", block.line), String::from);
                    let path = dir.path().join(name);
                    std::fs::write(&path, &block.text).unwrap();
                    let is_tune = block.text.contains("[[gain]]");
                    if is_tune {
                        // A tune file: its keys as written, its sizes made small (three
                        // iterations over four runs), or the example would take minutes.
                        let small: String = block
                            .text
                            .lines()
                            .map(|l| match l.split(" = ").next() {
                                Some("runs" | "verify_runs") => "runs = 4"
                                    .replace("runs", l.split(" = ").next().unwrap_or("runs")),
                                Some("iterations") => "iterations = 3".to_string(),
                                _ => l.to_string(),
                            })
                            .collect::<Vec<_>>()
                            .join("\n");
                        std::fs::write(&path, small).unwrap();
                    }
                    let verb = if is_tune {
                        "tune"
                    } else if block.text.contains("[[vary]]") {
                        "campaign"
                    } else {
                        "run"
                    };
                    let out = bash(
                        dir.path(),
                        &format!(
                            "mmauv {verb} '{}' --out 'example-{}'",
                            path.display(),
                            block.line
                        ),
                        &[],
                    );
                    check(&out, &at);
                    ran += 1;
                }
                "yaml" => {
                    // The Kubernetes Job's command, for one index, with its volume in the
                    // scratch folder.
                    let args = block
                        .text
                        .split("- mmauv ")
                        .nth(1)
                        .unwrap_or_else(|| panic!("{at}: no mmauv command in the Job"));
                    let command = args
                        .lines()
                        .take_while(|l| !l.trim_start().ends_with(':'))
                        .collect::<Vec<_>>()
                        .join(" ");
                    let command = format!("mmauv {}", command.replace("/results/", "results/"));
                    let out = bash(dir.path(), &command, &[("JOB_COMPLETION_INDEX", "0")]);
                    check(&out, &at);
                    ran += 1;
                }
                // Synopses (`text`), the doctest (`rust`, run by `cargo test --doc`), others.
                _ => {}
            }
        }
        for (line, span) in inline_spans(file) {
            let is_command = span.starts_with("mmauv ") || span.starts_with("cargo run --release");
            if !is_command || is_synopsis(&span) {
                continue;
            }
            // The Kubernetes Job's volume is the scratch folder's `results/`, as for the Job.
            let block = Block {
                file,
                line,
                lang: "inline".into(),
                text: span.replace("/results/", "results/"),
            };
            let script = script(&block);
            if done.contains(&normalise(&script)) {
                continue;
            }
            done.push(normalise(&script));
            check(
                &bash(dir.path(), &script, &[]),
                &format!("{file}:{line}: `{span}`"),
            );
            ran += 1;
        }
    }
    assert!(ran >= 10, "only {ran} examples found: is the parser right?");
    // The README's figures, from what those commands wrote.
    let mut fig = figures::Figures::new(dir.path(), &repo().join("README.md"));
    figures::check(&mut fig);
    fig.finish();
}

#[test]
fn the_parsers_find_blocks_spans_and_synopses() {
    let readme = blocks("README.md");
    assert!(
        readme
            .iter()
            .any(|b| b.lang == "sh" && b.text.contains("cargo run --release"))
    );
    let spans = inline_spans("README.md");
    assert!(spans.iter().any(|(_, s)| s == "mmauv presets"), "{spans:?}");
    assert!(is_synopsis("mmauv run out/<name>/scenario.toml"));
    assert!(is_synopsis("mmauv merge DIR..."));
    assert!(is_synopsis("mmauv show PRESET"));
    assert!(is_synopsis("mmauv campaign"));
    assert!(!is_synopsis(
        "mmauv run paper-nominal --set simulation.duration=10"
    ));
    let block = Block {
        file: "test",
        line: 1,
        lang: "sh".into(),
        text: "cargo run --release   # comment\ncargo run --release -- run x\n\
               cargo test --workspace\nmmauv show a \\\n  --flag\n"
            .into(),
    };
    assert_eq!(
        script(&block),
        "mmauv   # comment\nmmauv run x\n# not run: the test command itself: it runs this test\n\
         mmauv show a \\\n  --flag\n"
    );
}

/// Every file the README and ARCHITECTURE.md link to (pictures, documents, examples) is in the
/// repository.
#[test]
fn every_file_the_docs_link_to_exists() {
    let mut checked = 0;
    for file in ["README.md", "ARCHITECTURE.md"] {
        let text = std::fs::read_to_string(repo().join(file)).unwrap();
        for (i, _) in text.match_indices("](") {
            let rest = &text[i + 2..];
            let target = &rest[..rest.find(')').unwrap_or(0)];
            if target.is_empty() || target.contains("://") || target.starts_with('#') {
                continue;
            }
            let path = target.split('#').next().unwrap_or(target);
            assert!(
                repo().join(path).exists(),
                "{file} links to {path}, which is not in the repository"
            );
            checked += 1;
        }
    }
    assert!(checked > 20, "only {checked} links found");
}
