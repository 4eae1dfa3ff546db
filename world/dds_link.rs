//! The world's end of the control loop over Cyclone DDS (a peer runtime the benchmark
//! compares iceoryx2 with): one participant in the run's domain, a writer on each robot's
//! observation topic and one reader of the command topic.

use std::time::{Duration, Instant};

use anyhow::{anyhow, bail, Result};
use swarm::transport::dds::{self, Participant, Reader, Setting, Writer};
use swarm::transport::link::{Flow, OnCommand, WorldLink};
use swarm::transport::namespace::Namespace;
use swarm::wire::messages::{Neighbour, ObservationHeader};
use swarm::wire::uds::FromAgent;

use crate::message_inbox::{self, Inbox};

/// The world's participant, its writers (robot order) and its reader.
pub struct DdsLink {
    observations: Vec<Writer>,
    commands: Reader,
    // Last: its drop deletes the reader and the writer.
    _participant: Participant,
    robots: usize,
    /// Samples that did not decode (or named no robot of the run), dropped.
    refused: swarm::wire::refusals::Refusals,
    send_buf: Vec<u8>,
    recv_buf: Vec<u8>,
}

impl DdsLink {
    /// Joins the run's domain with `setting` and creates the world's writer and reader for
    /// `robots` agents.
    pub fn bind(ns: &Namespace, robots: usize, setting: Setting) -> Result<Self> {
        let participant = Participant::open(&ns.prefix, setting).map_err(|e| anyhow!(e))?;
        let observations = (0..robots)
            .map(|i| participant.writer(&dds::observation_topic(&ns.prefix, i)))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| anyhow!(e))?;
        let commands = participant
            .reader(&dds::command_topic(&ns.prefix))
            .map_err(|e| anyhow!(e))?;
        tracing::info!(
            domain = dds::domain_id(&ns.prefix),
            setting = setting.name(),
            "dds participant ready"
        );
        Ok(Self {
            observations,
            commands,
            _participant: participant,
            robots,
            refused: Default::default(),
            send_buf: Vec::new(),
            recv_buf: Vec::new(),
        })
    }
}

impl Inbox for DdsLink {
    /// The next sample that decodes as an agent's datagram for a robot of the run, before
    /// `until`; `None` when the time is up. Others are counted in `refused` and skipped.
    fn next_message(&mut self, until: Instant) -> Result<Option<FromAgent>> {
        loop {
            let Some(_key) = self
                .commands
                .take(until, &mut self.recv_buf)
                .map_err(|e| anyhow!("receive from the agents over dds: {e}"))?
            else {
                if Instant::now() >= until {
                    return Ok(None);
                }
                continue;
            };
            if let Some(message) =
                message_inbox::decode(&self.recv_buf, self.robots, "sample", &mut self.refused)
            {
                return Ok(Some(message));
            }
        }
    }
}

impl WorldLink for DdsLink {
    type Error = anyhow::Error;

    /// Every agent has said hello (its writer matched the world's reader, and its reader
    /// the world's writer, before it did) and each of the world's writers is matched with
    /// its agent's reader: from then on no observation is written before its reader is
    /// known.
    fn wait_for_agents(&mut self, timeout: Duration, stop: &dyn Fn() -> bool) -> Result<bool> {
        let deadline = Instant::now() + timeout;
        if !message_inbox::wait_for_hellos(self, self.robots, timeout, stop, " over dds")? {
            return Ok(false);
        }
        for (i, writer) in self.observations.iter().enumerate() {
            let readers = || writer.matched();
            if !dds::await_matched(
                &readers,
                1,
                deadline.saturating_duration_since(Instant::now()),
                stop,
            ) {
                if stop() {
                    return Ok(false);
                }
                bail!(
                    "the world's dds writer to robot index {i} found no reader within {timeout:?}"
                );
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
        self.observations[i]
            .write(i as u32, &self.send_buf)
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
