//! `bridge`: carries a swarm run between machines over Zenoh, so that agents on every
//! machine keep speaking only iceoryx2 shared memory with their local side.
//!
//! - `bridge world` runs beside the world (the supervisor starts it): it plays the agents
//!   of the robots placed on other hosts.
//! - `bridge serve --config X --host b` is the daemon a user starts on host b: it plays the
//!   world for b's robots and starts their agents whenever a run begins.
//!
//! Exit codes: 0 stopped, 2 usage, 3 runtime failure, 4 a host was silent past its timeout
//! or lost its agents (world side).

#![deny(clippy::undocumented_unsafe_blocks)]

mod host_run;
mod link_watch;
mod serve;
mod session;
mod world_down;
mod world_plan;
mod world_side;
mod world_up;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use swarm::transport::namespace::Namespace;

/// Carries a swarm run between machines over Zenoh.
#[derive(Debug, Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Debug, Subcommand)]
enum Cmd {
    /// Beside the world (started by the supervisor): play the remote robots' agents.
    World {
        /// The run's config file.
        #[arg(long)]
        config: PathBuf,
        /// The world's iceoryx2 namespace.
        #[command(flatten)]
        namespace: Namespace,
        /// The run directory (hosts.json goes there).
        #[arg(long)]
        out: PathBuf,
    },
    /// On a host other than the world's: serve runs of CONFIG, starting this host's agents.
    Serve {
        /// The config file (the same file as the supervisor's).
        #[arg(long)]
        config: PathBuf,
        /// This host's name in the config's [hosts].
        // The comment above is also `--help` text, where "[hosts]" names the TOML table.
        #[allow(rustdoc::broken_intra_doc_links)]
        #[arg(long)]
        host: String,
        /// iceoryx2 prefix base of this host's runs (default: a unique one).
        #[arg(long, requires = "iox_root")]
        iox_prefix: Option<String>,
        /// iceoryx2 root base of this host's runs.
        #[arg(long, requires = "iox_prefix")]
        iox_root: Option<PathBuf>,
        /// Directory for the agents' logs (default: a new one in the temp dir).
        #[arg(long)]
        logs: Option<PathBuf>,
        /// Exit when the first run ends instead of waiting for the next.
        #[arg(long)]
        once: bool,
    },
}

fn main() -> ExitCode {
    // Zenoh's own errors printed; its failed links counted apart, whatever is printed.
    swarm::ops::logging::init_with("info,zenoh=error", link_watch::layer());
    // Every file of a run, and of the agents it starts, owner-only.
    swarm::ops::owner_only::set_umask();
    match Cli::parse().command {
        Cmd::World {
            config,
            namespace,
            out,
        } => match namespace
            .checked()
            .map(|ns| world_side::run(&config, &ns, &out))
        {
            Err(code) => code,
            Ok(Ok(world_plan::End::Stopped)) => ExitCode::SUCCESS,
            Ok(Ok(world_plan::End::HostFailed(reason))) => {
                eprintln!("error: {reason}");
                ExitCode::from(4)
            }
            Ok(Err(e)) => failure(e),
        },
        Cmd::Serve {
            config,
            host,
            iox_prefix,
            iox_root,
            logs,
            once,
        } => {
            let opts = serve::ServeOptions {
                logs: logs.unwrap_or_else(|| serve::default_logs(&host)),
                config,
                host,
                namespace: match iox_prefix.zip(iox_root) {
                    Some((prefix, root)) => match (Namespace { prefix, root }).checked() {
                        Ok(ns) => ns,
                        Err(code) => return code,
                    },
                    None => Namespace::unique(),
                },
                once,
            };
            let served = match serve::Served::load(&opts) {
                Ok(served) => served,
                Err(e) => return usage(e),
            };
            match serve::serve(&opts, served) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => failure(e),
            }
        }
    }
}

/// Exit code 2: the command line or the config is wrong.
fn usage(e: anyhow::Error) -> ExitCode {
    tracing::error!(cause = %format!("{e:#}"), "bridge refused its input");
    eprintln!("error: {e:#}");
    ExitCode::from(2)
}

/// Exit code 3: the run failed.
fn failure(e: anyhow::Error) -> ExitCode {
    tracing::error!(cause = %format!("{e:#}"), "bridge failed");
    eprintln!("error: {e:#}");
    ExitCode::from(3)
}
