use std::path::Path;

use mmauv_core::reference::Line;
use mmauv_core::{BacksteppingGains, DisturbanceTerm, ModelError, ModelParams, State};
use toml::Value;

use super::*;
use crate::controllers::backstepping::BacksteppingSpec;
use crate::noise::GaussMarkov;
use crate::presets;
use crate::trajectories::waypoints::WaypointsSpec;

/// The backstepping settings of `s`.
fn backstepping(s: &Scenario) -> &BacksteppingSpec {
    s.controller
        .as_any()
        .downcast_ref()
        .expect("a backstepping controller")
}

fn preset(name: &str) -> Scenario {
    load(name, &[]).unwrap().scenario
}

fn parse_str(text: &str) -> Result<Loaded, ScenarioError> {
    parse(text, Origin::File("test.toml".into()), Path::new("."), &[])
}

fn problems(text: &str, overrides: &[&str]) -> Vec<Problem> {
    let overrides: Vec<Override> = overrides.iter().map(|s| s.parse().unwrap()).collect();
    match parse(
        text,
        Origin::File("test.toml".into()),
        Path::new("."),
        &overrides,
    ) {
        Err(ScenarioError::Invalid { problems, .. }) => problems,
        Err(e) => panic!("expected validation problems, got {e}"),
        Ok(_) => panic!("expected validation problems, the scenario was accepted"),
    }
}

#[test]
fn presets_load_and_carry_the_papers_values() {
    let n = preset("paper-nominal");
    assert_eq!(n.name, "paper-nominal");
    assert_eq!(n.model, ModelParams::default());
    assert!(n.end_stops);
    let b = backstepping(&n);
    assert_eq!(b.gains, BacksteppingGains::paper_nominal());
    assert_eq!(b.model_error, ModelError::default());
    let r = preset("paper-robustness");
    let b = backstepping(&r);
    assert_eq!(
        (b.gains.k_e, b.gains.k_z, b.gains.k_s, b.servo.gains.k_w),
        (100.0, 100.0, 100.0, 15.0)
    );
    assert_eq!(b.model_error.m11, 0.05);
    assert_eq!(b.model_error.n_r, -0.05);
    assert_eq!(r.disturbance.heave.len(), 1);
}

#[test]
fn a_minimal_file_takes_the_papers_defaults() {
    let s = parse_str("name = 'mini'\n").unwrap().scenario;
    let n = preset("paper-nominal");
    assert_eq!(s.model, n.model);
    assert_eq!(s.simulation, n.simulation);
    assert_eq!(s.trajectory.kind(), n.trajectory.kind());
    let (a, b) = (s.trajectory.as_any(), n.trajectory.as_any());
    assert_eq!(
        a.downcast_ref::<mmauv_core::reference::PaperDive>(),
        b.downcast_ref::<mmauv_core::reference::PaperDive>()
    );
    assert_eq!(backstepping(&s), backstepping(&n));
    assert_eq!(s.initial, State::default());
}

#[test]
fn the_resolved_scenario_reads_back_to_the_same_scenario() {
    for name in presets::scenario_names() {
        let s = preset(name);
        let again = parse_str(&s.to_toml()).unwrap().scenario;
        assert_eq!(again, s, "{name}");
    }
    let odd = "name = 'odd'\n[trajectory]\nkind = 'waypoints'\npoints = [[0, 0, 0], [10, 1, -1], [30, 2, -1]]\n\
               [controller]\nkind = 'open-loop'\ninputs = [[0, 5, 0], [50, 10, 0.5]]\n\
               [disturbance]\nsurge = [{ kind = 'constant', value = 0.1 }]\n";
    let s = parse_str(odd).unwrap().scenario;
    assert_eq!(parse_str(&s.to_toml()).unwrap().scenario, s);
}

