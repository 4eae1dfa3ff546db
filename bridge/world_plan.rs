//! What both threads of `bridge world` read ([`crate::world_side`]): the run's fixed facts
//! (its id, the config's fingerprint, the remote hosts and their robots), and why the world
//! side ended.

use swarm::config::model::placement;
use swarm::config::model::placement::Placement;
use swarm::config::model::Scenario;

/// A remote robot: its id, its index in the world's order, and its host (index into the
/// placement's remote hosts).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Remote {
    /// The robot's id.
    pub(crate) id: u32,
    /// Its index in the world's order of robots (its world-wake event id).
    pub(crate) index: usize,
    /// Its host: an index into [`Plan::hosts`].
    pub(crate) host: usize,
}

/// The world side's fixed facts.
pub(crate) struct Plan {
    /// This run's id, sent in the world's heartbeat.
    pub(crate) run: u64,
    /// Fingerprint of the config file, which every host must share.
    pub(crate) config: u64,
    /// The scenario's name, in every Zenoh key.
    pub(crate) name: String,
    /// The remote hosts, in the placement's order.
    pub(crate) hosts: Vec<placement::Host>,
    /// The robots placed on them.
    pub(crate) robots: Vec<Remote>,
}

impl Plan {
    /// The remote hosts and robots of `placement`, with a fresh run id.
    pub(crate) fn new(scn: &Scenario, placement: &Placement, config: u64) -> Self {
        let hosts: Vec<placement::Host> = placement.remote_hosts().cloned().collect();
        let robots = scn
            .robots
            .iter()
            .enumerate()
            .filter_map(|(index, r)| {
                let host = hosts.iter().position(|h| h.robots.contains(&r.id))?;
                Some(Remote {
                    id: r.id,
                    index,
                    host,
                })
            })
            .collect();
        Self {
            run: run_id(),
            config,
            name: scn.name.clone(),
            hosts,
            robots,
        }
    }
}

/// A run id no earlier run used: time and pid.
fn run_id() -> u64 {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or_default();
    (nanos ^ ((std::process::id() as u64) << 40)).max(1)
}

/// Why the world side ended.
pub enum End {
    /// Asked to stop (the run is over).
    Stopped,
    /// A host stayed silent past its timeout, or lost its agents.
    HostFailed(String),
}
