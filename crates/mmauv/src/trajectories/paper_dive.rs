//! `trajectory.kind = "paper-dive"`: the path of Section 4 ([`mmauv_core::reference::PaperDive`],
//! read as in `docs/model.md` §8), the default.

use std::any::Any;
use std::sync::Arc;

use mmauv_core::Reference;
use mmauv_core::reference::PaperDive;
use toml::Table;

use super::{TrajectoryKind, TrajectorySpec};
use crate::input::ReadContext;
use crate::input::reader::{Diagnostics, Rule, Section};
use crate::input::write::float;

/// The kind.
pub struct Kind;

/// The kind, for [`super::KINDS`].
pub const KIND: Kind = Kind;

impl TrajectoryKind for Kind {
    fn name(&self) -> &'static str {
        "paper-dive"
    }

    fn description(&self) -> &'static str {
        "the dive of Section 4: x_d = x0 + speed t, a smooth 2 a deep dive starting at t_start"
    }

    fn read(
        &self,
        sec: &mut Section,
        _cx: &ReadContext,
        d: &mut Diagnostics,
    ) -> Arc<dyn TrajectorySpec> {
        let p = PaperDive::default();
        let length = "a position, m";
        Arc::new(PaperDive {
            x0: sec.num(d, "x0", Some(p.x0), Rule::Finite, length),
            speed: sec.num(d, "speed", Some(p.speed), Rule::Finite, "a velocity, m/s"),
            y0: sec.num(d, "y0", Some(p.y0), Rule::Finite, length),
            amplitude: sec.num(
                d,
                "amplitude",
                Some(p.amplitude),
                Rule::Finite,
                "an amplitude, m",
            ),
            omega: sec.num(
                d,
                "omega",
                Some(p.omega),
                Rule::Positive,
                "an angular frequency, rad/s",
            ),
            t_start: sec.num(d, "t_start", Some(p.t_start), Rule::Finite, "a time, s"),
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

    fn lanes_reference(&self) -> Option<PaperDive> {
        Some(*self)
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}
