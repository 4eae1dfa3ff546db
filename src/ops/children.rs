//! The run's child processes: spawned so that they die with the supervisor, stopped by
//! escalation (SIGTERM, then SIGKILL), and always reaped.

use std::fs::File;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use crate::ops::capped_log::CappedLog;

pub use crate::ops::child_error::ChildError;

/// A process of the run, with the log file its output goes to.
pub struct RunChild {
    /// "world" or "agent 3".
    pub name: String,
    /// Where its stdout and stderr go.
    pub log: PathBuf,
    /// The copier of a log with a size cap ([`Log::capped`]).
    capped: Option<CappedLog>,
    child: Child,
    status: Option<ExitStatus>,
    usage: Option<Usage>,
    /// The peak resident set size read from `/proc/<pid>/status` while it lived, if read.
    peak_rss_kb: Option<u64>,
}

/// Where a child's stdout and stderr go: a file, written directly by the child, or (for a
/// program whose output is not ours to trust: every agent) a file with a size cap.
pub struct Log {
    /// The file.
    path: PathBuf,
    /// At most this many bytes of it (see [`crate::ops::capped_log`]).
    cap: Option<u64>,
}

impl Log {
    /// `path`, holding at most `cap` bytes of the child's output and a last line saying
    /// how much more it wrote.
    pub fn capped(path: PathBuf, cap: u64) -> Self {
        Self {
            path,
            cap: Some(cap),
        }
    }
}

impl From<PathBuf> for Log {
    fn from(path: PathBuf) -> Self {
        Self { path, cap: None }
    }
}

/// What a finished child cost: CPU time and peak memory, from `wait4(2)`.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Usage {
    /// User plus system CPU seconds.
    pub cpu_s: f64,
    /// Peak resident set size in kilobytes: the process's own (`VmHWM`, read before it was
    /// stopped), else `wait4`'s `ru_maxrss`, which for a spawned program also counts the
    /// supervisor's resident set at the spawn (Linux keeps the high-water mark of the memory
    /// a process had before its exec).
    pub max_rss_kb: u64,
}

/// What starting a child gives.
type Result<T> = std::result::Result<T, ChildError>;

/// The directory of the running supervisor binary, where `world` and `agent` are built too.
pub fn sibling_binary(name: &str) -> Result<PathBuf> {
    let me = std::env::current_exe().map_err(ChildError::Locate)?;
    let path = me.with_file_name(name);
    if !path.exists() {
        return Err(ChildError::NotBuilt {
            name: name.to_string(),
            beside: me,
        });
    }
    Ok(path)
}

impl RunChild {
    /// Spawns `program args` with output to `log`, dying with the supervisor, pinned to
    /// `cpu` if given.
    pub fn spawn(
        name: String,
        program: &Path,
        args: &[String],
        log: impl Into<Log>,
        cpu: Option<usize>,
    ) -> Result<Self> {
        Self::spawn_with(name, Command::new(program).args(args), log, cpu)
    }

