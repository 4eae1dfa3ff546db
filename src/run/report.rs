//! What a finished run writes: `report.json` and the words of the verdict (`trajectory.csv`
//! is [`crate::run::trajectory_csv`]'s).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::math::bounds::GainBound;
use crate::run::verdict::{Measures, Outcome};

/// One robot's line in the report.
#[derive(Debug, Clone, Serialize)]
pub struct AgentReport {
    /// Robot id.
    pub(crate) id: u32,
    /// Position at the last judged tick.
    pub final_position: [f64; 2],
    /// Formation target (start centroid + shape), when there is one.
    pub(crate) target: Option<[f64; 2]>,
    /// Ticks at which the world scaled this robot's command down to a limit of its
    /// dynamics.
    pub(crate) saturated_commands: u64,
    /// Ticks at which this robot's command missed the deadline (or, in real-time mode, was
    /// stale).
    pub(crate) deadline_misses: u64,
    /// Ticks at which no agent was connected for this robot (dead or restarting).
    pub(crate) absent_ticks: u64,
    /// Ticks at which the world rejected this robot's command as not finite (NaN or
    /// infinite): the robot held still for them.
    pub(crate) rejected_commands: u64,
    /// Times the supervisor restarted this robot's agent.
    pub(crate) restarts: u32,
    /// How its process ended ("exit status: 0" after a clean stop); absent in-process.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) exit: Option<String>,
}

/// The bound as the report states it.
#[derive(Debug, Clone, Serialize)]
pub struct BoundReport {
    /// The numbers.
    #[serde(flatten)]
    pub(crate) bound: GainBound,
    /// configured / required.
    pub(crate) margin: f64,
    /// The plain-words reading, never claiming convergence.
    pub statement: String,
}

/// `report.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Config name.
    pub(crate) config: String,
    /// Config path as given.
    pub(crate) config_path: String,
    /// The config's description.
    pub(crate) description: String,
    /// "run" (processes) or "simulate" (in-process).
    pub(crate) mode: String,
    /// The control loop's transport (`iceoryx2`, `iceoryx2-events`, `uds`) and wait mode
    /// (`event`, `spin`, ...), and `realtime` with the rate where the world ran on the wall
    /// clock: what a user's program talked over. Absent in-process.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub transport: Option<String>,
    /// The verdict and its details.
    pub outcome: Outcome,
    /// One sentence a person reads first.
    pub summary: String,
    /// Ticks judged.
    pub ticks: u64,
    /// Simulated seconds (ticks · dt).
    pub(crate) simulated_time: f64,
    /// Wall-clock seconds from spawn to verdict.
    pub wall_time_s: f64,
    /// Euler step.
    pub(crate) dt: f64,
    /// Final distance to goal or largest formation error, plus min separation and speed.
    pub measures: Measures,
    /// The verdict's tolerance on the error.
    pub(crate) tolerance: f64,
    /// The paper's gain bound against the configured gain; `None` where no bound applies
    /// (a user's task: see [`NO_BOUND`]).
    pub bound: Option<BoundReport>,
    /// How the robots moved: the dynamics and their limits, swarm-wide and for each robot
    /// whose own differ.
    pub dynamics: crate::run::motion_report::DynamicsReport,
    /// Commands the world scaled down to a limit (the speed limit; a unicycle's turn rate; a
    /// double integrator's acceleration, or its velocity capped at the speed limit).
    pub(crate) saturated_commands: u64,
    /// NaN or infinite commands the world replaced by zero velocity (never integrated).
    pub(crate) rejected_commands: u64,
    /// How the world process ended; absent in-process.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) world_exit: Option<String>,
    /// Per robot.
    pub agents: Vec<AgentReport>,
    /// Every agent that went down, and its restart.
    pub restarts: Vec<crate::run::recovery_log::RestartRecord>,
    /// Every injected fault: when, detected when, recovered when.
    pub faults: Vec<crate::run::recovery_log::FaultRecord>,
    /// A split run's remote hosts: state, silences (seconds since the bridge started),
    /// refused frames and refused TLS handshakes, as the bridge recorded them in `hosts.json`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hosts: Option<serde_json::Value>,
    /// Inputs from other processes the world refused and dropped (Unix-socket transport:
    /// malformed datagrams), by reason; absent where nothing could be malformed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub refused_input: Option<crate::wire::refusals::Refusals>,
    /// Times the world made no progress for longer than the supervisor's warning limit
    /// (stopped, starved of CPU, blocked); empty for a world that never stalled.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub world_stalls: Vec<WorldStall>,
    /// Robots whose controllers answered far slower than the others' (empty when none).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub slow_agents: Vec<SlowAgent>,
    /// What the config's `[impairments]` did up to the last judged tick: entries dropped,
    /// observations delayed, commands lost; absent without the table.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub impairments: Option<crate::run::impair::ImpairmentCounts>,
}

