//! Every iceoryx2 service of a run, created by the world with its final limits before any
//! agent starts (the creator's limits are fixed; an opener cannot raise them), and opened by
//! agents, the supervisor and the bridge. `max_publishers = 1` on each command service means
//! nobody else can publish commands as robot i once its agent holds the publisher.

use iceoryx2::port::backpressure_strategy::BackpressureStrategy;
use iceoryx2::prelude::*;
use iceoryx2::service::builder::blackboard::{BlackboardCreateError, BlackboardOpenError};
use iceoryx2::service::builder::event::{EventCreateError, EventOpenError};
use iceoryx2::service::builder::publish_subscribe::{
    PublishSubscribeCreateError, PublishSubscribeOpenError,
};
use iceoryx2::service::port_factory::{blackboard, event, publish_subscribe};
use iceoryx2::service::service_name::ServiceNameError;

use crate::wire::messages::{Command, Neighbour, ObservationHeader, RobotState, StateHeader};
use crate::wire::names::service;

/// The port factory of an agent's observation service.
pub type ObservationService =
    publish_subscribe::PortFactory<ipc::Service, [Neighbour], ObservationHeader>;
/// The port factory of an agent's command service.
pub type CommandService = publish_subscribe::PortFactory<ipc::Service, Command, ()>;
/// The port factory of an agent's command board (futex path): one `Command` under each of
/// the keys `0..COMMAND_CELLS`.
pub type CommandBoard = blackboard::PortFactory<ipc::Service, u64>;
/// Cells of a command board, one per agent process of the robot: the first and up to three
/// successors. A SIGKILLed agent leaves its cell marked as written (a cell admits one
/// writing handle, and only the handle's drop clears the mark), so each successor writes
/// the first cell no predecessor holds ([`crate::transport::command_board`]); once all are
/// held, commands go through the queue. A cell costs a few hundred bytes of the board.
pub const COMMAND_CELLS: u64 = 4;
/// A command board's value before its agent's first write: for a tick no run reaches, so
/// that the world, reading a board while it waits, never takes it for an answer (an
/// all-zero command would be a valid answer to tick 0).
pub const NO_COMMAND_YET: Command = Command {
    tick: u64::MAX,
    velocity: [0.0; 2],
    observation_received_ns: 0,
    sent_ns: 0,
};
/// The port factory of the world state service.
pub type StateService = publish_subscribe::PortFactory<ipc::Service, [RobotState], StateHeader>;
/// The port factory of an event service.
pub type EventService = event::PortFactory<ipc::Service>;

/// Samples the state service buffers for each reader: the world runs at most this far ahead
/// of the supervisor, then waits (states are never dropped).
pub const STATE_BUFFER: usize = 512;

/// Why a service of the run could not be created or opened; `service` is its name (see
/// [`crate::wire::names::service`]), and the source is iceoryx2's own error, kept whole so
/// that a caller can tell e.g. "already exists" from "limits exceeded".
#[derive(Debug, thiserror::Error)]
pub enum ServiceError {
    /// iceoryx2 refused the service name.
    #[error("service name {service:?}")]
    Name {
        /// The service name.
        service: String,
        /// Why iceoryx2 refused it.
        #[source]
        source: ServiceNameError,
    },
    /// A publish-subscribe service could not be created.
    #[error("create {service}")]
    CreatePublishSubscribe {
        /// The service name.
        service: String,
        /// What iceoryx2 said.
        #[source]
        source: PublishSubscribeCreateError,
    },
    /// A publish-subscribe service could not be opened.
    #[error("open {service}")]
    OpenPublishSubscribe {
        /// The service name.
        service: String,
        /// What iceoryx2 said.
        #[source]
        source: PublishSubscribeOpenError,
    },
    /// A blackboard service could not be created.
    #[error("create {service}")]
    CreateBlackboard {
        /// The service name.
        service: String,
        /// What iceoryx2 said.
        #[source]
        source: BlackboardCreateError,
    },
    /// A blackboard service could not be opened.
    #[error("open {service}")]
    OpenBlackboard {
        /// The service name.
        service: String,
        /// What iceoryx2 said.
        #[source]
        source: BlackboardOpenError,
    },
    /// An event service could not be created.
    #[error("create {service}")]
    CreateEvent {
        /// The service name.
        service: String,
        /// What iceoryx2 said.
        #[source]
        source: EventCreateError,
    },
    /// An event service could not be opened.
    #[error("open {service}")]
    OpenEvent {
        /// The service name.
        service: String,
        /// What iceoryx2 said.
        #[source]
        source: EventOpenError,
    },
}

