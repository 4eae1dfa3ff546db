//! `supervisor certs CONFIG`: the TLS files of a split config, and what to do with them.

use std::process::ExitCode;

use swarm::config::model::Scenario;

use crate::cli;
use crate::output::failure;
use crate::tools::certs;

/// Makes the TLS files `scn` names and lists them.
pub fn command(scn: &Scenario, args: &cli::CertsArgs) -> ExitCode {
    let opts = certs::CertsOptions {
        days: args.days,
        force: args.force,
    };
    match certs::make(scn, &opts) {
        Ok(files) => {
            for f in files {
                println!("wrote {}", f.display());
            }
            println!(
                "each host needs the CA and its own certificate and key; the CA's key was not kept"
            );
            ExitCode::SUCCESS
        }
        Err(e) => failure(e),
    }
}
