//! Each subcommand's entry: its flags made into the options of the work behind it (in
//! `run/`, `bench/`, `sweep/`, `tools/`), and the work's result made into the exit code.

pub mod bench;
#[cfg(feature = "zenoh")]
pub mod certs;
pub mod check;
pub mod run;
pub mod simulate;
pub mod sweep;

use std::path::Path;
use std::process::ExitCode;

use swarm::config::model::Scenario;

/// Loads and validates the config (exit 2 with the reason if it is bad), then runs `f`.
pub fn with_scenario(config: &Path, f: impl FnOnce(Scenario) -> ExitCode) -> ExitCode {
    match Scenario::load(config) {
        Ok(scn) => f(scn),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

/// Refuses (exit 2) a split config whose world host's TLS files are missing, unreadable
/// or not PEM (this machine runs the world; each other host's `bridge serve` checks its own).
pub fn world_credentials(scn: &Scenario, config: &Path) -> Result<(), ExitCode> {
    let Some(placement) = &scn.hosts else {
        return Ok(());
    };
    swarm::config::validate::host_security::credentials(config, placement.world_host()).map_err(
        |e| {
            eprintln!("error: {e}");
            ExitCode::from(2)
        },
    )
}

/// Refuses (exit 2) a command that runs the paper's law in-process on a config whose
/// robots run programs of their own.
pub fn in_process_only(scn: &Scenario, command: &str) -> Result<(), ExitCode> {
    if scn.has_user_agents() {
        eprintln!(
            "error: config {:?} runs agent programs of its own ([agent] or a robot's agent); \
             `{command}` runs the paper's law in-process and cannot run them: use `supervisor run`",
            scn.name
        );
        return Err(ExitCode::from(2));
    }
    Ok(())
}
