//! What the report's viewer plays: synchronised rows of the columns it needs, kept in bounded
//! memory as the run goes ([`TrackRecorder`]), and written as the JSON arrays of `FORMAT.md`
//! ([`Track::columns_json`]).
//!
//! Decimation keeps whole rows (every `K`-th sample from the first, and the last one), so that
//! the columns stay synchronised: the viewer interpolates the state at any time from one row
//! pair. The stride `K` starts at 1 and doubles each time [`MAX_ROWS`] rows are kept, so a
//! run of any length, or one that diverges early, keeps between about half and all of
//! [`MAX_ROWS`] rows. A kept row's `at_stop` is the last non-zero `at_stop` of the samples it
//! stands for, so that a contact between kept rows stays visible; `contacts` is cumulative and
//! stays exact.

use std::sync::OnceLock;

use rayon::prelude::*;

use crate::sim::{Recorder, RunInfo, Sample};

/// The most rows a run keeps (a 1000 s run at the usual 0.1 s control period keeps every row).
pub const MAX_ROWS: usize = 10_001;

/// The columns kept, in the order they are written (`timeseries.csv`'s names).
pub const COLUMNS: [&str; 14] = [
    "t", "x", "y", "theta", "u", "s", "s_c", "F", "x_d", "y_d", "ex", "ey", "at_stop", "contacts",
];

const AT_STOP: usize = 12;

/// One kept sample: the values of [`COLUMNS`] (NaN where a column does not apply).
type Row = [f64; COLUMNS.len()];

fn row(s: &Sample) -> Row {
    let [ex, ey] = s.inertial_error();
    [
        s.t,
        s.state.x,
        s.state.y,
        s.state.theta,
        s.state.u,
        s.state.s,
        s.command.offset.map_or(f64::NAN, |o| o.s_c),
        s.applied.thrust,
        s.reference.q[0],
        s.reference.q[1],
        ex,
        ey,
        s.contact.sign(),
        s.contacts as f64,
    ]
}

/// A run's kept rows, in time order, each with its sample index.
#[derive(Clone, Debug, Default)]
pub struct Track {
    rows: Vec<(usize, Row)>,
    stride: usize,
    samples: usize,
    /// [`Track::columns_json`], written once: a campaign's page shows its kept runs' tracks as
    /// their own pages do.
    json: OnceLock<String>,
}

impl PartialEq for Track {
    /// The same rows, whether or not their JSON was written yet.
    fn eq(&self, other: &Self) -> bool {
        (&self.rows, self.stride, self.samples) == (&other.rows, other.stride, other.samples)
    }
}

impl Track {
    /// Rows kept.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// True when no sample was recorded.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Samples the rows stand for.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// One row kept in `stride` samples (1: every sample).
    pub fn stride(&self) -> usize {
        self.stride.max(1)
    }

