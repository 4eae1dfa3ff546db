//! `supervisor`: the command a user runs. It validates a config, launches the world and one
//! agent per robot in the run's own iceoryx2 namespace, follows the state, decides the
//! verdict, stops everything, cleans up, and writes the report.
//!
//! Exit codes: 0 converged, 1 not converged (trapped, collision, timeout), 2 bad config or
//! usage (an output directory another command holds included), 3 runtime failure (a process
//! died, the run was interrupted, a replayed recording was cut short before its verdict).

#![deny(clippy::undocumented_unsafe_blocks)]

mod bench;
mod cli;
mod commands;
mod output;
mod run;
mod suite;
mod sweep;
mod tools;

use std::process::ExitCode;

use clap::Parser;
use cli::{Cli, Cmd};
use commands::with_scenario;

fn main() -> ExitCode {
    swarm::ops::logging::init("warn");
    // Every file of a run, and of its children, owner-only.
    swarm::ops::owner_only::set_umask();
    // The world and every agent read the observations switch: a bad value is refused here,
    // before any of them starts.
    if let Err(value) = swarm::transport::observation_board::boards_on(|n| std::env::var(n).ok()) {
        eprintln!(
            "error: {}={value:?}: expected \"board\" or \"queue\"",
            swarm::transport::observation_board::ENV_OBSERVATIONS
        );
        return ExitCode::from(2);
    }
    match Cli::parse().command {
        Cmd::Run(args) => with_scenario(&args.config.clone(), |scn| {
            commands::run::command(scn, args)
        }),
        Cmd::Simulate(args) => with_scenario(&args.config.clone(), |scn| {
            commands::simulate::command(scn, args)
        }),
        Cmd::Sweep(args) => with_scenario(&args.config.clone(), |scn| {
            commands::sweep::command(scn, args)
        }),
        Cmd::Check(args) => with_scenario(&args.config.clone(), |scn| {
            commands::check::command(scn, args)
        }),
        Cmd::Bench(args) => commands::bench::command(args),
        Cmd::Replay(args) => tools::replay::command(args),
        Cmd::Clean(args) => tools::clean::clean(&args),
        Cmd::Test(args) => suite::command::test(args),
        #[cfg(feature = "zenoh")]
        Cmd::Certs(args) => with_scenario(&args.config.clone(), |scn| {
            commands::certs::command(&scn, &args)
        }),
    }
}
