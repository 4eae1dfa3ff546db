//! `world`: owns the true state of a run. Each tick it sends every agent what its robot may
//! know, waits for the commands, integrates, and publishes the whole state.
//!
//! Started by the supervisor; see DESIGN.md for the tick protocol.

mod ports;
mod tick;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use clap::Parser;
use swarm::iox::Namespace;
use swarm::scenario::Scenario;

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
    /// Seconds to wait for every agent and the supervisor to connect.
    #[arg(long, default_value_t = 30.0)]
    connect_timeout: f64,
}

fn main() -> ExitCode {
    swarm::logging::init("info");
    let args = Args::parse();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            tracing::error!(cause = %format!("{e:#}"), "world failed");
            ExitCode::from(3)
        }
    }
}

fn run(args: &Args) -> anyhow::Result<()> {
    let scn = Scenario::load(&args.config)?;
    let ports = ports::WorldPorts::create(&args.namespace, &scn)?;
    tracing::info!(robots = scn.robots.len(), prefix = %args.namespace.prefix, "services created");
    if !ports.wait_for_peers(Duration::from_secs_f64(args.connect_timeout))? {
        return Ok(()); // asked to stop while waiting
    }
    tracing::info!("all agents connected; lockstep starts");
    tick::lockstep(&scn, &ports)
}
