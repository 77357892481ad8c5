//! A cascaded PID baseline, built the way vehicle engineers build one, on the shared
//! point-mass servo ([`PointMassServo`], Section 3 of the paper); `docs/model.md` §13.1-§13.2.
//!
//! All errors are taken in the reference's path frame ([`PathErrors`]): `e_at` along the
//! path, `e_y` across it (positive above; `y - y_d` on a level path), the path angle `chi_d`.
//!
//! 1. **Along-track speed**, a PI on thrust. The speed reference pulls the along-track error
//!    in, `u_ref = V - k_x e_at`; with `e_u = u_ref - u`,
//!    `F = X_u u_ref + X_uu |u_ref| u_ref + k_pu e_u + k_iu i_u`, `i_u = integral of e_u dt`
//!    (the first two terms are the trim thrust of the controller's model of eq. (2)).
//! 2. **Depth (cross-track), outer loop**: the pitch command. Above the path (`e_y > 0`) the
//!    nose must go down (`docs/model.md` §1: `theta` nose-up positive), so
//!    `theta_ref = chi_d + sat(-(k_py e_y + k_iy i_y + k_dy e_y'), theta_max)` with
//!    `i_y = integral of e_y dt` and `e_y'` from the measured velocity (eq. (1)).
//! 3. **Pitch, inner loop**: the mass offset. With `e_th = theta_ref - theta` and the path's
//!    turn rate as the pitch-rate reference, the moment asked for is
//!    `M_c = k_pth e_th + k_ith i_th + k_dth (chi_d' - r)`. The pitch row of eq. (2) with eq. (4)
//!    gives the mass's moment `-m g cos(theta) s` (`docs/model.md` §4.4: `w3 = -s A + ...`), so
//!    the offset that makes it is `s_raw = -M_c / (m g cos(theta))` (`cos(theta)` kept at least
//!    0.1 in magnitude, with its sign): a mass moved forward (`s > 0`) pitches the nose down.
//!    `s_c = sat(s_raw)` to the slot goes to the point-mass servo.
//!
//! **Anti-windup**: each integrator stops integrating while its loop's output is saturated and
//! its error would drive it further in (conditional integration): the speed integrator at the
//! thruster's limits, the pitch integrator at the ends of the slot, and the depth integrator
//! when its pitch offset is at `theta_max` or when the slot is at the end the depth loop pushes
//! towards (the cascade saturates as the actuator does). The integrators advance by the time
//! between samples (backward Euler); the first sample does not integrate.

use crate::control::path::{PathErrors, wrap};
use crate::control::{
    Command, Controller, GainError, Offset, PointMassServo, ServoGains, ServoLaw, Signal, saturate,
};
use crate::real::Real;
use crate::{Model, PitchTrig, RefSample, State, ThrusterLimits};

/// Gains of the cascaded PID ([`Pid`]); the point-mass loop's are [`ServoGains`]. The defaults
/// ([`PidGains::baseline`]) track the paper's nominal experiment within 0.3 m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidGains<R = f64> {
    /// `k_x`, 1/s: speed reference per metre of along-track error, `u_ref = V - k_x e_at`
    /// (0.05; typically 0.01-0.5).
    pub k_x: R,
    /// `k_pu`, N s/m: proportional thrust per m/s of speed error (200; typically 50-2000).
    pub k_pu: R,
    /// `k_iu`, N/m: integral thrust per metre of integrated speed error (50; typically 0-500).
    pub k_iu: R,
    /// `k_py`, rad/m: pitch offset per metre of cross-track error (4; typically 1-50).
    pub k_py: R,
    /// `k_iy`, rad/(m s): integral pitch offset (0.02; typically 0-1).
    pub k_iy: R,
    /// `k_dy`, rad s/m: pitch offset per m/s of cross-track rate (0; typically 0-500).
    pub k_dy: R,
    /// `theta_max`, rad: the largest pitch offset from the path angle the depth loop asks for
    /// (0.5; in (0, pi/2)).
    pub theta_max: R,
    /// `k_pth`, N m/rad: pitch moment per radian of pitch error (4; typically 0.5-50).
    pub k_pth: R,
    /// `k_ith`, N m/(rad s): integral pitch moment (0.05; typically 0-5).
    pub k_ith: R,
    /// `k_dth`, N m s/rad: pitch moment per rad/s of pitch-rate error (40; typically 0-200;
    /// the hull's own damping `N_r` is 50).
    pub k_dth: R,
}

