//! `world`: owns the true state of a run. Each tick it sends every agent what its robot may
//! know, waits for the commands, integrates, and publishes the whole state.
//!
//! Started by the supervisor; see docs/DESIGN.md for the tick protocol.

#![deny(clippy::undocumented_unsafe_blocks)]

#[cfg(feature = "dds")]
mod dds_link;
mod descriptors;
mod measure;
mod message_inbox;
mod realtime;
mod shm_link;
mod shm_ports;
mod shm_publish;
mod shm_wait;
mod state;
mod tick;
mod uds_link;
#[cfg(feature = "zenoh")]
mod zenoh_link;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use clap::Parser;
use swarm::config::model::Scenario;
use swarm::transport::link::{Transport, WaitMode, WorldLink};
use swarm::transport::namespace::Namespace;

/// Command line of the world process.
#[derive(Debug, Parser)]
#[command(
    version,
    about = "The world of a swarm run (started by the supervisor)"
)]
struct Args {
    /// The run's config file.
    #[arg(long)]
    config: PathBuf,
    /// The run's iceoryx2 namespace.
    #[command(flatten)]
    namespace: Namespace,
    /// Transport of the control loop (observations and commands).
    #[arg(long, value_enum, default_value_t = Transport::Iceoryx2)]
    transport: Transport,
    /// How to wait for commands.
    #[arg(long, value_enum, default_value_t = WaitMode::Event)]
    wait: WaitMode,
    /// Lockstep at most this many times real time: tick k starts no earlier than
    /// k·dt/PACE after the first (the trajectory is the same; a person can watch).
    #[arg(long, conflicts_with = "rate")]
    pace: Option<f64>,
    /// Real-time mode: tick on the wall clock at this rate (Hz), agents running free;
    /// without it the world runs in lockstep (deterministic).
    #[arg(long)]
    rate: Option<f64>,
    /// Real-time mode: a command answering an observation older than this (µs) at the tick
    /// boundary is stale and its robot holds still (default: one period).
    #[arg(long)]
    max_age_us: Option<f64>,
    /// Tick under SCHED_FIFO at this priority (1-99) once every agent has connected, so
    /// that the agents it wakes cannot preempt it (needs CAP_SYS_NICE or RLIMIT_RTPRIO).
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=99))]
    fifo_priority: Option<u8>,
    /// Write latency measurements (JSON) here when the world stops.
    #[arg(long)]
    measure: Option<PathBuf>,
    /// Write what was refused from other processes (malformed datagrams) here when the
    /// world stops, as JSON.
    #[arg(long)]
    refused_input: Option<PathBuf>,
    /// Write how long each robot's answers took (JSON, in robot order) here when the world
    /// stops.
    #[arg(long)]
    answer_times: Option<PathBuf>,
    /// Write what the config's impairments did (CSV: counts after each tick) here when the
    /// world stops; nothing without `[impairments]`.
    #[arg(long)]
    impairments: Option<PathBuf>,
    /// Seconds to wait for every agent and the supervisor to connect (default: the config's
    /// `run.connect_timeout_s`, 30 s unless it says otherwise).
    #[arg(long)]
    connect_timeout: Option<f64>,
}

fn main() -> ExitCode {
    swarm::ops::logging::init("info");
    let mut args = Args::parse();
    args.namespace = match args.namespace.checked() {
        Ok(ns) => ns,
        Err(code) => return code,
    };
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            tracing::error!(cause = %format!("{e:#}"), "world failed");
            ExitCode::from(3)
        }
    }
}

