//! Another user on the machine, trying all the time to reach a run's files: a [`Poller`] is
//! this test binary started again as user `nobody`, that opens every file of the namespaces
//! it is given (read-write and read-only), lists every directory and connects to every
//! socket, from before the run starts until the test stops it, and reports every success.
//!
//! A test binary that uses it has a test named `poller` that calls [`serve_if_asked`]: that
//! is the entry point of the started copy, and does nothing in a normal test run.

use std::collections::BTreeSet;
use std::ffi::CString;
use std::os::unix::fs::{FileTypeExt, OpenOptionsExt, PermissionsExt};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use super::{unique, Proc};

/// The environment variable that makes a started copy a poller: `prefix\troot` lines.
const SPACES: &str = "SWARM_POLL_AS_OTHER_USER";
/// The environment variable naming the file whose appearance ends the poll.
const STOP: &str = "SWARM_POLL_STOP";
/// Directories iceoryx2 and the Unix-socket transport make under a root: tried by name even
/// when the root cannot be listed, to see whether it can be passed through.
const KNOWN: [&str; 3] = ["nodes", "services", "uds"];
/// Longest a poll may go on if the test never stops it.
const LIMIT: Duration = Duration::from_secs(600);

/// `nobody`'s uid and gid when this test runs as root (only root can start a process as
/// another user); `None`, after printing that the test is skipped, otherwise.
pub fn other_user() -> Option<(libc::uid_t, libc::gid_t)> {
    // SAFETY: geteuid cannot fail.
    if unsafe { libc::geteuid() } != 0 {
        super::skip::skip(
            super::skip::Need::Root,
            "needs root to start a process as another user",
        );
        return None;
    }
    let name = CString::new("nobody").unwrap();
    // SAFETY: getpwnam with a valid C string; the record is read at once.
    let pw = unsafe { libc::getpwnam(name.as_ptr()) };
    assert!(!pw.is_null(), "this machine has no user `nobody`");
    // SAFETY: pw is a valid record from getpwnam.
    let (uid, gid) = unsafe { ((*pw).pw_uid, (*pw).pw_gid) };
    assert_ne!(uid, 0, "`nobody` is root on this machine");
    Some((uid, gid))
}

/// A poller running as another user (see the module's documentation).
pub struct Poller {
    proc: Proc,
    stop: PathBuf,
    log: PathBuf,
}

/// What a poller found.
#[derive(Debug)]
pub struct Polled {
    /// Every access that succeeded: `how path (mode)`.
    pub opened: Vec<String>,
    /// Names of the namespaces' files it saw in /dev/shm.
    pub seen: BTreeSet<String>,
    /// How many times it went over everything.
    pub passes: u64,
    /// All it printed.
    pub text: String,
}

impl Poller {
    /// Starts polling the namespaces `spaces` (prefix, root) as user `user`; returns once
    /// the poller has made its first pass.
    pub fn start(user: (libc::uid_t, libc::gid_t), spaces: &[(&str, &Path)]) -> Self {
        let dir = std::env::temp_dir();
        let id = unique();
        let stop = dir.join(format!("swarm-poll-stop-{id}"));
        let log = dir.join(format!("swarm-poll-{id}.log"));
        let lines: Vec<String> = spaces
            .iter()
            .map(|(prefix, root)| format!("{prefix}\t{}", root.display()))
            .collect();
        let mut cmd = Command::new(std::env::current_exe().unwrap());
        cmd.args(["--exact", "poller", "--nocapture", "--test-threads", "1"])
            .env(SPACES, lines.join("\n"))
            .env(STOP, &stop);
        let (uid, gid) = user;
        // SAFETY: only async-signal-safe system calls between fork and exec.
        unsafe {
            cmd.pre_exec(move || {
                if libc::setgroups(0, std::ptr::null()) != 0
                    || libc::setgid(gid) != 0
                    || libc::setuid(uid) != 0
                {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            });
        }
        let proc = Proc::spawn_logged("poller", cmd, log.clone());
        proc.wait_for("POLLING", Duration::from_secs(60));
        Self { proc, stop, log }
    }

    /// Stops the poll and returns what it found.
    pub fn finish(mut self) -> Polled {
        std::fs::write(&self.stop, b"").unwrap();
        let done = self.proc.wait(Duration::from_secs(60));
        let text = done.stdout;
        let field = |tag: &str| -> Vec<String> {
            text.lines()
                .filter_map(|l| l.strip_prefix(tag))
                .map(str::to_string)
                .collect()
        };
        let polled = Polled {
            opened: field("OPENED "),
            seen: field("SAW ").into_iter().collect(),
            passes: field("PASSES ")
                .first()
                .and_then(|n| n.parse().ok())
                .unwrap_or(0),
            text: text.clone(),
        };
        assert!(
            text.contains("DONE"),
            "the poller did not finish: {}",
            polled.text
        );
        polled
    }
}

impl Drop for Poller {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.stop);
        let _ = std::fs::remove_file(&self.log);
    }
}

