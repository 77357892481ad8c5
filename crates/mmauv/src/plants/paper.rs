//! `vehicle.model = "paper"`: the paper's model of Section 1 ([`mmauv_core::PaperModel`]: eqs.
//! (1), (2), (4), (19), (21), `docs/model.md` §2-§5), the default.

use std::any::Any;
use std::sync::Arc;

use mmauv_core::{AnyModel, Model, PaperModel};

use super::{PlantKind, PlantSpec, Stepper, plant};
use crate::base::Setup;
use crate::input::reader::{Diagnostics, Section};

/// The paper's model: no keys of its own.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperSpec;

/// The kind.
pub struct Kind;

/// The kind, for [`super::KINDS`].
pub const KIND: Kind = Kind;

impl PlantKind for Kind {
    fn name(&self) -> &'static str {
        "paper"
    }

    fn description(&self) -> &'static str {
        "the paper's model: eqs. (1), (2), (4), (19), (21)"
    }

    fn read(&self, _sec: &mut Section, _d: &mut Diagnostics) -> Arc<dyn PlantSpec> {
        Arc::new(PaperSpec)
    }
}

impl PlantSpec for PaperSpec {
    fn kind(&self) -> &'static str {
        KIND.name()
    }

    fn build(&self, s: &Setup) -> Box<dyn Stepper> {
        Box::new(plant(s, PaperModel::new(Model::new(s.model))))
    }

    fn lanes(&self, s: &Setup) -> Option<AnyModel> {
        Some(AnyModel::Paper(PaperModel::new(Model::new(s.model))))
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}
