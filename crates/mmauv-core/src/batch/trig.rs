//! `sin` and `sin_cos` of the lanes at once, bit-identical lane by lane to the scalar `libm`
//! functions the rest of the crate uses (`libm` 0.2.16: FreeBSD msun's `s_sin.c`, `s_sincos.c`,
//! `e_rem_pio2.c`, `k_sin.c`, `k_cos.c`).
//!
//! The scalar algorithm, per argument `x` with `ix` the high word of `|x|`:
//! 1. `|x| < 2^-27 sqrt(2)` (`sin`: `2^-26`): the result is `x` (and `cos` is 1);
//! 2. `|x| <= pi/4`: the kernels on `x` itself (`k_sin(x, 0, 0)`, `k_cos(x, 0)`);
//! 3. `|x| <= 9 pi/4`: `x - k pi/2` for `k = +-1 .. 4` chosen by ranges of `ix`, except near the
//!    multiples of `pi/2` themselves, where cancellation sends it to the medium path;
//! 4. `|x| < 2^20 pi/2` (medium): `n = rint(x 2/pi)`, `x - n pi/2` in two parts, with a second
//!    (and third) round when the first loses too many bits;
//! 5. larger, infinite or NaN: Payne-Hanek reduction, or `x - x`.
//!
//! Then `k_sin(y0, y1, 1)` and `k_cos(y0, y1)` of the reduced argument, swapped and negated by
//! the quadrant `n & 3`.
//!
//! Here every lane goes through the same straight-line code: the range tests of `ix` become
//! comparisons of `|x|` with the smallest double of each high word (`ix <= h` exactly when
//! `|x| < H(h + 1)`), the `k` of case 3 and the `n` of case 4 become one vector `f_n` (case 2
//! takes `f_n = 0`, for which the reduction returns `x` and `0` exactly), and the results are
//! selected per lane. Both forms of `k_sin` are computed only when the lanes need both. Lanes in
//! case 5 or needing the medium path's second round (an argument within about `2^-16` relative
//! of a multiple of `pi/2`) are rare: they are computed by the scalar `libm` function and put
//! back into their lane. Every operation is the scalar one, in the same order, without fused
//! multiply-adds, so each lane's result is the scalar function's bit for bit (the tests compare
//! millions of arguments, and every class of them).
//!
//! The usual cases are inlined where the functions are called, the rest out of line: for
//! [`sin_cos`] every lane in case 2, or in cases 2 and 3 with `k = +-1` (a pitch angle up to
//! about `3 pi/4`); for [`sin`] every lane in case 4 without a second round.

// The constants are msun's, digit for digit as `libm` writes them (more digits than an f64
// holds, and values near PI and FRAC_PI_2 that are not them), so that the two can be compared
// line by line.
#![allow(clippy::excessive_precision, clippy::approx_constant)]

use fearless_simd::prelude::*;


use super::{F, Isa, LANES, M, OnLanes, Simd, U};

const S1: f64 = -1.666_666_666_666_663_243_48e-1;
const S2: f64 = 8.333_333_333_322_489_461_24e-3;
const S3: f64 = -1.984_126_982_985_794_931_34e-4;
const S4: f64 = 2.755_731_370_707_006_767_89e-6;
const S5: f64 = -2.505_076_025_340_686_341_95e-8;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;

const C1: f64 = 4.166_666_666_666_660_190_37e-2;
const C2: f64 = -1.388_888_888_887_410_957_49e-3;
const C3: f64 = 2.480_158_728_947_672_941_78e-5;
const C4: f64 = -2.755_731_435_139_066_330_35e-7;
const C5: f64 = 2.087_572_321_298_174_827_90e-9;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

const TO_INT: f64 = 1.5 / f64::EPSILON;
const INV_PIO2: f64 = 6.366_197_723_675_813_824_33e-1;
const PIO2_1: f64 = 1.570_796_326_734_125_614_17;
const PIO2_1T: f64 = 6.077_100_506_506_192_249_32e-11;

/// The smallest non-negative double whose high word is `h`: `ix <= h` exactly when
/// `|x| < high(h + 1)`, for any `x` but NaN.
const fn high(h: u32) -> f64 {
    f64::from_bits((h as u64) << 32)
}