crate::soa!(PidGains {
    k_x,
    k_pu,
    k_iu,
    k_py,
    k_iy,
    k_dy,
    theta_max,
    k_pth,
    k_ith,
    k_dth
});

impl PidGains {
    /// mmauv's default gains, set by hand on the nominal experiment (a few runs of
    /// `mmauv run paper-nominal --set "controller={kind='pid',...}"` around a first design with
    /// the depth loop at about a tenth of the pitch loop's bandwidth; README, *Controllers
    /// compared*).
    pub fn baseline() -> Self {
        PidGains {
            k_x: 0.05,
            k_pu: 200.0,
            k_iu: 50.0,
            k_py: 4.0,
            k_iy: 0.02,
            k_dy: 0.0,
            theta_max: 0.5,
            k_pth: 4.0,
            k_ith: 0.05,
            k_dth: 40.0,
        }
    }

    fn named(&self) -> [(&'static str, f64); 10] {
        [
            ("k_x", self.k_x),
            ("k_pu", self.k_pu),
            ("k_iu", self.k_iu),
            ("k_py", self.k_py),
            ("k_iy", self.k_iy),
            ("k_dy", self.k_dy),
            ("theta_max", self.theta_max),
            ("k_pth", self.k_pth),
            ("k_ith", self.k_ith),
            ("k_dth", self.k_dth),
        ]
    }
}

/// Least `|cos(theta)|` used to turn a moment into an offset (near vertical the mass has no
/// lever, and the demand saturates instead of blowing up).
pub const COS_MIN: f64 = 0.1;

/// The signals [`Pid`] publishes, in the order of its `timeseries.csv` columns.
const SIGNALS: [Signal; 11] = [
    Signal {
        name: "u_ref",
        unit: "m/s",
        description: "speed reference u_ref = V - k_x e_at",
    },
    Signal {
        name: "e_u",
        unit: "m/s",
        description: "speed error e_u = u_ref - u",
    },
    Signal {
        name: "i_u",
        unit: "m",
        description: "speed integrator, integral of e_u dt (anti-windup at the thrust limits)",
    },
    Signal {
        name: "e_y",
        unit: "m",
        description: "cross-track error, positive above the path (y - y_d on a level path)",
    },
    Signal {
        name: "i_y",
        unit: "m s",
        description: "depth integrator, integral of e_y dt (anti-windup at theta_max and the slot's ends)",
    },
    Signal {
        name: "theta_ref",
        unit: "rad",
        description: "pitch command of the depth loop, chi_d plus the saturated offset",
    },
    Signal {
        name: "e_th",
        unit: "rad",
        description: "pitch error e_th = theta_ref - theta",
    },
    Signal {
        name: "i_th",
        unit: "rad s",
        description: "pitch integrator, integral of e_th dt (anti-windup at the slot's ends)",
    },
    Signal {
        name: "M_c",
        unit: "N m",
        description: "pitch moment asked of the mass, M_c = -m g cos(theta) s_raw",
    },
    Signal {
        name: "s_raw",
        unit: "m",
        description: "point-mass offset demand before the slot's limits",
    },
    Signal {
        name: "w1d",
        unit: "N",
        description: "desired servo force w1^d of eq. (20)",
    },
];

/// The internal signals of the last command of [`Pid`] ([`PidLaw::signals`], in any [`Real`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PidSignals<R = f64> {
    /// `u_ref`, m/s.
    pub u_ref: R,
    /// `e_u`, m/s.
    pub e_u: R,
    /// `e_y`, m.
    pub e_y: R,
    /// `theta_ref`, rad.
    pub theta_ref: R,
    /// `e_th`, rad.
    pub e_th: R,
    /// `M_c`, N m.
    pub moment: R,
    /// Thrust demand, N, before the thruster's limits.
    pub thrust: R,
    /// Offset demand, m, before the slot's limits.
    pub s_raw: R,
    /// Commanded offset, m.
    pub s_c: R,
    /// `w1d`, N.
    pub w1d: R,
    /// Servo command `w1c` of the point-mass law (Section 3), N.
    pub w1c: R,
}

crate::soa!(PidSignals {
    u_ref,
    e_u,
    e_y,
    theta_ref,
    e_th,
    moment,
    thrust,
    s_raw,
    s_c,
    w1d,
    w1c
});

