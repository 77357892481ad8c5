//! The `mmauv` command line: parse, call the library, print, pick the exit code. Everything it
//! does is the `mmauv` library's; this crate adds clap, the progress bar, Ctrl-C and the exit
//! codes.
//!
//! Exit codes: 0 success, 1 a simulation diverged (its outputs are written and say so),
//! 2 bad input (scenario, options, output location), 130 interrupted.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Parser, Subcommand};

/// `println!` to stdout that survives a closed pipe (`mmauv run | head`): once stdout is
/// gone, the rest is dropped and the command still ends with its own exit code.
macro_rules! outln {
    ($($arg:tt)*) => { crate::output::line(crate::output::Stream::Out, format_args!($($arg)*)) };
}

/// `eprintln!` to stderr, the same way.
macro_rules! errln {
    ($($arg:tt)*) => { crate::output::line(crate::output::Stream::Err, format_args!($($arg)*)) };
}

mod output {
    use std::io::Write;
    use std::sync::atomic::{AtomicBool, Ordering};

    /// Where a line goes.
    pub enum Stream {
        Out,
        Err,
    }

    static CLOSED: [AtomicBool; 2] = [AtomicBool::new(false), AtomicBool::new(false)];

    /// Writes one line; a write error (a reader that went away) silences that stream.
    pub fn line(stream: Stream, args: std::fmt::Arguments) {
        let k = stream as usize;
        if CLOSED[k].load(Ordering::Relaxed) {
            return;
        }
        let written = if k == 0 {
            let mut out = std::io::stdout().lock();
            out.write_fmt(args)
                .and_then(|_| out.write_all(b"\n"))
                .and_then(|_| out.flush())
        } else {
            let mut err = std::io::stderr().lock();
            err.write_fmt(args).and_then(|_| err.write_all(b"\n"))
        };
        if written.is_err() {
            CLOSED[k].store(true, Ordering::Relaxed);
        }
    }
}

use mmauv::campaign::{self, Aggregate, Ended, Progress};
use mmauv::metrics::Summary;
use mmauv::presets;
use mmauv::scenario::{self, Override};

#[derive(Parser)]
#[command(
    name = "mmauv",
    version,
    about = "Simulate an AUV steered by an internal moving mass: the paper's model, controllers and experiments",
    long_about = "Simulate an AUV steered by an internal moving mass and a rear thruster, after \"Tracking Control of \
Autonomous Underwater Vehicles with Internal Moving Mass\".\n\nWith no command, runs the paper's nominal experiment \
(`mmauv run paper-nominal`)."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario and write its time series, summary, plots and HTML report.
    Run(RunArgs),
    /// List the presets.
    Presets,
    /// Print a preset's TOML, to copy and edit.
    Show {
        /// Preset name (see `mmauv presets`).
        preset: String,
    },
    /// Run a campaign: many runs with dispersed parameters, or a sweep, on every core.
    Campaign(CampaignArgs),
    /// Merge the shard folders of one campaign into exactly its unsharded result.
    Merge {
        /// The shard folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output folder [default: out/<campaign name>].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        #[command(flatten)]
        outputs: OutputFlags,
        /// Replace a campaign in the output folder, or write beside files mmauv did not write
        /// (the shards are never touched, and never an input).
        #[arg(long)]
        force: bool,
    },
    /// Compare controllers on one scenario, or over a campaign: compare.csv, compare.json,
    /// overlay plots, and each controller's run in its own folder.
    Compare(CompareArgs),
    /// Tune a controller's gains for robustness: Nelder-Mead over a fixed-seed campaign, then
    /// the tuned against the starting controller on that campaign and on an unseen seed.
    Tune {
        /// The tune file (TOML).
        file: PathBuf,
        /// Output folder [default: out/<name>].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        #[command(flatten)]
        outputs: OutputFlags,
        /// Worker threads [default: one per core].
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// Write beside files mmauv did not write in the output folder (never over them; an
        /// earlier tuning of mmauv's there is replaced in any case).
        #[arg(long)]
        force: bool,
    },
    /// Draw a stretch of a finished run as an animated GIF (the report's scene).
    Animate(AnimateArgs),
    /// Validate a scenario, or a campaign (a dry run: every entry tried at its extremes), without
    /// running it.
    Check {
        /// Preset name or TOML path of a scenario or a campaign.
        scenario: String,
        /// Override a key, as for `run`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<Override>,
    },
}

/// What a command writes besides its data files.
#[derive(clap::Args, Default)]
struct OutputFlags {
    /// Skip the plots (PNG and SVG).
    #[arg(long)]
    no_plots: bool,
    /// Skip the HTML reports (report.html).
    #[arg(long)]
    no_report: bool,
}

impl OutputFlags {
    fn outputs(&self) -> mmauv::Outputs {
        mmauv::Outputs {
            plots: !self.no_plots,
            report: !self.no_report,
        }
    }
}

