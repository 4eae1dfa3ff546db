//! `--record-observations` in the recording: each agent's log of what it received
//! (`observations/agent-<id>[.restart<n>].csv`, written by the built-in agent) turned into one
//! JSON message per observation on `/swarm/agent/<id>/observation`, at its tick's time.

use std::path::Path;

use serde_json::{json, Value};

/// One observation message: its topic, its simulated time and its JSON.
pub(crate) struct ObservationMessage {
    pub(crate) topic: String,
    pub(crate) seconds: f64,
    pub(crate) value: Value,
}

/// Every observation the agents recorded in `dir`, file by file (restarts after the
/// first start), in tick order within each file. A line that does not parse is skipped.
pub(crate) fn read_dir(dir: &Path, dt: f64) -> Vec<ObservationMessage> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .collect();
    files.sort();
    let mut out = Vec::new();
    for file in files {
        let Ok(text) = std::fs::read_to_string(&file) else {
            continue;
        };
        let mut current: Option<(u64, u32, Value, Vec<Value>)> = None;
        for line in text.lines().skip(1) {
            let f: Vec<&str> = line.split(',').collect();
            let parsed = (|| -> Option<(u64, u32, u32, [f64; 5])> {
                let num = |k: usize| f.get(k)?.parse::<f64>().ok();
                Some((
                    f.first()?.parse().ok()?,
                    f.get(1)?.parse().ok()?,
                    f.get(2)?.parse().ok()?,
                    [num(3)?, num(4)?, num(5)?, num(6)?, num(7)?],
                ))
            })();
            let Some((tick, id, flags, [x, y, radius, ox, oy])) = parsed else {
                continue;
            };
            if flags == 0 {
                // The robot itself: a new observation starts.
                if let Some(done) = current.take() {
                    out.push(message(done, dt));
                }
                current = Some((tick, id, json!({"x": x, "y": y}), Vec::new()));
            } else if let Some((_, _, _, entries)) = current.as_mut() {
                entries.push(json!({
                    "id": id, "flags": flags, "x": x, "y": y, "radius": radius,
                    "offset": {"x": ox, "y": oy}
                }));
            }
        }
        if let Some(done) = current.take() {
            out.push(message(done, dt));
        }
    }
    out
}

fn message(
    (tick, id, position, entries): (u64, u32, Value, Vec<Value>),
    dt: f64,
) -> ObservationMessage {
    ObservationMessage {
        topic: format!("/swarm/agent/{id}/observation"),
        seconds: tick as f64 * dt,
        value: json!({"tick": tick, "robot": id, "position": position, "entries": entries}),
    }
}
