//! The lockstep tick protocol between the world and its agents: this comment is its one
//! description, and the items below are the rules as code that both sides call.
//! docs/PROTOCOL.md gives the same protocol byte by byte for people writing an agent in
//! another language.
//!
//! **Services.** For each robot id `i` (names in [`crate::wire::names::service`], all inside
//! the run's own iceoryx2 prefix and root): `swarm/agent/i/obs` (world → agent: one
//! [`crate::wire::messages::ObservationHeader`] user header and a slice of
//! [`crate::wire::messages::Neighbour`]),
//! `swarm/agent/i/cmd` (agent → world: one [`Command`], at most one publisher), on the
//! futex path `swarm/agent/i/cmd-board` (agent → world: the latest [`Command`], at most one
//! writer; [`crate::transport::command_board`], which also says when an agent falls back
//! to the queue),
//! and the state stream `swarm/world/state` with its event `swarm/world/state-wake` (world
//! → supervisor and tools). Wake-ups go through the run's tick-sync file
//! ([`crate::transport::ticksync`]: one futex word the world bumps for all agents, one
//! countdown the last agent to answer brings to zero); on the event path
//! (`iceoryx2-events`) through `swarm/agent/i/wake` (world → agent) and one event
//! `swarm/world/wake` for all agents, whose event id is the robot's index in the config
//! ([`world_wake_event`]).
//!
//! **Who creates what, in which order.** The world creates every service with its final
//! limits: first the tick-sync file (futex path) or its own wake event (event path); then,
//! robot by robot, the robot's command service, its board or wake event, and last its
//! observation service, after which it counts the robot in the tick-sync file's `created`
//! word; the state service comes last of all, so its existence tells the supervisor that the
//! world is ready. On the futex path the supervisor starts robot i's agent once `created`
//! exceeds i; otherwise once the state service exists. An agent waits for its observation
//! service (up to its `await_world`), and having found it finds the rest. An agent only opens, in this order: (event path)
//! its wake listener, its observation subscriber, (futex path: the tick-sync file and its
//! command board's writer; event path: a notifier of the world's wake event), and last its
//! command publisher.
//!
//! **Readiness.** The world takes robot i's agent as connected when the command service has
//! its publisher and the observation service a subscriber ([`agent_ready`]); it starts tick
//! 0 when every agent is, or fails after the connect timeout naming the missing ones.
//!
//! **A tick k.** (1) For every robot, the world marks it expected if its agent is present
//! ([`agent_present`]) and arms the countdown with tick k and that count; it publishes every
//! observation (header `tick = k`), then bumps the generation and wakes all agents at once
//! (event path: one notification per agent). (2) Each agent, woken, takes its observation,
//! computes its velocity, publishes a [`Command`] echoing `tick = k` (futex path: writes it
//! to its board) and counts itself off the countdown; the last one wakes the world (event path: every agent
//! notifies the world's wake event with its index). (3) The world collects commands in a [`TickLedger`] until every expected robot
//! answered or the tick's deadline (`run.deadline_ms`) passed; a robot without an answer
//! holds still that tick (`missed`). A command for another tick is ignored. (4) The world
//! integrates, publishes the state of tick k, and starts tick k+1.
//!
//! **Absent robots.** A dead or restarting agent has no command publisher (the supervisor
//! removes a dead agent's ports before restarting it), so the world does not wait for its
//! robot: it holds still as `absent` without costing a deadline. While waiting, the world
//! looks again every [`PRESENCE_POLL`] for agents that vanished.
//!
//! **Shutdown.** SIGTERM to any process is a termination request that its next wait returns
//! (iceoryx2's handler); the process drops its ports and exits 0. After the last tick the
//! world idles until it is stopped, so that the supervisor reads every state first.
//!
//! **No lost wake-up.** A futex wait sleeps only while its word still holds the value the
//! waiter read before it looked for work, checked by the kernel atomically with the other
//! side's wake; and the other side changes the word before it wakes. So nothing is drained
//! on the hot path. Every wait on an iceoryx2 event goes through
//! [`crate::transport::waiter::Waiter`], which drains all notifications and serves all
//! samples until a pass finds neither before it blocks: a sample published after that pass
//! notifies a listener whose flag is reset, so the socket write happens and the WaitSet wakes.
//!
//! **Versioning.** The message types carry stable iceoryx2 type names and fixed `repr(C)`
//! layouts; iceoryx2 refuses to open a service whose type name, size or alignment differ.
//! A layout change therefore takes a new type name; [`PROTOCOL_VERSION`] counts them.

