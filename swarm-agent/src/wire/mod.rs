//! Every byte layout that crosses a process boundary, in one place: the shared-memory
//! messages ([`messages`]), the tick-sync file ([`ticksync`]), the Unix-socket datagram
//! framing ([`uds`]), the names processes find each other by ([`names`]: services, nodes,
//! socket paths, environment values), the tally of bytes that did not decode
//! ([`refusals`]), and the node and output names of a dora dataflow ([`dora`]). The Zenoh bridge's frames, which no agent sees, are the runtime's
//! (`swarm::wire::bridge`).
//! docs/PROTOCOL.md documents them byte by byte; a test checks it against these types.

pub mod dora;
pub mod messages;
pub mod names;
pub mod refusals;
pub mod ticksync;
pub mod uds;
