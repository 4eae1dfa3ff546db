//! The supervisor's command line: one argument struct per subcommand.
//!
//! The `///` comments below are also clap's `--help` text, shown as written: placeholders
//! such as `runs/<config>-<UTC time>` stay bare there, so rustdoc's HTML check is off here.

#![allow(rustdoc::invalid_html_tags)]

pub mod flag_values;

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use swarm::transport::link::{Transport, WaitMode};

use crate::bench::hosts::BenchTransport;

/// Launch and judge robot swarms as real processes over iceoryx2 shared memory.
#[derive(Debug, Parser)]
#[command(version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Cmd,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Cmd {
    /// Run a config as processes (world + one agent per robot) and report the verdict.
    Run(RunArgs),
    /// Run a config in-process (no processes, same maths) and write the same files.
    Simulate(SimulateArgs),
    /// Rebuild a run from its run.mcap (report.json, report.html, trajectory.csv, trajectory.svg) and
    /// judge its verdict again from the recorded states; a recording cut short (a killed run)
    /// is rebuilt up to its last complete chunk, verdict `incomplete` unless its states decide.
    Replay(ReplayArgs),
    /// Many in-process runs over starts drawn from W and a range of gains: the measured
    /// fraction that converges, the traps, and pictures.
    Sweep(SweepArgs),
    /// Benchmark the control loop through real processes: iceoryx2 against Unix datagram
    /// sockets, from 1 to 256 agents, real-time rates and payload sizes (about two and a half
    /// minutes with the defaults).
    Bench(BenchArgs),
    /// Remove the iceoryx2 files of dead runs (a SIGKILLed supervisor, a lost machine); live
    /// runs are left alone. Prints what it removed and what it left, and why.
    Clean(CleanArgs),
    /// Validate a config; print the paper's gain bound and the certificate (Laplacian over W,
    /// critical points with types and basins) without running.
    Check(CheckArgs),
    /// Run every config with an `[expect]` among the files and folders given, several at
    /// once, and judge each run against its expectations (exit 0 only when all pass).
    Test(TestArgs),
    /// Make the TLS files a split config's hosts name: a new CA, and each host's certificate
    /// (its endpoint's address in it) and private key.
    #[cfg(feature = "zenoh")]
    Certs(CertsArgs),
}

/// Make the TLS files a split config's hosts name: a new CA, and each host's certificate
/// (its endpoint's address in it) and private key.
#[cfg(feature = "zenoh")]
#[derive(Debug, Args)]
pub struct CertsArgs {
    /// The config file; every host's `tls` entry says where its files go.
    pub config: PathBuf,
    /// Days the certificates are valid.
    #[arg(long, default_value_t = 365)]
    pub days: u32,
    /// Replace files that exist (by default nothing is written if one does).
    #[arg(long)]
    pub force: bool,
}

