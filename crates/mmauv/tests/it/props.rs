//! Property tests of robustness: no input, valid or not, makes the library panic.
//!
//! - Random `--set` overrides over the nominal preset, drawn from wide ranges that include
//!   extreme and invalid values: loading returns `Ok` or `Err`, and a loaded scenario runs to its
//!   end or to a reported divergence, keeping the mass inside the slot when it has end stops.
//! - Random mutations of the preset files (scenarios and campaigns): parsing returns `Ok` or
//!   `Err`, and every reported problem names a key path.
//!
//! The fuzz targets in `fuzz/` check the same on arbitrary text; these run with `cargo test`.

use std::path::Path;

use crate::util::Samples;
use mmauv::campaign::{self, spec::CampaignError};
use mmauv::metrics::Metrics;
use mmauv::output::CsvWriter;
use mmauv::scenario::{self, Origin, Override, ScenarioError};
use mmauv::sim;
use proptest::prelude::*;
use proptest::sample::Index;

/// Values that are not valid numbers of a scenario, or are at the edge of what a double holds.
const BAD_TOKENS: [&str; 14] = [
    "-1", "0", "nan", "inf", "-inf", "1e400", "1e300", "-1e300", "5e-324", "\"x\"", "[]", "{}",
    "true", "'1.0'",
];

/// A number in `[lo, hi]` as TOML text.
fn uniform(lo: f64, hi: f64) -> BoxedStrategy<String> {
    (lo..=hi).prop_map(|x| format!("{x:?}")).boxed()
}

/// A positive number spread over the decades `10^lo` to `10^hi`, as TOML text.
fn decades(lo: f64, hi: f64) -> BoxedStrategy<String> {
    (lo..=hi)
        .prop_map(|e| format!("{:?}", 10f64.powf(e)))
        .boxed()
}

/// Mostly `good` values, sometimes one of [`BAD_TOKENS`].
fn or_bad(good: BoxedStrategy<String>) -> BoxedStrategy<String> {
    prop_oneof![
        4 => good,
        1 => proptest::sample::select(&BAD_TOKENS[..]).prop_map(str::to_string),
    ]
    .boxed()
}

/// One of `choices`, as given.
fn one_of(choices: &'static [&'static str]) -> BoxedStrategy<String> {
    proptest::sample::select(choices)
        .prop_map(str::to_string)
        .boxed()
}

/// Rows `[t, a, b]` as an inline TOML array; times mostly increasing, sometimes not.
fn rows(a: f64, b: f64) -> BoxedStrategy<String> {
    proptest::collection::vec((-5.0..40.0f64, -a..=a, -b..=b), 0..6)
        .prop_map(|rows| {
            let items: Vec<String> = rows
                .iter()
                .map(|(t, x, y)| format!("[{t:?}, {x:?}, {y:?}]"))
                .collect();
            format!("[{}]", items.join(", "))
        })
        .boxed()
}

/// The same rows sorted by time, so that most tables are valid.
fn sorted_rows(a: f64, b: f64) -> BoxedStrategy<String> {
    proptest::collection::vec((-5.0..40.0f64, -a..=a, -b..=b), 1..6)
        .prop_map(|mut rows| {
            rows.sort_by(|p, q| p.0.total_cmp(&q.0));
            rows.dedup_by(|p, q| p.0 == q.0);
            let items: Vec<String> = rows
                .iter()
                .map(|(t, x, y)| format!("[{t:?}, {x:?}, {y:?}]"))
                .collect();
            format!("[{}]", items.join(", "))
        })
        .boxed()
}

/// A disturbance or current channel: an inline array of constant, sine and Gauss-Markov terms
/// (with correlation times and grids coarse enough that drawing the paths stays cheap).
fn terms(scale: f64) -> BoxedStrategy<String> {
    let term = prop_oneof![
        or_bad(uniform(-scale, scale))
            .prop_map(|v| format!("{{ kind = 'constant', value = {v} }}")),
        (
            or_bad(uniform(-scale, scale)),
            or_bad(uniform(-2.0, 2.0)),
            uniform(-7.0, 7.0)
        )
            .prop_map(|(a, w, p)| format!(
                "{{ kind = 'sine', amplitude = {a}, omega = {w}, phase = {p} }}"
            )),
        (
            or_bad(uniform(0.0, scale)),
            or_bad(decades(-1.0, 2.0)),
            prop_oneof![
                Just(String::new()),
                or_bad(decades(-1.5, 1.0)).prop_map(|dt| format!(", dt = {dt}"))
            ]
        )
            .prop_map(|(sigma, tau, dt)| format!(
                "{{ kind = 'gauss-markov', sigma = {sigma}, tau = {tau}{dt} }}"
            )),
        Just("{ kind = 'white' }".to_string()),
        Just("{ value = 1.0 }".to_string()),
        Just("1.0".to_string()),
    ];
    proptest::collection::vec(term, 0..4)
        .prop_map(|t| format!("[{}]", t.join(", ")))
        .boxed()
}

