//! `[task]` and `[swarm]` configs through parsing and validation: what is accepted, and that
//! each refusal names its field and value.

use std::path::Path;

use crate::config::error::ConfigError;
use crate::config::model::task::TaskKind;
use crate::config::model::Scenario;

/// Six robots on a circle, a user's program, and `extra` (the `[task]` and `[swarm]` keys).
fn config(task: &str, swarm: &str) -> String {
    let mut text = format!(
        "version = 1\n[run]\ndt = 0.01\nmax_ticks = 100\n{task}\n\
         [agent]\ncommand = [\"./pursuit\"]\nparams = {{ k = 1.0, theta = 0.5, name = \"a\" }}\n\
         [swarm]\nrobot_radius = 0.05\n{swarm}\n"
    );
    for k in 0..6 {
        let a = k as f64 * std::f64::consts::FRAC_PI_3;
        text += &format!(
            "[[swarm.robots]]\nid = {}\nstart = [{:?}, {:?}]\n",
            k + 1,
            2.0 * a.cos(),
            2.0 * a.sin()
        );
        if k == 2 {
            text += "params = { k = 2.0, flag = true }\n";
        }
    }
    text
}

fn load(text: &str) -> Result<Scenario, ConfigError> {
    Scenario::from_recording(Path::new("user.toml"), text)
}

#[track_caller]
fn refused(text: &str, field: &str, words: &str) {
    match load(text) {
        Err(ConfigError::Invalid {
            field: f, reason, ..
        }) => {
            assert_eq!(f, field, "{reason}");
            assert!(reason.contains(words), "{field}: {reason}");
        }
        other => panic!("{field}: expected a refusal, got {other:?}"),
    }
}

/// A polygon task on a generated directed ring: the ring order, the robots hearing only
/// their successor, the params merged, no [repulsive] needed and sensing at 0.
#[test]
fn a_polygon_on_a_directed_ring_is_accepted_with_merged_params() {
    let scn = load(&config(
        "[task]\nkind = \"polygon\"\ntolerance = 1e-3\nhold_time = 0.5",
        "graph = \"directed-ring\"",
    ))
    .unwrap();
    assert_eq!(
        scn.kind,
        TaskKind::Polygon {
            ring: vec![0, 1, 2, 3, 4, 5]
        }
    );
    assert!(scn.repulsive.is_none() && !scn.bound_applies());
    assert_eq!(scn.sensing_threshold, 0.0);
    let p = &scn.robots[2].params;
    assert_eq!(p["k"].as_float(), Some(2.0));
    assert_eq!(p["theta"].as_float(), Some(0.5));
    assert_eq!(p["flag"].as_bool(), Some(true));
    assert_eq!(scn.robots[0].params["k"].as_float(), Some(1.0));
}

/// What a task needs of the graph and its sections is refused with the field and value.
#[test]
fn a_task_whose_needs_the_config_does_not_meet_is_refused() {
    let polygon = "[task]\nkind = \"polygon\"\ntolerance = 1e-3";
    refused(
        &config(polygon, "graph = \"ring\""),
        "swarm.edges",
        "directed ring",
    );
    refused(
        &config(
            "[task]\nkind = \"formation\"\ntolerance = 1e-3\nspeed_tolerance = 1e-3",
            "graph = \"ring\"",
        ),
        "repulsive",
        "need [repulsive]",
    );
    let with_repulsive = "[task]\nkind = \"formation\"\ntolerance = 1e-3\nspeed_tolerance = 1e-3\n[repulsive]\nk_r = 1e-3\nd = 0.5";
    refused(
        &config(with_repulsive, "graph = \"ring\""),
        "swarm",
        "offset c_ij",
    );
    refused(
        &config("[task]\nkind = \"rendezvous\"", "graph = \"ring\""),
        "task.tolerance",
        "tolerance",
    );
    refused(
        &config(
            "[task]\nkind = \"rendezvous\"\ntolerance = 1\nspeed_tolerance = 1",
            "graph = \"ring\"",
        ),
        "task.speed_tolerance",
        "still",
    );
    refused(
        &config(
            polygon,
            "graph = \"directed-ring\"\n[[swarm.edges]]\nrobots = [1, 2]",
        ),
        "swarm.graph",
        "not both",
    );
    refused(
        &config(
            polygon,
            "graph = \"directed-ring\"\n[expect]\nbound_holds = true",
        ),
        "expect.bound_holds",
        "no bound applies",
    );
}

/// `[formation]` edges without offsets are refused for law (8), as are directed ones.
#[test]
fn formation_edges_need_offsets_and_no_direction() {
    let base = "version = 1\n[run]\ndt = 0.01\nmax_ticks = 10\n[repulsive]\nk_r = 1e-3\nd = 0.5\n\
        [convergence]\ntolerance = 1e-3\nspeed_tolerance = 1e-3\nhold_time = 0.1\n\
        [formation]\nrobot_radius = 0.1\ngain = 1.0\n\
        [[formation.robots]]\nid = 1\nstart = [0.0, 0.0]\n[[formation.robots]]\nid = 2\nstart = [1.0, 0.0]\n\
        [[formation.edges]]\nrobots = [1, 2]\n";
    refused(
        base,
        "formation.edges[0].offset",
        "offset c_ij on every edge",
    );
    refused(
        &(base.to_string() + "offset = [1.0, 0.0]\ndirected = true\n"),
        "formation.edges[0].directed",
        "undirected",
    );
    assert!(load(&(base.to_string() + "offset = [1.0, 0.0]\n")).is_ok());
}

/// An unknown key in the new tables is a parse error naming it, as everywhere.
#[test]
fn unknown_keys_in_task_and_swarm_are_parse_errors() {
    for (task, swarm, key) in [
        ("[task]\nkind = \"none\"\ntolerence = 1", "", "tolerence"),
        ("[task]\nkind = \"none\"", "grpah = \"ring\"", "grpah"),
        ("[task]\nkind = \"circle\"", "", "circle"),
    ] {
        match load(&config(task, swarm)) {
            Err(ConfigError::Parse { message, .. }) => assert!(message.contains(key), "{message}"),
            other => panic!("{key}: expected a parse error, got {other:?}"),
        }
    }
}
