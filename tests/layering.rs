//! The library's layers, as its lib.rs states them, hold in the code: every `crate::…`,
//! `super::…`, `self::…` and `swarm_agent::…` path in src/ and swarm-agent/src/ is read,
//! and the test fails on an import of a folder listed below the importer in lib.rs's layer
//! list, or on a cycle among the files (and subfolders) of any one folder.
//!
//! What counts as an import: a path in code (not in a comment) naming a module of the same
//! crate. A path into the importer's own ancestors (a child using its folder's `mod.rs`
//! items) is no edge: the folder owns what its files share. Test-only code (after a
//! `#[cfg(test)]` line, and `*_tests.rs` files) is left out: a test may use a layer above.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Imports known to close a cycle, left out of the check until they are removed: (crate,
/// importer, imported). Each must still exist (the test says when one can go). None now: the
/// recording's tee into the live view (`run::mcap::LiveTee`) is a trait of the recording's.
const KNOWN_BACK_EDGES: &[(&str, &str, &str)] = &[];

/// One crate's source tree: its layer order and every module's file.
struct Tree {
    /// The crate's name in messages.
    name: &'static str,
    /// The top-level modules in the order lib.rs lists them (`//! - [`name`]: …`).
    layers: Vec<String>,
    /// Every module path (`["transport", "iox"]`) with the file that holds it.
    modules: BTreeMap<Vec<String>, PathBuf>,
}

/// The layer list of a lib.rs: its `//! - [`name`]` lines, in order.
fn layers(lib: &str) -> Vec<String> {
    lib.lines()
        .filter_map(|l| l.strip_prefix("//! - [`"))
        .filter_map(|l| l.split_once("`]").map(|(name, _)| name.to_string()))
        .collect()
}

/// Every `.rs` file under `dir` with its module path.
fn walk(dir: &Path, prefix: &[String], out: &mut BTreeMap<Vec<String>, PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        let stem = path.file_stem().unwrap().to_string_lossy().to_string();
        if path.is_dir() {
            let mut p = prefix.to_vec();
            p.push(stem);
            walk(&path, &p, out);
        } else if path.extension().is_some_and(|e| e == "rs") && !stem.ends_with("_tests") {
            let mut p = prefix.to_vec();
            if stem != "mod" && stem != "lib" {
                p.push(stem);
            }
            out.insert(p, path);
        }
    }
}

fn tree(name: &'static str, src: &str) -> Tree {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join(src);
    let mut modules = BTreeMap::new();
    walk(&src, &[], &mut modules);
    let layers = layers(&std::fs::read_to_string(src.join("lib.rs")).unwrap());
    assert!(layers.len() >= 3, "{name}: lib.rs lists its layers");
    Tree {
        name,
        layers,
        modules,
    }
}

/// The code of a file without comments and test-only code.
fn code(text: &str) -> String {
    let mut out = String::new();
    for line in text.lines() {
        let trimmed = line.trim_start();
        if trimmed.starts_with("#[cfg(test)]") {
            break;
        }
        if trimmed.starts_with("//") {
            continue;
        }
        out.push_str(line.split(" // ").next().unwrap());
        out.push('\n');
    }
    out
}

