//! The bridge's Zenoh session: peer mode, explicit endpoints only (no multicast or gossip
//! scouting, so a bridge talks to exactly the hosts of its config), and frames sent reliably
//! with blocking congestion control (lockstep must never lose a message) and no batching.
//! With TLS credentials every link is QUIC (TLS 1.3) with mutual authentication: this host's
//! certificate is both its listener's and its connector's, and each side verifies the
//! other's against the CA (and, connecting, the server's name against its endpoint). Zenoh
//! reads QUIC's TLS settings from its `transport/link/tls` section.

use anyhow::{anyhow, Result};
use swarm::config::model::placement::Security;
use zenoh::qos::CongestionControl;
use zenoh::{Session, Wait};

/// Opens a peer session listening on `listen` and connecting to `connect` (retried in the
/// background until the peer is there, and again whenever the link drops), its links
/// secured as `security` says.
pub fn open(listen: &[String], connect: &[String], security: &Security) -> Result<Session> {
    let mut config = zenoh::Config::default();
    let json = |v: &[String]| serde_json::to_string(v).expect("strings serialise");
    let path = |p: &std::path::Path| {
        serde_json::to_string(&p.display().to_string()).expect("strings serialise")
    };
    let tls = match security {
        Security::Insecure => Vec::new(),
        Security::Tls(files) => vec![
            ("root_ca_certificate", path(&files.ca)),
            ("listen_certificate", path(&files.cert)),
            ("listen_private_key", path(&files.key)),
            ("connect_certificate", path(&files.cert)),
            ("connect_private_key", path(&files.key)),
            ("enable_mtls", "true".into()),
            ("verify_name_on_connect", "true".into()),
        ],
    };
    let tls = tls
        .into_iter()
        .map(|(key, value)| (format!("transport/link/tls/{key}"), value));
    for (key, value) in [
        ("mode", "\"peer\"".to_string()),
        ("listen/endpoints", json(listen)),
        ("connect/endpoints", json(connect)),
        ("scouting/multicast/enabled", "false".into()),
        ("scouting/gossip/enabled", "false".into()),
        // Bridges join machines: no Zenoh shared memory between them, even in a build whose
        // zenoh has it (the `zenoh-shm` feature).
        ("transport/shared_memory/enabled", "false".into()),
        // Retry a lost or absent peer quickly: a host that comes back is served again
        // within a fraction of a second, not the default's up to 4 s.
        (
            "connect/retry",
            r#"{"period_init_ms": 50, "period_max_ms": 500, "period_increase_factor": 2}"#.into(),
        ),
    ]
    .into_iter()
    .map(|(key, value)| (key.to_string(), value))
    .chain(tls)
    {
        config
            .insert_json5(&key, &value)
            .map_err(|e| anyhow!("zenoh config {key} = {value}: {e}"))?;
    }
    zenoh::open(config).wait().map_err(|e| {
        anyhow!("open the zenoh session (listen {listen:?}, connect {connect:?}): {e}")
    })
}

/// A publisher for the frames on `key`.
pub fn publisher(session: &Session, key: String) -> Result<zenoh::pubsub::Publisher<'static>> {
    session
        .declare_publisher(key.clone())
        .congestion_control(CongestionControl::Block)
        .express(true)
        .wait()
        .map_err(|e| anyhow!("declare zenoh publisher {key}: {e}"))
}

/// A subscriber whose frames wait in a bounded channel.
pub type FrameSubscriber =
    zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>;

/// A subscriber queuing the frames on `key` (a bounded channel: when the bridge falls
/// behind, Zenoh's receive blocks, pushing back to the sender, rather than dropping).
pub fn subscriber(session: &Session, key: String) -> Result<FrameSubscriber> {
    session
        .declare_subscriber(key.clone())
        .wait()
        .map_err(|e| anyhow!("declare zenoh subscriber {key}: {e}"))
}

/// Sends one frame.
pub fn send(publisher: &zenoh::pubsub::Publisher<'static>, frame: &[u8]) -> Result<()> {
    publisher
        .put(frame)
        .wait()
        .map_err(|e| anyhow!("zenoh put on {}: {e}", publisher.key_expr()))
}

/// Closes the session, waiting at most `limit`: zenoh's close waits out its own 10 s timeout
/// when a peer cannot be reached (a cut link), and zenoh 1.10 offers a shorter one only behind
/// its unstable features. The process ends right after, which ends a close still pending.
pub fn close(session: Session, limit: std::time::Duration) {
    let (done, closed) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = session.close().wait();
        let _ = done.send(());
    });
    if closed.recv_timeout(limit).is_err() {
        tracing::warn!(
            limit_ms = limit.as_millis() as u64,
            "zenoh session did not close in time (an unreachable peer); leaving it"
        );
    }
}
