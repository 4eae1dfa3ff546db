//! `supervisor run`: one multi-process run, from spawn to report.

use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use swarm::config::model::Scenario;
use swarm::run::impair::ImpairmentCounts;
use swarm::run::recorder::{Recorder, RunFacts};
use swarm::run::recovery_log::RecoveryLog;
use swarm::run::report::Report;
use swarm::run::verdict::Outcome;
use swarm::transport::iox;
use swarm::transport::link::Transport;
use swarm::transport::waiter::{self, Pass, Waiter, Wake};
use swarm::wire::messages::split_state;
use swarm::wire::names::service;

use super::RunOptions;
use crate::run::agents::AgentSpawner;
use crate::run::progress::Progress;
use crate::run::state_batch::StateBatch;
use crate::run::supervision::Supervision;
use crate::run::world_progress::WorldProgress;
use crate::run::world_stall::{StallCheck, StallWatch};
use std::sync::Arc;
use swarm::ops::children::{sibling_binary, stop_all, RunChild, Usage};
use swarm::run::live::{LiveLog, LiveServer};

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

/// How often the supervisor looks for dead agents and due restarts.
const HEALTH_PERIOD: Duration = Duration::from_millis(5);

/// The world's measurements of a real-time run, in the run directory: its own count of
/// misses, in which a tick that started more than a period late (an overrun) counts as
/// missed for every robot, as `bench` counts them; `report.json` counts the robots that held
/// still. Also the overruns and how late ticks started (`jitter_us`).
pub const REALTIME_TIMING: &str = "timing.json";

/// What following a run gave, whatever its end.
struct Followed {
    outcome: Outcome,
    recorder: Recorder,
    saturated: u64,
    rejected: u64,
    restarts: Vec<u32>,
    recovery: RecoveryLog,
    /// Each robot's agent's position in the run's children (`None`: on another host).
    agents: Vec<Option<usize>>,
    /// The live view, stopped once the report is written.
    live: Option<Arc<LiveServer>>,
    /// The world's stalls.
    stalls: Vec<swarm::run::report::WorldStall>,
}

/// [`run`], also returning what the processes cost.
pub fn run_costed(scn: &Scenario, opts: &RunOptions) -> Result<(Report, RunCost)> {
    let logs = opts.out.join("logs");
    std::fs::create_dir_all(&logs).with_context(|| format!("create {}", logs.display()))?;
    let mut children = Vec::with_capacity(scn.robots.len() + 1);
    let started = Instant::now();
    let spawned_at_ns = swarm::ops::clock::now_ns();
    let result = drive(scn, opts, &logs, &mut children, started);
    let wall = started.elapsed();
    if let (true, Some(dora)) = (opts.transport.is_dora(), children.first_mut()) {
        crate::run::dora_flow::stop(&opts.namespace, dora, Duration::from_secs(10));
    }
    stop_all(&mut children, Duration::from_secs(3));
    #[cfg(feature = "zenoh-shm")]
    if opts.transport == swarm::transport::link::Transport::ZenohPubsubShm {
        swarm::transport::zenoh_shm::remove_orphaned_segments();
    }
    let cleanup = iox::remove_namespace(&opts.namespace);
    let followed = result?;
    let exit = |c: &mut RunChild| c.exited().map(|s| s.to_string());
    let agent_exits = followed
        .agents
        .iter()
        .map(|k| k.and_then(|k| exit(&mut children[k])))
        .collect();
    let agent_usage = followed
        .agents
        .iter()
        .map(|k| k.and_then(|k| children[k].usage()))
        .collect();
    let facts = RunFacts {
        mode: "run",
        transport: Some(opts.transport_words()),
        wall,
        saturated: followed.saturated,
        rejected: followed.rejected,
        restarts: followed.restarts,
        world_exit: children.first_mut().and_then(exit),
        agent_exits,
        recovery: followed.recovery,
        hosts: scn.hosts.as_ref().and_then(|_| read_hosts_json(&opts.out)),
        refused_input: std::fs::read_to_string(
            opts.out.join(crate::run::world_args::REFUSED_INPUT),
        )
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok()),
        world_stalls: followed.stalls,
        slow_agents: crate::run::slow_agents::read(
            scn,
            &opts.out.join(crate::run::world_args::ANSWER_TIMES),
        ),
        impairments: scn.impairments.and_then(|_| {
            let path = opts.out.join(crate::run::world_args::IMPAIRMENTS);
            let text = std::fs::read_to_string(path).ok()?;
            ImpairmentCounts::from_csv(&text, followed.recorder.ticks().saturating_sub(1))
        }),
    };
    let cost = RunCost {
        world: children.first().and_then(RunChild::usage),
        agents: agent_usage,
        spawned_at_ns,
    };
    // The recording is finished whatever the clean-up found: files left in /dev/shm are an
    // error of their own, not a reason to lose the run.
    let report = followed.recorder.finish(followed.outcome, facts)?;
    cleanup.context("remove the run's iceoryx2 files")?;
    if let Some(live) = &opts.live {
        crate::run::live_view::close(followed.live, live, &report.outcome);
    }
    Ok((report, cost))
}

