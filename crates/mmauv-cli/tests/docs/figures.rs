//! The README's figures, computed from the outputs of the commands it gives (run by the test
//! above into the scratch folder, `out/...`) and of the few variants its text names (runs
//! without end stops, the robustness gains on the exact model, the first-principles Monte
//! Carlo with the paper's servo), each written as the README writes it, statistic and unit
//! included. Every phrase must appear in the README as it stands (line breaks aside); the test
//! lists every one that does not, with the text it expected, so that a change of a result or
//! of the README cannot go unnoticed.
//!
//! Timings (seconds of computing, MB of memory) are not checked: they depend on the machine.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

/// A number to `d` decimals.
fn f(x: f64, d: usize) -> String {
    format!("{x:.d$}")
}

/// A number to three significant digits: `45.8`, `3.50`, `0.880`.
fn sig3(x: f64) -> String {
    let d = (2 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.d$}")
}

/// A fraction as a percentage to `d` decimals: `0.573` -> `57.3%`.
fn pct(x: f64, d: usize) -> String {
    format!("{:.d$}%", 100.0 * x)
}

pub struct Figures<'a> {
    dir: &'a Path,
    readme: String,
    missing: Vec<String>,
    checked: usize,
}

impl<'a> Figures<'a> {
    pub fn new(dir: &'a Path, readme: &Path) -> Self {
        let text = std::fs::read_to_string(readme).unwrap();
        Figures {
            dir,
            readme: normalise(&text),
            missing: Vec::new(),
            checked: 0,
        }
    }

    /// The README must say `phrase` (spaces and line breaks aside).
    fn say(&mut self, phrase: impl AsRef<str>) {
        self.checked += 1;
        let phrase = normalise(phrase.as_ref());
        if !self.readme.contains(&phrase) {
            self.missing.push(phrase);
        }
    }

    /// A JSON file of the scratch folder.
    fn json(&self, rel: &str) -> Value {
        let path = self.dir.join(rel);
        let text =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        serde_json::from_str(&text).unwrap()
    }

    /// Runs `mmauv args... --out figures/<name> --no-plots --no-report`; returns the folder.
    fn mmauv(&self, name: &str, args: &[&str]) -> PathBuf {
        let out = self.dir.join("figures").join(name);
        let status = Command::new(env!("CARGO_BIN_EXE_mmauv"))
            .args(args)
            .arg("--out")
            .arg(&out)
            .args(["--no-plots", "--no-report"])
            .current_dir(self.dir)
            .env_remove("RUST_BACKTRACE")
            .output()
            .unwrap();
        assert!(
            status.status.success(),
            "mmauv {args:?}: {}",
            String::from_utf8_lossy(&status.stderr)
        );
        out
    }

    /// The summary of `mmauv run args...` into `figures/<name>`.
    fn run(&self, name: &str, args: &[&str]) -> Value {
        self.mmauv(name, &[&["run"], args].concat());
        self.json(&format!("figures/{name}/summary.json"))
    }

    /// The aggregate of `mmauv campaign args...` into `figures/<name>`.
    fn campaign(&self, name: &str, args: &[&str]) -> Value {
        self.mmauv(name, &[&["campaign"], args].concat());
        self.json(&format!("figures/{name}/aggregate.json"))
    }

    /// Panics with every phrase the README lacks.
    pub fn finish(self) {
        assert!(self.checked > 50, "only {} figures checked", self.checked);
        assert!(
            self.missing.is_empty(),
            "{} of the README's {} figures are not what the commands give; the README should \
             say:\n\n{}",
            self.missing.len(),
            self.checked,
            self.missing.join("\n\n")
        );
    }
}

fn normalise(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// `v[key]` as a number.
fn n(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is not a number in {v}"))
}

/// A statistic of a metric of an aggregate: `stat(a, "max_abs_ey_settled", "p95")`.
fn stat(a: &Value, metric: &str, s: &str) -> f64 {
    n(&a["metrics"][metric], s)
}

/// The columns of a CSV file, by name, as numbers (NaN where empty).
fn columns(path: &Path) -> Vec<(String, Vec<f64>)> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let names: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let mut cols: Vec<(String, Vec<f64>)> = names.into_iter().map(|n| (n, Vec::new())).collect();
    for row in r.records() {
        for (c, field) in cols.iter_mut().zip(row.unwrap().iter()) {
            c.1.push(field.parse().unwrap_or(f64::NAN));
        }
    }
    cols
}

