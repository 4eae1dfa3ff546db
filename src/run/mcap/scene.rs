//! What Foxglove draws: the run's scene as `foxglove.SceneUpdate` entities in the `world`
//! frame (x, y in the plane, z up): a static entity with the obstacles, goals and formation
//! targets, and one entity per drawn tick with every robot's body, sensing disc, velocity
//! arrow and id, and the communication edges.

use serde_json::{json, Value};

use crate::config::model::Scenario;
#[cfg(test)]
use crate::{config::model::Task, wire::messages::RobotState};

/// The frame every entity is drawn in.
pub(crate) const FRAME: &str = "world";

/// A `foxglove.Time` (or `Duration`) of `seconds` simulated time.
pub(crate) fn time(seconds: f64) -> Value {
    let (sec, nsec) = time_parts(seconds);
    json!({"sec": sec, "nsec": nsec})
}

/// The whole seconds and nanoseconds of a `foxglove.Time` of `seconds` (none before 0).
pub(crate) fn time_parts(seconds: f64) -> (u64, u64) {
    let seconds = seconds.max(0.0);
    let sec = seconds.floor();
    let nsec = ((seconds - sec) * 1e9).round().min(999_999_999.0);
    (sec as u64, nsec as u64)
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Value {
    json!({"r": r, "g": g, "b": b, "a": a})
}

fn pose(x: f64, y: f64, yaw: f64) -> Value {
    json!({
        "position": {"x": x, "y": y, "z": 0.0},
        "orientation": {"x": 0.0, "y": 0.0, "z": (yaw / 2.0).sin(), "w": (yaw / 2.0).cos()}
    })
}

fn disc([x, y, yaw]: [f64; 3], radius: f64, height: f64, c: Value) -> Value {
    json!({
        "pose": pose(x, y, yaw),
        "size": {"x": 2.0 * radius, "y": 2.0 * radius, "z": height},
        "bottom_scale": 1.0, "top_scale": 1.0, "color": c
    })
}

fn entity(id: &str, seconds: f64, parts: Value) -> Value {
    let mut e = json!({
        "timestamp": time(seconds), "frame_id": FRAME, "id": id, "lifetime": time(0.0),
        "frame_locked": false, "metadata": [], "arrows": [], "cubes": [], "spheres": [],
        "cylinders": [], "lines": [], "triangles": [], "texts": [], "models": []
    });
    if let (Some(e), Some(parts)) = (e.as_object_mut(), parts.as_object()) {
        for (k, v) in parts {
            e.insert(k.clone(), v.clone());
        }
    }
    e
}

/// How the scene is drawn: sizes derived once from the scenario.
pub(crate) struct SceneStyle {
    /// Drawn body radius (the navigation robot is a point: drawn at 1 % of the scene).
    pub(crate) body: f64,
    /// Radius at which two robots' centres sense each other (or a point robot senses).
    pub(crate) sensing: f64,
    /// Seconds of motion an arrow shows (capped at a tenth of the scene).
    pub(crate) extent: f64,
}

impl SceneStyle {
    /// The style of `scn`'s scene.
    pub(crate) fn new(scn: &Scenario) -> Self {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        let mut grow = |x: f64, y: f64, r: f64| {
            lo = [lo[0].min(x - r), lo[1].min(y - r)];
            hi = [hi[0].max(x + r), hi[1].max(y + r)];
        };
        for r in &scn.robots {
            grow(r.start.x, r.start.y, 0.0);
            if let Some(g) = r.goal {
                grow(g.x, g.y, 0.0);
            }
        }
        for o in scn.obstacles() {
            grow(o.center.x, o.center.y, o.radius);
        }
        for t in scn.formation_targets().unwrap_or_default() {
            grow(t.x, t.y, 0.0);
        }
        let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-9);
        let r0 = scn.robot_radius();
        let d = scn.sensing_threshold;
        Self {
            body: if r0 > 0.0 { r0 } else { 0.01 * extent },
            sensing: (d + 4.0 * r0 * r0).sqrt(),
            extent,
        }
    }
}

