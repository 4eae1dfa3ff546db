//! `/swarm/motion` as JSON text (schema `swarm.Motion`): one message per tick in a run with
//! unicycles or double integrators, the state the positions and velocities of
//! `/swarm/state` do not hold, as columns in index order ([`super::columns`]):
//! `{"tick":N,"id":[..],"heading":[..],"v":[..],"omega":[..],"ax":[..],"ay":[..]}`.
//!
//! `heading`, `v` and `omega` are there when some robot is a unicycle (its heading θ at
//! tick k and the (v, ω) the world applied from k to k+1), `ax` and `ay` when some robot is
//! a double integrator (the acceleration applied); a robot without that state has `null`.
//! Numbers are written as in `/swarm/state`, so a replay rebuilds `trajectory.csv`'s motion
//! columns byte for byte.

use crate::config::model::world::Dynamics;
use crate::config::model::Scenario;
use crate::run::mcap::columns::{self, column, real};
use crate::run::mcap::scene_text::num;
use crate::wire::messages::{RobotState, STATUS_MOTION};

/// Which motion columns a run's messages have, and whose values each robot fills.
#[derive(Debug, Clone)]
pub(crate) struct MotionColumns {
    /// Each robot's dynamics, in index order.
    dynamics: Vec<Dynamics>,
    /// `heading`, `v`, `omega`.
    turn: bool,
    /// `ax`, `ay`.
    accel: bool,
}

impl MotionColumns {
    /// The columns of `scn`'s messages; `None` for a run of single integrators, which has
    /// no `/swarm/motion` channel.
    pub(crate) fn of(scn: &Scenario) -> Option<Self> {
        scn.has_motion().then(|| Self {
            dynamics: scn.robots.iter().map(|r| r.dynamics).collect(),
            turn: scn.has_unicycles(),
            accel: scn.has_double_integrators(),
        })
    }

    /// Robot `k`'s heading, if it is a unicycle (`motion`: the tick's motion entries).
    pub(crate) fn heading(&self, k: usize, motion: &[RobotState]) -> Option<f64> {
        matches!(self.dynamics.get(k), Some(Dynamics::Unicycle { .. }))
            .then(|| motion.get(k).map(|m| m.position[0]))
            .flatten()
    }

    /// Writes into `out` tick `tick`'s motion message from its motion entries `motion`.
    pub(crate) fn write(&self, out: &mut String, tick: u64, motion: &[RobotState]) {
        let mut ints = itoa::Buffer::new();
        out.clear();
        out.push_str("{\"tick\":");
        out.push_str(ints.format(tick));
        column(out, "id", motion, |o, m| o.push_str(ints.format(m.id)));
        let entries: Vec<(usize, &RobotState)> = motion.iter().enumerate().collect();
        let value = |want: fn(&Dynamics) -> bool, of: fn(&RobotState) -> f64| {
            move |o: &mut String, (k, m): &(usize, &RobotState)| match self.dynamics.get(*k) {
                Some(d) if want(d) => num(o, of(m)),
                _ => o.push_str("null"),
            }
        };
        let unicycle = |d: &Dynamics| matches!(d, Dynamics::Unicycle { .. });
        let double = |d: &Dynamics| matches!(d, Dynamics::DoubleIntegrator { .. });
        if self.turn {
            column(out, "heading", &entries, value(unicycle, |m| m.position[0]));
            column(out, "v", &entries, value(unicycle, |m| m.velocity[0]));
            column(out, "omega", &entries, value(unicycle, |m| m.velocity[1]));
        }
        if self.accel {
            column(out, "ax", &entries, value(double, |m| m.velocity[0]));
            column(out, "ay", &entries, value(double, |m| m.velocity[1]));
        }
        out.push('}');
    }
}

