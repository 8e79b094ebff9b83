//! The crate's layout, as the crate docs describe it: no import cycle
//! between modules, a core (grid, plan, sim) that knows nothing of the wire
//! or of HTTP, and source files short enough to read, or saying why not.
//!
//! The oracle reads the sources themselves: every `use` tree and every
//! `crate::` / `super::` path, resolved to the modules the files define.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Longest source file without a stated reason, lines.
const MAX_LINES: usize = 500;
/// How a long file's header states its reason.
const LONG_REASON: &str = "//! Long because";

fn sources() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }
    let mut out = Vec::new();
    walk(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"), &mut out);
    out.sort();
    out
}

/// The module path of a library file (`src/plan/jps.rs` → `["plan", "jps"]`);
/// `None` for the binary.
fn module_of(path: &Path) -> Option<Vec<String>> {
    let rel = path
        .strip_prefix(Path::new(env!("CARGO_MANIFEST_DIR")).join("src"))
        .unwrap();
    let mut parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    match parts.last().map(String::as_str) {
        Some("main") if parts.len() == 1 => return None,
        Some("lib") if parts.len() == 1 => return Some(Vec::new()),
        Some("mod") => {
            parts.pop();
        }
        _ => {}
    }
    Some(parts)
}

/// The text of a file without its `#[cfg(test)]` module (tests may reach
/// anywhere) and without comments.
fn code_of(text: &str) -> String {
    let text = match text.find("#[cfg(test)]\nmod tests") {
        Some(i) => &text[..i],
        None => text,
    };
    text.lines()
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Expands a `use` tree (`super::{a, b::{c, d}}`) into its paths.
fn expand(tree: &str) -> Vec<String> {
    let tree: String = tree.chars().filter(|c| !c.is_whitespace()).collect();
    let Some(open) = tree.find('{') else {
        return vec![tree];
    };
    let prefix = &tree[..open];
    let inner = &tree[open + 1..tree.rfind('}').expect("balanced use tree")];
    let (mut parts, mut depth, mut start) = (Vec::new(), 0, 0);
    for (i, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(&inner[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push(&inner[start..]);
    parts
        .into_iter()
        .filter(|p| !p.is_empty())
        .flat_map(|p| expand(&format!("{prefix}{p}")))
        .collect()
}

/// Every path the code names that starts at `crate`, `super` or `self`.
fn paths_in(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    // `use` trees, which may span lines and braces.
    let mut rest = code;
    while let Some(i) = rest.find("use ") {
        let before = rest[..i].chars().last();
        rest = &rest[i + 4..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let Some(end) = rest.find(';') else { break };
        let tree = &rest[..end];
        if tree.starts_with("crate::") || tree.starts_with("super::") || tree.starts_with("self::")
        {
            out.extend(expand(tree));
        }
        rest = &rest[end..];
    }
    // Paths written out in the code.
    let bytes = code.as_bytes();
    for root in ["crate::", "super::"] {
        let mut from = 0;
        while let Some(i) = code[from..].find(root) {
            let at = from + i;
            from = at + root.len();
            if at > 0 && (bytes[at - 1].is_ascii_alphanumeric() || bytes[at - 1] == b'_') {
                continue;
            }
            let end = code[at..]
                .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                .map_or(code.len(), |e| at + e);
            let path = code[at..end].trim_end_matches(':');
            if path.contains("::") {
                out.push(path.to_string());
            }
        }
    }
    out
}

/// The module a path names, as the longest prefix that is a module.
fn resolve(from: &[String], path: &str, modules: &BTreeSet<Vec<String>>) -> Option<Vec<String>> {
    let mut segs: Vec<&str> = path.split("::").collect();
    let mut base: Vec<String> = match segs.first() {
        Some(&"crate") => Vec::new(),
        Some(&"self") => from.to_vec(),
        Some(&"super") => from.to_vec(),
        _ => return None,
    };
    // Leading `super`s climb one module each.
    while segs.first() == Some(&"super") {
        base.pop();
        segs.remove(0);
    }
    if matches!(segs.first(), Some(&"crate") | Some(&"self")) {
        segs.remove(0);
    }
    let mut best = base.clone();
    for s in segs {
        let mut next = best.clone();
        next.push(s.to_string());
        if modules.contains(&next) {
            best = next;
        } else {
            break;
        }
    }
    Some(best)
}

struct Crate {
    modules: BTreeSet<Vec<String>>,
    /// Module → the modules it names.
    uses: BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
    code: BTreeMap<Vec<String>, String>,
}

fn read_crate() -> Crate {
    let files: Vec<(Vec<String>, String)> = sources()
        .iter()
        .filter_map(|p| Some((module_of(p)?, std::fs::read_to_string(p).unwrap())))
        .collect();
    let modules: BTreeSet<Vec<String>> = files.iter().map(|(m, _)| m.clone()).collect();
    let mut uses = BTreeMap::new();
    let mut code = BTreeMap::new();
    for (m, text) in &files {
        let c = code_of(text);
        let named: BTreeSet<Vec<String>> = paths_in(&c)
            .iter()
            .filter_map(|p| resolve(m, p, &modules))
            .filter(|t| t != m)
            .collect();
        uses.insert(m.clone(), named);
        code.insert(m.clone(), c);
    }
    Crate {
        modules,
        uses,
        code,
    }
}

type Graph = BTreeMap<Vec<String>, BTreeSet<Vec<String>>>;

/// A cycle of the graph, if it has one (depth-first search for a back edge).
fn find_cycle(edges: &Graph) -> Option<Vec<Vec<String>>> {
    fn visit(
        node: &Vec<String>,
        edges: &Graph,
        state: &mut BTreeMap<Vec<String>, u8>,
        stack: &mut Vec<Vec<String>>,
    ) -> Option<Vec<Vec<String>>> {
        state.insert(node.clone(), 1);
        stack.push(node.clone());
        for next in edges.get(node).into_iter().flatten() {
            match state.get(next) {
                Some(1) => {
                    let at = stack.iter().position(|n| n == next).unwrap();
                    let mut cycle = stack[at..].to_vec();
                    cycle.push(next.clone());
                    return Some(cycle);
                }
                Some(_) => {}
                None => {
                    if let Some(c) = visit(next, edges, state, stack) {
                        return Some(c);
                    }
                }
            }
        }
        stack.pop();
        state.insert(node.clone(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for node in edges.keys() {
        if !state.contains_key(node) {
            if let Some(c) = visit(node, edges, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

#[test]
fn no_import_cycle_between_modules() {
    let krate = read_crate();
    // Lift every dependency to the two siblings under the modules' common
    // parent (a child using its parent, or the other way, is not a cycle).
    let mut edges = Graph::new();
    for (from, targets) in &krate.uses {
        for to in targets {
            let common = from.iter().zip(to).take_while(|(a, b)| a == b).count();
            if common == from.len() || common == to.len() {
                continue;
            }
            let a = from[..=common].to_vec();
            let b = to[..=common].to_vec();
            edges.entry(a).or_default().insert(b);
        }
    }
    if let Some(cycle) = find_cycle(&edges) {
        let names: Vec<String> = cycle.iter().map(|m| m.join("::")).collect();
        panic!("import cycle: {}", names.join(" → "));
    }
    // The oracle sees the dependencies it should: a sample it must find.
    let plan_of_sim = edges
        .get(&vec!["sim".to_string()])
        .is_some_and(|t| t.contains(&vec!["plan".to_string()]));
    assert!(plan_of_sim, "sim uses plan: {edges:?}");
    let session_of_api = krate.uses[&vec!["api".to_string(), "sessions".to_string()]]
        .contains(&vec!["wire".to_string(), "session".to_string()]);
    assert!(session_of_api, "api::sessions uses wire::session");
    assert!(krate.modules.len() > 40, "{} modules", krate.modules.len());
}

#[test]
fn the_core_knows_nothing_of_the_wire_or_of_http() {
    let krate = read_crate();
    let core = ["grid", "plan", "sim"];
    let outer = ["wire", "api", "suite", "scen", "tables"];
    let forbidden = [
        "serde_json",
        "serde_path_to_error",
        "deserialize_with",
        "axum",
        "hyper",
        "tokio",
        "pointer",
    ];
    for (m, targets) in &krate.uses {
        if !m.first().is_some_and(|top| core.contains(&top.as_str())) {
            continue;
        }
        for t in targets {
            assert!(
                !t.first().is_some_and(|top| outer.contains(&top.as_str())),
                "{} uses {}",
                m.join("::"),
                t.join("::")
            );
        }
        let code = &krate.code[m];
        for word in forbidden {
            assert!(
                !code.contains(word),
                "{} mentions `{word}` outside comments and tests",
                m.join("::")
            );
        }
    }
}

#[test]
fn source_files_are_short_or_say_why_not() {
    let mut long = Vec::new();
    for path in sources() {
        let text = std::fs::read_to_string(&path).unwrap();
        let lines = text.lines().count();
        let header: Vec<&str> = text.lines().take_while(|l| l.starts_with("//!")).collect();
        if lines > MAX_LINES && !header.iter().any(|l| l.starts_with(LONG_REASON)) {
            long.push(format!("{} ({lines} lines)", path.display()));
        }
    }
    assert!(
        long.is_empty(),
        "over {MAX_LINES} lines without `{LONG_REASON} …` in the header: {long:?}"
    );
}

#[test]
fn the_oracle_reads_use_trees_and_paths() {
    assert_eq!(
        expand("super::{a, b::{C, d}, e::F}"),
        ["super::a", "super::b::C", "super::b::d", "super::e::F"]
    );
    let modules: BTreeSet<Vec<String>> =
        [vec![], vec!["sim".into()], vec!["sim".into(), "dwa".into()]]
            .into_iter()
            .collect();
    let from = vec!["sim".to_string(), "engine".to_string()];
    assert_eq!(
        resolve(&from, "super::dwa::Dwa", &modules),
        Some(vec!["sim".to_string(), "dwa".to_string()])
    );
    assert_eq!(
        resolve(&from, "super::Simulation", &modules),
        Some(vec!["sim".to_string()])
    );
    assert_eq!(
        paths_in("let x = crate::grid::los::centre(c); use super::{a, b};"),
        ["super::a", "super::b", "crate::grid::los::centre"]
    );
    let m = |s: &str| vec![s.to_string()];
    let mut g = Graph::new();
    g.entry(m("a")).or_default().insert(m("b"));
    g.entry(m("b")).or_default().insert(m("c"));
    assert_eq!(find_cycle(&g), None);
    g.entry(m("c")).or_default().insert(m("a"));
    assert_eq!(find_cycle(&g), Some(vec![m("a"), m("b"), m("c"), m("a")]));
}
