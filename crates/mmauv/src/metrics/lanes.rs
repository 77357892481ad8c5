//! [`Metrics`] of the runs of a batch ([`crate::batch`]), recorded in SIMD lanes: the same
//! operations as `Metrics::record` ([`crate::sim::Recorder::record`]), lane by lane, with its
//! branches as selections.
//!
//! A batch loads its lanes' metrics when its slots are filled ([`MetricsLanes::new`]) and
//! stores each lane's back before its slots change ([`MetricsLanes::store`]). Counts are kept
//! as `f64`, exact up to 2^53 samples.

use super::width::prelude::*;
use super::width::{F, LANES, M, Simd, lanes, mask};

use crate::metrics::{Effort, ErrorStats, Metrics};

/// What `Metrics::record` ([`crate::sim::Recorder::record`]) takes from a sample, for the lanes.
#[derive(Clone, Copy, Debug)]
pub struct SampleLanes<S: Simd> {
    /// Time stamps, s.
    pub t: F<S>,
    /// `x - x_d`, `y - y_d`.
    pub error: [F<S>; 2],
    /// The body-frame errors `e_q`.
    pub e_q: [F<S>; 2],
    /// The mass's offset `s`, m.
    pub s: F<S>,
    /// The servo force `w1`, N.
    pub w1: F<S>,
    /// Thrust as commanded, N.
    pub thrust: F<S>,
    /// Thrust as applied, N.
    pub applied_thrust: F<S>,
    /// Servo command as commanded, N.
    pub w1c: F<S>,
    /// Servo command as applied, N.
    pub applied_w1c: F<S>,
    /// The commanded offset's demand (every lane has one), m.
    pub demand: F<S>,
    /// The commanded offset `s_c`, m.
    pub s_c: F<S>,
}

/// `raise` where `on`: `*max = x` when `x > *max`.
#[inline(always)]
fn raise<S: Simd>(on: M<S>, max: &mut F<S>, x: F<S>) {
    *max = (on & x.simd_gt(*max)).select(x, *max);
}

/// `*count += 1` where `on`.
#[inline(always)]
fn count<S: Simd>(on: M<S>, n: &mut F<S>) {
    *n = on.select(*n + 1.0, *n);
}

/// `*sum += x` where `on`.
#[inline(always)]
fn add<S: Simd>(on: M<S>, sum: &mut F<S>, x: F<S>) {
    *sum = on.select(*sum + x, *sum);
}

/// [`ErrorStats`] of the lanes.
#[derive(Clone, Copy, Debug)]
struct StatsLanes<S: Simd> {
    n: F<S>,
    max_ex: F<S>,
    max_ey: F<S>,
    sum_ex2: F<S>,
    sum_ey2: F<S>,
    max_e1: F<S>,
    max_e2: F<S>,
}

impl<S: Simd> StatsLanes<S> {
    fn new(simd: S, of: [&ErrorStats; LANES]) -> Self {
        let f = |g: fn(&ErrorStats) -> f64| lanes(simd, of.map(g));
        StatsLanes {
            #[allow(clippy::cast_precision_loss)] // counts of samples, far below 2^53
            n: f(|e| e.n as f64),
            max_ex: f(|e| e.max_ex),
            max_ey: f(|e| e.max_ey),
            sum_ex2: f(|e| e.sum_ex2),
            sum_ey2: f(|e| e.sum_ey2),
            max_e1: f(|e| e.max_e1),
            max_e2: f(|e| e.max_e2),
        }
    }

    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // whole counts
    fn store(&self, j: usize, e: &mut ErrorStats) {
        let at = |v: F<S>| <[f64; LANES]>::from(v)[j];
        *e = ErrorStats {
            n: at(self.n) as u64,
            max_ex: at(self.max_ex),
            max_ey: at(self.max_ey),
            sum_ex2: at(self.sum_ex2),
            sum_ey2: at(self.sum_ey2),
            max_e1: at(self.max_e1),
            max_e2: at(self.max_e2),
        };
    }

    /// `ErrorStats::add` where `on`.
    #[inline(always)]
    fn add(&mut self, on: M<S>, [ex, ey]: [F<S>; 2], [e1, e2]: [F<S>; 2]) {
        count(on, &mut self.n);
        raise(on, &mut self.max_ex, ex.abs());
        raise(on, &mut self.max_ey, ey.abs());
        add(on, &mut self.sum_ex2, ex * ex);
        add(on, &mut self.sum_ey2, ey * ey);
        raise(on, &mut self.max_e1, e1.abs());
        raise(on, &mut self.max_e2, e2.abs());
    }
}

/// [`Metrics`] of the lanes.
#[derive(Clone, Copy, Debug)]
pub struct MetricsLanes<S: Simd> {
    /// Every lane (the condition of what `Metrics::record` does for every sample).
    every: M<S>,
    settle_time: F<S>,
    band: F<S>,
    /// Where `converged_since` is `Some`, and its value there.
    converged: M<S>,
    converged_since: F<S>,
    all: StatsLanes<S>,
    settled: StatsLanes<S>,
    last_error: [F<S>; 2],
    max_s: F<S>,
    max_w1: F<S>,
    w1c_saturated: F<S>,
    f_lo: F<S>,
    f_hi: F<S>,
    samples: F<S>,
    f_saturated: F<S>,
    offset_samples: F<S>,
    s_saturated: F<S>,
    /// Where the effort has a previous sample, and it: `(t, F, s, |w1|)`.
    has_last: M<S>,
    last: [F<S>; 4],
    f2: F<S>,
    travel: F<S>,
    w1: F<S>,
}