/// The three integrators.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PidIntegrators<R = f64> {
    /// `i_u`, m.
    pub i_u: R,
    /// `i_y`, m s.
    pub i_y: R,
    /// `i_th`, rad s.
    pub i_th: R,
}

crate::soa!(PidIntegrators { i_u, i_y, i_th });

/// The cascaded PID on the point-mass servo: the law ([`PidLaw`]) with the signals of its
/// last command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pid {
    law: PidLaw,
    last: PidSignals,
}

/// The law of [`Pid`] in any [`Real`] (one run, or one per SIMD lane): its copy of the model,
/// its gains, the servo, the thruster's limits (for the speed loop's anti-windup), and what it
/// keeps from sample to sample: the integrators and the previous sample's time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidLaw<R = f64> {
    pub(crate) model: Model<R>,
    pub(crate) gains: PidGains<R>,
    pub(crate) servo: PointMassServo<R>,
    pub(crate) thruster: ThrusterLimits<R>,
    pub(crate) integ: PidIntegrators<R>,
    /// Time of the previous sample; NaN before the first (and `t > NaN` is false: the first
    /// sample does not integrate).
    pub(crate) previous: R,
}

crate::soa!(PidLaw {
    model,
    gains,
    servo,
    thruster,
    integ,
    previous
});

/// True where a loop's output `raw` is past a limit of `[lo, hi]` on the side its error `push`
/// drives it towards: above `hi` with `push > 0`, or below `lo` (and not above `hi`) with
/// `push < 0`. The conditional integration's test, `side != 0 && side == sign(push)` with
/// `side` of `raw` against the limits (+1 above `hi`, else -1 below `lo`, else 0) and `sign`
/// +1, -1 or 0 (for zero and NaN), as masks.
#[inline(always)]
fn pushes_past<R: Real>(raw: R, lo: R, hi: R, push: R) -> R::Mask {
    let zero = push.c(0.0);
    let above = raw.gt(hi);
    let below = !above & raw.lt(lo);
    (above & push.gt(zero)) | (below & push.lt(zero))
}

impl Pid {
    /// The signals it publishes ([`Controller::signals`]).
    pub const SIGNALS: &'static [Signal] = &SIGNALS;

    /// A PID with its own copy of the parameters `model` (for the trim thrust, the mass's
    /// moment and the servo), the thruster's limits (for the speed loop's anti-windup), the
    /// `gains` and the servo's.
    pub fn new(
        model: Model,
        thruster: ThrusterLimits,
        gains: PidGains,
        servo: ServoGains,
        law: ServoLaw,
    ) -> Result<Self, GainError> {
        let servo_named = [("k_d", servo.k_d), ("k_p", servo.k_p), ("k_w", servo.k_w)];
        if let Some((name, _)) = gains
            .named()
            .iter()
            .chain(&servo_named)
            .find(|(_, v)| !v.is_finite())
        {
            return Err(GainError::NotFinite(name));
        }
        Ok(Pid {
            law: PidLaw {
                model,
                gains,
                servo: PointMassServo::new(model, servo, law),
                thruster,
                integ: PidIntegrators::default(),
                previous: f64::NAN,
            },
            last: PidSignals::default(),
        })
    }

    /// The gains.
    pub fn gains(&self) -> &PidGains {
        &self.law.gains
    }

    /// The integrators' values after the last command.
    pub fn integrators(&self) -> &PidIntegrators {
        &self.law.integ
    }

    /// The internal signals of the last command.
    pub fn last(&self) -> &PidSignals {
        &self.last
    }

    /// The law, with what it keeps from sample to sample (for the SIMD lanes).
    pub fn law(&self) -> &PidLaw {
        &self.law
    }

    /// The controller with its law's memory replaced by `law`'s (after the lanes computed it).
    pub fn set_law(&mut self, law: PidLaw) {
        self.law = law;
    }
}

/// What the three loops' outputs owe to this sample's errors and not to the integrators.
#[derive(Clone, Copy, Debug)]
struct Loops<R> {
    u_ref: R,
    e_u: R,
    /// The thrust but its integral term, `trim + k_pu e_u`.
    thrust_pd: R,
    /// `k_py e_y`.
    depth_p: R,
    /// `k_dy e_y'`.
    depth_d: R,
    /// `k_dth (chi_d' - r)`.
    pitch_d: R,
    /// `cos(theta)`, at least `COS_MIN` in magnitude, with its sign.
    c: R,
    /// `m g c`.
    mg_c: R,
}

