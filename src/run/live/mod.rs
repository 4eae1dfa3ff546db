//! The live view: a run's scene, poses and log served while it runs over the Foxglove
//! WebSocket protocol (`foxglove.websocket.v1`), so Foxglove (or any client of that
//! protocol) can watch a swarm move. The same JSON messages as `run.mcap`'s channels.
//!
//! A client never slows or stops the run: each client has a bounded queue, a publish that
//! finds it full drops the message for that client (counted), and the client's own thread
//! does the socket writes, with a write timeout.
//!
//! At the end ([`LiveServer::close`]) the server waits for its clients to leave, at most a
//! linger time, then closes each connection with status 1000 (normal closure) and a reason
//! that names the verdict.

mod client;
mod log;

use std::net::{SocketAddr, TcpListener};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{sync_channel, SyncSender, TrySendError};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

pub use log::LiveLog;

use crate::run::mcap::schemas;

/// The default address: loopback only, Foxglove's usual port.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8765";

/// Messages a client's queue holds before further ones are dropped for it.
const QUEUE: usize = 256;

/// How long [`LiveServer::close`] waits, after the linger, for each client's connection to
/// close (the close handshake of a client that still answers).
const CLOSE_WAIT: Duration = Duration::from_secs(3);

/// How long the server waits after the verdict for its clients to leave, unless told
/// (`--live-linger`).
pub const DEFAULT_LINGER: Duration = Duration::from_secs(60);

/// One advertised channel.
pub(crate) struct LiveChannel {
    pub(crate) id: u32,
    pub(crate) topic: &'static str,
    pub(crate) schema_name: &'static str,
    pub(crate) schema: String,
}

/// One message on its way to the clients.
pub(crate) struct Frame {
    pub(crate) channel: u32,
    pub(crate) log_time: u64,
    pub(crate) data: Vec<u8>,
}

/// What the server and its clients share.
pub(crate) struct Hub {
    pub(crate) channels: Vec<LiveChannel>,
    clients: Mutex<Vec<SyncSender<Arc<Frame>>>>,
    pub(crate) stop: AtomicBool,
    /// Why the server closes the connections (the close frame's reason).
    pub(crate) reason: Mutex<String>,
    connected: AtomicU64,
    /// Clients whose connection is open now.
    active: AtomicU64,
    sent: AtomicU64,
    dropped: AtomicU64,
}

impl Hub {
    /// Counts one frame written to a client's socket.
    pub(crate) fn sent_one(&self) {
        self.sent.fetch_add(1, Ordering::Relaxed);
    }
}

/// What the live view did, for the run's log.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LiveStats {
    /// Clients that connected.
    pub clients: u64,
    /// Messages written to clients.
    pub sent: u64,
    /// Messages dropped because a client's queue was full.
    pub dropped: u64,
}

/// What `--live` asks for: where to listen, and how long to wait after the verdict for
/// the clients to leave.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LiveOptions {
    /// The address to listen on.
    pub addr: String,
    /// The longest wait after the verdict ([`DEFAULT_LINGER`] unless `--live-linger`).
    pub linger: Duration,
}

/// A running live-view server.
pub struct LiveServer {
    addr: SocketAddr,
    hub: Arc<Hub>,
    accept: Option<JoinHandle<()>>,
}

/// Why the live view could not start.
#[derive(Debug, thiserror::Error)]
#[error("live view: listen on {addr}")]
pub struct LiveError {
    /// The address asked for.
    pub addr: String,
    /// What the OS said.
    #[source]
    pub source: std::io::Error,
}

impl LiveServer {
    /// Listens on `addr` and serves clients from a thread of its own.
    pub fn start(addr: &str) -> Result<Self, LiveError> {
        let error = |source| LiveError {
            addr: addr.to_string(),
            source,
        };
        let listener = TcpListener::bind(addr).map_err(error)?;
        listener.set_nonblocking(true).map_err(error)?;
        let local = listener.local_addr().map_err(error)?;
        let channel = |id, topic, schema_name, schema| LiveChannel {
            id,
            topic,
            schema_name,
            schema,
        };
        let hub = Arc::new(Hub {
            channels: vec![
                channel(1, "/scene", "foxglove.SceneUpdate", schemas::scene_update()),
                channel(
                    2,
                    "/poses",
                    "foxglove.PosesInFrame",
                    schemas::poses_in_frame(),
                ),
                channel(3, "/log", "foxglove.Log", schemas::log()),
            ],
            clients: Mutex::new(Vec::new()),
            stop: AtomicBool::new(false),
            reason: Mutex::new("the run ended".into()),
            connected: AtomicU64::new(0),
            active: AtomicU64::new(0),
            sent: AtomicU64::new(0),
            dropped: AtomicU64::new(0),
        });
        let shared = hub.clone();
        let accept = std::thread::Builder::new()
            .name("live-accept".into())
            .spawn(move || accept_loop(listener, shared))
            .map_err(error)?;
        Ok(Self {
            addr: local,
            hub,
            accept: Some(accept),
        })
    }

