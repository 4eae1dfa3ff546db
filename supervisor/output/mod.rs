//! Where a command's files go and how it ends: the output directory and its lock, the
//! iceoryx2 namespace the flags name, the verdict, and the exit codes of a failure.

pub mod out_lock;
pub mod outdir;
pub mod verdict;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use swarm::run::report::Report;
use swarm::transport::namespace::Namespace;

/// A base namespace from `--iox-prefix`/`--iox-root`, when both are given; exit code 2 when
/// iceoryx2 cannot use it.
pub fn namespace(
    prefix: Option<String>,
    root: Option<PathBuf>,
) -> Result<Option<Namespace>, ExitCode> {
    prefix
        .zip(root)
        .map(|(prefix, root)| Namespace { prefix, root }.checked())
        .transpose()
}

/// Takes output directory `dir` for the command's life (see [`out_lock`]); exit 2, naming
/// it (and the holder's pid), when another command holds it or it cannot be created.
pub fn take_out(dir: &Path) -> Result<out_lock::OutLock, ExitCode> {
    out_lock::lock(dir).map_err(|e| {
        eprintln!("error: {:#}", anyhow::Error::from(e));
        ExitCode::from(2)
    })
}

/// Lets a closed standard output end this process as it ends `cat` or `grep` (SIGPIPE), not
/// with a panic in `println!`: for a command that has written all its files before it
/// prints (`replay`), so that `supervisor replay run.mcap | head -1` loses nothing.
/// Commands that supervise processes keep Rust's default (SIGPIPE ignored): a closed pipe
/// to a child must not end the supervisor.
pub fn end_quietly_on_closed_stdout() {
    // SAFETY: signal(2) only sets the process's disposition of SIGPIPE back to its
    // default; it touches no memory of ours and no handler is involved.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// Exit code 3 with the error's chain of causes.
pub fn failure(e: anyhow::Error) -> ExitCode {
    eprintln!("error: {e:#}");
    ExitCode::from(3)
}

/// Prints the verdict of a finished run and turns it into the exit code.
pub fn finished(result: anyhow::Result<Report>, out: &Path) -> ExitCode {
    match result {
        Ok(report) => {
            verdict::print(&report, out);
            ExitCode::from(report.outcome.exit_code() as u8)
        }
        Err(e) => failure(e),
    }
}
