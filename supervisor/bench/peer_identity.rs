//! What a bench row names about the runtime it measured: the peer, its version as built and
//! its setting. Its own module because every row carries it (`BenchRow::peer`) while the
//! peer table that reads it ([`super::peers`]) needs the rows.

use serde::Serialize;

use crate::bench::hosts::BenchTransport;

/// Which runtime a row measured, at which version, with which setting: empty for the
/// project's own transports.
#[derive(Debug, Clone, Default, Serialize)]
pub struct PeerIdentity {
    /// The peer runtime (`zenoh`, `dora`, `cyclonedds`), or empty.
    pub peer: &'static str,
    /// Its version as built.
    pub peer_version: &'static str,
    /// `defaults`, or the one documented low-latency setting the row uses.
    pub setting: &'static str,
}

impl PeerIdentity {
    /// The identity of a row of `transport`.
    pub fn of(transport: BenchTransport) -> Self {
        match transport {
            BenchTransport::ZenohPubsub => Self {
                peer: "zenoh",
                peer_version: ZENOH_VERSION,
                setting: "defaults",
            },
            BenchTransport::ZenohPubsubExpress => Self {
                peer: "zenoh",
                peer_version: ZENOH_VERSION,
                setting: "express",
            },
            BenchTransport::ZenohPubsubShm => Self {
                peer: "zenoh",
                peer_version: ZENOH_VERSION,
                setting: "shared-memory",
            },
            BenchTransport::Dds => Self {
                peer: "cyclonedds",
                peer_version: CYCLONEDDS_VERSION,
                setting: "defaults",
            },
            BenchTransport::DdsLowlatency => Self {
                peer: "cyclonedds",
                peer_version: CYCLONEDDS_VERSION,
                setting: "loopback-unicast",
            },
            BenchTransport::Dora => Self {
                peer: "dora",
                peer_version: crate::run::dora_flow::DORA_VERSION,
                setting: "defaults",
            },
            BenchTransport::DoraShm => Self {
                peer: "dora",
                peer_version: crate::run::dora_flow::DORA_VERSION,
                setting: "zero-copy-threshold-0",
            },
            _ => Self::default(),
        }
    }
}

#[cfg(feature = "zenoh")]
const ZENOH_VERSION: &str = swarm::transport::zenoh_pubsub::ZENOH_VERSION;
#[cfg(not(feature = "zenoh"))]
const ZENOH_VERSION: &str = "";
#[cfg(feature = "dds")]
const CYCLONEDDS_VERSION: &str = swarm::transport::dds::CYCLONEDDS_VERSION;
#[cfg(not(feature = "dds"))]
const CYCLONEDDS_VERSION: &str = "";
