//! The paper's claims (Section 4), tested on both presets, and what the paper leaves out.
//!
//! Where a claim holds only in a weak sense, the test pins the real behaviour and says so; the
//! README's "What the experiments show" section reports the same numbers.

use crate::util::Row;
use crate::util::{run, scenario};

fn after(samples: &[Row], t: f64) -> impl Iterator<Item = &Row> {
    samples.iter().filter(move |s| s.t > t)
}

fn max_abs(it: impl Iterator<Item = f64>) -> f64 {
    it.fold(0.0, |m, v| m.max(v.abs()))
}

/// "It can be seen that the tracking errors converge and stay at a small neighborhood of zero"
/// (Figs. 2-4). What holds: the depth error converges to zero once the reference is straight
/// again (|y - y_d| < 1e-6 m over the last 100 s); during the dive it grows to 0.26 m, beyond
/// its initial 0.2 m. The along-track error does not go to zero: by design (z2 = z1 - delta,
/// Section 2) it tends to `e1 = m11 (delta1 - u) / k_e`, -0.143 m at the paper's 0.01 m/s, and
/// approaches it slowly (-0.167 m at t = 1000 s).
#[test]
fn paper_nominal_errors_converge_to_a_neighbourhood_set_by_delta() {
    let s = scenario("paper-nominal", &[]);
    let (ts, summary, outcome) = run(&s);
    assert!(outcome.divergence.is_none());
    let samples = &ts.samples;
    let ey_late = max_abs(after(samples, 900.0).map(|x| x.inertial_error()[1]));
    assert!(ey_late < 1e-6, "late depth error {ey_late}");
    let ey_max = summary.max_abs_ey.unwrap();
    assert!(ey_max > 0.2 && ey_max < 0.26, "peak depth error {ey_max}");
    // The body-frame heave error stays small once settled.
    assert!(summary.max_abs_e2_settled.unwrap() < 0.01);
    let last = samples.last().unwrap();
    let e1 = last.e_q[0];
    let predicted = 215.0 * (-0.01 - last.state.u) / 30.0;
    assert!(
        (e1 - predicted).abs() < 0.03,
        "e1 {e1} vs the design offset {predicted}"
    );
    assert!(after(samples, 100.0).all(|x| (-0.25..-0.1).contains(&x.inertial_error()[0])));
}

/// "One can see that the errors still [stay] within a small neighborhood of the origin"
/// (Figs. 5-7): with 5% model errors and the bounded disturbance the errors stay bounded
/// (|x - x_d|, |y - y_d| < 0.23 m after 100 s) but neither converges: the disturbance keeps
/// |y - y_d| near 0.01 m after the dive.
#[test]
fn paper_robustness_errors_stay_bounded_under_model_error_and_disturbance() {
    let s = scenario("paper-robustness", &[]);
    let (ts, summary, outcome) = run(&s);
    assert!(outcome.divergence.is_none());
    assert!(summary.max_abs_ex_settled.unwrap() < 0.23);
    assert!(summary.max_abs_ey_settled.unwrap() < 0.23);
    let ey_late = max_abs(after(&ts.samples, 800.0).map(|x| x.inertial_error()[1]));
    assert!(
        ey_late > 1e-3 && ey_late < 0.02,
        "late depth error {ey_late}"
    );
}

/// Remark 1: the thrust stays within [0, 500] N. It never even approaches the upper limit:
/// both experiments need less than 2 N.
#[test]
fn paper_thrust_stays_within_its_limits() {
    for name in ["paper-nominal", "paper-robustness"] {
        let s = scenario(name, &[]);
        let (ts, summary, _) = run(&s);
        assert!(
            ts.samples
                .iter()
                // The controller's demand itself, before the thruster clamps it.
                .all(|x| (0.0..=500.0).contains(&x.command.thrust))
        );
        assert_eq!(summary.frac_f_saturated, Some(0.0), "{name}");
        assert!(summary.f_max.unwrap() < 2.0, "{name}");
    }
}

