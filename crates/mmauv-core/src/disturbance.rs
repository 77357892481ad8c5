//! What the plant meets and the controller never sees (Remark 3, `docs/model.md` §6): the
//! disturbance `tau_d` of eq. (2) and the water current.
//!
//! [`Environment`] is the interface the plant reads at every Runge-Kutta stage;
//! [`Disturbance`] is the deterministic sum-of-terms disturbance of the scenario files.
//! Random processes (which need storage for their sample paths) implement the same trait in the
//! `mmauv` crate.

use crate::State;
use crate::real::{Mask, Real};

/// The environment at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvSample<R = f64> {
    /// Disturbance `tau_d = [surge N, heave N, pitch N m]` of eq. (2), in the body frame.
    pub tau: [R; 3],
    /// Water current velocity in the inertial frame `[x, y]`, m/s. Damping acts on the velocity
    /// relative to the water; zero gives the paper's model exactly.
    pub current: [R; 2],
}

crate::soa!(EnvSample { tau, current });

impl Default for EnvSample {
    fn default() -> Self {
        EnvSample::still([0.0; 3])
    }
}

impl<R: Real> EnvSample<R> {
    /// Still water and the disturbance `tau`.
    #[inline(always)]
    pub fn still(tau: [R; 3]) -> Self {
        let zero = tau[0].c(0.0);
        EnvSample {
            tau,
            current: [zero; 2],
        }
    }

    /// The body-frame velocity of `st` relative to the water, `(u_rel, v_rel)`, for the pitch's
    /// `(sin(theta), cos(theta))`: damping sees the relative velocity, the current being
    /// inertial. In still water this is `(u, v)`, and the current's terms are skipped.
    #[inline(always)]
    pub fn relative_velocity(&self, st: &State<R>, (sn, cs): (R, R)) -> (R, R) {
        let [cx, cy] = self.current;
        let zero = cx.c(0.0);
        let still = cx.eq(zero) & cy.eq(zero);
        if still.all() {
            return (st.u, st.v);
        }
        (
            R::select(still, st.u, st.u - (cs * cx + sn * cy)),
            R::select(still, st.v, st.v - (cs * cy - sn * cx)),
        )
    }
}

/// A source of disturbances and currents, evaluated at every Runge-Kutta stage time.
pub trait Environment {
    /// The environment at time `t`, s.
    fn sample(&self, t: f64) -> EnvSample;
}

/// No disturbance, no current: the paper's nominal case.
impl Environment for () {
    #[inline(always)]
    fn sample(&self, _t: f64) -> EnvSample {
        EnvSample::default()
    }
}

/// One term of a disturbance channel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DisturbanceTerm<R = f64> {
    /// A constant `value`.
    Constant {
        /// N (surge, heave) or N m (pitch).
        value: R,
    },
    /// `amplitude * sin(omega t + phase)`.
    Sine {
        /// N (surge, heave) or N m (pitch).
        amplitude: R,
        /// Angular frequency, rad/s.
        omega: R,
        /// Phase, rad.
        phase: R,
    },
}

impl<R: Real> DisturbanceTerm<R> {
    /// The term's value at time `t`.
    #[inline(always)]
    pub fn value(&self, t: R) -> R {
        match *self {
            DisturbanceTerm::Constant { value } => value,
            DisturbanceTerm::Sine {
                amplitude,
                omega,
                phase,
            } => amplitude * (omega * t + phase).sin(),
        }
    }
}

/// `tau_d` per channel as a sum of terms, borrowed from storage owned by the caller.
#[derive(Clone, Copy, Debug, Default)]
pub struct Disturbance<'a> {
    /// Surge channel, N.
    pub surge: &'a [DisturbanceTerm],
    /// Heave channel, N.
    pub heave: &'a [DisturbanceTerm],
    /// Pitch channel, N m.
    pub pitch: &'a [DisturbanceTerm],
}

impl Disturbance<'_> {
    /// `tau_d(t)`.
    #[inline]
    pub fn tau(&self, t: f64) -> [f64; 3] {
        let sum = |terms: &[DisturbanceTerm]| terms.iter().map(|term| term.value(t)).sum();
        [sum(self.surge), sum(self.heave), sum(self.pitch)]
    }
}

impl Environment for Disturbance<'_> {
    #[inline]
    fn sample(&self, t: f64) -> EnvSample {
        EnvSample {
            tau: self.tau(t),
            current: [0.0; 2],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::sin;

    #[test]
    fn channels_sum_their_terms() {
        let surge = [
            DisturbanceTerm::Constant { value: 0.5 },
            DisturbanceTerm::Sine {
                amplitude: 2.0,
                omega: 0.5,
                phase: 0.25,
            },
        ];
        let pitch = [DisturbanceTerm::Constant { value: -1.0 }];
        let d = Disturbance {
            surge: &surge,
            heave: &[],
            pitch: &pitch,
        };
        let tau = d.tau(3.0);
        assert_eq!(tau[0], 0.5 + 2.0 * sin(1.75));
        assert_eq!(tau[1], 0.0);
        assert_eq!(tau[2], -1.0);
        assert_eq!(d.sample(3.0).current, [0.0, 0.0]);
    }
}
