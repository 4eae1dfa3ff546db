//! What `supervisor bench` writes and prints: `bench.csv`, the two SVGs, and the tables.

use std::io::Write;
use std::path::Path;

use anyhow::Result;
use swarm::plot::bench::{write_cdf_svg, write_scaling_svg, Series};

use crate::bench::hosts::BenchTransport;
use crate::bench::{name, BenchRow, Machine};

/// Writes every row, one line each: lockstep, real-time and payload rows alike (the
/// `rate_hz` and `payload_entries` columns say which; the real-time columns come last).
pub fn write_csv(path: &Path, rows: &[BenchRow]) -> Result<()> {
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    let stats = ["min", "p50", "p90", "p99", "p999", "max"];
    let mut header =
        String::from("transport,wait,agent,recorded,agents,ticks,ticks_per_second,floor_fraction");
    for what in ["tick_us", "to_agent_us", "compute_us", "to_world_us"] {
        for s in stats {
            header += &format!(",{what}_{s}");
        }
    }
    header += ",deadline_misses,spawn_to_connected_ms,world_cpu_s,world_max_rss_kb,agent_cpu_s_mean,agent_max_rss_kb,cpu,cores,kernel,profile";
    header += ",rate_hz,payload_entries,payload_bytes,miss_fraction";
    for s in stats {
        header += &format!(",jitter_us_{s}");
    }
    header += ",world_priority,repeat,peer,peer_version,setting";
    writeln!(out, "{header}")?;
    for r in rows {
        let mut line = format!(
            "{},{},{},{},{},{},{:.1},{:.4}",
            r.transport.label(),
            name(r.transport, r.wait).rsplit('-').next().unwrap_or(""),
            r.agent,
            r.recorded,
            r.agents,
            r.ticks,
            r.ticks_per_second,
            r.floor_fraction.unwrap_or(f64::NAN)
        );
        for v in [&r.tick_us, &r.to_agent_us, &r.compute_us, &r.to_world_us] {
            for s in stats {
                line += &format!(",{:.3}", q(v, s));
            }
        }
        line += &format!(
            ",{},{:.1},{:.3},{},{:.4},{},\"{}\",{},{},{}",
            r.deadline_misses,
            r.spawn_to_connected_ms,
            r.world_cpu_s,
            r.world_max_rss_kb,
            r.agent_cpu_s_mean,
            r.agent_max_rss_kb,
            r.machine.cpu,
            r.machine.cores,
            r.machine.kernel,
            r.machine.profile
        );
        line += &format!(
            ",{},{},{},{:.6}",
            r.rate_hz, r.payload_entries, r.payload_bytes, r.miss_fraction
        );
        for s in stats {
            line += &format!(",{:.3}", q(&r.jitter_us, s));
        }
        line += &format!(
            ",{},{},{},{},{}",
            r.world_priority, r.repeat, r.peer.peer, r.peer.peer_version, r.peer.setting
        );
        writeln!(out, "{line}")?;
    }
    out.flush()?;
    Ok(())
}

/// Whether a row belongs to the lockstep scaling runs (not real-time, not the payload sweep).
fn is_scaling(r: &BenchRow) -> bool {
    r.rate_hz == 0.0 && r.payload_entries == 0
}

pub fn plots(out: &Path, rows: &[BenchRow]) -> Result<()> {
    let rows: Vec<BenchRow> = rows.iter().filter(|r| is_scaling(r)).cloned().collect();
    let rows = rows.as_slice();
    let mut names: Vec<String> = rows.iter().map(|r| r.label()).collect();
    names.dedup();
    names.sort();
    names.dedup();
    let mut scaling = Vec::new();
    for n in &names {
        let of: Vec<&BenchRow> = rows.iter().filter(|r| &r.label() == n).collect();
        for (stat, label) in [("p50", "p50"), ("p99", "p99")] {
            scaling.push(Series {
                label: format!("{n} {label}"),
                points: of
                    .iter()
                    .map(|r| (r.agents as f64, q(&r.tick_us, stat)))
                    .collect(),
            });
        }
    }
    write_scaling_svg(
        &out.join("tick-latency-vs-agents.svg"),
        "Lockstep tick latency vs agents",
        &scaling,
    )?;
    let cdf: Vec<Series> = rows
        .iter()
        .map(|r| Series {
            label: format!("{} N={}", r.label(), r.agents),
            points: r.tick_cdf.clone(),
        })
        .collect();
    write_cdf_svg(&out.join("tick-latency-cdf.svg"), "Tick latency CDF", &cdf)?;
    Ok(())
}

