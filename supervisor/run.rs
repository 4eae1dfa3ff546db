//! `supervisor run`: one multi-process run, from spawn to report.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{anyhow, Context, Result};
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;
use swarm::iox::{self, Namespace};
use swarm::link::{Transport, WaitMode};
use swarm::recorder::{Recorder, RunFacts};
use swarm::report::Report;
use swarm::scenario::Scenario;
use swarm::verdict::Outcome;
use swarm::wire::service;

use crate::children::{sibling_binary, stop_all, RunChild, Usage};
use crate::progress::Progress;

/// What `run` needs besides the scenario.
pub struct RunOptions {
    /// The config file, as given.
    pub config: PathBuf,
    /// The run directory.
    pub out: PathBuf,
    /// The run's iceoryx2 namespace.
    pub namespace: Namespace,
    /// Make every agent record what it received into `out/observations/`.
    pub record_observations: bool,
    /// Transport of the control loop and how processes wait.
    pub transport: Transport,
    /// How the world and agents wait for messages.
    pub wait: WaitMode,
    /// Where the world writes its latency measurements, if anywhere.
    pub measure: Option<PathBuf>,
    /// Pin the world to CPU 0 and agent k to CPU k+1 (spinning benchmarks on free cores).
    pub pin: bool,
    /// Real-time mode: the world's tick rate (Hz) and command age limit (µs); lockstep if None.
    pub realtime: Option<(f64, Option<f64>)>,
    /// Robots whose agents wait this many µs before each answer (deliberately slow).
    pub agent_delays: Vec<(u32, u64)>,
    /// Robots whose agents send bad commands, and which kind (nan, inf, fast).
    pub bad_agents: Vec<(u32, String)>,
}

/// What `run` returns besides the report: the processes' cost and the spawn time.
pub struct RunCost {
    /// The world's CPU time and peak memory.
    pub world: Option<Usage>,
    /// Each agent's, in robot order.
    pub agents: Vec<Option<Usage>>,
    /// `clock::now_ns` when the world was spawned.
    pub spawned_at_ns: u64,
}

/// Runs `scn` as processes and writes its results; the run's files are removed in any case.
pub fn run(scn: &Scenario, opts: &RunOptions) -> Result<Report> {
    run_costed(scn, opts).map(|(report, _)| report)
}

/// [`run`], also returning what the processes cost.
pub fn run_costed(scn: &Scenario, opts: &RunOptions) -> Result<(Report, RunCost)> {
    let logs = opts.out.join("logs");
    std::fs::create_dir_all(&logs).with_context(|| format!("create {}", logs.display()))?;
    let mut children = Vec::with_capacity(scn.robots.len() + 1);
    let started = Instant::now();
    let spawned_at_ns = swarm::clock::now_ns();
    let result = drive(scn, opts, &logs, &mut children, started);
    let wall = started.elapsed();
    stop_all(&mut children, Duration::from_secs(3));
    let cleanup = iox::remove_namespace(&opts.namespace);
    let (outcome, recorder, (saturated, rejected)) = result?;
    cleanup.context("remove the run's iceoryx2 files")?;
    let exit = |c: &mut RunChild| c.exited().map(|s| s.to_string());
    let facts = RunFacts {
        mode: "run",
        wall,
        saturated,
        rejected,
        restarts: vec![0; scn.robots.len()],
        world_exit: children.first_mut().and_then(exit),
        agent_exits: crate::bridge::per_robot(scn, &mut children, exit),
    };
    let cost = RunCost {
        world: children.first().and_then(RunChild::usage),
        agents: crate::bridge::per_robot(scn, &mut children, |c| c.usage()),
        spawned_at_ns,
    };
    Ok((recorder.finish(outcome, facts)?, cost))
}

