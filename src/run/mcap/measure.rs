//! `/swarm/measure` (`swarm.Measure`, JSON): the task's measure at every drawn tick, what the
//! verdict compares with `[task] tolerance`, so a Foxglove plot of `/swarm/measure.error`
//! shows the run converging (or not) over time.

use std::fmt::Write as _;

use crate::config::model::task::TaskKind;
use crate::config::model::{Scenario, Task};
use crate::run::mcap::scene_text::num;
use crate::run::verdict::Measures;

/// What `error` measures for `scn`'s task, with its unit.
pub(crate) fn name(scn: &Scenario) -> &'static str {
    match (&scn.kind, &scn.task) {
        (TaskKind::Navigation, _) | (_, Task::Navigation { .. }) => "distance to goal (m)",
        (TaskKind::Formation, _) => "largest formation error (m)",
        (TaskKind::Rendezvous, _) => "largest distance to the centroid (m)",
        (TaskKind::Polygon { .. }, _) => "largest relative side error of the polygon",
        (TaskKind::Consensus { .. }, _) => "largest velocity error (m/s)",
        (TaskKind::None, _) => "none (the task has no goal)",
    }
}

/// Writes into `out` the measure message of tick `tick`.
pub(crate) fn write(out: &mut String, name: &str, tick: u64, m: &Measures) {
    out.clear();
    let _ = write!(out, r#"{{"tick":{tick},"measure":"{name}","error":"#);
    num(out, m.final_error);
    out.push_str(r#","turn_error":"#);
    num(out, m.final_turn_error.unwrap_or(f64::NAN));
    out.push_str(r#","max_speed":"#);
    num(out, m.final_max_speed);
    out.push_str(r#","min_separation":"#);
    num(out, m.min_separation);
    out.push('}');
}

/// The schema of `/swarm/measure` (`swarm.Measure`).
pub(crate) fn schema() -> String {
    let number = |what: &str| format!(r#"{{"type":["number","null"],"description":"{what}"}}"#);
    format!(
        r#"{{"title":"swarm.Measure","description":"The task's measure at one tick, as the verdict judges it","type":"object","properties":{{"tick":{{"type":"integer","minimum":0,"description":"The tick"}},"measure":{{"type":"string","description":"What error measures, with its unit"}},"error":{},"turn_error":{},"max_speed":{},"min_separation":{}}},"required":["tick","measure","error","turn_error","max_speed","min_separation"]}}"#,
        number("The task's measure (see measure), compared with [task] tolerance"),
        number("A polygon's largest turn error, rad (null for other tasks)"),
        number("The largest robot speed, m/s"),
        number("The smallest separation so far, m (robot to robot, or to an obstacle)")
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_message_and_schema_are_json() {
        let m = crate::run::verdict::Measures {
            min_separation: 0.25,
            final_error: 1.5e-3,
            final_turn_error: None,
            final_max_speed: f64::INFINITY,
        };
        let mut text = String::new();
        super::write(&mut text, "distance to goal (m)", 7, &m);
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["error"], 1.5e-3);
        assert!(v["turn_error"].is_null() && v["max_speed"].is_null());
        let s: serde_json::Value = serde_json::from_str(&super::schema()).unwrap();
        assert_eq!(s["title"], "swarm.Measure");
    }
}
