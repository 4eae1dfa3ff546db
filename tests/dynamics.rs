//! `[world] dynamics` through the real processes: unicycles keep their speed and turn limits
//! and double integrators their acceleration limit at every tick (read back from
//! `trajectory.csv`); one config gives one trajectory to the byte, in processes and
//! in-process alike.

mod common;

use common::{ConfigCopy, Sandbox};
use swarm::config::model::Scenario;
use swarm::run::stepper::{Input, Stepper};

/// paper-fig2-unicycle cut to 600 ticks, with limits tight enough to bind.
fn unicycles(max_speed: f64, max_turn_rate: f64) -> ConfigCopy {
    ConfigCopy::edited(
        "paper-fig2-unicycle.toml",
        &[
            ("max_ticks = 100000", "max_ticks = 600"),
            ("max_speed = 0.05", &format!("max_speed = {max_speed}")),
            (
                "max_turn_rate = 20.0",
                &format!("max_turn_rate = {max_turn_rate}"),
            ),
        ],
    )
}

/// The config's trajectory rows as numbers, after checking the header line.
fn rows(sb: &Sandbox, header: &str) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(sb.out.join("trajectory.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(header));
    lines
        .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
        .collect()
}

/// Consecutive rows of each robot: (earlier, later), for 4 robots in id order.
fn steps(rows: &[Vec<f64>]) -> impl Iterator<Item = (&Vec<f64>, &Vec<f64>)> {
    rows.iter().zip(rows.iter().skip(4))
}

fn wrapped(angle: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    angle - tau * (angle / tau).round()
}

#[test]
fn unicycles_keep_their_speed_and_turn_limits_at_every_tick() {
    let (max_speed, max_turn_rate, dt) = (0.01, 3.0, 0.005);
    let config = unicycles(max_speed, max_turn_rate);
    let sb = common::run_to_verdict("dynamics-unicycle", config.path(), &[]);
    let rows = rows(&sb, "tick,time,id,x,y,vx,vy,heading,v,omega");
    assert_eq!(rows.len(), 4 * 600);
    let (mut fastest, mut quickest_turn) = (0.0f64, 0.0f64);
    for (a, b) in steps(&rows) {
        assert_eq!(a[2], b[2], "rows out of order");
        let speed = (b[3] - a[3]).hypot(b[4] - a[4]) / dt;
        let turn = wrapped(b[7] - a[7]).abs() / dt;
        assert!(speed <= max_speed * (1.0 + 1e-9), "{speed} at {a:?}");
        assert!(turn <= max_turn_rate * (1.0 + 1e-9), "{turn} at {a:?}");
        // The row's command is what moved the robot to the next row.
        assert!(
            a[8].abs() <= max_speed && a[9].abs() <= max_turn_rate,
            "{a:?}"
        );
        assert!(
            (wrapped(b[7] - a[7]) - a[9] * dt).abs() < 1e-12,
            "{a:?} {b:?}"
        );
        (fastest, quickest_turn) = (fastest.max(speed), quickest_turn.max(turn));
    }
    // Both limits bind, so the test says something.
    assert!(fastest > 0.99 * max_speed, "fastest {fastest}");
    assert!(quickest_turn > 0.99 * max_turn_rate, "turn {quickest_turn}");
    assert!(sb.report()["saturated_commands"].as_u64().unwrap() > 0);
}

#[test]
fn double_integrators_keep_their_acceleration_limit_at_every_tick() {
    let (max_speed, max_accel, dt) = (0.05, 0.05, 0.005);
    let config = ConfigCopy::edited(
        "paper-fig2-double-integrator.toml",
        &[("max_ticks = 100000", "max_ticks = 600")],
    );
    let sb = common::run_to_verdict("dynamics-double", config.path(), &[]);
    let rows = rows(&sb, "tick,time,id,x,y,vx,vy,ax,ay");
    let mut hardest = 0.0f64;
    for (a, b) in steps(&rows) {
        // vx, vy: the velocity from this tick to the next, which moved the robot.
        let moved = ((b[3] - a[3]) / dt, (b[4] - a[4]) / dt);
        assert!((moved.0 - a[5]).abs() < 1e-9 && (moved.1 - a[6]).abs() < 1e-9);
        assert!(a[5].hypot(a[6]) <= max_speed * (1.0 + 1e-9));
        let accel = (b[5] - a[5]).hypot(b[6] - a[6]) / dt;
        assert!(accel <= max_accel * (1.0 + 1e-9), "{accel} at {a:?}");
        assert!(b[7].hypot(b[8]) <= max_accel * (1.0 + 1e-9), "{b:?}");
        hardest = hardest.max(accel);
    }
    assert!(hardest > 0.99 * max_accel, "hardest {hardest}");
}

#[test]
fn one_unicycle_config_gives_one_trajectory_in_processes_and_in_process() {
    let config = unicycles(0.01, 3.0);
    let a = common::run_to_verdict("dynamics-twice-a", config.path(), &[]);
    let b = common::run_to_verdict("dynamics-twice-b", config.path(), &["--transport", "uds"]);
    let mut sim = Sandbox::new("dynamics-sim");
    let done = sim.run(&["simulate", config.arg()]);
    assert!(done.code == 0 || done.code == 1, "{}", done.stderr);
    let bytes = |sb: &Sandbox| common::trajectory_bytes(sb);
    assert!(bytes(&a).len() > 10_000);
    assert!(bytes(&a) == bytes(&b), "two runs of one config differ");
    assert!(bytes(&a) == bytes(&sim), "run and simulate differ");
}

#[test]
fn a_double_integrator_without_a_command_brakes_to_rest_within_its_limit() {
    let scn = Scenario::load(&common::config("paper-fig2-double-integrator.toml")).unwrap();
    let (max_accel, dt) = (0.05, scn.dt);
    let mut stepper = Stepper::new(&scn);
    let mut record = Vec::new();
    let speed = |record: &[swarm::wire::messages::RobotState]| {
        record[0].velocity[0].hypot(record[0].velocity[1])
    };
    let push = Input::Command(nalgebra::Vector2::new(0.05, 0.0));
    for _ in 0..200 {
        stepper.advance(&[push; 4], &mut record);
    }
    let mut last = speed(&record);
    assert!(last > 0.04, "{last}");
    // The agents go quiet (missed, then dead): the robots brake, never faster than max_accel.
    for input in [Input::Missed, Input::Absent] {
        for _ in 0..200 {
            stepper.advance(&[input; 4], &mut record);
            let now = speed(&record);
            assert!(now <= last + 1e-15 && last - now <= max_accel * dt * (1.0 + 1e-9));
            last = now;
        }
    }
    assert!(
        last < 1e-12,
        "still moving at {last} after 400 ticks without a command"
    );
}