/// A whole `[trajectory]` table of any kind, valid or not.
fn trajectory() -> BoxedStrategy<String> {
    let pos = || or_bad(uniform(-10.0, 10.0));
    let vel = || or_bad(uniform(-0.5, 0.5));
    prop_oneof![
        (pos(), pos(), vel(), vel()).prop_map(|(x0, y0, vx, vy)| format!(
            "{{ kind = 'line', x0 = {x0}, y0 = {y0}, vx = {vx}, vy = {vy} }}"
        )),
        (vel(), vel(), pos(), or_bad(uniform(0.0, 1.0)), uniform(-7.0, 7.0)).prop_map(
            |(vx, vy, a, w, p)| format!(
                "{{ kind = 'sine', vx = {vx}, vy = {vy}, amplitude = {a}, omega = {w}, phase = {p} }}"
            )
        ),
        prop_oneof![sorted_rows(5.0, 5.0), rows(5.0, 5.0), Just("'points.csv'".to_string())]
            .prop_map(|p| format!("{{ kind = 'waypoints', points = {p} }}")),
        (pos(), vel(), pos(), pos(), or_bad(decades(-3.0, 0.0)), or_bad(uniform(-50.0, 100.0)))
            .prop_map(|(x0, speed, y0, a, w, t0)| format!(
                "{{ kind = 'paper-dive', x0 = {x0}, speed = {speed}, y0 = {y0}, amplitude = {a}, omega = {w}, t_start = {t0} }}"
            )),
        Just("{ kind = 'line' }".to_string()),
        Just("{ kind = 'circle' }".to_string()),
    ]
    .boxed()
}

/// A whole `[controller]` table: open loop (constants or a table) or backstepping.
fn controller() -> BoxedStrategy<String> {
    prop_oneof![
        (or_bad(uniform(-600.0, 600.0)), or_bad(uniform(-50.0, 50.0)))
            .prop_map(|(f, w)| format!("{{ kind = 'open-loop', F = {f}, w1c = {w} }}")),
        prop_oneof![sorted_rows(600.0, 50.0), rows(600.0, 50.0)]
            .prop_map(|r| format!("{{ kind = 'open-loop', inputs = {r} }}")),
        Just("{ kind = 'open-loop' }".to_string()),
        Just("{ kind = 'open-loop', F = 1.0, inputs = [[0.0, 1.0, 0.0]] }".to_string()),
        (or_bad(decades(-2.0, 3.0)), or_bad(decades(-2.0, 2.0))).prop_map(|(k, kw)| format!(
            "{{ kind = 'backstepping', k_e = {k}, k_z = {k}, k_s = {k}, k_w = {kw} }}"
        )),
        Just("{ kind = 'pid' }".to_string()),
    ]
    .boxed()
}

