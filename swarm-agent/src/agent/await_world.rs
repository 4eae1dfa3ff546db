//! Waiting for the world's services: the supervisor starts agents while the world is still
//! creating them (a 1,024-robot run spends about a second there), so an agent that finds
//! its first service missing looks again, with growing pauses, until it appears or its
//! patience runs out.

use std::time::{Duration, Instant};

use crate::transport::services::ServiceError;

/// The first pause after a miss; the world creates a robot's services in well under it.
const FIRST_PAUSE: Duration = Duration::from_micros(500);
/// The longest pause: an agent that waits long wakes at most this rarely.
const LONGEST_PAUSE: Duration = Duration::from_millis(20);

/// What waiting for a service gave.
pub(crate) enum Opened<T> {
    /// The service, or the error that was not "missing" (or came after `patience`).
    Done(Result<T, ServiceError>),
    /// A termination request (SIGTERM, SIGINT) came while waiting.
    Stopped,
}

/// Calls `open` until it gives anything but "the service does not exist", for at most
/// `patience` (zero: once). Between calls it pauses through `pause_for` (the agent's node's
/// wait), which returns false when a termination request ended the pause.
pub(crate) fn open_when_created<T>(
    patience: Duration,
    mut pause_for: impl FnMut(Duration) -> bool,
    mut open: impl FnMut() -> Result<T, ServiceError>,
) -> Opened<T> {
    let deadline = Instant::now() + patience;
    let mut pause = FIRST_PAUSE;
    loop {
        let result = open();
        let now = Instant::now();
        match result {
            Err(e) if e.is_missing() && now < deadline => {
                if !pause_for(pause.min(deadline - now)) {
                    return Opened::Stopped;
                }
                pause = (pause * 2).min(LONGEST_PAUSE);
            }
            result => return Opened::Done(result),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use iceoryx2::service::builder::publish_subscribe::PublishSubscribeOpenError;

    fn error(source: PublishSubscribeOpenError) -> ServiceError {
        ServiceError::OpenPublishSubscribe {
            service: "swarm/agent/1/obs".into(),
            source,
        }
    }

    /// A service missing for a while is waited for, with pauses that grow to the longest.
    #[test]
    fn waits_out_a_missing_service() {
        let (mut calls, mut pauses) = (0, Vec::new());
        let opened = open_when_created(
            Duration::from_secs(60),
            |d| {
                pauses.push(d);
                true
            },
            || {
                calls += 1;
                if calls < 10 {
                    Err(error(PublishSubscribeOpenError::DoesNotExist))
                } else {
                    Ok(calls)
                }
            },
        );
        assert!(matches!(opened, Opened::Done(Ok(10))));
        assert_eq!(pauses.len(), 9);
        assert_eq!(pauses[0], FIRST_PAUSE);
        assert_eq!(pauses[1], FIRST_PAUSE * 2);
        assert_eq!(*pauses.last().unwrap(), LONGEST_PAUSE);
    }

    /// No patience: one try; another failure is not waited out; a stop ends the wait.
    #[test]
    fn gives_up_on_time_on_other_errors_and_on_a_stop() {
        let missing = || Err::<(), _>(error(PublishSubscribeOpenError::DoesNotExist));
        let once = open_when_created(Duration::ZERO, |_| panic!("no pause"), missing);
        assert!(matches!(once, Opened::Done(Err(e)) if e.is_missing()));
        let other = || Err::<(), _>(error(PublishSubscribeOpenError::IncompatibleTypes));
        let refused = open_when_created(Duration::from_secs(60), |_| panic!("no pause"), other);
        assert!(matches!(refused, Opened::Done(Err(e)) if !e.is_missing()));
        let stopped = open_when_created(Duration::from_secs(60), |_| false, missing);
        assert!(matches!(stopped, Opened::Stopped));
    }
}
