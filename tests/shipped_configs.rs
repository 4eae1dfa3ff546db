//! Every shipped config, run once through the real binaries by `supervisor test configs/`:
//! their `[expect]` blocks check the exact verdict (and, through the suite, the exit code
//! that goes with it), the tick count, no collision, the minimum separation, the final error
//! and final positions, whether the bound holds, deadline misses and recovered faults. The
//! run directories are kept (`--keep`) so that this test checks besides what no expectation
//! says: every process stopped on its SIGTERM, the trajectory's length, a formation's
//! centroid, the bound's plain statement.

mod common;

use std::path::Path;

use common::{config, trajectory, Row, Sandbox};
use swarm::config::model::agent::PYTHON_SETUP;
use swarm::config::model::{Scenario, Task};

/// The centroid of a formation under law (8) with equal gains does not move.
fn assert_centroid_kept(name: &str, rows: &[Row]) {
    let scn = Scenario::load(&config(name)).unwrap();
    let Task::Formation { edges, .. } = &scn.task else {
        panic!("{name} is not a formation");
    };
    let n = scn.robots.len();
    let ticks: Vec<&[Row]> = rows.chunks(n).collect();
    let centroid = |t: &[Row]| {
        (
            t.iter().map(|r| r.x).sum::<f64>() / n as f64,
            t.iter().map(|r| r.y).sum::<f64>() / n as f64,
        )
    };
    let (c0, c1) = (centroid(ticks[0]), centroid(ticks[ticks.len() - 1]));
    let scale = edges.iter().map(|e| e.offset.norm()).fold(0.0, f64::max);
    assert!(
        (c0.0 - c1.0).abs() < 1e-9 * scale && (c0.1 - c1.1).abs() < 1e-9 * scale,
        "{name}: centroid moved {c0:?} -> {c1:?}"
    );
}

/// What a kept run directory shows beyond its expectations.
fn check_kept_run(name: &str, dir: &Path) {
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    let verdict = report["outcome"]["verdict"].as_str().unwrap();
    let log = std::fs::read_to_string(dir.join("supervisor.log")).unwrap();
    assert!(
        log.contains(&format!("verdict: {verdict}")),
        "{name}: {log}"
    );
    // Every process ended on its SIGTERM, none had to be killed (a run with faults kills
    // agents on purpose: tests/recovery.rs checks those).
    if report["faults"].as_array().unwrap().is_empty() {
        assert_eq!(report["world_exit"], "exit status: 0", "{name}: world");
        for agent in report["agents"].as_array().unwrap() {
            assert_eq!(
                agent["exit"], "exit status: 0",
                "{name}: agent {}",
                agent["id"]
            );
        }
    }
    // Every message of its recording validates against its schema (Foxglove's official
    // ones for the foxglove.* channels).
    let recording = dir.join("run.mcap");
    assert!(recording.is_file(), "{name}: no run.mcap");
    common::schema_check::check_recording(&recording);
    let rows = trajectory(dir);
    assert_eq!(
        rows.last().unwrap().tick + 1,
        report["ticks"].as_u64().unwrap(),
        "{name}: trajectory length"
    );
    match name {
        "paper-fig2-d-large.toml" | "paper-fig2-d-small.toml" | "grid16.toml" | "grid1024.toml" => {
            assert_centroid_kept(name, &rows)
        }
        "trapped-despite-bound.toml" => {
            assert!(report["bound"]["margin"].as_f64().unwrap() > 5.0);
            let statement = report["bound"]["statement"].as_str().unwrap();
            assert!(
                statement.contains("holds")
                    && statement.contains("did not converge (measured: trapped)")
                    && statement.contains("sufficient condition for a positive Laplacian"),
                "{statement}"
            );
        }
        _ => {}
    }
    if name == "grid1024.toml" {
        assert_eq!(
            report["agents"].as_array().unwrap().len(),
            1024,
            "one agent process per robot"
        );
    }
}

