//! `[hosts]`: which robots run on which machine, checked against the run's robots.

use std::collections::BTreeMap;
use std::path::Path;
use std::time::Duration;

use crate::config::error::{Checker, ConfigError};
use crate::config::model::placement::{Host, Placement};
use crate::config::model::Robot;
use crate::config::schema::hosts::HostsSection;
use crate::config::validate::host_security;

/// Checks a Zenoh locator: `quic/`, `tcp/` or `udp/`, then `<address>:<port>` with a port in
/// 1..=65535 (an IPv6 address in brackets). Returns why not, if not.
fn check_endpoint(endpoint: &str) -> Result<(), String> {
    let (proto, addr) = endpoint
        .split_once('/')
        .ok_or("expected <quic|tcp|udp>/<address>:<port>, e.g. quic/127.0.0.1:7447")?;
    if proto == "tls" {
        return Err(
            "Zenoh 1.10's tls/ link reads and writes one TLS stream from two tasks at once and was seen to lose frames in lockstep (eclipse-zenoh/zenoh#2557): use quic/, which is TLS 1.3 with the same `tls` credentials".into(),
        );
    }
    if !matches!(proto, "tcp" | "udp" | "quic") {
        return Err(format!(
            "transport {proto:?}: this build has the quic, tcp and udp transports only"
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
    let ck = Checker {
        file,
        find_programs: true,
    };
    if !bridge_built {
        return Err(ck.fail_shown(
            "hosts",
            format!("{} hosts", section.len()),
            "this build has no Zenoh bridge: build with `cargo build --release --features zenoh`, or remove [hosts] to run on one machine",
        ));
    }
    if section.len() < 2 {
        return Err(ck.fail_shown(
            "hosts",
            format!("{} host", section.len()),
            "a placement needs at least two hosts; without [hosts] the run is on one machine",
        ));
    }
    let dir = file.parent().unwrap_or(Path::new(""));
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
            return Err(ck.fail_shown(
                format!("hosts.{name}"),
                format!("{name:?}"),
                "a host name is letters, digits, `-` and `_` (it is part of Zenoh keys)",
            ));
        }
        check_endpoint(&h.endpoint)
            .map_err(|why| ck.fail_shown(field("endpoint"), format!("{:?}", h.endpoint), why))?;
        if let Some(other) = endpoints.insert(&h.endpoint, name) {
            return Err(ck.fail_shown(
                field("endpoint"),
                format!("{:?}", h.endpoint),
                format!("host {other:?} has the same endpoint; each bridge needs its own"),
            ));
        }
        if !(h.silence_timeout_s.is_finite() && h.silence_timeout_s > 0.0) {
            return Err(ck.fail_shown(
                field("silence_timeout_s"),
                h.silence_timeout_s,
                "must be a positive number of seconds",
            ));
        }
        if !h.world && h.robots.is_empty() {
            return Err(ck.fail_shown(
                field("robots"),
                "[]",
                "a host other than the world's must run at least one robot",
            ));
        }
        for &id in &h.robots {
            if !robots.iter().any(|r| r.id == id) {
                return Err(ck.fail_shown(field("robots"), id, "no robot of the run has this id"));
            }
            if let Some(other) = owner.insert(id, name) {
                return Err(ck.fail_shown(
                    field("robots"),
                    id,
                    format!("robot {id} is already placed on host {other:?}; each robot runs on exactly one host"),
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
            security: host_security::security(&ck, name, h, dir)?,
        });
    }
    host_security::same_everywhere(&ck, &hosts)?;
    if let Some(r) = robots.iter().find(|r| !owner.contains_key(&r.id)) {
        return Err(ck.fail_shown(
            "hosts",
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
        return Err(ck.fail_shown(
            "hosts",
            format!("{} hosts with world = true", worlds.len()),
            "exactly one host runs the supervisor and the world: set `world = true` on it",
        ));
    }
    Ok(Some(Placement {
        hosts,
        world: worlds[0],
    }))
}
