//! A slow controller is named: robot 1's agent waits 20 ms before each answer in lockstep
//! (the others answer in microseconds). It still answers every tick, so nothing counts it as
//! hung, but the report's `slow_agents` and the lines under the verdict name it, with its mean
//! answer time against the swarm's median; a run without one names none.

mod common;

use common::{ConfigCopy, Sandbox};

#[test]
fn a_robot_answering_far_slower_than_the_others_is_named() {
    let cfg = ConfigCopy::edited(
        "paper-fig2-d-large.toml",
        &[("max_ticks = 100000", "max_ticks = 150")],
    );
    let mut sb = Sandbox::new("slow-agent");
    let done = sb.run(&["run", cfg.arg(), "--no-record", "--agent-delay", "1:20000"]);
    assert_eq!(done.code, 1, "150 ticks end in timeout: {}", done.stderr);
    let report = sb.report();
    let slow = report["slow_agents"].as_array().expect("slow_agents");
    assert_eq!(slow.len(), 1, "{slow:?}");
    assert_eq!(slow[0]["id"], 1);
    assert!(
        slow[0]["mean_answer_us"].as_f64().unwrap() >= 20_000.0,
        "{slow:?}"
    );
    assert!(
        done.stdout.contains("robot 1: a slow controller"),
        "{}",
        done.stdout
    );
    sb.assert_clean();

    let mut quick = Sandbox::new("quick-agents");
    let done = quick.run(&["run", cfg.arg(), "--no-record"]);
    assert_eq!(done.code, 1, "{}", done.stderr);
    assert!(quick.report().get("slow_agents").is_none());
    assert!(!done.stdout.contains("slow controller"), "{}", done.stdout);
    quick.assert_clean();
}
