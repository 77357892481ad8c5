//! `controller.kind = "backstepping"`: the tracking controller of Section 2 on the point-mass
//! servo of Section 3 ([`mmauv_core::Backstepping`]), with its own, possibly wrong, copy of the
//! vehicle's parameters.

use std::any::Any;
use std::sync::Arc;

use mmauv_core::control::AlphaDotMode;
use mmauv_core::{
    Backstepping, BacksteppingGains, Controller, InLanes, Model, ModelError, ServoGains, Signal,
};
use toml::{Table, Value};

use super::servo::{self, ServoSpec};
use super::{ControllerKind, ControllerSpec, model_error};
use crate::base::{CheckContext, Setup, SetupError};
use crate::input::ReadContext;
use crate::input::reader::{self, Diagnostics, Key, Rule, Section};
use crate::input::write::float;

/// The backstepping controller's settings.
#[derive(Clone, Debug, PartialEq)]
pub struct BacksteppingSpec {
    /// Tracking gains.
    pub gains: BacksteppingGains,
    /// The point-mass servo.
    pub servo: ServoSpec,
    /// Relative errors of the controller's copy of the parameters.
    pub model_error: ModelError,
    /// How `alpha_dot` is computed.
    pub alpha_dot: AlphaDotMode,
}

/// The kind.
pub struct Kind;

/// The kind, for [`super::KINDS`].
pub const KIND: Kind = Kind;

const ALPHA_DOT: [&str; 2] = ["analytic", "finite-difference"];

const K_E: Key = Key::new("k_e", "a gain, kg/s");
const K_Z: Key = Key::new("k_z", "a gain, kg^2/s");
const K_S: Key = Key::new("k_s", "a gain, kg m^2/s");
const DELTA: Key = Key::new("delta", "[delta1, delta2], m/s");
const A_MIN: Key = Key::new("a_min", "the least |A| in eq. (14), N");

impl ControllerKind for Kind {
    fn name(&self) -> &'static str {
        "backstepping"
    }

    fn description(&self) -> &'static str {
        "the paper's backstepping tracking controller (Section 2) on the point-mass servo (Section 3)"
    }

    fn counters(&self) -> &'static [Signal] {
        Backstepping::COUNTERS
    }

    fn shared_keys(&self) -> &'static [&'static str] {
        super::SHARED_KEYS
    }

    fn meaning(&self, key: &str) -> Option<&'static str> {
        reader::meaning(&[K_E, K_Z, K_S, DELTA, A_MIN], key)
            .or_else(|| servo::meaning(key))
            .or_else(|| model_error::meaning(key))
    }

    fn read(
        &self,
        sec: &mut Section,
        cx: &ReadContext,
        d: &mut Diagnostics,
    ) -> Arc<dyn ControllerSpec> {
        let g = BacksteppingGains::paper_nominal();
        let gain = |sec: &mut Section, d: &mut Diagnostics, key, default| {
            sec.number(d, key, Some(default), Rule::Positive)
        };
        // 0.1 m g, rounded to ten significant digits so that the resolved file shows
        // 0.981 rather than 0.9810000000000001.
        let mg = cx.model.moving_mass.mass * cx.model.vehicle.g;
        let tenth_mg = format!("{:.9e}", mg / 10.0).parse().unwrap_or(mg / 10.0);
        let k_e = gain(sec, d, K_E, g.k_e);
        let k_z = gain(sec, d, K_Z, g.k_z);
        let k_s = gain(sec, d, K_S, g.k_s);
        let servo = servo::read(sec, d, ServoGains::paper_nominal());
        let delta = sec.numbers(d, DELTA.name, Some(g.delta), Rule::Finite, DELTA.what);
        let a_min = gain(
            sec,
            d,
            A_MIN,
            if tenth_mg > 0.0 { tenth_mg } else { g.a_min },
        );
        let alpha_dot = match sec.choice(d, "alpha_dot", Some("analytic"), &ALPHA_DOT) {
            Some("finite-difference") => AlphaDotMode::FiniteDifference,
            _ => AlphaDotMode::Analytic,
        };
        let model_error = model_error::read(sec, d);
        Arc::new(BacksteppingSpec {
            gains: BacksteppingGains {
                k_e,
                k_z,
                k_s,
                delta,
                a_min,
            },
            servo,
            model_error,
            alpha_dot,
        })
    }
}

impl ControllerSpec for BacksteppingSpec {
    fn kind(&self) -> &'static str {
        KIND.name()
    }

    fn check(&self, cx: &CheckContext, d: &mut Diagnostics) {
        let delta1 = self.gains.delta[0];
        if delta1 == 0.0 {
            d.error(
                "controller.delta",
                "= [0, ...]: delta[0] = 0 makes B singular (docs/model.md §6); the paper uses [-0.01, 0.0]",
            );
        } else if delta1 > 0.0 {
            d.warn(
                "controller.delta",
                format!("delta[0] = {delta1} > 0: the closed loop is known to fail for positive delta1 (docs/model.md §6); the paper uses -0.01"),
            );
        }
        servo::check(cx, d, &self.servo, self.model_error.lag);
    }

    fn write(&self, t: &mut Table) {
        let BacksteppingSpec {
            gains:
                BacksteppingGains {
                    k_e,
                    k_z,
                    k_s,
                    delta,
                    a_min,
                },
            servo: servo_spec,
            model_error: error,
            alpha_dot,
        } = self;
        t.insert("k_e".into(), float(*k_e));
        t.insert("k_z".into(), float(*k_z));
        t.insert("k_s".into(), float(*k_s));
        servo::write_gains(t, servo_spec);
        t.insert(
            "delta".into(),
            Value::Array(delta.iter().copied().map(float).collect()),
        );
        t.insert("a_min".into(), float(*a_min));
        let mode = match alpha_dot {
            AlphaDotMode::Analytic => ALPHA_DOT[0],
            AlphaDotMode::FiniteDifference => ALPHA_DOT[1],
        };
        t.insert("alpha_dot".into(), Value::from(mode));
        servo::write_law(t, servo_spec);
        model_error::write(t, error);
    }

    fn build(&self, s: &Setup) -> Result<Box<dyn Controller + Send>, SetupError> {
        let model = Model::new(s.model.perturbed(&self.model_error));
        Ok(Box::new(
            Backstepping::new(model, self.gains, self.servo.gains, self.alpha_dot)?
                .with_servo_law(self.servo.law),
        ))
    }

    fn lanes(&self, s: &Setup) -> Option<Box<dyn InLanes>> {
        let model = Model::new(s.model.perturbed(&self.model_error));
        let c = Backstepping::new(model, self.gains, self.servo.gains, self.alpha_dot)
            .ok()?
            .with_servo_law(self.servo.law);
        Some(Box::new(c))
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}
