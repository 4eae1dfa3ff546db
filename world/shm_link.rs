//! The world's end of the control loop over iceoryx2: over the ports of
//! [`crate::shm_ports`], it wakes and waits through the run's futex words
//! ([`swarm::transport::ticksync`]) or, on the event path, through one iceoryx2 event per
//! agent and one WaitSet.

use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSet;
use swarm::transport::link::{Flow, OnCommand, WaitMode, WorldLink};
use swarm::transport::protocol::{agent_present, agent_ready};
use swarm::transport::ticksync::TickSync;
use swarm::transport::waiter::Waiter;
use swarm::wire::messages::{Neighbour, ObservationHeader};

use crate::shm_ports::{ShmPorts, WorldWake};
use crate::shm_publish::{send_exact, Loans};
use crate::shm_wait::Commands;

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
