//! Agents started before the world has created their services, through the real `agent`
//! binary: the supervisor starts them while the world is still creating
//! (`--await-world-s`, `SWARM_AWAIT_WORLD_S`), so an agent must wait for its services, stop
//! cleanly when asked to while it waits, and fail at once when told not to wait; a
//! tick-sync file some earlier run left behind fails the run with a clear message.

mod common;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::child::Proc;
use common::Sandbox;

/// Robot 7's built-in agent in `sb`'s namespace, waiting `await_s` seconds for the world.
fn agent(sb: &Sandbox, await_s: &str) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_agent"));
    cmd.arg("--iox-prefix")
        .arg(&sb.prefix)
        .arg("--iox-root")
        .arg(&sb.root)
        .args([
            "--id",
            "7",
            "--index",
            "0",
            "--robots",
            "1",
            "--law",
            "formation",
            "--gain",
            "1",
        ])
        .args(["--k-r", "1", "--c", "0.5", "--d", "1"])
        .arg(format!("--await-world-s={await_s}"))
        .stdin(Stdio::null());
    cmd
}

/// The iceoryx2 nodes registered under `sb`'s root.
fn nodes(sb: &Sandbox) -> Vec<std::path::PathBuf> {
    std::fs::read_dir(sb.root.join("nodes"))
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .collect()
}

#[test]
fn told_not_to_wait_an_agent_without_a_world_fails_at_once_naming_its_service() {
    let sb = Sandbox::new("early-impatient");
    let out = agent(&sb, "0").output().expect("run agent");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("swarm/agent/7/obs"), "{stderr}");
    assert!(stderr.contains("DoesNotExist"), "{stderr}");
    assert!(
        nodes(&sb).is_empty(),
        "its node is removed: {:?}",
        nodes(&sb)
    );
}

#[test]
fn a_waiting_agent_waits_and_stops_cleanly_when_asked() {
    let sb = Sandbox::new("early-patient");
    let mut waiting = Proc::spawn("agent", agent(&sb, "60"));
    // It has registered its node and keeps waiting for a world that never comes.
    let deadline = Instant::now() + Duration::from_secs(30);
    while nodes(&sb).is_empty() {
        assert!(Instant::now() < deadline, "the agent never registered");
        assert!(waiting.running(), "the agent gave up: {}", waiting.text());
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    assert!(waiting.running(), "the agent gave up: {}", waiting.text());
    waiting.signal(libc::SIGTERM);
    let done = waiting.wait(Duration::from_secs(10));
    assert_eq!(
        done.code, 0,
        "a stop while waiting is no failure: {}",
        done.stderr
    );
    assert!(
        nodes(&sb).is_empty(),
        "its node is removed: {:?}",
        nodes(&sb)
    );
}

#[test]
fn a_negative_or_endless_wait_is_refused() {
    let sb = Sandbox::new("early-bad");
    for bad in ["-1", "inf", "NaN"] {
        let out = agent(&sb, bad).output().expect("run agent");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{bad}: {stderr}");
        assert!(stderr.contains("--await-world-s"), "{bad}: {stderr}");
    }
}

#[test]
fn a_tick_sync_file_left_in_the_namespace_is_refused_before_the_run() {
    // The supervisor opens the tick-sync file as soon as it appears, to start agents while
    // the world creates. A file some earlier run left there lies under a root that exists
    // already: the run refuses that root (exit 2, naming what it holds) before it starts,
    // and leaves the file as it was, so nothing maps it.
    for len in [0, 256] {
        let mut sb = Sandbox::new("early-stale");
        std::fs::create_dir_all(&sb.root).unwrap();
        let ns = swarm::transport::namespace::Namespace {
            prefix: sb.prefix.clone(),
            root: sb.root.clone(),
        };
        let stale = swarm::transport::ticksync::path(&ns);
        std::fs::write(&stale, vec![0u8; len]).unwrap();
        let done = sb.run(&["run", common::config("grid16.toml").to_str().unwrap()]);
        let left = std::fs::metadata(&stale).map(|m| m.len());
        std::fs::remove_dir_all(&sb.root).unwrap();
        assert_eq!(done.code, 2, "{len} bytes: {}", done.stderr);
        assert!(
            done.stderr.contains(&format!("holds {}", stale.display())),
            "{len} bytes: {}",
            done.stderr
        );
        assert_eq!(left.ok(), Some(len as u64), "the stale file was touched");
        sb.assert_clean();
    }
}
