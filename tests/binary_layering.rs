//! The binaries' folders have no import circle: in `agent/`, `world/`, `supervisor/`,
//! `floor/` and `bridge/`, every `crate::…`, `super::…` and `self::…` path is followed to
//! the file that defines it, and no two files, nor two entries of one folder (its files
//! and its subfolders taken whole), may reach each other.
//!
//! A folder's `mod.rs` owns what its files share; a file that needs a sibling's item names
//! the sibling. A circle means two ideas lean on each other and neither can be read first.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The binaries, each a folder with its `main.rs`.
const BINARIES: [&str; 5] = ["agent", "world", "supervisor", "floor", "bridge"];

/// A module of one binary: its path below the binary's root (`["bench", "plan"]` for
/// `supervisor/bench/plan.rs`, `["bench"]` for `supervisor/bench/mod.rs`, `[]` for main.rs).
type Module = Vec<String>;

/// The module a source file defines, from its path below the binary's folder.
fn module_of(rel: &Path) -> Module {
    let mut parts: Module = rel
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    let last = parts.pop().expect("a file name");
    match last.as_str() {
        "main.rs" | "mod.rs" => {}
        other => parts.push(other.trim_end_matches(".rs").to_string()),
    }
    parts
}

/// The text that imports: comments dropped, and the file's `#[cfg(test)] mod` on (a file's
/// tests sit at its end and reach into it through `super::*`).
fn code_of(text: &str) -> String {
    let tests = text
        .match_indices("#[cfg(test)]")
        .find(|(i, m)| text[i + m.len()..].trim_start().starts_with("mod "));
    let text = &text[..tests.map_or(text.len(), |(i, _)| i)];
    text.lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .map(|l| l.split(" // ").next().unwrap_or_default())
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every path the code names that starts at `crate`, `super` or `self`, as segments, with
/// `use a::{b, c::d}` groups opened (one level).
fn local_paths(code: &str) -> Vec<Vec<String>> {
    let bytes = code.as_bytes();
    let is_ident = |b: u8| b.is_ascii_alphanumeric() || b == b'_';
    let mut found = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let starts_word = i == 0 || !(is_ident(bytes[i - 1]) || bytes[i - 1] == b':');
        let head = ["crate::", "super::", "self::"]
            .into_iter()
            .find(|h| bytes[i..].starts_with(h.as_bytes()));
        let (Some(head), true) = (head, starts_word) else {
            i += 1;
            continue;
        };
        let mut segs = vec![head.trim_end_matches("::").to_string()];
        let mut j = i + head.len();
        loop {
            let start = j;
            while j < bytes.len() && is_ident(bytes[j]) {
                j += 1;
            }
            if j > start {
                segs.push(code[start..j].to_string());
            }
            let group = if bytes[j..].starts_with(b"::{") {
                Some(j + 3)
            } else if bytes[j..].starts_with(b"{") {
                Some(j + 1)
            } else {
                None
            };
            if let Some(open) = group {
                let close = code[j..].find('}').map_or(bytes.len(), |k| j + k);
                for item in code[open..close].split(',') {
                    let mut item_segs = segs.clone();
                    item_segs.extend(
                        item.trim()
                            .split("::")
                            .map(|s| s.trim().to_string())
                            .filter(|s| !s.is_empty() && s != "self" && !s.starts_with('{')),
                    );
                    found.push(item_segs);
                }
                j = close;
                break;
            }
            if bytes[j..].starts_with(b"::") {
                j += 2;
                continue;
            }
            found.push(segs);
            break;
        }
        i = j.max(i + 1);
    }
    found
}

/// The code with each path through a module it declares (`mod x;` … `x::f()`) spelled from
/// `self` (`self::x::f()`), so that a parent's use of its own children is seen too.
fn with_children_named(code: &str) -> String {
    let children: Vec<&str> = code
        .lines()
        .filter_map(|l| {
            let l = l.trim().trim_start_matches("pub ");
            l.strip_prefix("mod ")?.strip_suffix(';')
        })
        .collect();
    let is_ident = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == ':';
    let mut out = String::with_capacity(code.len());
    let mut rest = code;
    'scan: while !rest.is_empty() {
        let before = out.chars().next_back();
        if !before.is_some_and(is_ident) {
            for child in &children {
                if rest.starts_with(child) && rest[child.len()..].starts_with("::") {
                    out.push_str("self::");
                    out.push_str(child);
                    rest = &rest[child.len()..];
                    continue 'scan;
                }
            }
        }
        let c = rest.chars().next().expect("not empty");
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    out
}