    /// [`Self::spawn`] of a command prepared by the caller (environment, directory).
    pub fn spawn_with(
        name: String,
        command: &mut Command,
        log: impl Into<Log>,
        cpu: Option<usize>,
    ) -> Result<Self> {
        let parent = std::process::id() as libc::pid_t;
        // SAFETY: only async-signal-safe calls (prctl, getppid, _exit) between fork and exec.
        unsafe {
            command.pre_exec(move || {
                // Die with the supervisor, even when it is SIGKILLed.
                if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL) != 0 {
                    return Err(std::io::Error::last_os_error());
                }
                // The supervisor may have died before prctl took effect.
                if libc::getppid() != parent {
                    libc::_exit(1);
                }
                // Pinned processes (spinning benchmarks) keep their own core.
                if let Some(cpu) = cpu {
                    let mut set: libc::cpu_set_t = std::mem::zeroed();
                    libc::CPU_SET(cpu, &mut set);
                    libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set);
                }
                Ok(())
            });
        }
        Self::start(name, command, log.into())
    }

    /// [`Self::spawn_with`] for a program that sets its own parent-death signal at start
    /// ([`crate::ops::parent_death::die_with_parent`], which the built-in `agent` calls):
    /// without a hook between fork and exec the standard library starts it with
    /// `posix_spawn`, which does not copy the supervisor's page tables (a fork and the wait
    /// for the child's exec cost about 1.7 ms per agent on the benchmark machine).
    pub fn spawn_self_guarded(
        name: String,
        command: &mut Command,
        log: impl Into<Log>,
    ) -> Result<Self> {
        command.env(
            crate::ops::parent_death::ENV_PARENT_PID,
            std::process::id().to_string(),
        );
        Self::start(name, command, log.into())
    }

    /// Redirects the output to `log`, puts the child into a process group of its own and
    /// starts it.
    fn start(name: String, command: &mut Command, log: Log) -> Result<Self> {
        let program = PathBuf::from(command.get_program());
        let created = match log.cap {
            None => File::create(&log.path).map(|f| (f, None)),
            Some(cap) => CappedLog::create(&log.path, cap).map(|(f, c)| (f, Some(c))),
        };
        let log_error = |source| ChildError::Log {
            path: log.path.clone(),
            source,
        };
        let (out, capped) = created.map_err(log_error)?;
        let err = out.try_clone().map_err(log_error)?;
        command.stdin(Stdio::null()).stdout(out).stderr(err);
        // Own process group: a terminal's Ctrl-C reaches the supervisor, which stops the run
        // in order, instead of killing the agents under the world.
        command.process_group(0);
        let spawned = command.spawn();
        // The command's copies of a capped log's pipe go: the log ends when the child's do.
        command.stdout(Stdio::null()).stderr(Stdio::null());
        let child = spawned.map_err(|source| ChildError::Spawn {
            name: name.clone(),
            program,
            source,
        })?;
        Ok(Self {
            name,
            log: log.path,
            capped,
            child,
            status: None,
            usage: None,
            peak_rss_kb: None,
        })
    }

    /// How it ended, in words, with the end of its log when it failed (the user sees why a
    /// program of their own stopped without opening the log).
    pub fn exit_cause(&self, status: ExitStatus) -> String {
        let mut cause = describe_exit(status);
        let tail = self.log_tail(3);
        let tail = tail.trim();
        if !status.success() && !tail.is_empty() {
            let lines: Vec<&str> = tail.lines().collect();
            cause.push_str(&format!(
                "; its log ({}) ends: {}",
                self.log.display(),
                lines.join(" | ")
            ));
        }
        cause
    }

    /// The process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// The exit status once the process has ended (reaping it).
    pub fn exited(&mut self) -> Option<ExitStatus> {
        if self.status.is_none() {
            self.reap(libc::WNOHANG);
        }
        self.status
    }

    /// Whether the child has already been reaped (by any check that asked [`Self::exited`]):
    /// [`any_exited`] no longer reports it then.
    pub fn reaped(&self) -> bool {
        self.status.is_some()
    }

    /// CPU time and peak memory, once the process has been reaped.
    pub fn usage(&self) -> Option<Usage> {
        self.usage
    }

    /// Reaps the child with `wait4` (which, unlike `waitpid`, reports its resource usage).
    fn reap(&mut self, flags: libc::c_int) {
        use std::os::unix::process::ExitStatusExt;
        let mut status: libc::c_int = 0;
        // SAFETY: an all-zero rusage (integers and timevals) is a valid value.
        let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
        // SAFETY: wait4 on our own child's pid writes only into `status` and `usage`, which
        // live on this frame for the whole call.
        let pid = unsafe {
            libc::wait4(
                self.child.id() as libc::pid_t,
                &mut status,
                flags,
                &mut usage,
            )
        };
        if pid == self.child.id() as libc::pid_t {
            self.status = Some(ExitStatus::from_raw(status));
            let seconds = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
            self.usage = Some(Usage {
                cpu_s: seconds(usage.ru_utime) + seconds(usage.ru_stime),
                max_rss_kb: self.peak_rss_kb.unwrap_or(usage.ru_maxrss as u64),
            });
        }
    }

    /// Sends `signal` to the process, unless it has already been reaped (its pid could then
    /// belong to another process).
    pub fn signal(&self, signal: libc::c_int) {
        if self.status.is_some() {
            return;
        }
        // SAFETY: kill(2) on our own unreaped child's pid.
        unsafe {
            libc::kill(self.child.id() as libc::pid_t, signal);
        }
    }

    /// Reads the process's own peak resident set (`VmHWM` in `/proc/<pid>/status`) while it
    /// still runs; [`Usage::max_rss_kb`] reports it once the process is reaped.
    pub fn read_peak_rss(&mut self) {
        if self.status.is_some() {
            return;
        }
        let status = std::fs::read_to_string(format!("/proc/{}/status", self.child.id()))
            .unwrap_or_default();
        let kb = status
            .lines()
            .find_map(|l| l.strip_prefix("VmHWM:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok());
        if kb.is_some() {
            self.peak_rss_kb = kb;
        }
    }

    /// Whether the process is stopped (SIGSTOP), from `/proc/<pid>/stat`.
    pub fn is_stopped(&self) -> bool {
        let stat =
            std::fs::read_to_string(format!("/proc/{}/stat", self.child.id())).unwrap_or_default();
        crate::ops::cleanup::parse_stat_comm_state(&stat).is_some_and(|(_, state)| state == 'T')
    }

    /// SIGKILLs the process (stopped or not) and waits for it.
    pub fn kill_and_reap(&mut self) {
        if self.exited().is_none() {
            self.signal(libc::SIGKILL);
            self.reap(0);
        }
    }

    /// The last lines of the child's log, for error messages (once what it wrote before it
    /// ended is in the file, when its log is capped).
    pub fn log_tail(&self, lines: usize) -> String {
        if let Some(capped) = &self.capped {
            capped.settle(Duration::from_secs(2));
        }
        let text = std::fs::read_to_string(&self.log).unwrap_or_default();
        let all: Vec<&str> = text.lines().collect();
        all[all.len().saturating_sub(lines)..].join("\n")
    }
}

impl Drop for RunChild {
    /// Gives a capped log's copier a moment to write what is left and its last line before
    /// this process exits.
    fn drop(&mut self) {
        if let Some(capped) = &self.capped {
            capped.settle(Duration::from_millis(500));
        }
    }
}

/// Whether any child of this process has exited and waits to be reaped: one `waitid` call
/// (WNOWAIT leaves it for [`RunChild::exited`]), instead of one `wait4` per child on every
/// health check of a run with hundreds of agents.
pub fn any_exited() -> bool {
    // SAFETY: a zeroed siginfo_t is valid for waitid to fill; P_ALL with WNOHANG|WNOWAIT
    // neither blocks nor reaps.
    unsafe {
        let mut info: libc::siginfo_t = std::mem::zeroed();
        let rc = libc::waitid(
            libc::P_ALL,
            0,
            &mut info,
            libc::WEXITED | libc::WNOHANG | libc::WNOWAIT,
        );
        rc == 0 && info.si_pid() != 0
    }
}

/// Stops every child: reads its peak resident set while it still runs, then SIGTERM, up to
/// `grace` to exit, then SIGKILL; reaps them all.
pub fn stop_all(children: &mut [RunChild], grace: Duration) {
    for c in children.iter_mut() {
        c.read_peak_rss();
    }
    for c in children.iter_mut() {
        if c.exited().is_none() {
            if c.is_stopped() {
                // A stopped (hung) process cannot act on SIGTERM; continuing it is no
                // answer either, as iceoryx2 keeps only the last signal it caught and a
                // SIGCONT would hide the termination request.
                c.kill_and_reap();
            } else {
                c.signal(libc::SIGTERM);
            }
        }
    }
    let start = Instant::now();
    while children.iter_mut().any(|c| c.exited().is_none()) && start.elapsed() < grace {
        std::thread::sleep(Duration::from_millis(5));
    }
    for c in children.iter_mut() {
        if c.exited().is_none() {
            tracing::warn!(child = %c.name, pid = c.pid(), "did not stop on SIGTERM; killing");
            c.kill_and_reap();
        }
    }
}

/// How a process ended, in words: "killed by signal 9 (SIGKILL)", "exited with code 3".
pub fn describe_exit(status: std::process::ExitStatus) -> String {
    use std::os::unix::process::ExitStatusExt;
    match (status.code(), status.signal()) {
        (Some(code), _) => format!("exited with code {code}"),
        (None, Some(signal)) => {
            let text = status.to_string();
            let name = text
                .split_once('(')
                .map_or("", |(_, n)| n.trim_end_matches(')'));
            format!("killed by signal {signal} ({name})")
        }
        _ => status.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The benchmark's agent memory is the agent's own: a child started without a fork
    /// (as the built-in agent is) shares this process's memory until its exec, and Linux
    /// keeps that high-water mark in `wait4`'s `ru_maxrss`, so a small child of a large
    /// parent was reported as large as the parent.
    #[test]
    fn the_peak_memory_of_a_spawned_child_is_its_own() {
        let ballast = vec![1u8; 256 << 20]; // 256 MiB resident here, every page written
        let dir = std::env::temp_dir().join(format!("swarm-peak-rss-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut command = Command::new("sleep");
        command.arg("30");
        let child =
            RunChild::spawn_self_guarded("sleep".into(), &mut command, dir.join("sleep.log"));
        let mut children = [child.unwrap()];
        std::thread::sleep(Duration::from_millis(200)); // past its exec
        stop_all(&mut children, Duration::from_secs(5));
        std::hint::black_box(&ballast);
        let _ = std::fs::remove_dir_all(&dir);
        let usage = children[0].usage().expect("reaped");
        assert!(
            usage.max_rss_kb > 0 && usage.max_rss_kb < 64 * 1024,
            "a sleeping child reported {} kB: the spawning process's 256 MiB counted",
            usage.max_rss_kb
        );
    }
}
