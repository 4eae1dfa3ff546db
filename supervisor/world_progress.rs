//! Following the world while it creates its services, so that each agent starts as soon as
//! its own services exist: through the `created` word of the run's tick-sync file
//! ([`swarm::transport::ticksync`]), which the world creates first and bumps after each
//! robot. The world's creating and the agents' starting then overlap; without it a
//! 1,024-robot run spent about a second in each, one after the other.

use std::time::{Duration, Instant};

use anyhow::{bail, Result};
use swarm::transport::namespace::Namespace;
use swarm::transport::ticksync::{self, TickSync};

use crate::children::RunChild;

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
            alive(world, start, "create its tick-sync file")?;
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
            alive(world, start, "create the next robot's services")?;
            self.sync.wait_created(created, LOOK);
        }
    }
}

/// Fails when the world has exited, or has not done `what` within [`PATIENCE`] of `start`.
fn alive(world: &mut RunChild, start: Instant, what: &str) -> Result<()> {
    if let Some(status) = world.exited() {
        bail!(
            "world exited before it was ready ({status}):\n{}",
            world.log_tail(20)
        );
    }
    if start.elapsed() > PATIENCE {
        bail!("the world did not {what} within {PATIENCE:?}");
    }
    Ok(())
}
