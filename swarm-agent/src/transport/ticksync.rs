//! The lockstep wake path's futex words, mapped: creating, opening and mapping the run's
//! tick-sync file, and waiting on and waking its words. The file's layout is
//! [`crate::wire::ticksync`]; what each word means and who writes it when is the protocol,
//! described once in [`crate::transport::protocol`] and docs/PROTOCOL.md (§3 "Tick-sync
//! file", §5); why a futex pair is docs/DESIGN.md ("The tick").
//!
//! The file lives in the run's iceoryx2 root, so the run's clean-up and `supervisor clean`
//! remove it with the rest of the run.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Duration;

use crate::transport::namespace::Namespace;
use crate::wire::ticksync as layout;
use crate::wire::ticksync::{countdown_word, COUNTDOWN, CREATED, GENERATION, LEN};
/// The countdown word's parts and the most agents it counts (the layout is
/// [`crate::wire::ticksync`]'s).
pub use crate::wire::ticksync::{remaining, tick_tag, MAX_AGENTS};

/// Why the tick-sync file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum TickSyncError {
    /// Creating, sizing or opening the file failed.
    #[error("tick-sync file {}: {source}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// The file is shorter than a world makes it.
    #[error(
        "tick-sync file {} is {len} bytes, not {LEN}: no world of this run made it (left by a killed run? `supervisor clean` removes such files)",
        path.display()
    )]
    Short {
        /// The file.
        path: PathBuf,
        /// Its length.
        len: u64,
    },
    /// Mapping it failed.
    #[error("map tick-sync file {}: {source}", path.display())]
    Map {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
}

/// The tick-sync file of the run in `ns`: in its root, named with its prefix like every
/// other file of the run (so `supervisor clean` knows it as the run's own).
pub fn path(ns: &Namespace) -> PathBuf {
    ns.root.join(layout::file_name(&ns.prefix))
}

/// What a wait ended with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Waited {
    /// The word changed (or a wake came): look again.
    Changed,
    /// The timeout passed with the word unchanged.
    TimedOut,
    /// A signal interrupted the wait: check for a stop request, then look again.
    Interrupted,
}

/// A mapping of a run's tick-sync file.
pub struct TickSync {
    base: *mut u8,
}

// SAFETY: the mapping is only accessed through atomics; it lives until drop.
unsafe impl Send for TickSync {}
// SAFETY: as above: shared access goes through AtomicU32 only.
unsafe impl Sync for TickSync {}

impl TickSync {
    /// Creates (world, benchmark floor) the file, owner-only, zeroed, and maps it; fails if
    /// it exists.
    ///
    /// The file is sized under a name of its own (`<path>.creating`, the run's prefix
    /// still in front) and then linked into place whole, since others open it as soon as it
    /// appears: a mapping past a file's end faults when touched.
    pub fn create(path: &Path) -> Result<Self, TickSyncError> {
        use std::os::unix::fs::OpenOptionsExt;
        let failed = |source| TickSyncError::File {
            path: path.to_path_buf(),
            source,
        };
        let mut staging = path.as_os_str().to_owned();
        staging.push(".creating");
        let file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create_new(true)
            .mode(0o600)
            .open(&staging)
            .and_then(|f| f.set_len(LEN as u64).map(|()| f))
            .map_err(failed)?;
        let linked = std::fs::hard_link(&staging, path);
        // Best effort: the run's clean-up removes a leftover with the rest of its files.
        let _ = std::fs::remove_file(&staging);
        linked.map_err(failed)?;
        Self::map(path, &file)
    }

    /// Opens (agents, supervisor) the file the world created. A file shorter than the
    /// world makes it is refused, not mapped (touching a mapping past a file's end faults):
    /// it is not a world's, e.g. one a killed run left half made.
    pub fn open(path: &Path) -> Result<Self, TickSyncError> {
        let failed = |source| TickSyncError::File {
            path: path.to_path_buf(),
            source,
        };
        let file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .open(path)
            .map_err(failed)?;
        let len = file.metadata().map_err(failed)?.len();
        if len < LEN as u64 {
            return Err(TickSyncError::Short {
                path: path.to_path_buf(),
                len,
            });
        }
        Self::map(path, &file)
    }

    fn map(path: &Path, file: &std::fs::File) -> Result<Self, TickSyncError> {
        use std::os::fd::AsRawFd;
        // SAFETY: a fresh shared mapping of LEN bytes of a file at least that long; the
        // descriptor may be closed afterwards, the mapping stays.
        let base = unsafe {
            libc::mmap(
                std::ptr::null_mut(),
                LEN,
                libc::PROT_READ | libc::PROT_WRITE,
                libc::MAP_SHARED,
                file.as_raw_fd(),
                0,
            )
        };
        if base == libc::MAP_FAILED {
            return Err(TickSyncError::Map {
                path: path.to_path_buf(),
                source: std::io::Error::last_os_error(),
            });
        }
        Ok(Self { base: base.cast() })
    }

    fn word(&self, offset: usize) -> &AtomicU32 {
        // SAFETY: offset < LEN, 4-aligned (the mapping is page-aligned); the memory is only
        // ever used as AtomicU32 by every process that maps it.
        unsafe { &*self.base.add(offset).cast::<AtomicU32>() }
    }

    /// The current generation.
    pub fn generation(&self) -> u32 {
        self.word(GENERATION).load(Ordering::Acquire)
    }