#[derive(clap::Args, Default)]
struct RunArgs {
    /// Preset name or path to a scenario TOML file.
    #[arg(default_value = "paper-nominal")]
    scenario: String,
    /// Output folder [default: out/<scenario name>].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    #[command(flatten)]
    outputs: OutputFlags,
    /// Override a key with a TOML value (repeatable), e.g. --set controller.k_e=50
    /// --set moving_mass.end_stops=false --set 'controller.delta=[-0.02, 0.0]' (quote brackets,
    /// braces and spaces for the shell).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<Override>,
    /// Write into a folder that holds files mmauv did not write (beside them, never over them).
    #[arg(long)]
    force: bool,
}

#[derive(clap::Args)]
struct AnimateArgs {
    /// A run's output folder (with timeseries.csv and scenario.toml).
    run_dir: PathBuf,
    /// Start of the stretch, s of run time.
    #[arg(long, value_name = "T0")]
    from: f64,
    /// End of the stretch, s of run time.
    #[arg(long, value_name = "T1")]
    to: f64,
    /// Frames per second of the GIF.
    #[arg(long, value_name = "N", default_value_t = 10.0)]
    fps: f64,
    /// Run seconds per second of the GIF (1: real time).
    #[arg(long, value_name = "X", default_value_t = 2.0)]
    speed: f64,
    /// Width and height in pixels.
    #[arg(long, value_name = "WxH", default_value = "600x300")]
    size: String,
    /// The GIF to write [default: RUN_DIR/animation.gif].
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
}

