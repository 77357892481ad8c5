//! A disturbance of constant and sine terms ([`DisturbanceTerm`]) in the lanes, in still water.

use super::trig;
use fearless_simd::prelude::*;

use super::{F, LANES, Simd, lanes};
use crate::DisturbanceTerm;

pub use crate::batch::MAX_TERMS;

/// One term of a channel in every lane: all lanes have the same kind of term there.
#[derive(Clone, Copy, Debug)]
enum TermLanes<S: Simd> {
    Constant(F<S>),
    Sine {
        amplitude: F<S>,
        omega: F<S>,
        phase: F<S>,
    },
}

impl<S: Simd> TermLanes<S> {
    /// [`DisturbanceTerm::value`] in every lane.
    #[inline(always)]
    fn value(&self, t: F<S>) -> F<S> {
        match *self {
            TermLanes::Constant(value) => value,
            TermLanes::Sine {
                amplitude,
                omega,
                phase,
            } => amplitude * trig::sin(omega * t + phase),
        }
    }
}

/// One disturbance channel of the runs of a batch.
#[derive(Clone, Copy, Debug)]
struct ChannelLanes<S: Simd> {
    /// The first `len` are the channel's terms.
    terms: [TermLanes<S>; MAX_TERMS],
    len: usize,
    /// What a sum of no terms is (`Iterator::sum` of `f64` starts from it).
    empty: F<S>,
}

impl<S: Simd> ChannelLanes<S> {
    /// The channel's value: its terms summed in order, as `Iterator::sum` does, plus the sum of
    /// the (here absent) random terms, exactly as the scalar environment adds them.
    #[inline(always)]
    fn at(&self, t: F<S>) -> F<S> {
        let mut sum = self.empty;
        for term in &self.terms[..self.len] {
            sum += term.value(t);
        }
        sum + self.empty
    }
}

/// The disturbance `tau_d` of the runs of a batch, each lane with its own terms (of the same kinds in the
/// same places), and no water current.
#[derive(Clone, Copy, Debug)]
pub struct EnvLanes<S: Simd> {
    tau: [ChannelLanes<S>; 3],
}

impl<S: Simd> EnvLanes<S> {
    /// The disturbance of the runs of a batch, from each run's `[surge, heave, pitch]` terms; `None` when
    /// the runs' terms are not of the same kinds in the same places, or a channel has more than
    /// [`MAX_TERMS`].
    pub fn new(simd: S, runs: &[[&[DisturbanceTerm]; 3]; LANES]) -> Option<Self> {
        let empty: f64 = core::iter::empty::<f64>().sum();
        let mut tau = [ChannelLanes {
            terms: [TermLanes::Constant(F::splat(simd, 0.0)); MAX_TERMS],
            len: 0,
            empty: F::splat(simd, empty),
        }; 3];
        for (c, channel) in tau.iter_mut().enumerate() {
            let n = runs[0][c].len();
            if n > MAX_TERMS || runs.iter().any(|r| r[c].len() != n) {
                return None;
            }
            channel.len = n;
            for k in 0..n {
                let lane = |f: &dyn Fn(&DisturbanceTerm) -> Option<f64>| -> Option<F<S>> {
                    let mut v = [0.0; LANES];
                    for (j, r) in runs.iter().enumerate() {
                        v[j] = f(&r[c][k])?;
                    }
                    Some(lanes(simd, v))
                };
                channel.terms[k] = match runs[0][c][k] {
                    DisturbanceTerm::Constant { .. } => TermLanes::Constant(lane(&|t| match t {
                        DisturbanceTerm::Constant { value } => Some(*value),
                        _ => None,
                    })?),
                    DisturbanceTerm::Sine { .. } => {
                        let sine = |g: fn(f64, f64, f64) -> f64| {
                            lane(&move |t| match *t {
                                DisturbanceTerm::Sine {
                                    amplitude,
                                    omega,
                                    phase,
                                } => Some(g(amplitude, omega, phase)),
                                _ => None,
                            })
                        };
                        TermLanes::Sine {
                            amplitude: sine(|a, _, _| a)?,
                            omega: sine(|_, w, _| w)?,
                            phase: sine(|_, _, p| p)?,
                        }
                    }
                };
            }
        }
        Some(EnvLanes { tau })
    }

    /// `tau_d` of every lane at its time `t`.
    #[inline(always)]
    pub fn tau(&self, t: F<S>) -> [F<S>; 3] {
        [self.tau[0].at(t), self.tau[1].at(t), self.tau[2].at(t)]
    }
}
