//! Four closed loops at once, in SIMD lanes: the math of the batched campaign engine.
//!
//! A campaign runs the same closed loop many times with different values. Here four runs
//! advance together, one per lane of an [`F`] (`fearless_simd`'s `f64x4`), in structure of
//! arrays: [`StateLanes`] holds each of the nine states as one vector.
//!
//! Everything here is generic over the instruction set `S` ([`Simd`]): the `mmauv` crate's
//! engine picks it when it starts ([`Isa`]: AVX-512 or AVX2 where the CPU has it, one 256-bit
//! register per vector; the target's baseline otherwise, SSE2 on x86-64, two registers per
//! vector) and runs each tick in that instruction set's context ([`Simd::vectorize`]). The code
//! is the same for all, and so are the results: IEEE 754 operations lane by lane, never fused.
//! The scalar code stays the reference; this module is the same arithmetic written for lanes:
//!
//! - [`trig`]: `sin` and `sin_cos` following `libm`'s algorithm lane by lane;
//! - [`PaperLanes`]: the paper's model ([`crate::PaperModel`]) for four parameter sets, each lane
//!   in its own slot mode, and its RK4 step ([`PaperLanes::rk4`], [`crate::rk4`]'s stages);
//! - [`EnvLanes`]: a disturbance made of constant and sine terms ([`crate::DisturbanceTerm`]), in
//!   still water, each lane with its own values;
//! - [`BacksteppingLanes`]: [`crate::Backstepping`] with the analytic `alpha_dot` on the paper's
//!   point-mass law ([`crate::ServoLaw::Paper`]), for four controllers;
//! - [`PaperDiveLanes`]: the paper's desired trajectory ([`crate::reference::PaperDive`]) for
//!   four runs, each at its own time.
//!
//! # Bit-identical lanes
//! Every lane computes exactly what the scalar code computes for its run: the same operations
//! in the same order (Rust never contracts `a * b + c` into a fused multiply-add, and neither
//! path calls `mul_add`), branches turned into per-lane selections of values both computed the
//! scalar way (`saturate`, the guard on `A`, the slot modes), and `sin`/`cos` by the same
//! algorithm ([`trig`]). The tests of this module and of the `mmauv` crate compare lanes with
//! the scalar code bit for bit, and whole campaigns with the scalar path byte for byte.
//!
//! What needs the scalar code stays there: the caller (the `mmauv` crate's campaign engine)
//! finishes each lane's step with [`crate::Plant::step_from`] from the lanes' first RK4 step
//! (the impact search when the step would carry the mass past an end of its slot), checks each
//! lane's state for divergence, samples any other trajectory and records the samples lane by
//! lane.

/// Runs the test function `$f::<S>(simd)` in every instruction set [`Isa`] offers on this CPU.
#[cfg(test)]
macro_rules! on_every_isa {
    ($f:ident) => {{
        struct Op;
        impl $crate::batch::OnLanes for Op {
            type Output = ();
            fn run<S: $crate::batch::Simd>(self, simd: S) {
                $f(simd)
            }
        }
        $crate::batch::Isa::Best.run(Op);
        $crate::batch::Isa::Avx2.run(Op);
        $crate::batch::Isa::Baseline.run(Op);
    }};
}
#[cfg(test)]
pub(crate) use on_every_isa;

mod backstepping;
mod env;
mod paper;
mod reference;
pub mod trig;

pub use backstepping::{BacksteppingLanes, CommandLanes};
pub use env::{EnvLanes, MAX_TERMS};
pub use paper::{EnvCache, InputLanes, PaperLanes};
pub use reference::PaperDiveLanes;

pub use fearless_simd::Simd;
/// The traits of `fearless_simd`'s vectors (their methods), for code on lanes elsewhere.
pub use fearless_simd::prelude;
use fearless_simd::prelude::*;

use crate::{Model, RefSample, State};

/// Runs per batch: the lanes of [`F`].
pub const LANES: usize = 4;

/// One value of each of the [`LANES`] runs, in instruction set `S`.
pub type F<S> = fearless_simd::f64x4<S>;

/// One condition per lane (a comparison's result).
pub type M<S> = fearless_simd::mask64x4<S>;

/// An operation on lanes of any instruction set, for [`Isa::run`] (a closure cannot be generic).
pub trait OnLanes {
    /// What the operation returns.
    type Output;
    /// The operation in instruction set `S`.
    fn run<S: Simd>(self, simd: S) -> Self::Output;
}

