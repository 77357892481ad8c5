//! Small dense linear algebra on fixed-size arrays, and the discrete-time algebraic Riccati
//! equation (DARE) of the linear-quadratic regulator ([`super::Lqr`]).
//!
//! [`dare`] solves `P = A^T P A - A^T P B (R + B^T P B)^-1 B^T P A + Q` by the structure-preserving
//! doubling algorithm (SDA; Chu, Fan and Lin, 2005): with `G_0 = B R^-1 B^T`, `H_0 = Q`,
//! `A_0 = A` and `W_k = I + G_k H_k`,
//!
//! ```text
//! A_{k+1} = A_k W_k^-1 A_k,    G_{k+1} = G_k + A_k W_k^-1 G_k A_k^T,    H_{k+1} = H_k + A_k^T H_k W_k^-1 A_k
//! ```
//!
//! `H_k` converges quadratically to the stabilising solution `P` when `(A, B)` is stabilisable
//! and `(A, Q^1/2)` detectable; each step doubles the horizon of the underlying Riccati
//! iteration (`k` steps reach its `2^k`-th iterate), so a dozen steps do what the plain iteration
//! needs thousands for. The gain is
//! `K = (R + B^T P B)^-1 B^T P A` and the control `u = -K x`.
//!
//! No allocation: every matrix is an array; `N x N` systems are solved by Gaussian elimination
//! with partial pivoting. Written once over [`Real`], so each SIMD lane designs its own gain
//! as the `f64` code does.

use crate::real::{Mask, Real};

/// A matrix of `R` rows and `C` columns of `T` (one number, or one per SIMD lane).
pub type MatOf<T, const R: usize, const C: usize> = [[T; C]; R];

/// A matrix of `R` rows and `C` columns.
pub type Mat<const R: usize, const C: usize> = MatOf<f64, R, C>;

// Every function below is written once over [`Real`]: the design of the LQR runs in the SIMD
// lanes (each lane its own design, bit for bit the `f64` one) as well as for one run. A
// branch on a value is taken per lane: a lane's `if` becomes a `select`, and a loop runs
// while some lane still needs it (for `f64` exactly the `f64` code's branches and loops).
// They are `#[inline(always)]` so that the lanes' instruction set reaches them.

/// `a b`; the entries of `a` that are zero (in a lane) add nothing (`0 * inf` would).
#[inline(always)]
pub fn mul<T: Real, const R: usize, const K: usize, const C: usize>(
    a: &MatOf<T, R, K>,
    b: &MatOf<T, K, C>,
) -> MatOf<T, R, C> {
    let zero = a[0][0].c(0.0);
    let mut out = [[zero; C]; R];
    for (row, a) in out.iter_mut().zip(a) {
        // The row summed in a local (kept in registers), `k` in order.
        let mut acc = [zero; C];
        for (&aik, b) in a.iter().zip(b) {
            update_where(
                !aik.eq(zero),
                &mut acc,
                b,
                0,
                #[inline(always)]
                |x, bkj| x + aik * bkj,
            );
        }
        *row = acc;
    }
    out
}

/// `dst[j] = f(dst[j], src[j])` for `j >= from`, in the lanes of `m` (a lane's `if`). The
/// common case, `m` in every lane, is taken whole: LLVM makes a select into the same place a
/// masked store, which is slow on some CPUs.
#[inline(always)]
fn update_where<T: Real, const L: usize>(
    m: T::Mask,
    dst: &mut [T; L],
    src: &[T; L],
    from: usize,
    f: impl Fn(T, T) -> T,
) {
    if m.all() {
        for (x, &y) in dst[from..].iter_mut().zip(&src[from..]) {
            *x = f(*x, y);
        }
    } else if m.any() {
        for (x, &y) in dst[from..].iter_mut().zip(&src[from..]) {
            *x = T::select(m, f(*x, y), *x);
        }
    }
}

/// `a^T`.
#[inline(always)]
pub fn transpose<T: Real, const R: usize, const C: usize>(a: &MatOf<T, R, C>) -> MatOf<T, C, R> {
    let mut out = [[a[0][0]; R]; C];
    for i in 0..R {
        for j in 0..C {
            out[j][i] = a[i][j];
        }
    }
    out
}

