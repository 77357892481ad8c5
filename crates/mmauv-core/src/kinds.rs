//! The plants, controller laws and references a batch of runs computes in SIMD lanes, each
//! written once over [`Real`]: one enum per seam, so that the batched engine (the `mmauv`
//! crate's) names none of them. A new kind joins the lanes with a variant here and its arms in
//! these `match`es; the engine does not change.
//!
//! - [`AnyModel`]: the plant's model ([`PaperModel`], [`RigidBody`]);
//! - [`AnyLaw`]: a controller's law with what it keeps from sample to sample
//!   ([`BacksteppingLaw`], [`PidLaw`], [`LqrLaw`]), and [`InLanes`], the scalar controller that
//!   owns it;
//! - [`AnyPath`]: a reference with a closed form ([`PaperDive`], [`Line`], [`Sine`]); any other
//!   (the [`crate::reference::Waypoints`]' spline, whose segment each lane finds by a search of
//!   its own) is sampled lane by lane by its `f64` code.
//!
//! Every lane of a batch holds the same variant (and the same mode of it: the `alpha_dot` mode,
//! the servo law): [`AnyModel::shape`], [`AnyLaw::shape`] and [`AnyPath::shape`] say which,
//! and the engine puts together only runs of the same shapes. Gathering lanes of different
//! shapes is a bug of the caller, and panics.

use crate::control::{
    AlphaDotMode, BacksteppingLaw, Controller, Lqr, LqrLaw, Pid, PidLaw, ServoLaw,
};
use crate::plant::{Dynamics, DynamicsIn, PaperModel, PlantInput, RigidBody, SlotContact};
use crate::real::{Real, Soa};
use crate::reference::{Line, PaperDive, RefSample, Sine};
use crate::{Backstepping, EnvSample, State};

/// Most counters a law in lanes keeps ([`LawCommand::counted`]).
pub const MAX_COUNTERS: usize = 2;

/// Which variant a value is (and its mode): lanes of a batch share it.
pub type Shape = (u8, u8);

/// [`Soa`] for an enum of kinds, variant by variant: the lanes gather the variant lane 0
/// holds; every lane must hold the same one.
macro_rules! any_soa {
    ($t:ident { $($v:ident($k:ident)),* $(,)? }) => {
        impl Soa for $t {
            type Lanes<R: Real> = $t<R>;
            fn gather<R: Real>(cx: R::Cx, of: impl Fn(usize) -> Self + Copy) -> $t<R> {
                match of(0) {
                    $($t::$v(_) => $t::$v($k::gather::<R>(cx, move |j| match of(j) {
                        $t::$v(x) => x,
                        #[allow(unreachable_patterns)]
                        _ => panic!("the lanes of a batch hold different kinds"),
                    })),)*
                }
            }
            fn lane<R: Real>(v: &$t<R>, j: usize) -> Self {
                match v {
                    $($t::$v(x) => $t::$v($k::lane(x, j)),)*
                }
            }
        }
    };
}

/// A plant model the lanes compute.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AnyModel<R = f64> {
    /// The paper's model (`docs/model.md` §2-§5).
    Paper(PaperModel<R>),
    /// The first-principles rigid body (`docs/model.md`, *The rigid-body plant*).
    Rigid(RigidBody<R>),
}

any_soa!(AnyModel {
    Paper(PaperModel),
    Rigid(RigidBody),
});

/// `$body` with `$m` the model of whichever variant of [`AnyModel`] `$e` holds.
macro_rules! each {
    ($e:expr, $m:ident => $body:expr) => {
        match $e {
            AnyModel::Paper($m) => $body,
            AnyModel::Rigid($m) => $body,
        }
    };
}

impl AnyModel {
    /// The variant.
    pub fn shape(&self) -> Shape {
        match self {
            AnyModel::Paper(_) => (0, 0),
            AnyModel::Rigid(_) => (1, 0),
        }
    }
}

