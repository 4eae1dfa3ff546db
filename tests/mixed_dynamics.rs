//! A swarm of mixed dynamics through the real processes: robots whose entries carry their own
//! `world` table (a double integrator, a single integrator, a unicycle with its own turn
//! limit) among `[world]`'s unicycles. Each robot honours its own limits at every tick (read
//! back from `trajectory.csv`, whose rows hold the union of the motion columns, empty where
//! a robot has no such state), the self entry of each observation follows the robot's own
//! dynamics, report.json names every robot of its own, and the replay of run.mcap rebuilds
//! trajectory.csv byte for byte.

mod common;

use common::{ConfigCopy, Sandbox};
use swarm::config::model::Scenario;
use swarm::run::stepper::Stepper;
use swarm::wire::messages::{FLAG_DOUBLE_INTEGRATOR, FLAG_SELF, FLAG_UNICYCLE};

const DT: f64 = 0.005;

/// Each robot's limits in the config below, by id: (dynamics, speed, turn rate, accel).
const LIMITS: [(u32, &str, f64, f64, f64); 4] = [
    (1, "unicycle", 0.05, 20.0, f64::INFINITY),
    (2, "double-integrator", 0.03, f64::INFINITY, 0.05),
    (3, "unicycle", 0.05, 5.0, f64::INFINITY),
    (4, "single-integrator", 0.02, f64::INFINITY, f64::INFINITY),
];

/// paper-fig2-unicycle cut to 600 ticks, robots 2 to 4 with their own dynamics or limits.
fn mixed() -> ConfigCopy {
    ConfigCopy::edited(
        "paper-fig2-unicycle.toml",
        &[
            ("max_ticks = 100000", "max_ticks = 600"),
            (
                "start = [0.007, -0.018]",
                "start = [0.007, -0.018]\nworld = { dynamics = \"double-integrator\", max_speed = 0.03, max_accel = 0.05 }",
            ),
            (
                "start = [-0.007, 0.009]",
                "start = [-0.007, 0.009]\nworld = { max_turn_rate = 5.0 }",
            ),
            (
                "start = [0.015, 0.024]",
                "start = [0.015, 0.024]\nworld = { dynamics = \"single-integrator\", max_speed = 0.02 }",
            ),
        ],
    )
}