/// What the paper leaves out (`docs/model.md` §10.1): its servo overshoots, so without end stops the
/// mass leaves the slot (max |s| = 0.119 m nominal, 0.128 m robustness, against l/2 = 0.1 m).
/// With the stops the mass never leaves [-l/2, l/2], and the errors hardly change.
#[test]
fn paper_end_stops_keep_the_mass_in_the_slot_where_the_paper_model_leaves_it() {
    for (name, unconstrained) in [("paper-nominal", 0.1188), ("paper-robustness", 0.1276)] {
        let free = run(&scenario(name, &["moving_mass.end_stops=false"])).1;
        let max_s = free.max_abs_s.unwrap();
        assert!(
            (max_s - unconstrained).abs() < 5e-4,
            "{name}: max |s| {max_s}"
        );
        assert_eq!(free.end_stop_contacts, 0);

        let (ts, stopped, _) = run(&scenario(name, &[]));
        assert!(ts.samples.iter().all(|x| x.state.s.abs() <= 0.1), "{name}");
        assert!(stopped.end_stop_contacts > 0, "{name}");
        let dx = (stopped.max_abs_ex_settled.unwrap() - free.max_abs_ex_settled.unwrap()).abs();
        let dy = (stopped.max_abs_ey_settled.unwrap() - free.max_abs_ey_settled.unwrap()).abs();
        assert!(
            dx < 0.01 && dy < 0.01,
            "{name}: the stops change the errors by {dx}, {dy}"
        );
    }
}

/// The robustness gains (k = 100 with the servo's k_p = 0.8) drive the commanded offset into
/// saturation for most of the run (57% of samples): the mass swings from end to end in a limit
/// cycle of about 7 s, the period of the point-mass loop (sqrt(k_p) = 0.89 rad/s). This comes
/// from the gains more than from the model error or the disturbance: the exact, undisturbed
/// model with the same gains saturates 42% of the time, the nominal gains 5%. The paper's
/// analysis (eqs. (15)-(18)) assumes no saturation.
#[test]
fn paper_robustness_gains_keep_the_offset_command_saturated() {
    let (_, disturbed, _) = run(&scenario("paper-robustness", &[]));
    assert!(disturbed.frac_s_saturated.unwrap() > 0.5);
    let exact = [
        "disturbance.surge=[]",
        "disturbance.heave=[]",
        "disturbance.pitch=[]",
        "controller.model_error={}",
    ];
    let (_, clean, _) = run(&scenario("paper-robustness", &exact));
    assert!(
        clean.frac_s_saturated.unwrap() > 0.35,
        "{:?}",
        clean.frac_s_saturated
    );
    let (_, nominal, _) = run(&scenario("paper-nominal", &[]));
    assert!(nominal.frac_s_saturated.unwrap() < 0.1);
}

/// Eq. (18): V3(t) <= V3(0) exp(-lambda t) + zeta / lambda with
/// lambda = min{2 k1 / m22, 2 k_z / m22^2, 2 k_s / m33} and
/// zeta = ||M delta||^2 / (4 k2) + ||M gamma||^2 / (4 k3), k1 + k2 + k3 = k_e.
/// The bound holds along the nominal run, but it says little: with the paper's gains
/// lambda = 2 k_z / m22^2 = 8.5e-4 1/s (a time constant of 20 minutes) and the ball
/// zeta / lambda allows |e_q| of about 48 m.
#[test]
fn paper_lyapunov_bound_of_eq_18_holds_but_is_loose() {
    let s = scenario("paper-nominal", &[]);
    let (ts, _, _) = run(&s);
    let (m11, m22, m33) = (215.0f64, 265.0f64, 80.0f64);
    let (k_e, k_z, k_s) = (30.0, 30.0, 30.0);
    let (k1, k2, k3) = (k_e / 3.0, k_e / 3.0, k_e / 3.0);
    let lambda = (2.0 * k1 / m22)
        .min(2.0 * k_z / (m22 * m22))
        .min(2.0 * k_s / m33);
    assert!((lambda - 2.0 * k_z / (m22 * m22)).abs() < 1e-15);
    let v_max = ts
        .samples
        .iter()
        .map(|x| x.reference.q_dot[0].hypot(x.reference.q_dot[1]))
        .fold(0.0, f64::max);
    // ||M gamma|| <= m22 |q_d_dot| since gamma = R^T q_d_dot and m11 < m22.
    let zeta = (m11 * 0.01f64).powi(2) / (4.0 * k2) + (m22 * v_max).powi(2) / (4.0 * k3);
    let v0 = ts.signal(0, "V3");
    for (k, x) in ts.samples.iter().enumerate() {
        let v3 = ts.signal(k, "V3");
        let bound = v0 * (-lambda * x.t).exp() + zeta / lambda;
        assert!(v3 <= bound, "t = {}: V3 = {v3} > {bound}", x.t);
    }
    let radius = (2.0 * zeta / lambda).sqrt();
    assert!(radius > 40.0 && radius < 60.0, "ball radius {radius} m");
}

