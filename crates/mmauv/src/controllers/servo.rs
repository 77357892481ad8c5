//! The point-mass servo's keys, shared by every controller kind that commands an offset `s_c`
//! through [`mmauv_core::PointMassServo`]: `k_d`, `k_p`, `k_w` in `[controller]`.

use mmauv_core::ServoGains;
use toml::Table;

use crate::scenario::Scenario;
use crate::scenario::reader::{Diagnostics, Rule, Section};
use crate::scenario::write::float;

/// Reads `k_d`, `k_p`, `k_w` (defaults: the paper's nominal gains).
pub fn read(sec: &mut Section, d: &mut Diagnostics, defaults: ServoGains) -> ServoGains {
    let mut gain = |key, default, what| sec.num(d, key, Some(default), Rule::Positive, what);
    ServoGains {
        k_d: gain("k_d", defaults.k_d, "a gain, 1/s"),
        k_p: gain("k_p", defaults.k_p, "a gain, 1/s^2"),
        k_w: gain("k_w", defaults.k_w, "a gain, 1/s"),
    }
}

/// Writes `k_d`, `k_p`, `k_w`.
pub fn write(table: &mut Table, gains: &ServoGains) {
    let ServoGains { k_d, k_p, k_w } = *gains;
    table.insert("k_d".into(), float(k_d));
    table.insert("k_p".into(), float(k_p));
    table.insert("k_w".into(), float(k_w));
}

/// Warns when the sampled servo loop is unstable: over one control period the force error of
/// the lag (21) under a zero-order hold is multiplied by `1 - k_w T' (1 - exp(-period / T))`,
/// with `T` the true lag and `T'` the controller's belief of it (`docs/model.md` §5).
pub fn check(s: &Scenario, d: &mut Diagnostics, gains: &ServoGains, lag_error: f64) {
    let lag = s.model.moving_mass.lag;
    let period = s.simulation.control_period;
    let believed = lag * (1.0 + lag_error);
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
}
