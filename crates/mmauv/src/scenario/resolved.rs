//! The fully resolved scenario as TOML (what a run writes as `scenario.toml`).
//!
//! Field order here is the order in the file, and matches the README's scenario reference.

use serde::Serialize;

use mmauv_core::DisturbanceTerm;
use mmauv_core::control::AlphaDotMode;

use super::{ControllerSpec, OpenLoopSpec, Scenario, Term, Trajectory};

#[derive(Serialize)]
struct File<'a> {
    name: &'a str,
    description: &'a str,
    simulation: Simulation,
    vehicle: Vehicle,
    moving_mass: MovingMass,
    thruster: Thruster,
    initial: Initial,
    trajectory: TrajectoryOut<'a>,
    controller: ControllerOut<'a>,
    disturbance: Disturbance,
    current: Current,
}

#[derive(Serialize)]
struct Simulation {
    duration: f64,
    step: f64,
    control_period: f64,
    settle_time: f64,
    seed: u64,
    convergence_band: f64,
}

#[derive(Serialize)]
struct Vehicle {
    m11: f64,
    m22: f64,
    m33: f64,
    x_u: f64,
    x_uu: f64,
    y_v: f64,
    y_vv: f64,
    n_r: f64,
    n_rr: f64,
    g: f64,
}

#[derive(Serialize)]
struct MovingMass {
    mass: f64,
    slot_length: f64,
    end_stops: bool,
    lag: f64,
    restitution: f64,
}

#[derive(Serialize)]
struct Thruster {
    f_min: f64,
    f_max: f64,
}

#[derive(Serialize)]
struct Initial {
    x: f64,
    y: f64,
    theta: f64,
    u: f64,
    v: f64,
    r: f64,
    s: f64,
    s_dot: f64,
    w1: f64,
}

#[derive(Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
enum TrajectoryOut<'a> {
    PaperDive {
        x0: f64,
        speed: f64,
        y0: f64,
        amplitude: f64,
        omega: f64,
        t_start: f64,
    },
    Line {
        x0: f64,
        y0: f64,
        vx: f64,
        vy: f64,
    },
    Sine {
        x0: f64,
        y0: f64,
        vx: f64,
        vy: f64,
        amplitude: f64,
        omega: f64,
        phase: f64,
    },
    Waypoints {
        points: &'a [[f64; 3]],
    },
}

#[derive(Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
enum ControllerOut<'a> {
    Backstepping {
        k_e: f64,
        k_z: f64,
        k_s: f64,
        k_d: f64,
        k_p: f64,
        k_w: f64,
        delta: [f64; 2],
        a_min: f64,
        alpha_dot: &'static str,
        model_error: ModelErrorOut,
    },
    OpenLoop {
        #[serde(rename = "F", skip_serializing_if = "Option::is_none")]
        thrust: Option<f64>,
        #[serde(skip_serializing_if = "Option::is_none")]
        w1c: Option<f64>,
        #[serde(skip_serializing_if = "Option::is_none")]
        inputs: Option<&'a [[f64; 3]]>,
    },
}

#[derive(Serialize)]
struct ModelErrorOut {
    m11: f64,
    m22: f64,
    m33: f64,
    x_u: f64,
    x_uu: f64,
    y_v: f64,
    y_vv: f64,
    n_r: f64,
    n_rr: f64,
    g: f64,
    mass: f64,
    lag: f64,
}

#[derive(Serialize)]
struct Disturbance {
    surge: Vec<TermOut>,
    heave: Vec<TermOut>,
    pitch: Vec<TermOut>,
}

#[derive(Serialize)]
struct Current {
    x: Vec<TermOut>,
    y: Vec<TermOut>,
}

#[derive(Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
enum TermOut {
    Constant {
        value: f64,
    },
    Sine {
        amplitude: f64,
        omega: f64,
        phase: f64,
    },
    GaussMarkov {
        sigma: f64,
        tau: f64,
        dt: f64,
    },
}

fn terms(ts: &[Term]) -> Vec<TermOut> {
    ts.iter()
        .map(|t| match *t {
            Term::Fixed(DisturbanceTerm::Constant { value }) => TermOut::Constant { value },
            Term::Fixed(DisturbanceTerm::Sine {
                amplitude,
                omega,
                phase,
            }) => TermOut::Sine {
                amplitude,
                omega,
                phase,
            },
            Term::GaussMarkov(g) => TermOut::GaussMarkov {
                sigma: g.sigma,
                tau: g.tau,
                dt: g.dt,
            },
        })
        .collect()
}