#[derive(clap::Args)]
struct CampaignArgs {
    /// Campaign preset name or path to a campaign TOML file.
    campaign: String,
    /// Output folder [default: out/<name>, or out/<name>-shard<I>of<N>].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    #[command(flatten)]
    outputs: OutputFlags,
    /// Worker threads of the runs [default: one per core]; the kept worst runs, re-run at the
    /// end, get one more (they wait on the disk for part of their time).
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Compute every run on its own instead of four at a time in SIMD lanes (the results are the
    /// same, bit for bit).
    #[arg(long)]
    scalar: bool,
    /// Compute the SIMD lanes in the target's baseline instruction set (SSE2 on x86-64) even
    /// where the CPU has AVX2 or AVX-512 (the results are the same, bit for bit).
    #[arg(long, conflicts_with = "scalar")]
    baseline_simd: bool,
    /// Compute the SIMD lanes in AVX2 even where the CPU has AVX-512 (the results are the same,
    /// bit for bit).
    #[arg(long, conflicts_with_all = ["scalar", "baseline_simd"])]
    avx2: bool,
    /// Run only shard I of N (I from 0): the runs with index % N == I. `env/N` takes I from
    /// SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Override a key of the base scenario (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<Override>,
    /// Continue an interrupted campaign in its folder (starts it when the folder holds none).
    #[arg(long, conflicts_with = "force")]
    resume: bool,
    /// Discard the campaign in the folder and start again.
    #[arg(long)]
    force: bool,
}

#[derive(clap::Args)]
struct CompareArgs {
    /// Preset name or path to a scenario TOML file.
    scenario: String,
    /// A controller to compare (repeatable): a kind (`pid`), a kind with settings
    /// (`pid,k_py=6,label=stiff`), an inline table (`{kind='lqr',r=[1.0,300.0]}`), or a compare
    /// file (`.toml` with [[controller]] tables). Default: the scenario's own controller and every
    /// other closed-loop kind with its default gains.
    #[arg(long = "controller", value_name = "SPEC")]
    controllers: Vec<String>,
    /// Run this campaign (preset or file; its base replaced by SCENARIO) with each controller,
    /// and compare success rates and percentiles.
    #[arg(long, value_name = "FILE")]
    campaign: Option<String>,
    /// Output folder [default: out/compare-<scenario>[-<campaign>]].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    #[command(flatten)]
    outputs: OutputFlags,
    /// Override a key of the scenario (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<Override>,
    /// Worker threads of the campaigns [default: one per core].
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Write beside files mmauv did not write in the output folder (never over them; an
    /// earlier comparison of mmauv's there is replaced in any case).
    #[arg(long)]
    force: bool,
}

/// A failure with its exit code.
struct Failure {
    code: u8,
    message: String,
}

impl Failure {
    fn input(e: impl std::fmt::Display) -> Self {
        Failure {
            code: 2,
            message: e.to_string(),
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => run(RunArgs {
            scenario: "paper-nominal".into(),
            ..RunArgs::default()
        }),
        Some(Command::Run(args)) => run(args),
        Some(Command::Presets) => {
            for p in presets::SCENARIOS.iter().chain(presets::CAMPAIGNS) {
                outln!("{:<28} {}", p.name, p.summary);
            }
            Ok(0)
        }
        Some(Command::Campaign(args)) => run_campaign(args),
        Some(Command::Merge {
            dirs,
            out,
            outputs,
            force,
        }) => merge(&dirs, out, &outputs.outputs(), force),
        Some(Command::Animate(args)) => animate(&args),
        Some(Command::Show { preset }) => {
            match presets::scenario(&preset).or_else(|| presets::campaign(&preset)) {
                Some(p) => {
                    outln!("{}", p.toml.trim_end());
                    Ok(0)
                }
                None => Err(Failure::input(format!(
                    "no preset `{preset}`{}; presets: {}, {}",
                    scenario::load::preset_hint(std::path::Path::new(&preset)),
                    presets::scenario_names().join(", "),
                    presets::campaign_names().join(", ")
                ))),
            }
        }
        Some(Command::Check { scenario, set }) => check(&scenario, &set),
        Some(Command::Compare(args)) => compare(args),
        Some(Command::Tune {
            file,
            out,
            threads,
            outputs,
            force,
        }) => tune(&file, out, threads, outputs.outputs(), force),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(f) => {
            errln!("error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}

fn load(spec: &str, set: &[Override]) -> Result<scenario::Loaded, Failure> {
    let loaded = scenario::load(spec, set).map_err(Failure::input)?;
    for w in &loaded.warnings {
        errln!("warning: {w}");
    }
    Ok(loaded)
}

/// True when `spec` names a campaign (a campaign preset, or a file with a `base` key).
fn is_campaign(spec: &str) -> bool {
    presets::campaign(spec).is_some()
        || (presets::scenario(spec).is_none()
            && mmauv::input::read_input_file(std::path::Path::new(spec))
                .ok()
                .and_then(|text| text.parse::<toml::Table>().ok())
                .is_some_and(|t| t.contains_key("base")))
}

fn check(spec: &str, set: &[Override]) -> Result<u8, Failure> {
    if is_campaign(spec) {
        // A dry run of a campaign: the file, its base and every [[vary]] entry tried at its
        // extremes, all problems at once; nothing is run.
        let loaded = campaign::load(spec, set).map_err(Failure::input)?;
        let c = &loaded.campaign;
        outln!(
            "{spec}: valid campaign `{}`: {} run{} of base scenario `{}` ({} s each), {} [[vary]] entr{}; nothing was run",
            c.name,
            c.total_runs(),
            if c.total_runs() == 1 { "" } else { "s" },
            c.base.name,
            c.base.simulation.duration,
            c.vary.len(),
            if c.vary.len() == 1 { "y" } else { "ies" }
        );
        return Ok(0);
    }
    let loaded = load(spec, set)?;
    let s = &loaded.scenario;
    outln!(
        "{}: valid scenario `{}` ({} s, step {} s, control period {} s, {} rows)",
        loaded.origin,
        s.name,
        s.simulation.duration,
        s.simulation.step,
        s.simulation.control_period,
        s.simulation.periods() + 1
    );
    Ok(0)
}

fn run(args: RunArgs) -> Result<u8, Failure> {
    let loaded = load(&args.scenario, &args.set)?;
    let s = &loaded.scenario;
    let dir = args
        .out
        .unwrap_or_else(|| PathBuf::from("out").join(&s.name));
    let options = mmauv::RunOptions {
        outputs: args.outputs.outputs(),
        force: args.force,
    };
    let result = mmauv::run_to_dir(s, &dir, options).map_err(Failure::input)?;
    for name in &result.leftovers {
        errln!(
            "note: removed {}, left in {} by an interrupted mmauv",
            name,
            dir.display()
        );
    }
    print_summary(&s.name, s.simulation.settle_time, &result.summary);
    let names: Vec<String> = result
        .files
        .iter()
        .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect();
    outln!("wrote {}/: {}", dir.display(), names.join(" "));
    if !result.replaced.is_empty() {
        outln!(
            "  (replacing the earlier run in {}/; none of its files are left)",
            dir.display()
        );
    }
    match &result.outcome.divergence {
        Some(d) => {
            errln!(
                "error: the simulation {d}; the outputs up to t = {} s are written",
                result.outcome.t_end
            );
            Ok(1)
        }
        None => Ok(0),
    }
}

fn print_summary(name: &str, settle: f64, s: &Summary) {
    let f = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.4}"));
    let status = match s.status {
        mmauv::metrics::Status::Ok => "ok",
        mmauv::metrics::Status::Diverged => "DIVERGED",
    };
    outln!(
        "{name}: {status}, {} samples to t = {} s",
        s.samples,
        s.t_end
    );
    outln!(
        "  {:<22} {:>10} {:>12}",
        "",
        "all t",
        format!("t > {settle} s")
    );
    let rows = [
        ("max |x - x_d| (m)", s.max_abs_ex, s.max_abs_ex_settled),
        ("max |y - y_d| (m)", s.max_abs_ey, s.max_abs_ey_settled),
        ("rms x - x_d (m)", s.rms_ex, s.rms_ex_settled),
        ("rms y - y_d (m)", s.rms_ey, s.rms_ey_settled),
        ("max |e1| (m)", s.max_abs_e1, s.max_abs_e1_settled),
        ("max |e2| (m)", s.max_abs_e2, s.max_abs_e2_settled),
    ];
    for (label, all, settled) in rows {
        outln!("  {label:<22} {:>10} {:>12}", f(all), f(settled));
    }
    let pct = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{:.1}%", 100.0 * v));
    outln!(
        "  max |s| {} m, max |w1| {} N; F in [{}, {}] N; F saturated {}, s_c saturated {}, w1c saturated {}",
        f(s.max_abs_s),
        f(s.max_abs_w1),
        f(s.f_min),
        f(s.f_max),
        pct(s.frac_f_saturated),
        pct(s.frac_s_saturated),
        pct(s.frac_w1c_saturated)
    );
    outln!(
        "  effort: integral F^2 dt {} N^2 s, mass travel {} m, integral |w1| dt {} N s",
        f(s.int_f2),
        f(s.travel_s),
        f(s.int_abs_w1)
    );
    let counters: Vec<String> = s
        .counters
        .iter()
        .map(|(name, n)| format!("{name} {n}"))
        .collect();
    outln!(
        "  end-stop contacts {}, time at a stop {:.1} s{}",
        s.end_stop_contacts,
        s.time_at_stop,
        if counters.is_empty() {
            String::new()
        } else {
            format!("; {}", counters.join(", "))
        }
    );
}

/// `I/N`, or `env/N` with I from the scheduler's environment.
fn parse_shard(text: &str) -> Result<[u64; 2], Failure> {
    let bad = |why: String| Failure::input(format!("--shard {text}: {why}"));
    let (i, n) = text
        .split_once('/')
        .ok_or_else(|| bad("expected I/N, e.g. 0/4, or env/N".into()))?;
    let n: u64 = n
        .trim()
        .parse()
        .map_err(|_| bad(format!("N = {n:?} is not a whole number")))?;
    let i: u64 = if i.trim() == "env" {
        let (var, value) = ["SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"]
            .iter()
            .find_map(|v| std::env::var(v).ok().map(|x| (*v, x)))
            .ok_or_else(|| {
                bad("neither SLURM_ARRAY_TASK_ID nor JOB_COMPLETION_INDEX is set".into())
            })?;
        value
            .trim()
            .parse()
            .map_err(|_| bad(format!("{var} = {value:?} is not a whole number")))?
    } else {
        i.trim()
            .parse()
            .map_err(|_| bad(format!("I = {i:?} is not a whole number")))?
    };
    if n == 0 || i >= n {
        return Err(bad(format!("expected 0 <= I < N, got I = {i}, N = {n}")));
    }
    Ok([i, n])
}

fn stop_flag() -> &'static AtomicBool {
    static STOP: AtomicBool = AtomicBool::new(false);
    // Without a handler (it cannot be installed twice) Ctrl-C simply ends the process; the
    // journal holds every finished run either way.
    let _ = ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        errln!(
            "\ninterrupted: finishing the runs under way and saving them (Ctrl-C again to quit at once)"
        );
    });
    &STOP
}

/// Which path computed a campaign's runs, and why the lanes left any to the scalar path:
/// "1000 in SIMD lanes of 4, AVX2", "12 in SIMD lanes of 4, AVX2; 3 scalar: 3 with a water
/// current", "scalar".
fn engine_note(
    ran: u64,
    in_lanes: u64,
    fallback: &std::collections::BTreeMap<String, u64>,
    engine: campaign::Engine,
) -> String {
    let (lanes, isa) = match engine {
        campaign::Engine::Lanes(isa) => (isa.lanes(), isa.name()),
        campaign::Engine::Scalar => (0, ""),
    };
    let why = campaign::fallback_note(fallback);
    let why = if why.is_empty() {
        why
    } else {
        format!(": {why}")
    };
    match (in_lanes, ran - in_lanes.min(ran)) {
        (0, m) if !why.is_empty() => format!("{m} scalar{why}"),
        (0, _) => "scalar".into(),
        (n, 0) => format!("{n} in SIMD lanes of {lanes}, {isa}"),
        (n, m) => format!("{n} in SIMD lanes of {lanes}, {isa}; {m} scalar{why}"),
    }
}

fn run_campaign(args: CampaignArgs) -> Result<u8, Failure> {
    let shard = match &args.shard {
        Some(s) => parse_shard(s)?,
        None => [0, 1],
    };
    campaign::check_threads(args.threads).map_err(Failure::input)?;
    let loaded = campaign::load(&args.campaign, &args.set).map_err(Failure::input)?;
    let c = &loaded.campaign;
    let dir = args.out.unwrap_or_else(|| {
        let name = if shard[1] > 1 {
            format!("{}-shard{}of{}", c.name, shard[0], shard[1])
        } else {
            c.name.clone()
        };
        PathBuf::from("out").join(name)
    });
    let opts = campaign::Options {
        threads: args.threads,
        shard,
        resume: args.resume,
        force: args.force,
        plots: !args.outputs.no_plots,
        report: !args.outputs.no_report,
        engine: if args.scalar {
            campaign::Engine::Scalar
        } else if args.baseline_simd {
            campaign::Engine::Lanes(campaign::Isa::Baseline)
        } else if args.avx2 {
            campaign::Engine::Lanes(campaign::Isa::Avx2)
        } else {
            campaign::Engine::Lanes(campaign::Isa::Best)
        },
    };
    let total = c.total_runs();
    let mine = (0..total).filter(|i| i % shard[1] == shard[0]).count();
    let threads = args
        .threads
        .unwrap_or_else(rayon::current_num_threads)
        .min(mine.max(1));
    errln!(
        "{}: {} run{}{}, {threads} thread{}",
        c.name,
        total,
        if total == 1 { "" } else { "s" },
        if shard[1] > 1 {
            format!(" ({mine} in shard {}/{})", shard[0], shard[1])
        } else {
            String::new()
        },
        if threads == 1 { "" } else { "s" }
    );
    let started = std::time::Instant::now();
    let ended = campaign::run(&loaded, &dir, &opts, stop_flag(), &Bar::default())
        .map_err(Failure::input)?;
    let secs = started.elapsed().as_secs_f64();
    match ended {
        Ended::Interrupted { done, total } => {
            errln!(
                "interrupted after {done} of {total} runs; they are saved in {}/runs.jsonl. Continue with: {}",
                dir.display(),
                resume_command(&dir)
            );
            Ok(130)
        }
        Ended::Complete {
            ran,
            in_lanes,
            fallback,
            aggregate: None,
        } => {
            outln!(
                "shard {}/{}: {ran} runs in {secs:.1} s ({}) written to {}; combine the shards with: mmauv merge DIR...",
                shard[0],
                shard[1],
                engine_note(ran, in_lanes, &fallback, opts.engine),
                dir.display()
            );
            Ok(0)
        }
        Ended::Complete {
            ran,
            in_lanes,
            fallback,
            aggregate: Some(a),
        } => {
            outln!(
                "{ran} runs in {secs:.1} s ({})",
                engine_note(ran, in_lanes, &fallback, opts.engine)
            );
            print_aggregate(c, &a);
            let plots = if opts.plots { " plots" } else { "" };
            let report = if opts.report { " report.html" } else { "" };
            outln!(
                "wrote {}/: runs.csv aggregate.json runs.jsonl{plots}{report}",
                dir.display()
            );
            Ok(0)
        }
    }
}

/// The command line that continues this campaign: the same arguments as given (shard, --set,
/// threads, --no-plots, ...), with the output folder named and `--resume` in place of
/// `--force`, quoted for a POSIX shell.
fn resume_command(dir: &std::path::Path) -> String {
    // Not `env::args`, which panics on an argument that is not UTF-8 (a path may be any bytes).
    let args: Vec<String> = std::env::args_os()
        .skip(1)
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    resume_line(&args, dir)
}

/// [`resume_command`] of the arguments `args` (without the program's name). The options are
/// those before a `--`, if any: the added ones go there too, since after it they would be
/// taken as the campaign.
fn resume_line(args: &[String], dir: &std::path::Path) -> String {
    let end = args.iter().position(|a| a == "--").unwrap_or(args.len());
    let (options, rest) = args.split_at(end);
    let mut options: Vec<String> = options
        .iter()
        .filter(|a| *a != "--force")
        .cloned()
        .collect();
    let names_out = options
        .iter()
        .any(|a| a == "--out" || a.starts_with("--out="));
    if !names_out {
        options.push("--out".into());
        options.push(dir.display().to_string());
    }
    if !options.iter().any(|a| a == "--resume") {
        options.push("--resume".into());
    }
    std::iter::once("mmauv".to_string())
        .chain(
            options
                .iter()
                .chain(rest)
                .map(|a| scenario::load::shell_quote(a)),
        )
        .collect::<Vec<_>>()
        .join(" ")
}

fn merge(
    dirs: &[PathBuf],
    out: Option<PathBuf>,
    outputs: &mmauv::Outputs,
    force: bool,
) -> Result<u8, Failure> {
    let (loaded, _) = campaign::load_dir(&dirs[0]).map_err(Failure::input)?;
    let out = out.unwrap_or_else(|| PathBuf::from("out").join(&loaded.campaign.name));
    let a = campaign::merge(dirs, &out, outputs, force, &Bar::default()).map_err(Failure::input)?;
    print_aggregate(&loaded.campaign, &a);
    outln!("wrote {}/", out.display());
    Ok(0)
}

fn animate(args: &AnimateArgs) -> Result<u8, Failure> {
    let size = args
        .size
        .split_once('x')
        .and_then(|(w, h)| Some((w.trim().parse().ok()?, h.trim().parse().ok()?)))
        .ok_or_else(|| {
            Failure::input(format!(
                "--size {}: expected WIDTHxHEIGHT in pixels, e.g. 600x300",
                args.size
            ))
        })?;
    let opts = mmauv::animate::Options {
        from: args.from,
        to: args.to,
        fps: args.fps,
        speed: args.speed,
        size,
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| args.run_dir.join("animation.gif"));
    let a = mmauv::animate::animate(&args.run_dir, &opts, &out).map_err(Failure::input)?;
    outln!(
        "wrote {}: {} frames, {:.1} s at {} frames a second, x{}, {} KB",
        out.display(),
        a.frames,
        a.frames as f64 * a.delay_cs as f64 / 100.0,
        100.0 / a.delay_cs as f64,
        args.speed,
        a.bytes / 1000
    );
    Ok(0)
}

fn print_aggregate(c: &campaign::Campaign, a: &Aggregate) {
    outln!(
        "{}: {} runs: {} ok, {} diverged, {} invalid",
        a.name,
        a.runs,
        a.ok,
        a.diverged,
        a.invalid
    );
    if !a.success.criterion.is_empty() {
        let crit = a
            .success
            .criterion
            .iter()
            .map(|(m, b)| format!("{m} <= {b}"))
            .collect::<Vec<_>>()
            .join(", ");
        let ci = a.success.ci95.map_or(String::new(), |[lo, hi]| {
            format!(" (95% CI {:.1}% to {:.1}%)", 100.0 * lo, 100.0 * hi)
        });
        outln!(
            "  success ({crit}): {} of {} = {:.1}%{ci}",
            a.success.count,
            a.runs,
            100.0 * a.success.rate
        );
    }
    outln!(
        "  {:<22} {:>6} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "metric",
        "runs",
        "min",
        "p5",
        "p50",
        "p95",
        "max"
    );
    for m in &c.metrics {
        if let Some(s) = a.metrics.get(*m) {
            let f = |v: Option<f64>| number(m, v);
            outln!(
                "  {m:<22} {:>6} {:>10} {:>10} {:>10} {:>10} {:>10}",
                s.count,
                f(s.min),
                f(s.p5),
                f(s.p50),
                f(s.p95),
                f(s.max)
            );
        }
    }
    let with_value = a.metrics.values().map(|s| s.count).min().unwrap_or(0);
    if (with_value as u64) < a.ok {
        outln!(
            "  (\"runs\": the runs that reached their end with a value of the metric; t_converged has none for a run still outside its band at the end)"
        );
    }
    for w in &a.worst {
        outln!(
            "  kept run {} ({} = {}) in {}",
            w.index,
            c.keep_by,
            number(c.keep_by, w.value),
            w.folder
        );
    }
}

/// A metric's value for a table: counts as whole numbers (a percentile of counts may fall
/// between two), other metrics to four decimals.
fn number(metric: &str, v: Option<f64>) -> String {
    match v {
        None => "-".to_string(),
        Some(x) if mmauv::metrics::Summary::is_count(metric) => {
            // Two decimals at most, and none for a whole number: 222, 221.95, 221.5.
            let s = format!("{x:.2}");
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        }
        Some(x) => format!("{x:.4}"),
    }
}

/// A progress bar of `total` steps, drawn on stderr when it is a terminal and hidden otherwise.
fn terminal_bar(total: u64) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    let target = if std::io::stderr().is_terminal() {
        indicatif::ProgressDrawTarget::stderr()
    } else {
        indicatif::ProgressDrawTarget::hidden()
    };
    indicatif::ProgressBar::with_draw_target(Some(total), target)
}

/// The progress bar of a campaign, on stderr when it is a terminal; warnings printed above it.
#[derive(Default)]
struct Bar {
    bar: std::sync::OnceLock<indicatif::ProgressBar>,
}

impl Progress for Bar {
    fn start(&self, total: u64) {
        let bar = terminal_bar(total);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{wide_bar}] {pos}/{len} runs, {rate} runs/s, {eta} left",
        ) {
            let style = style.with_key(
                "rate",
                |state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                    let _ = write!(w, "{:.0}", state.per_sec());
                },
            );
            bar.set_style(style.progress_chars("=> "));
        }
        let _ = self.bar.set(bar);
    }

    fn advance(&self, n: u64) {
        if let Some(bar) = self.bar.get() {
            bar.inc(n);
        }
    }

    fn finish(&self) {
        if let Some(bar) = self.bar.get() {
            bar.finish_and_clear();
        }
    }

    fn warning(&self, message: &str) {
        match self.bar.get() {
            Some(bar) => bar.suspend(|| errln!("warning: {message}")),
            None => errln!("warning: {message}"),
        }
    }
}

