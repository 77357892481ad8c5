//! Vehicle parameters (Section 1 and 4 of the paper) and the model derived from them.
//!
//! [`ModelParams`] is what a user writes down; [`Model`] adds the quantities derived from it
//! once (inverses of constant masses) and evaluates the coupled heave/pitch accelerations that
//! both the plant and the controller need (`docs/model.md` §4, §6).

/// Hull parameters of eq. (2), with the paper's values of Section 4 as [`Default`].
///
/// Damping is `X_u u + X_uu |u| u` (`docs/model.md` §3), and likewise for heave and pitch; all
/// coefficients are positive for a dissipative hull.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleParams<R = f64> {
    /// Surge mass including added mass, kg (paper: 215).
    pub m11: R,
    /// Heave mass including added mass, kg (paper: 265).
    pub m22: R,
    /// Pitch inertia including added inertia, kg m^2 (paper: 80).
    pub m33: R,
    /// Linear surge damping `X_u`, kg/s (paper: 70).
    pub x_u: R,
    /// Quadratic surge damping `X_{u|u|}`, kg/m (paper: 100).
    pub x_uu: R,
    /// Linear heave damping `Y_v`, kg/s (paper: 100).
    pub y_v: R,
    /// Quadratic heave damping `Y_{v|v|}`, kg/m (paper: 200).
    pub y_vv: R,
    /// Linear pitch damping `N_r`, kg m^2/s (paper: 50).
    pub n_r: R,
    /// Quadratic pitch damping `N_{r|r|}`, kg m^2 (paper: 100).
    pub n_rr: R,
    /// Gravitational acceleration, m/s^2 (not given by the paper; 9.81).
    pub g: R,
    /// Distance of the hull's centre of gravity below its centre of buoyancy, m (paper: 0, the
    /// hull's mass spread uniformly). With `hull_mass` it gives the restoring moment
    /// `-hull_mass g bg sin(theta)` in pitch (`docs/model.md` §11).
    pub bg: R,
    /// The hull's own mass `m_h` (without the moving mass and the added mass), kg: the weight
    /// whose offset `bg` makes the restoring moment (paper: unused; 0 here by default).
    pub hull_mass: R,
}

crate::soa!(VehicleParams {
    m11,
    m22,
    m33,
    x_u,
    x_uu,
    y_v,
    y_vv,
    n_r,
    n_rr,
    g,
    bg,
    hull_mass
});

impl Default for VehicleParams {
    fn default() -> Self {
        VehicleParams {
            m11: 215.0,
            m22: 265.0,
            m33: 80.0,
            x_u: 70.0,
            x_uu: 100.0,
            y_v: 100.0,
            y_vv: 200.0,
            n_r: 50.0,
            n_rr: 100.0,
            g: 9.81,
            bg: 0.0,
            hull_mass: 0.0,
        }
    }
}

/// The internal point mass, its slot and its servo.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MovingMassParams<R = f64> {
    /// Point mass `m`, kg (paper: 1.0).
    pub mass: R,
    /// Slot length `l`, m; the mass moves in `[-l/2, l/2]` (paper: 0.2).
    pub slot_length: R,
    /// Servo time constant `T` of eq. (21), s. The paper gives no value; mmauv uses 0.1 s.
    pub lag: R,
}

crate::soa!(MovingMassParams {
    mass,
    slot_length,
    lag
});

impl Default for MovingMassParams {
    fn default() -> Self {
        MovingMassParams {
            mass: 1.0,
            slot_length: 0.2,
            lag: 0.1,
        }
    }
}

/// Thrust limits `F in [f_min, f_max]`, N (Remark 1; paper: `[0, 500]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThrusterLimits<R = f64> {
    /// Least thrust, N.
    pub f_min: R,
    /// Greatest thrust, N.
    pub f_max: R,
}

crate::soa!(ThrusterLimits { f_min, f_max });

impl Default for ThrusterLimits {
    fn default() -> Self {
        ThrusterLimits {
            f_min: 0.0,
            f_max: 500.0,
        }
    }
}