/// Every module path a file's code names, resolved from the file's own module `at`: the
/// path's segments after `crate::`/`swarm_agent::` (or `super::`/`self::` applied to `at`),
/// each brace group of a `use` taken one level deep.
fn named_paths(code: &str, at: &[String], own_crate: bool) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let bytes: Vec<char> = code.chars().collect();
    let mut i = 0;
    while i < bytes.len() {
        let before_ok = i == 0 || !(ident(bytes[i - 1]) || bytes[i - 1] == ':');
        let rest: String = bytes[i..bytes.len().min(i + 40)].iter().collect();
        let (start, base): (usize, Vec<String>) = if before_ok && rest.starts_with("crate::") {
            (7, Vec::new())
        } else if before_ok && !own_crate && rest.starts_with("swarm_agent::") {
            (13, Vec::new())
        } else if before_ok && rest.starts_with("super::") {
            // Each `super` is the module's parent (a folder's mod.rs: the folder's parent).
            let mut base = at.to_vec();
            let mut j = i;
            while bytes[j..].iter().take(7).collect::<String>() == "super::" {
                j += 7;
                base.pop();
            }
            (j - i, base)
        } else if before_ok && rest.starts_with("self::") {
            (6, at.to_vec())
        } else {
            i += 1;
            continue;
        };
        i += start;
        // Read `a::b::{c, d::e}` one brace level deep.
        let mut path = base.clone();
        let mut seg = String::new();
        while i < bytes.len() && (ident(bytes[i]) || bytes[i] == ':') {
            if bytes[i] == ':' {
                if !seg.is_empty() {
                    path.push(std::mem::take(&mut seg));
                }
            } else {
                seg.push(bytes[i]);
            }
            i += 1;
        }
        if !seg.is_empty() {
            path.push(seg);
        }
        if i < bytes.len() && bytes[i] == '{' {
            let end = bytes[i..]
                .iter()
                .position(|&c| c == '}')
                .map_or(bytes.len(), |p| i + p);
            let group: String = bytes[i + 1..end].iter().collect();
            for item in group.split(',') {
                let mut p = path.clone();
                p.extend(
                    item.split("::")
                        .map(|s| s.trim().trim_start_matches('{').to_string())
                        .filter(|s| !s.is_empty() && s.chars().all(ident)),
                );
                out.push(p);
            }
            i = end;
        } else {
            out.push(path);
        }
    }
    out
}

/// The longest prefix of `path` that is a module of the tree (a layer counts as one even
/// when another crate holds it, as a re-export).
fn module_of(tree: &Tree, path: &[String]) -> Vec<String> {
    for len in (1..=path.len()).rev() {
        if tree.modules.contains_key(&path[..len]) {
            return path[..len].to_vec();
        }
    }
    match path.first() {
        Some(top) if tree.layers.contains(top) => vec![top.clone()],
        _ => Vec::new(),
    }
}

/// Every import edge (from module, to module) of the tree.
fn edges(tree: &Tree, own_crate: bool) -> BTreeSet<(Vec<String>, Vec<String>)> {
    let mut out = BTreeSet::new();
    for (at, file) in &tree.modules {
        let text = code(&std::fs::read_to_string(file).unwrap());
        for path in named_paths(&text, at, own_crate) {
            let to = module_of(tree, &path);
            if !to.is_empty() && !at.starts_with(&to) {
                out.insert((at.clone(), to));
            }
        }
    }
    out
}

/// What is wrong with the tree's imports, one line each.
fn violations(tree: &Tree, edges: &BTreeSet<(Vec<String>, Vec<String>)>) -> Vec<String> {
    let mut bad = Vec::new();
    // Between layers: only upwards in lib.rs's list.
    for (from, to) in edges {
        let (Some(a), Some(b)) = (from.first(), to.first()) else {
            continue;
        };
        if a == b {
            continue;
        }
        let rank = |m: &String| tree.layers.iter().position(|l| l == m);
        match (rank(a), rank(b)) {
            (Some(ra), Some(rb)) if rb < ra => {}
            (Some(_), Some(_)) => bad.push(format!(
                "{}: {} imports {}, which lib.rs lists below it",
                tree.name,
                from.join("::"),
                to.join("::")
            )),
            _ => bad.push(format!(
                "{}: {} imports {}: a folder lib.rs does not list",
                tree.name,
                from.join("::"),
                to.join("::")
            )),
        }
    }
    // Inside each folder: the graph of its children (files and subfolders) has no cycle.
    let mut graphs: BTreeMap<Vec<String>, BTreeSet<(String, String)>> = BTreeMap::new();
    for (from, to) in edges {
        let common = from.iter().zip(to).take_while(|(a, b)| a == b).count();
        if common == 0 || common >= to.len() || common >= from.len() {
            continue;
        }
        graphs
            .entry(from[..common].to_vec())
            .or_default()
            .insert((from[common].clone(), to[common].clone()));
    }
    for (folder, graph) in &graphs {
        if let Some(cycle) = cycle(graph) {
            bad.push(format!(
                "{}: import cycle in {}/: {}",
                tree.name,
                folder.join("/"),
                cycle.join(" -> ")
            ));
        }
    }
    bad
}

