//! `trajectory.kind = "line"` and `"sine"`: a straight line, and a depth oscillation around one
//! ([`mmauv_core::reference::Line`], [`mmauv_core::reference::Sine`]).

use std::any::Any;
use std::sync::Arc;

use mmauv_core::reference::{Line, Sine};
use mmauv_core::{AnyPath, Reference};
use toml::Table;

use super::{TrajectoryKind, TrajectorySpec};
use crate::input::ReadContext;
use crate::input::reader::{self, Diagnostics, Key, Rule, Section};
use crate::input::write::{float, table};

/// The `line` kind.
pub struct LineKind;
/// The `sine` kind.
pub struct SineKind;

/// The `line` kind, for [`super::KINDS`].
pub const LINE: LineKind = LineKind;
/// The `sine` kind, for [`super::KINDS`].
pub const SINE: SineKind = SineKind;

const X0: Key = Key::new("x0", "a position, m");
const Y0: Key = Key::new("y0", "a position, m");
const VX: Key = Key::new("vx", "a velocity, m/s");
const VY: Key = Key::new("vy", "a velocity, m/s");
const LINE_KEYS: [Key; 4] = [X0, Y0, VX, VY];
const AMPLITUDE: Key = Key::new("amplitude", "an amplitude, m");
const OMEGA: Key = Key::new("omega", "an angular frequency, rad/s");
const PHASE: Key = Key::new("phase", "a phase, rad");

fn read_line(sec: &mut Section, d: &mut Diagnostics) -> Line {
    Line {
        x0: sec.number(d, X0, Some(0.0), Rule::Finite),
        y0: sec.number(d, Y0, Some(0.0), Rule::Finite),
        vx: sec.number(d, VX, None, Rule::Finite),
        vy: sec.number(d, VY, None, Rule::Finite),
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

    fn meaning(&self, key: &str) -> Option<&'static str> {
        reader::meaning(&LINE_KEYS, key)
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

    fn lanes(&self) -> Option<AnyPath> {
        Some(AnyPath::Line(*self))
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

    fn meaning(&self, key: &str) -> Option<&'static str> {
        reader::meaning(&LINE_KEYS, key)
            .or_else(|| reader::meaning(&[AMPLITUDE, OMEGA, PHASE], key))
    }

    fn read(
        &self,
        sec: &mut Section,
        _cx: &ReadContext,
        d: &mut Diagnostics,
    ) -> Arc<dyn TrajectorySpec> {
        Arc::new(Sine {
            line: read_line(sec, d),
            amplitude: sec.number(d, AMPLITUDE, None, Rule::Finite),
            omega: sec.number(d, OMEGA, None, Rule::NonNegative),
            phase: sec.number(d, PHASE, Some(0.0), Rule::Finite),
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

    fn lanes(&self) -> Option<AnyPath> {
        Some(AnyPath::Sine(*self))
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}