/// The controllers named on the command line (kinds, settings, tables, compare files).
fn compare_entries(
    specs: &[String],
    scenario: &scenario::Scenario,
) -> Result<Vec<mmauv::compare::Entry>, Failure> {
    use mmauv::compare::{self, Entry};
    if specs.is_empty() {
        return Ok(compare::default_entries(scenario));
    }
    let mut out = Vec::new();
    for spec in specs {
        if spec.ends_with(".toml") && !spec.trim_start().starts_with('{') {
            out.extend(compare::read_file(std::path::Path::new(spec)).map_err(Failure::input)?);
        } else {
            out.push(Entry::parse(spec).map_err(Failure::input)?);
        }
    }
    Ok(out)
}

fn compare(args: CompareArgs) -> Result<u8, Failure> {
    campaign::check_threads(args.threads).map_err(Failure::input)?;
    let loaded = load(&args.scenario, &args.set)?;
    let s = &loaded.scenario;
    let entries = compare_entries(&args.controllers, s)?;
    for w in mmauv::compare::warnings(s, &entries) {
        errln!("warning: {w}");
    }
    let campaign = args
        .campaign
        .as_deref()
        .map(|c| campaign::load(c, &[]).map_err(Failure::input))
        .transpose()?;
    let dir = args.out.unwrap_or_else(|| {
        let mut name = format!("compare-{}", s.name);
        if let Some(c) = &campaign {
            name.push('-');
            name.push_str(&c.campaign.name);
        }
        PathBuf::from("out").join(name)
    });
    let opts = mmauv::compare::Options {
        threads: args.threads,
        plots: !args.outputs.no_plots,
        report: !args.outputs.no_report,
        force: args.force,
    };
    errln!(
        "comparing {} on {}{}",
        entries
            .iter()
            .map(|e| e.label.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        s.name,
        campaign.as_ref().map_or(String::new(), |c| format!(
            " over campaign {} ({} runs each)",
            c.campaign.name,
            c.campaign.total_runs()
        ))
    );
    let c = mmauv::compare::run(
        s,
        &entries,
        campaign.as_ref(),
        &dir,
        &opts,
        stop_flag(),
        &Bars::default(),
    )
    .map_err(|e| match e {
        mmauv::compare::CompareError::Interrupted => Failure {
            code: 130,
            message: e.to_string(),
        },
        e => Failure::input(e),
    })?;
    print_comparison(&c);
    outln!(
        "wrote {}/: compare.csv compare.json{} and one folder per controller",
        dir.display(),
        if opts.plots {
            " compare-path compare-errors compare-actuators"
        } else {
            ""
        }
    );
    let diverged: Vec<&str> = c
        .controllers
        .iter()
        .filter(|r| r.run.status == mmauv::metrics::Status::Diverged)
        .map(|r| r.label.as_str())
        .collect();
    if diverged.is_empty() {
        Ok(0)
    } else {
        errln!(
            "error: the run of {} diverged; its outputs up to the divergence are written",
            diverged.join(", ")
        );
        Ok(1)
    }
}

fn print_comparison(c: &mmauv::compare::Comparison) {
    use mmauv::compare::Comparison;
    let f = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.4}"));
    let cols = [
        ("max|ex|", "max_abs_ex_settled"),
        ("max|ey|", "max_abs_ey_settled"),
        ("rms ey", "rms_ey_settled"),
        ("int F^2", "int_f2"),
        ("travel", "travel_s"),
        ("int|w1|", "int_abs_w1"),
        ("s sat", "frac_s_saturated"),
        ("stops", "end_stop_contacts"),
        ("t_conv", "t_converged"),
    ];
    let stat = if c.campaign.is_some() { "p95" } else { "" };
    outln!(
        "{}{}: {}",
        c.scenario,
        c.campaign
            .as_ref()
            .map_or(String::new(), |n| format!(" over {n}")),
        if stat.is_empty() {
            "metrics after settle_time (m, N^2 s, m, N s)"
        } else {
            "p95 over the runs (m, N^2 s, m, N s); success with its 95% interval"
        }
    );
    let mut head = format!("  {:<20}", "controller");
    for (h, _) in cols {
        head.push_str(&format!(" {h:>10}"));
    }
    if c.campaign.is_some() {
        head.push_str("  success");
    }
    outln!("{head}");
    for r in &c.controllers {
        let mut line = format!("  {:<20}", r.label);
        for (_, m) in cols {
            line.push_str(&format!(" {:>10}", f(Comparison::value(r, m, stat))));
        }
        if let Some(cr) = &r.campaign {
            let ci = cr.success.ci95.map_or(String::new(), |[lo, hi]| {
                format!(" ({:.1}% to {:.1}%)", 100.0 * lo, 100.0 * hi)
            });
            line.push_str(&format!(
                "  {}/{} = {:.1}%{ci}",
                cr.success.count,
                cr.runs,
                100.0 * cr.success.rate
            ));
        }
        outln!("{line}");
    }
}

