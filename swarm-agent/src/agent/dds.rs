//! The agent's end of the control loop over Cyclone DDS (a peer runtime the benchmark
//! compares iceoryx2 with): one participant in the run's domain, a reader of the
//! robot's observation topic and a writer on the command topic.

use std::time::{Duration, Instant};

use crate::agent::error::AgentError;
use crate::agent::message_reply::Replier;
use crate::transport::dds::{self, Participant, Reader, Setting, Writer};
use crate::transport::link::AgentLink;
use crate::transport::namespace::Namespace;
use crate::wire::messages::{Command, Neighbour, ObservationHeader};

type Result<T> = std::result::Result<T, AgentError>;

/// How often an agent says hello again until its first observation arrives: a hello
/// written before the world's reader had matched this writer would reach no one.
const HELLO_AGAIN: Duration = Duration::from_millis(200);

/// The agent's participant, reader and writer.
pub(crate) struct DdsAgent {
    observations: Reader,
    commands: Writer,
    // Last: its drop deletes the reader and the writer.
    _participant: Participant,
    index: u32,
    robot: u32,
}

impl DdsAgent {
    /// Joins robot `robot` (at `index`) to the run's domain, waiting at most
    /// `patience` for the world's reader and writer, and says hello; `None` when asked to
    /// stop while waiting.
    pub(crate) fn open(
        ns: &Namespace,
        robot: u32,
        index: usize,
        setting: Setting,
        patience: Duration,
    ) -> Result<Option<Self>> {
        crate::sys::signals::install();
        let failed = |what| AgentError::port(robot, what);
        let stop = crate::sys::signals::stop_requested;
        let participant =
            Participant::open(&ns.prefix, setting).map_err(failed("dds participant"))?;
        let observations = participant
            .reader(&dds::observation_topic(&ns.prefix, index))
            .map_err(failed("dds reader"))?;
        let commands = participant
            .writer(&dds::command_topic(&ns.prefix))
            .map_err(failed("dds writer"))?;
        // The supervisor starts agents while the world is still setting up.
        let patience = patience.max(Duration::from_secs(10));
        let command_readers = || commands.matched();
        let observation_writers = || observations.matched();
        for (what, count) in [
            (
                "the world's command reader",
                &command_readers as &dyn Fn() -> u32,
            ),
            ("the world's observation writer", &observation_writers),
        ] {
            if !dds::await_matched(count, 1, patience, &stop) {
                if stop() {
                    return Ok(None);
                }
                return Err(failed("dds hello")(format!(
                    "{what} did not appear within {patience:?}"
                )));
            }
        }
        Ok(Some(Self {
            observations,
            commands,
            _participant: participant,
            index: index as u32,
            robot,
        }))
    }

    /// Writes this robot's hello on the command topic.
    fn hello(&self) -> Result<()> {
        self.commands
            .write(self.index, &crate::wire::uds::encode_hello(self.index))
            .map_err(AgentError::port(self.robot, "dds hello"))
    }
}

impl AgentLink for DdsAgent {
    type Error = AgentError;

    fn serve(
        &mut self,
        respond: &mut dyn FnMut(&ObservationHeader, &[Neighbour]) -> Result<Command>,
    ) -> Result<()> {
        let robot = self.robot;
        let mut replier = Replier::new(robot, self.index, "sample");
        let mut bytes = Vec::new();
        // Until the first observation, hello again now and then (see HELLO_AGAIN).
        let mut next_hello = Some(Instant::now());
        while !crate::sys::signals::stop_requested() {
            if let Some(at) = next_hello {
                if Instant::now() >= at {
                    self.hello()?;
                    next_hello = Some(Instant::now() + HELLO_AGAIN);
                }
            }
            let until = next_hello.unwrap_or_else(|| Instant::now() + dds::SLICE);
            let taken = self
                .observations
                .take(until.min(Instant::now() + dds::SLICE), &mut bytes)
                .map_err(AgentError::port(robot, "dds receive observation"))?;
            if taken.is_none() {
                continue;
            }
            next_hello = None;
            let Some(out) = replier.reply(&bytes, respond)? else {
                continue;
            };
            self.commands
                .write(self.index, out)
                .map_err(AgentError::port(robot, "dds send command"))?;
        }
        Ok(())
    }
}
