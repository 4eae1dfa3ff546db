//! A world that makes no progress is noticed: SIGSTOP the world mid-run. Stopped past the
//! warning limit and let go, the run still converges and the report records the stall;
//! stopped past the failure limit, the run fails naming the stall. A world stopped before
//! its first tick fails the run once the first state is overdue (run::world_stall's
//! first_state_deadline), instead of leaving the supervisor waiting for ever.

mod common;

use std::time::Duration;

use common::{runs, ConfigCopy, Sandbox};

/// The world process of the supervisor `sb` runs.
fn world_pid(sb: &mut Sandbox) -> i32 {
    let supervisor = sb.child().pid();
    common::procs::children_of(supervisor)
        .into_iter()
        .find(|(_, comm, _)| comm == "world")
        .map(|(pid, _, _)| pid)
        .expect("the run's world process")
}

fn signal(pid: i32, sig: libc::c_int) {
    // SAFETY: kill only sends a signal to a process of this test's own run.
    assert_eq!(unsafe { libc::kill(pid, sig) }, 0, "kill {pid} {sig}");
}

/// Waits for the run of `sb` to end: exit 3, verdict `failed`, a reason with every one of
/// `words`, and nothing of the run left behind.
fn fails_naming(sb: &mut Sandbox, words: &[&str]) {
    let done = sb.wait(Duration::from_secs(120));
    assert_eq!(done.code, 3, "{}\n{}", done.stdout, done.stderr);
    let report = sb.report();
    assert_eq!(report["outcome"]["verdict"], "failed");
    let reason = report["outcome"]["reason"].as_str().unwrap_or_default();
    assert!(
        words.iter().all(|w| reason.contains(w)),
        "the reason names {words:?}: {report:#}"
    );
    sb.assert_clean();
}

#[test]
fn a_stopped_world_is_reported_and_past_the_limit_fails_the_run() {
    let cfg = runs::slow_converging();
    // Stopped for 3 s with a 1 s warning limit: reported, and the run converges.
    let mut sb = Sandbox::new("stall-warn");
    sb.spawn(&["run", cfg.arg(), "--no-record", "--world-stall-warn", "1"]);
    runs::wait_until_ticking(&mut sb, 20_000);
    let world = world_pid(&mut sb);
    signal(world, libc::SIGSTOP);
    std::thread::sleep(Duration::from_secs(3));
    signal(world, libc::SIGCONT);
    let done = sb.wait(Duration::from_secs(300));
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    let report = sb.report();
    assert_eq!(report["outcome"]["verdict"], "converged");
    let stalls = report["world_stalls"].as_array().expect("world_stalls");
    assert_eq!(stalls.len(), 1, "{stalls:?}");
    assert!(stalls[0]["seconds"].as_f64().unwrap() >= 2.5, "{stalls:?}");
    assert!(
        done.stderr.contains("the world has made no progress")
            && done.stdout.contains("world stalled"),
        "{}\n{}",
        done.stdout,
        done.stderr
    );
    sb.assert_clean();

    // Stopped for good with a 2 s limit: the run fails, naming the stall.
    let mut sb = Sandbox::new("stall-fail");
    sb.spawn(&[
        "run",
        cfg.arg(),
        "--no-record",
        "--world-stall-warn",
        "1",
        "--world-stall-limit",
        "2",
    ]);
    runs::wait_until_ticking(&mut sb, 20_000);
    let world = world_pid(&mut sb);
    signal(world, libc::SIGSTOP);
    fails_naming(
        &mut sb,
        &["the world made no progress", "--world-stall-limit"],
    );
}

#[test]
fn a_world_stopped_before_its_first_tick_fails_the_run_when_the_first_state_is_overdue() {
    // Robot 2's agent starts 2 s late, so the world is still waiting for it (connect
    // timeout 3 s) when it is stopped: no state ever comes. The deadline is 3 s + 10 s +
    // 16 x 50 ms after the spawn.
    let paper_law = std::path::PathBuf::from(env!("CARGO_BIN_EXE_supervisor"))
        .with_file_name("examples")
        .join("paper_law");
    let late = format!(
        "id = 2\nagent = [\"/bin/sh\", \"-c\", \"sleep 2; exec \\\"$0\\\" \\\"$@\\\"\", {:?}]\n",
        paper_law.display().to_string()
    );
    let cfg = ConfigCopy::edited(
        "grid16.toml",
        &[
            ("[run]\n", "[run]\nconnect_timeout_s = 3.0\n"),
            ("id = 2\n", &late),
        ],
    );
    let mut sb = Sandbox::new("stall-first");
    sb.spawn(&["run", cfg.arg(), "--no-record"]);
    // The supervisor starts the agents as the world creates their services: once the
    // last robot's agent has a log, the world has created everything and waits for robot 2.
    let started = std::time::Instant::now();
    while !sb.out.join("logs/agent-16.log").exists() {
        assert!(
            started.elapsed() < Duration::from_secs(10),
            "no agent started"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    let world = world_pid(&mut sb);
    signal(world, libc::SIGSTOP);
    fails_naming(&mut sb, &["no state from the world", "logs/world.log"]);
}
