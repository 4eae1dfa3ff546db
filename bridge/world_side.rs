//! `bridge world`: on the world's machine, in the world's namespace, the bridge plays the
//! agent of every robot placed on another host. Per remote robot it holds exactly what
//! `agent/shm_link.rs` holds — the observation subscriber, the wake listener, the command
//! publisher and a world-wake notifier using the robot's index as event id — and forwards
//! observations to the robot's host over Zenoh and the host's commands back into iceoryx2.
//!
//! Two threads, each with its own iceoryx2 node (ports stay on the thread that made them):
//! `down` ([`crate::world_down`]) waits on the remote robots' wake listeners and sends
//! observations and the world's heartbeat; the main thread ([`crate::world_up`]) receives the
//! hosts' frames, watches their heartbeats ([`swarm::transport::host_watch`]) and holds the
//! command publishers. This module starts them (what both read is
//! [`crate::world_plan`]) and writes `hosts.json`. A host's robots have
//! publishers only while it is live: a silent host's publishers are dropped, so the world
//! sees its robots as absent (and, until it treats them so, misses their deadline), and are
//! recreated when it is heard again.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use anyhow::{anyhow, Result};
use swarm::config::model::Scenario;
use swarm::transport::host_watch::Silence;
use swarm::transport::namespace::Namespace;

use crate::link_watch;
use crate::session;
use crate::world_down;
use crate::world_plan::{End, Plan};
use crate::world_up::Up;

/// Runs the world side until SIGTERM or a failed host; writes `out/hosts.json` either way.
pub fn run(config_path: &Path, ns: &Namespace, out: &Path) -> Result<End> {
    let text = swarm::config::load::read(config_path)?;
    let scn = Scenario::from_toml(config_path, &text)?;
    let placement = scn
        .hosts
        .clone()
        .ok_or_else(|| anyhow!("{} has no [hosts]", config_path.display()))?;
    let plan = Arc::new(Plan::new(
        &scn,
        &placement,
        swarm::wire::bridge::fingerprint(text.as_bytes()),
    ));
    let connect: Vec<String> = plan.hosts.iter().map(|h| h.endpoint.clone()).collect();
    let world = placement.world_host();
    swarm::config::validate::host_security::credentials(config_path, world)?;
    let zenoh = session::open(
        std::slice::from_ref(&world.endpoint),
        &connect,
        &world.security,
    )?;
    tracing::info!(run = format!("{:x}", plan.run), hosts = ?connect, "world side up");

    let stop = Arc::new(AtomicBool::new(false));
    let forward: Arc<Vec<AtomicBool>> =
        Arc::new(plan.hosts.iter().map(|_| AtomicBool::new(false)).collect());
    let down = {
        let (plan, zenoh, ns, stop, forward) = (
            plan.clone(),
            zenoh.clone(),
            ns.clone(),
            stop.clone(),
            forward.clone(),
        );
        std::thread::Builder::new()
            .name("down".into())
            .spawn(move || {
                let result = world_down::down_loop(&plan, &zenoh, &ns, &stop, &forward);
                stop.store(true, Ordering::SeqCst);
                result
            })?
    };
    let mut up = Up::open(&plan, &zenoh, ns)?;
    let end = up.serve(&plan, &stop, &forward);
    stop.store(true, Ordering::SeqCst);
    let down_result = down.join().map_err(|_| anyhow!("down thread panicked"))?;
    write_hosts_json(&out.join("hosts.json"), &plan, &up)?;
    let end = end?;
    down_result?;
    crate::session::close(zenoh, Duration::from_secs(1));
    Ok(end)
}

/// `hosts.json`: per remote host its final state, its silences, its refused frames and its
/// refused links (TLS handshakes that failed); and the handshakes refused at the world's
/// own endpoint, from peers that cannot be named (they never authenticated).
fn write_hosts_json(path: &Path, plan: &Plan, up: &Up) -> Result<()> {
    #[derive(serde::Serialize)]
    struct HostEntry<'a> {
        name: &'a str,
        endpoint: &'a str,
        robots: &'a [u32],
        state: String,
        silences: &'a [Silence],
        refused_frames: u64,
        refused_links: u64,
        link_refusal: Option<String>,
    }
    #[derive(serde::Serialize)]
    struct HostsFile<'a> {
        run: String,
        failure: Option<&'a str>,
        refused_at_world_endpoint: u64,
        hosts: Vec<HostEntry<'a>>,
    }
    let file = HostsFile {
        run: format!("{:x}", plan.run),
        failure: up.failure.as_deref(),
        refused_at_world_endpoint: link_watch::refused_listening().count,
        hosts: plan
            .hosts
            .iter()
            .enumerate()
            .map(|(k, h)| {
                let links = link_watch::refused_connecting(&h.endpoint);
                HostEntry {
                    name: &h.name,
                    endpoint: &h.endpoint,
                    robots: &h.robots,
                    state: format!("{:?}", up.watch.link(k)).to_lowercase(),
                    silences: up.watch.silences(k),
                    refused_frames: up.refused[k].total(),
                    refused_links: links.count,
                    link_refusal: links.last,
                }
            })
            .collect(),
    };
    swarm::run::report::write_json(path, &file)?;
    Ok(())
}
