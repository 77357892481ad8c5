//! The plants, controller laws and references a batch of runs computes in SIMD lanes, each
//! written once over [`Real`]: one enum per seam, so that the batched engine (the `mmauv`
//! crate's) names none of them. A new kind joins the lanes with a variant here and its arms in
//! these `match`es; the engine does not change.
//!
//! - [`AnyModel`]: the plant's model ([`PaperModel`]);
//! - [`AnyLaw`]: a controller's law with what it keeps from sample to sample
//!   ([`BacksteppingLaw`]), and [`InLanes`], the scalar controller that owns it;
//! - [`AnyPath`]: a reference with a closed form ([`PaperDive`]); any other is sampled lane by
//!   lane by its `f64` code.
//!
//! Every lane of a batch holds the same variant (and the same mode of it: the `alpha_dot` mode,
//! the servo law): [`AnyModel::shape`], [`AnyLaw::shape`] and [`AnyPath::shape`] say which,
//! and the engine puts together only runs of the same shapes. Gathering lanes of different
//! shapes is a bug of the caller, and panics.

use crate::control::{AlphaDotMode, BacksteppingLaw, Controller, ServoLaw};
use crate::plant::{Dynamics, DynamicsIn, PaperModel, PlantInput, SlotContact};
use crate::real::{Real, Soa};
use crate::reference::{PaperDive, RefSample};
use crate::{EnvSample, State};

/// Most counters a law in lanes keeps ([`LawCommand::counted`]).
pub const MAX_COUNTERS: usize = 2;

/// A plant model the lanes compute.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AnyModel<R = f64> {
    /// The paper's model (`docs/model.md` §2-§5).
    Paper(PaperModel<R>),
}

/// Which variant a value is (and its mode): lanes of a batch share it.
pub type Shape = (u8, u8);

