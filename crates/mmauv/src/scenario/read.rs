//! Reading a scenario tree into a [`Scenario`]: the common sections here, each kind's own keys
//! by its kind ([`crate::plants`], [`crate::trajectories`], [`crate::controllers`]).

use std::path::Path;

use mmauv_core::{
    DisturbanceTerm, ModelParams, MovingMassParams, State, ThrusterLimits, VehicleParams,
};
use toml::Table;

use super::{Hull, Scenario, SimulationSettings};
use crate::environment::{CurrentSpec, DisturbanceSpec, Term};
use crate::input::ReadContext;
use crate::input::reader::{self, Diagnostics, Key, Rule, Section};
use crate::noise::GaussMarkov;
use crate::{controllers, plants, trajectories};

const TERM_KINDS: [&str; 3] = ["constant", "sine", "gauss-markov"];

/// `[simulation]`'s numbers.
const DURATION: Key = Key::new("duration", "the simulated time, s");
const STEP: Key = Key::new("step", "the RK4 step, s");
const CONTROL_PERIOD: Key = Key::new("control_period", "the control period, s");
const SETTLE_TIME: Key = Key::new("settle_time", "a time, s");
const SEED: Key = Key::new("seed", "a seed");
const CONVERGENCE_BAND: Key = Key::new("convergence_band", "an error bound, m");
const SIMULATION: &[Key] = &[
    DURATION,
    STEP,
    CONTROL_PERIOD,
    SETTLE_TIME,
    SEED,
    CONVERGENCE_BAND,
];

/// `[vehicle]`'s numbers that every model shares.
const M11: Key = Key::new("m11", "a mass, kg");
const M22: Key = Key::new("m22", "a mass, kg");
const M33: Key = Key::new("m33", "an inertia, kg m^2");
const X_U: Key = Key::new("x_u", "a damping coefficient, kg/s");
const X_UU: Key = Key::new("x_uu", "a damping coefficient, kg/m");
const Y_V: Key = Key::new("y_v", "a damping coefficient, kg/s");
const Y_VV: Key = Key::new("y_vv", "a damping coefficient, kg/m");
const N_R: Key = Key::new("n_r", "a damping coefficient, kg m^2/s");
const N_RR: Key = Key::new("n_rr", "a damping coefficient, kg m^2");
const G: Key = Key::new("g", "the gravitational acceleration, m/s^2");
const BG: Key = Key::new(
    "bg",
    "the hull's centre of gravity below its centre of buoyancy, m",
);
const HULL_MASS: Key = Key::new("hull_mass", "the hull's own mass, kg");
const LENGTH: Key = Key::new("length", "the hull length, m (for drawing only)");
const DIAMETER: Key = Key::new("diameter", "the hull diameter, m (for drawing only)");
const VEHICLE: &[Key] = &[
    M11, M22, M33, X_U, X_UU, Y_V, Y_VV, N_R, N_RR, G, BG, HULL_MASS, LENGTH, DIAMETER,
];

/// `[moving_mass]`'s numbers.
const MASS: Key = Key::new("mass", "the point mass, kg");
const SLOT_LENGTH: Key = Key::new("slot_length", "the slot length, m");
const LAG: Key = Key::new("lag", "the servo time constant T, s");
const W1_MAX: Key = Key::new("w1_max", "the servo's force limit, N");
const RESTITUTION: Key = Key::new("restitution", "a restitution coefficient");
const MOVING_MASS: &[Key] = &[MASS, SLOT_LENGTH, LAG, W1_MAX, RESTITUTION];

/// `[thruster]`'s numbers.
const F_MIN: Key = Key::new("f_min", "a thrust, N");
const F_MAX: Key = Key::new("f_max", "a thrust, N");
const THRUSTER: &[Key] = &[F_MIN, F_MAX];

