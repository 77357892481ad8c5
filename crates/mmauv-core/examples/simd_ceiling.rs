//! How much faster than one `f64` at a time this CPU computes the lanes' arithmetic: the ceiling
//! of the SIMD lanes' speed-up over the scalar path on code that is all multiplies and adds.
//!
//! Twelve independent chains `x <- x * m + c` (a multiply and an add per element, never fused,
//! as every [`Real`] operation) are run in [`f64`] and in the engine's lanes ([`Isa::run_wide`]:
//! four `f64` per vector on AVX2 and the baseline, eight on AVX-512); the time per element is
//! their throughput, since twelve chains cover the latency of both operations. Printed: ns per
//! element-operation (one multiply and one add) for each, and their ratio, the best of `REPS`.
//!
//! A CPU whose vector units are narrower than its registers (some run a 256-bit AVX2 operation
//! as two 128-bit halves) gains less from lanes of four than four times; no code written in
//! those lanes beats this ratio on arithmetic alone.
//!
//! `cargo run --release -p mmauv-core --example simd_ceiling`

use std::hint::black_box;
use std::time::Instant;

use mmauv_core::Real;
use mmauv_core::batch::{Isa, OnWidths, Simd, x4, x8};

/// Independent chains per run.
const CHAINS: usize = 12;
/// Steps of each chain per timing.
const STEPS: usize = 20_000_000;
/// Timings kept the best of.
const REPS: usize = 5;

/// `STEPS` steps of `CHAINS` chains in `R`; the elements per second.
#[inline(always)]
fn chains<R: Real>(cx: R::Cx) -> f64 {
    let m = R::splat(cx, black_box(0.999_999));
    let c = R::splat(cx, black_box(1e-7));
    let mut x: [R; CHAINS] = core::array::from_fn(|i| R::splat(cx, 1.0 + i as f64));
    let t0 = Instant::now();
    for _ in 0..STEPS {
        for v in x.iter_mut() {
            *v = *v * m + c;
        }
    }
    let s = t0.elapsed().as_secs_f64();
    black_box(x);
    (STEPS * CHAINS * R::LANES) as f64 / s
}

/// [`chains`] in the engine's lanes of the instruction set at hand.
struct Lanes;

impl OnWidths for Lanes {
    type Output = f64;
    fn x4<S: Simd>(self, simd: S) -> f64 {
        simd.vectorize(
            #[inline(always)]
            || chains::<x4::F<S>>(simd),
        )
    }
    fn x8<S: Simd>(self, simd: S) -> f64 {
        simd.vectorize(
            #[inline(always)]
            || chains::<x8::F<S>>(simd),
        )
    }
}

fn main() {
    let best = |f: &dyn Fn() -> f64| (0..REPS).map(|_| f()).fold(0.0, f64::max);
    let scalar = best(&|| chains::<f64>(()));
    println!(
        "f64, one at a time:                 {:.3} ns per element (multiply and add)",
        1e9 / scalar
    );
    for isa in [Isa::Best, Isa::Baseline] {
        let lanes = best(&|| isa.run_wide(Lanes));
        println!(
            "{:<7} lanes of {}:                 {:.3} ns per element, {:.2} times f64",
            isa.name(),
            isa.lanes(),
            1e9 / lanes,
            lanes / scalar
        );
    }
}
