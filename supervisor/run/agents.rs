//! Spawning one robot's agent, the first time and after each restart, with the same
//! command line and environment every time (only the log file changes, so a crashed agent's
//! log is kept). A robot runs the built-in `agent` or the config's program for it.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Result};
use swarm::config::model::Scenario;
use swarm::run::agent_args::{launch, AgentLaunch, RunPlace};

use crate::run::RunOptions;
use swarm::ops::children::{sibling_binary, Log, RunChild};

/// Everything needed to (re)start any agent of the run.
pub struct AgentSpawner {
    launches: Vec<AgentLaunch>,
    ids: Vec<u32>,
    logs: PathBuf,
    records: Option<PathBuf>,
    pin: bool,
    /// The cap of each agent's log.
    log_cap: u64,
}

impl AgentSpawner {
    /// Prepares the command line of every robot's agent; refuses test options (delays, bad
    /// commands, recordings) for robots that run a user's program, which cannot obey them.
    pub fn new(scn: &Scenario, opts: &RunOptions, logs: &Path) -> Result<Self> {
        let record_dir = opts.out.join("observations");
        if opts.record_observations {
            std::fs::create_dir_all(&record_dir)?;
        }
        let built_in = sibling_binary("agent")?;
        let place = RunPlace {
            namespace: &opts.namespace,
            transport: opts.transport,
            wait: opts.wait,
            config: &opts.config,
        };
        let mut launches = Vec::with_capacity(scn.robots.len());
        for index in 0..scn.robots.len() {
            let mut agent = launch(scn, index, place, &built_in);
            let test_args = test_args(scn, opts, index);
            if !agent.built_in && !test_args.is_empty() {
                bail!(
                    "robot {} runs a program of the config's ({}); only the built-in agent takes {}",
                    scn.robots[index].id,
                    agent.program.display(),
                    test_args.join(" ")
                );
            }
            agent.args.extend(test_args);
            launches.push(agent);
        }
        Ok(Self {
            launches,
            ids: scn.robots.iter().map(|r| r.id).collect(),
            logs: logs.to_path_buf(),
            records: opts.record_observations.then_some(record_dir),
            pin: opts.pin,
            log_cap: scn.agent_log_cap,
        })
    }

    /// Whether every robot runs the built-in agent, which waits for the world's services
    /// when started before they exist.
    pub fn all_built_in(&self) -> bool {
        self.launches.iter().all(|l| l.built_in)
    }

    /// Starts robot `index`'s agent; `generation` 0 is the first start, n the n-th restart
    /// (logged to `agent-<id>.restart<n>.log`, recording to `agent-<id>.restart<n>.csv`).
    pub fn spawn(&self, index: usize, generation: u32) -> Result<RunChild> {
        let id = self.ids[index];
        let stem = if generation == 0 {
            format!("agent-{id}")
        } else {
            format!("agent-{id}.restart{generation}")
        };
        let agent = &self.launches[index];
        let mut command = Command::new(&agent.program);
        command.args(&agent.args).envs(agent.env.iter().cloned());
        if let Some(dir) = &agent.dir {
            command.current_dir(dir);
        }
        if let (Some(dir), true) = (&self.records, agent.built_in) {
            command.arg("--record").arg(dir.join(format!("{stem}.csv")));
        }
        let name = format!("agent {id}");
        let log = Log::capped(self.logs.join(format!("{stem}.log")), self.log_cap);
        let spawned = if agent.built_in && !self.pin {
            // The built-in agent sets its parent-death signal itself: spawned without a
            // pre-exec hook, through posix_spawn, without copying the supervisor's page tables.
            RunChild::spawn_self_guarded(name, &mut command, log)
        } else {
            RunChild::spawn_with(name, &mut command, log, self.pin.then_some(index + 1))
        };
        Ok(spawned?)
    }
}

/// The built-in agent's test options for the robot at `index`: delays and bad commands.
fn test_args(scn: &Scenario, opts: &RunOptions, index: usize) -> Vec<String> {
    let robot = &scn.robots[index];
    let mut args = Vec::new();
    if let Some((_, us)) = opts.agent_delays.iter().find(|(id, _)| *id == robot.id) {
        args.extend(["--delay-us".into(), us.to_string()]);
    }
    for (_, kind) in opts.bad_agents.iter().filter(|(id, _)| *id == robot.id) {
        args.extend(["--bad-commands".into(), kind.clone()]);
    }
    for fault in scn.faults.iter().filter(|f| f.robot == index) {
        if fault.kind.is_bad_commands() {
            let window = format!("{}@{}+{}", fault.kind.name(), fault.at_tick, fault.ticks);
            args.extend(["--bad-commands".into(), window]);
        }
    }
    args
}
