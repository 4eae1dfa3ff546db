//! The agent's end of the control loop as a dora node: its robot's observations on its one
//! input (`obs`), its commands on its one output (`cmd`).

use dora_node_api::dora_core::config::DataId;
use dora_node_api::{DoraNode, Event, EventStream, MetadataParameters};
use swarm::agent::AgentError;
use swarm::transport::link::AgentLink;
use swarm::wire::dora as names;
use swarm::wire::messages::{Command, Neighbour, ObservationHeader};

type Result<T> = std::result::Result<T, AgentError>;

/// The agent's dora node and event stream.
pub struct DoraAgent {
    node: DoraNode,
    events: EventStream,
    output: DataId,
    index: u32,
    robot: u32,
}

impl DoraAgent {
    /// Joins the dataflow `dora run` started this process in as robot `robot` (at `index`),
    /// and says hello to the world (and again when the world's welcome, an empty message,
    /// arrives: see the world's link).
    pub fn open(robot: u32, index: usize) -> Result<Self> {
        let failed = |what: &'static str| {
            move |e: dora_node_api::NodeError| AgentError::Port {
                robot,
                what,
                source: e.to_string().into(),
            }
        };
        let (node, events) = DoraNode::init_from_env().map_err(failed("dora node"))?;
        let mut agent = Self {
            node,
            events,
            output: DataId::from(names::COMMAND_OUTPUT.to_string()),
            index: index as u32,
            robot,
        };
        agent
            .send(&swarm::wire::uds::encode_hello(index as u32))
            .map_err(failed("dora hello"))?;
        Ok(agent)
    }

    fn send(&mut self, bytes: &[u8]) -> std::result::Result<(), dora_node_api::NodeError> {
        self.node.send_output_bytes(
            self.output.clone(),
            MetadataParameters::default(),
            bytes.len(),
            bytes,
        )
    }
}

impl AgentLink for DoraAgent {
    type Error = AgentError;

    /// Answers each observation until dora stops the dataflow or the world's output closes
    /// (the world exited): either ends the serving without an error.
    fn serve(
        &mut self,
        respond: &mut dyn FnMut(&ObservationHeader, &[Neighbour]) -> Result<Command>,
    ) -> Result<()> {
        let robot = self.robot;
        let mut entries = Vec::new();
        let mut out = Vec::with_capacity(64);
        let mut refused = swarm::wire::refusals::Refusals::default();
        while let Some(event) = self.events.recv() {
            let data = match event {
                Event::Input { data, .. } => data,
                Event::Stop(_) | Event::InputClosed { .. } => break,
                _ => continue,
            };
            // The world's welcome: the route from the world has carried a message; the
            // second hello tells the world that this one has too.
            if data.is_empty() {
                self.send(&swarm::wire::uds::encode_hello(self.index))
                    .map_err(|e| AgentError::Port {
                        robot,
                        what: "dora hello",
                        source: e.to_string().into(),
                    })?;
                continue;
            }
            let decoded = <&[u8]>::try_from(&data)
                .map_err(|e| e.to_string())
                .and_then(|bytes| {
                    swarm::wire::uds::decode_observation(bytes, &mut entries)
                        .map_err(|e| e.to_string())
                });
            let header = match decoded {
                Ok(header) => header,
                Err(e) => {
                    // Counted and dropped, never the end of the agent.
                    refused.record("malformed dora input", || e.clone());
                    if refused.total.is_power_of_two() {
                        tracing::warn!(robot, total = refused.total, reason = %e, "refused a malformed input");
                    }
                    continue;
                }
            };
            let command = respond(&header, &entries)?;
            swarm::wire::uds::encode_command(&mut out, self.index, &command);
            self.send(&out).map_err(|e| AgentError::Port {
                robot,
                what: "dora send command",
                source: e.to_string().into(),
            })?;
        }
        Ok(())
    }
}
