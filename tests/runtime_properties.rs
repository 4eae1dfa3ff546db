//! Properties of the multi-process runtime, through the real binaries: determinism, equality
//! with the in-process simulation, and the sensing rule as the agents actually saw it.

mod common;

use std::collections::{BTreeMap, BTreeSet};

use common::{config, trajectory, Sandbox};
use swarm::config::model::{Scenario, Task};

fn run(name: &str, extra: &[&str]) -> Sandbox {
    common::run_to_verdict(name.trim_end_matches(".toml"), &config(name), extra)
}

fn csv(sb: &Sandbox) -> Vec<u8> {
    common::trajectory_bytes(sb)
}

#[test]
fn two_runs_of_one_config_give_byte_identical_trajectories() {
    let a = run("paper-fig2-d-large.toml", &[]);
    let b = run("paper-fig2-d-large.toml", &[]);
    assert!(csv(&a).len() > 1000);
    assert!(csv(&a) == csv(&b), "trajectories differ between two runs");
}

#[test]
fn processes_and_in_process_simulation_agree_to_the_last_bit() {
    for name in ["paper-fig2-d-small.toml", "paper-fig1-reaches-goal.toml"] {
        let processes = run(name, &[]);
        let mut sim = Sandbox::new("sim");
        let path = config(name);
        let done = sim.run(&["simulate", path.to_str().unwrap()]);
        assert!(done.code == 0 || done.code == 1, "{}", done.stderr);
        assert!(
            csv(&processes) == csv(&sim),
            "{name}: run and simulate differ"
        );
        assert_eq!(processes.report()["outcome"], sim.report()["outcome"]);
    }
}

#[test]
fn a_slow_agent_is_waited_for_and_no_unanswered_board_counts_as_its_answer() {
    // Robot 2 answers each observation 8 ms late: the world looks at every robot's command
    // (board, then queue) each 5 ms while it waits, so it reads robot 2's board before its
    // agent wrote tick 0. The board's first value must not pass for an answer (an all-zero
    // command did: robot 2 held still at tick 0 and the trajectory left the simulation's).
    let name = "paper-fig2-d-small.toml";
    let cfg = common::ConfigCopy::edited(name, &[("max_ticks = 200000", "max_ticks = 200")]);
    let mut slow = Sandbox::new("slow-agent");
    let done = slow.run(&["run", cfg.arg(), "--agent-delay", "2:8000"]);
    assert!(done.code == 0 || done.code == 1, "{}", done.stderr);
    slow.assert_clean();
    let misses: u64 = slow.report()["agents"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["deadline_misses"].as_u64().unwrap())
        .sum();
    assert_eq!(
        misses, 0,
        "an 8 ms answer is well inside the lockstep deadline"
    );
    let mut sim = Sandbox::new("slow-agent-sim");
    let done = sim.run(&["simulate", cfg.arg()]);
    assert!(done.code == 0 || done.code == 1, "{}", done.stderr);
    assert!(
        csv(&slow) == csv(&sim),
        "a slow agent's run differs from the in-process simulation"
    );
}

/// One row of an agent's observation log.
struct Seen {
    tick: u64,
    id: u32,
    flags: u32,
    x: f64,
    y: f64,
    offset: (f64, f64),
}

fn observations(sb: &Sandbox, id: u32) -> Vec<Seen> {
    common::observation_log(sb, id)
        .into_iter()
        .map(|f| Seen {
            tick: f[0].parse().unwrap(),
            id: f[1].parse().unwrap(),
            flags: f[2].parse().unwrap(),
            x: f[3].parse().unwrap(),
            y: f[4].parse().unwrap(),
            offset: (f[6].parse().unwrap(), f[7].parse().unwrap()),
        })
        .collect()
}

