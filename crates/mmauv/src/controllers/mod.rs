//! Controller kinds: what `controller.kind` can name, one home per kind.
//!
//! Each kind's module holds everything about it above the control law (which lives in
//! `mmauv-core`): its spec (the typed `[controller]` table), its reader, its checks, its writer
//! back to TOML and its builder of the core controller. Adding a kind is its own module plus one
//! line in [`KINDS`] (ARCHITECTURE.md walks through it).
//!
//! - [`backstepping`]: Sections 2 and 3 of the paper (the default).
//! - [`pid`]: a cascaded PID baseline on the same servo.
//! - [`lqr`]: a linear-quadratic regulator, gain-scheduled on the path angle, on the same servo.
//! - [`open_loop`]: prescribed inputs.
//!
//! [`servo`] and [`model_error`] read and write the parts that several kinds share: the
//! point-mass servo's gains and the controller's model errors.

pub mod backstepping;
pub mod lqr;
pub mod model_error;
pub mod open_loop;
pub mod pid;
pub mod servo;
#[cfg(test)]
mod test_hold;

use std::any::Any;
use std::fmt::Debug;
use std::sync::Arc;

use mmauv_core::{Controller, InLanes, Signal};
use toml::Table;

use crate::base::{CheckContext, Setup, SetupError};
use crate::input::ReadContext;
use crate::input::reader::{Diagnostics, Section};

/// A controller kind, as scenario files name it.
pub trait ControllerKind: Sync {
    /// The `controller.kind` name.
    fn name(&self) -> &'static str;
    /// One line on what it is.
    fn description(&self) -> &'static str;
    /// True for feedback controllers (the ones `mmauv compare` compares).
    fn closed_loop(&self) -> bool {
        true
    }
    /// The counters its controllers keep ([`Controller::counters`]), for campaign files that
    /// name them.
    fn counters(&self) -> &'static [Signal] {
        &[]
    }
    /// The keys of another kind's `[controller]` table this kind takes over when it replaces
    /// that controller in an experiment (`mmauv compare`, `mmauv tune`): the point-mass servo
    /// and the controller's model errors ([`SHARED_KEYS`]), which belong to the vehicle and the
    /// experiment rather than to the law.
    fn shared_keys(&self) -> &'static [&'static str] {
        &[]
    }
    /// What the number at `key` of its `[controller]` table (`model_error.m11` in its sub-table) is (`"a gain, kg/s"`; an array's, for its
    /// items), as the kind's reader declares it; `None` for any other key.
    fn meaning(&self, _key: &str) -> Option<&'static str> {
        None
    }
    /// Reads the `[controller]` table (its `kind` is read already). Invalid values are recorded
    /// in `d`; the spec returned then holds placeholders and is never run.
    fn read(
        &self,
        sec: &mut Section,
        cx: &ReadContext,
        d: &mut Diagnostics,
    ) -> Arc<dyn ControllerSpec>;
}

/// A controller as a scenario specifies it.
pub trait ControllerSpec: Debug + Send + Sync + 'static {
    /// The kind's name.
    fn kind(&self) -> &'static str;
    /// Checks against the rest of the scenario, once every field is valid on its own.
    fn check(&self, _cx: &CheckContext, _d: &mut Diagnostics) {}
    /// Writes the kind's keys into the resolved `[controller]` table (after `kind`).
    fn write(&self, table: &mut Table);
    /// The controller, ready to run.
    fn build(&self, setup: &Setup) -> Result<Box<dyn Controller + Send>, SetupError>;
    /// The controller as the batched campaign engine ([`crate::batch`]) runs it: one whose law
    /// the SIMD lanes compute ([`mmauv_core::kinds`]). Kinds without one (`None`, the default)
    /// run on the scalar path.
    fn lanes(&self, _setup: &Setup) -> Option<Box<dyn InLanes>> {
        None
    }
    /// The spec as `Any`, to reach the kind's own type.
    fn as_any(&self) -> &dyn Any;
}

/// The keys every controller on the point-mass servo shares ([`ControllerKind::shared_keys`]).
pub const SHARED_KEYS: &[&str] = &["k_d", "k_p", "k_w", "servo", "model_error"];

/// The kind a scenario gets when it names none.
pub const DEFAULT: &str = "backstepping";

/// Every controller kind, in the order messages and `mmauv compare` list them.
pub const KINDS: &[&dyn ControllerKind] = &[
    &backstepping::KIND,
    &pid::KIND,
    &lqr::KIND,
    &open_loop::KIND,
];

/// Kinds that exist only in the unit tests (the seam's own test: a trivial controller).
#[cfg(test)]
const TEST_KINDS: &[&dyn ControllerKind] = &[&test_hold::KIND];
#[cfg(not(test))]
const TEST_KINDS: &[&dyn ControllerKind] = &[];

/// Every kind, test-only ones included.
pub fn kinds() -> impl Iterator<Item = &'static dyn ControllerKind> {
    KINDS.iter().chain(TEST_KINDS).copied()
}

/// The kind called `name`.
pub fn find(name: &str) -> Option<&'static dyn ControllerKind> {
    kinds().find(|k| k.name() == name)
}

/// The names of every kind.
pub fn names() -> Vec<&'static str> {
    kinds().map(|k| k.name()).collect()
}