    /// The values of column `name` (one of [`COLUMNS`]), one per kept row.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = COLUMNS.iter().position(|c| *c == name)?;
        Some(self.rows.iter().map(|(_, r)| r[k]).collect())
    }

    /// Doubles the stride until at most `max_rows` rows (at least 2) are kept: what a page with
    /// many runs does to stay small.
    pub fn decimate_to(&mut self, max_rows: usize) {
        let last = self.rows.last().map(|(i, _)| *i);
        while self.rows.len() > max_rows.max(2) {
            let (mut carry, stride) = (0.0, 2 * self.stride());
            compact(&mut self.rows, stride, last, &mut carry);
            self.stride = stride;
            self.json.take();
        }
    }

    /// `{"rows_in": N, "stride": K, "note": "..."}` when rows were dropped, else `None`.
    pub fn decimation_note(&self) -> Option<String> {
        (self.rows.len() < self.samples).then(|| {
            let (k, n) = (self.stride(), self.samples);
            format!("1 row in {k} kept, of {n} (and the last)")
        })
    }

    /// The columns as the JSON object of `FORMAT.md`: `{"t":[...],"x":[...],...}`, numbers
    /// rounded as it says (`t` to 1e-6 s, counts as integers, the others to 6 significant
    /// digits at the column's largest magnitude), non-finite values `null`.
    pub fn columns_json(&self) -> &str {
        self.json.get_or_init(|| self.write_columns_json())
    }

    /// Each column on its own rayon task (a run's 10,001 rows are several MB of JSON), joined
    /// in order.
    fn write_columns_json(&self) -> String {
        let columns: Vec<String> = COLUMNS
            .par_iter()
            .enumerate()
            .map(|(k, name)| {
                let mut out = String::with_capacity(self.rows.len() * 9 + 16);
                let mut buf = String::with_capacity(32);
                out.push('"');
                out.push_str(name);
                out.push_str("\":[");
                let d = decimals(name, self.rows.iter().map(|(_, r)| r[k]));
                for (j, (_, r)) in self.rows.iter().enumerate() {
                    if j > 0 {
                        out.push(',');
                    }
                    push_number(&mut out, &mut buf, r[k], d);
                }
                out.push(']');
                out
            })
            .collect();
        format!("{{{}}}", columns.join(","))
    }
}

/// Keeps the rows whose index is a multiple of `stride` (and `last`, the index of a final row
/// that is kept whatever its index), folding the `at_stop` of each dropped row into the next
/// kept row (unless that row has its own), or into `carry` when no kept row follows.
fn compact(rows: &mut Vec<(usize, Row)>, stride: usize, last: Option<usize>, carry: &mut f64) {
    let mut pending = 0.0;
    rows.retain_mut(|(i, r)| {
        if i.is_multiple_of(stride) || Some(*i) == last {
            if r[AT_STOP] == 0.0 {
                r[AT_STOP] = pending;
            }
            pending = 0.0;
            true
        } else {
            if r[AT_STOP] != 0.0 {
                pending = r[AT_STOP];
            }
            false
        }
    });
    if *carry == 0.0 {
        *carry = pending;
    }
}

/// Decimal places column `name` is written with: `FORMAT.md`'s `d = 5 - floor(log10(max |v|))`
/// clamped to 0..15 (0 for an all-zero column), 6 for `t`, 0 for the counts.
pub(crate) fn decimals(name: &str, values: impl Iterator<Item = f64>) -> usize {
    match name {
        "at_stop" | "contacts" => return 0,
        "t" => return 6,
        _ => {}
    }
    let peak = values
        .filter(|v| v.is_finite())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    if peak == 0.0 {
        return 0;
    }
    // floor(log10(peak)), exactly: libm's estimate corrected against the exact powers of ten
    // (the correctly rounded parse of "1eE"), so the result is the same on every platform.
    let mut e = libm::floor(libm::log10(peak)) as i32;
    let pow = |e: i32| format!("1e{e}").parse::<f64>().unwrap_or(f64::INFINITY);
    if pow(e) > peak {
        e -= 1;
    } else if pow(e + 1) <= peak {
        e += 1;
    }
    (5 - e).clamp(0, 15) as usize
}

/// Appends `v` with `d` decimals, in plain notation, trailing zeros and a trailing `.` removed,
/// `-0` as `0`; `null` when not finite. The digits are those of `format!("{v:.d$}")` (the exact
/// binary value rounded half to even, as Python's `f"{v:.{d}f}"` does), computed here from the
/// exact product `|v| 10^d` (an error-free product) for speed, with `format!` as the fallback.
pub(crate) fn push_number(out: &mut String, buf: &mut String, v: f64, d: usize) {
    use std::fmt::Write;
    if !v.is_finite() {
        out.push_str("null");
        return;
    }
    if let Some(n) = scaled(v.abs(), d) {
        push_fixed(out, v.is_sign_negative(), n, d);
        return;
    }
    buf.clear();
    // Writing to a String cannot fail.
    let _ = write!(buf, "{v:.d$}");
    let mut text = buf.as_str();
    if text.contains('.') {
        text = text.trim_end_matches('0').trim_end_matches('.');
    }
    if text == "-0" || text.is_empty() {
        text = "0";
    }
    out.push_str(text);
}

