//! The batched campaign engine (`mmauv::batch`): every run's record is the scalar path's, bit
//! for bit, whatever the lanes hold beside it and however many threads run them.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::AtomicBool;

use mmauv::campaign::{self, Ended, Engine, Isa, Options, RunRecord, RunStatus};

/// Runs of different lengths (the lanes refill), runs that diverge at once or after a while,
/// impacts on the end stops with and without restitution, two RK4 steps per control period,
/// controller gains that differ per lane, dives that start, and end, at different times in
/// different lanes, both plants, both `alpha_dot` modes and both servo laws (runs of different
/// plants or modes share no batch: each shape has a batch of its own, up to 4 at once).
const MIXED: &str = r#"
name = "lanes-mixed"
base = "paper-robustness"
runs = 40
seed = 3
set = ["simulation.duration=120", "simulation.settle_time=20", "simulation.control_period=0.2"]
[success]
max_abs_ey_settled = 0.3
[keep]
worst = 1
[[vary]]
key = "simulation.duration"
choice = [120.0, 45.0, 80.0, 12.4]
[[vary]]
key = "controller.model_error.m11"
uniform = { low = -0.05, high = 0.05 }
[[vary]]
key = "disturbance.pitch[0].phase"
uniform = { low = 0.0, high = 6.283185307179586 }
[[vary]]
key = "controller.k_e"
choice = [100.0, 30.0, 300.0]
[[vary]]
key = "moving_mass.restitution"
choice = [0.0, 0.0, 0.5]
[[vary]]
key = "initial.r"
choice = [0.0, 0.0, 0.0, 0.0, 0.0, 120.0, 2.0]
[[vary]]
key = "trajectory.t_start"
choice = [10.0, 300.0, 40.0, 25.0]
[[vary]]
key = "trajectory.omega"
choice = [0.01, 0.1]
[[vary]]
key = "vehicle.model"
choice = ["paper", "paper", "paper", "paper", "rigid-body"]
[[vary]]
key = "controller.alpha_dot"
choice = ["analytic", "analytic", "analytic", "analytic", "analytic", "finite-difference"]
[[vary]]
key = "controller.servo"
choice = ["paper", "paper", "paper", "full"]
"#;

fn load(text: &str) -> campaign::Loaded {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("c.toml");
    std::fs::write(&path, text).unwrap();
    campaign::load(path.to_str().unwrap(), &[]).unwrap()
}

fn opts(threads: usize, engine: Engine) -> Options {
    Options {
        threads: Some(threads),
        shard: [0, 1],
        resume: false,
        force: false,
        plots: false,
        report: false,
        engine,
    }
}

/// Runs the campaign; its records by run index, and how many runs the lanes did.
fn run(
    c: &campaign::Loaded,
    dir: &Path,
    threads: usize,
    engine: Engine,
) -> (BTreeMap<u64, RunRecord>, u64) {
    let ended =
        campaign::run(c, dir, &opts(threads, engine), &AtomicBool::new(false), &()).unwrap();
    let Ended::Complete { in_lanes, .. } = ended else {
        panic!("not complete: {ended:?}");
    };
    let mut records = BTreeMap::new();
    // Every record has the shape of a record of this campaign: none is dropped when read.
    let skipped = campaign::journal::scan_as(
        &dir.join("runs.jsonl"),
        campaign::journal::Shape::Of(&c.campaign),
        |r, _| {
            records.insert(r.i, r);
            Ok(())
        },
    )
    .unwrap();
    assert_eq!(skipped, 0, "{engine:?}: records of another shape");
    (records, in_lanes)
}

fn bits(r: &RunRecord) -> Vec<Option<u64>> {
    r.metrics.iter().map(|m| m.map(f64::to_bits)).collect()
}

/// Runs `c` on the scalar path and in lanes (every instruction set, 1 and 2 threads): every
/// record, `runs.csv` and `aggregate.json` the same, with at least `min_in_lanes` runs in
/// lanes. The scalar records, and the folder they were written to.
fn lanes_match_scalar(
    c: &campaign::Loaded,
    tmp: &Path,
    min_in_lanes: u64,
) -> BTreeMap<u64, RunRecord> {
    let (scalar, none) = run(c, &tmp.join("scalar"), 1, Engine::Scalar);
    assert_eq!(none, 0);
    let runs = c.campaign.total_runs();
    // Every instruction set of the lanes (AVX-512, AVX2 and SSE2 on a CPU with all three; fewer
    // different ones elsewhere).
    for (threads, isa) in [
        (1, Isa::Best),
        (2, Isa::Best),
        (2, Isa::Avx2),
        (2, Isa::Baseline),
    ] {
        let dir = tmp.join(format!("lanes{threads}-{isa:?}"));
        let (lanes, in_lanes) = run(c, &dir, threads, Engine::Lanes(isa));
        assert_eq!(lanes.len() as u64, runs);
        assert!(
            (min_in_lanes..=runs).contains(&in_lanes),
            "{in_lanes} runs in lanes"
        );
        for (i, s) in &scalar {
            let l = &lanes[i];
            assert_eq!(bits(l), bits(s), "run {i}: metrics");
            assert_eq!(l, s, "run {i}");
        }
        for f in ["runs.csv", "aggregate.json"] {
            let a = std::fs::read(tmp.join("scalar").join(f)).unwrap();
            let b = std::fs::read(dir.join(f)).unwrap();
            assert!(a == b, "{f}: lanes ({threads} threads, {isa:?}) vs scalar");
        }
    }
    scalar
}

