//! Agents that are programs of the user's own, through the real binaries: the two example
//! controllers of `examples/` run from their shipped configs; any program can be a robot's
//! agent (a mixed swarm moves exactly as the built-in one when the program runs the same
//! law); and bad programs get clear outcomes: not found (exit 2 at `check`), exiting at once
//! (named with its exit status and its log), never connecting (exit 3 within the config's
//! connect timeout, naming the robot).

mod common;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use common::{config, edit, trajectory, ConfigCopy, Sandbox};

/// Where cargo put the example `name` (built by `cargo test`, beside the binaries).
fn example(name: &str) -> PathBuf {
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_supervisor"));
    let path = bin.with_file_name("examples").join(name);
    assert!(path.exists(), "{} is not built", path.display());
    path
}

/// Shipped config `name` with its relative example path made absolute (the copy lives in
/// another directory), and every further edit applied.
fn copy_with_examples(name: &str, edits: &[(&str, &str)]) -> ConfigCopy {
    let mut text = std::fs::read_to_string(config(name)).unwrap();
    for program in ["rendezvous", "leader_follower", "paper_law"] {
        let relative = format!("\"../target/release/examples/{program}\"");
        if text.contains(&relative) {
            let absolute = format!("{:?}", example(program).display().to_string());
            text = text.replace(&relative, &absolute);
        }
    }
    for (from, to) in edits {
        text = edit(&text, from, to);
    }
    ConfigCopy::write(name, &text)
}

#[test]
fn rendezvous_example_gathers_the_robots_without_collision() {
    example("rendezvous");
    let mut sb = Sandbox::new("rendezvous");
    let path = config("rendezvous.toml");
    let done = sb.run(&["run", path.to_str().unwrap()]);
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    let report = sb.report();
    assert_eq!(report["outcome"]["verdict"], "converged");
    assert!(report["summary"]
        .as_str()
        .unwrap()
        .contains("of the robots' centroid"));
    assert!(
        report["bound"].is_null(),
        "no bound applies to a user's task"
    );
    let separation = report["measures"]["min_separation"].as_f64().unwrap();
    assert!(
        separation > 0.02,
        "bodies of radius 0.01 came within {separation}"
    );
    for agent in report["agents"].as_array().unwrap() {
        assert_eq!(agent["exit"], "exit status: 0", "{agent}");
    }
    // The robots met: all six end within the tolerance 0.05 of the start centroid
    // (1/60, 1/60), which the ring law keeps.
    let rows = trajectory(&sb.out);
    let last = &rows[rows.len() - 6..];
    for r in last {
        let d = ((r.x - 1.0 / 60.0).powi(2) + (r.y - 1.0 / 60.0).powi(2)).sqrt();
        assert!(d < 0.05, "robot {} ends {d} from the centroid", r.id);
    }
    sb.assert_clean();
}

#[test]
fn leader_follower_example_reaches_the_goal_past_the_obstacle() {
    example("leader_follower");
    let mut sb = Sandbox::new("leader-follower");
    let path = config("leader-follower.toml");
    let done = sb.run(&["run", path.to_str().unwrap()]);
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    assert_eq!(sb.report()["outcome"]["verdict"], "converged");
    let rows = trajectory(&sb.out);
    // No body ever touched the obstacle (centre (0, 1), radius 0.5, bodies 0.1).
    let clearance = rows
        .iter()
        .map(|r| (r.x.powi(2) + (r.y - 1.0).powi(2)).sqrt() - 0.6)
        .fold(f64::INFINITY, f64::min);
    assert!(clearance > 0.0, "a body touched the obstacle: {clearance}");
    // The leader is at its goal, the followers at their offsets behind it.
    let last = &rows[rows.len() - 3..];
    let leader = last.iter().find(|r| r.id == 1).unwrap();
    assert!(
        (leader.x - 4.0).abs() < 1e-3 && leader.y.abs() < 1e-3,
        "{leader:?}"
    );
    for (id, dy) in [(2, 0.5), (3, -0.5)] {
        let f = last.iter().find(|r| r.id == id).unwrap();
        assert!((f.x - 3.4).abs() < 2e-3 && (f.y - dy).abs() < 2e-3, "{f:?}");
    }
    sb.assert_clean();
}

#[test]
fn a_mixed_swarm_moves_exactly_as_the_built_in_one() {
    let mut built_in = Sandbox::new("mixed-ref");
    let path = config("paper-fig2-d-large.toml");
    assert_eq!(built_in.run(&["run", path.to_str().unwrap()]).code, 0);
    let program = format!("{:?}", example("paper_law").display().to_string());
    let mixed = copy_with_examples(
        "paper-fig2-d-large.toml",
        &[("id = 3\n", &format!("id = 3\nagent = [{program}]\n"))],
    );
    for transport in ["iceoryx2", "uds"] {
        let mut sb = Sandbox::new(&format!("mixed-{transport}"));
        let done = sb.run(&["run", mixed.arg(), "--transport", transport]);
        assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
        let same = std::fs::read(sb.out.join("trajectory.csv")).unwrap()
            == std::fs::read(built_in.out.join("trajectory.csv")).unwrap();
        assert!(
            same,
            "{transport}: robot 3 as a user program changed the trajectory"
        );
        sb.assert_clean();
    }
    built_in.assert_clean();
}

