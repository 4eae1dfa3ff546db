//! Which program each robot's agent is: the built-in one (the paper's law) or a user's.

use std::path::PathBuf;

/// The interpreter of the repository's Python agents, as its shipped configs name it: the
/// venv the Python set-up of docs/guides/controllers.md ([`PYTHON_SETUP`]) makes.
pub const PYTHON_VENV: &str = "python/.venv/bin/python";

/// The Python set-up (docs/guides/controllers.md), run from the repository root: the venv of [`PYTHON_VENV`]
/// with the `swarm_agent` package (python/pyproject.toml) installed in it.
pub const PYTHON_SETUP: &str =
    "python3 -m venv python/.venv && python/.venv/bin/pip install ./python";

/// The transports a run can use, by their command-line names.
pub const TRANSPORT_NAMES: [&str; 3] = ["iceoryx2", "iceoryx2-events", "uds"];

/// A robot's agent program.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum AgentProgram {
    /// The `agent` binary beside the supervisor, running the paper's law.
    BuiltIn,
    /// A program of the user's own.
    Command(UserCommand),
}

/// A user's agent program, found when the config was loaded.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UserCommand {
    /// The program as written in the config.
    pub written: String,
    /// Where it was found.
    pub program: PathBuf,
    /// Its arguments, as written.
    pub args: Vec<String>,
    /// The directory it runs in: the config file's.
    pub dir: PathBuf,
}
