//! `bridge serve`: the daemon a user starts on each machine other than the world's. It
//! listens on its host's endpoint and waits for the world side's heartbeat; a heartbeat of
//! a new run starts that run's agents here ([`HostRun`]), a stop or the world's silence past
//! the host's `silence_timeout_s` ends it, and the daemon waits for the next run. Its own
//! heartbeat tells the world side whether the agents are ready.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{anyhow, bail, Context, Result};
use swarm::config::model::placement::Host;
use swarm::config::model::Scenario;
use swarm::transport::host_watch::HEARTBEAT;
use swarm::transport::iox;
use swarm::transport::namespace::Namespace;
use swarm::wire::bridge as frame;
use swarm::wire::bridge::{HostBeat, Kind, Message, RefusalCounts};

use crate::host_run::HostRun;
use crate::session;

/// What `serve` needs.
pub struct ServeOptions {
    /// The config file, the same as the world side's.
    pub config: PathBuf,
    /// This host's name in `[hosts]`.
    pub host: String,
    /// Base namespace; each run derives its own from it (see [`run_namespace`]).
    pub namespace: Namespace,
    /// Where the agents' logs go.
    pub logs: PathBuf,
    /// Exit after the first run ends.
    pub once: bool,
}

/// What a daemon serves, from its command line and config: everything a user can have got
/// wrong there is found by [`Served::load`], before anything is started.
pub struct Served {
    /// The config's text (its fingerprint must match the world side's).
    text: String,
    /// The config's scenario.
    scn: Scenario,
    /// This host, from the config's `[hosts]`.
    host: Host,
}

impl Served {
    /// Reads and validates the config, finds this host in it, checks its TLS files and the
    /// base namespace: a refusal here is the user's input (`bridge serve` exits 2).
    pub fn load(opts: &ServeOptions) -> Result<Self> {
        derived_namespace(&opts.namespace, 1).config()?;
        let text = swarm::config::load::read(&opts.config)?;
        let scn = Scenario::from_toml(&opts.config, &text)?;
        let host = this_host(opts, &scn)?;
        swarm::config::validate::host_security::credentials(&opts.config, &host)?;
        Ok(Self { text, scn, host })
    }
}

/// Host `opts.host` of the config's `[hosts]`, if it is there and does not run the world.
fn this_host(opts: &ServeOptions, scn: &Scenario) -> Result<Host> {
    let placement = scn
        .hosts
        .clone()
        .ok_or_else(|| anyhow!("{} has no [hosts]", opts.config.display()))?;
    let Some(host) = placement.host(&opts.host).cloned() else {
        bail!(
            "host {:?} is not in the [hosts] of {}",
            opts.host,
            opts.config.display()
        );
    };
    if placement.world_host().name == host.name {
        bail!(
            "host {:?} runs the world: start the supervisor there, not `bridge serve`",
            host.name
        );
    }
    Ok(host)
}

