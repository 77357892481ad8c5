//! The library's modules import each other in layers, without circles (ARCHITECTURE.md,
//! "Layers").
//!
//! The check reads every `.rs` file under `crates/mmauv/src` as text: comments, string and
//! character literals are dropped, so are items under `#[cfg(test)]` (a module's unit tests may
//! use the whole crate) and files declared by `#[cfg(test)] mod name;`. What is left is scanned
//! for paths into the crate: `crate::a::b` anywhere (in `use` trees, `use crate::{a::b, c}`
//! groups nested to any depth, and fully qualified paths in code), `super::` paths resolved
//! from the file's module (and the inline module they are written in), and in `lib.rs` the
//! paths that start with a top-level module's name. Each path goes to the module it names (the
//! longest prefix that is a module file), giving the graph of top-level modules (`lib` is the
//! crate root) and, one level deeper, of the modules of each folder among themselves.
//!
//! Then: no circle at either level, every top-level module in [`LAYERS`] and importing only
//! from layers below its own, and the named [`RULES`].

use std::collections::{BTreeMap, BTreeSet, HashSet};
use std::path::{Path, PathBuf};

/// The library's top-level modules in layers, bottom first: a module imports only from modules
/// of the layers below its own, never from its own layer or above. `lib` is the crate root
/// (`run_to_dir`). ARCHITECTURE.md, "Layers", says what each layer is.
const LAYERS: &[&[&str]] = &[
    &["base", "presets", "noise", "input"],
    &["environment"],
    &["plants", "trajectories", "controllers"],
    &["scenario"],
    &["sim"],
    &["columns", "metrics", "buffer"],
    &["output"],
    &["outdir", "plot", "report"],
    &["record"],
    &["batch"],
    &["lib", "animate"],
    &["campaign"],
    &["compare"],
    &["tune"],
];

/// Named rules, each also implied by [`LAYERS`], stated on their own so that a broken one says
/// which promise it breaks: `(rule, modules, what they never import)`; `"*"` is every module.
const RULES: &[(&str, &[&str], &[&str])] = &[
    ("base imports nothing of the crate", &["base"], &["*"]),
    (
        "the kinds (plants, trajectories, controllers) never import scenario or sim",
        &["plants", "trajectories", "controllers"],
        &["scenario", "sim"],
    ),
    (
        "scenario never imports sim, batch, campaign, compare or tune",
        &["scenario"],
        &["sim", "batch", "campaign", "compare", "tune"],
    ),
    (
        "batch never imports campaign",
        &["batch"],
        &["campaign", "compare", "tune"],
    ),
    (
        "record never imports batch or campaign",
        &["record"],
        &["batch", "campaign"],
    ),
    ("report never imports campaign", &["report"], &["campaign"]),
];

/// An import of one module by another: the first file and path seen for it.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Edge {
    from: String,
    to: String,
    file: String,
    path: String,
}

/// The module graph: for each module, the modules it imports, with an example of each.
#[derive(Debug, Default)]
struct Graph {
    nodes: BTreeSet<String>,
    edges: BTreeMap<String, BTreeMap<String, Edge>>,
}

impl Graph {
    fn add(&mut self, edge: Edge) {
        self.nodes.insert(edge.from.clone());
        self.nodes.insert(edge.to.clone());
        if edge.from != edge.to {
            self.edges
                .entry(edge.from.clone())
                .or_default()
                .entry(edge.to.clone())
                .or_insert(edge);
        }
    }

    /// A graph of `(from, to)` edges, for the checker's own tests.
    fn of(edges: &[(&str, &str)]) -> Graph {
        let mut g = Graph::default();
        for (from, to) in edges {
            g.add(Edge {
                from: from.to_string(),
                to: to.to_string(),
                file: "made-up.rs".into(),
                path: format!("crate::{to}"),
            });
        }
        g
    }

    fn targets(&self, from: &str) -> impl Iterator<Item = &Edge> {
        self.edges.get(from).into_iter().flat_map(|m| m.values())
    }