impl<S: Simd> MetricsLanes<S> {
    /// The metrics of the runs of a batch, as they stand.
    #[allow(clippy::cast_precision_loss)] // counts of samples, far below 2^53
    pub fn new(simd: S, of: [&Metrics; LANES]) -> Self {
        let f = |g: &dyn Fn(&Metrics) -> f64| lanes(simd, of.map(g));
        let last =
            |k: usize| f(&|m: &Metrics| m.effort.last.map_or(0.0, |l| [l.0, l.1, l.2, l.3][k]));
        MetricsLanes {
            every: mask(simd, [true; LANES]),
            settle_time: f(&|m| m.settle_time),
            band: f(&|m| m.band),
            converged: mask(simd, of.map(|m| m.converged_since.is_some())),
            converged_since: f(&|m| m.converged_since.unwrap_or(0.0)),
            all: StatsLanes::new(simd, of.map(|m| &m.all)),
            settled: StatsLanes::new(simd, of.map(|m| &m.settled)),
            last_error: [f(&|m| m.last_error[0]), f(&|m| m.last_error[1])],
            max_s: f(&|m| m.max_s),
            max_w1: f(&|m| m.max_w1),
            w1c_saturated: f(&|m| m.w1c_saturated as f64),
            f_lo: f(&|m| m.f_lo),
            f_hi: f(&|m| m.f_hi),
            samples: f(&|m| m.samples as f64),
            f_saturated: f(&|m| m.f_saturated as f64),
            offset_samples: f(&|m| m.offset_samples as f64),
            s_saturated: f(&|m| m.s_saturated as f64),
            has_last: mask(simd, of.map(|m| m.effort.last.is_some())),
            last: [last(0), last(1), last(2), last(3)],
            f2: f(&|m| m.effort.f2),
            travel: f(&|m| m.effort.travel),
            w1: f(&|m| m.effort.w1),
        }
    }

    /// Lane `j`'s metrics into `m`.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // whole counts
    pub fn store(&self, j: usize, m: &mut Metrics) {
        let at = |v: F<S>| <[f64; LANES]>::from(v)[j];
        let on = |v: M<S>| v.to_bitmask() & (1 << j) != 0;
        m.converged_since = on(self.converged).then(|| at(self.converged_since));
        self.all.store(j, &mut m.all);
        self.settled.store(j, &mut m.settled);
        m.last_error = self.last_error.map(at);
        m.max_s = at(self.max_s);
        m.max_w1 = at(self.max_w1);
        m.w1c_saturated = at(self.w1c_saturated) as u64;
        m.f_lo = at(self.f_lo);
        m.f_hi = at(self.f_hi);
        m.samples = at(self.samples) as u64;
        m.f_saturated = at(self.f_saturated) as u64;
        m.offset_samples = at(self.offset_samples) as u64;
        m.s_saturated = at(self.s_saturated) as u64;
        let [t, f, s, w1] = self.last.map(at);
        m.effort = Effort {
            last: on(self.has_last).then_some((t, f, s, w1)),
            f2: at(self.f2),
            travel: at(self.travel),
            w1: at(self.w1),
        };
    }

    /// `Metrics::record` ([`crate::sim::Recorder::record`]) of every lane's sample `x`.
    #[inline(always)]
    pub fn record(&mut self, x: &SampleLanes<S>) {
        let every = self.every;
        let [ex, ey] = x.error;
        self.all.add(every, x.error, x.e_q);
        self.settled
            .add(x.t.simd_gt(self.settle_time), x.error, x.e_q);
        self.last_error = x.error;
        let within = ex.abs().simd_le(self.band) & ey.abs().simd_le(self.band);
        self.converged_since = (within & !self.converged).select(x.t, self.converged_since);
        self.converged = within;
        count(every, &mut self.samples);
        raise(every, &mut self.max_s, x.s.abs());
        raise(every, &mut self.max_w1, x.w1.abs());
        count(x.applied_w1c.simd_ne(x.w1c), &mut self.w1c_saturated);
        let f = x.applied_thrust;
        // As `Metrics::record` keeps the least and greatest thrust.
        self.f_lo = f.simd_lt(self.f_lo).select(f, self.f_lo);
        self.f_hi = f.simd_gt(self.f_hi).select(f, self.f_hi);
        count(f.simd_ne(x.thrust), &mut self.f_saturated);
        // `Effort::add`.
        let w1 = x.w1.abs();
        let [t0, f0, s0, w0] = self.last;
        let dt = x.t - t0;
        add(self.has_last, &mut self.f2, f0 * f0 * dt);
        add(self.has_last, &mut self.travel, (x.s - s0).abs());
        add(self.has_last, &mut self.w1, 0.5 * (w0 + w1) * dt);
        self.has_last = every;
        self.last = [x.t, f, x.s, w1];
        count(every, &mut self.offset_samples);
        count(x.s_c.simd_ne(x.demand), &mut self.s_saturated);
    }
}

#[cfg(test)]
mod tests {
    use mmauv_core::{Command, Offset, PlantInput, RefSample, SlotContact, State};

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
        let mut stored = scalar.clone();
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
