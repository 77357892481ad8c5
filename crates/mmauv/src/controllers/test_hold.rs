//! A trivial controller that exists only in the tests, to show the controller seam: constant
//! thrust and a fixed offset held through the shared point-mass servo. Adding it took this file
//! and one registration line in `controllers/mod.rs` (plus its `mod` line).

use std::any::Any;
use std::sync::Arc;

use mmauv_core::{
    Command, Controller, Model, Offset, PointMassServo, RefSample, ServoGains, Signal, State,
    saturate,
};
use toml::Table;

use super::{ControllerKind, ControllerSpec, servo};
use crate::base::{Setup, SetupError};
use crate::input::ReadContext;
use crate::input::reader::{self, Diagnostics, Key, Rule, Section};
use crate::input::write::float;

#[derive(Clone, Debug, PartialEq)]
struct HoldSpec {
    thrust: f64,
    offset: f64,
    servo: servo::ServoSpec,
}

pub struct Kind;
pub const KIND: Kind = Kind;

const F: Key = Key::new("F", "a thrust, N");
const S_C: Key = Key::new("s_c", "an offset, m");

impl ControllerKind for Kind {
    fn name(&self) -> &'static str {
        "test-hold"
    }
    fn description(&self) -> &'static str {
        "tests only: constant thrust, a fixed offset through the point-mass servo"
    }
    fn meaning(&self, key: &str) -> Option<&'static str> {
        reader::meaning(&[F, S_C], key).or_else(|| servo::meaning(key))
    }
    fn read(
        &self,
        sec: &mut Section,
        _: &ReadContext,
        d: &mut Diagnostics,
    ) -> Arc<dyn ControllerSpec> {
        Arc::new(HoldSpec {
            thrust: sec.number(d, F, None, Rule::Finite),
            offset: sec.number(d, S_C, Some(0.0), Rule::Finite),
            servo: servo::read(sec, d, ServoGains::paper_nominal()),
        })
    }
}

impl ControllerSpec for HoldSpec {
    fn kind(&self) -> &'static str {
        KIND.name()
    }
    fn write(&self, t: &mut Table) {
        let HoldSpec {
            thrust,
            offset,
            servo: spec,
        } = self;
        t.insert("F".into(), float(*thrust));
        t.insert("s_c".into(), float(*offset));
        servo::write_gains(t, spec);
        servo::write_law(t, spec);
    }
    fn build(&self, s: &Setup) -> Result<Box<dyn Controller + Send>, SetupError> {
        let half = 0.5 * s.model.moving_mass.slot_length;
        Ok(Box::new(Hold {
            thrust: self.thrust,
            offset: Offset {
                demand: self.offset,
                s_c: saturate(self.offset, -half, half),
            },
            servo: self.servo.build(Model::new(s.model)),
            w1d: f64::NAN,
        }))
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}

struct Hold {
    thrust: f64,
    offset: Offset,
    servo: PointMassServo,
    w1d: f64,
}

const SIGNALS: [Signal; 1] = [Signal {
    name: "w1d",
    unit: "N",
    description: "desired servo force of eq. (20)",
}];

impl Controller for Hold {
    fn command(&mut self, _t: f64, st: &State, _rf: &RefSample) -> Command {
        let cmd = self.servo.command(st, self.offset.s_c, self.thrust);
        self.w1d = cmd.w1d;
        Command {
            thrust: self.thrust,
            w1c: cmd.w1c,
            offset: Some(self.offset),
        }
    }
    fn signals(&self) -> &'static [Signal] {
        &SIGNALS
    }
    fn read_signals(&self, out: &mut [f64]) {
        out[0] = self.w1d;
    }
}

#[cfg(test)]
mod tests {
    use crate::scenario::{Override, load};

    /// The seam end to end: a kind the library never heard of reads, runs, records its signal
    /// and writes itself back.
    #[test]
    fn a_new_controller_kind_runs_through_the_seam() {
        let set: Vec<Override> = [
            "controller={kind='test-hold',F=30.0,s_c=0.05,k_p=4.0,k_d=4.0}",
            "simulation.duration=60",
        ]
        .iter()
        .map(|s| s.parse().unwrap())
        .collect();
        let s = load("paper-nominal", &set).unwrap().scenario;
        assert!(s.to_toml().contains("kind = \"test-hold\""));
        let reread = crate::scenario::parse(
            &s.to_toml(),
            crate::scenario::Origin::Preset("resolved"),
            std::path::Path::new("."),
            &[],
        )
        .unwrap()
        .scenario;
        assert_eq!(reread, s);
        let mut series = crate::columns::TimeSeries::default();
        let outcome = crate::sim::Simulation::new(&s).unwrap().run(&mut series);
        assert!(outcome.divergence.is_none());
        assert_eq!(series.names().last(), Some(&"contacts"));
        let w1d = series.column("w1d").unwrap();
        assert!(w1d.iter().all(|v| v.is_finite()));
        let offset = series.column("s").unwrap();
        // The servo settles the mass on its target (z_s'' + 4 z_s' + 4 z_s = 0, a 1 s time
        // constant; the pitching hull's s r^2 term is compensated).
        assert!(
            (offset.last().unwrap() - 0.05).abs() < 1e-3,
            "s = {:?}",
            offset.last()
        );
        assert!(series.column("s_c").unwrap().iter().all(|v| *v == 0.05));
    }
}
