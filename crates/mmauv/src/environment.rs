//! The scenario's environment: its disturbance `tau_d` and water current (what the plant meets
//! and the controller never sees), as one [`mmauv_core::Environment`] sampled at every RK4
//! stage: deterministic terms from `mmauv-core`, drawn Gauss-Markov paths from [`crate::noise`].

use mmauv_core::{DisturbanceTerm, EnvSample, Environment};

use crate::noise::{self, Path};
use crate::scenario::{Scenario, Term};

/// One channel: deterministic terms and drawn noise paths.
#[derive(Clone, Debug)]
struct Channel {
    fixed: Vec<DisturbanceTerm>,
    random: Vec<Path>,
}

impl Channel {
    fn new(terms: &[Term], duration: f64, seed: u64, channel: u64) -> Self {
        let mut fixed = Vec::new();
        let mut random = Vec::new();
        for (i, term) in terms.iter().enumerate() {
            match term {
                Term::Fixed(t) => fixed.push(*t),
                Term::GaussMarkov(g) => random.push(g.draw(
                    duration,
                    noise::mix(noise::mix(seed) ^ (channel << 32) ^ i as u64),
                )),
            }
        }
        Channel { fixed, random }
    }

    #[inline(always)]
    fn at(&self, t: f64) -> f64 {
        let fixed: f64 = self.fixed.iter().map(|term| term.value(t)).sum();
        fixed + self.random.iter().map(|p| p.at(t)).sum::<f64>()
    }
}

/// The scenario's disturbance and current, with the random paths drawn for the run.
#[derive(Clone, Debug)]
pub struct ScenarioEnvironment {
    tau: [Channel; 3],
    current: [Channel; 2],
}

impl ScenarioEnvironment {
    /// Draws the random terms of `s` from `s.simulation.seed` (each path from the seed and its
    /// place: channel and index).
    pub fn new(s: &Scenario) -> Self {
        let (d, c) = (&s.disturbance, &s.current);
        let (t, seed) = (s.simulation.duration, s.simulation.seed);
        let tau = [
            Channel::new(&d.surge, t, seed, 0),
            Channel::new(&d.heave, t, seed, 1),
            Channel::new(&d.pitch, t, seed, 2),
        ];
        let current = [
            Channel::new(&c.x, t, seed, 3),
            Channel::new(&c.y, t, seed, 4),
        ];
        ScenarioEnvironment { tau, current }
    }
}

impl Environment for ScenarioEnvironment {
    #[inline(always)]
    fn sample(&self, t: f64) -> EnvSample {
        EnvSample {
            tau: [self.tau[0].at(t), self.tau[1].at(t), self.tau[2].at(t)],
            current: [self.current[0].at(t), self.current[1].at(t)],
        }
    }
}
