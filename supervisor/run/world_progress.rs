//! Following the world while it creates its services, so that each agent starts as soon as
//! its own services exist: through the `created` word of the run's tick-sync file
//! ([`swarm::transport::ticksync`]), which the world creates first and bumps after each
//! robot. The world's creating and the agents' starting then overlap; without it a
//! 1,024-robot run spent about a second in each, one after the other. Also the wait for
//! the state service, which the world creates last of all.

use std::time::{Duration, Instant};

use anyhow::{bail, Result};
use iceoryx2::prelude::*;
use swarm::transport::namespace::Namespace;
use swarm::transport::services::{open_state, StateService};
use swarm::transport::ticksync::{self, TickSync};

use swarm::ops::children::RunChild;

/// How long the world may take to create its tick-sync file, or one robot's services.
const PATIENCE: Duration = Duration::from_secs(30);
/// How often a wait looks whether the world is still alive.
const LOOK: Duration = Duration::from_millis(5);

/// The world's count of robots whose services exist.
pub struct WorldProgress {
    sync: TickSync,
}

impl WorldProgress {
    /// Waits for the run's tick-sync file and maps it; fails when `world` exits first or
    /// the file does not appear in [`PATIENCE`].
    pub fn open(ns: &Namespace, world: &mut RunChild) -> Result<Self> {
        let path = ticksync::path(ns);
        let start = Instant::now();
        loop {
            // The world links the file into place whole (`TickSync::create`).
            if path.exists() {
                return Ok(Self {
                    sync: TickSync::open(&path)?,
                });
            }
            alive(world, start, PATIENCE, "create its tick-sync file", "")?;
            std::thread::sleep(Duration::from_micros(500));
        }
    }

    /// Waits until the services of the first `robots` robots exist.
    pub fn wait_for(&self, robots: usize, world: &mut RunChild) -> Result<()> {
        let start = Instant::now();
        loop {
            let created = self.sync.created();
            if created >= robots {
                return Ok(());
            }
            alive(
                world,
                start,
                PATIENCE,
                "create the next robot's services",
                "",
            )?;
            self.sync.wait_created(created, LOOK);
        }
    }
}

/// Waits until the world has created every service (the state service comes last), for
/// [`PATIENCE`] and `extra` on top (`dora run` starts its nodes one after another, the world
/// among them).
pub fn wait_for_state(
    node: &Node<ipc::Service>,
    world: &mut RunChild,
    extra: Duration,
) -> Result<StateService> {
    let start = Instant::now();
    loop {
        if let Ok(service) = open_state(node) {
            return Ok(service);
        }
        alive(
            world,
            start,
            PATIENCE + extra,
            "create its services",
            " (a root on disk is slow: iceoryx2 syncs every service file it writes there; \
             the default root is on tmpfs, /dev/shm)",
        )?;
        if node.wait(Duration::from_millis(2)).is_err() {
            bail!("interrupted while waiting for the world");
        }
    }
}

/// Fails when the world has exited, or has not done `what` within `patience` of `start`
/// (the message ends with `hint`).
fn alive(
    world: &mut RunChild,
    start: Instant,
    patience: Duration,
    what: &str,
    hint: &str,
) -> Result<()> {
    if let Some(status) = world.exited() {
        bail!(
            "world exited before it was ready ({status}):\n{}",
            world.log_tail(20)
        );
    }
    if start.elapsed() > patience {
        bail!("the world did not {what} within {patience:?}{hint}");
    }
    Ok(())
}