impl ServiceError {
    /// Whether the service does not exist (yet): the one failure an agent started before
    /// the world finished creating its services waits out.
    pub fn is_missing(&self) -> bool {
        matches!(
            self,
            Self::OpenPublishSubscribe {
                source: PublishSubscribeOpenError::DoesNotExist,
                ..
            } | Self::OpenBlackboard {
                source: BlackboardOpenError::DoesNotExist,
                ..
            } | Self::OpenEvent {
                source: EventOpenError::DoesNotExist,
                ..
            }
        )
    }
}

fn name(s: &str) -> Result<ServiceName, ServiceError> {
    ServiceName::new(s).map_err(|source| ServiceError::Name {
        service: s.to_string(),
        source,
    })
}

/// Creates (world) agent `id`'s observation service for up to `max_entries` entries.
pub fn create_observation(
    node: &Node<ipc::Service>,
    id: u32,
) -> Result<ObservationService, ServiceError> {
    let n = service::observation(id);
    node.service_builder(&name(&n)?)
        .publish_subscribe::<[Neighbour]>()
        .user_header::<ObservationHeader>()
        .max_publishers(1)
        .max_subscribers(2)
        .max_nodes(4)
        .subscriber_max_buffer_size(2)
        .history_size(0)
        .create()
        .map_err(|source| ServiceError::CreatePublishSubscribe { service: n, source })
}

/// Opens (agent) agent `id`'s observation service.
pub fn open_observation(
    node: &Node<ipc::Service>,
    id: u32,
) -> Result<ObservationService, ServiceError> {
    let n = service::observation(id);
    node.service_builder(&name(&n)?)
        .publish_subscribe::<[Neighbour]>()
        .user_header::<ObservationHeader>()
        .open()
        .map_err(|source| ServiceError::OpenPublishSubscribe { service: n, source })
}

/// Creates (world) agent `id`'s command service: one publisher, one subscriber.
pub fn create_command(node: &Node<ipc::Service>, id: u32) -> Result<CommandService, ServiceError> {
    let n = service::command(id);
    node.service_builder(&name(&n)?)
        .publish_subscribe::<Command>()
        .max_publishers(1)
        .max_subscribers(1)
        .max_nodes(4)
        .subscriber_max_buffer_size(4)
        .history_size(0)
        .create()
        .map_err(|source| ServiceError::CreatePublishSubscribe { service: n, source })
}

/// Opens (agent) agent `id`'s command service.
pub fn open_command(node: &Node<ipc::Service>, id: u32) -> Result<CommandService, ServiceError> {
    let n = service::command(id);
    node.service_builder(&name(&n)?)
        .publish_subscribe::<Command>()
        .open()
        .map_err(|source| ServiceError::OpenPublishSubscribe { service: n, source })
}

/// Creates (world) agent `id`'s command board, the futex path's way for commands: one
/// writer (the agent) and one reader (the world), holding the latest `Command`. A write is
/// a store into a lock-free cell and a read a load of it, where the command queue costs a
/// loan, a send and a reclaim on the agent's side and a receive and a release on the
/// world's (measured in BENCHMARKS.md, "Ideas tried", commit 3e2e624).
pub fn create_command_board(
    node: &Node<ipc::Service>,
    id: u32,
) -> Result<CommandBoard, ServiceError> {
    let n = service::command_board(id);
    let mut creator = node
        .service_builder(&name(&n)?)
        .blackboard_creator::<u64>()
        .max_readers(1)
        .max_nodes(4);
    for cell in 0..COMMAND_CELLS {
        creator = creator.add::<Command>(cell, NO_COMMAND_YET);
    }
    creator
        .create()
        .map_err(|source| ServiceError::CreateBlackboard { service: n, source })
}