/// The power of two of each lane's exponent (`x` with its sign and mantissa bits cleared).
#[inline(always)]
fn exponent_of<S: Simd>(x: F<S>) -> F<S> {
    let bits: U<S> = x.bitcast();
    (bits & U::splat(x.simd, 0x7ff0_0000_0000_0000)).bitcast()
}

/// `k_sin(x, 0, 0)`.
#[inline(always)]
fn k_sin0<S: Simd>(x: F<S>) -> F<S> {
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x + v * (S1 + z * r)
}

/// `k_sin(x, y, 1)`.
#[inline(always)]
fn k_sin1<S: Simd>(x: F<S>, y: F<S>) -> F<S> {
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x - ((z * (0.5 * y - v * r) - y) - v * S1)
}

/// `k_cos(x, y)`.
#[inline(always)]
fn k_cos<S: Simd>(x: F<S>, y: F<S>) -> F<S> {
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
}

/// `x - f_n pi/2` as `y0 + y1`, in one round (`PIO2_1` and its tail `PIO2_1T`), as msun's
/// cases 3 and 4 compute it; for `f_n = 0` it is `x` and `0` exactly.
#[inline(always)]
fn one_round<S: Simd>(x: F<S>, f_n: F<S>) -> (F<S>, F<S>) {
    let r = x - f_n * PIO2_1;
    let w = f_n * PIO2_1T;
    let y0 = r - w;
    (y0, (r - y0) - w)
}

/// Where each lane's argument falls, and its reduction.
struct Reduced<S: Simd> {
    /// `|x| <= pi/4` (cases 1 and 2).
    small: M<S>,
    /// Case 1, below `tiny`.
    tiny: M<S>,
    /// Lanes left to the scalar function.
    slow: M<S>,
    /// The reduced argument `y0 + y1`.
    y0: F<S>,
    y1: F<S>,
    /// The quadrant `n & 3`, as 0.0 to 3.0.
    q: F<S>,
}

#[inline(always)]
fn in_word<S: Simd>(ax: F<S>, h: u32) -> M<S> {
    ax.simd_ge(high(h)) & ax.simd_lt(high(h + 1))
}

/// Cases 1 to 4 of the module doc for every lane; `tiny` is the high word below which the
/// function returns `x`.
#[inline(always)]
fn reduce<S: Simd>(x: F<S>, tiny: u32) -> Reduced<S> {
    let ax = x.abs();
    let small = ax.simd_lt(high(0x3fe9_21fb + 1));
    let tiny = ax.simd_lt(high(tiny));
    // Case 3: |x| ~<= 9 pi/4, by ranges; the multiples of pi/2 themselves go to case 4.
    let upto_5pio4 = ax.simd_lt(high(0x400f_6a7a + 1));
    let upto_9pio4 = ax.simd_lt(high(0x401c_463b + 1));
    let near_multiple = in_word(ax, 0x3ff9_21fb)
        | in_word(ax, 0x4009_21fb)
        | in_word(ax, 0x4012_d97c)
        | in_word(ax, 0x4019_21fb);
    let k = upto_5pio4.select(
        ax.simd_lt(high(0x4002_d97c + 1))
            .select(F::splat(x.simd, 1.0), F::splat(x.simd, 2.0)),
        ax.simd_lt(high(0x4015_fdbc + 1))
            .select(F::splat(x.simd, 3.0), F::splat(x.simd, 4.0)),
    );
    let by_range = upto_9pio4 & !near_multiple & !small;
    let medium_range = ax.simd_lt(high(0x4139_21fb));
    let medium = medium_range & !by_range & !small;
    // Case 4: n = rint(x 2/pi) (round to nearest by adding and subtracting 1.5 2^52).
    let f_n_medium = (x * INV_PIO2 + TO_INT) - TO_INT;
    let k_signed = x.simd_lt(0.0).select(-k, k);
    let f_n = small.select(F::splat(x.simd, 0.0), by_range.select(k_signed, f_n_medium));
    // One round, as both cases 3 and 4 do it.
    let (y0, y1) = one_round(x, f_n);
    // The medium path's second round is needed when y0's exponent is more than 16 below x's:
    // |y0| < 2^(e_x - 16), with 2^e_x the power of two of x's exponent.
    let pow2_x = exponent_of(x);
    let second_round = medium & y0.abs().simd_lt(pow2_x * (1.0 / 65536.0));
    let slow = !(medium_range | small) | second_round;
    // n & 3 of an integer-valued f_n: f_n - 4 rint(f_n / 4) is in -2..2, exactly.
    let q = f_n - 4.0 * ((f_n * 0.25 + TO_INT) - TO_INT);
    let q = q.simd_lt(0.0).select(q + 4.0, q);
    Reduced {
        small,
        tiny,
        slow,
        y0,
        y1,
        q,
    }
}

