//! Host b of the split runs: a `bridge serve` daemon in an iceoryx2 namespace of its own.

use std::ops::{Deref, DerefMut};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use super::{keep_if_failed, namespace_files, remove_all, ConfigCopy, Proc, Sandbox};

/// A copy of two-host config `name` with host a's endpoint (`tcp/127.0.0.1:7447` in the
/// shipped configs) moved to `tcp/<a>`, host b's (`:7448`) to `tcp/<b>`, then every
/// `(from, to)` edit applied.
pub fn split_config(name: &str, a: &str, b: &str, edits: &[(&str, &str)]) -> ConfigCopy {
    let (a, b) = (format!("tcp/{a}"), format!("tcp/{b}"));
    let endpoints = [
        ("tcp/127.0.0.1:7447", a.as_str()),
        ("tcp/127.0.0.1:7448", &b),
    ];
    let all: Vec<(&str, &str)> = endpoints.iter().chain(edits).copied().collect();
    ConfigCopy::edited(name, &all)
}

/// Host `host`'s `bridge serve`, in a namespace named after the world's sandbox but not
/// starting with its prefix (the run's clean-up removes every file that does, and would take
/// the live daemon's). Its output goes to `bridge.log` and its agents' logs to `logs/` of a
/// directory next to the sandbox's run directory. On drop it is killed (a [`Proc`]) and its
/// namespace removed; its directory is kept, and its agents' logs printed, if the test failed.
pub struct Daemon {
    proc: Proc,
    dir: PathBuf,
    prefix: String,
    root: PathBuf,
}

impl Daemon {
    /// Starts host `host`'s daemon of `config`; `tag` tells apart daemons of one test.
    pub fn start(sb: &Sandbox, config: &Path, host: &str, tag: u32) -> Self {
        Self::start_with(sb, config, host, tag, |cmd| cmd)
    }

    /// The same, its command wrapped by `wrap` (to run it in a network namespace).
    pub fn start_with(
        sb: &Sandbox,
        config: &Path,
        host: &str,
        tag: u32,
        wrap: impl FnOnce(Command) -> Command,
    ) -> Self {
        let dir = PathBuf::from(format!("{}-{host}{tag}", sb.out.display()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("logs")).unwrap();
        let (prefix, root) = daemon_namespace(sb, tag);
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_bridge"));
        cmd.args(["serve", "--config"])
            .arg(config)
            .args(["--host", host, "--iox-prefix", &prefix, "--iox-root"])
            .arg(&root)
            .arg("--logs")
            .arg(dir.join("logs"));
        let proc = Proc::spawn_logged("bridge serve", wrap(cmd), dir.join("bridge.log"));
        Self {
            proc,
            dir,
            prefix,
            root,
        }
    }

    /// The directory its agents' logs go to.
    pub fn logs(&self) -> PathBuf {
        self.dir.join("logs")
    }

    /// Its namespace's files still in /dev/shm, and its roots still there.
    pub fn leftovers(&self) -> Vec<PathBuf> {
        namespace_files(&self.prefix, &self.root)
    }
}

/// The base namespace (prefix, root) of the daemon `tag` of `sb`'s test: named after the
/// sandbox's, but not starting with its prefix.
pub fn daemon_namespace(sb: &Sandbox, tag: u32) -> (String, PathBuf) {
    let prefix = format!("{}h{tag}_", sb.prefix.trim_end_matches('_'));
    let root = PathBuf::from(format!("{}h{tag}", sb.root.display()));
    (prefix, root)
}

impl Deref for Daemon {
    type Target = Proc;

    fn deref(&self) -> &Proc {
        &self.proc
    }
}

impl DerefMut for Daemon {
    fn deref_mut(&mut self) -> &mut Proc {
        &mut self.proc
    }
}

impl Drop for Daemon {
    fn drop(&mut self) {
        self.proc.end();
        remove_all(&self.leftovers());
        keep_if_failed(&self.dir, Some(&self.dir.join("logs")));
    }
}

/// Waits until `daemon` has started its agents for `sb`'s spawned supervisor (failing the
/// test if the supervisor ends first, or after a minute), then `ms` milliseconds more.
pub fn after_agents_start(sb: &mut Sandbox, daemon: &Daemon, ms: u64) {
    let start = Instant::now();
    while !daemon.text().contains("starting the agents") {
        if sb.child().exit_status().is_some() {
            let done = sb.wait(Duration::ZERO);
            panic!(
                "the supervisor ended (exit {}) before host b started its agents:\n{}\n{}",
                done.code, done.stdout, done.stderr
            );
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "host b never started its agents:\n{}",
            daemon.text()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(ms));
}

/// Robot `id`'s entry in a report's `agents`.
pub fn agent(report: &serde_json::Value, id: u64) -> &serde_json::Value {
    report["agents"]
        .as_array()
        .unwrap()
        .iter()
        .find(|a| a["id"] == id)
        .unwrap_or_else(|| panic!("no agent {id} in the report"))
}
