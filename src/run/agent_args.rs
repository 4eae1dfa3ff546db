//! How robot i's agent is started: the same on every machine, whether the supervisor starts
//! it or a host's bridge does. Every agent gets the `SWARM_*` environment variables of
//! [`crate::agent::AgentOptions`] (and, on the paper's tasks, the controller's parameters); the built-in
//! `agent` also gets them as arguments, a user's program gets its own arguments and runs in
//! the config file's directory.

use std::path::{Path, PathBuf};

use crate::agent::{
    enum_name, AgentOptions, ENV_C, ENV_CONFIG, ENV_D, ENV_GAIN, ENV_K_R, ENV_LAW, ENV_ROBOT_RADIUS,
};
use crate::config::model::agent::AgentProgram;
use crate::config::model::Scenario;
use crate::config::parameters::paper_law;
use crate::math::control::Law;
use crate::transport::link::{Transport, WaitMode};
use crate::transport::namespace::Namespace;

/// One agent process to start.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentLaunch {
    /// The program.
    pub program: PathBuf,
    /// Its arguments.
    pub args: Vec<String>,
    /// Environment variables added to the parent's.
    pub env: Vec<(&'static str, String)>,
    /// Its working directory (`None`: the parent's).
    pub dir: Option<PathBuf>,
    /// Whether it is the built-in agent (which alone takes the test options: delays, bad
    /// commands, observation recording).
    pub built_in: bool,
}

/// Where a run's agents connect to, as the process starting them knows it.
#[derive(Debug, Clone, Copy)]
pub struct RunPlace<'a> {
    /// The run's namespace.
    pub namespace: &'a Namespace,
    /// The control loop's transport.
    pub transport: Transport,
    /// How the agents wait.
    pub wait: WaitMode,
    /// The config file of the run.
    pub config: &'a Path,
}

/// How to start the agent of the robot at `index`; `built_in` is the `agent` binary.
pub fn launch(scn: &Scenario, index: usize, place: RunPlace<'_>, built_in: &Path) -> AgentLaunch {
    let options = AgentOptions {
        namespace: place.namespace.clone(),
        id: scn.robots[index].id,
        index,
        robots: scn.robots.len(),
        params: scn.robots[index].params.clone(),
        transport: place.transport,
        wait: place.wait,
        dt: scn.dt,
        // The supervisor starts built-in agents while the world creates its services; an
        // agent waits for them as long as the world waits for the agents.
        await_world: scn.connect_timeout,
    };
    let mut env = options.to_env();
    let config = std::fs::canonicalize(place.config).unwrap_or(place.config.to_path_buf());
    env.push((ENV_CONFIG, config.display().to_string()));
    // The paper's law and its parameters, for the paper's tasks only.
    if scn.kind.is_paper() {
        env.extend(controller_env(scn, index));
    }
    match &scn.robots[index].agent {
        AgentProgram::BuiltIn => {
            let mut args = place.namespace.to_args();
            args.extend([
                "--transport".into(),
                enum_name(place.transport),
                "--wait".into(),
                enum_name(place.wait),
                "--dt".into(),
                format!("{:?}", scn.dt),
                "--await-world-s".into(),
                format!("{:?}", scn.connect_timeout.as_secs_f64()),
            ]);
            args.extend(controller_args(scn, index));
            AgentLaunch {
                program: built_in.to_path_buf(),
                args,
                env,
                dir: None,
                built_in: true,
            }
        }
        AgentProgram::Command(user) => AgentLaunch {
            program: user.program.clone(),
            args: user.args.clone(),
            env,
            dir: Some(user.dir.clone()),
            built_in: false,
        },
    }
}

/// The paper's controller parameters of the robot at `index`, as name-value pairs; floats
/// are written so that they read back exactly.
fn controller_values(scn: &Scenario, index: usize) -> [(&'static str, &'static str, String); 6] {
    let ctl = paper_law(scn, index);
    let law = match ctl.law {
        Law::Navigation => "navigation",
        Law::Formation => "formation",
    };
    [
        ("--law", ENV_LAW, law.to_string()),
        ("--gain", ENV_GAIN, format!("{:?}", ctl.gain)),
        ("--k-r", ENV_K_R, format!("{:?}", ctl.repulsive.k_r())),
        ("--c", ENV_C, format!("{:?}", ctl.repulsive.c())),
        ("--d", ENV_D, format!("{:?}", ctl.repulsive.d())),
        (
            "--robot-radius",
            ENV_ROBOT_RADIUS,
            format!("{:?}", ctl.robot_radius),
        ),
    ]
}

fn controller_env(scn: &Scenario, index: usize) -> Vec<(&'static str, String)> {
    controller_values(scn, index)
        .into_iter()
        .map(|(_, name, value)| (name, value))
        .collect()
}

/// `--id`, `--index`, `--robots`, the control law and its parameters for the robot at `index`: everything
/// the built-in agent knows besides its namespace, transport and test options.
pub fn controller_args(scn: &Scenario, index: usize) -> Vec<String> {
    let mut args = vec![
        "--id".into(),
        scn.robots[index].id.to_string(),
        "--index".into(),
        index.to_string(),
        "--robots".into(),
        scn.robots.len().to_string(),
    ];
    for (flag, _, value) in controller_values(scn, index) {
        args.push(flag.into());
        args.push(value);
    }
    args
}
