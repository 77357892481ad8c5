//! Prescribed inputs: how a user validates the plant model against recorded vehicle data.

use crate::control::{Command, Controller, Signal};
use crate::{RefSample, State};

/// Where an open-loop controller takes its inputs from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum InputSchedule<'a> {
    /// The same inputs at every sample.
    Constant {
        /// Thrust demand `F`, N.
        thrust: f64,
        /// Servo command `w1c`, N.
        w1c: f64,
    },
    /// Rows `[t, F, w1c]` with strictly increasing `t` (at least one row), interpolated
    /// linearly in `t` and clamped to the first or last row outside the table.
    Table(&'a [[f64; 3]]),
}

impl InputSchedule<'_> {
    /// `(F, w1c)` at time `t`.
    pub fn at(&self, t: f64) -> (f64, f64) {
        match *self {
            InputSchedule::Constant { thrust, w1c } => (thrust, w1c),
            InputSchedule::Table(rows) => {
                // The first row with time greater than t.
                let i = rows.partition_point(|row| row[0] <= t);
                if i == 0 {
                    (rows[0][1], rows[0][2])
                } else if i == rows.len() {
                    let last = rows[rows.len() - 1];
                    (last[1], last[2])
                } else {
                    let (a, b) = (rows[i - 1], rows[i]);
                    let w = (t - a[0]) / (b[0] - a[0]);
                    (a[1] + w * (b[1] - a[1]), a[2] + w * (b[2] - a[2]))
                }
            }
        }
    }
}

/// Plays an [`InputSchedule`], sampled and held exactly like a feedback controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpenLoop<'a> {
    /// The inputs.
    pub schedule: InputSchedule<'a>,
    /// The thrust demand of the last command, N.
    last_thrust: f64,
}

impl<'a> OpenLoop<'a> {
    /// The signals it publishes ([`Controller::signals`]).
    pub const SIGNALS: &'static [Signal] = &SIGNALS;

    /// Plays `schedule`.
    pub fn new(schedule: InputSchedule<'a>) -> Self {
        OpenLoop {
            schedule,
            last_thrust: f64::NAN,
        }
    }
}

const SIGNALS: [Signal; 1] = [Signal {
    name: "F_cmd",
    unit: "N",
    description: "the scheduled thrust, before the thruster's limits",
}];

impl Controller for OpenLoop<'_> {
    #[inline]
    fn command(&mut self, t: f64, _state: &State, _reference: &RefSample) -> Command {
        let (thrust, w1c) = self.schedule.at(t);
        self.last_thrust = thrust;
        Command {
            thrust,
            w1c,
            offset: None,
        }
    }

    fn signals(&self) -> &'static [Signal] {
        &SIGNALS
    }

    fn read_signals(&self, out: &mut [f64]) {
        out[0] = self.last_thrust;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_interpolates_linearly_and_clamps_outside() {
        let rows = [[0.0, 10.0, 0.0], [10.0, 20.0, -1.0], [20.0, 20.0, 1.0]];
        let s = InputSchedule::Table(&rows);
        assert_eq!(s.at(-5.0), (10.0, 0.0));
        assert_eq!(s.at(0.0), (10.0, 0.0));
        assert_eq!(s.at(2.5), (12.5, -0.25));
        assert_eq!(s.at(10.0), (20.0, -1.0));
        assert_eq!(s.at(15.0), (20.0, 0.0));
        assert_eq!(s.at(20.0), (20.0, 1.0));
        assert_eq!(s.at(1e9), (20.0, 1.0));
    }

    #[test]
    fn a_single_row_table_is_constant() {
        let rows = [[5.0, 3.0, 2.0]];
        let s = InputSchedule::Table(&rows);
        assert_eq!(s.at(0.0), (3.0, 2.0));
        assert_eq!(s.at(9.0), (3.0, 2.0));
    }

    #[test]
    fn open_loop_commands_carry_no_offset_and_publish_their_thrust() {
        let mut c = OpenLoop::new(InputSchedule::Constant {
            thrust: 50.0,
            w1c: 0.5,
        });
        let cmd = c.command(1.0, &State::default(), &RefSample::default());
        assert_eq!((cmd.thrust, cmd.w1c), (50.0, 0.5));
        assert!(cmd.offset.is_none());
        let mut out = [0.0];
        c.read_signals(&mut out);
        assert_eq!(out, [50.0]);
        assert_eq!(c.signals()[0].name, "F_cmd");
    }
}
