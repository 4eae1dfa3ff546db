//! How the processes of a run reach each other: the run's iceoryx2 [`namespace`] (made
//! [`owner_only`], its [`mgmt_segment`] too, before iceoryx2 would make it world-writable),
//! its [`iox`] nodes (and the bounded removal of [`dead_nodes`]) and [`services`], the one
//! [`waiter`] that owns the drain-then-wait rule, the Unix datagram [`socket`]s, the
//! world/agent [`link`] interface both transports implement, and the lockstep tick
//! [`protocol`] both sides follow, woken through the futex words of [`ticksync`], with the
//! futex path's commands on a [`command_board`] per robot and its observations on an
//! [`observation_board`] per robot for the agents that read one; with the `zenoh` feature, the
//! Zenoh pub/sub peer transport's sessions and keys (`zenoh_pubsub`), with `zenoh-shm` its
//! shared-memory buffers (`zenoh_shm`); with the `dds`
//! feature, the Cyclone DDS peer transport's binding and topics (`dds`).

pub mod command_board;
#[cfg(feature = "dds")]
pub mod dds;
pub mod dead_nodes;
pub mod iox;
pub mod link;
pub mod mgmt_segment;
pub mod namespace;
pub mod observation_board;
pub mod owner_only;
pub mod protocol;
pub mod services;
pub mod socket;
pub mod ticksync;
pub mod waiter;
#[cfg(feature = "zenoh")]
pub mod zenoh_pubsub;
#[cfg(feature = "zenoh-shm")]
pub mod zenoh_shm;
