//! Every byte layout that crosses a process boundary: those between world and agent are
//! `swarm-agent`'s ([`messages`], [`uds`], [`names`], [`refusals`], re-exported here under
//! their paths), and the Zenoh bridge's frames ([`bridge`]), which only the runtime's
//! processes exchange. docs/PROTOCOL.md documents them byte by byte; a test checks it
//! against these types.

pub use swarm_agent::wire::*;

pub mod bridge;
