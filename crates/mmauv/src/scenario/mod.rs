//! Scenario files: the contract with users.
//!
//! A scenario is a TOML file (or an embedded preset, [`presets`]) that says everything a run
//! needs: simulation settings, vehicle, moving mass, thruster, initial state, trajectory,
//! controller and disturbance. [`load`] reads one, applies `--set` overrides ([`Override`]),
//! checks every key ([`reader`]) and returns a typed, validated [`Scenario`] or every problem of
//! the file at once ([`ScenarioError::Invalid`]). [`Scenario::to_toml`] writes the fully resolved
//! scenario back (every default filled in, tables inlined), so that any run can be repeated.
//!
//! The keys and their defaults are documented in the README's scenario reference.

pub mod presets;
pub mod reader;
mod resolved;
mod tables;

use std::path::{Path, PathBuf};

use mmauv_core::control::AlphaDotMode;
use mmauv_core::reference::{Line, PaperDive, Sine};
use mmauv_core::{
    BacksteppingGains, DisturbanceTerm, ModelError, ModelParams, MovingMassParams, State,
    ThrusterLimits, VehicleParams,
};
use toml::{Table, Value};

use crate::noise::GaussMarkov;
use reader::{Diagnostics, Problem, Rule, Section};

/// Time settings of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulationSettings {
    /// Simulated time, s.
    pub duration: f64,
    /// RK4 step `h`, s.
    pub step: f64,
    /// Control period, s: an integer multiple of `step`; the controller is sampled at its start
    /// and held over it.
    pub control_period: f64,
    /// Metrics with the `_settled` suffix use only samples with `t > settle_time`, s.
    pub settle_time: f64,
    /// Seed of the random disturbance terms.
    pub seed: u64,
    /// Half-width of the band, m, that `t_converged` measures entry into: both inertial
    /// errors within it for the rest of the run.
    pub convergence_band: f64,
}

impl SimulationSettings {
    /// RK4 steps per control period.
    pub fn substeps(&self) -> usize {
        (self.control_period / self.step).round() as usize
    }

    /// Control periods in the run (the time series has one more row: both ends).
    pub fn periods(&self) -> usize {
        (self.duration / self.control_period).round() as usize
    }
}

/// The desired trajectory.
#[derive(Clone, Debug, PartialEq)]
pub enum Trajectory {
    /// Section 4's dive.
    PaperDive(PaperDive),
    /// A straight line.
    Line(Line),
    /// A depth oscillation around a line.
    Sine(Sine),
    /// A natural cubic spline through rows `[t, x, y]`.
    Waypoints(Vec<[f64; 3]>),
}

/// The tracking controller's settings.
#[derive(Clone, Debug, PartialEq)]
pub struct BacksteppingSpec {
    /// Gains.
    pub gains: BacksteppingGains,
    /// Relative errors of the controller's copy of the parameters.
    pub model_error: ModelError,
    /// How `alpha_dot` is computed.
    pub alpha_dot: AlphaDotMode,
}

/// Prescribed inputs.
#[derive(Clone, Debug, PartialEq)]
pub enum OpenLoopSpec {
    /// Constant `F`, N, and `w1c`, N.
    Constant {
        /// Thrust demand, N.
        thrust: f64,
        /// Servo command, N.
        w1c: f64,
    },
    /// Rows `[t, F, w1c]`.
    Table(Vec<[f64; 3]>),
}

/// Which controller drives the vehicle.
#[derive(Clone, Debug, PartialEq)]
pub enum ControllerSpec {
    /// Sections 2 and 3 of the paper.
    Backstepping(BacksteppingSpec),
    /// Prescribed inputs.
    OpenLoop(OpenLoopSpec),
}

/// One term of a disturbance or current channel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Term {
    /// A deterministic term (constant or sine).
    Fixed(DisturbanceTerm),
    /// Band-limited noise, drawn per run from `simulation.seed`.
    GaussMarkov(GaussMarkov),
}

/// `tau_d` per channel as sums of terms.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DisturbanceSpec {
    /// Surge, N.
    pub surge: Vec<Term>,
    /// Heave, N.
    pub heave: Vec<Term>,
    /// Pitch, N m.
    pub pitch: Vec<Term>,
}

/// The water current, inertial frame, per axis as sums of terms.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CurrentSpec {
    /// Horizontal component, m/s.
    pub x: Vec<Term>,
    /// Vertical component, m/s.
    pub y: Vec<Term>,
}