/// The loops' outputs for one set of integrator values.
#[derive(Clone, Copy, Debug)]
struct Outputs<R> {
    thrust: R,
    offset_raw: R,
    theta_ref: R,
    e_th: R,
    moment: R,
    s_raw: R,
}

impl<R: Real> PidLaw<R> {
    fn loops(&self, st: &State<R>, pe: &PathErrors<R>, cs: R) -> Loops<R> {
        let g = &self.gains;
        let p = self.model.vehicle();
        let u_ref = pe.speed - g.k_x * pe.along;
        let e_u = u_ref - st.u;
        let trim = (p.x_u + p.x_uu * u_ref.abs()) * u_ref;
        let c = R::select(
            cs.abs().lt(cs.c(COS_MIN)),
            R::select(cs.lt(cs.c(0.0)), cs.c(-COS_MIN), cs.c(COS_MIN)),
            cs,
        );
        Loops {
            u_ref,
            e_u,
            thrust_pd: trim + g.k_pu * e_u,
            depth_p: g.k_py * pe.cross,
            depth_d: g.k_dy * pe.cross_dot,
            pitch_d: g.k_dth * (pe.chi_dot - st.r),
            c,
            mg_c: self.model.mg * c,
        }
    }

    /// The three loops' outputs at this sample for integrator values `i`.
    fn outputs(
        &self,
        st: &State<R>,
        pe: &PathErrors<R>,
        l: &Loops<R>,
        i: &PidIntegrators<R>,
    ) -> Outputs<R> {
        let g = &self.gains;
        let thrust = l.thrust_pd + g.k_iu * i.i_u;
        let offset_raw = -(l.depth_p + g.k_iy * i.i_y + l.depth_d);
        let offset = saturate(offset_raw, -g.theta_max, g.theta_max);
        let theta_ref = pe.chi + offset;
        let e_th = wrap(theta_ref - st.theta);
        let moment = g.k_pth * e_th + g.k_ith * i.i_th + l.pitch_d;
        Outputs {
            thrust,
            offset_raw,
            theta_ref,
            e_th,
            moment,
            s_raw: -moment / l.mg_c,
        }
    }

    /// The law at one sample at time `t`, from the measured state `st` with `(sin(theta),
    /// cos(theta))` of it in `trig`, and the reference `rf`: the command and every internal
    /// signal. Advances the integrators (with the anti-windup of the module's documentation)
    /// and keeps `t` for the next sample's time step.
    #[inline(always)]
    pub fn signals(
        &mut self,
        t: R,
        st: &State<R>,
        rf: &RefSample<R>,
        trig: (R, R),
    ) -> PidSignals<R> {
        let pe = PathErrors::with_trig(st, trig, rf);
        // No time step at the first sample (the previous time is NaN) nor when time did not
        // advance.
        let dt = R::select(t.gt(self.previous), t - self.previous, t.c(0.0));
        self.previous = t;
        let half = self.model.half_slot;
        let g = self.gains;
        let l = self.loops(st, &pe, trig.1);
        // Tentative integration with this sample's errors, then each integrator kept back
        // where its loop is saturated in the direction its error pushes.
        let old = self.integ;
        let now = self.outputs(st, &pe, &l, &old);
        let next = PidIntegrators {
            i_u: old.i_u + l.e_u * dt,
            i_y: old.i_y + pe.cross * dt,
            i_th: old.i_th + now.e_th * dt,
        };
        let tentative = self.outputs(st, &pe, &l, &next);
        // Speed: F rises with e_u.
        let hold_u = pushes_past(
            tentative.thrust,
            self.thruster.f_min,
            self.thruster.f_max,
            l.e_u,
        );
        // Pitch: s_raw moves as -e_th / cos(theta).
        let slot = |push: R| pushes_past(tentative.s_raw, -half, half, push);
        let hold_th = slot(-now.e_th / l.c);
        // Depth: the offset moves as -e_y, and the offset demand as +e_y / cos(theta).
        let hold_y = pushes_past(tentative.offset_raw, -g.theta_max, g.theta_max, -pe.cross)
            | slot(pe.cross / l.c);
        let next = PidIntegrators {
            i_u: R::select(hold_u, old.i_u, next.i_u),
            i_y: R::select(hold_y, old.i_y, next.i_y),
            i_th: R::select(hold_th, old.i_th, next.i_th),
        };
        self.integ = next;
        let out = self.outputs(st, &pe, &l, &next);
        let s_c = saturate(out.s_raw, -half, half);
        let servo = self.servo.command_at(st, trig, s_c, out.thrust);
        PidSignals {
            u_ref: l.u_ref,
            e_u: l.e_u,
            e_y: pe.cross,
            theta_ref: out.theta_ref,
            e_th: out.e_th,
            moment: out.moment,
            thrust: out.thrust,
            s_raw: out.s_raw,
            s_c,
            w1d: servo.w1d,
            w1c: servo.w1c,
        }
    }
}