    /// The circles: strongly connected components of more than one module (Tarjan).
    fn circles(&self) -> Vec<Vec<String>> {
        struct Walk<'g> {
            g: &'g Graph,
            index: BTreeMap<&'g str, usize>,
            low: BTreeMap<&'g str, usize>,
            stack: Vec<&'g str>,
            on_stack: HashSet<&'g str>,
            found: Vec<Vec<String>>,
        }
        impl<'g> Walk<'g> {
            fn visit(&mut self, v: &'g str) {
                let i = self.index.len();
                self.index.insert(v, i);
                self.low.insert(v, i);
                self.stack.push(v);
                self.on_stack.insert(v);
                for e in self.g.targets(v) {
                    let w = e.to.as_str();
                    if !self.index.contains_key(w) {
                        self.visit(w);
                        let lw = self.low[w];
                        let lv = self.low.get_mut(v).unwrap();
                        *lv = (*lv).min(lw);
                    } else if self.on_stack.contains(w) {
                        let iw = self.index[w];
                        let lv = self.low.get_mut(v).unwrap();
                        *lv = (*lv).min(iw);
                    }
                }
                if self.low[v] == self.index[v] {
                    let mut component = Vec::new();
                    loop {
                        let w = self.stack.pop().unwrap();
                        self.on_stack.remove(w);
                        component.push(w.to_string());
                        if w == v {
                            break;
                        }
                    }
                    if component.len() > 1 {
                        component.sort();
                        self.found.push(component);
                    }
                }
            }
        }
        let mut walk = Walk {
            g: self,
            index: BTreeMap::new(),
            low: BTreeMap::new(),
            stack: Vec::new(),
            on_stack: HashSet::new(),
            found: Vec::new(),
        };
        for v in &self.nodes {
            if !walk.index.contains_key(v.as_str()) {
                walk.visit(v);
            }
        }
        walk.found
    }

    /// One way round `circle`, the shortest from its first module back to it, with the file
    /// and path of each import: where to cut it.
    fn circle_edges(&self, circle: &[String]) -> String {
        let start = &circle[0];
        let mut came_by: BTreeMap<&str, &Edge> = BTreeMap::new();
        let mut queue = std::collections::VecDeque::from([start.as_str()]);
        let mut last = None;
        while let Some(v) = queue.pop_front() {
            for e in self.targets(v).filter(|e| circle.contains(&e.to)) {
                if e.to == *start {
                    last = Some(e);
                    queue.clear();
                    break;
                }
                if !came_by.contains_key(e.to.as_str()) {
                    came_by.insert(&e.to, e);
                    queue.push_back(&e.to);
                }
            }
        }
        let mut way = Vec::new();
        let mut e = last.expect("a circle leads back to its start");
        loop {
            way.push(format!("{} -> {} ({}: {})", e.from, e.to, e.file, e.path));
            if e.from == *start {
                break;
            }
            e = came_by[e.from.as_str()];
        }
        way.reverse();
        way.join("; ")
    }
}

/// Everything wrong with top-level graph `g` against `layers` and `rules`; empty when all hold.
fn violations(g: &Graph, layers: &[&[&str]], rules: &[(&str, &[&str], &[&str])]) -> Vec<String> {
    let mut out = Vec::new();
    for circle in g.circles() {
        out.push(format!(
            "import circle among {}: {}",
            circle.join(", "),
            g.circle_edges(&circle)
        ));
    }
    let layer_of = |m: &str| layers.iter().position(|l| l.contains(&m));
    for m in &g.nodes {
        if layer_of(m).is_none() {
            out.push(format!("module `{m}` is in no layer: add it to LAYERS (and to ARCHITECTURE.md's \"Layers\")"));
        }
    }
    for m in &g.nodes {
        let Some(lm) = layer_of(m) else { continue };
        for e in g.targets(m) {
            match layer_of(&e.to) {
                Some(lt) if lt < lm => {}
                Some(lt) => out.push(format!(
                    "`{}` (layer {lm}) imports `{}` (layer {lt}), which is not below it: {} ({})",
                    e.from, e.to, e.path, e.file
                )),
                None => {}
            }
        }
    }
    for (rule, from, never) in rules {
        for m in *from {
            for e in g.targets(m) {
                if never.contains(&"*") || never.contains(&e.to.as_str()) {
                    out.push(format!(
                        "broken rule \"{rule}\": `{}` imports `{}`: {} ({})",
                        e.from, e.to, e.path, e.file
                    ));
                }
            }
        }
    }
    out
}