#[test]
fn overrides_set_values_inside_tables_and_arrays() {
    let o: Vec<Override> = [
        "controller.k_e=50",
        "moving_mass.end_stops=false",
        "controller.delta=[-0.02,0.0]",
        "disturbance.surge[0].phase=1.5",
        "trajectory.kind=line",
        "trajectory.vx=0.01",
        "trajectory.vy=0",
    ]
    .iter()
    .map(|s| s.parse().unwrap())
    .collect();
    let mut text = presets::scenario("paper-robustness")
        .unwrap()
        .toml
        .to_string();
    // A line trajectory takes none of the paper-dive keys.
    text = text
        .replace("x0 = 0.1", "")
        .replace("speed = 0.01", "")
        .replace("y0 = -0.2", "");
    text = text
        .replace("amplitude = 2.0 ", "")
        .replace("omega = 0.01 ", "")
        .replace("t_start = 300.0", "");
    let s = parse(
        &text,
        Origin::Preset("paper-robustness"),
        Path::new("."),
        &o,
    )
    .unwrap()
    .scenario;
    let b = backstepping(&s);
    assert_eq!(b.gains.k_e, 50.0);
    assert_eq!(b.gains.delta, [-0.02, 0.0]);
    assert!(!s.end_stops);
    assert_eq!(
        s.disturbance.surge[0],
        Term::Fixed(DisturbanceTerm::Sine {
            amplitude: 0.05,
            omega: 0.05,
            phase: 1.5
        })
    );
    assert_eq!(
        s.trajectory.as_any().downcast_ref::<Line>(),
        Some(&Line {
            x0: 0.0,
            y0: 0.0,
            vx: 0.01,
            vy: 0.0
        })
    );
}

#[test]
fn override_text_is_parsed_as_toml_or_else_as_a_string() {
    let o: Override = "a.b = [1, 2]".parse().unwrap();
    assert_eq!(o.path, "a.b");
    assert_eq!(
        o.value,
        Value::Array(vec![Value::Integer(1), Value::Integer(2)])
    );
    let o: Override = "trajectory.kind=sine".parse().unwrap();
    assert_eq!(o.value, Value::String("sine".into()));
    assert!("no-equals-sign".parse::<Override>().is_err());
    assert!("=3".parse::<Override>().is_err());
}

#[test]
fn every_problem_of_a_file_is_reported_at_once_with_its_line() {
    let text = "name = 'x'\n[simulation]\nstepp = 0.1\nduration = -5\n[controller]\nk_e = 'big'\n";
    let p = problems(text, &[]);
    let paths: Vec<&str> = p.iter().map(|p| p.path.as_str()).collect();
    assert_eq!(
        paths,
        ["simulation.duration", "simulation.stepp", "controller.k_e"],
        "{p:#?}"
    );
    assert_eq!(p[0].location.as_deref(), Some("test.toml:4:1"));
    assert!(p[0].message.contains("= -5") && p[0].message.contains("> 0"));
    assert_eq!(p[1].location.as_deref(), Some("test.toml:3:1"));
    assert!(p[1].message.contains("did you mean `step`?"));
    assert!(p[2].message.contains("found a string \"big\""));
}

#[test]
fn problems_from_overrides_say_so() {
    let p = problems("name = 'x'\n", &["controller.k_e=-1"]);
    assert_eq!(p.len(), 1);
    assert_eq!(p[0].path, "controller.k_e");
    assert_eq!(p[0].location.as_deref(), Some("--set controller.k_e=-1"));
    let p = problems("name = 'x'\n", &["disturbance.surge[2].phase=1"]);
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(p[0].message.contains("has no item [2]"), "{p:?}");
    let text = "name = 'x'\n[disturbance]\nsurge = [{ kind = 'constant', value = 1 }]\n";
    let p = problems(text, &["disturbance.surge[2].value=1"]);
    assert!(
        p[0].message.contains("out of range: the array has 1 items"),
        "{p:?}"
    );
}