/// `a + b`.
#[inline(always)]
pub fn add<T: Real, const R: usize, const C: usize>(
    a: &MatOf<T, R, C>,
    b: &MatOf<T, R, C>,
) -> MatOf<T, R, C> {
    let mut out = *a;
    for (row, b) in out.iter_mut().zip(b) {
        for (x, &y) in row.iter_mut().zip(b) {
            *x += y;
        }
    }
    out
}

/// `-a`.
#[inline(always)]
fn neg<T: Real, const R: usize, const C: usize>(a: &MatOf<T, R, C>) -> MatOf<T, R, C> {
    let mut out = *a;
    for row in out.iter_mut() {
        for x in row.iter_mut() {
            *x = -*x;
        }
    }
    out
}

/// Per lane: `a` where `m` is set, `b` elsewhere.
#[inline(always)]
fn select<T: Real, const R: usize, const C: usize>(
    m: T::Mask,
    a: &MatOf<T, R, C>,
    b: &MatOf<T, R, C>,
) -> MatOf<T, R, C> {
    if m.all() {
        return *a;
    }
    let mut out = *b;
    for (row, a) in out.iter_mut().zip(a) {
        for (x, &y) in row.iter_mut().zip(a) {
            *x = T::select(m, y, *x);
        }
    }
    out
}

/// The `N x N` identity (in the context `cx`; `identity::<f64, N>(())` for one run).
#[inline(always)]
pub fn identity<T: Real, const N: usize>(cx: T::Cx) -> MatOf<T, N, N> {
    let mut out = [[T::splat(cx, 0.0); N]; N];
    for (i, row) in out.iter_mut().enumerate() {
        row[i] = T::splat(cx, 1.0);
    }
    out
}

/// `(a + a^T) / 2`.
#[inline(always)]
pub fn symmetrize<T: Real, const N: usize>(a: &MatOf<T, N, N>) -> MatOf<T, N, N> {
    let mut out = *a;
    for i in 0..N {
        for j in 0..N {
            out[i][j] = (a[i][j] + a[j][i]) * 0.5;
        }
    }
    out
}

/// The largest absolute entry (NaNs left out, as `f64::max` does; zero when all are NaN).
#[inline(always)]
pub fn max_abs<T: Real, const R: usize, const C: usize>(a: &MatOf<T, R, C>) -> T {
    let mut m = a[0][0].c(0.0);
    for row in a {
        for v in row {
            let v = v.abs();
            m = T::select(v.gt(m), v, m);
        }
    }
    m
}

/// `X` with `a X = b` by Gaussian elimination with partial pivoting, and where (per lane) it
/// is solved: not where `a` is singular to working precision (there `X` is meaningless).
#[inline(always)]
#[allow(clippy::needless_range_loop)] // row operations read two rows of `a` and `b` by index
pub fn solve_in<T: Real, const N: usize, const C: usize>(
    a: &MatOf<T, N, N>,
    b: &MatOf<T, N, C>,
) -> (MatOf<T, N, C>, T::Mask) {
    let mut a = *a;
    let mut b = *b;
    let scale = max_abs(&a);
    let zero = scale.c(0.0);
    let mut solved = scale.gt(zero) & scale.lt(scale.c(f64::INFINITY));
    for col in 0..N {
        if !solved.any() {
            return (b, solved);
        }
        // The pivot: the first row of the largest `|a[r][col]|` from `col` on.
        let mut best = a[col][col].abs();
        let mut pivot = scale.c(col as f64);
        for r in col + 1..N {
            let v = a[r][col].abs();
            let larger = v.gt(best);
            best = T::select(larger, v, best);
            pivot = T::select(larger, scale.c(r as f64), pivot);
        }
        solved = solved & !best.le(scale * 1e-14);
        if !solved.any() {
            return (b, solved);
        }
        // Rows `col` and `pivot` swapped (the columns before `col` are read no more).
        for r in col + 1..N {
            let here = pivot.eq(scale.c(r as f64));
            if here.any() {
                for j in col..N {
                    let (x, y) = (a[col][j], a[r][j]);
                    a[col][j] = T::select(here, y, x);
                    a[r][j] = T::select(here, x, y);
                }
                for j in 0..C {
                    let (x, y) = (b[col][j], b[r][j]);
                    b[col][j] = T::select(here, y, x);
                    b[r][j] = T::select(here, x, y);
                }
            }
        }
        let (pivot_a, pivot_b) = (a[col], b[col]);
        for r in col + 1..N {
            let f = a[r][col] / pivot_a[col];
            let nonzero = !f.eq(zero);
            let minus = core::convert::identity(
                #[inline(always)]
                |x: T, y: T| x - f * y,
            );
            update_where(nonzero, &mut a[r], &pivot_a, col, minus);
            update_where(nonzero, &mut b[r], &pivot_b, 0, minus);
        }
    }
    for col in (0..N).rev() {
        for j in 0..C {
            let mut x = b[col][j];
            for k in col + 1..N {
                x = x - a[col][k] * b[k][j];
            }
            b[col][j] = x / a[col][col];
        }
    }
    (b, solved)
}