/// When this process was started as a [`Poller`], polls until told to stop; otherwise
/// returns at once.
pub fn serve_if_asked() {
    let (Ok(spaces), Ok(stop)) = (std::env::var(SPACES), std::env::var(STOP)) else {
        return;
    };
    let spaces: Vec<(String, PathBuf)> = spaces
        .lines()
        .filter_map(|l| l.split_once('\t'))
        .map(|(p, r)| (p.to_string(), PathBuf::from(r)))
        .collect();
    let stop = PathBuf::from(stop);
    let mut found = Found::default();
    let events = ShmEvents::watch();
    let start = Instant::now();
    let mut passes = 0u64;
    let mut last_pass = None::<Instant>;
    while !stop.exists() && start.elapsed() < LIMIT {
        // Files are tried the moment they appear or change mode (a window of a millisecond
        // is caught), and everything again every few milliseconds.
        for name in events.next(Duration::from_millis(2)) {
            if spaces
                .iter()
                .any(|(prefix, _)| name.starts_with(prefix.as_str()))
            {
                found.visit(&Path::new("/dev/shm").join(&name));
                found.seen.insert(name);
            }
        }
        if last_pass.is_none_or(|t| t.elapsed() >= Duration::from_millis(5)) {
            for (prefix, root) in &spaces {
                found.pass(prefix, root);
            }
            last_pass = Some(Instant::now());
            passes += 1;
            if passes == 1 {
                println!("POLLING");
            }
        }
    }
    for name in &found.seen {
        println!("SAW {name}");
    }
    for what in &found.opened {
        println!("OPENED {what}");
    }
    println!("PASSES {passes}");
    println!("DONE");
}

/// What the poll has found so far.
#[derive(Default)]
struct Found {
    seen: BTreeSet<String>,
    opened: BTreeSet<String>,
}

impl Found {
    /// One pass over namespace `prefix` with root `root` (and the roots `<root>-<k>` derived
    /// from it).
    fn pass(&mut self, prefix: &str, root: &Path) {
        for entry in std::fs::read_dir("/dev/shm")
            .into_iter()
            .flatten()
            .flatten()
        {
            let name = entry.file_name().to_string_lossy().into_owned();
            if name.starts_with(prefix) {
                self.visit(&entry.path());
                self.seen.insert(name);
            }
        }
        let name = root.file_name().unwrap().to_string_lossy().into_owned();
        let derived = format!("{name}-");
        let parent = root.parent().unwrap();
        for entry in std::fs::read_dir(parent).into_iter().flatten().flatten() {
            let entry_name = entry.file_name().to_string_lossy().into_owned();
            if entry_name == name || entry_name.starts_with(&derived) {
                self.visit(&entry.path());
            }
        }
    }

    /// Tries every access to `path` and, for a directory, to what is in it.
    fn visit(&mut self, path: &Path) {
        let Ok(meta) = std::fs::symlink_metadata(path) else {
            return;
        };
        let mode = meta.permissions().mode() & 0o7777;
        let kind = meta.file_type();
        if kind.is_dir() {
            let mut inside: BTreeSet<PathBuf> = KNOWN.iter().map(|k| path.join(k)).collect();
            if let Ok(entries) = std::fs::read_dir(path) {
                self.opened
                    .insert(format!("list {} ({mode:o})", path.display()));
                inside.extend(entries.flatten().map(|e| e.path()));
            }
            for p in inside {
                self.visit(&p);
            }
        } else if kind.is_socket() {
            let socket = std::os::unix::net::UnixDatagram::unbound();
            if socket.is_ok_and(|s| s.connect(path).is_ok()) {
                self.opened
                    .insert(format!("connect {} ({mode:o})", path.display()));
            }
        } else if kind.is_file() {
            for (how, write) in [("read-write", true), ("read", false)] {
                let open = std::fs::OpenOptions::new()
                    .read(true)
                    .write(write)
                    .custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK)
                    .open(path);
                if open.is_ok() {
                    self.opened
                        .insert(format!("{how} {} ({mode:o})", path.display()));
                }
            }
        }
    }
}

/// Names of the files created in /dev/shm, or whose mode changed, as inotify reports them.
struct ShmEvents(std::os::fd::OwnedFd);

impl ShmEvents {
    fn watch() -> Self {
        use std::os::fd::FromRawFd;
        // SAFETY: inotify_init1 returns a new descriptor or -1.
        let fd = unsafe { libc::inotify_init1(libc::IN_NONBLOCK | libc::IN_CLOEXEC) };
        assert!(fd >= 0, "inotify: {}", std::io::Error::last_os_error());
        let dir = CString::new("/dev/shm").unwrap();
        let mask = libc::IN_CREATE | libc::IN_ATTRIB | libc::IN_MOVED_TO;
        // SAFETY: a valid descriptor and C string.
        let wd = unsafe { libc::inotify_add_watch(fd, dir.as_ptr(), mask) };
        assert!(
            wd >= 0,
            "watch /dev/shm: {}",
            std::io::Error::last_os_error()
        );
        // SAFETY: fd is ours alone from here on.
        Self(unsafe { std::os::fd::OwnedFd::from_raw_fd(fd) })
    }

    /// The names reported within `wait` (none if nothing happened).
    fn next(&self, wait: Duration) -> Vec<String> {
        use std::os::fd::AsRawFd;
        let fd = self.0.as_raw_fd();
        let mut pfd = libc::pollfd {
            fd,
            events: libc::POLLIN,
            revents: 0,
        };
        // SAFETY: one valid pollfd.
        unsafe { libc::poll(&mut pfd, 1, wait.as_millis() as libc::c_int) };
        let mut names = Vec::new();
        let mut buf = [0u8; 16 * 1024];
        loop {
            // SAFETY: reading into a buffer of its length.
            let n = unsafe { libc::read(fd, buf.as_mut_ptr().cast(), buf.len()) };
            if n <= 0 {
                return names;
            }
            let mut at = 0;
            let head = std::mem::size_of::<libc::inotify_event>();
            while at + head <= n as usize {
                // SAFETY: the kernel wrote a whole event at `at`.
                let event: libc::inotify_event =
                    unsafe { std::ptr::read_unaligned(buf[at..].as_ptr().cast()) };
                let name = &buf[at + head..at + head + event.len as usize];
                let end = name.iter().position(|&b| b == 0).unwrap_or(name.len());
                names.push(String::from_utf8_lossy(&name[..end]).into_owned());
                at += head + event.len as usize;
            }
        }
    }
}
