//! [`Metrics`] of the runs of a batch ([`crate::batch`]) in this width's lanes: [`MetricsOf`] in
//! its vectors, whose per-sample math ([`MetricsOf::add`]) is `Metrics::record`'s.
//!
//! A batch loads its lanes' metrics when its slots are filled ([`MetricsLanes::new`]) and
//! stores each lane's back before its slots change ([`MetricsOf::store`]).

use super::width::{F, LANES, Simd};
use mmauv_core::{Real, Soa};

use crate::metrics::{Metrics, MetricsOf, SampleOf};

/// [`Metrics`] of the lanes.
pub type MetricsLanes<S> = MetricsOf<F<S>>;
/// What `Metrics::record` ([`crate::sim::Recorder::record`]) takes from a sample, in the lanes.
pub type SampleLanes<S> = SampleOf<F<S>>;

impl<S: Simd> MetricsLanes<S> {
    /// The metrics of the runs of a batch, as they stand.
    pub fn new(simd: S, of: [&Metrics; LANES]) -> Self {
        Metrics::gather::<F<S>>(simd, |j| *of[j])
    }

    /// `Metrics::record` of every lane's sample `x`; every lane's controller commands an offset.
    #[inline(always)]
    pub fn record(&mut self, x: &SampleLanes<S>) {
        self.add(x, F::mask_from_fn(x.t.cx(), |_| true));
    }
}
#[cfg(test)]
mod tests {
    use mmauv_core::{Command, Offset, PlantInput, RefSample, SlotContact, State};

    use super::super::width::lanes;
    use super::*;
    use crate::metrics::Summary;
    use crate::sim::{Recorder, Sample};

    /// A value's bits, any NaN as one: Rust fixes no NaN's sign or payload (LLVM may swap the
    /// operands of an addition, and a NaN plus a NaN is either one).
    fn bits_or_nan(x: f64) -> u64 {
        if x.is_nan() { f64::NAN } else { x }.to_bits()
    }

    /// Four lanes of samples, recorded in lanes and by `Metrics::record`, give the same metrics
    /// bit for bit (NaN as NaN) in every instruction set: with NaN, signed zeros and
    /// infinities in every input, saturated and unsaturated commands, samples before and after
    /// `settle_time`, and the lanes' metrics stored and loaded again between samples (as a
    /// batch does when its slots change).
    #[test]
    fn metrics_in_lanes_are_the_scalar_metrics() {
        crate::batch::on_every_isa!(check);
    }

    fn check<S: Simd>(simd: S) {
        let pool = [
            0.0,
            -0.0,
            0.1,
            -0.25,
            0.3,
            1.0,
            -2.0,
            250.0,
            1e-300,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        let seed = std::cell::Cell::new(0x2545_f491_4f6c_dd1d_u64);
        let next = |n: usize| {
            let mut x = seed.get();
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            seed.set(x);
            usize::try_from(x % n as u64).unwrap()
        };
        let scenario = crate::scenario::load("paper-robustness", &[])
            .unwrap()
            .scenario;
        let mut scalar: [Metrics; LANES] = std::array::from_fn(|_| Metrics::new(&scenario));
        let mut stored = scalar;
        let mut in_lanes = MetricsLanes::new(simd, stored.each_ref());
        let outcome = crate::sim::Outcome {
            divergence: None,
            t_end: 0.0,
            samples: 0,
            stops: Default::default(),
            counters: Vec::new(),
        };
        for k in 0..4000 {
            let samples: [Sample; LANES] = std::array::from_fn(|j| {
                let v = || {
                    if next(4) == 0 {
                        pool[next(pool.len())]
                    } else {
                        pool[next(8)] * 0.3
                    }
                };
                let t = if next(50) == 0 {
                    f64::NAN
                } else {
                    0.1 * k as f64
                };
                let state = State {
                    x: v(),
                    y: v(),
                    s: v(),
                    w1: v(),
                    ..State::default()
                };
                let (thrust, w1c, demand) = (v(), v(), v());
                let keep = |x: f64, other: f64| if next(3) == 0 { other } else { x };
                Sample {
                    t,
                    state,
                    reference: RefSample {
                        q: [v(), v()],
                        ..RefSample::default()
                    },
                    e_q: [v(), v()],
                    command: Command {
                        thrust,
                        w1c,
                        offset: Some(Offset {
                            demand,
                            s_c: keep(demand, v()),
                        }),
                    },
                    applied: PlantInput {
                        // Lanes 2 and 3: ties of +0 and -0 at the greatest and least thrust.
                        thrust: match j {
                            2 => [0.0, -0.0, -0.5][next(3)],
                            3 => [0.0, -0.0, 0.5][next(3)],
                            _ => keep(thrust, v()),
                        },
                        w1c: keep(w1c, v()),
                    },
                    contact: SlotContact::Free,
                    contacts: 0,
                    signals: &[],
                }
            });
            for (m, s) in scalar.iter_mut().zip(&samples) {
                m.record(s);
            }
            let f = |g: fn(&Sample) -> f64| lanes(simd, samples.each_ref().map(g));
            in_lanes.record(&SampleLanes {
                t: f(|s| s.t),
                error: [f(|s| s.inertial_error()[0]), f(|s| s.inertial_error()[1])],
                e_q: [f(|s| s.e_q[0]), f(|s| s.e_q[1])],
                s: f(|s| s.state.s),
                w1: f(|s| s.state.w1),
                thrust: f(|s| s.command.thrust),
                applied_thrust: f(|s| s.applied.thrust),
                w1c: f(|s| s.command.w1c),
                applied_w1c: f(|s| s.applied.w1c),
                demand: f(|s| s.command.offset.unwrap().demand),
                s_c: f(|s| s.command.offset.unwrap().s_c),
            });
            if k % 37 == 0 || k == 3999 {
                for (j, m) in stored.iter_mut().enumerate() {
                    in_lanes.store(j, m);
                }
                in_lanes = MetricsLanes::new(simd, stored.each_ref());
                for j in 0..LANES {
                    let bits = |m: &Metrics| {
                        let s = m.summary(&outcome);
                        Summary::METRICS
                            .iter()
                            .chain(&Summary::TAIL)
                            .map(|n| s.metric(n).map(bits_or_nan))
                            .collect::<Vec<_>>()
                    };
                    assert_eq!(
                        bits(&stored[j]),
                        bits(&scalar[j]),
                        "lane {j} after sample {k}"
                    );
                    assert_eq!(
                        format!("{:?}", stored[j]),
                        format!("{:?}", scalar[j]),
                        "lane {j} after sample {k}"
                    );
                }
            }
        }
    }
}
