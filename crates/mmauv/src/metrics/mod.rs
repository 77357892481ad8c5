//! Performance metrics of a run, accumulated sample by sample (no time series kept), and the
//! `summary.json` they make.
//!
//! What the metrics do at each sample ([`MetricsOf::add`]) is written once over
//! [`mmauv_core::Real`]: [`Metrics`] is its `f64` form, one run's, and the batched engine keeps
//! the metrics of its runs in SIMD lanes in the vectors' form ([`x4::MetricsLanes`]), each lane
//! computing what its run's `f64` metrics compute, bit for bit. Branches are selections, counts
//! are numbers (exact up to 2^53 samples), and where a value is absent (`t_converged`, the
//! effort's previous sample) a condition says so.

use std::collections::BTreeMap;

use mmauv_core::{Real, Soa, soa};
use serde::Serialize;

use crate::scenario::Scenario;
use crate::sim::{Outcome, Recorder, Sample};

/// [`Metrics`] recorded in lanes of each width of the batched engine
/// ([`mmauv_core::batch::x4`], [`mmauv_core::batch::x8`]): `lanes.rs` compiled once per width.
macro_rules! width {
    ($name:ident) => {
        #[doc = concat!("[`Metrics`] in the lanes of [`mmauv_core::batch::", stringify!($name), "`].")]
        #[path = "."]
        // The same files in each width's module, on purpose.
        #[allow(clippy::duplicate_mod)]
        pub mod $name {
            use mmauv_core::batch::$name as width;

            mod lanes;
            pub use lanes::{MetricsLanes, SampleLanes};
        }
    };
}

width!(x4);
width!(x8);

/// What the metrics take from a sample ([`Sample`] for one run, its vectors for the lanes).
#[derive(Clone, Copy, Debug)]
pub struct SampleOf<R> {
    /// Time stamps, s.
    pub t: R,
    /// `x - x_d`, `y - y_d`.
    pub error: [R; 2],
    /// The body-frame errors `e_q`.
    pub e_q: [R; 2],
    /// The mass's offset `s`, m.
    pub s: R,
    /// The servo force `w1`, N.
    pub w1: R,
    /// Thrust as commanded, N.
    pub thrust: R,
    /// Thrust as applied, N.
    pub applied_thrust: R,
    /// Servo command as commanded, N.
    pub w1c: R,
    /// Servo command as applied, N.
    pub applied_w1c: R,
    /// The commanded offset's demand (where there is one), m.
    pub demand: R,
    /// The commanded offset `s_c` (where there is one), m.
    pub s_c: R,
}

/// Error statistics over a set of samples.
#[derive(Clone, Copy, Debug, Default)]
struct ErrorStats<R = f64> {
    n: R,
    max_ex: R,
    max_ey: R,
    sum_ex2: R,
    sum_ey2: R,
    /// Body-frame errors.
    max_e1: R,
    max_e2: R,
}

soa!(ErrorStats {
    n,
    max_ex,
    max_ey,
    sum_ex2,
    sum_ey2,
    max_e1,
    max_e2
});

/// `*max = x` where `on` and `x > *max`, for a running maximum of magnitudes: `*max` starts at
/// `+0.0` and is never NaN, and `x` is `+0.0` or more, or NaN (which `f64::max` ignores). For
/// such values the comparison gives `f64::max`'s result, in one `maxsd`, without its NaN fix-up.
#[inline(always)]
fn raise<R: Real>(on: R::Mask, max: &mut R, x: R) {
    *max = R::select(on & x.gt(*max), x, *max);
}

/// `*n += 1` where `on`.
#[inline(always)]
fn count<R: Real>(on: R::Mask, n: &mut R) {
    *n = R::select(on, *n + 1.0, *n);
}

/// `*sum += x` where `on`.
#[inline(always)]
fn add<R: Real>(on: R::Mask, sum: &mut R, x: R) {
    *sum = R::select(on, *sum + x, *sum);
}

