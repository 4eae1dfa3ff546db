//! The world side's up direction, on the main thread: receives the hosts' frames, watches
//! their heartbeats ([`swarm::transport::host_watch`]) and holds the remote robots' command
//! publishers, which exist only while their host is live, waking the world on each command.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{anyhow, Context, Result};
use iceoryx2::port::{notifier::Notifier, publisher::Publisher};
use iceoryx2::prelude::*;
use swarm::transport::host_watch::{Change, HostWatch, Link};
use swarm::transport::iox;
use swarm::transport::namespace::Namespace;
use swarm::transport::services::CommandService;
use swarm::wire::bridge as frame;
use swarm::wire::bridge::{HostBeat, Message, RefusalCounts};
use swarm::wire::messages::Command;
use swarm::wire::names::service;

use crate::session;
use crate::world_plan::{End, Plan};

/// A remote robot's command publisher, as its agent would hold it.
type CommandPublisher = Publisher<ipc::Service, Command, ()>;

/// Commands in: the hosts' frames, their heartbeats, and the remote robots' command
/// publishers (present while their host is live).
pub(crate) struct Up {
    node: Node<ipc::Service>,
    commands: Vec<(CommandService, Option<CommandPublisher>)>,
    world_wake: Notifier<ipc::Service>,
    subscriber: session::FrameSubscriber,
    keys: Vec<String>,
    /// Each host's link state and silences.
    pub(crate) watch: HostWatch,
    /// Each host's refused frames.
    pub(crate) refused: Vec<RefusalCounts>,
    /// Why the run failed, once it has.
    pub(crate) failure: Option<String>,
    /// Each host's refused TLS handshakes when last logged.
    links_logged: Vec<u64>,
}

impl Up {
    /// Opens the command services, the world-wake notifier and the hosts' frame subscriber;
    /// every command publisher waits for its host to be heard.
    pub(crate) fn open(plan: &Plan, zenoh: &zenoh::Session, ns: &Namespace) -> Result<Self> {
        let node = iox::node(ns, "bridge-up")?;
        let commands = plan
            .robots
            .iter()
            .map(|r| Ok((swarm::transport::services::open_command(&node, r.id)?, None)))
            .collect::<Result<Vec<_>>>()?;
        let world_wake = swarm::transport::services::open_event(&node, service::WORLD_WAKE)?
            .notifier_builder()
            .create()
            .context("world wake notifier")?;
        let subscriber =
            session::subscriber(zenoh, swarm::wire::names::key_from_host(&plan.name, "*"))?;
        let timeouts: Vec<Duration> = plan.hosts.iter().map(|h| h.silence_timeout).collect();
        Ok(Self {
            node,
            commands,
            world_wake,
            subscriber,
            keys: plan
                .hosts
                .iter()
                .map(|h| swarm::wire::names::key_from_host(&plan.name, &h.name))
                .collect(),
            watch: HostWatch::new(&timeouts, Instant::now()),
            refused: vec![RefusalCounts::default(); plan.hosts.len()],
            failure: None,
            links_logged: vec![0; plan.hosts.len()],
        })
    }

    /// Serves the hosts' frames until asked to stop or a host fails; `forward` tells the
    /// down thread which hosts are live.
    pub(crate) fn serve(
        &mut self,
        plan: &Plan,
        stop: &AtomicBool,
        forward: &[AtomicBool],
    ) -> Result<End> {
        let mut last_check = Instant::now();
        loop {
            if stop.load(Ordering::SeqCst) || self.node.wait(Duration::ZERO).is_err() {
                return Ok(End::Stopped);
            }
            let sample = self
                .subscriber
                .recv_timeout(Duration::from_millis(10))
                .map_err(|e| anyhow!("zenoh receive: {e}"))?;
            let mut changes = Vec::new();
            if let Some(sample) = sample {
                let key = sample.key_expr().as_str();
                if let Some(k) = self.keys.iter().position(|h| h == key) {
                    let bytes = sample.payload().to_bytes();
                    changes.extend(self.frame(plan, k, &bytes, forward)?);
                }
            }
            let now = Instant::now();
            if now.duration_since(last_check) >= Duration::from_millis(10) {
                last_check = now;
                changes.extend(self.watch.check(now));
                self.log_refusals(plan);
            }
            for change in changes {
                if let Some(end) = self.apply(plan, change, forward)? {
                    return Ok(end);
                }
            }
        }
    }

