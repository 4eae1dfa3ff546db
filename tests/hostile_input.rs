//! Hostile bytes are counted, never fatal: a process that sends the Unix-socket world
//! garbage during a run (too short, unknown tags, wrong sizes, robots that do not exist)
//! changes nothing: every datagram is refused, counted by reason in the report, and the run
//! converges to the same trajectory as without it.

mod common;

use std::os::unix::net::UnixDatagram;
use std::time::{Duration, Instant};

use common::{config, Sandbox};
use swarm::wire::uds::{COMMAND, HELLO};

/// Garbage of every kind the decoder refuses, `k` varying the bytes.
fn garbage(k: u32) -> Vec<u8> {
    let command_size = 8 + 40;
    match k % 5 {
        0 => vec![0xff; 3], // shorter than tag + index
        1 => [0xdead_beef_u32.to_ne_bytes(), k.to_ne_bytes()].concat(), // unknown tag
        2 => {
            let mut b = vec![0u8; command_size + 1]; // a command one byte too long
            b[..4].copy_from_slice(&COMMAND.to_ne_bytes());
            b
        }
        3 => {
            let mut b = vec![7u8; command_size]; // a command for robot index 1,000,000
            b[..4].copy_from_slice(&COMMAND.to_ne_bytes());
            b[4..8].copy_from_slice(&1_000_000u32.to_ne_bytes());
            b
        }
        _ => [HELLO.to_ne_bytes(), (5000 + k).to_ne_bytes()].concat(), // hello of no robot
    }
}

#[test]
fn garbage_datagrams_are_counted_and_the_run_goes_on() {
    let path = config("paper-fig2-d-large.toml");
    let mut reference = Sandbox::new("hostile-ref");
    let done = reference.run(&[
        "run",
        path.to_str().unwrap(),
        "--transport",
        "uds",
        "--no-record",
    ]);
    assert_eq!(done.code, 0, "{}", done.stderr);
    assert_eq!(reference.report()["refused_input"]["total"], 0);

    let mut sb = Sandbox::new("hostile");
    common::spawn_paced_uds(&mut sb, &path);
    let world = sb.root.join("uds").join("world");
    let until = Instant::now() + Duration::from_secs(60);
    while !world.exists() {
        assert!(Instant::now() < until, "the world's socket never appeared");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(500)); // the agents are in, the run is going
    let rogue = UnixDatagram::unbound().unwrap();
    let sent = 100;
    for k in 0..sent {
        rogue.send_to(&garbage(k), &world).expect("send garbage");
    }
    let done = sb.wait(Duration::from_secs(120));
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    let report = sb.report();
    assert_eq!(report["outcome"]["verdict"], "converged");
    let refused = &report["refused_input"];
    assert_eq!(refused["total"], sent, "{refused:#}");
    for reason in [
        "agent datagram too short",
        "agent datagram not understood",
        "robot index out of range",
    ] {
        assert!(
            refused["reasons"][reason].as_u64().unwrap_or(0) > 0,
            "{reason}: {refused:#}"
        );
    }
    assert!(refused["first"].is_string(), "{refused:#}");
    let a = std::fs::read(sb.out.join("trajectory.csv")).unwrap();
    let b = std::fs::read(reference.out.join("trajectory.csv")).unwrap();
    assert!(a == b, "the garbage changed the trajectory");
    sb.assert_clean();
    reference.assert_clean();
}

/// The same for an agent: malformed observation datagrams sent to a built-in agent's socket
/// mid-run are dropped and logged by it, and the run converges to the same trajectory.
#[test]
fn garbage_observations_to_an_agent_are_dropped_and_the_run_goes_on() {
    let path = config("paper-fig2-d-large.toml");
    let mut reference = Sandbox::new("hostile-agent-ref");
    let done = reference.run(&["run", path.to_str().unwrap(), "--transport", "uds"]);
    assert_eq!(done.code, 0, "{}", done.stderr);
    common::agent_survives_garbage(
        "hostile-agent",
        &path,
        &reference,
        "refused a malformed datagram",
    );
    reference.assert_clean();
}
