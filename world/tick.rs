//! The lockstep tick: observations out, commands in (or the deadline), integrate, state out.

use std::time::Instant;

use anyhow::{anyhow, Result};
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;
use nalgebra::Vector2;
use swarm::iox;
use swarm::scenario::Scenario;
use swarm::stepper::Stepper;
use swarm::wire::{vector, ObservationHeader, StateHeader};

use crate::ports::WorldPorts;

/// Runs ticks until `max_ticks` or a termination request; then idles until asked to stop.
pub fn lockstep(scn: &Scenario, ports: &WorldPorts) -> Result<()> {
    let n = scn.robots.len();
    let mut stepper = Stepper::new(scn);
    let mut entries = Vec::with_capacity(n + scn.obstacles().len());
    let mut commands: Vec<Option<Vector2<f64>>> = vec![None; n];
    let mut record = Vec::with_capacity(n);
    let mut woken: Vec<usize> = Vec::with_capacity(n);
    let waitset = WaitSetBuilder::new()
        .create::<ipc::Service>()
        .map_err(|e| anyhow!("waitset: {e:?}"))?;
    let _guard = waitset
        .attach_notification(&ports.world_wake)
        .map_err(|e| anyhow!("attach world wake: {e:?}"))?;
    while stepper.tick() < scn.max_ticks {
        let tick = stepper.tick();
        for (i, agent) in ports.agents.iter().enumerate() {
            let header = stepper.observe(i, &mut entries);
            let mut sample = agent
                .observations
                .loan_slice_uninit(entries.len())
                .map_err(|e| anyhow!("loan observation: {e:?}"))?;
            *sample.user_header_mut() = ObservationHeader {
                sent_ns: swarm::clock::now_ns(),
                ..header
            };
            let sample = sample.write_from_fn(|k| entries[k]);
            sample
                .send()
                .map_err(|e| anyhow!("send observation: {e:?}"))?;
            agent
                .wake
                .notify()
                .map_err(|e| anyhow!("wake agent: {e:?}"))?;
        }
        commands.fill(None);
        let mut pending = n;
        let deadline = Instant::now() + scn.deadline;
        // Check every agent once: a command may have arrived before its notification.
        woken.clear();
        woken.extend(0..n);
        loop {
            for &i in &woken {
                while let Some(sample) = ports.agents[i]
                    .commands
                    .receive()
                    .map_err(|e| anyhow!("receive command: {e:?}"))?
                {
                    if sample.tick == tick && commands[i].is_none() {
                        commands[i] = Some(vector(sample.velocity));
                        pending -= 1;
                    }
                }
            }
            if pending == 0 {
                break;
            }
            let now = Instant::now();
            if now >= deadline {
                tracing::warn!(
                    tick,
                    missing = pending,
                    "commands missed the deadline; those robots hold still"
                );
                break;
            }
            woken.clear();
            // Notifications can be pending without the WaitSet firing (see drain_notifications).
            if iox::drain_notifications(&ports.world_wake, |id| woken.push(id))? > 0 {
                woken.retain(|&i| i < n);
                continue;
            }
            let result = waitset
                .wait_and_process_once_with_timeout(
                    |_| CallbackProgression::Continue,
                    deadline - now,
                )
                .map_err(|e| anyhow!("wait for commands: {e:?}"))?;
            if result == WaitSetRunResult::TerminationRequest {
                return Ok(());
            }
            iox::drain_notifications(&ports.world_wake, |id| woken.push(id))?;
            woken.retain(|&i| i < n);
        }
        stepper.advance(&commands, &mut record);
        let mut sample = ports
            .state
            .loan_slice_uninit(record.len())
            .map_err(|e| anyhow!("loan state: {e:?}"))?;
        *sample.user_header_mut() = StateHeader {
            tick,
            time: tick as f64 * scn.dt,
            deadline_misses: stepper.deadline_misses(),
            saturated: stepper.saturated(),
        };
        let sample = sample.write_from_fn(|k| record[k]);
        sample.send().map_err(|e| anyhow!("send state: {e:?}"))?;
        ports
            .state_wake
            .notify()
            .map_err(|e| anyhow!("wake state readers: {e:?}"))?;
    }
    tracing::info!(
        ticks = stepper.tick(),
        "tick limit reached; waiting to be stopped"
    );
    while ports
        .node
        .wait(std::time::Duration::from_millis(100))
        .is_ok()
    {}
    Ok(())
}
