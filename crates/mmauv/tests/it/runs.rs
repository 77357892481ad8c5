//! Runs through the library: determinism, divergence, other trajectories and controllers.

use crate::util::{csv, run, scenario};
use mmauv::metrics::Status;
use mmauv::sim;

fn csv_bytes(set: &[&str]) -> Vec<u8> {
    csv(&scenario("paper-robustness", set))
}

#[test]
fn the_same_scenario_gives_bit_identical_output() {
    assert_eq!(csv_bytes(&[]), csv_bytes(&[]));
    assert_ne!(csv_bytes(&[]), csv_bytes(&["controller.k_e=99"]));
}

#[test]
fn timeseries_csv_holds_every_sample_of_the_run_in_order() {
    // 10,001 rows: the writer formats them a block at a time, in parallel; every row must come
    // out once, in order, each field the shortest decimal of the value it records.
    let s = scenario("paper-robustness", &[]);
    let mut rec = (
        mmauv::columns::TimeSeries::default(),
        mmauv::output::CsvWriter::new(Vec::new()),
    );
    sim::simulate(&s, &mut rec).unwrap();
    let (series, writer) = rec;
    let text = writer.finish().unwrap();
    let mut reader = ::csv::Reader::from_reader(text.as_slice());
    assert_eq!(
        reader.headers().unwrap().iter().collect::<Vec<_>>(),
        series.names()
    );
    let mut rows = 0;
    for (i, row) in reader.records().enumerate() {
        let row = row.unwrap();
        for (k, field) in row.iter().enumerate() {
            let expected = series.data()[k][i];
            let read = if field.is_empty() {
                f64::NAN
            } else {
                field.parse::<f64>().unwrap()
            };
            assert!(
                read.to_bits() == expected.to_bits() || (read.is_nan() && expected.is_nan()),
                "row {i}, {}: {field} against {expected}",
                series.names()[k]
            );
        }
        rows += 1;
    }
    assert_eq!(rows, series.len());
    assert!(rows > 10_000);
}

#[test]
fn recording_does_not_change_the_run() {
    let s = scenario("paper-robustness", &[]);
    let with = run(&s).2;
    let without = sim::simulate(&s, &mut ()).unwrap();
    assert_eq!(with, without);
}

/// The sampled servo loop is unstable for k_w T (1 - exp(-period / T)) > 2 (k_w = 40 here):
/// the run stops with the time and the bad state, and what came before is kept.
#[test]
fn a_diverging_run_says_when_and_how_and_keeps_what_it_computed() {
    let (ts, summary, outcome) = run(&scenario("paper-nominal", &["controller.k_w=40"]));
    let d = outcome.divergence.expect("k_w = 40 diverges");
    assert!(d.t > 1.0 && d.t < 10.0, "t = {}", d.t);
    assert!(
        d.reason.contains("exceeds") || d.reason.contains("not finite"),
        "{}",
        d.reason
    );
    let msg = d.to_string();
    assert!(
        msg.contains("diverged at t = ") && msg.contains("w1="),
        "{msg}"
    );
    assert_eq!(summary.status, Status::Diverged);
    assert_eq!(summary.diverged_at, Some(d.t));
    assert_eq!(ts.samples.len() as u64, summary.samples);
    let last = ts.samples.last().unwrap();
    assert!(last.t < d.t && last.state.is_finite());
    assert!((d.t - last.t) <= 0.1 + 1e-12);
}

#[test]
fn open_loop_constant_inputs_are_saturated_by_the_thruster() {
    let (ts, summary, _) = run(&scenario(
        "paper-nominal",
        &[
            "controller={kind='open-loop', F=600.0, w1c=0.0}",
            "simulation.duration=100",
        ],
    ));
    assert!(
        ts.samples
            .iter()
            .all(|x| x.applied.thrust == 500.0 && x.command.offset.is_none())
    );
    assert_eq!(summary.frac_f_saturated, Some(1.0));
    assert_eq!(summary.frac_s_saturated, None);
    // Terminal surge speed for 500 N: 70 u + 100 u^2 = 500.
    let u_terminal = (-70.0 + (70.0f64 * 70.0 + 4.0 * 100.0 * 500.0).sqrt()) / 200.0;
    let u = ts.samples.last().unwrap().state.u;
    assert!((u - u_terminal).abs() < 1e-6, "u {u} vs {u_terminal}");
}

