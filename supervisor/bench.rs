//! `supervisor bench`: the real world → agent → world control loop through real processes,
//! over iceoryx2 and over Unix datagram sockets in the same run, from 1 to 256 agents.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde::Serialize;
use swarm::config::model::Scenario;
use swarm::run::report::write_json;
use swarm::transport::link::WaitMode;
use swarm::transport::namespace::Namespace;

use crate::bench_hosts::{self, BenchTransport};
pub use crate::bench_machine::Machine;
use crate::bench_output;
use crate::bench_workload::workload;
use crate::run::{run_costed, RunOptions};

/// What the user asked for.
#[derive(Clone)]
pub struct BenchOptions {
    /// Agent counts.
    pub agents: Vec<usize>,
    /// Lockstep ticks per case.
    pub ticks: u64,
    /// Transports to compare.
    pub transports: Vec<BenchTransport>,
    /// Wait modes; spin only runs where a core is free for each spinning process.
    pub waits: Vec<WaitMode>,
    /// Output directory.
    pub out: PathBuf,
    /// Base namespace; each case derives its own (`<prefix>b<k>_`, `<root>-b<k>`).
    pub namespace: Option<Namespace>,
    /// Real-time rates (Hz) to run besides lockstep, with event waits.
    pub rates: Vec<f64>,
    /// Observation sizes (entries) for the payload sweep: one robot sensing that many
    /// obstacles, lockstep.
    pub payloads: Vec<usize>,
    /// The repository's `python/` folder, when Python agent rows are asked for.
    pub python: Option<PathBuf>,
    /// The worlds' SCHED_FIFO priority, if they are to run under one.
    pub world_priority: Option<u8>,
    /// Rounds of the scaling and real-time cases, each round running every case once in
    /// the same order (so an A/B or a noisy machine gives medians of the same minutes).
    pub repeat: u32,
    /// The transports asked for that this build cannot measure, each with why and how to
    /// enable it (printed under the tables).
    pub unavailable: Vec<String>,
}

/// One measured case.
#[derive(Debug, Clone, Serialize)]
pub struct BenchRow {
    /// Transport of the control loop.
    pub(crate) transport: BenchTransport,
    /// How processes waited.
    pub(crate) wait: WaitMode,
    /// 0 in lockstep; the world's tick rate in real-time mode.
    pub(crate) rate_hz: f64,
    /// The world's SCHED_FIFO priority (0: the normal policy; always 0 for the floor).
    pub(crate) world_priority: u8,
    /// Entries per observation in the payload sweep (0 for the formation workload).
    pub(crate) payload_entries: usize,
    /// Bytes per observation in the payload sweep (header + entries).
    pub(crate) payload_bytes: usize,
    /// Number of agents.
    pub(crate) agents: usize,
    /// Which agent program answered: `built-in` or `python`.
    pub(crate) agent: &'static str,
    /// Whether the supervisor recorded the run into run.mcap (off unless measured).
    pub(crate) recorded: bool,
    /// Ticks measured.
    pub(crate) ticks: u64,
    /// Commands missed or stale, over commands expected.
    pub(crate) miss_fraction: f64,
    /// Real-time mode: how late ticks started.
    pub(crate) jitter_us: serde_json::Value,
    /// Lockstep ticks per wall-clock second.
    pub(crate) ticks_per_second: f64,
    /// Tick latency summary (µs).
    pub(crate) tick_us: serde_json::Value,
    /// World publish to agent receive (µs).
    pub(crate) to_agent_us: serde_json::Value,
    /// Agent compute (µs).
    pub(crate) compute_us: serde_json::Value,
    /// Agent publish to world receive (µs).
    pub(crate) to_world_us: serde_json::Value,
    /// Commands that missed the deadline.
    pub(crate) deadline_misses: u64,
    /// Spawn to every agent connected (ms).
    pub(crate) spawn_to_connected_ms: f64,
    /// World CPU seconds.
    pub(crate) world_cpu_s: f64,
    /// World peak RSS (kB).
    pub(crate) world_max_rss_kb: u64,
    /// Mean agent CPU seconds.
    pub(crate) agent_cpu_s_mean: f64,
    /// Largest agent peak RSS (kB).
    pub(crate) agent_max_rss_kb: u64,
    /// Lockstep rows: ticks/s over the floor's (`limit`) ticks/s at the same agent count.
    pub(crate) floor_fraction: Option<f64>,
    #[serde(skip)]
    pub(crate) tick_cdf: Vec<(f64, f64)>,
    /// Where it was measured.
    pub(crate) machine: Machine,
    /// Which round of `--repeat` the row belongs to (0 for the first or only one).
    pub(crate) repeat: u32,
    /// The peer runtime, its version and setting (empty for the project's own transports).
    #[serde(flatten)]
    pub(crate) peer: crate::bench_peers::PeerIdentity,
}

