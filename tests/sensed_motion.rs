//! Motion entries through the real processes (docs/PROTOCOL.md §3): in a unicycle run every
//! robot an agent senses comes with exactly that robot's heading at that tick (read back
//! from `trajectory.csv`), in a double-integrator run with its velocity; robots not sensed,
//! robots left out by `[impairments] dropout` and every single-integrator run have none;
//! under `delay_ticks` the motion state is as old as the positions. What the agents
//! received is their `--record-observations` log.

mod common;

use common::{ConfigCopy, Sandbox};
use swarm::config::model::Scenario;

/// One row of an agent's observation log (`tick,id,flags,x,y,radius,offset_x,offset_y`).
#[derive(Debug, Clone, Copy)]
struct Seen {
    tick: u64,
    id: u32,
    flags: u32,
    bits: [u64; 5],
}

fn observations(sb: &Sandbox, id: u32) -> Vec<Seen> {
    common::observation_log(sb, id)
        .into_iter()
        .map(|f| {
            let bit = |k: usize| f[k].parse::<f64>().unwrap().to_bits();
            Seen {
                tick: f[0].parse().unwrap(),
                id: f[1].parse().unwrap(),
                flags: f[2].parse().unwrap(),
                bits: [bit(3), bit(4), bit(5), bit(6), bit(7)],
            }
        })
        .collect()
}

/// `trajectory.csv` as numbers, one row per robot and tick: `rows[tick][index]`.
fn states(sb: &Sandbox, robots: usize) -> Vec<Vec<Vec<f64>>> {
    let text = std::fs::read_to_string(sb.out.join("trajectory.csv")).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
        .collect();
    rows.chunks(robots).map(<[_]>::to_vec).collect()
}

/// What the audit found: motion entries checked, and sensed robots the observation left out.
#[derive(Debug, Default)]
struct Audit {
    motion_entries: usize,
    left_out: usize,
}

/// Checks every agent's every observation of a run of `scn` delayed by `delay` ticks: the
/// motion entries follow the robot entries, one per sensed robot entry in the same order,
/// with its id, position and radius, and the motion state `expected(states, tick, j)` gives
/// for robot index j at the tick the observation shows; a robot sensed by the geometry (from
/// the trajectory) but without a robot entry has no motion entry either.
fn audit(
    sb: &Sandbox,
    scn: &Scenario,
    delay: u64,
    expected: impl Fn(&[Vec<Vec<f64>>], usize, usize) -> [f64; 2],
) -> Audit {
    let n = scn.robots.len();
    let states = states(sb, n);
    let (d, r0) = (scn.sensing_threshold, scn.robot_radius());
    let index_of = |id: u32| scn.robots.iter().position(|r| r.id == id).unwrap();
    let mut found = Audit::default();
    for (i, robot) in scn.robots.iter().enumerate() {
        let seen = observations(sb, robot.id);
        let ticks = seen
            .iter()
            .map(|s| s.tick)
            .filter(|&t| (t as usize) < states.len());
        let ticks: std::collections::BTreeSet<u64> = ticks.collect();
        assert!(
            ticks.len() + 1 >= states.len(),
            "agent {} saw too few ticks",
            robot.id
        );
        for tick in ticks {
            let at: Vec<&Seen> = seen.iter().filter(|s| s.tick == tick).skip(1).collect();
            let shown = tick.saturating_sub(delay) as usize;
            let robots: Vec<&Seen> = at.iter().copied().filter(|s| s.flags & 7 != 0).collect();
            let sensed: Vec<&Seen> = robots
                .iter()
                .copied()
                .filter(|s| s.flags & 6 == 2)
                .collect();
            let motion: Vec<&Seen> = at
                .iter()
                .copied()
                .filter(|s| s.flags & 8 == 0 && s.flags & 48 != 0)
                .collect();
            let place = |s: &Seen| at.iter().position(|o| std::ptr::eq(*o, s)).unwrap();
            assert!(
                motion.iter().all(|m| place(m) >= robots.len()),
                "tick {tick}, agent {}: a motion entry before a robot entry",
                robot.id
            );
            assert_eq!(
                motion.iter().map(|m| m.id).collect::<Vec<_>>(),
                sensed.iter().map(|s| s.id).collect::<Vec<_>>(),
                "tick {tick}, agent {}: motion entries are not the sensed robots'",
                robot.id
            );
            for (m, s) in motion.iter().zip(&sensed) {
                let [hx, hy] = expected(&states, shown, index_of(m.id));
                assert_eq!(m.bits[..3], s.bits[..3], "tick {tick}: position and radius");
                assert_eq!(
                    (f64::from_bits(m.bits[3]), f64::from_bits(m.bits[4])),
                    (hx, hy),
                    "tick {tick}, agent {}: robot {}'s motion state",
                    robot.id,
                    m.id
                );
            }
            found.motion_entries += motion.len();
            let me = &states[shown][i];
            for (j, other) in states[shown].iter().enumerate().filter(|(j, _)| *j != i) {
                let beta = (me[3] - other[3]).powi(2) + (me[4] - other[4]).powi(2) - 4.0 * r0 * r0;
                let id = scn.robots[j].id;
                if beta < d && !robots.iter().any(|s| s.id == id) {
                    assert!(
                        motion.iter().all(|m| m.id != id),
                        "tick {tick}: left-out robot {id}"
                    );
                    found.left_out += 1;
                }
            }
        }
    }
    found
}

