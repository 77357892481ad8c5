//! The values a resolved file (`scenario.toml`, a kind's table) is written with.

use toml::{Table, Value};

/// A table of `(key, value)` pairs, in order.
pub(crate) fn table<const N: usize>(pairs: [(&str, Value); N]) -> Table {
    pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect()
}

/// A float value.
pub(crate) fn float(x: f64) -> Value {
    Value::Float(x)
}

/// An array of rows of numbers (waypoints, input tables).
pub(crate) fn rows<const N: usize>(rows: &[[f64; N]]) -> Value {
    Value::Array(
        rows.iter()
            .map(|r| Value::Array(r.iter().copied().map(Value::Float).collect()))
            .collect(),
    )
}