/// What the paper's slot equation (19) leaves out costs its controller the vehicle on the
/// first-principles plant (`docs/model.md` §11.8): the servo ignores the weight of the mass
/// along the slot (up to `m g = 9.81 N`; the paper's servo never pushes more than 0.15 N), the
/// mass slides to the nose stop at t = 2.6 s and stays there, the hull hangs nose down at
/// `theta = -pi/2`, and the vehicle stalls at `x = 0.34 m` while `x_d` reaches 10.1 m: errors of
/// 9.76 m and 1.31 m after 100 s, against 0.235 m and 0.258 m on the paper's plant.
#[test]
fn paper_controller_loses_the_vehicle_on_the_first_principles_plant() {
    let (ts, summary, outcome) = run(&scenario("rigid-body-paper-servo", &[]));
    assert!(outcome.divergence.is_none());
    let at_nose = ts
        .samples
        .iter()
        .position(|x| x.contact == mmauv::core::SlotContact::Upper)
        .unwrap();
    let t_nose = ts.samples[at_nose].t;
    assert!(
        (2.0..3.0).contains(&t_nose),
        "mass at the nose stop at {t_nose} s"
    );
    assert!(
        ts.samples[at_nose..]
            .iter()
            .all(|x| x.contact == mmauv::core::SlotContact::Upper)
    );
    let last = ts.samples.last().unwrap();
    assert!((last.state.theta + std::f64::consts::FRAC_PI_2).abs() < 1e-6);
    assert!(last.state.x < 0.5, "x = {}", last.state.x);
    assert!(summary.max_abs_ex_settled.unwrap() > 9.0);
    assert!(summary.max_abs_ey_settled.unwrap() > 1.0);
    assert!(summary.max_abs_w1.unwrap() < 0.2);
}

/// The fix (`docs/model.md` §11.7): Section 3's law designed on the first-principles slot, with
/// the weight and the hull's acceleration fed forward, and the tracking law taking the force
/// the hull feels (`servo = "full"`), tracks the paper's dive on that plant within 0.30 m in
/// both axes after 100 s, with end stops and a 20 N servo, as the paper's controller does on
/// the paper's plant (within 5 mm of its errors). It needs up to 8.8 N, the weight of the mass
/// along the slot at the dive's steepest pitch.
#[test]
fn the_full_point_mass_law_tracks_on_the_first_principles_plant() {
    let (_, paper, _) = run(&scenario("paper-nominal", &[]));
    for (preset, reference) in [
        ("rigid-body-nominal", Some(&paper)),
        ("rigid-body-robustness", None),
    ] {
        let (_, summary, outcome) = run(&scenario(preset, &[]));
        assert!(outcome.divergence.is_none(), "{preset}");
        let (ex, ey) = (
            summary.max_abs_ex_settled.unwrap(),
            summary.max_abs_ey_settled.unwrap(),
        );
        assert!(ex < 0.30 && ey < 0.30, "{preset}: {ex} m, {ey} m");
        let w1 = summary.max_abs_w1.unwrap();
        assert!(w1 > 8.0 && w1 < 9.81, "{preset}: max |w1| = {w1} N");
        assert_eq!(summary.frac_w1c_saturated, Some(0.0), "{preset}");
        if let Some(p) = reference {
            assert!((ex - p.max_abs_ex_settled.unwrap()).abs() < 5e-3);
            assert!((ey - p.max_abs_ey_settled.unwrap()).abs() < 5e-3);
        }
    }
}

/// The servo's force limit binds when it is below the weight the mass needs held: at 2 N the
/// servo can hold the mass only up to `|theta| = asin(2 / 9.81) = 0.205 rad`, and the dive, which
/// pitches to 1.1 rad, loses it.
#[test]
fn a_servo_limit_below_the_weight_of_the_mass_loses_the_dive() {
    let (_, summary, outcome) = run(&scenario("rigid-body-nominal", &["moving_mass.w1_max=2.0"]));
    assert!(outcome.divergence.is_none());
    assert!(summary.max_abs_w1.unwrap() <= 2.0 + 1e-12);
    assert!(summary.frac_w1c_saturated.unwrap() > 0.1);
    assert!(summary.max_abs_ey_settled.unwrap() > 0.3);
}
