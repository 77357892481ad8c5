//! The divergence check after every RK4 step: bounds no real vehicle reaches.

use mmauv_core::{Real, State};

/// Bounds no real vehicle of this kind reaches; beyond them a run is declared diverged. In
/// `f64` (a run's), or in SIMD lanes (a batch's, each lane its run's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits<R = f64> {
    /// Largest `|x|`, `|y|`, m.
    pub position: R,
    /// Largest `|u|`, `|v|`, m/s.
    pub speed: R,
    /// Largest `|r|`, rad/s.
    pub pitch_rate: R,
    /// Largest `|s|` as a multiple of the slot length (only reachable without end stops).
    pub slot_lengths: R,
    /// Largest `|s_dot|`, m/s.
    pub slot_speed: R,
    /// Largest `|w1|`, N.
    pub force: R,
}

mmauv_core::soa!(Limits {
    position,
    speed,
    pitch_rate,
    slot_lengths,
    slot_speed,
    force
});

impl Default for Limits {
    fn default() -> Self {
        Limits {
            position: 1e6,
            speed: 100.0,
            pitch_rate: 100.0,
            slot_lengths: 1e3,
            slot_speed: 1e3,
            force: 1e7,
        }
    }
}

impl<R: Real> Limits<R> {
    /// True (in each lane) when `st` is a state a vehicle can be in: exactly when
    /// [`Limits::violation`] is `None`, checked without building its message (the check after
    /// every RK4 step).
    #[inline(always)]
    pub fn admits(&self, st: &State<R>, slot_length: R) -> R::Mask {
        // `a <= b` is false for a NaN, and an infinity exceeds every finite limit, so this is
        // "finite and within the limits" (the limits are finite or infinite, never NaN).
        let finite = core::convert::identity(
            #[inline(always)]
            |v: R| v.abs().lt(v.c(f64::INFINITY)),
        );
        let within = core::convert::identity(
            #[inline(always)]
            |v: R, limit: R| v.abs().le(limit) & finite(v),
        );
        within(st.x, self.position)
            & within(st.y, self.position)
            & finite(st.theta)
            & within(st.u, self.speed)
            & within(st.v, self.speed)
            & within(st.r, self.pitch_rate)
            & within(st.s, self.slot_lengths * slot_length)
            & within(st.s_dot, self.slot_speed)
            & within(st.w1, self.force)
    }
}

impl Limits {
    /// Why `st` is not a state a vehicle can be in, if it is not.
    pub fn violation(&self, st: &State, slot_length: f64) -> Option<String> {
        if let Some(i) = st.to_array().iter().position(|v| !v.is_finite()) {
            return Some(format!("{} is not finite", State::NAMES[i]));
        }
        let checks = [
            ("|x|", st.x.abs(), self.position, "m"),
            ("|y|", st.y.abs(), self.position, "m"),
            ("|u|", st.u.abs(), self.speed, "m/s"),
            ("|v|", st.v.abs(), self.speed, "m/s"),
            ("|r|", st.r.abs(), self.pitch_rate, "rad/s"),
            ("|s|", st.s.abs(), self.slot_lengths * slot_length, "m"),
            ("|s_dot|", st.s_dot.abs(), self.slot_speed, "m/s"),
            ("|w1|", st.w1.abs(), self.force, "N"),
        ];
        checks
            .iter()
            .find(|(_, value, limit, _)| value > limit)
            .map(|(name, value, limit, unit)| {
                format!("{name} = {value:.6e} {unit} exceeds {limit:e} {unit}")
            })
    }
}
