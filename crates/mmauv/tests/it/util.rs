//! Shared helpers.

use mmauv::core::{Command, PlantInput, RefSample, SlotContact, State};
use mmauv::metrics::{Metrics, Summary};
use mmauv::output::CsvWriter;
use mmauv::scenario::{self, Override, Scenario};
use mmauv::sim::{self, Outcome, Recorder, RunInfo, Sample};

/// Loads a preset or file with `--set`-style overrides.
pub fn scenario(spec: &str, set: &[&str]) -> Scenario {
    let overrides: Vec<Override> = set.iter().map(|s| s.parse().unwrap()).collect();
    scenario::load(spec, &overrides).unwrap().scenario
}

/// One recorded sample, owned.
#[derive(Clone, Debug)]
pub struct Row {
    pub t: f64,
    pub state: State,
    pub reference: RefSample,
    pub e_q: [f64; 2],
    pub command: Command,
    pub applied: PlantInput,
    #[allow(dead_code)] // read by some tests only
    pub contact: SlotContact,
    pub signals: Vec<f64>,
}

impl Row {
    /// `q - q_d`, m.
    pub fn inertial_error(&self) -> [f64; 2] {
        [
            self.state.x - self.reference.q[0],
            self.state.y - self.reference.q[1],
        ]
    }
}

/// Every sample of a run, as rows.
#[derive(Clone, Debug, Default)]
pub struct Samples {
    pub names: Vec<&'static str>,
    pub samples: Vec<Row>,
}

impl Samples {
    /// The controller's signal `name` at row `k`.
    pub fn signal(&self, k: usize, name: &str) -> f64 {
        let i = self.names.iter().position(|n| *n == name).unwrap();
        self.samples[k].signals[i]
    }
}

impl Recorder for Samples {
    fn start(&mut self, run: &RunInfo) {
        self.names = run.signals.iter().map(|s| s.name).collect();
    }
    fn wants_signals(&self) -> bool {
        true
    }
    fn record(&mut self, s: &Sample) {
        self.samples.push(Row {
            t: s.t,
            state: s.state,
            reference: s.reference,
            e_q: s.e_q,
            command: s.command,
            applied: s.applied,
            contact: s.contact,
            signals: s.signals.to_vec(),
        });
    }
}

/// Runs a scenario, keeping every sample.
pub fn run(s: &Scenario) -> (Samples, Summary, Outcome) {
    let mut rec = (Samples::default(), Metrics::new(s));
    let outcome = sim::simulate(s, &mut rec).unwrap();
    let summary = rec.1.summary(&outcome);
    (rec.0, summary, outcome)
}

/// The `timeseries.csv` a scenario writes, as bytes.
#[allow(dead_code)] // used by some test modules only
pub fn csv(s: &Scenario) -> Vec<u8> {
    let mut w = CsvWriter::new(Vec::new());
    sim::simulate(s, &mut w).unwrap();
    w.finish().unwrap()
}
