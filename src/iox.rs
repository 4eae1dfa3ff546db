//! iceoryx2 setup shared by the three binaries: the run's own namespace, nodes, and every
//! service with the limits the world creates it with.
//!
//! The world creates all services with their final limits before any agent starts (the
//! creator's limits are fixed; an opener cannot raise them). Agents and the supervisor only
//! open. `max_publishers = 1` on each command service means nobody else can publish commands
//! as robot i once its agent holds the publisher.

use std::path::{Path as StdPath, PathBuf};
use std::time::Duration;

use anyhow::{anyhow, bail, Context, Result};
use iceoryx2::node::NodeView;
use iceoryx2::port::backpressure_strategy::BackpressureStrategy;
use iceoryx2::port::listener::Listener;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::{event, publish_subscribe};

use crate::wire::{service, Command, Neighbour, ObservationHeader, RobotState, StateHeader};

/// The port factory of an agent's observation service.
pub type ObservationService =
    publish_subscribe::PortFactory<ipc::Service, [Neighbour], ObservationHeader>;
/// The port factory of an agent's command service.
pub type CommandService = publish_subscribe::PortFactory<ipc::Service, Command, ()>;
/// The port factory of the world state service.
pub type StateService = publish_subscribe::PortFactory<ipc::Service, [RobotState], StateHeader>;
/// The port factory of an event service.
pub type EventService = event::PortFactory<ipc::Service>;

/// Samples the state service buffers for each reader: the world runs at most this far ahead
/// of the supervisor, then waits (states are never dropped).
pub const STATE_BUFFER: usize = 512;

/// Longest root + prefix: a listener's socket path adds ~35 bytes and must stay under 108.
pub const MAX_NAMESPACE_LEN: usize = 60;

/// A run's private iceoryx2 namespace: its own file prefix in `/dev/shm` and its own root
/// directory, so that concurrent runs and tests never see each other.
#[derive(Debug, Clone, PartialEq, Eq, clap::Args)]
pub struct Namespace {
    /// iceoryx2 file prefix of the run (letters, digits, `_`).
    #[arg(long = "iox-prefix")]
    pub prefix: String,
    /// iceoryx2 root directory of the run.
    #[arg(long = "iox-root")]
    pub root: PathBuf,
}

impl Namespace {
    /// A namespace no other run on this machine uses: pid and time in the name.
    ///
    /// Kept short on purpose: each event listener is a Unix socket under the root named with
    /// the prefix, and socket paths are limited to 108 bytes (see [`MAX_NAMESPACE_LEN`]).
    pub fn unique() -> Self {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos() as u64)
            .unwrap_or_default();
        let id = format!("{:x}{:x}", std::process::id(), nanos & 0x00ff_ffff_ffff);
        Self {
            prefix: format!("sw_{id}_"),
            root: runtime_dir().join(format!("sw_{id}")),
        }
    }

    /// The iceoryx2 config for this namespace, built in code (no config file is read).
    pub fn config(&self) -> Result<Config> {
        let len = self.prefix.len() + self.root.as_os_str().len() + 1;
        if len > MAX_NAMESPACE_LEN {
            bail!(
                "iceoryx2 root {:?} plus prefix {:?} is {len} bytes; at most {MAX_NAMESPACE_LEN} fit in a Unix socket path",
                self.root,
                self.prefix
            );
        }
        if self.prefix.is_empty()
            || !self
                .prefix
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_')
        {
            bail!(
                "iceoryx2 prefix {:?} must be non-empty letters, digits and `_`",
                self.prefix
            );
        }
        let mut cfg = Config::default();
        cfg.global.prefix = FileName::new(self.prefix.as_bytes())
            .map_err(|e| anyhow!("iceoryx2 prefix {:?}: {e:?}", self.prefix))?;
        let mut root = self.root.to_string_lossy().into_owned();
        if !root.ends_with('/') {
            root.push('/');
        }
        let path =
            Path::new(root.as_bytes()).map_err(|e| anyhow!("iceoryx2 root {root:?}: {e:?}"))?;
        cfg.global.set_root_path(&path);
        // Every node creation, destruction and service open would otherwise scan all nodes
        // of the namespace for dead ones: O(N) each, O(N²) for a swarm starting up (12.6 s to
        // connect 256 agents, measured). The supervisor cleans up dead nodes itself.
        cfg.global.node.cleanup_dead_nodes_on_creation = false;
        cfg.global.node.cleanup_dead_nodes_on_destruction = false;
        cfg.global.service.cleanup_dead_nodes_on_open = false;
        Ok(cfg)
    }

    /// The command-line arguments that hand this namespace to a child process.
    pub fn to_args(&self) -> Vec<String> {
        vec![
            "--iox-prefix".into(),
            self.prefix.clone(),
            "--iox-root".into(),
            self.root.display().to_string(),
        ]
    }

    /// Files of this namespace in `/dev/shm`.
    pub fn shm_files(&self) -> Vec<PathBuf> {
        files_with_prefix(StdPath::new("/dev/shm"), &self.prefix)
    }
}

