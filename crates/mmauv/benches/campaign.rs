//! Benchmarks of campaigns: the 1000 runs of `paper-robustness-mc` at 1 and 2 threads.
//!
//! `cargo bench --bench campaign`; the figures and the machine are in BENCHMARKS.md.

use std::hint::black_box;
use std::sync::atomic::AtomicBool;

use criterion::{Criterion, criterion_group, criterion_main};
use rayon::prelude::*;

fn campaigns(c: &mut Criterion) {
    let loaded = mmauv::campaign::load("paper-robustness-mc", &[]).expect("preset");
    let campaign = &loaded.campaign;
    let times = mmauv::campaign::stats::envelope_times(campaign.base.simulation.duration);
    let mut g = c.benchmark_group("paper-robustness-mc, 1000 runs of 1000 s");
    g.sample_size(10);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        g.bench_function(format!("runs only, {threads} thread(s)"), |b| {
            b.iter(|| {
                pool.install(|| {
                    (0..campaign.total_runs())
                        .into_par_iter()
                        .map(|i| campaign.execute(black_box(i), &times))
                        .collect::<Vec<_>>()
                })
            })
        });
    }
    g.bench_function(
        "mmauv campaign (journal, runs.csv, aggregate.json), 2 threads",
        |b| {
            b.iter(|| {
                let dir = tempfile::tempdir().expect("temp dir");
                let opts = mmauv::campaign::Options {
                    threads: Some(2),
                    shard: [0, 1],
                    resume: false,
                    force: false,
                    plots: false,
                    report: false,
                    engine: mmauv::campaign::Engine::default(),
                };
                mmauv::campaign::run(&loaded, dir.path(), &opts, &AtomicBool::new(false), &())
                    .expect("runs")
            })
        },
    );
    g.finish();
}

criterion_group!(benches, campaigns);
criterion_main!(benches);
