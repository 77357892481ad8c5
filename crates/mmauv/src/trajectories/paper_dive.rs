//! `trajectory.kind = "paper-dive"`: the path of Section 4 ([`mmauv_core::reference::PaperDive`],
//! read as in `docs/model.md` §8), the default.

use std::any::Any;
use std::sync::Arc;

use mmauv_core::reference::PaperDive;
use mmauv_core::{AnyPath, Reference};
use toml::Table;

use super::{TrajectoryKind, TrajectorySpec};
use crate::input::ReadContext;
use crate::input::reader::{self, Diagnostics, Key, Rule, Section};
use crate::input::write::float;

/// The kind.
pub struct Kind;

/// The kind, for [`super::KINDS`].
pub const KIND: Kind = Kind;

const X0: Key = Key::new("x0", "a position, m");
const SPEED: Key = Key::new("speed", "a velocity, m/s");
const Y0: Key = Key::new("y0", "a position, m");
const AMPLITUDE: Key = Key::new("amplitude", "an amplitude, m");
const OMEGA: Key = Key::new("omega", "an angular frequency, rad/s");
const T_START: Key = Key::new("t_start", "a time, s");

impl TrajectoryKind for Kind {
    fn name(&self) -> &'static str {
        "paper-dive"
    }

    fn description(&self) -> &'static str {
        "the dive of Section 4: x_d = x0 + speed t, a smooth 2 a deep dive starting at t_start"
    }

    fn meaning(&self, key: &str) -> Option<&'static str> {
        reader::meaning(&[X0, SPEED, Y0, AMPLITUDE, OMEGA, T_START], key)
    }

    fn read(
        &self,
        sec: &mut Section,
        _cx: &ReadContext,
        d: &mut Diagnostics,
    ) -> Arc<dyn TrajectorySpec> {
        let p = PaperDive::default();
        Arc::new(PaperDive {
            x0: sec.number(d, X0, Some(p.x0), Rule::Finite),
            speed: sec.number(d, SPEED, Some(p.speed), Rule::Finite),
            y0: sec.number(d, Y0, Some(p.y0), Rule::Finite),
            amplitude: sec.number(d, AMPLITUDE, Some(p.amplitude), Rule::Finite),
            omega: sec.number(d, OMEGA, Some(p.omega), Rule::Positive),
            t_start: sec.number(d, T_START, Some(p.t_start), Rule::Finite),
        })
    }
}

impl TrajectorySpec for PaperDive {
    fn kind(&self) -> &'static str {
        KIND.name()
    }

    fn write(&self, t: &mut Table) {
        let PaperDive {
            x0,
            speed,
            y0,
            amplitude,
            omega,
            t_start,
        } = *self;
        t.extend(crate::input::write::table([
            ("x0", float(x0)),
            ("speed", float(speed)),
            ("y0", float(y0)),
            ("amplitude", float(amplitude)),
            ("omega", float(omega)),
            ("t_start", float(t_start)),
        ]));
    }

    fn build(&self) -> Box<dyn Reference + Send> {
        Box::new(*self)
    }

    fn lanes(&self) -> Option<AnyPath> {
        Some(AnyPath::Dive(*self))
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}