/// The sine kernel each lane needs: `k_sin(x, 0, 0)` for `|x| <= pi/4`, `k_sin(y0, y1, 1)`
/// otherwise (each computed only if some lane needs it).
#[inline(always)]
fn sine_kernel<S: Simd>(x: F<S>, red: &Reduced<S>) -> F<S> {
    if red.small.all_true() {
        k_sin0(x)
    } else if red.small.all_false() {
        k_sin1(red.y0, red.y1)
    } else {
        red.small.select(k_sin0(x), k_sin1(red.y0, red.y1))
    }
}

/// The lanes of `out` where `slow` is set, recomputed by the scalar `f`.
#[inline(never)]
fn patch<S: Simd>(out: F<S>, x: F<S>, slow: M<S>, f: fn(f64) -> f64) -> F<S> {
    let mut o = <[f64; LANES]>::from(out);
    let (x, slow) = (<[f64; LANES]>::from(x), slow.to_bitmask());
    for j in 0..LANES {
        if slow & (1 << j) != 0 {
            o[j] = f(x[j]);
        }
    }
    F::simd_from(out.simd, o)
}

/// `libm::sincos` of every lane: `(sin, cos)`.
#[inline(always)]
pub fn sin_cos<S: Simd>(x: F<S>) -> (F<S>, F<S>) {
    // The usual case of a pitch angle: every lane in case 2, the kernels on x itself.
    let ax = x.abs();
    let small = ax.simd_lt(high(0x3fe9_21fb + 1));
    let not_tiny = ax.simd_ge(high(0x3e46_a09e));
    if (small & not_tiny).all_true() {
        return (k_sin0(x), k_cos(x, F::splat(x.simd, 0.0)));
    }
    // A pitch angle beyond pi/4: every lane in case 2 or in case 3 with k = +-1 (|x| ~<= 3pi/4,
    // not near pi/2), the reduction, kernels and quadrants of `sin_cos_slow` for those lanes.
    let upto_3pio4 = ax.simd_lt(high(0x4002_d97c + 1)) & !in_word(ax, 0x3ff9_21fb);
    if (upto_3pio4 & not_tiny).all_true() {
        let one = F::splat(x.simd, 1.0);
        let negative = x.simd_lt(0.0);
        let k = negative.select(-one, one);
        let (y0, y1) = one_round(x, small.select(F::splat(x.simd, 0.0), k));
        let s = if small.all_false() {
            k_sin1(y0, y1)
        } else {
            small.select(k_sin0(x), k_sin1(y0, y1))
        };
        let c = k_cos(y0, y1);
        // Quadrants 0 (s, c), 1 (c, -s) for x > 0, 3 (-c, s) for x < 0.
        let sn = small.select(s, negative.select(-c, c));
        let cs = small.select(c, negative.select(s, -s));
        return (sn, cs);
    }
    sin_cos_any(x)
}

/// [`sin_cos`] of any lanes.
#[inline(never)]
fn sin_cos_any<S: Simd>(x: F<S>) -> (F<S>, F<S>) {
    // Its own function, out of the hot path: compiled for `x`'s instruction set here.
    x.simd.vectorize(
        #[inline(always)]
        || sin_cos_slow(x),
    )
}

#[inline(always)]
fn sin_cos_slow<S: Simd>(x: F<S>) -> (F<S>, F<S>) {
    let red = reduce(x, 0x3e46_a09e);
    let s = sine_kernel(x, &red);
    let c = k_cos(red.y0, red.y1);
    // Quadrants 0 (s, c), 1 (c, -s), 2 (-s, -c), 3 (-c, s).
    let q = red.q;
    let swap = q.simd_eq(1.0) | q.simd_eq(3.0);
    let neg_sin = q.simd_ge(2.0);
    let neg_cos = q.simd_eq(1.0) | q.simd_eq(2.0);
    let sn = swap.select(c, s);
    let cs = swap.select(s, c);
    let sn = neg_sin.select(-sn, sn);
    let cs = neg_cos.select(-cs, cs);
    let sn = red.tiny.select(x, sn);
    let cs = red.tiny.select(F::splat(x.simd, 1.0), cs);
    if red.slow.any_true() {
        (
            patch(sn, x, red.slow, |x| libm::sincos(x).0),
            patch(cs, x, red.slow, |x| libm::sincos(x).1),
        )
    } else {
        (sn, cs)
    }
}

