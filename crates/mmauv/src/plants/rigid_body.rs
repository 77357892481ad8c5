//! `vehicle.model = "rigid-body"`: the first-principles vehicle ([`mmauv_core::RigidBody`],
//! `docs/model.md` §11): the paper's heave and pitch, with surge and the slot coupled through the
//! hull's acceleration and the weight of the mass along the slot.

use std::any::Any;
use std::sync::Arc;

use mmauv_core::{AnyModel, Model, RigidBody};

use super::{PlantKind, PlantSpec, Stepper, plant};
use crate::base::{CheckContext, Setup};
use crate::input::reader::{Diagnostics, Section};

/// The first-principles model: no keys of its own (it shares `bg` and `hull_mass` with the
/// paper's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidBodySpec;

/// The kind.
pub struct Kind;

/// The kind, for [`super::KINDS`].
pub const KIND: Kind = Kind;

impl PlantKind for Kind {
    fn name(&self) -> &'static str {
        "rigid-body"
    }

    fn description(&self) -> &'static str {
        "first principles: the slot feels the hull's acceleration and gravity"
    }

    fn read(&self, _sec: &mut Section, _d: &mut Diagnostics) -> Arc<dyn PlantSpec> {
        Arc::new(RigidBodySpec)
    }
}

impl PlantSpec for RigidBodySpec {
    fn kind(&self) -> &'static str {
        KIND.name()
    }

    fn check(&self, cx: &CheckContext, d: &mut Diagnostics) {
        let model = &cx.setup.model;
        let (m11, m) = (model.vehicle.m11, model.moving_mass.mass);
        if m11 <= m {
            d.error(
                "vehicle.m11",
                format!("= {m11}: expected more than the point mass ({m} kg), which it includes; otherwise the surge/slot mass matrix of the rigid-body model is singular"),
            );
        }
    }

    fn build(&self, s: &Setup) -> Box<dyn Stepper> {
        Box::new(plant(s, RigidBody::new(Model::new(s.model))))
    }

    fn lanes(&self, s: &Setup) -> Option<AnyModel> {
        Some(AnyModel::Rigid(RigidBody::new(Model::new(s.model))))
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}
