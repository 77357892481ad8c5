//! `[controller.model_error]`: the relative errors of a controller's copy of the vehicle's
//! parameters (Section 4's "5% model inaccuracies"), shared by every kind that has a model.

use mmauv_core::ModelError;
use toml::{Table, Value};

use crate::input::reader::{self, Diagnostics, Key, Rule, Section};
use crate::input::write::{float, table};

/// The errors of the sub-table, in its order.
const KEYS: [Key; 12] = {
    const WHAT: &str = "a relative error";
    [
        Key::new("m11", WHAT),
        Key::new("m22", WHAT),
        Key::new("m33", WHAT),
        Key::new("x_u", WHAT),
        Key::new("x_uu", WHAT),
        Key::new("y_v", WHAT),
        Key::new("y_vv", WHAT),
        Key::new("n_r", WHAT),
        Key::new("n_rr", WHAT),
        Key::new("g", WHAT),
        Key::new("mass", WHAT),
        Key::new("lag", WHAT),
    ]
};

/// What the number at `key` of `[controller]` is, for `model_error.*`.
pub fn meaning(key: &str) -> Option<&'static str> {
    reader::meaning(&KEYS, key.strip_prefix("model_error.")?)
}

/// Reads the `model_error` sub-table of `sec` (every error defaults to 0: exact).
pub fn read(sec: &mut Section, d: &mut Diagnostics) -> ModelError {
    let mut me = sec.section(d, "model_error");
    let [m11, m22, m33, x_u, x_uu, y_v, y_vv, n_r, n_rr, g, mass, lag] =
        KEYS.map(|key| me.number(d, key, Some(0.0), Rule::Inside(-1.0, 1.0)));
    let error = ModelError {
        m11,
        m22,
        m33,
        x_u,
        x_uu,
        y_v,
        y_vv,
        n_r,
        n_rr,
        g,
        mass,
        lag,
    };
    me.finish(d);
    error
}

/// Writes the `model_error` sub-table into `table`.
pub fn write(table_out: &mut Table, error: &ModelError) {
    let ModelError {
        m11,
        m22,
        m33,
        x_u,
        x_uu,
        y_v,
        y_vv,
        n_r,
        n_rr,
        g,
        mass,
        lag,
    } = *error;
    table_out.insert(
        "model_error".into(),
        Value::Table(table([
            ("m11", float(m11)),
            ("m22", float(m22)),
            ("m33", float(m33)),
            ("x_u", float(x_u)),
            ("x_uu", float(x_uu)),
            ("y_v", float(y_v)),
            ("y_vv", float(y_vv)),
            ("n_r", float(n_r)),
            ("n_rr", float(n_rr)),
            ("g", float(g)),
            ("mass", float(mass)),
            ("lag", float(lag)),
        ])),
    );
}
