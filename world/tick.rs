//! The lockstep tick: observations out, commands in (or the deadline), integrate, state out.

use std::time::Instant;

use anyhow::Result;
use nalgebra::Vector2;
use swarm::clock::now_ns;
use swarm::link::{Flow, WorldLink};
use swarm::scenario::Scenario;
use swarm::stepper::Stepper;
use swarm::wire::vector;

use crate::measure::Measurements;
use crate::state::StatePorts;

/// Runs ticks until `max_ticks` or a termination request; then idles until asked to stop.
pub fn lockstep(
    scn: &Scenario,
    link: &mut dyn WorldLink,
    state: &StatePorts,
    stop: &dyn Fn() -> bool,
    measure: &mut Measurements,
) -> Result<()> {
    let n = scn.robots.len();
    let mut stepper = Stepper::new(scn);
    let mut entries = Vec::with_capacity(n + scn.obstacles().len());
    let mut commands: Vec<Option<Vector2<f64>>> = vec![None; n];
    let mut sent_at = vec![0u64; n];
    let mut record = Vec::with_capacity(n);
    let first = now_ns();
    while stepper.tick() < scn.max_ticks {
        let tick = stepper.tick();
        let start = now_ns();
        for (i, sent) in sent_at.iter_mut().enumerate() {
            let header = stepper.observe(i, &mut entries);
            *sent = now_ns();
            link.send_observation(i, &header, &entries)?;
        }
        commands.fill(None);
        let mut pending = n;
        let deadline = Instant::now() + scn.deadline;
        let flow = link.receive_commands(deadline, stop, &mut |i, command| {
            if command.tick == tick && commands[i].is_none() {
                commands[i] = Some(vector(command.velocity));
                pending -= 1;
                measure.command(
                    sent_at[i],
                    command.observation_received_ns,
                    command.sent_ns,
                    now_ns(),
                );
            }
            pending == 0
        })?;
        match flow {
            Flow::Terminate => {
                measure.run_ns = now_ns() - first;
                return Ok(());
            }
            Flow::TimedOut => {
                tracing::warn!(
                    tick,
                    missing = pending,
                    "commands missed the deadline; those robots hold still"
                );
                measure.misses += pending as u64;
            }
            Flow::Done => {}
        }
        measure.tick(now_ns() - start);
        stepper.advance(&commands, &mut record);
        state.publish(&stepper, tick, scn.dt, &record)?;
    }
    measure.run_ns = now_ns() - first;
    tracing::info!(
        ticks = stepper.tick(),
        "tick limit reached; waiting to be stopped"
    );
    while !stop() {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    Ok(())
}
