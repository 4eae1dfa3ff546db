//! `run.mcap` as Foxglove reads it, through the real binaries: the scenario survives any
//! seek (read through the summary's chunk index, as a player does), every channel has a
//! JSON schema, the Foxglove ones equal the official schemas the tests carry
//! (tests/fixtures/foxglove-schemas/), and every message validates against its schema.

mod common;

use std::path::Path;

use common::schema_check::check_recording;
use common::{config, Sandbox};
use serde_json::Value;

/// One message as an indexed reader finds it: its topic, log time, chunk and data.
struct Indexed {
    topic: String,
    log_time: u64,
    chunk: usize,
    data: Vec<u8>,
}

/// Every message of `path`, read chunk by chunk through the summary's chunk index; also
/// each chunk's message time range.
fn indexed(path: &Path) -> (Vec<Indexed>, Vec<(u64, u64)>) {
    let bytes = std::fs::read(path).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a summary with a chunk index");
    let mut out = Vec::new();
    let mut ranges = Vec::new();
    for (k, index) in summary.chunk_indexes.iter().enumerate() {
        ranges.push((index.message_start_time, index.message_end_time));
        for m in summary.stream_chunk(&bytes, index).unwrap() {
            let m = m.unwrap();
            out.push(Indexed {
                topic: m.channel.topic.clone(),
                log_time: m.log_time,
                chunk: k,
                data: m.data.into_owned(),
            });
        }
    }
    (out, ranges)
}

/// The latest message of `topic` at or before `t` among `messages` (ties: the last read).
fn latest<'a>(messages: &'a [Indexed], topic: &str, t: u64) -> Option<&'a Indexed> {
    messages
        .iter()
        .filter(|m| m.topic == topic && m.log_time <= t)
        .max_by_key(|m| m.log_time)
}

#[test]
fn the_scenario_is_there_after_a_seek_to_any_time() {
    let mut sb = Sandbox::new("rec-seek");
    let path = config("paper-fig1-trapped.toml");
    let done = sb.run(&["simulate", path.to_str().unwrap()]);
    assert_eq!(done.code, 1, "{}\n{}", done.stdout, done.stderr);
    let (messages, ranges) = indexed(&sb.out.join("run.mcap"));
    assert!(
        ranges.len() >= 4,
        "a few chunks to seek among: {}",
        ranges.len()
    );
    let end = messages.iter().map(|m| m.log_time).max().unwrap();
    // Ten times spread over the run, from a fixed seed (the same every run).
    let mut seed: u64 = 0x5eed_f0c5;
    let times: Vec<u64> = (0..10)
        .map(|_| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) % (end + 1)
        })
        .collect();
    for t in times {
        let scenario = latest(&messages, "/scene/static", t)
            .unwrap_or_else(|| panic!("no /scene/static at or before {t} ns"));
        let update: Value = serde_json::from_slice(&scenario.data).unwrap();
        let entity = &update["entities"][0];
        assert_eq!(entity["id"], "scenario", "at {t} ns");
        // Fig. 1's three obstacles with their sensing bands, and the goal.
        assert_eq!(entity["cylinders"].as_array().unwrap().len(), 6, "at {t}");
        assert_eq!(entity["spheres"].as_array().unwrap().len(), 1, "at {t}");
        let robots = latest(&messages, "/scene", t).expect("a robots scene");
        let update: Value = serde_json::from_slice(&robots.data).unwrap();
        assert_eq!(update["entities"][0]["id"], "robots", "at {t}");
        // A player that reads only the chunks around t finds the scenario in them.
        let around: Vec<usize> = (0..ranges.len())
            .filter(|&k| ranges[k].0 <= t && t <= ranges[k].1)
            .collect();
        assert!(
            messages.iter().any(|m| m.topic == "/scene/static"
                && m.log_time <= t
                && around.contains(&m.chunk)),
            "at {t} ns: the chunks {around:?} hold no scenario"
        );
    }
    // Every chunk after the first (the config) begins with the scenario.
    for k in 1..ranges.len() {
        let first = messages.iter().find(|m| m.chunk == k).unwrap();
        assert_eq!(first.topic, "/scene/static", "chunk {k}");
    }
    sb.assert_clean();
}

