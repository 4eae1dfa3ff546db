//! `supervisor check CONFIG`: what the config describes and, for the paper's law, its
//! certificate; exit 0 once the config is valid.

use std::process::ExitCode;

use swarm::config::model::Scenario;

use crate::cli::CheckArgs;
use crate::commands::world_credentials;
use crate::tools::check;

/// Prints what `scn` describes and its certificate.
pub fn command(scn: Scenario, args: CheckArgs) -> ExitCode {
    if let Err(code) = world_credentials(&scn, &args.config) {
        return code;
    }
    check::print(&scn);
    if scn.has_user_agents() {
        println!("  no certificate: it concerns the paper's law, and this config's robots run their own programs");
        return ExitCode::SUCCESS;
    }
    check::print_certificate(&scn);
    ExitCode::SUCCESS
}