/// A validated scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Name, also the default output folder `out/<name>/`.
    pub name: String,
    /// Free text.
    pub description: String,
    /// Time settings.
    pub simulation: SimulationSettings,
    /// The true vehicle (the plant).
    pub model: ModelParams,
    /// True when the slot has physical ends.
    pub end_stops: bool,
    /// Restitution coefficient of the ends.
    pub restitution: f64,
    /// Thrust limits.
    pub thruster: ThrusterLimits,
    /// Initial state.
    pub initial: State,
    /// Desired trajectory.
    pub trajectory: Trajectory,
    /// Controller.
    pub controller: ControllerSpec,
    /// Disturbance.
    pub disturbance: DisturbanceSpec,
    /// Water current.
    pub current: CurrentSpec,
}

/// Where a scenario's text came from.
#[derive(Clone, Debug, PartialEq)]
pub enum Origin {
    /// A file on disk.
    File(PathBuf),
    /// An embedded preset.
    Preset(&'static str),
}

impl std::fmt::Display for Origin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Origin::File(p) => write!(f, "{}", p.display()),
            Origin::Preset(name) => write!(f, "preset {name}"),
        }
    }
}

/// A `--set KEY=VALUE` override.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// Key path, e.g. `controller.k_e` or `disturbance.surge[0].phase`.
    pub path: String,
    /// The value.
    pub value: Value,
    /// The text as given, for messages.
    pub text: String,
}

impl std::str::FromStr for Override {
    type Err = String;

    /// `KEY=VALUE`, VALUE a TOML value (`30`, `false`, `[-0.02, 0.0]`, `"line"`); a VALUE that is
    /// not valid TOML is taken as a string, so `trajectory.kind=line` works unquoted.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let Some((key, value)) = s.split_once('=') else {
            return Err(format!("`{s}`: expected KEY=VALUE, e.g. controller.k_e=50"));
        };
        let key = key.trim();
        if key.is_empty() {
            return Err(format!("`{s}`: the key before `=` is empty"));
        }
        let value = value.trim();
        let parsed = toml::from_str::<Table>(&format!("v = {value}"))
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| Value::String(value.to_string()));
        Ok(Override {
            path: key.to_string(),
            value: parsed,
            text: s.to_string(),
        })
    }
}

/// Why a scenario could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// Neither a preset nor a readable file.
    #[error("cannot read scenario `{}`: {source} (presets: {})", path.display(), presets::names().join(", "))]
    Io {
        /// The path tried.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Not valid TOML.
    #[error("{origin}: not valid TOML: {message}")]
    Syntax {
        /// Where the text came from.
        origin: Origin,
        /// The parser's message, with line and column.
        message: String,
    },
    /// Valid TOML, but not a valid scenario.
    #[error("{origin}: {} problem{} found:\n{}", problems.len(), if problems.len() == 1 { "" } else { "s" }, list(problems))]
    Invalid {
        /// Where the text came from.
        origin: Origin,
        /// Every problem found.
        problems: Vec<Problem>,
    },
}

fn list(problems: &[Problem]) -> String {
    problems
        .iter()
        .map(|p| format!("  {p}"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// A loaded scenario with the warnings found on the way.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The scenario.
    pub scenario: Scenario,
    /// Problems that do not stop a run.
    pub warnings: Vec<Problem>,
    /// Where it came from.
    pub origin: Origin,
}

/// Loads `spec` (a preset name or a path to a TOML file) with `overrides` applied.
pub fn load(spec: &str, overrides: &[Override]) -> Result<Loaded, ScenarioError> {
    let (text, origin, base) = match presets::get(spec) {
        Some(preset) => (
            preset.toml.to_string(),
            Origin::Preset(preset.name),
            PathBuf::from("."),
        ),
        None => {
            let path = PathBuf::from(spec);
            let text = read_input_file(&path).map_err(|source| ScenarioError::Io {
                path: path.clone(),
                source,
            })?;
            let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
            (text, Origin::File(path), base)
        }
    };
    parse(&text, origin, &base, overrides)
}

/// The largest scenario, campaign or table file read, bytes.
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// Reads an input file (scenario, campaign) as text, refusing what is not a regular file (a
/// device such as `/dev/zero` or a pipe would be read without end) and files over
/// [`MAX_INPUT_BYTES`].
pub fn read_input_file(path: &Path) -> std::io::Result<String> {
    check_input_file(path)?;
    std::fs::read_to_string(path)
}

/// Fails unless `path` is a regular file of at most [`MAX_INPUT_BYTES`].
pub fn check_input_file(path: &Path) -> std::io::Result<()> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a regular file",
        ));
    }
    if meta.len() > MAX_INPUT_BYTES {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!(
                "{} bytes is larger than {MAX_INPUT_BYTES} bytes",
                meta.len()
            ),
        ));
    }
    Ok(())
}

