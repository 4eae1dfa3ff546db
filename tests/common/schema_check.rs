//! A recording checked against the JSON schemas the tests carry: the official Foxglove
//! schemas in `tests/fixtures/foxglove-schemas/` (source and version in its README) and the
//! schemas the recording embeds for its own channels. The validator knows exactly the
//! keywords those schemas use (`type`, `properties`, `required`, `items`, `oneOf` with
//! `const`, `minimum`, `maximum`, and the annotations) and fails on any other, so a schema
//! that starts using a new keyword cannot pass unchecked.

use std::collections::BTreeMap;
use std::path::Path;

use serde_json::Value;

/// Keywords that only annotate.
const ANNOTATIONS: [&str; 4] = ["title", "description", "$comment", "contentEncoding"];

/// The official schema named `name` (e.g. `foxglove.SceneUpdate`) as the tests carry it.
pub fn official(name: &str) -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/foxglove-schemas")
        .join(format!("{name}.json"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    serde_json::from_str(&text).unwrap()
}

/// Where `value` breaks `schema`, as a list of `path: what` (empty: it validates).
pub fn violations(schema: &Value, value: &Value) -> Vec<String> {
    let mut out = Vec::new();
    check(schema, value, "$", &mut out);
    out
}

fn type_matches(name: &str, v: &Value) -> bool {
    match name {
        "object" => v.is_object(),
        "array" => v.is_array(),
        "string" => v.is_string(),
        "boolean" => v.is_boolean(),
        "null" => v.is_null(),
        "number" => v.is_number(),
        "integer" => v.is_u64() || v.is_i64(),
        other => panic!("unknown type {other}"),
    }
}

fn check(schema: &Value, v: &Value, at: &str, out: &mut Vec<String>) {
    let Some(keys) = schema.as_object() else {
        panic!("{at}: schema is not an object: {schema}");
    };
    for (key, rule) in keys {
        match key.as_str() {
            k if ANNOTATIONS.contains(&k) => {}
            "type" => {
                let names: Vec<&str> = match rule {
                    Value::String(s) => vec![s.as_str()],
                    Value::Array(a) => a.iter().filter_map(Value::as_str).collect(),
                    _ => panic!("{at}: type {rule}"),
                };
                if !names.iter().any(|n| type_matches(n, v)) {
                    out.push(format!("{at}: {v} is not {names:?}"));
                }
            }
            "properties" => {
                if let (Some(props), Some(obj)) = (rule.as_object(), v.as_object()) {
                    for (name, sub) in props {
                        if let Some(field) = obj.get(name) {
                            check(sub, field, &format!("{at}.{name}"), out);
                        }
                    }
                }
            }
            "required" => {
                if let Some(obj) = v.as_object() {
                    for name in rule.as_array().unwrap().iter().filter_map(Value::as_str) {
                        if !obj.contains_key(name) {
                            out.push(format!("{at}: no {name}"));
                        }
                    }
                }
            }
            "items" => {
                if let Some(items) = v.as_array() {
                    for (k, item) in items.iter().enumerate() {
                        check(rule, item, &format!("{at}[{k}]"), out);
                    }
                }
            }
            "oneOf" => {
                let matching = rule
                    .as_array()
                    .unwrap()
                    .iter()
                    .filter(|alt| violations(alt, v).is_empty())
                    .count();
                if matching != 1 {
                    out.push(format!("{at}: {v} matches {matching} of oneOf"));
                }
            }
            "const" => {
                if rule != v && rule.as_f64().is_none_or(|c| v.as_f64() != Some(c)) {
                    out.push(format!("{at}: {v} is not {rule}"));
                }
            }
            "minimum" => {
                if v.as_f64().is_some_and(|x| x < rule.as_f64().unwrap()) {
                    out.push(format!("{at}: {v} < {rule}"));
                }
            }
            "maximum" => {
                if v.as_f64().is_some_and(|x| x > rule.as_f64().unwrap()) {
                    out.push(format!("{at}: {v} > {rule}"));
                }
            }
            other => panic!("{at}: the checker does not know keyword {other}"),
        }
    }
}

/// Every message of the recording `path`, checked: each channel has a JSON schema; a
/// `foxglove.*` channel's schema equals the official one; every message validates against
/// it. Returns the messages checked per topic; panics naming the first that does not.
pub fn check_recording(path: &Path) -> BTreeMap<String, usize> {
    let bytes = std::fs::read(path).unwrap();
    let mut counts = BTreeMap::new();
    let mut schemas: BTreeMap<String, Value> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let topic = m.channel.topic.clone();
        assert_eq!(m.channel.message_encoding, "json", "{topic}");
        let schema = schemas.entry(topic.clone()).or_insert_with(|| {
            let s = m
                .channel
                .schema
                .as_ref()
                .unwrap_or_else(|| panic!("{topic} has no schema"));
            assert_eq!(s.encoding, "jsonschema", "{topic}");
            let embedded: Value = serde_json::from_slice(&s.data).unwrap();
            if s.name.starts_with("foxglove.") {
                assert_eq!(
                    embedded,
                    official(&s.name),
                    "{topic}: the embedded {} is not the official schema",
                    s.name
                );
            }
            embedded
        });
        let value: Value = serde_json::from_slice(&m.data)
            .unwrap_or_else(|e| panic!("{topic}: message {}: {e}", m.sequence));
        let bad = violations(schema, &value);
        assert!(
            bad.is_empty(),
            "{}: {topic} message {}: {bad:?}",
            path.display(),
            m.sequence
        );
        *counts.entry(topic).or_insert(0) += 1;
    }
    counts
}
