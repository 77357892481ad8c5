//! A twice-differentiable trajectory through timed waypoints.

use super::{RefSample, Reference};

/// `x(t)` and `y(t)`, each a natural cubic spline through the points `(t_i, x_i, y_i)`
/// (second derivative zero at both ends), extended linearly with the end slopes before the first
/// and after the last time. Position, velocity and acceleration are continuous everywhere
/// (the acceleration is zero outside the points), so the controller's `q_d_ddot` exists.
///
/// The storage is borrowed: `t`, `x`, `y` hold the points and `mx`, `my` the second derivatives
/// at them from [`natural_spline_second_derivatives`]. All five have the same length, at least
/// two, with strictly increasing `t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Waypoints<'a> {
    /// Times, s, strictly increasing.
    pub t: &'a [f64],
    /// `x` at those times, m.
    pub x: &'a [f64],
    /// `y` at those times, m.
    pub y: &'a [f64],
    /// Second derivative of `x` at those times, m/s^2.
    pub mx: &'a [f64],
    /// Second derivative of `y` at those times, m/s^2.
    pub my: &'a [f64],
}

/// The second derivatives `m` of the natural cubic spline through `(t_i, y_i)` (the tridiagonal
/// system of continuity of the first derivative, `m_0 = m_n = 0`, solved by the Thomas
/// algorithm). `m` and `scratch` have the length of `t`; `t` is strictly increasing with at least
/// two points.
pub fn natural_spline_second_derivatives(t: &[f64], y: &[f64], m: &mut [f64], scratch: &mut [f64]) {
    let n = t.len();
    m.fill(0.0);
    if n < 3 {
        return;
    }
    // Row i (1..n-1): h_{i-1} m_{i-1} + 2 (h_{i-1} + h_i) m_i + h_i m_{i+1} = rhs_i.
    // Forward sweep: scratch holds the modified super-diagonal, m the modified right side.
    for i in 1..n - 1 {
        let h0 = t[i] - t[i - 1];
        let h1 = t[i + 1] - t[i];
        let rhs = 6.0 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
        let (c_prev, d_prev) = if i == 1 {
            (0.0, 0.0)
        } else {
            (scratch[i - 1], m[i - 1])
        };
        let denom = 2.0 * (h0 + h1) - h0 * c_prev;
        scratch[i] = h1 / denom;
        m[i] = (rhs - h0 * d_prev) / denom;
    }
    // Back substitution (m_{n-1} = 0).
    for i in (1..n - 1).rev() {
        let next = if i + 1 == n - 1 { 0.0 } else { m[i + 1] };
        m[i] -= scratch[i] * next;
    }
}

/// Value, first and second derivative of the spline through `(t, y)` with second derivatives
/// `m` on segment `i` (from `t[i]` to `t[i + 1]`) at time `s`.
#[inline]
fn segment(t: &[f64], y: &[f64], m: &[f64], i: usize, s: f64) -> [f64; 3] {
    let h = t[i + 1] - t[i];
    let (a, b) = (t[i + 1] - s, s - t[i]);
    let (c0, c1) = (y[i] / h - m[i] * h / 6.0, y[i + 1] / h - m[i + 1] * h / 6.0);
    [
        (m[i] * a * a * a + m[i + 1] * b * b * b) / (6.0 * h) + c0 * a + c1 * b,
        (-m[i] * a * a + m[i + 1] * b * b) / (2.0 * h) - c0 + c1,
        (m[i] * a + m[i + 1] * b) / h,
    ]
}

impl Waypoints<'_> {
    fn axis(&self, y: &[f64], m: &[f64], s: f64) -> [f64; 3] {
        let t = self.t;
        let n = t.len();
        if s <= t[0] {
            let d = segment(t, y, m, 0, t[0])[1];
            [y[0] + d * (s - t[0]), d, 0.0]
        } else if s >= t[n - 1] {
            let d = segment(t, y, m, n - 2, t[n - 1])[1];
            [y[n - 1] + d * (s - t[n - 1]), d, 0.0]
        } else {
            // The segment whose start is the last knot at or before s.
            let i = t.partition_point(|&ti| ti <= s) - 1;
            segment(t, y, m, i, s)
        }
    }
}

impl Reference for Waypoints<'_> {
    fn sample(&self, t: f64) -> RefSample {
        let x = self.axis(self.x, self.mx, t);
        let y = self.axis(self.y, self.my, t);
        RefSample::from_axes(x, y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::tests::assert_derivatives_match;

    const T: [f64; 5] = [0.0, 10.0, 25.0, 30.0, 50.0];
    const X: [f64; 5] = [0.0, 0.2, 0.5, 0.55, 1.0];
    const Y: [f64; 5] = [0.0, -0.5, -1.5, -1.2, -2.0];

    fn with_spline(f: impl FnOnce(&Waypoints)) {
        let (mut mx, mut my, mut scratch) = ([0.0; 5], [0.0; 5], [0.0; 5]);
        natural_spline_second_derivatives(&T, &X, &mut mx, &mut scratch);
        natural_spline_second_derivatives(&T, &Y, &mut my, &mut scratch);
        f(&Waypoints {
            t: &T,
            x: &X,
            y: &Y,
            mx: &mx,
            my: &my,
        });
    }

    #[test]
    fn the_spline_passes_through_every_waypoint() {
        with_spline(|w| {
            for i in 0..5 {
                let s = w.sample(T[i]);
                assert!((s.q[0] - X[i]).abs() < 1e-12 && (s.q[1] - Y[i]).abs() < 1e-12);
            }
        });
    }

    #[test]
    fn the_spline_is_twice_continuously_differentiable_and_natural() {
        with_spline(|w| {
            for &tk in &T[1..4] {
                let (a, b) = (w.sample(tk - 1e-9), w.sample(tk + 1e-9));
                for i in 0..2 {
                    assert!((a.q_dot[i] - b.q_dot[i]).abs() < 1e-8);
                    assert!((a.q_ddot[i] - b.q_ddot[i]).abs() < 1e-8);
                }
            }
            assert!(w.sample(0.0).q_ddot[1].abs() < 1e-15);
            assert!(w.sample(50.0).q_ddot[1].abs() < 1e-15);
            for t in [-10.0, 3.0, 12.0, 27.0, 41.0, 70.0] {
                assert_derivatives_match(w, t, 1e-7);
            }
        });
    }

    #[test]
    fn two_waypoints_give_a_straight_line_extended_both_ways() {
        let (t, x, y) = ([0.0, 10.0], [0.0, 1.0], [0.0, -2.0]);
        let (mut m, mut scratch) = ([9.0; 2], [0.0; 2]);
        natural_spline_second_derivatives(&t, &x, &mut m, &mut scratch);
        assert_eq!(m, [0.0, 0.0]);
        let w = Waypoints {
            t: &t,
            x: &x,
            y: &y,
            mx: &m,
            my: &m,
        };
        let s = w.sample(-5.0);
        assert!((s.q[0] + 0.5).abs() < 1e-15 && (s.q[1] - 1.0).abs() < 1e-15);
        assert_eq!(s.q_dot, [0.1, -0.2]);
        let s = w.sample(5.0);
        assert!((s.q[0] - 0.5).abs() < 1e-15 && (s.q[1] + 1.0).abs() < 1e-15);
    }
}
