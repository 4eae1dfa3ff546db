//! `swarm`: a robot swarm as real OS processes, one per robot, over iceoryx2 shared memory.
//!
//! The agent side lives in the `swarm-agent` crate (what a controller compiles against); its
//! modules are re-exported here under the same paths ([`agent`], [`sys`], and the agent's
//! parts of [`wire`], [`math`], [`transport`] and [`ops`]).
//!
//! The folders are layers; each uses only those above it in this list (tests/layering.rs
//! checks it, and that no two folders import each other):
//!
//! - [`sys`]: the process's monotonic clock and SIGINT/SIGTERM flag (the leaf).
//! - [`wire`]: every byte that crosses a process boundary: shared-memory messages, socket
//!   framing, bridge frames, and the names processes find each other by.
//! - [`math`]: the paper's maths on plain parameters: potentials, bounds, control laws,
//!   dynamics and the sensing rule.
//! - [`config`]: a config file from TOML to a validated [`config::model::Scenario`].
//! - [`transport`]: iceoryx2 namespaces, nodes and services, the tick-sync futex words, the
//!   one waiter, the world/agent link interface, and the lockstep tick protocol.
//! - [`agent`]: the agent API: the [`agent::Controller`] trait, what it observes, and the
//!   function that joins a controller to a run.
//! - [`plot`]: the pictures.
//! - [`run`]: what a run does with those: step the world, judge it, record and report it,
//!   decide restarts.
//! - [`analysis`]: evidence beyond a single run (certificates, critical points, sweeps).
//! - [`ops`]: process plumbing for the binaries: clock, signals, resource limits, timer
//!   slack, logging, and the clean-up of dead runs' files.
//!
//! The binaries (`agent/`, `world/`, `supervisor/`, `bridge/`) only wire these together.

#![warn(missing_docs)]
#![deny(clippy::undocumented_unsafe_blocks)]

pub use swarm_agent::{agent, sys};

pub mod analysis;
pub mod config;
pub mod math;
pub mod ops;
pub mod plot;
pub mod run;
pub mod transport;
pub mod wire;
