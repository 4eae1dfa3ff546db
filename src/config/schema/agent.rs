//! The TOML schema of `[agent]`: a program of the user's own as every robot's agent (a robot
//! entry's `agent = [...]` overrides it for that robot). Meaning is checked in
//! [`crate::config::validate::agent`].
//!
//! ```toml
//! [agent]
//! command = ["../target/release/examples/rendezvous", "--gain", "1.0"]
//! transports = ["iceoryx2", "iceoryx2-events", "uds"]   # what the program speaks (default: all)
//! log_cap_bytes = 4194304                                 # each agent's log at most (default: 4 MiB)
//! params = { k = 1.0, theta = 0.5235987755982988 }    # every agent's params (default: none)
//! ```

use serde::{Deserialize, Serialize};

/// Default of `[agent] log_cap_bytes`: 4 MiB of each agent's output are kept in its log.
pub const DEFAULT_LOG_CAP: u64 = 4 << 20;

/// `[agent]`: the program every robot runs as its agent, instead of the built-in one.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AgentSection {
    /// Program and arguments. A program with a `/` is a path, relative to the config file's
    /// directory; a bare name is looked up on `PATH`. The program runs in the config's
    /// directory.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub command: Option<Vec<String>>,
    /// The control-loop transports the programs speak (default: all three, as every program
    /// built on the Rust agent API does); a run refuses a transport outside this list.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transports: Option<Vec<String>>,
    /// The most bytes of each agent's output (stdout and stderr) its log file keeps; what
    /// comes after is read and dropped, and a last line says how much (default: 4 MiB,
    /// [`DEFAULT_LOG_CAP`]). Applies to the built-in agent too.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub log_cap_bytes: Option<u64>,
    /// Parameters every robot's agent gets (numbers, strings, booleans, arrays, tables),
    /// under a robot's own `params` (default: none); see [`crate::agent::AgentOptions::params`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub params: Option<toml::Table>,
}
