//! One command per output directory: every subcommand that writes one (`run`, `simulate`,
//! `sweep`, `bench`, `test`, `replay`) holds an exclusive advisory lock on its
//! [`LOCK_FILE`] for as long as it runs, so two runs given the same `--out` cannot interleave
//! their files; the second is refused at once, naming the directory and the holder's pid.
//!
//! The lock is `flock(2)` on an open file: the kernel drops it when the holder's process ends
//! in any way, so a SIGKILLed run never leaves a stale lock behind. The file stays in the
//! directory (removing it would let a third command lock a new file while a second still
//! holds the old one); it holds the pid of the last command that locked it.

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::os::fd::AsRawFd;
use std::path::{Path, PathBuf};

/// The lock file's name inside the output directory.
pub const LOCK_FILE: &str = "supervisor.lock";

/// An output directory this process holds; dropping it (or the process ending) unlocks it.
#[derive(Debug)]
pub struct OutLock {
    /// The open lock file: the lock lives as long as it is open.
    _file: File,
}

/// Why an output directory could not be taken.
#[derive(Debug, thiserror::Error)]
pub enum OutLockError {
    /// Another process holds the directory.
    #[error(
        "output directory {} is in use by another supervisor ({holder}, holding {}): give \
         another --out, or wait until it ends",
        dir.display(),
        dir.join(LOCK_FILE).display()
    )]
    InUse {
        /// The directory.
        dir: PathBuf,
        /// Who holds it, as far as its lock file says ("pid 1234").
        holder: String,
    },
    /// The directory or its lock file could not be created or locked.
    #[error("output directory {}: {what}", dir.display())]
    Io {
        /// The directory.
        dir: PathBuf,
        /// What was being done.
        what: String,
        /// What the OS said.
        #[source]
        source: std::io::Error,
    },
}

/// Creates `dir` if missing and locks it for this process, writing its pid into the lock
/// file; refuses at once if another process holds it.
pub fn lock(dir: &Path) -> Result<OutLock, OutLockError> {
    let io = |what: &str| {
        let dir = dir.to_path_buf();
        let what = what.to_string();
        move |source| OutLockError::Io { dir, what, source }
    };
    std::fs::create_dir_all(dir).map_err(io("create it"))?;
    let path = dir.join(LOCK_FILE);
    // Not truncated on open: until the lock is ours, the pid in it is the holder's.
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(io(&format!("open {LOCK_FILE}")))?;
    // SAFETY: flock(2) on a descriptor this function owns.
    let locked = unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) };
    if locked != 0 {
        let err = std::io::Error::last_os_error();
        if err.kind() == std::io::ErrorKind::WouldBlock {
            return Err(OutLockError::InUse {
                dir: dir.to_path_buf(),
                holder: holder(&mut file),
            });
        }
        return Err(io(&format!("lock {LOCK_FILE}"))(err));
    }
    let write = |file: &mut File| -> std::io::Result<()> {
        file.set_len(0)?;
        file.rewind()?;
        writeln!(file, "{}", std::process::id())?;
        file.flush()
    };
    write(&mut file).map_err(io(&format!("write {LOCK_FILE}")))?;
    Ok(OutLock { _file: file })
}

/// The holder as its lock file names it: "pid N", or why no pid can be given.
fn holder(file: &mut File) -> String {
    let mut text = String::new();
    let read = file.read_to_string(&mut text);
    match text.trim().parse::<u32>() {
        Ok(pid) if read.is_ok() => format!("pid {pid}"),
        // Locked, but the pid not written yet: the holder has only just started.
        _ => "pid not written yet".to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_is_refused_with_the_holders_pid_and_the_first_is_released_on_drop() {
        let dir = std::env::temp_dir().join(format!("swarm-out-lock-{}", std::process::id()));
        let first = lock(&dir).expect("first lock");
        // flock(2) locks belong to the open file, so a second open in the same process
        // conflicts as another process's would.
        let err = lock(&dir).expect_err("second lock");
        let text = err.to_string();
        assert!(
            text.contains(&dir.display().to_string())
                && text.contains(&format!("pid {}", std::process::id())),
            "{text}"
        );
        drop(first);
        let again = lock(&dir).expect("lock after release");
        drop(again);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