/// The instruction set the lanes run in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Isa {
    /// The best the CPU has (detected at run time, with the `std` feature): AVX-512 (the Ice
    /// Lake set; the four lanes stay in 256-bit registers, of which it has 32, with mask
    /// registers and constants broadcast within an instruction), else AVX2 (x86-64-v3), else
    /// the baseline.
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
        #[cfg(all(feature = "std", target_arch = "x86_64"))]
        match self.x86() {
            Some(X86::Avx512(avx512)) => return op.run(avx512),
            Some(X86::Avx2(avx2)) => return op.run(avx2),
            None => {}
        }
        Self::baseline(op)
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

/// The vector of `a`'s values, lane by lane.
#[inline(always)]
pub fn lanes<S: Simd>(simd: S, a: [f64; LANES]) -> F<S> {
    F::simd_from(simd, a)
}

/// Every lane `x`.
#[inline(always)]
pub fn splat<S: Simd>(simd: S, x: f64) -> F<S> {
    F::splat(simd, x)
}

/// The mask whose lane `j` is `on[j]`.
#[inline(always)]
pub fn mask<S: Simd>(simd: S, on: [bool; LANES]) -> M<S> {
    M::from_bitmask(simd, (0..LANES).map(|j| u64::from(on[j]) << j).sum())
}

/// True when lane `j` of `m` is set.
#[inline(always)]
pub fn is_set<S: Simd>(m: M<S>, j: usize) -> bool {
    m.to_bitmask() & (1 << j) != 0
}

/// The nine states of four runs, one vector each (structure of arrays).
#[derive(Clone, Copy, Debug)]
#[allow(missing_docs)] // the fields of `State`, one lane per run
pub struct StateLanes<S: Simd> {
    pub x: F<S>,
    pub y: F<S>,
    pub theta: F<S>,
    pub u: F<S>,
    pub v: F<S>,
    pub r: F<S>,
    pub s: F<S>,
    pub s_dot: F<S>,
    pub w1: F<S>,
}

impl<S: Simd> StateLanes<S> {
    /// The states of four runs (read where they are: no copy of them is made).
    #[inline(always)]
    pub fn from_states(simd: S, states: [&State; LANES]) -> Self {
        let field = |f: fn(&State) -> f64| lanes(simd, states.map(f));
        StateLanes {
            x: field(|s| s.x),
            y: field(|s| s.y),
            theta: field(|s| s.theta),
            u: field(|s| s.u),
            v: field(|s| s.v),
            r: field(|s| s.r),
            s: field(|s| s.s),
            s_dot: field(|s| s.s_dot),
            w1: field(|s| s.w1),
        }
    }

    /// The state of each run.
    #[inline(always)]
    pub fn to_states(&self) -> [State; LANES] {
        let [x, y, theta, u, v, r, s, s_dot, w1] = [
            self.x, self.y, self.theta, self.u, self.v, self.r, self.s, self.s_dot, self.w1,
        ]
        .map(<[f64; LANES]>::from);
        core::array::from_fn(|j| State {
            x: x[j],
            y: y[j],
            theta: theta[j],
            u: u[j],
            v: v[j],
            r: r[j],
            s: s[j],
            s_dot: s_dot[j],
            w1: w1[j],
        })
    }

    /// Per lane: `a`'s state where `mask` is set, `b`'s elsewhere.
    #[inline(always)]
    pub fn select(mask: M<S>, a: &Self, b: &Self) -> Self {
        StateLanes {
            x: mask.select(a.x, b.x),
            y: mask.select(a.y, b.y),
            theta: mask.select(a.theta, b.theta),
            u: mask.select(a.u, b.u),
            v: mask.select(a.v, b.v),
            r: mask.select(a.r, b.r),
            s: mask.select(a.s, b.s),
            s_dot: mask.select(a.s_dot, b.s_dot),
            w1: mask.select(a.w1, b.w1),
        }
    }

    /// `self + a k`, state by state (the RK4 stages' `x + a k`).
    #[inline(always)]
    fn axpy(&self, a: F<S>, k: &StateLanes<S>) -> StateLanes<S> {
        StateLanes {
            x: self.x + a * k.x,
            y: self.y + a * k.y,
            theta: self.theta + a * k.theta,
            u: self.u + a * k.u,
            v: self.v + a * k.v,
            r: self.r + a * k.r,
            s: self.s + a * k.s,
            s_dot: self.s_dot + a * k.s_dot,
            w1: self.w1 + a * k.w1,
        }
    }
}

