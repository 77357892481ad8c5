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
//! with partial pivoting.

/// A matrix of `R` rows and `C` columns.
pub type Mat<const R: usize, const C: usize> = [[f64; C]; R];

/// `a b`.
pub fn mul<const R: usize, const K: usize, const C: usize>(
    a: &Mat<R, K>,
    b: &Mat<K, C>,
) -> Mat<R, C> {
    let mut out = [[0.0; C]; R];
    for i in 0..R {
        for k in 0..K {
            let aik = a[i][k];
            if aik != 0.0 {
                for j in 0..C {
                    out[i][j] += aik * b[k][j];
                }
            }
        }
    }
    out
}

/// `a^T`.
pub fn transpose<const R: usize, const C: usize>(a: &Mat<R, C>) -> Mat<C, R> {
    let mut out = [[0.0; R]; C];
    for i in 0..R {
        for j in 0..C {
            out[j][i] = a[i][j];
        }
    }
    out
}

/// `a + b`.
pub fn add<const R: usize, const C: usize>(a: &Mat<R, C>, b: &Mat<R, C>) -> Mat<R, C> {
    core::array::from_fn(|i| core::array::from_fn(|j| a[i][j] + b[i][j]))
}

/// The `N x N` identity.
pub fn identity<const N: usize>() -> Mat<N, N> {
    core::array::from_fn(|i| core::array::from_fn(|j| if i == j { 1.0 } else { 0.0 }))
}

/// `(a + a^T) / 2`.
pub fn symmetrize<const N: usize>(a: &Mat<N, N>) -> Mat<N, N> {
    core::array::from_fn(|i| core::array::from_fn(|j| 0.5 * (a[i][j] + a[j][i])))
}

/// The largest absolute entry.
pub fn max_abs<const R: usize, const C: usize>(a: &Mat<R, C>) -> f64 {
    a.iter()
        .flat_map(|row| row.iter())
        .fold(0.0, |m: f64, v| m.max(v.abs()))
}

/// `X` with `a X = b`, by Gaussian elimination with partial pivoting; `None` when `a` is
/// singular to working precision.
#[allow(clippy::needless_range_loop)] // row operations read two rows of `a` and `b` by index
pub fn solve<const N: usize, const C: usize>(a: &Mat<N, N>, b: &Mat<N, C>) -> Option<Mat<N, C>> {
    let mut a = *a;
    let mut b = *b;
    let scale = max_abs(&a);
    if !(scale > 0.0 && scale.is_finite()) {
        return None;
    }
    for col in 0..N {
        let pivot = (col..N).fold(col, |best, r| {
            if a[r][col].abs() > a[best][col].abs() {
                r
            } else {
                best
            }
        });
        if a[pivot][col].abs() <= 1e-14 * scale {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        for r in col + 1..N {
            let f = a[r][col] / a[col][col];
            if f != 0.0 {
                for j in col..N {
                    a[r][j] -= f * a[col][j];
                }
                for j in 0..C {
                    b[r][j] -= f * b[col][j];
                }
            }
        }
    }
    for col in (0..N).rev() {
        for j in 0..C {
            let mut x = b[col][j];
            for k in col + 1..N {
                x -= a[col][k] * b[k][j];
            }
            b[col][j] = x / a[col][col];
        }
    }
    Some(b)
}

/// `exp(a)` by scaling and squaring of its Taylor series (to order 16 after scaling
/// `|a|_inf` below 1/2; enough for double precision).
pub fn expm<const N: usize>(a: &Mat<N, N>) -> Mat<N, N> {
    let norm = a
        .iter()
        .map(|row| row.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let mut squarings = 0;
    let mut scale = 1.0;
    while norm * scale > 0.5 && squarings < 60 {
        scale *= 0.5;
        squarings += 1;
    }
    let x: Mat<N, N> = core::array::from_fn(|i| core::array::from_fn(|j| a[i][j] * scale));
    let mut term = identity::<N>();
    let mut sum = identity::<N>();
    for k in 1..=16 {
        term = mul(&term, &x);
        let inv = 1.0 / k as f64;
        for row in term.iter_mut() {
            for v in row.iter_mut() {
                *v *= inv;
            }
        }
        sum = add(&sum, &term);
    }
    for _ in 0..squarings {
        sum = mul(&sum, &sum);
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

/// Solves the DARE for `(a, b, q, r)` (`q` symmetric positive semi-definite, `r` symmetric
/// positive definite) by the doubling algorithm; converged when an update changes `H` by at
/// most `1e-13` of its largest entry.
pub fn dare<const N: usize, const M: usize>(
    a: &Mat<N, N>,
    b: &Mat<N, M>,
    q: &Mat<N, N>,
    r: &Mat<M, M>,
) -> Result<Dare<N, M>, DareError> {
    let bt = transpose(b);
    let r_inv_bt = solve(r, &bt).ok_or(DareError::Singular)?;
    let mut g = symmetrize(&mul(b, &r_inv_bt));
    let mut h = symmetrize(q);
    let mut ak = *a;
    let eye = identity::<N>();
    for step in 1..=MAX_DOUBLINGS {
        let w = add(&eye, &mul(&g, &h));
        let w_inv_a = solve(&w, &ak).ok_or(DareError::Singular)?;
        let w_inv_g = solve(&w, &g).ok_or(DareError::Singular)?;
        let akt = transpose(&ak);
        let h_next = symmetrize(&add(&h, &mul(&mul(&akt, &h), &w_inv_a)));
        g = symmetrize(&add(&g, &mul(&mul(&ak, &w_inv_g), &akt)));
        ak = mul(&ak, &w_inv_a);
        let change = max_abs(&add(&h_next, &h.map(|row| row.map(|v| -v))));
        let size = max_abs(&h_next);
        if !(change.is_finite() && size.is_finite()) {
            return Err(DareError::NotFinite);
        }
        h = h_next;
        if change <= 1e-13 * size {
            let k = gain(a, b, r, &h)?;
            return Ok(Dare {
                p: h,
                k,
                steps: step,
            });
        }
    }
    Err(DareError::NoConvergence)
}

/// `K = (R + B^T P B)^-1 B^T P A`.
pub fn gain<const N: usize, const M: usize>(
    a: &Mat<N, N>,
    b: &Mat<N, M>,
    r: &Mat<M, M>,
    p: &Mat<N, N>,
) -> Result<Mat<M, N>, DareError> {
    let bt_p = mul(&transpose(b), p);
    let lhs = add(r, &mul(&bt_p, b));
    let k = solve(&lhs, &mul(&bt_p, a)).ok_or(DareError::Singular)?;
    if max_abs(&k).is_finite() {
        Ok(k)
    } else {
        Err(DareError::NotFinite)
    }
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
