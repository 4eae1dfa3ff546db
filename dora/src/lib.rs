//! `swarm-dora`: the dora-rs peer transport of `supervisor bench` (`--transport dora`).
//!
//! Under `dora run`, the world and every agent are dora nodes: the world has one output
//! per robot's observations and one input per robot's commands, each agent one input and
//! one output. The binaries are the runtime's own `world` and `agent` programs
//! (`world/main.rs`, `agent/main.rs`) built a second time in this package, as `dora-world`
//! and `dora-agent`, with the links below: the same stepping, sensing, control law and
//! control plane (the world's state over iceoryx2 to the supervisor), only the control loop
//! goes over dora. This package is a workspace member outside the default build, so that
//! dora's dependency tree is built only by `cargo build --release -p swarm-dora`.

#![warn(missing_docs)]

mod agent;
mod world;

pub use agent::DoraAgent;
pub use world::DoraWorld;

use nalgebra::Vector2;
use swarm::agent::{AgentError, AgentOptions, BoxError, Observation};

/// [`swarm::agent::serve`], with the dora transports served by a [`DoraAgent`]: what the
/// `dora-agent` binary joins its run with.
pub fn serve(
    opts: &AgentOptions,
    respond: &mut dyn FnMut(&Observation<'_>) -> Result<Vector2<f64>, BoxError>,
) -> Result<(), AgentError> {
    if !opts.transport.is_dora() {
        return swarm::agent::serve(opts, respond);
    }
    let mut link = DoraAgent::open(opts.id, opts.index)?;
    swarm::agent::serve_link(opts, &mut link, respond)
}
