//! The paper's maths on plain parameters (no config types): the potentials and their
//! C² join, the gain bounds, the control laws and their map to a unicycle's or double integrator's command, the
//! world's steps of each dynamics, the sensing rule and
//! the keyed random draws of the world's impairments. docs/MATH.md states each as
//! implemented. The potentials and the laws are `swarm-agent`'s (an agent runs them),
//! re-exported here under their paths.

pub use swarm_agent::math::{control, drive, potential};

pub mod bounds;
pub mod dynamics;
pub mod keyed_random;
pub mod sensing;
pub mod sensing_grid;
