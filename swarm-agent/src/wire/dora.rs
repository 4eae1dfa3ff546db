//! The names a dora dataflow of a run joins its nodes by: the world's node and its output
//! to each robot, each agent's node and its one output back. The supervisor writes them
//! into the dataflow file; the world and agent nodes send and receive under them.

/// The world's node id.
pub const WORLD_NODE: &str = "world";

/// The id of robot index `i`'s agent node.
pub fn agent_node(i: usize) -> String {
    format!("agent_{i}")
}

/// The world's output carrying robot index `i`'s observations.
pub fn observation_output(i: usize) -> String {
    format!("obs_{i}")
}

/// The world's input that takes robot index `i`'s commands.
pub fn command_input(i: usize) -> String {
    format!("cmd_{i}")
}

/// An agent's one output: its commands (and its hello).
pub const COMMAND_OUTPUT: &str = "cmd";

/// An agent's one input: its robot's observations.
pub const OBSERVATION_INPUT: &str = "obs";

/// The environment variable that sets dora's shared-memory threshold in bytes (messages of
/// at least this size go through shared memory; dora's default is 4,096).
pub const ZERO_COPY_THRESHOLD_ENV: &str = "DORA_ZERO_COPY_THRESHOLD";

/// Where the world of a dora run writes its process id, in the run's root `root` with its
/// namespace prefix `prefix`: the supervisor ends the run by signalling the world, which
/// then writes its measurements, and whose exit ends the dataflow.
pub fn world_pid_file(root: &std::path::Path, prefix: &str) -> std::path::PathBuf {
    root.join(format!("{prefix}dora-world.pid"))
}
