//! Every file a user names is read only if it is a regular file under a size cap: a device,
//! a FIFO, a directory or a file past the cap as a config (`check`, `run`) or as a recording
//! (`replay`) is refused at once with exit code 2, naming the file and why. Without the cap
//! `/dev/zero` filled memory until the kernel killed the supervisor, and a FIFO blocked it
//! forever; each test waits for the exit with a generous limit and kills it past that, so a
//! hang fails the test.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use common::{Finished, Proc, Sandbox};

/// Longer than any refusal takes, however loaded the machine; a hang goes far past it.
const LIMIT: Duration = Duration::from_secs(60);

/// `supervisor <args…>` to its exit (killed, failing the test, after [`LIMIT`]).
fn supervisor(args: &[&str]) -> Finished {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_supervisor"));
    cmd.args(args);
    Proc::spawn("supervisor", cmd).wait(LIMIT)
}

/// A directory of this test, removed on drop.
struct Dir(PathBuf);

impl Dir {
    fn new(tag: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("swarm-bounded-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }

    /// A FIFO named `name` in it, which nothing ever writes.
    fn fifo(&self, name: &str) -> PathBuf {
        let path = self.0.join(name);
        let c = std::ffi::CString::new(path.to_str().unwrap()).unwrap();
        // SAFETY: mkfifo(3) on a path of this test's directory.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        path
    }
}

impl Drop for Dir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Exit code 2, the file named with `why`.
#[track_caller]
fn refused(done: &Finished, file: &Path, why: &str) {
    assert_eq!(done.code, 2, "{}\n{}", done.stdout, done.stderr);
    assert!(
        done.stderr.contains(&file.display().to_string()) && done.stderr.contains(why),
        "{}",
        done.stderr
    );
}

#[test]
fn a_device_as_the_config_is_refused_by_check_and_run() {
    let zero = Path::new("/dev/zero");
    refused(
        &supervisor(&["check", "/dev/zero"]),
        zero,
        "is a character device, not a regular file",
    );
    let mut sb = Sandbox::new("zero-config");
    sb.spawn(&["run", "/dev/zero"]);
    refused(&sb.wait(LIMIT), zero, "is a character device");
}

#[test]
fn a_fifo_as_the_config_is_refused_without_waiting_for_a_writer() {
    let dir = Dir::new("fifo-config");
    let fifo = dir.fifo("swarm.toml");
    let arg = fifo.to_str().unwrap();
    refused(&supervisor(&["check", arg]), &fifo, "is a FIFO");
    let mut sb = Sandbox::new("fifo-config");
    sb.spawn(&["run", arg]);
    refused(&sb.wait(LIMIT), &fifo, "is a FIFO");
}

#[test]
fn a_directory_or_a_config_past_the_cap_is_refused() {
    let dir = Dir::new("big-config");
    refused(
        &supervisor(&["check", dir.0.to_str().unwrap()]),
        &dir.0,
        "is a directory, not a regular file",
    );
    // A valid config followed by 4 MiB of comment: the cap, not the parser, refuses it.
    let big = dir.0.join("big.toml");
    let mut text = std::fs::read_to_string(common::config("paper-fig2-d-large.toml")).unwrap();
    text.push_str(&"# padding\n".repeat(420_000));
    std::fs::write(&big, text).unwrap();
    refused(
        &supervisor(&["check", big.to_str().unwrap()]),
        &big,
        "is larger than 4 MiB",
    );
}

#[test]
fn a_fifo_or_a_device_as_the_recording_is_refused_by_replay() {
    let dir = Dir::new("fifo-replay");
    let fifo = dir.fifo("run.mcap");
    let out = dir.0.join("replayed");
    let out = out.to_str().unwrap();
    refused(
        &supervisor(&["replay", fifo.to_str().unwrap(), "--out", out]),
        &fifo,
        "is a FIFO",
    );
    refused(
        &supervisor(&["replay", "/dev/zero", "--out", out]),
        Path::new("/dev/zero"),
        "is a character device",
    );
}
