//! Checks between the fields of a scenario, once each field is valid on its own. Each kind
//! adds its own ([`crate::controllers::ControllerSpec::check`] and the like).

use super::Scenario;
use crate::base::CheckContext;
use crate::environment::Term;
use crate::input::reader::Diagnostics;

/// RK4's stability limit on the negative real axis: `|1 + z + z^2/2 + z^3/6 + z^4/24| <= 1` for
/// `z` in `[-2.785, 0]`.
pub const RK4_STABILITY_LIMIT: f64 = 2.785;
/// A run longer than this many RK4 steps is refused.
pub const MAX_STEPS: f64 = 1e9;
/// Gauss-Markov grid points drawn for a run, in all its terms together (8 bytes each).
pub const MAX_NOISE_POINTS: f64 = 2e7;

/// True when `name` can name an output folder as it is: non-empty, letters, digits, `-`, `_`
/// and `.`, not starting with `.` (so neither hidden nor `.` or `..`). Scenario, campaign and
/// tune names and comparison labels all follow it.
pub fn is_folder_name(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
}

/// Checks between fields; only called when every field is individually valid.
pub(super) fn validate(s: &Scenario, d: &mut Diagnostics) {
    if !is_folder_name(&s.name) {
        d.error(
            "name",
            format!("= {:?}: expected a non-empty name of letters, digits, `-`, `_` and `.` (it names the output folder)", s.name),
        );
    }
    let sim = &s.simulation;
    let ratio = sim.control_period / sim.step;
    if ratio < 0.5 || (ratio - ratio.round()).abs() > 1e-9 * ratio {
        d.error(
            "simulation.control_period",
            format!(
                "= {}: expected an integer multiple of simulation.step = {} (ratio {ratio})",
                sim.control_period, sim.step
            ),
        );
    } else {
        let periods = sim.duration / sim.control_period;
        if (periods - periods.round()).abs() > 1e-9 * periods.max(1.0) || periods < 0.5 {
            d.error(
                "simulation.duration",
                format!(
                    "= {}: expected an integer multiple of simulation.control_period = {} (ratio {periods})",
                    sim.duration, sim.control_period
                ),
            );
        }
    }
    let steps = sim.duration / sim.step;
    let rows = sim.duration / sim.control_period + 1.0;
    if steps > MAX_STEPS {
        d.error(
            "simulation.duration",
            format!(
                "= {}: {steps:.3e} RK4 steps is too large a run (about {:.1e} s of computing and {:.1e} GB of CSV); at most {MAX_STEPS:.0e} steps",
                sim.duration,
                steps * 2e-7,
                rows * 450.0 / 1e9
            ),
        );
    }
    if sim.settle_time >= sim.duration {
        d.warn(
            "simulation.settle_time",
            format!("= {} is not before the end of the run ({} s): the `_settled` metrics will be empty", sim.settle_time, sim.duration),
        );
    }
    let channels = [
        ("disturbance.surge", &s.disturbance.surge),
        ("disturbance.heave", &s.disturbance.heave),
        ("disturbance.pitch", &s.disturbance.pitch),
        ("current.x", &s.current.x),
        ("current.y", &s.current.y),
    ];
    // Each path is drawn in full before the run (8 bytes a point): bound them together too.
    let mut total_points = 0.0;
    for (name, terms) in channels {
        for (i, term) in terms.iter().enumerate() {
            if let Term::GaussMarkov(gm) = term {
                let points = sim.duration / gm.dt;
                let before = total_points;
                total_points += points;
                if before <= MAX_NOISE_POINTS
                    && total_points > MAX_NOISE_POINTS
                    && points <= MAX_NOISE_POINTS
                {
                    d.error(
                        format!("{name}[{i}].dt"),
                        format!("= {}: the Gauss-Markov terms have {total_points:.3e} grid points over the run together (8 bytes each); at most {MAX_NOISE_POINTS:.0e}", gm.dt),
                    );
                }
                if points > MAX_NOISE_POINTS {
                    d.error(
                        format!("{name}[{i}].dt"),
                        format!("= {}: {points:.3e} grid points over the run is too many; at most {MAX_NOISE_POINTS:.0e}", gm.dt),
                    );
                }
                if gm.dt > gm.tau {
                    d.warn(
                        format!("{name}[{i}].dt"),
                        format!("= {} is longer than tau = {}: the grid does not resolve the correlation time (default tau/10)", gm.dt, gm.tau),
                    );
                }
            }
        }
    }
    let lag = s.model.moving_mass.lag;
    if sim.step / lag >= RK4_STABILITY_LIMIT {
        d.error(
            "moving_mass.lag",
            format!(
                "= {lag}: step / lag = {:.3} exceeds RK4's stability limit {RK4_STABILITY_LIMIT} for the servo lag (`docs/model.md` §5); use lag > {:.4} s or a smaller simulation.step",
                sim.step / lag,
                sim.step / RK4_STABILITY_LIMIT
            ),
        );
    }
    let v = &s.model.vehicle;
    let m = s.model.moving_mass.mass;
    if v.m22 <= m {
        d.error(
            "vehicle.m22",
            format!("= {}: expected more than the point mass ({m} kg), which it includes; otherwise the heave/pitch mass matrix is singular", v.m22),
        );
    }
    if s.thruster.f_min > s.thruster.f_max {
        d.error(
            "thruster.f_min",
            format!(
                "= {}: expected at most thruster.f_max = {}",
                s.thruster.f_min, s.thruster.f_max
            ),
        );
    }
    let half = 0.5 * s.model.moving_mass.slot_length;
    if s.end_stops && s.initial.s.abs() > half {
        d.error(
            "initial.s",
            format!("= {}: expected inside the slot [-{half}, {half}] m, since moving_mass.end_stops = true", s.initial.s),
        );
    }
    if s.model.moving_mass.slot_length > s.hull.length {
        d.warn(
            "moving_mass.slot_length",
            format!(
                "= {} is longer than the hull (vehicle.length = {} m): the report draws the slot out of the hull",
                s.model.moving_mass.slot_length, s.hull.length
            ),
        );
    }
    let reference = || s.trajectory.build();
    let cx = CheckContext {
        setup: s.setup(),
        plant: s.plant.kind(),
        initial: s.initial,
        reference: &reference,
    };
    s.plant.check(&cx, d);
    s.trajectory.check(&cx, d);
    s.controller.check(&cx, d);
}