#[test]
fn open_loop_tables_are_sampled_and_held_like_a_controller() {
    let (ts, _, _) = run(&scenario(
        "paper-nominal",
        &[
            "controller={kind='open-loop', inputs=[[0.0, 10.0, 0.0], [10.0, 20.0, 1.0]]}",
            "simulation.duration=20",
        ],
    ));
    let at = |t: f64| ts.samples.iter().find(|x| (x.t - t).abs() < 1e-9).unwrap();
    assert_eq!(at(0.0).applied.thrust, 10.0);
    assert!((at(5.0).applied.thrust - 15.0).abs() < 1e-12);
    assert!((at(5.0).applied.w1c - 0.5).abs() < 1e-12);
    assert_eq!(at(15.0).applied.thrust, 20.0);
}

/// Other references: a descending line and a waypoint spline are tracked with errors of the size
/// of the paper's run; a 0.5 m depth oscillation is followed with a lag that leaves errors below
/// its amplitude.
#[test]
fn other_trajectories_are_tracked() {
    let cases: &[(&str, f64)] = &[
        (
            "trajectory={kind='line', x0=0.1, y0=-0.2, vx=0.01, vy=-0.003}",
            0.3,
        ),
        (
            "trajectory={kind='sine', x0=0.1, y0=-0.5, vx=0.01, vy=0.0, amplitude=0.5, omega=0.01}",
            0.45,
        ),
        (
            "trajectory={kind='waypoints', points=[[0.0, 0.1, -0.2], [300.0, 3.0, -0.5], [600.0, 6.5, -2.0], [1000.0, 10.0, -2.5]]}",
            0.3,
        ),
    ];
    for (set, bound) in cases {
        let (_, summary, outcome) = run(&scenario("paper-nominal", &[set]));
        assert!(outcome.divergence.is_none(), "{set}");
        assert!(
            summary.max_abs_ex_settled.unwrap() < *bound,
            "{set}: {:?}",
            summary.max_abs_ex_settled
        );
        assert!(
            summary.max_abs_ey_settled.unwrap() < *bound,
            "{set}: {:?}",
            summary.max_abs_ey_settled
        );
    }
}

#[test]
fn a_control_period_of_several_steps_holds_the_command() {
    let (ts, _, outcome) = run(&scenario(
        "paper-nominal",
        &[
            "simulation.step=0.05",
            "simulation.control_period=0.2",
            "simulation.duration=100",
        ],
    ));
    assert!(outcome.divergence.is_none());
    assert_eq!(ts.samples.len(), 501);
    assert!((ts.samples[3].t - 0.6).abs() < 1e-12);
}

/// The Simulink-like finite-difference alpha_dot gives a similar run to the analytic one.
#[test]
fn finite_difference_alpha_dot_is_close_to_the_analytic_run() {
    let analytic = run(&scenario("paper-nominal", &[])).1;
    let fd = run(&scenario(
        "paper-nominal",
        &["controller.alpha_dot=finite-difference"],
    ))
    .1;
    let d = (analytic.max_abs_ey.unwrap() - fd.max_abs_ey.unwrap()).abs();
    assert!(d < 0.02, "{d}");
}

#[test]
fn elastic_stops_bounce_the_mass_and_keep_it_in_the_slot() {
    let (ts, summary, _) = run(&scenario(
        "paper-robustness",
        &["moving_mass.restitution=0.5"],
    ));
    assert!(ts.samples.iter().all(|x| x.state.s.abs() <= 0.1));
    assert!(summary.end_stop_contacts > 0);
}

/// A current of zero is the paper's model exactly. Under a steady following current `c` and a
/// constant thrust, the hull's speed through the water is what it was without the current, so
/// its speed over ground is larger by `c` (damping acts on the relative velocity).
#[test]
fn currents_act_on_the_plant_through_the_relative_velocity() {
    let none = csv_bytes(&[]);
    let zero = csv_bytes(&[
        "current.x=[{kind='constant', value=0.0}]",
        "current.y=[{kind='constant', value=0.0}]",
    ]);
    assert!(none == zero);
    let open = [
        "controller={kind='open-loop', F=50.0}",
        "simulation.duration=200",
    ];
    let speed = |extra: &[&str]| {
        let set: Vec<&str> = open.iter().chain(extra).copied().collect();
        run(&scenario("paper-nominal", &set))
            .0
            .samples
            .last()
            .unwrap()
            .state
            .u
    };
    let calm = speed(&[]);
    let u_water = (-70.0 + (70.0f64 * 70.0 + 400.0 * 50.0).sqrt()) / 200.0;
    assert!((calm - u_water).abs() < 1e-6);
    let drift = speed(&["current.x=[{kind='constant', value=0.1}]"]);
    assert!(
        (drift - (u_water + 0.1)).abs() < 1e-6,
        "{drift} vs {}",
        u_water + 0.1
    );
}

