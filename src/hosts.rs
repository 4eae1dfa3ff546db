//! Placement of robots on machines: the `[hosts]` table of a config and its validation.
//!
//! ```toml
//! [hosts.a]
//! endpoint = "tcp/127.0.0.1:7447"   # where this host's bridge listens (Zenoh locator)
//! robots = [1, 2]
//! world = true                       # the supervisor and world run here
//! [hosts.b]
//! endpoint = "tcp/127.0.0.1:7448"
//! robots = [3, 4]
//! silence_timeout_s = 5.0            # the run fails after this long without b (default 5)
//! ```
//!
//! Without `[hosts]` a run is on one machine and no Zenoh is involved. With it, the robots
//! of the world's host run as usual and every other host's robots are served by that host's
//! bridge (`bridge serve`), connected over Zenoh. The table is checked here, apart from
//! parsing, like the rest of a config (see [`crate::validate`]).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::scenario::{ConfigError, Robot};

/// `[hosts.<name>]`: one machine of the run.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct HostSection {
    /// Zenoh locator this host's bridge listens on, `tcp/<address>:<port>` or
    /// `udp/<address>:<port>`.
    pub endpoint: String,
    /// Ids of the robots whose agents run on this host.
    #[serde(default)]
    pub robots: Vec<u32>,
    /// Whether the supervisor and the world run on this host (exactly one host).
    #[serde(default)]
    pub world: bool,
    /// Seconds of silence from this host after which the run ends `failed` (default: 5).
    #[serde(default = "default_silence_timeout_s")]
    pub silence_timeout_s: f64,
}

fn default_silence_timeout_s() -> f64 {
    5.0
}

/// The `[hosts]` table as parsed: host name → host.
pub type HostsSection = BTreeMap<String, HostSection>;

/// A validated machine of the run.
#[derive(Debug, Clone, PartialEq)]
pub struct Host {
    /// Its name in the config (letters, digits, `-`, `_`).
    pub name: String,
    /// The Zenoh locator its bridge listens on.
    pub endpoint: String,
    /// Its robots' ids, in the world's robot order.
    pub robots: Vec<u32>,
    /// Silence after which the run fails.
    pub silence_timeout: Duration,
}

/// Where every robot runs: a validated `[hosts]` table.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    /// Every host, by name; [`Self::world`] indexes it.
    pub hosts: Vec<Host>,
    /// The host of the supervisor and the world.
    pub world: usize,
}

impl Placement {
    /// The host of the supervisor and the world.
    pub fn world_host(&self) -> &Host {
        &self.hosts[self.world]
    }

    /// Every host but the world's.
    pub fn remote_hosts(&self) -> impl Iterator<Item = &Host> {
        let world = self.world;
        self.hosts
            .iter()
            .enumerate()
            .filter(move |(k, _)| *k != world)
            .map(|(_, h)| h)
    }

    /// Whether robot `id`'s agent runs on the world's host.
    pub fn is_local(&self, id: u32) -> bool {
        self.world_host().robots.contains(&id)
    }

    /// The host named `name`.
    pub fn host(&self, name: &str) -> Option<&Host> {
        self.hosts.iter().find(|h| h.name == name)
    }
}

/// Zenoh key of the messages the world side sends host `host` (observations, heartbeats,
/// stop) for the run of config `run`.
pub fn key_to_host(run: &str, host: &str) -> String {
    format!("swarm/{run}/{host}/down")
}

/// Zenoh key of the messages host `host` sends the world side (commands, heartbeats).
pub fn key_from_host(run: &str, host: &str) -> String {
    format!("swarm/{run}/{host}/up")
}

/// FNV-1a of a config file's bytes: the world side and each host must read the same file,
/// and their heartbeats carry this to prove it.
pub fn fingerprint(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Checks a Zenoh locator: `tcp/` or `udp/`, then `<address>:<port>` with a port in
/// 1..=65535 (an IPv6 address in brackets). Returns why not, if not.
pub fn check_endpoint(endpoint: &str) -> Result<(), String> {
    let (proto, addr) = endpoint
        .split_once('/')
        .ok_or("expected <tcp|udp>/<address>:<port>, e.g. tcp/127.0.0.1:7447")?;
    if !matches!(proto, "tcp" | "udp") {
        return Err(format!(
            "transport {proto:?}: this build has the tcp and udp transports only"
        ));
    }
    let (host, port) = addr
        .rsplit_once(':')
        .ok_or("expected <address>:<port> after the transport")?;
    let host_ok = if let Some(v6) = host.strip_prefix('[').and_then(|h| h.strip_suffix(']')) {
        v6.parse::<std::net::Ipv6Addr>().is_ok()
    } else {
        !host.is_empty()
            && host
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '.' || c == '-')
    };
    if !host_ok {
        return Err(format!(
            "address {host:?} is not an IPv4 address, a host name or a bracketed IPv6 address"
        ));
    }
    match port.parse::<u16>() {
        Ok(p) if p > 0 => Ok(()),
        _ => Err(format!("port {port:?} must be a number from 1 to 65535")),
    }
}

