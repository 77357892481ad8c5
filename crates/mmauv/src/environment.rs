//! The scenario's environment: its disturbance `tau_d` and water current (what the plant meets
//! and the controller never sees), as one [`mmauv_core::Environment`] sampled at every RK4
//! stage: deterministic terms from `mmauv-core`, drawn Gauss-Markov paths from [`crate::noise`].
//!
//! The sine terms of all channels are taken together, four at a time in SIMD lanes
//! ([`mmauv_core::batch::x4::trig::sine_terms`], `libm::sin` bit for bit): the paper's disturbance, a sine
//! per channel, costs one vector sine per sample instead of three scalar ones.

use std::cell::{Cell, RefCell};

use mmauv_core::batch::Isa;
use mmauv_core::batch::x4::LANES;
use mmauv_core::batch::x4::trig::sine_terms;
use mmauv_core::{DisturbanceTerm, EnvSample, Environment};

use crate::noise::{self, GaussMarkov, Path};

/// One term of a disturbance or current channel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Term {
    /// A deterministic term (constant or sine).
    Fixed(DisturbanceTerm),
    /// Band-limited noise, drawn per run from `simulation.seed`.
    GaussMarkov(GaussMarkov),
}

/// `tau_d` per channel as sums of terms.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DisturbanceSpec {
    /// Surge, N.
    pub surge: Vec<Term>,
    /// Heave, N.
    pub heave: Vec<Term>,
    /// Pitch, N m.
    pub pitch: Vec<Term>,
}

/// The water current, inertial frame, per axis as sums of terms.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CurrentSpec {
    /// Horizontal component, m/s.
    pub x: Vec<Term>,
    /// Vertical component, m/s.
    pub y: Vec<Term>,
}

/// A deterministic term as its channel sums it.
#[derive(Clone, Copy, Debug)]
enum Fixed {
    Constant(f64),
    /// `amplitude sin(omega t + phase)`, with `omega`, `phase` and the sine at index `k` of the
    /// environment's [`Sines`].
    Sine {
        amplitude: f64,
        k: usize,
    },
}

/// Every sine term of every channel: `omega`, `phase`, and room for their sines at a time.
/// The slices are padded to a multiple of [`LANES`] with copies of the last term, so that the
/// unused lanes compute an ordinary argument (and stay on the lanes' fast path).
#[derive(Clone, Debug, Default)]
struct Sines {
    omega: Vec<f64>,
    phase: Vec<f64>,
    values: RefCell<Vec<f64>>,
    /// Terms, without the padding.
    len: usize,
}

impl Sines {
    /// Adds a term; its index.
    fn push(&mut self, omega: f64, phase: f64) -> usize {
        let k = self.len;
        self.len += 1;
        // The padding dropped, the term added, and the padding made again of copies of it.
        let padded = self.len.next_multiple_of(LANES);
        self.omega.truncate(k);
        self.omega.resize(padded, omega);
        self.phase.truncate(k);
        self.phase.resize(padded, phase);
        self.values.get_mut().resize(padded, 0.0);
        k
    }

    /// `sin(omega t + phase)` of every term at `t`, four at a time.
    #[inline(always)]
    fn at(&self, t: f64) -> std::cell::RefMut<'_, Vec<f64>> {
        let mut values = self.values.borrow_mut();
        if self.len > 0 {
            sine_terms(Isa::Best, &self.omega, &self.phase, t, &mut values);
        }
        values
    }
}

/// One channel: deterministic terms and drawn noise paths.
#[derive(Clone, Debug)]
struct Channel {
    fixed: Vec<Fixed>,
    random: Vec<Path>,
    /// The channel's value when it has no terms (what the sums give for none), so that an
    /// empty channel costs nothing in the hot path.
    empty: Option<f64>,
}

