//! `/swarm/state` as JSON text (schema `swarm.State`): one message per tick, the robots'
//! fields as columns in index order ([`columns`]),
//! `{"tick":N,"id":[..],"status":[..],"x":[..],"y":[..],"vx":[..],"vy":[..]}`.
//!
//! Numbers are the shortest text that reads back to
//! the same `f64` (`ryu`; `null` for a value that is not finite), and the reader here parses
//! them with the standard library's correctly rounded parser, so a replay gets every state
//! back to the bit (a NaN reads back as NaN) and rebuilds `trajectory.csv` byte for byte.

use crate::run::mcap::columns::{self, column, real};
use crate::run::mcap::scene_text::num;
use crate::wire::messages::RobotState;

/// The columns after the tick, in the order they are written.
const COLUMNS: [&str; 6] = ["id", "status", "x", "y", "vx", "vy"];

/// Writes into `out` tick `tick`'s state message.
pub(crate) fn write(out: &mut String, tick: u64, robots: &[RobotState]) {
    let mut ints = itoa::Buffer::new();
    out.clear();
    out.push_str("{\"tick\":");
    out.push_str(ints.format(tick));
    column(out, COLUMNS[0], robots, |o, r| {
        o.push_str(ints.format(r.id))
    });
    column(out, COLUMNS[1], robots, |o, r| {
        o.push_str(ints.format(r.status))
    });
    column(out, COLUMNS[2], robots, |o, r| num(o, r.position[0]));
    column(out, COLUMNS[3], robots, |o, r| num(o, r.position[1]));
    column(out, COLUMNS[4], robots, |o, r| num(o, r.velocity[0]));
    column(out, COLUMNS[5], robots, |o, r| num(o, r.velocity[1]));
    out.push('}');
}

/// Reads a state message as [`write`] writes it (whitespace between tokens allowed; the
/// keys in that order): the tick and one `RobotState` per robot.
pub(crate) fn parse(data: &[u8]) -> Result<(u64, Vec<RobotState>), String> {
    let (tick, columns) = columns::read(data)?;
    let names: Vec<&str> = columns.iter().map(|(name, _)| *name).collect();
    if names != COLUMNS {
        return Err(format!("columns {names:?}, expected {COLUMNS:?}"));
    }
    let int = |name: &str, v: &str| {
        v.parse::<u32>()
            .map_err(|_| format!("{name} value {v:?} is not a u32"))
    };
    let c: Vec<&Vec<&str>> = columns.iter().map(|(_, values)| values).collect();
    let robots = (0..c[0].len())
        .map(|k| {
            Ok(RobotState {
                id: int("id", c[0][k])?,
                status: int("status", c[1][k])?,
                position: [real("x", c[2][k])?, real("y", c[3][k])?],
                velocity: [real("vx", c[4][k])?, real("vy", c[5][k])?],
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    Ok((tick, robots))
}

/// The schema of `/swarm/state` (`swarm.State`, JSON Schema).
pub(crate) fn schema() -> String {
    let ints = r#"{"type":"array","items":{"type":"integer","minimum":0}"#;
    let reals = r#"{"type":"array","items":{"type":["number","null"]}"#;
    format!(
        concat!(
            r#"{{"title":"swarm.State","description":"One tick of the world's state, the robots in index order (null: a value that is not finite)","type":"object","properties":{{"#,
            r#""tick":{{"type":"integer","minimum":0,"description":"The tick k (its time is k·dt)"}},"#,
            r#""id":{ints},"description":"Each robot's id as in the config"}},"#,
            r#""status":{ints},"description":"What the world did with each robot's command (docs/PROTOCOL.md)"}},"#,
            r#""x":{reals},"description":"Position x, m"}},"y":{reals},"description":"Position y, m"}},"#,
            r#""vx":{reals},"description":"Velocity x applied from tick k to k+1, m/s"}},"#,
            r#""vy":{reals},"description":"Velocity y applied from tick k to k+1, m/s"}}}},"#,
            r#""required":["tick","id","status","x","y","vx","vy"]}}"#
        ),
        ints = ints,
        reals = reals
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn robot() -> impl Strategy<Value = RobotState> {
        let real = prop_oneof![
            any::<f64>(),
            Just(-0.0),
            Just(f64::MIN_POSITIVE),
            Just(5e-324)
        ];
        (
            any::<u32>(),
            any::<u32>(),
            real.clone(),
            real.clone(),
            real.clone(),
            real,
        )
            .prop_map(|(id, status, x, y, vx, vy)| RobotState {
                id,
                status,
                position: [x, y],
                velocity: [vx, vy],
            })
    }

    proptest! {
        #[test]
        fn every_state_reads_back_to_the_bit(tick in any::<u64>(), robots in prop::collection::vec(robot(), 0..20)) {
            let mut text = String::new();
            write(&mut text, tick, &robots);
            let _: serde_json::Value = serde_json::from_str(&text).expect("valid JSON");
            let (t, back) = parse(text.as_bytes()).expect("parses");
            prop_assert_eq!(t, tick);
            prop_assert_eq!(back.len(), robots.len());
            for (a, b) in robots.iter().zip(&back) {
                prop_assert_eq!((a.id, a.status), (b.id, b.status));
                for (p, q) in a.position.iter().chain(&a.velocity).zip(b.position.iter().chain(&b.velocity)) {
                    if p.is_finite() {
                        prop_assert_eq!(p.to_bits(), q.to_bits());
                    } else {
                        prop_assert!(q.is_nan());
                    }
                }
            }
        }
    }

    #[test]
    fn a_state_with_spaces_reads_and_a_short_column_is_refused() {
        let spaced = br#"{ "tick": 3, "id": [1, 2], "status": [0, 0], "x": [0.5, 1.0],
            "y": [2.0, 3.0], "vx": [0.0, null], "vy": [1e-3, -0.0] }"#;
        let (tick, robots) = parse(spaced).unwrap();
        assert_eq!(tick, 3);
        assert_eq!(robots[1].position, [1.0, 3.0]);
        assert!(robots[1].velocity[0].is_nan());
        let short = br#"{"tick":3,"id":[1,2],"status":[0],"x":[0.5,1.0],"y":[2.0,3.0],"vx":[0.0,0.0],"vy":[0.0,0.0]}"#;
        let e = parse(short).unwrap_err();
        assert!(e.contains("column status has 1 values"), "{e}");
        let renamed =
            br#"{"tick":3,"id":[1],"status":[0],"x":[0.5],"y":[2.0],"vx":[0.0],"w":[0.0]}"#;
        assert!(parse(renamed).unwrap_err().contains("expected"));
    }

    #[test]
    fn the_schema_is_json_naming_every_column() {
        let v: serde_json::Value = serde_json::from_str(&schema()).unwrap();
        assert_eq!(v["title"], "swarm.State");
        for c in std::iter::once("tick").chain(COLUMNS) {
            assert!(v["properties"][c].is_object(), "{c}");
        }
    }
}