/// Progress bars for several campaigns (or runs) in turn: a new bar at each `start`.
#[derive(Default)]
struct Bars {
    bar: std::sync::Mutex<Option<indicatif::ProgressBar>>,
}

impl Bars {
    fn with<R>(&self, f: impl FnOnce(&mut Option<indicatif::ProgressBar>) -> R) -> R {
        let mut g = self.bar.lock().unwrap_or_else(|e| e.into_inner());
        f(&mut g)
    }
}

impl Progress for Bars {
    fn start(&self, total: u64) {
        let bar = terminal_bar(total);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{wide_bar}] {pos}/{len} {msg}, {eta} left",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        self.with(|b| {
            if let Some(old) = b.take() {
                old.finish_and_clear();
            }
            *b = Some(bar);
        });
    }

    fn advance(&self, n: u64) {
        self.with(|b| {
            if let Some(bar) = b {
                bar.inc(n);
            }
        });
    }

    fn finish(&self) {
        self.with(|b| {
            if let Some(bar) = b.take() {
                bar.finish_and_clear();
            }
        });
    }

    fn warning(&self, message: &str) {
        self.with(|b| match b {
            Some(bar) => bar.suspend(|| errln!("warning: {message}")),
            None => errln!("warning: {message}"),
        });
    }
}