/// `X` with `a X = b` ([`solve_in`]); `None` when `a` is singular to working precision.
pub fn solve<const N: usize, const C: usize>(a: &Mat<N, N>, b: &Mat<N, C>) -> Option<Mat<N, C>> {
    let (x, solved) = solve_in(a, b);
    solved.then_some(x)
}

/// `exp(a)` by scaling and squaring of its Taylor series (to order 16 after scaling
/// `|a|_inf` below 1/2; enough for double precision).
#[inline(always)]
pub fn expm<T: Real, const N: usize>(a: &MatOf<T, N, N>) -> MatOf<T, N, N> {
    let zero = a[0][0].c(0.0);
    let mut norm = zero;
    for row in a {
        let mut sum = row[0].abs();
        for v in &row[1..] {
            sum += v.abs();
        }
        norm = T::select(sum.gt(norm), sum, norm);
    }
    let mut squarings = zero;
    let mut scale = zero + 1.0;
    loop {
        let more = (norm * scale).gt(zero + 0.5) & squarings.lt(zero + 60.0);
        if !more.any() {
            break;
        }
        scale = T::select(more, scale * 0.5, scale);
        squarings = T::select(more, squarings + 1.0, squarings);
    }
    let mut x = *a;
    for row in x.iter_mut() {
        for v in row.iter_mut() {
            *v = *v * scale;
        }
    }
    let mut term = identity::<T, N>(zero.cx());
    let mut sum = term;
    for k in 1..=16 {
        term = mul(&term, &x);
        let inv = 1.0 / k as f64;
        for row in term.iter_mut() {
            for v in row.iter_mut() {
                *v = *v * inv;
            }
        }
        sum = add(&sum, &term);
    }
    for i in 0..60 {
        let more = squarings.gt(zero + i as f64);
        if !more.any() {
            break;
        }
        sum = select(more, &mul(&sum, &sum), &sum);
    }
    sum
}

/// Why the Riccati equation could not be solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DareError {
    /// `R` (or `R + B^T P B`, or some `I + G_k H_k`) is singular.
    Singular,
    /// The doubling did not converge in [`MAX_DOUBLINGS`] steps (`(A, B)` not stabilisable,
    /// or `(A, Q^1/2)` not detectable).
    NoConvergence,
    /// A non-finite number appeared.
    NotFinite,
}

impl DareError {
    /// The lanes' code of each outcome ([`DareIn::status`]): 0 solved, then one per error.
    const SOLVED: f64 = 0.0;
    const SINGULAR: f64 = 1.0;
    const NO_CONVERGENCE: f64 = 2.0;
    const NOT_FINITE: f64 = 3.0;

