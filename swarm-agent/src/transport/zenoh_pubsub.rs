//! The Zenoh pub/sub peer transport (`--transport zenoh-pubsub`): what a user would run a
//! swarm over instead of iceoryx2 if they took Zenoh (the transport of ROS 2's rmw_zenoh),
//! carrying exactly the same observations and commands so that the benchmark compares
//! runtimes and nothing else.
//!
//! One peer session per process, explicit loopback TCP endpoints and no scouting: the world
//! listens on a free port of 127.0.0.1 and writes its endpoint to a file in the run's root
//! ([`endpoint_file`]); each agent connects to that endpoint only. Robot K's
//! observations go out on `swarm/<prefix>/obs/K` and its commands come back on
//! `swarm/<prefix>/cmd/K` (one key per robot), framed as the Unix-socket transport's
//! datagrams ([`crate::wire::uds`]). Every message is sent reliably with blocking congestion
//! control: lockstep must never lose one (Zenoh's default for a publisher drops under
//! congestion). [`Setting`] picks Zenoh's defaults, express messages (Zenoh's documented
//! low-latency setting) or Zenoh's shared memory (the `zenoh-shm` feature).

use std::path::PathBuf;
use std::time::{Duration, Instant};

use zenoh::qos::CongestionControl;
use zenoh::{Session, Wait};

use crate::transport::link::Transport;
use crate::transport::namespace::Namespace;

/// The Zenoh release this build links (checked against Cargo.lock by a test): the
/// benchmark's rows carry it.
pub const ZENOH_VERSION: &str = "1.10.2";

/// Longest single wait in this transport's loops, so that a termination request is seen
/// promptly.
pub const SLICE: Duration = Duration::from_millis(20);

/// The file in which the world publishes its endpoint (`tcp/127.0.0.1:PORT`) for the
/// agents: written whole (renamed into place) once its publishers and subscriber exist.
/// Directly in the run's root and named with its prefix, so that it is one of the
/// namespace's own files (removed with them, by the run and by `supervisor clean`).
pub fn endpoint_file(ns: &Namespace) -> PathBuf {
    ns.root.join(format!("{}zenoh-pubsub.endpoint", ns.prefix))
}

/// Robot index `i`'s observation key.
pub fn observation_key(prefix: &str, i: usize) -> String {
    format!("swarm/{prefix}/obs/{i}")
}

/// Robot index `i`'s command key.
pub fn command_key(prefix: &str, i: usize) -> String {
    format!("swarm/{prefix}/cmd/{i}")
}

/// Every robot's command key, for the world's one subscriber.
pub fn all_commands(prefix: &str) -> String {
    format!("swarm/{prefix}/cmd/*")
}

/// A subscriber whose samples wait in Zenoh's bounded channel (when its reader falls behind,
/// Zenoh's receive blocks, pushing back to the sender, rather than dropping).
pub type SampleSubscriber =
    zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>;

/// Which Zenoh setting the processes of a run use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Setting {
    /// Zenoh's defaults (messages batched), shared memory off.
    Defaults,
    /// Every message sent express (at once, not batched): Zenoh's documented low-latency
    /// setting, shared memory off.
    Express,
    /// Every message written into a Zenoh shared-memory buffer ([`crate::transport::zenoh_shm`],
    /// the `zenoh-shm` feature) and sent over a session with shared memory on; not express.
    SharedMemory,
}

impl Setting {
    /// The setting of `transport` (a Zenoh pub/sub one).
    pub fn of(transport: Transport) -> Self {
        match transport {
            Transport::ZenohPubsubExpress => Self::Express,
            Transport::ZenohPubsubShm => Self::SharedMemory,
            _ => Self::Defaults,
        }
    }

    /// Whether publishers send each message at once.
    pub fn express(self) -> bool {
        self == Self::Express
    }
}

/// Opens a peer session that listens on `listen` and connects to `connect`, with multicast
/// and gossip scouting off (it talks to exactly the endpoints given) and Zenoh's shared
/// memory on only for [`Setting::SharedMemory`] (a build with the `zenoh-shm` feature would
/// otherwise announce it in every setting).
pub fn open(listen: &[String], connect: &[String], setting: Setting) -> Result<Session, String> {
    let mut config = zenoh::Config::default();
    let json = |v: &[String]| serde_json::to_string(v).expect("strings serialise");
    let shm = setting == Setting::SharedMemory;
    for (key, value) in [
        ("mode", "\"peer\"".to_string()),
        ("listen/endpoints", json(listen)),
        ("connect/endpoints", json(connect)),
        ("scouting/multicast/enabled", "false".into()),
        ("scouting/gossip/enabled", "false".into()),
        ("transport/shared_memory/enabled", shm.to_string()),
    ] {
        config
            .insert_json5(key, &value)
            .map_err(|e| format!("zenoh config {key} = {value}: {e}"))?;
    }
    zenoh::open(config).wait().map_err(|e| {
        format!("open the zenoh session (listen {listen:?}, connect {connect:?}): {e}")
    })
}