impl<R: Real> ErrorStats<R> {
    /// The sample's errors, where `on`.
    #[inline(always)]
    fn add(&mut self, on: R::Mask, [ex, ey]: [R; 2], [e1, e2]: [R; 2]) {
        count(on, &mut self.n);
        raise(on, &mut self.max_ex, ex.abs());
        raise(on, &mut self.max_ey, ey.abs());
        add(on, &mut self.sum_ex2, ex * ex);
        add(on, &mut self.sum_ey2, ey * ey);
        raise(on, &mut self.max_e1, e1.abs());
        raise(on, &mut self.max_e2, e2.abs());
    }
}

impl ErrorStats {
    fn some(&self, x: f64) -> Option<f64> {
        (self.n > 0.0).then_some(x)
    }

    fn rms(&self, sum: f64) -> Option<f64> {
        (self.n > 0.0).then(|| (sum / self.n).sqrt())
    }
}

/// The control effort of a run, integrated between samples.
#[derive(Clone, Copy, Debug)]
struct Effort<R: Real = f64> {
    /// Whether there is a previous sample, and it: `(t, applied F, s, |w1|)`.
    has_last: R::Mask,
    last: [R; 4],
    /// `sum F_k^2 (t_{k+1} - t_k)`: exact for the zero-order hold of `F`.
    f2: R,
    /// `sum |s_{k+1} - s_k|`.
    travel: R,
    /// `sum (|w1_k| + |w1_{k+1}|) / 2 (t_{k+1} - t_k)` (trapezoids: `w1` is a state).
    w1: R,
}

soa!(Effort {
    has_last,
    last,
    f2,
    travel,
    w1
});

impl<R: Real> Effort<R> {
    #[inline(always)]
    fn add(&mut self, every: R::Mask, t: R, f: R, s: R, w1: R) {
        let w1 = w1.abs();
        let [t0, f0, s0, w0] = self.last;
        let dt = t - t0;
        add(self.has_last, &mut self.f2, f0 * f0 * dt);
        add(self.has_last, &mut self.travel, (s - s0).abs());
        add(self.has_last, &mut self.w1, (w0 + w1) * 0.5 * dt);
        self.has_last = every;
        self.last = [t, f, s, w1];
    }
}

/// Accumulates the metrics of [`Summary`] from the samples of a run, in any
/// [`mmauv_core::Real`]: [`Metrics`] for one run, [`x4::MetricsLanes`] for the runs of a batch.
#[derive(Clone, Copy, Debug)]
pub struct MetricsOf<R: Real = f64> {
    settle_time: R,
    band: R,
    /// Whether the errors are within the band since `converged_since`, the time of the first
    /// sample after the last one outside it (not while the last sample is outside).
    converged: R::Mask,
    converged_since: R,
    all: ErrorStats<R>,
    settled: ErrorStats<R>,
    last_error: [R; 2],
    max_s: R,
    max_w1: R,
    w1c_saturated: R,
    f_lo: R,
    f_hi: R,
    samples: R,
    f_saturated: R,
    offset_samples: R,
    s_saturated: R,
    effort: Effort<R>,
}

soa!(MetricsOf {
    settle_time,
    band,
    converged,
    converged_since,
    all,
    settled,
    last_error,
    max_s,
    max_w1,
    w1c_saturated,
    f_lo,
    f_hi,
    samples,
    f_saturated,
    offset_samples,
    s_saturated,
    effort,
});

/// The metrics of one run.
pub type Metrics = MetricsOf<f64>;

impl<R: Real> MetricsOf<R> {
    /// What [`Recorder::record`] does with sample `x`: the commanded offset counts where
    /// `offset` (the controller commands one).
    #[inline(always)]
    pub fn add(&mut self, x: &SampleOf<R>, offset: R::Mask) {
        let every = R::mask_from_fn(x.t.cx(), |_| true);
        let [ex, ey] = x.error;
        self.all.add(every, x.error, x.e_q);
        self.settled.add(x.t.gt(self.settle_time), x.error, x.e_q);
        self.last_error = x.error;
        let within = ex.abs().le(self.band) & ey.abs().le(self.band);
        self.converged_since = R::select(within & !self.converged, x.t, self.converged_since);
        self.converged = within;
        count(every, &mut self.samples);
        raise(every, &mut self.max_s, x.s.abs());
        raise(every, &mut self.max_w1, x.w1.abs());
        count(!x.applied_w1c.eq(x.w1c), &mut self.w1c_saturated);
        let f = x.applied_thrust;
        // `f64::min` and `f64::max` but for a tie of `+0.0` and `-0.0`, where those may return
        // either and this keeps the first seen (a NaN is ignored by both).
        self.f_lo = R::select(f.lt(self.f_lo), f, self.f_lo);
        self.f_hi = R::select(f.gt(self.f_hi), f, self.f_hi);
        count(!f.eq(x.thrust), &mut self.f_saturated);
        self.effort.add(every, x.t, f, x.s, x.w1);
        count(offset, &mut self.offset_samples);
        count(offset & !x.s_c.eq(x.demand), &mut self.s_saturated);
    }

