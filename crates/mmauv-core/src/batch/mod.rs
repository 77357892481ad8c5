//! Several closed loops at once, in SIMD lanes: the vectors the batched campaign engine
//! computes in.
//!
//! A campaign runs the same closed loop many times with different values. Here several runs
//! advance together, one per lane of a vector, in structure of arrays: a `State<F<S>>` holds
//! each of the nine states as one vector. The math is not here: the plants, the laws, the
//! references and the disturbance terms are written once over [`crate::Real`], and
//! [`crate::kinds`] gathers them for the lanes. What is here is what makes a vector a
//! [`crate::Real`], compiled for two widths, each module with its own `LANES` and vector types
//! `F` (`f64`), `M` (masks):
//! - [`x4`]: four runs, `fearless_simd`'s `f64x4`;
//! - [`x8`]: eight runs, `f64x8`;
//!
//! and in each, [`x4::trig`]: `sin` and `sin_cos` following `libm`'s algorithm lane by lane.
//! Besides: [`EnvLanes`], the disturbance's terms of each lane's run with the cache of their
//! values the RK4 stages share.
//!
//! Everything is generic over the instruction set `S` ([`Simd`]): the `mmauv` crate's engine
//! picks it when it starts ([`Isa`]) and runs each tick in that instruction set's context
//! ([`Simd::vectorize`]). [`Isa::run_wide`] pairs each instruction set with the width that
//! fits its registers: eight lanes in one 512-bit register per vector on AVX-512, four in one
//! 256-bit register on AVX2, four in two 128-bit registers on the target's baseline (SSE2 on
//! x86-64). The results are the same for all: IEEE 754 operations lane by lane, never fused.
//!
//! # Bit-identical lanes
//! Every lane computes exactly what the scalar code computes for its run, by construction: the
//! scalar code is the same generic code at `f64`, branches are [`crate::Real::select`] (an `if`
//! at `f64`), and `sin`/`cos` follow the same algorithm ([`x4::trig`]). The tests of this module
//! (`tests.rs`, `tests_baselines.rs`, `tests_more.rs`: every plant, law and reference, both
//! widths, every instruction set the CPU has) and of the `mmauv` crate (whole campaigns against
//! the scalar path, byte for byte) check it.
//!
//! What needs the scalar code stays there: the caller (the `mmauv` crate's campaign engine)
//! finishes each lane's step with [`crate::Plant::step_from`] from the lanes' first RK4 step
//! (the impact search when the step would carry the mass past an end of its slot), checks each
//! lane's state for divergence, samples any reference without a closed form in lanes and
//! records the samples' envelopes lane by lane.

mod env;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_baselines;
#[cfg(test)]
mod tests_more;

pub use env::{EnvCache, EnvLanes, MAX_TERMS};
pub use fearless_simd::Simd;
/// The traits of `fearless_simd`'s vectors (their methods), for code on lanes elsewhere.
pub use fearless_simd::prelude;

