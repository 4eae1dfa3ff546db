//! The world's receiving half of every message-based link (Unix sockets and the peer
//! runtimes): each message is one of the Unix-socket transport's datagrams from an agent
//! (docs/PROTOCOL.md §7), whatever carried it. This module owns what is the same for all of
//! them: a message that does not decode or names no robot of the run is counted and
//! skipped, the connection waits for every robot's hello, and the tick's wait hands each
//! command on until the world has them all, the time is up or the process is asked to stop.

use std::time::{Duration, Instant};

use anyhow::{bail, Result};
use swarm::transport::link::{Flow, OnCommand};
use swarm::wire::refusals::Refusals;
use swarm::wire::uds::FromAgent;

/// Longest wait in one receive call, so that a termination request is seen promptly.
pub const SLICE: Duration = Duration::from_millis(20);

/// A link's source of agents' messages, already decoded and checked.
pub trait Inbox {
    /// The next well-formed message for a robot of the run that arrives before `until`
    /// (see [`decode`]); `None` when the time is up.
    fn next_message(&mut self, until: Instant) -> Result<Option<FromAgent>>;

    /// Robot index `i` said hello while the world was ticking (an agent restarted, or its
    /// first hello was sent again).
    fn hello(&mut self, _i: usize) {}
}

/// Decodes `bytes` as an agent's message for one of `robots` robots; a message that does
/// not decode, or names a robot index the run does not have, is counted in `refused` (under
/// its reason) and gives `None`. `what` names the message in the refusal's detail
/// (`datagram`, `sample`).
pub fn decode(
    bytes: &[u8],
    robots: usize,
    what: &str,
    refused: &mut Refusals,
) -> Option<FromAgent> {
    match swarm::wire::uds::decode_from_agent(bytes) {
        Ok(FromAgent::Command(i, _) | FromAgent::Hello(i)) if i >= robots => {
            refused.record("robot index out of range", || {
                format!("{what} for robot index {i}, the run has {robots}")
            });
            None
        }
        Ok(message) => Some(message),
        Err(e) => {
            refused.record(e.kind(), || e.to_string());
            None
        }
    }
}

/// Waits until each of `robots` robots has said hello, for at most `timeout`; false if
/// `stop()` asked to stop first. The error names the robots that stayed silent; `over` ends
/// its first clause (`""`, `" over zenoh"`).
pub fn wait_for_hellos(
    inbox: &mut impl Inbox,
    robots: usize,
    timeout: Duration,
    stop: &dyn Fn() -> bool,
    over: &str,
) -> Result<bool> {
    let start = Instant::now();
    let mut seen = vec![false; robots];
    let mut missing = robots;
    while missing > 0 {
        if start.elapsed() > timeout {
            let silent: Vec<usize> = (0..robots).filter(|&i| !seen[i]).collect();
            bail!("{missing} agents did not say hello{over} within {timeout:?} (robot indices {silent:?})");
        }
        if stop() {
            return Ok(false);
        }
        if let Some(FromAgent::Hello(i)) = inbox.next_message(Instant::now() + SLICE)? {
            if !seen[i] {
                seen[i] = true;
                missing -= 1;
            }
        }
    }
    Ok(true)
}

/// [`swarm::transport::link::WorldLink::receive_commands`] over `inbox`: hands each command
/// to `on_command` until it returns true, `until` passes or `stop()` says to stop (checked
/// only between messages, since it may cost a system call).
pub fn receive_commands(
    inbox: &mut impl Inbox,
    until: Instant,
    stop: &dyn Fn() -> bool,
    on_command: &mut OnCommand<'_>,
) -> Result<Flow> {
    loop {
        match inbox.next_message((Instant::now() + SLICE).min(until))? {
            Some(FromAgent::Command(i, command)) => {
                if on_command(i, &command, swarm::ops::clock::now_ns()) {
                    return Ok(Flow::Done);
                }
            }
            Some(FromAgent::Hello(i)) => inbox.hello(i),
            None => {
                if stop() {
                    return Ok(Flow::Terminate);
                }
                if Instant::now() >= until {
                    return Ok(Flow::TimedOut);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm::wire::messages::Command;

    /// Messages given in order, then silence.
    struct Script(Vec<FromAgent>);

    impl Inbox for Script {
        fn next_message(&mut self, _until: Instant) -> Result<Option<FromAgent>> {
            Ok((!self.0.is_empty()).then(|| self.0.remove(0)))
        }
    }

    #[test]
    fn a_message_for_a_robot_the_run_lacks_is_refused_and_counted() {
        let mut refused = Refusals::default();
        let hello = swarm::wire::uds::encode_hello(4);
        assert!(decode(&hello, 4, "sample", &mut refused).is_none());
        assert_eq!(refused.total, 1);
        assert!(matches!(
            decode(&hello, 5, "sample", &mut refused),
            Some(FromAgent::Hello(4))
        ));
        assert!(decode(b"junk", 5, "sample", &mut refused).is_none());
        assert_eq!(refused.total, 2);
    }

    #[test]
    fn the_hello_wait_names_the_silent_robots() {
        let mut inbox = Script(vec![FromAgent::Hello(0), FromAgent::Hello(0)]);
        let e = wait_for_hellos(
            &mut inbox,
            3,
            Duration::from_millis(30),
            &|| false,
            " over dds",
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "2 agents did not say hello over dds within 30ms (robot indices [1, 2])"
        );
    }

    #[test]
    fn commands_are_handed_on_until_the_world_has_what_it_needs() {
        let command = Command::default();
        let mut inbox = Script(vec![
            FromAgent::Command(1, command),
            FromAgent::Hello(2),
            FromAgent::Command(0, command),
            FromAgent::Command(2, command),
        ]);
        let mut got = Vec::new();
        let flow = receive_commands(
            &mut inbox,
            Instant::now() + Duration::from_secs(5),
            &|| false,
            &mut |i, _, _| {
                got.push(i);
                got.len() == 2
            },
        )
        .unwrap();
        assert_eq!(flow, Flow::Done);
        assert_eq!(got, [1, 0]);
        let flow = receive_commands(
            &mut Script(vec![]),
            Instant::now(),
            &|| false,
            &mut |_, _, _| true,
        )
        .unwrap();
        assert_eq!(flow, Flow::TimedOut);
    }
}