/// Reads a motion message as [`MotionColumns::write`] writes it: the tick and one motion
/// entry per robot ([`STATUS_MOTION`]; heading in `position[0]`, the applied (v, ω) or
/// acceleration in `velocity`, as the world's state samples hold them; zero where the
/// robot has no such state).
pub(crate) fn parse(data: &[u8]) -> Result<(u64, Vec<RobotState>), String> {
    let (tick, columns) = columns::read(data)?;
    let find = |name: &str| columns.iter().find(|(n, _)| *n == name).map(|(_, v)| v);
    let ids = find("id").ok_or("no id column")?;
    let value = |name: &str, k: usize| -> Result<Option<f64>, String> {
        match find(name).map(|values| values[k]) {
            None | Some("null") => Ok(None),
            Some(v) => real(name, v).map(Some),
        }
    };
    let motion = (0..ids.len())
        .map(|k| {
            let id = ids[k]
                .parse::<u32>()
                .map_err(|_| format!("id value {:?} is not a u32", ids[k]))?;
            let heading = value("heading", k)?;
            let velocity = match (value("v", k)?, value("omega", k)?) {
                (Some(v), Some(w)) => [v, w],
                _ => [
                    value("ax", k)?.unwrap_or(0.0),
                    value("ay", k)?.unwrap_or(0.0),
                ],
            };
            Ok(RobotState {
                id,
                status: STATUS_MOTION,
                position: [heading.unwrap_or(0.0), 0.0],
                velocity,
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    Ok((tick, motion))
}

/// The schema of `/swarm/motion` (`swarm.Motion`, JSON Schema).
pub(crate) fn schema() -> String {
    let reals = r#"{"type":"array","items":{"type":["number","null"]}"#;
    format!(
        concat!(
            r#"{{"title":"swarm.Motion","description":"One tick of the robots' motion state besides position and velocity, in index order (null: the robot has no such state)","type":"object","properties":{{"#,
            r#""tick":{{"type":"integer","minimum":0,"description":"The tick k (its time is k·dt)"}},"#,
            r#""id":{{"type":"array","items":{{"type":"integer","minimum":0}},"description":"Each robot's id as in the config"}},"#,
            r#""heading":{reals},"description":"A unicycle's heading θ at tick k, rad from the x axis"}},"#,
            r#""v":{reals},"description":"A unicycle's forward speed applied from k to k+1, m/s"}},"#,
            r#""omega":{reals},"description":"A unicycle's turn rate applied from k to k+1, rad/s"}},"#,
            r#""ax":{reals},"description":"A double integrator's acceleration x applied from k to k+1, m/s²"}},"#,
            r#""ay":{reals},"description":"A double integrator's acceleration y applied from k to k+1, m/s²"}}}},"#,
            r#""required":["tick","id"]}}"#
        ),
        reals = reals
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(id: u32, heading: f64, command: [f64; 2]) -> RobotState {
        RobotState {
            id,
            status: STATUS_MOTION,
            position: [heading, 0.0],
            velocity: command,
        }
    }

    #[test]
    fn a_mixed_swarms_motion_reads_back_to_the_bit_with_null_where_a_robot_has_none() {
        let columns = MotionColumns {
            dynamics: vec![
                Dynamics::Unicycle {
                    max_turn_rate: 2.0,
                    point_offset: 0.1,
                    initial_heading: 0.0,
                },
                Dynamics::DoubleIntegrator { max_accel: 1.0 },
                Dynamics::SingleIntegrator,
            ],
            turn: true,
            accel: true,
        };
        let motion = [
            entry(1, -3.0000000000000004, [0.1, -2.0]),
            entry(2, 0.0, [5e-324, -0.0]),
            entry(3, 0.0, [0.25, 0.5]),
        ];
        let mut text = String::new();
        columns.write(&mut text, 7, &motion);
        let value: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(value["heading"][1], serde_json::Value::Null, "{text}");
        assert_eq!(value["ax"][0], serde_json::Value::Null, "{text}");
        assert_eq!(value["v"][2], serde_json::Value::Null, "{text}");
        let (tick, back) = parse(text.as_bytes()).unwrap();
        assert_eq!(tick, 7);
        assert_eq!(back[0], motion[0]);
        assert_eq!(back[1].velocity[0].to_bits(), 5e-324f64.to_bits());
        assert_eq!(back[1].velocity[1].to_bits(), (-0.0f64).to_bits());
        // A single integrator's entry carries nothing: it reads back as zeros.
        assert_eq!(back[2], entry(3, 0.0, [0.0, 0.0]));
        assert_eq!(columns.heading(0, &motion), Some(-3.0000000000000004));
        assert_eq!(columns.heading(1, &motion), None);
    }

    #[test]
    fn the_schema_is_json_naming_every_column() {
        let v: serde_json::Value = serde_json::from_str(&schema()).unwrap();
        assert_eq!(v["title"], "swarm.Motion");
        for c in ["tick", "id", "heading", "v", "omega", "ax", "ay"] {
            assert!(v["properties"][c].is_object(), "{c}");
        }
    }
}
