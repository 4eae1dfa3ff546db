//! Where every robot runs, once `[hosts]` is validated: the machines of the run and which
//! of them runs the supervisor and the world.
//!
//! Without `[hosts]` a run is on one machine and no Zenoh is involved. With it, the robots
//! of the world's host run as usual and every other host's robots are served by that host's
//! bridge (`bridge serve`), connected over Zenoh.

use std::path::PathBuf;
use std::time::Duration;

/// A host's TLS files, resolved against the config's directory.
#[derive(Debug, Clone, PartialEq)]
pub struct TlsFiles {
    /// The CA's certificate, which every host's certificate must be signed by.
    pub ca: PathBuf,
    /// The host's certificate.
    pub cert: PathBuf,
    /// The host's private key.
    pub key: PathBuf,
}

/// How a host's links are secured.
#[derive(Debug, Clone, PartialEq)]
pub enum Security {
    /// Plain links, no authentication (`insecure = true`).
    Insecure,
    /// TLS with mutual authentication: each side verifies the other's certificate against
    /// the CA.
    Tls(TlsFiles),
}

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
    /// How its links are secured.
    pub security: Security,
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
