//! The world's end of the control loop over Zenoh pub/sub (a peer runtime the benchmark
//! compares iceoryx2 with): one publisher per robot's observation key, one subscriber on
//! every robot's command key, in one peer session listening on loopback TCP.

use std::time::{Duration, Instant};

use anyhow::{anyhow, bail, Result};
use swarm::transport::link::{Flow, OnCommand, WorldLink};
use swarm::transport::namespace::Namespace;
use swarm::transport::zenoh_pubsub as zp;
use swarm::wire::messages::{Neighbour, ObservationHeader};
use swarm::wire::uds::FromAgent;

use crate::message_inbox::{self, Inbox};

/// The world's session, its publishers (robot order) and its subscriber.
pub struct ZenohLink {
    _session: zenoh::Session,
    publishers: Vec<zenoh::pubsub::Publisher<'static>>,
    commands: zp::SampleSubscriber,
    outbox: zp::Outbox,
    /// Samples that did not decode (or named no robot of the run), dropped.
    refused: swarm::wire::refusals::Refusals,
    send_buf: Vec<u8>,
}

/// How many free ports the world tries before giving up (another process may take a port
/// between the look-up and Zenoh's bind).
const PORT_TRIES: usize = 5;

/// The world's shared-memory segment under [`zp::Setting::SharedMemory`]: 16 MiB, the size
/// of Zenoh's own default pool. Lockstep has one observation per robot in flight (208 bytes
/// each with the formation workload, 1,024 robots fill 213 KB); a full segment makes the
/// world wait for released buffers, not fail.
const WORLD_SEGMENT: usize = 16 << 20;

impl ZenohLink {
    /// Opens the world's session with `setting` on a free loopback port, declares its keys
    /// for `robots` agents, and publishes its endpoint for them under the run's root.
    pub fn bind(ns: &Namespace, robots: usize, setting: zp::Setting) -> Result<Self> {
        let mut last = String::new();
        let mut opened = None;
        for _ in 0..PORT_TRIES {
            let endpoint = format!("tcp/127.0.0.1:{}", zp::free_port()?);
            match zp::open(std::slice::from_ref(&endpoint), &[], setting) {
                Ok(session) => {
                    opened = Some((session, endpoint));
                    break;
                }
                Err(e) => last = e,
            }
        }
        let Some((session, endpoint)) = opened else {
            bail!("{last}");
        };
        let express = setting.express();
        let outbox = zp::Outbox::new(setting, WORLD_SEGMENT).map_err(|e| anyhow!(e))?;
        let publishers = (0..robots)
            .map(|i| zp::publisher(&session, zp::observation_key(&ns.prefix, i), express))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| anyhow!(e))?;
        let commands =
            zp::subscriber(&session, zp::all_commands(&ns.prefix)).map_err(|e| anyhow!(e))?;
        zp::publish_endpoint(ns, &endpoint)
            .map_err(|e| anyhow!("write {}: {e}", zp::endpoint_file(ns).display()))?;
        tracing::info!(%endpoint, ?setting, "zenoh pub/sub session listening");
        Ok(Self {
            _session: session,
            publishers,
            commands,
            outbox,
            refused: Default::default(),
            send_buf: Vec::new(),
        })
    }
}

impl Inbox for ZenohLink {
    /// The next sample that decodes as an agent's datagram for a robot of the run, before
    /// `until`; `None` when the time is up. Others are counted in `refused` and skipped.
    fn next_message(&mut self, until: Instant) -> Result<Option<FromAgent>> {
        loop {
            let Some(sample) = self
                .commands
                .recv_deadline(until)
                .map_err(|e| anyhow!("receive from the agents over zenoh: {e}"))?
            else {
                return Ok(None);
            };
            let bytes = sample.payload().to_bytes();
            let robots = self.publishers.len();
            if let Some(message) =
                message_inbox::decode(&bytes, robots, "sample", &mut self.refused)
            {
                return Ok(Some(message));
            }
        }
    }
}

impl WorldLink for ZenohLink {
    type Error = anyhow::Error;

    /// Every agent has said hello (its publisher saw the world's subscriber) and the world's
    /// publisher to it sees its subscriber: from then on no observation or command is put
    /// before its reader is known.
    fn wait_for_agents(&mut self, timeout: Duration, stop: &dyn Fn() -> bool) -> Result<bool> {
        let deadline = Instant::now() + timeout;
        let robots = self.publishers.len();
        if !message_inbox::wait_for_hellos(self, robots, timeout, stop, " over zenoh")? {
            return Ok(false);
        }
        for (i, publisher) in self.publishers.iter().enumerate() {
            if !zp::await_match(
                publisher,
                deadline.saturating_duration_since(Instant::now()),
                stop,
            ) {
                if stop() {
                    return Ok(false);
                }
                bail!("the world's zenoh publisher to robot index {i} found no subscriber within {timeout:?}");
            }
        }
        Ok(true)
    }

    fn refused(&self) -> Option<&swarm::wire::refusals::Refusals> {
        Some(&self.refused)
    }

    fn send_observation(
        &mut self,
        i: usize,
        header: &ObservationHeader,
        entries: &[Neighbour],
    ) -> Result<()> {
        swarm::wire::uds::encode_observation(&mut self.send_buf, header, entries);
        self.outbox
            .put(&self.publishers[i], &self.send_buf)
            .map_err(|e| anyhow!(e))
    }

    fn receive_commands(
        &mut self,
        until: Instant,
        stop: &dyn Fn() -> bool,
        on_command: &mut OnCommand<'_>,
    ) -> Result<Flow> {
        message_inbox::receive_commands(self, until, stop, on_command)
    }
}
