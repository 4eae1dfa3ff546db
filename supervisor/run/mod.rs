//! What one multi-process run is given besides its scenario ([`RunOptions`]), shared by
//! `run`, `sweep`'s replays and `bench`'s cases.

pub mod agents;
pub mod bridge;
pub mod dora_flow;
pub mod launch;
pub mod live_view;
pub mod progress;
pub mod slow_agents;
pub mod state_batch;
pub mod supervision;
pub mod transport_choice;
pub mod world_args;
pub mod world_progress;
pub mod world_stall;

use std::path::PathBuf;

use swarm::transport::link::{Transport, WaitMode};
use swarm::transport::namespace::Namespace;

use crate::run::world_stall::StallLimits;

/// What `run` needs besides the scenario.
pub struct RunOptions {
    /// The config file, as given.
    pub config: PathBuf,
    /// The run directory.
    pub out: PathBuf,
    /// The run's iceoryx2 namespace.
    pub namespace: Namespace,
    /// Make every agent record what it received into `out/observations/`.
    pub record_observations: bool,
    /// Transport of the control loop and how processes wait.
    pub transport: Transport,
    /// How the world and agents wait for messages.
    pub wait: WaitMode,
    /// Where the world writes its latency measurements, if anywhere ([`REALTIME_TIMING`](crate::run::launch::REALTIME_TIMING) in
    /// the run directory for a real-time `run`, a case's file for `bench`).
    pub measure: Option<PathBuf>,
    /// Pin the world to CPU 0 and agent k to CPU k+1 (spinning benchmarks on free cores).
    pub pin: bool,
    /// Real-time mode: the world's tick rate (Hz) and command age limit (µs); lockstep if None.
    pub realtime: Option<(f64, Option<f64>)>,
    /// Robots whose agents wait this many µs before each answer (deliberately slow).
    pub agent_delays: Vec<(u32, u64)>,
    /// Robots whose agents send bad commands, and which kind (nan, inf, fast).
    pub bad_agents: Vec<(u32, String)>,
    /// Record the run into `run.mcap` (off for benchmark cases unless measured).
    pub record: bool,
    /// Serve the live view (Foxglove WebSocket protocol) on this address.
    pub live: Option<swarm::run::live::LiveOptions>,
    /// Lockstep: run at most this many times real time (the world waits), for watching.
    pub pace: Option<f64>,
    /// When a world without progress is warned about and when it fails the run.
    pub stall: StallLimits,
    /// The world's SCHED_FIFO priority, if it is to run under one.
    pub world_priority: Option<u8>,
}

impl RunOptions {
    /// The control loop as the report states it: `uds, event wait`, `iceoryx2, event wait,
    /// real time at 1000 Hz`.
    pub fn transport_words(&self) -> String {
        let mut words = format!(
            "{}, {} wait",
            swarm::agent::enum_name(self.transport),
            swarm::agent::enum_name(self.wait)
        );
        if let Some((rate, _)) = self.realtime {
            words.push_str(&format!(", real time at {rate} Hz"));
        }
        words
    }
}