impl BenchRow {
    /// The row's case label, e.g. `iceoryx2-event` or `iceoryx2-events-event-python`.
    pub fn label(&self) -> String {
        let base = name(self.transport, self.wait);
        let base = match self.agent {
            "built-in" => base,
            agent => format!("{base}-{agent}"),
        };
        if self.recorded {
            base + "-recorded"
        } else {
            base
        }
    }
}

/// A case's label, e.g. `iceoryx2-event`.
pub fn name(t: BenchTransport, w: WaitMode) -> String {
    let t = t.label();
    let w = match w {
        WaitMode::Event => "event",
        WaitMode::Spin => "spin",
        WaitMode::Adaptive => "adaptive",
    };
    format!("{t}-{w}")
}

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

/// Runs every case, writes bench.json, bench.csv and the plots, prints the table. SIGINT or
/// SIGTERM ends the bench after the running case (which is not counted): the rows measured
/// before it are written all the same, and the error says so.
pub fn bench(opts: &BenchOptions) -> Result<Vec<BenchRow>> {
    crate::bench_stop::watch();
    let machine = Machine::read();
    std::fs::create_dir_all(opts.out.join("configs"))?;
    let mut rows = Vec::new();
    let measured = measure(opts, &machine, &mut rows);
    if let Err(e) = measured {
        if !e.is::<crate::bench_stop::Interrupted>() {
            return Err(e);
        }
        if rows.is_empty() {
            return Err(e.context("no case finished"));
        }
        publish(opts, &machine, &mut rows)?;
        let done = format!(
            "{} case{} measured, written to {}",
            rows.len(),
            if rows.len() == 1 { "" } else { "s" },
            opts.out.join("bench.json").display()
        );
        return Err(e.context(done));
    }
    publish(opts, &machine, &mut rows)?;
    Ok(rows)
}

/// Every case the options ask for, in order, appended to `rows`.
fn measure(opts: &BenchOptions, machine: &Machine, rows: &mut Vec<BenchRow>) -> Result<()> {
    let rounds = opts.repeat.max(1);
    for round in 0..rounds {
        if rounds > 1 {
            eprintln!("round {} of {rounds}", round + 1);
        }
        // Each round's cases get a directory of their own.
        let mut this = opts.clone();
        if rounds > 1 {
            this.out = opts.out.join(format!("round{}", round + 1));
        }
        let first = rows.len();
        let done = scaling_round(&this, &opts.out.join("configs"), machine, rows);
        // Numbered before the error goes up: an interrupted round's finished cases are
        // written too, under their own round.
        rows[first..].iter_mut().for_each(|r| r.repeat = round);
        done?;
    }
    crate::bench_payload::payload_sweep(opts, machine, rows)?;
    crate::bench_python::cases(opts, machine, rows)?;
    crate::bench_record::recording_cost(opts, machine, rows)
}

/// Writes bench.json, bench.csv and the plots of `rows` and prints their table.
fn publish(opts: &BenchOptions, machine: &Machine, rows: &mut [BenchRow]) -> Result<()> {
    crate::bench_floor::fractions(rows);
    write_json(&opts.out.join("bench.json"), &rows)?;
    bench_output::write_csv(&opts.out.join("bench.csv"), rows)?;
    bench_output::plots(&opts.out, rows)?;
    bench_output::print_table(rows, machine);
    crate::bench_medians::print(rows);
    crate::bench_peers::print(rows, &opts.unavailable);
    Ok(())
}

