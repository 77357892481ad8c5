//! The point-mass servo's keys, shared by every controller kind that commands an offset `s_c`
//! through [`mmauv_core::PointMassServo`]: `k_d`, `k_p`, `k_w` and `servo` in `[controller]`.

use mmauv_core::control::ServoLaw;
use mmauv_core::{Model, PointMassServo, ServoGains};
use toml::{Table, Value};

use crate::base::CheckContext;
use crate::input::reader::{self, Diagnostics, Key, Rule, Section};
use crate::input::write::float;

/// The servo as a scenario gives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoSpec {
    /// `k_d`, `k_p`, `k_w`.
    pub gains: ServoGains,
    /// `servo = "paper" | "full"`: which slot equation the law is designed on.
    pub law: ServoLaw,
}

impl ServoSpec {
    /// The servo on the controller's `model`.
    pub fn build(&self, model: Model) -> PointMassServo {
        PointMassServo::new(model, self.gains, self.law)
    }
}

const LAWS: [&str; 2] = ["paper", "full"];

/// The servo's gains.
const K_D: Key = Key::new("k_d", "a gain, 1/s");
const K_P: Key = Key::new("k_p", "a gain, 1/s^2");
const K_W: Key = Key::new("k_w", "a gain, 1/s");

/// What the servo's number at `key` of `[controller]` is.
pub fn meaning(key: &str) -> Option<&'static str> {
    reader::meaning(&[K_D, K_P, K_W], key)
}

/// Reads `k_d`, `k_p`, `k_w` (defaults: `defaults`) and `servo` (default `"paper"`).
pub fn read(sec: &mut Section, d: &mut Diagnostics, defaults: ServoGains) -> ServoSpec {
    let mut gain = |key, default| sec.number(d, key, Some(default), Rule::Positive);
    let gains = ServoGains {
        k_d: gain(K_D, defaults.k_d),
        k_p: gain(K_P, defaults.k_p),
        k_w: gain(K_W, defaults.k_w),
    };
    let law = match sec.choice(d, "servo", Some("paper"), &LAWS) {
        Some("full") => ServoLaw::Full,
        _ => ServoLaw::Paper,
    };
    ServoSpec { gains, law }
}

/// Writes `k_d`, `k_p`, `k_w`.
pub fn write_gains(table: &mut Table, spec: &ServoSpec) {
    let ServoGains { k_d, k_p, k_w } = spec.gains;
    table.insert("k_d".into(), float(k_d));
    table.insert("k_p".into(), float(k_p));
    table.insert("k_w".into(), float(k_w));
}

/// Writes `servo`.
pub fn write_law(table: &mut Table, spec: &ServoSpec) {
    let law = match spec.law {
        ServoLaw::Paper => LAWS[0],
        ServoLaw::Full => LAWS[1],
    };
    table.insert("servo".into(), Value::from(law));
}

/// Warns when the sampled servo loop is unstable: over one control period the force error of
/// the lag (21) under a zero-order hold is multiplied by `1 - k_w T' (1 - exp(-period / T))`,
/// with `T` the true lag and `T'` the controller's belief of it (`docs/model.md` §5); and when
/// the paper's law drives the first-principles plant, which it cannot hold (`docs/model.md` §11).
pub fn check(cx: &CheckContext, d: &mut Diagnostics, spec: &ServoSpec, lag_error: f64) {
    let lag = cx.setup.model.moving_mass.lag;
    let period = cx.setup.control_period;
    let believed = lag * (1.0 + lag_error);
    let gains = &spec.gains;
    let factor = 1.0 - gains.k_w * believed * (1.0 - (-period / lag).exp());
    if factor.abs() >= 1.0 {
        d.warn(
            "controller.k_w",
            format!(
                "= {}: with lag {lag} s and control period {period} s the sampled servo loop multiplies the force error by {factor:.3} per sample (|.| >= 1: unstable); reduce k_w or the control period",
                gains.k_w
            ),
        );
    }
    if spec.law == ServoLaw::Paper && cx.plant == "rigid-body" {
        d.warn(
            "controller.servo",
            "= \"paper\" on vehicle.model = \"rigid-body\": the paper's servo ignores the weight of the mass along the slot and cannot hold it once the hull pitches (docs/model.md §11); servo = \"full\" is designed for this plant",
        );
    }
}
