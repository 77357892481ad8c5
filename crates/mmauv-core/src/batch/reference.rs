//! The paper's desired trajectory ([`PaperDive`]) sampled in the lanes, each lane with its own
//! parameters and its own time.

use fearless_simd::prelude::*;

use super::{F, LANES, M, RefLanes, Simd, lanes, trig};
use crate::reference::PaperDive;

/// [`PaperDive`] for the runs of a batch.
#[derive(Clone, Copy, Debug)]
pub struct PaperDiveLanes<S: Simd> {
    x0: F<S>,
    speed: F<S>,
    y0: F<S>,
    amplitude: F<S>,
    omega: F<S>,
    t_start: F<S>,
    /// `pi / omega`, the dive's length, as the scalar code computes it.
    length: F<S>,
}

impl<S: Simd> PaperDiveLanes<S> {
    /// The trajectories of the runs of a batch.
    pub fn new(simd: S, dives: &[PaperDive; LANES]) -> Self {
        let f = |g: fn(&PaperDive) -> f64| lanes(simd, dives.map(|d| g(&d)));
        PaperDiveLanes {
            x0: f(|d| d.x0),
            speed: f(|d| d.speed),
            y0: f(|d| d.y0),
            amplitude: f(|d| d.amplitude),
            omega: f(|d| d.omega),
            t_start: f(|d| d.t_start),
            length: f(|d| core::f64::consts::PI / d.omega),
        }
    }

    /// [`PaperDive`]'s `sample` in every lane at its time `t`: the same operations, the pieces
    /// selected per lane (`sin_cos` is computed only when a lane is in the dive).
    #[inline(always)]
    pub fn sample(&self, t: F<S>) -> RefLanes<S> {
        let simd = t.simd;
        let zero = F::splat(simd, 0.0);
        let tau = t - self.t_start;
        let before: M<S> = tau.simd_le(0.0);
        let dive = !before & tau.simd_le(self.length);
        let (a, w) = (self.amplitude, self.omega);
        let level = before.select(self.y0, self.y0 - 2.0 * a);
        let y = if dive.any_true() {
            // Lanes outside the dive take an argument of the fast path; their values are dropped.
            let (sn, cs) = trig::sin_cos(dive.select(w * tau, F::splat(simd, 0.5)));
            [
                dive.select(self.y0 - a * (1.0 - cs), level),
                dive.select(-a * w * sn, zero),
                dive.select(-a * w * w * cs, zero),
            ]
        } else {
            [level, zero, zero]
        };
        RefLanes {
            q: [self.x0 + self.speed * t, y[0]],
            q_dot: [self.speed, y[1]],
            q_ddot: [zero, y[2]],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Reference;

    /// Each lane is the scalar `sample` bit for bit: before, at and after both joints of the
    /// dive, inside it, for NaN and infinite times, with lanes in different pieces at once.
    #[test]
    fn lanes_sample_as_the_scalar_reference_does() {
        crate::batch::on_every_isa!(check);
    }

    fn check<S: Simd>(simd: S) {
        let base = PaperDive::default();
        let four = [
            base,
            PaperDive {
                omega: 0.0105,
                t_start: 250.0,
                ..base
            },
            PaperDive {
                amplitude: -1.5,
                y0: 0.3,
                speed: 0.02,
                ..base
            },
            PaperDive {
                x0: -2.0,
                t_start: 0.0,
                omega: 0.05,
                ..base
            },
        ];
        let dives: [PaperDive; LANES] = core::array::from_fn(|j| four[j % 4]);
        let lanes_ref = PaperDiveLanes::new(simd, &dives);
        let end = 300.0 + 100.0 * core::f64::consts::PI;
        let mut times = vec![0.0, -0.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -5.0];
        for t0 in [
            0.0,
            250.0,
            300.0,
            end,
            250.0 + core::f64::consts::PI / 0.0105,
        ] {
            let mut t = t0;
            for _ in 0..4 {
                times.extend([t, t.next_up(), t.next_down()]);
                t = t.next_down();
            }
        }
        times.extend((0..=10_000).map(|i| i as f64 * 0.1));
        // Each lane at every time, and the lanes at different times.
        let at = |k: usize, j: usize| times[(k + 997 * j) % times.len()];
        for (k, &time) in times.iter().enumerate() {
            for shift in [false, true] {
                let t: [f64; LANES] = core::array::from_fn(|j| if shift { at(k, j) } else { time });
                let got = lanes_ref.sample(lanes(simd, t));
                let [q, q_dot, q_ddot] =
                    [got.q, got.q_dot, got.q_ddot].map(|v| v.map(<[f64; LANES]>::from));
                for j in 0..LANES {
                    let want = dives[j].sample(t[j]);
                    let bits = |v: [f64; 2]| v.map(f64::to_bits);
                    let lane = [q[0][j], q[1][j]];
                    let lane_dot = [q_dot[0][j], q_dot[1][j]];
                    let lane_ddot = [q_ddot[0][j], q_ddot[1][j]];
                    assert_eq!(bits(lane), bits(want.q), "q, lane {j} at {}", t[j]);
                    assert_eq!(
                        bits(lane_dot),
                        bits(want.q_dot),
                        "q_dot, lane {j} at {}",
                        t[j]
                    );
                    assert_eq!(bits(lane_ddot), bits(want.q_ddot), "q_ddot, lane {j}");
                }
            }
        }
    }
}
