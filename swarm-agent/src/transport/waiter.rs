//! The one place that waits on iceoryx2 event listeners, and the drain-then-wait rule that
//! makes such waits safe.
//!
//! iceoryx2 0.10's event keeps a "notified" flag beside each listener's socket. When a
//! notifier fires while the listener is draining, the flag can stay set with the socket
//! empty, and every later notifier then skips the socket write: the WaitSet never wakes
//! again (seen as a run stalled at tick 2593 under load). A `try_wait` resets the flag, so
//! `drain` repeats it until a call finds nothing; after that any new notification does
//! reach the socket. [`Waiter::settle`] drains every listener and serves what arrived,
//! again and again, until one pass finds neither a notification nor work; only then may the
//! caller block with [`Waiter::block`]. Every process that waits on an event (world,
//! agent, supervisor, both bridges) goes through this type.

use std::time::Duration;

use iceoryx2::port::listener::{Listener, ListenerWaitError};
use iceoryx2::prelude::*;
use iceoryx2::waitset::{
    WaitSet, WaitSetAttachmentError, WaitSetCreateError, WaitSetGuard, WaitSetRunError,
    WaitSetRunResult,
};

/// Why waiting failed.
#[derive(Debug, thiserror::Error)]
pub enum WaitError {
    /// The WaitSet could not be created.
    #[error("create a WaitSet: {0:?}")]
    Create(#[source] WaitSetCreateError),
    /// A listener could not be attached to the WaitSet.
    #[error("attach a listener to the WaitSet: {0:?}")]
    Attach(#[source] WaitSetAttachmentError),
    /// Draining a listener's notifications failed.
    #[error("drain notifications: {0:?}")]
    Drain(#[source] ListenerWaitError),
    /// The blocking wait itself failed.
    #[error("wait on the WaitSet: {0:?}")]
    Block(#[source] WaitSetRunError),
}

/// What one serving pass of [`Waiter::settle`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pass {
    /// Nothing was waiting.
    Idle,
    /// Something was handled: drain and look again.
    Busy,
    /// The caller has what it waited for: stop settling now.
    Done,
}

impl Pass {
    /// The answer of a pass that handled `handled` items, or [`Pass::Done`] once `stop`.
    pub fn after(handled: usize, stop: bool) -> Self {
        if stop {
            Self::Done
        } else if handled == 0 {
            Self::Idle
        } else {
            Self::Busy
        }
    }
}

/// What a blocking wait ended with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wake {
    /// A listener was notified (or the wait returned early): settle again.
    Notified,
    /// The timeout passed.
    TimedOut,
    /// The process was asked to stop (SIGTERM, through iceoryx2's signal handler).
    Terminate,
}

/// Takes every pending notification of `listener`, handing each event id to `on_event`,
/// until a `try_wait` finds nothing; returns how many there were.
fn drain(
    listener: &Listener<ipc::Service>,
    mut on_event: impl FnMut(usize),
) -> Result<u64, WaitError> {
    let mut total = 0;
    loop {
        let found = listener
            .try_wait(|activation| on_event(activation.id.as_value()))
            .map_err(WaitError::Drain)?;
        if found == 0 {
            return Ok(total);
        }
        total += found;
    }
}

/// A WaitSet for [`Waiter::new`].
pub fn waitset() -> Result<WaitSet<ipc::Service>, WaitError> {
    WaitSetBuilder::new()
        .create::<ipc::Service>()
        .map_err(WaitError::Create)
}

/// Some listeners attached to a WaitSet, waited on by the drain-then-wait rule.
pub struct Waiter<'a> {
    listeners: Vec<&'a Listener<ipc::Service>>,
    waitset: &'a WaitSet<ipc::Service>,
    _guards: Vec<WaitSetGuard<'a, 'a, ipc::Service>>,
    events: Vec<usize>,
}

impl<'a> Waiter<'a> {
    /// Attaches `listeners` to `waitset` (make one with [`waitset`]).
    pub fn new(
        waitset: &'a WaitSet<ipc::Service>,
        listeners: &[&'a Listener<ipc::Service>],
    ) -> Result<Self, WaitError> {
        let guards = listeners
            .iter()
            .map(|l| waitset.attach_notification(*l).map_err(WaitError::Attach))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            listeners: listeners.to_vec(),
            waitset,
            _guards: guards,
            events: Vec::new(),
        })
    }

    /// Drains every listener and calls `serve` with the event ids found, repeatedly, until a
    /// pass finds no notification and `serve` answers [`Pass::Idle`] (then a later
    /// notification is sure to wake [`Self::block`]) or `serve` answers [`Pass::Done`].
    /// Returns the last answer.
    pub fn settle<E: From<WaitError>>(
        &mut self,
        mut serve: impl FnMut(&[usize]) -> Result<Pass, E>,
    ) -> Result<Pass, E> {
        loop {
            self.events.clear();
            let mut notified = 0;
            for listener in &self.listeners {
                let events = &mut self.events;
                notified += drain(listener, |id| events.push(id))?;
            }
            match serve(&self.events)? {
                Pass::Done => return Ok(Pass::Done),
                Pass::Idle if notified == 0 => return Ok(Pass::Idle),
                _ => {}
            }
        }
    }

    /// Blocks until a listener is notified, `timeout` passes (`None`: no timeout) or the
    /// process is asked to stop. Call [`Self::settle`] first.
    pub fn block(&self, timeout: Option<Duration>) -> Result<Wake, WaitError> {
        let mut fired = false;
        let on_event = |_| {
            fired = true;
            CallbackProgression::Continue
        };
        let result = match timeout {
            Some(t) => self.waitset.wait_and_process_once_with_timeout(on_event, t),
            None => self.waitset.wait_and_process_once(on_event),
        }
        .map_err(WaitError::Block)?;
        Ok(match result {
            WaitSetRunResult::TerminationRequest => Wake::Terminate,
            _ if fired || timeout.is_none() => Wake::Notified,
            _ => Wake::TimedOut,
        })
    }
}
