//! The scene of a drawn tick written straight as JSON text: the same `foxglove.SceneUpdate`
//! and `foxglove.PosesInFrame` messages as [`super::scene`] describes, without building a
//! `serde_json::Value` tree first.
//!
//! At 1,024 robots a drawn tick is about 4,000 objects; as a `Value` tree that is some
//! hundred thousand small allocations and map insertions, then their serialization and
//! their release. That took 97 % of the supervisor's time in `configs/grid1024.toml` and
//! held the world to about 12 ticks a second through the state stream's backpressure.
//! Numbers are written as `serde_json` writes them (`ryu`'s shortest form, `null` for a
//! value that is not finite), so the text parses to exactly the value tree the `json!`
//! builders made; the tests compare the two.

use std::fmt::Write as _;

use crate::config::model::{Scenario, Task};
use crate::run::mcap::scene::{time_parts, SceneStyle, FRAME};
use crate::wire::messages::RobotState;

/// Appends a number as `serde_json` writes an `f64` (shortest round-trip text; `null` for
/// a value that is not finite).
pub(crate) fn num(out: &mut String, x: f64) {
    if x.is_finite() {
        out.push_str(ryu::Buffer::new().format_finite(x));
    } else {
        out.push_str("null");
    }
}

/// Appends a `foxglove.Time` of `seconds` (as [`super::scene::time`]).
pub(crate) fn time(out: &mut String, seconds: f64) {
    let (sec, nsec) = time_parts(seconds);
    let _ = write!(out, r#"{{"sec":{sec},"nsec":{nsec}}}"#);
}

fn color(out: &mut String, [r, g, b, a]: [f64; 4]) {
    out.push_str(r#"{"r":"#);
    num(out, r);
    out.push_str(r#","g":"#);
    num(out, g);
    out.push_str(r#","b":"#);
    num(out, b);
    out.push_str(r#","a":"#);
    num(out, a);
    out.push('}');
}

fn pose(out: &mut String, x: f64, y: f64, yaw: f64) {
    out.push_str(r#"{"position":{"x":"#);
    num(out, x);
    out.push_str(r#","y":"#);
    num(out, y);
    out.push_str(r#","z":0.0},"orientation":{"x":0.0,"y":0.0,"z":"#);
    num(out, (yaw / 2.0).sin());
    out.push_str(r#","w":"#);
    num(out, (yaw / 2.0).cos());
    out.push_str("}}");
}

fn disc(out: &mut String, [x, y, yaw]: [f64; 3], radius: f64, height: f64, c: [f64; 4]) {
    out.push_str(r#"{"pose":"#);
    pose(out, x, y, yaw);
    out.push_str(r#","size":{"x":"#);
    num(out, 2.0 * radius);
    out.push_str(r#","y":"#);
    num(out, 2.0 * radius);
    out.push_str(r#","z":"#);
    num(out, height);
    out.push_str(r#"},"bottom_scale":1.0,"top_scale":1.0,"color":"#);
    color(out, c);
    out.push('}');
}

/// Appends `items` as a JSON array, each written by `item` (which returns false to skip it).
fn array<T>(out: &mut String, items: &[T], mut item: impl FnMut(&mut String, &T) -> bool) {
    out.push('[');
    let mut first = true;
    for t in items {
        let mark = out.len();
        if !first {
            out.push(',');
        }
        if item(out, t) {
            first = false;
        } else {
            out.truncate(mark);
        }
    }
    out.push(']');
}

const BODY: [f64; 4] = [0.12, 0.47, 0.71, 1.0];
const SENSING: [f64; 4] = [0.12, 0.47, 0.71, 0.08];
const ARROW: [f64; 4] = [0.84, 0.15, 0.16, 1.0];
const TEXT: [f64; 4] = [0.0, 0.0, 0.0, 1.0];
const EDGE: [f64; 4] = [0.3, 0.3, 0.3, 0.6];

/// Appends the robots' entity of one tick: bodies (a unicycle's turned to its heading,
/// `headings[k]`; the others' unturned), sensing discs, velocity arrows, ids and the
/// formation's edges (the text of [`super::scene::robots_entity`]'s value).
pub(crate) fn robots_entity(
    out: &mut String,
    scn: &Scenario,
    style: &SceneStyle,
    seconds: f64,
    (robots, headings): (&[RobotState], &[Option<f64>]),
) {
    out.push_str(r#"{"timestamp":"#);
    time(out, seconds);
    let _ = write!(out, r#","frame_id":"{FRAME}","id":"robots","lifetime":"#);
    time(out, 0.0);
    out.push_str(r#","frame_locked":false,"metadata":[],"cubes":[],"spheres":[],"#);
    out.push_str(r#""triangles":[],"models":[],"cylinders":["#);
    for (k, r) in robots.iter().enumerate() {
        let [x, y] = r.position;
        if k > 0 {
            out.push(',');
        }
        let yaw = headings.get(k).copied().flatten().unwrap_or(0.0);
        disc(out, [x, y, yaw], style.body, 0.01 * style.extent, BODY);
        out.push(',');
        disc(
            out,
            [x, y, 0.0],
            style.sensing,
            0.0005 * style.extent,
            SENSING,
        );
    }
    out.push_str(r#"],"arrows":"#);
    array(out, robots, |out, r| {
        let [x, y] = r.position;
        let [vx, vy] = r.velocity;
        let speed = (vx * vx + vy * vy).sqrt();
        // Only a moving robot has an arrow (a speed that is not a number has none either).
        let moving = speed > 0.0;
        if !moving {
            return false;
        }
        let length = speed.min(0.1 * style.extent);
        out.push_str(r#"{"pose":"#);
        pose(out, x, y, vy.atan2(vx));
        out.push_str(r#","shaft_length":"#);
        num(out, 0.8 * length);
        out.push_str(r#","shaft_diameter":"#);
        num(out, 0.2 * style.body);
        out.push_str(r#","head_length":"#);
        num(out, 0.2 * length);
        out.push_str(r#","head_diameter":"#);
        num(out, 0.5 * style.body);
        out.push_str(r#","color":"#);
        color(out, ARROW);
        out.push('}');
        true
    });
    out.push_str(r#","texts":"#);
    array(out, robots, |out, r| {
        let [x, y] = r.position;
        out.push_str(r#"{"pose":"#);
        pose(out, x, y + 1.5 * style.body, 0.0);
        out.push_str(r#","billboard":true,"font_size":12.0,"scale_invariant":true,"color":"#);
        color(out, TEXT);
        let _ = write!(out, r#","text":"{}"}}"#, r.id);
        true
    });
    out.push_str(r#","lines":["#);
    if let Task::Formation { edges, .. } = &scn.task {
        out.push_str(r#"{"type":2,"pose":"#);
        pose(out, 0.0, 0.0, 0.0);
        out.push_str(r#","thickness":1.5,"scale_invariant":true,"points":"#);
        array(out, edges, |out, e| {
            for (n, k) in [e.i, e.j].into_iter().enumerate() {
                let [x, y] = robots[k].position;
                out.push_str(if n == 0 { r#"{"x":"# } else { r#",{"x":"# });
                num(out, x);
                out.push_str(r#","y":"#);
                num(out, y);
                out.push_str(r#","z":0.0}"#);
            }
            true
        });
        out.push_str(r#","color":"#);
        color(out, EDGE);
        out.push_str(r#","colors":[],"indices":[]}"#);
    }
    out.push_str("]}");
}

/// How every update of [`robots_update`] begins, up to its first entity.
const UPDATE_HEAD: &str = r#"{"deletions":[],"entities":["#;

/// Appends one tick's `foxglove.SceneUpdate`: no deletions, the robots' entity
/// ([`robots_entity`]).
pub(crate) fn robots_update(
    out: &mut String,
    scn: &Scenario,
    style: &SceneStyle,
    seconds: f64,
    drawn: (&[RobotState], &[Option<f64>]),
) {
    out.push_str(UPDATE_HEAD);
    robots_entity(out, scn, style, seconds, drawn);
    out.push_str("]}");
}

/// Writes into `out` the update `update` (made by [`robots_update`]) with the entity `first`
/// (JSON text: the static scenario, for the live view) in front of its own, copied rather
/// than drawn again.
pub(crate) fn with_first_entity(out: &mut String, first: &str, update: &str) {
    let rest = update
        .strip_prefix(UPDATE_HEAD)
        .expect("an update of robots_update");
    out.clear();
    out.push_str(UPDATE_HEAD);
    out.push_str(first);
    out.push(',');
    out.push_str(rest);
}

/// Appends every robot's pose at one tick (`foxglove.PosesInFrame`): a unicycle's along its
/// heading (`headings[k]`), the others' along their velocity (the text of
/// [`super::scene::poses`]'s value).
pub(crate) fn poses(
    out: &mut String,
    seconds: f64,
    (robots, headings): (&[RobotState], &[Option<f64>]),
) {
    out.push_str(r#"{"timestamp":"#);
    time(out, seconds);
    let _ = write!(out, r#","frame_id":"{FRAME}","poses":"#);
    let mut k = 0;
    array(out, robots, |out, r| {
        let yaw = headings.get(k).copied().flatten();
        k += 1;
        pose(
            out,
            r.position[0],
            r.position[1],
            yaw.unwrap_or_else(|| r.velocity[1].atan2(r.velocity[0])),
        );
        true
    });
    out.push('}');
}

#[cfg(test)]
#[path = "scene_text_tests.rs"]
mod tests;