    /// Handles one frame from host `k`; returns the host changes it causes.
    fn frame(
        &mut self,
        plan: &Plan,
        k: usize,
        bytes: &[u8],
        forward: &[AtomicBool],
    ) -> Result<Vec<Change>> {
        let now = Instant::now();
        let message = match frame::decode(bytes) {
            Ok(m) => m,
            Err(refusal) => {
                self.refused[k].record(&refusal);
                tracing::warn!(host = %plan.hosts[k].name, %refusal, "frame refused");
                return Ok(Vec::new());
            }
        };
        match message {
            Message::HostBeat(HostBeat {
                run,
                config,
                ready,
                agents_lost,
            }) => {
                if config != plan.config {
                    let reason = format!(
                        "host {} reads another config than the world's (fingerprint {config:x}, world {:x}); give both the same file",
                        plan.hosts[k].name, plan.config
                    );
                    return Ok(self.fail(k, reason));
                }
                if run == plan.run && agents_lost > 0 {
                    let reason = format!(
                        "host {}: {agents_lost} of its {} agents exited",
                        plan.hosts[k].name,
                        plan.hosts[k].robots.len()
                    );
                    return Ok(self.fail(k, reason));
                }
                let ready = run == plan.run && ready == 1;
                let mut changes: Vec<Change> =
                    self.watch.heard(k, now, ready).into_iter().collect();
                if !ready {
                    changes.extend(self.watch.not_ready(k));
                }
                Ok(changes)
            }
            Message::Command { robot, command } => {
                let Some(slot) = plan
                    .robots
                    .iter()
                    .position(|r| r.id == robot && r.host == k)
                else {
                    tracing::warn!(host = %plan.hosts[k].name, robot, "command for a robot not on this host dropped");
                    return Ok(Vec::new());
                };
                // A command can be the first frame after a silence (a cut link delivers what
                // waited in the host's TCP queue before its heartbeat): bringing the host
                // back must resume its observations too, not only its command ports.
                let changes: Vec<Change> = self.watch.heard(k, now, true).into_iter().collect();
                for change in &changes {
                    self.apply(plan, *change, forward)?;
                }
                if let Some(publisher) = &self.commands[slot].1 {
                    publisher
                        .send_copy(command)
                        .with_context(|| format!("send command of robot {robot}"))?;
                    self.world_wake
                        .notify_with_custom_event_id(EventId::new(plan.robots[slot].index))
                        .context("wake the world")?;
                }
                Ok(Vec::new())
            }
            other => {
                tracing::warn!(host = %plan.hosts[k].name, message = ?other, "unexpected frame from a host dropped");
                Ok(Vec::new())
            }
        }
    }

    /// Logs a host's refused TLS handshakes at the first, then each time their count doubles.
    fn log_refusals(&mut self, plan: &Plan) {
        for (h, logged) in plan.hosts.iter().zip(&mut self.links_logged) {
            let refused = crate::link_watch::refused_connecting(&h.endpoint);
            if refused.count > 2 * *logged {
                *logged = refused.count;
                tracing::error!(
                    host = %h.name,
                    total = refused.count,
                    cause = refused.last.as_deref().unwrap_or("?"),
                    "TLS handshake with the host refused: its certificate or ours is not signed by the CA the other trusts"
                );
            }
        }
    }

    fn fail(&mut self, k: usize, reason: String) -> Vec<Change> {
        self.failure = Some(reason);
        vec![Change::Failed(k)]
    }

    /// Acts on a host change; `forward` may be empty when only publishers change.
    fn apply(
        &mut self,
        plan: &Plan,
        change: Change,
        forward: &[AtomicBool],
    ) -> Result<Option<End>> {
        let robots_of = |k: usize| {
            plan.robots
                .iter()
                .enumerate()
                .filter(move |(_, r)| r.host == k)
                .map(|(slot, _)| slot)
        };
        match change {
            Change::Up(k) => {
                for slot in robots_of(k) {
                    if self.commands[slot].1.is_none() {
                        let publisher = self.commands[slot]
                            .0
                            .publisher_builder()
                            .create()
                            .with_context(|| {
                                format!(
                                    "command publisher of robot {} (is another process publishing as it?)",
                                    plan.robots[slot].id
                                )
                            })?;
                        self.commands[slot].1 = Some(publisher);
                    }
                }
                if let Some(f) = forward.get(k) {
                    f.store(true, Ordering::SeqCst);
                }
                tracing::info!(host = %plan.hosts[k].name, "host live: its robots are served");
            }
            Change::Down(k) => {
                if let Some(f) = forward.get(k) {
                    f.store(false, Ordering::SeqCst);
                }
                for slot in robots_of(k) {
                    self.commands[slot].1 = None;
                }
                let why = if self.watch.link(k) == Link::Silent {
                    "silent"
                } else {
                    "not ready"
                };
                tracing::warn!(host = %plan.hosts[k].name, why, "host lost: its robots hold still");
            }
            Change::Failed(k) => {
                let h = &plan.hosts[k];
                let refused = crate::link_watch::refused_connecting(&h.endpoint);
                let reason = self.failure.clone().unwrap_or_else(|| {
                    let refusals = match refused.last {
                        Some(cause) => format!(
                            "; {} TLS handshakes with it were refused (last: {cause})",
                            refused.count
                        ),
                        None => String::new(),
                    };
                    format!(
                        "host {} silent for {:.1} s, past its silence_timeout_s{refusals}",
                        h.name,
                        h.silence_timeout.as_secs_f64()
                    )
                });
                tracing::error!(host = %h.name, %reason, "the run fails");
                self.failure = Some(reason.clone());
                return Ok(Some(End::HostFailed(reason)));
            }
        }
        Ok(None)
    }
}
