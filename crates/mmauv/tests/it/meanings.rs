//! Every number of a scenario has a meaning (`Scenario::meaning`, from where its key is
//! declared), the one the scenario reader used to record for it (`meanings.tsv`): a campaign's
//! axis labels take their units from it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use mmauv::scenario::load::from_table;
use toml::{Table, Value};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Additions to `paper-nominal` that bring in the other kinds and the disturbance terms.
const VARIANTS: &[(&str, &str)] = &[
    ("pid", "[controller]\nkind = \"pid\"\n"),
    ("lqr", "[controller]\nkind = \"lqr\"\nreschedule = 0.05\n"),
    (
        "open-loop",
        "[controller]\nkind = \"open-loop\"\nF = 10.0\n",
    ),
    (
        "line",
        "[trajectory]\nkind = \"line\"\nvx = 1.0\nvy = 0.1\n",
    ),
    (
        "sine",
        "[trajectory]\nkind = \"sine\"\nvx = 1.0\nvy = 0.1\namplitude = 1.0\nomega = 0.1\n",
    ),
    ("rigid-body", "[vehicle]\nmodel = \"rigid-body\"\n"),
    ("w1_max", "[moving_mass]\nw1_max = 20.0\n"),
    (
        "terms",
        "[[disturbance.surge]]\nkind = \"constant\"\nvalue = 1.0\n\
         [[disturbance.surge]]\nkind = \"sine\"\namplitude = 1.0\nomega = 0.2\n\
         [[disturbance.pitch]]\nkind = \"gauss-markov\"\nsigma = 1.0\ntau = 5.0\n\
         [[current.x]]\nkind = \"constant\"\nvalue = 0.1\n\
         [[current.y]]\nkind = \"gauss-markov\"\nsigma = 0.1\ntau = 5.0\n\
         [[current.y]]\nkind = \"sine\"\namplitude = 0.1\nomega = 0.2\n",
    ),
];

/// The scenarios: the presets, the fuzz corpus's, and the variants, each as written back
/// (every default spelt out).
fn scenarios() -> Vec<(String, Table)> {
    let mut out: Vec<(String, Table)> = mmauv::presets::SCENARIOS
        .iter()
        .map(|p| (p.name.to_string(), p.toml.parse().unwrap()))
        .collect();
    let dir = root().join("fuzz/corpus/scenario");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        out.push((f.display().to_string(), text.parse().unwrap()));
    }
    for (name, extra) in VARIANTS {
        let mut t: Table = mmauv::presets::SCENARIOS[0].toml.parse().unwrap();
        t.extend(extra.parse::<Table>().unwrap());
        out.push((format!("paper-nominal + {name}"), t));
    }
    out.into_iter()
        .map(|(label, t)| {
            let (s, _) = from_table(&t, &root()).unwrap_or_else(|p| panic!("{label}: {p:?}"));
            (label, s.to_toml().parse().unwrap())
        })
        .collect()
}

/// The key path of every number in `v` at `path`, an array's items as `a[i]`.
fn numbers(path: &str, v: &Value, out: &mut Vec<String>) {
    let join = |k: &str| match path {
        "" => k.to_string(),
        _ => format!("{path}.{k}"),
    };
    match v {
        Value::Table(t) => t.iter().for_each(|(k, v)| numbers(&join(k), v, out)),
        Value::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                numbers(&format!("{path}[{i}]"), item, out);
            }
        }
        Value::Float(_) | Value::Integer(_) => out.push(path.to_string()),
        _ => {}
    }
}

/// `path` as `meanings.tsv` writes it: an array's items its array, a term's index `[]`.
fn pattern(path: &str) -> String {
    let mut path = path;
    while let Some(array) = path.strip_suffix(']').and_then(|p| p.rsplit_once('[')) {
        path = array.0;
    }
    let mut out = String::new();
    for (i, part) in path.split('[').enumerate() {
        match part.split_once(']') {
            Some((_, rest)) if i > 0 => {
                out.push_str("[]");
                out.push_str(rest);
            }
            _ => out.push_str(part),
        }
    }
    out
}

#[test]
fn every_number_of_a_scenario_keeps_its_meaning() {
    let before: BTreeMap<&str, &str> = include_str!("meanings.tsv")
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split_once('\t').unwrap())
        .collect();
    let mut seen = BTreeSet::new();
    let mut wrong = Vec::new();
    for (label, table) in scenarios() {
        let (s, _) = from_table(&table, &root()).unwrap();
        let mut paths = Vec::new();
        numbers("", &Value::Table(table), &mut paths);
        for path in paths {
            // Tables of rows (`trajectory.points`, `controller.inputs`) are data, not keys.
            let p = pattern(&path);
            if p == "trajectory.points" || p == "controller.inputs" {
                continue;
            }
            let now = s.meaning(&path);
            match (before.get(p.as_str()), now) {
                (_, None) => wrong.push(format!("{label}: {path} has no meaning")),
                (Some(&was), Some(now)) if was != now => {
                    wrong.push(format!("{label}: {path} was {was:?}, is {now:?}"))
                }
                _ => {}
            }
            seen.insert(p);
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    let unseen: Vec<_> = before.keys().filter(|p| !seen.contains(**p)).collect();
    assert!(unseen.is_empty(), "no scenario has {unseen:?}");
}

#[test]
fn meaning_takes_an_array_item_as_its_array_and_knows_no_other_key() {
    let s = crate::util::scenario("paper-nominal", &[]);
    assert_eq!(
        s.meaning("controller.delta[1]"),
        s.meaning("controller.delta")
    );
    assert!(s.meaning("controller.delta").is_some());
    assert_eq!(
        s.meaning("moving_mass.slot_length"),
        Some("the slot length, m")
    );
    for path in [
        "controller.nonesuch",
        "nonesuch.x",
        "vehicle",
        "",
        "disturbance.surge[0]",
    ] {
        assert_eq!(s.meaning(path), None, "{path}");
    }
}
