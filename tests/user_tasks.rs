//! Users' own tasks through the real processes: the shipped cyclic pursuit (Python, directed
//! ring, `polygon`), flocking (Rust example, `consensus`, 16 robots) and rendezvous (Rust
//! example, `rendezvous`) each run to their verdict, `supervisor test` passes their
//! `[expect]`, no paper bound is claimed, and every tick of trajectory.csv is the test's own
//! integration of the same law from the config's starts and params (positions within 1e-9).

mod common;

use std::path::PathBuf;

use common::{config, trajectory, Row, Sandbox};

/// The config's `[[swarm.robots]]` starts, in file order (ids 1..n in these configs), and
/// the table itself.
fn swarm(name: &str) -> (toml::Table, Vec<[f64; 2]>) {
    let text = std::fs::read_to_string(config(name)).unwrap();
    let table: toml::Table = toml::from_str(&text).unwrap();
    let starts = table["swarm"]["robots"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let s = r["start"].as_array().unwrap();
            [s[0].as_float().unwrap(), s[1].as_float().unwrap()]
        })
        .collect();
    (table, starts)
}

/// Runs shipped config `name` (exit 0, converged, no bound; the verdict, report.json's
/// summary and report.html's banner say `measure`, the task's own words) and `supervisor
/// test` on it (exit 0); returns the run's rows.
fn run_and_test(tag: &str, name: &str, measure: &str) -> Vec<Row> {
    let path = config(name);
    let mut sb = Sandbox::new(tag);
    let done = sb.run(&["run", path.to_str().unwrap()]);
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    assert!(done
        .stdout
        .contains("no bound applies: controller is user-defined"));
    assert!(!done.stdout.contains("bound ("), "{}", done.stdout);
    let report = sb.report();
    assert_eq!(report["outcome"]["verdict"], "converged");
    assert!(report["bound"].is_null());
    let summary = report["summary"].as_str().unwrap();
    assert!(
        summary.starts_with("converged after ") && summary.contains(measure),
        "{summary}"
    );
    assert!(done.stdout.contains(summary), "{}", done.stdout);
    let html = std::fs::read_to_string(sb.out.join("report.html")).unwrap();
    assert!(html.contains("class=\"verdict converged\""));
    assert!(
        html.contains(measure) && html.contains("no bound applies: controller is user-defined")
    );
    let rows = trajectory(&sb.out);
    sb.assert_clean();
    let mut tested = Sandbox::new(&format!("{tag}-test"));
    let done = tested.run(&["test", path.to_str().unwrap()]);
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    assert!(
        done.stdout.contains("1 passed, 0 failed"),
        "{}",
        done.stdout
    );
    tested.assert_clean();
    rows
}

/// Integrates `law` (tick, positions → velocities) from `starts` and compares every tick of
/// `rows` with it.
fn same_as_integration(
    rows: &[Row],
    starts: &[[f64; 2]],
    dt: f64,
    mut law: impl FnMut(u64, &[[f64; 2]]) -> Vec<[f64; 2]>,
) {
    let n = starts.len();
    assert_eq!(rows.len() % n, 0);
    let mut q = starts.to_vec();
    for (tick, row) in rows.chunks(n).enumerate() {
        let u = law(tick as u64, &q);
        for (i, r) in row.iter().enumerate() {
            assert_eq!((r.tick, r.id), (tick as u64, i as u32 + 1));
            let off = (r.x - q[i][0]).hypot(r.y - q[i][1]);
            assert!(
                off < 1e-9,
                "tick {tick} robot {}: {off:e} from the integration",
                r.id
            );
        }
        for (qi, ui) in q.iter_mut().zip(&u) {
            *qi = [qi[0] + ui[0] * dt, qi[1] + ui[1] * dt];
        }
    }
}

#[test]
fn cyclic_pursuit_in_python_forms_a_hexagon_as_the_law_integrates() {
    let python = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("python/.venv/bin/python");
    if !python.exists() {
        let why = format!("{} is missing", python.display());
        common::skip::skip(common::skip::Need::Python, &why);
        return;
    }
    let (cfg, starts) = swarm("cyclic-pursuit-python.toml");
    let params = cfg["agent"]["params"].as_table().unwrap();
    let (k, theta) = (
        params["k"].as_float().unwrap(),
        params["theta"].as_float().unwrap(),
    );
    let rows = run_and_test(
        "pursuit",
        "cyclic-pursuit-python.toml",
        "polygon sides within ",
    );
    let n = starts.len();
    same_as_integration(&rows, &starts, 0.01, |_, q| {
        (0..n)
            .map(|i| {
                let next = q[(i + 1) % n];
                let (dx, dy) = (next[0] - q[i][0], next[1] - q[i][1]);
                [
                    k * (theta.cos() * dx - theta.sin() * dy),
                    k * (theta.sin() * dx + theta.cos() * dy),
                ]
            })
            .collect()
    });
}

#[test]
fn flocking_reaches_velocity_consensus_as_the_law_integrates() {
    let (cfg, starts) = swarm("flocking.toml");
    let gain = cfg["agent"]["params"]["gain"].as_float().unwrap();
    let mut v: Vec<[f64; 2]> = cfg["swarm"]["robots"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let v = r["params"]["velocity"].as_array().unwrap();
            [v[0].as_float().unwrap(), v[1].as_float().unwrap()]
        })
        .collect();
    let rows = run_and_test("flocking", "flocking.toml", "every velocity within ");
    let (n, dt, columns) = (starts.len(), 0.01, 4);
    // The 4×4 grid graph in id order: right and lower neighbours, both ways.
    let heard = |i: usize| -> Vec<usize> {
        (0..n)
            .filter(|&j| {
                let (a, b) = (i.min(j), i.max(j));
                (b == a + 1 && (a + 1) % columns != 0) || b == a + columns
            })
            .collect()
    };
    let mut last: Option<Vec<[f64; 2]>> = None;
    same_as_integration(&rows, &starts, dt, |_, q| {
        if let Some(before) = &last {
            for (i, vi) in v.iter_mut().enumerate() {
                let mut pull = [0.0, 0.0];
                for j in heard(i) {
                    for c in 0..2 {
                        pull[c] += (q[j][c] - before[j][c]) / dt - vi[c];
                    }
                }
                for c in 0..2 {
                    vi[c] += pull[c] * (gain * dt);
                }
            }
        }
        last = Some(q.to_vec());
        v.clone()
    });
}

#[test]
fn rendezvous_meets_at_the_centroid_as_the_law_integrates() {
    let (_, starts) = swarm("rendezvous.toml");
    let rows = run_and_test("rendezvous-task", "rendezvous.toml", "every robot within ");
    let n = starts.len();
    same_as_integration(&rows, &starts, 0.01, |_, q| {
        (0..n)
            .map(|i| {
                let mut sum = [0.0, 0.0];
                for j in [(i + n - 1) % n, (i + 1) % n] {
                    for c in 0..2 {
                        sum[c] += q[j][c] - q[i][c];
                    }
                }
                [sum[0] * (2.0 / 2.0), sum[1] * (2.0 / 2.0)]
            })
            .collect()
    });
}
