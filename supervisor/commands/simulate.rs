//! `supervisor simulate CONFIG`: the same run in one process, with its verdict.

use std::process::ExitCode;

use swarm::config::model::Scenario;

use crate::cli::SimulateArgs;
use crate::commands::in_process_only;
use crate::output::{finished, outdir, take_out};
use crate::tools::{check, simulate};

/// Simulates `scn` in this process and turns its verdict into the exit code.
pub fn command(scn: Scenario, args: SimulateArgs) -> ExitCode {
    if let Err(code) = in_process_only(&scn, "simulate") {
        return code;
    }
    let out = args
        .out
        .unwrap_or_else(|| outdir::default_for(&scn.name, "sim"));
    let _out = match take_out(&out) {
        Ok(lock) => lock,
        Err(code) => return code,
    };
    check::print(&scn);
    finished(
        simulate::simulate(&scn, &args.config, &out, !args.no_record).map(|(report, _)| report),
        &out,
    )
}
