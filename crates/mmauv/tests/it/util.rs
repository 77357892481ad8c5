//! Shared helpers.

use mmauv::metrics::{Metrics, Summary};
use mmauv::output::TimeSeries;
use mmauv::scenario::{self, Override, Scenario};
use mmauv::sim::{self, Outcome};

/// Loads a preset or file with `--set`-style overrides.
pub fn scenario(spec: &str, set: &[&str]) -> Scenario {
    let overrides: Vec<Override> = set.iter().map(|s| s.parse().unwrap()).collect();
    scenario::load(spec, &overrides).unwrap().scenario
}

/// Runs a scenario, keeping every sample.
pub fn run(s: &Scenario) -> (TimeSeries, Summary, Outcome) {
    let mut rec = (TimeSeries::default(), Metrics::new(s));
    let outcome = sim::simulate(s, &mut rec).unwrap();
    let summary = rec.1.summary(&outcome);
    (rec.0, summary, outcome)
}
