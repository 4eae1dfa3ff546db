//! The monotonic clock every process of a run shares (CLOCK_MONOTONIC): timestamps taken in
//! one process can be subtracted from timestamps taken in another.

/// Nanoseconds on the system-wide monotonic clock.
pub fn now_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes into the timespec we own; CLOCK_MONOTONIC always exists.
    unsafe {
        libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts);
    }
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// Sleeps until `deadline_ns` on the monotonic clock of [`now_ns`]: an absolute deadline
/// (`clock_nanosleep` with `TIMER_ABSTIME`), so a sleep that starts late still ends on time
/// and nothing drifts from tick to tick. Returns false if a signal ended it early (the
/// caller looks for a stop request, then sleeps again).
pub fn sleep_until_ns(deadline_ns: u64) -> bool {
    let ts = libc::timespec {
        tv_sec: (deadline_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (deadline_ns % 1_000_000_000) as libc::c_long,
    };
    // SAFETY: clock_nanosleep only reads the timespec we own; the remainder pointer may be
    // null with TIMER_ABSTIME.
    let r = unsafe {
        libc::clock_nanosleep(
            libc::CLOCK_MONOTONIC,
            libc::TIMER_ABSTIME,
            &ts,
            std::ptr::null_mut(),
        )
    };
    r == 0
}

/// The [`std::time::Instant`] at `ns` on the clock of [`now_ns`] (both are CLOCK_MONOTONIC
/// on Linux; the conversion goes through the present moment, so it is good to the
/// microsecond, which is what the waits that take an `Instant` need).
pub fn instant_at(ns: u64) -> std::time::Instant {
    let (now, now_instant) = (now_ns(), std::time::Instant::now());
    if ns >= now {
        now_instant + std::time::Duration::from_nanos(ns - now)
    } else {
        now_instant
            .checked_sub(std::time::Duration::from_nanos(now - ns))
            .unwrap_or(now_instant)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_absolute_sleep_never_ends_before_its_deadline() {
        for _ in 0..20 {
            let deadline = now_ns() + 200_000;
            while !sleep_until_ns(deadline) {}
            assert!(now_ns() >= deadline);
        }
        // A deadline already past returns at once.
        assert!(sleep_until_ns(now_ns() - 1_000_000));
    }

    #[test]
    fn instants_and_nanoseconds_agree() {
        let at = now_ns() + 5_000_000;
        let instant = instant_at(at);
        let gap = instant.saturating_duration_since(std::time::Instant::now());
        assert!(gap <= std::time::Duration::from_millis(5), "{gap:?}");
        assert!(gap >= std::time::Duration::from_millis(4), "{gap:?}");
    }
}
