//! Elementary functions through `libm`, so that every build (std or not, any platform) computes
//! bit-identical results.

#[inline(always)]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

#[cfg(test)]
#[inline(always)]
pub(crate) fn sin(x: f64) -> f64 {
    libm::sin(x)
}

#[cfg(test)]
#[inline(always)]
pub(crate) fn cos(x: f64) -> f64 {
    libm::cos(x)
}

#[cfg(test)]
mod tests {
    /// `sin_cos` is `(sin, cos)` bit for bit, so code may use either: across magnitudes, at the
    /// multiples of pi/2 and in `[2^-27 sqrt(2), 2^-26)`, where `sin` returns `x` at once and
    /// `sincos` computes its kernel (which rounds to `x`).
    #[test]
    fn sin_cos_is_sin_and_cos() {
        let mut args = vec![0.0, -0.0, f64::NAN, f64::INFINITY, 1e300, -1e-310];
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        for i in 0..200_000_i32 {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
            let e = i % 90 - 70;
            args.push((u - 0.5) * libm::pow(2.0, f64::from(e)));
        }
        let (lo, hi) = (
            libm::sqrt(2.0) * libm::pow(2.0, -27.0),
            libm::pow(2.0, -26.0),
        );
        for k in 0..=1000 {
            args.push(lo + (hi - lo) * f64::from(k) / 1000.0);
        }
        for k in -100..=100 {
            args.push(f64::from(k) * core::f64::consts::FRAC_PI_2);
        }
        for x in args {
            let (s, c) = super::sin_cos(x);
            assert_eq!(s.to_bits(), super::sin(x).to_bits(), "sin({x:e})");
            assert_eq!(c.to_bits(), super::cos(x).to_bits(), "cos({x:e})");
        }
    }
}