use std::time::Duration;

use iceoryx2::prelude::EventId;

use crate::wire::messages::Command;

/// Version of the protocol described here (the message layouts and the tick steps).
pub const PROTOCOL_VERSION: u32 = 1;

/// How often a long wait for commands looks again at which agents are still present.
pub const PRESENCE_POLL: Duration = Duration::from_millis(5);

/// The event id an agent notifies the world's wake event with: its robot's index in the
/// config (not its id), so the world knows whose command to take.
pub fn world_wake_event(index: usize) -> EventId {
    EventId::new(index)
}

/// Whether robot i's agent is connected, from its services' port counts.
pub fn agent_ready(command_publishers: usize, observation_subscribers: usize) -> bool {
    command_publishers == 1 && observation_subscribers >= 1
}

/// Whether the world waits for robot i's command this tick: its agent holds the command
/// publisher (it opens it last, and a dead agent's is removed before its restart).
pub fn agent_present(command_publishers: usize) -> bool {
    command_publishers > 0
}

/// What the world has of one robot for the current tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Slot {
    /// Expected, no command yet (at the deadline: missed, the robot holds still).
    Waiting,
    /// Not waited for: no agent holds the robot's command service.
    Absent,
    /// This velocity came for this tick.
    Answered([f64; 2]),
}

/// The world's bookkeeping of one tick's commands (step 3 of the tick).
#[derive(Debug, Clone)]
pub struct TickLedger {
    tick: u64,
    slots: Vec<Slot>,
    pending: usize,
}

impl TickLedger {
    /// A ledger for `robots` robots.
    pub fn new(robots: usize) -> Self {
        Self {
            tick: 0,
            slots: vec![Slot::Absent; robots],
            pending: 0,
        }
    }

    /// Starts tick `tick`: robot i is waited for if `present(i)`.
    pub fn begin(&mut self, tick: u64, present: impl Fn(usize) -> bool) {
        self.tick = tick;
        for (i, slot) in self.slots.iter_mut().enumerate() {
            *slot = if present(i) {
                Slot::Waiting
            } else {
                Slot::Absent
            };
        }
        self.pending = self.slots.iter().filter(|s| **s == Slot::Waiting).count();
    }

    /// Takes robot i's `command` if it answers this tick and none came before; true if so.
    pub fn accept(&mut self, i: usize, command: &Command) -> bool {
        if command.tick != self.tick || self.slots[i] != Slot::Waiting {
            return false;
        }
        self.slots[i] = Slot::Answered(command.velocity);
        self.pending -= 1;
        true
    }

    /// Stops waiting for robots still waited for whose agent is no longer `present`;
    /// returns how many.
    pub fn drop_vanished(&mut self, present: impl Fn(usize) -> bool) -> usize {
        let before = self.pending;
        for (i, slot) in self.slots.iter_mut().enumerate() {
            if *slot == Slot::Waiting && !present(i) {
                *slot = Slot::Absent;
                self.pending -= 1;
            }
        }
        before - self.pending
    }

    /// Robots still waited for.
    pub fn pending(&self) -> usize {
        self.pending
    }

    /// What the world has of each robot, in robot order.
    pub fn slots(&self) -> &[Slot] {
        &self.slots
    }
}
