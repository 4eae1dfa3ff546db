//! Bad configs are refused by the real supervisor with exit code 2 and a message naming the
//! file and the field (or line), never with a panic.

use std::path::PathBuf;
use std::process::Command;

const FORMATION: &str = r#"version = 1
[run]
dt = 0.005
max_ticks = 1000
[repulsive]
k_r = 1e-9
d = 3e-4
[convergence]
tolerance = 1e-4
speed_tolerance = 1e-4
hold_time = 0.5
[formation]
robot_radius = 0.004
gain = 0.5
[[formation.robots]]
id = 1
start = [0.03, 0.0]
[[formation.robots]]
id = 2
start = [0.0, 0.0]
[[formation.robots]]
id = 3
start = [0.0, 0.03]
[[formation.edges]]
robots = [1, 2]
offset = [0.02, 0.0]
[[formation.edges]]
robots = [2, 3]
offset = [0.0, -0.02]
"#;

const NAVIGATION: &str = r#"version = 1
[run]
dt = 0.01
max_ticks = 1000
[repulsive]
k_r = 0.02
d = 3.0
c = 1.0
[convergence]
tolerance = 0.01
speed_tolerance = 1e-3
hold_time = 1.0
[navigation]
k_a = 0.2
start = [0.0, -6.0]
goal = [0.0, 6.0]
[[obstacles]]
center = [0.0, 0.0]
radius = 1.0
[[obstacles]]
center = [3.0, 0.0]
radius = 1.0
"#;