    /// Lane `j`'s metrics into `m`.
    pub fn store(&self, j: usize, m: &mut Metrics) {
        *m = Metrics::lane::<R>(self, j);
    }
}

impl Metrics {
    /// Metrics for a run of `scenario`.
    pub fn new(scenario: &Scenario) -> Self {
        MetricsOf {
            settle_time: scenario.simulation.settle_time,
            band: scenario.simulation.convergence_band,
            converged: false,
            converged_since: 0.0,
            all: ErrorStats::default(),
            settled: ErrorStats::default(),
            last_error: [f64::NAN; 2],
            max_s: 0.0,
            max_w1: 0.0,
            w1c_saturated: 0.0,
            f_lo: f64::INFINITY,
            f_hi: f64::NEG_INFINITY,
            samples: 0.0,
            f_saturated: 0.0,
            offset_samples: 0.0,
            s_saturated: 0.0,
            effort: Effort {
                has_last: false,
                last: [0.0; 4],
                f2: 0.0,
                travel: 0.0,
                w1: 0.0,
            },
        }
    }

    /// The summary of a run that ended with `outcome`.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)] // whole counts
    pub fn summary(&self, outcome: &Outcome) -> Summary {
        let (a, s) = (&self.all, &self.settled);
        let n = self.samples.max(1.0);
        let offsets = (self.offset_samples > 0.0).then_some(self.offset_samples);
        let any = self.samples > 0.0;
        Summary {
            status: if outcome.divergence.is_some() {
                Status::Diverged
            } else {
                Status::Ok
            },
            t_end: outcome.t_end,
            samples: self.samples as u64,
            diverged_at: outcome.divergence.as_ref().map(|d| d.t),
            divergence: outcome.divergence.as_ref().map(|d| d.to_string()),
            max_abs_ex: a.some(a.max_ex),
            max_abs_ey: a.some(a.max_ey),
            rms_ex: a.rms(a.sum_ex2),
            rms_ey: a.rms(a.sum_ey2),
            max_abs_e1: a.some(a.max_e1),
            max_abs_e2: a.some(a.max_e2),
            max_abs_ex_settled: s.some(s.max_ex),
            max_abs_ey_settled: s.some(s.max_ey),
            rms_ex_settled: s.rms(s.sum_ex2),
            rms_ey_settled: s.rms(s.sum_ey2),
            max_abs_e1_settled: s.some(s.max_e1),
            max_abs_e2_settled: s.some(s.max_e2),
            final_ex: finite(self.last_error[0]),
            final_ey: finite(self.last_error[1]),
            t_converged: (outcome.divergence.is_none() && self.converged)
                .then_some(self.converged_since),
            max_abs_s: any.then_some(self.max_s),
            f_min: finite(self.f_lo),
            f_max: finite(self.f_hi),
            frac_f_saturated: any.then(|| self.f_saturated / n),
            frac_s_saturated: offsets.map(|t| self.s_saturated / t),
            end_stop_contacts: outcome.stops.contacts,
            time_at_stop: outcome.stops.time_at_stop,
            counters: outcome
                .counters
                .iter()
                .map(|(name, n)| (name.to_string(), *n))
                .collect(),
            max_abs_w1: any.then_some(self.max_w1),
            frac_w1c_saturated: any.then(|| self.w1c_saturated / n),
            int_f2: any.then_some(self.effort.f2),
            travel_s: any.then_some(self.effort.travel),
            int_abs_w1: any.then_some(self.effort.w1),
            mmauv_version: env!("CARGO_PKG_VERSION").to_string(),
            scenario_sha256: None,
        }
    }
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

impl Recorder for Metrics {
    #[inline(always)]
    fn record(&mut self, sample: &Sample) {
        let offset = sample.command.offset;
        let sample = SampleOf {
            t: sample.t,
            error: sample.inertial_error(),
            e_q: sample.e_q,
            s: sample.state.s,
            w1: sample.state.w1,
            thrust: sample.command.thrust,
            applied_thrust: sample.applied.thrust,
            w1c: sample.command.w1c,
            applied_w1c: sample.applied.w1c,
            demand: offset.map_or(0.0, |o| o.demand),
            s_c: offset.map_or(0.0, |o| o.s_c),
        };
        self.add(&sample, offset.is_some());
    }
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Reached the end.
    Ok,
    /// Stopped by divergence.
    Diverged,
}

/// `summary.json`: one run's figures. Units: m, s, N; `null` where a metric does not apply (no
/// samples after `settle_time`, or a controller without a commanded offset). The controller's
/// counters follow the run's metrics, then what identifies the run.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Summary {
    /// `ok` or `diverged`.
    pub status: Status,
    /// Time of the last sample written, s.
    pub t_end: f64,
    /// Samples written.
    pub samples: u64,
    /// Time of divergence, s.
    pub diverged_at: Option<f64>,
    /// What diverged, with the state.
    pub divergence: Option<String>,
    /// `max |x - x_d|`, m.
    pub max_abs_ex: Option<f64>,
    /// `max |y - y_d|`, m.
    pub max_abs_ey: Option<f64>,
    /// RMS of `x - x_d` over samples, m.
    pub rms_ex: Option<f64>,
    /// RMS of `y - y_d` over samples, m.
    pub rms_ey: Option<f64>,
    /// `max |e1|` (body-frame surge error), m.
    pub max_abs_e1: Option<f64>,
    /// `max |e2|` (body-frame heave error), m.
    pub max_abs_e2: Option<f64>,
    /// `max_abs_ex` over `t > settle_time`.
    pub max_abs_ex_settled: Option<f64>,
    /// `max_abs_ey` over `t > settle_time`.
    pub max_abs_ey_settled: Option<f64>,
    /// `rms_ex` over `t > settle_time`.
    pub rms_ex_settled: Option<f64>,
    /// `rms_ey` over `t > settle_time`.
    pub rms_ey_settled: Option<f64>,
    /// `max_abs_e1` over `t > settle_time`.
    pub max_abs_e1_settled: Option<f64>,
    /// `max_abs_e2` over `t > settle_time`.
    pub max_abs_e2_settled: Option<f64>,
    /// `x - x_d` at the last sample, m.
    pub final_ex: Option<f64>,
    /// `y - y_d` at the last sample, m.
    pub final_ey: Option<f64>,
    /// Time from which both `|x - x_d|` and `|y - y_d|` stay within
    /// `simulation.convergence_band` to the end, s; `null` when they are not within it at the
    /// end (or the run diverged).
    pub t_converged: Option<f64>,
    /// `max |s|`, m.
    pub max_abs_s: Option<f64>,
    /// Least applied thrust, N.
    pub f_min: Option<f64>,
    /// Greatest applied thrust, N.
    pub f_max: Option<f64>,
    /// Fraction of samples whose thrust demand was outside the thruster's limits.
    pub frac_f_saturated: Option<f64>,
    /// Fraction of samples whose offset demand was outside the slot (over the samples with a
    /// commanded offset).
    pub frac_s_saturated: Option<f64>,
    /// Impacts of the mass on an end of the slot.
    pub end_stop_contacts: u64,
    /// Time the mass rested at an end of the slot, s.
    pub time_at_stop: f64,
    /// The controller's counters by name (backstepping: `a_guard_samples`, the samples at
    /// which the guard on `A` acted).
    #[serde(flatten)]
    pub counters: BTreeMap<String, u64>,
    /// `max |w1|`, the largest force of the servo, N.
    pub max_abs_w1: Option<f64>,
    /// Fraction of samples whose servo command was beyond `moving_mass.w1_max`.
    pub frac_w1c_saturated: Option<f64>,
    /// Thrust effort `integral of F^2 dt` over the run, N^2 s (the applied thrust, held over
    /// each control period, so the sum over periods is exact).
    pub int_f2: Option<f64>,
    /// Travel of the point mass `integral of |s_dot| dt`, m, as the total variation of `s`
    /// over the control samples (exact when `s` is monotonic within each period).
    pub travel_s: Option<f64>,
    /// Servo effort `integral of |w1| dt`, N s (trapezoids between samples).
    pub int_abs_w1: Option<f64>,
    /// The mmauv version that made the run.
    pub mmauv_version: String,
    /// SHA-256 of the resolved scenario (`scenario.toml`), hexadecimal: set where a run is
    /// written ([`crate::run_to_dir`]); `null` from [`Metrics::summary`] alone.
    pub scenario_sha256: Option<String>,
}

