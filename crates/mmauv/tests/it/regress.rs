//! Values pinned from our own runs, to catch unintended changes.
//!
//! How they were made: `cargo run --release -- run paper-nominal` (and `paper-robustness`, each
//! also with `--set moving_mass.end_stops=false`) at the commit that added this file; the
//! `end_stops=false` runs agree with the independent Python implementation in `validation/`
//! (`python3 validation/compare.py`) to 4e-15 m in position, so the pins are the paper's model
//! as `docs/model.md` reads it, not just our own output. Floats are compared to 1e-9 relative:
//! tighter than any modelling change, looser than a change of compiler or libm build.

use crate::util::{run, scenario};

fn close(name: &str, got: f64, want: f64) {
    assert!(
        (got - want).abs() <= 1e-9 * want.abs().max(1e-12),
        "{name}: got {got:e}, pinned {want:e}"
    );
}

struct Pin {
    scenario: &'static str,
    set: &'static [&'static str],
    /// `x, y, theta` at t = 1000 s.
    end: [f64; 3],
    max_abs_ex_settled: f64,
    max_abs_ey: f64,
    max_abs_s: f64,
    contacts: u64,
}

const PINS: &[Pin] = &[
    Pin {
        scenario: "paper-nominal",
        set: &[],
        end: [
            9.932943429032393,
            -4.199999999970813,
            -1.4903901142683633e-10,
        ],
        max_abs_ex_settled: 0.23513904263560625,
        max_abs_ey: 0.2580773825624938,
        max_abs_s: 0.1,
        contacts: 10,
    },
    Pin {
        scenario: "paper-nominal",
        set: &["moving_mass.end_stops=false"],
        end: [
            9.933203933010063,
            -4.199999999972138,
            -1.4249767202063955e-10,
        ],
        max_abs_ex_settled: 0.23452393563652496,
        max_abs_ey: 0.2577007719156228,
        max_abs_s: 0.11881579230288268,
        contacts: 0,
    },
    Pin {
        scenario: "paper-robustness",
        set: &[],
        end: [9.875824895126241, -4.209361594664115, 0.02206614254237092],
        max_abs_ex_settled: 0.22417510487375836,
        max_abs_ey: 0.2233093414625964,
        max_abs_s: 0.09999999999945731,
        contacts: 216,
    },
    Pin {
        scenario: "paper-robustness",
        set: &["moving_mass.end_stops=false"],
        end: [9.875233526281555, -4.209498956579781, 0.0429135815084374],
        max_abs_ex_settled: 0.2248086756471892,
        max_abs_ey: 0.2235006277803917,
        max_abs_s: 0.12764821131747492,
        contacts: 0,
    },
];

#[test]
fn regress_presets_end_where_they_ended() {
    for pin in PINS {
        let (ts, summary, outcome) = run(&scenario(pin.scenario, pin.set));
        assert!(outcome.divergence.is_none());
        let last = ts.samples.last().unwrap();
        let label = format!("{} {:?}", pin.scenario, pin.set);
        close(&format!("{label} x"), last.state.x, pin.end[0]);
        close(&format!("{label} y"), last.state.y, pin.end[1]);
        close(&format!("{label} theta"), last.state.theta, pin.end[2]);
        close(
            &format!("{label} max_abs_ex_settled"),
            summary.max_abs_ex_settled.unwrap(),
            pin.max_abs_ex_settled,
        );
        close(
            &format!("{label} max_abs_ey"),
            summary.max_abs_ey.unwrap(),
            pin.max_abs_ey,
        );
        close(
            &format!("{label} max_abs_s"),
            summary.max_abs_s.unwrap(),
            pin.max_abs_s,
        );
        assert_eq!(summary.end_stop_contacts, pin.contacts, "{label}");
    }
}

