//! The world's end of the control loop over iceoryx2: it creates each agent's observation
//! and command services with their final limits, and wakes and waits through the run's
//! futex words ([`swarm::transport::ticksync`]) or, on the event path, through one iceoryx2
//! event per agent and one WaitSet.

use std::cell::Cell;
use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::port::{listener::Listener, notifier::Notifier, subscriber::Subscriber};
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSet;
use swarm::config::model::Scenario;
use swarm::ops::clock::now_ns;
use swarm::transport::command_board::BoardReader;
use swarm::transport::link::{Flow, OnCommand, WaitMode, WorldLink};
use swarm::transport::observation_board::{self, ObservationWriter, ENV_OBSERVATIONS};
use swarm::transport::protocol::{agent_present, agent_ready};
use swarm::transport::services::{
    CommandService, EventService, ObservationService, NO_COMMAND_YET,
};
use swarm::transport::ticksync::TickSync;
use swarm::transport::waiter::Waiter;
use swarm::wire::messages::{Command, Neighbour, ObservationHeader};

use crate::shm_publish::{send_exact, Loans, ObservationPublisher};
use crate::shm_wait::Commands;

/// One agent's ends, seen from the world.
struct AgentPorts {
    observations: ObservationPublisher,
    commands: Subscriber<ipc::Service, Command, ()>,
    /// Event path only: the agent's wake event.
    wake: Option<(Notifier<ipc::Service>, EventService)>,
    /// Futex path only: the agent's command board, and the tick of the last command taken
    /// from it (each written command is handed on once).
    board: Option<(BoardReader, Cell<u64>)>,
    /// Futex path only (unless `SWARM_OBSERVATIONS=queue`): the agent's observation board,
    /// written while the agent reads it.
    cell: Option<ObservationWriter>,
    observation_service: ObservationService,
    command_service: CommandService,
}

/// The world's iceoryx2 ports for every agent.
pub struct ShmPorts {
    agents: Vec<AgentPorts>,
    /// The robots' ids, in index order (for messages).
    ids: Vec<u32>,
    /// The longest observation of the run (robots, obstacles, motion and self entries:
    /// `motion_entries::max_entries`); each sample has room for it.
    max_entries: usize,
    /// What wakes the world, created before any robot's services.
    wake: WorldWake,
}

/// What the world is woken through, as created.
enum WorldWake {
    /// The futex path: the run's tick-sync file.
    Futex(TickSync),
    /// The event path: the world's wake event, its listener and its service (boxed: the
    /// ports are large, the tick-sync file a pointer).
    Events(Box<(Listener<ipc::Service>, EventService)>),
}