/// Parses scenario `text` from `origin`; relative CSV paths are taken from `base`.
pub fn parse(
    text: &str,
    origin: Origin,
    base: &Path,
    overrides: &[Override],
) -> Result<Loaded, ScenarioError> {
    let mut root: Table = toml::from_str(text).map_err(|e| ScenarioError::Syntax {
        origin: origin.clone(),
        message: e.to_string().trim_end().to_string(),
    })?;
    let mut d = Diagnostics::default();
    for o in overrides {
        apply_override(&mut root, o, &mut d);
    }
    let checked = from_table(&root, base);
    let (scenario, warnings) = match checked {
        Ok((scenario, warnings)) => (Some(scenario), warnings),
        Err(errors) => {
            d.errors.extend(errors);
            (None, Vec::new())
        }
    };
    d.warnings.extend(warnings);
    let locate = |mut p: Problem| {
        p.location = match overrides.iter().rev().find(|o| covers(&o.path, &p.path)) {
            Some(o) => Some(format!("--set {}", o.text)),
            None => reader::locate(text, &p.path).map(|(line, col)| match &origin {
                Origin::File(path) => format!("{}:{line}:{col}", path.display()),
                Origin::Preset(name) => format!("{name}:{line}:{col}"),
            }),
        };
        p
    };
    match scenario {
        Some(scenario) if d.errors.is_empty() => {
            let warnings = d.warnings.into_iter().map(locate).collect();
            Ok(Loaded {
                scenario,
                warnings,
                origin,
            })
        }
        _ => {
            let problems = d.errors.into_iter().map(locate).collect();
            Err(ScenarioError::Invalid { origin, problems })
        }
    }
}

/// Reads and validates a parsed scenario tree: the scenario and its warnings, or every error.
/// Problems carry key paths but no locations (see [`parse`] for those). Relative CSV paths are
/// taken from `base`.
pub fn from_table(root: &Table, base: &Path) -> Result<(Scenario, Vec<Problem>), Vec<Problem>> {
    let mut d = Diagnostics::default();
    let scenario = read(root, base, &mut d);
    if d.errors.is_empty() {
        validate(&scenario, &mut d);
    }
    if d.errors.is_empty() {
        Ok((scenario, d.warnings))
    } else {
        Err(d.errors)
    }
}

/// True when a problem at `problem` concerns the key set by an override at `set`.
fn covers(set: &str, problem: &str) -> bool {
    problem == set
        || problem
            .strip_prefix(set)
            .is_some_and(|rest| rest.starts_with('.') || rest.starts_with('['))
}

/// The most parts a key path may have: the deepest scenario key (`disturbance.surge[0].phase`)
/// has four. Deeper paths are refused before the recursive walk below, which would otherwise
/// overflow the stack at some ten thousand parts.
pub const MAX_PATH_PARTS: usize = 16;

/// Puts an override's value into the tree, creating tables on the way.
pub fn apply_override(root: &mut Table, o: &Override, d: &mut Diagnostics) {
    let parts = reader::split_path(&o.path);
    let set = if parts.len() > MAX_PATH_PARTS {
        Err(format!(
            "a key path of {} parts is deeper than any scenario key (at most {MAX_PATH_PARTS})",
            parts.len()
        ))
    } else {
        set_in_table(root, &parts, o.value.clone())
    };
    if let Err(why) = set {
        d.errors.push(Problem {
            path: o.path.clone(),
            message: why,
            location: Some(format!("--set {}", o.text)),
        });
    }
}

fn set_in_table(table: &mut Table, parts: &[reader::PathPart], value: Value) -> Result<(), String> {
    let Some((reader::PathPart::Key(key), rest)) = parts.split_first() else {
        return Err("expected a key path such as controller.k_e".into());
    };
    if rest.is_empty() {
        table.insert(key.to_string(), value);
        return Ok(());
    }
    if let (Some(reader::PathPart::Index(i)), false) = (rest.first(), table.contains_key(*key)) {
        return Err(format!("`{key}` is not set, so it has no item [{i}]"));
    }
    let slot = table
        .entry(key.to_string())
        .or_insert_with(|| Value::Table(Table::new()));
    set_in_value(slot, rest, value)
}

