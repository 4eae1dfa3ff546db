//! The benchmark runs end to end with tiny settings and writes well-formed outputs; the two
//! transports give byte-identical trajectories. Correctness only: no timing is asserted.

mod common;

use common::{config, Sandbox};

#[test]
fn bench_writes_a_row_per_case_with_the_machine() {
    let mut sb = Sandbox::new("bench");
    let out = sb.out.to_str().unwrap().to_string();
    let done = sb.run(&[
        "bench", "--agents", "1,3", "--ticks", "40", "--wait", "event", "--out", &out,
    ]);
    assert_eq!(
        done.code, 0,
        "stdout:\n{}\nstderr:\n{}",
        done.stdout, done.stderr
    );
    let rows: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sb.out.join("bench.json")).unwrap()).unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 4, "2 agent counts × 2 transports");
    for r in rows {
        assert_eq!(r["ticks"], 40, "{r}");
        assert_eq!(r["deadline_misses"], 0, "{r}");
        let agents = r["agents"].as_u64().unwrap();
        assert_eq!(r["tick_us"]["samples"], 40);
        assert_eq!(r["to_agent_us"]["samples"].as_u64().unwrap(), 40 * agents);
        assert!(r["tick_us"]["p50"].as_f64().unwrap() > 0.0);
        assert!(r["tick_us"]["min"].as_f64().unwrap() <= r["tick_us"]["max"].as_f64().unwrap());
        assert!(
            r["world_max_rss_kb"].as_u64().unwrap() > 0
                && r["agent_max_rss_kb"].as_u64().unwrap() > 0
        );
        assert!(
            !r["machine"]["cpu"].as_str().unwrap().is_empty()
                && r["machine"]["cores"].as_u64().unwrap() >= 1
        );
    }
    let csv = std::fs::read_to_string(sb.out.join("bench.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 5);
    let columns = lines[0].split(',').count();
    assert!(
        lines[1..].iter().all(|l| l.split(',').count() == columns),
        "{csv}"
    );
    for svg in ["tick-latency-vs-agents.svg", "tick-latency-cdf.svg"] {
        let text = std::fs::read_to_string(sb.out.join(svg)).unwrap();
        assert!(
            text.contains("<svg") && text.contains("iceoryx2-event") && text.contains("uds-event"),
            "{svg}"
        );
    }
    sb.assert_clean();
}

#[test]
fn both_transports_give_byte_identical_trajectories() {
    let path = config("paper-fig2-d-large.toml");
    let mut trajectories = Vec::new();
    for transport in ["iceoryx2", "uds"] {
        let mut sb = Sandbox::new(transport);
        let done = sb.run(&["run", path.to_str().unwrap(), "--transport", transport]);
        assert_eq!(done.code, 0, "{transport}: {}", done.stderr);
        sb.assert_clean();
        trajectories.push(std::fs::read(sb.out.join("trajectory.csv")).unwrap());
    }
    assert!(trajectories[0].len() > 1000);
    assert!(
        trajectories[0] == trajectories[1],
        "iceoryx2 and uds trajectories differ"
    );
}
