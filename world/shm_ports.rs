//! The world's iceoryx2 ports for every agent: it creates each agent's observation and
//! command services (and, on the futex path, its boards) with their final limits, in the
//! order that lets agents start while the world is still creating, and takes the agents'
//! commands from them. [`crate::shm_link`] drives the tick over these ports.

use std::cell::Cell;
use std::path::Path;

use anyhow::{Context, Result};
use iceoryx2::port::{listener::Listener, notifier::Notifier, subscriber::Subscriber};
use iceoryx2::prelude::*;
use swarm::config::model::Scenario;
use swarm::ops::clock::now_ns;
use swarm::transport::command_board::BoardReader;
use swarm::transport::link::OnCommand;
use swarm::transport::observation_board::{self, ObservationWriter, ENV_OBSERVATIONS};
use swarm::transport::services::{
    CommandService, EventService, ObservationService, NO_COMMAND_YET,
};
use swarm::transport::ticksync::TickSync;
use swarm::wire::messages::Command;

use crate::shm_publish::ObservationPublisher;
use crate::shm_wait::Commands;

/// One agent's ends, seen from the world.
pub(crate) struct AgentPorts {
    pub(crate) observations: ObservationPublisher,
    pub(crate) commands: Subscriber<ipc::Service, Command, ()>,
    /// Event path only: the agent's wake event.
    pub(crate) wake: Option<(Notifier<ipc::Service>, EventService)>,
    /// Futex path only: the agent's command board, and the tick of the last command taken
    /// from it (each written command is handed on once).
    board: Option<(BoardReader, Cell<u64>)>,
    /// Futex path only (unless `SWARM_OBSERVATIONS=queue`): the agent's observation board,
    /// written while the agent reads it.
    pub(crate) cell: Option<ObservationWriter>,
    pub(crate) observation_service: ObservationService,
    pub(crate) command_service: CommandService,
}

/// The world's iceoryx2 ports for every agent.
pub struct ShmPorts {
    pub(crate) agents: Vec<AgentPorts>,
    /// The robots' ids, in index order (for messages).
    pub(crate) ids: Vec<u32>,
    /// The longest observation of the run (robots, obstacles, motion and self entries:
    /// `motion_entries::max_entries`); each sample has room for it.
    pub(crate) max_entries: usize,
    /// What wakes the world, created before any robot's services.
    pub(crate) wake: WorldWake,
}

/// What the world is woken through, as created.
pub(crate) enum WorldWake {
    /// The futex path: the run's tick-sync file.
    Futex(TickSync),
    /// The event path: the world's wake event, its listener and its service (boxed: the
    /// ports are large, the tick-sync file a pointer).
    Events(Box<(Listener<ipc::Service>, EventService)>),
}

