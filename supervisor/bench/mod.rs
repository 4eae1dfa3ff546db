//! `supervisor bench`: the control loop through real processes, measured per transport,
//! wake path and agent count, and the files and tables that report it.

pub mod case;
pub mod floor;
pub mod hosts;
pub mod machine;
pub mod medians;
pub mod output;
pub mod overload;
pub mod payload;
pub mod peer_identity;
pub mod peers;
pub mod plan;
pub mod python;
pub mod record;
pub mod sizes;
pub mod stop;
pub mod workload;

use std::path::PathBuf;

use serde::Serialize;
use swarm::transport::link::WaitMode;
use swarm::transport::namespace::Namespace;

use crate::bench::hosts::BenchTransport;
pub use crate::bench::machine::Machine;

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
    pub(crate) peer: crate::bench::peer_identity::PeerIdentity,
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
