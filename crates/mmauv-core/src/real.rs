//! The numbers the math is written in: one [`Real`] for a single run (`f64`), for several runs
//! at once in SIMD lanes (the vectors of [`crate::batch`]), and for a flight computer whose FPU
//! has single precision only ([`F32`]).
//!
//! The plants, controllers, references and disturbance terms are written once, generic over
//! [`Real`]. A branch on a value becomes a [`Real::select`] of both arms: for `f64` that is an
//! `if` on a `bool`, and gives the values the `if` gives; in lanes each lane takes its own arm.
//! Every operation is the IEEE 754 one, lane by lane, never fused (Rust does not contract
//! `a * b + c`, and nothing here calls `mul_add`), and `sin`/`cos` follow `libm`'s algorithm
//! in every lane. So each lane of a batch computes exactly what the `f64` code computes for its
//! run, bit for bit, by construction.
//!
//! Constants are written as `f64` on the right of an operator (`x * 2.0`, `x + 1.0`) or made
//! with [`Real::splat`] in the context of a value at hand ([`Real::cx`]): a SIMD vector carries
//! its instruction set. Products with a constant are written with the constant on the right:
//! IEEE multiplication is commutative, so `x * 2.0` is `2.0 * x` bit for bit.
//!
//! On a concrete `f64` (outside code generic over `R`), `x.sin()` and `x.sin_cos()` are std's
//! inherent methods, not these: call `crate::math`'s (or `Real::sin_cos(x)`) there, so that
//! every path computes `libm`'s values.
//!
//! A struct of numbers is written generic (`State<R = f64>`), and the `f64` form gathers into
//! and scatters from lanes with [`Soa`] (implemented with [`soa!`](crate::soa)).

use core::fmt::Debug;
use core::ops::{Add, AddAssign, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// One condition per lane: the result of a comparison of [`Real`]s (`bool` for `f64`).
pub trait Mask:
    Copy + Debug + BitAnd<Output = Self> + BitOr<Output = Self> + Not<Output = Self>
{
    /// True when the condition holds in every lane.
    fn all(self) -> bool;
    /// True when the condition holds in some lane.
    fn any(self) -> bool;
}

impl Mask for bool {
    #[inline(always)]
    fn all(self) -> bool {
        self
    }
    #[inline(always)]
    fn any(self) -> bool {
        self
    }
}

/// A real number, or one per lane of a SIMD vector: what the model, the controllers, the
/// references and the disturbance terms are written in (module documentation above).
pub trait Real:
    Copy
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    /// One condition per lane.
    type Mask: Mask;
    /// What a constant needs besides its value: nothing for a scalar, the instruction set for
    /// SIMD vectors.
    type Cx: Copy;
    /// Runs computed at once.
    const LANES: usize;

    /// The context of this value, for constants next to it.
    fn cx(self) -> Self::Cx;
    /// `x` in every lane (rounded to the nearest for [`F32`]).
    fn splat(cx: Self::Cx, x: f64) -> Self;
    /// Lane `j` is `f(j)`.
    fn from_fn(cx: Self::Cx, f: impl FnMut(usize) -> f64) -> Self;
    /// The value of lane `j` (`j < LANES`).
    fn lane(self, j: usize) -> f64;
    /// The mask whose lane `j` is `f(j)`.
    fn mask_from_fn(cx: Self::Cx, f: impl FnMut(usize) -> bool) -> Self::Mask;
    /// Lane `j` of `m`.
    fn mask_lane(m: Self::Mask, j: usize) -> bool;

    /// Per lane: `a` where `m` is set, `b` elsewhere (a lane's `if`).
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// `self < other`, per lane (false with a NaN).
    fn lt(self, other: Self) -> Self::Mask;
    /// `self > other`, per lane.
    fn gt(self, other: Self) -> Self::Mask;
    /// `self <= other`, per lane.
    fn le(self, other: Self) -> Self::Mask;
    /// `self >= other`, per lane.
    fn ge(self, other: Self) -> Self::Mask;
    /// `self == other`, per lane (IEEE: `-0 == 0`, a NaN equals nothing).
    fn eq(self, other: Self) -> Self::Mask;

    /// `|self|`.
    fn abs(self) -> Self;
    /// `sin(self)`, by `libm`'s algorithm in every lane.
    fn sin(self) -> Self;
    /// `(sin(self), cos(self))`, by `libm`'s `sincos` algorithm in every lane (each the same as
    /// `sin` and `cos` alone, bit for bit).
    fn sin_cos(self) -> (Self, Self);

    /// `f()`, compiled for this context's instruction set: code reached from a function that
    /// is not inlined into the lanes' loop (a rare, large step such as the LQR's design) runs
    /// its `#[inline(always)]` math inside this call.
    fn vectorize<T>(cx: Self::Cx, f: impl FnOnce() -> T) -> T;

    /// The constant `x` in this value's context.
    #[inline(always)]
    fn c(self, x: f64) -> Self {
        Self::splat(self.cx(), x)
    }
}

