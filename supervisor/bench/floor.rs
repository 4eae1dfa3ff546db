//! The benchmark's `limit` rows: the `floor` binary's ticks at each agent count, and every
//! lockstep row's fraction of them.

use std::process::Command;

use anyhow::{bail, Context, Result};
use swarm::transport::link::WaitMode;
use swarm::transport::namespace::Namespace;

use crate::bench::hosts::BenchTransport;
use crate::bench::{BenchRow, Machine};
use swarm::ops::children::sibling_binary;

/// Runs `floor lead` with `n` followers for `ticks` ticks through a tick-sync file of
/// `namespace` (in its root, which is removed afterwards; named as the namespace's own, so
/// that `supervisor clean` removes it after a killed bench) and turns its line into a row.
pub fn case(n: usize, ticks: u64, namespace: &Namespace, machine: &Machine) -> Result<BenchRow> {
    crate::bench::stop::check()?;
    let dir = &namespace.root;
    std::fs::create_dir_all(dir).with_context(|| format!("create {}", dir.display()))?;
    let output = Command::new(sibling_binary("floor")?)
        .args([
            "lead",
            "--agents",
            &n.to_string(),
            "--ticks",
            &ticks.to_string(),
        ])
        .arg("--file")
        .arg(swarm::transport::ticksync::path(namespace))
        .output()
        .context("run the floor benchmark");
    let _ = std::fs::remove_dir_all(dir);
    // Ctrl-C reaches the floor's processes too: that is the interruption, not a failure.
    crate::bench::stop::check()?;
    let output = output?;
    if !output.status.success() {
        bail!(
            "floor with {n} agents failed: {}",
            String::from_utf8_lossy(&output.stderr).trim()
        );
    }
    let m: serde_json::Value = serde_json::from_slice(&output.stdout).with_context(|| {
        format!(
            "floor printed {:?}",
            String::from_utf8_lossy(&output.stdout)
        )
    })?;
    let us = |key: &str| m[key].as_f64().unwrap_or(f64::NAN) / 1e3;
    Ok(BenchRow {
        transport: BenchTransport::Limit,
        wait: WaitMode::Event,
        rate_hz: 0.0,
        world_priority: 0,
        payload_entries: 0,
        payload_bytes: 0,
        agents: n,
        agent: "built-in",
        recorded: false,
        ticks,
        miss_fraction: 0.0,
        jitter_us: serde_json::Value::Null,
        ticks_per_second: m["ticks_per_s"].as_f64().unwrap_or(0.0),
        tick_us: serde_json::json!({ "p50": us("tick_p50_ns"), "p99": us("tick_p99_ns") }),
        to_agent_us: serde_json::Value::Null,
        compute_us: serde_json::Value::Null,
        to_world_us: serde_json::Value::Null,
        deadline_misses: 0,
        spawn_to_connected_ms: 0.0,
        world_cpu_s: 0.0,
        world_max_rss_kb: 0,
        agent_cpu_s_mean: 0.0,
        agent_max_rss_kb: 0,
        floor_fraction: Some(1.0),
        tick_cdf: Vec::new(),
        machine: machine.clone(),
        repeat: 0,
        peer: Default::default(),
    })
}

/// Sets `floor_fraction` on every lockstep formation row that has a `limit` row at its
/// agent count in the same round of `--repeat` (the rows after the rounds, the recording's
/// cost among them, take the first round's floor).
pub fn fractions(rows: &mut [BenchRow]) {
    let floors: Vec<(usize, u32, f64)> = rows
        .iter()
        .filter(|r| r.transport == BenchTransport::Limit)
        .map(|r| (r.agents, r.repeat, r.ticks_per_second))
        .collect();
    for r in rows.iter_mut() {
        if r.transport == BenchTransport::Limit || r.rate_hz > 0.0 || r.payload_entries > 0 {
            continue;
        }
        r.floor_fraction = floors
            .iter()
            .find(|(n, k, _)| *n == r.agents && *k == r.repeat)
            .map(|(_, _, f)| r.ticks_per_second / f);
    }
}