/// One bad input per check, each with the key the message must name and a word it must use.
#[test]
fn bad_scenarios_name_the_key_and_what_is_allowed() {
    let cases: &[(&str, &str, &str)] = &[
        ("[vehicle]\nm11 = 0", "vehicle.m11", "> 0"),
        ("[vehicle]\nm33 = -80", "vehicle.m33", "> 0"),
        ("[vehicle]\nx_u = -1", "vehicle.x_u", ">= 0"),
        ("[vehicle]\nm22 = 0.5", "vehicle.m22", "point mass"),
        ("[vehicle]\ng = nan", "vehicle.g", "finite"),
        ("[moving_mass]\nmass = 0", "moving_mass.mass", "> 0"),
        (
            "[moving_mass]\nslot_length = -0.2",
            "moving_mass.slot_length",
            "> 0",
        ),
        ("[moving_mass]\nlag = 0", "moving_mass.lag", "> 0"),
        ("[moving_mass]\nlag = 0.02", "moving_mass.lag", "stability"),
        (
            "[moving_mass]\nrestitution = 1.5",
            "moving_mass.restitution",
            "[0, 1]",
        ),
        (
            "[moving_mass]\nend_stops = 'yes'",
            "moving_mass.end_stops",
            "true or false",
        ),
        ("[thruster]\nf_min = 600", "thruster.f_min", "f_max"),
        ("[thruster]\nf_max = inf", "thruster.f_max", "finite"),
        ("[simulation]\nstep = 0", "simulation.step", "> 0"),
        (
            "[simulation]\ncontrol_period = 0.15",
            "simulation.control_period",
            "integer multiple",
        ),
        (
            "[simulation]\nduration = 1000.05",
            "simulation.duration",
            "integer multiple",
        ),
        (
            "[simulation]\nduration = 1e12",
            "simulation.duration",
            "too large",
        ),
        ("[initial]\ns = 0.5", "initial.s", "inside the slot"),
        (
            "[initial]\ntheta = 'up'",
            "initial.theta",
            "expected a number",
        ),
        (
            "[controller]\ndelta = [0.0, 0.0]",
            "controller.delta",
            "singular",
        ),
        (
            "[controller]\ndelta = [0.0]",
            "controller.delta",
            "2 numbers",
        ),
        ("[controller]\nk_p = 0", "controller.k_p", "> 0"),
        (
            "[controller]\nkind = 'pdi'",
            "controller.kind",
            "expected one of `backstepping`, `pid`, `lqr`",
        ),
        (
            "[controller]\nalpha_dot = 'numeric'",
            "controller.alpha_dot",
            "finite-difference",
        ),
        (
            "[controller.model_error]\nm11 = -1.5",
            "controller.model_error.m11",
            "(-1, 1)",
        ),
        (
            "[controller.model_error]\nm44 = 0.1",
            "controller.model_error.m44",
            "unknown key",
        ),
        (
            "[controller]\nkind = 'open-loop'",
            "controller.F",
            "missing",
        ),
        (
            "[controller]\nkind = 'open-loop'\nF = 1\ninputs = [[0, 1, 0]]",
            "controller.inputs",
            "not both",
        ),
        (
            "[controller]\nkind = 'open-loop'\ninputs = [[0, 1, 0], [0, 2, 0]]",
            "controller.inputs",
            "increase strictly",
        ),
        (
            "[trajectory]\nkind = 'line'\nvx = 0.1",
            "trajectory.vy",
            "missing",
        ),
        (
            "[trajectory]\nkind = 'line'\nvx = 0.1\nvy = 0\nspeed = 1",
            "trajectory.speed",
            "unknown key",
        ),
        ("[trajectory]\nomega = 0", "trajectory.omega", "> 0"),
        (
            "[trajectory]\nkind = 'waypoints'\npoints = [[0, 0, 0]]",
            "trajectory.points",
            "at least 2",
        ),
        (
            "[trajectory]\nkind = 'waypoints'\npoints = [[0, 0, 0], [5, 1]]",
            "trajectory.points[1]",
            "3 numbers",
        ),
        (
            "[trajectory]\nkind = 'waypoints'\npoints = [[0, 0, 0], [5, 1, 1], [4, 2, 2]]",
            "trajectory.points",
            "increase strictly",
        ),
        (
            "[trajectory]\nkind = 'waypoints'\npoints = 'missing-file.csv'",
            "trajectory.points",
            "cannot read",
        ),
        (
            "[disturbance]\nsurge = [{ kind = 'sine', amplitude = 1 }]",
            "disturbance.surge[0].omega",
            "missing",
        ),
        (
            "[disturbance]\nheave = [{ kind = 'square', value = 1 }]",
            "disturbance.heave[0].kind",
            "constant",
        ),
        (
            "[disturbance]\npitch = 3",
            "disturbance.pitch",
            "array of tables",
        ),
        ("[disturbance]\nyaw = []", "disturbance.yaw", "unknown key"),
        ("colour = 'red'", "colour", "unknown key"),
    ];
    for (body, key, word) in cases {
        let text = format!("name = 'bad'\n{body}\n");
        let p = problems(&text, &[]);
        let hit = p.iter().find(|p| p.path == *key);
        assert!(hit.is_some(), "`{body}`: no problem at `{key}` in {p:#?}");
        let msg = hit.unwrap().to_string();
        assert!(
            msg.contains(word),
            "`{body}`: message `{msg}` lacks `{word}`"
        );
    }
}

#[test]
fn names_must_make_a_folder_name() {
    for bad in ["", "a/b", "..", "with space"] {
        let p = problems(&format!("name = {bad:?}\n"), &[]);
        assert_eq!(p[0].path, "name", "{bad:?}");
    }
}

