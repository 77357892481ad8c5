//! The math of an autonomous underwater vehicle steered by an internal moving mass and a rear
//! thruster, after "Tracking Control of Autonomous Underwater Vehicles with Internal Moving Mass"
//! (the paper). `docs/model.md` in the repository writes the model down equation by equation,
//! with the paper's numbers and how each garbled equation of the printed text is read.
//!
//! This crate is what could run on a vehicle computer: `#![no_std]`, no allocation, no I/O.
//!
//! - [`State`]: the nine plant states `x, y, theta, u, v, r, s, s_dot, w1`.
//! - [`ModelParams`] -> [`Model`]: the vehicle's parameters and the quantities derived from them
//!   once (inverses), with the coupled heave/pitch accelerations of eqs. (2)-(4).
//! - [`Dynamics`]: a vehicle model, the derivative of the state for held inputs;
//!   [`PaperModel`] is the paper's (kinematics (1), dynamics (2) with interaction forces (4),
//!   point mass (19), servo lag (21)).
//! - [`Plant`]: a `Dynamics` with its actuators and the slot's end stops, advanced by one RK4
//!   step ([`rk4`]) with impacts located inside the step ([`mod@plant`]).
//! - [`Reference`]: desired trajectories `q_d(t)` with two derivatives ([`mod@reference`]).
//! - [`Controller`]: sampled controllers ([`mod@control`]); [`Backstepping`] implements Section 2
//!   of the paper on the point-mass servo of Section 3 ([`PointMassServo`]), [`OpenLoop`] plays
//!   prescribed inputs.
//! - [`Environment`]: what the plant meets and the controller never sees: the disturbance
//!   `tau_d` and the water current ([`disturbance`]).
//!
//! A closed loop is: sample the state, ask the controller for a [`Command`], let the actuators
//! apply it ([`Plant::apply`]), hold it over the control period and advance the plant with
//! [`Plant::step`] (`docs/model.md` §7). The `mmauv` crate builds simulations, scenarios and
//! outputs on top of this.
//!
//! All quantities are SI: m, s, kg, N, N m, rad.
//!
//! # A control loop on a vehicle
//!
//! ```
//! use mmauv_core::control::AlphaDotMode;
//! use mmauv_core::reference::PaperDive;
//! use mmauv_core::{
//!     Backstepping, BacksteppingGains, Controller, Model, ModelParams, Reference, ServoGains, State,
//! };
//!
//! let model = Model::new(ModelParams::default()); // the controller's copy of the parameters
//! let mut controller = Backstepping::new(
//!     model,
//!     BacksteppingGains::paper_nominal(),
//!     ServoGains::paper_nominal(),
//!     AlphaDotMode::Analytic,
//! )
//! .unwrap();
//! let reference = PaperDive::default();
//! let t = 12.3;
//! let measured = State { x: 0.05, y: -0.1, ..State::default() }; // from the navigation filter
//! let command = controller.command(t, &measured, &reference.sample(t));
//! let thrust = command.thrust.clamp(0.0, 500.0); // to the thruster
//! let servo = command.w1c; // to the moving-mass servo
//! assert!(thrust >= 0.0 && servo.is_finite());
//! ```
#![cfg_attr(not(feature = "std"), no_std)]

pub mod batch;
pub mod control;
pub mod disturbance;
pub mod kinds;
mod math;
pub mod params;
pub mod plant;
pub mod real;
pub mod reference;
pub mod rk4;
pub mod state;

pub use control::{
    Backstepping, BacksteppingGains, BacksteppingLaw, Command, Controller, Lqr, LqrLaw, LqrSignals,
    Offset, OpenLoop, PathErrors, Pid, PidGains, PidLaw, PidSignals, PointMassServo, ServoGains,
    ServoLaw, Signal, TrackingSignals, saturate,
};
pub use disturbance::{Disturbance, DisturbanceTerm, EnvSample, Environment};
pub use kinds::{AnyLaw, AnyModel, AnyPath, InLanes};
pub use params::{Model, ModelError, ModelParams, MovingMassParams, ThrusterLimits, VehicleParams};
pub use plant::{
    Actuators, Dynamics, DynamicsIn, EndStops, PaperModel, Plant, PlantInput, RigidBody,
    SlotContact, StepReport, rk4_in,
};
pub use real::{F32, Mask, Real, Soa};
pub use reference::{RefSample, Reference};
pub use state::{PitchTrig, State};
