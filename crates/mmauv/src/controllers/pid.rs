//! `controller.kind = "pid"`: the cascaded PID baseline ([`mmauv_core::Pid`]): a speed PI on
//! thrust, and depth to pitch to point-mass offset, on the shared point-mass servo, with its
//! own, possibly wrong, copy of the vehicle's parameters.

use std::any::Any;
use std::sync::Arc;

use mmauv_core::{Controller, Model, ModelError, Pid, PidGains, ServoGains};
use toml::Table;

use super::servo::{self, ServoSpec};
use super::{ControllerKind, ControllerSpec, SHARED_KEYS, model_error};
use crate::base::{CheckContext, Setup, SetupError};
use crate::input::ReadContext;
use crate::input::reader::{Diagnostics, Rule, Section};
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

    fn read(
        &self,
        sec: &mut Section,
        _cx: &ReadContext,
        d: &mut Diagnostics,
    ) -> Arc<dyn ControllerSpec> {
        let g = PidGains::baseline();
        let mut gain = |key, default, what| sec.num(d, key, Some(default), Rule::NonNegative, what);
        let k_x = gain("k_x", g.k_x, "a gain, 1/s");
        let k_pu = gain("k_pu", g.k_pu, "a gain, N s/m");
        let k_iu = gain("k_iu", g.k_iu, "a gain, N/m");
        let k_py = gain("k_py", g.k_py, "a gain, rad/m");
        let k_iy = gain("k_iy", g.k_iy, "a gain, rad/(m s)");
        let k_dy = gain("k_dy", g.k_dy, "a gain, rad s/m");
        let k_pth = gain("k_pth", g.k_pth, "a gain, N m/rad");
        let k_ith = gain("k_ith", g.k_ith, "a gain, N m/(rad s)");
        let k_dth = gain("k_dth", g.k_dth, "a gain, N m s/rad");
        let theta_max = sec.num(
            d,
            "theta_max",
            Some(g.theta_max),
            Rule::Inside(0.0, std::f64::consts::FRAC_PI_2),
            "the largest pitch offset from the path angle, rad",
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
        let model = Model::new(s.model.perturbed(&self.model_error));
        Ok(Box::new(Pid::new(
            model,
            s.thruster,
            self.gains,
            self.servo.gains,
            self.servo.law,
        )?))
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}
