//! `controller.kind = "pid"`: the cascaded PID baseline ([`mmauv_core::Pid`]): a speed PI on
//! thrust, and depth to pitch to point-mass offset, on the shared point-mass servo, with its
//! own, possibly wrong, copy of the vehicle's parameters.

use std::any::Any;
use std::sync::Arc;

use mmauv_core::{Controller, InLanes, Model, ModelError, Pid, PidGains, ServoGains};
use toml::Table;

use super::servo::{self, ServoSpec};
use super::{ControllerKind, ControllerSpec, SHARED_KEYS, model_error};
use crate::base::{CheckContext, Setup, SetupError};
use crate::input::ReadContext;
use crate::input::reader::{self, Diagnostics, Key, Rule, Section};
use crate::input::write::float;

/// The PID's settings.
#[derive(Clone, Debug, PartialEq)]
pub struct PidSpec {
    /// Gains of the three loops.
    pub gains: PidGains,
    /// The point-mass servo.
    pub servo: ServoSpec,
    /// Relative errors of the controller's copy of the parameters.
    pub model_error: ModelError,
}

/// The kind.
pub struct Kind;

/// The kind, for [`super::KINDS`].
pub const KIND: Kind = Kind;

const K_X: Key = Key::new("k_x", "a gain, 1/s");
const K_PU: Key = Key::new("k_pu", "a gain, N s/m");
const K_IU: Key = Key::new("k_iu", "a gain, N/m");
const K_PY: Key = Key::new("k_py", "a gain, rad/m");
const K_IY: Key = Key::new("k_iy", "a gain, rad/(m s)");
const K_DY: Key = Key::new("k_dy", "a gain, rad s/m");
const K_PTH: Key = Key::new("k_pth", "a gain, N m/rad");
const K_ITH: Key = Key::new("k_ith", "a gain, N m/(rad s)");
const K_DTH: Key = Key::new("k_dth", "a gain, N m s/rad");
const THETA_MAX: Key = Key::new(
    "theta_max",
    "the largest pitch offset from the path angle, rad",
);
/// The kind's own numbers.
const KEYS: [Key; 10] = [
    K_X, K_PU, K_IU, K_PY, K_IY, K_DY, K_PTH, K_ITH, K_DTH, THETA_MAX,
];

impl ControllerKind for Kind {
    fn name(&self) -> &'static str {
        "pid"
    }

    fn description(&self) -> &'static str {
        "a cascaded PID baseline: speed PI on thrust; depth to pitch to point-mass offset, on the point-mass servo"
    }

    fn shared_keys(&self) -> &'static [&'static str] {
        SHARED_KEYS
    }

    fn meaning(&self, key: &str) -> Option<&'static str> {
        reader::meaning(&KEYS, key)
            .or_else(|| servo::meaning(key))
            .or_else(|| model_error::meaning(key))
    }

    fn read(
        &self,
        sec: &mut Section,
        _cx: &ReadContext,
        d: &mut Diagnostics,
    ) -> Arc<dyn ControllerSpec> {
        let g = PidGains::baseline();
        let mut gain = |key, default| sec.number(d, key, Some(default), Rule::NonNegative);
        let k_x = gain(K_X, g.k_x);
        let k_pu = gain(K_PU, g.k_pu);
        let k_iu = gain(K_IU, g.k_iu);
        let k_py = gain(K_PY, g.k_py);
        let k_iy = gain(K_IY, g.k_iy);
        let k_dy = gain(K_DY, g.k_dy);
        let k_pth = gain(K_PTH, g.k_pth);
        let k_ith = gain(K_ITH, g.k_ith);
        let k_dth = gain(K_DTH, g.k_dth);
        let theta_max = sec.number(
            d,
            THETA_MAX,
            Some(g.theta_max),
            Rule::Inside(0.0, std::f64::consts::FRAC_PI_2),
        );
        let servo = servo::read(sec, d, ServoGains::paper_nominal());
        let model_error = model_error::read(sec, d);
        Arc::new(PidSpec {
            gains: PidGains {
                k_x,
                k_pu,
                k_iu,
                k_py,
                k_iy,
                k_dy,
                theta_max,
                k_pth,
                k_ith,
                k_dth,
            },
            servo,
            model_error,
        })
    }
}

impl ControllerSpec for PidSpec {
    fn kind(&self) -> &'static str {
        KIND.name()
    }

    fn check(&self, cx: &CheckContext, d: &mut Diagnostics) {
        servo::check(cx, d, &self.servo, self.model_error.lag);
    }

    fn write(&self, t: &mut Table) {
        let PidSpec {
            gains:
                PidGains {
                    k_x,
                    k_pu,
                    k_iu,
                    k_py,
                    k_iy,
                    k_dy,
                    theta_max,
                    k_pth,
                    k_ith,
                    k_dth,
                },
            servo: servo_spec,
            model_error: error,
        } = self;
        for (key, v) in [
            ("k_x", k_x),
            ("k_pu", k_pu),
            ("k_iu", k_iu),
            ("k_py", k_py),
            ("k_iy", k_iy),
            ("k_dy", k_dy),
            ("theta_max", theta_max),
            ("k_pth", k_pth),
            ("k_ith", k_ith),
            ("k_dth", k_dth),
        ] {
            t.insert(key.into(), float(*v));
        }
        servo::write_gains(t, servo_spec);
        servo::write_law(t, servo_spec);
        model_error::write(t, error);
    }

    fn build(&self, s: &Setup) -> Result<Box<dyn Controller + Send>, SetupError> {
        Ok(Box::new(self.pid(s)?))
    }

    fn lanes(&self, s: &Setup) -> Option<Box<dyn InLanes>> {
        Some(Box::new(self.pid(s).ok()?))
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}

impl PidSpec {
    /// The core controller for setup `s`.
    fn pid(&self, s: &Setup) -> Result<Pid, SetupError> {
        let model = Model::new(s.model.perturbed(&self.model_error));
        Ok(Pid::new(
            model,
            s.thruster,
            self.gains,
            self.servo.gains,
            self.servo.law,
        )?)
    }
}