/// Opens (agent) agent `id`'s command board.
pub fn open_command_board(
    node: &Node<ipc::Service>,
    id: u32,
) -> Result<CommandBoard, ServiceError> {
    let n = service::command_board(id);
    node.service_builder(&name(&n)?)
        .blackboard_opener::<u64>()
        .open()
        .map_err(|source| ServiceError::OpenBlackboard { service: n, source })
}

/// Creates (world) the event service that wakes agent `id`.
pub fn create_agent_wake(node: &Node<ipc::Service>, id: u32) -> Result<EventService, ServiceError> {
    let n = service::agent_wake(id);
    node.service_builder(&name(&n)?)
        .event()
        .max_notifiers(1)
        .max_listeners(1)
        .max_nodes(4)
        // Every drain scans the event-id bit set: keep it to the one id used (default 255,
        // which made the agents' drains their largest user-space cost under perf).
        .event_id_max_value(1)
        .create()
        .map_err(|source| ServiceError::CreateEvent { service: n, source })
}

/// Opens an event service by name.
pub fn open_event(node: &Node<ipc::Service>, n: &str) -> Result<EventService, ServiceError> {
    node.service_builder(&name(n)?)
        .event()
        .open()
        .map_err(|source| ServiceError::OpenEvent {
            service: n.to_string(),
            source,
        })
}

/// Creates (world) the event that wakes it; agents notify with their robot index as event id.
pub fn create_world_wake(
    node: &Node<ipc::Service>,
    robots: usize,
) -> Result<EventService, ServiceError> {
    node.service_builder(&name(service::WORLD_WAKE)?)
        .event()
        .max_notifiers(robots + 2)
        .max_listeners(1)
        .max_nodes(robots + 4)
        .event_id_max_value(robots.max(1))
        .create()
        .map_err(|source| ServiceError::CreateEvent {
            service: service::WORLD_WAKE.to_string(),
            source,
        })
}

/// Creates (world) the state service; created last, so that it existing means the world is ready.
pub fn create_state(
    node: &Node<ipc::Service>,
) -> Result<(StateService, EventService), ServiceError> {
    let wake = node
        .service_builder(&name(service::STATE_WAKE)?)
        .event()
        .max_notifiers(1)
        .max_listeners(4)
        .max_nodes(8)
        .event_id_max_value(1)
        .create()
        .map_err(|source| ServiceError::CreateEvent {
            service: service::STATE_WAKE.to_string(),
            source,
        })?;
    let state = node
        .service_builder(&name(service::STATE)?)
        .publish_subscribe::<[RobotState]>()
        .user_header::<StateHeader>()
        .max_publishers(1)
        .max_subscribers(4)
        .max_nodes(8)
        .subscriber_max_buffer_size(STATE_BUFFER)
        .enable_safe_overflow(false)
        .history_size(0)
        .create()
        .map_err(|source| ServiceError::CreatePublishSubscribe {
            service: service::STATE.to_string(),
            source,
        })?;
    Ok((state, wake))
}

/// Opens (supervisor, tools) the state service.
pub fn open_state(node: &Node<ipc::Service>) -> Result<StateService, ServiceError> {
    node.service_builder(&name(service::STATE)?)
        .publish_subscribe::<[RobotState]>()
        .user_header::<StateHeader>()
        .open()
        .map_err(|source| ServiceError::OpenPublishSubscribe {
            service: service::STATE.to_string(),
            source,
        })
}

/// The state publisher's backpressure: wait for the reader rather than drop a state.
pub fn state_backpressure() -> BackpressureStrategy {
    BackpressureStrategy::RetryUntilDelivered
}
