//! The bottom layer: what every other module of the library uses and none of it owns. It
//! imports nothing of the crate (ARCHITECTURE.md, "Layers").
//!
//! - [`Setup`]: what a kind (plant, trajectory, controller) builds from, the scenario's vehicle,
//!   actuators, end stops and timing; [`CheckContext`], what its checks see besides;
//! - [`SetupError`]: why a scenario could not be turned into a closed loop;
//! - [`Limits`]: the bounds of the divergence check after every RK4 step;
//! - [`TimeStamps`], [`step_time`], [`step_index`]: how every part of a run computes and records
//!   its times.

mod limits;
mod time;

use mmauv_core::{EndStops, ModelParams, Reference, State, ThrusterLimits};

pub use limits::Limits;
pub use time::{TimeStamps, step_index, step_time};

/// What a kind builds from: the scenario's true vehicle, its actuators and end stops and the
/// run's timing, not the whole scenario (which holds the kinds; `Scenario::setup` makes it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Setup {
    /// The true vehicle's parameters (the plant's).
    pub model: ModelParams,
    /// Thrust limits.
    pub thruster: ThrusterLimits,
    /// The servo's force limit: the largest `|w1c|` it accepts, N (`inf`: none, the paper).
    pub w1_max: f64,
    /// The ends of the slot, when it has physical ones.
    pub end_stops: Option<EndStops>,
    /// RK4 step `h`, s.
    pub step: f64,
    /// Control period, s.
    pub control_period: f64,
}

/// What a kind's checks see of the rest of its scenario: the [`Setup`], the vehicle model's
/// name, the initial state and the desired trajectory.
#[derive(Clone, Copy)]
pub struct CheckContext<'a> {
    /// What the kinds build from.
    pub setup: Setup,
    /// The vehicle model (`vehicle.model`).
    pub plant: &'static str,
    /// The initial state.
    pub initial: State,
    /// Builds the desired trajectory's reference (for a check at its start).
    pub reference: &'a dyn Fn() -> Box<dyn Reference + Send>,
}

/// Why a scenario could not be turned into a closed loop (validation prevents all of these).
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    /// The controller's gains are unusable.
    #[error("controller: {0}")]
    Gains(#[from] mmauv_core::control::GainError),
}
