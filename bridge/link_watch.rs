//! Links that Zenoh could not open because one side's certificate was refused, read from
//! Zenoh's own log events: Zenoh 1.10 offers no API that reports a failed connection
//! attempt, but its connector logs every failed attempt with the endpoint and the cause,
//! and its QUIC listener every failed handshake (without the peer's address).
//!
//! The world side is the connector of every link (the other hosts only listen), so a host
//! whose certificate the world refuses shows up here under its endpoint with rustls's
//! reason (`invalid peer certificate: UnknownIssuer`), and a host that refuses the world's
//! as a link it closed while it was being opened (Zenoh does not pass the reason on; the
//! host's bridge logs it). A host that is merely not there (nothing listening, unreachable)
//! is not counted. The events are matched by text, so a Zenoh upgrade that rewords them
//! stops the counts: tests/hosts_tls.rs would see it.

use std::collections::BTreeMap;
use std::sync::{Mutex, OnceLock};

use tracing::field::{Field, Visit};
use tracing::{Event, Level, Subscriber};
use tracing_subscriber::filter::Targets;
use tracing_subscriber::layer::{Context, Layer};
use tracing_subscriber::Registry;

/// Refused attempts of one kind: how many, and the last cause Zenoh gave.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Refused {
    /// Attempts refused so far.
    pub count: u64,
    /// The cause of the last one.
    pub last: Option<String>,
}

#[derive(Default)]
struct Seen {
    /// By endpoint (as configured, before any `#`), refused connections of this process.
    connect: BTreeMap<String, Refused>,
    /// Refused handshakes at this process's listener.
    listen: Refused,
}

fn seen() -> &'static Mutex<Seen> {
    static SEEN: OnceLock<Mutex<Seen>> = OnceLock::new();
    SEEN.get_or_init(Mutex::default)
}

/// Connections to `endpoint` refused so far (a TLS handshake that failed either way).
pub fn refused_connecting(endpoint: &str) -> Refused {
    let seen = seen().lock().unwrap_or_else(|e| e.into_inner());
    seen.connect.get(endpoint).cloned().unwrap_or_default()
}

/// Handshakes refused at this process's listener so far.
pub fn refused_listening() -> Refused {
    let seen = seen().lock().unwrap_or_else(|e| e.into_inner());
    seen.listen.clone()
}

/// Whether a cause Zenoh gave for a failed link is a certificate refused (by this side or
/// the peer), rather than a peer that is not there or went away (a handshake aborted by a
/// stopping peer is not a refusal).
pub fn is_refusal(cause: &str) -> bool {
    let lower = cause.to_ascii_lowercase();
    cause == CLOSED_WHILE_OPENING
        || ["certificate", "unknownca"]
            .iter()
            .any(|w| lower.contains(w))
}

/// The cause recorded for a link the peer closed while Zenoh was opening it: QUIC completes
/// the client's side of the TLS handshake before the server has checked the client's
/// certificate, so a host that refuses this one's certificate closes the link just after,
/// and Zenoh reports only "connection lost" (the host's own log has the reason).
const CLOSED_WHILE_OPENING: &str =
    "closed by the host while the link was opening (it refused this host's certificate?)";

/// A failed connection in a Zenoh connector's words: `(endpoint, cause)`.
fn connect_failure(message: &str) -> Option<(&str, &str)> {
    let rest = message
        .strip_prefix("Unable to connect to configured peer ")
        .or_else(|| message.strip_prefix("Unable to connect to "))?;
    let (endpoint, cause) = rest.split_once("! ")?;
    let cause = cause.rsplit_once(". Retry in").map_or(cause, |(c, _)| c);
    let cause = if cause.starts_with("Read error on QUIC link") && cause.contains("connection lost")
    {
        CLOSED_WHILE_OPENING
    } else {
        tidy(cause)
    };
    Some((endpoint.split('#').next().unwrap_or(endpoint), cause))
}

/// Zenoh's cause without its source location (` at <file>.rs:<line>.`) and the connector's
/// preamble: rustls's words, e.g. `invalid peer certificate: UnknownIssuer`.
fn tidy(cause: &str) -> &str {
    let cause = match cause.rfind(" at ") {
        Some(at) if cause[at..].contains(".rs:") => &cause[..at],
        _ => cause,
    };
    // A QUIC transport error: its reason alone.
    let reason = cause
        .split_once("reason: \"")
        .or_else(|| cause.split_once("reason: b\""));
    if let Some((_, reason)) = reason {
        return reason.split('"').next().unwrap_or(reason);
    }
    match cause.strip_prefix("Can not create a new QUIC link bound to ") {
        Some(rest) => rest.split_once(": ").map_or(rest, |(_, c)| c),
        None => cause,
    }
}