pub(super) fn to_toml(s: &Scenario) -> String {
    let v = &s.model.vehicle;
    let mm = &s.model.moving_mass;
    let i = &s.initial;
    let trajectory = match &s.trajectory {
        Trajectory::PaperDive(p) => TrajectoryOut::PaperDive {
            x0: p.x0,
            speed: p.speed,
            y0: p.y0,
            amplitude: p.amplitude,
            omega: p.omega,
            t_start: p.t_start,
        },
        Trajectory::Line(l) => TrajectoryOut::Line {
            x0: l.x0,
            y0: l.y0,
            vx: l.vx,
            vy: l.vy,
        },
        Trajectory::Sine(sn) => TrajectoryOut::Sine {
            x0: sn.line.x0,
            y0: sn.line.y0,
            vx: sn.line.vx,
            vy: sn.line.vy,
            amplitude: sn.amplitude,
            omega: sn.omega,
            phase: sn.phase,
        },
        Trajectory::Waypoints(points) => TrajectoryOut::Waypoints { points },
    };
    let controller = match &s.controller {
        ControllerSpec::Backstepping(b) => {
            let (g, e) = (&b.gains, &b.model_error);
            ControllerOut::Backstepping {
                k_e: g.k_e,
                k_z: g.k_z,
                k_s: g.k_s,
                k_d: g.k_d,
                k_p: g.k_p,
                k_w: g.k_w,
                delta: g.delta,
                a_min: g.a_min,
                alpha_dot: match b.alpha_dot {
                    AlphaDotMode::Analytic => "analytic",
                    AlphaDotMode::FiniteDifference => "finite-difference",
                },
                model_error: ModelErrorOut {
                    m11: e.m11,
                    m22: e.m22,
                    m33: e.m33,
                    x_u: e.x_u,
                    x_uu: e.x_uu,
                    y_v: e.y_v,
                    y_vv: e.y_vv,
                    n_r: e.n_r,
                    n_rr: e.n_rr,
                    g: e.g,
                    mass: e.mass,
                    lag: e.lag,
                },
            }
        }
        ControllerSpec::OpenLoop(OpenLoopSpec::Constant { thrust, w1c }) => {
            ControllerOut::OpenLoop {
                thrust: Some(*thrust),
                w1c: Some(*w1c),
                inputs: None,
            }
        }
        ControllerSpec::OpenLoop(OpenLoopSpec::Table(rows)) => ControllerOut::OpenLoop {
            thrust: None,
            w1c: None,
            inputs: Some(rows),
        },
    };
    let file = File {
        name: &s.name,
        description: &s.description,
        simulation: Simulation {
            duration: s.simulation.duration,
            step: s.simulation.step,
            control_period: s.simulation.control_period,
            settle_time: s.simulation.settle_time,
            seed: s.simulation.seed,
            convergence_band: s.simulation.convergence_band,
        },
        vehicle: Vehicle {
            m11: v.m11,
            m22: v.m22,
            m33: v.m33,
            x_u: v.x_u,
            x_uu: v.x_uu,
            y_v: v.y_v,
            y_vv: v.y_vv,
            n_r: v.n_r,
            n_rr: v.n_rr,
            g: v.g,
        },
        moving_mass: MovingMass {
            mass: mm.mass,
            slot_length: mm.slot_length,
            end_stops: s.end_stops,
            lag: mm.lag,
            restitution: s.restitution,
        },
        thruster: Thruster {
            f_min: s.thruster.f_min,
            f_max: s.thruster.f_max,
        },
        initial: Initial {
            x: i.x,
            y: i.y,
            theta: i.theta,
            u: i.u,
            v: i.v,
            r: i.r,
            s: i.s,
            s_dot: i.s_dot,
            w1: i.w1,
        },
        trajectory,
        controller,
        disturbance: Disturbance {
            surge: terms(&s.disturbance.surge),
            heave: terms(&s.disturbance.heave),
            pitch: terms(&s.disturbance.pitch),
        },
        current: Current {
            x: terms(&s.current.x),
            y: terms(&s.current.y),
        },
    };
    // Serializing plain numbers, strings and tables cannot fail.
    toml::to_string(&file).expect("a resolved scenario serializes")
}