/// The entity that never changes: obstacles (with their sensing bands), goals, targets.
pub(crate) fn static_entity(scn: &Scenario, style: &SceneStyle) -> Value {
    let d = scn.sensing_threshold;
    let mut cylinders = Vec::new();
    for o in scn.obstacles() {
        cylinders.push(disc(
            [o.center.x, o.center.y, 0.0],
            o.radius,
            0.02 * style.extent,
            color(0.45, 0.45, 0.45, 1.0),
        ));
        let band = (d + o.radius * o.radius).sqrt();
        cylinders.push(disc(
            [o.center.x, o.center.y, 0.0],
            band,
            0.001 * style.extent,
            color(0.5, 0.5, 0.5, 0.15),
        ));
    }
    let mut spheres = Vec::new();
    let dot = |x: f64, y: f64, c: Value| json!({"pose": pose(x, y, 0.0), "size": {"x": style.body, "y": style.body, "z": style.body}, "color": c});
    for r in &scn.robots {
        if let Some(g) = r.goal {
            spheres.push(dot(g.x, g.y, color(0.9, 0.7, 0.0, 1.0)));
        }
    }
    for t in scn.formation_targets().unwrap_or_default() {
        spheres.push(dot(t.x, t.y, color(0.2, 0.6, 0.2, 0.6)));
    }
    entity(
        "scenario",
        0.0,
        json!({"cylinders": cylinders, "spheres": spheres}),
    )
}

/// The robots at one tick: bodies, sensing discs, velocity arrows, ids, and the edges. The
/// run writes this text directly ([`super::scene_text`]); this value tree is what the text
/// must parse to.
#[cfg(test)]
pub(crate) fn robots_entity(
    scn: &Scenario,
    style: &SceneStyle,
    seconds: f64,
    (robots, headings): (&[RobotState], &[Option<f64>]),
) -> Value {
    let mut cylinders = Vec::with_capacity(2 * robots.len());
    let mut arrows = Vec::with_capacity(robots.len());
    let mut texts = Vec::with_capacity(robots.len());
    for (k, r) in robots.iter().enumerate() {
        let [x, y] = r.position;
        cylinders.push(disc(
            [x, y, headings.get(k).copied().flatten().unwrap_or(0.0)],
            style.body,
            0.01 * style.extent,
            color(0.12, 0.47, 0.71, 1.0),
        ));
        cylinders.push(disc(
            [x, y, 0.0],
            style.sensing,
            0.0005 * style.extent,
            color(0.12, 0.47, 0.71, 0.08),
        ));
        let [vx, vy] = r.velocity;
        let speed = (vx * vx + vy * vy).sqrt();
        if speed > 0.0 {
            let length = speed.min(0.1 * style.extent);
            arrows.push(json!({
                "pose": pose(x, y, vy.atan2(vx)), "shaft_length": 0.8 * length,
                "shaft_diameter": 0.2 * style.body, "head_length": 0.2 * length,
                "head_diameter": 0.5 * style.body, "color": color(0.84, 0.15, 0.16, 1.0)
            }));
        }
        texts.push(json!({
            "pose": pose(x, y + 1.5 * style.body, 0.0), "billboard": true, "font_size": 12.0,
            "scale_invariant": true, "color": color(0.0, 0.0, 0.0, 1.0), "text": r.id.to_string()
        }));
    }
    let mut lines = Vec::new();
    if let Task::Formation { edges, .. } = &scn.task {
        let mut points = Vec::with_capacity(2 * edges.len());
        for e in edges {
            for k in [e.i, e.j] {
                let [x, y] = robots[k].position;
                points.push(json!({"x": x, "y": y, "z": 0.0}));
            }
        }
        lines.push(json!({
            "type": 2, "pose": pose(0.0, 0.0, 0.0), "thickness": 1.5, "scale_invariant": true,
            "points": points, "color": color(0.3, 0.3, 0.3, 0.6), "colors": [], "indices": []
        }));
    }
    entity(
        "robots",
        seconds,
        json!({"cylinders": cylinders, "arrows": arrows, "texts": texts, "lines": lines}),
    )
}

/// Every robot's pose at one tick (`foxglove.PosesInFrame`): a unicycle's along its
/// heading, the others' along their velocity (the value [`super::scene_text::poses`] writes
/// as text).
#[cfg(test)]
pub(crate) fn poses(seconds: f64, (robots, headings): (&[RobotState], &[Option<f64>])) -> Value {
    let poses: Vec<Value> = robots
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let along = r.velocity[1].atan2(r.velocity[0]);
            pose(
                r.position[0],
                r.position[1],
                headings.get(k).copied().flatten().unwrap_or(along),
            )
        })
        .collect();
    json!({"timestamp": time(seconds), "frame_id": FRAME, "poses": poses})
}
