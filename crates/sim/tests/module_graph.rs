//! The crate's modules depend on each other one way (`world` → subsystems → `bodies`): no import
//! cycle. The graph is read from the source: an edge `a → b` for every `crate::b`, `super::…` or
//! child-module path that module `a` uses outside comments. `cargo test -p tracksim-sim --test
//! module_graph -- --nocapture` prints it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Module path (`track::shoe`) of a source file under `src/`.
fn module_of(rel: &Path) -> String {
    let mut parts: Vec<String> = rel
        .with_extension("")
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    parts.join("::")
}

fn sources(dir: &Path, root: &Path, out: &mut Vec<(String, String)>) {
    for e in std::fs::read_dir(dir).expect("src dir") {
        let p = e.expect("entry").path();
        if p.is_dir() {
            sources(&p, root, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            let text = std::fs::read_to_string(&p).expect("source");
            // Code only: comments (and doc links) are not imports.
            let code: String = text
                .lines()
                .map(|l| l.split("//").next().unwrap_or(""))
                .collect::<Vec<_>>()
                .join("\n");
            out.push((module_of(p.strip_prefix(root).unwrap()), code));
        }
    }
}

/// Identifiers that follow `prefix::` in `code`, including those in a `prefix::{a, b::c}` list.
fn paths_after(code: &str, prefix: &str) -> Vec<String> {
    let mut out = Vec::new();
    let pat = format!("{prefix}::");
    let mut rest = code;
    while let Some(i) = rest.find(&pat) {
        let before = rest[..i].chars().last();
        rest = &rest[i + pat.len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
            continue;
        }
        if let Some(list) = rest.strip_prefix('{') {
            let end = list.find('}').unwrap_or(list.len());
            for item in list[..end].split(',') {
                out.push(item.trim().to_string());
            }
        } else {
            let end = rest
                .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                .unwrap_or(rest.len());
            out.push(rest[..end].to_string());
        }
    }
    out
}

/// The module a path names: the longest known module prefix, or the module that defines the
/// item (through the root's re-exports).
fn resolve(
    base: &str,
    path: &str,
    modules: &BTreeSet<String>,
    items: &BTreeMap<String, String>,
) -> Option<String> {
    let segs: Vec<&str> = path.split("::").filter(|s| !s.is_empty()).collect();
    for n in (1..=segs.len()).rev() {
        let m = if base.is_empty() {
            segs[..n].join("::")
        } else {
            format!("{base}::{}", segs[..n].join("::"))
        };
        if modules.contains(&m) {
            return Some(m);
        }
    }
    if base.is_empty() {
        return segs.first().and_then(|s| items.get(*s).cloned());
    }
    Some(base.to_string())
}

fn graph() -> BTreeMap<String, BTreeSet<String>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&root, &root, &mut files);
    let modules: BTreeSet<String> = files.iter().map(|(m, _)| m.clone()).collect();
    // Root re-exports: `pub use module::{Item, …};` tells where `crate::Item` lives.
    let mut items = BTreeMap::new();
    let lib = &files.iter().find(|(m, _)| m == "lib").expect("lib.rs").1;
    for stmt in lib.split(';') {
        let Some(u) = stmt.trim().strip_prefix("pub use ") else {
            continue;
        };
        let (module, list) = u.split_once("::").unwrap_or((u, ""));
        for item in list.trim_matches(|c| c == '{' || c == '}').split(',') {
            let item = item.trim().rsplit("::").next().unwrap_or("").to_string();
            items.insert(item, module.to_string());
        }
    }
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (m, code) in &files {
        if m == "lib" {
            continue;
        }
        let edges = g.entry(m.clone()).or_default();
        let parent = m.rsplit_once("::").map_or("", |(p, _)| p).to_string();
        for p in paths_after(code, "crate") {
            edges.extend(resolve("", &p, &modules, &items));
        }
        for p in paths_after(code, "super") {
            edges.extend(resolve(&parent, &p, &modules, &items));
        }
        // A parent module naming its children (`shoe::add_pin`, `use side::TrackSide`).
        for child in modules
            .iter()
            .filter(|c| c.rsplit_once("::").is_some_and(|(p, _)| p == m))
        {
            let name = child.rsplit("::").next().unwrap();
            if !paths_after(code, name).is_empty() {
                edges.insert(child.clone());
            }
        }
        edges.remove(m);
        edges.remove("lib");
    }
    g
}

/// A cycle through `start`, if there is one (depth-first).
fn cycle_from(g: &BTreeMap<String, BTreeSet<String>>, start: &str) -> Option<Vec<String>> {
    fn walk(
        g: &BTreeMap<String, BTreeSet<String>>,
        at: &str,
        start: &str,
        path: &mut Vec<String>,
        seen: &mut BTreeSet<String>,
    ) -> bool {
        for next in g.get(at).into_iter().flatten() {
            if next == start {
                path.push(next.clone());
                return true;
            }
            if seen.insert(next.clone()) {
                path.push(next.clone());
                if walk(g, next, start, path, seen) {
                    return true;
                }
                path.pop();
            }
        }
        false
    }
    let mut path = vec![start.to_string()];
    walk(g, start, start, &mut path, &mut BTreeSet::new()).then_some(path)
}

#[test]
fn modules_import_each_other_one_way() {
    let g = graph();
    for (m, to) in &g {
        println!(
            "{m} -> {}",
            to.iter().cloned().collect::<Vec<_>>().join(", ")
        );
    }
    // The graph is not trivially empty: the assembler uses the subsystems.
    assert!(g["world"].contains("station") && g["world"].contains("track"));
    for m in g.keys() {
        if let Some(c) = cycle_from(&g, m) {
            panic!("import cycle: {}", c.join(" -> "));
        }
    }
}

#[test]
fn the_graph_reader_finds_a_cycle() {
    // The checker itself: a two-module cycle is found, a chain is not.
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    g.entry("a".into()).or_default().insert("b".into());
    g.entry("b".into()).or_default().insert("c".into());
    assert!(cycle_from(&g, "a").is_none());
    g.entry("c".into()).or_default().insert("a".into());
    assert_eq!(cycle_from(&g, "a").unwrap(), ["a", "b", "c", "a"]);
}
