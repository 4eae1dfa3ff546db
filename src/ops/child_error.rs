//! Why the supervisor could not start one of a run's processes ([`crate::ops::children`]):
//! a typed error, so that callers name the binary, log or program without parsing text.

use std::path::PathBuf;

/// Why a child could not be started.
#[derive(Debug, thiserror::Error)]
pub enum ChildError {
    /// The running binary's own path is unknown.
    #[error("locate the supervisor binary")]
    Locate(#[source] std::io::Error),
    /// A sibling binary is not where the build puts it.
    #[error("{name} not found next to {}: build all binaries (cargo build --release)", beside.display())]
    NotBuilt {
        /// The binary looked for.
        name: String,
        /// The running binary it should sit next to.
        beside: PathBuf,
    },
    /// The child's log file could not be created.
    #[error("create log {}", path.display())]
    Log {
        /// The log file.
        path: PathBuf,
        /// What the OS said.
        #[source]
        source: std::io::Error,
    },
    /// The OS refused to start the program.
    #[error("spawn {name} ({})", program.display())]
    Spawn {
        /// The child's name in the run.
        name: String,
        /// The program.
        program: PathBuf,
        /// What the OS said.
        #[source]
        source: std::io::Error,
    },
}
