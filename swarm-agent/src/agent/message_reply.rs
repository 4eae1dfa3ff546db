//! The agent's answering half of every message-based link (Unix sockets and the peer
//! runtimes): each observation arrives as one of the Unix-socket transport's datagrams
//! (docs/PROTOCOL.md §7), whatever carried it, and the command goes back framed the same
//! way. A message that does not decode is counted and dropped, never the end of the agent.

use crate::agent::error::AgentError;
use crate::transport::link::Respond;
use crate::wire::messages::Neighbour;
use crate::wire::refusals::Refusals;

/// Turns one robot's observation messages into its command messages.
pub(crate) struct Replier {
    robot: u32,
    index: u32,
    /// What the link calls a message in its warnings (`datagram`, `sample`).
    what: &'static str,
    entries: Vec<Neighbour>,
    out: Vec<u8>,
    refused: Refusals,
}

impl Replier {
    /// A replier for robot `robot` at robot index `index`.
    pub(crate) fn new(robot: u32, index: u32, what: &'static str) -> Self {
        Self {
            robot,
            index,
            what,
            entries: Vec::new(),
            out: Vec::with_capacity(64),
            refused: Refusals::default(),
        }
    }

    /// The command message answering the observation message `bytes` (`respond`'s
    /// command, encoded), or `None` when `bytes` did not decode: counted, and logged at
    /// the 1st, 2nd, 4th… refusal.
    pub(crate) fn reply(
        &mut self,
        bytes: &[u8],
        respond: &mut Respond<'_, AgentError>,
    ) -> Result<Option<&[u8]>, AgentError> {
        let header = match crate::wire::uds::decode_observation(bytes, &mut self.entries) {
            Ok(header) => header,
            Err(e) => {
                self.refused.record(e.kind(), || e.to_string());
                if self.refused.total.is_power_of_two() {
                    tracing::warn!(robot = self.robot, total = self.refused.total, reason = %e, "refused a malformed {}", self.what);
                }
                return Ok(None);
            }
        };
        let command = respond(&header, &self.entries)?;
        crate::wire::uds::encode_command(&mut self.out, self.index, &command);
        Ok(Some(&self.out))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire::messages::{Command, ObservationHeader};

    #[test]
    fn a_malformed_observation_is_dropped_and_a_good_one_answered() {
        let mut replier = Replier::new(7, 3, "sample");
        let mut respond = |h: &ObservationHeader, _: &[Neighbour]| {
            Ok(Command {
                tick: h.tick,
                ..Default::default()
            })
        };
        assert!(replier.reply(b"junk", &mut respond).unwrap().is_none());
        let header = ObservationHeader {
            tick: 9,
            ..Default::default()
        };
        let mut bytes = Vec::new();
        crate::wire::uds::encode_observation(&mut bytes, &header, &[]);
        let out = replier
            .reply(&bytes, &mut respond)
            .unwrap()
            .unwrap()
            .to_vec();
        let Ok(crate::wire::uds::FromAgent::Command(3, c)) =
            crate::wire::uds::decode_from_agent(&out)
        else {
            panic!("not robot index 3's command: {out:?}");
        };
        assert_eq!(c.tick, 9);
        assert_eq!(replier.refused.total, 1);
    }
}
