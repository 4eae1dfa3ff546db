//! `supervisor clean`: removes the iceoryx2 files of dead runs (a supervisor that was
//! SIGKILLed, a machine that lost power) and leaves every live run alone. The decision and
//! the removal live in the library ([`swarm::ops::cleanup`]); this prints what was done and why.

use std::process::ExitCode;
use std::time::Duration;

use swarm::ops::cleanup::clean_dead_runs;

use crate::cli::CleanArgs;

/// Runs the clean-up (or, with `--dry-run`, only says what it would remove) and prints one
/// line per namespace found; exit code 0, or 3 if a removal failed or could not be finished.
pub fn clean(args: &CleanArgs) -> ExitCode {
    let stall = Duration::from_secs(args.give_up_after);
    let report = clean_dead_runs(args.dry_run, stall);
    println!("{report}");
    if report.ok() {
        ExitCode::SUCCESS
    } else {
        for n in &report.namespaces {
            for e in &n.errors {
                eprintln!("error: {}: {e}", n.prefix);
            }
        }
        ExitCode::from(3)
    }
}
