//! The Cyclone DDS peer transport (`--transport dds`, `dds-lowlatency`): what a user would
//! run a swarm over instead of iceoryx2 if they took DDS as ROS 2 uses it by default
//! (Eclipse Cyclone DDS), carrying exactly the same observations and commands so that the
//! benchmark compares runtimes and nothing else.
//!
//! The system's Cyclone DDS 0.10 (Debian's `cyclonedds-dev`) through a small hand-written
//! binding (its `ffi` module); the topic type is `dds/swarm_dds.idl`, whose descriptor `idlc`
//! generates at build time. One domain participant per process. The type is keyed by the
//! robot index. Commands (and hellos) go on one keyed topic, `swarm_<prefix>_cmd`, which
//! every agent writes and the world alone reads. Observations go on a topic per robot,
//! `swarm_<prefix>_obs_K`, which the world writes and robot K's agent reads: on one keyed
//! topic every agent's reader would receive every robot's observation (DDS filters by key
//! at the reader, after the network), N² samples a tick, which measured 6 to 30 times
//! slower (docs/guides/benchmark-peers.md). Payloads are the Unix-socket transport's
//! datagrams ([`crate::wire::uds`]). Reliable, keep-all history (lockstep must never lose
//! a message); the rest is DDS's default QoS.
//!
//! Each run takes a DDS domain of its own ([`domain_id`], from the run's prefix), so runs
//! at once on one machine do not discover each other. [`Setting`] picks Cyclone's
//! configuration: its defaults, or loopback only with unicast data.

mod ffi;
mod participant;
mod setting;

use std::time::Duration;

pub use participant::{await_matched, Participant, Reader, Writer};
pub use setting::Setting;

/// The Cyclone DDS release this transport is written against (Debian's 0.10.2): the
/// benchmark's rows carry it.
pub const CYCLONEDDS_VERSION: &str = "0.10.2";

/// Longest single wait in this transport's loops, so that a termination request is seen
/// promptly.
pub const SLICE: Duration = Duration::from_millis(20);

/// The run's DDS domain id, from its iceoryx2 prefix: 1 to 200 (DDS maps domain d to UDP
/// ports from 7400 + 250 d, so every id here has ports below 65,536).
pub fn domain_id(prefix: &str) -> u32 {
    let hash = prefix.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    });
    1 + (hash % 200) as u32
}

/// Robot index `i`'s observation topic.
pub fn observation_topic(prefix: &str, i: usize) -> String {
    format!("swarm_{prefix}_obs_{i}")
}

/// The command topic's name (hellos too).
pub fn command_topic(prefix: &str) -> String {
    format!("swarm_{prefix}_cmd")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_run_prefix_has_a_domain_with_ports_below_65536() {
        for prefix in ["", "a", "sw_12345_", "swt_peers-dds_9_"] {
            let d = domain_id(prefix);
            assert!((1..=200).contains(&d), "{prefix}: {d}");
            assert!(7400 + 250 * d + 250 < 65_536);
        }
        assert_eq!(domain_id("x"), domain_id("x"));
    }
}