fn col<'c>(cols: &'c [(String, Vec<f64>)], name: &str) -> &'c [f64] {
    &cols
        .iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no column {name}"))
        .1
}

/// The greatest `|y - y_d|` for `t > from`.
fn max_abs_after(cols: &[(String, Vec<f64>)], name: &str, from: f64) -> f64 {
    col(cols, "t")
        .iter()
        .zip(col(cols, name))
        .filter(|(t, _)| **t > from)
        .map(|(_, v)| v.abs())
        .fold(0.0, f64::max)
}

/// A Wilson interval as the README writes it: `99.6% to 100%`.
fn interval(a: &Value) -> String {
    let ci = &a["success"]["ci95"];
    let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
    let hi = if hi == 1.0 { "100%".into() } else { pct(hi, 1) };
    format!("{} to {hi}", pct(lo, 1))
}

pub fn check(fig: &mut Figures) {
    experiments(fig);
    limit_cycle(fig);
    first_principles(fig);
    campaigns(fig);
    controllers(fig);
}

/// *What the experiments show* and the paper's claims under it.
fn experiments(fig: &mut Figures) {
    let nom = fig.json("out/paper-nominal/summary.json");
    let rob = fig.json("out/paper-robustness/summary.json");
    let free = ["moving_mass.end_stops=false"];
    let nom_free = fig.run("nominal-free", &["paper-nominal", "--set", free[0]]);
    let rob_free = fig.run("robustness-free", &["paper-robustness", "--set", free[0]]);
    let cell = |k: &str, d: usize| {
        format!(
            "{} m ({}) | {} m ({})",
            f(n(&nom, k), d),
            f(n(&nom_free, k), d),
            f(n(&rob, k), d),
            f(n(&rob_free, k), d)
        )
    };
    fig.say(format!(
        "| max \\|x - x_d\\| after 100 s | {} |",
        cell("max_abs_ex_settled", 3)
    ));
    fig.say(format!(
        "| max \\|y - y_d\\| after 100 s | {} |",
        cell("max_abs_ey_settled", 3)
    ));
    let nom_ts = columns(&fig.dir.join("out/paper-nominal/timeseries.csv"));
    let rob_ts = columns(&fig.dir.join("out/paper-robustness/timeseries.csv"));
    let nom_last = max_abs_after(&nom_ts, "ey", 900.0);
    let rob_last = max_abs_after(&rob_ts, "ey", 900.0);
    assert!(
        nom_last < 1e-6,
        "the nominal depth error after 900 s: {nom_last}"
    );
    fig.say(format!(
        "| max \\|y - y_d\\| over the last 100 s | < 1e-6 m | {} m |",
        f(rob_last, 3)
    ));
    let both = |k: &str, d: usize, unit: &str| {
        format!("{}{unit} | {}{unit}", f(n(&nom, k), d), f(n(&rob, k), d))
    };
    fig.say(format!(
        "| x - x_d at t = 1000 s | {} |",
        both("final_ex", 3, " m")
    ));
    fig.say(format!(
        "| max \\|e2\\| (body heave error) after 100 s | {} |",
        both("max_abs_e2_settled", 3, " m")
    ));
    fig.say(format!(
        "| thrust F, least to greatest | {} to {} N (limits 0, 500 N) | {} to {} N |",
        f(n(&nom, "f_min"), 2),
        f(n(&nom, "f_max"), 2),
        f(n(&rob, "f_min"), 2),
        f(n(&rob, "f_max"), 2)
    ));
    fig.say(format!(
        "| samples with s_c at the slot limit | {} | {} |",
        pct(n(&nom, "frac_s_saturated"), 1),
        pct(n(&rob, "frac_s_saturated"), 1)
    ));
    fig.say(format!(
        "| max \\|s\\| | {} m ({} m: out of the slot) | {} m ({} m) |",
        f(n(&nom, "max_abs_s"), 3),
        f(n(&nom_free, "max_abs_s"), 3),
        f(n(&rob, "max_abs_s"), 3),
        f(n(&rob_free, "max_abs_s"), 3)
    ));
    fig.say(format!(
        "| end-stop impacts | {} | {} |",
        nom["end_stop_contacts"], rob["end_stop_contacts"]
    ));

    // The claims under the table.
    fig.say(format!(
        "during the dive it grows to {} m (max after 100 s)",
        f(n(&nom, "max_abs_ey_settled"), 2)
    ));
    let scenario: toml::Table = toml::from_str(
        &std::fs::read_to_string(fig.dir.join("out/paper-nominal/scenario.toml")).unwrap(),
    )
    .unwrap();
    let num = |t: &str, k: &str| scenario[t][k].as_float().unwrap();
    let (m11, m22) = (num("vehicle", "m11"), num("vehicle", "m22"));
    let (k_e, k_z) = (num("controller", "k_e"), num("controller", "k_z"));
    let delta1 = scenario["controller"]["delta"][0].as_float().unwrap();
    let speed = num("trajectory", "speed");
    fig.say(format!(
        "`e1 -> m11 (delta1 - u) / k_e = {} m` at the desired {} m/s",
        f(m11 * (delta1 - speed) / k_e, 3),
        speed
    ));
    fig.say(format!(
        "gets there slowly ({} m at t = 1000 s)",
        f(n(&nom, "final_ex"), 3)
    ));
    let lambda = 2.0 * k_z / (m22 * m22);
    fig.say(format!("`lambda = 2 k_z / m22^2 = {lambda:.1e} 1/s`"));
    fig.say(format!(
        "(a {}-minute time constant)",
        f(1.0 / lambda / 60.0, 0)
    ));
    let rob_worst = n(&rob, "max_abs_ex_settled").max(n(&rob, "max_abs_ey_settled"));
    fig.say(format!(
        "both errors stay below {} m after 100 s (max)",
        f((rob_worst * 100.0).ceil() / 100.0, 2)
    ));
    fig.say(format!(
        "the depth error settles to within {} m (max over the last 100 s)",
        f(rob_last, 3)
    ));
    fig.say(format!(
        "the offset command sits at the slot limit {} of the time",
        pct(n(&rob, "frac_s_saturated"), 0)
    ));
    let k_p = {
        let t: toml::Table = toml::from_str(
            &std::fs::read_to_string(fig.dir.join("out/paper-robustness/scenario.toml")).unwrap(),
        )
        .unwrap();
        t["controller"]["k_p"].as_float().unwrap()
    };
    fig.say(format!("`sqrt(k_p) = {} rad/s`", f(k_p.sqrt(), 2)));
    let exact = fig.run(
        "robustness-exact",
        &[
            "paper-robustness",
            "--set",
            "controller.model_error={}",
            "--set",
            "disturbance={}",
        ],
    );
    fig.say(format!(
        "the exact, undisturbed model with the same gains saturates {} of the time",
        pct(n(&exact, "frac_s_saturated"), 0)
    ));
    assert!(n(&nom, "f_max").max(n(&rob, "f_max")) < 2.0);
    fig.say("Both runs need less than 2 N of the thruster's 500 N.");
    fig.say(format!(
        "(max |s| = {} m and {} m against l/2 = 0.1 m)",
        f(n(&nom_free, "max_abs_s"), 3),
        f(n(&rob_free, "max_abs_s"), 3)
    ));
    let change = [
        (&nom, &nom_free, "max_abs_ex_settled"),
        (&nom, &nom_free, "max_abs_ey_settled"),
        (&rob, &rob_free, "max_abs_ex_settled"),
        (&rob, &rob_free, "max_abs_ey_settled"),
    ]
    .iter()
    .map(|(a, b, k)| (n(a, k) - n(b, k)).abs())
    .fold(0.0, f64::max);
    assert!(change < 1e-3, "end stops change the errors by {change} m");
    fig.say("the tracking errors change by less than 1 mm");
}