/// Run a config as processes (world + one agent per robot) and report the verdict.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The config file (see configs/).
    pub config: PathBuf,
    /// Run directory (default: runs/<config>-<UTC time>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// iceoryx2 prefix of the run (default: a unique one).
    #[arg(long, requires = "iox_root")]
    pub iox_prefix: Option<String>,
    /// iceoryx2 root directory of the run (default: a unique one under the temp dir).
    #[arg(long, requires = "iox_prefix")]
    pub iox_root: Option<PathBuf>,
    /// Make every agent log each observation it receives (out/observations/agent-<id>.csv).
    #[arg(long)]
    pub record_observations: bool,
    /// Do not write run.mcap (for benchmarks).
    #[arg(long, conflicts_with = "live")]
    pub no_record: bool,
    /// The live view: `--live` and `--live-linger`.
    #[command(flatten)]
    pub live: LiveArgs,
    /// Lockstep: run at most PACE times real time, so a person can watch (e.g. 1).
    #[arg(long, conflicts_with = "rate")]
    pub pace: Option<f64>,
    /// The control loop: transport, wait mode, lockstep or real time.
    #[command(flatten)]
    pub control: ControlArgs,
    /// Make robot ID's agent wait US microseconds before each answer: `ID:US`
    /// (repeatable; for tests and demonstrations).
    #[arg(long, value_parser = crate::cli::flag_values::parse_delay)]
    pub agent_delay: Vec<(u32, u64)>,
    /// Make robot ID's agent send bad commands: `ID:nan`, `ID:inf` or `ID:fast`
    /// (repeatable; fault injection for tests and demonstrations).
    #[arg(long, value_parser = crate::cli::flag_values::parse_bad_agent)]
    pub bad_agent: Vec<(u32, String)>,
    /// Inject a fault: `KIND:ID@TICK` (kill, stop) or `KIND:ID@TICK+TICKS` (nan, inf, fast);
    /// repeatable, added to the config's `[[faults]]`.
    #[arg(long, value_parser = swarm::config::flags::parse_fault_flag)]
    pub fault: Vec<swarm::config::schema::recovery::FaultSection>,
    /// Inject COUNT faults (kill or stop) on random robots at random ticks in
    /// [FIRST, LAST], drawn from SEED: `SEED:COUNT@FIRST-LAST` (replaces `[random_faults]`).
    #[arg(long, value_parser = swarm::config::flags::parse_random_faults_flag)]
    pub random_faults: Option<swarm::config::schema::recovery::RandomFaultsSection>,
    /// Restart policy of every robot (replaces the config's `[restart] policy` and its
    /// per-robot policies).
    #[arg(long, value_enum)]
    pub restart: Option<swarm::config::schema::recovery::RestartMode>,
    /// Warn when the world publishes no new state for this many seconds while it has ticks
    /// left (default: twice the lockstep deadline or the paced tick, at least 5 s).
    #[arg(long, value_name = "SECONDS", value_parser = crate::cli::flag_values::parse_seconds)]
    pub world_stall_warn: Option<std::time::Duration>,
    /// End the run as failed when the world publishes no new state for this many seconds
    /// while it has ticks left (default: four times the warning, at least 60 s).
    #[arg(long, value_name = "SECONDS", value_parser = crate::cli::flag_values::parse_seconds)]
    pub world_stall_limit: Option<std::time::Duration>,
}

/// The live view of a run or a simulation, over the Foxglove WebSocket protocol.
#[derive(Debug, Args)]
pub struct LiveArgs {
    /// Serve the run live over the Foxglove WebSocket protocol on ADDR (default
    /// 127.0.0.1:8765: loopback only unless an address is given).
    #[arg(long, num_args = 0..=1, default_missing_value = swarm::run::live::DEFAULT_ADDR, value_name = "ADDR")]
    pub live: Option<String>,
    /// After the verdict, keep the live view up until its clients leave, at most SECONDS
    /// (default 60); then it closes their connections (status 1000, the verdict as reason).
    #[arg(long, requires = "live", value_name = "SECONDS", value_parser = crate::cli::flag_values::parse_linger)]
    pub live_linger: Option<std::time::Duration>,
}

/// Run a config in-process (no processes, same maths) and write the same files.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The config file.
    pub config: PathBuf,
    /// Run directory (default: runs/<config>-sim-<UTC time>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Do not write run.mcap.
    #[arg(long, conflicts_with = "live")]
    pub no_record: bool,
    /// The live view: `--live` and `--live-linger`.
    #[command(flatten)]
    pub live: LiveArgs,
    /// Simulate at most PACE times real time, so a person can watch (e.g. 1).
    #[arg(long)]
    pub pace: Option<f64>,
}

/// Many in-process runs over starts drawn from W and a range of gains: the measured
/// fraction that converges, the traps, and pictures.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The config file.
    pub config: PathBuf,
    /// Starts per gain.
    #[arg(long, default_value_t = 1000)]
    pub starts: usize,
    /// Gains as a:b:n (n values from a to b; default: nine spanning the bound and the
    /// configured gain, ×4 beyond each, geometric).
    #[arg(long)]
    pub gains: Option<String>,
    /// Space the --gains values geometrically.
    #[arg(long)]
    pub log_gains: bool,
    /// Seed of the start sampler.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (default: the machine's cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Replay this many starts (at the gain nearest the configured one) through the
    /// real processes and check they agree with the in-process runs.
    #[arg(long, default_value_t = 0)]
    pub processes: usize,
    /// iceoryx2 prefix base for the replays (each adds `r<k>_`; default: unique ones).
    #[arg(long, requires = "iox_root")]
    pub iox_prefix: Option<String>,
    /// iceoryx2 root base for the replays (each adds `-r<k>`).
    #[arg(long, requires = "iox_prefix")]
    pub iox_root: Option<PathBuf>,
    /// Output directory (default: runs/<config>-sweep-<UTC time>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Sweep an impairment instead of the gain: `NAME=a:b:n` with NAME `noise`
    /// (position_noise_std), `dropout` or `command-loss`; each value runs from the configured
    /// start with --starts seeds of the impairments (1, 2, …).
    #[arg(long, conflicts_with_all = ["gains", "processes"])]
    pub impairment: Option<String>,
}