/// A failed handshake in the QUIC listener's words: its cause.
fn listen_failure(message: &str) -> Option<&str> {
    let cause = message
        .strip_suffix(" Hint: increase the system open file limit.")?
        .strip_prefix("QUIC acceptor failed: ")?;
    Some(tidy(cause))
}

#[derive(Default)]
struct Message(String);

impl Visit for Message {
    fn record_debug(&mut self, field: &Field, value: &dyn std::fmt::Debug) {
        if field.name() == "message" {
            self.0 = format!("{value:?}");
        }
    }

    fn record_str(&mut self, field: &Field, value: &str) {
        if field.name() == "message" {
            self.0 = value.to_string();
        }
    }
}

/// The layer that counts refused links (install it with [`layer`]).
struct Watch;

impl<S: Subscriber> Layer<S> for Watch {
    fn on_event(&self, event: &Event<'_>, _: Context<'_, S>) {
        let mut message = Message::default();
        event.record(&mut message);
        let record = |r: &mut Refused, cause: &str| {
            r.count += 1;
            r.last = Some(cause.to_string());
        };
        let mut seen = seen().lock().unwrap_or_else(|e| e.into_inner());
        if let Some((endpoint, cause)) = connect_failure(&message.0) {
            if is_refusal(cause) {
                record(seen.connect.entry(endpoint.to_string()).or_default(), cause);
            }
        } else if let Some(cause) = listen_failure(&message.0) {
            if is_refusal(cause) {
                record(&mut seen.listen, cause);
            }
        }
    }
}

/// The counting layer, listening only to the two Zenoh modules that report failed links
/// (whatever `RUST_LOG` says for the printed log).
pub fn layer() -> Box<dyn Layer<Registry> + Send + Sync> {
    let targets = Targets::new()
        .with_target("zenoh::net::runtime::orchestrator", Level::DEBUG)
        .with_target("zenoh_link_commons::quic", Level::WARN);
    Box::new(Watch.with_filter(targets))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The messages as Zenoh 1.10 writes them (seen in tests/hosts_tls.rs's runs).
    #[test]
    fn connector_and_listener_messages_are_read() {
        let at = " at /r/zenoh-link-quic-1.10.2/src/unicast.rs:135.";
        let m = format!("Unable to connect to configured peer quic/127.0.0.1:7448! Can not create a new QUIC link bound to 127.0.0.1: the cryptographic handshake failed: error 48: invalid peer certificate: UnknownIssuer{at}. Retry in 100ms.");
        let (endpoint, cause) = connect_failure(&m).unwrap();
        assert_eq!(endpoint, "quic/127.0.0.1:7448");
        assert_eq!(
            cause,
            "the cryptographic handshake failed: error 48: invalid peer certificate: UnknownIssuer"
        );
        assert!(is_refusal(cause));
        let m = format!("Unable to connect to configured peer quic/127.0.0.1:7448! Read error on QUIC link 0.0.0.0:33321 => 127.0.0.1:7448: connection lost{at}. Retry in 50ms.");
        let cause = connect_failure(&m).unwrap().1;
        assert_eq!(cause, CLOSED_WHILE_OPENING);
        assert!(is_refusal(cause));
        let absent = "Unable to connect to configured peer quic/127.0.0.1:7448! Can not create a new QUIC link bound to 127.0.0.1: timed out. Retry in 50ms.";
        assert!(!is_refusal(connect_failure(absent).unwrap().1));
        let stopping = format!("Unable to connect to configured peer quic/127.0.0.1:7448! Can not create a new QUIC link bound to 127.0.0.1: aborted by peer: the application or application protocol caused the connection to be closed during the handshake{at}. Retry in 500ms.");
        assert!(!is_refusal(connect_failure(&stopping).unwrap().1));
        let l = "QUIC acceptor failed: TransportError(Error { code: Code::crypto(30), frame: None, reason: \"invalid peer certificate: UnknownIssuer\" }) at /r/zenoh-link-commons-1.10.2/src/quic/unicast.rs:686. Hint: increase the system open file limit.";
        let cause = listen_failure(l).unwrap();
        assert_eq!(cause, "invalid peer certificate: UnknownIssuer");
        assert!(is_refusal(cause));
        let closed = "QUIC acceptor failed: ConnectionClosed(ConnectionClose { error_code: Code::crypto(30), frame_type: None, reason: b\"invalid peer certificate: UnknownIssuer\" }) at /r/x.rs:686. Hint: increase the system open file limit.";
        assert_eq!(
            listen_failure(closed).unwrap(),
            "invalid peer certificate: UnknownIssuer"
        );
    }
}