impl Summary {
    /// Names of the numeric metrics every run has, as in `summary.json`, in the order of a
    /// campaign's `runs.csv`, where the controller's counters come between these and
    /// [`Summary::TAIL`] (metrics added later are at the end of `TAIL`).
    pub const METRICS: [&'static str; 23] = [
        "t_end",
        "max_abs_ex",
        "max_abs_ey",
        "rms_ex",
        "rms_ey",
        "max_abs_e1",
        "max_abs_e2",
        "max_abs_ex_settled",
        "max_abs_ey_settled",
        "rms_ex_settled",
        "rms_ey_settled",
        "max_abs_e1_settled",
        "max_abs_e2_settled",
        "final_ex",
        "final_ey",
        "t_converged",
        "max_abs_s",
        "f_min",
        "f_max",
        "frac_f_saturated",
        "frac_s_saturated",
        "end_stop_contacts",
        "time_at_stop",
    ];

    /// The last numeric metrics of `runs.csv`, after the controller's counters.
    pub const TAIL: [&'static str; 7] = [
        "samples",
        "diverged_at",
        "max_abs_w1",
        "frac_w1c_saturated",
        "int_f2",
        "travel_s",
        "int_abs_w1",
    ];

    /// True for the metrics that count something (impacts, samples, the controller's
    /// counters): whole numbers, written without a decimal point.
    pub fn is_count(name: &str) -> bool {
        matches!(name, "end_stop_contacts" | "samples")
            || !(Self::METRICS.contains(&name) || Self::TAIL.contains(&name))
    }