fn set_in_value(slot: &mut Value, parts: &[reader::PathPart], value: Value) -> Result<(), String> {
    match (parts.first(), slot) {
        (None, slot) => {
            *slot = value;
            Ok(())
        }
        (Some(reader::PathPart::Key(_)), Value::Table(t)) => set_in_table(t, parts, value),
        (Some(reader::PathPart::Index(i)), Value::Array(items)) => {
            let n = items.len();
            let item = items
                .get_mut(*i)
                .ok_or_else(|| format!("index [{i}] is out of range: the array has {n} items"))?;
            set_in_value(item, &parts[1..], value)
        }
        (Some(_), other) => Err(format!("cannot go into {} here", reader::type_name(other))),
    }
}

const TRAJECTORY_KINDS: [&str; 4] = ["paper-dive", "line", "sine", "waypoints"];
const CONTROLLER_KINDS: [&str; 2] = ["backstepping", "open-loop"];
const TERM_KINDS: [&str; 3] = ["constant", "sine", "gauss-markov"];

/// Reads every section; invalid numbers come back as NaN with an error recorded.
fn read(root: &Table, base: &Path, d: &mut Diagnostics) -> Scenario {
    let mut top = Section::root(root);
    let name = top.string(d, "name", None).unwrap_or_default();
    let description = top.string(d, "description", Some("")).unwrap_or_default();

    let mut sec = top.section(d, "simulation");
    let duration = sec.num(
        d,
        "duration",
        Some(1000.0),
        Rule::Positive,
        "the simulated time, s",
    );
    let step = sec.num(d, "step", Some(0.1), Rule::Positive, "the RK4 step, s");
    let control_period = sec.num(
        d,
        "control_period",
        Some(if step.is_nan() { 0.1 } else { step }),
        Rule::Positive,
        "the control period, s",
    );
    let settle_time = sec.num(
        d,
        "settle_time",
        Some(100.0),
        Rule::NonNegative,
        "a time, s",
    );
    let seed = sec.count(d, "seed", 0, u64::MAX, "a seed");
    let convergence_band = sec.num(
        d,
        "convergence_band",
        Some(0.3),
        Rule::Positive,
        "an error bound, m",
    );
    sec.finish(d);
    let simulation = SimulationSettings {
        duration,
        step,
        control_period,
        settle_time,
        seed,
        convergence_band,
    };

    let mut sec = top.section(d, "vehicle");
    let p = VehicleParams::default();
    let mass = |sec: &mut Section, d: &mut Diagnostics, key, default, unit| {
        sec.num(d, key, Some(default), Rule::Positive, unit)
    };
    let damping = |sec: &mut Section, d: &mut Diagnostics, key, default, unit| {
        sec.num(d, key, Some(default), Rule::NonNegative, unit)
    };
    let vehicle = VehicleParams {
        m11: mass(&mut sec, d, "m11", p.m11, "a mass, kg"),
        m22: mass(&mut sec, d, "m22", p.m22, "a mass, kg"),
        m33: mass(&mut sec, d, "m33", p.m33, "an inertia, kg m^2"),
        x_u: damping(&mut sec, d, "x_u", p.x_u, "a damping coefficient, kg/s"),
        x_uu: damping(&mut sec, d, "x_uu", p.x_uu, "a damping coefficient, kg/m"),
        y_v: damping(&mut sec, d, "y_v", p.y_v, "a damping coefficient, kg/s"),
        y_vv: damping(&mut sec, d, "y_vv", p.y_vv, "a damping coefficient, kg/m"),
        n_r: damping(&mut sec, d, "n_r", p.n_r, "a damping coefficient, kg m^2/s"),
        n_rr: damping(&mut sec, d, "n_rr", p.n_rr, "a damping coefficient, kg m^2"),
        g: sec.num(
            d,
            "g",
            Some(p.g),
            Rule::NonNegative,
            "the gravitational acceleration, m/s^2",
        ),
    };
    sec.finish(d);

    let mut sec = top.section(d, "moving_mass");
    let mm = MovingMassParams::default();
    let moving_mass = MovingMassParams {
        mass: sec.num(
            d,
            "mass",
            Some(mm.mass),
            Rule::Positive,
            "the point mass, kg",
        ),
        slot_length: sec.num(
            d,
            "slot_length",
            Some(mm.slot_length),
            Rule::Positive,
            "the slot length, m",
        ),
        lag: sec.num(
            d,
            "lag",
            Some(mm.lag),
            Rule::Positive,
            "the servo time constant T, s",
        ),
    };
    let end_stops = sec.boolean(d, "end_stops", true);
    let restitution = sec.num(
        d,
        "restitution",
        Some(0.0),
        Rule::Between(0.0, 1.0),
        "a restitution coefficient",
    );
    sec.finish(d);

    let mut sec = top.section(d, "thruster");
    let th = ThrusterLimits::default();
    let thruster = ThrusterLimits {
        f_min: sec.num(d, "f_min", Some(th.f_min), Rule::Finite, "a thrust, N"),
        f_max: sec.num(d, "f_max", Some(th.f_max), Rule::Finite, "a thrust, N"),
    };
    sec.finish(d);

    let mut sec = top.section(d, "initial");
    let units = ["m", "m", "rad", "m/s", "m/s", "rad/s", "m", "m/s", "N"];
    let mut values = [0.0; 9];
    for (i, key) in State::NAMES.iter().enumerate() {
        values[i] = sec.num(
            d,
            key,
            Some(0.0),
            Rule::Finite,
            &format!("a number, {}", units[i]),
        );
    }
    sec.finish(d);
    let initial = State::from_array(values);

    let model = ModelParams {
        vehicle,
        moving_mass,
    };
    let mut sec = top.section(d, "trajectory");
    let trajectory = read_trajectory(&mut sec, base, d);
    sec.finish(d);

    let mut sec = top.section(d, "controller");
    let controller = read_controller(&mut sec, &model, base, d);
    sec.finish(d);

    let mut sec = top.section(d, "disturbance");
    let force = "N (N m in pitch)";
    let disturbance = DisturbanceSpec {
        surge: read_channel(&mut sec, d, "surge", force),
        heave: read_channel(&mut sec, d, "heave", force),
        pitch: read_channel(&mut sec, d, "pitch", force),
    };
    sec.finish(d);
    let mut sec = top.section(d, "current");
    let current = CurrentSpec {
        x: read_channel(&mut sec, d, "x", "a velocity, m/s"),
        y: read_channel(&mut sec, d, "y", "a velocity, m/s"),
    };
    sec.finish(d);
    top.finish(d);

    Scenario {
        name,
        description,
        simulation,
        model,
        end_stops,
        restitution,
        thruster,
        initial,
        trajectory,
        controller,
        disturbance,
        current,
    }
}

