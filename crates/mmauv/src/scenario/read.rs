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
use crate::input::reader::{Diagnostics, Rule, Section};
use crate::noise::GaussMarkov;
use crate::{controllers, plants, trajectories};

const TERM_KINDS: [&str; 3] = ["constant", "sine", "gauss-markov"];

/// Reads every section; invalid numbers come back as NaN with an error recorded.
pub(super) fn read(root: &Table, base: &Path, d: &mut Diagnostics) -> Option<Scenario> {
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
    let seed = sec.count(d, "seed", 0, i64::MAX as u64, "a seed");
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
        bg: sec.num(
            d,
            "bg",
            Some(p.bg),
            Rule::NonNegative,
            "the hull's centre of gravity below its centre of buoyancy, m",
        ),
        hull_mass: sec.num(
            d,
            "hull_mass",
            Some(p.hull_mass),
            Rule::NonNegative,
            "the hull's own mass, kg",
        ),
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
        length: sec.num(
            d,
            "length",
            Some(Hull::DEFAULT_LENGTH),
            Rule::Positive,
            "the hull length, m (for drawing only)",
        ),
        diameter: sec.num(
            d,
            "diameter",
            Some(Hull::DEFAULT_DIAMETER),
            Rule::Positive,
            "the hull diameter, m (for drawing only)",
        ),
        assumed,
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
    let w1_max = read_limit(&mut sec, d, "w1_max", "the servo's force limit, N");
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

/// A limit that is a number `> 0` or `inf` (none, the default).
fn read_limit(sec: &mut Section, d: &mut Diagnostics, key: &'static str, what: &str) -> f64 {
    d.describe(&sec.key_path(key), what);
    match sec.get(key) {
        Some(toml::Value::Float(x)) if *x == f64::INFINITY => f64::INFINITY,
        Some(_) => sec.num(
            d,
            key,
            None,
            Rule::Positive,
            &format!("{what}: a number > 0, or inf for none"),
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
