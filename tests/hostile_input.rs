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

/// The Unix-socket world's address in `sb`'s run, once the run is going (the agents are in).
fn world_socket_mid_run(sb: &Sandbox) -> std::path::PathBuf {
    let world = sb.root.join("uds").join("world");
    let until = Instant::now() + Duration::from_secs(60);
    while !world.exists() {
        assert!(Instant::now() < until, "the world's socket never appeared");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(500));
    world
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
    let world = world_socket_mid_run(&sb);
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

/// Commands forged for robot index 1 from a socket that is not robot 1's (an unbound one),
/// in real-time mode over Unix sockets: the world refuses and counts them by their sender
/// (before their tick is looked at), keeps ticking, and stops with exit 0 at the run's end.
#[test]
fn a_command_from_another_socket_is_refused_in_real_time() {
    let cfg = common::ConfigCopy::edited(
        "paper-fig2-d-large.toml",
        &[("max_ticks = 100000", "max_ticks = 600")],
    );
    let mut sb = Sandbox::new("future-tick");
    sb.spawn(&["run", cfg.arg(), "--transport", "uds", "--rate", "200"]);
    let world = world_socket_mid_run(&sb);
    let rogue = UnixDatagram::unbound().unwrap();
    rogue
        .send_to(&forged_command(1, 100_000), &world)
        .expect("send the forged command");
    let done = sb.wait(Duration::from_secs(120));
    // 600 ticks at 200 Hz end in timeout (exit 1), not in a world that died (exit 3).
    assert_eq!(done.code, 1, "{}\n{}", done.stdout, done.stderr);
    let report = sb.report();
    assert_eq!(report["outcome"]["verdict"], "timeout", "{report:#}");
    assert_eq!(report["world_exit"], "exit status: 0", "{report:#}");
    let refused = &report["refused_input"];
    assert_eq!(refused["total"], 1, "{refused:#}");
    assert_eq!(
        refused["reasons"]["datagram not from the robot's socket"], 1,
        "{refused:#}"
    );
    sb.assert_clean();
}

/// Agents that label every command a tick ahead of the observation it answers (the
/// documents' agent, tests/fixtures/docs_agent.py, with its `--answer-ahead 1` fault), in
/// real time over Unix sockets: the world refuses each such command and counts it against
/// its robot, the robots hold still, and the world keeps ticking until the verdict (exit 0).
#[test]
fn commands_for_a_future_tick_are_refused_in_real_time() {
    let agent =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/docs_agent.py");
    let table = format!(
        "[agent]\ncommand = [\"python3\", {:?}, \"--answer-ahead\", \"1\"]\ntransports = [\"uds\"]\n\n[formation]\n",
        agent.display().to_string()
    );
    let cfg = common::ConfigCopy::edited(
        "paper-fig2-d-large.toml",
        &[
            ("max_ticks = 100000", "max_ticks = 400"),
            ("[formation]\n", &table),
        ],
    );
    let mut sb = Sandbox::new("future-tick");
    let done = sb.run(&["run", cfg.arg(), "--transport", "uds", "--rate", "200"]);
    assert_eq!(done.code, 1, "{}\n{}", done.stdout, done.stderr);
    let report = sb.report();
    // Every robot holds still: trapped, judged by the states (not a world that died).
    assert_eq!(report["outcome"]["verdict"], "trapped", "{report:#}");
    assert_eq!(report["world_exit"], "exit status: 0", "{report:#}");
    let refused = &report["refused_input"];
    let future = refused["reasons"]["command for a tick not yet observed"]
        .as_u64()
        .unwrap_or(0);
    assert!(future > 100, "{refused:#}");
    for id in ["1", "2", "3", "4"] {
        assert!(
            refused["robots"][id].as_u64().unwrap_or(0) > 0,
            "robot {id}: {refused:#}"
        );
    }
    // The line under the verdict says why the robots held still.
    assert!(
        done.stdout.contains("the world refused input from robot 1")
            && done.stdout.contains("command for a tick not yet observed"),
        "{}",
        done.stdout
    );
    // Nothing they sent moved a robot.
    let rows = common::trajectory(&sb.out);
    let first: Vec<_> = rows.iter().take(4).map(|r| (r.x, r.y)).collect();
    let last: Vec<_> = rows
        .iter()
        .rev()
        .take(4)
        .rev()
        .map(|r| (r.x, r.y))
        .collect();
    assert_eq!(first, last, "the robots moved");
    sb.assert_clean();
}

/// A command for robot index `index` and tick `tick`, velocity (0.5, 0.5), as a datagram.
fn forged_command(index: u32, tick: u64) -> Vec<u8> {
    let forged = swarm::wire::messages::Command {
        tick,
        velocity: [0.5, 0.5],
        observation_received_ns: 0,
        sent_ns: 0,
    };
    let mut datagram = Vec::new();
    swarm::wire::uds::encode_command(&mut datagram, index, &forged);
    datagram
}

/// Another process of the same user sends, mid-run, a command for robot index 1 for every
/// tick of the run from an unbound socket (so whichever tick the world is at, one of them is
/// for it): every one is refused for its sender, and the trajectory is the one without them.
/// Only robot 1's own socket `a1` speaks for robot 1.
#[test]
fn commands_forged_for_a_robot_from_another_socket_change_nothing() {
    let path = config("paper-fig2-d-large.toml");
    let mut reference = Sandbox::new("forged-ref");
    let done = reference.run(&["run", path.to_str().unwrap(), "--transport", "uds"]);
    assert_eq!(done.code, 0, "{}", done.stderr);

    let mut sb = Sandbox::new("forged");
    common::spawn_paced_uds(&mut sb, &path);
    let world = world_socket_mid_run(&sb);
    let rogue = UnixDatagram::unbound().unwrap();
    let sent: u64 = 2000; // the run converges in 1,366 ticks
    for tick in 0..sent {
        rogue
            .send_to(&forged_command(1, tick), &world)
            .expect("send a forged command");
    }
    let done = sb.wait(Duration::from_secs(120));
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    let report = sb.report();
    assert_eq!(report["outcome"]["verdict"], "converged");
    let refused = &report["refused_input"];
    assert_eq!(
        refused["reasons"]["datagram not from the robot's socket"], sent,
        "{refused:#}"
    );
    let a = std::fs::read(sb.out.join("trajectory.csv")).unwrap();
    let b = std::fs::read(reference.out.join("trajectory.csv")).unwrap();
    assert!(a == b, "the forged commands changed the trajectory");
    sb.assert_clean();
    reference.assert_clean();
}