pub fn print_table(rows: &[BenchRow], m: &Machine) {
    println!();
    println!(
        "machine: {} ({} cores), kernel {}, {} build",
        m.cpu, m.cores, m.kernel, m.profile
    );
    println!(
        "{:<28} {:>6} {:>10} {:>6} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>7} {:>10} {:>9} {:>9}",
        "transport",
        "agents",
        "ticks/s",
        "floor",
        "tick p50",
        "tick p99",
        "p99.9",
        "hop→agt",
        "compute",
        "hop→wld",
        "misses",
        "connect ms",
        "world MB",
        "agent MB"
    );
    for r in rows.iter().filter(|r| is_scaling(r)) {
        println!(
            "{:<28} {:>6} {:>10.0} {:>6} {:>9.1} {:>9.1} {:>9.1} {:>9.1} {:>9.2} {:>9.1} {:>7} {:>10.1} {:>9.1} {:>9.1}",
            r.label(),
            r.agents,
            r.ticks_per_second,
            percent(r.floor_fraction),
            q(&r.tick_us, "p50"),
            q(&r.tick_us, "p99"),
            q(&r.tick_us, "p999"),
            q(&r.to_agent_us, "p50"),
            q(&r.compute_us, "p50"),
            q(&r.to_world_us, "p50"),
            r.deadline_misses,
            r.spawn_to_connected_ms,
            r.world_max_rss_kb as f64 / 1024.0,
            r.agent_max_rss_kb as f64 / 1024.0
        );
    }
    println!("lockstep, formation workload (ring of N robots; one navigating robot for N = 1):");
    println!("(floor: ticks/s as a share of the `limit` row's at the same N: one futex broadcast out, a countdown back, nothing else)");
    println!("(latencies in µs, medians for the hops; hop→agt: world publish to agent receive; hop→wld: agent publish to world receive)");
    print_payloads(rows);
    let realtime: Vec<&BenchRow> = rows.iter().filter(|r| r.rate_hz > 0.0).collect();
    if realtime.is_empty() {
        return;
    }
    println!();
    println!("real-time mode (event waits): commands missed or stale, tick start jitter");
    println!(
        "{:<10} {:>6} {:>9} {:>9} {:>11} {:>11}",
        "transport", "agents", "rate Hz", "missed %", "jitter p50", "jitter p99"
    );
    for r in &realtime {
        println!(
            "{:<10} {:>6} {:>9.0} {:>9.3} {:>11.1} {:>11.1}",
            r.transport.label(),
            r.agents,
            r.rate_hz,
            100.0 * r.miss_fraction,
            q(&r.jitter_us, "p50"),
            q(&r.jitter_us, "p99")
        );
    }
    let mut keys: Vec<(String, usize)> = realtime.iter().map(|r| (r.label(), r.agents)).collect();
    keys.dedup();
    for (label, n) in keys {
        let best = realtime
            .iter()
            .filter(|r| r.label() == label && r.agents == n && r.miss_fraction < 0.001)
            .map(|r| r.rate_hz)
            .fold(None, |a: Option<f64>, b| Some(a.map_or(b, |a| a.max(b))));
        match best {
            Some(rate) => {
                println!("  {label} with {n} agents sustains {rate:.0} Hz with < 0.1 % missed")
            }
            None => println!(
                "  {label} with {n} agents sustains none of the rates tried with < 0.1 % missed"
            ),
        }
    }
}

/// The payload sweep: round trip and hop per size and transport, and iceoryx2's speed-up.
fn print_payloads(rows: &[BenchRow]) {
    let sizes: Vec<usize> = {
        let mut v: Vec<usize> = rows
            .iter()
            .filter(|r| r.payload_entries > 0)
            .map(|r| r.payload_entries)
            .collect();
        v.dedup();
        v
    };
    if sizes.is_empty() {
        return;
    }
    println!();
    println!("payload sweep (1 agent, lockstep): tick p50 µs, hop world→agent p50 µs");
    println!(
        "{:>8} {:>9} {:>13} {:>13} {:>12} {:>12} {:>10}",
        "entries", "bytes", "iceoryx2 tick", "uds tick", "iceoryx2 hop", "uds hop", "uds/iox2"
    );
    for k in sizes {
        let of = |t: BenchTransport| {
            rows.iter()
                .find(|r| r.payload_entries == k && r.transport == t)
        };
        let (Some(i), Some(u)) = (of(BenchTransport::Iceoryx2), of(BenchTransport::Uds)) else {
            continue;
        };
        println!(
            "{:>8} {:>9} {:>13.1} {:>13.1} {:>12.1} {:>12.1} {:>9.2}×",
            k,
            i.payload_bytes,
            q(&i.tick_us, "p50"),
            q(&u.tick_us, "p50"),
            q(&i.to_agent_us, "p50"),
            q(&u.to_agent_us, "p50"),
            q(&u.tick_us, "p50") / q(&i.tick_us, "p50")
        );
    }
}

/// A latency statistic of a row's summary (NaN when absent).
pub(crate) fn q(v: &serde_json::Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or(f64::NAN)
}

/// A fraction as a whole percentage, or "—" without one (no `limit` row at that N).
pub(crate) fn percent(fraction: Option<f64>) -> String {
    match fraction {
        Some(f) => format!("{:.0}%", 100.0 * f),
        None => "—".into(),
    }
}
