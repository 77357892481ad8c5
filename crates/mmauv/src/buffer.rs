//! What the plots of a run need, in bounded memory: a recorder that keeps every sample of a
//! short run and, past [`PlotBuffer::CAPACITY`] samples, merges neighbouring samples into
//! buckets that keep each signal's least and greatest value (min-max decimation), so that a
//! million-step run still shows its peaks and its bands.

use std::collections::VecDeque;

use crate::scenario::SimulationSettings;
use crate::sim::{Recorder, Sample};

/// The time-series channels the run plots draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channel {
    /// `x - x_d`, m.
    Ex,
    /// `y - y_d`, m.
    Ey,
    /// `e1`, m.
    E1,
    /// `e2`, m.
    E2,
    /// `s`, m.
    S,
    /// `s_c`, m (NaN without a commanded offset).
    Sc,
    /// Applied thrust `F`, N.
    F,
}

const CHANNELS: usize = 7;

impl Channel {
    fn value(self, s: &Sample) -> f64 {
        match self {
            Channel::Ex => s.inertial_error()[0],
            Channel::Ey => s.inertial_error()[1],
            Channel::E1 => s.e_q[0],
            Channel::E2 => s.e_q[1],
            Channel::S => s.state.s,
            Channel::Sc => s.command.offset.map_or(f64::NAN, |o| o.s_c),
            Channel::F => s.applied.thrust,
        }
    }

    const ALL: [Channel; CHANNELS] = [
        Channel::Ex,
        Channel::Ey,
        Channel::E1,
        Channel::E2,
        Channel::S,
        Channel::Sc,
        Channel::F,
    ];
}

/// A bucket of consecutive samples of one channel: its first time and the times and values of
/// its least and greatest value.
#[derive(Clone, Copy, Debug)]
struct Bucket {
    lo: (f64, f64),
    hi: (f64, f64),
}

impl Bucket {
    fn new(t: f64, v: f64) -> Self {
        Bucket {
            lo: (t, v),
            hi: (t, v),
        }
    }

    fn merge(self, later: Bucket) -> Bucket {
        // NaN never wins a comparison, so a NaN bucket is replaced by any finite one.
        let lo = if later.lo.1 < self.lo.1 || self.lo.1.is_nan() {
            later.lo
        } else {
            self.lo
        };
        let hi = if later.hi.1 > self.hi.1 || self.hi.1.is_nan() {
            later.hi
        } else {
            self.hi
        };
        Bucket { lo, hi }
    }
}

/// The bounded recorder of a run's plotted signals.
#[derive(Clone, Debug)]
pub struct PlotBuffer {
    /// Samples per bucket: 1 until the buffer first fills, then doubling.
    stride: usize,
    /// Samples in the bucket being filled.
    filling: usize,
    channels: [Vec<Bucket>; CHANNELS],
    /// Path points `(x, y)` and `(x_d, y_d)`, one per bucket (the first sample of each).
    path: Vec<[f64; 4]>,
    samples: usize,
    /// The last `tail_len` samples at full resolution: `t` and every channel.
    tail: VecDeque<(f64, [f64; CHANNELS])>,
    tail_len: usize,
}

impl Default for PlotBuffer {
    /// A buffer without a zoom window.
    fn default() -> Self {
        PlotBuffer::with_tail(0)
    }
}

impl PlotBuffer {
    /// The most buckets kept per channel (twice as many points are drawn at most).
    pub const CAPACITY: usize = 1 << 15;

    /// A buffer that also keeps the last `tail_len` samples (at most [`Self::CAPACITY`]) at
    /// full resolution, for a zoomed panel.
    pub fn with_tail(tail_len: usize) -> Self {
        let tail_len = tail_len.min(Self::CAPACITY);
        PlotBuffer {
            stride: 1,
            filling: 0,
            channels: Default::default(),
            path: Vec::new(),
            samples: 0,
            tail: VecDeque::with_capacity(tail_len),
            tail_len,
        }
    }

    /// The points of `channel` in the zoom window, every sample: the last samples recorded,
    /// as many as the buffer was made to keep.
    pub fn tail_points(&self, channel: Channel) -> Vec<(f64, f64)> {
        self.tail
            .iter()
            .map(|(t, v)| (*t, v[channel as usize]))
            .collect()
    }

    /// The buffer of a run with `settings`: a zoom window of the last [`Self::ZOOM_SECONDS`].
    pub fn for_run(settings: &SimulationSettings) -> Self {
        // One sample per control period and one at the window's start.
        Self::with_tail((Self::ZOOM_SECONDS / settings.control_period).round() as usize + 1)
    }

    /// The span of a run's zoomed panels, s.
    pub const ZOOM_SECONDS: f64 = 10.0;

    /// True when the zoom window is a small part of the run (under a fifth of its samples), so
    /// that a zoomed panel shows something the full panel cannot.
    pub fn tail_is_detail(&self) -> bool {
        self.tail_len > 0 && self.samples >= 5 * self.tail_len
    }

    /// Samples recorded.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Samples per bucket (1: every sample is kept).
    pub fn stride(&self) -> usize {
        self.stride
    }