/// `[initial]`: the state, in the order of [`State::NAMES`].
const INITIAL: [Key; 9] = [
    Key::new("x", "a number, m"),
    Key::new("y", "a number, m"),
    Key::new("theta", "a number, rad"),
    Key::new("u", "a number, m/s"),
    Key::new("v", "a number, m/s"),
    Key::new("r", "a number, rad/s"),
    Key::new("s", "a number, m"),
    Key::new("s_dot", "a number, m/s"),
    Key::new("w1", "a number, N"),
];

/// The numbers of a channel's terms (`[[disturbance.surge]]`, `[[current.x]]`): the three in
/// the channel's unit, and the rest.
#[derive(Clone, Copy, Debug)]
struct TermKeys {
    value: Key,
    amplitude: Key,
    sigma: Key,
}

const FORCE_TERMS: TermKeys = TermKeys::in_unit("N (N m in pitch)");
const CURRENT_TERMS: TermKeys = TermKeys::in_unit("a velocity, m/s");
const OMEGA: Key = Key::new("omega", "an angular frequency, rad/s");
const PHASE: Key = Key::new("phase", "a phase, rad");
const TAU: Key = Key::new("tau", "a correlation time, s");
const DT: Key = Key::new("dt", "a grid spacing, s");

impl TermKeys {
    const fn in_unit(what: &'static str) -> Self {
        TermKeys {
            value: Key::new("value", what),
            amplitude: Key::new("amplitude", what),
            sigma: Key::new("sigma", what),
        }
    }

    /// Every number of a term.
    fn all(&self) -> [Key; 7] {
        [
            self.value,
            self.amplitude,
            self.sigma,
            OMEGA,
            PHASE,
            TAU,
            DT,
        ]
    }
}