    /// The current countdown word (see `countdown_word`).
    pub fn countdown(&self) -> u32 {
        self.word(COUNTDOWN).load(Ordering::Acquire)
    }

    /// World: expect `answers` answers to tick `tick` (call before [`Self::publish`]).
    pub fn expect(&self, tick: u64, answers: usize) {
        self.word(COUNTDOWN)
            .store(countdown_word(tick, answers), Ordering::Release);
    }

    /// World: the tick's observations are published; bump the generation and wake every
    /// agent with one system call.
    pub fn publish(&self) {
        self.word(GENERATION).fetch_add(1, Ordering::AcqRel);
        wake(self.word(GENERATION), i32::MAX);
    }

    /// Agent: one answer to tick `tick` is published. Counts it if the countdown is still
    /// that tick's, and wakes the world if it was the last one. Returns whether it counted.
    pub fn answered(&self, tick: u64) -> bool {
        self.remove(tick, 1, true)
    }

    /// World: stop expecting `k` answers to tick `tick` (their agents vanished).
    pub fn forget(&self, tick: u64, k: usize) {
        self.remove(tick, k, false);
    }

    fn remove(&self, tick: u64, k: usize, wake_if_last: bool) -> bool {
        let word = self.word(COUNTDOWN);
        let mut seen = word.load(Ordering::Acquire);
        loop {
            let remaining = (seen & 0xffff) as usize;
            if seen >> 16 != (tick as u32 & 0xffff) || remaining == 0 {
                return false;
            }
            let next = seen - k.min(remaining) as u32;
            match word.compare_exchange_weak(seen, next, Ordering::AcqRel, Ordering::Acquire) {
                Ok(_) => {
                    if wake_if_last && next & 0xffff == 0 {
                        wake(word, 1);
                    }
                    return true;
                }
                Err(now) => seen = now,
            }
        }
    }

    /// World: the services of the first `robots` robots exist; wakes whoever waits for it.
    pub fn set_created(&self, robots: usize) {
        self.word(CREATED).store(robots as u32, Ordering::Release);
        wake(self.word(CREATED), i32::MAX);
    }

    /// How many robots' services the world has created (see [`Self::set_created`]).
    pub fn created(&self) -> usize {
        self.word(CREATED).load(Ordering::Acquire) as usize
    }

    /// Supervisor: waits until [`Self::created`] is no longer `seen`, at most `timeout`.
    pub fn wait_created(&self, seen: usize, timeout: Duration) -> Waited {
        wait(self.word(CREATED), seen as u32, timeout)
    }

    /// Agent: waits until the generation is no longer `seen`, at most `timeout`.
    pub fn wait_generation(&self, seen: u32, timeout: Duration) -> Waited {
        wait(self.word(GENERATION), seen, timeout)
    }

    /// World: waits until the countdown word is no longer `seen`, at most `timeout`.
    pub fn wait_countdown(&self, seen: u32, timeout: Duration) -> Waited {
        wait(self.word(COUNTDOWN), seen, timeout)
    }
}

impl Drop for TickSync {
    fn drop(&mut self) {
        // SAFETY: unmaps exactly the mapping made in `map`; no reference outlives self.
        unsafe {
            libc::munmap(self.base.cast(), LEN);
        }
    }
}

/// Agent: whether having answered the observation of `tick` leaves nothing newer in its
/// queue, given `generation`, read before receiving. The world publishes exactly once per
/// tick from tick 0, so generation g announces tick g − 1 and every observation of a tick
/// up to g − 1 was sent before g was published. The queue is first in, first out: having
/// taken tick g − 1, anything still queued is of a later tick, which comes with a later
/// generation; the agent's wait on `generation` then returns at once. An answer to an older
/// tick (the agent fell behind) is not caught up, and the agent receives again.
pub fn caught_up(tick: u64, generation: u32) -> bool {
    (tick as u32).wrapping_add(1) == generation
}

fn wake(word: &AtomicU32, count: i32) {
    // SAFETY: FUTEX_WAKE on a valid, aligned word of a shared mapping; no memory is written.
    unsafe {
        libc::syscall(
            libc::SYS_futex,
            word.as_ptr(),
            libc::FUTEX_WAKE,
            count,
            std::ptr::null::<libc::timespec>(),
        );
    }
}

fn wait(word: &AtomicU32, seen: u32, timeout: Duration) -> Waited {
    let ts = libc::timespec {
        tv_sec: timeout.as_secs() as libc::time_t,
        tv_nsec: timeout.subsec_nanos() as libc::c_long,
    };
    // SAFETY: FUTEX_WAIT on a valid, aligned word of a shared mapping with a relative
    // timeout we own; the kernel only reads the word.
    let r = unsafe {
        libc::syscall(
            libc::SYS_futex,
            word.as_ptr(),
            libc::FUTEX_WAIT,
            seen,
            &ts as *const libc::timespec,
        )
    };
    if r == 0 {
        return Waited::Changed;
    }
    match std::io::Error::last_os_error().raw_os_error() {
        Some(libc::EAGAIN) => Waited::Changed,
        Some(libc::ETIMEDOUT) => Waited::TimedOut,
        _ => Waited::Interrupted,
    }
}

#[cfg(test)]
#[path = "ticksync_tests.rs"]
mod tests;
