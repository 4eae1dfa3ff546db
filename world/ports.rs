//! The world's iceoryx2 ports: it creates every service of the run, then holds the publishing
//! and receiving ends.

use std::time::{Duration, Instant};

use anyhow::{bail, Result};
use iceoryx2::port::{
    listener::Listener, notifier::Notifier, publisher::Publisher, subscriber::Subscriber,
};
use iceoryx2::prelude::*;
use swarm::iox::{self, CommandService, EventService, Namespace, ObservationService, StateService};
use swarm::scenario::Scenario;
use swarm::wire::{Command, Neighbour, ObservationHeader, RobotState, StateHeader};

/// One agent's ends, seen from the world.
pub struct AgentPorts {
    pub observations: Publisher<ipc::Service, [Neighbour], ObservationHeader>,
    pub commands: Subscriber<ipc::Service, Command, ()>,
    pub wake: Notifier<ipc::Service>,
    observation_service: ObservationService,
    command_service: CommandService,
    _wake_service: EventService,
}

/// Every port the world holds.
pub struct WorldPorts {
    pub node: Node<ipc::Service>,
    pub agents: Vec<AgentPorts>,
    pub world_wake: Listener<ipc::Service>,
    pub state: Publisher<ipc::Service, [RobotState], StateHeader>,
    pub state_wake: Notifier<ipc::Service>,
    _world_wake_service: EventService,
    state_service: StateService,
    _state_wake_service: EventService,
}

fn err(what: &str, e: impl std::fmt::Debug) -> anyhow::Error {
    anyhow::anyhow!("{what}: {e:?}")
}

impl WorldPorts {
    /// Creates every service of the run with its final limits, state last.
    pub fn create(ns: &Namespace, scn: &Scenario) -> Result<Self> {
        let node = iox::node(ns, "world")?;
        let max_entries = scn.robots.len() + scn.obstacles().len();
        let mut agents = Vec::with_capacity(scn.robots.len());
        for robot in &scn.robots {
            let observation_service = iox::create_observation(&node, robot.id)?;
            let observations = observation_service
                .publisher_builder()
                .initial_max_slice_len(max_entries.max(1))
                .create()
                .map_err(|e| err("observation publisher", e))?;
            let command_service = iox::create_command(&node, robot.id)?;
            let commands = command_service
                .subscriber_builder()
                .create()
                .map_err(|e| err("command subscriber", e))?;
            let wake_service = iox::create_agent_wake(&node, robot.id)?;
            let wake = wake_service
                .notifier_builder()
                .create()
                .map_err(|e| err("agent wake notifier", e))?;
            agents.push(AgentPorts {
                observations,
                commands,
                wake,
                observation_service,
                command_service,
                _wake_service: wake_service,
            });
        }
        let world_wake_service = iox::create_world_wake(&node, scn.robots.len())?;
        let world_wake = world_wake_service
            .listener_builder()
            .create()
            .map_err(|e| err("world wake listener", e))?;
        let (state_service, state_wake_service) = iox::create_state(&node)?;
        let state = state_service
            .publisher_builder()
            .initial_max_slice_len(scn.robots.len())
            .backpressure_strategy(iox::state_backpressure())
            .create()
            .map_err(|e| err("state publisher", e))?;
        let state_wake = state_wake_service
            .notifier_builder()
            .create()
            .map_err(|e| err("state wake notifier", e))?;
        Ok(Self {
            node,
            agents,
            world_wake,
            state,
            state_wake,
            _world_wake_service: world_wake_service,
            state_service,
            _state_wake_service: state_wake_service,
        })
    }

    /// Waits until every agent holds its command publisher and observation subscriber and a
    /// reader holds the state; false when asked to terminate first.
    pub fn wait_for_peers(&self, timeout: Duration) -> Result<bool> {
        let start = Instant::now();
        loop {
            let agents_ready = self.agents.iter().all(|a| {
                a.command_service.dynamic_config().number_of_publishers() == 1
                    && a.observation_service
                        .dynamic_config()
                        .number_of_subscribers()
                        >= 1
            });
            if agents_ready && self.state_service.dynamic_config().number_of_subscribers() >= 1 {
                return Ok(true);
            }
            if start.elapsed() > timeout {
                let missing: Vec<usize> = (0..self.agents.len())
                    .filter(|&i| {
                        self.agents[i]
                            .command_service
                            .dynamic_config()
                            .number_of_publishers()
                            == 0
                    })
                    .collect();
                bail!("peers did not connect within {timeout:?}; agents without a command publisher (indices): {missing:?}");
            }
            if self.node.wait(Duration::from_millis(1)).is_err() {
                return Ok(false);
            }
        }
    }
}
