//! What `supervisor run` (and `simulate`, `replay`) print once a run is over: the verdict,
//! the summary, and one line per restart, host and injected fault.

use swarm::run::report::Report;

/// The verdict of a finished run, its summary, and what happened to its agents and hosts.
pub fn print(report: &Report, out: &std::path::Path) {
    println!();
    println!("verdict: {}", report.outcome.name());
    println!("  {}", report.summary);
    println!(
        "  min separation {:.6}, wall time {:.2} s",
        report.measures.min_separation, report.wall_time_s
    );
    println!(
        "  {}",
        report
            .bound
            .as_ref()
            .map_or(swarm::run::report::NO_BOUND, |b| b.statement.as_str())
    );
    print_recovery(report);
    // run.mcap first where there is one (not after --no-record, nor for a replay).
    let mcap = if out.join("run.mcap").is_file() {
        "run.mcap, "
    } else {
        ""
    };
    println!(
        "  results: {}/{mcap}report.json, report.html, trajectory.csv, trajectory.svg",
        out.display()
    );
}

/// The restarts and injected faults of a run, one line each.
fn print_recovery(report: &Report) {
    let ms = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v:.1} ms"));
    for r in &report.restarts {
        let after = match (r.restarted_s, r.recovered_s) {
            (Some(restarted), Some(recovered)) => format!(
                "restarted after {:.1} ms, recovered after {:.1} ms",
                (restarted - r.detected_s) * 1e3,
                (recovered - r.detected_s) * 1e3
            ),
            (Some(restarted), None) => format!(
                "restarted after {:.1} ms, not recovered",
                (restarted - r.detected_s) * 1e3
            ),
            _ => "not restarted".to_string(),
        };
        println!(
            "  robot {}: agent {} (detected by {} at tick {}); {after}",
            r.robot, r.cause, r.detected_by, r.detected_at_tick
        );
    }
    for h in report
        .hosts
        .as_ref()
        .and_then(|h| h["hosts"].as_array())
        .into_iter()
        .flatten()
    {
        let silences = h["silences"].as_array().map_or(0, Vec::len);
        let links = match h["refused_links"].as_u64() {
            Some(n) if n > 0 => format!(
                ", {n} TLS handshakes refused ({})",
                h["link_refusal"].as_str().unwrap_or("?")
            ),
            _ => String::new(),
        };
        println!(
            "  host {} ({}): {}, silent {silences} times, {} frames refused{links}",
            h["name"].as_str().unwrap_or("?"),
            h["endpoint"].as_str().unwrap_or("?"),
            h["state"].as_str().unwrap_or("?"),
            h["refused_frames"]
        );
    }
    for a in &report.slow_agents {
        println!(
            "  robot {}: a slow controller: it took {:.1} ms per answer on average, {:.0}× the swarm's median {:.3} ms",
            a.id,
            a.mean_answer_us / 1e3,
            a.mean_answer_us / a.swarm_median_us,
            a.swarm_median_us / 1e3
        );
    }
    for s in &report.world_stalls {
        println!(
            "  world stalled {:.1} s after tick {} (no new state: stopped, starved of CPU or blocked)",
            s.seconds, s.after_tick
        );
    }
    for f in &report.faults {
        println!(
            "  fault {}: {}; detected in {}, recovered in {}",
            f.fault,
            f.result,
            ms(f.detection_ms),
            ms(f.recovery_ms)
        );
    }
}