/// One round of the scaling cases (every agent count, transport and wait mode, lockstep
/// and the real-time rates), appended to `rows`. Their configs go to `configs`, the same
/// for every round: the cases after the rounds (the recording's cost) read them there.
fn scaling_round(
    opts: &BenchOptions,
    configs: &Path,
    machine: &Machine,
    rows: &mut Vec<BenchRow>,
) -> Result<()> {
    for &n in &opts.agents {
        let config = configs.join(format!("ring-{n}.toml"));
        std::fs::write(&config, workload(n, opts.ticks))?;
        let local = Scenario::load(&config)?;
        for &transport in &opts.transports {
            if transport == BenchTransport::Limit {
                eprintln!("  limit (the floor) with {n} agents, {} ticks…", opts.ticks);
                let namespace = derived(opts, rows.len());
                rows.push(crate::bench_floor::case(
                    n, opts.ticks, &namespace, machine,
                )?);
                continue;
            }
            let (scn, config) = match transport {
                BenchTransport::Zenoh => bench_hosts::split(&config, &local)?,
                _ => (local.clone(), config.clone()),
            };
            for &wait in &opts.waits {
                if wait != WaitMode::Event
                    && (transport == BenchTransport::Zenoh
                        || crate::bench_peers::is_peer(transport))
                {
                    // The far host's agents block; the peers are measured as their users
                    // run them, blocking in their own receive.
                    continue;
                }
                if wait != WaitMode::Event && n + 1 > machine.cores {
                    eprintln!(
                        "  skip {} with {n} agents: spinning needs a core per process ({} cores)",
                        name(transport, wait),
                        machine.cores
                    );
                    continue;
                }
                eprintln!(
                    "  {} with {n} agents, {} ticks…",
                    name(transport, wait),
                    opts.ticks
                );
                let namespace = derived(opts, rows.len());
                rows.push(case(
                    &scn,
                    &config,
                    n,
                    (transport, wait, None, false),
                    namespace,
                    opts,
                    machine,
                )?);
            }
            for &rate in &opts.rates {
                if crate::bench_peers::is_peer(transport) {
                    continue; // the peer table compares lockstep
                }
                let label = name(transport, WaitMode::Event);
                if let Some(reached) = crate::bench_overload::too_slow_for(rows, transport, n, rate)
                {
                    eprintln!("  skip {label} real-time at {rate} Hz with {n} agents: lockstep reached {reached:.0} ticks/s, every tick would overrun");
                    continue;
                }
                eprintln!(
                    "  {label} real-time at {rate} Hz with {n} agents, {} ticks…",
                    opts.ticks
                );
                let namespace = derived(opts, rows.len());
                rows.push(case(
                    &scn,
                    &config,
                    n,
                    (transport, WaitMode::Event, Some(rate), false),
                    namespace,
                    opts,
                    machine,
                )?);
            }
        }
    }
    Ok(())
}

pub(crate) fn case(
    scn: &Scenario,
    config: &Path,
    n: usize,
    (transport, wait, rate, record): (BenchTransport, WaitMode, Option<f64>, bool),
    namespace: Namespace,
    opts: &BenchOptions,
    machine: &Machine,
) -> Result<BenchRow> {
    crate::bench_stop::check()?;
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
        stall: crate::world_stall::StallLimits::defaults(scn.deadline, std::time::Duration::ZERO),
    };
    let _far_host = match transport {
        BenchTransport::Zenoh => Some(bench_hosts::Daemon::start(config, &namespace, &dir)?),
        _ => None,
    };
    let (report, cost) = run_costed(scn, &run_opts)?;
    crate::bench_stop::check_case(&report.outcome)?;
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
        peer: crate::bench_peers::PeerIdentity::of(transport),
    })
}
