//! `run.mcap` through the real binaries: every run and simulation writes it; Foxglove's
//! channels carry the scene, poses and log; `supervisor replay` rebuilds the run from it
//! with the same verdict and a byte-identical trajectory.csv (a navigation and a formation
//! config); `--no-record` writes none; a damaged recording is refused with its name.

mod common;

use std::collections::BTreeMap;
use std::path::Path;

use common::{config, Sandbox};

/// Every message of a recording: topic → (schema name, messages' data).
fn channels(path: &Path) -> BTreeMap<String, (String, Vec<Vec<u8>>)> {
    let bytes = std::fs::read(path).unwrap();
    let mut out: BTreeMap<String, (String, Vec<Vec<u8>>)> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m
            .channel
            .schema
            .as_ref()
            .map(|s| s.name.clone())
            .unwrap_or_default();
        out.entry(m.channel.topic.clone())
            .or_insert_with(|| (schema, Vec::new()))
            .1
            .push(m.data.into_owned());
    }
    out
}

/// Runs `name`, replays its recording, and checks verdict, exit code and trajectory.
fn run_and_replay(name: &str, verdict: &str, code: i32) -> Sandbox {
    let mut sb = Sandbox::new(&format!("rec-{}", name.trim_end_matches(".toml")));
    let done = sb.run(&["run", config(name).to_str().unwrap()]);
    assert_eq!(done.code, code, "{}\n{}", done.stdout, done.stderr);
    let recording = sb.out.join("run.mcap");
    assert!(recording.exists(), "no run.mcap");
    let (code_again, stdout, replay) = common::replay_to_same_trajectory(&sb, name);
    assert_eq!(code_again, Some(code), "{stdout}");
    assert!(
        stdout.contains(&format!("verdict {verdict}, judged again from the states")),
        "{stdout}"
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(replay.join("report.json")).unwrap())
            .unwrap();
    assert_eq!(report["outcome"]["verdict"], verdict);
    assert_eq!(report["mode"], "replay");
    assert!(replay.join("trajectory.svg").exists());
    sb.assert_clean();
    sb
}

#[test]
fn a_navigation_run_replays_to_the_same_verdict_and_trajectory() {
    let sb = run_and_replay("paper-fig1-trapped.toml", "trapped", 1);
    let ch = channels(&sb.out.join("run.mcap"));
    let (schema, scenes) = &ch["/scene/static"];
    assert_eq!(schema, "foxglove.SceneUpdate");
    // The scenario: the three obstacles (and their sensing bands).
    let first: serde_json::Value = serde_json::from_slice(&scenes[0]).unwrap();
    assert_eq!(first["entities"][0]["id"], "scenario");
    assert_eq!(
        first["entities"][0]["cylinders"].as_array().unwrap().len(),
        6
    );
    let (schema, logs) = &ch["/log"];
    assert_eq!(schema, "foxglove.Log");
    let last: serde_json::Value = serde_json::from_slice(logs.last().unwrap()).unwrap();
    assert!(
        last["message"]
            .as_str()
            .unwrap()
            .starts_with("verdict: trapped"),
        "{last}"
    );
}

#[test]
fn a_formation_run_replays_to_the_same_verdict_and_trajectory() {
    let sb = run_and_replay("grid16.toml", "converged", 0);
    let csv = std::fs::metadata(sb.out.join("trajectory.csv"))
        .unwrap()
        .len();
    let mcap = std::fs::metadata(sb.out.join("run.mcap")).unwrap().len();
    assert!(
        mcap < csv,
        "run.mcap ({mcap} B) must be smaller than trajectory.csv ({csv} B)"
    );
    let ch = channels(&sb.out.join("run.mcap"));
    let ticks = serde_json::from_str::<serde_json::Value>(
        &std::fs::read_to_string(sb.out.join("report.json")).unwrap(),
    )
    .unwrap()["ticks"]
        .as_u64()
        .unwrap();
    assert_eq!(
        ch["/swarm/state"].1.len() as u64,
        ticks,
        "one state per tick"
    );
    // Every drawn tick shows all 16 robots; poses too.
    let (_, scenes) = &ch["/scene"];
    let robots: serde_json::Value = serde_json::from_slice(scenes.last().unwrap()).unwrap();
    let entity = &robots["entities"][0];
    assert_eq!(entity["id"], "robots");
    assert_eq!(entity["texts"].as_array().unwrap().len(), 16);
    let (schema, poses) = &ch["/poses"];
    assert_eq!(schema, "foxglove.PosesInFrame");
    let pose: serde_json::Value = serde_json::from_slice(&poses[0]).unwrap();
    assert_eq!(pose["poses"].as_array().unwrap().len(), 16);
}

#[test]
fn simulate_records_too_and_no_record_writes_none() {
    let mut sb = Sandbox::new("rec-sim");
    let path = config("paper-fig2-d-large.toml");
    let done = sb.run(&["simulate", path.to_str().unwrap()]);
    assert_eq!(done.code, 0);
    assert!(sb.out.join("run.mcap").exists());
    assert!(
        done.stdout.contains("/run.mcap, report.json, report.html"),
        "{}",
        done.stdout
    );
    let mut off = Sandbox::new("rec-off");
    assert_eq!(
        off.run(&["run", path.to_str().unwrap(), "--no-record"])
            .code,
        0
    );
    assert!(!off.out.join("run.mcap").exists());
    let mut off_sim = Sandbox::new("rec-off-sim");
    let listed = off_sim.run(&["simulate", path.to_str().unwrap(), "--no-record"]);
    assert_eq!(listed.code, 0);
    assert!(!listed.stdout.contains("run.mcap"), "{}", listed.stdout);
    assert!(off.out.join("trajectory.csv").exists());
    off.assert_clean();
}

#[test]
fn a_damaged_recording_is_refused_with_its_name() {
    let sb = Sandbox::new("rec-damaged");
    std::fs::create_dir_all(&sb.out).unwrap();
    let bad = sb.out.join("run.mcap");
    std::fs::write(&bad, b"not an mcap file at all").unwrap();
    let done = sb
        .command(&["replay", bad.to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&done.stderr);
    assert_eq!(done.status.code(), Some(3), "{stderr}");
    assert!(
        stderr.contains(bad.to_str().unwrap()) && stderr.contains("MCAP"),
        "{stderr}"
    );
}

#[test]
fn recorded_observations_are_in_the_recording() {
    let mut sb = Sandbox::new("rec-obs");
    let path = config("paper-fig2-d-large.toml");
    let done = sb.run(&["run", path.to_str().unwrap(), "--record-observations"]);
    assert_eq!(done.code, 0, "{}", done.stderr);
    let ticks = sb.report()["ticks"].as_u64().unwrap();
    let ch = channels(&sb.out.join("run.mcap"));
    for id in 1..=4 {
        let (schema, messages) = &ch[&format!("/swarm/agent/{id}/observation")];
        assert_eq!(schema, "swarm.Observation");
        assert!(
            messages.len() as u64 >= ticks,
            "robot {id}: {} observations",
            messages.len()
        );
        let first: serde_json::Value = serde_json::from_slice(&messages[0]).unwrap();
        assert_eq!(first["tick"], 0);
        assert_eq!(first["robot"], id);
        // Fig. 2's robots each have two communication neighbours.
        let comm = first["entries"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|e| e["flags"].as_u64().unwrap() & 1 == 1)
            .count();
        assert_eq!(comm, 2, "robot {id}: {first}");
    }
    sb.assert_clean();
}
