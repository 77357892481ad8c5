//! `controller.kind = "open-loop"`: prescribed inputs `F(t)`, `w1c(t)`, constant or from a table
//! ([`mmauv_core::OpenLoop`]), sampled and held like a feedback controller: how a user checks
//! the plant model against recorded vehicle data.

use std::any::Any;
use std::sync::Arc;

use mmauv_core::control::InputSchedule;
use mmauv_core::{Command, Controller, OpenLoop, RefSample, Signal, State};
use toml::Table;

use super::{ControllerKind, ControllerSpec};
use crate::base::{Setup, SetupError};
use crate::input::ReadContext;
use crate::input::reader::{self, Diagnostics, Key, Rule, Section};
use crate::input::tables;
use crate::input::write::{float, rows};

/// Prescribed inputs.
#[derive(Clone, Debug, PartialEq)]
pub enum OpenLoopSpec {
    /// Constant `F`, N, and `w1c`, N.
    Constant {
        /// Thrust demand, N.
        thrust: f64,
        /// Servo command, N.
        w1c: f64,
    },
    /// Rows `[t, F, w1c]`.
    Table(Vec<[f64; 3]>),
}

/// The kind.
pub struct Kind;

/// The kind, for [`super::KINDS`].
pub const KIND: Kind = Kind;

const F: Key = Key::new("F", "a thrust demand, N (or give `inputs`)");
const W1C: Key = Key::new("w1c", "a servo command, N");

impl ControllerKind for Kind {
    fn name(&self) -> &'static str {
        "open-loop"
    }

    fn description(&self) -> &'static str {
        "prescribed thrust and servo command, constant or from a table"
    }

    fn meaning(&self, key: &str) -> Option<&'static str> {
        reader::meaning(&[F, W1C], key)
    }

    fn closed_loop(&self) -> bool {
        false
    }

    fn read(
        &self,
        sec: &mut Section,
        cx: &ReadContext,
        d: &mut Diagnostics,
    ) -> Arc<dyn ControllerSpec> {
        let path = sec.key_path("inputs");
        if sec.has("inputs") {
            if sec.has("F") || sec.has("w1c") {
                d.error(
                    &path,
                    "give either `inputs` (a table or CSV file) or the constants `F` and `w1c`, not both",
                );
            }
            let rows = tables::read_rows(sec, d, "inputs", ["t", "F", "w1c"], 1, cx.base);
            // Mark the constants as known so that they are not also reported as unknown.
            sec.get("F");
            sec.get("w1c");
            Arc::new(OpenLoopSpec::Table(rows.unwrap_or_default()))
        } else {
            sec.get("inputs");
            Arc::new(OpenLoopSpec::Constant {
                thrust: sec.number(d, F, None, Rule::Finite),
                w1c: sec.number(d, W1C, Some(0.0), Rule::Finite),
            })
        }
    }
}

impl ControllerSpec for OpenLoopSpec {
    fn kind(&self) -> &'static str {
        KIND.name()
    }

    fn write(&self, t: &mut Table) {
        match self {
            OpenLoopSpec::Constant { thrust, w1c } => {
                t.insert("F".into(), float(*thrust));
                t.insert("w1c".into(), float(*w1c));
            }
            OpenLoopSpec::Table(table) => {
                t.insert("inputs".into(), rows(table));
            }
        }
    }

    fn build(&self, _s: &Setup) -> Result<Box<dyn Controller + Send>, SetupError> {
        Ok(Box::new(Playback {
            spec: self.clone(),
            last_thrust: f64::NAN,
        }))
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}

/// [`OpenLoop`] over inputs it owns.
struct Playback {
    spec: OpenLoopSpec,
    last_thrust: f64,
}

impl Controller for Playback {
    fn command(&mut self, t: f64, state: &State, reference: &RefSample) -> Command {
        let schedule = match &self.spec {
            OpenLoopSpec::Constant { thrust, w1c } => InputSchedule::Constant {
                thrust: *thrust,
                w1c: *w1c,
            },
            OpenLoopSpec::Table(rows) => InputSchedule::Table(rows),
        };
        let command = OpenLoop::new(schedule).command(t, state, reference);
        self.last_thrust = command.thrust;
        command
    }

    fn signals(&self) -> &'static [Signal] {
        OpenLoop::SIGNALS
    }

    fn read_signals(&self, out: &mut [f64]) {
        out[0] = self.last_thrust;
    }
}