    /// The points of `channel` to draw, in time order: every sample while the stride is 1,
    /// else each bucket's least and greatest value in the order they occurred.
    pub fn points(&self, channel: Channel) -> Vec<(f64, f64)> {
        let buckets = &self.channels[channel as usize];
        let mut out = Vec::with_capacity(2 * buckets.len());
        for b in buckets {
            if b.lo.0 == b.hi.0 {
                out.push(b.lo);
            } else if b.lo.0 < b.hi.0 {
                out.extend([b.lo, b.hi]);
            } else {
                out.extend([b.hi, b.lo]);
            }
        }
        out
    }

    /// The vehicle's path `(x, y)`.
    pub fn path(&self) -> Vec<(f64, f64)> {
        self.path.iter().map(|p| (p[0], p[1])).collect()
    }

    /// The desired path `(x_d, y_d)`.
    pub fn desired_path(&self) -> Vec<(f64, f64)> {
        self.path.iter().map(|p| (p[2], p[3])).collect()
    }

    /// True when some sample had a commanded offset.
    pub fn has_offset(&self) -> bool {
        self.channels[Channel::Sc as usize]
            .iter()
            .any(|b| !b.lo.1.is_nan())
    }

    /// Halves the number of buckets by merging neighbours, doubling the stride.
    fn compact(&mut self) {
        for buckets in &mut self.channels {
            let merged: Vec<Bucket> = buckets
                .chunks(2)
                .map(|pair| match pair {
                    [a, b] => a.merge(*b),
                    [a] => *a,
                    _ => unreachable!("chunks of two"),
                })
                .collect();
            *buckets = merged;
        }
        self.path = self.path.iter().step_by(2).copied().collect();
        self.stride *= 2;
    }
}

impl Recorder for PlotBuffer {
    fn record(&mut self, sample: &Sample) {
        self.samples += 1;
        let t = sample.t;
        if self.tail_len > 0 {
            if self.tail.len() == self.tail_len {
                self.tail.pop_front();
            }
            self.tail
                .push_back((t, Channel::ALL.map(|c| c.value(sample))));
        }
        if self.filling == 0 {
            if self.path.len() == Self::CAPACITY {
                self.compact();
            }
            for (c, buckets) in Channel::ALL.iter().zip(&mut self.channels) {
                buckets.push(Bucket::new(t, c.value(sample)));
            }
            let q = sample.reference.q;
            self.path.push([sample.state.x, sample.state.y, q[0], q[1]]);
        } else {
            for (c, buckets) in Channel::ALL.iter().zip(&mut self.channels) {
                let last = buckets.last_mut().expect("a bucket is being filled");
                *last = last.merge(Bucket::new(t, c.value(sample)));
            }
        }
        self.filling += 1;
        if self.filling == self.stride {
            self.filling = 0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mmauv_core::{Command, PlantInput, RefSample, SlotContact, State};

    fn sample(t: f64, s: f64) -> Sample<'static> {
        Sample {
            t,
            state: State {
                s,
                x: t,
                ..State::default()
            },
            reference: RefSample::default(),
            e_q: [0.0; 2],
            command: Command::default(),
            applied: PlantInput::default(),
            contact: SlotContact::Free,
            contacts: 0,
            signals: &[],
        }
    }

    #[test]
    fn a_short_run_keeps_every_sample() {
        let mut b = PlotBuffer::default();
        for i in 0..1000 {
            b.record(&sample(i as f64, (i as f64).sin()));
        }
        let p = b.points(Channel::S);
        assert_eq!(p.len(), 1000);
        assert_eq!(p[10], (10.0, 10f64.sin()));
        assert_eq!(b.stride(), 1);
        assert!(!b.has_offset());
    }

    #[test]
    fn a_long_run_is_bounded_and_keeps_its_extremes() {
        let mut b = PlotBuffer::default();
        let n = 5 * PlotBuffer::CAPACITY + 17;
        // A fast oscillation with one spike: decimation by stride would lose the spike.
        for i in 0..n {
            let v = if i == 123_457 {
                9.0
            } else {
                (i as f64 * 2.1).sin()
            };
            b.record(&sample(i as f64, v));
        }
        let p = b.points(Channel::S);
        assert!(p.len() <= 2 * PlotBuffer::CAPACITY, "{} points", p.len());
        assert!(b.stride() >= 8);
        assert!(p.iter().any(|&(t, v)| t == 123_457.0 && v == 9.0));
        let lo = p.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
        assert!(lo < -0.999, "the band's floor {lo}");
        assert!(
            p.windows(2).all(|w| w[0].0 < w[1].0),
            "points in time order"
        );
        assert_eq!(b.samples(), n);
        assert!(b.path().len() <= PlotBuffer::CAPACITY);
    }

    #[test]
    fn the_tail_keeps_the_last_samples_at_full_resolution() {
        let mut b = PlotBuffer::with_tail(100);
        for i in 0..499 {
            b.record(&sample(i as f64, 2.0 * i as f64));
        }
        assert!(!b.tail_is_detail(), "499 samples, a window of 100");
        b.record(&sample(499.0, 998.0));
        assert!(b.tail_is_detail());
        let tail = b.tail_points(Channel::S);
        let expected: Vec<(f64, f64)> = (400..500).map(|i| (i as f64, 2.0 * i as f64)).collect();
        assert_eq!(tail, expected);
        assert!(PlotBuffer::default().tail_points(Channel::S).is_empty());
    }
}
