//! One run on a remote host: in a namespace of its own, the bridge plays the world for the
//! host's robots. It creates their services with the world's limits (`swarm::transport::iox`), starts
//! the unchanged `agent` binaries with the supervisor's arguments, hands them the
//! observations that arrive over Zenoh, and sends their commands back from a second thread.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::thread::JoinHandle;
use std::time::Duration;

use anyhow::{anyhow, Context, Result};
use iceoryx2::port::{notifier::Notifier, publisher::Publisher};
use iceoryx2::prelude::*;

use swarm::config::model::Scenario;
use swarm::transport::host_watch::HEARTBEAT;
use swarm::transport::iox;
use swarm::transport::namespace::Namespace;
use swarm::transport::services::{CommandService, EventService, ObservationService};
use swarm::transport::waiter::{self, Pass, Waiter, Wake};
use swarm::wire::bridge as frame;
use swarm::wire::bridge::Entries;
use swarm::wire::messages::{Neighbour, ObservationHeader};
use swarm::wire::names::service;

use crate::session;
use swarm::ops::children::{sibling_binary, stop_all, RunChild};
use swarm::run::agent_args::{self, RunPlace};
use swarm::transport::link::{Transport, WaitMode};

/// One local robot's world-side ports.
struct RobotPorts {
    id: u32,
    observations: Publisher<ipc::Service, [Neighbour], ObservationHeader>,
    wake: Notifier<ipc::Service>,
    observation_service: ObservationService,
    command_service: CommandService,
    _wake_service: EventService,
}

/// A run being served on this host.
pub struct HostRun {
    /// The world side's run id.
    pub run: u64,
    ns: Namespace,
    ports: Vec<RobotPorts>,
    node: Option<Node<ipc::Service>>,
    world_wake: Option<EventService>,
    children: Vec<RunChild>,
    stop: Arc<AtomicBool>,
    up: Option<JoinHandle<Result<()>>>,
}

impl HostRun {
    /// Creates the services of `robots` (ids) in `ns`, starts the command thread, then the
    /// agents, with their logs in `logs`.
    pub fn start(
        scn: &Scenario,
        robots: &[u32],
        run: u64,
        ns: Namespace,
        (zenoh, key_up): (&zenoh::Session, String),
        (config, logs): (&Path, &Path),
        host: &str,
    ) -> Result<Self> {
        let node = iox::node(&ns, "bridge-host")?;
        let max_entries = swarm::run::motion_entries::max_entries(scn);
        let mut ports = Vec::with_capacity(robots.len());
        for &id in robots {
            let observation_service = swarm::transport::services::create_observation(&node, id)?;
            let observations = observation_service
                .publisher_builder()
                .initial_max_slice_len(max_entries.max(1))
                .create()
                .with_context(|| format!("observation publisher of robot {id}"))?;
            let command_service = swarm::transport::services::create_command(&node, id)?;
            let wake_service = swarm::transport::services::create_agent_wake(&node, id)?;
            let wake = wake_service
                .notifier_builder()
                .create()
                .with_context(|| format!("wake notifier of robot {id}"))?;
            ports.push(RobotPorts {
                id,
                observations,
                wake,
                observation_service,
                command_service,
                _wake_service: wake_service,
            });
        }
        let world_wake = swarm::transport::services::create_world_wake(&node, scn.robots.len())?;
        let stop = Arc::new(AtomicBool::new(false));
        let (made, ports_made) = mpsc::channel();
        let up = {
            let (ns, ids, zenoh, stop) = (ns.clone(), robots.to_vec(), zenoh.clone(), stop.clone());
            std::thread::Builder::new()
                .name("up".into())
                .spawn(move || up_loop(&ns, &ids, &zenoh, key_up, &stop, made))?
        };
        let mut me = Self {
            run,
            ns,
            ports,
            node: Some(node),
            world_wake: Some(world_wake),
            children: Vec::new(),
            stop,
            up: Some(up),
        };
        if ports_made.recv_timeout(Duration::from_secs(10)).is_err() {
            let why = match me.up.take().map(|h| h.join()) {
                Some(Ok(Err(e))) => format!("{e:#}"),
                _ => "no answer within 10 s".into(),
            };
            me.finish();
            return Err(anyhow!("the command thread did not start: {why}"));
        }
        let agent = sibling_binary("agent")?;
        for &id in robots {
            let index = scn
                .index_of(id)
                .ok_or_else(|| anyhow!("robot {id} is not in the config"))?;
            // The host's bridge plays the world with the event path's wake events.
            let place = RunPlace {
                namespace: &me.ns,
                transport: Transport::Iceoryx2Events,
                wait: WaitMode::Event,
                config,
            };
            let launch = agent_args::launch(scn, index, place, &agent);
            let mut command = std::process::Command::new(&launch.program);
            command.args(&launch.args).envs(launch.env.iter().cloned());
            if let Some(dir) = &launch.dir {
                command.current_dir(dir);
            }
            let log = swarm::ops::children::Log::capped(
                logs.join(format!("{host}-agent-{id}.log")),
                scn.agent_log_cap,
            );
            me.children.push(RunChild::spawn_with(
                format!("agent {id}"),
                &mut command,
                log,
                None,
            )?);
        }
        Ok(me)
    }