/// The unit heading of robot index j at a tick, from `trajectory.csv`'s heading column.
fn heading(states: &[Vec<Vec<f64>>], tick: usize, j: usize) -> [f64; 2] {
    let theta = states[tick][j][7];
    [theta.cos(), theta.sin()]
}

/// The velocity of robot index j at a tick: the one it moved with from the tick before (a
/// trajectory row's vx, vy is the velocity from its tick to the next), at rest at tick 0.
fn velocity(states: &[Vec<Vec<f64>>], tick: usize, j: usize) -> [f64; 2] {
    match tick {
        0 => [0.0, 0.0],
        _ => [states[tick - 1][j][5], states[tick - 1][j][6]],
    }
}

fn run(tag: &str, name: &str, ticks: &str, extra: &str) -> (Sandbox, Scenario) {
    let text = std::fs::read_to_string(common::config(name)).unwrap();
    let text = common::edit(&text, "max_ticks = 100000", ticks);
    let config = ConfigCopy::write(name, &format!("{text}{extra}"));
    let sb = common::run_to_verdict(tag, config.path(), &["--record-observations"]);
    (sb, Scenario::load(config.path()).unwrap())
}

/// Shipped config `name` unimpaired for 600 ticks: audited with `expected`, and some robots
/// must sense others.
fn audit_unimpaired(
    tag: &str,
    name: &str,
    expected: impl Fn(&[Vec<Vec<f64>>], usize, usize) -> [f64; 2],
) {
    let (sb, scn) = run(tag, name, "max_ticks = 600", "");
    let found = audit(&sb, &scn, 0, expected);
    assert!(
        found.motion_entries > 0,
        "{name}: no robot sensed: {found:?}"
    );
    assert_eq!(found.left_out, 0, "{name}");
}

#[test]
fn unicycle_agents_get_the_heading_of_exactly_the_robots_they_sense() {
    audit_unimpaired("motion-unicycle", "paper-fig2-unicycle.toml", heading);
}

#[test]
fn double_integrator_agents_get_the_velocity_of_exactly_the_robots_they_sense() {
    audit_unimpaired(
        "motion-double-integrator",
        "paper-fig2-double-integrator.toml",
        velocity,
    );
}

#[test]
fn a_robot_left_out_has_no_motion_entry_and_a_delay_shows_old_headings() {
    let (sb, scn) = run(
        "motion-impaired",
        "paper-fig2-unicycle.toml",
        "max_ticks = 600",
        "\n[impairments]\ndropout = 0.3\ndelay_ticks = 2\n",
    );
    let found = audit(&sb, &scn, 2, heading);
    assert!(found.motion_entries > 0 && found.left_out > 0, "{found:?}");
}

#[test]
fn single_integrator_observations_have_no_motion_entries() {
    let (sb, scn) = run(
        "motion-single",
        "paper-fig2-d-large.toml",
        "max_ticks = 300",
        "",
    );
    let mut sensed = 0;
    for robot in &scn.robots {
        for s in observations(&sb, robot.id) {
            assert_eq!(s.flags & (8 | 16 | 32), 0, "agent {}: {s:?}", robot.id);
            sensed += usize::from(s.flags & 6 == 2);
        }
    }
    assert!(sensed > 0, "the run must have sensed robots");
}
