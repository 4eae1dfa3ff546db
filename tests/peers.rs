//! The peer runtimes the benchmark compares iceoryx2 with carry exactly the same lockstep
//! work: a 4-robot formation for 200 ticks gives iceoryx2's trajectory.csv byte for byte
//! over Zenoh pub/sub, with Zenoh's defaults and with express messages, and leaves nothing
//! of the run behind.
//!
//! Built only with the `zenoh` feature (the peer transports are kept out of the default
//! build).

#![cfg(feature = "zenoh")]

mod common;

use common::{ConfigCopy, Sandbox};

/// Four robots in a ring formation that does not converge within 200 ticks: every tick
/// carries real work, and the run ends on its tick limit (exit 1, "timeout").
const RING4: &str = "version = 1
description = \"four robots, 200 ticks\"
[run]
dt = 0.001
max_ticks = 200
[repulsive]
k_r = 1e-6
d = 0.01
[convergence]
tolerance = 1e-300
speed_tolerance = 1e-300
hold_time = 1.0
[formation]
robot_radius = 0.01
gain = 1.0
[[formation.robots]]
id = 1
start = [0.8, 0.0]
[[formation.robots]]
id = 2
start = [0.0, 0.8]
[[formation.robots]]
id = 3
start = [-0.8, 0.0]
[[formation.robots]]
id = 4
start = [0.0, -0.8]
[[formation.edges]]
robots = [1, 2]
offset = [0.4, -0.4]
[[formation.edges]]
robots = [2, 3]
offset = [0.4, 0.4]
[[formation.edges]]
robots = [3, 4]
offset = [-0.4, 0.4]
";

/// Runs the ring over `transport`; returns its sandbox once the run has ended on its tick
/// limit with every agent exiting 0 and nothing refused.
fn run_over(transport: &str) -> Sandbox {
    let config = ConfigCopy::write("ring4.toml", RING4);
    let mut sb = Sandbox::new(&format!("peers-{transport}"));
    let done = sb.run(&["run", config.arg(), "--no-record", "--transport", transport]);
    assert_eq!(
        done.code, 1,
        "{transport}: {}\n{}",
        done.stdout, done.stderr
    );
    let report = sb.report();
    assert_eq!(report["outcome"]["verdict"], "timeout", "{report:#}");
    assert_eq!(
        report["transport"],
        format!("{transport}, event wait"),
        "{report:#}"
    );
    for agent in report["agents"].as_array().unwrap() {
        assert_eq!(agent["exit"], "exit status: 0", "{transport}: {agent}");
    }
    sb
}

#[test]
fn zenoh_pubsub_gives_the_iceoryx2_trajectory_byte_for_byte_with_either_setting() {
    let reference = run_over("iceoryx2");
    let theirs = std::fs::read(reference.out.join("trajectory.csv")).unwrap();
    assert_eq!(common::trajectory(&reference.out).len(), 4 * 200);
    for transport in ["zenoh-pubsub", "zenoh-pubsub-express"] {
        let sb = run_over(transport);
        let ours = std::fs::read(sb.out.join("trajectory.csv")).unwrap();
        assert!(
            ours == theirs,
            "{transport}'s trajectory differs from iceoryx2's ({} bytes against {})",
            ours.len(),
            theirs.len()
        );
        sb.assert_clean();
    }
    reference.assert_clean();
}