impl AnyModel {
    /// The variant.
    pub fn shape(&self) -> Shape {
        match self {
            AnyModel::Paper(_) => (0, 0),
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
        match self {
            AnyModel::Paper(m) => m.derivative_in(st, trig, input, env, slot),
        }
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
        match self {
            AnyModel::Paper(m) => m.derivative(st, input, env, contact),
        }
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
        match self {
            AnyModel::Paper(m) => m.derivative_with_trig(st, trig, input, env, contact),
        }
    }

    #[inline(always)]
    fn half_slot(&self) -> f64 {
        match self {
            AnyModel::Paper(m) => m.half_slot(),
        }
    }

    #[inline]
    fn impact(&self, st: &mut State, s_dot_after: f64) {
        match self {
            AnyModel::Paper(m) => m.impact(st, s_dot_after),
        }
    }
}

/// Lane `j` of an enum of lanes as the variant `$v`: every lane holds the same one.
macro_rules! variant {
    ($e:expr, $t:ident :: $v:ident) => {
        match $e {
            $t::$v(x) => x,
            #[allow(unreachable_patterns)]
            _ => panic!("the lanes of a batch hold different kinds"),
        }
    };
}

impl Soa for AnyModel {
    type Lanes<R: Real> = AnyModel<R>;
    fn gather<R: Real>(cx: R::Cx, of: impl Fn(usize) -> Self + Copy) -> AnyModel<R> {
        match of(0) {
            AnyModel::Paper(_) => AnyModel::Paper(PaperModel::gather::<R>(cx, move |j| {
                variant!(of(j), AnyModel::Paper)
            })),
        }
    }
    fn lane<R: Real>(v: &AnyModel<R>, j: usize) -> Self {
        match v {
            AnyModel::Paper(m) => AnyModel::Paper(PaperModel::lane(m, j)),
        }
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
    /// Section 2's tracking controller on Section 3's servo ([`crate::Backstepping`]).
    Backstepping(BacksteppingLaw<R>),
}

impl AnyLaw {
    /// The variant and its mode.
    pub fn shape(&self) -> Shape {
        match self {
            AnyLaw::Backstepping(b) => (
                0,
                match (b.mode, b.servo.law()) {
                    (AlphaDotMode::Analytic, ServoLaw::Paper) => 0,
                    (AlphaDotMode::Analytic, ServoLaw::Full) => 1,
                    (AlphaDotMode::FiniteDifference, ServoLaw::Paper) => 2,
                    (AlphaDotMode::FiniteDifference, ServoLaw::Full) => 3,
                },
            ),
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
        match self {
            AnyLaw::Backstepping(b) => {
                let s = b.signals(t, st, rf, trig);
                let none = s.a_guarded & !s.a_guarded;
                LawCommand {
                    thrust: s.f_raw,
                    w1c: s.w1c,
                    demand: s.s_raw,
                    s_c: s.s_c,
                    counted: [s.a_guarded, none],
                }
            }
        }
    }
}

impl Soa for AnyLaw {
    type Lanes<R: Real> = AnyLaw<R>;
    fn gather<R: Real>(cx: R::Cx, of: impl Fn(usize) -> Self + Copy) -> AnyLaw<R> {
        match of(0) {
            AnyLaw::Backstepping(_) => {
                AnyLaw::Backstepping(BacksteppingLaw::gather::<R>(cx, move |j| {
                    variant!(of(j), AnyLaw::Backstepping)
                }))
            }
        }
    }
    fn lane<R: Real>(v: &AnyLaw<R>, j: usize) -> Self {
        match v {
            AnyLaw::Backstepping(b) => AnyLaw::Backstepping(BacksteppingLaw::lane(b, j)),
        }
    }
}

/// A scalar controller whose law the lanes compute: it hands its law over when its run joins a
/// batch, takes it back (with the memory the lanes moved on) when the run leaves, and counts
/// what the lanes counted for it.
pub trait InLanes: Controller + Send {
    /// The law, with its memory.
    fn law(&self) -> AnyLaw;
    /// The law's memory from the lanes (`law` is of this controller's variant).
    fn set_law(&mut self, law: &AnyLaw);
    /// Counts one sample: `counted[i]` for counter `i`.
    fn count(&mut self, counted: [bool; MAX_COUNTERS]);
}

impl InLanes for crate::Backstepping {
    fn law(&self) -> AnyLaw {
        AnyLaw::Backstepping(*crate::Backstepping::law(self))
    }
    fn set_law(&mut self, law: &AnyLaw) {
        let AnyLaw::Backstepping(b) = law;
        crate::Backstepping::set_law(self, *b);
    }
    fn count(&mut self, counted: [bool; MAX_COUNTERS]) {
        crate::Backstepping::count(self, counted[0]);
    }
}

/// A reference with a closed form the lanes sample, each lane at its own time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AnyPath<R = f64> {
    /// Section 4's dive.
    Dive(PaperDive<R>),
}

impl AnyPath {
    /// The variant.
    pub fn shape(&self) -> Shape {
        match self {
            AnyPath::Dive(_) => (0, 0),
        }
    }
}

impl<R: Real> AnyPath<R> {
    /// The sample at time `t`.
    #[inline(always)]
    pub fn sample_in(&self, t: R) -> RefSample<R> {
        match self {
            AnyPath::Dive(d) => d.sample_in(t),
        }
    }
}

impl Soa for AnyPath {
    type Lanes<R: Real> = AnyPath<R>;
    fn gather<R: Real>(cx: R::Cx, of: impl Fn(usize) -> Self + Copy) -> AnyPath<R> {
        match of(0) {
            AnyPath::Dive(_) => AnyPath::Dive(PaperDive::gather::<R>(cx, move |j| {
                variant!(of(j), AnyPath::Dive)
            })),
        }
    }
    fn lane<R: Real>(v: &AnyPath<R>, j: usize) -> Self {
        match v {
            AnyPath::Dive(d) => AnyPath::Dive(PaperDive::lane(d, j)),
        }
    }
}