/// The first-principles presets, pinned the same way: `cargo run --release -- run <preset>` at
/// the commit that added the plant. With end stops off, `rigid-body-nominal`'s closed loop
/// agrees with `validation/independent.py`, written from the derivation and not from the Rust
/// (the cross-check's `--set vehicle.model=rigid-body --set controller.servo=full` case), to
/// 2e-15 m in position.
#[test]
fn regress_first_principles_presets_end_where_they_ended() {
    let pins: [(&str, [f64; 3], [f64; 3], u64); 3] = [
        (
            "rigid-body-paper-servo",
            [
                0.34304433736740925,
                -2.8881861470391956,
                -1.5707963231663913,
            ],
            [9.75695566263259, 1.3118260290139423, 0.14548125734158826],
            1,
        ),
        (
            "rigid-body-nominal",
            [
                9.933548402111116,
                -4.199999999831641,
                -2.6605020854185205e-10,
            ],
            [0.23440195211213932, 0.25446730241067383, 8.757641744168438],
            5,
        ),
        (
            "rigid-body-robustness",
            [9.874149943067243, -4.209344360261941, 0.012264367210879102],
            [0.2268944355851712, 0.22063358845374426, 8.899640953024644],
            243,
        ),
    ];
    for (preset, end, [ex, ey, w1], contacts) in pins {
        let (ts, summary, _) = run(&scenario(preset, &[]));
        let last = ts.samples.last().unwrap();
        close(&format!("{preset} x"), last.state.x, end[0]);
        close(&format!("{preset} y"), last.state.y, end[1]);
        close(&format!("{preset} theta"), last.state.theta, end[2]);
        close(
            &format!("{preset} max_abs_ex_settled"),
            summary.max_abs_ex_settled.unwrap(),
            ex,
        );
        close(
            &format!("{preset} max_abs_ey_settled"),
            summary.max_abs_ey_settled.unwrap(),
            ey,
        );
        close(
            &format!("{preset} max_abs_w1"),
            summary.max_abs_w1.unwrap(),
            w1,
        );
        assert_eq!(summary.end_stop_contacts, contacts, "{preset}");
    }
}

/// The baselines with their default gains on the nominal experiment, and the tuned robustness
/// preset, pinned from `cargo run --release -- compare paper-nominal` and `cargo run --release --
/// compare paper-robustness --controller compare/paper-robustness-controllers.toml --campaign
/// paper-robustness-mc` (their `<label>/summary.json`) at the commit that added them. These are
/// our own runs, with no independent implementation behind them: they catch changes, nothing
/// more.
#[test]
fn regress_the_baselines_and_the_tuned_preset_end_where_they_ended() {
    let pins: [(&str, &[&str], [f64; 3], u64); 3] = [
        (
            "paper-nominal",
            &["controller={kind='pid'}"],
            [
                0.03887966086335304,
                0.051355857325068255,
                0.0735926407359264,
            ],
            9,
        ),
        (
            "paper-nominal",
            &["controller={kind='lqr'}"],
            [
                0.04444009736837673,
                0.060722263958744804,
                0.08809119088091191,
            ],
            12,
        ),
        (
            "paper-robustness-tuned",
            &[],
            [
                0.10511739999032021,
                0.054333202945444636,
                0.09059094090590941,
            ],
            0,
        ),
    ];
    for (preset, set, [ex, ey, sat], contacts) in pins {
        let (_, summary, outcome) = run(&scenario(preset, set));
        assert!(outcome.divergence.is_none());
        let label = format!("{preset} {set:?}");
        close(
            &format!("{label} max_abs_ex_settled"),
            summary.max_abs_ex_settled.unwrap(),
            ex,
        );
        close(
            &format!("{label} max_abs_ey_settled"),
            summary.max_abs_ey_settled.unwrap(),
            ey,
        );
        close(
            &format!("{label} frac_s_saturated"),
            summary.frac_s_saturated.unwrap(),
            sat,
        );
        assert_eq!(summary.end_stop_contacts, contacts, "{label}");
    }
}