/// The file a path from module `from` lands in: the longest known module it starts with.
fn resolve(from: &Module, path: &[String], known: &BTreeSet<Module>) -> Option<Module> {
    let mut abs: Module = Vec::new();
    let mut rest = path;
    match path.first().map(String::as_str) {
        Some("crate") => rest = &path[1..],
        Some("self") => {
            abs = from.clone();
            rest = &path[1..];
        }
        Some("super") => {
            abs = from.clone();
            while rest.first().map(String::as_str) == Some("super") {
                abs.pop()?;
                rest = &rest[1..];
            }
        }
        _ => return None,
    }
    abs.extend(rest.iter().cloned());
    (0..=abs.len())
        .rev()
        .map(|n| abs[..n].to_vec())
        .find(|m| known.contains(m))
}

/// Which file imports which, for one binary given as (path below its folder, text).
fn file_graph(files: &[(PathBuf, String)]) -> BTreeMap<Module, BTreeSet<Module>> {
    let known: BTreeSet<Module> = files.iter().map(|(p, _)| module_of(p)).collect();
    let mut graph = BTreeMap::new();
    for (path, text) in files {
        let from = module_of(path);
        let to: BTreeSet<Module> = local_paths(&with_children_named(&code_of(text)))
            .iter()
            .filter_map(|p| resolve(&from, p, &known))
            .filter(|m| *m != from)
            .collect();
        graph.insert(from, to);
    }
    graph
}

/// The circles of a graph: each strongly connected set of two or more nodes, sorted.
fn circles<N: Ord + Clone>(graph: &BTreeMap<N, BTreeSet<N>>) -> Vec<Vec<N>> {
    let reach = |start: &N| {
        let mut seen = BTreeSet::new();
        let mut stack = vec![start.clone()];
        while let Some(n) = stack.pop() {
            for next in graph.get(&n).into_iter().flatten() {
                if seen.insert(next.clone()) {
                    stack.push(next.clone());
                }
            }
        }
        seen
    };
    let reached: BTreeMap<N, BTreeSet<N>> = graph.keys().map(|n| (n.clone(), reach(n))).collect();
    let mut out: Vec<Vec<N>> = Vec::new();
    for n in graph.keys() {
        let set: Vec<N> = graph
            .keys()
            .filter(|m| *m == n || (reached[n].contains(*m) && reached[*m].contains(n)))
            .cloned()
            .collect();
        if set.len() > 1 && !out.contains(&set) {
            out.push(set);
        }
    }
    out
}

/// For every folder of a binary, the graph among its entries: the folder's own files are
/// entries (`mod.rs` and `main.rs` included), and each subfolder is one entry for all the
/// files below it.
fn folder_graphs(
    graph: &BTreeMap<Module, BTreeSet<Module>>,
    files: &[(PathBuf, String)],
) -> BTreeMap<Module, BTreeMap<String, BTreeSet<String>>> {
    // A module's folder: its own path for a mod.rs/main.rs, else its parent's.
    let folder_of: BTreeMap<Module, Module> = files
        .iter()
        .map(|(p, _)| {
            let m = module_of(p);
            let f: Module = p
                .parent()
                .into_iter()
                .flat_map(|d| d.iter())
                .map(|s| s.to_string_lossy().into_owned())
                .collect();
            (m, f)
        })
        .collect();
    // The entry of folder `f` that module `m` sits under, if it does.
    let entry = |f: &Module, m: &Module| -> Option<String> {
        let mf = &folder_of[m];
        if mf == f {
            let own = if f.is_empty() { "main.rs" } else { "mod.rs" };
            return Some(m.last().filter(|_| m != f).cloned().unwrap_or(own.into()));
        }
        (mf.len() > f.len() && mf.starts_with(f)).then(|| format!("{}/", mf[f.len()]))
    };
    let mut out: BTreeMap<Module, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
    for f in folder_of.values().collect::<BTreeSet<_>>() {
        let g = out.entry(f.clone()).or_default();
        for (from, tos) in graph {
            let Some(a) = entry(f, from) else { continue };
            let row = g.entry(a.clone()).or_default();
            for b in tos.iter().filter_map(|to| entry(f, to)) {
                if b != a {
                    row.insert(b);
                }
            }
        }
    }
    out
}

