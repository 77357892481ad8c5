//! A disturbance of constant and sine terms ([`DisturbanceTerm`]) for the runs of a batch, in
//! still water, written over [`Real`]: each lane its own values, the terms of the same kinds
//! in the same places.

use crate::real::{Mask, Real};
use crate::{DisturbanceTerm, EnvSample};

/// Most disturbance terms per channel the lanes take; a run with more stays on the scalar path.
pub const MAX_TERMS: usize = 4;

/// One disturbance channel of the runs of a batch.
#[derive(Clone, Copy, Debug)]
struct Channel<R> {
    /// The first `len` are the channel's terms.
    terms: [DisturbanceTerm<R>; MAX_TERMS],
    len: usize,
    /// What a sum of no terms is (`Iterator::sum` of `f64` starts from it).
    empty: R,
}

impl<R: Real> Channel<R> {
    /// The channel's value: its terms summed in order, as `Iterator::sum` does, plus the sum of
    /// the (here absent) random terms, exactly as the scalar environment adds them.
    #[inline(always)]
    fn at(&self, t: R) -> R {
        let mut sum = self.empty;
        for term in &self.terms[..self.len] {
            sum += term.value(t);
        }
        sum + self.empty
    }
}

/// The disturbance `tau_d` of the runs of a batch, each lane with its own terms (of the same
/// kinds in the same places), and no water current.
#[derive(Clone, Copy, Debug)]
pub struct EnvLanes<R> {
    tau: [Channel<R>; 3],
}

impl<R: Real> EnvLanes<R> {
    /// The disturbance of the runs of a batch, lane `j` from `runs(j)`'s `[surge, heave,
    /// pitch]` terms; `None` when the runs' terms are not of the same kinds in the same places,
    /// or a channel has more than [`MAX_TERMS`].
    pub fn new<'a>(cx: R::Cx, runs: impl Fn(usize) -> [&'a [DisturbanceTerm]; 3]) -> Option<Self> {
        let empty: f64 = core::iter::empty::<f64>().sum();
        let mut tau = [Channel {
            terms: [DisturbanceTerm::Constant {
                value: R::splat(cx, 0.0),
            }; MAX_TERMS],
            len: 0,
            empty: R::splat(cx, empty),
        }; 3];
        for (c, channel) in tau.iter_mut().enumerate() {
            let n = runs(0)[c].len();
            if n > MAX_TERMS || (0..R::LANES).any(|j| runs(j)[c].len() != n) {
                return None;
            }
            channel.len = n;
            for k in 0..n {
                let term = |j: usize| runs(j)[c][k];
                let same = |j: usize| {
                    core::mem::discriminant(&term(j)) == core::mem::discriminant(&term(0))
                };
                if !(0..R::LANES).all(same) {
                    return None;
                }
                let field = |f: fn(DisturbanceTerm) -> f64| R::from_fn(cx, |j| f(term(j)));
                channel.terms[k] = match term(0) {
                    DisturbanceTerm::Constant { .. } => DisturbanceTerm::Constant {
                        value: field(|t| match t {
                            DisturbanceTerm::Constant { value } => value,
                            DisturbanceTerm::Sine { .. } => f64::NAN,
                        }),
                    },
                    DisturbanceTerm::Sine { .. } => DisturbanceTerm::Sine {
                        amplitude: field(|t| sine_part(t, 0)),
                        omega: field(|t| sine_part(t, 1)),
                        phase: field(|t| sine_part(t, 2)),
                    },
                };
            }
        }
        Some(EnvLanes { tau })
    }

    /// `tau_d` of every lane at its time `t`, in still water.
    #[inline(always)]
    pub fn sample(&self, t: R) -> EnvSample<R> {
        EnvSample::still([self.tau[0].at(t), self.tau[1].at(t), self.tau[2].at(t)])
    }

    /// [`EnvLanes::sample`], reusing `last` when every lane's `t` is its time (the last stage of
    /// the previous step is the first of this one for most steps: `k h + h == (k + 1) h`), and
    /// keeping this sample in it: a sample depends on the time alone.
    #[inline(always)]
    pub fn sample_cached(&self, t: R, last: &mut EnvCache<R>) -> EnvSample<R> {
        if !t.eq(last.t).all() {
            *last = EnvCache {
                t,
                sample: self.sample(t),
            };
        }
        last.sample
    }
}

/// Part `i` (amplitude, omega, phase) of a sine term.
fn sine_part(t: DisturbanceTerm, i: usize) -> f64 {
    match t {
        DisturbanceTerm::Sine {
            amplitude,
            omega,
            phase,
        } => [amplitude, omega, phase][i],
        DisturbanceTerm::Constant { .. } => f64::NAN,
    }
}

/// The disturbance of every lane at the time it was last sampled ([`EnvLanes::sample_cached`]).
#[derive(Clone, Copy, Debug)]
pub struct EnvCache<R> {
    t: R,
    sample: EnvSample<R>,
}

impl<R: Real> EnvCache<R> {
    /// Empty: no time equals NaN.
    pub fn new(cx: R::Cx) -> Self {
        EnvCache {
            t: R::splat(cx, f64::NAN),
            sample: EnvSample::still([R::splat(cx, 0.0); 3]),
        }
    }
}