    /// The SI unit of the metric called `name`, `""` for fractions and counts.
    pub fn unit(name: &str) -> &'static str {
        match name {
            "t_end" | "t_converged" | "time_at_stop" | "diverged_at" => "s",
            "f_min" | "f_max" | "max_abs_w1" => "N",
            n if n.starts_with("frac_") || Self::is_count(n) => "",
            // The tracking errors and the mass offset.
            n if n.starts_with("max_abs_") || n.starts_with("rms_") || n.starts_with("final_") => {
                "m"
            }
            _ => "",
        }
    }

    /// An axis label for the metric called `name`: the name and its unit, `max_abs_ey (m)`.
    pub fn label(name: &str) -> String {
        match Self::unit(name) {
            "" if name.starts_with("frac_") => format!("{name} (fraction)"),
            "" => name.to_string(),
            unit => format!("{name} ({unit})"),
        }
    }

    /// What it means when the metric called `name` has no value in a run that completed:
    /// `t_converged` when the errors never stayed in the band, `diverged_at` when the run did
    /// not diverge, `frac_w1c_saturated` without a servo limit.
    pub fn undefined_means(name: &str) -> &'static str {
        match name {
            "t_converged" => "never converged",
            "diverged_at" => "did not diverge",
            "frac_w1c_saturated" => "no servo limit",
            _ => "no value",
        }
    }

    /// The metric called `name` (one of [`Summary::METRICS`], [`Summary::TAIL`] or a counter),
    /// `None` when it does not apply.
    pub fn metric(&self, name: &str) -> Option<f64> {
        Some(match name {
            "t_end" => self.t_end,
            "samples" => self.samples as f64,
            "diverged_at" => return self.diverged_at,
            "max_abs_ex" => return self.max_abs_ex,
            "max_abs_ey" => return self.max_abs_ey,
            "rms_ex" => return self.rms_ex,
            "rms_ey" => return self.rms_ey,
            "max_abs_e1" => return self.max_abs_e1,
            "max_abs_e2" => return self.max_abs_e2,
            "max_abs_ex_settled" => return self.max_abs_ex_settled,
            "max_abs_ey_settled" => return self.max_abs_ey_settled,
            "rms_ex_settled" => return self.rms_ex_settled,
            "rms_ey_settled" => return self.rms_ey_settled,
            "max_abs_e1_settled" => return self.max_abs_e1_settled,
            "max_abs_e2_settled" => return self.max_abs_e2_settled,
            "final_ex" => return self.final_ex,
            "final_ey" => return self.final_ey,
            "t_converged" => return self.t_converged,
            "max_abs_s" => return self.max_abs_s,
            "f_min" => return self.f_min,
            "f_max" => return self.f_max,
            "frac_f_saturated" => return self.frac_f_saturated,
            "frac_s_saturated" => return self.frac_s_saturated,
            "end_stop_contacts" => self.end_stop_contacts as f64,
            "time_at_stop" => self.time_at_stop,
            "max_abs_w1" => return self.max_abs_w1,
            "frac_w1c_saturated" => return self.frac_w1c_saturated,
            "int_f2" => return self.int_f2,
            "travel_s" => return self.travel_s,
            "int_abs_w1" => return self.int_abs_w1,
            counter => return self.counters.get(counter).map(|n| *n as f64),
        })
    }
}