#[test]
fn every_message_validates_against_its_schema_the_official_ones_for_foxglove() {
    for (name, code) in [("paper-fig1-trapped.toml", 1), ("grid16.toml", 0)] {
        let mut sb = Sandbox::new(&format!("rec-schema-{}", name.trim_end_matches(".toml")));
        let done = sb.run(&["run", config(name).to_str().unwrap()]);
        assert_eq!(done.code, code, "{name}: {}\n{}", done.stdout, done.stderr);
        let counts = check_recording(&sb.out.join("run.mcap"));
        for topic in [
            "/swarm/state",
            "/scene/static",
            "/scene",
            "/poses",
            "/log",
            "/swarm/config",
            "/swarm/outcome",
        ] {
            assert!(counts.get(topic).is_some_and(|&n| n > 0), "{name}: {topic}");
        }
        let ticks = sb.report()["ticks"].as_u64().unwrap() as usize;
        assert_eq!(counts["/swarm/state"], ticks, "{name}: one state per tick");
        layout_shows(&counts, &sb.out.join("run.mcap"));
        sb.assert_clean();
    }
}

/// The shipped layout's panels name channels the recording has: the 3D panel the scenes,
/// the plot a number of the measure's schema, the log panel `/log`.
fn layout_shows(counts: &std::collections::BTreeMap<String, usize>, recording: &Path) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/guides/foxglove-layout.json");
    let layout: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let panels = layout["configById"].as_object().unwrap();
    let three_d = panels.iter().find(|(k, _)| k.starts_with("3D!")).unwrap().1;
    for topic in ["/scene/static", "/scene"] {
        assert_eq!(three_d["topics"][topic]["visible"], true, "{topic}");
        assert!(counts.contains_key(topic), "{topic}");
    }
    let plot = panels
        .iter()
        .find(|(k, _)| k.starts_with("Plot!"))
        .unwrap()
        .1;
    let series = plot["paths"][0]["value"].as_str().unwrap();
    let (topic, field) = series.split_once('.').unwrap();
    assert!(counts.contains_key(topic), "{series}");
    let bytes = std::fs::read(recording).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let channel = summary
        .channels
        .values()
        .find(|c| c.topic == topic)
        .unwrap();
    let schema: Value = serde_json::from_slice(&channel.schema.as_ref().unwrap().data).unwrap();
    let kind = &schema["properties"][field]["type"];
    assert!(kind.to_string().contains("number"), "{series}: {kind}");
    let log = panels
        .iter()
        .find(|(k, _)| k.starts_with("RosOut!"))
        .unwrap()
        .1;
    assert_eq!(log["topicToRender"], "/log");
    // The layout's two halves are the panels it configures.
    let text = layout["layout"].to_string();
    for id in panels.keys() {
        assert!(text.contains(id.as_str()), "{id} is not placed");
    }
}

#[test]
fn the_state_channel_holds_each_robot_in_its_column() {
    let mut sb = Sandbox::new("rec-state");
    let path = config("grid16.toml");
    assert_eq!(sb.run(&["simulate", path.to_str().unwrap()]).code, 0);
    let bytes = std::fs::read(sb.out.join("run.mcap")).unwrap();
    let last = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.channel.topic == "/swarm/state")
        .last()
        .unwrap();
    let state: Value = serde_json::from_slice(&last.data).unwrap();
    let rows = common::trajectory(&sb.out);
    let tick = state["tick"].as_u64().unwrap();
    let final_rows: Vec<_> = rows.iter().filter(|r| r.tick == tick).collect();
    assert_eq!(final_rows.len(), 16);
    // Robot k's numbers are column k (a Foxglove plot of /swarm/state.x[0] shows robot 0's
    // x); exact to the bit is what the replay tests show through trajectory.csv.
    for (k, row) in final_rows.iter().enumerate() {
        assert_eq!(state["id"][k].as_u64(), Some(u64::from(row.id)));
        for (column, value) in [("x", row.x), ("y", row.y)] {
            let recorded = state[column][k].as_f64().unwrap();
            assert!(
                (recorded - value).abs() <= 4.0 * f64::EPSILON * value.abs().max(1.0),
                "robot {}: {column} {recorded} vs {value}",
                row.id
            );
        }
    }
    sb.assert_clean();
}