fn read_trajectory(sec: &mut Section, base: &Path, d: &mut Diagnostics) -> Trajectory {
    let kind = sec.choice(d, "kind", Some("paper-dive"), &TRAJECTORY_KINDS);
    let length = "a position, m";
    let speed = "a velocity, m/s";
    let line = |sec: &mut Section, d: &mut Diagnostics| Line {
        x0: sec.num(d, "x0", Some(0.0), Rule::Finite, length),
        y0: sec.num(d, "y0", Some(0.0), Rule::Finite, length),
        vx: sec.num(d, "vx", None, Rule::Finite, speed),
        vy: sec.num(d, "vy", None, Rule::Finite, speed),
    };
    match kind {
        Some("line") => Trajectory::Line(line(sec, d)),
        Some("sine") => Trajectory::Sine(Sine {
            line: line(sec, d),
            amplitude: sec.num(d, "amplitude", None, Rule::Finite, "an amplitude, m"),
            omega: sec.num(
                d,
                "omega",
                None,
                Rule::NonNegative,
                "an angular frequency, rad/s",
            ),
            phase: sec.num(d, "phase", Some(0.0), Rule::Finite, "a phase, rad"),
        }),
        Some("waypoints") => {
            let rows = tables::read_rows(sec, d, "points", ["t", "x", "y"], 2, base);
            Trajectory::Waypoints(rows.unwrap_or_default())
        }
        _ => {
            let p = PaperDive::default();
            Trajectory::PaperDive(PaperDive {
                x0: sec.num(d, "x0", Some(p.x0), Rule::Finite, length),
                speed: sec.num(d, "speed", Some(p.speed), Rule::Finite, speed),
                y0: sec.num(d, "y0", Some(p.y0), Rule::Finite, length),
                amplitude: sec.num(
                    d,
                    "amplitude",
                    Some(p.amplitude),
                    Rule::Finite,
                    "an amplitude, m",
                ),
                omega: sec.num(
                    d,
                    "omega",
                    Some(p.omega),
                    Rule::Positive,
                    "an angular frequency, rad/s",
                ),
                t_start: sec.num(d, "t_start", Some(p.t_start), Rule::Finite, "a time, s"),
            })
        }
    }
}