/// Serves runs until SIGINT/SIGTERM (or, with `once`, until the first run ends).
pub fn serve(opts: &ServeOptions, served: Served) -> Result<()> {
    let Served { text, scn, host } = served;
    std::fs::create_dir_all(&opts.logs)
        .with_context(|| format!("create {}", opts.logs.display()))?;
    let fingerprint = swarm::wire::bridge::fingerprint(text.as_bytes());
    // This node exists for the signal handling iceoryx2 gives its nodes.
    let daemon = iox::node(&opts.namespace, "bridge-serve")?;
    let zenoh = session::open(std::slice::from_ref(&host.endpoint), &[], &host.security)?;
    let subscriber = session::subscriber(
        &zenoh,
        swarm::wire::names::key_to_host(&scn.name, &host.name),
    )?;
    let key_up = swarm::wire::names::key_from_host(&scn.name, &host.name);
    let publisher = session::publisher(&zenoh, key_up.clone())?;
    tracing::info!(host = %host.name, endpoint = %host.endpoint, robots = ?host.robots, "serving");

    let mut current: Option<HostRun> = None;
    let mut runs = 0usize;
    let mut last_world = Instant::now();
    let mut next_beat = Instant::now();
    let mut refused = RefusalCounts::default();
    let mut warned_config = false;
    let mut handshakes_refused = 0;
    let mut buf = Vec::new();
    // Whatever ends the loop (a stop, an error), the agents and files go below.
    let result = (|| -> Result<()> {
        loop {
            if daemon.wait(Duration::ZERO).is_err() {
                return Ok(());
            }
            let sample = subscriber
                .recv_timeout(Duration::from_millis(10))
                .map_err(|e| anyhow!("zenoh receive: {e}"))?;
            let now = Instant::now();
            let mut ended = false;
            if let Some(sample) = sample {
                let bytes = sample.payload().to_bytes();
                match frame::decode(&bytes) {
                    Err(refusal) => {
                        refused.record(&refusal);
                        tracing::warn!(%refusal, total = refused.total(), "frame refused");
                    }
                    Ok(Message::WorldBeat(beat)) if beat.config != fingerprint => {
                        if !warned_config {
                            tracing::error!(
                                world = format!("{:x}", beat.config),
                                here = format!("{fingerprint:x}"),
                                "the world side reads another config file: give both the same one"
                            );
                            warned_config = true;
                        }
                    }
                    Ok(Message::WorldBeat(beat)) => {
                        last_world = now;
                        if current.as_ref().map(|r| r.run) != Some(beat.run) {
                            if let Some(mut old) = current.take() {
                                tracing::info!(
                                    run = format!("{:x}", old.run),
                                    "a new run replaces this one"
                                );
                                old.finish();
                            }
                            let ns = run_namespace(&opts.namespace, &mut runs);
                            tracing::info!(run = format!("{:x}", beat.run), "starting the agents");
                            current = Some(HostRun::start(
                                &scn,
                                &host.robots,
                                beat.run,
                                ns,
                                (&zenoh, key_up.clone()),
                                (&opts.config, &opts.logs),
                                &host.name,
                            )?);
                        }
                    }
                    Ok(Message::Observation {
                        robot,
                        header,
                        entries,
                    }) => {
                        if let Some(run) = &current {
                            if !run.deliver(robot, &header, &entries)? {
                                tracing::warn!(
                                    robot,
                                    "observation for a robot not on this host dropped"
                                );
                            }
                        }
                    }
                    Ok(Message::Stop(stop)) => {
                        if let Some(mut run) = current.take_if(|r| r.run == stop.run) {
                            tracing::info!(
                                run = format!("{:x}", run.run),
                                "run over; stopping the agents"
                            );
                            run.finish();
                            ended = true;
                        }
                    }
                    Ok(other) => tracing::warn!(message = ?other, "unexpected frame dropped"),
                }
            }
            if current.is_some() && now.duration_since(last_world) > host.silence_timeout {
                tracing::warn!(
                    silent_s = now.duration_since(last_world).as_secs_f64(),
                    "the world side is silent past silence_timeout_s; stopping the agents"
                );
                if let Some(mut run) = current.take() {
                    run.finish();
                }
                ended = true;
            }
            let refused_here = crate::link_watch::refused_listening();
            // Logged at the first refusal, then each time the count doubles.
            if refused_here.count > 2 * handshakes_refused {
                handshakes_refused = refused_here.count;
                tracing::error!(
                    total = refused_here.count,
                    cause = refused_here.last.as_deref().unwrap_or("?"),
                    "a TLS handshake at this host's endpoint failed: a peer's certificate or ours is not signed by the CA the other trusts"
                );
            }
            if ended && opts.once {
                return Ok(());
            }
            if now >= next_beat {
                next_beat = now + HEARTBEAT;
                let beat = match current.as_mut() {
                    Some(run) => HostBeat {
                        run: run.run,
                        config: fingerprint,
                        ready: run.ready() as u32,
                        agents_lost: run.lost(),
                    },
                    None => HostBeat {
                        run: 0,
                        config: fingerprint,
                        ready: 0,
                        agents_lost: 0,
                    },
                };
                frame::encode_host_message(&mut buf, Kind::HostBeat, &beat);
                session::send(&publisher, &buf)?;
            }
        }
    })();
    if let Some(mut run) = current.take() {
        run.finish();
    }
    drop(daemon);
    crate::session::close(zenoh, Duration::from_secs(1));
    iox::remove_namespace(&opts.namespace)?;
    result
}

/// The default log directory of host `host`'s agents.
pub fn default_logs(host: &str) -> PathBuf {
    std::env::temp_dir().join(format!("swarm-bridge-{host}-{}", std::process::id()))
}

/// Run `k`'s namespace: `<prefix>r<k>_` and `<root>-r<k>`.
fn derived_namespace(base: &Namespace, k: usize) -> Namespace {
    Namespace {
        prefix: format!("{}r{k}_", base.prefix),
        root: PathBuf::from(format!("{}-r{k}", base.root.display())),
    }
}

/// The next run's namespace: `<prefix>r<k>_` and `<root>-r<k>` for the next `k` whose
/// files do not exist (a daemon restarted with the same base skips what a killed one left).
/// Short on purpose: root and prefix together must fit [`swarm::transport::namespace::MAX_NAMESPACE_LEN`].
fn run_namespace(base: &Namespace, runs: &mut usize) -> Namespace {
    loop {
        *runs += 1;
        let ns = derived_namespace(base, *runs);
        if ns.shm_files().is_empty() && !ns.root.exists() {
            return ns;
        }
    }
}