/// The vectors of one number of lanes: the same files (`real`, `trig`) compiled once per
/// width, each with its own [`LANES`](x4::LANES) and vector types.
macro_rules! width {
    ($(#[$doc:meta])* $name:ident, $n:literal, $f:ident, $m:ident, $u:ident) => {
        $(#[$doc])*
        #[path = "."]
        // The same files in each width's module, on purpose.
        #[allow(clippy::duplicate_mod)]
        pub mod $name {
            /// Runs per batch: the lanes of [`F`].
            pub const LANES: usize = $n;
            /// One value of each of the [`LANES`] runs, in instruction set `S`.
            pub type F<S> = fearless_simd::$f<S>;
            /// One condition per lane (a comparison's result).
            pub type M<S> = fearless_simd::$m<S>;
            /// The bits of each lane.
            type U<S> = fearless_simd::$u<S>;

            mod real;
            pub mod trig;

            pub use super::{Isa, OnLanes, Simd, prelude};
            pub use real::{is_set, lanes, mask, splat};
        }
    };
}

width!(
    /// Four runs at once: a vector is one 256-bit register on AVX2 and AVX-512, two 128-bit
    /// ones on SSE2 and Neon. The engine's width on every instruction set but AVX-512.
    x4, 4, f64x4, mask64x4, u64x4
);
width!(
    /// Eight runs at once: a vector is one 512-bit register on AVX-512 (the engine's width
    /// there, [`Isa::lanes`]), two or four narrower ones elsewhere (where the tests run it).
    x8, 8, f64x8, mask64x8, u64x8
);

/// An operation on lanes of any instruction set, for [`Isa::run`] (a closure cannot be generic).
pub trait OnLanes {
    /// What the operation returns.
    type Output;
    /// The operation in instruction set `S`.
    fn run<S: Simd>(self, simd: S) -> Self::Output;
}

/// An operation on lanes of the width the engine takes in each instruction set, for
/// [`Isa::run_wide`]: [`x8`] on AVX-512, [`x4`] elsewhere.
pub trait OnWidths {
    /// What the operation returns.
    type Output;
    /// The operation on four lanes ([`x4`]) in instruction set `S`.
    fn x4<S: Simd>(self, simd: S) -> Self::Output;
    /// The operation on eight lanes ([`x8`]) in instruction set `S`.
    fn x8<S: Simd>(self, simd: S) -> Self::Output;
}

/// An [`OnWidths`] on four lanes, as an [`OnLanes`].
struct Four<O>(O);

impl<O: OnWidths> OnLanes for Four<O> {
    type Output = O::Output;
    fn run<S: Simd>(self, simd: S) -> O::Output {
        self.0.x4(simd)
    }
}

/// An [`OnLanes`] as an [`OnWidths`]: the same operation whichever width the instruction set
/// takes.
struct AnyWidth<O>(O);

impl<O: OnLanes> OnWidths for AnyWidth<O> {
    type Output = O::Output;
    fn x4<S: Simd>(self, simd: S) -> O::Output {
        self.0.run(simd)
    }
    fn x8<S: Simd>(self, simd: S) -> O::Output {
        self.0.run(simd)
    }
}

/// The instruction set the lanes run in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Isa {
    /// The best the CPU has (detected at run time, with the `std` feature): AVX-512 (the Ice
    /// Lake set: 32 registers of 512 bits, which hold eight lanes each in [`Isa::run_wide`],
    /// mask registers, and constants broadcast within an instruction), else AVX2 (x86-64-v3),
    /// else the baseline.
    #[default]
    Best,
    /// AVX2 where the CPU has it, even one with AVX-512; the baseline otherwise.
    Avx2,
    /// The target's baseline: SSE2 on x86-64, Neon on aarch64, scalar code where there is no
    /// SIMD.
    Baseline,
}

/// The instruction sets [`Isa::run`] can pick on x86-64.
#[cfg(all(feature = "std", target_arch = "x86_64"))]
enum X86 {
    Avx512(fearless_simd::x86::Avx512),
    Avx2(fearless_simd::x86::Avx2),
}

impl Isa {
    /// Runs `op` in this instruction set. Only these three are compiled, not every level
    /// `fearless_simd` knows, to keep the build and the binary small. The hot code establishes
    /// the instruction set's context itself ([`Simd::vectorize`]). Each lane's results are the
    /// same in all of them, bit for bit: the same operations in the same order, and no fused
    /// multiply-add (Rust does not contract `a * b + c`).
    pub fn run<O: OnLanes>(self, op: O) -> O::Output {
        self.run_wide(AnyWidth(op))
    }

    /// Runs `op` in this instruction set on the engine's lanes for it: eight lanes in one
    /// 512-bit register per vector on AVX-512 ([`x8`]), four in one 256-bit register on AVX2
    /// and two 128-bit ones on the baseline ([`x4`]; eight would not fit their 16 registers).
    /// Only these three pairs are compiled.
    pub fn run_wide<O: OnWidths>(self, op: O) -> O::Output {
        #[cfg(all(feature = "std", target_arch = "x86_64"))]
        match self.x86() {
            Some(X86::Avx512(avx512)) => return op.x8(avx512),
            Some(X86::Avx2(avx2)) => return op.x4(avx2),
            None => {}
        }
        Self::baseline(Four(op))
    }

    /// The runs [`Isa::run_wide`] advances at once on this CPU.
    pub fn lanes(self) -> usize {
        #[cfg(all(feature = "std", target_arch = "x86_64"))]
        if let Some(X86::Avx512(_)) = self.x86() {
            return x8::LANES;
        }
        x4::LANES
    }

    /// The instruction set [`Isa::run`] picks on this CPU, by name.
    pub fn name(self) -> &'static str {
        #[cfg(all(feature = "std", target_arch = "x86_64"))]
        match self.x86() {
            Some(X86::Avx512(_)) => return "AVX-512",
            Some(X86::Avx2(_)) => return "AVX2",
            None => {}
        }
        if cfg!(target_arch = "x86_64") {
            "SSE2"
        } else if cfg!(target_arch = "aarch64") {
            "Neon"
        } else {
            "the target's baseline"
        }
    }

    /// What this picks beyond the baseline on this CPU.
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    fn x86(self) -> Option<X86> {
        let level = fearless_simd::Level::new();
        match self {
            Isa::Best => level
                .as_avx512()
                .map(X86::Avx512)
                .or_else(|| level.as_avx2().map(X86::Avx2)),
            Isa::Avx2 => level.as_avx2().map(X86::Avx2),
            Isa::Baseline => None,
        }
    }

    fn baseline<O: OnLanes>(op: O) -> O::Output {
        #[cfg(target_arch = "x86_64")]
        {
            let sse2 = fearless_simd::Level::baseline()
                .as_sse2()
                .expect("SSE2 is x86-64's baseline");
            op.run(sse2)
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            fearless_simd::dispatch!(fearless_simd::Level::baseline(), simd => op.run(simd))
        }
    }
}
