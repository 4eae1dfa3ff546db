//! One live-view client: the `foxglove.websocket.v1` handshake, `serverInfo` and
//! `advertise`, then the client's `subscribe`/`unsubscribe` requests and the binary
//! message-data frames of its subscriptions.

use std::collections::HashMap;
use std::net::{SocketAddr, TcpStream};
use std::sync::atomic::Ordering;
use std::sync::mpsc::Receiver;
use std::sync::Arc;
use std::time::{Duration, Instant};

use serde_json::json;
use tungstenite::handshake::server::{Request, Response};
use tungstenite::protocol::frame::coding::CloseCode;
use tungstenite::protocol::CloseFrame;
use tungstenite::{Message, WebSocket};

use crate::run::live::{Frame, Hub};

/// The WebSocket subprotocol of the Foxglove protocol.
pub(crate) const SUBPROTOCOL: &str = "foxglove.websocket.v1";
/// Opcode of a server's binary message-data frame.
const MESSAGE_DATA: u8 = 1;

/// Serves one client until it leaves, fails, or the server stops.
pub(crate) fn serve(stream: TcpStream, peer: SocketAddr, rx: Receiver<Arc<Frame>>, hub: &Hub) {
    if let Err(e) = session(stream, &rx, hub) {
        tracing::info!(%peer, reason = %e, "live view: client gone");
    }
}

fn session(stream: TcpStream, rx: &Receiver<Arc<Frame>>, hub: &Hub) -> Result<(), String> {
    stream.set_nonblocking(false).map_err(|e| e.to_string())?;
    // A client that stops reading blocks only this thread, and only this long per write.
    stream
        .set_write_timeout(Some(Duration::from_secs(1)))
        .map_err(|e| e.to_string())?;
    stream.set_nodelay(true).map_err(|e| e.to_string())?;
    let mut ws = tungstenite::accept_hdr(stream, |req: &Request, mut resp: Response| {
        let asked = req
            .headers()
            .get("Sec-WebSocket-Protocol")
            .and_then(|v| v.to_str().ok())
            .is_some_and(|v| v.split(',').any(|p| p.trim() == SUBPROTOCOL));
        if asked {
            resp.headers_mut().insert(
                "Sec-WebSocket-Protocol",
                SUBPROTOCOL.parse().expect("header"),
            );
        }
        Ok(resp)
    })
    .map_err(|e| format!("handshake: {e}"))?;
    let text = |v: serde_json::Value| Message::Text(v.to_string().into());
    ws.send(text(json!({
        "op": "serverInfo", "name": "swarm", "capabilities": [], "supportedEncodings": [],
        "metadata": {}, "sessionId": format!("{}", std::process::id())
    })))
    .map_err(|e| e.to_string())?;
    let channels: Vec<_> = hub
        .channels
        .iter()
        .map(|c| {
            json!({"id": c.id, "topic": c.topic, "encoding": "json", "schemaName": c.schema_name,
                   "schema": c.schema, "schemaEncoding": "jsonschema"})
        })
        .collect();
    ws.send(text(json!({"op": "advertise", "channels": channels})))
        .map_err(|e| e.to_string())?;
    ws.get_mut()
        .set_read_timeout(Some(Duration::from_millis(10)))
        .map_err(|e| e.to_string())?;
    // Subscription id → channel id.
    let mut subscriptions: HashMap<u32, u32> = HashMap::new();
    while !hub.stop.load(Ordering::Relaxed) {
        read_requests(&mut ws, &mut subscriptions)?;
        while let Ok(frame) = rx.try_recv() {
            for (&sub, _) in subscriptions.iter().filter(|(_, &c)| c == frame.channel) {
                let mut bytes = Vec::with_capacity(13 + frame.data.len());
                bytes.push(MESSAGE_DATA);
                bytes.extend_from_slice(&sub.to_le_bytes());
                bytes.extend_from_slice(&frame.log_time.to_le_bytes());
                bytes.extend_from_slice(&frame.data);
                ws.send(Message::Binary(bytes.into()))
                    .map_err(|e| e.to_string())?;
                hub.sent_one();
            }
        }
    }
    let reason = hub.reason.lock().unwrap_or_else(|e| e.into_inner()).clone();
    let close = CloseFrame {
        code: CloseCode::Normal,
        reason: reason.into(),
    };
    let _ = ws.close(Some(close));
    // Reading on sends the close frame and takes the client's answer, which ends the
    // connection; a client that does not answer is left after a while.
    let until = Instant::now() + CLOSE_ANSWER;
    while Instant::now() < until {
        match ws.read() {
            Ok(_) => {}
            Err(tungstenite::Error::Io(e)) if nothing_yet(&e) => {
                let _ = ws.flush();
            }
            Err(_) => break,
        }
    }
    Ok(())
}

/// Whether a read found nothing waiting (its timeout passed), which is not an error.
fn nothing_yet(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
    )
}

/// How long a client is given to answer the server's close frame.
const CLOSE_ANSWER: Duration = Duration::from_secs(2);

/// Takes the client's requests that have arrived (none waiting is not an error).
fn read_requests(
    ws: &mut WebSocket<TcpStream>,
    subscriptions: &mut HashMap<u32, u32>,
) -> Result<(), String> {
    loop {
        match ws.read() {
            Ok(Message::Text(t)) => {
                let v: serde_json::Value = serde_json::from_str(t.as_str()).unwrap_or_default();
                match v["op"].as_str() {
                    Some("subscribe") => {
                        for s in v["subscriptions"].as_array().into_iter().flatten() {
                            if let (Some(id), Some(ch)) =
                                (s["id"].as_u64(), s["channelId"].as_u64())
                            {
                                subscriptions.insert(id as u32, ch as u32);
                            }
                        }
                    }
                    Some("unsubscribe") => {
                        for id in v["subscriptionIds"].as_array().into_iter().flatten() {
                            if let Some(id) = id.as_u64() {
                                subscriptions.remove(&(id as u32));
                            }
                        }
                    }
                    _ => {}
                }
            }
            Ok(Message::Close(_)) => return Err("closed by the client".into()),
            Ok(_) => {}
            Err(tungstenite::Error::Io(e)) if nothing_yet(&e) => return Ok(()),
            Err(e) => return Err(e.to_string()),
        }
    }
}