impl Controller for Pid {
    fn command(&mut self, t: f64, st: &State, rf: &RefSample) -> Command {
        self.command_at(t, st, rf, &PitchTrig::of(st.theta))
    }

    fn command_at(&mut self, t: f64, st: &State, rf: &RefSample, trig: &PitchTrig) -> Command {
        let s = self.law.signals(t, st, rf, trig.at(st.theta));
        self.last = s;
        Command {
            thrust: s.thrust,
            w1c: s.w1c,
            offset: Some(Offset {
                demand: s.s_raw,
                s_c: s.s_c,
            }),
        }
    }

    fn signals(&self) -> &'static [Signal] {
        &SIGNALS
    }

    fn read_signals(&self, out: &mut [f64]) {
        let l = &self.last;
        let i = &self.law.integ;
        out.copy_from_slice(&[
            l.u_ref,
            l.e_u,
            i.i_u,
            l.e_y,
            i.i_y,
            l.theta_ref,
            l.e_th,
            i.i_th,
            l.moment,
            l.s_raw,
            l.w1d,
        ]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::{Dynamics, PaperModel, PlantInput, SlotContact};
    use crate::{EnvSample, ModelParams};

    /// Where a loop's output sits against its limit: -1 below, +1 above, 0 inside (the
    /// anti-windup's test as first written, on integers).
    fn side(raw: f64, lo: f64, hi: f64) -> i8 {
        if raw > hi {
            1
        } else if raw < lo {
            -1
        } else {
            0
        }
    }

    fn sign(x: f64) -> i8 {
        if x > 0.0 {
            1
        } else if x < 0.0 {
            -1
        } else {
            0
        }
    }

    /// The mask of the conditional integration is the test on sides and signs it replaces,
    /// at and around the limits, at both zeros, the infinities and NaN, and with the limits
    /// crossed (`lo > hi`).
    #[test]
    fn pushes_past_is_side_equal_to_sign() {
        let values = [
            f64::NEG_INFINITY,
            -2.0,
            -1.0,
            -0.5,
            -0.0,
            0.0,
            0.5,
            1.0,
            2.0,
            f64::INFINITY,
            f64::NAN,
        ];
        for raw in values {
            for lo in values {
                for hi in values {
                    for push in values {
                        let s = side(raw, lo, hi);
                        assert_eq!(
                            pushes_past(raw, lo, hi, push),
                            s != 0 && s == sign(push),
                            "raw {raw} in [{lo}, {hi}], push {push}"
                        );
                    }
                }
            }
        }
    }

    fn pid() -> Pid {
        Pid::new(
            Model::new(ModelParams::default()),
            ThrusterLimits::default(),
            PidGains::baseline(),
            ServoGains::paper_nominal(),
            ServoLaw::Paper,
        )
        .unwrap()
    }

    fn level() -> RefSample {
        RefSample {
            q: [0.0, 0.0],
            q_dot: [0.01, 0.0],
            q_ddot: [0.0, 0.0],
        }
    }

    /// `docs/model.md` §1 and the pitch row of eq. (2) with eq. (4): above the path the loop asks
    /// for nose down, a mass forward, and the plant's pitch acceleration from that mass is
    /// indeed nose down; below the path all three signs flip.
    #[test]
    fn above_the_path_the_mass_goes_forward_and_the_nose_down() {
        let model = Model::new(ModelParams::default());
        for (height, nose) in [(0.2, -1.0), (-0.2, 1.0)] {
            let mut c = pid();
            let st = State {
                y: height,
                u: 0.01,
                ..State::default()
            };
            c.command(0.0, &st, &level());
            let l = *c.last();
            assert_eq!(sign(l.theta_ref), sign(nose), "theta_ref {}", l.theta_ref);
            assert_eq!(sign(l.s_c), sign(-nose), "s_c {}", l.s_c);
            // The mass held at s_c (at rest): the plant's pitch acceleration has the sign asked.
            let held = State { s: l.s_c, ..st };
            let d = PaperModel::new(model).derivative(
                &held,
                &PlantInput::default(),
                &EnvSample::default(),
                SlotContact::Free,
            );
            assert_eq!(sign(d.r), sign(nose), "r_dot {}", d.r);
            // And the moment asked for is the plant's: M_c = -m g cos(theta) s_raw.
            assert!((l.moment + 9.81 * l.s_raw).abs() < 1e-12);
        }
    }

    /// Behind the reference and slower than it: more thrust than the trim, and the speed
    /// reference above the path's speed.
    #[test]
    fn behind_the_reference_the_thrust_rises_above_trim() {
        let mut c = pid();
        let cmd = c.command(
            0.0,
            &State {
                x: -0.1,
                u: 0.01,
                ..State::default()
            },
            &level(),
        );
        let trim = 70.0 * 0.01 + 100.0 * 0.01 * 0.01;
        assert!(c.last().u_ref > 0.01);
        assert!(cmd.thrust > trim, "F = {}", cmd.thrust);
    }

    /// Anti-windup: with the thrust at its upper limit and the speed error still positive the
    /// speed integrator stays where it is; with the slot at its end and the pitch error pushing
    /// further, so do the pitch and depth integrators. Where nothing saturates they integrate.
    #[test]
    fn integrators_hold_while_their_actuator_is_saturated() {
        let rf = level();
        // Far behind and far above: thrust and slot both saturated.
        let far = State {
            x: -1e4,
            y: 5.0,
            ..State::default()
        };
        let mut c = pid();
        for k in 0..50 {
            let cmd = c.command(0.1 * k as f64, &far, &rf);
            assert!(cmd.thrust > 500.0 && cmd.offset.unwrap().s_c == 0.1);
        }
        assert_eq!(*c.integrators(), PidIntegrators::default());
        // Close to the path nothing saturates, and each integrator moves with its error.
        let near = State {
            x: -0.01,
            y: 0.01,
            u: 0.01,
            ..State::default()
        };
        let mut c = pid();
        for k in 0..3 {
            c.command(0.1 * k as f64, &near, &rf);
        }
        let i = *c.integrators();
        assert!(i.i_u > 0.0 && i.i_y > 0.0 && i.i_th < 0.0, "{i:?}");
        // Above the path with the offset at theta_max: the depth integrator holds, the pitch
        // integrator (the slot not saturated, theta near theta_ref) still works.
        let high = State {
            y: 0.3,
            theta: -0.5,
            u: 0.01,
            ..State::default()
        };
        let mut c = pid();
        for k in 0..3 {
            c.command(0.1 * k as f64, &high, &rf);
        }
        assert_eq!(c.integrators().i_y, 0.0);
        assert!(c.last().s_c.abs() < 0.1);
    }

    /// Near vertical the mass has no lever: the guard keeps the demand finite, with the sign
    /// of cos(theta).
    #[test]
    fn the_cos_guard_keeps_the_offset_demand_finite() {
        let mut c = pid();
        let st = State {
            theta: -core::f64::consts::FRAC_PI_2,
            ..State::default()
        };
        c.command(0.0, &st, &level());
        let l = *c.last();
        assert!(l.s_raw.is_finite());
        assert!((l.moment + 9.81 * COS_MIN * l.s_raw).abs() < 1e-9);
    }

    #[test]
    fn non_finite_gains_are_refused_by_name() {
        let g = PidGains {
            k_iy: f64::NAN,
            ..PidGains::baseline()
        };
        let e = Pid::new(
            Model::new(ModelParams::default()),
            ThrusterLimits::default(),
            g,
            ServoGains::paper_nominal(),
            ServoLaw::Paper,
        );
        assert_eq!(e, Err(GainError::NotFinite("k_iy")));
    }

    #[test]
    fn signals_are_published_in_their_order() {
        let mut c = pid();
        c.command(0.0, &State::default(), &level());
        let mut v = [0.0; 11];
        c.read_signals(&mut v);
        assert_eq!(c.signals()[0].name, "u_ref");
        assert_eq!(v[0], c.last().u_ref);
        assert_eq!(v[9], c.last().s_raw);
    }
}
