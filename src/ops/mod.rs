//! Process plumbing shared by the binaries: the shared monotonic [`clock`], [`signals`],
//! resource limits ([`rlimit`]), [`timer_slack`], [`logging`], and [`cleanup`] of dead runs' files.

pub mod cleanup;
pub mod clock;
pub mod logging;
pub mod owner_only;
pub mod rlimit;
pub mod signals;
pub mod timer_slack;