/// `a = hi + lo` with `hi` holding the upper 26 bits (Veltkamp's split).
fn split(a: f64) -> (f64, f64) {
    let c = 134_217_729.0 * a; // 2^27 + 1
    let hi = c - (c - a);
    (hi, a - hi)
}

/// `round_half_even(a 10^d)` exactly, for `a >= 0`, when it is below 2^52 (else `None`).
fn scaled(a: f64, d: usize) -> Option<u64> {
    const POW10: [f64; 16] = [
        1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
    ];
    let p = *POW10.get(d)?;
    let x = a * p;
    if x.is_nan() || x >= 4_503_599_627_370_496.0 || a > 1e290 {
        return None; // 2^52: beyond, the fallback (and no overflow in the split)
    }
    // Dekker's error-free product: a p = x + e exactly.
    let ((ah, al), (ph, pl)) = (split(a), split(p));
    let e = ((ah * ph - x) + ah * pl + al * ph) + al * pl;
    // floor(x) for 0 <= x < 2^52, without `f64::floor`'s library call on the x86-64 baseline.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let whole = x as u64;
    let f = whole as f64;
    // g - 1/2 is exact where it matters (g >= 1/4, or x >= 1 whose fraction is a multiple
    // of its ulp >= 2^-52); below 1/4 the sum is plainly under a half.
    let g = x - f;
    let half = g - 0.5;
    let up = if half > -e {
        true
    } else if half < -e {
        false
    } else {
        whole % 2 == 1
    };
    Some(whole + u64::from(up))
}

/// Appends the number `n 10^-d` (negative when `negative` and not 0), trailing zeros removed.
fn push_fixed(out: &mut String, negative: bool, mut n: u64, mut d: usize) {
    while d > 0 && n.is_multiple_of(10) {
        n /= 10;
        d -= 1;
    }
    if n == 0 {
        out.push('0');
        return;
    }
    if negative {
        out.push('-');
    }
    let mut buf = itoa::Buffer::new();
    let digits = buf.format(n);
    if d == 0 {
        out.push_str(digits);
    } else if digits.len() > d {
        let (int, frac) = digits.split_at(digits.len() - d);
        out.push_str(int);
        out.push('.');
        out.push_str(frac);
    } else {
        out.push_str("0.");
        out.extend(std::iter::repeat_n('0', d - digits.len()));
        out.push_str(digits);
    }
}

/// The recorder of a run's [`Track`]: bounded memory (at most [`MAX_ROWS`] rows of 14 numbers,
/// about 1.2 MB), whatever the run's length.
#[derive(Clone, Debug)]
pub struct TrackRecorder {
    rows: Vec<(usize, Row)>,
    capacity: usize,
    stride: usize,
    seen: usize,
    /// The last non-zero `at_stop` of the samples since the last kept row.
    since: f64,
    /// The latest sample when it was not kept (the run's last one is kept at the end).
    latest: Option<(usize, Row)>,
}

impl Default for TrackRecorder {
    fn default() -> Self {
        TrackRecorder::with_capacity(MAX_ROWS)
    }
}

impl TrackRecorder {
    /// A recorder keeping at most `rows` rows (at least 2).
    pub fn with_capacity(rows: usize) -> Self {
        TrackRecorder {
            rows: Vec::new(),
            capacity: rows.max(2),
            stride: 1,
            seen: 0,
            since: 0.0,
            latest: None,
        }
    }

    /// The rows kept, with the last sample.
    pub fn finish(mut self) -> Track {
        if let Some(latest) = self.latest.take() {
            let mut r = latest;
            r.1[AT_STOP] = self.since;
            self.rows.push(r);
        }
        let mut track = Track {
            rows: self.rows,
            stride: self.stride,
            samples: self.seen,
            json: OnceLock::new(),
        };
        track.decimate_to(self.capacity);
        track
    }
}

