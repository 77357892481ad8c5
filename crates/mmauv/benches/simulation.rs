//! Benchmarks of the hot path and of a run's outputs, on the library's own scenarios.
//!
//! `cargo bench --bench simulation`; the figures and the machine are in BENCHMARKS.md.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use mmauv::buffer::PlotBuffer;
use mmauv::columns::TimeSeries;
use mmauv::core::control::AlphaDotMode;
use mmauv::core::reference::PaperDive;
use mmauv::core::{
    Backstepping, BacksteppingGains, Controller, EnvSample, Model, ModelParams, PaperModel, Plant,
    PlantInput, Reference, ServoGains, SlotContact, State, ThrusterLimits,
};
use mmauv::metrics::Metrics;
use mmauv::output::CsvWriter;
use mmauv::scenario::{self, Scenario};
use mmauv::sim;

fn preset(name: &str) -> Scenario {
    scenario::load(name, &[]).expect("preset").scenario
}

/// A state in the middle of the paper's dive, mass off centre and moving.
fn typical() -> State {
    State {
        x: 4.5,
        y: -2.1,
        theta: -0.02,
        u: 0.022,
        v: -0.001,
        r: 0.0004,
        s: 0.05,
        s_dot: 0.001,
        w1: -0.02,
    }
}

fn plant() -> Plant<PaperModel> {
    Plant {
        dynamics: PaperModel::new(Model::new(ModelParams::default())),
        thruster: ThrusterLimits::default(),
        w1_max: f64::INFINITY,
        end_stops: None,
    }
}

fn controller() -> Backstepping {
    Backstepping::new(
        Model::new(ModelParams::default()),
        BacksteppingGains::paper_nominal(),
        ServoGains::paper_nominal(),
        AlphaDotMode::Analytic,
    )
    .expect("gains")
}

fn hot_path(c: &mut Criterion) {
    let plant = plant();
    let st = typical();
    let input = PlantInput {
        thrust: 1.2,
        w1c: -0.03,
    };
    let env = EnvSample::default();
    c.bench_function("plant right-hand side", |b| {
        b.iter(|| plant.derivative(black_box(&st), black_box(&input), &env, SlotContact::Free))
    });
    let reference = PaperDive::default();
    let rf = reference.sample(460.0);
    let mut ctl = controller();
    c.bench_function("controller evaluation", |b| {
        b.iter(|| ctl.command(black_box(460.0), black_box(&st), black_box(&rf)))
    });
    let stops = Plant {
        end_stops: Some(mmauv::core::EndStops { restitution: 0.0 }),
        ..plant
    };
    c.bench_function("closed-loop step (controller + RK4)", |b| {
        let mut ctl = controller();
        b.iter(|| {
            let mut x = black_box(st);
            let mut contact = SlotContact::Free;
            let rf = reference.sample(460.0);
            let cmd = ctl.command(460.0, &x, &rf);
            let input = PlantInput {
                thrust: stops.saturate_thrust(cmd.thrust),
                w1c: cmd.w1c,
            };
            stops.step(&mut x, &mut contact, &input, &(), 460.0, 0.1);
            x
        })
    });
}

fn runs(c: &mut Criterion) {
    let nominal = preset("paper-nominal");
    let robustness = preset("paper-robustness");
    let mut g = c.benchmark_group("1000 s run");
    g.sample_size(50);
    g.bench_function("nominal, no recording", |b| {
        b.iter(|| sim::simulate(black_box(&nominal), &mut ()).expect("runs"))
    });
    g.bench_function("robustness, no recording", |b| {
        b.iter(|| sim::simulate(black_box(&robustness), &mut ()).expect("runs"))
    });
    g.bench_function("nominal, metrics only", |b| {
        b.iter(|| {
            let mut m = Metrics::new(&nominal);
            sim::simulate(black_box(&nominal), &mut m).expect("runs");
            m
        })
    });
    g.bench_function("nominal, full recording to memory", |b| {
        b.iter(|| {
            let mut rec = (TimeSeries::default(), Metrics::new(&nominal));
            sim::simulate(black_box(&nominal), &mut rec).expect("runs");
            rec
        })
    });
    g.finish();
}

fn outputs(c: &mut Criterion) {
    let nominal = preset("paper-nominal");
    let mut buffer = PlotBuffer::default();
    sim::simulate(&nominal, &mut buffer).expect("runs");
    let dir = tempfile::tempdir().expect("temp dir");
    let mut g = c.benchmark_group("outputs of a 10,001-sample run");
    g.sample_size(10);
    g.bench_function("run with timeseries.csv streamed to memory", |b| {
        b.iter(|| {
            let mut csv = CsvWriter::new(Vec::with_capacity(4 << 20));
            sim::simulate(black_box(&nominal), &mut csv).expect("runs");
            csv.finish().expect("writes")
        })
    });
    g.bench_function("four plots, PNG and SVG", |b| {
        b.iter(|| mmauv::plot::run_plots(dir.path(), &nominal, &buffer).expect("plots"))
    });
    let mut metrics = mmauv::metrics::Metrics::new(&nominal);
    let mut track = mmauv::report::TrackRecorder::default();
    let outcome = sim::simulate(&nominal, &mut (&mut metrics, &mut track)).expect("runs");
    let run = mmauv::report::Run::new(&nominal, &metrics.summary(&outcome), track.finish());
    g.bench_function(
        "report.html of the run (JSON and page, from its track)",
        |b| b.iter(|| mmauv::report::Page::run(black_box(run.clone())).html()),
    );
    g.bench_function(
        "mmauv run paper-nominal (simulation, CSV, JSON, plots, report)",
        |b| {
            b.iter(|| {
                mmauv::run_to_dir(&nominal, dir.path(), mmauv::RunOptions::default()).expect("run")
            })
        },
    );
    g.finish();
}

criterion_group!(benches, hot_path, runs, outputs);
criterion_main!(benches);