/// Reads every section; invalid numbers come back as NaN with an error recorded.
pub(super) fn read(root: &Table, base: &Path, d: &mut Diagnostics) -> Option<Scenario> {
    let mut top = Section::root(root);
    let name = top.string(d, "name", None).unwrap_or_default();
    let description = top.string(d, "description", Some("")).unwrap_or_default();

    let mut sec = top.section(d, "simulation");
    let duration = sec.number(d, DURATION, Some(1000.0), Rule::Positive);
    let step = sec.number(d, STEP, Some(0.1), Rule::Positive);
    let control_period = sec.number(
        d,
        CONTROL_PERIOD,
        Some(if step.is_nan() { 0.1 } else { step }),
        Rule::Positive,
    );
    let settle_time = sec.number(d, SETTLE_TIME, Some(100.0), Rule::NonNegative);
    let seed = sec.count(d, SEED.name, 0, i64::MAX as u64, SEED.what);
    let convergence_band = sec.number(d, CONVERGENCE_BAND, Some(0.3), Rule::Positive);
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
    let plant = read_kind(
        &mut sec,
        d,
        "model",
        plants::DEFAULT,
        &plants::names(),
        plants::find,
    )
    .map(|kind| kind.read(&mut sec, d));
    let p = VehicleParams::default();
    let mass = |sec: &mut Section, d: &mut Diagnostics, key, default| {
        sec.number(d, key, Some(default), Rule::Positive)
    };
    let damping = |sec: &mut Section, d: &mut Diagnostics, key, default| {
        sec.number(d, key, Some(default), Rule::NonNegative)
    };
    let vehicle = VehicleParams {
        m11: mass(&mut sec, d, M11, p.m11),
        m22: mass(&mut sec, d, M22, p.m22),
        m33: mass(&mut sec, d, M33, p.m33),
        x_u: damping(&mut sec, d, X_U, p.x_u),
        x_uu: damping(&mut sec, d, X_UU, p.x_uu),
        y_v: damping(&mut sec, d, Y_V, p.y_v),
        y_vv: damping(&mut sec, d, Y_VV, p.y_vv),
        n_r: damping(&mut sec, d, N_R, p.n_r),
        n_rr: damping(&mut sec, d, N_RR, p.n_rr),
        g: sec.number(d, G, Some(p.g), Rule::NonNegative),
        bg: sec.number(d, BG, Some(p.bg), Rule::NonNegative),
        hull_mass: sec.number(d, HULL_MASS, Some(p.hull_mass), Rule::NonNegative),
    };
    let assumed = [
        ("length", "vehicle.length"),
        ("diameter", "vehicle.diameter"),
    ]
    .into_iter()
    .filter(|(key, _)| !sec.has(key))
    .map(|(_, path)| path)
    .collect();
    let hull = Hull {
        length: sec.number(d, LENGTH, Some(Hull::DEFAULT_LENGTH), Rule::Positive),
        diameter: sec.number(d, DIAMETER, Some(Hull::DEFAULT_DIAMETER), Rule::Positive),
        assumed,
    };
    sec.finish(d);

    let mut sec = top.section(d, "moving_mass");
    let mm = MovingMassParams::default();
    let moving_mass = MovingMassParams {
        mass: sec.number(d, MASS, Some(mm.mass), Rule::Positive),
        slot_length: sec.number(d, SLOT_LENGTH, Some(mm.slot_length), Rule::Positive),
        lag: sec.number(d, LAG, Some(mm.lag), Rule::Positive),
    };
    let end_stops = sec.boolean(d, "end_stops", true);
    let w1_max = read_limit(&mut sec, d, W1_MAX);
    let restitution = sec.number(d, RESTITUTION, Some(0.0), Rule::Between(0.0, 1.0));
    sec.finish(d);

    let mut sec = top.section(d, "thruster");
    let th = ThrusterLimits::default();
    let thruster = ThrusterLimits {
        f_min: sec.number(d, F_MIN, Some(th.f_min), Rule::Finite),
        f_max: sec.number(d, F_MAX, Some(th.f_max), Rule::Finite),
    };
    sec.finish(d);

    let mut sec = top.section(d, "initial");
    let values = INITIAL.map(|key| sec.number(d, key, Some(0.0), Rule::Finite));
    sec.finish(d);
    let initial = State::from_array(values);

    let model = ModelParams {
        vehicle,
        moving_mass,
    };
    let cx = ReadContext {
        model: &model,
        base,
    };
    let mut sec = top.section(d, "trajectory");
    let trajectory = read_kind(
        &mut sec,
        d,
        "kind",
        trajectories::DEFAULT,
        &trajectories::names(),
        trajectories::find,
    )
    .map(|kind| kind.read(&mut sec, &cx, d));
    sec.finish(d);

    let mut sec = top.section(d, "controller");
    let controller = read_kind(
        &mut sec,
        d,
        "kind",
        controllers::DEFAULT,
        &controllers::names(),
        controllers::find,
    )
    .map(|kind| kind.read(&mut sec, &cx, d));
    sec.finish(d);

    let mut sec = top.section(d, "disturbance");
    let disturbance = DisturbanceSpec {
        surge: read_channel(&mut sec, d, "surge", &FORCE_TERMS),
        heave: read_channel(&mut sec, d, "heave", &FORCE_TERMS),
        pitch: read_channel(&mut sec, d, "pitch", &FORCE_TERMS),
    };
    sec.finish(d);
    let mut sec = top.section(d, "current");
    let current = CurrentSpec {
        x: read_channel(&mut sec, d, "x", &CURRENT_TERMS),
        y: read_channel(&mut sec, d, "y", &CURRENT_TERMS),
    };
    sec.finish(d);
    top.finish(d);

    Some(Scenario {
        name,
        description,
        simulation,
        model,
        plant: plant?,
        end_stops,
        restitution,
        w1_max,
        thruster,
        hull,
        initial,
        trajectory: trajectory?,
        controller: controller?,
        disturbance,
        current,
    })
}