#[test]
fn a_program_that_cannot_be_found_is_refused_by_check_and_run() {
    let cfg = copy_with_examples(
        "rendezvous.toml",
        &[("id = 2\n", "id = 2\nagent = [\"no-such-agent-program\"]\n")],
    );
    for command in ["check", "run"] {
        let mut sb = Sandbox::new(&format!("missing-{command}"));
        let done = sb.run(&[command, cfg.arg()]);
        assert_eq!(done.code, 2, "{command}: {}", done.stderr);
        assert!(
            done.stderr.contains("swarm.robots[1].agent")
                && done.stderr.contains("robot 2")
                && done.stderr.contains("no-such-agent-program"),
            "{command}: {}",
            done.stderr
        );
    }
}

#[test]
fn a_program_that_exits_at_once_is_named_with_its_status_and_log() {
    let cfg = copy_with_examples(
        "rendezvous.toml",
        &[(
            "id = 2\n",
            "id = 2\nagent = [\"/bin/sh\", \"-c\", \"echo no controller here >&2; exit 7\"]\n",
        )],
    );
    let mut sb = Sandbox::new("exits-at-once");
    let done = sb.run(&["run", cfg.arg()]);
    assert_eq!(done.code, 3, "{}", done.stdout);
    let summary = sb.report()["summary"]
        .as_str()
        .unwrap_or_default()
        .to_string();
    let text = format!("{}{summary}", done.stdout);
    assert!(
        text.contains("robot 2: agent exited with code 7") && text.contains("no controller here"),
        "{text}"
    );
    sb.assert_clean();
}

#[test]
fn a_program_that_never_connects_fails_within_the_connect_timeout() {
    let cfg = copy_with_examples(
        "rendezvous.toml",
        &[
            (
                "max_ticks = 5000\n",
                "max_ticks = 5000\nconnect_timeout_s = 2\n",
            ),
            ("id = 4\n", "id = 4\nagent = [\"sleep\", \"600\"]\n"),
        ],
    );
    let mut sb = Sandbox::new("never-connects");
    let started = Instant::now();
    let done = sb.run(&["run", cfg.arg()]);
    assert_eq!(done.code, 3, "{}", done.stdout);
    assert!(
        started.elapsed() < Duration::from_secs(60),
        "the run must end on the connect timeout"
    );
    assert!(
        done.stdout
            .contains("robots [4] never opened their command publisher"),
        "{}",
        done.stdout
    );
    sb.assert_clean();
}

/// The ring of six with the offsets c_ij = p_i − p_j of a hexagon of side 0.3, p_k at angle
/// 60°·(k−1), as `[[swarm.edges]]`.
const HEXAGON_RING: &str = "edges = [\
    { robots = [1, 2], offset = [0.15, -0.2598076211353316] },\
    { robots = [2, 3], offset = [0.3, 0.0] },\
    { robots = [3, 4], offset = [0.15, 0.2598076211353316] },\
    { robots = [4, 5], offset = [-0.15, 0.2598076211353316] },\
    { robots = [5, 6], offset = [-0.3, 0.0] },\
    { robots = [6, 1], offset = [-0.15, -0.2598076211353316] }]\n#";

#[test]
fn a_user_program_is_restarted_after_a_kill_and_a_hang() {
    let cfg = copy_with_examples(
        "rendezvous.toml",
        &[
            (
                "[swarm]\n",
                "[restart]\npolicy = \"on-failure\"\nmax_restarts = 3\nhang_ticks = 4\n\
             backoff = { initial_ms = 20, factor = 2.0, cap_ms = 500 }\n\n\
             [[faults]]\nrobot = 2\nat_tick = 100\nkind = \"kill\"\n\
             [[faults]]\nrobot = 5\nat_tick = 300\nkind = \"stop\"\n\n[swarm]\n",
            ),
            ("max_ticks = 5000\n", "max_ticks = 5000\ndeadline_ms = 25\n"),
            // A robot held still while the others gather to one point would be run into:
            // gather around a hexagon of radius 0.3 instead (its offsets on the ring).
            ("graph = \"ring\"", HEXAGON_RING),
            ("tolerance = 0.05", "tolerance = 0.31"),
            ("robot_radius = 0.01", "robot_radius = 0.1"),
        ],
    );
    let mut sb = Sandbox::new("user-restarts");
    let done = sb.run(&["run", cfg.arg()]);
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    let report = sb.report();
    assert_eq!(report["outcome"]["verdict"], "converged");
    let faults = report["faults"].as_array().unwrap();
    assert_eq!(faults.len(), 2, "{faults:#?}");
    for fault in faults {
        assert_eq!(fault["result"], "recovered", "{fault:#}");
    }
    // The restarted processes are the user's program again (their logs are its own).
    for (id, n) in [(2, 1), (5, 1)] {
        let log = sb.out.join(format!("logs/agent-{id}.restart{n}.log"));
        assert!(log.exists(), "{} missing", log.display());
    }
    sb.assert_clean();
}
