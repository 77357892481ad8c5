//! Sampled controllers and the parts they share.
//!
//! A [`Controller`] is asked for a [`Command`] once per control sample, from the measured state
//! and the reference at that instant; the command is then held over the control period
//! (`docs/model.md` §7). It is never evaluated inside the plant's right-hand side.
//!
//! - [`Command`] is controller-neutral: the thrust demand, the servo command, and the commanded
//!   point-mass offset for controllers that have one.
//! - [`PointMassServo`]: the point-mass positioning law of Section 3 (eqs. (20)-(23)), the part
//!   every controller that commands an offset `s_c` reuses.
//! - [`Backstepping`]: the tracking controller of Section 2 on that servo.
//! - [`Pid`]: a cascaded PID baseline (speed PI on thrust; depth to pitch to offset), on the
//!   same servo; the errors are taken in the reference's path frame ([`PathErrors`]).
//! - [`Lqr`]: a linear-quadratic regulator on the model linearised about straight-line
//!   tracking in the path frame, gain-scheduled on the path's angle and speed, its Riccati
//!   equation solved by doubling ([`riccati`]), on the same servo.
//! - [`OpenLoop`]: prescribed `F(t)` and `w1c(t)`, to validate the plant against recorded data.
//!
//! Each controller publishes its internal signals by name ([`Signal`], read with
//! [`Controller::read_signals`]) and counts what it wants counted over a run
//! ([`Controller::counters`]); time series, metrics and plots take them from there without
//! knowing the controller.

mod backstepping;
mod lqr;
mod open_loop;
pub mod path;
mod pid;
pub mod riccati;
pub mod servo;

pub use backstepping::{
    AlphaDotMode, Backstepping, BacksteppingGains, BacksteppingLaw, GainError, TrackingSignals,
};
pub use lqr::{Lqr, LqrLaw, LqrSignals, NU as LQR_INPUTS, NX as LQR_STATES};
pub use lqr::{
    LqrDesign, LqrWeights, Schedule as LqrSchedule, design as lqr_design, discretise, linear_model,
};
pub use open_loop::{InputSchedule, OpenLoop};
pub use path::PathErrors;
pub use pid::{Pid, PidGains, PidIntegrators, PidLaw, PidSignals};
pub use servo::{PointMassServo, ServoCommand, ServoContext, ServoGains, ServoLaw};

use crate::{PitchTrig, RefSample, State};

/// What a controller asks of the actuators for the coming control period.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Command {
    /// Thrust demand `F`, N, before the thruster's saturation (the plant applies
    /// `sat(F)` on `[f_min, f_max]`).
    pub thrust: f64,
    /// Servo command `w1c` of eq. (21), N.
    pub w1c: f64,
    /// The commanded point-mass offset, for controllers that command one.
    pub offset: Option<Offset>,
}

/// A commanded point-mass offset.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Offset {
    /// The offset the controller asked for before the slot's limits, m.
    pub demand: f64,
    /// The commanded offset `s_c`, saturated to the slot `[-l/2, l/2]` (Remark 1), m.
    pub s_c: f64,
}

impl Offset {
    /// True when the demand was outside the slot.
    #[inline]
    pub fn saturated(&self) -> bool {
        self.s_c != self.demand
    }
}

/// A named quantity a controller publishes: a signal sampled at every command, or a counter
/// over a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Signal {
    /// Name, as in the `timeseries.csv` header or `summary.json`.
    pub name: &'static str,
    /// SI unit (`"-"` for pure numbers, `"samples"` for counts).
    pub unit: &'static str,
    /// What it is, with the equation it comes from.
    pub description: &'static str,
}

/// A sampled controller.
pub trait Controller {
    /// The command for the control period starting at `t` (s), from the measured `state` and
    /// the reference sampled at `t`.
    fn command(&mut self, t: f64, state: &State, reference: &RefSample) -> Command;

    /// [`Controller::command`] with `sin` and `cos` of the pitch angle in `trig` (the simulation
    /// computes them once per sample, since it needs them too; [`PitchTrig::at`] gives them for
    /// `state.theta`). The default ignores `trig`; a law that rotates by the pitch angle uses it
    /// instead of computing them again. The command is [`Controller::command`]'s.
    #[inline]
    fn command_at(
        &mut self,
        t: f64,
        state: &State,
        reference: &RefSample,
        trig: &PitchTrig,
    ) -> Command {
        let _ = trig;
        self.command(t, state, reference)
    }

    /// The signals this controller publishes at each command, in the order
    /// [`Controller::read_signals`] writes them.
    fn signals(&self) -> &'static [Signal] {
        &[]
    }

    /// Writes the values of [`Controller::signals`] at the last command into `out` (of the
    /// same length). Called only when something records them, so that the values may be
    /// derived here rather than in the hot path.
    fn read_signals(&self, _out: &mut [f64]) {}

    /// The counters this controller keeps over a run (for example of samples at which a guard
    /// acted), in the order [`Controller::read_counters`] writes them.
    fn counters(&self) -> &'static [Signal] {
        &[]
    }

    /// Writes the counts of [`Controller::counters`] so far into `out` (of the same length).
    fn read_counters(&self, _out: &mut [u64]) {}
}

impl<C: Controller + ?Sized> Controller for &mut C {
    #[inline]
    fn command(&mut self, t: f64, state: &State, reference: &RefSample) -> Command {
        (**self).command(t, state, reference)
    }
    #[inline]
    fn command_at(
        &mut self,
        t: f64,
        state: &State,
        reference: &RefSample,
        trig: &PitchTrig,
    ) -> Command {
        (**self).command_at(t, state, reference, trig)
    }
    fn signals(&self) -> &'static [Signal] {
        (**self).signals()
    }
    fn read_signals(&self, out: &mut [f64]) {
        (**self).read_signals(out)
    }
    fn counters(&self) -> &'static [Signal] {
        (**self).counters()
    }
    fn read_counters(&self, out: &mut [u64]) {
        (**self).read_counters(out)
    }
}

pub use crate::real::saturate;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saturation_is_the_function_of_remark_1() {
        assert_eq!(saturate(-1.0, 0.0, 500.0), 0.0);
        assert_eq!(saturate(42.0, 0.0, 500.0), 42.0);
        assert_eq!(saturate(501.0, 0.0, 500.0), 500.0);
        assert!(saturate(f64::NAN, 0.0, 1.0).is_nan());
    }

    #[test]
    fn an_offset_is_saturated_when_its_demand_was_outside_the_slot() {
        let inside = Offset {
            demand: 0.05,
            s_c: 0.05,
        };
        let outside = Offset {
            demand: 0.3,
            s_c: 0.1,
        };
        assert!(!inside.saturated());
        assert!(outside.saturated());
    }
}
