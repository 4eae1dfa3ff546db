//! Runs split over "hosts": each host is its own iceoryx2 namespace (own prefix and root),
//! so only Zenoh over loopback connects them. The world's host is the supervisor's sandbox;
//! host b is a `bridge serve` daemon in a namespace derived from it. Ports are picked free
//! per test, so tests run side by side.
#![cfg(feature = "zenoh")]

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

use common::{config, Sandbox};

static COPIES: AtomicU32 = AtomicU32::new(0);

/// A free TCP port on 127.0.0.1 (bound, read, released).
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

/// A config copy in a directory of its own, removed on drop.
struct ConfigCopy(PathBuf);

impl ConfigCopy {
    fn path(&self) -> &Path {
        &self.0
    }

    fn arg(&self) -> &str {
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

/// A copy of shipped config `name` with its endpoints on free loopback ports and every
/// `(from, to)` text replacement applied; same file name (the run's name and Zenoh keys
/// come from it), own directory.
fn copy_config(name: &str, edits: &[(&str, &str)]) -> ConfigCopy {
    let mut text = std::fs::read_to_string(config(name)).unwrap();
    let (a, mut b) = (free_port(), free_port());
    while b == a {
        b = free_port();
    }
    text = text
        .replace("tcp/127.0.0.1:7447", &format!("tcp/127.0.0.1:{a}"))
        .replace("tcp/127.0.0.1:7448", &format!("tcp/127.0.0.1:{b}"));
    for (from, to) in edits {
        assert!(text.contains(from), "{name} has no {from:?}");
        text = text.replace(from, to);
    }
    let n = COPIES.fetch_add(1, Ordering::SeqCst);
    let dir = std::env::temp_dir().join(format!("swarm-hosts-{}-{n}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    ConfigCopy(path)
}

/// Host b's `bridge serve`, in a namespace named after the world's sandbox but not
/// starting with its prefix (the run's clean-up removes every file that does, and would
/// take the live daemon's); killed and cleaned on drop, its logs printed on failure.
struct Daemon {
    child: Option<Child>,
    logs: PathBuf,
    log: PathBuf,
    prefix: String,
    root: PathBuf,
}

impl Daemon {
    /// Starts host `host`'s daemon; `tag` tells apart daemons of one test.
    fn start(sb: &Sandbox, config: &Path, host: &str, tag: u32) -> Self {
        let logs = PathBuf::from(format!("{}-{host}{tag}-logs", sb.out.display()));
        let _ = std::fs::remove_dir_all(&logs);
        std::fs::create_dir_all(&logs).unwrap();
        let log = logs.join("bridge.log");
        let out = std::fs::File::create(&log).unwrap();
        let prefix = format!("{}h{tag}_", sb.prefix.trim_end_matches('_'));
        let root = PathBuf::from(format!("{}h{tag}", sb.root.display()));
        let child = Command::new(env!("CARGO_BIN_EXE_bridge"))
            .args(["serve", "--config"])
            .arg(config)
            .args(["--host", host, "--iox-prefix"])
            .arg(&prefix)
            .arg("--iox-root")
            .arg(&root)
            .arg("--logs")
            .arg(&logs)
            .stdin(Stdio::null())
            .stdout(out.try_clone().unwrap())
            .stderr(out)
            .spawn()
            .expect("spawn bridge serve");
        Self {
            child: Some(child),
            logs,
            log,
            prefix,
            root,
        }
    }

    fn pid(&self) -> libc::pid_t {
        self.child.as_ref().expect("running").id() as libc::pid_t
    }

    fn signal(&self, signal: libc::c_int) {
        // SAFETY: kill(2) on our own unreaped child.
        unsafe {
            libc::kill(self.pid(), signal);
        }
    }

    fn log_text(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }

    /// Waits until the daemon's log contains `what`.
    fn wait_for_log(&self, what: &str, limit: Duration) {
        let start = Instant::now();
        while !self.log_text().contains(what) {
            assert!(
                start.elapsed() < limit,
                "bridge serve never logged {what:?}:\n{}",
                self.log_text()
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// SIGTERM, then waits for the daemon to exit and returns its exit code.
    fn stop(&mut self) -> Option<i32> {
        common::terminate(self.child.take()?, Duration::from_secs(10))
    }
}

impl Drop for Daemon {
    fn drop(&mut self) {
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
            std::thread::sleep(Duration::from_millis(200)); // its agents die with it
        }
        let root = self
            .root
            .file_name()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        for entry in std::fs::read_dir("/dev/shm")
            .into_iter()
            .flatten()
            .flatten()
        {
            let name = entry.file_name().to_string_lossy().into_owned();
            if name.starts_with(&self.prefix) {
                let _ = std::fs::remove_file(entry.path());
            } else if name == root || name.starts_with(&format!("{root}-")) {
                let _ = std::fs::remove_dir_all(entry.path());
            }
        }
        if std::thread::panicking() {
            for entry in std::fs::read_dir(&self.logs)
                .into_iter()
                .flatten()
                .flatten()
            {
                let text = std::fs::read_to_string(entry.path()).unwrap_or_default();
                eprintln!("----- {} -----\n{}", entry.path().display(), text);
            }
        } else {
            let _ = std::fs::remove_dir_all(&self.logs);
        }
    }
}

/// Runs shipped config `split` over two hosts and `single` on one, and checks the verdict,
/// the byte-identical trajectory, the report and that nothing is left behind.
fn split_matches_one_host(split: &str, single: &str) {
    let path = copy_config(split, &[]);
    let mut sb = Sandbox::new("split");
    let mut daemon = Daemon::start(&sb, path.path(), "b", 1);
    let done = sb.run(&["run", path.arg()]);
    assert_eq!(done.code, 0, "{split}\n{}\n{}", done.stdout, done.stderr);
    let report = sb.report();
    assert_eq!(report["outcome"]["verdict"], "converged");
    assert_eq!(report["world_exit"], "exit status: 0");
    let remote = report["agents"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|a| a["exit"].is_null())
        .count();
    assert!(remote > 0, "no robot ran on host b");
    let hosts: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sb.out.join("hosts.json")).unwrap()).unwrap();
    assert_eq!(hosts["hosts"][0]["name"], "b");
    assert_eq!(hosts["hosts"][0]["refused_frames"], 0);

    let mut one = Sandbox::new("single");
    let done = one.run(&["run", config(single).to_str().unwrap()]);
    assert_eq!(done.code, 0, "{single}\n{}", done.stderr);
    let a = std::fs::read(sb.out.join("trajectory.csv")).unwrap();
    let b = std::fs::read(one.out.join("trajectory.csv")).unwrap();
    assert!(
        a == b,
        "{split} over two hosts and {single} on one differ ({} vs {} bytes)",
        a.len(),
        b.len()
    );
    assert_eq!(daemon.stop(), Some(0), "{}", daemon.log_text());
    sb.assert_clean();
    one.assert_clean();
}

#[test]
fn fig2_split_over_two_hosts_gives_the_one_host_trajectory() {
    split_matches_one_host("paper-fig2-two-hosts.toml", "paper-fig2-d-large.toml");
}

#[test]
fn grid16_split_over_two_hosts_gives_the_one_host_trajectory() {
    split_matches_one_host("grid16-two-hosts.toml", "grid16.toml");
}

/// Starts a real-time run (200 Hz, so that it lasts about seven seconds) of `path` and
/// returns `ms` milliseconds after host b's daemon started its agents.
fn start_paced_run(sb: &mut Sandbox, path: &ConfigCopy, daemon: &Daemon, ms: u64) {
    sb.spawn(&["run", path.arg(), "--rate", "200"]);
    daemon.wait_for_log("starting the agents", Duration::from_secs(30));
    std::thread::sleep(Duration::from_millis(ms));
}

/// Host b stopped (SIGSTOP) for two seconds in the middle of a real-time run, then let go:
/// its robots hold still, the silence is reported, and its agents resume to convergence.
#[test]
fn a_silent_host_holds_its_robots_still_and_resumes() {
    let path = copy_config("paper-fig2-two-hosts.toml", &[]);
    let mut sb = Sandbox::new("silent");
    let daemon = Daemon::start(&sb, path.path(), "b", 1);
    start_paced_run(&mut sb, &path, &daemon, 1500);
    daemon.signal(libc::SIGSTOP);
    std::thread::sleep(Duration::from_millis(2000));
    daemon.signal(libc::SIGCONT);
    let done = sb.wait(Duration::from_secs(120));
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    let report = sb.report();
    assert_eq!(report["outcome"]["verdict"], "converged");
    let agents = report["agents"].as_array().unwrap();
    let held = |id: u64| {
        let agent = agents.iter().find(|a| a["id"] == id).unwrap();
        let count = |field: &str| agent[field].as_u64().unwrap();
        (
            count("deadline_misses") + count("absent_ticks"),
            count("absent_ticks"),
        )
    };
    // Two seconds at 200 Hz: hundreds of ticks without a command from b's robots; once b
    // is silent the bridge drops their command ports and the world counts them absent.
    for id in [3, 4] {
        let (without, absent) = held(id);
        assert!(without > 100 && absent > 0, "robot {id}: {agents:?}");
    }
    // The report carries the bridge's record of the hosts.
    let hosts = &report["hosts"];
    let silences = hosts["hosts"][0]["silences"].as_array().unwrap();
    assert_eq!(silences.len(), 1, "{hosts}");
    let (from, to) = (
        silences[0]["from_s"].as_f64().unwrap(),
        silences[0]["to_s"].as_f64().unwrap(),
    );
    assert!(to - from > 1.0, "{hosts}");
    assert_eq!(hosts["hosts"][0]["state"], "live");
}

/// Host b's bridge killed for good: past b's silence_timeout_s the run ends `failed`, and
/// the report names the host.
#[test]
fn a_host_silent_past_its_timeout_fails_the_run_naming_it() {
    let path = copy_config(
        "paper-fig2-two-hosts.toml",
        &[(
            "robots = [3, 4]",
            "robots = [3, 4]\nsilence_timeout_s = 1.0",
        )],
    );
    let mut sb = Sandbox::new("lost");
    let mut daemon = Daemon::start(&sb, path.path(), "b", 1);
    start_paced_run(&mut sb, &path, &daemon, 1000);
    daemon.signal(libc::SIGKILL);
    let done = sb.wait(Duration::from_secs(60));
    daemon.stop();
    assert_eq!(done.code, 3, "{}\n{}", done.stdout, done.stderr);
    let report = sb.report();
    assert_eq!(report["outcome"]["verdict"], "failed");
    let summary = report["summary"].as_str().unwrap();
    assert!(
        summary.contains("host b silent"),
        "the report does not name the host: {summary}"
    );
}

/// `bench --transport zenoh` runs its cases across two hosts and writes them like the
/// others (correctness only: no timing is asserted).
#[test]
fn the_bench_measures_the_tick_across_hosts() {
    let mut sb = Sandbox::new("bench-zenoh");
    let out = sb.out.to_str().unwrap().to_string();
    let mut args: Vec<&str> =
        "bench --transport zenoh --agents 1,3 --ticks 40 --wait event,spin --rate 2000 --payload 4"
            .split(' ')
            .collect();
    args.extend(["--out", &out]);
    let done = sb.run(&args);
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    let rows: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sb.out.join("bench.json")).unwrap()).unwrap();
    let rows = rows.as_array().unwrap();
    // 2 agent counts × (lockstep, 2 kHz); no spin case across hosts, no payload sweep.
    assert_eq!(rows.len(), 4, "{rows:?}");
    for r in rows {
        assert_eq!(r["transport"], "zenoh", "{r}");
        assert_eq!(r["wait"], "event", "{r}");
        assert_eq!(r["ticks"], 40, "{r}");
        if r["rate_hz"] == 0.0 {
            assert_eq!(r["deadline_misses"], 0, "{r}");
            let agents = r["agents"].as_u64().unwrap();
            assert_eq!(r["to_agent_us"]["samples"].as_u64().unwrap(), 40 * agents);
        }
    }
    assert!(done.stdout.contains("zenoh-event"), "{}", done.stdout);
    sb.assert_clean();
}

/// Host b's bridge killed and started again two seconds later (a reboot, a crashed
/// daemon): the new daemon starts fresh agents for the same run, which resume to the end.
#[test]
fn a_host_restarted_mid_run_serves_its_robots_again() {
    let path = copy_config("paper-fig2-two-hosts.toml", &[]);
    let mut sb = Sandbox::new("restart");
    let first = Daemon::start(&sb, path.path(), "b", 1);
    start_paced_run(&mut sb, &path, &first, 1500);
    first.signal(libc::SIGKILL);
    std::thread::sleep(Duration::from_millis(2000));
    let second = Daemon::start(&sb, path.path(), "b", 2);
    let done = sb.wait(Duration::from_secs(120));
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    assert_eq!(sb.report()["outcome"]["verdict"], "converged");
    assert!(second.log_text().contains("starting the agents"));
    let hosts: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sb.out.join("hosts.json")).unwrap()).unwrap();
    let silences = hosts["hosts"][0]["silences"].as_array().unwrap();
    assert_eq!(silences.len(), 1, "{hosts}");
    assert!(silences[0]["to_s"].is_number(), "{hosts}");
    drop(first);
}