/// Where run roots go: `/dev/shm` (tmpfs) when it exists, else the temp dir.
///
/// iceoryx2 fsyncs every static service file it writes under the root; on a disk-backed
/// `/tmp` that made creating a 256-agent run's ~770 services take seconds (303 fsyncs for
/// 16 agents, measured with strace). On tmpfs an fsync is free.
pub fn runtime_dir() -> PathBuf {
    let shm = PathBuf::from("/dev/shm");
    if shm.is_dir() {
        shm
    } else {
        std::env::temp_dir()
    }
}

/// Entries of `dir` whose name starts with `prefix`.
pub fn files_with_prefix(dir: &StdPath, prefix: &str) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    entries
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with(prefix))
        .map(|e| e.path())
        .collect()
}

/// Lets only iceoryx2's errors through (its log goes to `tracing`): a normal run prints nothing.
pub fn quiet_iceoryx2_log() {
    set_log_level(LogLevel::Error);
}

/// A node named `name` inside `ns`.
pub fn node(ns: &Namespace, name: &str) -> Result<Node<ipc::Service>> {
    let cfg = ns.config()?;
    let node_name = NodeName::new(name).map_err(|e| anyhow!("node name {name:?}: {e:?}"))?;
    let node = NodeBuilder::new()
        .name(&node_name)
        .config(&cfg)
        .create::<ipc::Service>()
        .map_err(|e| {
            anyhow!(
                "cannot create iceoryx2 node {name:?} in {}: {e:?}",
                ns.prefix
            )
        })?;
    // iceoryx2 installs its SIGINT/SIGTERM handlers on the first wait: do it now, so that a
    // signal during setup is a termination request and not the default kill.
    let _ = node.wait(Duration::ZERO);
    Ok(node)
}

fn name(s: &str) -> Result<ServiceName> {
    ServiceName::new(s).map_err(|e| anyhow!("service name {s:?}: {e:?}"))
}

/// Creates (world) agent `id`'s observation service for up to `max_entries` entries.
pub fn create_observation(node: &Node<ipc::Service>, id: u32) -> Result<ObservationService> {
    let n = service::observation(id);
    node.service_builder(&name(&n)?)
        .publish_subscribe::<[Neighbour]>()
        .user_header::<ObservationHeader>()
        .max_publishers(1)
        .max_subscribers(2)
        .max_nodes(4)
        .subscriber_max_buffer_size(2)
        .history_size(0)
        .create()
        .map_err(|e| anyhow!("create {n}: {e:?}"))
}

/// Opens (agent) agent `id`'s observation service.
pub fn open_observation(node: &Node<ipc::Service>, id: u32) -> Result<ObservationService> {
    let n = service::observation(id);
    node.service_builder(&name(&n)?)
        .publish_subscribe::<[Neighbour]>()
        .user_header::<ObservationHeader>()
        .open()
        .map_err(|e| anyhow!("open {n}: {e:?}"))
}

/// Creates (world) agent `id`'s command service: one publisher, one subscriber.
pub fn create_command(node: &Node<ipc::Service>, id: u32) -> Result<CommandService> {
    let n = service::command(id);
    node.service_builder(&name(&n)?)
        .publish_subscribe::<Command>()
        .max_publishers(1)
        .max_subscribers(1)
        .max_nodes(4)
        .subscriber_max_buffer_size(4)
        .history_size(0)
        .create()
        .map_err(|e| anyhow!("create {n}: {e:?}"))
}

/// Opens (agent) agent `id`'s command service.
pub fn open_command(node: &Node<ipc::Service>, id: u32) -> Result<CommandService> {
    let n = service::command(id);
    node.service_builder(&name(&n)?)
        .publish_subscribe::<Command>()
        .open()
        .map_err(|e| anyhow!("open {n}: {e:?}"))
}

/// Creates (world) the event service that wakes agent `id`.
pub fn create_agent_wake(node: &Node<ipc::Service>, id: u32) -> Result<EventService> {
    let n = service::agent_wake(id);
    node.service_builder(&name(&n)?)
        .event()
        .max_notifiers(1)
        .max_listeners(1)
        .max_nodes(4)
        // Every drain scans the event-id bit set: keep it to the one id used (default 255,
        // which made the agents' drains their largest user-space cost under perf).
        .event_id_max_value(1)
        .create()
        .map_err(|e| anyhow!("create {n}: {e:?}"))
}

/// Opens an event service by name.
pub fn open_event(node: &Node<ipc::Service>, n: &str) -> Result<EventService> {
    node.service_builder(&name(n)?)
        .event()
        .open()
        .map_err(|e| anyhow!("open {n}: {e:?}"))
}

/// Creates (world) the event that wakes it; agents notify with their robot index as event id.
pub fn create_world_wake(node: &Node<ipc::Service>, robots: usize) -> Result<EventService> {
    node.service_builder(&name(service::WORLD_WAKE)?)
        .event()
        .max_notifiers(robots + 2)
        .max_listeners(1)
        .max_nodes(robots + 4)
        .event_id_max_value(robots.max(1))
        .create()
        .map_err(|e| anyhow!("create {}: {e:?}", service::WORLD_WAKE))
}

