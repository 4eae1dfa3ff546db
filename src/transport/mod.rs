//! How the processes of a run reach each other: `swarm-agent`'s transport (namespaces,
//! nodes, services, tick sync, the lockstep protocol; re-exported here under its paths,
//! see [`swarm_agent::transport`]) and the runtime's own [`host_watch`], the heartbeats
//! between the bridges of a run split over machines.

pub use swarm_agent::transport::*;

pub mod host_watch;
