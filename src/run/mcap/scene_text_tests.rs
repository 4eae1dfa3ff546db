use std::path::Path;

use serde_json::{json, Value};

use super::*;
use crate::config::model::Scenario;
use crate::run::mcap::scene;

fn shipped(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("configs")
        .join(name);
    Scenario::load(&path).unwrap()
}

/// States of `scn`'s robots with awkward values: still robots (no arrow), negative and
/// tiny velocities, a robot far out, and one whose position is not a number.
fn states(scn: &Scenario) -> Vec<RobotState> {
    scn.robots
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let mut s = RobotState {
                id: r.id,
                status: 0,
                position: [r.start.x + 1e-7 * k as f64, r.start.y - 3.25 * k as f64],
                velocity: [0.0; 2],
            };
            s.velocity = match k % 4 {
                0 => [0.0, 0.0],
                1 => [-0.5, 1e-9],
                2 => [3.0e5, -2.0],
                _ => [f64::MIN_POSITIVE, 0.0],
            };
            if k == 2 {
                s.position = [f64::NAN, 1e300];
            }
            s
        })
        .collect()
}

/// The first place where `a` and `b` differ, as a path, or `None`.
fn first_difference(a: &Value, b: &Value, at: &str) -> Option<String> {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let keys: std::collections::BTreeSet<_> = x.keys().chain(y.keys()).collect();
            keys.into_iter().find_map(|k| match (x.get(k), y.get(k)) {
                (Some(p), Some(q)) => first_difference(p, q, &format!("{at}.{k}")),
                (p, q) => Some(format!("{at}.{k}: {p:?} against {q:?}")),
            })
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(k, (p, q))| first_difference(p, q, &format!("{at}[{k}]"))),
        _ if a == b => None,
        _ => Some(format!("{at}: {a} against {b}")),
    }
}

/// Asserts that `text` parses to what the text of `want` parses to (serde_json's parser may
/// be off by an ulp, the same way for both), naming the first difference.
fn assert_text_is(text: &str, want: &Value, what: &str) {
    if let Some(d) = first_difference(&parse(text), &parse(&want.to_string()), "") {
        panic!("{what}: {d}");
    }
}

fn parse(text: &str) -> Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"))
}

#[test]
fn the_text_is_the_value_tree_written_out() {
    for name in [
        "grid16.toml",
        "paper-fig1-trapped.toml",
        "leader-follower.toml",
        "paper-fig2-unicycle.toml",
    ] {
        let scn = shipped(name);
        let style = SceneStyle::new(&scn);
        let robots = states(&scn);
        // Every other robot turned (a unicycle's heading), the rest along their velocity.
        let headings: Vec<Option<f64>> = (0..robots.len())
            .map(|k| (k % 2 == 1).then_some(0.25 - k as f64))
            .collect();
        let robots = (robots.as_slice(), headings.as_slice());
        for seconds in [0.0, 0.005, 12.345678901, 1e6 + 0.25] {
            let entity = scene::robots_entity(&scn, &style, seconds, robots);

            let mut text = String::new();
            robots_update(&mut text, &scn, &style, seconds, robots);
            let want = json!({"deletions": [], "entities": [entity]});
            assert_text_is(&text, &want, &format!("{name} at {seconds} s"));

            let scenario = scene::static_entity(&scn, &style);
            let mut live = String::from("left from the tick before");
            with_first_entity(&mut live, &scenario.to_string(), &text);
            let want = json!({"deletions": [], "entities": [scenario, entity]});
            assert_text_is(&live, &want, &format!("{name} at {seconds} s, live"));

            let mut text = String::new();
            poses(&mut text, seconds, robots);
            let want = scene::poses(seconds, robots);
            assert_text_is(&text, &want, &format!("{name} poses at {seconds} s"));
        }
    }
}

#[test]
fn an_empty_swarm_and_a_still_one_are_valid_json() {
    let scn = shipped("grid16.toml");
    let style = SceneStyle::new(&scn);
    let mut still = states(&scn);
    for s in &mut still {
        s.velocity = [0.0, 0.0];
    }
    let mut text = String::new();
    robots_update(&mut text, &scn, &style, 1.0, (&still, &[]));
    let value = parse(&text);
    assert_eq!(value["entities"][0]["arrows"], json!([]), "{text}");
    assert_eq!(
        value["entities"][0]["texts"].as_array().map(Vec::len),
        Some(still.len())
    );
    let mut text = String::new();
    poses(&mut text, 1.0, (&[], &[]));
    assert_eq!(parse(&text)["poses"], json!([]));
}