impl<R: Real> DynamicsIn<R> for AnyModel<R> {
    #[inline(always)]
    fn derivative_in(
        &self,
        st: &State<R>,
        trig: (R, R),
        input: &PlantInput<R>,
        env: &EnvSample<R>,
        slot: [R::Mask; 2],
    ) -> State<R> {
        each!(self, m => m.derivative_in(st, trig, input, env, slot))
    }
}

impl Dynamics for AnyModel {
    #[inline(always)]
    fn derivative(
        &self,
        st: &State,
        input: &PlantInput,
        env: &EnvSample,
        contact: SlotContact,
    ) -> State {
        each!(self, m => m.derivative(st, input, env, contact))
    }

    #[inline(always)]
    fn derivative_with_trig(
        &self,
        st: &State,
        trig: (f64, f64),
        input: &PlantInput,
        env: &EnvSample,
        contact: SlotContact,
    ) -> State {
        each!(self, m => m.derivative_with_trig(st, trig, input, env, contact))
    }

    #[inline(always)]
    fn half_slot(&self) -> f64 {
        each!(self, m => m.half_slot())
    }

    #[inline]
    fn impact(&self, st: &mut State, s_dot_after: f64) {
        each!(self, m => m.impact(st, s_dot_after))
    }
}

/// What a law in lanes commands at a sample, with what the metrics read.
#[derive(Clone, Copy, Debug)]
pub struct LawCommand<R: Real> {
    /// Thrust demand `F`, before the thruster's limits, N.
    pub thrust: R,
    /// Servo command `w1c`, N.
    pub w1c: R,
    /// The offset the law asked for, before the slot's limits, m.
    pub demand: R,
    /// The commanded offset `s_c`, within the slot, m.
    pub s_c: R,
    /// The lanes each of the law's counters ([`Controller::counters`], in order) counts at this
    /// sample; those past its own are clear.
    pub counted: [R::Mask; MAX_COUNTERS],
}

/// A controller's law the lanes compute, with what it keeps from sample to sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AnyLaw<R = f64> {
    /// Section 2's tracking controller on Section 3's servo ([`Backstepping`]).
    Backstepping(BacksteppingLaw<R>),
    /// The cascaded PID on the point-mass servo ([`Pid`]).
    Pid(PidLaw<R>),
    /// The gain-scheduled LQR on the point-mass servo ([`Lqr`]).
    Lqr(LqrLaw<R>),
}

any_soa!(AnyLaw {
    Backstepping(BacksteppingLaw),
    Pid(PidLaw),
    Lqr(LqrLaw),
});

/// A servo law's place in a [`Shape`].
fn servo_mode(law: ServoLaw) -> u8 {
    match law {
        ServoLaw::Paper => 0,
        ServoLaw::Full => 1,
    }
}

impl AnyLaw {
    /// The variant and its mode (the servo law, and the backstepping's `alpha_dot` mode).
    pub fn shape(&self) -> Shape {
        match self {
            AnyLaw::Backstepping(b) => {
                let mode = match b.mode {
                    AlphaDotMode::Analytic => 0,
                    AlphaDotMode::FiniteDifference => 2,
                };
                (0, mode + servo_mode(b.servo.law()))
            }
            AnyLaw::Pid(p) => (1, servo_mode(p.servo.law())),
            AnyLaw::Lqr(l) => (2, servo_mode(l.servo.law())),
        }
    }
}

