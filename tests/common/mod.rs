//! Shared fixtures of the process-level tests: every run gets its own iceoryx2 namespace and
//! run directory; a guard ([`Proc`]) kills what is left if the test fails and prints what it
//! printed, and the owners then print the children's logs and remove every file of the
//! namespace.

#![allow(dead_code)]

pub mod child;
pub mod configs;
pub mod garbage;
#[cfg(feature = "zenoh")]
pub mod hosts;
#[cfg(feature = "zenoh")]
pub mod netns;
pub mod other_user;
pub mod peers;
pub mod procs;
pub mod runs;
pub mod schema_check;
pub mod skip;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Duration;

pub use child::Proc;
// Each test binary includes this module and uses some of its fixtures.
#[allow(unused_imports)]
pub use configs::{config, edit, ConfigCopy};
#[allow(unused_imports)]
pub use garbage::{agent_survives_garbage, garbage_to_agent, logs_text, spawn_paced_uds};

static COUNTER: AtomicU32 = AtomicU32::new(0);

/// A name no other fixture of this test process has: `<pid>_<k>`.
pub(crate) fn unique() -> String {
    let n = COUNTER.fetch_add(1, Ordering::SeqCst);
    format!("{:x}_{n}", std::process::id())
}

/// One supervisor invocation's private world: namespace, run directory, the child.
pub struct Sandbox {
    /// iceoryx2 prefix of this test's run.
    pub prefix: String,
    /// iceoryx2 root of this test's run.
    pub root: PathBuf,
    /// Where results and logs go.
    pub out: PathBuf,
    child: Option<Proc>,
}

/// What a finished process printed.
pub struct Finished {
    /// Exit code.
    pub code: i32,
    /// Its stdout.
    pub stdout: String,
    /// Its stderr.
    pub stderr: String,
}

impl From<Output> for Finished {
    fn from(out: Output) -> Self {
        Self {
            code: out.status.code().unwrap_or(-1),
            stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
            stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        }
    }
}

impl Sandbox {
    /// A fresh namespace and run directory for a test named `tag`.
    pub fn new(tag: &str) -> Self {
        let id = unique();
        let out = std::env::temp_dir().join(format!("swarm-test-{tag}-{id}"));
        let _ = std::fs::remove_dir_all(&out);
        Self {
            prefix: format!("swt_{id}_"),
            root: swarm::transport::namespace::runtime_dir().join(format!("swt_{id}")),
            out,
            child: None,
        }
    }

    /// `supervisor <args…>` with this sandbox's namespace and run directory added for `run`.
    pub fn command(&self, args: &[&str]) -> Command {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_supervisor"));
        cmd.args(args);
        if matches!(
            args.first(),
            Some(&"run") | Some(&"sweep") | Some(&"bench") | Some(&"test")
        ) {
            cmd.arg("--iox-prefix")
                .arg(&self.prefix)
                .arg("--iox-root")
                .arg(&self.root);
        }
        if matches!(
            args.first(),
            Some(&"run") | Some(&"simulate") | Some(&"test")
        ) {
            cmd.arg("--out").arg(&self.out);
        }
        cmd.stdout(Stdio::piped()).stderr(Stdio::piped());
        cmd
    }

    /// Starts the supervisor without waiting.
    pub fn spawn(&mut self, args: &[&str]) {
        self.spawn_command(self.command(args));
    }

    /// Starts `cmd`, a [`Sandbox::command`] (or one wrapping it), without waiting.
    pub fn spawn_command(&mut self, cmd: Command) {
        self.child = Some(Proc::spawn("supervisor", cmd));
    }

    /// The spawned supervisor.
    pub fn child(&mut self) -> &mut Proc {
        self.child.as_mut().expect("supervisor spawned")
    }

    /// Waits for the spawned supervisor, failing the test after `limit`.
    pub fn wait(&mut self, limit: Duration) -> Finished {
        self.child().wait(limit)
    }

    /// Runs `supervisor <args…>` to the end (at most five minutes).
    pub fn run(&mut self, args: &[&str]) -> Finished {
        self.spawn(args);
        self.wait(Duration::from_secs(300))
    }

    /// The run's `report.json`.
    pub fn report(&self) -> serde_json::Value {
        self.json("report.json")
    }

    /// The run's `hosts.json`.
    pub fn hosts(&self) -> serde_json::Value {
        self.json("hosts.json")
    }

    fn json(&self, name: &str) -> serde_json::Value {
        let text = std::fs::read_to_string(self.out.join(name)).expect(name);
        serde_json::from_str(&text).unwrap_or_else(|e| panic!("{name}: {e}"))
    }

    /// Every file of this sandbox's namespace: in /dev/shm, and under its roots (directories
    /// included).
    pub fn all_files(&self) -> Vec<PathBuf> {
        let mut files = namespace_files(&self.prefix, &self.root);
        let mut stack: Vec<PathBuf> = files.iter().filter(|p| p.is_dir()).cloned().collect();
        while let Some(dir) = stack.pop() {
            for e in std::fs::read_dir(&dir).into_iter().flatten().flatten() {
                if e.file_type().is_ok_and(|t| t.is_dir()) {
                    stack.push(e.path());
                }
                files.push(e.path());
            }
        }
        files
    }

    /// Asserts that nothing of the run is left in /dev/shm or under its root.
    pub fn assert_clean(&self) {
        let left = namespace_files(&self.prefix, &self.root);
        assert!(left.is_empty(), "files of the run left behind: {left:?}");
    }
}

