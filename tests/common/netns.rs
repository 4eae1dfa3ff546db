//! Two network namespaces of a test's own joined by a veth pair on a private /30, playing two
//! machines, and the split run over them ([`Rig`]). Only the test's own namespaces are
//! addressed; nothing is done in the machine's own network namespace. Deleting the
//! namespaces (on drop, even on failure) deletes the veth pair.

use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Duration;

use super::hosts::{split_config, Daemon};
use super::{ConfigCopy, Finished, Sandbox};

/// The veth ends, in namespace A and B (names are per namespace, so fixed ones are safe).
const VETH_A: &str = "swa";
const VETH_B: &str = "swb";
/// Prefix of the tests' network namespaces: `swt-<pid>-<k>-a` and `-b`.
const NETNS_PREFIX: &str = "swt-";

static PAIRS: AtomicU32 = AtomicU32::new(0);

/// `ip <args…>`; its stderr if it fails.
fn ip(args: &[&str]) -> Result<(), String> {
    let out = Command::new("ip")
        .args(args)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| format!("ip {}: {e}", args.join(" ")))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "ip {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        ))
    }
}

/// Deletes the tests' network namespaces left by test processes that no longer exist (a test
/// killed with SIGKILL cannot clean up); those of live processes are left alone.
fn remove_stale_namespaces() {
    let Ok(out) = Command::new("ip").args(["netns", "list"]).output() else {
        return;
    };
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let name = line.split_whitespace().next().unwrap_or_default();
        let Some(rest) = name.strip_prefix(NETNS_PREFIX) else {
            continue;
        };
        let mut parts = rest.split('-');
        let pid = parts.next().and_then(|p| p.parse::<u32>().ok());
        let ours = parts.next().is_some_and(|k| k.parse::<u32>().is_ok())
            && matches!(parts.next(), Some("a" | "b"))
            && parts.next().is_none();
        if let (Some(pid), true) = (pid, ours) {
            if !Path::new(&format!("/proc/{pid}")).exists() {
                let _ = ip(&["netns", "delete", name]);
            }
        }
    }
}

/// Two network namespaces joined by a veth pair, addresses on a /30 of 10.213.0.0/16 chosen
/// from the pid; both namespaces (and with them the veth) are deleted on drop.
pub struct Net {
    pub a: String,
    pub b: String,
    pub addr_a: String,
    pub addr_b: String,
    made: Vec<String>,
}

impl Net {
    /// The pair, or `None` (and why, printed) when this machine does not allow it.
    pub fn create() -> Option<Self> {
        // SAFETY: geteuid(2) has no preconditions.
        if unsafe { libc::geteuid() } != 0 {
            super::skip::skip(
                super::skip::Need::Root,
                "network namespaces need root (ip netns add)",
            );
            return None;
        }
        remove_stale_namespaces();
        let pid = std::process::id();
        let k = PAIRS.fetch_add(1, Ordering::SeqCst);
        let subnet = (pid.wrapping_mul(4).wrapping_add(k)) % (1 << 14);
        let (third, fourth) = (subnet >> 6, (subnet & 63) << 2);
        let mut net = Self {
            a: format!("{NETNS_PREFIX}{pid}-{k}-a"),
            b: format!("{NETNS_PREFIX}{pid}-{k}-b"),
            addr_a: format!("10.213.{third}.{}", fourth + 1),
            addr_b: format!("10.213.{third}.{}", fourth + 2),
            made: Vec::new(),
        };
        for name in [net.a.clone(), net.b.clone()] {
            if let Err(e) = ip(&["netns", "add", &name]) {
                let why = format!("this machine does not allow network namespaces: {e}");
                super::skip::skip(super::skip::Need::Root, &why);
                return None;
            }
            net.made.push(name);
        }
        let (a, b) = (net.a.clone(), net.b.clone());
        // Made in A with its peer in B: no interface ever appears in the machine's namespace.
        let veth = [
            "-n", &a, "link", "add", VETH_A, "type", "veth", "peer", "name", VETH_B, "netns", &b,
        ];
        if let Err(e) = ip(&veth) {
            let why = format!("no veth pair on this machine: {e}");
            super::skip::skip(super::skip::Need::Root, &why);
            return None;
        }
        for (ns, dev, addr) in [(&a, VETH_A, &net.addr_a), (&b, VETH_B, &net.addr_b)] {
            let cidr = format!("{addr}/30");
            for args in [
                vec!["-n", ns, "addr", "add", &cidr, "dev", dev],
                vec!["-n", ns, "link", "set", "lo", "up"],
                vec!["-n", ns, "link", "set", dev, "up"],
            ] {
                ip(&args).unwrap_or_else(|e| panic!("{e}"));
            }
        }
        Some(net)
    }