fn read_controller(
    sec: &mut Section,
    model: &ModelParams,
    base: &Path,
    d: &mut Diagnostics,
) -> ControllerSpec {
    match sec.choice(d, "kind", Some("backstepping"), &CONTROLLER_KINDS) {
        Some("open-loop") => {
            let path = sec.key_path("inputs");
            if sec.has("inputs") {
                if sec.has("F") || sec.has("w1c") {
                    d.error(&path, "give either `inputs` (a table or CSV file) or the constants `F` and `w1c`, not both");
                }
                let rows = tables::read_rows(sec, d, "inputs", ["t", "F", "w1c"], 1, base);
                // Mark the constants as known so that they are not also reported as unknown.
                sec.get("F");
                sec.get("w1c");
                ControllerSpec::OpenLoop(OpenLoopSpec::Table(rows.unwrap_or_default()))
            } else {
                sec.get("inputs");
                ControllerSpec::OpenLoop(OpenLoopSpec::Constant {
                    thrust: sec.num(
                        d,
                        "F",
                        None,
                        Rule::Finite,
                        "a thrust demand, N (or give `inputs`)",
                    ),
                    w1c: sec.num(d, "w1c", Some(0.0), Rule::Finite, "a servo command, N"),
                })
            }
        }
        _ => {
            let g = BacksteppingGains::paper_nominal();
            let gain = |sec: &mut Section, d: &mut Diagnostics, key, default, what| {
                sec.num(d, key, Some(default), Rule::Positive, what)
            };
            // 0.1 m g, rounded to ten significant digits so that the resolved file shows
            // 0.981 rather than 0.9810000000000001.
            let mg = model.moving_mass.mass * model.vehicle.g;
            let tenth_mg = format!("{:.9e}", mg / 10.0).parse().unwrap_or(mg / 10.0);
            let gains = BacksteppingGains {
                k_e: gain(sec, d, "k_e", g.k_e, "a gain, kg/s"),
                k_z: gain(sec, d, "k_z", g.k_z, "a gain, kg^2/s"),
                k_s: gain(sec, d, "k_s", g.k_s, "a gain, kg m^2/s"),
                k_d: gain(sec, d, "k_d", g.k_d, "a gain, 1/s"),
                k_p: gain(sec, d, "k_p", g.k_p, "a gain, 1/s^2"),
                k_w: gain(sec, d, "k_w", g.k_w, "a gain, 1/s"),
                delta: sec.numbers(
                    d,
                    "delta",
                    Some(g.delta),
                    Rule::Finite,
                    "[delta1, delta2], m/s",
                ),
                a_min: gain(
                    sec,
                    d,
                    "a_min",
                    if tenth_mg > 0.0 { tenth_mg } else { g.a_min },
                    "the least |A| in eq. (14), N",
                ),
            };
            let alpha_dot = match sec.choice(
                d,
                "alpha_dot",
                Some("analytic"),
                &["analytic", "finite-difference"],
            ) {
                Some("finite-difference") => AlphaDotMode::FiniteDifference,
                _ => AlphaDotMode::Analytic,
            };
            let mut me = sec.section(d, "model_error");
            let mut e = |key| {
                me.num(
                    d,
                    key,
                    Some(0.0),
                    Rule::Inside(-1.0, 1.0),
                    "a relative error",
                )
            };
            let model_error = ModelError {
                m11: e("m11"),
                m22: e("m22"),
                m33: e("m33"),
                x_u: e("x_u"),
                x_uu: e("x_uu"),
                y_v: e("y_v"),
                y_vv: e("y_vv"),
                n_r: e("n_r"),
                n_rr: e("n_rr"),
                g: e("g"),
                mass: e("mass"),
                lag: e("lag"),
            };
            me.finish(d);
            ControllerSpec::Backstepping(BacksteppingSpec {
                gains,
                model_error,
                alpha_dot,
            })
        }
    }
}

