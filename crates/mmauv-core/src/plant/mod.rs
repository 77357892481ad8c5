//! The plant: a vehicle's dynamics, its actuators and the ends of its slot, advanced by one RK4
//! step at a time.
//!
//! The seam between model and integrator:
//! - [`Dynamics`] is a vehicle model: the derivative of the [`State`] for held inputs, in free
//!   flight of the mass or resting against an end of its slot. [`PaperModel`] (the paper's
//!   eqs. (1), (2), (4), (19), (21)) implements it.
//! - [`Plant`] holds a `Dynamics` with the actuator limits (thrust saturation, Remark 1) and the
//!   slot's [`EndStops`], and [`Plant::step`] is the integrator, written once for every model:
//!   one classic RK4 step ([`crate::rk4`]) with the inputs held, locating any contact of the
//!   mass with an end of the slot inside the step.
//!
//! # End stops
//! The paper's model lets `s` run anywhere; a real mass stops at `s = +-l/2` (`docs/model.md`
//! §10). With [`EndStops`] the plant is hybrid:
//! - *Free*: the model's equations.
//! - *Impact*: when a step would carry `s` past an end, the crossing time is located inside the
//!   step (Illinois regula falsi on the RK4 solution as a function of the step length, to
//!   1e-13 m), the state is advanced to it, `s` is set to the end exactly and the slot velocity
//!   becomes `-e s_dot` with the restitution coefficient `e` (0: inelastic, the default). A
//!   rebound slower than [`EndStops::REST_SPEED`], or more than [`EndStops::MAX_BOUNCES`] impacts
//!   in one step, ends in contact. The rest of the step is integrated in the new mode. A mass
//!   released from one end and thrown against the other within a step is handled the same way.
//! - *Contact*: the mass rests at the end while the free slot acceleration pushes it outward;
//!   how the stop's reaction enters the hull's equations is the model's business
//!   ([`Dynamics::derivative`] with a [`SlotContact`] other than `Free`). The mass leaves the
//!   stop as soon as the free acceleration points inward.
//!
//! Without end stops the plant is the model exactly.

mod paper;
mod rigid_body;

pub use paper::PaperModel;
pub use rigid_body::RigidBody;

use crate::control::Command;
use crate::real::Real;
use crate::rk4::rk4_from;
use crate::{EnvSample, Environment, PitchTrig, State, ThrusterLimits};

/// The inputs held over a step (zero-order hold, `docs/model.md` §7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantInput<R = f64> {
    /// Thrust `F` applied by the thruster, N (already within the thruster's limits; see
    /// [`Plant::apply`]).
    pub thrust: R,
    /// Servo command `w1c` of eq. (21) as the servo receives it, N.
    pub w1c: R,
}

crate::soa!(PlantInput { thrust, w1c });

impl Default for PlantInput {
    fn default() -> Self {
        PlantInput {
            thrust: 0.0,
            w1c: 0.0,
        }
    }
}

/// Where the point mass is with respect to the ends of its slot.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SlotContact {
    /// Not touching an end.
    #[default]
    Free,
    /// Resting against the end at `s = +l/2`.
    Upper,
    /// Resting against the end at `s = -l/2`.
    Lower,
}

impl SlotContact {
    /// `[upper, lower]`: whether the mass touches the upper and the lower end, the slot mode
    /// as the models written over [`crate::Real`] take it.
    #[inline(always)]
    pub fn masks(self) -> [bool; 2] {
        [self == SlotContact::Upper, self == SlotContact::Lower]
    }

    /// `+1` at the upper end, `-1` at the lower end, `0` when free (the `at_stop` column).
    pub fn sign(self) -> f64 {
        match self {
            SlotContact::Free => 0.0,
            SlotContact::Upper => 1.0,
            SlotContact::Lower => -1.0,
        }
    }
}

