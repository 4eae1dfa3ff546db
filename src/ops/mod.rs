//! Process plumbing shared by the binaries: the shared monotonic [`clock`], [`signals`],
//! resource limits ([`rlimit`]), dying with the supervisor ([`parent_death`]), a real-time world ([`fifo_priority`]), [`timer_slack`], [`logging`], children's logs with a size cap ([`capped_log`]), supervising child processes ([`children`]), and [`cleanup`] of dead runs' files.

pub mod capped_log;
pub mod children;
pub mod cleanup;
pub mod clock;
pub mod fifo_priority;
pub mod logging;
pub mod owner_only;
pub mod parent_death;
pub mod rlimit;
pub mod signals;
pub mod timer_slack;