/// `trajectory.csv`'s rows, an empty field as `None`.
fn rows(sb: &Sandbox) -> Vec<Vec<Option<f64>>> {
    let text = std::fs::read_to_string(sb.out.join("trajectory.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("tick,time,id,x,y,vx,vy,heading,v,omega,ax,ay")
    );
    lines
        .map(|l| l.split(',').map(|f| f.parse().ok()).collect())
        .collect()
}

fn wrapped(angle: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    angle - tau * (angle / tau).round()
}

#[test]
fn each_robot_of_a_mixed_swarm_honours_its_own_limits_at_every_tick() {
    let config = mixed();
    let sb = common::run_to_verdict("mixed-dynamics", config.path(), &[]);
    let rows = rows(&sb);
    assert_eq!(rows.len(), 4 * 600);
    let tight = 1.0 + 1e-9;
    // The largest speed, turn rate and acceleration each robot reached.
    let mut reached = [[0.0f64; 3]; 4];
    for (a, b) in rows.iter().zip(rows.iter().skip(4)) {
        let at = |r: &Vec<Option<f64>>, c: usize| r[c].unwrap();
        let k = (at(a, 2) as usize) - 1;
        assert_eq!(a[2], b[2], "rows out of order");
        let (_, dynamics, max_speed, max_turn, max_accel) = LIMITS[k];
        let speed = (at(b, 3) - at(a, 3)).hypot(at(b, 4) - at(a, 4)) / DT;
        assert!(
            speed <= max_speed * tight,
            "robot {}: {speed} at {a:?}",
            k + 1
        );
        let (turn_columns, accel_columns) = (a[7..10].to_vec(), a[10..12].to_vec());
        match dynamics {
            "unicycle" => {
                assert!(accel_columns.iter().all(Option::is_none), "{a:?}");
                let turn = wrapped(at(b, 7) - at(a, 7)).abs() / DT;
                assert!(turn <= max_turn * tight, "robot {}: {turn} at {a:?}", k + 1);
                assert!(at(a, 8).abs() <= max_speed && at(a, 9).abs() <= max_turn);
                reached[k][1] = reached[k][1].max(turn);
            }
            "double-integrator" => {
                assert!(turn_columns.iter().all(Option::is_none), "{a:?}");
                let accel = (at(b, 5) - at(a, 5)).hypot(at(b, 6) - at(a, 6)) / DT;
                assert!(accel <= max_accel * tight, "robot 2: {accel} at {a:?}");
                assert!(at(b, 10).hypot(at(b, 11)) <= max_accel * tight, "{b:?}");
                reached[k][2] = reached[k][2].max(accel);
            }
            _ => assert!(turn_columns
                .iter()
                .chain(&accel_columns)
                .all(Option::is_none)),
        }
        reached[k][0] = reached[k][0].max(speed);
    }
    // The limits of each robot's own bind, so the checks above say something.
    assert!(
        reached[2][1] > 0.99 * 5.0,
        "robot 3's turn {:?}",
        reached[2]
    );
    assert!(
        reached[1][2] > 0.99 * 0.05,
        "robot 2's accel {:?}",
        reached[1]
    );
    assert!(
        reached[3][0] > 0.99 * 0.02,
        "robot 4's speed {:?}",
        reached[3]
    );
    assert!(
        reached[0][1] > 5.0 * 1.01,
        "robot 1 turns faster than robot 3 may"
    );
}

#[test]
fn the_report_names_the_robots_of_their_own_dynamics_and_the_replay_rebuilds_the_run() {
    let config = mixed();
    let sb = common::run_to_verdict("mixed-replay", config.path(), &[]);
    let report = sb.report();
    let dynamics = &report["dynamics"];
    assert_eq!(dynamics["swarm"]["dynamics"], "unicycle");
    assert_eq!(dynamics["swarm"]["max_turn_rate"], 20.0);
    let robots = dynamics["robots"].as_array().unwrap();
    let ids: Vec<u64> = robots.iter().map(|r| r["id"].as_u64().unwrap()).collect();
    assert_eq!(ids, [2, 3, 4], "{dynamics}");
    assert_eq!(robots[0]["dynamics"], "double-integrator");
    assert_eq!(robots[0]["max_accel"], 0.05);
    assert_eq!(robots[0]["max_speed"], 0.03);
    // Robot 3 keeps [world]'s point offset, with a turn limit of its own.
    assert_eq!(robots[1]["max_turn_rate"], 5.0);
    assert_eq!(robots[1]["point_offset"], 0.001);
    assert_eq!(robots[2]["dynamics"], "single-integrator");
    let saturated: u64 = report["agents"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["saturated_commands"].as_u64().unwrap())
        .sum();
    assert_eq!(saturated, report["saturated_commands"].as_u64().unwrap());
    let html = std::fs::read_to_string(sb.out.join("report.html")).unwrap();
    assert!(
        html.contains("robot 2: double-integrator (|q̇| ≤ 0.03, |a| ≤ 0.05)"),
        "report.html does not state robot 2's dynamics"
    );

    let (code, stdout, _) = common::replay_to_same_trajectory(&sb, "the mixed swarm");
    assert!(code == Some(0) || code == Some(1), "{stdout}");
    sb.assert_clean();
}

#[test]
fn the_self_entry_follows_each_robots_own_dynamics() {
    let config = mixed();
    let scn = Scenario::load(config.path()).unwrap();
    let stepper = Stepper::new(&scn);
    let mut entries = Vec::new();
    let own = |i: usize, entries: &mut Vec<_>| {
        entries.clear();
        stepper.observe(i, entries);
        entries
            .last()
            .copied()
            .filter(|e: &swarm::wire::messages::Neighbour| e.flags & FLAG_SELF != 0)
    };
    let unicycle = own(0, &mut entries).expect("robot 1's self entry");
    assert_eq!(unicycle.flags, FLAG_SELF | FLAG_UNICYCLE);
    assert_eq!(unicycle.radius, 0.001);
    let double = own(1, &mut entries).expect("robot 2's self entry");
    assert_eq!(double.flags, FLAG_SELF | FLAG_DOUBLE_INTEGRATOR);
    assert_eq!(
        own(2, &mut entries).unwrap().flags,
        FLAG_SELF | FLAG_UNICYCLE
    );
    // A single integrator's observation is the paper's: no self entry.
    assert!(own(3, &mut entries).is_none());
}
