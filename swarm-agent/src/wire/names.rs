//! Every name the processes of a run find each other by: iceoryx2 service names (inside the
//! run's own prefix and root), the Unix-socket transport's paths (inside the run's root), and
//! the Zenoh keys of a run split over machines.

use std::path::{Path, PathBuf};

/// Service names of one run; all live inside the run's own iceoryx2 prefix and root.
pub mod service {
    /// Agent `id`'s observations, published by the world.
    pub(crate) fn observation(id: u32) -> String {
        format!("swarm/agent/{id}/obs")
    }
    /// Agent `id`'s commands, published by that agent alone.
    pub(crate) fn command(id: u32) -> String {
        format!("swarm/agent/{id}/cmd")
    }
    /// Agent `id`'s latest command on the futex path, written by that agent alone.
    pub(crate) fn command_board(id: u32) -> String {
        format!("swarm/agent/{id}/cmd-board")
    }
    /// Agent `id`'s latest observation on the futex path, written by the world alone while
    /// that agent reads it.
    pub(crate) fn observation_board(id: u32) -> String {
        format!("swarm/agent/{id}/obs-board")
    }
    /// Wakes agent `id` when its observation is ready.
    pub fn agent_wake(id: u32) -> String {
        format!("swarm/agent/{id}/wake")
    }
    /// Wakes the world when a command is ready.
    pub const WORLD_WAKE: &str = "swarm/world/wake";
    /// The world's full state, every tick.
    pub(crate) const STATE: &str = "swarm/world/state";
    /// Wakes the state's readers when a state sample is ready.
    pub const STATE_WAKE: &str = "swarm/world/state-wake";
}

/// iceoryx2 node names of a run's processes: the supervisor removes a crashed agent's node
/// by the name the agent created it with.
pub mod node {
    /// The world's node.
    pub const WORLD: &str = "world";
    /// The supervisor's node.
    pub const SUPERVISOR: &str = "supervisor";
    /// Agent `id`'s node (a robot's id as in the config).
    pub fn agent(id: u32) -> String {
        format!("agent-{id}")
    }
}

/// Socket directory of a run using Unix datagram sockets (inside the run's iceoryx2 root, so
/// the supervisor's clean-up removes it too).
pub fn uds_dir(root: &Path) -> PathBuf {
    root.join("uds")
}

/// The world's socket.
pub fn uds_world(root: &Path) -> PathBuf {
    uds_dir(root).join("world")
}

/// Agent `index`'s socket.
pub fn uds_agent(root: &Path, index: usize) -> PathBuf {
    uds_dir(root).join(format!("a{index}"))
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

/// A choice with one name on every command line and in every agent's environment
/// (`SWARM_TRANSPORT=iceoryx2-events`, `SWARM_WAIT=adaptive`, `SWARM_LAW=formation`): the
/// names are part of the contract between the supervisor and any agent program, so they are
/// spelled here once, without a command-line parser. With the `clap` feature the same enums
/// also derive `clap::ValueEnum`, and a test holds clap's names to these.
pub trait Named: Copy + 'static {
    /// Every value, in the order `--help` lists them.
    const ALL: &'static [Self];
    /// The value's name.
    fn name(self) -> &'static str;
    /// The value named `name` (exact spelling), if any.
    fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|v| v.name() == name)
    }
}