/// Everything the equations of motion need: hull and moving mass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelParams<R = f64> {
    /// Hull parameters.
    pub vehicle: VehicleParams<R>,
    /// Moving mass parameters.
    pub moving_mass: MovingMassParams<R>,
}

crate::soa!(ModelParams {
    vehicle,
    moving_mass
});

impl Default for ModelParams {
    fn default() -> Self {
        ModelParams {
            vehicle: VehicleParams::default(),
            moving_mass: MovingMassParams::default(),
        }
    }
}

/// Relative errors of a controller's copy of the parameters: the controller uses
/// `p * (1 + error)` for each parameter `p` (Section 4's "5% model inaccuracies").
///
/// The fields are named after the parameters; zero means exact.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[allow(missing_docs)] // each field is the relative error of the `VehicleParams` field of the same name
pub struct ModelError {
    pub m11: f64,
    pub m22: f64,
    pub m33: f64,
    pub x_u: f64,
    pub x_uu: f64,
    pub y_v: f64,
    pub y_vv: f64,
    pub n_r: f64,
    pub n_rr: f64,
    pub g: f64,
    /// Relative error of the point mass `m`.
    pub mass: f64,
    /// Relative error of the servo lag `T`.
    pub lag: f64,
}

impl ModelParams {
    /// The parameters as a controller with relative errors `e` believes them to be.
    pub fn perturbed(&self, e: &ModelError) -> ModelParams {
        let p = |value: f64, rel: f64| value * (1.0 + rel);
        let v = &self.vehicle;
        ModelParams {
            vehicle: VehicleParams {
                m11: p(v.m11, e.m11),
                m22: p(v.m22, e.m22),
                m33: p(v.m33, e.m33),
                x_u: p(v.x_u, e.x_u),
                x_uu: p(v.x_uu, e.x_uu),
                y_v: p(v.y_v, e.y_v),
                y_vv: p(v.y_vv, e.y_vv),
                n_r: p(v.n_r, e.n_r),
                n_rr: p(v.n_rr, e.n_rr),
                g: p(v.g, e.g),
                bg: v.bg,
                hull_mass: v.hull_mass,
            },
            moving_mass: MovingMassParams {
                mass: p(self.moving_mass.mass, e.mass),
                lag: p(self.moving_mass.lag, e.lag),
                slot_length: self.moving_mass.slot_length,
            },
        }
    }
}

/// [`ModelParams`] with the constant quantities derived once, for the hot path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Model<R = f64> {
    /// The parameters this model was built from.
    pub params: ModelParams<R>,
    pub(crate) inv_m11: R,
    pub(crate) inv_m22: R,
    pub(crate) inv_mass: R,
    pub(crate) inv_lag: R,
    /// `m11 - m22`, the Munk moment coefficient of eq. (2).
    pub(crate) munk: R,
    /// `m g`, N.
    pub(crate) mg: R,
    /// `l / 2`, m.
    pub(crate) half_slot: R,
    /// `hull_mass g bg`, N m: the restoring moment is `-restoring sin(theta)`.
    pub(crate) restoring: R,
    /// `1 / (m11 - m)`: the hull's own surge inertia in the first-principles model.
    pub(crate) inv_m11_hull: R,
}

crate::soa!(Model {
    params,
    inv_m11,
    inv_m22,
    inv_mass,
    inv_lag,
    munk,
    mg,
    half_slot,
    restoring,
    inv_m11_hull
});

impl Model {
    /// Derives the model. The parameters are taken as given; validation (positive masses and so
    /// on) is the caller's job, see `mmauv::scenario`.
    pub fn new(params: ModelParams) -> Model {
        let v = &params.vehicle;
        let mm = &params.moving_mass;
        Model {
            params,
            inv_m11: 1.0 / v.m11,
            inv_m22: 1.0 / v.m22,
            inv_mass: 1.0 / mm.mass,
            inv_lag: 1.0 / mm.lag,
            munk: v.m11 - v.m22,
            mg: mm.mass * v.g,
            half_slot: 0.5 * mm.slot_length,
            restoring: v.hull_mass * v.g * v.bg,
            inv_m11_hull: 1.0 / (v.m11 - mm.mass),
        }
    }