/// A vehicle model: how the state changes for held inputs.
///
/// Implementations are evaluated at every RK4 stage, so they should be cheap and inlinable.
pub trait Dynamics {
    /// The time derivative of `st` under the held `input` and environment `env`.
    ///
    /// With `contact` `Upper` or `Lower` the mass touches that end of the slot: while the free
    /// slot acceleration pushes it outward the stop holds it (`s_dot` and its derivative are
    /// zero and the stop's reaction enters the hull's equations); otherwise the derivative is
    /// the free one and the mass leaves the stop.
    fn derivative(
        &self,
        st: &State,
        input: &PlantInput,
        env: &EnvSample,
        contact: SlotContact,
    ) -> State;

    /// [`Dynamics::derivative`] with `trig = (sin(st.theta), cos(st.theta))` given, computed
    /// already for the same state (the first RK4 stage is at the state the controller saw). The
    /// default ignores `trig`; a model that needs them uses these instead of computing them.
    #[inline(always)]
    fn derivative_with_trig(
        &self,
        st: &State,
        trig: (f64, f64),
        input: &PlantInput,
        env: &EnvSample,
        contact: SlotContact,
    ) -> State {
        let _ = trig;
        self.derivative(st, input, env, contact)
    }

    /// Half the slot length `l/2`, m: where the ends are.
    fn half_slot(&self) -> f64;

    /// An impact on an end: the slot velocity becomes `s_dot_after` (`s` is at the end already).
    /// The default changes nothing else; a model whose hull feels the stop's impulse changes
    /// its velocities too.
    #[inline]
    fn impact(&self, st: &mut State, s_dot_after: f64) {
        st.s_dot = s_dot_after;
    }
}

/// A vehicle model written once over [`Real`]: its derivative for one run (`f64`, which its
/// [`Dynamics`] calls) or for a batch of runs in SIMD lanes, each lane in its own slot mode.
pub trait DynamicsIn<R: Real> {
    /// [`Dynamics::derivative_with_trig`] in `R`: `trig` is `(sin(theta), cos(theta))` of `st`,
    /// `[upper, lower]` the lanes whose mass touches that end ([`SlotContact::masks`]).
    fn derivative_in(
        &self,
        st: &State<R>,
        trig: (R, R),
        input: &PlantInput<R>,
        env: &EnvSample<R>,
        slot: [R::Mask; 2],
    ) -> State<R>;
}

/// One classic RK4 step of length `h` from `t` of `model` ([`crate::rk4`]), each lane in its
/// slot mode `slot`, ignoring the stops: what [`Plant::step`] takes first, for one run or in
/// lanes. `trig` is `(sin(theta), cos(theta))` of `st`; `env` samples the environment at a
/// stage's time (three times: the middle stages share theirs).
#[inline(always)]
#[allow(clippy::too_many_arguments)] // the step's full context, as `Plant::step` has it
pub fn rk4_in<R: Real>(
    model: &impl DynamicsIn<R>,
    st: &State<R>,
    trig: (R, R),
    input: &PlantInput<R>,
    mut env: impl FnMut(R) -> EnvSample<R>,
    slot: [R::Mask; 2],
    t: R,
    h: R,
) -> State<R> {
    let k1 = model
        .derivative_in(st, trig, input, &env(t), slot)
        .to_array();
    let f = core::convert::identity(
        #[inline(always)]
        |ts: R, x: &[R; 9]| {
            let x = State::from_array(*x);
            model
                .derivative_in(&x, x.theta.sin_cos(), input, &env(ts), slot)
                .to_array()
        },
    );
    State::from_array(rk4_from(f, t, &st.to_array(), h, &k1))
}

/// The physical ends of the slot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EndStops {
    /// Coefficient of restitution `e` in `[0, 1]`: the slot velocity after an impact is `-e`
    /// times the velocity before it. 0 is an inelastic stop.
    pub restitution: f64,
}

