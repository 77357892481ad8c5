//! `controller.kind = "lqr"`: a linear-quadratic regulator on the paper's model linearised about
//! straight-line tracking in the path frame ([`mmauv_core::Lqr`]), gain-scheduled on the path
//! angle and speed, on the shared point-mass servo.

use std::any::Any;
use std::sync::Arc;

use mmauv_core::control::{LqrSchedule, LqrWeights};
use mmauv_core::{Controller, InLanes, Lqr, Model, ModelError, ServoGains, Signal};
use toml::{Table, Value};

use super::servo::{self, ServoSpec};
use super::{ControllerKind, ControllerSpec, SHARED_KEYS, model_error};
use crate::base::{CheckContext, Setup, SetupError};
use crate::input::ReadContext;
use crate::input::reader::{self, Diagnostics, Key, Rule, Section};
use crate::input::write::float;

/// The LQR's settings.
#[derive(Clone, Debug, PartialEq)]
pub struct LqrSpec {
    /// The weights of the quadratic cost.
    pub weights: LqrWeights,
    /// When the gain is designed.
    pub schedule: LqrSchedule,
    /// The point-mass servo.
    pub servo: ServoSpec,
    /// Relative errors of the controller's copy of the parameters.
    pub model_error: ModelError,
}

/// The kind.
pub struct Kind;

/// The kind, for [`super::KINDS`].
pub const KIND: Kind = Kind;

/// The default `reschedule`, rad (and relative change of speed).
pub const RESCHEDULE: f64 = 0.02;

const Q: Key = Key::new(
    "q",
    "the diagonal of Q for [e_at, e_ct, e_th, e_u, v, e_r, s, s_dot], 1/m^2, 1/m^2, 1/rad^2, s^2/m^2, s^2/m^2, s^2/rad^2, 1/m^2, s^2/m^2",
);
const R: Key = Key::new("r", "the diagonal of R for [F - F0, s_c], 1/N^2, 1/m^2");
const RESCHEDULE_KEY: Key = Key::new(
    "reschedule",
    "a change of path angle, rad, after which the gain is designed again (or \"fixed\": designed once)",
);

impl ControllerKind for Kind {
    fn name(&self) -> &'static str {
        "lqr"
    }

    fn description(&self) -> &'static str {
        "a linear-quadratic regulator on the model linearised about straight-line tracking, scheduled on the path angle, on the point-mass servo"
    }

    fn counters(&self) -> &'static [Signal] {
        Lqr::COUNTERS
    }

    fn shared_keys(&self) -> &'static [&'static str] {
        SHARED_KEYS
    }

    fn meaning(&self, key: &str) -> Option<&'static str> {
        reader::meaning(&[Q, R, RESCHEDULE_KEY], key)
            .or_else(|| servo::meaning(key))
            .or_else(|| model_error::meaning(key))
    }

    fn read(
        &self,
        sec: &mut Section,
        _cx: &ReadContext,
        d: &mut Diagnostics,
    ) -> Arc<dyn ControllerSpec> {
        let w = LqrWeights::baseline();
        let q = sec.numbers(d, Q.name, Some(w.q), Rule::NonNegative, Q.what);
        let r = sec.numbers(d, R.name, Some(w.r), Rule::Positive, R.what);
        let schedule = match sec.get(RESCHEDULE_KEY.name) {
            None => LqrSchedule::Recompute(RESCHEDULE),
            Some(Value::String(s)) if s == "fixed" => LqrSchedule::Fixed,
            Some(v) => {
                let path = sec.key_path(RESCHEDULE_KEY.name);
                match reader::check_number(d, &path, v, Rule::Positive, RESCHEDULE_KEY.what) {
                    Some(x) => LqrSchedule::Recompute(x),
                    None => LqrSchedule::Fixed,
                }
            }
        };
        let servo = servo::read(sec, d, ServoGains::paper_nominal());
        let model_error = model_error::read(sec, d);
        Arc::new(LqrSpec {
            weights: LqrWeights { q, r },
            schedule,
            servo,
            model_error,
        })
    }
}

impl ControllerSpec for LqrSpec {
    fn kind(&self) -> &'static str {
        KIND.name()
    }

    fn check(&self, cx: &CheckContext, d: &mut Diagnostics) {
        servo::check(cx, d, &self.servo, self.model_error.lag);
        // The design at the first sample's operating point must exist.
        if let Ok(lqr) = self.lqr(&cx.setup) {
            let rf = (cx.reference)().sample(0.0);
            let pe = mmauv_core::PathErrors::new(&cx.initial, &rf);
            if let Err(e) = lqr.design_at(pe.chi, pe.speed) {
                d.error(
                    "controller.q",
                    format!(
                        "with these weights the LQR cannot be designed at the start of the path (chi = {:.4} rad, V = {:.4} m/s): {e}",
                        pe.chi, pe.speed
                    ),
                );
            }
        }
    }

    fn write(&self, t: &mut Table) {
        let LqrSpec {
            weights: LqrWeights { q, r },
            schedule,
            servo: servo_spec,
            model_error: error,
        } = self;
        t.insert(
            "q".into(),
            Value::Array(q.iter().copied().map(float).collect()),
        );
        t.insert(
            "r".into(),
            Value::Array(r.iter().copied().map(float).collect()),
        );
        let schedule = match schedule {
            LqrSchedule::Recompute(x) => float(*x),
            LqrSchedule::Fixed => Value::from("fixed"),
        };
        t.insert("reschedule".into(), schedule);
        servo::write_gains(t, servo_spec);
        servo::write_law(t, servo_spec);
        model_error::write(t, error);
    }

    fn build(&self, s: &Setup) -> Result<Box<dyn Controller + Send>, SetupError> {
        Ok(Box::new(self.lqr(s)?))
    }

    fn lanes(&self, s: &Setup) -> Option<Box<dyn InLanes>> {
        Some(Box::new(self.lqr(s).ok()?))
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}

impl LqrSpec {
    /// The core controller for setup `s`.
    pub fn lqr(&self, s: &Setup) -> Result<Lqr, SetupError> {
        let model = Model::new(s.model.perturbed(&self.model_error));
        Ok(Lqr::new(
            model,
            self.weights,
            self.schedule,
            self.servo.gains,
            self.servo.law,
            s.control_period,
        )?)
    }
}
