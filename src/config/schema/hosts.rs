//! The TOML schema of `[hosts]`: the machines of a run split over several, each with its
//! bridge's Zenoh endpoint and its robots. Meaning is checked in
//! [`crate::config::validate::hosts`].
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
//! Every host says how its links are secured: `tls = { ca, cert, key }` (PEM files, relative
//! to the config's directory; the endpoint is then `quic/…`: QUIC, TLS 1.3 with mutual
//! authentication), or `insecure = true` (plain `tcp/` or `udp/`, for loopback or a network
//! where every machine is trusted).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// `[hosts.<name>]`: one machine of the run.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct HostSection {
    /// Zenoh locator this host's bridge listens on, `quic/<address>:<port>` (with `tls`),
    /// `tcp/<address>:<port>` or `udp/<address>:<port>` (with `insecure`).
    pub(crate) endpoint: String,
    /// Ids of the robots whose agents run on this host.
    #[serde(default)]
    pub(crate) robots: Vec<u32>,
    /// Whether the supervisor and the world run on this host (exactly one host).
    #[serde(default)]
    pub(crate) world: bool,
    /// Seconds of silence from this host after which the run ends `failed` (default: 5).
    #[serde(default = "default_silence_timeout_s")]
    pub(crate) silence_timeout_s: f64,
    /// This host's TLS credentials: mutual authentication against the CA.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) tls: Option<TlsSection>,
    /// Plain, unauthenticated links, said explicitly (loopback, a trusted network).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub(crate) insecure: bool,
}

/// `[hosts.<name>.tls]`: PEM files, relative to the config's directory.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TlsSection {
    /// The certificate of the CA every host's certificate is signed by.
    pub(crate) ca: String,
    /// This host's certificate (its endpoint's address among its subject alternative names).
    pub(crate) cert: String,
    /// This host's private key (owner-only: refused if other users can read it).
    pub(crate) key: String,
}

fn default_silence_timeout_s() -> f64 {
    5.0
}

/// The `[hosts]` table as parsed: host name → host.
pub(crate) type HostsSection = BTreeMap<String, HostSection>;