/// The limit cycle the README's GIF shows: `paper-robustness` from 265 to 295 s.
fn limit_cycle(fig: &mut Figures) {
    let ts = columns(&fig.dir.join("out/paper-robustness/timeseries.csv"));
    let t = col(&ts, "t");
    let window: Vec<usize> = (0..t.len())
        .filter(|&i| t[i] >= 265.0 && t[i] <= 295.0)
        .collect();
    let (a, b) = (window[0], *window.last().unwrap());
    let contacts = col(&ts, "contacts");
    let range = |name: &str, scale: f64| {
        let v: Vec<f64> = window.iter().map(|&i| col(&ts, name)[i] * scale).collect();
        (
            v.iter().copied().fold(f64::INFINITY, f64::min),
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        )
    };
    // The period: twice the mean time between impacts (they alternate between the ends).
    let impacts: Vec<f64> = (a + 1..=b)
        .filter(|&i| contacts[i] > contacts[i - 1])
        .map(|i| t[i])
        .collect();
    assert!(impacts.len() >= 3, "impacts at {impacts:?}");
    let period = 2.0 * (impacts[impacts.len() - 1] - impacts[0]) / (impacts.len() - 1) as f64;
    let (th0, th1) = range("theta", 180.0 / std::f64::consts::PI);
    let (f0, f1) = range("F", 1.0);
    fig.say(format!(
        "every {} s ({} impacts in these 30 s;",
        f(period, 1),
        contacts[b] - contacts[a]
    ));
    fig.say(format!(
        "the hull pitches between {} and {} degrees with it, and the thrust swings between {} and {} N",
        f(th0, 1),
        f(th1, 1),
        f(f0, 2),
        f(f1, 2)
    ));
}

