//! The world's end of the control loop as a dora node: one output per robot's observations
//! (`obs_K`), one input per robot's commands (`cmd_K`), under the `dora run` that started
//! the world.

use std::time::{Duration, Instant};

use anyhow::{anyhow, bail, Result};
use dora_node_api::dora_core::config::DataId;
use dora_node_api::{DoraNode, Event, EventStream, MetadataParameters};
use swarm::transport::link::{Flow, OnCommand, WorldLink};
use swarm::transport::namespace::Namespace;
use swarm::wire::dora as names;
use swarm::wire::messages::{Neighbour, ObservationHeader};
use swarm::wire::refusals::Refusals;
use swarm::wire::uds::FromAgent;

/// What one look at the event stream found.
enum Received {
    /// An agent's datagram for a robot of the run.
    Message(FromAgent),
    /// Nothing before the time given (or an event the world does not act on).
    Nothing,
    /// dora stopped the dataflow, or the event stream closed.
    Stopped,
}

/// The world's dora node and its event stream, once it has joined the dataflow.
struct Joined {
    node: DoraNode,
    events: EventStream,
}

/// The world's end of the dataflow: its node (once joined) and its outputs (robot order).
pub struct DoraWorld {
    joined: Option<Joined>,
    outputs: Vec<DataId>,
    /// Robots whose command input dora closed (their agent exited).
    closed: Vec<bool>,
    /// Inputs that did not decode (or named no robot of the run), dropped.
    refused: Refusals,
    send_buf: Vec<u8>,
}

impl DoraWorld {
    /// The world of `robots` robots in the dataflow `dora run` started this process in: writes
    /// its process id where the supervisor looks for it ([`names::world_pid_file`]). It joins
    /// the dataflow in [`WorldLink::wait_for_agents`], after the world's state service exists:
    /// dora's join waits for every node of the dataflow to start, which takes seconds at
    /// tens of agents, and the supervisor waits for that service for a fixed time only.
    pub fn init(ns: &Namespace, robots: usize) -> Result<Self> {
        let pid_file = names::world_pid_file(&ns.root, &ns.prefix);
        std::fs::write(&pid_file, std::process::id().to_string())
            .map_err(|e| anyhow!("write {}: {e}", pid_file.display()))?;
        Ok(Self {
            joined: None,
            outputs: (0..robots)
                .map(|i| DataId::from(names::observation_output(i)))
                .collect(),
            closed: vec![false; robots],
            refused: Refusals::default(),
            send_buf: Vec::new(),
        })
    }

    /// Sends `bytes` on robot index `i`'s observation output.
    fn send(&mut self, i: usize, bytes: &[u8]) -> Result<()> {
        let joined = self
            .joined
            .as_mut()
            .ok_or_else(|| anyhow!("a message before the world joined the dora dataflow"))?;
        joined
            .node
            .send_output_bytes(
                self.outputs[i].clone(),
                MetadataParameters::default(),
                bytes.len(),
                bytes,
            )
            .map_err(|e| anyhow!("send robot index {i}'s observation over dora: {e}"))
    }

    /// The next event before `until`, as the world sees it; malformed inputs are counted in
    /// `refused` and skipped.
    fn receive(&mut self, until: Instant) -> Received {
        let wait = until.saturating_duration_since(Instant::now());
        let Some(joined) = self.joined.as_mut() else {
            return Received::Stopped;
        };
        let Some(event) = joined
            .events
            .recv_timeout(wait.max(Duration::from_micros(1)))
        else {
            return Received::Stopped;
        };
        match event {
            Event::Input { data, .. } => {
                let bytes = match <&[u8]>::try_from(&data) {
                    Ok(bytes) => bytes,
                    Err(e) => {
                        self.refused.record("not bytes", || {
                            format!("a dora input of {}: {e}", data.type_name())
                        });
                        return Received::Nothing;
                    }
                };
                match swarm::wire::uds::decode_from_agent(bytes) {
                    Ok(FromAgent::Command(i, _) | FromAgent::Hello(i))
                        if i >= self.outputs.len() =>
                    {
                        let robots = self.outputs.len();
                        self.refused.record("robot index out of range", || {
                            format!("input for robot index {i}, the run has {robots}")
                        });
                        Received::Nothing
                    }
                    Ok(message) => Received::Message(message),
                    Err(e) => {
                        self.refused.record(e.kind(), || e.to_string());
                        Received::Nothing
                    }
                }
            }
            Event::InputClosed { id } => {
                if let Some(i) =
                    (0..self.closed.len()).find(|&i| id.as_str() == names::command_input(i))
                {
                    tracing::warn!(robot_index = i, "dora closed the agent's command input");
                    self.closed[i] = true;
                }
                Received::Nothing
            }
            Event::Stop(cause) => {
                tracing::info!(?cause, "dora stops the dataflow");
                Received::Stopped
            }
            // recv_timeout's time-out, and events a world has no use for.
            _ => Received::Nothing,
        }
    }
}