impl Drop for Sandbox {
    fn drop(&mut self) {
        if let Some(child) = &mut self.child {
            child.end();
        }
        remove_all(&namespace_files(&self.prefix, &self.root));
        keep_if_failed(&self.out, Some(&self.out.join("logs")));
    }
}

/// The files of iceoryx2 namespace `prefix` with root `root`, and of the namespaces sweeps and
/// benches derive from it (root `<root>-<k>`): those in /dev/shm, and the roots.
pub fn namespace_files(prefix: &str, root: &Path) -> Vec<PathBuf> {
    let name = root.file_name().unwrap().to_string_lossy().into_owned();
    let derived = format!("{name}-");
    let entries = |dir: &Path| {
        std::fs::read_dir(dir)
            .into_iter()
            .flatten()
            .flatten()
            .map(|e| (e.file_name().to_string_lossy().into_owned(), e.path()))
            .collect::<Vec<_>>()
    };
    let shm = entries(Path::new("/dev/shm"))
        .into_iter()
        .filter(|(n, _)| n.starts_with(prefix));
    let roots = entries(root.parent().unwrap())
        .into_iter()
        .filter(|(n, _)| *n == name || n.starts_with(&derived));
    let mut files: Vec<PathBuf> = shm.chain(roots).map(|(_, p)| p).collect();
    files.sort();
    files.dedup();
    files
}

/// Removes every file and directory of `paths`.
pub fn remove_all(paths: &[PathBuf]) {
    for path in paths {
        let _ = std::fs::remove_dir_all(path);
        let _ = std::fs::remove_file(path);
    }
}

/// On drop of a test's directory `dir`: when the test fails, prints the files in `logs` and
/// keeps `dir`; otherwise removes it.
pub fn keep_if_failed(dir: &Path, logs: Option<&Path>) {
    if !std::thread::panicking() {
        let _ = std::fs::remove_dir_all(dir);
        return;
    }
    for entry in logs
        .and_then(|l| std::fs::read_dir(l).ok())
        .into_iter()
        .flatten()
        .flatten()
    {
        let text = std::fs::read_to_string(entry.path()).unwrap_or_default();
        eprintln!("----- {} -----\n{text}", entry.path().display());
    }
    eprintln!("kept: {}", dir.display());
}

/// `supervisor run CONFIG EXTRA…` in a fresh sandbox tagged `tag`: the run must end with a
/// verdict (exit 0 or 1) and leave no file of its namespace behind.
pub fn run_to_verdict(tag: &str, config: &Path, extra: &[&str]) -> Sandbox {
    let mut sb = Sandbox::new(tag);
    let mut args = vec!["run", config.to_str().unwrap()];
    args.extend_from_slice(extra);
    let done = sb.run(&args);
    assert!(
        done.code == 0 || done.code == 1,
        "exit {}: {}",
        done.code,
        done.stderr
    );
    sb.assert_clean();
    sb
}

/// Agent `id`'s `--record-observations` log (`observations/agent-<id>.csv`: `tick,id,flags,
/// x,y,radius,offset_x,offset_y`), the fields of each line after the header.
pub fn observation_log(sb: &Sandbox, id: u32) -> Vec<Vec<String>> {
    let path = sb.out.join("observations").join(format!("agent-{id}.csv"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

/// The bytes of a run's `trajectory.csv`.
pub fn trajectory_bytes(sb: &Sandbox) -> Vec<u8> {
    std::fs::read(sb.out.join("trajectory.csv")).expect("trajectory.csv")
}

/// Replays the run's `run.mcap` into `replay/` in its directory and asserts that the
/// replay's `trajectory.csv` is the run's, byte for byte (`name` says whose in a failure).
/// Returns the replay's exit code and what it printed, and its directory.
pub fn replay_to_same_trajectory(sb: &Sandbox, name: &str) -> (Option<i32>, String, PathBuf) {
    let replay = sb.out.join("replay");
    let recording = sb.out.join("run.mcap");
    let done = sb
        .command(&[
            "replay",
            recording.to_str().unwrap(),
            "--out",
            replay.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let a = trajectory_bytes(sb);
    let b = std::fs::read(replay.join("trajectory.csv")).unwrap_or_default();
    assert!(
        a == b,
        "{name}: the replayed trajectory differs ({} vs {} bytes): {}",
        a.len(),
        b.len(),
        String::from_utf8_lossy(&done.stderr)
    );
    let stdout = String::from_utf8_lossy(&done.stdout).into_owned();
    (done.status.code(), stdout, replay)
}

/// One row of `trajectory.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    pub tick: u64,
    pub id: u32,
    pub x: f64,
    pub y: f64,
    pub vx: f64,
    pub vy: f64,
}

/// Reads `trajectory.csv` back (exactly: floats are written in round-trip form); the motion
/// columns of unicycles and double integrators after `vy` are left out.
pub fn trajectory(dir: &Path) -> Vec<Row> {
    let text = std::fs::read_to_string(dir.join("trajectory.csv")).expect("trajectory.csv");
    let mut lines = text.lines();
    let header = lines.next().unwrap_or_default();
    assert!(header.starts_with("tick,time,id,x,y,vx,vy"), "{header}");
    let columns = header.split(',').count();
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), columns, "bad row {l:?}");
            Row {
                tick: f[0].parse().unwrap(),
                id: f[2].parse().unwrap(),
                x: f[3].parse().unwrap(),
                y: f[4].parse().unwrap(),
                vx: f[5].parse().unwrap(),
                vy: f[6].parse().unwrap(),
            }
        })
        .collect()
}
