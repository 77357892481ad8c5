//! What the lane code of one width shares: vectors of per-lane values, the states, models and
//! references of a batch of runs in structure of arrays, and per-lane selections.

use fearless_simd::prelude::*;

use super::{F, LANES, M, Simd};
use crate::{Model, RefSample, State};

/// The vector of `a`'s values, lane by lane.
#[inline(always)]
pub fn lanes<S: Simd>(simd: S, a: [f64; LANES]) -> F<S> {
    F::simd_from(simd, a)
}

/// Every lane `x`.
#[inline(always)]
pub fn splat<S: Simd>(simd: S, x: f64) -> F<S> {
    F::splat(simd, x)
}

/// The mask whose lane `j` is `on[j]`.
#[inline(always)]
pub fn mask<S: Simd>(simd: S, on: [bool; LANES]) -> M<S> {
    M::from_bitmask(simd, (0..LANES).map(|j| u64::from(on[j]) << j).sum())
}

/// True when lane `j` of `m` is set.
#[inline(always)]
pub fn is_set<S: Simd>(m: M<S>, j: usize) -> bool {
    m.to_bitmask() & (1 << j) != 0
}

/// The nine states of the runs of a batch, one vector each (structure of arrays).
#[derive(Clone, Copy, Debug)]
#[allow(missing_docs)] // the fields of `State`, one lane per run
pub struct StateLanes<S: Simd> {
    pub x: F<S>,
    pub y: F<S>,
    pub theta: F<S>,
    pub u: F<S>,
    pub v: F<S>,
    pub r: F<S>,
    pub s: F<S>,
    pub s_dot: F<S>,
    pub w1: F<S>,
}

impl<S: Simd> StateLanes<S> {
    /// The states of the runs of a batch (read where they are: no copy of them is made).
    #[inline(always)]
    pub fn from_states(simd: S, states: [&State; LANES]) -> Self {
        let field = |f: fn(&State) -> f64| lanes(simd, states.map(f));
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
    #[inline(always)]
    pub fn to_states(&self) -> [State; LANES] {
        let [x, y, theta, u, v, r, s, s_dot, w1] = [
            self.x, self.y, self.theta, self.u, self.v, self.r, self.s, self.s_dot, self.w1,
        ]
        .map(<[f64; LANES]>::from);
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

    /// Per lane: `a`'s state where `mask` is set, `b`'s elsewhere.
    #[inline(always)]
    pub fn select(mask: M<S>, a: &Self, b: &Self) -> Self {
        StateLanes {
            x: mask.select(a.x, b.x),
            y: mask.select(a.y, b.y),
            theta: mask.select(a.theta, b.theta),
            u: mask.select(a.u, b.u),
            v: mask.select(a.v, b.v),
            r: mask.select(a.r, b.r),
            s: mask.select(a.s, b.s),
            s_dot: mask.select(a.s_dot, b.s_dot),
            w1: mask.select(a.w1, b.w1),
        }
    }

    /// `self + a k`, state by state (the RK4 stages' `x + a k`).
    #[inline(always)]
    pub(super) fn axpy(&self, a: F<S>, k: &StateLanes<S>) -> StateLanes<S> {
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

/// [`Model`] for the lanes: the parameters and constant inverses that the plant
/// (`PaperLanes`) and the controllers (`BacksteppingLanes`) read, one parameter set per lane.
#[derive(Clone, Copy, Debug)]
#[allow(missing_docs)] // `Model`'s parameters and inverses, one lane per run
pub struct ModelLanes<S: Simd> {
    pub m11: F<S>,
    pub m22: F<S>,
    pub m33: F<S>,
    pub x_u: F<S>,
    pub x_uu: F<S>,
    pub y_v: F<S>,
    pub y_vv: F<S>,
    pub n_r: F<S>,
    pub n_rr: F<S>,
    pub g: F<S>,
    pub mass: F<S>,
    pub inv_m11: F<S>,
    pub inv_m22: F<S>,
    pub inv_mass: F<S>,
    pub inv_lag: F<S>,
    pub munk: F<S>,
    pub mg: F<S>,
    pub restoring: F<S>,
    pub half_slot: F<S>,
}

impl<S: Simd> ModelLanes<S> {
    /// The models of the runs of a batch.
    pub fn new(simd: S, models: &[&Model; LANES]) -> Self {
        let f = |g: fn(&Model) -> f64| lanes(simd, core::array::from_fn(|j| g(models[j])));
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

/// The references of the runs of a batch at their sample times.
#[derive(Clone, Copy, Debug)]
pub struct RefLanes<S: Simd> {
    /// `q_d`.
    pub q: [F<S>; 2],
    /// `q_d_dot`.
    pub q_dot: [F<S>; 2],
    /// `q_d_ddot`.
    pub q_ddot: [F<S>; 2],
}

impl<S: Simd> RefLanes<S> {
    /// The references of the runs of a batch (read where they are).
    #[inline(always)]
    pub fn from_samples(simd: S, r: [&RefSample; LANES]) -> Self {
        let f = |g: fn(&RefSample) -> f64| lanes(simd, r.map(g));
        RefLanes {
            q: [f(|r| r.q[0]), f(|r| r.q[1])],
            q_dot: [f(|r| r.q_dot[0]), f(|r| r.q_dot[1])],
            q_ddot: [f(|r| r.q_ddot[0]), f(|r| r.q_ddot[1])],
        }
    }

    /// The reference of each run.
    #[inline(always)]
    pub fn to_samples(&self) -> [RefSample; LANES] {
        let [q0, q1, d0, d1, dd0, dd1] = [
            self.q[0],
            self.q[1],
            self.q_dot[0],
            self.q_dot[1],
            self.q_ddot[0],
            self.q_ddot[1],
        ]
        .map(<[f64; LANES]>::from);
        core::array::from_fn(|j| RefSample {
            q: [q0[j], q1[j]],
            q_dot: [d0[j], d1[j]],
            q_ddot: [dd0[j], dd1[j]],
        })
    }
}

/// `sat(a)` of Remark 1 ([`crate::saturate`]) in every lane: a NaN stays NaN.
#[inline(always)]
pub fn saturate<S: Simd>(a: F<S>, lo: F<S>, hi: F<S>) -> F<S> {
    a.simd_lt(lo).select(lo, a.simd_gt(hi).select(hi, a))
}

/// Per lane: `t` where `mask` is set, `f` elsewhere (a lane's `if`).
#[inline(always)]
pub(super) fn pick<S: Simd>(mask: M<S>, t: F<S>, f: F<S>) -> F<S> {
    mask.select(t, f)
}