/// Benchmark the control loop through real processes: iceoryx2 against Unix datagram
/// sockets, from 1 to 256 agents, real-time rates and payload sizes (about two and a half
/// minutes with the defaults).
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Agent counts, comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = vec![1usize, 4, 16, 64, 256])]
    pub agents: Vec<usize>,
    /// Run the scaling and real-time cases this many times, round after round (each
    /// round every case once, in the same order), and print their medians: what an A/B on
    /// a noisy machine needs. The payload sweep, Python and recording rows run once.
    /// Default: 1, or 3 when a peer runtime (`zenoh-pubsub`, `dora`, `dds`) is asked for.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=50))]
    pub repeat: Option<u32>,
    /// Lockstep ticks per case.
    #[arg(long, default_value_t = 2000)]
    pub ticks: u64,
    /// Transports, comma-separated (`limit`: the machine's floor, see the `floor` binary;
    /// `iceoryx2-events`: the per-agent event wake path; `zenoh`: every robot on a second
    /// host, over loopback TCP, needs the `zenoh` feature; the peer runtimes
    /// `zenoh-pubsub`, `zenoh-pubsub-express`, `zenoh-pubsub-shm`, `dora`, `dds`, `dds-lowlatency`: the same
    /// workload over what a user would pick instead of iceoryx2, see
    /// docs/guides/benchmark-peers.md).
    #[arg(long, value_enum, value_delimiter = ',', default_values_t = vec![BenchTransport::Limit, BenchTransport::Iceoryx2, BenchTransport::Uds])]
    pub transport: Vec<BenchTransport>,
    /// Wait modes, comma-separated (spin runs only where every process has a core).
    #[arg(long, value_enum, value_delimiter = ',', default_values_t = vec![WaitMode::Event, WaitMode::Adaptive, WaitMode::Spin])]
    pub wait: Vec<WaitMode>,
    /// Output directory (default: runs/bench-<UTC time>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Real-time rates (Hz), comma-separated, run besides lockstep (event waits): stale
    /// fraction and tick jitter per rate and N.
    #[arg(long, value_delimiter = ',', default_values_t = vec![1000.0, 5000.0])]
    pub rate: Vec<f64>,
    /// Run the world of every transport case (not the floor) under SCHED_FIFO at this
    /// priority (1-99), as `run --world-priority` does; the rows say so.
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=99))]
    pub world_priority: Option<u8>,
    /// Payload sweep: entries per observation (48 bytes each), comma-separated; 85 entries
    /// are ~4 KB, 1365 ~64 KB.
    #[arg(long, value_delimiter = ',', default_values_t = vec![1usize, 16, 85, 256, 1365])]
    pub payload: Vec<usize>,
    /// Skip the real-time cases (lockstep only).
    #[arg(long)]
    pub no_realtime: bool,
    /// Skip the payload sweep.
    #[arg(long)]
    pub no_payload: bool,
    /// Agent programs, comma-separated: `python` adds rows of the paper's law in Python
    /// (python/examples/formation.py) beside the built-in agent's, at 1 and 16 agents, on
    /// iceoryx2-events.
    #[arg(long, value_enum, value_delimiter = ',', default_values_t = vec![BenchAgent::BuiltIn])]
    pub agent: Vec<BenchAgent>,
    /// The repository's python/ folder (with its .venv), for `--agent python`.
    #[arg(long, default_value = "python")]
    pub python_dir: PathBuf,
    /// iceoryx2 prefix base for the cases (each adds `b<k>_`; default: unique ones).
    #[arg(long, requires = "iox_root")]
    pub iox_prefix: Option<String>,
    /// iceoryx2 root base for the cases (each adds `-b<k>`).
    #[arg(long, requires = "iox_prefix")]
    pub iox_root: Option<PathBuf>,
}

