//! The agent's end of the control loop over iceoryx2: it opens the services the world
//! created and answers each observation, woken through the run's futex words
//! ([`crate::transport::ticksync`]) or, on the event path, through its wake event.

use std::time::{Duration, Instant};

use crate::agent::await_world::{open_when_created, Opened};
use crate::agent::error::AgentError;
use crate::transport::command_board::BoardWriter;
use crate::transport::iox;
use crate::transport::link::{AgentLink, WaitMode, SPIN_BUDGET};
use crate::transport::namespace::Namespace;
use crate::transport::observation_board::{self, Found, ObservationCell};
use crate::transport::protocol::world_wake_event;
use crate::transport::services::{CommandService, EventService, ObservationService};
use crate::transport::ticksync::{self, TickSync};
use crate::transport::waiter::{self, Pass, Waiter, Wake};
use crate::wire::messages::{Command, Neighbour, ObservationHeader};
use crate::wire::names::service;
use iceoryx2::port::{
    listener::Listener, notifier::Notifier, publisher::Publisher, subscriber::Subscriber,
};
use iceoryx2::prelude::*;

/// How long a futex wait lasts before the agent looks for a stop request anyway.
const STOP_CHECK: Duration = Duration::from_millis(100);

/// How the agent is woken and wakes the world.
enum Wakeup {
    /// The run's futex words: one wake for all agents, the last answer wakes the world.
    Futex(TickSync),
    /// Its own wake event, and a notifier of the world's.
    Events(Box<EventPorts>),
}

/// The event path's ports.
struct EventPorts {
    wake: Listener<ipc::Service>,
    world_wake: Notifier<ipc::Service>,
    _services: (EventService, EventService),
}

/// The agent's node (kept alive: it owns the ports) and ports.
pub(crate) struct ShmAgent {
    _node: Node<ipc::Service>,
    observations: Subscriber<ipc::Service, [Neighbour], ObservationHeader>,
    commands: Publisher<ipc::Service, Command, ()>,
    /// Futex path: the board the commands go to; `None` sends them through `commands`.
    board: Option<BoardWriter>,
    /// Futex path: the robot's observation board, when the run has one; `None` reads the
    /// observations from `observations` alone.
    cell: Option<ObservationCell>,
    wakeup: Wakeup,
    mode: WaitMode,
    _services: (ObservationService, CommandService),
    robot: u32,
}

type Result<T> = std::result::Result<T, AgentError>;

/// Turns iceoryx2's error of port or operation `what` into robot `robot`'s [`AgentError`].
fn port<E: std::error::Error + Send + Sync + 'static>(
    robot: u32,
    what: &'static str,
) -> impl FnOnce(E) -> AgentError {
    move |e| AgentError::Port {
        robot,
        what,
        source: Box::new(e),
    }
}