/// Checks, tick by tick, that each agent received exactly its communication set, the robots
/// with β_ij < d and the obstacles with β_o < d, at their true positions — computed here from
/// the trajectory, independently of the world's code.
fn audit(name: &str) -> usize {
    let sb = run(name, &["--record-observations"]);
    let scn = Scenario::load(&config(name)).unwrap();
    let rows = trajectory(&sb.out);
    let n = scn.robots.len();
    let d = scn.sensing_threshold;
    let r0 = scn.robot_radius();
    let mut neighbours: BTreeMap<(usize, usize), (f64, f64)> = BTreeMap::new();
    if let Task::Formation { edges, .. } = &scn.task {
        for e in edges {
            neighbours.insert((e.i, e.j), (e.offset.x, e.offset.y));
            neighbours.insert((e.j, e.i), (-e.offset.x, -e.offset.y));
        }
    }
    let mut sensed_entries = 0;
    for (i, robot) in scn.robots.iter().enumerate() {
        let seen = observations(&sb, robot.id);
        let mut by_tick: BTreeMap<u64, Vec<&Seen>> = BTreeMap::new();
        for s in &seen {
            by_tick.entry(s.tick).or_default().push(s);
        }
        let ticks = rows.len() / n;
        assert!(
            by_tick.len() >= ticks,
            "agent {} saw {} of {ticks} ticks",
            robot.id,
            by_tick.len()
        );
        for (&tick, entries) in by_tick.iter().filter(|(&t, _)| (t as usize) < ticks) {
            let at = &rows[tick as usize * n..(tick as usize + 1) * n];
            let me = at[i];
            let own = entries[0];
            assert_eq!(
                (own.id, own.flags, own.x, own.y),
                (robot.id, 0, me.x, me.y),
                "tick {tick}: own position"
            );
            let mut expected = BTreeSet::new();
            for (k, o) in scn.obstacles().iter().enumerate() {
                let beta =
                    (me.x - o.center.x).powi(2) + (me.y - o.center.y).powi(2) - o.radius * o.radius;
                if beta < d {
                    expected.insert((
                        4 | 2,
                        k as u32,
                        o.center.x.to_bits(),
                        o.center.y.to_bits(),
                        0u64,
                        0u64,
                    ));
                }
            }
            for (j, other) in at.iter().enumerate().filter(|(j, _)| *j != i) {
                let beta = (me.x - other.x).powi(2) + (me.y - other.y).powi(2) - 4.0 * r0 * r0;
                let sensed = beta < d;
                let comm = neighbours.get(&(i, j));
                if !sensed && comm.is_none() {
                    continue;
                }
                let flags = u32::from(comm.is_some()) | if sensed { 2 } else { 0 };
                let (ox, oy) = comm.copied().unwrap_or((0.0, 0.0));
                expected.insert((
                    flags,
                    other.id,
                    other.x.to_bits(),
                    other.y.to_bits(),
                    ox.to_bits(),
                    oy.to_bits(),
                ));
            }
            let got: BTreeSet<_> = entries[1..]
                .iter()
                .map(|s| {
                    (
                        s.flags,
                        s.id,
                        s.x.to_bits(),
                        s.y.to_bits(),
                        s.offset.0.to_bits(),
                        s.offset.1.to_bits(),
                    )
                })
                .collect();
            assert_eq!(
                got.len(),
                entries.len() - 1,
                "tick {tick}: duplicate entries for agent {}",
                robot.id
            );
            assert_eq!(
                got, expected,
                "tick {tick}: agent {} saw the wrong set",
                robot.id
            );
            sensed_entries += got.iter().filter(|e| e.0 & 2 != 0).count();
        }
    }
    sensed_entries
}

#[test]
fn formation_agents_receive_exactly_their_communication_and_sensed_sets() {
    let sensed = audit("paper-fig2-d-large.toml");
    assert!(
        sensed > 0,
        "the audit must cover ticks where robots sensed each other"
    );
}

#[test]
fn navigation_agent_receives_exactly_the_obstacles_it_senses() {
    let sensed = audit("paper-fig1-reaches-goal.toml");
    assert!(
        sensed > 0,
        "the audit must cover ticks where the robot sensed an obstacle"
    );
}

/// Whether this machine lets a process take SCHED_FIFO priority 1 (root with CAP_SYS_NICE,
/// or an RLIMIT_RTPRIO): probed on a thread of its own, which ends with its policy.
fn fifo_permitted() -> bool {
    swarm::ops::fifo_priority::probe(1).is_ok()
}

#[test]
fn a_world_under_sched_fifo_ticks_the_same_trajectory_or_is_refused_with_the_reason() {
    let plain = run("paper-fig2-d-large.toml", &[]);
    let mut sb = Sandbox::new("fifo");
    let path = config("paper-fig2-d-large.toml");
    let done = sb.run(&["run", path.to_str().unwrap(), "--world-priority", "1"]);
    let world_log = std::fs::read_to_string(sb.out.join("logs/world.log")).unwrap_or_default();
    if fifo_permitted() {
        assert!(done.code == 0 || done.code == 1, "{}", done.stderr);
        assert!(
            world_log.contains("ticking under SCHED_FIFO"),
            "world log: {world_log}"
        );
        assert!(
            csv(&sb) == csv(&plain),
            "a real-time priority changed the trajectory"
        );
    } else {
        // Refused before anything starts, with the reason.
        assert_eq!(done.code, 2, "{}", done.stderr);
        assert!(
            done.stderr.contains("SCHED_FIFO priority 1 refused"),
            "{}",
            done.stderr
        );
    }
    sb.assert_clean();
    // Out of range: refused by the command line, nothing started.
    let mut bad = Sandbox::new("fifo-bad");
    let done = bad.run(&["run", path.to_str().unwrap(), "--world-priority", "100"]);
    assert_eq!(done.code, 2, "{}", done.stderr);
    assert!(done.stderr.contains("--world-priority"), "{}", done.stderr);
}

/// A real-time run leaves the world's own count beside the report: `timing.json`, in which a
/// tick that started late counts for every robot, so it never counts fewer misses than the
/// report's robots that held still (and lockstep runs leave no such file).
#[test]
fn a_real_time_run_leaves_the_worlds_count_of_misses_beside_the_report() {
    let sb = run("paper-fig2-d-large.toml", &["--rate", "1000"]);
    let report = sb.report();
    let timing: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sb.out.join("timing.json")).unwrap())
            .unwrap();
    let number = |key: &str| {
        timing[key]
            .as_u64()
            .unwrap_or_else(|| panic!("{key}: {timing}"))
    };
    let held_still: u64 = report["agents"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["deadline_misses"].as_u64().unwrap())
        .sum();
    assert!(
        number("ticks") >= report["ticks"].as_u64().unwrap(),
        "{timing}"
    );
    assert!(
        number("misses") >= held_still,
        "world {timing}, report {held_still}"
    );
    assert!(number("overruns") <= number("ticks"), "{timing}");
    let fraction = timing["miss_fraction"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&fraction), "{timing}");
    assert!(timing["jitter_us"]["p50"].as_f64().is_some(), "{timing}");
    let lockstep = run("paper-fig2-d-large.toml", &[]);
    assert!(!lockstep.out.join("timing.json").exists());
}