/// *What the paper's model leaves out: the first-principles plant*.
fn first_principles(fig: &mut Figures) {
    let nom = fig.json("out/paper-nominal/summary.json");
    let ts = columns(&fig.dir.join("out/paper-nominal/timeseries.csv"));
    let weight = col(&ts, "theta")
        .iter()
        .map(|th| 1.0 * 9.81 * th.sin().abs())
        .fold(0.0, f64::max);
    fig.say(format!(
        "up to {} N in the paper's dive, where the paper's servo never pushes more than {} N",
        f(weight, 1),
        f(n(&nom, "max_abs_w1"), 3)
    ));
    let lost = fig.json("out/rigid-body-paper-servo/summary.json");
    let lost_ts = columns(&fig.dir.join("out/rigid-body-paper-servo/timeseries.csv"));
    let at_stop = col(&lost_ts, "at_stop");
    let first = at_stop.iter().position(|a| *a == 1.0).unwrap();
    assert!(
        at_stop[first..].iter().all(|a| *a == 1.0),
        "the mass leaves the nose stop again"
    );
    fig.say(format!(
        "the mass slides to the nose stop at t = {} s and stays there",
        f(col(&lost_ts, "t")[first], 1)
    ));
    let theta_end = *col(&lost_ts, "theta").last().unwrap();
    assert!(
        (theta_end + std::f64::consts::FRAC_PI_2).abs() < 0.01,
        "{theta_end}"
    );
    fig.say(format!(
        "`x` stalls at {} m while `x_d` reaches 10 m",
        f(*col(&lost_ts, "x").last().unwrap(), 2)
    ));
    fig.say(format!(
        "After 100 s, max |x - x_d| is {} m and max |y - y_d| {} m, against {} m and {} m",
        f(n(&lost, "max_abs_ex_settled"), 2),
        f(n(&lost, "max_abs_ey_settled"), 2),
        f(n(&nom, "max_abs_ex_settled"), 3),
        f(n(&nom, "max_abs_ey_settled"), 3)
    ));
    let rb_nom = fig.run("rigid-body-nominal", &["rigid-body-nominal"]);
    let rb_rob = fig.run("rigid-body-robustness", &["rigid-body-robustness"]);
    for (name, what, s, d) in [
        ("paper-nominal", "paper / paper", &nom, 3),
        ("rigid-body-paper-servo", "rigid-body / paper", &lost, 2),
        (
            "rigid-body-nominal",
            "rigid-body / full, 20 N servo",
            &rb_nom,
            3,
        ),
        (
            "rigid-body-robustness",
            "rigid-body / full, 20 N servo",
            &rb_rob,
            3,
        ),
    ] {
        let w1 = n(s, "max_abs_w1");
        fig.say(format!(
            "| `{name}` | {what} | {} m | {} m | {} N |",
            f(n(s, "max_abs_ex_settled"), d),
            f(n(s, "max_abs_ey_settled"), d),
            f(w1, if w1 < 1.0 { 3 } else { 2 })
        ));
    }
    let mc = fig.campaign("rigid-body-robustness-mc", &["rigid-body-robustness-mc"]);
    let paper_servo = fig.campaign(
        "rigid-body-robustness-mc-paper-servo",
        &[
            "rigid-body-robustness-mc",
            "--set",
            "controller.servo=paper",
            "--set",
            "moving_mass.w1_max=inf",
        ],
    );
    fig.say(format!(
        "succeeds in {} of {} runs (95% interval {}); with `--set controller.servo=paper --set moving_mass.w1_max=inf`, in {}",
        mc["success"]["count"],
        mc["runs"],
        interval(&mc),
        match paper_servo["success"]["count"].as_u64().unwrap() {
            0 => "none".to_string(),
            k => k.to_string(),
        }
    ));
    // Statics, from the parameters: the pitch a servo of w1_max holds, the pitch the mass at the
    // end of its slot balances against a restoring moment.
    fig.say(format!(
        "({} rad for 2 N; 20 N holds it at any pitch)",
        f((2.0f64 / 9.81).asin(), 3)
    ));
    let balance = |bg: f64| (1.0f64 * 0.2 / (2.0 * 180.0 * bg)).atan().to_degrees();
    fig.say(format!(
        "that is {} degrees at `bg = 1 cm` and {} degrees at 10 cm",
        f(balance(0.01), 1),
        f(balance(0.1), 1)
    ));
}

