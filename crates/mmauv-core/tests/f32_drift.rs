//! The controllers in single precision ([`mmauv_core::F32`]) against the same controllers in
//! `f64`, on the cases of `examples/f32_drift.rs` (`docs/model.md` §15):
//! every drift stays within ten times what was measured, and the `f32` commands really are not
//! the `f64` ones.

#[path = "../examples/f32_drift.rs"]
#[allow(dead_code)] // the example's `main`
mod drift;

/// What `cargo run --release -p mmauv-core --example f32_drift` measured, per case (the same
/// in the test profile: IEEE operations and `libm`, no fused multiply-add): open-loop command
/// errors `[thrust N, s_c m, w1c N]`, closed-loop drift `[position m, pitch rad]`, and the
/// difference of the final tracking errors `| |e(T)| f32 - |e(T)| f64 |`, m. The two LQR rows
/// were measured again at `83d3da2`, when the design came to run in `f32` as well (3 digits, as
/// the example prints them).
const MEASURED: [(&str, [f64; 6]); 13] = [
    (
        "paper-nominal (analytic)",
        [3.546e-7, 9.884e-6, 7.907e-6, 3.662e-7, 1.188e-6, 1.781e-7],
    ),
    (
        "paper-nominal (finite-diff)",
        [3.650e-7, 1.439e-5, 1.151e-5, 3.542e-7, 1.188e-6, 1.536e-7],
    ),
    (
        "paper-robustness (analytic)",
        [6.067e-7, 3.749e-5, 4.500e-5, 4.371e-5, 3.338e-3, 3.687e-7],
    ),
    (
        "paper-robustness (finite-diff)",
        [5.674e-7, 6.698e-5, 8.038e-5, 9.707e-5, 7.260e-3, 3.978e-6],
    ),
    (
        "paper-robustness-tuned",
        [2.457e-6, 1.162e-4, 1.742e-3, 3.243e-7, 1.723e-6, 2.560e-8],
    ),
    (
        "rigid-body-nominal",
        [1.607e-6, 1.007e-5, 8.055e-6, 2.594e-6, 3.924e-6, 1.782e-6],
    ),
    (
        "rigid-body-robustness",
        [1.733e-6, 2.986e-5, 3.546e-5, 1.074e-4, 2.682e-3, 3.172e-5],
    ),
    (
        "paper / pid / dive",
        [2.960e-4, 3.935e-6, 3.149e-6, 3.618e-7, 3.959e-7, 1.927e-7],
    ),
    (
        "paper / lqr / dive",
        [1.02e-5, 1.28e-6, 1.03e-6, 3.37e-7, 3.13e-7, 2.151e-7],
    ),
    (
        "paper / backstepping / line",
        [1.433e-7, 2.532e-6, 2.026e-6, 2.395e-7, 3.230e-7, 1.194e-7],
    ),
    (
        "paper / backstepping / sine",
        [3.281e-7, 5.351e-6, 4.281e-6, 3.544e-7, 7.975e-7, 1.389e-7],
    ),
    (
        "paper / pid / sine",
        [3.330e-4, 2.030e-6, 1.625e-6, 2.941e-5, 1.668e-5, 2.938e-5],
    ),
    (
        "paper / lqr / line",
        [9.70e-6, 8.52e-7, 6.82e-7, 2.93e-7, 4.03e-7, 1.789e-7],
    ),
];

/// The bound on each quantity: ten times the measured value.
const MARGIN: f64 = 10.0;

#[test]
fn the_f32_controllers_drift_within_ten_times_the_measured_values() {
    let cases = drift::cases();
    assert_eq!(cases.len(), MEASURED.len());
    for (case, (name, measured)) in cases.iter().zip(&MEASURED) {
        assert_eq!(case.name, *name);
        let d = drift::measure(case);
        let got = [
            d.thrust,
            d.s_c,
            d.w1c,
            d.position,
            d.pitch,
            (d.final_f32 - d.final_f64).abs(),
        ];
        let what = [
            "thrust",
            "s_c",
            "w1c",
            "position drift",
            "pitch drift",
            "final error",
        ];
        for ((what, got), measured) in what.iter().zip(got).zip(measured) {
            assert!(
                got <= MARGIN * measured,
                "{name}: {what} {got:e} above {MARGIN} x {measured:e}"
            );
        }
        // The deployment tracks as well as the f64 loop: its final error is the f64 one within
        // a millimetre (the bound above is tighter still).
        assert!(d.final_f64.is_finite() && (d.final_f32 - d.final_f64).abs() < 1e-3);
        // Really single precision: the f32 law's commands differ from the f64 ones, at (almost)
        // every sample, and the closed loops part.
        assert!(
            d.differing * 10 >= d.samples * 9,
            "{name}: only {} of {} f32 commands differ from the f64 ones",
            d.differing,
            d.samples
        );
        assert!(d.thrust > 0.0 && d.w1c > 0.0 && d.position > 0.0 && d.pitch > 0.0);
    }
}