/// One `--set` override: a key and a value drawn for that key.
fn override_text() -> BoxedStrategy<String> {
    let gain = || or_bad(decades(-3.0, 3.0));
    let rel = || or_bad(uniform(-1.5, 1.5));
    let mass = || or_bad(decades(-2.0, 3.5));
    let damping = || or_bad(uniform(0.0, 1000.0));
    let set = |key: &'static str, value: BoxedStrategy<String>| {
        value.prop_map(move |v| format!("{key}={v}")).boxed()
    };
    let choices: Vec<BoxedStrategy<String>> = vec![
        // Controller gains and settings.
        set("controller.k_e", gain()),
        set("controller.k_z", gain()),
        set("controller.k_s", gain()),
        set("controller.k_d", gain()),
        set("controller.k_p", gain()),
        set("controller.k_w", or_bad(decades(-2.0, 2.0))),
        set("controller.a_min", gain()),
        set(
            "controller.delta",
            prop_oneof![
                4 => (uniform(-0.1, 0.1), uniform(-0.1, 0.1)).prop_map(|(a, b)| format!("[{a}, {b}]")),
                1 => one_of(&["[0.0, 0.0]", "[-0.01]", "[]", "[-0.01, nan]", "-0.01", "[-0.01, 0.0, 1.0]"]),
            ]
            .boxed(),
        ),
        set(
            "controller.alpha_dot",
            one_of(&["analytic", "finite-difference", "numeric", "1"]),
        ),
        set("controller.model_error.m11", rel()),
        set("controller.model_error.m22", rel()),
        set("controller.model_error.m33", rel()),
        set("controller.model_error.x_uu", rel()),
        set("controller.model_error.n_r", rel()),
        set("controller.model_error.g", rel()),
        set("controller.model_error.mass", rel()),
        set("controller.model_error.lag", rel()),
        set("controller", controller()),
        // The vehicle.
        set("vehicle.m11", mass()),
        set("vehicle.m22", mass()),
        set("vehicle.m33", mass()),
        set("vehicle.x_u", damping()),
        set("vehicle.x_uu", damping()),
        set("vehicle.y_v", damping()),
        set("vehicle.y_vv", damping()),
        set("vehicle.n_r", damping()),
        set("vehicle.n_rr", damping()),
        set("vehicle.g", or_bad(uniform(0.0, 30.0))),
        // The moving mass and the thruster.
        set("moving_mass.mass", or_bad(decades(-3.0, 2.5))),
        set("moving_mass.slot_length", or_bad(decades(-3.0, 0.5))),
        set("moving_mass.end_stops", one_of(&["true", "false", "1", "'yes'"])),
        set("moving_mass.lag", or_bad(decades(-2.5, 1.0))),
        set("moving_mass.restitution", or_bad(uniform(-0.5, 1.5))),
        set("thruster.f_min", or_bad(uniform(-1000.0, 1000.0))),
        set("thruster.f_max", or_bad(uniform(-1000.0, 1000.0))),
        // The initial state.
        set("initial.x", or_bad(uniform(-10.0, 10.0))),
        set("initial.y", or_bad(uniform(-10.0, 10.0))),
        set("initial.theta", or_bad(uniform(-3.2, 3.2))),
        set("initial.u", or_bad(uniform(-2.0, 2.0))),
        set("initial.v", or_bad(uniform(-2.0, 2.0))),
        set("initial.r", or_bad(uniform(-1.0, 1.0))),
        set("initial.s", or_bad(uniform(-0.3, 0.3))),
        set("initial.s_dot", or_bad(uniform(-1.0, 1.0))),
        set("initial.w1", or_bad(uniform(-100.0, 100.0))),
        // Trajectories: whole tables and single keys of the default dive.
        set("trajectory", trajectory()),
        set(
            "trajectory.kind",
            one_of(&["paper-dive", "line", "sine", "waypoints", "spiral"]),
        ),
        set("trajectory.omega", or_bad(decades(-4.0, 1.0))),
        set("trajectory.amplitude", or_bad(uniform(-20.0, 20.0))),
        set("trajectory.t_start", or_bad(uniform(-100.0, 100.0))),
        set("trajectory.speed", or_bad(uniform(-1.0, 1.0))),
        // Disturbance and current.
        set("disturbance.surge", terms(5.0)),
        set("disturbance.heave", terms(5.0)),
        set("disturbance.pitch", terms(1.0)),
        set("disturbance.surge[0].value", or_bad(uniform(-5.0, 5.0))),
        set("current.x", terms(0.5)),
        set("current.y", terms(0.5)),
        set("current", one_of(&["{}", "{ x = 1.0 }", "[]"])),
        // Time settings (kept short: the duration is only ever made invalid or shorter).
        set(
            "simulation.step",
            or_bad(one_of(&["0.01", "0.02", "0.05", "0.1", "0.2", "0.25", "0.3", "0.5"])),
        ),
        set(
            "simulation.control_period",
            or_bad(one_of(&["0.05", "0.1", "0.2", "0.3", "0.5", "1.0", "0.15"])),
        ),
        set(
            "simulation.duration",
            or_bad(one_of(&["10", "20.05", "0.1", "1e-9"])),
        ),
        set("simulation.settle_time", or_bad(uniform(-10.0, 100.0))),
        set("simulation.seed", one_of(&["0", "1", "18446744073709551615", "-1", "1.5"])),
        set("simulation.convergence_band", or_bad(uniform(0.0, 2.0))),
        // Keys and paths that do not exist.
        set("controller.k_ee", gain()),
        set("disturbance.surge[3].phase", gain()),
        set("initial.x.y", gain()),
        set("name", one_of(&["''", "'a b'", "'.hidden'", "'ok-name_1.0'", "1"])),
    ];
    proptest::strategy::Union::new(choices).boxed()
}