impl Recorder for TrackRecorder {
    fn start(&mut self, run: &RunInfo) {
        let capacity = self.capacity;
        *self = TrackRecorder::with_capacity(capacity);
        self.rows.reserve(run.samples.min(capacity));
    }

    fn record(&mut self, sample: &Sample) {
        let i = self.seen;
        self.seen += 1;
        let r = row(sample);
        if r[AT_STOP] != 0.0 {
            self.since = r[AT_STOP];
        }
        if i.is_multiple_of(self.stride) && self.rows.len() == self.capacity {
            compact(&mut self.rows, 2 * self.stride, None, &mut self.since);
            self.stride *= 2;
        }
        if i.is_multiple_of(self.stride) {
            let mut r = r;
            r[AT_STOP] = self.since;
            self.since = 0.0;
            self.rows.push((i, r));
            self.latest = None;
        } else {
            self.latest = Some((i, r));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mmauv_core::{Command, PlantInput, RefSample, SlotContact, State};

    fn sample(t: f64, stop: i8) -> Sample<'static> {
        Sample {
            t,
            state: State {
                x: t,
                ..State::default()
            },
            reference: RefSample::default(),
            e_q: [0.0; 2],
            command: Command::default(),
            applied: PlantInput::default(),
            contact: match stop {
                1 => SlotContact::Upper,
                -1 => SlotContact::Lower,
                _ => SlotContact::Free,
            },
            contacts: 0,
            signals: &[],
        }
    }

    fn record(n: usize, capacity: usize, stop: impl Fn(usize) -> i8) -> Track {
        let mut r = TrackRecorder::with_capacity(capacity);
        r.start(&RunInfo {
            signals: &[],
            samples: n,
        });
        for i in 0..n {
            r.record(&sample(i as f64, stop(i)));
        }
        r.finish()
    }

    /// What `make_report.py` keeps for stride `k`: every `k`-th row and the last; a kept
    /// row's `at_stop` the last non-zero one since the previous kept row.
    fn reference(n: usize, k: usize, stop: impl Fn(usize) -> i8) -> (Vec<f64>, Vec<f64>) {
        let mut keep: Vec<usize> = (0..n).step_by(k).collect();
        if *keep.last().unwrap() != n - 1 {
            keep.push(n - 1);
        }
        let mut prev = 0;
        let mut stops = Vec::new();
        for &i in &keep {
            let lo = if i == 0 { 0 } else { prev + 1 };
            let last = (lo..=i).rev().map(&stop).find(|s| *s != 0).unwrap_or(0);
            stops.push(last as f64);
            prev = i;
        }
        (keep.iter().map(|&i| i as f64).collect(), stops)
    }

    #[test]
    fn a_run_that_fits_keeps_every_row() {
        let t = record(MAX_ROWS, MAX_ROWS, |i| (i % 7 == 3) as i8);
        assert_eq!((t.len(), t.stride(), t.samples()), (MAX_ROWS, 1, MAX_ROWS));
        assert!(t.decimation_note().is_none());
        assert_eq!(t.column("t").unwrap()[1234], 1234.0);
    }

    #[test]
    fn a_long_run_keeps_every_kth_row_and_the_last_with_its_stops() {
        // A contact on a few isolated samples, which decimation must not lose.
        let stop = |i: usize| match i % 97 {
            5 => 1,
            50 => -1,
            _ => 0,
        };
        for (n, cap) in [
            (1000, 100),
            (1001, 100),
            (1234, 100),
            (99, 10),
            (100_003, 1000),
        ] {
            let t = record(n, cap, stop);
            assert!(t.len() <= cap && t.len() > cap / 2, "{n}: {} rows", t.len());
            let (times, stops) = reference(n, t.stride(), stop);
            assert_eq!(
                t.column("t").unwrap(),
                times,
                "{n} rows, stride {}",
                t.stride()
            );
            assert_eq!(t.column("at_stop").unwrap(), stops, "{n}");
            assert_eq!(
                t.column("x").unwrap(),
                times,
                "the columns stay synchronised"
            );
            assert_eq!(t.samples(), n);
            assert!(t.decimation_note().unwrap().contains(&format!("of {n}")));
        }
    }

    #[test]
    fn decimating_a_finished_track_is_decimating_it_as_it_goes() {
        let stop = |i: usize| (i % 13 == 4) as i8 - (i % 29 == 1) as i8;
        let mut big = record(5000, 5000, stop);
        // Its JSON written before it is decimated (and kept when there is nothing to drop).
        let full = big.columns_json().to_string();
        big.decimate_to(5000);
        assert_eq!(big.columns_json(), full);
        big.decimate_to(700);
        let small = record(5000, 700, stop);
        // (s_c is NaN here, so the rows are compared as written.)
        assert_eq!(big.columns_json(), small.columns_json());
        assert_eq!(
            (big.len(), big.stride(), big.samples()),
            (small.len(), small.stride(), small.samples())
        );
        assert_eq!(big.column("at_stop"), small.column("at_stop"));
    }

    /// The fast path gives `format!`'s digits: on ties, near-ties, every magnitude and sign.
    #[test]
    fn the_fast_path_writes_what_format_writes() {
        let slow = |v: f64, d: usize| {
            let s = format!("{v:.d$}");
            let s = if s.contains('.') {
                s.trim_end_matches('0').trim_end_matches('.').to_string()
            } else {
                s
            };
            if s == "-0" { "0".to_string() } else { s }
        };
        let mut values = vec![
            0.0, -0.0, 0.5, 1.5, 2.5, 0.125, 0.375, 1.125, 0.25, 1e-300, 4.0e15,
        ];
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        for _ in 0..20_000 {
            // xorshift: random bits, then values of every scale and a few exact ties
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let mantissa = (x >> 11) as f64 / (1u64 << 53) as f64;
            let exp = (x % 24) as i32 - 12;
            let v = (mantissa - 0.5) * 10f64.powi(exp);
            values.push(v);
            values.push((v * 64.0).round() / 64.0);
            values.push(f64::from_bits(x) % 1e20);
        }
        for v in values.into_iter().filter(|v| v.is_finite()) {
            for d in [0, 1, 3, 6, 9, 12, 15] {
                let (mut out, mut buf) = (String::new(), String::new());
                push_number(&mut out, &mut buf, v, d);
                assert_eq!(out, slow(v, d), "{v:e} with {d} decimals");
            }
        }
    }

    #[test]
    fn numbers_are_rounded_as_the_format_says() {
        let n = |v: f64, d| {
            let (mut out, mut buf) = (String::new(), String::new());
            push_number(&mut out, &mut buf, v, d);
            out
        };
        assert_eq!(n(300.40000000000003, 6), "300.4");
        assert_eq!(n(-0.0000001, 6), "0");
        assert_eq!(n(2.0, 4), "2");
        assert_eq!(n(f64::NAN, 3), "null");
        assert_eq!(n(-1.25e-3, 5), "-0.00125");
        let d = |v: &[f64]| decimals("x", v.iter().copied());
        assert_eq!(d(&[0.258, -0.1]), 6);
        assert_eq!(d(&[10.0]), 4);
        assert_eq!(d(&[9.999999]), 5);
        assert_eq!(d(&[0.1]), 6);
        assert_eq!(d(&[0.09999999999999999]), 7);
        assert_eq!(d(&[0.0, f64::NAN]), 0);
        assert_eq!(d(&[1e-30]), 15);
        assert_eq!(d(&[1e9]), 0);
        assert_eq!(decimals("t", [1e9].into_iter()), 6);
        assert_eq!(decimals("contacts", [0.5].into_iter()), 0);
    }
}
