//! The fully resolved scenario as TOML (what a run writes as `scenario.toml`).
//!
//! Every struct is destructured exhaustively, so that a new parameter is a compile error here
//! until it is written; each kind writes its own keys ([`crate::controllers::ControllerSpec::write`]
//! and the like). Key order is the order in the file, and matches the README's scenario
//! reference.

use mmauv_core::{
    DisturbanceTerm, ModelParams, MovingMassParams, State, ThrusterLimits, VehicleParams,
};
use toml::{Table, Value};

use super::{Hull, Scenario, SimulationSettings};
use crate::environment::{CurrentSpec, DisturbanceSpec, Term};
use crate::input::write::{float, table};

fn terms(ts: &[Term]) -> Value {
    Value::Array(
        ts.iter()
            .map(|t| {
                Value::Table(match *t {
                    Term::Fixed(DisturbanceTerm::Constant { value }) => {
                        table([("kind", Value::from("constant")), ("value", float(value))])
                    }
                    Term::Fixed(DisturbanceTerm::Sine {
                        amplitude,
                        omega,
                        phase,
                    }) => table([
                        ("kind", Value::from("sine")),
                        ("amplitude", float(amplitude)),
                        ("omega", float(omega)),
                        ("phase", float(phase)),
                    ]),
                    Term::GaussMarkov(crate::noise::GaussMarkov { sigma, tau, dt }) => table([
                        ("kind", Value::from("gauss-markov")),
                        ("sigma", float(sigma)),
                        ("tau", float(tau)),
                        ("dt", float(dt)),
                    ]),
                })
            })
            .collect(),
    )
}

pub(super) fn to_toml(s: &Scenario) -> String {
    let Scenario {
        name,
        description,
        simulation,
        model,
        plant,
        end_stops,
        restitution,
        w1_max,
        thruster,
        hull,
        initial,
        trajectory,
        controller,
        disturbance,
        current,
    } = s;
    // `assumed` is not written: the resolved file states both dimensions.
    let Hull {
        length,
        diameter,
        assumed: _,
    } = *hull;
    let SimulationSettings {
        duration,
        step,
        control_period,
        settle_time,
        seed,
        convergence_band,
    } = simulation;
    let ModelParams {
        vehicle,
        moving_mass,
    } = model;
    let VehicleParams {
        m11,
        m22,
        m33,
        x_u,
        x_uu,
        y_v,
        y_vv,
        n_r,
        n_rr,
        g,
        bg,
        hull_mass,
    } = *vehicle;
    let MovingMassParams {
        mass,
        slot_length,
        lag,
    } = *moving_mass;
    let ThrusterLimits { f_min, f_max } = *thruster;
    let State {
        x,
        y,
        theta,
        u,
        v,
        r,
        s: offset,
        s_dot,
        w1,
    } = *initial;
    let DisturbanceSpec {
        surge,
        heave,
        pitch,
    } = disturbance;
    let CurrentSpec { x: cx, y: cy } = current;

    let mut vehicle_table = Table::new();
    vehicle_table.insert("model".into(), Value::from(plant.kind()));
    plant.write(&mut vehicle_table);
    vehicle_table.extend(table([
        ("m11", float(m11)),
        ("m22", float(m22)),
        ("m33", float(m33)),
        ("x_u", float(x_u)),
        ("x_uu", float(x_uu)),
        ("y_v", float(y_v)),
        ("y_vv", float(y_vv)),
        ("n_r", float(n_r)),
        ("n_rr", float(n_rr)),
        ("g", float(g)),
        ("bg", float(bg)),
        ("hull_mass", float(hull_mass)),
        ("length", float(length)),
        ("diameter", float(diameter)),
    ]));
    let mut trajectory_table = table([("kind", Value::from(trajectory.kind()))]);
    trajectory.write(&mut trajectory_table);
    let mut controller_table = table([("kind", Value::from(controller.kind()))]);
    controller.write(&mut controller_table);

    let file = table([
        ("name", Value::from(name.as_str())),
        ("description", Value::from(description.as_str())),
        (
            "simulation",
            Value::Table(table([
                ("duration", float(*duration)),
                ("step", float(*step)),
                ("control_period", float(*control_period)),
                ("settle_time", float(*settle_time)),
                // Seeds are written as integers; TOML integers are signed 64-bit, and seeds
                // above i64::MAX are refused when read.
                ("seed", Value::Integer(*seed as i64)),
                ("convergence_band", float(*convergence_band)),
            ])),
        ),
        ("vehicle", Value::Table(vehicle_table)),
        (
            "moving_mass",
            Value::Table(table([
                ("mass", float(mass)),
                ("slot_length", float(slot_length)),
                ("end_stops", Value::Boolean(*end_stops)),
                ("lag", float(lag)),
                ("restitution", float(*restitution)),
                ("w1_max", float(*w1_max)),
            ])),
        ),
        (
            "thruster",
            Value::Table(table([("f_min", float(f_min)), ("f_max", float(f_max))])),
        ),
        (
            "initial",
            Value::Table(table([
                ("x", float(x)),
                ("y", float(y)),
                ("theta", float(theta)),
                ("u", float(u)),
                ("v", float(v)),
                ("r", float(r)),
                ("s", float(offset)),
                ("s_dot", float(s_dot)),
                ("w1", float(w1)),
            ])),
        ),
        ("trajectory", Value::Table(trajectory_table)),
        ("controller", Value::Table(controller_table)),
        (
            "disturbance",
            Value::Table(table([
                ("surge", terms(surge)),
                ("heave", terms(heave)),
                ("pitch", terms(pitch)),
            ])),
        ),
        (
            "current",
            Value::Table(table([("x", terms(cx)), ("y", terms(cy))])),
        ),
    ]);
    // Plain numbers, strings, arrays and tables always serialize.
    toml::to_string(&file).expect("a resolved scenario serializes")
}
