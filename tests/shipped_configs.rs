//! Every shipped config, run through the real binaries: the expected verdict and exit code,
//! and for formations no collision and the exact final shape.

mod common;

use common::{config, trajectory, Row, Sandbox};
use swarm::scenario::{Scenario, Task};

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
    sb.assert_clean();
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
