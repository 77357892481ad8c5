//! Four closed loops at once, in SIMD lanes: the math of the batched campaign engine.
//!
//! A campaign runs the same closed loop many times with different values. Here four runs
//! advance together, one per lane of a [`F`] (`wide::f64x4`: one AVX register when the crate is
//! compiled for AVX, two SSE2 registers otherwise, plain arrays elsewhere), in structure of
//! arrays: [`StateLanes`] holds each of the nine states as one vector. The scalar code stays the
//! reference; this module is the same arithmetic written for lanes:
//!
//! - [`trig`]: `sin` and `sin_cos` following `libm`'s algorithm lane by lane;
//! - [`PaperLanes`]: the paper's model ([`crate::PaperModel`]) for four parameter sets, each lane
//!   in its own slot mode, and its RK4 step ([`PaperLanes::rk4`], [`crate::rk4`]'s stages);
//! - [`EnvLanes`]: a disturbance made of constant and sine terms ([`crate::DisturbanceTerm`]), in
//!   still water, each lane with its own values;
//! - [`BacksteppingLanes`]: [`crate::Backstepping`] with the analytic `alpha_dot` on the paper's
//!   point-mass law ([`crate::ServoLaw::Paper`]), for four controllers.
//!
//! # Bit-identical lanes
//! Every lane computes exactly what the scalar code computes for its run: the same operations
//! in the same order (Rust never contracts `a * b + c` into a fused multiply-add, and neither
//! path calls `mul_add`), branches turned into per-lane selections of values both computed the
//! scalar way (`saturate`, the guard on `A`, the slot modes), and `sin`/`cos` by the same
//! algorithm ([`trig`]). The tests of this module and of the `mmauv` crate compare lanes with
//! the scalar code bit for bit, and whole campaigns with the scalar path byte for byte.
//!
//! What needs the scalar code stays there: the caller (the `mmauv` crate's campaign engine)
//! finishes each lane's step with [`crate::Plant::step_from`] from the lanes' first RK4 step
//! (the impact search when the step would carry the mass past an end of its slot), checks each
//! lane's state for divergence, samples the reference and records the samples lane by lane.

mod backstepping;
mod env;
mod paper;
pub mod trig;

pub use backstepping::{BacksteppingLanes, CommandLanes};
pub use env::{EnvLanes, MAX_TERMS};
pub use paper::{EnvCache, InputLanes, PaperLanes};

use crate::{Model, RefSample, State};

/// Runs per batch: the lanes of [`F`].
pub const LANES: usize = 4;

/// One value of each of the [`LANES`] runs.
pub type F = wide::f64x4;

/// The nine states of four runs, one vector each (structure of arrays).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[allow(missing_docs)] // the fields of `State`, one lane per run
pub struct StateLanes {
    pub x: F,
    pub y: F,
    pub theta: F,
    pub u: F,
    pub v: F,
    pub r: F,
    pub s: F,
    pub s_dot: F,
    pub w1: F,
}

impl StateLanes {
    /// The states of four runs.
    pub fn from_states(states: &[State; LANES]) -> Self {
        let field = |f: fn(&State) -> f64| F::from(core::array::from_fn(|j| f(&states[j])));
        StateLanes {
            x: field(|s| s.x),
            y: field(|s| s.y),
            theta: field(|s| s.theta),
            u: field(|s| s.u),
            v: field(|s| s.v),
            r: field(|s| s.r),
            s: field(|s| s.s),
            s_dot: field(|s| s.s_dot),
            w1: field(|s| s.w1),
        }
    }

    /// The state of each run.
    pub fn to_states(&self) -> [State; LANES] {
        let [x, y, theta, u, v, r, s, s_dot, w1] = [
            self.x, self.y, self.theta, self.u, self.v, self.r, self.s, self.s_dot, self.w1,
        ]
        .map(F::to_array);
        core::array::from_fn(|j| State {
            x: x[j],
            y: y[j],
            theta: theta[j],
            u: u[j],
            v: v[j],
            r: r[j],
            s: s[j],
            s_dot: s_dot[j],
            w1: w1[j],
        })
    }

