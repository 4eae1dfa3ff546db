//! The live view through the real supervisor: a WebSocket client speaking the Foxglove
//! protocol gets `serverInfo` and `advertise`, subscribes to `/scene` and receives the
//! robots of the config while the run goes; a client that connects and never reads does not
//! stop the run, which converges to the same trajectory as without a client. `/log` carries
//! each fault and restart while the run goes on; after the verdict the server waits for its
//! clients to leave, or closes their connections with 1000 and the verdict once the linger
//! is over; `simulate --live` serves the same.

mod common;

use std::net::TcpStream;
use std::time::{Duration, Instant};

use common::{config, Sandbox};
use tungstenite::client::IntoClientRequest;
use tungstenite::{Message, WebSocket};

/// A free loopback port.
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

/// Connects to the live view at `port` (retrying while the run starts), with the protocol.
fn connect(port: u16) -> WebSocket<TcpStream> {
    let until = Instant::now() + Duration::from_secs(60);
    loop {
        if let Ok(stream) = TcpStream::connect(("127.0.0.1", port)) {
            let mut request = format!("ws://127.0.0.1:{port}")
                .into_client_request()
                .unwrap();
            request.headers_mut().insert(
                "Sec-WebSocket-Protocol",
                "foxglove.websocket.v1".parse().unwrap(),
            );
            let (ws, response) = tungstenite::client(request, stream).expect("handshake");
            assert_eq!(
                response.headers()["Sec-WebSocket-Protocol"],
                "foxglove.websocket.v1"
            );
            return ws;
        }
        assert!(Instant::now() < until, "the live view never listened");
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn text(ws: &mut WebSocket<TcpStream>) -> serde_json::Value {
    match ws.read().expect("a message") {
        Message::Text(t) => serde_json::from_str(t.as_str()).unwrap(),
        other => panic!("expected text, got {other:?}"),
    }
}

#[test]
fn a_foxglove_client_receives_the_scene_of_the_running_swarm() {
    let port = free_port();
    let addr = format!("127.0.0.1:{port}");
    let path = config("paper-fig2-d-large.toml");
    let mut sb = Sandbox::new("live");
    sb.spawn(&[
        "run",
        path.to_str().unwrap(),
        "--live",
        &addr,
        "--pace",
        "2",
    ]);
    let mut ws = connect(port);
    assert_eq!(text(&mut ws)["op"], "serverInfo");
    let advertise = text(&mut ws);
    assert_eq!(advertise["op"], "advertise");
    let scene = advertise["channels"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["topic"] == "/scene")
        .expect("a /scene channel");
    assert_eq!(scene["schemaName"], "foxglove.SceneUpdate");
    let subscribe = serde_json::json!({"op": "subscribe", "subscriptions": [{"id": 7, "channelId": scene["id"]}]});
    ws.send(Message::Text(subscribe.to_string().into()))
        .unwrap();
    // Binary message data: opcode 1, subscription id, log time, then the SceneUpdate JSON.
    let mut robots_seen = None;
    for _ in 0..50 {
        if let Message::Binary(b) = ws.read().expect("a frame") {
            assert_eq!(b[0], 1, "message-data opcode");
            assert_eq!(u32::from_le_bytes(b[1..5].try_into().unwrap()), 7);
            let update: serde_json::Value = serde_json::from_slice(&b[13..]).unwrap();
            let entities = update["entities"].as_array().unwrap();
            if let Some(r) = entities.iter().find(|e| e["id"] == "robots") {
                let ids: Vec<String> = r["texts"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|t| t["text"].as_str().unwrap().to_string())
                    .collect();
                robots_seen = Some(ids);
                assert!(entities.iter().any(|e| e["id"] == "scenario"));
                break;
            }
        }
    }
    assert_eq!(
        robots_seen.expect("a scene with the robots"),
        ["1", "2", "3", "4"]
    );
    drop(ws); // a client that leaves mid-run
    let done = sb.wait(Duration::from_secs(120));
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    sb.assert_clean();
}

#[test]
fn a_client_that_never_reads_does_not_stop_the_run() {
    let port = free_port();
    let addr = format!("127.0.0.1:{port}");
    let path = config("paper-fig2-d-large.toml");
    let mut reference = Sandbox::new("live-ref");
    assert_eq!(
        reference
            .run(&["run", path.to_str().unwrap(), "--no-record"])
            .code,
        0
    );
    let mut sb = Sandbox::new("live-slow");
    sb.spawn(&[
        "run",
        path.to_str().unwrap(),
        "--live",
        &addr,
        "--live-linger",
        "0",
    ]);
    let mut ws = connect(port);
    let _ = text(&mut ws);
    let advertise = text(&mut ws);
    let ids: Vec<serde_json::Value> = advertise["channels"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
        .map(|(k, c)| serde_json::json!({"id": k, "channelId": c["id"]}))
        .collect();
    let subscribe = serde_json::json!({"op": "subscribe", "subscriptions": ids});
    ws.send(Message::Text(subscribe.to_string().into()))
        .unwrap();
    // Never read again: the server's queue for this client fills and drops.
    let done = sb.wait(Duration::from_secs(120));
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    let a = std::fs::read(sb.out.join("trajectory.csv")).unwrap();
    let b = std::fs::read(reference.out.join("trajectory.csv")).unwrap();
    assert!(a == b, "a live client changed the trajectory");
    drop(ws);
    sb.assert_clean();
    reference.assert_clean();
}

/// Subscribes to every advertised channel (subscription id = channel id); returns the
/// channels' topics by id.
fn subscribe_all(ws: &mut WebSocket<TcpStream>) -> std::collections::BTreeMap<u32, String> {
    assert_eq!(text(ws)["op"], "serverInfo");
    let advertise = text(ws);
    let channels = advertise["channels"].as_array().unwrap();
    let topics = channels
        .iter()
        .map(|c| {
            (
                c["id"].as_u64().unwrap() as u32,
                c["topic"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    let subs: Vec<serde_json::Value> = channels
        .iter()
        .map(|c| serde_json::json!({"id": c["id"], "channelId": c["id"]}))
        .collect();
    let subscribe = serde_json::json!({"op": "subscribe", "subscriptions": subs});
    ws.send(Message::Text(subscribe.to_string().into()))
        .unwrap();
    topics
}

/// What a client read: each message's topic and JSON in order, then how the server closed.
struct Watched {
    messages: Vec<(String, serde_json::Value)>,
    close: Option<(u16, String)>,
}

/// Reads until the server closes the connection, or after the verdict's log if `leave`.
fn watch(ws: &mut WebSocket<TcpStream>, leave_at_verdict: bool) -> Watched {
    let topics = subscribe_all(ws);
    let mut messages = Vec::new();
    loop {
        match ws.read() {
            Ok(Message::Binary(b)) => {
                let sub = u32::from_le_bytes(b[1..5].try_into().unwrap());
                let value: serde_json::Value = serde_json::from_slice(&b[13..]).unwrap();
                let topic = topics[&sub].clone();
                let verdict = topic == "/log"
                    && value["message"]
                        .as_str()
                        .is_some_and(|m| m.starts_with("verdict:"));
                messages.push((topic, value));
                if verdict && leave_at_verdict {
                    return Watched {
                        messages,
                        close: None,
                    };
                }
            }
            Ok(Message::Close(frame)) => {
                let close = frame.map(|f| (u16::from(f.code), f.reason.to_string()));
                // Answer, so that the server's close handshake completes.
                let _ = ws.close(None);
                let _ = ws.flush();
                return Watched { messages, close };
            }
            Ok(_) => {}
            Err(e) => panic!("the connection ended without a close frame: {e}"),
        }
    }
}

/// `supervisor COMMAND CONFIG --live ADDR EXTRA…` started in a sandbox of its own
/// (`tag`), and a client connected to it.
fn live(tag: &str, command: &str, name: &str, extra: &[&str]) -> (Sandbox, WebSocket<TcpStream>) {
    let port = free_port();
    let addr = format!("127.0.0.1:{port}");
    let path = config(name);
    let mut sb = Sandbox::new(tag);
    let mut args = vec![command, path.to_str().unwrap(), "--live", &addr];
    args.extend_from_slice(extra);
    sb.spawn(&args);
    let ws = connect(port);
    (sb, ws)
}

#[test]
fn faults_and_restarts_are_logged_live_and_the_server_closes_with_1000_after_the_linger() {
    let extra = ["--pace", "1", "--live-linger", "0.5"];
    let (mut sb, mut ws) = live("live-log", "run", "paper-fig2-faults.toml", &extra);
    let seen = watch(&mut ws, false);
    let logs: Vec<(usize, &str)> = seen
        .messages
        .iter()
        .enumerate()
        .filter(|(_, (topic, _))| topic == "/log")
        .map(|(k, (_, v))| (k, v["message"].as_str().unwrap()))
        .collect();
    let find = |start: &str| {
        logs.iter()
            .find(|(_, m)| m.starts_with(start))
            .unwrap_or_else(|| panic!("no log {start:?} in {logs:?}"))
            .0
    };
    let kill = find("fault kill:2@200 on robot 2: injected");
    let restart = find("robot 2: agent");
    let verdict = find("verdict: converged");
    // Each arrived while the swarm was still being drawn: scenes came after it.
    for (what, at) in [("the fault", kill), ("the restart", restart)] {
        assert!(
            seen.messages[at..verdict]
                .iter()
                .any(|(topic, _)| topic == "/scene"),
            "{what} was logged only at the end: {logs:?}"
        );
    }
    let (code, reason) = seen.close.expect("a close frame with a status");
    assert_eq!(code, 1000, "{reason}");
    assert_eq!(reason, "run finished: verdict converged");
    let done = sb.wait(Duration::from_secs(120));
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    sb.assert_clean();
}

#[test]
fn after_the_verdict_the_server_waits_for_its_client_to_leave() {
    // A linger far longer than the wait below: the run can only end because the client left.
    let extra = ["--live-linger", "3600"];
    let (mut sb, mut ws) = live("live-linger", "run", "paper-fig2-d-large.toml", &extra);
    let seen = watch(&mut ws, true);
    assert!(seen.messages.iter().any(|(t, _)| t == "/scene"));
    assert!(
        sb.child().running(),
        "the supervisor ended while a client watched"
    );
    ws.close(None).unwrap();
    while ws.read().is_ok() {}
    let done = sb.wait(Duration::from_secs(600));
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    assert!(
        done.stderr.contains("waiting for 1 client(s) to leave"),
        "{}",
        done.stderr
    );
    sb.assert_clean();
}

#[test]
fn simulate_serves_the_live_view_too() {
    let extra = ["--pace", "2", "--live-linger", "0"];
    let (mut sb, mut ws) = live("live-sim", "simulate", "paper-fig2-d-large.toml", &extra);
    let seen = watch(&mut ws, false);
    let robots = seen.messages.iter().filter(|(t, _)| t == "/scene").count();
    assert!(robots > 0, "no scene");
    let last_log = seen.messages.iter().rev().find(|(t, _)| t == "/log");
    assert!(
        last_log.is_some_and(|(_, v)| v["message"]
            .as_str()
            .unwrap()
            .starts_with("verdict: converged")),
        "{last_log:?}"
    );
    assert_eq!(seen.close.map(|c| c.0), Some(1000));
    let done = sb.wait(Duration::from_secs(120));
    assert_eq!(done.code, 0, "{}\n{}", done.stdout, done.stderr);
    sb.assert_clean();
}