struct Fail<'a>(&'a Path);

impl Fail<'_> {
    fn at(&self, field: String, value: impl std::fmt::Display, reason: &str) -> ConfigError {
        ConfigError::Invalid {
            file: PathBuf::from(self.0),
            field,
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }
}

/// Validates `[hosts]` against the robots of the run; `None` when the table is absent.
/// `bridge_built` says whether this build has the Zenoh bridge (the `zenoh` feature).
pub fn placement(
    file: &Path,
    section: Option<&HostsSection>,
    robots: &[Robot],
    bridge_built: bool,
) -> Result<Option<Placement>, ConfigError> {
    let Some(section) = section else {
        return Ok(None);
    };
    let fail = Fail(file);
    if !bridge_built {
        return Err(fail.at(
            "hosts".into(),
            format!("{} hosts", section.len()),
            "this build has no Zenoh bridge: build with `cargo build --release --features zenoh`, or remove [hosts] to run on one machine",
        ));
    }
    if section.len() < 2 {
        return Err(fail.at(
            "hosts".into(),
            format!("{} host", section.len()),
            "a placement needs at least two hosts; without [hosts] the run is on one machine",
        ));
    }
    let mut owner: BTreeMap<u32, &str> = BTreeMap::new();
    let mut endpoints: BTreeMap<&str, &str> = BTreeMap::new();
    let mut hosts = Vec::with_capacity(section.len());
    for (name, h) in section {
        let field = |f: &str| format!("hosts.{name}.{f}");
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err(fail.at(
                format!("hosts.{name}"),
                format!("{name:?}"),
                "a host name is letters, digits, `-` and `_` (it is part of Zenoh keys)",
            ));
        }
        check_endpoint(&h.endpoint)
            .map_err(|why| fail.at(field("endpoint"), format!("{:?}", h.endpoint), &why))?;
        if let Some(other) = endpoints.insert(&h.endpoint, name) {
            return Err(fail.at(
                field("endpoint"),
                format!("{:?}", h.endpoint),
                &format!("host {other:?} has the same endpoint; each bridge needs its own"),
            ));
        }
        if !(h.silence_timeout_s.is_finite() && h.silence_timeout_s > 0.0) {
            return Err(fail.at(
                field("silence_timeout_s"),
                h.silence_timeout_s,
                "must be a positive number of seconds",
            ));
        }
        if !h.world && h.robots.is_empty() {
            return Err(fail.at(
                field("robots"),
                "[]",
                "a host other than the world's must run at least one robot",
            ));
        }
        for &id in &h.robots {
            if !robots.iter().any(|r| r.id == id) {
                return Err(fail.at(field("robots"), id, "no robot of the run has this id"));
            }
            if let Some(other) = owner.insert(id, name) {
                return Err(fail.at(
                    field("robots"),
                    id,
                    &format!("robot {id} is already placed on host {other:?}; each robot runs on exactly one host"),
                ));
            }
        }
        hosts.push(Host {
            name: name.clone(),
            endpoint: h.endpoint.clone(),
            robots: robots
                .iter()
                .map(|r| r.id)
                .filter(|id| h.robots.contains(id))
                .collect(),
            silence_timeout: Duration::from_secs_f64(h.silence_timeout_s),
        });
    }
    if let Some(r) = robots.iter().find(|r| !owner.contains_key(&r.id)) {
        return Err(fail.at(
            "hosts".into(),
            format!("robot {}", r.id),
            "is on no host; list every robot in exactly one host's `robots`",
        ));
    }
    let worlds: Vec<usize> = section
        .values()
        .enumerate()
        .filter(|(_, h)| h.world)
        .map(|(k, _)| k)
        .collect();
    if worlds.len() != 1 {
        return Err(fail.at(
            "hosts".into(),
            format!("{} hosts with world = true", worlds.len()),
            "exactly one host runs the supervisor and the world: set `world = true` on it",
        ));
    }
    Ok(Some(Placement {
        hosts,
        world: worlds[0],
    }))
}
