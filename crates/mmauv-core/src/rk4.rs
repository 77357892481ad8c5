//! The classic fourth-order Runge-Kutta step (the paper's Simulink solver, `docs/model.md` §7),
//! in any [`Real`]: one run, or one per SIMD lane.

use crate::real::Real;

/// One classic RK4 step of `x' = f(t, x)` from `(t, x)` with step `h`.
///
/// Stage times are `t`, `t + h/2`, `t + h/2`, `t + h`; the result is
/// `x + h/6 (k1 + 2 k2 + 2 k3 + k4)`. `f` is called exactly four times, in stage order.
#[inline(always)]
pub fn rk4<R: Real, const N: usize>(
    mut f: impl FnMut(R, &[R; N]) -> [R; N],
    t: R,
    x: &[R; N],
    h: R,
) -> [R; N] {
    let k1 = f(t, x);
    rk4_from(f, t, x, h, &k1)
}

/// [`rk4`] given its first stage `k1 = f(t, x)`, which is the same for every step length `h`
/// from `(t, x)` (a search over `h` computes it once). `f` is called three times, for stages 2
/// to 4; the arithmetic is [`rk4`]'s.
#[inline(always)]
pub fn rk4_from<R: Real, const N: usize>(
    mut f: impl FnMut(R, &[R; N]) -> [R; N],
    t: R,
    x: &[R; N],
    h: R,
    k1: &[R; N],
) -> [R; N] {
    let half = h * 0.5;
    let k2 = f(t + half, &axpy(x, half, k1));
    let k3 = f(t + half, &axpy(x, half, &k2));
    let k4 = f(t + h, &axpy(x, h, &k3));
    let sixth = h / 6.0;
    let mut out = *x;
    for i in 0..N {
        out[i] += sixth * (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]);
    }
    out
}

/// `x + a y`.
#[inline(always)]
fn axpy<R: Real, const N: usize>(x: &[R; N], a: R, y: &[R; N]) -> [R; N] {
    let mut out = *x;
    for i in 0..N {
        out[i] += a * y[i];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{cos, sin};

    /// The harmonic oscillator with time-varying forcing `x'' = -x + cos(t)` (a non-autonomous
    /// problem, so the stage times matter) starting at rest has the solution `x = t sin(t) / 2`.
    fn global_error(h: f64) -> f64 {
        let f = |t: f64, x: &[f64; 2]| [x[1], -x[0] + cos(t)];
        let n = (10.0 / h).round() as usize;
        let mut x = [0.0, 0.0];
        for i in 0..n {
            x = rk4(f, i as f64 * h, &x, h);
        }
        let t = n as f64 * h;
        (x[0] - 0.5 * t * sin(t)).abs()
    }

    #[test]
    fn rk4_is_fourth_order_on_a_forced_oscillator() {
        let (e1, e2, e3) = (global_error(0.2), global_error(0.1), global_error(0.05));
        let (r1, r2) = (e1 / e2, e2 / e3);
        // Halving h divides a fourth-order global error by 2^4 = 16.
        assert!((14.0..18.0).contains(&r1), "ratio {r1}");
        assert!((14.0..18.0).contains(&r2), "ratio {r2}");
    }

    #[test]
    fn rk4_integrates_a_cubic_exactly() {
        // x' = 3 t^2 has x = t^3: RK4 (Simpson's rule here) is exact for it.
        let x = rk4(|t, _x: &[f64; 1]| [3.0 * t * t], 1.0, &[1.0], 0.5);
        assert!((x[0] - 1.5f64.powi(3)).abs() < 1e-14);
    }
}
