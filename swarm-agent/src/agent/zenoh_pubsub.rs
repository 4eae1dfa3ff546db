//! The agent's end of the control loop over Zenoh pub/sub (a peer runtime the benchmark
//! compares iceoryx2 with): one peer session connected to the world's endpoint only, a
//! subscriber on the robot's observation key and a publisher on its command key.

use std::time::Duration;

use crate::agent::error::AgentError;
use crate::agent::message_reply::Replier;
use crate::transport::link::AgentLink;
use crate::transport::namespace::Namespace;
use crate::transport::zenoh_pubsub as zp;
use crate::wire::messages::{Command, Neighbour, ObservationHeader};

type Result<T> = std::result::Result<T, AgentError>;

/// An agent's shared-memory segment under [`zp::Setting::SharedMemory`]: its commands (24
/// bytes each, one in flight a tick) and its hellos, many times over.
const AGENT_SEGMENT: usize = 64 * 1024;

/// The agent's session and its two keys.
pub(crate) struct ZenohAgent {
    _session: zenoh::Session,
    observations: zp::SampleSubscriber,
    commands: zenoh::pubsub::Publisher<'static>,
    outbox: zp::Outbox,
    index: u32,
    robot: u32,
}

impl ZenohAgent {
    /// Connects robot `robot` (at `index`) to the world's session with `setting`, waiting at most
    /// `patience` for the world's endpoint and its subscriber, and says hello; `None` when
    /// asked to stop while waiting.
    pub(crate) fn open(
        ns: &Namespace,
        robot: u32,
        index: usize,
        setting: zp::Setting,
        patience: Duration,
    ) -> Result<Option<Self>> {
        crate::sys::signals::install();
        let failed = |what| AgentError::port(robot, what);
        let stop = crate::sys::signals::stop_requested;
        let Some(endpoint) =
            zp::await_endpoint(ns, patience, &stop).map_err(failed("zenoh endpoint"))?
        else {
            return Ok(None);
        };
        let session = zp::open(&[], &[endpoint], setting).map_err(failed("zenoh session"))?;
        let outbox = zp::Outbox::new(setting, AGENT_SEGMENT).map_err(failed("zenoh session"))?;
        let observations = zp::subscriber(&session, zp::observation_key(&ns.prefix, index))
            .map_err(failed("zenoh subscriber"))?;
        let commands = zp::publisher(
            &session,
            zp::command_key(&ns.prefix, index),
            setting.express(),
        )
        .map_err(failed("zenoh publisher"))?;
        // The world subscribes before it publishes its endpoint: once the connection is up
        // its subscriber is known here, and a hello put before that would reach no one.
        if !zp::await_match(&commands, patience.max(Duration::from_secs(10)), &stop) {
            if stop() {
                return Ok(None);
            }
            return Err(failed("zenoh hello")(
                "the world's command subscriber did not appear".into(),
            ));
        }
        outbox
            .put(&commands, &crate::wire::uds::encode_hello(index as u32))
            .map_err(failed("zenoh hello"))?;
        Ok(Some(Self {
            _session: session,
            observations,
            commands,
            outbox,
            index: index as u32,
            robot,
        }))
    }
}

impl AgentLink for ZenohAgent {
    type Error = AgentError;

    fn serve(
        &mut self,
        respond: &mut dyn FnMut(&ObservationHeader, &[Neighbour]) -> Result<Command>,
    ) -> Result<()> {
        let robot = self.robot;
        let mut replier = Replier::new(robot, self.index, "sample");
        while !crate::sys::signals::stop_requested() {
            let sample = match self.observations.recv_timeout(zp::SLICE) {
                Ok(Some(sample)) => sample,
                Ok(None) => continue,
                Err(e) => {
                    return Err(AgentError::Port {
                        robot,
                        what: "zenoh receive observation",
                        source: e.to_string().into(),
                    })
                }
            };
            let bytes = sample.payload().to_bytes();
            let Some(out) = replier.reply(&bytes, respond)? else {
                continue;
            };
            self.outbox
                .put(&self.commands, out)
                .map_err(AgentError::port(robot, "zenoh send command"))?;
        }
        Ok(())
    }
}