    /// The symmetric heave/pitch mass matrix `[[m22, m s], [m s, m33 + m s^2]]` that couples
    /// `v_dot` and `r_dot` through `w2` and `w3` (eqs. (2), (4); `docs/model.md` §4).
    pub fn heave_pitch_mass_matrix(&self, s: f64) -> [[f64; 2]; 2] {
        let v = self.vehicle();
        let ms = self.mass() * s;
        [[v.m22, ms], [ms, v.m33 + ms * s]]
    }
}

impl<R: Real> Model<R> {
    /// Hull parameters.
    #[inline(always)]
    pub fn vehicle(&self) -> &VehicleParams<R> {
        &self.params.vehicle
    }

    /// Point mass `m`, kg.
    #[inline(always)]
    pub fn mass(&self) -> R {
        self.params.moving_mass.mass
    }

    /// Half the slot length, `l/2`, m.
    #[inline(always)]
    pub fn half_slot(&self) -> R {
        self.half_slot
    }

    /// Heave and pitch accelerations `(v_dot, r_dot)` of eqs. (2) and (4), the same in the
    /// paper's model and the first-principles one (`docs/model.md` §4.3, §11).
    ///
    /// Substituting `w2 = -m(2 s_dot r + s r_dot)` and
    /// `w3 = s(-m g cos(theta) - m v_dot - m u r + w2)` into the heave and pitch rows of eq. (2)
    /// and moving the acceleration terms to the left gives
    ///
    /// ```text
    /// [ m22   m s       ] [v_dot]   [ -m11 u r - (Y_v + Y_vv|v|) v - 2 m s_dot r + tau2                 ]
    /// [ m s   m33 + m s^2] [r_dot] = [ (m11 - m22) u v - (N_r + N_rr|r|) r - m g s cos(theta)
    ///                                  - m s u r - 2 m s s_dot r + tau3                                  ]
    /// ```
    ///
    /// solved in closed form (the determinant `m22 m33 + m s^2 (m22 - m)` is positive whenever
    /// `m22 > m`). `tau3` also carries the hull's restoring moment `-hull_mass g bg sin(theta)`
    /// (zero in the paper). `v_rel` is the heave velocity relative to the water that the
    /// damping acts on (`v` when there is no current).
    #[inline(always)]
    pub fn heave_pitch_accel(
        &self,
        st: &State<R>,
        (sin_theta, cos_theta): (R, R),
        v_rel: R,
        tau_v: R,
        tau_r: R,
    ) -> (R, R) {
        let p = self.vehicle();
        let m = self.mass();
        let (u, r, s) = (st.u, st.r, st.s);
        let ms = m * s;
        let two_m_sdot_r = m * 2.0 * st.s_dot * r;
        let rhs_v = -p.m11 * u * r - (p.y_v + p.y_vv * v_rel.abs()) * v_rel - two_m_sdot_r + tau_v;
        let tau_r = tau_r - self.restoring * sin_theta;
        let rhs_r = self.munk * u * st.v
            - (p.n_r + p.n_rr * r.abs()) * r
            - s * (self.mg * cos_theta + m * u * r + two_m_sdot_r)
            + tau_r;
        let a22 = p.m33 + ms * s;
        let det = p.m22 * a22 - ms * ms;
        let inv_det = det.c(1.0) / det;
        (
            (a22 * rhs_v - ms * rhs_r) * inv_det,
            (p.m22 * rhs_r - ms * rhs_v) * inv_det,
        )
    }

