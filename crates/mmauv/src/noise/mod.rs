//! Random disturbance terms: band-limited noise as a first-order Gauss-Markov process.
//!
//! `x' = -x / tau + sqrt(2 sigma^2 / tau) w(t)` with white noise `w` has stationary standard
//! deviation `sigma` and correlation time `tau`. A sample path is drawn once per run on its own
//! fixed time grid of spacing `dt`, with the exact discretisation
//! `x_{k+1} = phi x_k + sigma sqrt(1 - phi^2) n_k`, `phi = exp(-dt / tau)`, `n_k ~ N(0, 1)`,
//! starting from the stationary distribution, and linearly interpolated in between. The plant
//! reads it at its RK4 stage times, so the path does not depend on the integration step:
//! halving `simulation.step` integrates the same disturbance more finely.
//!
//! Each path's random numbers come from a ChaCha8 generator seeded by `simulation.seed` and the
//! term's place (channel and index), so a run is reproducible from its scenario alone. The normal
//! draws are [`standard_normal`] (`rand_distr`'s ziggurat with `libm`'s `exp` and `ln`) and
//! `phi` is `libm`'s `exp`, so paths are bit-identical on every platform.

mod ziggurat;

pub use ziggurat::standard_normal;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// A Gauss-Markov term's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaussMarkov {
    /// Stationary standard deviation, in the channel's unit.
    pub sigma: f64,
    /// Correlation time, s.
    pub tau: f64,
    /// Spacing of the sampling grid, s.
    pub dt: f64,
}

/// One drawn sample path.
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    dt: f64,
    values: Vec<f64>,
}

/// A 64-bit mix (SplitMix64's finaliser), to derive independent seeds from a few integers.
pub fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl GaussMarkov {
    /// Draws a path covering `[0, duration]` from `seed`.
    pub fn draw(&self, duration: f64, seed: u64) -> Path {
        let n = (duration / self.dt).ceil() as usize + 2;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let phi = libm::exp(-self.dt / self.tau);
        let kick = self.sigma * (1.0 - phi * phi).sqrt();
        let mut values = Vec::with_capacity(n);
        let mut x = self.sigma * standard_normal(&mut rng);
        for _ in 0..n {
            values.push(x);
            x = phi * x + kick * standard_normal(&mut rng);
        }
        Path {
            dt: self.dt,
            values,
        }
    }
}

impl Path {
    /// The path at time `t` (linear interpolation; held constant past its ends).
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        let s = (t / self.dt).max(0.0);
        let last = self.values.len() - 1;
        let k = (s as usize).min(last.saturating_sub(1));
        let w = (s - k as f64).min(1.0);
        let (a, b) = (self.values[k], self.values[(k + 1).min(last)]);
        a + w * (b - a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stats(p: &Path) -> (f64, f64, f64) {
        let v = &p.values;
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
        let lag1 = v
            .windows(2)
            .map(|w| (w[0] - mean) * (w[1] - mean))
            .sum::<f64>()
            / (n - 1.0);
        (mean, var.sqrt(), lag1 / var)
    }

    #[test]
    fn paths_have_the_asked_deviation_and_correlation() {
        let gm = GaussMarkov {
            sigma: 0.3,
            tau: 5.0,
            dt: 0.5,
        };
        let p = gm.draw(200_000.0, 7);
        let (mean, sd, rho) = stats(&p);
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((sd - 0.3).abs() < 0.01, "sd {sd}");
        assert!(
            (rho - (-0.1f64).exp()).abs() < 0.01,
            "lag-1 correlation {rho}"
        );
    }

    #[test]
    fn a_seed_gives_the_same_path_and_another_seed_another() {
        let gm = GaussMarkov {
            sigma: 1.0,
            tau: 2.0,
            dt: 0.2,
        };
        assert_eq!(gm.draw(100.0, 1), gm.draw(100.0, 1));
        assert_ne!(gm.draw(100.0, 1), gm.draw(100.0, 2));
    }

    #[test]
    fn the_path_interpolates_between_grid_points_and_holds_past_the_end() {
        let p = Path {
            dt: 1.0,
            values: vec![0.0, 2.0, 4.0],
        };
        assert_eq!(p.at(0.0), 0.0);
        assert_eq!(p.at(0.25), 0.5);
        assert_eq!(p.at(1.5), 3.0);
        assert_eq!(p.at(2.0), 4.0);
        assert_eq!(p.at(7.0), 4.0);
        assert_eq!(p.at(-1.0), 0.0);
    }

    #[test]
    fn seeds_mix_into_distinct_values() {
        let seeds: std::collections::HashSet<u64> = (0..1000).map(mix).collect();
        assert_eq!(seeds.len(), 1000);
    }
}
