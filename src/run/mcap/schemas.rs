//! The JSON schemas of the recording's Foxglove channels, written for the fields this
//! project sends. Foxglove recognises a channel by its schema name (`foxglove.SceneUpdate`,
//! `foxglove.PosesInFrame`, `foxglove.Log`); the schema text describes the JSON it gets.

/// `foxglove.Time` / `foxglove.Duration`: seconds and nanoseconds.
const TIME: &str =
    r#"{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}}"#;
/// `foxglove.Vector3` / `foxglove.Point3`.
const XYZ: &str = r#"{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}}"#;
/// `foxglove.Quaternion`.
const QUAT: &str = r#"{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}}"#;
/// `foxglove.Color`.
const COLOR: &str = r#"{"type":"object","properties":{"r":{"type":"number"},"g":{"type":"number"},"b":{"type":"number"},"a":{"type":"number"}}}"#;

/// `foxglove.Pose`.
fn pose() -> String {
    format!(r#"{{"type":"object","properties":{{"position":{XYZ},"orientation":{QUAT}}}}}"#)
}

/// The schema of `foxglove.SceneUpdate` as this project fills it: cylinders (robots,
/// obstacles, sensing discs), arrows (velocities), spheres (goals, targets), lines (edges)
/// and texts (ids).
pub(crate) fn scene_update() -> String {
    let pose = pose();
    let cylinder = format!(
        r#"{{"type":"object","properties":{{"pose":{pose},"size":{XYZ},"bottom_scale":{{"type":"number"}},"top_scale":{{"type":"number"}},"color":{COLOR}}}}}"#
    );
    let arrow = format!(
        r#"{{"type":"object","properties":{{"pose":{pose},"shaft_length":{{"type":"number"}},"shaft_diameter":{{"type":"number"}},"head_length":{{"type":"number"}},"head_diameter":{{"type":"number"}},"color":{COLOR}}}}}"#
    );
    let sphere = format!(
        r#"{{"type":"object","properties":{{"pose":{pose},"size":{XYZ},"color":{COLOR}}}}}"#
    );
    let line = format!(
        r#"{{"type":"object","properties":{{"type":{{"type":"integer"}},"pose":{pose},"thickness":{{"type":"number"}},"scale_invariant":{{"type":"boolean"}},"points":{{"type":"array","items":{XYZ}}},"color":{COLOR},"colors":{{"type":"array","items":{COLOR}}},"indices":{{"type":"array","items":{{"type":"integer"}}}}}}}}"#
    );
    let text = format!(
        r#"{{"type":"object","properties":{{"pose":{pose},"billboard":{{"type":"boolean"}},"font_size":{{"type":"number"}},"scale_invariant":{{"type":"boolean"}},"color":{COLOR},"text":{{"type":"string"}}}}}}"#
    );
    let list = |item: &str| format!(r#"{{"type":"array","items":{item}}}"#);
    let entity = format!(
        r#"{{"type":"object","properties":{{"timestamp":{TIME},"frame_id":{{"type":"string"}},"id":{{"type":"string"}},"lifetime":{TIME},"frame_locked":{{"type":"boolean"}},"metadata":{{"type":"array","items":{{"type":"object","properties":{{"key":{{"type":"string"}},"value":{{"type":"string"}}}}}}}},"arrows":{},"cubes":{{"type":"array"}},"spheres":{},"cylinders":{},"lines":{},"triangles":{{"type":"array"}},"texts":{},"models":{{"type":"array"}}}}}}"#,
        list(&arrow),
        list(&sphere),
        list(&cylinder),
        list(&line),
        list(&text)
    );
    format!(
        r#"{{"title":"foxglove.SceneUpdate","type":"object","properties":{{"deletions":{{"type":"array"}},"entities":{}}}}}"#,
        list(&entity)
    )
}

/// The schema of `foxglove.PosesInFrame`: every robot's pose at one tick.
pub(crate) fn poses_in_frame() -> String {
    format!(
        r#"{{"title":"foxglove.PosesInFrame","type":"object","properties":{{"timestamp":{TIME},"frame_id":{{"type":"string"}},"poses":{{"type":"array","items":{}}}}}}}"#,
        pose()
    )
}

/// The schema of `foxglove.Log`: the verdict, faults and restarts.
pub(crate) fn log() -> String {
    format!(
        r#"{{"title":"foxglove.Log","type":"object","properties":{{"timestamp":{TIME},"level":{{"type":"integer"}},"message":{{"type":"string"}},"name":{{"type":"string"}},"file":{{"type":"string"}},"line":{{"type":"integer"}}}}}}"#
    )
}

/// The schema of the run's own text channels (config, outcome): one string, and for the
/// config the run's name.
pub(crate) fn text() -> String {
    r#"{"title":"swarm.Text","type":"object","properties":{"text":{"type":"string"},"name":{"type":"string"}}}"#.into()
}

/// The schema of an agent's recorded observation: its tick, own position and entries.
pub(crate) fn observation() -> String {
    format!(
        r#"{{"title":"swarm.Observation","type":"object","properties":{{"tick":{{"type":"integer"}},"robot":{{"type":"integer"}},"position":{XYZ},"entries":{{"type":"array","items":{{"type":"object","properties":{{"id":{{"type":"integer"}},"flags":{{"type":"integer"}},"x":{{"type":"number"}},"y":{{"type":"number"}},"radius":{{"type":"number"}},"offset":{XYZ}}}}}}}}}}}"#
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_schema_is_valid_json_with_its_title() {
        for (schema, title) in [
            (super::scene_update(), "foxglove.SceneUpdate"),
            (super::poses_in_frame(), "foxglove.PosesInFrame"),
            (super::log(), "foxglove.Log"),
            (super::text(), "swarm.Text"),
            (super::observation(), "swarm.Observation"),
        ] {
            let v: serde_json::Value = serde_json::from_str(&schema).expect(title);
            assert_eq!(v["title"], title);
        }
    }
}