/// One cycle of a directed graph, if it has any.
fn cycle(graph: &BTreeSet<(String, String)>) -> Option<Vec<String>> {
    fn visit(
        node: &str,
        graph: &BTreeSet<(String, String)>,
        stack: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(pos) = stack.iter().position(|n| n == node) {
            let mut c = stack[pos..].to_vec();
            c.push(node.to_string());
            return Some(c);
        }
        if done.contains(node) {
            return None;
        }
        stack.push(node.to_string());
        for (_, next) in graph.iter().filter(|(from, _)| from == node) {
            if let Some(c) = visit(next, graph, stack, done) {
                return Some(c);
            }
        }
        stack.pop();
        done.insert(node.to_string());
        None
    }
    let mut done = BTreeSet::new();
    for (from, _) in graph {
        if let Some(c) = visit(from, graph, &mut Vec::new(), &mut done) {
            return Some(c);
        }
    }
    None
}

/// `a::b` as a module path.
fn path(text: &str) -> Vec<String> {
    text.split("::").map(str::to_string).collect()
}

#[test]
fn the_library_imports_only_upwards_and_no_folder_has_a_cycle() {
    let mut bad = Vec::new();
    for (tree, own) in [
        (tree("swarm-agent", "swarm-agent/src"), true),
        (tree("swarm", "src"), false),
    ] {
        let mut edges = edges(&tree, own);
        for (name, from, to) in KNOWN_BACK_EDGES.iter().filter(|k| k.0 == tree.name) {
            let edge = (path(from), path(to));
            if !edges.remove(&edge) {
                bad.push(format!(
                    "{name}: {from} no longer imports {to}: remove it from KNOWN_BACK_EDGES"
                ));
            }
        }
        assert!(
            edges.len() > 20,
            "{}: the walk found the imports ({} edges)",
            tree.name,
            edges.len()
        );
        bad.extend(violations(&tree, &edges));
    }
    assert!(bad.is_empty(), "layering broken:\n{}", bad.join("\n"));
}

/// The walk itself: a back-edge and a cycle in a made-up tree are found.
#[test]
fn a_back_edge_and_a_cycle_are_found() {
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let mut modules = BTreeMap::new();
    for m in [&["a"][..], &["a", "x"], &["a", "y"], &["b"]] {
        modules.insert(s(m), PathBuf::new());
    }
    let tree = Tree {
        name: "made-up",
        layers: s(&["a", "b"]),
        modules,
    };
    let text = "use crate::b::Thing;\nfn f() { super::y::g(); }\n// crate::b in a comment\n";
    let paths = named_paths(&code(text), &s(&["a", "x"]), true);
    assert_eq!(paths, vec![s(&["b", "Thing"]), s(&["a", "y", "g"])]);
    let mut edges = BTreeSet::new();
    edges.insert((s(&["a", "x"]), s(&["b"])));
    edges.insert((s(&["a", "x"]), s(&["a", "y"])));
    edges.insert((s(&["a", "y"]), s(&["a", "x"])));
    let bad = violations(&tree, &edges);
    assert_eq!(bad.len(), 2, "{bad:?}");
    assert!(bad[0].contains("a::x imports b"), "{bad:?}");
    assert!(bad[1].contains("cycle in a/"), "{bad:?}");
}