/// `libm::sin` of every lane.
#[inline(always)]
pub fn sin<S: Simd>(x: F<S>) -> F<S> {
    // The usual case of a disturbance's phase: every lane in case 4 beyond the ranges of case 3.
    let ax = x.abs();
    if (ax.simd_ge(high(0x401c_463b + 1)) & ax.simd_lt(high(0x4139_21fb))).all_true() {
        let f_n = (x * INV_PIO2 + TO_INT) - TO_INT;
        let (y0, y1) = one_round(x, f_n);
        let pow2_x = exponent_of(x);
        if (y0.abs().simd_ge(pow2_x * (1.0 / 65536.0))).all_true() {
            let q = f_n - 4.0 * ((f_n * 0.25 + TO_INT) - TO_INT);
            let q = q.simd_lt(0.0).select(q + 4.0, q);
            let odd = q.simd_eq(1.0) | q.simd_eq(3.0);
            let s = k_sin1(y0, y1);
            let v = if odd.all_false() {
                s
            } else {
                odd.select(k_cos(y0, y1), s)
            };
            return q.simd_ge(2.0).select(-v, v);
        }
    }
    sin_any(x)
}

/// [`sin`] of any lanes.
#[inline(never)]
fn sin_any<S: Simd>(x: F<S>) -> F<S> {
    // Its own function, out of the hot path: compiled for `x`'s instruction set here.
    x.simd.vectorize(
        #[inline(always)]
        || sin_slow(x),
    )
}

#[inline(always)]
fn sin_slow<S: Simd>(x: F<S>) -> F<S> {
    let red = reduce(x, 0x3e50_0000);
    let s = sine_kernel(x, &red);
    let q = red.q;
    let odd = q.simd_eq(1.0) | q.simd_eq(3.0);
    let v = if odd.all_false() {
        s
    } else {
        odd.select(k_cos(red.y0, red.y1), s)
    };
    let v = q.simd_ge(2.0).select(-v, v);
    let v = red.tiny.select(x, v);
    if red.slow.any_true() {
        patch(v, x, red.slow, libm::sin)
    } else {
        v
    }
}