    /// Surge and slot accelerations `(u_dot, s_ddot)` of the first-principles model
    /// (`docs/model.md` §11): the coupled rows
    ///
    /// ```text
    /// [ m11  m ] [u_dot ]   [ m22 v r + m s r^2 + F - (X_u + X_uu |u_rel|) u_rel + tau1 ]
    /// [ m    m ] [s_ddot] = [ m v r + m s r^2 - w1 - m g sin(theta)                      ]
    /// ```
    ///
    /// solved in closed form (the determinant `m (m11 - m)` is positive whenever `m11 > m`):
    /// `u_dot = (R1 - R2) / (m11 - m)`, `s_ddot = R2 / m - u_dot`, which is
    /// `s_ddot = s r^2 - w1/m - (u_dot - v r) - g sin(theta)`.
    #[inline(always)]
    pub fn surge_slot_accel(
        &self,
        st: &State<R>,
        sin_theta: R,
        u_rel: R,
        thrust: R,
        tau_u: R,
    ) -> (R, R) {
        let (r1, r2) = self.surge_slot_rhs(st, sin_theta, u_rel, thrust, tau_u);
        let u_dot = (r1 - r2) * self.inv_m11_hull;
        (u_dot, r2 * self.inv_mass - u_dot)
    }

    /// The right-hand sides `(R1, R2)` of [`Model::surge_slot_accel`].
    #[inline(always)]
    pub fn surge_slot_rhs(
        &self,
        st: &State<R>,
        sin_theta: R,
        u_rel: R,
        thrust: R,
        tau_u: R,
    ) -> (R, R) {
        let p = self.vehicle();
        let m = self.mass();
        let common = m * st.s * st.r * st.r;
        let r1 =
            p.m22 * st.v * st.r + common + thrust - (p.x_u + p.x_uu * u_rel.abs()) * u_rel + tau_u;
        let r2 = m * st.v * st.r + common - st.w1 - self.mg * sin_theta;
        (r1, r2)
    }
}

use crate::State;
use crate::real::Real;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{cos, sin};

    #[test]
    fn perturbed_scales_each_parameter_by_its_own_error_only() {
        let p = ModelParams::default();
        let e = ModelError {
            m11: 0.05,
            y_vv: -0.05,
            lag: 0.5,
            ..ModelError::default()
        };
        let q = p.perturbed(&e);
        assert_eq!(q.vehicle.m11, 215.0 * 1.05);
        assert_eq!(q.vehicle.y_vv, 200.0 * 0.95);
        assert_eq!(q.vehicle.m22, 265.0);
        assert_eq!(q.moving_mass.lag, 0.15000000000000002);
        assert_eq!(q.moving_mass.slot_length, 0.2);
    }

    /// The closed form must solve the 2x2 system of eqs. (2) and (4) as written: substitute the
    /// accelerations back into the heave and pitch rows of eq. (2) with `w2`, `w3` of eq. (4).
    #[test]
    fn heave_pitch_accel_satisfies_the_rows_of_eq_2_with_eq_4() {
        let model = Model::new(ModelParams::default());
        let p = model.vehicle();
        let m = model.mass();
        let st = State {
            theta: 0.3,
            u: 0.4,
            v: -0.2,
            r: 0.05,
            s: 0.08,
            s_dot: -0.03,
            ..State::default()
        };
        let (tau_v, tau_r) = (0.7, -0.2);
        let (v_dot, r_dot) =
            model.heave_pitch_accel(&st, (sin(st.theta), cos(st.theta)), st.v, tau_v, tau_r);
        let w2 = -m * (2.0 * st.s_dot * st.r + st.s * r_dot);
        let w3 = st.s * (-m * p.g * cos(st.theta) - m * v_dot - m * st.u * st.r + w2);
        let heave = -p.m11 * st.u * st.r - p.y_v * st.v - p.y_vv * st.v.abs() * st.v + w2 + tau_v;
        let pitch =
            (p.m11 - p.m22) * st.u * st.v - p.n_r * st.r - p.n_rr * st.r.abs() * st.r + w3 + tau_r;
        assert!((p.m22 * v_dot - heave).abs() < 1e-12);
        assert!((p.m33 * r_dot - pitch).abs() < 1e-12);
    }
}