fn read_channel(
    sec: &mut Section,
    d: &mut Diagnostics,
    key: &'static str,
    unit: &str,
) -> Vec<Term> {
    let mut terms = Vec::new();
    for mut t in sec.tables(d, key) {
        if let Some(term) = read_term(&mut t, d, unit) {
            terms.push(term);
        }
        t.finish(d);
    }
    terms
}

fn read_term(t: &mut Section, d: &mut Diagnostics, unit: &str) -> Option<Term> {
    match t.choice(d, "kind", None, &TERM_KINDS)? {
        "constant" => Some(Term::Fixed(DisturbanceTerm::Constant {
            value: t.num(d, "value", None, Rule::Finite, unit),
        })),
        "sine" => Some(Term::Fixed(DisturbanceTerm::Sine {
            amplitude: t.num(d, "amplitude", None, Rule::Finite, unit),
            omega: t.num(
                d,
                "omega",
                None,
                Rule::Finite,
                "an angular frequency, rad/s",
            ),
            phase: t.num(d, "phase", Some(0.0), Rule::Finite, "a phase, rad"),
        })),
        _ => {
            let sigma = t.num(d, "sigma", None, Rule::NonNegative, unit);
            let tau = t.num(d, "tau", None, Rule::Positive, "a correlation time, s");
            let default_dt = if tau > 0.0 { tau / 10.0 } else { 1.0 };
            let dt = t.num(
                d,
                "dt",
                Some(default_dt),
                Rule::Positive,
                "a grid spacing, s",
            );
            Some(Term::GaussMarkov(GaussMarkov { sigma, tau, dt }))
        }
    }
}

/// RK4's stability limit on the negative real axis: `|1 + z + z^2/2 + z^3/6 + z^4/24| <= 1` for
/// `z` in `[-2.785, 0]`.
pub const RK4_STABILITY_LIMIT: f64 = 2.785;
/// A run longer than this many RK4 steps is refused.
pub const MAX_STEPS: f64 = 1e9;
/// A time series longer than this many rows is refused.
pub const MAX_ROWS: f64 = 5e6;
/// Gauss-Markov grid points drawn for a run, in all its terms together (8 bytes each).
pub const MAX_NOISE_POINTS: f64 = 2e7;

