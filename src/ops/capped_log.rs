//! A child's log file with a size cap: the child writes its stdout and stderr into a pipe, a
//! thread of the parent copies the first `cap` bytes into the file and reads and drops the
//! rest (so the child never blocks on a full pipe), and once the child and everything that
//! inherited the pipe have closed it, the thread ends the file with a line saying how many
//! bytes were dropped. A program printing 20 KB every tick thus keeps a log of `cap` bytes,
//! not of hundreds of megabytes.

use std::fs::File;
use std::io::{Read, Write};
use std::os::fd::{FromRawFd, OwnedFd};
use std::path::Path;
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

/// The copying thread of one capped log.
#[derive(Debug)]
pub struct CappedLog {
    /// Disconnected once the thread has written its last byte.
    done: mpsc::Receiver<()>,
}

impl CappedLog {
    /// Creates the log file `path` and the pipe into it; returns the pipe's write end (for
    /// the child's stdout, and a clone for its stderr) and the copier. The caller drops its
    /// own copies of the write end once the child is started, or the log never ends.
    pub fn create(path: &Path, cap: u64) -> std::io::Result<(File, Self)> {
        let file = File::create(path)?;
        let (read, write) = pipe()?;
        let (tx, done) = mpsc::channel();
        std::thread::Builder::new()
            .name("capped-log".into())
            .stack_size(64 << 10)
            .spawn(move || {
                copy_capped(File::from(read), file, cap);
                drop(tx);
            })?;
        Ok((File::from(write), Self { done }))
    }

    /// Waits until everything the child wrote is in the file (the pipe's last writer has
    /// closed it), for at most `limit`: a grandchild that inherited the pipe may keep it
    /// open. Whether the log is complete.
    pub fn settle(&self, limit: Duration) -> bool {
        matches!(
            self.done.recv_timeout(limit),
            Err(RecvTimeoutError::Disconnected) | Ok(())
        )
    }
}

/// A pipe whose both ends close on exec (the child gets its write end as stdout/stderr).
fn pipe() -> std::io::Result<(OwnedFd, OwnedFd)> {
    let mut fds = [0; 2];
    // SAFETY: pipe2(2) fills two new descriptors that this process then owns.
    if unsafe { libc::pipe2(fds.as_mut_ptr(), libc::O_CLOEXEC) } != 0 {
        return Err(std::io::Error::last_os_error());
    }
    // SAFETY: both descriptors were just created and are owned by nothing else.
    Ok(unsafe { (OwnedFd::from_raw_fd(fds[0]), OwnedFd::from_raw_fd(fds[1])) })
}

/// Copies `from` into `to` until end of file: the first `cap` bytes kept, the rest counted
/// and said in a last line.
fn copy_capped(mut from: File, mut to: File, cap: u64) {
    let mut buf = vec![0u8; 64 << 10];
    let (mut kept, mut dropped) = (0u64, 0u64);
    loop {
        let n = match from.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(_) => break,
        };
        let keep = cap.saturating_sub(kept).min(n as u64) as usize;
        kept += keep as u64;
        dropped += (n - keep) as u64;
        if keep > 0 && to.write_all(&buf[..keep]).is_err() {
            // A full disk: keep draining, so that the child never blocks.
            kept = cap;
        }
    }
    if dropped > 0 {
        let _ = writeln!(
            to,
            "\n[supervisor] this log reached its cap of {cap} bytes ([agent] log_cap_bytes): the {dropped} bytes written after that were dropped"
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_cap_bytes_are_kept_and_the_rest_is_counted() {
        let dir = std::env::temp_dir().join(format!("swarm-capped-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.log");
        let (mut write, log) = CappedLog::create(&path, 1000).unwrap();
        for _ in 0..300 {
            write.write_all(&[b'x'; 1000]).unwrap(); // 300 KB: more than a pipe holds
        }
        drop(write);
        assert!(log.settle(Duration::from_secs(60)));
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with(&"x".repeat(1000)), "{}", &text[..1100]);
        assert!(
            text[1000..].contains("cap of 1000 bytes") && text.contains("the 299000 bytes"),
            "{}",
            &text[1000..]
        );
        std::fs::remove_dir_all(dir).unwrap();
    }
}
