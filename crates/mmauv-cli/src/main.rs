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

use mmauv::campaign::{self, Aggregate, Ended, Progress};
use mmauv::metrics::Summary;
use mmauv::scenario::{self, Override, presets};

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
        /// Skip the plots.
        #[arg(long)]
        no_plots: bool,
        /// Skip the HTML reports (report.html).
        #[arg(long)]
        no_report: bool,
    },
    /// Draw a stretch of a finished run as an animated GIF (the report's scene).
    Animate(AnimateArgs),
    /// Validate a scenario without running it.
    Check {
        /// Preset name or TOML path.
        scenario: String,
        /// Override a key, as for `run`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<Override>,
    },
}

#[derive(clap::Args, Default)]
struct RunArgs {
    /// Preset name or path to a scenario TOML file.
    #[arg(default_value = "paper-nominal")]
    scenario: String,
    /// Output folder [default: out/<scenario name>].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Override a key with a TOML value, e.g. --set controller.k_e=50 --set moving_mass.end_stops=false
    /// --set controller.delta=[-0.02,0.0] (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<Override>,
    /// Skip the plots (CSV, JSON and TOML only).
    #[arg(long)]
    no_plots: bool,
    /// Skip the HTML report (report.html).
    #[arg(long)]
    no_report: bool,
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
    /// Worker threads [default: one per core].
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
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
    /// Skip the plots.
    #[arg(long)]
    no_plots: bool,
    /// Skip the HTML reports (the campaign's and the kept runs' report.html).
    #[arg(long)]
    no_report: bool,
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
            for p in presets::PRESETS.iter().chain(campaign::PRESETS) {
                println!("{:<28} {}", p.name, p.summary);
            }
            Ok(0)
        }
        Some(Command::Campaign(args)) => run_campaign(args),
        Some(Command::Merge {
            dirs,
            out,
            no_plots,
            no_report,
        }) => merge(
            &dirs,
            out,
            &mmauv::Outputs {
                plots: !no_plots,
                report: !no_report,
            },
        ),
        Some(Command::Animate(args)) => animate(&args),
        Some(Command::Show { preset }) => match presets::get(&preset)
            .or_else(|| campaign::PRESETS.iter().find(|p| p.name == preset))
        {
            Some(p) => {
                print!("{}", p.toml);
                Ok(0)
            }
            None => Err(Failure::input(format!(
                "no preset `{preset}`; presets: {}, {}",
                presets::names().join(", "),
                campaign::PRESETS
                    .iter()
                    .map(|p| p.name)
                    .collect::<Vec<_>>()
                    .join(", ")
            ))),
        },
        Some(Command::Check { scenario, set }) => check(&scenario, &set),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(f) => {
            eprintln!("error: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}

fn load(spec: &str, set: &[Override]) -> Result<scenario::Loaded, Failure> {
    let loaded = scenario::load(spec, set).map_err(Failure::input)?;
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
    }
    Ok(loaded)
}

fn check(spec: &str, set: &[Override]) -> Result<u8, Failure> {
    let loaded = load(spec, set)?;
    let s = &loaded.scenario;
    println!(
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
    let outputs = mmauv::Outputs {
        plots: !args.no_plots,
        report: !args.no_report,
    };
    let result = mmauv::run_to_dir(s, &dir, &outputs).map_err(Failure::input)?;
    print_summary(&s.name, s.simulation.settle_time, &result.summary);
    let names: Vec<String> = result
        .files
        .iter()
        .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect();
    println!("wrote {}/: {}", dir.display(), names.join(" "));
    match &result.outcome.divergence {
        Some(d) => {
            eprintln!(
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
    println!(
        "{name}: {status}, {} samples to t = {} s",
        s.samples, s.t_end
    );
    println!(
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
        println!("  {label:<22} {:>10} {:>12}", f(all), f(settled));
    }
    let pct = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{:.1}%", 100.0 * v));
    println!(
        "  max |s| {} m, max |w1| {} N; F in [{}, {}] N; F saturated {}, s_c saturated {}, w1c saturated {}",
        f(s.max_abs_s),
        f(s.max_abs_w1),
        f(s.f_min),
        f(s.f_max),
        pct(s.frac_f_saturated),
        pct(s.frac_s_saturated),
        pct(s.frac_w1c_saturated)
    );
    let counters: Vec<String> = s
        .counters
        .iter()
        .map(|(name, n)| format!("{name} {n}"))
        .collect();
    println!(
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
        eprintln!(
            "\ninterrupted: finishing the runs under way and saving them (Ctrl-C again to quit at once)"
        );
    });
    &STOP
}

fn run_campaign(args: CampaignArgs) -> Result<u8, Failure> {
    let shard = match &args.shard {
        Some(s) => parse_shard(s)?,
        None => [0, 1],
    };
    if args.threads == Some(0) {
        return Err(Failure::input("--threads 0: expected at least 1"));
    }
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
        plots: !args.no_plots,
        report: !args.no_report,
    };
    let total = c.total_runs();
    let mine = (0..total).filter(|i| i % shard[1] == shard[0]).count();
    eprintln!(
        "{}: {} runs{}, {} threads",
        c.name,
        total,
        if shard[1] > 1 {
            format!(" ({mine} in shard {}/{})", shard[0], shard[1])
        } else {
            String::new()
        },
        args.threads.unwrap_or_else(rayon::current_num_threads)
    );
    let started = std::time::Instant::now();
    let ended = campaign::run(&loaded, &dir, &opts, stop_flag(), &Bar::default())
        .map_err(Failure::input)?;
    let secs = started.elapsed().as_secs_f64();
    match ended {
        Ended::Interrupted { done, total } => {
            eprintln!(
                "interrupted after {done} of {total} runs; they are saved in {}/runs.jsonl. Continue with the same command and options plus --resume: mmauv campaign {} --out {} --resume",
                dir.display(),
                args.campaign,
                dir.display()
            );
            Ok(130)
        }
        Ended::Complete {
            ran,
            aggregate: None,
        } => {
            println!(
                "shard {}/{}: {ran} runs in {secs:.1} s written to {}; combine the shards with: mmauv merge DIR...",
                shard[0],
                shard[1],
                dir.display()
            );
            Ok(0)
        }
        Ended::Complete {
            ran,
            aggregate: Some(a),
        } => {
            println!("{ran} runs in {secs:.1} s");
            print_aggregate(c, &a);
            let plots = if opts.plots { " plots" } else { "" };
            let report = if opts.report { " report.html" } else { "" };
            println!(
                "wrote {}/: runs.csv aggregate.json runs.jsonl{plots}{report}",
                dir.display()
            );
            Ok(0)
        }
    }
}

fn merge(dirs: &[PathBuf], out: Option<PathBuf>, outputs: &mmauv::Outputs) -> Result<u8, Failure> {
    let (loaded, _) = campaign::load_dir(&dirs[0]).map_err(Failure::input)?;
    let out = out.unwrap_or_else(|| PathBuf::from("out").join(&loaded.campaign.name));
    let a = campaign::merge(dirs, &out, outputs, &Bar::default()).map_err(Failure::input)?;
    print_aggregate(&loaded.campaign, &a);
    println!("wrote {}/", out.display());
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
    println!(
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
    println!(
        "{}: {} runs: {} ok, {} diverged, {} invalid",
        a.name, a.runs, a.ok, a.diverged, a.invalid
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
        println!(
            "  success ({crit}): {} of {} = {:.1}%{ci}",
            a.success.count,
            a.runs,
            100.0 * a.success.rate
        );
    }
    let f = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.4}"));
    println!(
        "  {:<22} {:>10} {:>10} {:>10} {:>10}",
        "metric (ok runs)", "p5", "p50", "p95", "max"
    );
    for m in &c.metrics {
        if let Some(s) = a.metrics.get(*m) {
            println!(
                "  {m:<22} {:>10} {:>10} {:>10} {:>10}",
                f(s.p5),
                f(s.p50),
                f(s.p95),
                f(s.max)
            );
        }
    }
    for w in &a.worst {
        println!(
            "  kept run {} ({} = {}) in {}",
            w.index,
            c.keep_by,
            f(w.value),
            w.folder
        );
    }
}

/// The progress bar of a campaign, on stderr when it is a terminal; warnings printed above it.
#[derive(Default)]
struct Bar {
    bar: std::sync::OnceLock<indicatif::ProgressBar>,
}

impl Progress for Bar {
    fn start(&self, total: u64) {
        use std::io::IsTerminal;
        let target = if std::io::stderr().is_terminal() {
            indicatif::ProgressDrawTarget::stderr()
        } else {
            indicatif::ProgressDrawTarget::hidden()
        };
        let bar = indicatif::ProgressBar::with_draw_target(Some(total), target);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{wide_bar}] {pos}/{len} runs, {per_sec}, {eta} left",
        ) {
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
            Some(bar) => bar.suspend(|| eprintln!("warning: {message}")),
            None => eprintln!("warning: {message}"),
        }
    }
}