/// How the world is woken.
enum Wakeup<'a> {
    /// By the last agent to answer, through the countdown word.
    Futex(&'a TickSync),
    /// By every command's own event.
    Events(Waiter<'a>),
}

/// The ports with what wakes the world.
pub struct ShmLink<'a> {
    ports: &'a ShmPorts,
    /// Futex path: each agent's next observation sample ([`crate::shm_publish`]).
    loans: Option<Loans>,
    wakeup: Wakeup<'a>,
    mode: WaitMode,
    /// The tick whose commands the world waits for.
    tick: u64,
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

impl<'a> ShmLink<'a> {
    /// The link over `ports`: through the run's tick-sync file when `ports` has one, else
    /// waiting on `waitset`; polling in spin mode.
    pub fn new(
        ports: &'a ShmPorts,
        waitset: &'a WaitSet<ipc::Service>,
        mode: WaitMode,
    ) -> Result<Self> {
        let wakeup = match &ports.wake {
            WorldWake::Futex(sync) => Wakeup::Futex(sync),
            WorldWake::Events(events) => Wakeup::Events(Waiter::new(waitset, &[&events.0])?),
        };
        Ok(Self {
            loans: matches!(wakeup, Wakeup::Futex(_))
                .then(|| Loans::new(ports.agents.len(), ports.max_entries)),
            ports,
            wakeup,
            mode,
            tick: 0,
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

impl ShmLink<'_> {
    /// Connects every port to its agent's now, before the first tick. Otherwise a
    /// subscriber maps its publisher's data segment on its first receive: with 64 agents
    /// the first tick, every agent's segment mapped and faulted in, took 4.4 ms, and at
    /// 1 kHz the next ten ticks then started late, each counted as missed by every robot.
    /// A port that cannot connect yet (its agent just died) is left to its first receive.
    fn connect_all(&self) {
        for (a, id) in self.ports.agents.iter().zip(&self.ports.ids) {
            if let Err(e) = a.commands.update_connections() {
                tracing::warn!(robot = id, error = ?e, "could not connect the command subscriber before the first tick");
            }
            if let Err(e) = a.observations.update_connections() {
                tracing::warn!(robot = id, error = ?e, "could not connect the observation publisher before the first tick");
            }
        }
    }
}

impl WorldLink for ShmLink<'_> {
    type Error = anyhow::Error;

    fn wait_for_agents(&mut self, timeout: Duration, stop: &dyn Fn() -> bool) -> Result<bool> {
        let start = Instant::now();
        loop {
            let ready = self.ports.agents.iter().all(|a| {
                agent_ready(
                    a.command_service.dynamic_config().number_of_publishers(),
                    a.observation_service
                        .dynamic_config()
                        .number_of_subscribers(),
                )
            });
            if ready {
                self.connect_all();
                return Ok(true);
            }
            if start.elapsed() > timeout {
                let missing: Vec<u32> = (0..self.ports.agents.len())
                    .filter(|&i| {
                        self.ports.agents[i]
                            .command_service
                            .dynamic_config()
                            .number_of_publishers()
                            == 0
                    })
                    .map(|i| self.ports.ids[i])
                    .collect();
                bail!("agents did not connect within {timeout:?}: robots {missing:?} never opened their command publisher");
            }
            if stop() {
                return Ok(false);
            }
            std::thread::sleep(Duration::from_micros(500));
        }
    }

    fn present(&self, i: usize) -> bool {
        // The agent creates its command publisher last and the supervisor removes a dead
        // agent's ports before restarting it, so a publisher means a live, connected agent
        // (or one not yet found dead: the world then waits for it in short slices).
        agent_present(
            self.ports.agents[i]
                .command_service
                .dynamic_config()
                .number_of_publishers(),
        )
    }

    fn send_observation(
        &mut self,
        i: usize,
        header: &ObservationHeader,
        entries: &[Neighbour],
    ) -> Result<()> {
        let agent = &self.ports.agents[i];
        let loans = &mut self.loans;
        let mut queue = || match loans {
            Some(loans) => loans.send(i, &agent.observations, *header, entries),
            None => send_exact(&agent.observations, *header, entries),
        };
        match &agent.cell {
            Some(cell) => cell.send(self.ports.ids[i], header, entries, queue)?,
            None => queue()?,
        }
        if let Some((wake, _)) = &agent.wake {
            wake.notify().context("wake agent")?;
        }
        Ok(())
    }

    fn expect(&mut self, tick: u64, expected: usize) {
        self.tick = tick;
        if let Wakeup::Futex(sync) = &self.wakeup {
            sync.expect(tick, expected);
        }
    }

    fn observations_sent(&mut self) {
        if let Wakeup::Futex(sync) = &self.wakeup {
            sync.publish();
            if let Some(loans) = &mut self.loans {
                loans.refill(self.ports.agents.iter().map(|a| &a.observations));
            }
        }
    }

    fn forget(&mut self, tick: u64, k: usize) {
        if let Wakeup::Futex(sync) = &self.wakeup {
            sync.forget(tick, k);
        }
    }

    fn receive_commands(
        &mut self,
        until: Instant,
        stop: &dyn Fn() -> bool,
        on_command: &mut OnCommand<'_>,
    ) -> Result<Flow> {
        let ports = self.ports;
        match &mut self.wakeup {
            Wakeup::Futex(sync) => {
                crate::shm_wait::futex(ports, sync, self.tick, self.mode, until, stop, on_command)
            }
            Wakeup::Events(waiter) => {
                // Check every agent once: a command may have arrived before its wake.
                if ports.take_all(on_command)? {
                    return Ok(Flow::Done);
                }
                crate::shm_wait::events(ports, waiter, self.mode, until, stop, on_command)
            }
        }
    }
}