    /// Cuts (`false`) or restores (`true`) the link, from namespace A's side.
    pub fn link(&self, up: bool) {
        let state = if up { "up" } else { "down" };
        ip(&["netns", "exec", &self.a, "ip", "link", "set", VETH_A, state])
            .unwrap_or_else(|e| panic!("{e}"));
    }

    /// Whether either namespace still exists.
    pub fn listed(a: &str, b: &str) -> bool {
        let out = Command::new("ip").args(["netns", "list"]).output().unwrap();
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .filter_map(|l| l.split_whitespace().next())
            .any(|n| n == a || n == b)
    }
}

impl Drop for Net {
    fn drop(&mut self) {
        for name in self.made.drain(..).rev() {
            if let Err(e) = ip(&["netns", "delete", &name]) {
                eprintln!("warning: {e}");
            }
        }
    }
}

/// `cmd` run inside network namespace `ns` (`ip netns exec` execs it: the child's pid is
/// the program's).
pub fn exec(ns: &str, cmd: Command) -> Command {
    let mut wrapped = Command::new("ip");
    wrapped
        .args(["netns", "exec", ns])
        .arg(cmd.get_program())
        .args(cmd.get_args());
    for (key, value) in cmd.get_envs() {
        match value {
            Some(value) => wrapped.env(key, value),
            None => wrapped.env_remove(key),
        };
    }
    wrapped
}

/// One split run over the veth pair: host b's daemon (in namespace B) with its own iceoryx2
/// namespace, the world's sandbox (its supervisor in namespace A), the config copy and the
/// network namespaces, dropped in this order: every process is killed and its files removed
/// (their logs printed on failure) before the namespaces are deleted.
pub struct Rig {
    pub daemon: Daemon,
    pub sb: Sandbox,
    config: ConfigCopy,
    pub net: Net,
}

impl Rig {
    /// The namespaces, a copy of shipped config `split` (its endpoints moved onto the veth,
    /// then every `(from, to)` edit) and host b's daemon, started; `None` when the machine
    /// does not allow it.
    pub fn start(tag: &str, split: &str, edits: &[(&str, &str)]) -> Option<Self> {
        let net = Net::create()?;
        let sb = Sandbox::new(tag);
        let (a, b) = (
            format!("{}:7447", net.addr_a),
            format!("{}:7448", net.addr_b),
        );
        let config = split_config(split, &a, &b, edits);
        let ns = net.b.clone();
        let daemon = Daemon::start_with(&sb, config.path(), "b", 1, |cmd| exec(&ns, cmd));
        Some(Self {
            daemon,
            sb,
            config,
            net,
        })
    }

    /// Starts `supervisor run` of the config in namespace A, with `extra` arguments.
    pub fn spawn_supervisor(&mut self, extra: &[&str]) {
        let args: Vec<&str> = ["run", self.config.arg()]
            .iter()
            .chain(extra)
            .copied()
            .collect();
        let cmd = exec(&self.net.a, self.sb.command(&args));
        self.sb.spawn_command(cmd);
    }

    /// Waits for the supervisor (at most `limit`).
    pub fn wait_supervisor(&mut self, limit: Duration) -> Finished {
        self.sb.wait(limit)
    }
}
