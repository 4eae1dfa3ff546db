//! Shared fixtures of the process-level tests: every run gets its own iceoryx2 namespace and
//! run directory; a guard ([`Proc`]) kills what is left if the test fails and prints what it
//! printed, and the owners then print the children's logs and remove every file of the
//! namespace.

#![allow(dead_code)]

pub mod child;
#[cfg(feature = "zenoh")]
pub mod hosts;
#[cfg(feature = "zenoh")]
pub mod netns;
pub mod other_user;
pub mod procs;
pub mod runs;
pub mod schema_check;
pub mod skip;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Duration;

pub use child::Proc;

static COUNTER: AtomicU32 = AtomicU32::new(0);

/// A name no other fixture of this test process has: `<pid>_<k>`.
fn unique() -> String {
    let n = COUNTER.fetch_add(1, Ordering::SeqCst);
    format!("{:x}_{n}", std::process::id())
}

/// Path of a shipped config.
pub fn config(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("configs")
        .join(name)
}

/// `text` with every `from` replaced by `to`; fails the test, naming `from`, when `text` has
/// none (an edit that silently does nothing tests the unedited config).
#[track_caller]
pub fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "the text to edit has no {from:?}");
    text.replace(from, to)
}

/// A config written for one test, in a directory of its own under the file name it was made
/// from (a run's name, and so its Zenoh keys, come from it); removed on drop.
pub struct ConfigCopy(PathBuf);

impl ConfigCopy {
    /// Shipped config `name` with every `(from, to)` [`edit`] applied in turn.
    #[track_caller]
    pub fn edited(name: &str, edits: &[(&str, &str)]) -> Self {
        let mut text = std::fs::read_to_string(config(name)).expect("shipped config");
        for (from, to) in edits {
            text = edit(&text, from, to);
        }
        Self::write(name, &text)
    }

    /// `text` as config file `name`.
    pub fn write(name: &str, text: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("swarm-config-{}", unique()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).expect("write config");
        Self(path)
    }

    pub fn path(&self) -> &Path {
        &self.0
    }

    pub fn arg(&self) -> &str {
        self.0.to_str().unwrap()
    }
}

impl Drop for ConfigCopy {
    fn drop(&mut self) {
        if let Some(dir) = self.0.parent() {
            let _ = std::fs::remove_dir_all(dir);
        }
    }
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

/// The bytes of a run's `trajectory.csv`.
pub fn trajectory_bytes(sb: &Sandbox) -> Vec<u8> {
    std::fs::read(sb.out.join("trajectory.csv")).expect("trajectory.csv")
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

/// Sends agent `index` of the Unix-socket run under `root` `count` malformed observation
/// datagrams (too short, a partial entry, a header counting entries it does not hold) once
/// its socket exists and the run is going; returns how many were sent.
#[allow(dead_code)] // not every test binary that includes this module sends garbage
pub fn garbage_to_agent(root: &Path, index: usize, count: usize) -> usize {
    use swarm::wire::messages::{Neighbour, ObservationHeader};
    let socket = root.join("uds").join(format!("a{index}"));
    let until = std::time::Instant::now() + Duration::from_secs(60);
    while !socket.exists() {
        assert!(
            std::time::Instant::now() < until,
            "{} never appeared",
            socket.display()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(500)); // the run is going
    let header = std::mem::size_of::<ObservationHeader>();
    let entry = std::mem::size_of::<Neighbour>();
    let rogue = std::os::unix::net::UnixDatagram::unbound().unwrap();
    for k in 0..count {
        let bytes = match k % 3 {
            0 => vec![0xab; header - 1],
            1 => vec![0u8; header + entry / 2],
            _ => {
                let mut b = vec![0u8; header + entry];
                b[..header].fill(0xff); // every field, the entry count included, all ones
                b
            }
        };
        rogue.send_to(&bytes, &socket).expect("send garbage");
    }
    count
}

/// Every agent log of the run in `out`, concatenated.
#[allow(dead_code)] // not every test binary that includes this module reads logs
pub fn logs_text(out: &Path) -> String {
    let mut text = String::new();
    for entry in std::fs::read_dir(out.join("logs")).unwrap().flatten() {
        if entry.file_name().to_string_lossy().starts_with("agent-") {
            text += &std::fs::read_to_string(entry.path()).unwrap_or_default();
        }
    }
    text
}

/// Runs `config` over Unix sockets, paced, floods agent 0 with malformed observations while
/// it goes (thousands, from a blocking socket: its queue of ten datagrams stays full for
/// several ticks, so the world's own observations meet a full queue), and checks that the run converged to `reference`'s trajectory and that an agent's
/// log says `logged`.
#[allow(dead_code)] // not every test binary that includes this module sends garbage
pub fn agent_survives_garbage(tag: &str, config: &Path, reference: &Sandbox, logged: &str) {
    let mut sb = Sandbox::new(tag);
    spawn_paced_uds(&mut sb, config);
    garbage_to_agent(&sb.root, 0, 3000);
    let done = sb.wait(Duration::from_secs(120));
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    assert_eq!(sb.report()["outcome"]["verdict"], "converged");
    let logs = logs_text(&sb.out);
    assert!(
        logs.contains(logged),
        "no agent logged the garbage:\n{logs}"
    );
    let a = std::fs::read(sb.out.join("trajectory.csv")).unwrap();
    let b = std::fs::read(reference.out.join("trajectory.csv")).unwrap();
    assert!(a == b, "the garbage changed the trajectory");
    sb.assert_clean();
}

/// Starts `supervisor run CONFIG --transport uds --pace 2` in `sb`: a run slow enough that
/// a test can send it bytes while it goes.
#[allow(dead_code)] // not every test binary that includes this module paces a run
pub fn spawn_paced_uds(sb: &mut Sandbox, config: &Path) {
    sb.spawn(&[
        "run",
        config.to_str().unwrap(),
        "--transport",
        "uds",
        "--pace",
        "2",
    ]);
}
