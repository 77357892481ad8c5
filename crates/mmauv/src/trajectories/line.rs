//! `trajectory.kind = "line"` and `"sine"`: a straight line, and a depth oscillation around one
//! ([`mmauv_core::reference::Line`], [`mmauv_core::reference::Sine`]).

use std::any::Any;
use std::sync::Arc;

use mmauv_core::Reference;
use mmauv_core::reference::{Line, Sine};
use toml::Table;

use super::{TrajectoryKind, TrajectorySpec};
use crate::input::ReadContext;
use crate::input::reader::{Diagnostics, Rule, Section};
use crate::input::write::{float, table};

/// The `line` kind.
pub struct LineKind;
/// The `sine` kind.
pub struct SineKind;

/// The `line` kind, for [`super::KINDS`].
pub const LINE: LineKind = LineKind;
/// The `sine` kind, for [`super::KINDS`].
pub const SINE: SineKind = SineKind;

fn read_line(sec: &mut Section, d: &mut Diagnostics) -> Line {
    let (length, speed) = ("a position, m", "a velocity, m/s");
    Line {
        x0: sec.num(d, "x0", Some(0.0), Rule::Finite, length),
        y0: sec.num(d, "y0", Some(0.0), Rule::Finite, length),
        vx: sec.num(d, "vx", None, Rule::Finite, speed),
        vy: sec.num(d, "vy", None, Rule::Finite, speed),
    }
}

fn write_line(t: &mut Table, line: &Line) {
    let Line { x0, y0, vx, vy } = *line;
    t.extend(table([
        ("x0", float(x0)),
        ("y0", float(y0)),
        ("vx", float(vx)),
        ("vy", float(vy)),
    ]));
}

impl TrajectoryKind for LineKind {
    fn name(&self) -> &'static str {
        "line"
    }

    fn description(&self) -> &'static str {
        "a straight line q_d = [x0 + vx t, y0 + vy t]"
    }

    fn read(
        &self,
        sec: &mut Section,
        _cx: &ReadContext,
        d: &mut Diagnostics,
    ) -> Arc<dyn TrajectorySpec> {
        Arc::new(read_line(sec, d))
    }
}

impl TrajectorySpec for Line {
    fn kind(&self) -> &'static str {
        LINE.name()
    }

    fn write(&self, t: &mut Table) {
        write_line(t, self);
    }

    fn build(&self) -> Box<dyn Reference + Send> {
        Box::new(*self)
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}

impl TrajectoryKind for SineKind {
    fn name(&self) -> &'static str {
        "sine"
    }

    fn description(&self) -> &'static str {
        "a line with y_d += amplitude sin(omega t + phase)"
    }

    fn read(
        &self,
        sec: &mut Section,
        _cx: &ReadContext,
        d: &mut Diagnostics,
    ) -> Arc<dyn TrajectorySpec> {
        Arc::new(Sine {
            line: read_line(sec, d),
            amplitude: sec.num(d, "amplitude", None, Rule::Finite, "an amplitude, m"),
            omega: sec.num(
                d,
                "omega",
                None,
                Rule::NonNegative,
                "an angular frequency, rad/s",
            ),
            phase: sec.num(d, "phase", Some(0.0), Rule::Finite, "a phase, rad"),
        })
    }
}

impl TrajectorySpec for Sine {
    fn kind(&self) -> &'static str {
        SINE.name()
    }

    fn write(&self, t: &mut Table) {
        let Sine {
            line,
            amplitude,
            omega,
            phase,
        } = self;
        write_line(t, line);
        t.extend(table([
            ("amplitude", float(*amplitude)),
            ("omega", float(*omega)),
            ("phase", float(*phase)),
        ]));
    }

    fn build(&self) -> Box<dyn Reference + Send> {
        Box::new(*self)
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}