/// Tuning progress: a spinner with the evaluation count and the best objective so far.
struct TuneBar(indicatif::ProgressBar);

impl mmauv::tune::Progress for TuneBar {
    fn evaluated(&self, e: &mmauv::tune::Evaluation, best: f64) {
        let gains: Vec<String> = e.gains.iter().map(|g| format!("{g:.4}")).collect();
        self.0.set_message(format!(
            "evaluation {}: J = {:.5} at [{}] ({}/{} runs succeed); best J = {best:.5}",
            e.index,
            e.objective,
            gains.join(", "),
            e.successes,
            e.runs
        ));
        self.0.tick();
    }
}

fn tune(
    file: &std::path::Path,
    out: Option<PathBuf>,
    threads: Option<usize>,
    outputs: mmauv::Outputs,
    force: bool,
) -> Result<u8, Failure> {
    let mmauv::Outputs { plots, report } = outputs;
    campaign::check_threads(threads).map_err(Failure::input)?;
    let spec = mmauv::tune::load(file).map_err(Failure::input)?;
    let dir = out.unwrap_or_else(|| PathBuf::from("out").join(&spec.name));
    errln!(
        "tuning {} gain(s) of {} on {} runs of {} (seed {}), at most {} Nelder-Mead iterations; then verifying on {} runs of seed {}",
        spec.gains.len(),
        spec.start
            .table
            .get("kind")
            .and_then(|v| v.as_str())
            .unwrap_or("?"),
        spec.runs,
        spec.campaign.campaign.name,
        spec.seed,
        spec.iterations,
        spec.verify_runs,
        spec.verify_seed
    );
    use std::io::IsTerminal;
    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new_spinner()
    } else {
        indicatif::ProgressBar::hidden()
    };
    let started = std::time::Instant::now();
    let result = mmauv::tune::run(
        &spec,
        &dir,
        &mmauv::tune::Options {
            threads,
            plots,
            report,
            force,
        },
        stop_flag(),
        &TuneBar(bar.clone()),
        &Bars::default(),
    );
    bar.finish_and_clear();
    let o = result.map_err(|e| match e {
        mmauv::tune::TuneError::Interrupted
        | mmauv::tune::TuneError::Compare(mmauv::compare::CompareError::Interrupted) => Failure {
            code: 130,
            message: e.to_string(),
        },
        e => Failure::input(e),
    })?;
    outln!(
        "{} evaluations, {} iterations ({}) in {:.1} s",
        o.evaluations,
        o.iterations,
        o.termination,
        started.elapsed().as_secs_f64()
    );
    let show = |e: &mmauv::tune::Evaluation| {
        let gains: Vec<String> = o
            .keys
            .iter()
            .zip(&e.gains)
            .map(|(k, g)| format!("{} = {g:.6}", k.join(" = ")))
            .collect();
        format!(
            "{}: J = {:.5}, p{} {} = {}, mean s_c saturated {}, {}/{} runs succeed",
            gains.join(", "),
            e.objective,
            o.objective.percentile,
            o.objective.metric,
            e.metric.map_or("-".into(), |v| format!("{v:.5}")),
            e.saturation
                .map_or("-".into(), |v| format!("{:.1}%", 100.0 * v)),
            e.successes,
            e.runs
        )
    };
    outln!("  start: {}", show(&o.start));
    outln!("  best:  {}", show(&o.best));
    outln!("on the tuning campaign (seed {}):", o.tuning[1]);
    print_comparison(&o.compare_tuning);
    outln!(
        "on the verification campaign (seed {}, unseen):",
        o.verification[1]
    );
    print_comparison(&o.compare_verify);
    outln!(
        "wrote {}/: tuned.toml history.csv tune.json{} compare-tuning/ compare-verify/",
        dir.display(),
        if plots { " convergence.png" } else { "" }
    );
    Ok(0)
}