/// RK4 steps beyond which a drawn scenario is not simulated (it only loads), to keep each case
/// fast in the debug profile.
const MAX_STEPS: f64 = 10_000.0;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Random `--set` overrides of `paper-nominal` (gains, delta, vehicle, moving mass with end
    /// stops, restitution and lag, thruster, initial state, every trajectory kind, disturbance and
    /// current terms, open-loop controllers; wide, extreme and invalid values) over a 20-60 s
    /// run: loading returns `Ok` or an `Err` whose problems name a key, and a loaded scenario
    /// simulates to `Ok`, either to its end or to a divergence with a reason. With end stops,
    /// every recorded `|s|` stays within half the slot.
    #[test]
    fn random_overrides_load_or_fail_cleanly_and_every_loaded_scenario_runs(
        duration in 20u32..=60,
        sets in proptest::collection::vec(override_text(), 1..7),
    ) {
        let mut overrides: Vec<Override> =
            vec![format!("simulation.duration={duration}").parse().unwrap()];
        for text in &sets {
            overrides.push(text.parse().unwrap());
        }
        let loaded = match scenario::load("paper-nominal", &overrides) {
            Ok(loaded) => loaded,
            Err(ScenarioError::Invalid { problems, .. }) => {
                prop_assert!(!problems.is_empty());
                for p in &problems {
                    prop_assert!(!p.path.is_empty(), "a problem without a key: {p}");
                }
                return Ok(());
            }
            Err(other) => return Err(TestCaseError::fail(format!("unexpected error: {other}"))),
        };
        let s = &loaded.scenario;
        if s.simulation.duration / s.simulation.step > MAX_STEPS {
            return Ok(());
        }
        let mut rec = (Samples::default(), Metrics::new(s), CsvWriter::new(Vec::new()));
        let outcome = sim::simulate(s, &mut rec);
        prop_assert!(outcome.is_ok(), "{sets:?}: {:?}", outcome.err());
        let outcome = outcome.unwrap();
        if let Some(d) = &outcome.divergence {
            prop_assert!(!d.reason.is_empty(), "a divergence without a reason");
        }
        let (series, metrics, csv) = rec;
        prop_assert_eq!(series.samples.len(), outcome.samples);
        if s.end_stops {
            let half = 0.5 * s.model.moving_mass.slot_length;
            for x in &series.samples {
                prop_assert!(
                    x.state.s.abs() <= half,
                    "{sets:?}: |s| = {} > l/2 = {half} at t = {}",
                    x.state.s.abs(),
                    x.t
                );
            }
        }
        // What `mmauv run` does next with the samples must not panic either.
        let _ = metrics.summary(&outcome);
        prop_assert!(csv.finish().is_ok());
    }
}

/// One edit of a file's text.
#[derive(Clone, Debug)]
enum Mutation {
    /// Remove a line (the index is taken modulo the number of lines, likewise below).
    DeleteLine(usize),
    /// Repeat a line just after itself.
    DuplicateLine(usize),
    /// Replace a number of the text by a token.
    ReplaceNumber(usize, &'static str),
    /// Cut the text at a fraction of its length.
    Truncate(f64),
    /// Overwrite one byte with a printable ASCII character.
    Byte(usize, u8),
}

/// Tokens a number may be replaced by.
const TOKENS: [&str; 18] = [
    "-1",
    "0",
    "nan",
    "inf",
    "-inf",
    "1e400",
    "-1e400",
    "1e308",
    "\"x\"",
    "[]",
    "{}",
    "true",
    "0.0",
    "1",
    "-0.0",
    "99999999999999999999",
    "1e-320",
    "[1, 2]",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        1 => any::<usize>().prop_map(Mutation::DeleteLine),
        1 => any::<usize>().prop_map(Mutation::DuplicateLine),
        3 => (any::<usize>(), proptest::sample::select(&TOKENS[..]))
            .prop_map(|(i, t)| Mutation::ReplaceNumber(i, t)),
        1 => (0.0..1.0f64).prop_map(Mutation::Truncate),
        1 => (any::<usize>(), 0x20u8..0x7f).prop_map(|(i, b)| Mutation::Byte(i, b)),
    ]
}

/// Byte ranges of the numbers in `text`: maximal runs of digits, `.`, `e`, `E`, `+`, `-` that
/// start with a digit (or a sign before one).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts =
            b[i].is_ascii_digit() || (b[i] == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        let after_word = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if starts && !after_word {
            let start = i;
            i += 1;
            while i < b.len() && (b[i].is_ascii_digit() || b".eE+-".contains(&b[i])) {
                i += 1;
            }
            out.push((start, i));
        } else {
            i += 1;
        }
    }
    out
}