impl ShmAgent {
    /// Opens robot `id`'s services in the order docs/PROTOCOL.md §4 gives (on the futex
    /// path the tick-sync file takes the place of the two events, followed by the
    /// observation board's reader and the command board): the command publisher comes last,
    /// as the world takes it for the sign that this agent is ready, and the world, seeing
    /// the reader, writes this robot's observations to the board from then on.
    ///
    /// The world creates a robot's observation service last of its services, after the
    /// tick-sync file or the world's wake event: the agent opens it first, waiting up to
    /// `patience` for it to appear ([`open_when_created`]), and then finds the rest.
    /// `None`: a termination request came while it waited.
    pub(crate) fn open(
        ns: &Namespace,
        id: u32,
        index: usize,
        events: bool,
        mode: WaitMode,
        patience: Duration,
    ) -> Result<Option<Self>> {
        let node = iox::node(ns, &crate::wire::names::node::agent(id))
            .map_err(|source| AgentError::Node { robot: id, source })?;
        let service_error = |source| AgentError::Service { robot: id, source };
        let observation_service = match open_when_created(
            patience,
            |pause| node.wait(pause).is_ok(),
            || crate::transport::services::open_observation(&node, id),
        ) {
            Opened::Done(service) => service.map_err(service_error)?,
            Opened::Stopped => return Ok(None),
        };
        let wake = if events {
            let service = crate::transport::services::open_event(&node, &service::agent_wake(id))
                .map_err(service_error)?;
            let listener = service
                .listener_builder()
                .create()
                .map_err(port(id, "wake listener"))?;
            Some((listener, service))
        } else {
            None
        };
        let observations = observation_service
            .subscriber_builder()
            .create()
            .map_err(port(id, "observation subscriber"))?;
        let wakeup = match wake {
            Some((wake, wake_service)) => {
                let world_service =
                    crate::transport::services::open_event(&node, service::WORLD_WAKE)
                        .map_err(service_error)?;
                let world_wake = world_service
                    .notifier_builder()
                    .default_event_id(world_wake_event(index))
                    .create()
                    .map_err(port(id, "world wake notifier"))?;
                Wakeup::Events(Box::new(EventPorts {
                    wake,
                    world_wake,
                    _services: (wake_service, world_service),
                }))
            }
            None => Wakeup::Futex(
                TickSync::open(&ticksync::path(ns))
                    .map_err(|source| AgentError::TickSync { robot: id, source })?,
            ),
        };
        let cell = match wakeup {
            Wakeup::Futex(_) => Self::open_cell(&node, id)?,
            Wakeup::Events(_) => None,
        };
        let board = match wakeup {
            Wakeup::Futex(_) => BoardWriter::open(&node, id).map_err(|e| AgentError::Port {
                robot: id,
                what: "command board",
                source: Box::new(e),
            })?,
            Wakeup::Events(_) => None,
        };
        let command_service =
            crate::transport::services::open_command(&node, id).map_err(service_error)?;
        let commands = command_service.publisher_builder().create().map_err(port(
            id,
            "command publisher (is another process publishing as this robot?)",
        ))?;
        Ok(Some(Self {
            _node: node,
            observations,
            commands,
            board,
            cell,
            wakeup,
            mode,
            _services: (observation_service, command_service),
            robot: id,
        }))
    }

    /// Robot `id`'s observation board, unless `SWARM_OBSERVATIONS=queue` turns it off or the
    /// run has none. A board that is there but admits no reader is refused: its readers are
    /// then a killed predecessor's the supervisor has not removed, and the world, seeing them,
    /// would write a cell this agent does not read.
    fn open_cell(node: &Node<ipc::Service>, id: u32) -> Result<Option<ObservationCell>> {
        let on =
            observation_board::boards_on(|name| std::env::var(name).ok()).map_err(|value| {
                AgentError::BadEnv {
                    name: observation_board::ENV_OBSERVATIONS,
                    value,
                }
            })?;
        if !on {
            return Ok(None);
        }
        ObservationCell::open(node, id).map_err(|source| AgentError::Port {
            robot: id,
            what: "observation board reader",
            source,
        })
    }

    /// Answers every observation waiting; returns how many.
    fn answer_all(
        &self,
        respond: &mut dyn FnMut(&ObservationHeader, &[Neighbour]) -> Result<Command>,
    ) -> Result<usize> {
        self.answer_new(None, respond)
    }

    /// Answers the observations waiting, oldest first, until the queue is empty or, with
    /// `caught_up_at = Some(g)`, until the one of the tick that generation `g` published
    /// (see [`ticksync::caught_up`]): nothing newer can be queued behind it, so the futex
    /// path saves the receive that would only find the queue empty. Returns how many.
    fn answer_queued(
        &self,
        caught_up_at: Option<u32>,
        respond: &mut dyn FnMut(&ObservationHeader, &[Neighbour]) -> Result<Command>,
    ) -> Result<usize> {
        let mut served = 0;
        while let Some(sample) = self
            .observations
            .receive()
            .map_err(port(self.robot, "receive"))?
        {
            // On the futex path the world's sample has room for the longest observation:
            // the header says how many entries are this tick's (PROTOCOL.md §3).
            let header = sample.user_header();
            let entries =
                &sample.payload()[..(header.entries as usize).min(sample.payload().len())];
            self.answer_one(header, entries, respond)?;
            served += 1;
            if caught_up_at.is_some_and(|g| ticksync::caught_up(sample.user_header().tick, g)) {
                break;
            }
        }
        Ok(served)
    }