impl ShmPorts {
    /// Creates every agent's services with their final limits, and the run's tick-sync
    /// file `sync` or, with `events`, the wake events of the event path.
    ///
    /// The order lets agents start while the world is still creating (the supervisor starts
    /// them early): the tick-sync file or the world's own wake event comes first, and of
    /// each robot's services its observation service comes last, so an agent that finds its
    /// observation service finds all it needs ([`swarm::transport::protocol`], "Who creates
    /// what"). After each robot the tick-sync file's `created` word counts it. On the futex
    /// path each robot's observation board comes before its observation service, unless
    /// [`ENV_OBSERVATIONS`] is `queue`, for the first `boards` robots (as many as the
    /// open-files limit leaves room for: `crate::descriptors`).
    pub fn create(
        node: &Node<ipc::Service>,
        scn: &Scenario,
        events: bool,
        sync: &Path,
        boards: usize,
    ) -> Result<Self> {
        let max_entries = swarm::run::motion_entries::max_entries(scn);
        let cells = !events
            && observation_board::boards_on(|name| std::env::var(name).ok()).map_err(|value| {
                anyhow::anyhow!("{ENV_OBSERVATIONS}={value:?}: expected \"board\" or \"queue\"")
            })?;
        let world_wake = if events {
            let service = swarm::transport::services::create_world_wake(node, scn.robots.len())?;
            let listener = service
                .listener_builder()
                .create()
                .context("world wake listener")?;
            WorldWake::Events(Box::new((listener, service)))
        } else {
            WorldWake::Futex(TickSync::create(sync)?)
        };
        if cells && boards < scn.robots.len() {
            tracing::warn!(
                boards,
                robots = scn.robots.len(),
                "observation boards for the first {boards} robots only: the open-files limit \
                 leaves no room for more (a board holds about {} descriptors in the world); \
                 the other robots read their observations from the queue",
                crate::descriptors::PER_BOARD
            );
        }
        let mut agents = Vec::with_capacity(scn.robots.len());
        for (index, robot) in scn.robots.iter().enumerate() {
            let command_service = swarm::transport::services::create_command(node, robot.id)?;
            let commands = command_service
                .subscriber_builder()
                .create()
                .context("command subscriber")?;
            let board = if events {
                None
            } else {
                Some((
                    BoardReader::create(node, robot.id)?,
                    Cell::new(NO_COMMAND_YET.tick),
                ))
            };
            let cell =
                if cells && index < boards {
                    Some(ObservationWriter::create(node, robot.id).map_err(|e| {
                        anyhow::anyhow!("robot {}'s observation board: {e}", robot.id)
                    })?)
                } else {
                    None
                };
            let wake = if events {
                let service = swarm::transport::services::create_agent_wake(node, robot.id)?;
                let notifier = service
                    .notifier_builder()
                    .create()
                    .context("agent wake notifier")?;
                Some((notifier, service))
            } else {
                None
            };
            let observation_service =
                swarm::transport::services::create_observation(node, robot.id)?;
            let observations = observation_service
                .publisher_builder()
                .initial_max_slice_len(max_entries.max(1))
                .create()
                .context("observation publisher")?;
            agents.push(AgentPorts {
                observations,
                commands,
                wake,
                board,
                cell,
                observation_service,
                command_service,
            });
            if let WorldWake::Futex(sync) = &world_wake {
                sync.set_created(agents.len());
            }
        }
        Ok(Self {
            max_entries: max_entries.max(1),
            agents,
            ids: scn.robots.iter().map(|r| r.id).collect(),
            wake: world_wake,
        })
    }
}

impl ShmPorts {
    /// Takes robot `i`'s newest command from its board if not taken before, then, unless
    /// that is the one for `tick` (the tick the world waits for), its queued commands,
    /// stopping after the one for `tick` (nothing newer can be queued behind it) or when
    /// the queue is empty; without `tick`, the whole queue. A late answer to an earlier
    /// tick is handed on too (the real-time world may still use it). True once
    /// `on_command` has what it needs; it is told the commands were taken at `taken_ns`.
    pub(crate) fn take_until(
        &self,
        i: usize,
        tick: Option<u64>,
        taken_ns: u64,
        on_command: &mut OnCommand<'_>,
    ) -> Result<bool> {
        if let (Some(tick), Some((board, taken))) = (tick, &self.agents[i].board) {
            let command = board.latest(tick);
            if command.tick != taken.get() {
                taken.set(command.tick);
                if on_command(i, &command, taken_ns) {
                    return Ok(true);
                }
            }
            if command.tick == tick {
                return Ok(false);
            }
        }
        let tag = tick.map(|t| t as u32 & 0xffff);
        while let Some(sample) = self.agents[i]
            .commands
            .receive()
            .context("receive command")?
        {
            if on_command(i, &sample, taken_ns) {
                return Ok(true);
            }
            if tag == Some(sample.tick as u32 & 0xffff) {
                break;
            }
        }
        Ok(false)
    }
}

impl Commands for ShmPorts {
    /// Robots served.
    fn robots(&self) -> usize {
        self.agents.len()
    }

    /// Takes every command waiting, robot by robot; true once `on_command` has what it needs.
    fn take_all(&self, on_command: &mut OnCommand<'_>) -> Result<bool> {
        let taken_ns = now_ns();
        for i in 0..self.agents.len() {
            if self.take_until(i, None, taken_ns, on_command)? {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// Takes robot `i`'s commands until its queue is empty; true once `on_command` has what it
    /// needs.
    fn take(&self, i: usize, on_command: &mut OnCommand<'_>) -> Result<bool> {
        self.take_until(i, None, now_ns(), on_command)
    }

    /// [`ShmPorts::take_until`] for every robot.
    fn take_all_until(&self, tick: u64, on_command: &mut OnCommand<'_>) -> Result<bool> {
        let taken_ns = now_ns();
        for i in 0..self.agents.len() {
            if self.take_until(i, Some(tick), taken_ns, on_command)? {
                return Ok(true);
            }
        }
        Ok(false)
    }
}
