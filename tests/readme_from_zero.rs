//! README.md's "Write a controller from zero" works as written: its snippets are read from
//! the README (the section's fenced blocks, in order) and run. The Rust one: `cargo new`, the
//! one `cargo add` of swarm-agent, the README's `src/main.rs` and config, `cargo build
//! --release` (offline, with this repository's Cargo.lock, into the persistent
//! `target/from-zero`, so only the first run is a cold build), then `supervisor run` on the
//! config: converged, exit 0. The Python one: the README's controller and `[agent]` table
//! through `python/.venv` (skipped, saying so, without the venv unless
//! `SWARM_REQUIRE_PYTHON` is set).
//!
//! The project lives in a scratch directory beside a link `swarm` to this repository, as the
//! README's paths (`../swarm/...`) expect.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::Sandbox;

const HEADING: &str = "### Write a controller from zero";

/// The section's fenced blocks, in order, as (info string, text).
fn snippets() -> Vec<(String, String)> {
    let readme = std::fs::read_to_string(repo().join("README.md")).unwrap();
    let start = readme
        .find(HEADING)
        .expect("README has the from-zero section");
    let section = &readme[start + HEADING.len()..];
    // Up to the next heading of the tour or of the README.
    let end = ["\n## ", "\n### "]
        .iter()
        .filter_map(|h| section.find(h))
        .min()
        .unwrap_or(section.len());
    let section = &section[..end];
    let mut out = Vec::new();
    let mut lines = section.lines();
    while let Some(line) = lines.next() {
        if let Some(info) = line.strip_prefix("```") {
            let mut text = String::new();
            for body in lines.by_ref() {
                if body.starts_with("```") {
                    break;
                }
                text.push_str(body);
                text.push('\n');
            }
            out.push((info.trim().to_string(), text));
        }
    }
    out
}

/// The blocks with info string `kind`, in order.
fn blocks(kind: &str) -> Vec<String> {
    snippets()
        .into_iter()
        .filter(|(info, _)| info == kind)
        .map(|(_, text)| text)
        .collect()
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A directory holding a link `swarm` to this repository; removed on drop.
struct Beside(PathBuf);

impl Beside {
    fn new(tag: &str) -> Self {
        let dir =
            std::env::temp_dir().join(format!("swarm-from-zero-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::os::unix::fs::symlink(repo(), dir.join("swarm")).unwrap();
        Self(dir)
    }
}

impl Drop for Beside {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs a README `sh` block in `dir` (offline: the crates are in the registry cache).
fn sh(dir: &Path, script: &str) {
    let out = Command::new("sh")
        .arg("-ec")
        .arg(script)
        .current_dir(dir)
        .env("CARGO_NET_OFFLINE", "true")
        .env_remove("CARGO_TARGET_DIR")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{script}\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The README's `supervisor run CONFIG` line of a `sh` block: the config's name.
fn run_line(block: &str) -> String {
    let (_, config) = block
        .trim()
        .rsplit_once("../swarm/target/release/supervisor run ")
        .expect("the block ends with a supervisor run");
    config.trim().to_string()
}

/// Runs `config` in `dir` through the real supervisor with the test's own namespace: it
/// must converge.
fn converges(tag: &str, config: &Path) {
    let mut sb = Sandbox::new(tag);
    let done = sb.run(&["run", config.to_str().unwrap()]);
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    assert!(done.stdout.contains("converged"), "{}", done.stdout);
    assert_eq!(sb.report()["outcome"]["verdict"], "converged");
    sb.assert_clean();
}

#[test]
fn the_readme_rust_controller_builds_on_swarm_agent_alone_and_converges() {
    let (sh_blocks, rust, toml) = (blocks("sh"), blocks("rust"), blocks("toml"));
    assert_eq!(
        (rust.len(), sh_blocks.len()),
        (1, 3),
        "the section's blocks"
    );
    let beside = Beside::new("rust");
    sh(&beside.0, &sh_blocks[0]);
    let project = beside.0.join("my-controller");
    let manifest = std::fs::read_to_string(project.join("Cargo.toml")).unwrap();
    assert!(manifest.contains("swarm-agent"), "{manifest}");
    // The same versions as this repository's build, and a target dir that outlives the test.
    std::fs::copy(repo().join("Cargo.lock"), project.join("Cargo.lock")).unwrap();
    let target = repo().join("target/from-zero");
    std::fs::create_dir_all(&target).unwrap();
    std::os::unix::fs::symlink(&target, project.join("target")).unwrap();
    std::fs::write(project.join("src/main.rs"), &rust[0]).unwrap();
    let config = project.join("my-controller.toml");
    std::fs::write(&config, &toml[0]).unwrap();
    assert_eq!(run_line(&sh_blocks[1]), "my-controller.toml");
    let build = sh_blocks[1].split(" && ").next().unwrap();
    sh(&project, build);
    // The binary depends on nothing of the runtime: its crates are swarm-agent's.
    let tree = Command::new("cargo")
        .args(["tree", "--offline", "-e", "normal", "--prefix", "none"])
        .current_dir(&project)
        .output()
        .unwrap();
    let tree = String::from_utf8_lossy(&tree.stdout);
    for heavy in [
        "mcap",
        "plotters",
        "tungstenite",
        "zenoh",
        "clap",
        "swarm v",
    ] {
        assert!(!tree.contains(heavy), "{heavy} in\n{tree}");
    }
    converges("zero-rust", &config);
}

#[test]
fn the_readme_python_controller_converges() {
    let python = repo().join("python/.venv/bin/python");
    if !python.exists() {
        let why = format!(
            "{} is missing: python3 -m venv python/.venv && python/.venv/bin/pip install ./python",
            python.display()
        );
        assert!(std::env::var_os("SWARM_REQUIRE_PYTHON").is_none(), "{why}");
        eprintln!("skipped: {why}");
        return;
    }
    let (sh_blocks, py, toml) = (blocks("sh"), blocks("python"), blocks("toml"));
    assert_eq!((py.len(), toml.len()), (1, 2), "the section's blocks");
    let beside = Beside::new("python");
    let project = beside.0.join("my-python");
    std::fs::create_dir_all(&project).unwrap();
    std::fs::write(project.join("my_controller.py"), &py[0]).unwrap();
    // "the config above with this [agent]".
    let rust_agent = "[agent]\ncommand = [\"target/release/my-controller\"]\n";
    assert!(toml[0].contains(rust_agent), "{}", toml[0]);
    let name = run_line(&sh_blocks[2]);
    let config = project.join(&name);
    std::fs::write(&config, toml[0].replace(rust_agent, &toml[1])).unwrap();
    converges("zero-python", &config);
}
