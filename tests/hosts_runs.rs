//! Runs split over "hosts": each host is its own iceoryx2 namespace (own prefix and root),
//! so only Zenoh over loopback connects them. The world's host is the supervisor's sandbox;
//! host b is a `bridge serve` daemon in a namespace derived from it. Ports are picked free
//! per test, so tests run side by side.
#![cfg(feature = "zenoh")]

mod common;

use std::time::Duration;

use common::hosts::{after_agents_start, agent, split_config, Daemon};
use common::{config, ConfigCopy, Sandbox};

/// A free TCP port on 127.0.0.1 (bound, read, released).
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

/// A copy of two-host config `name` with its endpoints on free loopback ports, then every
/// `(from, to)` edit applied.
fn copy_config(name: &str, edits: &[(&str, &str)]) -> ConfigCopy {
    let (a, mut b) = (free_port(), free_port());
    while b == a {
        b = free_port();
    }
    let (a, b) = (format!("127.0.0.1:{a}"), format!("127.0.0.1:{b}"));
    split_config(name, &a, &b, edits)
}

/// Runs shipped config `split` over two hosts and `single` on one, and checks the verdict,
/// the byte-identical trajectory, the report and that nothing is left behind.
fn split_matches_one_host(split: &str, single: &str) {
    split_with_edits_matches_one_host(split, &[], single, |_| {});
}

/// [`split_matches_one_host`] with `edits` applied to the split config, and `check` of host
/// b's daemon after the run.
fn split_with_edits_matches_one_host(
    split: &str,
    edits: &[(&str, &str)],
    single: &str,
    check: impl FnOnce(&Daemon),
) {
    let path = copy_config(split, edits);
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
    let hosts = sb.hosts();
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
    check(&daemon);
    assert_eq!(daemon.stop(), Some(0), "{}", daemon.text());
    let left = daemon.leftovers();
    assert!(left.is_empty(), "the daemon left {left:?}");
    sb.assert_clean();
    one.assert_clean();
}

#[test]
fn fig2_split_over_two_hosts_gives_the_one_host_trajectory() {
    split_matches_one_host("paper-fig2-two-hosts.toml", "paper-fig2-d-large.toml");
}

/// A robot on host b runs a program of the user's own (the paper's law on the agent API):
/// host b's bridge starts it with the same environment, and the run moves as on one host.
#[test]
fn a_user_program_on_the_far_host_gives_the_one_host_trajectory() {
    let paper_law = std::path::PathBuf::from(env!("CARGO_BIN_EXE_supervisor"))
        .with_file_name("examples")
        .join("paper_law");
    assert!(paper_law.exists(), "{} is not built", paper_law.display());
    // A shell first, so that the program's own log shows it was the one started.
    let script = format!(
        "echo user program for robot $SWARM_ROBOT_ID >&2; exec {}",
        paper_law.display()
    );
    let line = format!("id = 3\nagent = [\"/bin/sh\", \"-c\", {script:?}]\n");
    split_with_edits_matches_one_host(
        "paper-fig2-two-hosts.toml",
        &[("id = 3\n", &line)],
        "paper-fig2-d-large.toml",
        |daemon| {
            let log = std::fs::read_to_string(daemon.logs().join("b-agent-3.log")).unwrap();
            assert!(log.contains("user program for robot 3"), "{log}");
        },
    );
}

#[test]
fn grid16_split_over_two_hosts_gives_the_one_host_trajectory() {
    split_matches_one_host("grid16-two-hosts.toml", "grid16.toml");
}

/// Fig. 2 over two hosts (its config edited by `edits`), host b's daemon started, and a
/// real-time run of it (200 Hz, so that it lasts about seven seconds) under way `ms`
/// milliseconds after host b's daemon started its agents.
fn paced_split(tag: &str, edits: &[(&str, &str)], ms: u64) -> (Sandbox, Daemon, ConfigCopy) {
    let path = copy_config("paper-fig2-two-hosts.toml", edits);
    let mut sb = Sandbox::new(tag);
    let daemon = Daemon::start(&sb, path.path(), "b", 1);
    sb.spawn(&["run", path.arg(), "--rate", "200"]);
    after_agents_start(&mut sb, &daemon, ms);
    (sb, daemon, path)
}

/// Host b stopped (SIGSTOP) for two seconds in the middle of a real-time run, then let go:
/// its robots hold still, the silence is reported, and its agents resume to convergence.
#[test]
fn a_silent_host_holds_its_robots_still_and_resumes() {
    let (mut sb, daemon, _config) = paced_split("silent", &[], 1500);
    daemon.signal(libc::SIGSTOP);
    std::thread::sleep(Duration::from_millis(2000));
    daemon.signal(libc::SIGCONT);
    let done = sb.wait(Duration::from_secs(120));
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    let report = sb.report();
    assert_eq!(report["outcome"]["verdict"], "converged");
    // Two seconds at 200 Hz: hundreds of ticks without a command from b's robots; once b
    // is silent the bridge drops their command ports and the world counts them absent.
    for id in [3, 4] {
        let a = agent(&report, id);
        let count = |field: &str| a[field].as_u64().unwrap();
        let without = count("deadline_misses") + count("absent_ticks");
        assert!(
            without > 100 && count("absent_ticks") > 0,
            "robot {id}: {a}"
        );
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
    let timeout = (
        "robots = [3, 4]",
        "robots = [3, 4]\nsilence_timeout_s = 1.0",
    );
    let (mut sb, mut daemon, _config) = paced_split("lost", &[timeout], 1000);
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
    let (mut sb, first, path) = paced_split("restart", &[], 1500);
    first.signal(libc::SIGKILL);
    std::thread::sleep(Duration::from_millis(2000));
    let second = Daemon::start(&sb, path.path(), "b", 2);
    let done = sb.wait(Duration::from_secs(120));
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    assert_eq!(sb.report()["outcome"]["verdict"], "converged");
    assert!(second.text().contains("starting the agents"));
    let hosts = sb.hosts();
    let silences = hosts["hosts"][0]["silences"].as_array().unwrap();
    assert_eq!(silences.len(), 1, "{hosts}");
    assert!(silences[0]["to_s"].is_number(), "{hosts}");
    drop(first);
}