/// (name, base, text to replace, replacement, words the message must contain)
const CASES: &[(&str, &str, &str, &str, &[&str])] = &[
    ("syntax error", "F", "[run]", "[run", &["line"]),
    ("unknown top-level key", "F", "version = 1", "version = 1\ncolour = \"red\"", &["colour"]),
    ("unknown key in run", "F", "dt = 0.005", "dt = 0.005\nsteps = 3", &["steps"]),
    ("mistyped key", "N", "k_a = 0.2", "ka = 0.2", &["ka"]),
    ("wrong type", "F", "max_ticks = 1000", "max_ticks = \"many\"", &["max_ticks"]),
    ("missing section", "F", "[convergence]\ntolerance = 1e-4\nspeed_tolerance = 1e-4\nhold_time = 0.5\n", "", &["convergence"]),
    ("missing field", "F", "gain = 0.5\n", "", &["gain"]),
    ("wrong version", "F", "version = 1", "version = 7", &["version"]),
    ("negative dt", "F", "dt = 0.005", "dt = -0.005", &["run.dt"]),
    ("nan dt", "F", "dt = 0.005", "dt = nan", &["run.dt"]),
    ("zero ticks", "F", "max_ticks = 1000", "max_ticks = 0", &["run.max_ticks"]),
    ("infinite speed limit", "F", "max_ticks = 1000", "max_ticks = 1000\nspeed_limit = inf", &["run.speed_limit"]),
    ("negative k_r", "F", "k_r = 1e-9", "k_r = -1e-9", &["repulsive.k_r"]),
    ("zero d", "F", "d = 3e-4", "d = 0.0", &["repulsive.d"]),
    ("c too small", "N", "c = 1.0", "c = 0.4", &["repulsive.c"]),
    ("c above d", "N", "c = 1.0", "c = 3.5", &["repulsive.c"]),
    ("negative tolerance", "F", "tolerance = 1e-4", "tolerance = -1.0", &["convergence.tolerance"]),
    ("negative robot radius", "F", "robot_radius = 0.004", "robot_radius = -0.004", &["formation.robot_radius"]),
    ("nan gain", "F", "gain = 0.5", "gain = nan", &["formation.gain"]),
    ("zero robots", "F", "[[formation.robots]]\nid = 1\nstart = [0.03, 0.0]\n[[formation.robots]]\nid = 2\nstart = [0.0, 0.0]\n[[formation.robots]]\nid = 3\nstart = [0.0, 0.03]\n", "robots = []\n", &["formation.robots"]),
    ("duplicate id", "F", "id = 3", "id = 2", &["formation.robots[2].id", "duplicate"]),
    ("id zero", "F", "id = 3", "id = 0", &["formation.robots[2].id"]),
    ("edge to unknown robot", "F", "robots = [2, 3]", "robots = [2, 9]", &["formation.edges[1].robots", "9"]),
    ("self edge", "F", "robots = [2, 3]", "robots = [2, 2]", &["formation.edges[1].robots"]),
    ("duplicate edge", "F", "robots = [2, 3]", "robots = [2, 1]", &["formation.edges[1].robots", "duplicate"]),
    ("disconnected graph", "F", "[[formation.edges]]\nrobots = [2, 3]\noffset = [0.0, -0.02]\n", "", &["formation.edges", "disconnected"]),
    ("inconsistent offsets", "F", "offset = [0.0, -0.02]\n", "offset = [0.0, -0.02]\n[[formation.edges]]\nrobots = [1, 3]\noffset = [0.5, 0.5]\n", &["formation.edges[2].offset", "cycle"]),
    ("overlapping starts", "F", "start = [0.0, 0.03]", "start = [0.001, 0.0]", &["formation.robots[2].start", "overlap"]),
    ("shape overlaps", "F", "offset = [0.0, -0.02]", "offset = [0.0, -0.001]", &["offsets place", "overlapping"]),
    ("nan start", "F", "start = [0.0, 0.03]", "start = [nan, 0.03]", &["formation.robots[2].start"]),
    ("start inside obstacle", "N", "start = [0.0, -6.0]", "start = [0.2, 0.1]", &["navigation.start", "obstacles[0]"]),
    ("goal inside obstacle", "N", "goal = [0.0, 6.0]", "goal = [3.0, 0.5]", &["navigation.goal", "obstacles[1]"]),
    ("overlapping obstacles", "N", "center = [3.0, 0.0]", "center = [1.5, 0.0]", &["obstacles[1].center"]),
    ("negative obstacle radius", "N", "radius = 1.0\n[[obstacles]]", "radius = -1.0\n[[obstacles]]", &["obstacles[0].radius"]),
    ("obstacles in a formation", "F", "version = 1", "version = 1\n[[obstacles]]\ncenter = [5.0, 5.0]\nradius = 1.0", &["obstacles"]),
    ("both tasks", "N", "[[obstacles]]", "[formation]\nrobot_radius = 0.1\ngain = 1.0\nrobots = []\nedges = []\n[[obstacles]]", &["navigation/formation"]),
    ("unknown dynamics", "F", "version = 1", "version = 1\n[world]\ndynamics = \"bicycle\"", &["world.dynamics", "bicycle"]),
    ("turn rate of a double integrator", "F", "version = 1", "version = 1\n[world]\ndynamics = \"double-integrator\"\nmax_turn_rate = 2.0", &["world.max_turn_rate", "unicycle"]),
    ("negative max accel", "F", "version = 1", "version = 1\n[world]\ndynamics = \"double-integrator\"\nmax_accel = -1.0", &["world.max_accel", "-1"]),
    ("nan turn rate", "F", "version = 1", "version = 1\n[world]\ndynamics = \"unicycle\"\nmax_turn_rate = nan", &["world.max_turn_rate", "NaN"]),
    ("two speed limits", "F", "max_ticks = 1000", "max_ticks = 1000\nspeed_limit = 1.0\n[world]\nmax_speed = 2.0", &["world.max_speed", "run.speed_limit"]),
    ("unicycle without a point offset", "N", "version = 1", "version = 1\n[world]\ndynamics = \"unicycle\"", &["world.point_offset"]),
    ("unknown dynamics of one robot", "F", "id = 2\n", "id = 2\nworld = { dynamics = \"tank\" }\n", &["formation.robots[1].world.dynamics", "tank"]),
    ("turn rate of one double-integrator robot", "F", "id = 2\n", "id = 2\nworld = { dynamics = \"double-integrator\", max_turn_rate = 3.0 }\n", &["formation.robots[1].world.max_turn_rate", "unicycle", "this robot's"]),
    ("negative speed limit of one robot", "F", "id = 3\n", "id = 3\nworld = { max_speed = -0.5 }\n", &["formation.robots[2].world.max_speed", "-0.5"]),
    ("zero acceleration limit of one robot", "F", "id = 1\n", "id = 1\nworld = { dynamics = \"double-integrator\", max_accel = 0.0 }\n", &["formation.robots[0].world.max_accel", "0"]),
    ("unknown key of one robot's world", "F", "id = 1\n", "id = 1\nworld = { max_sped = 1.0 }\n", &["max_sped"]),
    ("too many robots", "F", "[[formation.robots]]\nid = 1\n", "<MANY>", &["formation.robots", "at most"]),
    ("unknown restart policy", "F", "version = 1", "version = 1\n[restart]\npolicy = \"sometimes\"", &["sometimes", "on-failure"]),
    ("zero hang ticks", "F", "version = 1", "version = 1\n[restart]\nhang_ticks = 0", &["restart.hang_ticks"]),
    ("backoff shrinking", "F", "version = 1", "version = 1\n[restart]\nbackoff = { factor = 0.5 }", &["restart.backoff.factor"]),
    ("backoff cap below initial", "F", "version = 1", "version = 1\n[restart]\nbackoff = { initial_ms = 100.0, cap_ms = 10.0 }", &["restart.backoff.cap_ms"]),
    ("negative reset window", "F", "version = 1", "version = 1\n[restart]\nreset_after_s = -1.0", &["restart.reset_after_s"]),
    ("restart override of unknown robot", "F", "version = 1", "version = 1\n[[restart.robots]]\nid = 9", &["restart.robots[0].id", "9"]),
    ("fault on unknown robot", "F", "version = 1", "version = 1\n[[faults]]\nrobot = 7\nat_tick = 10\nkind = \"kill\"", &["faults[0].robot", "7"]),
    ("fault after the last tick", "F", "version = 1", "version = 1\n[[faults]]\nrobot = 1\nat_tick = 5000\nkind = \"kill\"", &["faults[0].at_tick", "5000"]),
    ("unknown fault kind", "F", "version = 1", "version = 1\n[[faults]]\nrobot = 1\nat_tick = 10\nkind = \"explode\"", &["explode"]),
    ("duration on a kill", "F", "version = 1", "version = 1\n[[faults]]\nrobot = 1\nat_tick = 10\nkind = \"kill\"\nticks = 5", &["faults[0].ticks"]),
    ("random fault ticks reversed", "F", "version = 1", "version = 1\n[random_faults]\nseed = 1\ncount = 2\nticks = [500, 100]", &["random_faults.ticks"]),
    ("zero agent log cap", "F", "version = 1", "version = 1\n[agent]\nlog_cap_bytes = 0", &["agent.log_cap_bytes"]),
    ("dropout above one", "F", "version = 1", "version = 1\n[impairments]\ndropout = 1.5", &["impairments.dropout", "1.5"]),
    ("negative command loss", "F", "version = 1", "version = 1\n[impairments]\ncommand_loss = -0.1", &["impairments.command_loss", "-0.1"]),
    ("nan command loss", "F", "version = 1", "version = 1\n[impairments]\ncommand_loss = nan", &["impairments.command_loss", "NaN"]),
    ("negative noise", "F", "version = 1", "version = 1\n[impairments]\nposition_noise_std = -1.0", &["impairments.position_noise_std", "-1.0"]),
    ("nan noise", "N", "version = 1", "version = 1\n[impairments]\nposition_noise_std = nan", &["impairments.position_noise_std", "NaN"]),
    ("infinite noise growth", "N", "version = 1", "version = 1\n[impairments]\nposition_noise_growth = inf", &["impairments.position_noise_growth", "inf"]),
    ("delay too long", "F", "version = 1", "version = 1\n[impairments]\ndelay_ticks = 100000", &["impairments.delay_ticks", "100000"]),
    ("unknown impairment", "F", "version = 1", "version = 1\n[impairments]\nlatency = 3", &["latency"]),
    ("no random faults", "F", "version = 1", "version = 1\n[random_faults]\nseed = 1\ncount = 0\nticks = [1, 100]", &["random_faults.count"]),
];

