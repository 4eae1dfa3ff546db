//! The motion state in `run.mcap`: a run of unicycles or double integrators records each
//! tick's `/swarm/motion` (valid against its schema), a unicycle's pose in Foxglove follows
//! its heading, `supervisor replay` rebuilds `trajectory.csv` with its motion columns byte for
//! byte, and a run of single integrators has no such channel.

mod common;

use std::path::Path;

use common::schema_check::check_recording;
use common::{config, Sandbox};
use serde_json::Value;

/// The data of every message on `topic`, in order.
fn messages(path: &Path, topic: &str) -> Vec<Value> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.channel.topic == topic)
        .map(|m| serde_json::from_slice(&m.data).unwrap())
        .collect()
}

/// Runs `name` with its recording, replays it and compares the trajectories.
fn run_and_replay(name: &str) -> Sandbox {
    let mut sb = Sandbox::new(&format!("rec-motion-{}", name.trim_end_matches(".toml")));
    let done = sb.run(&["run", config(name).to_str().unwrap()]);
    assert_eq!(done.code, 0, "{name}: {}\n{}", done.stdout, done.stderr);
    let (code, stdout, _) = common::replay_to_same_trajectory(&sb, name);
    assert_eq!(code, Some(0), "{name}: {stdout}");
    sb
}

#[test]
fn a_unicycle_run_records_its_headings_and_replays_byte_for_byte() {
    let sb = run_and_replay("paper-fig2-unicycle.toml");
    let recording = sb.out.join("run.mcap");
    let counts = check_recording(&recording);
    let ticks = sb.report()["ticks"].as_u64().unwrap() as usize;
    assert_eq!(
        counts["/swarm/motion"], ticks,
        "one motion message per tick"
    );
    let motion = messages(&recording, "/swarm/motion");
    let rows = std::fs::read_to_string(sb.out.join("trajectory.csv")).unwrap();
    // The last tick's row of robot 1: tick,time,id,x,y,vx,vy,heading,v,omega.
    let last = motion.last().unwrap();
    let tick = last["tick"].as_u64().unwrap();
    let row: Vec<f64> = rows
        .lines()
        .find(|l| l.starts_with(&format!("{tick},")) && l.split(',').nth(2) == Some("1"))
        .unwrap()
        .split(',')
        .map(|f| f.parse().unwrap())
        .collect();
    assert_eq!(last["heading"][0].as_f64(), Some(row[7]));
    assert_eq!(last["v"][0].as_f64(), Some(row[8]));
    assert_eq!(last["omega"][0].as_f64(), Some(row[9]));
    assert!(last.get("ax").is_none(), "{last}");
    // Foxglove's pose of a unicycle is its heading: the quaternion of a turn by θ about z.
    let poses = messages(&recording, "/poses");
    let heading = row[7];
    let orientation = &poses.last().unwrap()["poses"][0]["orientation"];
    let (z, w) = (
        orientation["z"].as_f64().unwrap(),
        orientation["w"].as_f64().unwrap(),
    );
    assert!(
        ((2.0 * z.atan2(w)) - heading).abs() < 1e-12,
        "pose {orientation} vs heading {heading}"
    );
    let scene = messages(&recording, "/scene");
    let body = &scene.last().unwrap()["entities"][0]["cylinders"][0]["pose"]["orientation"];
    assert_eq!(body, orientation, "the body turns with the heading");
    sb.assert_clean();
}

#[test]
fn a_double_integrator_run_records_its_accelerations_and_replays_byte_for_byte() {
    let sb = run_and_replay("paper-fig2-double-integrator.toml");
    let recording = sb.out.join("run.mcap");
    let counts = check_recording(&recording);
    let ticks = sb.report()["ticks"].as_u64().unwrap() as usize;
    assert_eq!(counts["/swarm/motion"], ticks);
    let first = &messages(&recording, "/swarm/motion")[0];
    assert_eq!(first["ax"].as_array().map(Vec::len), Some(4), "{first}");
    assert!(first.get("heading").is_none(), "{first}");
    let report = sb.report();
    assert_eq!(report["dynamics"]["swarm"]["dynamics"], "double-integrator");
    assert_eq!(report["dynamics"]["swarm"]["max_accel"], 0.05);
    assert!(report["dynamics"].get("robots").is_none());
    sb.assert_clean();
}

#[test]
fn a_single_integrator_run_records_no_motion() {
    let mut sb = Sandbox::new("rec-motion-none");
    let done = sb.run(&[
        "simulate",
        config("paper-fig2-d-large.toml").to_str().unwrap(),
    ]);
    assert_eq!(done.code, 0, "{}", done.stderr);
    let counts = check_recording(&sb.out.join("run.mcap"));
    assert!(counts.contains_key("/swarm/state"));
    assert!(!counts.contains_key("/swarm/motion"), "{counts:?}");
    let header = std::fs::read_to_string(sb.out.join("trajectory.csv")).unwrap();
    assert!(header.starts_with("tick,time,id,x,y,vx,vy\n"));
    assert_eq!(
        sb.report()["dynamics"]["swarm"]["dynamics"],
        "single-integrator"
    );
    sb.assert_clean();
}