/// A reliable publisher on `key` that blocks rather than drops under congestion, express
/// (each message sent at once, not batched) when `express` is set.
pub fn publisher(
    session: &Session,
    key: String,
    express: bool,
) -> Result<zenoh::pubsub::Publisher<'static>, String> {
    session
        .declare_publisher(key.clone())
        .congestion_control(CongestionControl::Block)
        .express(express)
        .wait()
        .map_err(|e| format!("declare zenoh publisher {key}: {e}"))
}

/// A subscriber on `key`.
pub fn subscriber(session: &Session, key: String) -> Result<SampleSubscriber, String> {
    session
        .declare_subscriber(key.clone())
        .wait()
        .map_err(|e| format!("declare zenoh subscriber {key}: {e}"))
}

/// Whether a subscriber on `publisher`'s key is known to its session (a message put before
/// that would reach no one).
pub fn matched(publisher: &zenoh::pubsub::Publisher<'static>) -> bool {
    publisher
        .matching_status()
        .wait()
        .map(|s| s.matching())
        .unwrap_or(false)
}

/// Waits until `publisher` has a subscriber, for at most `patience`; false when the time
/// ran out or `stop()` said to stop first.
pub fn await_match(
    publisher: &zenoh::pubsub::Publisher<'static>,
    patience: Duration,
    stop: &dyn Fn() -> bool,
) -> bool {
    let deadline = Instant::now() + patience;
    while !matched(publisher) {
        if stop() || Instant::now() >= deadline {
            return false;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    true
}

/// How a process puts its messages: copied into Zenoh's own buffers, or (for
/// [`Setting::SharedMemory`]) written into buffers of the process's shared-memory segment.
pub struct Outbox {
    #[cfg(feature = "zenoh-shm")]
    shm: Option<crate::transport::zenoh_shm::ShmPool>,
}

impl Outbox {
    /// The outbox of a process of `setting` whose messages in flight at once take at most
    /// `segment` bytes (the size of its shared-memory segment; unused in other settings).
    pub fn new(setting: Setting, segment: usize) -> Result<Self, String> {
        match setting {
            #[cfg(feature = "zenoh-shm")]
            Setting::SharedMemory => Ok(Self {
                shm: Some(crate::transport::zenoh_shm::ShmPool::new(segment)?),
            }),
            #[cfg(not(feature = "zenoh-shm"))]
            Setting::SharedMemory => {
                let _ = segment;
                Err(Transport::ZenohPubsubShm.missing().unwrap_or_default())
            }
            Setting::Defaults | Setting::Express => Ok(Self {
                #[cfg(feature = "zenoh-shm")]
                shm: None,
            }),
        }
    }

    /// Puts `bytes` on `publisher`'s key.
    pub fn put(
        &self,
        publisher: &zenoh::pubsub::Publisher<'static>,
        bytes: &[u8],
    ) -> Result<(), String> {
        #[cfg(feature = "zenoh-shm")]
        if let Some(shm) = &self.shm {
            return shm.put(publisher, bytes);
        }
        publisher
            .put(bytes)
            .wait()
            .map_err(|e| format!("zenoh put on {}: {e}", publisher.key_expr()))
    }
}

/// Writes `endpoint` to the namespace's [`endpoint_file`] (a temporary file renamed into place,
/// so an agent never reads half of it).
pub fn publish_endpoint(ns: &Namespace, endpoint: &str) -> std::io::Result<()> {
    let path = endpoint_file(ns);
    std::fs::create_dir_all(&ns.root)?;
    let partial = ns
        .root
        .join(format!("{}zenoh-pubsub.endpoint.partial", ns.prefix));
    std::fs::write(&partial, endpoint)?;
    std::fs::rename(&partial, &path)
}

/// Reads the world's endpoint from the namespace's [`endpoint_file`], looking again every few milliseconds for
/// at most `patience` (the supervisor starts agents while the world is still setting up);
/// `Ok(None)` when `stop()` said to stop first.
pub fn await_endpoint(
    ns: &Namespace,
    patience: Duration,
    stop: &dyn Fn() -> bool,
) -> Result<Option<String>, String> {
    let path = endpoint_file(ns);
    let deadline = Instant::now() + patience;
    loop {
        match std::fs::read_to_string(&path) {
            Ok(text) => return Ok(Some(text.trim().to_string())),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(format!("read {}: {e}", path.display())),
        }
        if stop() {
            return Ok(None);
        }
        if Instant::now() >= deadline {
            return Err(format!(
                "the world's zenoh endpoint {} did not appear within {patience:?}",
                path.display()
            ));
        }
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// A free TCP port on 127.0.0.1 (bound, read, released) for the world's listener.
pub fn free_port() -> std::io::Result<u16> {
    Ok(std::net::TcpListener::bind("127.0.0.1:0")?
        .local_addr()?
        .port())
}

#[cfg(test)]
mod tests {
    /// The version the benchmark's rows name is the one the workspace's Cargo.lock builds.
    #[test]
    fn the_named_zenoh_version_is_the_locked_one() {
        let lock = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../Cargo.lock"))
            .expect("Cargo.lock");
        let entry = format!("name = \"zenoh\"\nversion = \"{}\"", super::ZENOH_VERSION);
        assert!(lock.contains(&entry), "Cargo.lock has no {entry:?}");
    }
}