fn many_robots() -> String {
    (1..=swarm::config::validate::MAX_ROBOTS + 88)
        .map(|k| {
            format!(
                "[[formation.robots]]\nid = {}\nstart = [{}.0, 0.0]\n",
                k + 100,
                k
            )
        })
        .collect::<String>()
        + "[[formation.robots]]\nid = 1\n"
}

fn check(path: &std::path::Path) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_supervisor"))
        .arg("check")
        .arg(path)
        .output()
        .expect("run supervisor");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn scratch_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("swarm-bad-configs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn the_bases_are_valid() {
    let dir = scratch_dir();
    for (k, base) in [FORMATION, NAVIGATION].iter().enumerate() {
        let path = dir.join(format!("base-{k}.toml"));
        std::fs::write(&path, base).unwrap();
        let (code, err) = check(&path);
        assert_eq!(code, 0, "base {k} refused: {err}");
    }
}

#[test]
fn every_bad_config_is_refused_with_its_field_named() {
    let dir = scratch_dir();
    assert!(CASES.len() >= 30);
    let mut failures = Vec::new();
    for (k, (name, base, from, to, words)) in CASES.iter().enumerate() {
        let base = if *base == "F" { FORMATION } else { NAVIGATION };
        assert!(base.contains(from), "case {name:?}: base lacks {from:?}");
        let to = if *to == "<MANY>" {
            many_robots()
        } else {
            to.to_string()
        };
        let text = base.replacen(from, &to, 1);
        let path = dir.join(format!("case-{k}.toml"));
        std::fs::write(&path, text).unwrap();
        let (code, err) = check(&path);
        let file = path.file_name().unwrap().to_string_lossy().into_owned();
        let named = words.iter().all(|w| err.contains(w)) && err.contains(&file);
        if code != 2 || !named || err.contains("panicked") {
            failures.push(format!("{name}: exit {code}, message: {err}"));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn an_unreadable_file_is_refused() {
    let (code, err) = check(std::path::Path::new("/nonexistent/swarm.toml"));
    assert_eq!(code, 2);
    assert!(
        err.contains("/nonexistent/swarm.toml") && err.contains("cannot read"),
        "{err}"
    );
}