impl Real for f64 {
    type Mask = bool;
    type Cx = ();
    const LANES: usize = 1;

    #[inline(always)]
    fn cx(self) {}
    #[inline(always)]
    fn splat((): (), x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn from_fn((): (), mut f: impl FnMut(usize) -> f64) -> f64 {
        f(0)
    }
    #[inline(always)]
    fn lane(self, _j: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn mask_from_fn((): (), mut f: impl FnMut(usize) -> bool) -> bool {
        f(0)
    }
    #[inline(always)]
    fn mask_lane(m: bool, _j: usize) -> bool {
        m
    }
    #[inline(always)]
    fn select(m: bool, a: f64, b: f64) -> f64 {
        if m { a } else { b }
    }
    #[inline(always)]
    fn lt(self, other: f64) -> bool {
        self < other
    }
    #[inline(always)]
    fn gt(self, other: f64) -> bool {
        self > other
    }
    #[inline(always)]
    fn le(self, other: f64) -> bool {
        self <= other
    }
    #[inline(always)]
    fn ge(self, other: f64) -> bool {
        self >= other
    }
    #[inline(always)]
    fn eq(self, other: f64) -> bool {
        self == other
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn sin(self) -> f64 {
        libm::sin(self)
    }
    #[inline(always)]
    fn vectorize<T>((): (), f: impl FnOnce() -> T) -> T {
        f()
    }
    #[inline(always)]
    fn sin_cos(self) -> (f64, f64) {
        libm::sincos(self)
    }
}

/// Single precision, for flight computers whose FPU has no double precision (a Cortex-M4F).
///
/// A newtype of `f32` so that constants written in `f64` (`x * 2.0`) are rounded to `f32` where
/// they meet it; `sin` and `cos` are `libm`'s `sinf` and `cosf`. The simulator's own results
/// never use it: it is for controllers compiled for such a computer, and for measuring how far
/// their commands drift from the `f64` ones (`docs/model.md` §15, `examples/f32_drift.rs`).
#[derive(Clone, Copy, Debug, Default, PartialEq, PartialOrd)]
pub struct F32(pub f32);

macro_rules! f32_ops {
    ($($tr:ident $f:ident $op:tt),*) => {$(
        impl $tr for F32 {
            type Output = F32;
            #[inline(always)]
            fn $f(self, o: F32) -> F32 {
                F32(self.0 $op o.0)
            }
        }
        impl $tr<f64> for F32 {
            type Output = F32;
            #[inline(always)]
            fn $f(self, o: f64) -> F32 {
                F32(self.0 $op o as f32)
            }
        }
    )*};
}
f32_ops!(Add add +, Sub sub -, Mul mul *, Div div /);

impl Neg for F32 {
    type Output = F32;
    #[inline(always)]
    fn neg(self) -> F32 {
        F32(-self.0)
    }
}

impl AddAssign for F32 {
    #[inline(always)]
    fn add_assign(&mut self, o: F32) {
        self.0 += o.0;
    }
}

impl Real for F32 {
    type Mask = bool;
    type Cx = ();
    const LANES: usize = 1;

    #[inline(always)]
    fn cx(self) {}
    #[inline(always)]
    fn splat((): (), x: f64) -> F32 {
        F32(x as f32)
    }
    #[inline(always)]
    fn from_fn((): (), mut f: impl FnMut(usize) -> f64) -> F32 {
        F32(f(0) as f32)
    }
    #[inline(always)]
    fn lane(self, _j: usize) -> f64 {
        f64::from(self.0)
    }
    #[inline(always)]
    fn mask_from_fn((): (), mut f: impl FnMut(usize) -> bool) -> bool {
        f(0)
    }
    #[inline(always)]
    fn mask_lane(m: bool, _j: usize) -> bool {
        m
    }
    #[inline(always)]
    fn select(m: bool, a: F32, b: F32) -> F32 {
        if m { a } else { b }
    }
    #[inline(always)]
    fn lt(self, other: F32) -> bool {
        self.0 < other.0
    }
    #[inline(always)]
    fn gt(self, other: F32) -> bool {
        self.0 > other.0
    }
    #[inline(always)]
    fn le(self, other: F32) -> bool {
        self.0 <= other.0
    }
    #[inline(always)]
    fn ge(self, other: F32) -> bool {
        self.0 >= other.0
    }
    #[inline(always)]
    fn eq(self, other: F32) -> bool {
        self.0 == other.0
    }
    #[inline(always)]
    fn abs(self) -> F32 {
        F32(libm::fabsf(self.0))
    }
    #[inline(always)]
    fn sin(self) -> F32 {
        F32(libm::sinf(self.0))
    }
    #[inline(always)]
    fn vectorize<T>((): (), f: impl FnOnce() -> T) -> T {
        f()
    }
    #[inline(always)]
    fn sin_cos(self) -> (F32, F32) {
        let (s, c) = libm::sincosf(self.0);
        (F32(s), F32(c))
    }
}

/// `sat(a)` of Remark 1 in every lane: `a` clamped to `[lo, hi]`; a NaN stays NaN.
#[inline(always)]
pub fn saturate<R: Real>(a: R, lo: R, hi: R) -> R {
    R::select(a.lt(lo), lo, R::select(a.gt(hi), hi, a))
}

/// A struct of `f64`s whose form in any [`Real`] is `Lanes<R>`: gathered from one value per
/// lane, and scattered back. Implemented with [`soa!`](crate::soa) for the generic structs of
/// the math (`State<R>`, `Model<R>`, a controller's parameters, ...).
pub trait Soa: Sized {
    /// The same struct in `R`.
    type Lanes<R: Real>: Copy;
    /// The struct whose lane `j` is `of(j)`.
    fn gather<R: Real>(cx: R::Cx, of: impl Fn(usize) -> Self + Copy) -> Self::Lanes<R>;
    /// Lane `j` of `v`.
    fn lane<R: Real>(v: &Self::Lanes<R>, j: usize) -> Self;
}

impl Soa for f64 {
    type Lanes<R: Real> = R;
    #[inline(always)]
    fn gather<R: Real>(cx: R::Cx, of: impl Fn(usize) -> f64 + Copy) -> R {
        R::from_fn(cx, of)
    }
    #[inline(always)]
    fn lane<R: Real>(v: &R, j: usize) -> f64 {
        v.lane(j)
    }
}

/// A condition: a [`Mask`] in lanes.
impl Soa for bool {
    type Lanes<R: Real> = R::Mask;
    #[inline(always)]
    fn gather<R: Real>(cx: R::Cx, of: impl Fn(usize) -> bool + Copy) -> R::Mask {
        R::mask_from_fn(cx, of)
    }
    #[inline(always)]
    fn lane<R: Real>(v: &R::Mask, j: usize) -> bool {
        R::mask_lane(*v, j)
    }
}

impl<T: Soa + Copy, const N: usize> Soa for [T; N] {
    type Lanes<R: Real> = [T::Lanes<R>; N];
    #[inline(always)]
    fn gather<R: Real>(cx: R::Cx, of: impl Fn(usize) -> Self + Copy) -> Self::Lanes<R> {
        core::array::from_fn(|i| T::gather::<R>(cx, move |j| of(j)[i]))
    }
    #[inline(always)]
    fn lane<R: Real>(v: &Self::Lanes<R>, j: usize) -> Self {
        core::array::from_fn(|i| T::lane::<R>(&v[i], j))
    }
}

/// Implements [`Soa`] for `Name<f64>` of a struct `Name<R>` whose listed fields are numbers
/// (or [`Soa`] structs) in `R`; the fields after `;` are the same in every lane (a law's
/// variant, a mode), taken from lane 0 and given back to every lane.
///
/// ```ignore
/// soa!(State { x, y, theta, u, v, r, s, s_dot, w1 });
/// soa!(PointMassServo { model, gains; law });
/// ```
#[macro_export]
macro_rules! soa {
    ($name:ident { $($f:ident),* $(,)? $(; $($u:ident),* $(,)?)? }) => {
        impl $crate::real::Soa for $name<f64> {
            type Lanes<R: $crate::real::Real> = $name<R>;
            #[inline(always)]
            fn gather<R: $crate::real::Real>(
                cx: R::Cx,
                of: impl Fn(usize) -> Self + Copy,
            ) -> $name<R> {
                $name {
                    $($f: $crate::real::Soa::gather::<R>(cx, move |j| of(j).$f),)*
                    $($($u: of(0).$u,)*)?
                }
            }
            #[inline(always)]
            fn lane<R: $crate::real::Real>(v: &$name<R>, j: usize) -> Self {
                $name {
                    $($f: $crate::real::Soa::lane::<R>(&v.$f, j),)*
                    $($($u: v.$u,)*)?
                }
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scalar_select_is_an_if_and_saturate_is_remark_1() {
        assert_eq!(f64::select(true, 1.0, 2.0), 1.0);
        assert_eq!(f64::select(false, 1.0, 2.0), 2.0);
        assert_eq!(saturate(-1.0, 0.0, 500.0), 0.0);
        assert_eq!(saturate(501.0, 0.0, 500.0), 500.0);
        assert_eq!(saturate(3.0, 0.0, 500.0), 3.0);
        assert!(saturate(f64::NAN, 0.0, 1.0).is_nan());
        assert_eq!(Real::sin_cos(0.3), libm::sincos(0.3));
    }

    #[test]
    fn f32_rounds_its_constants_and_uses_single_precision_functions() {
        let x = F32(0.1);
        assert_eq!((x * 3.0).0, 0.1f32 * 3.0f32);
        assert_eq!(x.sin().0, libm::sinf(0.1));
        assert_eq!(F32::splat((), 0.1).0, 0.1f32);
        assert_eq!(x.lane(0), f64::from(0.1f32));
    }
}