    /// The outcome of a status code: `Ok` for [`Self::SOLVED`].
    fn of(status: f64) -> Result<(), DareError> {
        if status == Self::SOLVED {
            Ok(())
        } else if status == Self::SINGULAR {
            Err(DareError::Singular)
        } else if status == Self::NO_CONVERGENCE {
            Err(DareError::NoConvergence)
        } else {
            Err(DareError::NotFinite)
        }
    }
}

impl core::fmt::Display for DareError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            DareError::Singular => "a matrix of the Riccati solution is singular",
            DareError::NoConvergence => {
                "the Riccati doubling did not converge (unstabilisable or undetectable system)"
            }
            DareError::NotFinite => "the Riccati solution is not finite",
        })
    }
}

#[cfg(feature = "std")]
impl std::error::Error for DareError {}

/// Steps of the doubling algorithm before it gives up.
pub const MAX_DOUBLINGS: usize = 64;

/// The stabilising solution of the DARE and its gain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dare<const N: usize, const M: usize> {
    /// `P`, symmetric positive semi-definite.
    pub p: Mat<N, N>,
    /// `K = (R + B^T P B)^-1 B^T P A`; the control is `u = -K x`.
    pub k: Mat<M, N>,
    /// Doubling steps taken.
    pub steps: usize,
}

/// [`dare_in`]'s solution in each lane, with its outcome.
#[derive(Clone, Copy, Debug)]
pub struct DareIn<T: Real, const N: usize, const M: usize> {
    /// `P` where solved.
    pub p: MatOf<T, N, N>,
    /// `K` where solved.
    pub k: MatOf<T, M, N>,
    /// Doubling steps taken.
    pub steps: T,
    /// 0 where solved, else the code of its [`DareError`] (1 singular, 2 no convergence,
    /// 3 not finite).
    pub status: T,
}

impl<T: Real, const N: usize, const M: usize> DareIn<T, N, M> {
    /// Where the equation was solved.
    #[inline(always)]
    pub fn solved(&self) -> T::Mask {
        self.status.eq(self.status.c(DareError::SOLVED))
    }
}

/// Solves the DARE for `(a, b, q, r)` (`q` symmetric positive semi-definite, `r` symmetric
/// positive definite) by the doubling algorithm; converged when an update changes `H` by at
/// most `1e-13` of its largest entry.
pub fn dare<const N: usize, const M: usize>(
    a: &Mat<N, N>,
    b: &Mat<N, M>,
    q: &Mat<N, N>,
    r: &Mat<M, M>,
) -> Result<Dare<N, M>, DareError> {
    dare_in(a, b, q, r).result()
}

impl<const N: usize, const M: usize> DareIn<f64, N, M> {
    /// The solution, or why there is none.
    pub fn result(self) -> Result<Dare<N, M>, DareError> {
        DareError::of(self.status)?;
        Ok(Dare {
            p: self.p,
            k: self.k,
            steps: self.steps as usize,
        })
    }
}

