//! The messages of `/log` (`foxglove.Log`): faults, restarts and the verdict, in words, at
//! their simulated time. The recording writes them all when the run ends; the live view
//! gets each as it happens (`run::live::LiveLog`).

use serde_json::{json, Value};

use crate::run::mcap::scene;
use crate::run::recovery_log::{FaultRecord, RestartRecord};
use crate::run::verdict::Outcome;

/// `foxglove.LogLevel` INFO.
pub(crate) const INFO: u8 = 2;
/// `foxglove.LogLevel` WARNING.
pub(crate) const WARNING: u8 = 3;
/// `foxglove.LogLevel` ERROR.
pub(crate) const ERROR: u8 = 4;

/// One `foxglove.Log` message from the supervisor at `seconds` simulated time.
pub(crate) fn entry(seconds: f64, level: u8, message: &str) -> Value {
    json!({
        "timestamp": scene::time(seconds), "level": level, "message": message,
        "name": "supervisor", "file": "", "line": 0
    })
}

/// A fault and what became of it; at its injection, or at `end` if never injected.
pub(crate) fn fault(f: &FaultRecord, dt: f64, end: f64) -> (f64, u8, String) {
    let at = f.injected_at_tick.map_or(end, |t| t as f64 * dt);
    let text = format!("fault {} on robot {}: {}", f.fault, f.robot, f.result);
    (at, WARNING, text)
}

/// A fault as it is injected (its outcome is not known yet).
pub(crate) fn fault_injected(f: &FaultRecord, dt: f64) -> Option<(f64, u8, String)> {
    let tick = f.injected_at_tick?;
    let text = format!("fault {} on robot {}: injected", f.fault, f.robot);
    Some((tick as f64 * dt, WARNING, text))
}

/// An agent that went down, and whether it was restarted.
pub(crate) fn restart(r: &RestartRecord, dt: f64) -> (f64, u8, String) {
    let what = match r.restart_number {
        0 => "not restarted".to_string(),
        n => format!("restart {n} after {:.0} ms backoff", r.backoff_ms),
    };
    let text = format!(
        "robot {}: agent {} (detected by {}); {what}",
        r.robot, r.cause, r.detected_by
    );
    (r.detected_at_tick as f64 * dt, ERROR, text)
}

/// The verdict at `end`, with the run's summary.
pub(crate) fn verdict(outcome: &Outcome, summary: &str, end: f64) -> (f64, u8, String) {
    let level = if matches!(outcome, Outcome::Converged) {
        INFO
    } else {
        ERROR
    };
    (
        end,
        level,
        format!("verdict: {}: {summary}", outcome.name()),
    )
}
