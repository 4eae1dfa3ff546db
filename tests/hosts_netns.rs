//! A split run over a real network link. Two network namespaces of this test's own, joined
//! by a veth pair on a private /30, play the two machines: the world's host (supervisor,
//! world, host a's agents, `bridge world`) runs in namespace A, host b's `bridge serve`
//! daemon and its agents in namespace B, each in its own iceoryx2 namespace, so only Zenoh
//! over the veth connects them. This proves that
//! - the split run gives the verdict and the byte-identical trajectory of the same run on
//!   one host;
//! - a link cut with `ip link set down` for less than `silence_timeout_s` is seen as host
//!   b's silence in `hosts.json`, b's robots hold still while the rest of the swarm moves,
//!   and b's same agents resume to convergence once the link is up again;
//! - a link kept down past `silence_timeout_s` fails the run (exit 3) naming host b, and
//!   the daemon, no longer hearing the world, stops its agents.
//!
//! Only loopback and the test's own namespaces are addressed; nothing is done in the
//! machine's own network namespace. Deleting the namespaces (on drop, even on failure)
//! deletes the veth pair. The tests need root and `ip netns`: without them (CI containers
//! often refuse `ip netns add`) they print why and pass without running.
#![cfg(feature = "zenoh")]

mod common;

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use common::{config, trajectory, Row, Sandbox};

/// The split config; its endpoints are rewritten to the veth addresses.
const SPLIT: &str = "paper-fig2-two-hosts.toml";
/// The same run on one host.
const SINGLE: &str = "paper-fig2-d-large.toml";
/// The veth ends, in namespace A and B (names are per namespace, so fixed ones are safe).
const VETH_A: &str = "swa";
const VETH_B: &str = "swb";
/// Prefix of this file's network namespaces: `swt-<pid>-<k>-a` and `-b`.
const NETNS_PREFIX: &str = "swt-";

static PAIRS: AtomicU32 = AtomicU32::new(0);

/// This file's runs one at a time: on a small machine two runs side by side can starve a
/// bridge past the 500 ms silence threshold, and a false silence changes the trajectory.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// `ip <args…>`; its stderr if it fails.
fn ip(args: &[&str]) -> Result<(), String> {
    let out = Command::new("ip")
        .args(args)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| format!("ip {}: {e}", args.join(" ")))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "ip {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        ))
    }
}

/// Deletes this file's namespaces left by test processes that no longer exist (a test
/// killed with SIGKILL cannot clean up); those of live processes are left alone.
fn remove_stale_namespaces() {
    let Ok(out) = Command::new("ip").args(["netns", "list"]).output() else {
        return;
    };
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let name = line.split_whitespace().next().unwrap_or_default();
        let Some(rest) = name.strip_prefix(NETNS_PREFIX) else {
            continue;
        };
        let mut parts = rest.split('-');
        let pid = parts.next().and_then(|p| p.parse::<u32>().ok());
        let ours = parts.next().is_some_and(|k| k.parse::<u32>().is_ok())
            && matches!(parts.next(), Some("a" | "b"))
            && parts.next().is_none();
        if let (Some(pid), true) = (pid, ours) {
            if !Path::new(&format!("/proc/{pid}")).exists() {
                let _ = ip(&["netns", "delete", name]);
            }
        }
    }
}

/// Two network namespaces joined by a veth pair, addresses on a /30 of 10.213.0.0/16 chosen
/// from the pid; both namespaces (and with them the veth) are deleted on drop.
struct Net {
    a: String,
    b: String,
    addr_a: String,
    addr_b: String,
    made: Vec<String>,
}

