//! `trajectory.kind = "waypoints"`: a natural cubic spline through rows `[t, x, y]`, inline or
//! from a CSV file ([`mmauv_core::reference::Waypoints`]).

use std::any::Any;
use std::sync::Arc;

use mmauv_core::reference::{Waypoints, natural_spline_second_derivatives};
use mmauv_core::{RefSample, Reference};
use toml::Table;

use super::{TrajectoryKind, TrajectorySpec};
use crate::input::ReadContext;
use crate::input::reader::{Diagnostics, Section};
use crate::input::tables;
use crate::input::write::rows;

/// The waypoints `[t, x, y]` (s, m, m), `t` strictly increasing, at least two.
#[derive(Clone, Debug, PartialEq)]
pub struct WaypointsSpec {
    /// The rows.
    pub points: Vec<[f64; 3]>,
}

/// The kind.
pub struct Kind;

/// The kind, for [`super::KINDS`].
pub const KIND: Kind = Kind;

impl TrajectoryKind for Kind {
    fn name(&self) -> &'static str {
        "waypoints"
    }

    fn description(&self) -> &'static str {
        "a natural cubic spline through [t, x, y] points, extended linearly"
    }

    fn read(
        &self,
        sec: &mut Section,
        cx: &ReadContext,
        d: &mut Diagnostics,
    ) -> Arc<dyn TrajectorySpec> {
        let points = tables::read_rows(sec, d, "points", ["t", "x", "y"], 2, cx.base);
        Arc::new(WaypointsSpec {
            points: points.unwrap_or_default(),
        })
    }
}

impl TrajectorySpec for WaypointsSpec {
    fn kind(&self) -> &'static str {
        KIND.name()
    }

    fn write(&self, t: &mut Table) {
        let WaypointsSpec { points } = self;
        t.insert("points".into(), rows(points));
    }

    fn build(&self) -> Box<dyn Reference + Send> {
        Box::new(Spline::new(&self.points))
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}

/// A spline with the storage it needs (`mmauv-core` borrows it).
struct Spline {
    t: Vec<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    mx: Vec<f64>,
    my: Vec<f64>,
}

impl Spline {
    fn new(rows: &[[f64; 3]]) -> Self {
        let column = |i: usize| rows.iter().map(|r| r[i]).collect::<Vec<_>>();
        let (t, x, y) = (column(0), column(1), column(2));
        let mut mx = vec![0.0; t.len()];
        let mut my = vec![0.0; t.len()];
        let mut scratch = vec![0.0; t.len()];
        natural_spline_second_derivatives(&t, &x, &mut mx, &mut scratch);
        natural_spline_second_derivatives(&t, &y, &mut my, &mut scratch);
        Spline { t, x, y, mx, my }
    }
}

impl Reference for Spline {
    #[inline]
    fn sample(&self, t: f64) -> RefSample {
        Waypoints {
            t: &self.t,
            x: &self.x,
            y: &self.y,
            mx: &self.mx,
            my: &self.my,
        }
        .sample(t)
    }
}
