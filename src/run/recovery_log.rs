//! What the supervisor saw of faults during a run, as the report lists it: every restart
//! (why, how it was detected, when it came back) and every injected fault (when, detected
//! when, recovered when).

use serde::Serialize;

/// One agent going down and, if the policy allowed, coming back.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct RestartRecord {
    /// The robot whose agent went down.
    pub robot: u32,
    /// Why, e.g. "signal: 9 (SIGKILL)" or "hung: 5 deadlines missed in a row".
    pub cause: String,
    /// "exit" (the process ended) or "missed deadlines" (alive but silent; it was killed).
    pub detected_by: String,
    /// Whether iceoryx2 listed the agent's node as dead (`null` when its clean-up was given
    /// up before it could tell).
    pub iceoryx2_dead_node: Option<bool>,
    /// The dead node's stale iceoryx2 resources were removed before the restart.
    pub stale_resources_removed: bool,
    /// Newest tick the supervisor had seen when it detected the failure.
    pub detected_at_tick: u64,
    /// Seconds from spawn to detection.
    pub detected_s: f64,
    /// Which restart of this robot within its window this is (1-based); 0 if none followed.
    pub restart_number: u32,
    /// The backoff waited before the restart, milliseconds.
    pub backoff_ms: f64,
    /// Seconds from spawn to the new agent's spawn.
    pub restarted_s: Option<f64>,
    /// Seconds from spawn to the first state with the new agent's command applied.
    pub recovered_s: Option<f64>,
    /// The tick of that state.
    pub recovered_at_tick: Option<u64>,
}

/// One injected fault and what followed it.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct FaultRecord {
    /// The fault as `--fault` writes it, e.g. "kill:3@500".
    pub fault: String,
    /// The robot.
    pub robot: u32,
    /// kill, stop, nan, inf or fast.
    pub kind: String,
    /// "recovered", "not recovered before the run ended", "not detected before the run
    /// ended", "skipped: the agent was not running", or "not reached".
    pub result: String,
    /// The newest tick the supervisor had seen when it injected the fault.
    pub injected_at_tick: Option<u64>,
    /// Seconds from spawn to the injection.
    pub injected_s: Option<f64>,
    /// Seconds from spawn to its detection (death, hang, or the world rejecting or
    /// saturating the commands).
    pub detected_s: Option<f64>,
    /// Detection minus injection, milliseconds.
    pub detection_ms: Option<f64>,
    /// Index into the report's `restarts` of the restart it caused.
    pub restart: Option<usize>,
    /// Seconds from spawn to the robot's first applied command after the fault.
    pub recovered_s: Option<f64>,
    /// Recovery minus injection, milliseconds.
    pub recovery_ms: Option<f64>,
}

impl FaultRecord {
    /// The fault was detected `at_s` seconds after spawn (death, hang, or rejected or
    /// saturated commands); it now waits for its recovery.
    pub fn detected(&mut self, at_s: f64) {
        self.detected_s = Some(at_s);
        self.detection_ms = self.injected_s.map(|s| (at_s - s) * 1e3);
        self.result = "not recovered before the run ended".into();
    }

    /// The robot's command was applied again `at_s` seconds after spawn.
    pub fn recovered(&mut self, at_s: f64) {
        self.recovered_s = Some(at_s);
        self.recovery_ms = self.injected_s.map(|s| (at_s - s) * 1e3);
        self.result = "recovered".into();
    }
}

/// Every restart and fault of a run.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct RecoveryLog {
    /// Restarts (and failures that ended the run), in order of detection.
    pub restarts: Vec<RestartRecord>,
    /// Injected faults, in order of their ticks.
    pub faults: Vec<FaultRecord>,
}