/// The agents, started before the world is ready or to be started once it is.
enum Agents<'a> {
    /// Started, and watched.
    Started(Supervision<'a>),
    /// Not started yet.
    Later(AgentSpawner),
}

/// Spawns, follows and judges the run.
fn drive(
    scn: &Scenario,
    opts: &RunOptions,
    logs: &Path,
    children: &mut Vec<RunChild>,
    started: Instant,
) -> Result<Followed> {
    // Makes the namespace private first (its root 0700, iceoryx2's management segment 0600).
    let node = iox::node(&opts.namespace, swarm::wire::names::node::SUPERVISOR)?;
    let mut recorder = Recorder::create(scn, &opts.config, &opts.out)?;
    if opts.record {
        recorder = recorder.with_mcap()?;
    }
    let live = match &opts.live {
        Some(live) => {
            let (with_live, server) = crate::run::live_view::start(live, recorder)?;
            recorder = with_live;
            Some(server)
        }
        None => None,
    };
    let spawner = AgentSpawner::new(scn, opts, logs)?;
    let local = |index: usize| {
        let id = scn.robots[index].id;
        scn.hosts.as_ref().is_none_or(|p| p.is_local(id))
    };
    // Over dora, `dora run` starts the world and the agents as the nodes of the run's
    // dataflow, and is the process watched in the world's place.
    let dora = opts.transport.is_dora();
    children.push(if dora {
        crate::run::dora_flow::spawn(scn, opts, logs)?
    } else {
        RunChild::spawn(
            "world".into(),
            &sibling_binary("world")?,
            &crate::run::world_args::world_args(opts),
            logs.join("world.log"),
            opts.pin.then_some(0),
        )?
    });
    let rate = opts.realtime.map(|(rate, _)| rate);
    let mut progress = Progress::new(scn, started);
    // On the futex path each agent starts as soon as its robot's services exist, while the
    // world creates the next ones (a 1,024-robot run spends about a second in each phase).
    // Other programs, split runs and the other transports start once the world is done.
    let early =
        scn.hosts.is_none() && opts.transport == Transport::Iceoryx2 && spawner.all_built_in();
    let agents = if early {
        let world = WorldProgress::open(&opts.namespace, &mut children[0])?;
        let mut gate = |index: usize, children: &mut [RunChild]| -> Result<bool> {
            progress.starting(index);
            world.wait_for(index + 1, &mut children[0])?;
            Ok(true)
        };
        Agents::Started(Supervision::start(
            scn,
            &opts.namespace,
            spawner,
            started,
            rate,
            &mut gate,
            children,
        )?)
    } else {
        Agents::Later(spawner)
    };
    // dora run spawns the nodes one by one, the world after the agents (in the order of
    // their ids): up to a second each on a loaded machine.
    let extra = match dora {
        true => Duration::from_secs(scn.robots.len() as u64),
        false => Duration::ZERO,
    };
    let state_service = crate::run::world_progress::wait_for_state(&node, &mut children[0], extra)?;
    let states = state_service
        .subscriber_builder()
        .buffer_size(swarm::transport::services::STATE_BUFFER)
        .create()
        .context("state subscriber")?;
    let wake_service = swarm::transport::services::open_event(&node, service::STATE_WAKE)?;
    let wake = wake_service
        .listener_builder()
        .create()
        .context("state listener")?;
    let mut supervision = match agents {
        Agents::Started(supervision) => supervision,
        Agents::Later(spawner) => Supervision::start(
            scn,
            &opts.namespace,
            spawner,
            started,
            rate,
            &mut |index, _| {
                progress.starting(index);
                Ok(local(index) && !dora)
            },
            children,
        )?,
    };
    crate::run::bridge::spawn(scn, opts, logs, children)?;
    tracing::info!(
        agents = scn.robots.len(),
        elapsed_ms = started.elapsed().as_millis() as u64,
        "spawned"
    );

    let waitset = waiter::waitset()?;
    let agent_slots = supervision.agent_positions();
    let mut expected_tick = 0u64;
    let mut counts = (0u64, 0u64);
    let mut last_health_check = Instant::now();
    let mut followed = Followed {
        outcome: Outcome::Interrupted,
        recorder,
        saturated: 0,
        rejected: 0,
        restarts: Vec::new(),
        recovery: RecoveryLog::default(),
        agents: Vec::new(),
        live,
        stalls: Vec::new(),
    };
    let mut stall = StallWatch::new(opts.stall).with_first_state(
        started,
        scn.connect_timeout,
        scn.robots.len(),
    );
    let mut live_log = LiveLog::default();
    let mut waiter = Waiter::new(&waitset, &[&wake])?;
    let outcome = loop {
        // One batch of states per pass, then the health check, so that a world running fast
        // never starves it; block only after a pass that found nothing.
        let mut ended = None;
        let pass = waiter.settle(|_| -> Result<Pass> {
            // Bounded in states and in time (crate::run::state_batch says why).
            let mut batch = StateBatch::start(Instant::now(), HEALTH_PERIOD);
            while batch.more(Instant::now()) {
                let Some(sample) = states.receive().context("receive state")? else {
                    break;
                };
                batch.took();
                let tick = sample.user_header().tick;
                stall.progressed(Instant::now(), tick);
                if tick != expected_tick {
                    let reason =
                        format!("state of tick {expected_tick} never arrived (got tick {tick})");
                    ended = Some(Outcome::Failed { reason });
                    return Ok(Pass::Done);
                }
                expected_tick += 1;
                counts = (
                    sample.user_header().saturated,
                    sample.user_header().rejected,
                );
                let (robots, _) = split_state(sample.payload(), scn.robots.len());
                progress.tick(tick, robots);
                if let Some(reason) = supervision.on_state(tick, robots, children)? {
                    ended = Some(Outcome::Failed { reason });
                    return Ok(Pass::Done);
                }
                if let Some(outcome) = followed.recorder.tick(tick, sample.payload())? {
                    ended = Some(outcome);
                    return Ok(Pass::Done);
                }
            }
            Ok(if batch.taken() > 0 {
                Pass::Done
            } else {
                Pass::Idle
            })
        })?;
        if let Some(outcome) = ended {
            break outcome;
        }
        if last_health_check.elapsed() >= HEALTH_PERIOD {
            last_health_check = Instant::now();
            let exits = swarm::ops::children::any_exited();
            if let Some(reason) = exits.then(|| dead_helper(children, &agent_slots)).flatten() {
                break Outcome::Failed { reason };
            }
            if let Some(reason) = supervision.poll(children, exits)? {
                break Outcome::Failed { reason };
            }
            if let Some(live) = &followed.live {
                let (faults, restarts) = supervision.records();
                live_log.follow(live, scn.dt, faults, restarts);
            }
            match stall.check(Instant::now(), expected_tick < scn.max_ticks) {
                StallCheck::Fine => {}
                StallCheck::Stalled(quiet) => tracing::warn!(
                    after_tick = expected_tick.saturating_sub(1),
                    seconds = quiet.as_secs_f64(),
                    "the world has made no progress (stopped, starved of CPU or blocked?)"
                ),
                StallCheck::Failed(reason) => break Outcome::Failed { reason },
            }
        }
        if expected_tick == 0 {
            progress.connecting();
        }
        let timeout = if pass == Pass::Idle {
            HEALTH_PERIOD
        } else {
            Duration::ZERO
        };
        if waiter.block(Some(timeout))? == Wake::Terminate {
            break Outcome::Interrupted;
        }
    };
    progress.done();
    followed.outcome = outcome;
    (followed.saturated, followed.rejected) = counts;
    followed.restarts = supervision.restart_counts();
    followed.agents = supervision.agent_positions();
    followed.recovery = supervision.finish();
    followed.stalls = stall.finish(Instant::now());
    Ok(followed)
}

/// The bridge's `hosts.json` of a split run (written when it stops), if it is there.
fn read_hosts_json(out: &Path) -> Option<serde_json::Value> {
    let text = std::fs::read_to_string(out.join("hosts.json")).ok()?;
    serde_json::from_str(&text).ok()
}

/// The first of the run's processes that are not agents (the world, the bridge) found
/// dead, described: without them the run cannot go on.
fn dead_helper(children: &mut [RunChild], agents: &[Option<usize>]) -> Option<String> {
    for (k, c) in children.iter_mut().enumerate() {
        if agents.contains(&Some(k)) {
            continue;
        }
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