#[test]
fn warnings_do_not_stop_a_run() {
    let loaded = parse_str("name = 'w'\n[controller]\ndelta = [0.01, 0.0]\nk_w = 40\n").unwrap();
    let paths: Vec<&str> = loaded.warnings.iter().map(|w| w.path.as_str()).collect();
    assert_eq!(paths, ["controller.delta", "controller.k_w"]);
    assert!(loaded.warnings[1].message.contains("unstable"));
}

#[test]
fn csv_tables_are_read_relative_to_the_scenario_with_line_numbers_in_errors() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("wp.csv"),
        "t,x,y\n0,0,0\n# a comment\n10,1,-1\n20,2,-1.5\n",
    )
    .unwrap();
    std::fs::write(dir.path().join("bad.csv"), "t,x,y\n0,0,0\n10,abc,-1\n").unwrap();
    std::fs::write(dir.path().join("cols.csv"), "t,x\n0,0\n").unwrap();
    std::fs::write(dir.path().join("empty.csv"), "").unwrap();
    let scenario = |file: &str| {
        let path = dir.path().join("s.toml");
        std::fs::write(
            &path,
            format!("name = 'c'\n[trajectory]\nkind = 'waypoints'\npoints = '{file}'\n"),
        )
        .unwrap();
        load(path.to_str().unwrap(), &[])
    };
    let s = scenario("wp.csv").unwrap().scenario;
    assert_eq!(
        s.trajectory.as_any().downcast_ref::<WaypointsSpec>(),
        Some(&WaypointsSpec {
            points: vec![[0.0, 0.0, 0.0], [10.0, 1.0, -1.0], [20.0, 2.0, -1.5]]
        })
    );
    for (file, words) in [
        ("bad.csv", ["line 3", "column x"]),
        ("cols.csv", ["line 1", "missing column(s) y"]),
        ("empty.csv", ["empty", "header"]),
    ] {
        let Err(ScenarioError::Invalid { problems, .. }) = scenario(file) else {
            panic!("{file} accepted")
        };
        let msg = problems[0].to_string();
        for w in words {
            assert!(msg.contains(w), "{file}: `{msg}` lacks `{w}`");
        }
    }
}