impl Net {
    /// The pair, or `None` (and why, printed) when this machine does not allow it.
    fn create() -> Option<Self> {
        // SAFETY: geteuid(2) has no preconditions.
        if unsafe { libc::geteuid() } != 0 {
            eprintln!("skipped: network namespaces need root (ip netns add)");
            return None;
        }
        remove_stale_namespaces();
        let pid = std::process::id();
        let k = PAIRS.fetch_add(1, Ordering::SeqCst);
        let subnet = (pid.wrapping_mul(4).wrapping_add(k)) % (1 << 14);
        let (third, fourth) = (subnet >> 6, (subnet & 63) << 2);
        let mut net = Self {
            a: format!("{NETNS_PREFIX}{pid}-{k}-a"),
            b: format!("{NETNS_PREFIX}{pid}-{k}-b"),
            addr_a: format!("10.213.{third}.{}", fourth + 1),
            addr_b: format!("10.213.{third}.{}", fourth + 2),
            made: Vec::new(),
        };
        for name in [net.a.clone(), net.b.clone()] {
            if let Err(e) = ip(&["netns", "add", &name]) {
                eprintln!("skipped: this machine does not allow network namespaces: {e}");
                return None;
            }
            net.made.push(name);
        }
        let (a, b) = (net.a.clone(), net.b.clone());
        // Made in A with its peer in B: no interface ever appears in the machine's namespace.
        let veth = [
            "-n", &a, "link", "add", VETH_A, "type", "veth", "peer", "name", VETH_B, "netns", &b,
        ];
        if let Err(e) = ip(&veth) {
            eprintln!("skipped: no veth pair on this machine: {e}");
            return None;
        }
        for (ns, dev, addr) in [(&a, VETH_A, &net.addr_a), (&b, VETH_B, &net.addr_b)] {
            let cidr = format!("{addr}/30");
            for args in [
                vec!["-n", ns, "addr", "add", &cidr, "dev", dev],
                vec!["-n", ns, "link", "set", "lo", "up"],
                vec!["-n", ns, "link", "set", dev, "up"],
            ] {
                ip(&args).unwrap_or_else(|e| panic!("{e}"));
            }
        }
        Some(net)
    }

    /// `program` run inside namespace `ns` (`ip netns exec` execs it: the child's pid is
    /// the program's).
    fn exec(ns: &str, program: &str) -> Command {
        let mut cmd = Command::new("ip");
        cmd.args(["netns", "exec", ns, program]);
        cmd
    }

    /// Cuts (`false`) or restores (`true`) the link, from namespace A's side.
    fn link(&self, up: bool) {
        let state = if up { "up" } else { "down" };
        ip(&["netns", "exec", &self.a, "ip", "link", "set", VETH_A, state])
            .unwrap_or_else(|e| panic!("{e}"));
    }

    /// Whether either namespace still exists.
    fn listed(a: &str, b: &str) -> bool {
        let out = Command::new("ip").args(["netns", "list"]).output().unwrap();
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .filter_map(|l| l.split_whitespace().next())
            .any(|n| n == a || n == b)
    }
}

impl Drop for Net {
    fn drop(&mut self) {
        for name in self.made.drain(..).rev() {
            if let Err(e) = ip(&["netns", "delete", &name]) {
                eprintln!("warning: {e}");
            }
        }
    }
}

/// A process this test started, its output in `log`; killed and reaped on drop.
struct Proc {
    name: &'static str,
    child: Option<Child>,
    log: PathBuf,
}

impl Proc {
    fn spawn(name: &'static str, mut cmd: Command, log: PathBuf) -> Self {
        let out = File::create(&log).unwrap();
        let child = cmd
            .stdin(Stdio::null())
            .stdout(out.try_clone().unwrap())
            .stderr(out)
            .spawn()
            .unwrap_or_else(|e| panic!("spawn {name}: {e}"));
        Self {
            name,
            child: Some(child),
            log,
        }
    }

    fn text(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }

