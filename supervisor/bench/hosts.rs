//! `supervisor bench --transport zenoh`: the bench's workloads with every robot on a
//! second "host" — a `bridge serve` daemon in a namespace of its own on this machine — so
//! that each observation and command crosses Zenoh over loopback TCP between two bridges,
//! and iceoryx2 on each side. The cross-host tick is measured by the world like any other.

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, Result};
use swarm::config::model::Scenario;
use swarm::transport::link::Transport;
use swarm::transport::namespace::Namespace;

use swarm::ops::children::{sibling_binary, stop_all, RunChild};

/// What carries the control loop in a bench case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BenchTransport {
    /// The machine's floor: N minimal processes woken by one futex broadcast per tick,
    /// answering through a shared countdown (the `floor` binary); no payload, no sensing.
    Limit,
    /// iceoryx2 shared memory (one host), woken through the run's futex words.
    Iceoryx2,
    /// iceoryx2 shared memory woken by one iceoryx2 event per agent and command (the
    /// earlier wake path, for the A/B).
    #[value(name = "iceoryx2-events")]
    #[serde(rename = "iceoryx2-events")]
    Iceoryx2Events,
    /// Unix datagram sockets (one host).
    Uds,
    /// Two hosts: iceoryx2 on each, Zenoh (loopback TCP) between the bridges.
    Zenoh,
    /// Peer runtime: Zenoh pub/sub between the world and each agent directly, Zenoh's
    /// defaults (needs the `zenoh` feature).
    #[value(name = "zenoh-pubsub")]
    #[serde(rename = "zenoh-pubsub")]
    ZenohPubsub,
    /// Peer runtime: Zenoh pub/sub with express messages (no batching), Zenoh's documented
    /// low-latency setting (needs the `zenoh` feature).
    #[value(name = "zenoh-pubsub-express")]
    #[serde(rename = "zenoh-pubsub-express")]
    ZenohPubsubExpress,
    /// Peer runtime: Zenoh pub/sub with every message in a Zenoh shared-memory buffer
    /// (needs the `zenoh-shm` feature).
    #[value(name = "zenoh-pubsub-shm")]
    #[serde(rename = "zenoh-pubsub-shm")]
    ZenohPubsubShm,
    /// Peer runtime: dora-rs Rust nodes under `dora run`, dora's defaults (needs the
    /// `swarm-dora` binaries and the dora CLI: the bench says how when they are missing).
    Dora,
    /// Peer runtime: dora-rs with its shared-memory threshold at 0 bytes, every message
    /// through shared memory: dora's documented setting for small messages.
    #[value(name = "dora-shm")]
    #[serde(rename = "dora-shm")]
    DoraShm,
    /// Peer runtime: Cyclone DDS, reliable, keyed topics, Cyclone's defaults (needs the
    /// `dds` feature).
    Dds,
    /// Peer runtime: Cyclone DDS with its loopback-only unicast configuration, its
    /// documented setting for one machine (needs the `dds` feature).
    #[value(name = "dds-lowlatency")]
    #[serde(rename = "dds-lowlatency")]
    DdsLowlatency,
}

impl BenchTransport {
    /// The transport world and agents use on their own host.
    pub fn local(self) -> Transport {
        match self {
            Self::Uds => Transport::Uds,
            Self::Iceoryx2 | Self::Limit => Transport::Iceoryx2,
            // The bridges speak the event path.
            Self::Iceoryx2Events | Self::Zenoh => Transport::Iceoryx2Events,
            Self::ZenohPubsub => Transport::ZenohPubsub,
            Self::ZenohPubsubExpress => Transport::ZenohPubsubExpress,
            Self::ZenohPubsubShm => Transport::ZenohPubsubShm,
            Self::Dds => Transport::Dds,
            Self::DdsLowlatency => Transport::DdsLowlatency,
            Self::Dora => Transport::Dora,
            Self::DoraShm => Transport::DoraShm,
        }
    }

    /// The name in tables and file names.
    pub fn label(self) -> &'static str {
        match self {
            Self::Limit => "limit",
            Self::Iceoryx2 => "iceoryx2",
            Self::Iceoryx2Events => "iceoryx2-events",
            Self::Uds => "uds",
            Self::Zenoh => "zenoh",
            Self::ZenohPubsub => "zenoh-pubsub",
            Self::ZenohPubsubExpress => "zenoh-pubsub-express",
            Self::ZenohPubsubShm => "zenoh-pubsub-shm",
            Self::Dora => "dora",
            Self::DoraShm => "dora-shm",
            Self::Dds => "dds",
            Self::DdsLowlatency => "dds-lowlatency",
        }
    }
}

/// A free TCP port on 127.0.0.1 (bound, read, released).
fn free_port() -> Result<u16> {
    Ok(std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .context("find a free loopback port")?
        .port())
}

/// `config` with a `[hosts]` table putting the world alone on host `a` and every robot
/// on host `b`, both on free loopback ports with plain links (`insecure = true`: loopback,
/// and the bench measures the transport, not TLS): written beside it as `<stem>-zenoh.toml`.
pub fn split(config: &Path, scn: &Scenario) -> Result<(Scenario, PathBuf)> {
    let (a, mut b) = (free_port()?, free_port()?);
    while b == a {
        b = free_port()?;
    }
    let ids: Vec<String> = scn.robots.iter().map(|r| r.id.to_string()).collect();
    let text = swarm::config::load::read(config)?
        + &format!(
            "[hosts.a]\nendpoint = \"tcp/127.0.0.1:{a}\"\nworld = true\ninsecure = true\n[hosts.b]\nendpoint = \"tcp/127.0.0.1:{b}\"\nrobots = [{}]\ninsecure = true\n",
            ids.join(", ")
        );
    let stem = config
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let path = config.with_file_name(format!("{stem}-zenoh.toml"));
    std::fs::write(&path, text)?;
    Ok((Scenario::load(&path)?, path))
}

/// Host b's daemon for one case, stopped (and its namespace removed) on drop.
pub struct Daemon {
    children: Vec<RunChild>,
}

impl Daemon {
    /// Starts `bridge serve --once` for host b of `config`, in a namespace derived from the
    /// case's, with its agents' logs in `dir`.
    pub fn start(config: &Path, ns: &Namespace, dir: &Path) -> Result<Self> {
        let logs = dir.join("host-b");
        std::fs::create_dir_all(&logs)?;
        let mut args = vec![
            "serve".to_string(),
            "--config".into(),
            config.display().to_string(),
            "--host".into(),
            "b".into(),
            "--once".into(),
            "--logs".into(),
            logs.display().to_string(),
        ];
        // Not `<prefix>…`: the case's own clean-up removes every file starting with its
        // prefix, and would take the live daemon's with it.
        args.extend(
            Namespace {
                prefix: format!("{}h_", ns.prefix.trim_end_matches('_')),
                root: PathBuf::from(format!("{}h", ns.root.display())),
            }
            .to_args(),
        );
        let child = RunChild::spawn(
            "bridge serve".into(),
            &sibling_binary("bridge")?,
            &args,
            logs.join("bridge.log"),
            None,
        )?;
        Ok(Self {
            children: vec![child],
        })
    }
}

impl Drop for Daemon {
    fn drop(&mut self) {
        stop_all(&mut self.children, Duration::from_secs(5));
    }
}