/// Creates (world) the state service; created last, so that it existing means the world is ready.
pub fn create_state(node: &Node<ipc::Service>) -> Result<(StateService, EventService)> {
    let wake = node
        .service_builder(&name(service::STATE_WAKE)?)
        .event()
        .max_notifiers(1)
        .max_listeners(4)
        .max_nodes(8)
        .event_id_max_value(1)
        .create()
        .map_err(|e| anyhow!("create {}: {e:?}", service::STATE_WAKE))?;
    let state = node
        .service_builder(&name(service::STATE)?)
        .publish_subscribe::<[RobotState]>()
        .user_header::<StateHeader>()
        .max_publishers(1)
        .max_subscribers(4)
        .max_nodes(8)
        .subscriber_max_buffer_size(STATE_BUFFER)
        .enable_safe_overflow(false)
        .history_size(0)
        .create()
        .map_err(|e| anyhow!("create {}: {e:?}", service::STATE))?;
    Ok((state, wake))
}

/// Opens (supervisor, tools) the state service.
pub fn open_state(node: &Node<ipc::Service>) -> Result<StateService> {
    node.service_builder(&name(service::STATE)?)
        .publish_subscribe::<[RobotState]>()
        .user_header::<StateHeader>()
        .open()
        .map_err(|e| anyhow!("open {}: {e:?}", service::STATE))
}

/// The state publisher's backpressure: wait for the reader rather than drop a state.
pub fn state_backpressure() -> BackpressureStrategy {
    BackpressureStrategy::RetryUntilDelivered
}

/// Removes the leftovers of this namespace's dead nodes, then every file of the namespace
/// (call only when no process of the run is alive).
pub fn remove_namespace(ns: &Namespace) -> Result<()> {
    let cfg = ns.config()?;
    let _ = Node::<ipc::Service>::list(&cfg, |state| {
        if let NodeState::Dead(view) = state {
            let _ = view.try_remove_stale_resources();
        }
        CallbackProgression::Continue
    });
    for file in ns.shm_files() {
        std::fs::remove_file(&file).with_context(|| format!("remove {}", file.display()))?;
    }
    if ns.root.exists() {
        std::fs::remove_dir_all(&ns.root)
            .with_context(|| format!("remove {}", ns.root.display()))?;
    }
    Ok(())
}

/// Takes every pending notification of `listener`, handing each event id to `on_event`, and
/// returns how many there were.
///
/// Call this before every blocking wait, not only when a WaitSet fires. iceoryx2 0.10's
/// event keeps a "notified" flag beside its socket: when a notifier fires while the listener
/// is draining, the flag can stay set with the socket empty, and every later notifier then
/// skips the socket write — the WaitSet never wakes again. A `try_wait` resets the flag; so
/// we repeat it until a call finds nothing, after which any new notification does reach
/// the socket. See docs/DESIGN.md ("Lost wake-ups").
pub fn drain_notifications(
    listener: &Listener<ipc::Service>,
    mut on_event: impl FnMut(usize),
) -> Result<u64> {
    let mut total = 0;
    loop {
        let mut found = 0u64;
        listener
            .try_wait(|activation| {
                found += 1;
                on_event(activation.id.as_value());
            })
            .map_err(|e| anyhow!("drain notifications: {e:?}"))?;
        if found == 0 {
            return Ok(total);
        }
        total += found;
    }
}

/// What became of a dead process's iceoryx2 node.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DeadNodeCleanup {
    /// iceoryx2 listed a node of that name as dead.
    pub found_dead: bool,
    /// Its stale resources (ports in every service's dynamic config, its samples, its
    /// files) were removed, so a successor can take the same ports.
    pub removed: bool,
}

/// Finds the dead nodes named `name` in `ns` and removes their stale resources.
///
/// Our iceoryx2 config turns the automatic dead-node scans off (see [`Namespace::config`]),
/// so this is how a crashed agent's single-publisher command port is freed for its restart.
pub fn remove_dead_node(ns: &Namespace, name: &str) -> Result<DeadNodeCleanup> {
    let cfg = ns.config()?;
    let mut result = DeadNodeCleanup::default();
    let mut failure = None;
    Node::<ipc::Service>::list(&cfg, |state| {
        if let NodeState::Dead(view) = state {
            let named = view
                .details()
                .as_ref()
                .is_some_and(|d| d.name().as_str() == name);
            if named {
                result.found_dead = true;
                match view.try_remove_stale_resources() {
                    Ok(()) => result.removed = true,
                    Err(e) => failure = Some(format!("{e:?}")),
                }
            }
        }
        CallbackProgression::Continue
    })
    .map_err(|e| anyhow!("list the nodes of {}: {e:?}", ns.prefix))?;
    if let Some(e) = failure {
        tracing::warn!(node = name, error = %e, "could not remove a dead node's resources");
    }
    Ok(result)
}
