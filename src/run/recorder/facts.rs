//! What a recorder is told besides the states ([`RunFacts`]) and why recording can fail
//! ([`RecordError`]).

use std::path::PathBuf;
use std::time::Duration;

use crate::plot::PlotError;
use crate::run::mcap::McapLogError;
use crate::run::report::WriteError;

/// What the runner knows of a run besides its states.
#[derive(Debug, Clone, Default)]
pub struct RunFacts {
    /// "run" (processes) or "simulate" (in-process).
    pub mode: &'static str,
    /// The control loop's transport and wait mode, as the report states it (`None`
    /// in-process).
    pub transport: Option<String>,
    /// Wall time from the first spawn (or the first tick) to the verdict.
    pub wall: Duration,
    /// Commands the world scaled down to the speed limit.
    pub saturated: u64,
    /// Non-finite commands the world replaced by zero velocity.
    pub rejected: u64,
    /// Restarts per robot, in robot order.
    pub restarts: Vec<u32>,
    /// How each agent process ended, in robot order (`None` in-process).
    pub agent_exits: Vec<Option<String>>,
    /// How the world process ended (`None` in-process).
    pub world_exit: Option<String>,
    /// Restarts and injected faults (empty in-process).
    pub recovery: crate::run::recovery_log::RecoveryLog,
    /// What the bridge wrote of the remote hosts (`hosts.json`), for a split run.
    pub hosts: Option<serde_json::Value>,
    /// What the world refused from other processes (malformed datagrams), if it counted.
    pub refused_input: Option<crate::wire::refusals::Refusals>,
    /// The world's stalls the supervisor saw.
    pub world_stalls: Vec<crate::run::report::WorldStall>,
    /// Robots whose controllers answered far slower than the others'.
    pub slow_agents: Vec<crate::run::report::SlowAgent>,
    /// What the config's `[impairments]` did up to the last judged tick (`None` without).
    pub impairments: Option<crate::run::impair::ImpairmentCounts>,
}

/// Why recording a run failed: its output directory, one of its files, or its picture.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The output directory could not be created.
    #[error("create {}", path.display())]
    CreateDir {
        /// The output directory.
        path: PathBuf,
        /// What the OS said.
        #[source]
        source: std::io::Error,
    },
    /// `trajectory.csv` or `report.json` could not be written.
    #[error(transparent)]
    Write(#[from] WriteError),
    /// `trajectory.svg` could not be drawn or written.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// `run.mcap` could not be written.
    #[error(transparent)]
    Mcap(#[from] McapLogError),
    /// A file drawn from the record (`trajectory.svg`, `report.html`) could not be written;
    /// the primary record (`run.mcap`, `report.json`, `trajectory.csv`) was complete before
    /// it was begun.
    #[error(
        "{} could not be written; the recording is intact: {intact} were complete before it \
         (verdict {verdict})",
        path.display()
    )]
    Derived {
        /// The derived file.
        path: PathBuf,
        /// The primary files, complete, as a list for people ("run.mcap, report.json and
        /// trajectory.csv").
        intact: String,
        /// The run's verdict, as the report names it.
        verdict: &'static str,
        /// Why it could not be written.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// The config file could not be read again for the recording.
    #[error("read {} for run.mcap", path.display())]
    ReadConfig {
        /// The config file.
        path: PathBuf,
        /// Why not.
        #[source]
        source: crate::config::bounded_read::ReadError,
    },
}