impl EndStops {
    /// A rebound slower than this (m/s) ends in contact.
    pub const REST_SPEED: f64 = 1e-4;
    /// After this many impacts within one step the next one is taken as inelastic.
    pub const MAX_BOUNCES: u32 = 16;
}

/// What happened at the end stops during a step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepReport {
    /// Impacts of the mass on an end of the slot.
    pub contacts: u32,
    /// Time the mass spent at an end, s: the length of every (sub)step that began with the mass
    /// resting there, whether it stayed for all of it or was released during it (resolution: one
    /// step).
    pub time_at_stop: f64,
}

/// A plant's actuators: what they apply for a command, for one run or in lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuators<R = f64> {
    /// Thrust limits.
    pub thruster: ThrusterLimits<R>,
    /// The largest servo command `|w1c|` the servo accepts, N (infinite for no limit).
    pub w1_max: R,
}

crate::soa!(Actuators { thruster, w1_max });

impl<R: Real> Actuators<R> {
    /// What the actuators apply for the command `(thrust, w1c)`: the thrust within the
    /// thruster's limits (Remark 1), the servo command within `±w1_max`.
    #[inline(always)]
    pub fn apply(&self, thrust: R, w1c: R) -> PlantInput<R> {
        PlantInput {
            thrust: crate::saturate(thrust, self.thruster.f_min, self.thruster.f_max),
            w1c: crate::saturate(w1c, -self.w1_max, self.w1_max),
        }
    }
}

/// A vehicle: its dynamics `D`, its actuators and its slot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plant<D> {
    /// The true dynamics.
    pub dynamics: D,
    /// Thrust limits.
    pub thruster: ThrusterLimits,
    /// The largest servo command `|w1c|` the servo accepts, N; `f64::INFINITY` (the paper) for
    /// no limit.
    pub w1_max: f64,
    /// The ends of the slot; `None` is the paper's unconstrained slot.
    pub end_stops: Option<EndStops>,
}

/// Tolerance on `s` when locating an impact, m.
const IMPACT_TOL: f64 = 1e-13;
/// Impacts handled within one step before the mass is simply kept at the end it reached.
const MAX_EVENTS_PER_STEP: usize = 4 * EndStops::MAX_BOUNCES as usize;
/// Iteration limit of the impact search.
const IMPACT_MAX_ITER: usize = 100;

impl<D: Dynamics> Plant<D> {
    /// The thrust the thruster delivers for a command `f`: `sat(f)` on `[f_min, f_max]`
    /// (Remark 1).
    #[inline(always)]
    pub fn saturate_thrust(&self, f: f64) -> f64 {
        crate::saturate(f, self.thruster.f_min, self.thruster.f_max)
    }

    /// What the actuators apply for a controller's `command`: the thrust within the thruster's
    /// limits, the servo command within `±w1_max`.
    #[inline(always)]
    pub fn apply(&self, command: &Command) -> PlantInput {
        self.actuators().apply(command.thrust, command.w1c)
    }

    /// Its actuators' limits.
    #[inline(always)]
    pub fn actuators(&self) -> Actuators {
        Actuators {
            thruster: self.thruster,
            w1_max: self.w1_max,
        }
    }

    /// The time derivative of the state under held `input`, environment `env` and slot
    /// `contact` (the model's [`Dynamics::derivative`]).
    #[inline(always)]
    pub fn derivative(
        &self,
        st: &State,
        input: &PlantInput,
        env: &EnvSample,
        contact: SlotContact,
    ) -> State {
        self.dynamics.derivative(st, input, env, contact)
    }

    /// The first RK4 stage from `(t, st)`: the derivative there, the same for every step length,
    /// with `sin` and `cos` of `st.theta` from `trig`.
    #[inline(always)]
    fn first_stage<E: Environment>(
        &self,
        st: &State,
        trig: &PitchTrig,
        contact: SlotContact,
        input: &PlantInput,
        env: &E,
        t: f64,
    ) -> [f64; 9] {
        self.dynamics
            .derivative_with_trig(st, trig.at(st.theta), input, &env.sample(t), contact)
            .to_array()
    }