    /// The address it listens on.
    pub fn local_addr(&self) -> SocketAddr {
        self.addr
    }

    /// Hands a message of `topic` to every client (dropped for those whose queue is full);
    /// topics the live view does not serve are ignored.
    pub fn publish(&self, topic: &str, log_time: u64, data: &[u8]) {
        let Some(channel) = self.hub.channels.iter().find(|c| c.topic == topic) else {
            return;
        };
        let mut clients = self.hub.clients.lock().unwrap_or_else(|e| e.into_inner());
        if clients.is_empty() {
            return;
        }
        let frame = Arc::new(Frame {
            channel: channel.id,
            log_time,
            data: data.to_vec(),
        });
        clients.retain(|tx| match tx.try_send(frame.clone()) {
            Ok(()) => true,
            Err(TrySendError::Full(_)) => {
                self.hub.dropped.fetch_add(1, Ordering::Relaxed);
                true
            }
            Err(TrySendError::Disconnected(_)) => false,
        });
    }

    /// Clients connected now.
    pub fn clients(&self) -> u64 {
        self.hub.active.load(Ordering::Relaxed)
    }

    /// Ends the live view: waits until every client has left or `linger` has passed, then
    /// closes each connection with status 1000 and `reason`, and says what the live view did.
    pub fn close(self, reason: &str, linger: Duration) -> LiveStats {
        *self.hub.reason.lock().unwrap_or_else(|e| e.into_inner()) = reason.to_string();
        let until = Instant::now() + linger;
        while self.clients() > 0 && Instant::now() < until {
            std::thread::sleep(Duration::from_millis(20));
        }
        self.stop()
    }

    /// Stops serving (clients are closed, each given a few seconds to answer) and
    /// says what the live view did.
    pub fn stop(mut self) -> LiveStats {
        self.hub.stop.store(true, Ordering::Relaxed);
        if let Some(accept) = self.accept.take() {
            let _ = accept.join();
        }
        let until = Instant::now() + CLOSE_WAIT;
        while self.clients() > 0 && Instant::now() < until {
            std::thread::sleep(Duration::from_millis(20));
        }
        self.hub
            .clients
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clear();
        LiveStats {
            clients: self.hub.connected.load(Ordering::Relaxed),
            sent: self.hub.sent.load(Ordering::Relaxed),
            dropped: self.hub.dropped.load(Ordering::Relaxed),
        }
    }
}

/// Accepts clients until the server stops; each gets a thread and a bounded queue.
fn accept_loop(listener: TcpListener, hub: Arc<Hub>) {
    while !hub.stop.load(Ordering::Relaxed) {
        match listener.accept() {
            Ok((stream, peer)) => {
                let (tx, rx) = sync_channel(QUEUE);
                hub.clients
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .push(tx);
                hub.connected.fetch_add(1, Ordering::Relaxed);
                hub.active.fetch_add(1, Ordering::Relaxed);
                let shared = hub.clone();
                let spawned = std::thread::Builder::new()
                    .name("live-client".into())
                    .spawn(move || {
                        client::serve(stream, peer, rx, &shared);
                        shared.active.fetch_sub(1, Ordering::Relaxed);
                    });
                if let Err(e) = spawned {
                    hub.active.fetch_sub(1, Ordering::Relaxed);
                    tracing::warn!(%peer, error = %e, "live view: no thread for a client");
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                std::thread::sleep(Duration::from_millis(20));
            }
            Err(e) => {
                tracing::warn!(error = %e, "live view: accept failed");
                std::thread::sleep(Duration::from_millis(20));
            }
        }
    }
}

impl crate::run::mcap::LiveTee for LiveServer {
    fn publish(&self, topic: &str, log_time: u64, data: &[u8]) {
        LiveServer::publish(self, topic, log_time, data);
    }
}
