//! The `mmauv` command line: parse, call the library, write, pick the exit code.
//!
//! Exit codes: 0 success, 1 a simulation diverged (its outputs are written and say so),
//! 2 bad input (scenario, options, output location).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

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
    /// Run a scenario and write its time series, summary and plots.
    Run(RunArgs),
    /// List the presets.
    Presets,
    /// Print a preset's TOML, to copy and edit.
    Show {
        /// Preset name (see `mmauv presets`).
        preset: String,
    },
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
            for p in presets::PRESETS {
                println!("{:<20} {}", p.name, p.summary);
            }
            Ok(0)
        }
        Some(Command::Show { preset }) => match presets::get(&preset) {
            Some(p) => {
                print!("{}", p.toml);
                Ok(0)
            }
            None => Err(Failure::input(format!(
                "no preset `{preset}`; presets: {}",
                presets::names().join(", ")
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
    let result = mmauv::run_to_dir(s, &dir, !args.no_plots).map_err(Failure::input)?;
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
        "  max |s| {} m; F in [{}, {}] N; F saturated {}, s_c saturated {}",
        f(s.max_abs_s),
        f(s.f_min),
        f(s.f_max),
        pct(s.frac_f_saturated),
        pct(s.frac_s_saturated)
    );
    println!(
        "  end-stop contacts {}, time at a stop {:.1} s; A guard acted at {} samples",
        s.end_stop_contacts,
        s.time_at_stop,
        s.a_guard_samples.map_or("-".to_string(), |n| n.to_string())
    );
}