/// `text` with `m` applied.
fn apply(text: &str, m: &Mutation) -> String {
    let lines: Vec<&str> = text.lines().collect();
    match m {
        Mutation::DeleteLine(i) if !lines.is_empty() => {
            let k = i % lines.len();
            let mut out: Vec<&str> = lines.clone();
            out.remove(k);
            out.join("\n")
        }
        Mutation::DuplicateLine(i) if !lines.is_empty() => {
            let k = i % lines.len();
            let mut out: Vec<&str> = lines.clone();
            out.insert(k, lines[k]);
            out.join("\n")
        }
        Mutation::ReplaceNumber(i, token) => {
            let spans = numbers(text);
            if spans.is_empty() {
                return text.to_string();
            }
            let (a, b) = spans[i % spans.len()];
            format!("{}{token}{}", &text[..a], &text[b..])
        }
        Mutation::Truncate(f) => {
            let cut = text.floor_char_boundary((text.len() as f64 * f) as usize);
            text[..cut].to_string()
        }
        Mutation::Byte(i, byte) if !text.is_empty() => {
            let k = i % text.len();
            if !text.is_char_boundary(k) || !text.is_char_boundary(k + 1) {
                return text.to_string();
            }
            let mut out = text.to_string();
            out.replace_range(k..k + 1, &char::from(*byte).to_string());
            out
        }
        _ => text.to_string(),
    }
}

/// The preset texts: scenarios first, then campaigns; `true` for a campaign.
fn preset_texts() -> Vec<(&'static str, bool)> {
    let scenarios = mmauv::presets::SCENARIOS.iter().map(|p| (p.toml, false));
    let campaigns = mmauv::presets::CAMPAIGNS.iter().map(|p| (p.toml, true));
    scenarios.chain(campaigns).collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Random edits of the preset files, scenarios and campaigns (a line deleted or duplicated,
    /// a number replaced by `-1`, `nan`, `inf`, `1e400`, `"x"`, `[]`, `{}` and the like, a byte
    /// overwritten, the text truncated): parsing returns `Ok` or `Err`, never panics, and an
    /// invalid file's every problem names a key path.
    #[test]
    fn mutated_preset_files_parse_or_fail_with_key_paths(
        which in any::<Index>(),
        edits in proptest::collection::vec(mutation(), 1..5),
    ) {
        let presets = preset_texts();
        let (original, is_campaign) = presets[which.index(presets.len())];
        let mut text = original.to_string();
        for m in &edits {
            text = apply(&text, m);
        }
        let nowhere = Path::new("/nonexistent");
        let problems = if is_campaign {
            match campaign::spec::parse(&text, "mutated", nowhere, &[]) {
                Err(CampaignError::Invalid { problems, .. })
                | Err(CampaignError::Base(ScenarioError::Invalid { problems, .. })) => {
                    prop_assert!(!problems.is_empty());
                    problems
                }
                // Valid, not TOML, or a base scenario that names no preset and no file.
                Ok(_) | Err(_) => Vec::new(),
            }
        } else {
            match scenario::parse(&text, Origin::Preset("mutated"), nowhere, &[]) {
                Ok(_) | Err(ScenarioError::Syntax { .. }) => Vec::new(),
                Err(ScenarioError::Invalid { problems, .. }) => {
                    prop_assert!(!problems.is_empty());
                    problems
                }
                Err(other @ ScenarioError::Io { .. }) => {
                    return Err(TestCaseError::fail(format!("no file is read here: {other}")));
                }
            }
        };
        for p in &problems {
            prop_assert!(!p.path.is_empty(), "{edits:?}: a problem without a key: {p}");
        }
    }
}

/// The mutation helpers do what they say (so that the property above tests what it claims).
#[test]
fn mutations_edit_lines_numbers_and_bytes() {
    let text = "a = 1.5\nb = -2e3 # x2\nc = 'v1'";
    assert_eq!(numbers(text), vec![(4, 7), (12, 16)]);
    assert_eq!(
        apply(text, &Mutation::ReplaceNumber(0, "nan")),
        "a = nan\nb = -2e3 # x2\nc = 'v1'"
    );
    assert_eq!(apply(text, &Mutation::Truncate(0.0)), "");
    assert_eq!(
        apply(text, &Mutation::Byte(0, b'z')),
        "z = 1.5\nb = -2e3 # x2\nc = 'v1'"
    );
    let dup = apply(text, &Mutation::DuplicateLine(0));
    assert!(dup.starts_with("a = 1.5\na = 1.5\n"));
}