/// [`Model`] for four lanes: the parameters and constant inverses that the plant
/// ([`PaperLanes`]) and the controllers ([`BacksteppingLanes`]) read, one parameter set per lane.
#[derive(Clone, Copy, Debug)]
#[allow(missing_docs)] // `Model`'s parameters and inverses, one lane per run
pub struct ModelLanes<S: Simd> {
    pub m11: F<S>,
    pub m22: F<S>,
    pub m33: F<S>,
    pub x_u: F<S>,
    pub x_uu: F<S>,
    pub y_v: F<S>,
    pub y_vv: F<S>,
    pub n_r: F<S>,
    pub n_rr: F<S>,
    pub g: F<S>,
    pub mass: F<S>,
    pub inv_m11: F<S>,
    pub inv_m22: F<S>,
    pub inv_mass: F<S>,
    pub inv_lag: F<S>,
    pub munk: F<S>,
    pub mg: F<S>,
    pub restoring: F<S>,
    pub half_slot: F<S>,
}

impl<S: Simd> ModelLanes<S> {
    /// The models of four runs.
    pub fn new(simd: S, models: &[&Model; LANES]) -> Self {
        let f = |g: fn(&Model) -> f64| lanes(simd, core::array::from_fn(|j| g(models[j])));
        ModelLanes {
            m11: f(|m| m.vehicle().m11),
            m22: f(|m| m.vehicle().m22),
            m33: f(|m| m.vehicle().m33),
            x_u: f(|m| m.vehicle().x_u),
            x_uu: f(|m| m.vehicle().x_uu),
            y_v: f(|m| m.vehicle().y_v),
            y_vv: f(|m| m.vehicle().y_vv),
            n_r: f(|m| m.vehicle().n_r),
            n_rr: f(|m| m.vehicle().n_rr),
            g: f(|m| m.vehicle().g),
            mass: f(|m| m.mass()),
            inv_m11: f(|m| m.inv_m11),
            inv_m22: f(|m| m.inv_m22),
            inv_mass: f(|m| m.inv_mass),
            inv_lag: f(|m| m.inv_lag),
            munk: f(|m| m.munk),
            mg: f(|m| m.mg),
            restoring: f(|m| m.restoring),
            half_slot: f(|m| m.half_slot),
        }
    }
}

/// The references of four runs at their sample times.
#[derive(Clone, Copy, Debug)]
pub struct RefLanes<S: Simd> {
    /// `q_d`.
    pub q: [F<S>; 2],
    /// `q_d_dot`.
    pub q_dot: [F<S>; 2],
    /// `q_d_ddot`.
    pub q_ddot: [F<S>; 2],
}

impl<S: Simd> RefLanes<S> {
    /// The references of four runs (read where they are).
    #[inline(always)]
    pub fn from_samples(simd: S, r: [&RefSample; LANES]) -> Self {
        let f = |g: fn(&RefSample) -> f64| lanes(simd, r.map(g));
        RefLanes {
            q: [f(|r| r.q[0]), f(|r| r.q[1])],
            q_dot: [f(|r| r.q_dot[0]), f(|r| r.q_dot[1])],
            q_ddot: [f(|r| r.q_ddot[0]), f(|r| r.q_ddot[1])],
        }
    }

    /// The reference of each run.
    #[inline(always)]
    pub fn to_samples(&self) -> [RefSample; LANES] {
        let [q0, q1, d0, d1, dd0, dd1] = [
            self.q[0],
            self.q[1],
            self.q_dot[0],
            self.q_dot[1],
            self.q_ddot[0],
            self.q_ddot[1],
        ]
        .map(<[f64; LANES]>::from);
        core::array::from_fn(|j| RefSample {
            q: [q0[j], q1[j]],
            q_dot: [d0[j], d1[j]],
            q_ddot: [dd0[j], dd1[j]],
        })
    }
}

/// `sat(a)` of Remark 1 ([`crate::saturate`]) in every lane: a NaN stays NaN.
#[inline(always)]
pub fn saturate<S: Simd>(a: F<S>, lo: F<S>, hi: F<S>) -> F<S> {
    a.simd_lt(lo).select(lo, a.simd_gt(hi).select(hi, a))
}

/// Per lane: `t` where `mask` is set, `f` elsewhere (a lane's `if`).
#[inline(always)]
fn pick<S: Simd>(mask: M<S>, t: F<S>, f: F<S>) -> F<S> {
    mask.select(t, f)
}