/// *What the campaigns found*.
fn campaigns(fig: &mut Figures) {
    let mc = fig.json("out/paper-robustness-mc/aggregate.json");
    assert_eq!(mc["success"]["count"], mc["runs"]);
    fig.say(format!(
        "**all {} runs succeed** (both errors within 0.3 m after 100 s): success rate 100%, 95% Wilson interval {}",
        mc["runs"],
        interval(&mc)
    ));
    let pp = |m: &str| {
        format!(
            "p50 {} m and p95 {} m (max {} m)",
            f(stat(&mc, m, "p50"), 2),
            f(stat(&mc, m, "p95"), 2),
            f(stat(&mc, m, "max"), 2)
        )
    };
    fig.say(format!(
        "the along-track error has {}, the depth error {}",
        pp("max_abs_ex_settled"),
        pp("max_abs_ey_settled")
    ));
    fig.say(format!(
        "its command is saturated on p50 {} of the samples (p95 {})",
        pct(stat(&mc, "frac_s_saturated", "p50"), 0),
        pct(stat(&mc, "frac_s_saturated", "p95"), 0)
    ));
    fig.say(format!(
        "it hits an end of the slot {} to {} times per run (min to max; p50 {})",
        stat(&mc, "end_stop_contacts", "min"),
        stat(&mc, "end_stop_contacts", "max"),
        stat(&mc, "end_stop_contacts", "p50")
    ));

    let roa = fig.json("out/paper-region-of-attraction/aggregate.json");
    assert_eq!(roa["diverged"], 0);
    fig.say(format!(
        "only {} of the initial states (95% interval {}) are inside the 0.3 m band before t = 2800 s",
        pct(n(&roa["success"], "rate"), 1),
        interval(&roa)
    ));
    fig.say(format!(
        "the depth error converges from everywhere (p95 of max |y - y_d| after 2500 s: {} cm)",
        f(100.0 * stat(&roa, "max_abs_ey_settled", "p95"), 1)
    ));
    fig.say(format!(
        "`t_converged` has a value for {} of the {} runs",
        stat(&roa, "t_converged", "count"),
        roa["runs"]
    ));
    let runs = columns(&fig.dir.join("out/paper-region-of-attraction/runs.csv"));
    let (x0, y0) = (col(&runs, "initial.x"), col(&runs, "initial.y"));
    let success = {
        let mut r = csv::Reader::from_path(fig.dir.join("out/paper-region-of-attraction/runs.csv"))
            .unwrap();
        let i = r
            .headers()
            .unwrap()
            .iter()
            .position(|h| h == "success")
            .unwrap();
        r.records()
            .map(|row| &row.unwrap()[i] == "true")
            .collect::<Vec<bool>>()
    };
    let dist = |i: usize| x0[i].hypot(y0[i]);
    let nearest_fail = (0..x0.len())
        .filter(|&i| !success[i])
        .map(dist)
        .fold(f64::INFINITY, f64::min);
    let farthest_ok = (0..x0.len())
        .filter(|&i| success[i])
        .map(dist)
        .fold(0.0, f64::max);
    fig.say(format!(
        "every initial state closer than {} m to the origin succeeds, none farther than {} m",
        f(nearest_fail, 1),
        f(farthest_ok, 1)
    ));

    // The gain sweep, point by point from runs.csv.
    let sweep = columns(&fig.dir.join("out/paper-gain-sweep/runs.csv"));
    let k = col(&sweep, "controller.k_e");
    let ey = col(&sweep, "max_abs_ey_settled");
    let ex = col(&sweep, "max_abs_ex_settled");
    let sat = col(&sweep, "frac_s_saturated");
    let contacts = col(&sweep, "end_stop_contacts");
    let at = |value: f64| {
        k.iter()
            .position(|x| (x - value).abs() < 1e-9)
            .unwrap_or_else(|| panic!("k = {value} is not a point of the sweep"))
    };
    let paper = at(30.0);
    fig.say(format!(
        "(max |y - y_d| after 100 s: {} m at k = 3, {} m at the paper's k = 30, {} m at 300)",
        f(ey[at(3.0)], 1),
        f(ey[paper], 2),
        f(ey[at(300.0)], 2)
    ));
    let first_ok = (0..k.len())
        .find(|&i| (i..k.len()).all(|j| ex[j] <= 0.3 && ey[j] <= 0.3))
        .unwrap();
    fig.say(format!(
        "the 0.3 m criterion holds from k = {} on",
        f(k[first_ok], 1)
    ));
    let rises: Vec<String> = (1..k.len())
        .filter(|&i| ey[i] > ey[i - 1])
        .map(|i| format!("{} to {}", f(k[i - 1], 0), f(k[i], 0)))
        .collect();
    let rise = (1..k.len()).map(|i| ey[i] - ey[i - 1]).fold(0.0, f64::max);
    fig.say(format!(
        "falls at every step of k but from {} (where it rises by {} mm)",
        rises.join(", "),
        f(1000.0 * rise, 1)
    ));
    // The quiet band: the longest run of points with the slot saturated on at most 6%.
    let quiet: Vec<usize> = (0..k.len()).filter(|&i| sat[i] <= 0.06).collect();
    let (q0, q1) = (quiet[0], *quiet.last().unwrap());
    assert_eq!(q1 - q0 + 1, quiet.len(), "one quiet band");
    let band_contacts = (q0..=q1).map(|i| contacts[i]).fold(0.0, f64::max);
    fig.say(format!(
        "quiet (saturated on at most 6% of the samples, at most {} end-stop impacts) for k from {} to {}",
        band_contacts,
        f(k[q0], 1),
        f(k[q1], 1)
    ));
    let near = |value: f64| {
        (0..k.len())
            .min_by(|&a, &b| {
                (k[a] - value)
                    .abs()
                    .partial_cmp(&(k[b] - value).abs())
                    .unwrap()
            })
            .unwrap()
    };
    let hi = near(95.0);
    let top: Vec<f64> = (hi..k.len()).map(|i| contacts[i]).collect();
    fig.say(format!(
        "({} of samples at k = {}, {} at 300, with {} to {} impacts per run)",
        pct(sat[hi], 0),
        f(k[hi], 1),
        pct(sat[at(300.0)], 0),
        top.iter().copied().fold(f64::INFINITY, f64::min),
        top.iter().copied().fold(0.0, f64::max)
    ));
    fig.say(format!(
        "a depth error {} times smaller at k = {} than at 30",
        f(ey[paper] / ey[hi], 1),
        f(k[hi], 1)
    ));
}