/// Spawns, follows and judges the run; returns the outcome, the recording and the world's
/// counts of saturated and rejected commands.
fn drive(
    scn: &Scenario,
    opts: &RunOptions,
    logs: &Path,
    children: &mut Vec<RunChild>,
    started: Instant,
) -> Result<(Outcome, Recorder, (u64, u64))> {
    let node = iox::node(&opts.namespace, "supervisor")?;
    let mut recorder = Recorder::create(scn, &opts.config, &opts.out)?;
    let config = std::fs::canonicalize(&opts.config).unwrap_or_else(|_| opts.config.clone());
    let mut world_args = vec!["--config".to_string(), config.display().to_string()];
    world_args.extend(opts.namespace.to_args());
    world_args.extend(link_args(opts));
    if let Some(path) = &opts.measure {
        world_args.push("--measure".into());
        world_args.push(path.display().to_string());
    }
    if let Some((rate, max_age)) = opts.realtime {
        world_args.extend(["--rate".into(), format!("{rate:?}")]);
        if let Some(us) = max_age {
            world_args.extend(["--max-age-us".into(), format!("{us:?}")]);
        }
    }
    children.push(RunChild::spawn(
        "world".into(),
        &sibling_binary("world")?,
        &world_args,
        logs.join("world.log"),
        opts.pin.then_some(0),
    )?);
    let state_service = wait_for_world(&node, &mut children[0])?;
    let states = state_service
        .subscriber_builder()
        .buffer_size(iox::STATE_BUFFER)
        .create()
        .map_err(|e| anyhow!("state subscriber: {e:?}"))?;
    let wake_service = iox::open_event(&node, service::STATE_WAKE)?;
    let wake = wake_service
        .listener_builder()
        .create()
        .map_err(|e| anyhow!("state listener: {e:?}"))?;
    spawn_agents(scn, opts, logs, children)?;
    crate::bridge::spawn(scn, opts, logs, children)?;
    tracing::info!(
        agents = scn.robots.len(),
        elapsed_ms = started.elapsed().as_millis() as u64,
        "spawned"
    );

    let waitset = WaitSetBuilder::new()
        .create::<ipc::Service>()
        .map_err(|e| anyhow!("waitset: {e:?}"))?;
    let _guard = waitset
        .attach_notification(&wake)
        .map_err(|e| anyhow!("attach: {e:?}"))?;
    let mut progress = Progress::new(scn);
    let mut expected_tick = 0u64;
    let mut counts = (0u64, 0u64);
    let mut last_health_check = Instant::now();
    loop {
        let result = waitset
            .wait_and_process_once_with_timeout(
                |_| CallbackProgression::Continue,
                Duration::from_millis(50),
            )
            .map_err(|e| anyhow!("wait for states: {e:?}"))?;
        if result == WaitSetRunResult::TerminationRequest {
            return Ok((Outcome::Interrupted, recorder, counts));
        }
        // Drain on every pass, woken or not (see iox::drain_notifications).
        iox::drain_notifications(&wake, |_| {})?;
        while let Some(sample) = states
            .receive()
            .map_err(|e| anyhow!("receive state: {e:?}"))?
        {
            let tick = sample.user_header().tick;
            if tick != expected_tick {
                let reason =
                    format!("state of tick {expected_tick} never arrived (got tick {tick})");
                return Ok((Outcome::Failed { reason }, recorder, counts));
            }
            expected_tick += 1;
            counts = (
                sample.user_header().saturated,
                sample.user_header().rejected,
            );
            progress.tick(tick, sample.payload());
            if let Some(outcome) = recorder.tick(tick, sample.payload())? {
                progress.done();
                return Ok((outcome, recorder, counts));
            }
        }
        if last_health_check.elapsed() >= Duration::from_millis(50) {
            last_health_check = Instant::now();
            if let Some(reason) = dead_child(children) {
                progress.done();
                return Ok((Outcome::Failed { reason }, recorder, counts));
            }
        }
    }
}

/// Waits until the world has created every service (the state service comes last).
fn wait_for_world(node: &Node<ipc::Service>, world: &mut RunChild) -> Result<iox::StateService> {
    let start = Instant::now();
    loop {
        if let Ok(service) = iox::open_state(node) {
            return Ok(service);
        }
        if let Some(status) = world.exited() {
            anyhow::bail!(
                "world exited before it was ready ({status}):\n{}",
                world.log_tail(20)
            );
        }
        if start.elapsed() > Duration::from_secs(30) {
            anyhow::bail!("world did not create its services within 30 s");
        }
        if node.wait(Duration::from_millis(2)).is_err() {
            anyhow::bail!("interrupted while waiting for the world");
        }
    }
}

fn spawn_agents(
    scn: &Scenario,
    opts: &RunOptions,
    logs: &Path,
    children: &mut Vec<RunChild>,
) -> Result<()> {
    let agent = sibling_binary("agent")?;
    let record_dir = opts.out.join("observations");
    if opts.record_observations {
        std::fs::create_dir_all(&record_dir)?;
    }
    for (index, robot) in scn.robots.iter().enumerate() {
        if scn.hosts.as_ref().is_some_and(|p| !p.is_local(robot.id)) {
            continue; // its host's bridge starts it
        }
        let mut args = opts.namespace.to_args();
        args.extend(link_args(opts));
        if let Some((_, us)) = opts.agent_delays.iter().find(|(id, _)| *id == robot.id) {
            args.extend(["--delay-us".into(), us.to_string()]);
        }
        if let Some((_, kind)) = opts.bad_agents.iter().find(|(id, _)| *id == robot.id) {
            args.extend(["--bad-commands".into(), kind.clone()]);
        }
        args.extend(swarm::agent_args::controller_args(scn, index));
        if opts.record_observations {
            args.push("--record".into());
            args.push(
                record_dir
                    .join(format!("agent-{}.csv", robot.id))
                    .display()
                    .to_string(),
            );
        }
        let log = logs.join(format!("agent-{}.log", robot.id));
        children.push(RunChild::spawn(
            format!("agent {}", robot.id),
            &agent,
            &args,
            log,
            opts.pin.then_some(index + 1),
        )?);
    }
    Ok(())
}

/// `--transport` and `--wait` as the world and agents take them.
fn link_args(opts: &RunOptions) -> Vec<String> {
    let transport = match opts.transport {
        Transport::Iceoryx2 => "iceoryx2",
        Transport::Uds => "uds",
    };
    let wait = match opts.wait {
        WaitMode::Event => "event",
        WaitMode::Spin => "spin",
        WaitMode::Adaptive => "adaptive",
    };
    vec![
        "--transport".into(),
        transport.into(),
        "--wait".into(),
        wait.into(),
    ]
}

/// The first child found dead, described.
fn dead_child(children: &mut [RunChild]) -> Option<String> {
    for c in children.iter_mut() {
        if let Some(status) = c.exited() {
            return Some(format!(
                "{} exited early ({status}); log {}:\n{}",
                c.name,
                c.log.display(),
                c.log_tail(10)
            ));
        }
    }
    None
}
