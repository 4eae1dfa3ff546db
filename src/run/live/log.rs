//! `/log` for the live view as the run goes: each fault when it is injected and each agent
//! that goes down (and its restart) when the supervisor detects it, so a client watching
//! sees them at the moment they happen rather than all at the end with the verdict.

use crate::run::live::LiveServer;
use crate::run::mcap::log_lines;
use crate::run::recovery_log::{FaultRecord, RestartRecord};

/// What of a run's faults and restarts the live view has been sent.
#[derive(Debug, Default)]
pub struct LiveLog {
    /// The faults sent, by their position in the run's plan.
    faults: Vec<bool>,
    /// Restarts sent (the run's records only grow).
    restarts: usize,
}

impl LiveLog {
    /// Sends `live` every fault of `faults` (the run's plan, in order) injected since the
    /// last call and every restart record of `restarts` not sent yet; `dt` turns ticks into
    /// log times.
    pub fn follow<'f>(
        &mut self,
        live: &LiveServer,
        dt: f64,
        faults: impl Iterator<Item = &'f FaultRecord>,
        restarts: &[RestartRecord],
    ) {
        for (k, f) in faults.enumerate() {
            if self.faults.len() <= k {
                self.faults.resize(k + 1, false);
            }
            if self.faults[k] {
                continue;
            }
            if let Some(line) = log_lines::fault_injected(f, dt) {
                self.faults[k] = true;
                send(live, line);
            }
        }
        for r in restarts.iter().skip(self.restarts) {
            send(live, log_lines::restart(r, dt));
        }
        self.restarts = self.restarts.max(restarts.len());
    }
}

fn send(live: &LiveServer, (at, level, message): (f64, u8, String)) {
    let log = log_lines::entry(at, level, &message);
    let nanos = (at.max(0.0) * 1e9).round() as u64;
    live.publish("/log", nanos, log.to_string().as_bytes());
}