    /// One RK4 step of length `h` from time `t` in a fixed contact mode, ignoring the stops,
    /// from its first stage `k1` ([`Plant::first_stage`] at the same `st`, `contact` and `t`).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // the step's context and the stage
    fn rk4_step<E: Environment>(
        &self,
        st: &State,
        contact: SlotContact,
        input: &PlantInput,
        env: &E,
        t: f64,
        h: f64,
        k1: &[f64; 9],
    ) -> State {
        // Stages 2 and 3 share the time `t + h/2`: the environment is sampled once for both
        // (3 samples per step instead of 4; the same values, since a sample depends on the
        // time alone).
        let mut last: Option<(f64, EnvSample)> = None;
        // Inlined into each stage: no call, and the stage's state and derivative need not go
        // through memory. (`identity` only puts the closure where an attribute may stand.)
        let f = core::convert::identity(
            #[inline(always)]
            |ts: f64, x: &[f64; 9]| {
                let sample = match last {
                    Some((t_last, sample)) if t_last == ts => sample,
                    _ => {
                        let sample = env.sample(ts);
                        last = Some((ts, sample));
                        sample
                    }
                };
                self.dynamics
                    .derivative(&State::from_array(*x), input, &sample, contact)
                    .to_array()
            },
        );
        State::from_array(rk4_from(f, t, &st.to_array(), h, k1))
    }

    /// Advances `st` from `t` by `h` with `input` held, handling the end stops; `contact`
    /// carries the slot mode from step to step.
    #[inline]
    pub fn step<E: Environment>(
        &self,
        st: &mut State,
        contact: &mut SlotContact,
        input: &PlantInput,
        env: &E,
        t: f64,
        h: f64,
    ) -> StepReport {
        self.step_at(st, contact, input, env, (t, h), &PitchTrig::of(st.theta))
    }

    /// [`Plant::step`] with `sin` and `cos` of the pitch angle at the start taken from `trig`
    /// (when it holds them for `st.theta`): the simulation computes them once per control
    /// sample, for the controller and the first stage alike. The result is [`Plant::step`]'s.
    #[inline]
    pub fn step_at<E: Environment>(
        &self,
        st: &mut State,
        contact: &mut SlotContact,
        input: &PlantInput,
        env: &E,
        (t, h): (f64, f64),
        trig: &PitchTrig,
    ) -> StepReport {
        let mode = match self.end_stops {
            Some(_) => *contact,
            None => SlotContact::Free,
        };
        let k1 = self.first_stage(st, trig, mode, input, env, t);
        let first = self.rk4_step(st, mode, input, env, t, h, &k1);
        self.step_from(st, contact, input, env, t, h, first)
    }

    /// [`Plant::step`] given its first RK4 step: `first` is the RK4 solution from `st` in slot
    /// mode `contact` over the whole `h` (free without end stops), as the batched campaign
    /// engine computes it in SIMD lanes. What follows (an impact located inside the step, the
    /// mass held or released at an end) is the same code for both.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // `step`'s arguments and the step it already took
    pub fn step_from<E: Environment>(
        &self,
        st: &mut State,
        contact: &mut SlotContact,
        input: &PlantInput,
        env: &E,
        t: f64,
        h: f64,
        first: State,
    ) -> StepReport {
        let mut report = StepReport::default();
        match self.end_stops {
            None => *st = first,
            Some(stops) => match self.crossing(*contact, &first) {
                None => Self::settle(st, contact, first, h, &mut report),
                Some(side) => {
                    self.step_with_impacts(
                        st,
                        contact,
                        input,
                        env,
                        (t, h),
                        stops,
                        first,
                        side,
                        &mut report,
                    );
                }
            },
        }
        report
    }