/// Checks between fields; only called when every field is individually valid.
fn validate(s: &Scenario, d: &mut Diagnostics) {
    if s.name.is_empty()
        || !s
            .name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
        || s.name.starts_with('.')
    {
        d.error(
            "name",
            format!("= {:?}: expected a non-empty name of letters, digits, `-`, `_` and `.` (it names the output folder)", s.name),
        );
    }
    let sim = &s.simulation;
    let ratio = sim.control_period / sim.step;
    if ratio < 0.5 || (ratio - ratio.round()).abs() > 1e-9 * ratio {
        d.error(
            "simulation.control_period",
            format!(
                "= {}: expected an integer multiple of simulation.step = {} (ratio {ratio})",
                sim.control_period, sim.step
            ),
        );
    } else {
        let periods = sim.duration / sim.control_period;
        if (periods - periods.round()).abs() > 1e-9 * periods.max(1.0) || periods < 0.5 {
            d.error(
                "simulation.duration",
                format!(
                    "= {}: expected an integer multiple of simulation.control_period = {} (ratio {periods})",
                    sim.duration, sim.control_period
                ),
            );
        }
    }
    let steps = sim.duration / sim.step;
    let rows = sim.duration / sim.control_period + 1.0;
    if steps > MAX_STEPS || rows > MAX_ROWS {
        d.error(
            "simulation.duration",
            format!(
                "= {}: {steps:.3e} RK4 steps and {rows:.3e} output rows is too large a run (about {:.1e} s of computing, {:.1e} GB of memory and {:.1e} GB of CSV); at most {MAX_STEPS:.0e} steps and {MAX_ROWS:.0e} rows",
                sim.duration,
                steps * 2e-7,
                rows * 330.0 / 1e9,
                rows * 450.0 / 1e9
            ),
        );
    }
    if sim.settle_time >= sim.duration {
        d.warn(
            "simulation.settle_time",
            format!("= {} is not before the end of the run ({} s): the `_settled` metrics will be empty", sim.settle_time, sim.duration),
        );
    }
    let channels = [
        ("disturbance.surge", &s.disturbance.surge),
        ("disturbance.heave", &s.disturbance.heave),
        ("disturbance.pitch", &s.disturbance.pitch),
        ("current.x", &s.current.x),
        ("current.y", &s.current.y),
    ];
    // Each path is drawn in full before the run (8 bytes a point): bound them together too.
    let mut total_points = 0.0;
    for (name, terms) in channels {
        for (i, term) in terms.iter().enumerate() {
            if let Term::GaussMarkov(gm) = term {
                let points = sim.duration / gm.dt;
                let before = total_points;
                total_points += points;
                if before <= MAX_NOISE_POINTS
                    && total_points > MAX_NOISE_POINTS
                    && points <= MAX_NOISE_POINTS
                {
                    d.error(
                        format!("{name}[{i}].dt"),
                        format!("= {}: the Gauss-Markov terms have {total_points:.3e} grid points over the run together (8 bytes each); at most {MAX_NOISE_POINTS:.0e}", gm.dt),
                    );
                }
                if points > MAX_NOISE_POINTS {
                    d.error(
                        format!("{name}[{i}].dt"),
                        format!("= {}: {points:.3e} grid points over the run is too many; at most {MAX_NOISE_POINTS:.0e}", gm.dt),
                    );
                }
                if gm.dt > gm.tau {
                    d.warn(
                        format!("{name}[{i}].dt"),
                        format!("= {} is longer than tau = {}: the grid does not resolve the correlation time (default tau/10)", gm.dt, gm.tau),
                    );
                }
            }
        }
    }
    let lag = s.model.moving_mass.lag;
    if sim.step / lag >= RK4_STABILITY_LIMIT {
        d.error(
            "moving_mass.lag",
            format!(
                "= {lag}: step / lag = {:.3} exceeds RK4's stability limit {RK4_STABILITY_LIMIT} for the servo lag (READING-NOTES 7); use lag > {:.4} s or a smaller simulation.step",
                sim.step / lag,
                sim.step / RK4_STABILITY_LIMIT
            ),
        );
    }
    let v = &s.model.vehicle;
    let m = s.model.moving_mass.mass;
    if v.m22 <= m {
        d.error(
            "vehicle.m22",
            format!("= {}: expected more than the point mass ({m} kg), which it includes; otherwise the heave/pitch mass matrix is singular", v.m22),
        );
    }
    if s.thruster.f_min > s.thruster.f_max {
        d.error(
            "thruster.f_min",
            format!(
                "= {}: expected at most thruster.f_max = {}",
                s.thruster.f_min, s.thruster.f_max
            ),
        );
    }
    let half = 0.5 * s.model.moving_mass.slot_length;
    if s.end_stops && s.initial.s.abs() > half {
        d.error(
            "initial.s",
            format!("= {}: expected inside the slot [-{half}, {half}] m, since moving_mass.end_stops = true", s.initial.s),
        );
    }
    if let ControllerSpec::Backstepping(b) = &s.controller {
        let delta1 = b.gains.delta[0];
        if delta1 == 0.0 {
            d.error("controller.delta", "= [0, ...]: delta[0] = 0 makes B singular (READING-NOTES 4); the paper uses [-0.01, 0.0]");
        } else if delta1 > 0.0 {
            d.warn(
                "controller.delta",
                format!("delta[0] = {delta1} > 0: the closed loop is known to fail for positive delta1 (READING-NOTES 4); the paper uses -0.01"),
            );
        }
        // The sampled servo loop: over one control period the force error is multiplied by
        // 1 - k_w T (1 - exp(-period / T)) (eq. (21) under a zero-order hold).
        let t_lag = lag * (1.0 + b.model_error.lag);
        let factor = 1.0 - b.gains.k_w * t_lag * (1.0 - (-sim.control_period / lag).exp());
        if factor.abs() >= 1.0 {
            d.warn(
                "controller.k_w",
                format!(
                    "= {}: with lag {lag} s and control period {} s the sampled servo loop multiplies the force error by {factor:.3} per sample (|.| >= 1: unstable); reduce k_w or the control period",
                    b.gains.k_w, sim.control_period
                ),
            );
        }
    }
}

impl Scenario {
    /// The fully resolved scenario as TOML: every default filled in, CSV tables inlined.
    pub fn to_toml(&self) -> String {
        resolved::to_toml(self)
    }

    /// The controller's copy of the model parameters.
    pub fn controller_model(&self) -> Option<ModelParams> {
        match &self.controller {
            ControllerSpec::Backstepping(b) => Some(self.model.perturbed(&b.model_error)),
            ControllerSpec::OpenLoop(_) => None,
        }
    }
}

#[cfg(test)]
mod tests;