/// `src` without comments, and with string and character literals emptied (`""`, `' '`), so
/// that neither is read as code.
fn strip(src: &str) -> String {
    let c: Vec<char> = src.chars().collect();
    let at = |i: usize| c.get(i).copied().unwrap_or('\0');
    let ident = |ch: char| ch.is_alphanumeric() || ch == '_';
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    while i < c.len() {
        if at(i) == '/' && at(i + 1) == '/' {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if at(i) == '/' && at(i + 1) == '*' {
            let mut depth = 0;
            while i < c.len() {
                if at(i) == '/' && at(i + 1) == '*' {
                    depth += 1;
                    i += 2;
                } else if at(i) == '*' && at(i + 1) == '/' {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
            out.push(' ');
        } else if (at(i) == 'r' || (at(i) == 'b' && at(i + 1) == 'r'))
            && (i == 0 || !ident(c[i - 1]))
            && {
                let mut k = i + if at(i) == 'b' { 2 } else { 1 };
                while at(k) == '#' {
                    k += 1;
                }
                at(k) == '"'
            }
        {
            // A raw string: `r"..."`, `r#"..."#`, `br"..."`.
            i += if at(i) == 'b' { 2 } else { 1 };
            let mut hashes = 0;
            while at(i) == '#' {
                hashes += 1;
                i += 1;
            }
            i += 1;
            while i < c.len() && !(at(i) == '"' && (1..=hashes).all(|k| at(i + k) == '#')) {
                i += 1;
            }
            i += 1 + hashes;
            out.push_str("\"\"");
        } else if at(i) == '"' {
            i += 1;
            while i < c.len() && at(i) != '"' {
                i += if at(i) == '\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else if at(i) == '\'' && (at(i + 1) == '\\' || (at(i + 1) != '\'' && at(i + 2) == '\'')) {
            // A character literal (`'a'`, `'\n'`, `'\u{1F600}'`), not a lifetime (`'a`).
            i += 1;
            while i < c.len() && at(i) != '\'' {
                i += if at(i) == '\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("' '");
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

/// The tokens of stripped source: identifiers (and numbers), `::`, and single punctuation.
fn tokens(src: &str) -> Vec<String> {
    let c: Vec<char> = src.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        if c[i].is_whitespace() {
            i += 1;
        } else if c[i].is_alphanumeric() || c[i] == '_' {
            let start = i;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            out.push(c[start..i].iter().collect());
        } else if c[i] == ':' && c.get(i + 1) == Some(&':') {
            out.push("::".into());
            i += 2;
        } else {
            out.push(c[i].to_string());
            i += 1;
        }
    }
    out
}

fn is_ident(t: &str) -> bool {
    t.chars()
        .next()
        .is_some_and(|c| c.is_alphabetic() || c == '_')
}

/// Reads the path (or use tree) at `t[i..]`, after its first `::`, appending each path it names
/// to `out` as `prefix` and its segments. Returns the index after it.
fn path_tree(t: &[String], mut i: usize, prefix: &[String], out: &mut Vec<Vec<String>>) -> usize {
    let mut segs = prefix.to_vec();
    loop {
        match t.get(i).map(String::as_str) {
            Some("{") => {
                i += 1;
                while i < t.len() && t[i] != "}" {
                    i = path_tree(t, i, &segs, out);
                    // Past a rename (`a as b`) to the next item of the group.
                    let mut depth = 0;
                    while i < t.len() {
                        match t[i].as_str() {
                            "{" => depth += 1,
                            "}" if depth == 0 => break,
                            "}" => depth -= 1,
                            "," if depth == 0 => {
                                i += 1;
                                break;
                            }
                            _ => {}
                        }
                        i += 1;
                    }
                }
                return i + 1;
            }
            Some("*") => {
                out.push(segs);
                return i + 1;
            }
            Some("self") => {
                out.push(segs);
                return i + 1;
            }
            Some(s) if is_ident(s) => {
                segs.push(s.to_string());
                i += 1;
                if t.get(i).map(String::as_str) == Some("::") {
                    i += 1;
                } else {
                    out.push(segs);
                    return i;
                }
            }
            _ => {
                out.push(segs);
                return i;
            }
        }
    }
}

/// What one file says about modules: the paths into the crate it uses (absolute, from the
/// crate root) and the files of modules it declares under `#[cfg(test)]`.
#[derive(Debug, Default, PartialEq)]
struct Scan {
    paths: Vec<Vec<String>>,
    test_modules: Vec<String>,
}

/// Scans the source of the file of module `module` (`[]` for `lib.rs`); `top` are the crate's
/// top-level modules (whose names start paths in `lib.rs`).
fn scan(src: &str, module: &[String], top: &BTreeSet<String>) -> Scan {
    let t = tokens(&strip(src));
    let mut scan = Scan::default();
    // The inline modules the scan is in (`Some(name)`) and the other open braces (`None`).
    let mut braces: Vec<Option<String>> = Vec::new();
    let current = |braces: &[Option<String>]| -> Vec<String> {
        let mut m = module.to_vec();
        m.extend(braces.iter().flatten().cloned());
        m
    };
    let mut i = 0;
    while i < t.len() {
        let prev = if i > 0 { t[i - 1].as_str() } else { "" };
        let next = t.get(i + 1).map(String::as_str);
        match t[i].as_str() {
            "#" if t[i + 1..]
                .starts_with(&["[", "cfg", "(", "test", ")", "]"].map(String::from)) =>
            {
                // Skip the item under `#[cfg(test)]`, up to its `;` or its closing brace.
                i += 7;
                if t.get(i).map(String::as_str) == Some("mod")
                    && t.get(i + 2).map(String::as_str) == Some(";")
                {
                    scan.test_modules.push(t[i + 1].clone());
                }
                let mut depth = 0usize;
                while i < t.len() {
                    match t[i].as_str() {
                        "{" | "(" | "[" => depth += 1,
                        "}" | ")" | "]" => {
                            depth -= 1;
                            if depth == 0 && t[i] == "}" {
                                break;
                            }
                        }
                        ";" if depth == 0 => break,
                        _ => {}
                    }
                    i += 1;
                }
            }
            "mod" if t.get(i + 2).map(String::as_str) == Some("{") => {
                braces.push(Some(t[i + 1].clone()));
                i += 2;
            }
            "{" => braces.push(None),
            "}" => {
                braces.pop();
            }
            "crate" if next == Some("::") && prev != "::" && prev != "$" => {
                i = path_tree(&t, i + 2, &[], &mut scan.paths);
                continue;
            }
            "super" if next == Some("::") && prev != "::" => {
                let mut base = current(&braces);
                base.pop();
                let mut j = i + 2;
                while t.get(j).map(String::as_str) == Some("super")
                    && t.get(j + 1).map(String::as_str) == Some("::")
                {
                    base.pop();
                    j += 2;
                }
                i = path_tree(&t, j, &base, &mut scan.paths);
                continue;
            }
            name if module.is_empty()
                && top.contains(name)
                && next == Some("::")
                && prev != "::" =>
            {
                i = path_tree(&t, i, &[], &mut scan.paths);
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    scan
}

/// The module of a file, from its path under `src/`: `lib.rs` is `[]`, `a.rs` and `a/mod.rs`
/// are `[a]`, `a/b.rs` is `[a, b]`.
fn module_of(rel: &Path) -> Vec<String> {
    let mut parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    let last = parts.pop().unwrap_or_default();
    let stem = last.trim_end_matches(".rs");
    if stem != "mod" && stem != "lib" {
        parts.push(stem.to_string());
    }
    parts
}

fn rs_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rs_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The library's graphs: of top-level modules, and of each folder's modules among themselves
/// (`campaign::runner -> campaign::journal`; a folder's own `mod.rs` is left out of it, since
/// it declares and re-exports its children).
fn library_graphs() -> (Graph, Graph) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rs_files(&src, &mut files);
    let modules: BTreeMap<Vec<String>, PathBuf> = files
        .iter()
        .map(|f| (module_of(f.strip_prefix(&src).unwrap()), f.clone()))
        .collect();
    let top: BTreeSet<String> = modules
        .keys()
        .filter(|m| m.len() == 1)
        .map(|m| m[0].clone())
        .collect();
    let scans: BTreeMap<&Vec<String>, (String, Scan)> = modules
        .iter()
        .map(|(m, f)| {
            let text = std::fs::read_to_string(f).unwrap();
            let rel = f.strip_prefix(&src).unwrap().display().to_string();
            (m, (rel, scan(&text, m, &top)))
        })
        .collect();
    // Files of modules declared under `#[cfg(test)]`, and everything below them.
    let tests_only: Vec<Vec<String>> = scans
        .iter()
        .flat_map(|(m, (_, s))| {
            s.test_modules.iter().map(move |name| {
                let mut child = m.to_vec();
                child.push(name.clone());
                child
            })
        })
        .collect();
    let (mut top_graph, mut folder_graph) = (Graph::default(), Graph::default());
    let name = |m: &[String]| match m.first() {
        None => "lib".to_string(),
        Some(first) => first.clone(),
    };
    for (m, (file, s)) in &scans {
        if tests_only.iter().any(|t| m.starts_with(t)) {
            continue;
        }
        top_graph.nodes.insert(name(m));
        for path in &s.paths {
            // The module the path names: its longest prefix that is a module file.
            let target = (0..=path.len())
                .rev()
                .map(|n| &path[..n])
                .find(|p| modules.contains_key(*p))
                .unwrap_or(&[]);
            let shown = format!("crate::{}", path.join("::"));
            top_graph.add(Edge {
                from: name(m),
                to: name(target),
                file: file.clone(),
                path: shown.clone(),
            });
            if m.len() >= 2 && target.len() >= 2 && m[0] == target[0] && m[1] != target[1] {
                folder_graph.add(Edge {
                    from: m[..2].join("::"),
                    to: target[..2].join("::"),
                    file: file.clone(),
                    path: shown,
                });
            }
        }
    }
    (top_graph, folder_graph)
}

#[test]
fn layers_hold_and_no_module_imports_in_a_circle() {
    let (top, folders) = library_graphs();
    for layer in LAYERS {
        for m in *layer {
            assert!(
                top.nodes.contains(*m),
                "LAYERS names `{m}`, which is no module of the library"
            );
        }
    }
    let mut problems = violations(&top, LAYERS, RULES);
    for circle in folders.circles() {
        problems.push(format!(
            "import circle among {}: {}",
            circle.join(", "),
            folders.circle_edges(&circle)
        ));
    }
    assert!(
        problems.is_empty(),
        "the library's layering is broken:\n{}",
        problems.join("\n")
    );
}

#[test]
fn the_architecture_states_the_layers_and_rules_of_this_test() {
    let doc = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../ARCHITECTURE.md"),
    )
    .unwrap();
    let start = doc
        .find("\n### Layers\n")
        .expect("ARCHITECTURE.md has a \"### Layers\" section");
    let section = &doc[start + 1..];
    let section = &section[..section[1..].find("\n#").map_or(section.len(), |i| i + 1)];
    // `1. `base`, `presets`: what they are.`: the modules of each layer, in order.
    let mut layers: Vec<Vec<&str>> = Vec::new();
    for line in section.lines() {
        let Some((number, rest)) = line.split_once(". ") else {
            continue;
        };
        if number.is_empty() || !number.chars().all(|c| c.is_ascii_digit()) {
            continue;
        }
        assert_eq!(number, (layers.len() + 1).to_string(), "{line}");
        let names = rest.split_once(':').map_or(rest, |(names, _)| names);
        layers.push(names.split('`').skip(1).step_by(2).collect());
    }
    let expected: Vec<Vec<&str>> = LAYERS.iter().map(|l| l.to_vec()).collect();
    assert_eq!(
        layers, expected,
        "ARCHITECTURE.md's \"Layers\" against LAYERS"
    );
    for (rule, _, _) in RULES {
        assert!(
            [".", " ("]
                .iter()
                .any(|end| section.contains(&format!("- {rule}{end}"))),
            "ARCHITECTURE.md's \"Layers\" does not state the rule \"{rule}\""
        );
    }
}

#[test]
fn the_checker_finds_circles_and_broken_rules_in_a_made_up_graph() {
    // Sound: downward imports only.
    let ok = Graph::of(&[
        ("scenario", "plants"),
        ("plants", "base"),
        ("campaign", "scenario"),
    ]);
    let layers: &[&[&str]] = &[&["base"], &["plants"], &["scenario"], &["campaign"]];
    let rules: &[(&str, &[&str], &[&str])] = &[
        ("kinds never import scenario", &["plants"], &["scenario"]),
        (
            "scenario never imports campaign",
            &["scenario"],
            &["campaign"],
        ),
    ];
    assert_eq!(violations(&ok, layers, rules), Vec::<String>::new());

    // A kind that reaches up to the scenario: a circle, a layer broken, a rule broken.
    let up = Graph::of(&[
        ("scenario", "plants"),
        ("plants", "scenario"),
        ("campaign", "scenario"),
    ]);
    let found = violations(&up, layers, rules);
    assert_eq!(found.len(), 3, "{found:#?}");
    assert!(
        found[0].starts_with("import circle among plants, scenario:"),
        "{found:#?}"
    );
    assert!(
        found[1].starts_with("`plants` (layer 1) imports `scenario` (layer 2)"),
        "{found:#?}"
    );
    assert!(
        found[2].starts_with("broken rule \"kinds never import scenario\""),
        "{found:#?}"
    );

    // A longer circle through three modules, and one within a layer (no circle).
    let three = Graph::of(&[("a", "b"), ("b", "c"), ("c", "a"), ("d", "e")]);
    assert_eq!(three.circles(), vec![vec!["a", "b", "c"]]);
    let flat: &[&[&str]] = &[&["a", "b", "c", "d", "e"]];
    let found = violations(&three, flat, &[]);
    assert_eq!(
        found.len(),
        5,
        "a circle and four imports within a layer: {found:#?}"
    );

    // A module in no layer, and a rule against everything.
    let stray = Graph::of(&[("base", "new")]);
    let found = violations(
        &stray,
        &[&["base"]],
        &[("base imports nothing", &["base"], &["*"])],
    );
    assert!(
        found
            .iter()
            .any(|p| p.contains("module `new` is in no layer")),
        "{found:#?}"
    );
    assert!(
        found
            .iter()
            .any(|p| p.contains("broken rule \"base imports nothing\"")),
        "{found:#?}"
    );
}

#[test]
fn the_scan_reads_use_trees_qualified_paths_and_super_and_skips_tests_and_literals() {
    let top: BTreeSet<String> = ["scenario", "sim", "base", "plants", "report"]
        .map(String::from)
        .into();
    let src = r##"
        use crate::{base::{Limits, step_time as t}, sim};
        use super::Spec;
        use super::super::Up;
        pub(crate) fn f() {
            let _ = crate::scenario::load("x", &[]); // crate::report::not_this
            let _ = "crate::report::nor_this";
            let _ = r#"crate::report::nor_that"#;
            let _ = '"'; let _ = crate::plants::KINDS;
            /* crate::report::nor /* nested */ this */
        }
        fn g<'a>(x: &'a str) -> &'a str { x }
        mod inner {
            use super::super::Sibling;
        }
        #[cfg(test)]
        mod tests {
            use crate::report::Page;
        }
        #[cfg(test)]
        mod test_hold;
    "##;
    let module = ["controllers".to_string(), "pid".to_string()];
    let s = scan(src, &module, &top);
    let paths: Vec<String> = s.paths.iter().map(|p| p.join("::")).collect();
    assert_eq!(
        paths,
        [
            "base::Limits",
            "base::step_time",
            "sim",
            "controllers::Spec",
            "Up",
            "scenario::load",
            "plants::KINDS",
            "controllers::Sibling",
        ]
    );
    assert_eq!(s.test_modules, ["test_hold"]);
    // In `lib.rs`, paths that start with a top-level module's name.
    let lib = scan(
        "use scenario::Scenario;\nfn f() { sim::simulate(); }",
        &[],
        &top,
    );
    let paths: Vec<String> = lib.paths.iter().map(|p| p.join("::")).collect();
    assert_eq!(paths, ["scenario::Scenario", "sim::simulate"]);
}
