//! A run over dora-rs (`--transport dora`, `dora-shm`): the supervisor writes the run's
//! dataflow file (the world node and one agent node per robot, the runtime's own programs
//! built as `dora-world` and `dora-agent`) into the run directory and runs `dora run` on it
//! as the process it watches. The world's state still comes to the supervisor over iceoryx2,
//! as for every transport; only the control loop goes over dora.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use swarm::config::model::Scenario;
use swarm::run::agent_args::{launch, RunPlace};
use swarm::transport::link::Transport;
use swarm::transport::namespace::Namespace;
use swarm::wire::dora as names;

use crate::run::RunOptions;
use swarm::ops::children::{sibling_binary, RunChild};

/// The dora CLI release the nodes are built against (`dora-node-api` 1.1.0).
pub const DORA_VERSION: &str = "1.1.0";

/// The environment variable naming the `dora` program, when it is not on `PATH`.
pub const ENV_DORA: &str = "SWARM_DORA";

/// How to get what a dora run needs, in words for an error or the bench's notes.
const ENABLE: &str = "build the nodes with `cargo build --release -p swarm-dora` and install the dora CLI (`python3 -m venv target/dora-cli && target/dora-cli/bin/pip install dora-rs-cli==1.1.0`), on PATH or named by SWARM_DORA";

/// The dora CLI: `$SWARM_DORA`, else `dora` on `PATH`.
pub fn cli() -> Option<PathBuf> {
    if let Some(path) = std::env::var_os(ENV_DORA) {
        return Some(PathBuf::from(path)).filter(|p| p.is_file());
    }
    std::env::split_paths(&std::env::var_os("PATH")?)
        .map(|dir| dir.join("dora"))
        .find(|p| p.is_file())
}

/// Why this machine cannot run a dora run, and how to enable it; `None` when it can.
pub fn missing() -> Option<String> {
    let mut lacks = Vec::new();
    for binary in ["dora-world", "dora-agent"] {
        if sibling_binary(binary).is_err() {
            lacks.push(format!("`{binary}` is not built"));
        }
    }
    if cli().is_none() {
        lacks.push(match std::env::var_os(ENV_DORA) {
            Some(path) => format!("{ENV_DORA}={path:?} is not a file"),
            None => "no `dora` on PATH".into(),
        });
    }
    (!lacks.is_empty()).then(|| format!("{}: {ENABLE}", lacks.join(", ")))
}

/// A YAML double-quoted scalar (JSON's string syntax, which YAML reads as written).
fn quoted(text: &str) -> String {
    serde_json::Value::String(text.to_string()).to_string()
}

/// A command line as one string that dora splits back into `args` (shell words, each in
/// single quotes).
fn shell_words(args: &[String]) -> String {
    let words: Vec<String> = args
        .iter()
        .map(|a| format!("'{}'", a.replace('\'', r"'\''")))
        .collect();
    words.join(" ")
}

/// One node of the dataflow, in YAML.
fn node(
    out: &mut String,
    id: &str,
    program: &Path,
    args: &[String],
    env: &[(&str, String)],
    inputs: &[(String, String)],
    outputs: &[String],
) {
    let _ = writeln!(out, "  - id: {}", quoted(id));
    let _ = writeln!(out, "    path: {}", quoted(&program.display().to_string()));
    let _ = writeln!(out, "    args: {}", quoted(&shell_words(args)));
    if !env.is_empty() {
        let _ = writeln!(out, "    env:");
        for (key, value) in env {
            let _ = writeln!(out, "      {key}: {}", quoted(value));
        }
    }
    if !inputs.is_empty() {
        let _ = writeln!(out, "    inputs:");
        for (input, source) in inputs {
            let _ = writeln!(out, "      {input}: {}", quoted(source));
        }
    }
    let _ = writeln!(out, "    outputs:");
    for output in outputs {
        let _ = writeln!(out, "      - {output}");
    }
}

/// The run's dataflow: the world node, with `world_args`, and one agent node per robot.
/// Errors (exit 2 for the caller) when a robot runs a program of the config's: only the
/// built-in agent is a dora node.
pub fn dataflow(scn: &Scenario, opts: &RunOptions, world_args: &[String]) -> Result<String> {
    let agent = sibling_binary("dora-agent")?;
    let place = RunPlace {
        namespace: &opts.namespace,
        transport: opts.transport,
        wait: opts.wait,
        config: &opts.config,
    };
    // The one documented setting of the second row: every message through shared memory.
    let setting: Vec<(&str, String)> = match opts.transport {
        Transport::DoraShm => vec![(names::ZERO_COPY_THRESHOLD_ENV, "0".into())],
        _ => Vec::new(),
    };
    let n = scn.robots.len();
    let mut out = format!(
        "# The dataflow of one swarm run over dora-rs {DORA_VERSION} ({} robots), written by the supervisor for `dora run`.\nnodes:\n",
        n
    );
    node(
        &mut out,
        names::WORLD_NODE,
        &sibling_binary("dora-world")?,
        world_args,
        &setting,
        &(0..n)
            .map(|i| {
                let source = format!("{}/{}", names::agent_node(i), names::COMMAND_OUTPUT);
                (names::command_input(i), source)
            })
            .collect::<Vec<_>>(),
        &(0..n).map(names::observation_output).collect::<Vec<_>>(),
    );
    for i in 0..n {
        let launched = launch(scn, i, place, &agent);
        if !launched.built_in {
            bail!(
                "robot {} runs a program of the config's ({}); over dora only the built-in agent runs (it is the dora node `dora-agent`)",
                scn.robots[i].id,
                launched.program.display()
            );
        }
        let mut env = launched.env.clone();
        env.extend(setting.iter().cloned());
        let source = format!("{}/{}", names::WORLD_NODE, names::observation_output(i));
        node(
            &mut out,
            &names::agent_node(i),
            &launched.program,
            &launched.args,
            &env,
            &[(names::OBSERVATION_INPUT.to_string(), source)],
            &[names::COMMAND_OUTPUT.to_string()],
        );
    }
    Ok(out)
}