/// What the number at key path `path` of `s` is, from where its key is declared: the common
/// sections' declarations here, and the scenario's own kinds' for theirs. An item of an array
/// (`controller.delta[0]`) is what its array is.
pub(super) fn meaning(s: &Scenario, path: &str) -> Option<&'static str> {
    let path = match path.strip_suffix(']').and_then(|p| p.rsplit_once('[')) {
        Some((array, _)) => array,
        None => path,
    };
    let (section, key) = path.split_once('.')?;
    match section {
        "simulation" => reader::meaning(SIMULATION, key),
        "vehicle" => {
            reader::meaning(VEHICLE, key).or_else(|| plants::find(s.plant.kind())?.meaning(key))
        }
        "moving_mass" => reader::meaning(MOVING_MASS, key),
        "thruster" => reader::meaning(THRUSTER, key),
        "initial" => reader::meaning(&INITIAL, key),
        "trajectory" => trajectories::find(s.trajectory.kind())?.meaning(key),
        "controller" => controllers::find(s.controller.kind())?.meaning(key),
        "disturbance" | "current" => {
            // `surge[0].phase`: a key of a channel's term.
            let (term, key) = key.split_once("].")?;
            term.contains('[').then_some(())?;
            let terms = if section == "disturbance" {
                FORCE_TERMS
            } else {
                CURRENT_TERMS
            };
            reader::meaning(&terms.all(), key)
        }
        _ => None,
    }
}

/// A limit that is a number `> 0` or `inf` (none, the default).
fn read_limit(sec: &mut Section, d: &mut Diagnostics, key: Key) -> f64 {
    match sec.get(key.name) {
        Some(toml::Value::Float(x)) if *x == f64::INFINITY => f64::INFINITY,
        Some(_) => sec.num(
            d,
            key.name,
            None,
            Rule::Positive,
            &format!("{}: a number > 0, or inf for none", key.what),
        ),
        None => f64::INFINITY,
    }
}

/// Reads the kind named by `key` (`kind`, or `model` in `[vehicle]`) from `sec`. An unknown
/// kind is an error that lists the known ones; the section's other keys are then not checked
/// (they belong to a kind nobody knows).
fn read_kind<K: ?Sized + 'static>(
    sec: &mut Section,
    d: &mut Diagnostics,
    key: &'static str,
    default: &'static str,
    names: &[&'static str],
    find: fn(&str) -> Option<&'static K>,
) -> Option<&'static K> {
    match sec.choice(d, key, Some(default), names).and_then(find) {
        Some(kind) => Some(kind),
        None => {
            sec.accept_all();
            None
        }
    }
}

fn read_channel(
    sec: &mut Section,
    d: &mut Diagnostics,
    key: &'static str,
    keys: &TermKeys,
) -> Vec<Term> {
    let mut terms = Vec::new();
    for mut t in sec.tables(d, key) {
        if let Some(term) = read_term(&mut t, d, keys) {
            terms.push(term);
        }
        t.finish(d);
    }
    terms
}

fn read_term(t: &mut Section, d: &mut Diagnostics, keys: &TermKeys) -> Option<Term> {
    match t.choice(d, "kind", None, &TERM_KINDS)? {
        "constant" => Some(Term::Fixed(DisturbanceTerm::Constant {
            value: t.number(d, keys.value, None, Rule::Finite),
        })),
        "sine" => Some(Term::Fixed(DisturbanceTerm::Sine {
            amplitude: t.number(d, keys.amplitude, None, Rule::Finite),
            omega: t.number(d, OMEGA, None, Rule::Finite),
            phase: t.number(d, PHASE, Some(0.0), Rule::Finite),
        })),
        _ => {
            let sigma = t.number(d, keys.sigma, None, Rule::NonNegative);
            let tau = t.number(d, TAU, None, Rule::Positive);
            let default_dt = if tau > 0.0 { tau / 10.0 } else { 1.0 };
            let dt = t.number(d, DT, Some(default_dt), Rule::Positive);
            Some(Term::GaussMarkov(GaussMarkov { sigma, tau, dt }))
        }
    }
}