/// [`dare`] in each lane: the doubling goes on while some lane has neither converged nor
/// failed, and each lane stops where its own `f64` doubling stops.
#[inline(always)]
pub fn dare_in<T: Real, const N: usize, const M: usize>(
    a: &MatOf<T, N, N>,
    b: &MatOf<T, N, M>,
    q: &MatOf<T, N, N>,
    r: &MatOf<T, M, M>,
) -> DareIn<T, N, M> {
    let zero = a[0][0].c(0.0);
    let code = |c: f64| zero + c;
    let bt = transpose(b);
    let (r_inv_bt, mut running) = solve_in(r, &bt);
    let mut status = T::select(running, code(DareError::SOLVED), code(DareError::SINGULAR));
    let mut g = symmetrize(&mul(b, &r_inv_bt));
    let mut h = symmetrize(q);
    let mut ak = *a;
    let eye = identity::<T, N>(zero.cx());
    let mut steps = zero;
    let mut converged = zero.lt(zero);
    for step in 1..=MAX_DOUBLINGS {
        if !running.any() {
            break;
        }
        let w = add(&eye, &mul(&g, &h));
        let (w_inv_a, solved_a) = solve_in(&w, &ak);
        let (w_inv_g, solved_g) = solve_in(&w, &g);
        let singular = running & !(solved_a & solved_g);
        status = T::select(singular, code(DareError::SINGULAR), status);
        running = running & !singular;
        let akt = transpose(&ak);
        let h_next = symmetrize(&add(&h, &mul(&mul(&akt, &h), &w_inv_a)));
        let g_next = symmetrize(&add(&g, &mul(&mul(&ak, &w_inv_g), &akt)));
        let ak_next = mul(&ak, &w_inv_a);
        let change = max_abs(&add(&h_next, &neg(&h)));
        let size = max_abs(&h_next);
        let inf = zero + f64::INFINITY;
        let blew_up = running & !(change.lt(inf) & size.lt(inf));
        status = T::select(blew_up, code(DareError::NOT_FINITE), status);
        running = running & !blew_up;
        h = select(running, &h_next, &h);
        g = select(running, &g_next, &g);
        ak = select(running, &ak_next, &ak);
        steps = T::select(running, zero + step as f64, steps);
        let done = running & change.le(size * 1e-13);
        converged = converged | done;
        running = running & !done;
    }
    status = T::select(running, code(DareError::NO_CONVERGENCE), status);
    let (k, gain_status) = gain_in(a, b, r, &h);
    DareIn {
        p: h,
        k,
        steps,
        status: T::select(converged, gain_status, status),
    }
}

/// `K = (R + B^T P B)^-1 B^T P A`.
pub fn gain<const N: usize, const M: usize>(
    a: &Mat<N, N>,
    b: &Mat<N, M>,
    r: &Mat<M, M>,
    p: &Mat<N, N>,
) -> Result<Mat<M, N>, DareError> {
    let (k, status) = gain_in(a, b, r, p);
    DareError::of(status).map(|()| k)
}

/// [`gain`] in each lane, with its status code ([`DareIn::status`]).
#[inline(always)]
fn gain_in<T: Real, const N: usize, const M: usize>(
    a: &MatOf<T, N, N>,
    b: &MatOf<T, N, M>,
    r: &MatOf<T, M, M>,
    p: &MatOf<T, N, N>,
) -> (MatOf<T, M, N>, T) {
    let bt_p = mul(&transpose(b), p);
    let lhs = add(r, &mul(&bt_p, b));
    let (k, solved) = solve_in(&lhs, &mul(&bt_p, a));
    let zero = p[0][0].c(0.0);
    let finite = max_abs(&k).lt(zero + f64::INFINITY);
    let status = T::select(
        solved,
        T::select(
            finite,
            zero + DareError::SOLVED,
            zero + DareError::NOT_FINITE,
        ),
        zero + DareError::SINGULAR,
    );
    (k, status)
}

/// The residual of the DARE at `p`: `A^T P A - A^T P B (R + B^T P B)^-1 B^T P A + Q - P`.
pub fn residual<const N: usize, const M: usize>(
    a: &Mat<N, N>,
    b: &Mat<N, M>,
    q: &Mat<N, N>,
    r: &Mat<M, M>,
    p: &Mat<N, N>,
) -> Option<Mat<N, N>> {
    let k = gain(a, b, r, p).ok()?;
    let at = transpose(a);
    let atpa = mul(&mul(&at, p), a);
    let atpb = mul(&mul(&at, p), b);
    let corr = mul(&atpb, &k);
    Some(core::array::from_fn(|i| {
        core::array::from_fn(|j| atpa[i][j] - corr[i][j] + q[i][j] - p[i][j])
    }))
}

#[cfg(test)]
pub(crate) mod tests_support {
    use super::*;

    /// The spectral radius of `m` by Gelfand's formula: `|m^(2^k)|^(1/2^k)` with rescaling.
    pub(crate) fn spectral_radius<const N: usize>(m: &Mat<N, N>) -> f64 {
        let mut x = *m;
        let mut log = 0.0;
        let mut power = 1.0;
        for _ in 0..14 {
            let s = max_abs(&x);
            if s == 0.0 {
                return 0.0;
            }
            x = x.map(|row| row.map(|v| v / s));
            log = 2.0 * (log + libm::log(s));
            x = mul(&x, &x);
            power *= 2.0;
        }
        libm::exp((log + libm::log(max_abs(&x))) / power)
    }
}