impl<R: Real> AnyLaw<R> {
    /// The law at the sample at time `t`, from the measured state `st` with `(sin(theta),
    /// cos(theta))` of it in `trig` and the reference `rf`; the law's memory moves on.
    #[inline(always)]
    pub fn command(
        &mut self,
        t: R,
        st: &State<R>,
        rf: &RefSample<R>,
        trig: (R, R),
    ) -> LawCommand<R> {
        let none = R::mask_from_fn(t.cx(), |_| false);
        match self {
            AnyLaw::Backstepping(b) => {
                let s = b.signals(t, st, rf, trig);
                LawCommand {
                    thrust: s.f_raw,
                    w1c: s.w1c,
                    demand: s.s_raw,
                    s_c: s.s_c,
                    counted: [s.a_guarded, none],
                }
            }
            AnyLaw::Pid(p) => {
                let s = p.signals(t, st, rf, trig);
                LawCommand {
                    thrust: s.thrust,
                    w1c: s.w1c,
                    demand: s.s_raw,
                    s_c: s.s_c,
                    counted: [none, none],
                }
            }
            AnyLaw::Lqr(l) => {
                let s = l.signals(st, rf, trig);
                LawCommand {
                    thrust: s.thrust,
                    w1c: s.w1c,
                    demand: s.s_raw,
                    s_c: s.s_c,
                    counted: [s.designed, s.failed],
                }
            }
        }
    }
}

/// A scalar controller whose law the lanes compute: it hands its law over when its run joins a
/// batch, takes it back (with the memory the lanes moved on) when the run leaves, and counts
/// what the lanes counted for it.
pub trait InLanes: Controller + Send {
    /// The law, with its memory.
    fn law(&self) -> AnyLaw;
    /// The law's memory from the lanes (`law` is of this controller's variant; another is a bug
    /// of the caller, and panics).
    fn set_law(&mut self, law: &AnyLaw);
    /// Counts one sample: `counted[i]` for counter `i`.
    fn count(&mut self, counted: [bool; MAX_COUNTERS]);
}

/// The law of variant `$v` in `$law`.
macro_rules! expect_law {
    ($law:expr, $v:ident) => {
        match $law {
            AnyLaw::$v(x) => *x,
            _ => panic!("a law of another kind handed to {}", stringify!($v)),
        }
    };
}

impl InLanes for Backstepping {
    fn law(&self) -> AnyLaw {
        AnyLaw::Backstepping(*Backstepping::law(self))
    }
    fn set_law(&mut self, law: &AnyLaw) {
        Backstepping::set_law(self, expect_law!(law, Backstepping));
    }
    fn count(&mut self, counted: [bool; MAX_COUNTERS]) {
        Backstepping::count(self, counted[0]);
    }
}

impl InLanes for Pid {
    fn law(&self) -> AnyLaw {
        AnyLaw::Pid(*Pid::law(self))
    }
    fn set_law(&mut self, law: &AnyLaw) {
        Pid::set_law(self, expect_law!(law, Pid));
    }
    fn count(&mut self, _counted: [bool; MAX_COUNTERS]) {}
}

impl InLanes for Lqr {
    fn law(&self) -> AnyLaw {
        AnyLaw::Lqr(*Lqr::law(self))
    }
    fn set_law(&mut self, law: &AnyLaw) {
        Lqr::set_law(self, expect_law!(law, Lqr));
    }
    fn count(&mut self, counted: [bool; MAX_COUNTERS]) {
        Lqr::count(self, counted[0], counted[1]);
    }
}

/// A reference with a closed form the lanes sample, each lane at its own time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AnyPath<R = f64> {
    /// Section 4's dive.
    Dive(PaperDive<R>),
    /// A straight line at constant speed.
    Line(Line<R>),
    /// A sine about a straight line.
    Sine(Sine<R>),
}

any_soa!(AnyPath {
    Dive(PaperDive),
    Line(Line),
    Sine(Sine),
});

impl AnyPath {
    /// The variant.
    pub fn shape(&self) -> Shape {
        match self {
            AnyPath::Dive(_) => (0, 0),
            AnyPath::Line(_) => (1, 0),
            AnyPath::Sine(_) => (2, 0),
        }
    }
}

impl<R: Real> AnyPath<R> {
    /// The sample at time `t`.
    #[inline(always)]
    pub fn sample_in(&self, t: R) -> RefSample<R> {
        match self {
            AnyPath::Dive(d) => d.sample_in(t),
            AnyPath::Line(l) => l.sample_in(t),
            AnyPath::Sine(s) => s.sample_in(t),
        }
    }
}