#[test]
fn syntax_errors_and_missing_files_are_clear() {
    match parse_str("name = 'x'\n[simulation\n") {
        Err(e @ ScenarioError::Syntax { .. }) => assert!(e.to_string().contains("line 2"), "{e}"),
        other => panic!("{other:?}"),
    }
    match load("no-such-file.toml", &[]) {
        Err(e @ ScenarioError::Io { .. }) => {
            let msg = e.to_string();
            assert!(
                msg.contains("no-such-file.toml") && msg.contains("paper-nominal"),
                "{msg}"
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn random_terms_and_currents_are_read_and_resolved() {
    let text = "name = 'gm'\n[simulation]\nseed = 42\n[disturbance]\nheave = [{ kind = 'gauss-markov', sigma = 0.1, tau = 20 }]\n\
                [current]\nx = [{ kind = 'constant', value = 0.05 }]\ny = [{ kind = 'gauss-markov', sigma = 0.01, tau = 100, dt = 5 }]\n";
    let s = parse_str(text).unwrap().scenario;
    assert_eq!(s.simulation.seed, 42);
    assert_eq!(
        s.disturbance.heave,
        vec![Term::GaussMarkov(GaussMarkov {
            sigma: 0.1,
            tau: 20.0,
            dt: 2.0
        })]
    );
    assert_eq!(
        s.current.x,
        vec![Term::Fixed(DisturbanceTerm::Constant { value: 0.05 })]
    );
    assert_eq!(parse_str(&s.to_toml()).unwrap().scenario, s);
    let p = problems(
        "name = 'gm'\n[disturbance]\nsurge = [{ kind = 'gauss-markov', sigma = -1, tau = 0 }]\n",
        &[],
    );
    let paths: Vec<&str> = p.iter().map(|p| p.path.as_str()).collect();
    assert_eq!(
        paths,
        ["disturbance.surge[0].sigma", "disturbance.surge[0].tau"]
    );
    let p = problems("name = 'gm'\n[simulation]\nseed = -3\n", &[]);
    assert_eq!(p[0].path, "simulation.seed");
}

/// FINDINGS.md 1: a key path deeper than any scenario key is an error, not a stack overflow.
#[test]
fn a_very_deep_override_path_is_refused() {
    let deep = format!("{}b=1", "a.".repeat(40_000));
    let p = problems("name = 'x'\n", &[&deep]);
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(
        p[0].message.contains("deeper than any scenario key"),
        "{}",
        p[0]
    );
}

/// FINDINGS.md 2: Gauss-Markov paths are bounded together, not only one by one.
#[test]
fn gauss_markov_paths_are_bounded_in_total() {
    let term = "{ kind = 'gauss-markov', sigma = 1.0, tau = 1.0, dt = 1e-4 }";
    let text = format!(
        "name = 'x'\n[simulation]\nduration = 2000\n[disturbance]\nsurge = [{term}]\nheave = [{term}]\n"
    );
    let p = problems(&text, &[]);
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(p[0].path, "disturbance.heave[0].dt");
    assert!(p[0].message.contains("together"), "{}", p[0]);
    // One such term alone is accepted.
    let one =
        format!("name = 'x'\n[simulation]\nduration = 2000\n[disturbance]\nsurge = [{term}]\n");
    assert!(parse_str(&one).is_ok());
}

/// FINDINGS.md 4: devices and other non-regular files are refused, not read without end.
#[cfg(unix)]
#[test]
fn device_files_are_not_read() {
    let p = problems(
        "name = 'x'\n[trajectory]\nkind = 'waypoints'\npoints = '/dev/zero'\n",
        &[],
    );
    assert!(p[0].message.contains("not a regular file"), "{}", p[0]);
    let Err(ScenarioError::Io { source, .. }) = load("/dev/zero", &[]) else {
        panic!("/dev/zero is not a scenario file")
    };
    assert_eq!(source.kind(), std::io::ErrorKind::InvalidInput);
}

/// Every parameter set to a value other than its default survives the trip through
/// `scenario.toml`: the writer drops nothing (it destructures every struct, so a new field is a
/// compile error there until it is written; this test catches a field written under the wrong
/// key or read back wrong).
#[test]
fn every_field_set_away_from_its_default_round_trips() {
    let text = r#"
name = "everything"
description = "all fields off their defaults"
[simulation]
duration = 50.0
step = 0.05
control_period = 0.2
settle_time = 10.0
seed = 7
convergence_band = 0.2
[vehicle]
model = "rigid-body"
m11 = 200.0
m22 = 250.0
m33 = 70.0
x_u = 60.0
x_uu = 90.0
y_v = 110.0
y_vv = 210.0
n_r = 40.0
n_rr = 90.0
g = 9.8
bg = 0.01
hull_mass = 100.0
length = 1.8
diameter = 0.3
[moving_mass]
mass = 1.5
slot_length = 0.3
end_stops = false
lag = 0.2
restitution = 0.5
w1_max = 15.0
[thruster]
f_min = -10.0
f_max = 400.0
[initial]
x = 0.1
y = 0.2
theta = 0.3
u = 0.4
v = 0.5
r = 0.6
s = 0.7
s_dot = 0.8
w1 = 0.9
[trajectory]
kind = "paper-dive"
x0 = 0.2
speed = 0.02
y0 = -0.3
amplitude = 1.5
omega = 0.02
t_start = 20.0
[controller]
kind = "backstepping"
k_e = 31.0
k_z = 32.0
k_s = 33.0
k_d = 1.1
k_p = 0.9
k_w = 9.0
delta = [-0.02, 0.001]
a_min = 0.5
alpha_dot = "finite-difference"
servo = "full"
[controller.model_error]
m11 = 0.01
m22 = 0.02
m33 = 0.03
x_u = 0.04
x_uu = 0.05
y_v = 0.06
y_vv = 0.07
n_r = 0.08
n_rr = 0.09
g = 0.1
mass = 0.11
lag = 0.12
[disturbance]
surge = [{ kind = "constant", value = 0.1 }]
heave = [{ kind = "sine", amplitude = 0.2, omega = 0.3, phase = 0.4 }]
pitch = [{ kind = "gauss-markov", sigma = 0.5, tau = 6.0, dt = 0.7 }]
[current]
x = [{ kind = "constant", value = 0.01 }]
y = [{ kind = "sine", amplitude = 0.02, omega = 0.03, phase = 0.04 }]
"#;
    let s = parse_str(text).unwrap().scenario;
    let written = s.to_toml();
    let given: toml::Table = toml::from_str(text).unwrap();
    let back: toml::Table = toml::from_str(&written).unwrap();
    // Compare as trees (maps compare regardless of key order): every key given is written back
    // with its value, and nothing else is.
    assert_eq!(back, given, "{written}");
    assert_eq!(parse_str(&written).unwrap().scenario, s);
    // And a scenario with the other kinds, off their defaults too.
    let other = "name = 'other'\n[trajectory]\nkind = 'sine'\nx0 = 1.0\ny0 = 2.0\nvx = 0.1\nvy = 0.2\n\
                 amplitude = 0.3\nomega = 0.4\nphase = 0.5\n[controller]\nkind = 'open-loop'\nF = 3.0\nw1c = 0.2\n";
    let s = parse_str(other).unwrap().scenario;
    let back: toml::Table = toml::from_str(&s.to_toml()).unwrap();
    assert_eq!(back["trajectory"]["phase"].as_float(), Some(0.5));
    assert_eq!(back["controller"]["w1c"].as_float(), Some(0.2));
    assert_eq!(parse_str(&s.to_toml()).unwrap().scenario, s);
}

#[test]
fn text_origins_are_named_and_located_like_files() {
    let text = "name = \"t\"\n[controller]\nk_e = -1.0\n";
    match parse(text, Origin::Text("<string>".into()), Path::new("."), &[]) {
        Err(e @ ScenarioError::Invalid { .. }) => {
            let msg = e.to_string();
            assert!(msg.starts_with("<string>: 1 problem found:"), "{msg}");
            assert!(msg.contains("<string>:3:1: controller.k_e: "), "{msg}");
        }
        other => panic!("expected a problem, got {other:?}"),
    }
}

#[test]
fn a_parsed_table_is_read_like_its_text_and_located_only_at_overrides() {
    let text = preset_text("paper-nominal");
    let table: toml::Table = toml::from_str(text).unwrap();
    let from_text = parse(text, Origin::Preset("paper-nominal"), Path::new("."), &[]).unwrap();
    let from_table = parse_table(
        table.clone(),
        Origin::Text("<dict>".into()),
        Path::new("."),
        &[],
    )
    .unwrap();
    assert_eq!(from_text.scenario, from_table.scenario);
    assert_eq!(from_table.origin, Origin::Text("<dict>".into()));

    let mut bad = table;
    bad["thruster"]
        .as_table_mut()
        .unwrap()
        .insert("f_maxx".into(), Value::Float(1.0));
    let set: Override = "controller.k_e=-2".parse().unwrap();
    match parse_table(bad, Origin::Text("<dict>".into()), Path::new("."), &[set]) {
        Err(ScenarioError::Invalid { problems, .. }) => {
            let f_max = problems
                .iter()
                .find(|p| p.path == "thruster.f_maxx")
                .unwrap();
            assert!(f_max.message.contains("unknown key"), "{}", f_max.message);
            assert_eq!(f_max.location, None);
            let k_e = problems
                .iter()
                .find(|p| p.path == "controller.k_e")
                .unwrap();
            assert_eq!(k_e.location.as_deref(), Some("--set controller.k_e=-2"));
        }
        other => panic!("expected problems, got {other:?}"),
    }
}

fn preset_text(name: &str) -> &'static str {
    presets::scenario(name).unwrap().toml
}

#[test]
fn hull_dimensions_default_say_so_and_are_written() {
    let d = preset("paper-nominal");
    assert_eq!((d.hull.length, d.hull.diameter), (2.0, 0.4));
    assert_eq!(d.hull.assumed, ["vehicle.length", "vehicle.diameter"]);
    let text = d.to_toml();
    assert!(text.contains("length = 2.0") && text.contains("diameter = 0.4"));
    // The resolved file states both, so read again nothing is assumed.
    let again = parse_str(&text).unwrap().scenario;
    assert_eq!((again.hull.length, again.hull.diameter), (2.0, 0.4));
    assert!(again.hull.assumed.is_empty());
    let given = parse_str("name = 'h'\n[vehicle]\nlength = 1.5\n").unwrap();
    assert_eq!(given.scenario.hull.length, 1.5);
    assert_eq!(given.scenario.hull.assumed, ["vehicle.diameter"]);
    assert!(given.warnings.is_empty());
    let p = problems(
        "name = 'h'\n[vehicle]\nlength = 0\ndiameter = 'wide'\n",
        &[],
    );
    let paths: Vec<&str> = p.iter().map(|p| p.path.as_str()).collect();
    assert_eq!(paths, ["vehicle.length", "vehicle.diameter"]);
    let short = parse_str("name = 'h'\n[vehicle]\nlength = 0.1\n").unwrap();
    assert_eq!(short.warnings[0].path, "moving_mass.slot_length");
}
