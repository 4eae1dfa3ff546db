//! Dying with the supervisor when it spawned us without a hook between fork and exec.
//!
//! A process the supervisor starts must die with it, even when the supervisor is SIGKILLed,
//! or a crashed run would leave agents behind. The usual way is `PR_SET_PDEATHSIG` set in a
//! `pre_exec` hook, but any such hook makes the standard library fork the supervisor and
//! wait for the child's exec, about 1.7 ms per process on the benchmark machine (most of a
//! 1,024-agent run's start). Without a hook it uses `posix_spawn`, which does not copy the
//! supervisor's page tables. The child then sets the signal itself, first thing in `main`,
//! and closes the race this opens (a supervisor that died before the call) by comparing its
//! parent with the id the supervisor put into [`ENV_PARENT_PID`].

/// The environment variable through which the supervisor asks a child it spawned without a
/// hook to set its own parent-death signal: the supervisor's process id.
pub const ENV_PARENT_PID: &str = "SWARM_PARENT_PID";

/// Why [`die_with_parent`] ended the process's prospects: it must exit.
#[derive(Debug, thiserror::Error)]
pub enum ParentDeath {
    /// [`ENV_PARENT_PID`] holds no process id.
    #[error("{ENV_PARENT_PID}={value:?} is not a process id")]
    BadValue {
        /// What the variable held.
        value: String,
    },
    /// `prctl(PR_SET_PDEATHSIG)` failed.
    #[error("cannot set the parent-death signal: {0}")]
    Prctl(std::io::Error),
    /// The supervisor died before the signal was set: nobody would stop this process.
    #[error("the supervisor (pid {expected}) is gone; the parent is now pid {actual}")]
    ParentGone {
        /// The supervisor's id, from the environment.
        expected: i32,
        /// The process's parent now.
        actual: i32,
    },
}

/// If the supervisor asked for it through [`ENV_PARENT_PID`], makes the kernel SIGKILL this
/// process when the thread that spawned it ends; does nothing when the variable is absent
/// (a process started by hand, or by a supervisor that set the signal before exec).
///
/// The variable is removed from the environment, so programs this one starts do not inherit
/// a request that is not theirs. Call it before any other thread exists.
pub fn die_with_parent() -> Result<(), ParentDeath> {
    let Some(value) = std::env::var_os(ENV_PARENT_PID) else {
        return Ok(());
    };
    // Before any other thread exists (this function's contract), so nothing reads the
    // environment while it changes.
    std::env::remove_var(ENV_PARENT_PID);
    let value = value.to_string_lossy().into_owned();
    let expected: i32 = value
        .parse()
        .ok()
        .filter(|pid| *pid > 1)
        .ok_or(ParentDeath::BadValue { value })?;
    // SAFETY: prctl(PR_SET_PDEATHSIG) sets only this process's parent-death signal.
    if unsafe { libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL) } != 0 {
        return Err(ParentDeath::Prctl(std::io::Error::last_os_error()));
    }
    // SAFETY: getppid has no preconditions.
    let actual = unsafe { libc::getppid() };
    if actual != expected {
        return Err(ParentDeath::ParentGone { expected, actual });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One test for the whole variable's life, as the environment is the process's.
    #[test]
    fn absent_is_nothing_wrong_and_a_stranger_is_refused() {
        assert!(die_with_parent().is_ok());
        // This test is the only one that touches the variable.
        std::env::set_var(ENV_PARENT_PID, "not a pid");
        assert!(matches!(
            die_with_parent(),
            Err(ParentDeath::BadValue { .. })
        ));
        assert!(std::env::var_os(ENV_PARENT_PID).is_none(), "removed");
        std::env::set_var(ENV_PARENT_PID, "2147483646");
        assert!(matches!(
            die_with_parent(),
            Err(ParentDeath::ParentGone { .. })
        ));
        std::env::set_var(
            ENV_PARENT_PID,
            std::os::unix::process::parent_id().to_string(),
        );
        assert!(die_with_parent().is_ok());
    }
}