/// Gauss-Markov terms are drawn from simulation.seed on their own time grid: the same seed gives
/// the same run, another seed another, and halving the integration step integrates the same
/// disturbance path (the runs stay close).
#[test]
fn random_disturbances_are_reproducible_and_independent_of_the_step() {
    let gm = "disturbance.heave=[{kind='gauss-markov', sigma=0.2, tau=30.0}]";
    assert!(csv_bytes(&[gm]) == csv_bytes(&[gm]));
    assert!(csv_bytes(&[gm]) != csv_bytes(&[gm, "simulation.seed=1"]));
    let coarse = run(&scenario("paper-robustness", &[gm])).1;
    let fine = run(&scenario(
        "paper-robustness",
        &[gm, "simulation.step=0.05", "simulation.control_period=0.1"],
    ))
    .1;
    let other_seed = run(&scenario("paper-robustness", &[gm, "simulation.seed=1"])).1;
    let d_step = (coarse.final_ey.unwrap() - fine.final_ey.unwrap()).abs();
    let d_seed = (coarse.final_ey.unwrap() - other_seed.final_ey.unwrap()).abs();
    assert!(
        d_step < 1e-4,
        "halving the step moved the end by {d_step} m"
    );
    assert!(
        d_seed > 10.0 * d_step,
        "another seed moved it by only {d_seed} m"
    );
}

/// A run's outputs but its plots.
const NO_PLOTS: mmauv::RunOptions = mmauv::RunOptions {
    outputs: mmauv::Outputs {
        plots: false,
        report: true,
    },
    force: false,
};

/// A loop driven from outside (record, then advance, with commands from elsewhere) writes the
/// same files as `run_to_dir` when its commands are the controller's; with other commands the
/// files differ and say so (NaN signals, no offset).
#[test]
fn run_to_dir_with_an_outside_driver_writes_what_run_to_dir_writes() {
    let s = scenario("paper-nominal", &["simulation.duration=50"]);
    let dir = tempfile::tempdir().unwrap();
    let (a, b, c) = (
        dir.path().join("a"),
        dir.path().join("b"),
        dir.path().join("c"),
    );
    let plain = mmauv::run_to_dir(&s, &a, NO_PLOTS).unwrap();
    let driven = mmauv::run_to_dir_with(&s, &b, NO_PLOTS, |mut sim, rec| {
        sim.start(rec);
        loop {
            let command = sim.command();
            sim.record(&command, true, rec);
            if sim.finished() || sim.advance(&command).is_err() {
                break;
            }
        }
        sim.outcome()
    })
    .unwrap();
    assert_eq!(plain.outcome, driven.outcome);
    for name in ["timeseries.csv", "summary.json", "scenario.toml"] {
        let read = |d: &std::path::Path| std::fs::read(d.join(name)).unwrap();
        assert_eq!(read(&a), read(&b), "{name}");
    }
    let outside = mmauv::run_to_dir_with(&s, &c, NO_PLOTS, |mut sim, rec| {
        sim.start(rec);
        loop {
            let mut command = sim.command();
            command.offset = None;
            sim.record(&command, false, rec);
            if sim.finished() || sim.advance(&command).is_err() {
                break;
            }
        }
        sim.outcome()
    })
    .unwrap();
    assert_eq!(outside.summary.frac_s_saturated, None);
    assert_eq!(outside.summary.max_abs_ex, plain.summary.max_abs_ex);
    let csv = std::fs::read_to_string(c.join("timeseries.csv")).unwrap();
    assert!(
        csv.lines().nth(1).unwrap().contains(",NaN,"),
        "signals are NaN"
    );
}

/// A driver that gives up before the end (the Python module's Ctrl-C) gets
/// `RunError::Interrupted`, and none of the run's files is written, whole or in part: the
/// folder holds no file of mmauv's but its lock and manifest (the earlier run there was
/// removed before the run began, as always).
#[test]
fn run_to_dir_until_a_driver_that_gives_up_writes_nothing_of_the_run() {
    let s = scenario("paper-nominal", &["simulation.duration=50"]);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    mmauv::run_to_dir(&s, &out, NO_PLOTS).unwrap();
    let stopped = mmauv::run_to_dir_until(&s, &out, NO_PLOTS, |mut sim, rec| {
        sim.start(rec);
        for _ in 0..200 {
            let command = sim.command();
            sim.record(&command, true, rec);
            sim.advance(&command).unwrap();
        }
        None
    });
    assert!(
        matches!(stopped, Err(mmauv::RunError::Interrupted)),
        "{stopped:?}"
    );
    let mut left: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert!(
        left.iter()
            .all(|n| n == ".mmauv-files" || n == ".mmauv.lock"),
        "{left:?}"
    );
    // And the folder takes the next run as any other.
    mmauv::run_to_dir(&s, &out, NO_PLOTS).unwrap();
    assert!(out.join("summary.json").exists());
}
