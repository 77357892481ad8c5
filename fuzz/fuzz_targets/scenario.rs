//! Scenario text in, a loaded scenario (and a short run of it) or an error out: never a panic.

#![no_main]

use libfuzzer_sys::fuzz_target;
use mmauv::scenario::{self, Origin};

/// Runs longer than this many RK4 steps are skipped, so that one input costs at most a few
/// milliseconds.
const MAX_STEPS: f64 = 20_000.0;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(loaded) = scenario::parse(
        &text,
        Origin::Preset("fuzz"),
        std::path::Path::new("/nonexistent"),
        &[],
    ) else {
        return;
    };
    let s = &loaded.scenario;
    if s.simulation.duration / s.simulation.step <= MAX_STEPS {
        // A validated scenario always makes a closed loop; a diverged run is still Ok.
        mmauv::sim::simulate(s, &mut ()).expect("a validated scenario must simulate");
    }
});
