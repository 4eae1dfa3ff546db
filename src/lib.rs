//! `swarm`: the paper's robots as real OS processes over iceoryx2 shared memory.
//!
//! The library holds everything the three binaries share: the maths (potentials, bounds,
//! control laws), the config and its validation, the sensing rule, the world's stepper, the
//! verdict, the wire types and the iceoryx2 setup. The binaries only wire these together.

pub mod agent_args;
pub mod analysis;
pub mod bounds;
pub mod bridge_wire;
pub mod cleanup;
pub mod clock;
pub mod config;
mod config_recovery;
pub mod control;
pub mod dynamics;
pub mod host_watch;
pub mod hosts;
pub mod iox;
pub mod limits;
pub mod link;
pub mod logging;

pub mod plot;
mod plot_axes;
pub mod plot_bench;
pub mod plot_sweep;
pub mod potential;
pub mod recorder;
pub mod recovery;
pub mod recovery_flags;
pub mod recovery_log;

pub mod report;
pub mod scenario;
pub mod sensing;
pub mod signals;
pub mod sim;
pub mod stepper;
pub mod validate;
pub mod verdict;
pub mod wire;