    /// The end (`+1`, `-1`) that the step to `next` would carry the mass past, starting in slot
    /// mode `contact`; not the one it rests at (its acceleration is clamped there, so it cannot
    /// pass it).
    #[inline(always)]
    fn crossing(&self, contact: SlotContact, next: &State) -> Option<f64> {
        let half = self.dynamics.half_slot();
        match contact {
            SlotContact::Upper if next.s < -half => Some(-1.0),
            SlotContact::Lower if next.s > half => Some(1.0),
            SlotContact::Free if next.s > half => Some(1.0),
            SlotContact::Free if next.s < -half => Some(-1.0),
            _ => None,
        }
    }

    /// A (sub)step of length `remaining` to `next` that reaches no end: a mass that began it at
    /// an end was held there for all of it, or released during it.
    #[inline(always)]
    fn settle(
        st: &mut State,
        contact: &mut SlotContact,
        next: State,
        remaining: f64,
        report: &mut StepReport,
    ) {
        if *contact != SlotContact::Free {
            report.time_at_stop += remaining;
            if next.s != st.s || next.s_dot != 0.0 {
                *contact = SlotContact::Free;
            }
        }
        *st = next;
    }

    /// The rest of a step whose first RK4 step `next` passes the end `side`: the impact located,
    /// the mass stopped or bounced, and the rest of the step taken in its new mode, up to
    /// [`MAX_EVENTS_PER_STEP`] times.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)] // the step's full context
    fn step_with_impacts<E: Environment>(
        &self,
        st: &mut State,
        contact: &mut SlotContact,
        input: &PlantInput,
        env: &E,
        (t, h): (f64, f64),
        stops: EndStops,
        mut next: State,
        mut side: f64,
        report: &mut StepReport,
    ) {
        let half = self.dynamics.half_slot();
        let (mut t0, mut remaining) = (t, h);
        // The first RK4 stage of every step from `(t0, st)`: the search's trial steps and, after
        // an impact, the rest of the step share it.
        let stage = |st: &State, contact, t0| {
            self.first_stage(st, &PitchTrig::of(st.theta), contact, input, env, t0)
        };
        let mut k1 = stage(st, *contact, t0);
        for event in 0..MAX_EVENTS_PER_STEP {
            let (tau, reached) =
                self.locate_impact(st, *contact, side, next.s, input, env, (t0, remaining), &k1);
            // (A mass that crosses to the other end left its own end at once: no time at a stop.)
            let mut hit =
                reached.unwrap_or_else(|| self.rk4_step(st, *contact, input, env, t0, tau, &k1));
            report.contacts += 1;
            let e = if report.contacts > EndStops::MAX_BOUNCES {
                0.0
            } else {
                stops.restitution
            };
            hit.s = side * half;
            let mut after = hit.s_dot * -e;
            *contact = SlotContact::Free;
            if after.abs() <= EndStops::REST_SPEED {
                after = 0.0;
                *contact = if side > 0.0 {
                    SlotContact::Upper
                } else {
                    SlotContact::Lower
                };
            }
            self.dynamics.impact(&mut hit, after);
            *st = hit;
            t0 += tau;
            remaining -= tau;
            if remaining <= 0.0 || event + 1 == MAX_EVENTS_PER_STEP {
                break;
            }
            k1 = stage(st, *contact, t0);
            next = self.rk4_step(st, *contact, input, env, t0, remaining, &k1);
            match self.crossing(*contact, &next) {
                Some(s) => side = s,
                None => return Self::settle(st, contact, next, remaining, report),
            }
        }
        // Forces so large that the mass crosses the slot over and over within one step: keep it
        // at the end it reached, at rest, for the rest of the step.
        if remaining > 0.0 {
            report.time_at_stop += remaining;
        }
    }