/// A robot whose controller answered far slower than the rest of the swarm's (see the
/// supervisor's `slow_agents`): alive and answering, so no hang, but the likely cause of its
/// deadline misses or stale commands.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SlowAgent {
    /// Robot id.
    pub id: u32,
    /// Its controller's mean time from observation received to command sent, in µs (the
    /// agent's stamps on the shared monotonic clock).
    pub mean_answer_us: f64,
    /// The median of every robot's mean, in µs.
    pub swarm_median_us: f64,
}

/// A stretch of wall time in which the world published no new state although it had ticks
/// left to run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorldStall {
    /// The last tick whose state had arrived before the stall.
    pub after_tick: u64,
    /// How long no state came, in wall-clock seconds.
    pub seconds: f64,
}

/// What the report, `check` and the verdict say where bounds (6) and (11) do not apply: they
/// concern the paper's laws on the paper's tasks, and a user's task runs a user's controller.
pub const NO_BOUND: &str = "no bound applies: controller is user-defined";

/// The report's plain reading of bound (6)/(11) next to what the run measured.
pub(crate) fn bound_statement(bound: &GainBound, outcome: &Outcome) -> String {
    let relation = if bound.holds { ">" } else { "≤" };
    let gain = if bound.equation == "(6)" {
        "k_a"
    } else {
        "min k_i"
    };
    let status = if bound.holds {
        "holds"
    } else {
        "does not hold"
    };
    let measured = match outcome {
        Outcome::Converged => "this run converged".to_string(),
        Outcome::Incomplete { .. } => "the recording ends before this run's verdict".to_string(),
        other => format!("this run did not converge (measured: {})", other.name()),
    };
    format!(
        "bound {eq}, the paper's sufficient condition for a positive Laplacian, {status} \
         ({gain} = {cfg:?} {relation} {req:.6}); it rules out local maxima, not traps, so it \
         does not decide convergence: {measured}",
        eq = bound.equation,
        cfg = bound.configured,
        req = bound.required,
    )
}

/// A results file (`report.json`, `trajectory.csv`, a sweep's or a bench's JSON) could not
/// be written; names the file, which the OS's error alone does not.
#[derive(Debug, thiserror::Error)]
#[error("write {}", path.display())]
pub struct WriteError {
    /// The file.
    path: PathBuf,
    /// What the OS (or, for JSON, serde_json) said.
    #[source]
    source: std::io::Error,
}

impl WriteError {
    /// Turns an I/O error on `path` into a [`WriteError`] (for `map_err`).
    pub(crate) fn at(path: &Path) -> impl FnOnce(std::io::Error) -> Self + '_ {
        move |source| Self {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// Writes `value` as pretty JSON to `path`.
pub fn write_json(path: &Path, value: &impl Serialize) -> Result<(), WriteError> {
    let write = || -> std::io::Result<()> {
        let mut out = BufWriter::new(File::create(path)?);
        serde_json::to_writer_pretty(&mut out, value)?;
        out.write_all(b"\n")?;
        out.flush()
    };
    write().map_err(WriteError::at(path))
}
