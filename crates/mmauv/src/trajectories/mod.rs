//! Trajectory kinds: what `trajectory.kind` can name, one home per kind (its spec, reader,
//! checks, writer and builder of the `mmauv-core` reference). Adding a kind is its own module
//! plus one line in [`KINDS`].
//!
//! - [`paper_dive`]: the dive of Section 4 (the default).
//! - [`mod@line`]: a straight line (`line`), and a depth oscillation around one (`sine`).
//! - [`waypoints`]: a natural cubic spline through `(t, x, y)` points.

pub mod line;
pub mod paper_dive;
pub mod waypoints;

use std::any::Any;
use std::fmt::Debug;
use std::sync::Arc;

use mmauv_core::AnyPath;
use mmauv_core::Reference;
use toml::Table;

use crate::base::CheckContext;
use crate::input::ReadContext;
use crate::input::reader::{Diagnostics, Section};

/// A trajectory kind, as scenario files name it.
pub trait TrajectoryKind: Sync {
    /// The `trajectory.kind` name.
    fn name(&self) -> &'static str;
    /// One line on what it is.
    fn description(&self) -> &'static str;
    /// What the number at `key` of its `[trajectory]` table is (`"a velocity, m/s"`; an array's, for its
    /// items), as the kind's reader declares it; `None` for any other key.
    fn meaning(&self, _key: &str) -> Option<&'static str> {
        None
    }
    /// Reads the `[trajectory]` table (its `kind` is read already).
    fn read(
        &self,
        sec: &mut Section,
        cx: &ReadContext,
        d: &mut Diagnostics,
    ) -> Arc<dyn TrajectorySpec>;
}

/// A desired trajectory as a scenario specifies it.
pub trait TrajectorySpec: Debug + Send + Sync + 'static {
    /// The kind's name.
    fn kind(&self) -> &'static str;
    /// Checks against the rest of the scenario.
    fn check(&self, _cx: &CheckContext, _d: &mut Diagnostics) {}
    /// Writes the kind's keys into the resolved `[trajectory]` table (after `kind`).
    fn write(&self, table: &mut Table);
    /// The reference, ready to sample.
    fn build(&self) -> Box<dyn Reference + Send>;
    /// The reference as the batched campaign engine ([`crate::batch`]) samples it in SIMD
    /// lanes, when it has a closed form there ([`mmauv_core::kinds`]); others (`None`, the
    /// default) are sampled lane by lane.
    fn lanes(&self) -> Option<AnyPath> {
        None
    }
    /// The spec as `Any`, to reach the kind's own type.
    fn as_any(&self) -> &dyn Any;
}

/// The kind a scenario gets when it names none.
pub const DEFAULT: &str = "paper-dive";

/// Every trajectory kind.
pub const KINDS: &[&dyn TrajectoryKind] = &[
    &paper_dive::KIND,
    &line::LINE,
    &line::SINE,
    &waypoints::KIND,
];

/// The kind called `name`.
pub fn find(name: &str) -> Option<&'static dyn TrajectoryKind> {
    KINDS.iter().copied().find(|k| k.name() == name)
}

/// The names of every kind.
pub fn names() -> Vec<&'static str> {
    KINDS.iter().map(|k| k.name()).collect()
}
