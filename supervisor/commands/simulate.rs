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
    let period = match args.pace {
        Some(pace) => match std::time::Duration::try_from_secs_f64(scn.dt / pace) {
            Ok(period) if pace > 0.0 => Some(period),
            _ => {
                eprintln!("error: --pace {pace}: expected a number above 0");
                return ExitCode::from(2);
            }
        },
        None => None,
    };
    check::print(&scn);
    let live = crate::run::live_view::options(args.live.live, args.live.live_linger);
    let how = simulate::Simulation {
        record: !args.no_record,
        live: live.as_ref(),
        period,
    };
    finished(
        simulate::simulate(&scn, &args.config, &out, &how).map(|(report, _)| report),
        &out,
    )
}
