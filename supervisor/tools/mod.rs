//! The small subcommands: `check`, `clean`, `certs`, `replay` and `simulate`.

#[cfg(feature = "zenoh")]
pub mod certs;
pub mod check;
pub mod clean;
pub mod replay;
pub mod simulate;
