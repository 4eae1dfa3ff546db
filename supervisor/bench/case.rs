//! One case of `supervisor bench`: a run through real processes with the world measuring
//! every tick, turned into a [`BenchRow`], in a namespace of its own.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use swarm::config::model::Scenario;
use swarm::transport::link::WaitMode;
use swarm::transport::namespace::Namespace;

use crate::bench::hosts::{self, BenchTransport};
use crate::bench::{name, BenchOptions, BenchRow, Machine};
use crate::run::{launch::run_costed, RunOptions};

/// The namespace of case `k`: derived from the base if one was given, else unique.
pub(crate) fn derived(opts: &BenchOptions, k: usize) -> Namespace {
    match &opts.namespace {
        Some(base) => Namespace {
            prefix: format!("{}b{k}_", base.prefix),
            root: PathBuf::from(format!("{}-b{k}", base.root.display())),
        },
        None => Namespace::unique(),
    }
}

/// Runs one case and reads what the world measured into its row.
pub(crate) fn case(
    scn: &Scenario,
    config: &Path,
    n: usize,
    (transport, wait, rate, record): (BenchTransport, WaitMode, Option<f64>, bool),
    namespace: Namespace,
    opts: &BenchOptions,
    machine: &Machine,
) -> Result<BenchRow> {
    crate::bench::stop::check()?;
    let stem = config
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let recorded = if record { "-recorded" } else { "" };
    let label = match rate {
        Some(r) => format!("{}-{r}hz-{stem}{recorded}", name(transport, wait)),
        None => format!("{}-{stem}{recorded}", name(transport, wait)),
    };
    let dir = opts.out.join("cases").join(label);
    let measure = dir.join("measure.json");
    let run_opts = RunOptions {
        config: config.to_path_buf(),
        out: dir.clone(),
        namespace: namespace.clone(),
        record_observations: false,
        transport: transport.local(),
        wait,
        measure: Some(measure.clone()),
        // Spinning processes each get a core of their own (bench skips the cases where the
        // machine has too few).
        pin: wait != WaitMode::Event,
        realtime: rate.map(|r| (r, None)),
        agent_delays: Vec::new(),
        bad_agents: Vec::new(),
        record,
        live: None,
        pace: None,
        world_priority: opts.world_priority,
        stall: crate::run::world_stall::StallLimits::defaults(
            scn.deadline,
            std::time::Duration::ZERO,
        ),
    };
    let _far_host = match transport {
        BenchTransport::Zenoh => Some(hosts::Daemon::start(config, &namespace, &dir)?),
        _ => None,
    };
    let (report, cost) = run_costed(scn, &run_opts)?;
    crate::bench::stop::check_case(&report.outcome)?;
    let text = std::fs::read_to_string(&measure)
        .with_context(|| format!("the world wrote no measurements ({})", report.summary))?;
    let m: serde_json::Value = serde_json::from_str(&text)?;
    let agents: Vec<_> = cost.agents.iter().flatten().collect();
    let connected_at = m["connected_at_ns"].as_u64().unwrap_or(0);
    let cdf = m["tick_cdf"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|p| Some((p[0].as_f64()?, p[1].as_f64()?)))
                .collect()
        })
        .unwrap_or_default();
    Ok(BenchRow {
        transport,
        wait,
        rate_hz: rate.unwrap_or(0.0),
        world_priority: opts.world_priority.unwrap_or(0),
        payload_entries: 0,
        payload_bytes: 0,
        agents: n,
        agent: "built-in",
        recorded: record,
        ticks: m["ticks"].as_u64().unwrap_or(0),
        miss_fraction: m["miss_fraction"].as_f64().unwrap_or(0.0),
        jitter_us: m["jitter_us"].clone(),
        ticks_per_second: m["ticks_per_second"].as_f64().unwrap_or(0.0),
        tick_us: m["tick_us"].clone(),
        to_agent_us: m["to_agent_us"].clone(),
        compute_us: m["compute_us"].clone(),
        to_world_us: m["to_world_us"].clone(),
        deadline_misses: m["misses"].as_u64().unwrap_or(0),
        spawn_to_connected_ms: connected_at.saturating_sub(cost.spawned_at_ns) as f64 / 1e6,
        world_cpu_s: cost.world.map_or(0.0, |u| u.cpu_s),
        world_max_rss_kb: cost.world.map_or(0, |u| u.max_rss_kb),
        agent_cpu_s_mean: agents.iter().map(|u| u.cpu_s).sum::<f64>() / agents.len().max(1) as f64,
        agent_max_rss_kb: agents.iter().map(|u| u.max_rss_kb).max().unwrap_or(0),
        floor_fraction: None,
        tick_cdf: cdf,
        machine: machine.clone(),
        repeat: 0,
        peer: crate::bench::peer_identity::PeerIdentity::of(transport),
    })
}
