//! How the world's iceoryx2 link waits for a tick's commands: on the countdown word of the
//! run's tick-sync file (the default), or on the world's wake event (the event path).

use std::time::{Duration, Instant};

use anyhow::Result;
use swarm::transport::link::{Flow, OnCommand, WaitMode};
use swarm::transport::ticksync::{remaining, TickSync, Waited};
use swarm::transport::waiter::{Pass, Waiter, Wake};

/// What the waits take commands from: the world's ports, one per robot, each taking the
/// commands its agent wrote ([`crate::shm_ports`] implements it for the world's iceoryx2
/// ports).
pub(crate) trait Commands {
    /// Robots served.
    fn robots(&self) -> usize;
    /// Takes every command waiting, robot by robot; true once `on_command` has what it
    /// needs.
    fn take_all(&self, on_command: &mut OnCommand<'_>) -> Result<bool>;
    /// Takes robot `i`'s commands until its queue is empty; true once `on_command` has
    /// what it needs.
    fn take(&self, i: usize, on_command: &mut OnCommand<'_>) -> Result<bool>;
    /// Takes every robot's commands up to the one for `tick`; true once `on_command` has
    /// what it needs.
    fn take_all_until(&self, tick: u64, on_command: &mut OnCommand<'_>) -> Result<bool>;
}

/// Waits on the countdown word: the last agent to answer wakes the world once per tick;
/// then takes every robot's command for `tick` (the countdown is read, with acquire
/// ordering, before the boards: see [`swarm::transport::command_board`]).
pub(crate) fn futex(
    ports: &impl Commands,
    sync: &TickSync,
    tick: u64,
    mode: WaitMode,
    until: Instant,
    stop: &dyn Fn() -> bool,
    on_command: &mut OnCommand<'_>,
) -> Result<Flow> {
    let mut spins = 0u32;
    let spin_until = Instant::now() + swarm::transport::link::SPIN_BUDGET;
    loop {
        let now = Instant::now();
        let word = sync.countdown();
        if now >= until {
            // A command whose agent died before counting itself off is still there: read
            // everything before giving up on this wait.
            if ports.take_all_until(tick, on_command)? {
                return Ok(Flow::Done);
            }
            // iceoryx2's signal handler restarts an interrupted futex wait, so a stop
            // request is seen here, at the latest one presence poll after it came.
            return Ok(if stop() {
                Flow::Terminate
            } else {
                Flow::TimedOut
            });
        }
        let spinning = match mode {
            WaitMode::Spin => true,
            WaitMode::Adaptive => now < spin_until,
            WaitMode::Event => false,
        };
        // Every expected agent has published its command (or we poll anyway).
        if (remaining(word) == 0 || spinning) && ports.take_all_until(tick, on_command)? {
            return Ok(Flow::Done);
        }
        if spinning {
            spins = spins.wrapping_add(1);
            if spins.is_multiple_of(4096) && stop() {
                return Ok(Flow::Terminate);
            }
            std::hint::spin_loop();
            continue;
        }
        // At zero with a robot still missing, its command was for another tick: poll
        // gently until the deadline instead of waiting for a wake that will not come.
        let limit = if remaining(word) == 0 {
            FALLBACK_POLL
        } else {
            until - now
        };
        if sync.wait_countdown(word, limit.min(until - now)) == Waited::Interrupted && stop() {
            return Ok(Flow::Terminate);
        }
    }
}

/// How often the futex path polls when the countdown is at zero but the tick is not done.
const FALLBACK_POLL: Duration = Duration::from_micros(200);

/// Waits on the world's wake event: one notification per command.
pub(crate) fn events(
    ports: &impl Commands,
    waiter: &mut Waiter<'_>,
    mode: WaitMode,
    until: Instant,
    stop: &dyn Fn() -> bool,
    on_command: &mut OnCommand<'_>,
) -> Result<Flow> {
    let n = ports.robots();
    let mut spins = 0u32;
    let spin_until = Instant::now() + swarm::transport::link::SPIN_BUDGET;
    loop {
        let now = Instant::now();
        if now >= until {
            return Ok(Flow::TimedOut);
        }
        let pass = waiter.settle(|woken| -> Result<Pass> {
            for &i in woken.iter().filter(|&&i| i < n) {
                if ports.take(i, on_command)? {
                    return Ok(Pass::Done);
                }
            }
            Ok(if woken.is_empty() {
                Pass::Idle
            } else {
                Pass::Busy
            })
        })?;
        if pass == Pass::Done {
            return Ok(Flow::Done);
        }
        let mode = match mode {
            WaitMode::Adaptive if now < spin_until => WaitMode::Spin,
            WaitMode::Adaptive => WaitMode::Event,
            other => other,
        };
        match mode {
            WaitMode::Event | WaitMode::Adaptive => {
                if waiter.block(Some(until - now))? == Wake::Terminate {
                    return Ok(Flow::Terminate);
                }
            }
            WaitMode::Spin => {
                // Poll every subscriber; the notifications are drained all the same.
                if ports.take_all(on_command)? {
                    return Ok(Flow::Done);
                }
                spins = spins.wrapping_add(1);
                if spins.is_multiple_of(4096) && stop() {
                    return Ok(Flow::Terminate);
                }
                std::hint::spin_loop();
            }
        }
    }
}
