//! `[controller.model_error]`: the relative errors of a controller's copy of the vehicle's
//! parameters (Section 4's "5% model inaccuracies"), shared by every kind that has a model.

use mmauv_core::ModelError;
use toml::{Table, Value};

use crate::input::reader::{Diagnostics, Rule, Section};
use crate::input::write::{float, table};

/// Reads the `model_error` sub-table of `sec` (every error defaults to 0: exact).
pub fn read(sec: &mut Section, d: &mut Diagnostics) -> ModelError {
    let mut me = sec.section(d, "model_error");
    let mut e = |key| {
        me.num(
            d,
            key,
            Some(0.0),
            Rule::Inside(-1.0, 1.0),
            "a relative error",
        )
    };
    let error = ModelError {
        m11: e("m11"),
        m22: e("m22"),
        m33: e("m33"),
        x_u: e("x_u"),
        x_uu: e("x_uu"),
        y_v: e("y_v"),
        y_vv: e("y_vv"),
        n_r: e("n_r"),
        n_rr: e("n_rr"),
        g: e("g"),
        mass: e("mass"),
        lag: e("lag"),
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