fn run(args: &Args) -> anyhow::Result<()> {
    let started = swarm::ops::clock::now_ns();
    let scn = Scenario::load(&args.config)?;
    let boards = descriptors::boards_within_limit(scn.robots.len())?;
    let node = swarm::transport::iox::node(&args.namespace, swarm::wire::names::node::WORLD)?;
    let stop = swarm::transport::iox::stop_requested;
    let timeout = args
        .connect_timeout
        .map(Duration::from_secs_f64)
        .unwrap_or(scn.connect_timeout);
    let mut measure = measure::Measurements::default();
    // Every control-loop service or socket first, the state service last: its existence
    // tells the supervisor that the world is ready for agents.
    let shm_ports;
    let waitset;
    let mut shm;
    let mut uds;
    #[cfg(feature = "zenoh")]
    let mut zenoh;
    #[cfg(feature = "dds")]
    let mut dds;
    #[cfg(swarm_dora)]
    let mut dora;
    let link: &mut dyn WorldLink<Error = anyhow::Error> = match args.transport {
        Transport::Iceoryx2 | Transport::Iceoryx2Events => {
            shm_ports = shm_ports::ShmPorts::create(
                &node,
                &scn,
                args.transport == Transport::Iceoryx2Events,
                &swarm::transport::ticksync::path(&args.namespace),
                boards,
            )?;
            waitset = swarm::transport::waiter::waitset()?;
            shm = shm_link::ShmLink::new(&shm_ports, &waitset, args.wait)?;
            &mut shm
        }
        Transport::Uds => {
            uds = uds_link::UdsLink::bind(&args.namespace.root, scn.robots.len(), args.wait)?
                .with_precise_waits(args.rate.is_some());
            &mut uds
        }
        #[cfg(feature = "zenoh")]
        Transport::ZenohPubsub | Transport::ZenohPubsubExpress | Transport::ZenohPubsubShm => {
            zenoh = zenoh_link::ZenohLink::bind(
                &args.namespace,
                scn.robots.len(),
                swarm::transport::zenoh_pubsub::Setting::of(args.transport),
            )?;
            &mut zenoh
        }
        #[cfg(feature = "dds")]
        Transport::Dds | Transport::DdsLowlatency => {
            let setting = match args.transport {
                Transport::DdsLowlatency => swarm::transport::dds::Setting::LowLatency,
                _ => swarm::transport::dds::Setting::Defaults,
            };
            dds = dds_link::DdsLink::bind(&args.namespace, scn.robots.len(), setting)?;
            &mut dds
        }
        #[cfg(swarm_dora)]
        Transport::Dora | Transport::DoraShm => {
            dora = swarm_dora::DoraWorld::init(&args.namespace, scn.robots.len())?;
            &mut dora
        }
        #[cfg(not(swarm_dora))]
        other @ (Transport::Dora | Transport::DoraShm) => {
            anyhow::bail!(
                "--transport {}: the world of a dora run is a dora node, the `dora-world` binary under `dora run` (build it with `cargo build --release -p swarm-dora`)",
                swarm::agent::enum_name(other)
            )
        }
        #[cfg(not(all(feature = "zenoh", feature = "dds")))]
        other => {
            anyhow::bail!(
                "--transport {}: {}",
                swarm::agent::enum_name(other),
                other.missing().unwrap_or_default()
            )
        }
    };
    // A run with unicycles or double integrators holds a motion entry per robot too.
    let per_robot = if !scn.has_motion() { 1 } else { 2 };
    let state = state::StatePorts::create(&node, per_robot * scn.robots.len())?;
    tracing::info!(robots = scn.robots.len(), transport = ?args.transport, "services created");
    if !link.wait_for_agents(timeout, &stop)? || !state.wait_for_reader(&node, timeout)? {
        return Ok(()); // asked to stop while waiting
    }
    measure.connected_at_ns = swarm::ops::clock::now_ns();
    measure.connect_ns = measure.connected_at_ns - started;
    tracing::info!(
        connect_ms = measure.connect_ns / 1_000_000,
        "all agents connected; lockstep starts"
    );
    measure.robots = scn.robots.len() as u64;
    if let Some(priority) = args.fifo_priority {
        swarm::ops::fifo_priority::run_fifo(priority).map_err(|e| {
            anyhow::anyhow!("--fifo-priority (the supervisor's --world-priority): {e}")
        })?;
        tracing::info!(priority, "ticking under SCHED_FIFO");
    }
    // What the loop itself refused (commands for ticks not yet observed, in real time), on
    // top of what the link refused while decoding.
    let mut refused = swarm::wire::refusals::Refusals::default();
    let result = match args.rate {
        Some(rate) => {
            anyhow::ensure!(
                rate.is_finite() && rate > 0.0,
                "--rate must be positive, got {rate}"
            );
            let max_age =
                Duration::from_secs_f64(args.max_age_us.map_or(1.0 / rate, |us| us * 1e-6));
            realtime::realtime(
                &scn,
                link,
                &state,
                &stop,
                (&mut measure, &mut refused),
                (rate, max_age),
            )
        }
        None => {
            if let Some(pace) = args.pace {
                anyhow::ensure!(
                    pace.is_finite() && pace > 0.0,
                    "--pace must be positive, got {pace}"
                );
            }
            tick::lockstep(&scn, link, &state, &stop, &mut measure, args.pace)
        }
    };
    if let Some(path) = &args.measure {
        measure.write(path)?;
    }
    if let Some(path) = &args.answer_times {
        measure.write_answer_times(path, scn.robots.len())?;
    }
    if let Some(path) = &args.impairments {
        state.write_impairments(path)?;
    }
    if let Some(decoding) = link.refused() {
        refused.merge(decoding);
    }
    let written = link.refused().is_some() || refused.total > 0;
    if let (Some(path), true) = (&args.refused_input, written) {
        if refused.total > 0 {
            tracing::warn!(total = refused.total, first = ?refused.first, "refused malformed input");
        }
        let text = serde_json::to_string_pretty(&refused)?;
        std::fs::write(path, text).map_err(|e| anyhow::anyhow!("write {}: {e}", path.display()))?;
    }
    result
}