impl Channel {
    /// The channel of `terms`, its sine terms' arguments appended to `sines`.
    fn new(terms: &[Term], duration: f64, seed: u64, channel: u64, sines: &mut Sines) -> Self {
        let mut fixed = Vec::new();
        let mut random = Vec::new();
        for (i, term) in terms.iter().enumerate() {
            match *term {
                Term::Fixed(DisturbanceTerm::Constant { value }) => {
                    fixed.push(Fixed::Constant(value));
                }
                Term::Fixed(DisturbanceTerm::Sine {
                    amplitude,
                    omega,
                    phase,
                }) => fixed.push(Fixed::Sine {
                    amplitude,
                    k: sines.push(omega, phase),
                }),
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
            channel.empty = Some(channel.sum(0.0, &[]));
        }
        channel
    }

    /// The channel at `t`, with the sines of the environment's terms at `t`.
    #[inline(always)]
    fn at(&self, t: f64, sines: &[f64]) -> f64 {
        match self.empty {
            Some(value) => value,
            None => self.sum(t, sines),
        }
    }

    /// The terms summed in order (as [`DisturbanceTerm::value`] gives them), then the paths.
    #[inline(always)]
    fn sum(&self, t: f64, sines: &[f64]) -> f64 {
        let fixed: f64 = self
            .fixed
            .iter()
            .map(|term| match *term {
                Fixed::Constant(value) => value,
                Fixed::Sine { amplitude, k } => amplitude * sines[k],
            })
            .sum();
        fixed + self.random.iter().map(|p| p.at(t)).sum::<f64>()
    }
}

/// The scenario's disturbance and current, with the random paths drawn for the run.
#[derive(Clone, Debug)]
pub struct ScenarioEnvironment {
    tau: [Channel; 3],
    current: [Channel; 2],
    sines: Sines,
    /// The sample of an environment without any term (the nominal case): returned as it is.
    quiet: Option<EnvSample>,
    /// The last sample and its time: a sample depends on the time alone, and the RK4 stages
    /// ask for the same time again (the last stage of a step is, for most steps exactly, the
    /// first of the next).
    last: Cell<(f64, EnvSample)>,
}

impl ScenarioEnvironment {
    /// The disturbance `d` and current `c` of a run of `t` seconds, their random terms drawn
    /// from `seed` (each path from the seed and its place: channel and index).
    pub fn new(d: &DisturbanceSpec, c: &CurrentSpec, t: f64, seed: u64) -> Self {
        // In the order `sample` takes the channels: their sines are computed in that order.
        let mut sines = Sines::default();
        let tau = [
            Channel::new(&d.surge, t, seed, 0, &mut sines),
            Channel::new(&d.heave, t, seed, 1, &mut sines),
            Channel::new(&d.pitch, t, seed, 2, &mut sines),
        ];
        let current = [
            Channel::new(&c.x, t, seed, 3, &mut sines),
            Channel::new(&c.y, t, seed, 4, &mut sines),
        ];
        let mut env = ScenarioEnvironment {
            tau,
            current,
            sines,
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
        let s = &self.sines.at(t)[..];
        let sample = EnvSample {
            tau: [
                self.tau[0].at(t, s),
                self.tau[1].at(t, s),
                self.tau[2].at(t, s),
            ],
            current: [self.current[0].at(t, s), self.current[1].at(t, s)],
        };
        self.last.set((t, sample));
        sample
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    /// The channels' sums of `DisturbanceTerm::value`, term by term: what the environment
    /// computes with its sines in lanes, bit for bit.
    fn by_term(s: &Scenario, t: f64) -> [f64; 5] {
        let d = &s.disturbance;
        let c = &s.current;
        [&d.surge, &d.heave, &d.pitch, &c.x, &c.y].map(|terms| {
            terms
                .iter()
                .map(|term| match term {
                    Term::Fixed(f) => f.value(t),
                    Term::GaussMarkov(_) => unreachable!("fixed terms only"),
                })
                .sum::<f64>()
        })
    }

    #[test]
    fn sines_in_lanes_are_the_terms_values_bit_for_bit() {
        let mut s = crate::scenario::load("paper-robustness", &[])
            .expect("preset")
            .scenario;
        let sine = |k: f64| {
            Term::Fixed(DisturbanceTerm::Sine {
                amplitude: 0.1 + k,
                omega: 0.05 * (k + 1.0),
                phase: 0.7 * k,
            })
        };
        let constant = |v: f64| Term::Fixed(DisturbanceTerm::Constant { value: v });
        // From the preset's one sine per channel to up to nine terms in all, mixed with
        // constants, over chunks of four lanes and their padding, in the current too.
        for extra in 0..6 {
            let k = f64::from(extra);
            match extra % 3 {
                0 => s.disturbance.heave.push(sine(k)),
                1 => s.current.x.extend([constant(0.01 * k), sine(k)]),
                _ => s.disturbance.surge.insert(0, sine(k)),
            }
            let env = s.environment();
            for i in 0..2000 {
                let t = f64::from(i) * 0.55;
                let sample = env.sample(t);
                let got = [sample.tau[0], sample.tau[1], sample.tau[2]]
                    .into_iter()
                    .chain(sample.current);
                for (channel, (a, b)) in got.zip(by_term(&s, t)).enumerate() {
                    assert_eq!(a.to_bits(), b.to_bits(), "channel {channel} at t = {t}");
                }
            }
        }
    }
}
