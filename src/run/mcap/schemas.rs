//! The JSON schemas of the recording's channels. Foxglove's own (`foxglove.SceneUpdate`,
//! `foxglove.PosesInFrame`, `foxglove.Log`) are the official schemas of `@foxglove/schemas`
//! as published (in `foxglove/`, minified), so a player checks the messages against exactly
//! what it expects; the run's own (`swarm.Text`, `swarm.Observation`) are written here,
//! `swarm.State` and `swarm.Motion` beside their writers.

/// The version of the npm package `@foxglove/schemas` whose JSON schemas the recording
/// embeds (docs/guides/foxglove.md names it too).
pub const FOXGLOVE_SCHEMAS_VERSION: &str = "2.1.0";

/// The official JSON schema of `foxglove.SceneUpdate` ([`FOXGLOVE_SCHEMAS_VERSION`]).
pub(crate) fn scene_update() -> String {
    include_str!("foxglove/SceneUpdate.json").into()
}

/// The official JSON schema of `foxglove.PosesInFrame` ([`FOXGLOVE_SCHEMAS_VERSION`]).
pub(crate) fn poses_in_frame() -> String {
    include_str!("foxglove/PosesInFrame.json").into()
}

/// The official JSON schema of `foxglove.Log` ([`FOXGLOVE_SCHEMAS_VERSION`]).
pub(crate) fn log() -> String {
    include_str!("foxglove/Log.json").into()
}

/// The schema of the run's own text channels (config, outcome): one string, and for the
/// config the run's name.
pub(crate) fn text() -> String {
    r#"{"title":"swarm.Text","type":"object","properties":{"text":{"type":"string"},"name":{"type":"string"}}}"#.into()
}

/// The schema of an agent's recorded observation: its tick, own position and entries.
pub(crate) fn observation() -> String {
    const XYZ: &str = r#"{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}}"#;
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
            (super::super::state_text::schema(), "swarm.State"),
            (super::super::motion_text::schema(), "swarm.Motion"),
        ] {
            let v: serde_json::Value = serde_json::from_str(&schema).expect(title);
            assert_eq!(v["title"], title);
        }
    }
}
