//! Process plumbing shared by the binaries: the shared monotonic [`clock`], [`signals`] and
//! [`owner_only`] files (`swarm-agent`'s, re-exported here under their paths), resource limits ([`rlimit`]), dying with the supervisor ([`parent_death`]), a real-time world ([`fifo_priority`]), [`timer_slack`], [`logging`], children's logs with a size cap ([`capped_log`]), supervising child processes ([`children`]), and [`cleanup`] of dead runs' files.

pub use swarm_agent::sys::{clock, signals};
pub use swarm_agent::transport::owner_only;

pub mod capped_log;
pub mod child_error;
pub mod children;
pub mod cleanup;
pub mod fifo_priority;
pub mod logging;
pub mod parent_death;
pub mod rlimit;
pub mod timer_slack;