    /// Answers one observation: the command to its board (or queue), then the countdown or
    /// the world's wake event.
    fn answer_one(
        &self,
        header: &ObservationHeader,
        entries: &[Neighbour],
        respond: &mut dyn FnMut(&ObservationHeader, &[Neighbour]) -> Result<Command>,
    ) -> Result<()> {
        let command = respond(header, entries)?;
        match &self.board {
            // Written before the countdown below: see crate::transport::command_board.
            Some(board) => board.write(command),
            None => {
                self.commands
                    .send_copy(command)
                    .map_err(port(self.robot, "send command"))?;
            }
        }
        match &self.wakeup {
            Wakeup::Futex(sync) => {
                sync.answered(command.tick);
            }
            Wakeup::Events(ports) if self.mode != WaitMode::Spin => {
                ports
                    .world_wake
                    .notify()
                    .map_err(port(self.robot, "wake world"))?;
            }
            Wakeup::Events(_) => {}
        }
        Ok(())
    }

    /// Answers what is new: the board's cell when the agent reads one, and the queue
    /// ([`Self::answer_queued`]) when the cell holds nothing new or says the observation is
    /// there (the world sends through the queue to an agent it does not see reading).
    /// Returns how many.
    fn answer_new(
        &self,
        caught_up_at: Option<u32>,
        respond: &mut dyn FnMut(&ObservationHeader, &[Neighbour]) -> Result<Command>,
    ) -> Result<usize> {
        if let Some(cell) = &self.cell {
            if let Found::Observation(value) = cell.look() {
                self.answer_one(&value.header, value.entries(), respond)?;
                return Ok(1);
            }
        }
        self.answer_queued(caught_up_at, respond)
    }

    /// Whether the process was asked to stop (a flag: cheap enough for every pass).
    fn stopped(&self) -> bool {
        crate::transport::iox::stop_requested()
    }

    /// Polls until `ready()` or the spin budget runs out; true if `ready()` came first.
    fn spin_until(ready: impl Fn() -> bool) -> bool {
        let until = Instant::now() + SPIN_BUDGET;
        while Instant::now() < until {
            if ready() {
                return true;
            }
            std::hint::spin_loop();
        }
        false
    }

    /// Busy-polls for observations until asked to stop (spin mode).
    fn serve_spinning(
        &self,
        respond: &mut dyn FnMut(&ObservationHeader, &[Neighbour]) -> Result<Command>,
    ) -> Result<()> {
        loop {
            if self.answer_all(respond)? == 0 {
                if self.stopped() {
                    return Ok(());
                }
                std::hint::spin_loop();
            }
        }
    }

    /// The futex path: answer what is there, else wait for the next generation.
    fn serve_futex(
        &self,
        sync: &TickSync,
        respond: &mut dyn FnMut(&ObservationHeader, &[Neighbour]) -> Result<Command>,
    ) -> Result<()> {
        loop {
            // Read the generation before looking: a tick published after this read changes
            // it, so the wait below returns at once instead of sleeping through it.
            let seen = sync.generation();
            self.answer_new(Some(seen), respond)?;
            if self.mode == WaitMode::Adaptive && Self::spin_until(|| sync.generation() != seen) {
                continue;
            }
            sync.wait_generation(seen, STOP_CHECK);
            // A flag set by the signal handler (crate::sys::signals::chain): one load, looked
            // at on every pass.
            if self.stopped() {
                return Ok(());
            }
        }
    }

    /// The event path: drain-then-wait on the agent's wake event.
    fn serve_events(
        &self,
        wake: &Listener<ipc::Service>,
        respond: &mut dyn FnMut(&ObservationHeader, &[Neighbour]) -> Result<Command>,
    ) -> Result<()> {
        let waitset = waiter::waitset()?;
        let mut waiter = Waiter::new(&waitset, &[wake])?;
        loop {
            waiter.settle(|_| -> Result<Pass> {
                Ok(Pass::after(self.answer_all(respond)?, false))
            })?;
            if self.mode == WaitMode::Adaptive
                && Self::spin_until(|| self.observations.has_samples().unwrap_or(true))
            {
                continue;
            }
            if waiter.block(None)? == Wake::Terminate {
                return Ok(());
            }
        }
    }
}

impl AgentLink for ShmAgent {
    type Error = AgentError;

    fn serve(
        &mut self,
        respond: &mut dyn FnMut(&ObservationHeader, &[Neighbour]) -> Result<Command>,
    ) -> Result<()> {
        if self.mode == WaitMode::Spin {
            return self.serve_spinning(respond);
        }
        match &self.wakeup {
            Wakeup::Futex(sync) => self.serve_futex(sync, respond),
            Wakeup::Events(ports) => self.serve_events(&ports.wake, respond),
        }
    }
}