/// Every circle in one binary's files, in words.
fn binary_circles(name: &str, files: &[(PathBuf, String)]) -> Vec<String> {
    let graph = file_graph(files);
    let mut found: Vec<String> = circles(&graph)
        .into_iter()
        .map(|c| {
            let names: Vec<String> = c
                .iter()
                .map(|m| match m.is_empty() {
                    true => format!("{name}/main.rs"),
                    false => format!("{name}::{}", m.join("::")),
                })
                .collect();
            format!("files import each other: {}", names.join(", "))
        })
        .collect();
    for (folder, g) in folder_graphs(&graph, files) {
        for c in circles(&g) {
            found.push(format!(
                "entries of {name}/{} import each other: {}",
                folder.join("/"),
                c.join(", ")
            ));
        }
    }
    found
}

/// Every `.rs` file below `dir`, as (path below `dir`, text).
fn sources(dir: &Path) -> Vec<(PathBuf, String)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display())) {
            let p = e.expect("a directory entry").path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let text = std::fs::read_to_string(&p).expect("a source file");
                out.push((p.strip_prefix(dir).expect("below dir").to_path_buf(), text));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn no_binary_folder_has_an_import_circle() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut found = Vec::new();
    for bin in BINARIES {
        let files = sources(&root.join(bin));
        assert!(
            files.iter().any(|(p, _)| p == Path::new("main.rs")),
            "{bin}/main.rs missing"
        );
        found.extend(binary_circles(bin, &files));
    }
    assert!(found.is_empty(), "import circles:\n{}", found.join("\n"));
}

#[test]
fn a_circle_added_between_two_files_is_found() {
    let files = |b_text: &str| {
        vec![
            (PathBuf::from("main.rs"), "mod a;\nmod b;\n".to_string()),
            (PathBuf::from("a.rs"), "use crate::b::Thing;\n".to_string()),
            (PathBuf::from("b.rs"), b_text.to_string()),
        ]
    };
    assert!(binary_circles("x", &files("pub struct Thing;\n")).is_empty());
    let found = binary_circles(
        "x",
        &files("// crate::a::Other in a comment\nuse crate::a::Other;\n"),
    );
    assert!(found.iter().any(|c| c.contains("x::a, x::b")), "{found:?}");
}

#[test]
fn a_folder_whose_parent_and_child_lean_on_each_other_is_found() {
    let files = |child: &str| {
        vec![
            (
                PathBuf::from("main.rs"),
                "mod run;\nfn main() { run::launch::go() }\n".to_string(),
            ),
            (
                PathBuf::from("run/mod.rs"),
                "pub mod launch;\npub mod agents;\npub struct Options;\n".to_string(),
            ),
            (
                PathBuf::from("run/launch.rs"),
                "use super::{agents::spawn, Options};\n".to_string(),
            ),
            (PathBuf::from("run/agents.rs"), child.to_string()),
        ]
    };
    assert!(binary_circles("x", &files("use super::Options;\n")).is_empty());
    let found = binary_circles("x", &files("use super::launch::go;\n"));
    assert!(
        found
            .iter()
            .any(|c| c.contains("x::run::agents, x::run::launch")),
        "{found:?}"
    );
}

#[test]
fn two_folders_that_lean_on_each_other_are_found() {
    let files = vec![
        (
            PathBuf::from("main.rs"),
            "mod bench;\nmod cli;\n".to_string(),
        ),
        (
            PathBuf::from("cli/mod.rs"),
            "use crate::bench::hosts::T;\n".to_string(),
        ),
        (
            PathBuf::from("bench/mod.rs"),
            "pub mod hosts;\npub mod command;\n".to_string(),
        ),
        (
            PathBuf::from("bench/hosts.rs"),
            "pub enum T {}\n".to_string(),
        ),
        (
            PathBuf::from("bench/command.rs"),
            "use crate::cli::Args;\n".to_string(),
        ),
    ];
    let found = binary_circles("x", &files);
    assert_eq!(found, ["entries of x/ import each other: bench/, cli/"]);
}
