//! The columns of a run's time series (`timeseries.csv`, the Python arrays), defined once.
//!
//! Every run has the same leading columns, whatever its controller:
//! `t`, the nine states, `x_d`, `y_d`, `ex`, `ey`, `e1`, `e2`, `F`, `s_c`, `w1c`. Then come the
//! controller's own signals in its order (backstepping: `V3, F_cmd, s_raw, z2_1, z2_2, z3,
//! alpha, alpha_dot, A, w1d`), then `at_stop` and `contacts` (impacts so far). Columns added
//! later go at the end.

use mmauv_core::{Signal, State};

use crate::sim::{Recorder, RunInfo, Sample};

/// Where a column's value comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// The sample's time.
    Time,
    /// State `i` of [`State::NAMES`].
    State(usize),
    /// Component `i` of the reference `q_d`.
    Reference(usize),
    /// Component `i` of the inertial error `q - q_d`.
    Inertial(usize),
    /// Component `i` of the body-frame error `e_q`.
    Body(usize),
    /// The applied thrust.
    Thrust,
    /// The commanded offset `s_c` (empty for controllers without one).
    Offset,
    /// The servo command as applied.
    ServoCommand,
    /// The controller's signal `i`.
    Signal(usize),
    /// `+1`/`-1` while the mass rests at the upper/lower end of its slot, else 0.
    AtStop,
    /// Impacts on the ends of the slot so far.
    Contacts,
}

/// One column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Column {
    /// Header name.
    pub name: &'static str,
    /// SI unit.
    pub unit: &'static str,
    /// Where the value comes from.
    pub source: Source,
}

const STATE_UNITS: [&str; 9] = ["m", "m", "rad", "m/s", "m/s", "rad/s", "m", "m/s", "N"];

/// The columns of a run whose controller publishes `signals`.
pub fn columns(signals: &[Signal]) -> Vec<Column> {
    let c = |name, unit, source| Column { name, unit, source };
    let mut out = vec![c("t", "s", Source::Time)];
    for (i, name) in State::NAMES.iter().enumerate() {
        out.push(c(name, STATE_UNITS[i], Source::State(i)));
    }
    out.extend([
        c("x_d", "m", Source::Reference(0)),
        c("y_d", "m", Source::Reference(1)),
        c("ex", "m", Source::Inertial(0)),
        c("ey", "m", Source::Inertial(1)),
        c("e1", "m", Source::Body(0)),
        c("e2", "m", Source::Body(1)),
        c("F", "N", Source::Thrust),
        c("s_c", "m", Source::Offset),
        c("w1c", "N", Source::ServoCommand),
    ]);
    for (i, s) in signals.iter().enumerate() {
        out.push(c(s.name, s.unit, Source::Signal(i)));
    }
    out.push(c("at_stop", "-", Source::AtStop));
    out.push(c("contacts", "-", Source::Contacts));
    out
}

impl Column {
    /// The column's value at `s`, `None` where it does not apply.
    #[inline]
    pub fn value(&self, s: &Sample) -> Option<f64> {
        Some(match self.source {
            Source::Time => s.t,
            Source::State(i) => s.state.to_array()[i],
            Source::Reference(i) => s.reference.q[i],
            Source::Inertial(i) => s.inertial_error()[i],
            Source::Body(i) => s.e_q[i],
            Source::Thrust => s.applied.thrust,
            Source::Offset => return s.command.offset.map(|o| o.s_c),
            Source::ServoCommand => s.applied.w1c,
            Source::Signal(i) => return s.signals.get(i).copied(),
            Source::AtStop => s.contact.sign(),
            Source::Contacts => s.contacts as f64,
        })
    }
}

/// A run's time series in memory, one `Vec` per column (NaN where a column does not apply):
/// what tests, benchmarks and the Python module read. Runs on disk stream their CSV instead
/// ([`crate::output::CsvWriter`]).
#[derive(Clone, Debug, Default)]
pub struct TimeSeries {
    columns: Vec<Column>,
    data: Vec<Vec<f64>>,
}

impl TimeSeries {
    /// The column names, in order.
    pub fn names(&self) -> Vec<&'static str> {
        self.columns.iter().map(|c| c.name).collect()
    }

    /// The columns.
    pub fn columns(&self) -> &[Column] {
        &self.columns
    }

    /// The values of the column called `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        let k = self.columns.iter().position(|c| c.name == name)?;
        Some(&self.data[k])
    }

    /// Every column's values, in the order of [`TimeSeries::columns`].
    pub fn data(&self) -> &[Vec<f64>] {
        &self.data
    }

    /// Moves the data out, one `Vec` per column.
    pub fn into_data(self) -> (Vec<Column>, Vec<Vec<f64>>) {
        (self.columns, self.data)
    }

    /// Rows recorded.
    pub fn len(&self) -> usize {
        self.data.first().map_or(0, Vec::len)
    }

    /// True before the first sample.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The value of column `name` at row `i`.
    pub fn at(&self, name: &str, i: usize) -> Option<f64> {
        self.column(name)?.get(i).copied()
    }
}

impl Recorder for TimeSeries {
    fn start(&mut self, run: &RunInfo) {
        self.columns = columns(run.signals);
        self.data = vec![Vec::with_capacity(run.samples); self.columns.len()];
    }

    fn wants_signals(&self) -> bool {
        true
    }

    fn record(&mut self, sample: &Sample) {
        for (c, v) in self.columns.iter().zip(&mut self.data) {
            v.push(c.value(sample).unwrap_or(f64::NAN));
        }
    }
}
