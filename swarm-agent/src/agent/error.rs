//! Why an agent stopped before its world did: every failure of the agent API, each naming
//! the robot and what failed, so a user's controller gets a clear error and not a panic.

use crate::transport::iox::NodeError;
use crate::transport::services::ServiceError;
use crate::transport::ticksync::TickSyncError;
use crate::transport::waiter::WaitError;

/// A boxed error of iceoryx2 or of a user's controller.
pub type BoxError = Box<dyn std::error::Error + Send + Sync + 'static>;

/// Why an agent could not join its run or stopped serving it.
#[derive(Debug, thiserror::Error)]
pub enum AgentError {
    /// An environment variable the supervisor sets is missing (the program was not started
    /// by a supervisor, or by one of another version).
    #[error("environment variable {name} is not set (agents are started by `supervisor run`)")]
    MissingEnv {
        /// The variable.
        name: &'static str,
    },
    /// An environment variable has a value the agent cannot read.
    #[error("environment variable {name}={value:?} cannot be read")]
    BadEnv {
        /// The variable.
        name: &'static str,
        /// Its value.
        value: String,
    },
    /// The agent's iceoryx2 node could not be created.
    #[error("robot {robot}: iceoryx2 node")]
    Node {
        /// The robot id.
        robot: u32,
        /// Why.
        #[source]
        source: NodeError,
    },
    /// One of the robot's services could not be opened (the world has not created it, or
    /// its type or limits differ from this agent's).
    #[error("robot {robot}: service")]
    Service {
        /// The robot id.
        robot: u32,
        /// Why.
        #[source]
        source: ServiceError,
    },
    /// A port, a receive or a send of iceoryx2 failed.
    #[error("robot {robot}: {what}")]
    Port {
        /// The robot id.
        robot: u32,
        /// Which port or operation.
        what: &'static str,
        /// iceoryx2's error.
        #[source]
        source: BoxError,
    },
    /// The run's tick-sync file could not be used.
    #[error("robot {robot}: tick sync")]
    TickSync {
        /// The robot id.
        robot: u32,
        /// Why.
        #[source]
        source: TickSyncError,
    },
    /// Waiting for the robot's wake event failed (the agent's log names the robot).
    #[error("wait for observations")]
    Wait(#[from] WaitError),
    /// A socket operation of the Unix-socket transport failed.
    #[error("robot {robot}: {what}")]
    Socket {
        /// The robot id.
        robot: u32,
        /// Which operation (with the socket's path).
        what: String,
        /// What the OS said.
        #[source]
        source: std::io::Error,
    },
    /// The controller (or the code around it) failed while answering tick `tick`.
    #[error("robot {robot}: controller failed at tick {tick}")]
    Controller {
        /// The robot id.
        robot: u32,
        /// The tick being answered.
        tick: u64,
        /// The controller's error.
        #[source]
        source: BoxError,
    },
}

impl AgentError {
    /// What a peer transport's failed operation `what` of robot `robot` is, for `map_err`:
    /// [`AgentError::Port`] with the transport's message as its source.
    #[cfg(any(feature = "zenoh", feature = "dds"))]
    pub(crate) fn port(robot: u32, what: &'static str) -> impl Fn(String) -> AgentError {
        move |e| AgentError::Port {
            robot,
            what,
            source: e.into(),
        }
    }
}
