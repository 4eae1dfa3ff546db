//! Every shipped config, run through the real binaries: the expected verdict and exit code,
//! and for formations no collision and the exact final shape.

mod common;

use common::{config, trajectory, Row, Sandbox};
use swarm::config::model::{Scenario, Task};

/// Runs `name` as processes and checks the verdict, exit code and cleanup.
fn run_expecting(name: &str, verdict: &str, code: i32) -> (Sandbox, Vec<Row>) {
    let mut sb = Sandbox::new(name.trim_end_matches(".toml"));
    let path = config(name);
    let done = sb.run(&["run", path.to_str().unwrap()]);
    assert_eq!(
        done.code, code,
        "exit code of {name}\nstdout:\n{}\nstderr:\n{}",
        done.stdout, done.stderr
    );
    let report = sb.report();
    assert_eq!(
        report["outcome"]["verdict"], verdict,
        "{name}: {}",
        report["summary"]
    );
    assert!(
        done.stdout.contains(&format!("verdict: {verdict}")),
        "{}",
        done.stdout
    );
    // Every process ended on its SIGTERM, none had to be killed.
    assert_eq!(report["world_exit"], "exit status: 0", "{name}: world");
    for agent in report["agents"].as_array().unwrap() {
        assert_eq!(agent["exit"], "exit status: 0", "{name}: {agent}");
    }
    sb.assert_clean();
    // Every process stopped cleanly on the supervisor's SIGTERM (no SIGKILL was needed).
    assert_eq!(report["world_exit"], "exit status: 0", "{name}: world");
    for agent in report["agents"].as_array().unwrap() {
        assert_eq!(
            agent["exit"], "exit status: 0",
            "{name}: agent {}",
            agent["id"]
        );
    }
    let rows = trajectory(&sb.out);
    assert_eq!(
        rows.last().unwrap().tick + 1,
        report["ticks"].as_u64().unwrap()
    );
    (sb, rows)
}

/// Checks a converged formation from its trajectory alone: bodies always apart, every
/// offset holding at the end, the centroid where it started (equal gains).
fn assert_formation(name: &str, rows: &[Row]) {
    let scn = Scenario::load(&config(name)).unwrap();
    let Task::Formation {
        robot_radius,
        edges,
        ..
    } = &scn.task
    else {
        panic!("{name} is not a formation");
    };
    let n = scn.robots.len();
    let ticks: Vec<&[Row]> = rows.chunks(n).collect();
    let mut min_distance = f64::INFINITY;
    for tick in &ticks {
        for j in 0..n {
            for i in 0..j {
                let d = ((tick[i].x - tick[j].x).powi(2) + (tick[i].y - tick[j].y).powi(2)).sqrt();
                min_distance = min_distance.min(d);
            }
        }
    }
    assert!(
        min_distance > 2.0 * robot_radius,
        "{name}: bodies came within {min_distance}"
    );
    let (first, last) = (ticks[0], ticks[ticks.len() - 1]);
    for e in edges {
        let (a, b) = (last[e.i], last[e.j]);
        let err = ((a.x - b.x - e.offset.x).powi(2) + (a.y - b.y - e.offset.y).powi(2)).sqrt();
        assert!(
            err < scn.tolerances.tolerance,
            "{name}: edge {}-{} off by {err}",
            a.id,
            b.id
        );
    }
    let centroid = |t: &[Row]| {
        (
            t.iter().map(|r| r.x).sum::<f64>() / n as f64,
            t.iter().map(|r| r.y).sum::<f64>() / n as f64,
        )
    };
    let (c0, c1) = (centroid(first), centroid(last));
    let scale = edges.iter().map(|e| e.offset.norm()).fold(0.0, f64::max);
    assert!(
        (c0.0 - c1.0).abs() < 1e-9 * scale && (c0.1 - c1.1).abs() < 1e-9 * scale,
        "{name}: centroid moved {c0:?} -> {c1:?}"
    );
}

#[test]
fn fig2_with_large_d_converges_without_collision() {
    let (_sb, rows) = run_expecting("paper-fig2-d-large.toml", "converged", 0);
    assert_formation("paper-fig2-d-large.toml", &rows);
}

#[test]
fn fig2_with_small_d_converges_without_collision() {
    let (_sb, rows) = run_expecting("paper-fig2-d-small.toml", "converged", 0);
    assert_formation("paper-fig2-d-small.toml", &rows);
}

#[test]
fn fig1_small_gain_is_trapped() {
    let (sb, rows) = run_expecting("paper-fig1-trapped.toml", "trapped", 1);
    let report = sb.report();
    assert_eq!(report["bound"]["holds"], false);
    let last = rows.last().unwrap();
    let goal_distance = (last.x.powi(2) + (last.y - 2.0).powi(2)).sqrt();
    assert!(
        goal_distance > 1.0,
        "trapped robot is {goal_distance} from the goal"
    );
    let clearance = report["measures"]["min_separation"].as_f64().unwrap();
    assert!(clearance > 0.0, "the robot touched an obstacle");
}

#[test]
fn fig1_large_gain_reaches_the_goal() {
    let (sb, rows) = run_expecting("paper-fig1-reaches-goal.toml", "converged", 0);
    let last = rows.last().unwrap();
    assert!((last.x.powi(2) + (last.y - 2.0).powi(2)).sqrt() < 0.01);
    assert!(sb.report()["measures"]["min_separation"].as_f64().unwrap() > 0.0);
}

#[test]
fn trapped_despite_bound_says_both_plainly() {
    let (sb, _) = run_expecting("trapped-despite-bound.toml", "trapped", 1);
    let report = sb.report();
    assert_eq!(
        report["bound"]["holds"], true,
        "the config must satisfy bound (6)"
    );
    assert!(report["bound"]["margin"].as_f64().unwrap() > 5.0);
    let statement = report["bound"]["statement"].as_str().unwrap();
    assert!(
        statement.contains("holds") && statement.contains("did not converge (measured: trapped)"),
        "{statement}"
    );
    assert!(
        statement.contains("sufficient condition for a positive Laplacian"),
        "{statement}"
    );
}

#[test]
fn grid16_forms_without_collision() {
    let (_sb, rows) = run_expecting("grid16.toml", "converged", 0);
    assert_formation("grid16.toml", &rows);
}

#[test]
fn grid1024_forms_through_1024_agent_processes() {
    let (sb, rows) = run_expecting("grid1024.toml", "converged", 0);
    assert_formation("grid1024.toml", &rows);
    let report = sb.report();
    let agents = report["agents"].as_array().unwrap();
    assert_eq!(agents.len(), 1024, "one agent process per robot");
    assert!(
        agents.iter().all(|a| a["deadline_misses"] == 0),
        "lockstep over 1024 processes missed no deadline"
    );
}

#[test]
fn every_shipped_config_is_covered_here() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
    // The fault-injection configs are run by tests/recovery.rs, the two-host ones by
    // tests/hosts_runs.rs, the user-controller ones by tests/user_agents.rs
    // and tests/python_agents.rs.
    let source = [
        include_str!("shipped_configs.rs"),
        include_str!("recovery.rs"),
        include_str!("hosts_runs.rs"),
        include_str!("user_agents.rs"),
        include_str!("python_agents.rs"),
    ]
    .concat();
    for entry in std::fs::read_dir(dir).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        if name.ends_with(".toml") {
            assert!(
                source.contains(&format!("\"{name}\"")),
                "no test runs {name}"
            );
        }
    }
}