#[test]
fn every_shipped_config_meets_its_expectations() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
    let mut sb = Sandbox::new("shipped");
    let junit = format!("{}.junit.xml", sb.out.display());
    // Python-agent configs need python/.venv: CI has it (and requires it); without it the
    // suite reports them as skipped, with the set-up command, not as bad configs.
    let python = dir.join("../python/.venv/bin/python").exists();
    let needs_python = |name: &str| {
        std::fs::read_to_string(dir.join(name)).is_ok_and(|t| t.contains("python/.venv"))
    };
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    names.sort();
    let unset = if python {
        0
    } else {
        let skipped: Vec<&String> = names.iter().filter(|n| needs_python(n)).collect();
        let why = format!("python/.venv is missing, so {skipped:?} are not run");
        common::skip::skip(common::skip::Need::Python, &why);
        skipped.len()
    };
    let paths: Vec<String> = names
        .iter()
        .map(|n| dir.join(n).display().to_string())
        .collect();
    let mut args = vec!["test", "--keep", "--junit", &junit];
    args.extend(paths.iter().map(String::as_str));
    let done = sb.run(&args);
    let xml = std::fs::read_to_string(&junit);
    let _ = std::fs::remove_file(&junit);
    let all = format!("stdout:\n{}\nstderr:\n{}", done.stdout, done.stderr);
    assert_eq!(done.code, 0, "{all}");
    assert!(
        done.stdout
            .contains(&format!(" passed, 0 failed, {} skipped", 2 + unset)),
        "{all}"
    );
    let hosts_runs = include_str!("hosts_runs.rs");
    let mut scenarios = 0;
    for name in names {
        let stem = name.trim_end_matches(".toml");
        let line = done
            .stdout
            .lines()
            .find(|l| {
                l.split_whitespace().nth(1) == Some(stem)
                    || (l.starts_with("SKIP") && l.contains(&format!("/{name}  ")))
            })
            .unwrap_or_else(|| panic!("no line for {name}: {all}"));
        if line.starts_with("SKIP") && !python && needs_python(&name) {
            assert!(line.ends_with(PYTHON_SETUP), "{line}");
            continue;
        }
        if line.starts_with("SKIP") {
            // Only a split run goes without [expect]; it needs the second host's bridge.
            let path = dir.join(&name);
            let text = std::fs::read_to_string(&path).unwrap();
            let parsed = swarm::config::load::parse(&path, &text).unwrap();
            assert!(
                parsed.hosts.is_some(),
                "{name} has no [expect] and is no split run"
            );
            assert!(
                hosts_runs.contains(&format!("\"{name}\"")),
                "no test runs {name}"
            );
            continue;
        }
        assert!(line.starts_with("PASS "), "{line}");
        scenarios += 1;
        check_kept_run(&name, &sb.out.join(stem));
    }
    let xml = xml.expect("the JUnit file");
    assert!(
        xml.contains(&format!(
            "tests=\"{scenarios}\" failures=\"0\" errors=\"0\""
        )),
        "{xml}"
    );
    sb.assert_clean();
}

/// Every process of a converged run ends with exit status 0 on every transport, run after
/// run: over Unix sockets an agent whose last command met the world's closed socket used to
/// exit 3 in about one run of three, so a single run would not catch it.
#[test]
fn every_process_exits_0_on_both_transports_run_after_run() {
    // (config, transport, rounds): eight rounds over sockets miss a one-in-three race with
    // probability (2/3)^8 < 4 %; grid16's sixteen agents each add a chance per run.
    let cases = [
        ("paper-fig2-d-large.toml", "uds", 8),
        ("paper-fig2-d-large.toml", "iceoryx2", 2),
        ("grid16.toml", "uds", 2),
        ("grid16.toml", "iceoryx2", 2),
    ];
    for (name, transport, rounds) in cases {
        let path = config(name);
        for round in 0..rounds {
            let mut sb = Sandbox::new(&format!("exits-{transport}-{round}"));
            let done = sb.run(&[
                "run",
                path.to_str().unwrap(),
                "--transport",
                transport,
                "--no-record",
            ]);
            let what = format!("{name} over {transport}, round {round}");
            assert_eq!(done.code, 0, "{what}: {}", done.stderr);
            let report = sb.report();
            assert_eq!(report["outcome"]["verdict"], "converged", "{what}");
            // The report says what the run talked over.
            assert_eq!(
                report["transport"],
                format!("{transport}, event wait"),
                "{what}"
            );
            assert_eq!(report["world_exit"], "exit status: 0", "{what}: world");
            for agent in report["agents"].as_array().unwrap() {
                assert_eq!(
                    agent["exit"], "exit status: 0",
                    "{what}: agent {}",
                    agent["id"]
                );
            }
            sb.assert_clean();
        }
    }
}