/// `out[k] = libm::sin(omega[k] t + phase[k])` for every `k`, a vector at a time in the instruction
/// set `isa` picks: for scalar code that takes several sine terms at one time (a disturbance's
/// channels). Each value is the scalar `libm::sin(omega[k] * t + phase[k])`, bit for bit. The
/// three slices have the same length, a multiple of [`LANES`].
pub fn sine_terms(isa: Isa, omega: &[f64], phase: &[f64], t: f64, out: &mut [f64]) {
    struct Op<'a> {
        omega: &'a [f64],
        phase: &'a [f64],
        t: f64,
        out: &'a mut [f64],
    }
    impl OnLanes for Op<'_> {
        type Output = ();
        #[inline(always)]
        fn run<S: Simd>(self, simd: S) {
            let Op {
                omega,
                phase,
                t,
                out,
            } = self;
            simd.vectorize(
                #[inline(always)]
                || {
                    let t = F::splat(simd, t);
                    let chunks = omega.chunks_exact(LANES).zip(phase.chunks_exact(LANES));
                    for ((w, p), o) in chunks.zip(out.chunks_exact_mut(LANES)) {
                        let x = F::from_slice(simd, w) * t + F::from_slice(simd, p);
                        sin(x).store_slice(o);
                    }
                },
            )
        }
    }
    debug_assert!(omega.len() == phase.len() && omega.len() == out.len());
    debug_assert!(omega.len().is_multiple_of(LANES));
    isa.run(Op {
        omega,
        phase,
        t,
        out,
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Checks `xs` in every instruction set.
    fn check(xs: [f64; LANES]) {
        struct Op([f64; LANES]);
        impl super::super::OnLanes for Op {
            type Output = ();
            fn run<S: Simd>(self, simd: S) {
                check_in(simd, self.0)
            }
        }
        for isa in [Isa::Best, Isa::Avx2, Isa::Baseline] {
            isa.run(Op(xs));
        }
        // The same arguments as sine terms `omega t + phase`, with t = 1 and t = 3.
        let phase: [f64; LANES] = core::array::from_fn(|j| 0.5 * xs[j]);
        for isa in [Isa::Best, Isa::Avx2, Isa::Baseline] {
            for t in [1.0, 3.0] {
                let mut out = [0.0; LANES];
                sine_terms(isa, &xs, &phase, t, &mut out);
                for j in 0..LANES {
                    let e = libm::sin(xs[j] * t + phase[j]);
                    assert_eq!(out[j].to_bits(), e.to_bits(), "sine_terms({:e})", xs[j]);
                }
            }
        }
    }

    fn check_in<S: Simd>(simd: S, xs: [f64; LANES]) {
        let v = F::simd_from(simd, xs);
        let (s, c) = sin_cos(v);
        let s1 = sin(v);
        for (j, &x) in xs.iter().enumerate() {
            let (es, ec) = libm::sincos(x);
            assert_eq!(s[j].to_bits(), es.to_bits(), "sincos.0({x:e})");
            assert_eq!(c[j].to_bits(), ec.to_bits(), "sincos.1({x:e})");
            let e = libm::sin(x);
            assert_eq!(s1[j].to_bits(), e.to_bits(), "sin({x:e})");
        }
    }

    /// A small xorshift generator, so that the test needs no dependency.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }
        fn uniform(&mut self) -> f64 {
            (self.next() >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn every_class_of_argument_matches_libm_bit_for_bit() {
        let pio2 = core::f64::consts::FRAC_PI_2;
        let mut special = vec![
            0.0,
            -0.0,
            1e-300,
            -5e-324,
            1e-9,
            2e-8,
            1.4e-8,
            1.5e-8,
            core::f64::consts::FRAC_PI_4,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            1e6,
            1.7e6,
            1e300,
            -1e22,
        ];
        // Multiples of pi/2 and their neighbours, where the reductions cancel.
        for k in -40i32..=40 {
            let m = f64::from(k) * pio2;
            let mut x = m;
            for _ in 0..6 {
                x = f64::from_bits(x.to_bits() + 1);
                special.push(x);
            }
            special.push(m);
            special.push(-m);
            special.push(m + 1e-7);
            special.push(m - 1e-9);
        }
        // The boundaries of the ranges of case 3, and next to them.
        for h in [
            0x3fe9_21fb_u32,
            0x3fe9_21fc,
            0x4002_d97c,
            0x4002_d97d,
            0x400f_6a7a,
            0x400f_6a7b,
            0x4015_fdbc,
            0x4015_fdbd,
            0x401c_463b,
            0x401c_463c,
            0x4139_21fb,
            0x3e46_a09e,
            0x3e50_0000,
        ] {
            let x = high(h);
            for d in [-1.0, 1.0] {
                special.push(d * x);
                special.push(d * f64::from_bits(x.to_bits() - 1));
                special.push(d * f64::from_bits(x.to_bits() + 1));
            }
        }
        for chunk in special.chunks(LANES) {
            let mut xs = [0.3; LANES];
            xs[..chunk.len()].copy_from_slice(chunk);
            check(xs);
            // Each special value beside ordinary ones, in every lane.
            for j in 0..LANES {
                let mut ys: [f64; LANES] = core::array::from_fn(|k| [0.7, -2.5, 40.0, 0.01][k % 4]);
                ys[j] = chunk[0];
                check(ys);
            }
        }
    }

    #[test]
    fn random_arguments_of_every_magnitude_match_libm_bit_for_bit() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for i in 0..250_000 {
            let mut xs = [0.0; LANES];
            for x in &mut xs {
                // Pitch angles, disturbance phases up to thousands of rad, and any magnitude.
                *x = match i % 5 {
                    0 => (rng.uniform() - 0.5) * 2.0,
                    // Pitch angles on both sides of 3 pi/4.
                    4 => (rng.uniform() - 0.5) * 4.8,
                    1 => (rng.uniform() - 0.5) * 20.0,
                    2 => rng.uniform() * 3000.0,
                    _ => {
                        let e = (rng.next() % 80) as i32 - 60;
                        (rng.uniform() - 0.5) * libm::pow(2.0, f64::from(e))
                    }
                };
            }
            check(xs);
        }
    }
}
