//! [`Real`] for this width's vectors: each lane the `f64` operation, `sin` and `sin_cos` by
//! `libm`'s algorithm lane by lane ([`super::trig`]).

use fearless_simd::prelude::{Select, SimdBase, SimdFrom, SimdMask};

use super::{F, LANES, M, Simd, trig};
use crate::real::{Mask, Real};

impl<S: Simd> Mask for M<S> {
    #[inline(always)]
    fn all(self) -> bool {
        SimdMask::all_true(self)
    }
    #[inline(always)]
    fn any(self) -> bool {
        SimdMask::any_true(self)
    }
}

impl<S: Simd> Real for F<S> {
    type Mask = M<S>;
    type Cx = S;
    const LANES: usize = LANES;

    #[inline(always)]
    fn cx(self) -> S {
        self.simd
    }
    #[inline(always)]
    fn splat(cx: S, x: f64) -> Self {
        SimdBase::splat(cx, x)
    }
    #[inline(always)]
    fn from_fn(cx: S, f: impl FnMut(usize) -> f64) -> Self {
        F::simd_from(cx, core::array::from_fn::<f64, LANES, _>(f))
    }
    #[inline(always)]
    fn lane(self, j: usize) -> f64 {
        self[j]
    }
    #[inline(always)]
    fn mask_from_fn(cx: S, mut f: impl FnMut(usize) -> bool) -> M<S> {
        M::from_bitmask(cx, (0..LANES).map(|j| u64::from(f(j)) << j).sum())
    }
    #[inline(always)]
    fn mask_lane(m: M<S>, j: usize) -> bool {
        m.to_bitmask() & (1 << j) != 0
    }
    #[inline(always)]
    fn select(m: M<S>, a: Self, b: Self) -> Self {
        Select::select(m, a, b)
    }
    #[inline(always)]
    fn lt(self, other: Self) -> M<S> {
        SimdBase::simd_lt(self, other)
    }
    #[inline(always)]
    fn gt(self, other: Self) -> M<S> {
        SimdBase::simd_gt(self, other)
    }
    #[inline(always)]
    fn le(self, other: Self) -> M<S> {
        SimdBase::simd_le(self, other)
    }
    #[inline(always)]
    fn ge(self, other: Self) -> M<S> {
        SimdBase::simd_ge(self, other)
    }
    #[inline(always)]
    fn eq(self, other: Self) -> M<S> {
        SimdBase::simd_eq(self, other)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        SimdBase::abs(self)
    }
    #[inline(always)]
    fn sin(self) -> Self {
        trig::sin(self)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        trig::sin_cos(self)
    }
    #[inline(always)]
    fn vectorize<T>(cx: S, f: impl FnOnce() -> T) -> T {
        cx.vectorize(f)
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
    SimdBase::splat(simd, x)
}

/// The mask whose lane `j` is `on[j]`.
#[inline(always)]
pub fn mask<S: Simd>(simd: S, on: [bool; LANES]) -> M<S> {
    F::<S>::mask_from_fn(simd, |j| on[j])
}

/// True when lane `j` of `m` is set.
#[inline(always)]
pub fn is_set<S: Simd>(m: M<S>, j: usize) -> bool {
    F::<S>::mask_lane(m, j)
}