#[test]
fn every_run_in_lanes_has_exactly_the_scalar_paths_record() {
    let c = load(MIXED);
    let tmp = tempfile::tempdir().unwrap();
    // Most runs in lanes; not those whose shape (plant, alpha_dot mode, servo law: 8 of them)
    // finds no batch of its own among the 4 a worker keeps.
    let scalar = lanes_match_scalar(&c, tmp.path(), 30);
    // Sharded and resumed: each shard's records are the same runs' records.
    let mut sharded = BTreeMap::new();
    for shard in 0..3u64 {
        let dir = tmp.path().join(format!("shard{shard}"));
        let mut o = opts(2, Engine::default());
        o.shard = [shard, 3];
        campaign::run(&c, &dir, &o, &AtomicBool::new(false), &()).unwrap();
        campaign::journal::scan(&dir.join("runs.jsonl"), |r, _| {
            sharded.insert(r.i, r);
            Ok(())
        })
        .unwrap();
    }
    assert_eq!(sharded, scalar, "3 shards in lanes vs scalar");
    // What the campaign meant to exercise is there.
    let diverged = scalar
        .values()
        .filter(|r| r.status == RunStatus::Diverged)
        .count();
    assert!(diverged >= 3, "{diverged} diverged");
    let lengths: std::collections::BTreeSet<u64> = scalar
        .values()
        .filter(|r| r.status == RunStatus::Ok)
        .map(|r| r.metric("t_end").unwrap().to_bits())
        .collect();
    assert!(lengths.len() >= 3, "runs of {} lengths", lengths.len());
    assert!(
        scalar
            .values()
            .any(|r| r.metric("end_stop_contacts").unwrap() > 10.0)
    );
}

/// A campaign whose disturbance has a Gauss-Markov term runs entirely on the scalar path, with
/// the same records.
#[test]
fn runs_the_lanes_cannot_compute_fall_back_to_the_scalar_path() {
    let text = r#"
name = "lanes-fallback"
base = "paper-robustness"
runs = 6
seed = 1
set = ["simulation.duration=30", "simulation.settle_time=10",
       "disturbance.heave=[{kind='gauss-markov', sigma=0.05, tau=20.0}]"]
[[vary]]
key = "controller.model_error.m22"
uniform = { low = -0.05, high = 0.05 }
"#;
    let c = load(text);
    let tmp = tempfile::tempdir().unwrap();
    let (scalar, _) = run(&c, &tmp.path().join("scalar"), 2, Engine::Scalar);
    let (lanes, in_lanes) = run(&c, &tmp.path().join("lanes"), 2, Engine::default());
    assert_eq!(in_lanes, 0);
    assert_eq!(scalar, lanes);
}

/// The PID or the LQR (`kind`; the LQR with its gain designed again along the path, lane by
/// lane) on both plants and both servo laws, along the path `set` as the trajectory, with model
/// errors and runs that diverge.
fn baseline_campaign(kind: &str, trajectory: &str) -> String {
    format!(
        r#"
name = "lanes-{kind}"
base = "paper-robustness"
runs = 24
seed = 5
set = ["simulation.duration=60", "simulation.settle_time=20", "controller={{kind='{kind}'}}",
       "trajectory={trajectory}"]
[[vary]]
key = "controller.model_error.m11"
uniform = {{ low = -0.05, high = 0.05 }}
[[vary]]
key = "controller.model_error.x_u"
uniform = {{ low = -0.05, high = 0.05 }}
[[vary]]
key = "controller.servo"
choice = ["paper", "full"]
[[vary]]
key = "vehicle.model"
choice = ["paper", "rigid-body"]
[[vary]]
key = "initial.r"
choice = [0.0, 0.0, 0.0, 0.0, 0.0, 120.0]
"#
    )
}

#[test]
fn pid_and_lqr_in_lanes_have_the_scalar_paths_records() {
    for (kind, trajectory) in [
        (
            "pid",
            "{kind='sine', vx=1.0, vy=0.1, amplitude=0.5, omega=0.05}",
        ),
        ("lqr", "{kind='line', vx=1.0, vy=0.2}"),
        ("lqr", "{kind='paper-dive', t_start=5.0, omega=0.1}"),
    ] {
        let c = load(&baseline_campaign(kind, trajectory));
        let tmp = tempfile::tempdir().unwrap();
        // Four shapes (two plants, two servo laws): a batch each.
        let scalar = lanes_match_scalar(&c, tmp.path(), 24);
        assert!(scalar.values().any(|r| r.status == RunStatus::Diverged));
        assert!(scalar.values().any(|r| r.status == RunStatus::Ok));
        // The dive turns: the LQR's gain follows it.
        if trajectory.contains("paper-dive") {
            let redesigned = scalar
                .values()
                .filter(|r| r.metric("lqr_designs").is_some_and(|n| n > 1.0))
                .count();
            assert!(
                redesigned >= 4,
                "{redesigned} LQR runs redesigned their gain"
            );
        }
    }
}