impl WorldLink for DoraWorld {
    type Error = anyhow::Error;

    /// Joins the dataflow (dora returns once every node has started), then waits until
    /// every agent has said hello on its command output: it is running and dora delivers
    /// what it sends, so no robot misses the first ticks while its process starts. The
    /// `timeout` counts from the join.
    fn wait_for_agents(&mut self, timeout: Duration, stop: &dyn Fn() -> bool) -> Result<bool> {
        if self.joined.is_none() {
            let (node, events) =
                DoraNode::init_from_env().map_err(|e| anyhow!("join the dora dataflow: {e}"))?;
            tracing::info!(node = %node.id(), robots = self.outputs.len(), "dora node joined the dataflow");
            self.joined = Some(Joined { node, events });
        }
        let deadline = Instant::now() + timeout;
        // Each agent says hello twice: once it has joined, and again when the world's
        // welcome (an empty message on its observation output) reached it. Only then has
        // each route carried a message both ways: dora's first message on a route can take
        // seconds (its start-up handshake), which would cost the first tick its deadline.
        let mut welcomed = vec![false; self.outputs.len()];
        let mut seen = vec![false; self.outputs.len()];
        let mut missing = seen.len();
        while missing > 0 {
            if stop() {
                return Ok(false);
            }
            if Instant::now() > deadline {
                let silent: Vec<usize> = (0..seen.len()).filter(|&i| !seen[i]).collect();
                bail!("{missing} agents did not say hello over dora within {timeout:?} (robot indices {silent:?})");
            }
            match self.receive(Instant::now() + swarm::transport::protocol::PRESENCE_POLL) {
                Received::Message(FromAgent::Hello(i)) if !welcomed[i] => {
                    welcomed[i] = true;
                    self.send(i, &[])?;
                }
                Received::Message(FromAgent::Hello(i)) if !seen[i] => {
                    seen[i] = true;
                    missing -= 1;
                }
                Received::Stopped => return Ok(false),
                _ => {}
            }
        }
        Ok(true)
    }

    fn present(&self, i: usize) -> bool {
        !self.closed[i]
    }

    fn refused(&self) -> Option<&Refusals> {
        Some(&self.refused)
    }

    fn send_observation(
        &mut self,
        i: usize,
        header: &ObservationHeader,
        entries: &[Neighbour],
    ) -> Result<()> {
        swarm::wire::uds::encode_observation(&mut self.send_buf, header, entries);
        let buf = std::mem::take(&mut self.send_buf);
        let sent = self.send(i, &buf);
        self.send_buf = buf;
        sent
    }

    fn receive_commands(
        &mut self,
        until: Instant,
        stop: &dyn Fn() -> bool,
        on_command: &mut OnCommand<'_>,
    ) -> Result<Flow> {
        loop {
            match self.receive(until) {
                Received::Message(FromAgent::Command(i, command)) => {
                    if on_command(i, &command, swarm::ops::clock::now_ns()) {
                        return Ok(Flow::Done);
                    }
                }
                Received::Message(FromAgent::Hello(_)) => {}
                Received::Stopped => return Ok(Flow::Terminate),
                Received::Nothing => {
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
}