    /// Whether every agent holds its ports (the world side may then send observations).
    pub fn ready(&self) -> bool {
        self.ports.iter().all(|p| {
            p.command_service.dynamic_config().number_of_publishers() == 1
                && p.observation_service
                    .dynamic_config()
                    .number_of_subscribers()
                    >= 1
        })
    }

    /// Agents that have exited.
    pub fn lost(&mut self) -> u32 {
        self.children
            .iter_mut()
            .filter_map(|c| c.exited().map(|status| (c.name.clone(), status)))
            .inspect(|(name, status)| tracing::error!(agent = %name, %status, "agent exited"))
            .count() as u32
    }

    /// Hands robot `robot` its observation and wakes its agent; false if it is not ours.
    pub fn deliver(
        &self,
        robot: u32,
        header: &ObservationHeader,
        entries: &Entries<'_>,
    ) -> Result<bool> {
        let Some(p) = self.ports.iter().find(|p| p.id == robot) else {
            return Ok(false);
        };
        let mut sample = p
            .observations
            .loan_slice_uninit(entries.len())
            .context("loan observation")?;
        *sample.user_header_mut() = *header;
        let sample = sample.write_from_fn(|k| entries.get(k));
        sample.send().context("send observation")?;
        p.wake.notify().context("wake agent")?;
        Ok(true)
    }

    /// Stops the agents and the command thread and removes the run's namespace.
    pub fn finish(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        stop_all(&mut self.children, Duration::from_secs(3));
        if let Some(up) = self.up.take() {
            match up.join() {
                Ok(Err(e)) => tracing::warn!(cause = %format!("{e:#}"), "command thread failed"),
                Err(_) => tracing::warn!("command thread panicked"),
                Ok(Ok(())) => {}
            }
        }
        self.ports.clear();
        self.world_wake = None;
        self.node = None;
        if let Err(e) = iox::remove_namespace(&self.ns) {
            let e = anyhow::Error::from(e);
            tracing::warn!(cause = %format!("{e:#}"), "remove the run's iceoryx2 files");
        }
    }
}

impl Drop for HostRun {
    fn drop(&mut self) {
        if self.node.is_some() {
            self.finish();
        }
    }
}

/// Commands out: waits on the world-wake event the agents notify, and sends every command
/// to the world side. Signals on `made` once its ports exist.
fn up_loop(
    ns: &Namespace,
    ids: &[u32],
    zenoh: &zenoh::Session,
    key: String,
    stop: &AtomicBool,
    made: mpsc::Sender<()>,
) -> Result<()> {
    let node = iox::node(ns, "bridge-host-up")?;
    let commands = ids
        .iter()
        .map(|&id| {
            swarm::transport::services::open_command(&node, id)?
                .subscriber_builder()
                .create()
                .with_context(|| format!("command subscriber of robot {id}"))
        })
        .collect::<Result<Vec<_>>>()?;
    let listener = swarm::transport::services::open_event(&node, service::WORLD_WAKE)?
        .listener_builder()
        .create()
        .context("world wake listener")?;
    let publisher = session::publisher(zenoh, key)?;
    let waitset = waiter::waitset()?;
    let mut waiter = Waiter::new(&waitset, &[&listener])?;
    let _ = made.send(());
    let mut buf = Vec::new();
    while !stop.load(Ordering::SeqCst) {
        waiter.settle(|_| -> Result<Pass> {
            let mut sent = 0;
            for (&id, sub) in ids.iter().zip(&commands) {
                while let Some(sample) = sub.receive().context("receive command")? {
                    frame::encode_command(&mut buf, id, &sample);
                    session::send(&publisher, &buf)?;
                    sent += 1;
                }
            }
            Ok(Pass::after(sent, stop.load(Ordering::SeqCst)))
        })?;
        if waiter.block(Some(HEARTBEAT))? == Wake::Terminate {
            break;
        }
    }
    Ok(())
}
