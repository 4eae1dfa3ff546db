//! Process resource limits: the world holds about 15 file descriptors per agent on the
//! shared-memory path (20 with its observation board), far more than the usual soft limit of
//! 1024 allows at 64 agents.

/// Why the open-files limit could not be raised far enough (see [`raise_open_files`]).
#[derive(Debug, thiserror::Error)]
pub enum RlimitError {
    /// The current limits could not be read.
    #[error("getrlimit(RLIMIT_NOFILE)")]
    Get(#[source] std::io::Error),
    /// The hard limit is below what is needed, and only root may raise it.
    #[error("{needed} file descriptors needed, but the hard limit is {hard}")]
    HardLimit {
        /// File descriptors needed.
        needed: u64,
        /// The process's hard `RLIMIT_NOFILE`.
        hard: u64,
    },
    /// The soft limit could not be set.
    #[error("setrlimit(RLIMIT_NOFILE, {needed})")]
    Set {
        /// The soft limit asked for.
        needed: u64,
        /// What the OS said.
        #[source]
        source: std::io::Error,
    },
}

/// Raises this process's soft `RLIMIT_NOFILE` to at least `needed`, and on towards `wanted`
/// as far as the hard limit allows; returns the soft limit it leaves. An error when the hard
/// limit is below `needed` (only root may raise it) or the OS refuses.
pub fn raise_open_files(needed: u64, wanted: u64) -> Result<u64, RlimitError> {
    let mut limit = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: getrlimit/setrlimit write to and read from a struct we own.
    unsafe {
        if libc::getrlimit(libc::RLIMIT_NOFILE, &mut limit) != 0 {
            return Err(RlimitError::Get(std::io::Error::last_os_error()));
        }
        let wanted = wanted.max(needed);
        if limit.rlim_cur >= wanted {
            return Ok(limit.rlim_cur);
        }
        if limit.rlim_max < needed {
            return Err(RlimitError::HardLimit {
                needed,
                hard: limit.rlim_max,
            });
        }
        let soft = wanted.min(limit.rlim_max);
        limit.rlim_cur = soft;
        if libc::setrlimit(libc::RLIMIT_NOFILE, &limit) != 0 {
            return Err(RlimitError::Set {
                needed: soft,
                source: std::io::Error::last_os_error(),
            });
        }
        Ok(soft)
    }
}
