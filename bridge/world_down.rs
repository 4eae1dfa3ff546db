//! The world side's down direction, on its own thread and iceoryx2 node: waits (through
//! [`Waiter`]) on the remote robots' wake listeners and forwards their observations to their hosts over Zenoh (while
//! the host is live), sends the world's heartbeat, and tells every host to stop at the end.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Context, Result};
use swarm::transport::host_watch::HEARTBEAT;
use swarm::transport::iox;
use swarm::transport::namespace::Namespace;
use swarm::transport::waiter::{self, Pass, Waiter, Wake};
use swarm::wire::bridge as frame;
use swarm::wire::bridge::{Kind, Stop, WorldBeat};
use swarm::wire::names::service;

use crate::session;
use crate::world_plan::Plan;

/// Observations out: waits on the remote robots' wake listeners, forwards every
/// observation of a host that is not silent, and sends the heartbeat.
pub(crate) fn down_loop(
    plan: &Plan,
    zenoh: &zenoh::Session,
    ns: &Namespace,
    stop: &AtomicBool,
    forward: &[AtomicBool],
) -> Result<()> {
    let node = iox::node(ns, "bridge-down")?;
    let mut ports = Vec::with_capacity(plan.robots.len());
    for r in &plan.robots {
        let wake = swarm::transport::services::open_event(&node, &service::agent_wake(r.id))?
            .listener_builder()
            .create()
            .with_context(|| format!("wake listener of robot {}", r.id))?;
        let observations = swarm::transport::services::open_observation(&node, r.id)?
            .subscriber_builder()
            .create()
            .with_context(|| format!("observation subscriber of robot {}", r.id))?;
        ports.push((wake, observations));
    }
    let publishers = plan
        .hosts
        .iter()
        .map(|h| session::publisher(zenoh, swarm::wire::names::key_to_host(&plan.name, &h.name)))
        .collect::<Result<Vec<_>>>()?;
    let waitset = waiter::waitset()?;
    let wakes: Vec<_> = ports.iter().map(|(wake, _)| wake).collect();
    let mut waiter = Waiter::new(&waitset, &wakes)?;
    let mut buf = Vec::new();
    let mut next_beat = Instant::now();
    let beat = WorldBeat {
        run: plan.run,
        config: plan.config,
    };
    while !stop.load(Ordering::SeqCst) {
        waiter.settle(|_| -> Result<Pass> {
            let mut sent = 0;
            for (r, (_, observations)) in plan.robots.iter().zip(&ports) {
                while let Some(sample) = observations.receive().context("receive observation")? {
                    if forward[r.host].load(Ordering::SeqCst) {
                        frame::encode_observation(
                            &mut buf,
                            r.id,
                            sample.user_header(),
                            sample.payload(),
                        );
                        session::send(&publishers[r.host], &buf)?;
                    }
                    sent += 1;
                }
            }
            // A world ticking faster than the far host answers would keep this busy for
            // ever: look at the stop request on every pass.
            Ok(Pass::after(sent, stop.load(Ordering::SeqCst)))
        })?;
        let now = Instant::now();
        if now >= next_beat {
            frame::encode_host_message(&mut buf, Kind::WorldBeat, &beat);
            for p in &publishers {
                session::send(p, &buf)?;
            }
            next_beat = now + HEARTBEAT;
        }
        let timeout = next_beat.saturating_duration_since(Instant::now());
        if waiter.block(Some(timeout))? == Wake::Terminate {
            break;
        }
    }
    frame::encode_host_message(&mut buf, Kind::Stop, &Stop { run: plan.run });
    for p in &publishers {
        let _ = session::send(p, &buf);
    }
    Ok(())
}
