//! `supervisor sweep CONFIG`: the gains and starts of a sweep made into [`SweepOptions`],
//! then the sweep; exit 3 when its multi-process replay disagrees.

use std::process::ExitCode;

use swarm::config::model::Scenario;

use crate::cli::SweepArgs;
use crate::commands::in_process_only;
use crate::output::{failure, namespace, outdir, take_out};
use crate::sweep::{impairment, search, SweepOptions};
use crate::tools::check;

/// Sweeps `scn` as the flags ask.
pub fn command(scn: Scenario, args: SweepArgs) -> ExitCode {
    if let Err(code) = in_process_only(&scn, "sweep") {
        return code;
    }
    if let Some(text) = &args.impairment {
        let (parameter, values) = match impairment::parse(text) {
            Ok(parsed) => parsed,
            Err(e) => {
                eprintln!("error: {e:#}");
                return ExitCode::from(2);
            }
        };
        let out = args
            .out
            .unwrap_or_else(|| outdir::default_for(&scn.name, "sweep"));
        let _out = match take_out(&out) {
            Ok(lock) => lock,
            Err(code) => return code,
        };
        let threads = args
            .threads
            .unwrap_or_else(swarm::analysis::sweep::default_threads);
        return match impairment::sweep(&scn, parameter, &values, args.starts, threads, &out) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => failure(e),
        };
    }
    let gains = match args.gains {
        Some(text) => match search::parse_gains(&text, args.log_gains) {
            Ok(g) => g,
            Err(e) => {
                eprintln!("error: {e:#}");
                return ExitCode::from(2);
            }
        },
        None => search::default_gains(&scn),
    };
    check::print(&scn);
    let opts = SweepOptions {
        config: args.config,
        starts: args.starts,
        gains,
        seed: args.seed,
        threads: args
            .threads
            .unwrap_or_else(swarm::analysis::sweep::default_threads),
        processes: args.processes,
        namespace: match namespace(args.iox_prefix, args.iox_root) {
            Ok(given) => given,
            Err(code) => return code,
        },
        out: args
            .out
            .unwrap_or_else(|| outdir::default_for(&scn.name, "sweep")),
    };
    let _out = match take_out(&opts.out) {
        Ok(lock) => lock,
        Err(code) => return code,
    };
    match search::sweep(&scn, &opts) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => {
            eprintln!("error: the multi-process replay disagreed with the in-process runs");
            ExitCode::from(3)
        }
        Err(e) => failure(e),
    }
}
