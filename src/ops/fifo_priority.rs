//! Running the world under `SCHED_FIFO`, so that the agents it wakes cannot preempt it.
//!
//! One tick's `FUTEX_WAKE` wakes every agent; under the default policy an agent woken onto
//! the world's own CPU preempts the world inside that system call, and the agents still to
//! be woken wait for it. A real-time world (the clock of the run) that misses its deadlines
//! because of the processes it serves is the classic case for a fixed real-time priority.
//! The world never spins except for the last 60 µs before a real-time boundary, and the
//! kernel's real-time throttling keeps a share of every CPU for everything else.

/// Highest `SCHED_FIFO` priority Linux accepts.
pub const MAX_PRIORITY: u8 = 99;

/// Why the world could not take the `SCHED_FIFO` priority asked for.
#[derive(Debug, thiserror::Error)]
pub enum FifoPriorityError {
    /// The priority is outside 1..=99.
    #[error("SCHED_FIFO priority {0} is outside 1..={MAX_PRIORITY}")]
    Range(u8),
    /// The kernel refused: the process may not raise its own priority this far.
    #[error(
        "SCHED_FIFO priority {priority} refused ({source}): it needs CAP_SYS_NICE (root) or \
         an RLIMIT_RTPRIO of at least {priority} (`ulimit -r`; here soft {soft}, hard {hard})"
    )]
    Refused {
        /// The priority asked for.
        priority: u8,
        /// The process's soft `RLIMIT_RTPRIO`.
        soft: u64,
        /// Its hard `RLIMIT_RTPRIO`.
        hard: u64,
        /// What the kernel said.
        #[source]
        source: std::io::Error,
    },
}

/// Puts the calling process under `SCHED_FIFO` at `priority`, with `SCHED_RESET_ON_FORK`
/// (a process it starts gets the default policy). Raises the soft `RLIMIT_RTPRIO` to the
/// hard limit first where that is what allows it.
pub fn run_fifo(priority: u8) -> Result<(), FifoPriorityError> {
    if priority == 0 || priority > MAX_PRIORITY {
        return Err(FifoPriorityError::Range(priority));
    }
    let mut limit = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: getrlimit/setrlimit/sched_setscheduler read and write structs we own and
    // change only this process's limits and policy.
    let (result, soft, hard) = unsafe {
        libc::getrlimit(libc::RLIMIT_RTPRIO, &mut limit);
        if limit.rlim_cur < u64::from(priority) && limit.rlim_max >= u64::from(priority) {
            let raised = libc::rlimit {
                rlim_cur: u64::from(priority),
                rlim_max: limit.rlim_max,
            };
            libc::setrlimit(libc::RLIMIT_RTPRIO, &raised);
            libc::getrlimit(libc::RLIMIT_RTPRIO, &mut limit);
        }
        let param = libc::sched_param {
            sched_priority: i32::from(priority),
        };
        let policy = libc::SCHED_FIFO | libc::SCHED_RESET_ON_FORK;
        (
            libc::sched_setscheduler(0, policy, &param),
            limit.rlim_cur,
            limit.rlim_max,
        )
    };
    if result != 0 {
        return Err(FifoPriorityError::Refused {
            priority,
            soft,
            hard,
            source: std::io::Error::last_os_error(),
        });
    }
    Ok(())
}

/// Whether this process may take `priority` (what [`run_fifo`] would say), asked on a
/// thread of its own that ends with the policy, so the caller's stays as it is. The raised
/// soft `RLIMIT_RTPRIO`, if any, is kept: the processes this one starts inherit it.
pub fn probe(priority: u8) -> Result<(), FifoPriorityError> {
    std::thread::spawn(move || run_fifo(priority))
        .join()
        .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
}

/// The calling process's scheduling policy and priority, as `sched_getscheduler` and
/// `sched_getparam` give them (tests and logs).
pub fn current() -> (i32, i32) {
    let mut param = libc::sched_param { sched_priority: 0 };
    // SAFETY: both calls only read this process's policy into values we own.
    unsafe {
        let policy = libc::sched_getscheduler(0);
        libc::sched_getparam(0, &mut param);
        (policy & !libc::SCHED_RESET_ON_FORK, param.sched_priority)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn out_of_range_is_refused_before_the_kernel_is_asked() {
        assert!(matches!(run_fifo(0), Err(FifoPriorityError::Range(0))));
        assert!(matches!(run_fifo(100), Err(FifoPriorityError::Range(100))));
        assert_eq!(current().0, libc::SCHED_OTHER, "nothing changed");
    }
}
