//! The scenario's environment: its disturbance `tau_d` and water current (what the plant meets
//! and the controller never sees), as one [`mmauv_core::Environment`] sampled at every RK4
//! stage: deterministic terms from `mmauv-core`, drawn Gauss-Markov paths from [`crate::noise`].

use std::cell::Cell;

use mmauv_core::{DisturbanceTerm, EnvSample, Environment};

use crate::noise::{self, Path};
use crate::scenario::{Scenario, Term};

/// One channel: deterministic terms and drawn noise paths.
#[derive(Clone, Debug)]
struct Channel {
    fixed: Vec<DisturbanceTerm>,
    random: Vec<Path>,
    /// The channel's value when it has no terms (what the sums give for none), so that an
    /// empty channel costs nothing in the hot path.
    empty: Option<f64>,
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
        let mut channel = Channel {
            fixed,
            random,
            empty: None,
        };
        if channel.fixed.is_empty() && channel.random.is_empty() {
            channel.empty = Some(channel.sum(0.0));
        }
        channel
    }

    #[inline(always)]
    fn at(&self, t: f64) -> f64 {
        match self.empty {
            Some(value) => value,
            None => self.sum(t),
        }
    }

    #[inline(always)]
    fn sum(&self, t: f64) -> f64 {
        let fixed: f64 = self.fixed.iter().map(|term| term.value(t)).sum();
        fixed + self.random.iter().map(|p| p.at(t)).sum::<f64>()
    }
}

/// The scenario's disturbance and current, with the random paths drawn for the run.
#[derive(Clone, Debug)]
pub struct ScenarioEnvironment {
    tau: [Channel; 3],
    current: [Channel; 2],
    /// The sample of an environment without any term (the nominal case): returned as it is.
    quiet: Option<EnvSample>,
    /// The last sample and its time: a sample depends on the time alone, and the RK4 stages
    /// ask for the same time again (the last stage of a step is, for most steps exactly, the
    /// first of the next).
    last: Cell<(f64, EnvSample)>,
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
        let mut env = ScenarioEnvironment {
            tau,
            current,
            quiet: None,
            last: Cell::new((f64::NAN, EnvSample::default())),
        };
        if env.is_quiet() {
            env.quiet = Some(env.sample(0.0));
        }
        env
    }

    /// True when no channel has a term.
    fn is_quiet(&self) -> bool {
        self.tau
            .iter()
            .chain(&self.current)
            .all(|c| c.empty.is_some())
    }

    /// True when the current has no term (the water is at rest).
    pub fn still_water(&self) -> bool {
        self.current.iter().all(|c| c.empty.is_some())
    }
}

impl Environment for ScenarioEnvironment {
    #[inline(always)]
    fn sample(&self, t: f64) -> EnvSample {
        if let Some(quiet) = self.quiet {
            return quiet;
        }
        let (t_last, last) = self.last.get();
        if t == t_last {
            return last;
        }
        let sample = EnvSample {
            tau: [self.tau[0].at(t), self.tau[1].at(t), self.tau[2].at(t)],
            current: [self.current[0].at(t), self.current[1].at(t)],
        };
        self.last.set((t, sample));
        sample
    }
}
