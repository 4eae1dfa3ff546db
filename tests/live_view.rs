//! The live view through the real supervisor: a WebSocket client speaking the Foxglove
//! protocol gets `serverInfo` and `advertise`, subscribes to `/scene` and receives the
//! robots of the config while the run goes; a client that connects and never reads does not
//! stop the run, which converges to the same trajectory as without a client.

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
    sb.spawn(&["run", path.to_str().unwrap(), "--live", &addr]);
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