    /// Waits until the output contains `what`.
    fn wait_for(&self, what: &str, limit: Duration) {
        let start = Instant::now();
        while !self.text().contains(what) {
            assert!(
                start.elapsed() < limit,
                "{} never printed {what:?}:\n{}",
                self.name,
                self.text()
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// The exit status, once it has exited (the process stays this guard's).
    fn exit_status(&mut self) -> Option<std::process::ExitStatus> {
        self.child.as_mut()?.try_wait().unwrap()
    }

    /// Waits for the exit and returns the code; fails the test after `limit` (the process
    /// is then killed on drop).
    fn wait(&mut self, limit: Duration) -> Option<i32> {
        let child = self.child.as_mut().expect("running");
        let start = Instant::now();
        loop {
            if let Some(status) = child.try_wait().unwrap() {
                self.child = None;
                return status.code();
            }
            assert!(
                start.elapsed() < limit,
                "{} still running after {limit:?}",
                self.name
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// SIGTERM, then waits (killing it after ten seconds) and returns the exit code.
    fn stop(&mut self) -> Option<i32> {
        common::terminate(self.child.take()?, Duration::from_secs(10))
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        if let Some(mut child) = self.child.take() {
            // Its own children die with it (PR_SET_PDEATHSIG).
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

/// One split run over the veth pair: the namespaces, the world's sandbox (in A), host b's
/// daemon (in B) with its own iceoryx2 namespace, and the supervisor once started. On drop
/// every process is killed, the daemon's files removed, then the namespaces deleted and
/// the sandbox cleaned; on failure every log is printed.
struct Rig {
    daemon: Option<Proc>,
    supervisor: Option<Proc>,
    /// Next to the sandbox's run directory: the config copy, the daemon's and the
    /// supervisor's output, host b's agent logs.
    dir: PathBuf,
    config: PathBuf,
    daemon_prefix: String,
    daemon_root: PathBuf,
    net: Net,
    sb: Sandbox,
}

impl Rig {
    /// The namespaces, the config copy (endpoints on the veth, then every `(from, to)`
    /// edit) and host b's daemon, started; `None` when the machine does not allow it.
    fn start(tag: &str, edits: &[(&str, &str)]) -> Option<Self> {
        let net = Net::create()?;
        let sb = Sandbox::new(tag);
        let dir = PathBuf::from(format!("{}-netns", sb.out.display()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("b-logs")).unwrap();
        let mut text = std::fs::read_to_string(config(SPLIT)).unwrap();
        let endpoints = [
            ("tcp/127.0.0.1:7447", format!("tcp/{}:7447", net.addr_a)),
            ("tcp/127.0.0.1:7448", format!("tcp/{}:7448", net.addr_b)),
        ];
        for (from, to) in endpoints
            .iter()
            .map(|(f, t)| (*f, t.as_str()))
            .chain(edits.iter().copied())
        {
            assert!(text.contains(from), "{SPLIT} has no {from:?}");
            text = text.replace(from, to);
        }
        // Same file name: the run's name (and so its Zenoh keys) comes from it.
        let config = dir.join(SPLIT);
        std::fs::write(&config, text).unwrap();
        // Not starting with the world's prefix: the run's clean-up removes every file that
        // does, and would take the live daemon's.
        let daemon_prefix = format!("{}h_", sb.prefix.trim_end_matches('_'));
        let daemon_root = PathBuf::from(format!("{}h", sb.root.display()));
        let mut cmd = Net::exec(&net.b, env!("CARGO_BIN_EXE_bridge"));
        cmd.args(["serve", "--config"])
            .arg(&config)
            .args(["--host", "b", "--iox-prefix", &daemon_prefix, "--iox-root"])
            .arg(&daemon_root)
            .arg("--logs")
            .arg(dir.join("b-logs"));
        let daemon = Proc::spawn("bridge serve", cmd, dir.join("bridge.log"));
        Some(Self {
            daemon: Some(daemon),
            supervisor: None,
            dir,
            config,
            daemon_prefix,
            daemon_root,
            net,
            sb,
        })
    }

    fn daemon(&mut self) -> &mut Proc {
        self.daemon.as_mut().expect("daemon started")
    }

    /// Starts `supervisor run` of the config in namespace A, with `extra` arguments.
    fn spawn_supervisor(&mut self, extra: &[&str]) {
        let mut cmd = Net::exec(&self.net.a, env!("CARGO_BIN_EXE_supervisor"));
        cmd.arg("run")
            .arg(&self.config)
            .args(extra)
            .arg("--iox-prefix")
            .arg(&self.sb.prefix)
            .arg("--iox-root")
            .arg(&self.sb.root)
            .arg("--out")
            .arg(&self.sb.out);
        let log = self.dir.join("supervisor.log");
        self.supervisor = Some(Proc::spawn("supervisor", cmd, log));
    }

    /// Waits for the supervisor's exit code (at most `limit`).
    fn wait_supervisor(&mut self, limit: Duration) -> i32 {
        let sup = self.supervisor.as_mut().expect("supervisor started");
        sup.wait(limit).unwrap_or(-1)
    }

    fn supervisor_text(&self) -> String {
        self.supervisor.as_ref().map(Proc::text).unwrap_or_default()
    }

    /// The run directory's `hosts.json`.
    fn hosts(&self) -> serde_json::Value {
        let text = std::fs::read_to_string(self.sb.out.join("hosts.json")).expect("hosts.json");
        serde_json::from_str(&text).expect("hosts.json is JSON")
    }

    /// The daemon's files still in /dev/shm (its prefix) and its roots still there.
    fn daemon_leftovers(&self) -> Vec<PathBuf> {
        let root = self.daemon_root.file_name().unwrap().to_string_lossy();
        let derived = format!("{root}-");
        let dir = self.daemon_root.parent().unwrap();
        let mut left: Vec<PathBuf> = [Path::new("/dev/shm"), dir]
            .iter()
            .flat_map(|d| std::fs::read_dir(d).into_iter().flatten().flatten())
            .filter(|e| {
                let name = e.file_name().to_string_lossy().into_owned();
                name.starts_with(&self.daemon_prefix) || name == root || name.starts_with(&derived)
            })
            .map(|e| e.path())
            .collect();
        left.sort();
        left.dedup();
        left
    }
}

impl Drop for Rig {
    fn drop(&mut self) {
        let panicking = std::thread::panicking();
        let killed = [&self.supervisor, &self.daemon]
            .iter()
            .any(|p| p.as_ref().is_some_and(|p| p.child.is_some()));
        drop(self.supervisor.take());
        drop(self.daemon.take());
        if killed {
            std::thread::sleep(Duration::from_millis(300)); // their children die with them
        }
        for path in self.daemon_leftovers() {
            let _ = std::fs::remove_dir_all(&path);
            let _ = std::fs::remove_file(&path);
        }
        if panicking {
            let logs = std::fs::read_dir(self.dir.join("b-logs"))
                .into_iter()
                .flatten()
                .flatten()
                .map(|e| e.path());
            for path in [self.dir.join("supervisor.log"), self.dir.join("bridge.log")]
                .into_iter()
                .chain(logs)
            {
                let text = std::fs::read_to_string(&path).unwrap_or_default();
                eprintln!("----- {} -----\n{text}", path.display());
            }
            eprintln!("netns files kept: {}", self.dir.display());
        } else {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
        // Then `net` (the namespaces, the veth with them) and `sb` (the world's files).
    }
}

/// The ticks of `rows`, in order, each with whether robots `ids` all had zero velocity.
fn still_by_tick(rows: &[Row], ids: &[u32]) -> Vec<(u64, bool)> {
    let mut ticks: Vec<(u64, bool)> = Vec::new();
    for r in rows {
        let still = !ids.contains(&r.id) || (r.vx == 0.0 && r.vy == 0.0);
        match ticks.last_mut() {
            Some((t, s)) if *t == r.tick => *s &= still,
            _ => ticks.push((r.tick, still)),
        }
    }
    ticks
}

/// The longest stretch of consecutive ticks in which robots `ids` all held still, as a
/// range of indices into [`still_by_tick`]'s ticks.
fn longest_hold(ticks: &[(u64, bool)]) -> std::ops::Range<usize> {
    let (mut best, mut start) = (0..0, None);
    for (k, &(_, still)) in ticks.iter().chain([&(0, false)]).enumerate() {
        match (still, start) {
            (true, None) => start = Some(k),
            (false, Some(s)) => {
                if k - s > best.len() {
                    best = s..k;
                }
                start = None;
            }
            _ => {}
        }
    }
    best
}

fn agent(report: &serde_json::Value, id: u64) -> &serde_json::Value {
    report["agents"]
        .as_array()
        .unwrap()
        .iter()
        .find(|a| a["id"] == id)
        .unwrap_or_else(|| panic!("no agent {id} in the report"))
}

/// Fig. 2 split over the veth pair, in lockstep: the verdict and the byte-identical
/// trajectory of the run on one host, no frame refused, and nothing left behind.
#[test]
fn a_split_run_over_a_veth_pair_gives_the_one_host_trajectory() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let Some(mut rig) = Rig::start("netns-split", &[]) else {
        return;
    };
    let (a, b) = (rig.net.a.clone(), rig.net.b.clone());
    rig.spawn_supervisor(&[]);
    let code = rig.wait_supervisor(Duration::from_secs(300));
    assert_eq!(code, 0, "{}", rig.supervisor_text());
    let report = rig.sb.report();
    assert_eq!(report["outcome"]["verdict"], "converged");
    for id in [3, 4] {
        // No exit recorded: the supervisor did not run these agents, host b did.
        assert!(agent(&report, id)["exit"].is_null(), "{report}");
        assert_eq!(agent(&report, id)["absent_ticks"], 0, "{report}");
    }
    let hosts = rig.hosts();
    assert_eq!(hosts["hosts"][0]["name"], "b", "{hosts}");
    assert_eq!(
        hosts["hosts"][0]["endpoint"],
        format!("tcp/{}:7448", rig.net.addr_b)
    );
    assert_eq!(hosts["hosts"][0]["refused_frames"], 0, "{hosts}");
    assert_eq!(
        hosts["hosts"][0]["silences"],
        serde_json::json!([]),
        "{hosts}"
    );
    let daemon = rig.daemon();
    assert_eq!(daemon.stop(), Some(0), "{}", daemon.text());
    let left = rig.daemon_leftovers();
    assert!(left.is_empty(), "the daemon left {left:?}");
    rig.sb.assert_clean();

    let mut one = Sandbox::new("netns-single");
    let done = one.run(&["run", config(SINGLE).to_str().unwrap()]);
    assert_eq!(done.code, 0, "{SINGLE}\n{}", done.stderr);
    let split = std::fs::read(rig.sb.out.join("trajectory.csv")).unwrap();
    let single = std::fs::read(one.out.join("trajectory.csv")).unwrap();
    assert!(
        split == single,
        "{SPLIT} over the veth pair and {SINGLE} on one host differ ({} vs {} bytes)",
        split.len(),
        single.len()
    );
    one.assert_clean();
    drop(rig);
    assert!(!Net::listed(&a, &b), "network namespaces left: {a}, {b}");
}

/// Starts a real-time run (200 Hz: about seven seconds) and returns `ms` milliseconds
/// after host b's daemon started its agents.
fn start_paced_run(rig: &mut Rig, ms: u64) {
    rig.spawn_supervisor(&["--rate", "200"]);
    let start = Instant::now();
    while !rig.daemon().text().contains("starting the agents") {
        let sup = rig.supervisor.as_mut().expect("supervisor started");
        if let Some(status) = sup.exit_status() {
            panic!(
                "the supervisor ended ({status}) before host b started its agents:\n{}",
                sup.text()
            );
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "host b never started its agents:\n{}",
            rig.daemon().text()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(ms));
}

/// The link cut with `ip link set down` in the middle of a real-time run. For two seconds
/// (under b's 5 s silence_timeout_s) then restored: host b's silence is in `hosts.json`,
/// its robots hold still while a's move, and the same agents resume to convergence. Kept
/// down past a 1 s silence_timeout_s: the run fails naming host b, and b's daemon, no
/// longer hearing the world, stops its agents.
#[test]
fn a_cut_link_holds_host_b_still_until_it_is_back_or_fails_the_run() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());

    // A cut shorter than the timeout.
    let Some(mut rig) = Rig::start("netns-cut", &[]) else {
        return;
    };
    let cut = Duration::from_millis(2000);
    start_paced_run(&mut rig, 1500);
    rig.net.link(false);
    std::thread::sleep(cut);
    rig.net.link(true);
    let code = rig.wait_supervisor(Duration::from_secs(120));
    assert!(
        rig.sb.out.join("trajectory.csv").exists(),
        "no trajectory (exit {code}):\n{}",
        rig.supervisor_text()
    );
    let hosts = rig.hosts();

    // In the trajectory: b's robots held still for a stretch while a's moved, and moved
    // before and after it.
    let rows = trajectory(&rig.sb.out);
    let b_still = still_by_tick(&rows, &[3, 4]);
    let hold = longest_hold(&b_still);
    assert!(
        hold.len() > 100,
        "b's robots never held still long: {hold:?}"
    );
    assert!(hold.start > 0, "b's robots never moved before the cut");
    assert!(
        hold.end < b_still.len(),
        "b's robots held still from tick {} to the end ({} ticks): they never resumed \
         after the link came back\n{hosts}\n{}",
        b_still[hold.start].0,
        b_still.len(),
        rig.supervisor_text()
    );
    let a_still = still_by_tick(&rows, &[1, 2]);
    let a_moved = a_still[hold.clone()].iter().filter(|(_, s)| !s).count();
    assert!(
        a_moved * 2 > hold.len(),
        "a's robots moved in only {a_moved} of the {} ticks b's held still",
        hold.len()
    );

    assert_eq!(code, 0, "{}", rig.supervisor_text());
    let report = rig.sb.report();
    assert_eq!(report["outcome"]["verdict"], "converged", "{report}");
    for id in [3, 4] {
        let a = agent(&report, id);
        let held = a["deadline_misses"].as_u64().unwrap() + a["absent_ticks"].as_u64().unwrap();
        // Two seconds at 200 Hz: hundreds of ticks without a command; once the silence is
        // seen, the robot is absent (its publisher dropped).
        assert!(held > 100, "robot {id} held still only {held} ticks: {a}");
        assert!(a["absent_ticks"].as_u64().unwrap() > 0, "{a}");
    }
    for id in [1, 2] {
        assert_eq!(agent(&report, id)["absent_ticks"], 0, "{report}");
    }
    let b = &hosts["hosts"][0];
    let silences = b["silences"].as_array().unwrap();
    assert_eq!(silences.len(), 1, "{hosts}");
    let from = silences[0]["from_s"].as_f64().unwrap();
    let to = silences[0]["to_s"].as_f64().expect("the silence ended");
    assert!(to - from > 1.0, "{hosts}");
    assert_eq!(b["state"], "live", "{hosts}");
    assert_eq!(b["refused_frames"], 0, "{hosts}");
    eprintln!(
        "host b silent for {:.2} s over a {:.2} s cut",
        to - from,
        cut.as_secs_f64()
    );

    // The daemon kept its run: the same agents resumed (no second start).
    let daemon = rig.daemon();
    let log = daemon.text();
    assert_eq!(log.matches("starting the agents").count(), 1, "{log}");
    assert!(!log.contains("silent past silence_timeout_s"), "{log}");
    assert_eq!(daemon.stop(), Some(0), "{}", daemon.text());
    rig.sb.assert_clean();
    drop(rig);

    // The link kept down past host b's timeout.
    let timeout = (
        "robots = [3, 4]",
        "robots = [3, 4]\nsilence_timeout_s = 1.0",
    );
    let Some(mut rig) = Rig::start("netns-lost", &[timeout]) else {
        return;
    };
    start_paced_run(&mut rig, 1000);
    rig.net.link(false);
    let code = rig.wait_supervisor(Duration::from_secs(60));
    assert_eq!(code, 3, "{}", rig.supervisor_text());
    rig.daemon().wait_for(
        "the world side is silent past silence_timeout_s",
        Duration::from_secs(60),
    );
    rig.net.link(true);
    let report = rig.sb.report();
    assert_eq!(report["outcome"]["verdict"], "failed", "{report}");
    let summary = report["summary"].as_str().unwrap();
    assert!(
        summary.contains("host b silent"),
        "the report does not name the host: {summary}"
    );
    let hosts = rig.hosts();
    assert_eq!(hosts["hosts"][0]["state"], "failed", "{hosts}");
    let failure = hosts["failure"].as_str().unwrap_or_default();
    assert!(failure.contains("host b silent"), "{hosts}");
    let daemon = rig.daemon();
    assert_eq!(daemon.stop(), Some(0), "{}", daemon.text());
    rig.sb.assert_clean();
    let (a, b) = (rig.net.a.clone(), rig.net.b.clone());
    drop(rig);
    assert!(!Net::listed(&a, &b), "network namespaces left: {a}, {b}");
}