/// How a run's control loop goes, for `run` and for every run of `test`.
#[derive(Debug, Args)]
pub struct ControlArgs {
    /// Transport of the control loop (default: iceoryx2, or the first of the config's
    /// `agent.transports`; a run split over hosts takes iceoryx2-events).
    #[arg(long, value_enum)]
    pub transport: Option<Transport>,
    /// How the world and agents wait for messages (spin burns a core per process).
    #[arg(long, value_enum, default_value_t = WaitMode::Event)]
    pub wait: WaitMode,
    /// Real-time mode: the world ticks on the wall clock at this rate (Hz) and the agents
    /// run free; not deterministic (`test --repeat` then does not compare trajectories).
    /// Without it: lockstep.
    #[arg(long)]
    pub rate: Option<f64>,
    /// Real-time mode: a command answering an observation older than this many µs is
    /// stale and its robot holds still (default: one period).
    #[arg(long, requires = "rate")]
    pub max_age_us: Option<f64>,
    /// Run the world under SCHED_FIFO at this priority (1-99) once every agent has
    /// connected, so that the agents it wakes cannot preempt it mid-broadcast (needs root,
    /// CAP_SYS_NICE or `ulimit -r`; refused with the reason otherwise). Default: the normal
    /// policy.
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=99))]
    pub world_priority: Option<u8>,
}

/// `supervisor replay`.
#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// The recording (a run directory's run.mcap).
    pub recording: PathBuf,
    /// Where the rebuilt files go (default: replay/ beside the recording).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Which agent programs `bench` measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BenchAgent {
    /// The built-in `agent` binary (every case).
    BuiltIn,
    /// The paper's law in Python, beside the built-in agent at 1 and 16 agents.
    Python,
}

/// Remove the iceoryx2 files of dead runs (a SIGKILLed supervisor, a lost machine); live
/// runs are left alone. Prints what it removed and what it left, and why.
#[derive(Debug, Args)]
pub struct CleanArgs {
    /// Only say what would be removed.
    #[arg(long)]
    pub dry_run: bool,
    /// Give up on a dead namespace when iceoryx2's clean-up of its dead nodes finishes no
    /// node for this many seconds: it is then left as it is, reported with what is left,
    /// and the exit code is 3.
    #[arg(long, value_name = "SECONDS", default_value_t = swarm::transport::iox::DEAD_NODE_STALL.as_secs())]
    pub give_up_after: u64,
}

/// Validate a config; print the paper's gain bound and the certificate (Laplacian over W,
/// critical points with types and basins) without running.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The config file.
    pub config: PathBuf,
}

/// Run every config with an `[expect]` among the files and folders given, several at once,
/// and judge each run against its expectations (exit 0 only when all pass).
#[derive(Debug, Args)]
pub struct TestArgs {
    /// Config files and folders (a folder: its *.toml files, sorted); configs without
    /// `[expect]` are skipped.
    #[arg(required = true)]
    pub paths: Vec<PathBuf>,
    /// Output root: each scenario's run directory goes under it, kept when it fails
    /// (default: runs/test-<UTC time>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write a JUnit XML report to this file.
    #[arg(long)]
    pub junit: Option<PathBuf>,
    /// Run each scenario this many times; in lockstep every run's trajectory.csv must be
    /// byte-identical (otherwise the scenario is FLAKY).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub repeat: u32,
    /// Runs at once (default: the machine's cores).
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1024))]
    pub jobs: Option<usize>,
    /// Keep the run directories of passing scenarios too.
    #[arg(long)]
    pub keep: bool,
    /// The control loop: transport, wait mode, lockstep or real time.
    #[command(flatten)]
    pub control: ControlArgs,
    /// Restart policy of every robot of every run (see `run --restart`).
    #[arg(long, value_enum)]
    pub restart: Option<swarm::config::schema::recovery::RestartMode>,
    /// Make every agent log each observation it receives (see `run --record-observations`).
    #[arg(long)]
    pub record_observations: bool,
    /// iceoryx2 prefix base for the runs (each adds `t<k>_`; default: unique ones).
    #[arg(long, requires = "iox_root")]
    pub iox_prefix: Option<String>,
    /// iceoryx2 root base for the runs (each adds `-t<k>`).
    #[arg(long, requires = "iox_prefix")]
    pub iox_root: Option<PathBuf>,
}