#[cfg(test)]
mod tests {
    /// `raise` is `f64::max` bit for bit on running maxima of magnitudes (the only use).
    #[test]
    fn raise_is_f64_max_on_magnitudes() {
        let values = [
            0.0,
            f64::MIN_POSITIVE / 4.0,
            f64::MIN_POSITIVE,
            1e-300,
            0.1,
            1.0,
            1.0 + f64::EPSILON,
            3.5e7,
            f64::MAX,
            f64::INFINITY,
            f64::NAN,
        ];
        for &m in values.iter().filter(|m| !m.is_nan()) {
            for &x in &values {
                let mut r = m;
                raise(true, &mut r, x);
                assert_eq!(r.to_bits(), m.max(x).to_bits(), "max({m:e}, {x:e})");
            }
        }
    }

    use super::*;
    use mmauv_core::{Command, PlantInput, RefSample, SlotContact, State};

    fn sample(t: f64, f: f64, s: f64, w1: f64) -> Sample<'static> {
        Sample {
            t,
            state: State {
                s,
                w1,
                ..State::default()
            },
            reference: RefSample::default(),
            e_q: [0.0; 2],
            command: Command {
                thrust: f,
                ..Command::default()
            },
            applied: PlantInput {
                thrust: f,
                w1c: 0.0,
            },
            contact: SlotContact::Free,
            contacts: 0,
            signals: &[],
        }
    }

    /// The effort integrals by hand: F held over each period (the last sample's F is never
    /// applied), |s| travel summed over both directions, |w1| by trapezoids.
    #[test]
    fn effort_integrals_follow_the_zero_order_hold_and_the_samples() {
        let s = crate::scenario::load("paper-nominal", &[])
            .unwrap()
            .scenario;
        let mut m = Metrics::new(&s);
        for (t, f, pos, w1) in [
            (0.0, 2.0, 0.0, 0.0),
            (0.1, 3.0, 0.05, -1.0),
            (0.2, 100.0, 0.02, 1.0),
        ] {
            m.record(&sample(t, f, pos, w1));
        }
        let outcome = Outcome {
            divergence: None,
            t_end: 0.2,
            samples: 3,
            stops: Default::default(),
            counters: Vec::new(),
        };
        let sum = m.summary(&outcome);
        let close = |a: Option<f64>, b: f64| assert!((a.unwrap() - b).abs() < 1e-12, "{a:?} {b}");
        close(sum.int_f2, 4.0 * 0.1 + 9.0 * 0.1);
        close(sum.travel_s, 0.05 + 0.03);
        close(
            sum.int_abs_w1,
            0.5 * (0.0 + 1.0) * 0.1 + 0.5 * (1.0 + 1.0) * 0.1,
        );
        assert_eq!(sum.metric("travel_s"), sum.travel_s);
        assert_eq!(Summary::TAIL[4..], ["int_f2", "travel_s", "int_abs_w1"]);
    }
}