/// The Zenoh configuration of `dora run`'s daemon and of every node it starts (dora 1.1
/// opens a Zenoh session in each, for links to other machines; `ZENOH_CONFIG`, dora's
/// documented override, names it): peer mode, no listener, no scouting, as the
/// `zenoh-pubsub` rows run. A run is one machine, so no session needs another; with
/// dora's default multicast scouting the 65 nodes of a 64-robot run dial each other into a
/// full mesh of Zenoh links on loopback, and on two cores the world's node had not started
/// after 94 s.
const ZENOH_ONE_MACHINE: &str = "{ mode: \"peer\", listen: { endpoints: [] }, scouting: { multicast: { enabled: false }, gossip: { enabled: false } } }\n";

/// The file in the dataflow's folder that holds [`ZENOH_ONE_MACHINE`].
const ZENOH_CONFIG_FILE: &str = "zenoh.json5";

/// The folder of the run directory that holds the dataflow file: dora runs the nodes in
/// it and writes its own logs under it (`out/`).
pub const DORA_DIR: &str = "dora";

/// Writes the run's dataflow into `<out>/dora/dataflow.yml` and starts `dora run` on it,
/// logging to `logs/dora.log` (the world's and agents' output included).
pub fn spawn(scn: &Scenario, opts: &RunOptions, logs: &Path) -> Result<RunChild> {
    if let Some(why) = missing() {
        bail!(
            "--transport {}: {why}",
            swarm::agent::enum_name(opts.transport)
        );
    }
    let cli = cli().context("the dora CLI")?;
    let dir = opts.out.join(DORA_DIR);
    std::fs::create_dir_all(&dir).with_context(|| format!("create {}", dir.display()))?;
    let file = dir.join("dataflow.yml");
    // dora starts the nodes in the dataflow's folder: the world's paths into the run
    // directory (its measurements, answer times, refusals) must not be relative.
    let here = std::env::current_dir().context("the supervisor's working directory")?;
    let world_args: Vec<String> = crate::run::world_args::world_args(opts)
        .into_iter()
        .map(
            |a| match opts.out.is_relative() && Path::new(&a).starts_with(&opts.out) {
                true => here.join(a).display().to_string(),
                false => a,
            },
        )
        .collect();
    let text = dataflow(scn, opts, &world_args)?;
    std::fs::write(&file, text).with_context(|| format!("write {}", file.display()))?;
    let zenoh = dir.join(ZENOH_CONFIG_FILE);
    std::fs::write(&zenoh, ZENOH_ONE_MACHINE)
        .with_context(|| format!("write {}", zenoh.display()))?;
    let mut command = std::process::Command::new(cli);
    command.arg("run").arg(&file).env("ZENOH_CONFIG", &zenoh);
    let spawned =
        RunChild::spawn_with("dora run".into(), &mut command, logs.join("dora.log"), None);
    Ok(spawned?)
}

/// Ends a dora run in order: SIGTERM to the world (its pid from [`names::world_pid_file`]),
/// which writes its measurements and exits; dora then closes every agent's input, the agents
/// exit, and `dora run` ends. Waits up to `grace` for that; the caller's `stop_all` deals with
/// whatever is left.
pub fn stop(ns: &Namespace, dora: &mut RunChild, grace: Duration) {
    let file = names::world_pid_file(&ns.root, &ns.prefix);
    let pid = std::fs::read_to_string(&file)
        .ok()
        .and_then(|t| t.trim().parse::<libc::pid_t>().ok());
    match pid {
        // SAFETY: kill(2) on the pid this run's world wrote, while `dora run`, whose node
        // it is, still runs (a world that already exited leaves its pid to `dora run` to
        // reap, which it does once the dataflow ends).
        Some(pid) if dora.exited().is_none() && pid > 1 => unsafe {
            libc::kill(pid, libc::SIGTERM);
        },
        _ => return,
    }
    let start = Instant::now();
    while dora.exited().is_none() && start.elapsed() < grace {
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arguments_survive_dora_splitting_them_as_shell_words() {
        let args = ["--out".to_string(), "a b".into(), "it's".into()];
        assert_eq!(shell_words(&args), r#"'--out' 'a b' 'it'\''s'"#);
    }

    #[test]
    fn scalars_are_quoted_as_yaml_reads_them() {
        assert_eq!(quoted("a: \"b\"\n"), r#""a: \"b\"\n""#);
    }
}
