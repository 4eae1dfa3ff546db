//! Stopping a bench: SIGINT or SIGTERM ends `supervisor bench` after the case that is
//! running, instead of ending only that case and going on with the next one. The cases
//! measured before are kept and written.

use swarm::run::verdict::Outcome;

/// The bench was stopped by SIGINT or SIGTERM before all its cases ran.
#[derive(Debug, thiserror::Error)]
#[error("interrupted (SIGINT/SIGTERM); the case that was running is left out")]
pub struct Interrupted;

/// Raises the stop flag on SIGINT and SIGTERM from now on. The runs' iceoryx2 nodes later
/// put their own handlers behind the same flag ([`swarm::ops::signals::chain`]), so a
/// request is seen whether it comes during a case or between two.
pub fn watch() {
    swarm::ops::signals::install();
}

/// `Err(Interrupted)` once a stop was requested.
pub fn check() -> Result<(), Interrupted> {
    if swarm::ops::signals::stop_requested() {
        return Err(Interrupted);
    }
    Ok(())
}

/// `Err(Interrupted)` if the case's run ended interrupted, or a stop was requested: its
/// measurements cover only part of the ticks and are not a row.
pub fn check_case(outcome: &Outcome) -> Result<(), Interrupted> {
    if matches!(outcome, Outcome::Interrupted) {
        return Err(Interrupted);
    }
    check()
}