    /// `self + a k`, state by state (the RK4 stages' `x + a k`).
    #[inline(always)]
    fn axpy(&self, a: F, k: &StateLanes) -> StateLanes {
        StateLanes {
            x: self.x + a * k.x,
            y: self.y + a * k.y,
            theta: self.theta + a * k.theta,
            u: self.u + a * k.u,
            v: self.v + a * k.v,
            r: self.r + a * k.r,
            s: self.s + a * k.s,
            s_dot: self.s_dot + a * k.s_dot,
            w1: self.w1 + a * k.w1,
        }
    }
}

/// [`Model`] for four lanes: the parameters and constant inverses that the plant
/// ([`PaperLanes`]) and the controllers ([`BacksteppingLanes`]) read, one parameter set per lane.
#[derive(Clone, Copy, Debug, PartialEq)]
#[allow(missing_docs)] // `Model`'s parameters and inverses, one lane per run
pub struct ModelLanes {
    pub m11: F,
    pub m22: F,
    pub m33: F,
    pub x_u: F,
    pub x_uu: F,
    pub y_v: F,
    pub y_vv: F,
    pub n_r: F,
    pub n_rr: F,
    pub g: F,
    pub mass: F,
    pub inv_m11: F,
    pub inv_m22: F,
    pub inv_mass: F,
    pub inv_lag: F,
    pub munk: F,
    pub mg: F,
    pub restoring: F,
    pub half_slot: F,
}

impl ModelLanes {
    /// The models of four runs.
    pub fn new(models: &[&Model; LANES]) -> Self {
        let f = |g: fn(&Model) -> f64| F::from(core::array::from_fn(|j| g(models[j])));
        ModelLanes {
            m11: f(|m| m.vehicle().m11),
            m22: f(|m| m.vehicle().m22),
            m33: f(|m| m.vehicle().m33),
            x_u: f(|m| m.vehicle().x_u),
            x_uu: f(|m| m.vehicle().x_uu),
            y_v: f(|m| m.vehicle().y_v),
            y_vv: f(|m| m.vehicle().y_vv),
            n_r: f(|m| m.vehicle().n_r),
            n_rr: f(|m| m.vehicle().n_rr),
            g: f(|m| m.vehicle().g),
            mass: f(|m| m.mass()),
            inv_m11: f(|m| m.inv_m11),
            inv_m22: f(|m| m.inv_m22),
            inv_mass: f(|m| m.inv_mass),
            inv_lag: f(|m| m.inv_lag),
            munk: f(|m| m.munk),
            mg: f(|m| m.mg),
            restoring: f(|m| m.restoring),
            half_slot: f(|m| m.half_slot),
        }
    }
}

/// The references of four runs at their sample times.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RefLanes {
    /// `q_d`.
    pub q: [F; 2],
    /// `q_d_dot`.
    pub q_dot: [F; 2],
    /// `q_d_ddot`.
    pub q_ddot: [F; 2],
}

impl RefLanes {
    /// The references of four runs.
    pub fn from_samples(r: &[RefSample; LANES]) -> Self {
        let f = |g: fn(&RefSample) -> f64| F::from(core::array::from_fn(|j| g(&r[j])));
        RefLanes {
            q: [f(|r| r.q[0]), f(|r| r.q[1])],
            q_dot: [f(|r| r.q_dot[0]), f(|r| r.q_dot[1])],
            q_ddot: [f(|r| r.q_ddot[0]), f(|r| r.q_ddot[1])],
        }
    }
}

/// `sat(a)` of Remark 1 ([`crate::saturate`]) in every lane: a NaN stays NaN.
#[inline(always)]
pub fn saturate(a: F, lo: F, hi: F) -> F {
    a.simd_lt(lo).select(lo, a.simd_gt(hi).select(hi, a))
}

/// Per lane: `t` where `mask` is set, `f` elsewhere (a lane's `if`).
#[inline(always)]
fn pick(mask: F, t: F, f: F) -> F {
    mask.select(t, f)
}