/// *Controllers compared*.
fn controllers(fig: &mut Figures) {
    let nominal = fig.json("out/compare-paper-nominal/compare.json");
    let row = |c: &Value, label: &str| -> Value {
        c["controllers"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["label"] == label)
            .unwrap_or_else(|| panic!("no controller {label}"))
            .clone()
    };
    let labels = ["backstepping", "pid", "lqr"];
    let runs: Vec<Value> = labels
        .iter()
        .map(|l| row(&nominal, l)["run"].clone())
        .collect();
    let cells = |key: &str, show: &dyn Fn(f64) -> String| {
        runs.iter()
            .map(|r| show(n(r, key)))
            .collect::<Vec<_>>()
            .join(" | ")
    };
    fig.say(format!(
        "| max \\|x - x_d\\| | {} |",
        cells("max_abs_ex_settled", &|x| format!("{} m", f(x, 3)))
    ));
    fig.say(format!(
        "| max \\|y - y_d\\| | {} |",
        cells("max_abs_ey_settled", &|x| format!("{} m", f(x, 3)))
    ));
    fig.say(format!(
        "| RMS x - x_d, y - y_d | {} |",
        runs.iter()
            .map(|r| format!(
                "{} m, {} m",
                f(n(r, "rms_ex_settled"), 3),
                f(n(r, "rms_ey_settled"), 3)
            ))
            .collect::<Vec<_>>()
            .join(" | ")
    ));
    fig.say(format!(
        "| integral of F^2 dt | {} |",
        cells("int_f2", &|x| format!("{} N^2 s", f(x, 0)))
    ));
    fig.say(format!(
        "| travel of the mass, integral of \\|s_dot\\| dt | {} |",
        cells("travel_s", &|x| format!("{} m", sig3(x)))
    ));
    fig.say(format!(
        "| integral of \\|w1\\| dt | {} |",
        cells("int_abs_w1", &|x| format!("{} N s", f(x, 3)))
    ));
    fig.say(format!(
        "| samples with s_c saturated | {} |",
        cells("frac_s_saturated", &|x| pct(x, 1))
    ));
    fig.say(format!(
        "| end-stop contacts | {} |",
        cells("end_stop_contacts", &|x| f(x, 0))
    ));

    // Over the robustness Monte Carlo: each controller's campaign.
    let folder = "out/compare-paper-robustness-paper-robustness-mc";
    let mc_labels = ["backstepping-paper", "backstepping-tuned", "pid", "lqr"];
    let aggs: Vec<Value> = mc_labels
        .iter()
        .map(|l| fig.json(&format!("{folder}/{l}-campaign/aggregate.json")))
        .collect();
    for a in &aggs {
        assert_eq!(a["success"]["count"], 1000, "every run succeeds");
    }
    let both = |m: &str, show: &dyn Fn(f64) -> String| {
        aggs.iter()
            .map(|a| {
                format!(
                    "{} ({})",
                    show(stat(a, m, "p95")),
                    show(stat(a, m, "p50")).trim_end_matches(" m")
                )
            })
            .collect::<Vec<_>>()
            .join(" | ")
    };
    let only = |m: &str, show: &dyn Fn(f64) -> String| {
        aggs.iter()
            .map(|a| show(stat(a, m, "p95")))
            .collect::<Vec<_>>()
            .join(" | ")
    };
    let m3 = |x: f64| format!("{} m", f(x, 3));
    fig.say(format!(
        "| max \\|x - x_d\\| after 100 s | {} |",
        both("max_abs_ex_settled", &m3)
    ));
    fig.say(format!(
        "| max \\|y - y_d\\| after 100 s | {} |",
        both("max_abs_ey_settled", &m3)
    ));
    fig.say(format!(
        "| RMS y - y_d after 100 s | {} |",
        only("rms_ey_settled", &m3)
    ));
    fig.say(format!(
        "| integral of F^2 dt | {} |",
        only("int_f2", &|x| format!("{} N^2 s", f(x, 0)))
    ));
    fig.say(format!(
        "| travel of the mass | {} |",
        both("travel_s", &|x| format!("{} m", sig3(x)))
    ));
    fig.say(format!(
        "| integral of \\|w1\\| dt | {} |",
        only("int_abs_w1", &|x| format!("{} N s", sig3(x)))
    ));
    fig.say(format!(
        "| samples with s_c saturated | {} |",
        both("frac_s_saturated", &|x| pct(x, 1))
    ));
    fig.say(format!(
        "| end-stop contacts | {} |",
        both("end_stop_contacts", &|x| f(x, 0))
    ));

    for r in &runs {
        assert_eq!(
            n(r, "t_converged"),
            0.0,
            "every controller starts inside the band"
        );
    }

    // The tuning.
    let tune = fig.json("out/paper-robustness-tuned/tune.json");
    let gains: Vec<f64> = tune["best"]["gains"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| g.as_f64().unwrap())
        .collect();
    fig.say(format!(
        "{} evaluations ({} iterations)",
        tune["evaluations"], tune["iterations"]
    ));
    fig.say(format!(
        "found `k_e = {}`, `k_z = {}`, `k_s = {}`, `k_p = {} 1/s^2`, `k_d = {} 1/s`",
        f(gains[0], 1),
        f(gains[1], 1),
        f(gains[2], 1),
        f(gains[3], 1),
        f(gains[4], 2)
    ));
    // Which gains end at the top of their bounds (the tune file's `high`).
    let spec: toml::Table = toml::from_str(
        &std::fs::read_to_string(fig.dir.join("tune/paper-robustness-backstepping.toml")).unwrap(),
    )
    .unwrap();
    let at_top: Vec<String> = spec["gain"]
        .as_array()
        .unwrap()
        .iter()
        .zip(&gains)
        .filter(|(g, v)| **v > 0.99 * g["high"].as_float().unwrap())
        .map(|(g, _)| format!("`{}`", g["key"].as_str().unwrap()))
        .collect();
    fig.say(format!(
        "{} of the five gains finish at the upper bound of their search box ({})",
        ["None", "One", "Two", "Three", "Four", "Five"][at_top.len()],
        at_top.join(", ")
    ));
    let verify = &tune["compare_verify"];
    let v = |label: &str, m: &str, s: &str| n(&row(verify, label)["campaign"]["metrics"][m], s);
    fig.say(format!(
        "p95 settled depth error **{} m against {} m**",
        f(v("tuned", "max_abs_ey_settled", "p95"), 3),
        f(v("start", "max_abs_ey_settled", "p95"), 3)
    ));
    fig.say(format!(
        "p95 `frac_s_saturated` **{} against {}**, p95 end-stop contacts {} against {}",
        pct(v("tuned", "frac_s_saturated", "p95"), 1),
        pct(v("start", "frac_s_saturated", "p95"), 1),
        f(v("tuned", "end_stop_contacts", "p95"), 0),
        f(v("start", "end_stop_contacts", "p95"), 0)
    ));

    // On the first-principles plant.
    let rb = fig.json("out/compare-rigid-body-nominal/compare.json");
    let e = |l: &str, k: &str| f(n(&row(&rb, l)["run"], k), 3);
    fig.say(format!(
        "backstepping {} m and {} m, pid {} m and {} m, lqr {} m and {} m",
        e("backstepping", "max_abs_ex_settled"),
        e("backstepping", "max_abs_ey_settled"),
        e("pid", "max_abs_ex_settled"),
        e("pid", "max_abs_ey_settled"),
        e("lqr", "max_abs_ex_settled"),
        e("lqr", "max_abs_ey_settled")
    ));
    let folder = "out/compare-rigid-body-robustness-rigid-body-robustness-mc";
    let rb_aggs: Vec<Value> = labels
        .iter()
        .map(|l| fig.json(&format!("{folder}/{l}-campaign/aggregate.json")))
        .collect();
    for a in &rb_aggs {
        assert_eq!(a["success"]["count"], a["runs"]);
    }
    let list = |m: &str, show: &dyn Fn(f64) -> String| {
        let v: Vec<String> = rb_aggs.iter().map(|a| show(stat(a, m, "p95"))).collect();
        format!("{}, {} and {}", v[0], v[1], v[2])
    };
    fig.say(format!(
        "settled depth errors of {} and p95 `frac_s_saturated` of {}",
        list("max_abs_ey_settled", &|x| format!("{} m", f(x, 3))),
        list("frac_s_saturated", &|x| pct(x, 1))
    ));
}
