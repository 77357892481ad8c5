//! Prints mmauv's LQR designs (`A_d`, `B_d`, `Q`, `R` and the Riccati solution `P` and gain
//! `K` of `mmauv-core`'s doubling solver) at a few operating points as JSON, for
//! `validation/lqr_check.py`, which solves the same Riccati equations with scipy.
//!
//! `cargo run --release --example lqr_design > lqr.json`

use mmauv::core::control::{LqrWeights, lqr_design};
use mmauv::core::{Model, ModelError, ModelParams, ServoGains};

fn main() {
    let nominal = Model::new(ModelParams::default());
    let perturbed = Model::new(ModelParams::default().perturbed(&ModelError {
        m11: 0.05,
        m22: -0.05,
        m33: 0.05,
        x_u: -0.05,
        n_r: -0.05,
        ..ModelError::default()
    }));
    let heavy = LqrWeights {
        q: [10.0, 1000.0, 1.0, 100.0, 5.0, 50.0, 20.0, 1.0],
        r: [0.1, 1000.0],
    };
    let cases = [
        (
            "level, paper model",
            nominal,
            LqrWeights::baseline(),
            0.0,
            0.01,
            0.1,
        ),
        (
            "steepest dive",
            nominal,
            LqrWeights::baseline(),
            -1.1071487177940904,
            0.022360679774997897,
            0.1,
        ),
        (
            "climb, model error",
            perturbed,
            LqrWeights::baseline(),
            0.4,
            0.015,
            0.1,
        ),
        (
            "other weights, period 0.5 s",
            nominal,
            heavy,
            -0.3,
            0.012,
            0.5,
        ),
    ];
    let out: Vec<serde_json::Value> = cases
        .iter()
        .map(|(name, model, w, chi, v, period)| {
            let d = lqr_design(model, &ServoGains::paper_nominal(), w, *chi, *v, *period)
                .expect("the design exists");
            serde_json::json!({
                "case": name, "chi": chi, "speed": v, "period": period,
                "A": d.a, "B": d.b, "Q": d.q, "R": d.r, "P": d.p, "K": d.k, "steps": d.steps,
            })
        })
        .collect();
    println!(
        "{}",
        serde_json::to_string_pretty(&out).expect("serialisable")
    );
}