#[cfg(test)]
mod tests {
    use super::resume_line;

    fn line(args: &[&str]) -> String {
        let args: Vec<String> = args.iter().map(|a| a.to_string()).collect();
        resume_line(&args, std::path::Path::new("out/my mc"))
    }

    /// The options the resume command adds go before a `--`; after it, words that look like
    /// options (`--force`, `--out`, `--resume`) are names, kept as they are.
    #[test]
    fn the_resume_command_puts_its_options_before_a_double_dash() {
        assert_eq!(
            line(&["campaign", "--threads", "1", "--", "c.toml"]),
            "mmauv campaign --threads 1 --out 'out/my mc' --resume -- c.toml"
        );
        assert_eq!(
            line(&["campaign", "--force", "--", "--force"]),
            "mmauv campaign --out 'out/my mc' --resume -- --force"
        );
        assert_eq!(
            line(&["campaign", "--out", "o", "--", "--resume", "--"]),
            "mmauv campaign --out o --resume -- --resume --"
        );
        assert_eq!(
            line(&["campaign", "--", "--out"]),
            "mmauv campaign --out 'out/my mc' --resume -- --out"
        );
    }

    /// Without `--`: the options at the end, `--force` dropped, `--out=DIR` kept, and odd words
    /// quoted for a POSIX shell.
    #[test]
    fn the_resume_command_quotes_odd_arguments() {
        assert_eq!(
            line(&["campaign", "c.toml", "--force"]),
            "mmauv campaign c.toml --out 'out/my mc' --resume"
        );
        assert_eq!(
            line(&["campaign", "c.toml", "--out=x y", "--resume"]),
            "mmauv campaign c.toml '--out=x y' --resume"
        );
        assert_eq!(
            line(&[
                "campaign",
                "it's.toml",
                "--set",
                "trajectory.kind=\"line\"",
                "--set",
                "",
                "--set",
                "controller.delta=[-0.02, 0.0]",
                "--",
            ]),
            "mmauv campaign 'it'\\''s.toml' --set 'trajectory.kind=\"line\"' --set '' --set \
             'controller.delta=[-0.02, 0.0]' --out 'out/my mc' --resume --"
        );
    }
}