    /// The time `tau` in `[0, h]` after which the RK4 solution from `st` in slot mode `contact`
    /// reaches the end `side * l/2` (`s_end` is `s` after the whole step, beyond that end), with
    /// the RK4 step of length `tau` when the search computed it (its last evaluation). `k1` is
    /// the first RK4 stage from `(t, st)`, the same for every trial step.
    #[allow(clippy::too_many_arguments)] // the step's full context; a struct would only rename it
    fn locate_impact<E: Environment>(
        &self,
        st: &State,
        contact: SlotContact,
        side: f64,
        s_end: f64,
        input: &PlantInput,
        env: &E,
        (t, h): (f64, f64),
        k1: &[f64; 9],
    ) -> (f64, Option<State>) {
        let half = self.dynamics.half_slot();
        let (mut a, mut fa) = (0.0, side * st.s - half);
        if fa >= 0.0 {
            return (0.0, None);
        }
        let (mut b, mut fb) = (h, side * s_end - half);
        let mut c = b;
        let mut at_c = None;
        let mut last = 0i8;
        for _ in 0..IMPACT_MAX_ITER {
            c = (a * fb - b * fa) / (fb - fa);
            let reached = self.rk4_step(st, contact, input, env, t, c, k1);
            at_c = Some(reached);
            let fc = side * reached.s - half;
            if fc.abs() <= IMPACT_TOL {
                break;
            }
            if fc > 0.0 {
                (b, fb) = (c, fc);
                if last < 0 {
                    fa *= 0.5;
                }
                last = -1;
            } else {
                (a, fa) = (c, fc);
                if last > 0 {
                    fb *= 0.5;
                }
                last = 1;
            }
        }
        (c, at_c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Model, ModelParams};

    fn plant(end_stops: Option<EndStops>) -> Plant<PaperModel> {
        Plant {
            dynamics: PaperModel::new(Model::new(ModelParams::default())),
            thruster: ThrusterLimits::default(),
            w1_max: f64::INFINITY,
            end_stops,
        }
    }

    #[test]
    fn thrust_saturates_to_the_thruster_limits() {
        let p = plant(None);
        assert_eq!(p.saturate_thrust(-3.0), 0.0);
        assert_eq!(p.saturate_thrust(250.0), 250.0);
        assert_eq!(p.saturate_thrust(900.0), 500.0);
    }

    /// A servo pushing the mass outward hard: it must stop exactly at the end and stay there,
    /// with one contact counted and the hull feeling `m s r^2` instead of `w1`.
    #[test]
    fn an_inelastic_stop_halts_the_mass_at_the_end_of_the_slot() {
        let p = plant(Some(EndStops { restitution: 0.0 }));
        let mut st = State {
            s: 0.05,
            s_dot: 0.2,
            w1: -5.0,
            ..State::default()
        };
        let mut contact = SlotContact::Free;
        let input = PlantInput {
            thrust: 0.0,
            w1c: -5.0,
        };
        let mut contacts = 0;
        let mut at_stop = 0.0;
        for i in 0..20 {
            let rep = p.step(&mut st, &mut contact, &input, &(), i as f64 * 0.1, 0.1);
            contacts += rep.contacts;
            at_stop += rep.time_at_stop;
            assert!(st.s <= 0.1, "s = {} beyond the end", st.s);
        }
        assert_eq!(contacts, 1);
        assert_eq!(st.s, 0.1);
        assert_eq!(st.s_dot, 0.0);
        assert_eq!(contact, SlotContact::Upper);
        // It arrives after about 0.107 s (0.05 m at 0.2 m/s accelerating at 5 m/s^2).
        assert!(
            (at_stop - (2.0 - 0.107)).abs() < 0.002,
            "time at stop {at_stop}"
        );
        let env = EnvSample::default();
        let held = State { r: 0.3, ..st };
        let d = p.derivative(&held, &input, &env, contact);
        assert_eq!(d.s_dot, 0.0);
        let free = p.derivative(&held, &input, &env, SlotContact::Free);
        assert!((d.u - free.u - (0.1 * 0.09 + 5.0) / 215.0).abs() < 1e-15);
    }

    #[test]
    fn the_mass_leaves_the_stop_when_the_servo_pulls_it_back() {
        let p = plant(Some(EndStops { restitution: 0.0 }));
        let mut st = State {
            s: -0.1,
            w1: 3.0,
            ..State::default()
        };
        let mut contact = SlotContact::Lower;
        let input = PlantInput {
            thrust: 0.0,
            w1c: -3.0,
        };
        let mut released_at = None;
        for i in 0..3 {
            p.step(&mut st, &mut contact, &input, &(), i as f64 * 0.1, 0.1);
            assert!(st.s >= -0.1);
            if contact == SlotContact::Free && released_at.is_none() {
                released_at = Some(i);
            }
        }
        // w1 decays from +3 (pushing outward) through 0 near t = T ln 2 ~ 0.07 s.
        assert_eq!(released_at, Some(0));
        assert!(st.s > -0.1 && st.s_dot > 0.0);
    }

    /// A force so large that the mass, released from one end, crosses the whole slot within a
    /// step: it must stop at the other end, not pass it.
    #[test]
    fn a_mass_thrown_from_one_end_to_the_other_stops_at_the_far_end() {
        let p = plant(Some(EndStops { restitution: 0.0 }));
        let mut st = State {
            s: 0.1,
            w1: 500.0,
            ..State::default()
        };
        let mut contact = SlotContact::Upper;
        let input = PlantInput {
            thrust: 0.0,
            w1c: 500.0,
        };
        let rep = p.step(&mut st, &mut contact, &input, &(), 0.0, 0.1);
        assert_eq!(rep.contacts, 1);
        assert_eq!((st.s, st.s_dot), (-0.1, 0.0));
        assert_eq!(contact, SlotContact::Lower);
        // 0.2 m at 500 m/s^2 takes sqrt(0.2 / 250) = 0.028 s; the rest of the step is at the stop.
        assert!((rep.time_at_stop - (0.1 - 0.2f64.sqrt() / 250f64.sqrt())).abs() < 1e-3);
    }

    #[test]
    fn a_restitution_coefficient_reverses_the_slot_velocity() {
        let p = plant(Some(EndStops { restitution: 0.5 }));
        let mut st = State {
            s: 0.09,
            s_dot: 0.4,
            ..State::default()
        };
        let mut contact = SlotContact::Free;
        let rep = p.step(&mut st, &mut contact, &PlantInput::default(), &(), 0.0, 0.1);
        assert_eq!(rep.contacts, 1);
        assert_eq!(contact, SlotContact::Free);
        // No servo force: it hits at 0.025 s, bounces at 0.2 m/s and travels 0.075 s back (up to
        // the tiny centrifugal s r^2 of the pitch rate that gravity on the offset mass starts).
        assert!((st.s_dot + 0.2).abs() < 1e-6, "s_dot {}", st.s_dot);
        assert!((st.s - (0.1 - 0.2 * 0.075)).abs() < 1e-6, "s {}", st.s);
    }

    #[test]
    fn without_stops_or_contact_the_step_is_plain_rk4() {
        let with = plant(Some(EndStops { restitution: 0.0 }));
        let without = plant(None);
        let st0 = State {
            theta: 0.1,
            u: 0.2,
            s: 0.01,
            w1: 0.3,
            ..State::default()
        };
        let input = PlantInput {
            thrust: 10.0,
            w1c: 0.1,
        };
        let (mut a, mut b) = (st0, st0);
        let (mut ca, mut cb) = (SlotContact::Free, SlotContact::Free);
        with.step(&mut a, &mut ca, &input, &(), 0.0, 0.1);
        without.step(&mut b, &mut cb, &input, &(), 0.0, 0.1);
        assert_eq!(a, b);
    }
}