#[cfg(test)]
mod tests {
    use super::tests_support::spectral_radius;
    use super::*;

    /// A double integrator sampled at 0.1 s with an actuator lag: the textbook case.
    fn plant() -> (Mat<3, 3>, Mat<3, 1>, Mat<3, 3>, Mat<1, 1>) {
        let h = 0.1;
        let a = [[1.0, h, 0.0], [0.0, 1.0, h], [0.0, 0.0, 0.5]];
        let b = [[0.0], [0.0], [0.5]];
        let q = [[1.0, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.0]];
        let r = [[0.01]];
        (a, b, q, r)
    }

    #[test]
    fn the_doubling_solves_the_riccati_equation_with_a_stabilising_gain() {
        let (a, b, q, r) = plant();
        let sol = dare(&a, &b, &q, &r).unwrap();
        assert!(sol.steps < 20, "{} steps", sol.steps);
        let res = residual(&a, &b, &q, &r, &sol.p).unwrap();
        assert!(max_abs(&res) < 1e-9 * max_abs(&sol.p), "{res:?}");
        for i in 0..3 {
            for j in 0..3 {
                assert_eq!(sol.p[i][j], sol.p[j][i]);
            }
            assert!(sol.p[i][i] >= 0.0);
        }
        let cl = add(&a, &mul(&b, &sol.k).map(|row| row.map(|v| -v)));
        let rho = spectral_radius(&cl);
        assert!(rho < 1.0 && rho > 0.0, "rho = {rho}");
        assert!(spectral_radius(&a) >= 1.0 - 1e-9);
    }

    /// The doubling agrees with the plain Riccati iteration run to its fixed point.
    #[test]
    fn the_doubling_agrees_with_the_riccati_iteration() {
        let (a, b, q, r) = plant();
        let sol = dare(&a, &b, &q, &r).unwrap();
        let mut p = q;
        for _ in 0..20_000 {
            let k = gain(&a, &b, &r, &p).unwrap();
            let at = transpose(&a);
            let next = add(
                &add(
                    &mul(&mul(&at, &p), &a),
                    &mul(&mul(&mul(&at, &p), &b), &k).map(|row| row.map(|v| -v)),
                ),
                &q,
            );
            p = symmetrize(&next);
        }
        let diff = max_abs(&add(&p, &sol.p.map(|row| row.map(|v| -v))));
        assert!(diff < 1e-8 * max_abs(&p), "diff {diff}");
    }

    #[test]
    fn an_uncontrollable_unstable_mode_is_reported() {
        let a = [[1.2, 0.0], [0.0, 0.5]];
        let b = [[0.0], [1.0]];
        let q = [[1.0, 0.0], [0.0, 1.0]];
        let r = [[1.0]];
        assert!(dare(&a, &b, &q, &r).is_err());
        assert_eq!(dare(&a, &b, &q, &[[0.0]]).unwrap_err(), DareError::Singular);
    }

    #[test]
    fn solve_and_expm_on_known_cases() {
        let a = [[0.0, 2.0], [1.0, 1.0]];
        let x = solve(&a, &[[2.0], [2.0]]).unwrap();
        assert!((x[0][0] - 1.0).abs() < 1e-15 && (x[1][0] - 1.0).abs() < 1e-15);
        assert!(solve(&[[1.0, 2.0], [2.0, 4.0]], &[[1.0], [1.0]]).is_none());
        // exp of a rotation generator: [[cos, sin], [-sin, cos]].
        let e = expm(&[[0.0, 3.0], [-3.0, 0.0]]);
        assert!((e[0][0] - libm::cos(3.0)).abs() < 1e-13, "{e:?}");
        assert!((e[0][1] - libm::sin(3.0)).abs() < 1e-13);
        let e = expm(&[[-2.0]]);
        assert!((e[0][0] - libm::exp(-2.0)).abs() < 1e-15);
    }
}
