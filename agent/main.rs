//! `agent`: one robot's controller as its own process. It knows its id, its control law's
//! parameters and what arrives in its observations; it answers each observation with a
//! velocity. Started by the supervisor.

mod recording;

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{anyhow, Result};
use clap::Parser;
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;
use swarm::control::{Controller, Law};
use swarm::iox::{self, Namespace};
use swarm::potential::Repulsive;
use swarm::wire::{service, Command};

/// Command line of an agent process.
#[derive(Debug, Parser)]
#[command(
    version,
    about = "One robot of a swarm run (started by the supervisor)"
)]
struct Args {
    /// The run's iceoryx2 namespace.
    #[command(flatten)]
    namespace: Namespace,
    /// Robot id, as in the config.
    #[arg(long)]
    id: u32,
    /// Robot index in the world's order (the event id this agent wakes the world with).
    #[arg(long)]
    index: usize,
    /// Control law.
    #[arg(long, value_enum)]
    law: Law,
    /// Attractive gain (k_a or k_i).
    #[arg(long)]
    gain: f64,
    /// Repulsive gain k_r.
    #[arg(long)]
    k_r: f64,
    /// Join point c of r(β).
    #[arg(long)]
    c: f64,
    /// Sensing threshold d of r(β).
    #[arg(long)]
    d: f64,
    /// Robot body radius r0 (formation).
    #[arg(long, default_value_t = 0.0)]
    robot_radius: f64,
    /// Write every observation received to this CSV file (for audits and tests).
    #[arg(long)]
    record: Option<PathBuf>,
}

fn main() -> ExitCode {
    swarm::logging::init("info");
    let args = Args::parse();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            tracing::error!(id = args.id, cause = %format!("{e:#}"), "agent failed");
            ExitCode::from(3)
        }
    }
}

fn run(args: &Args) -> Result<()> {
    let controller = Controller {
        law: args.law,
        gain: args.gain,
        repulsive: Repulsive::new(args.k_r, args.c, args.d)?,
        robot_radius: args.robot_radius,
    };
    let mut recorder = args
        .record
        .as_deref()
        .map(recording::ObservationLog::create)
        .transpose()?;
    let node = iox::node(&args.namespace, &format!("agent-{}", args.id))?;
    let wake_service = iox::open_event(&node, &service::agent_wake(args.id))?;
    let wake = wake_service
        .listener_builder()
        .create()
        .map_err(|e| anyhow!("wake listener: {e:?}"))?;
    let observation_service = iox::open_observation(&node, args.id)?;
    let observations = observation_service
        .subscriber_builder()
        .create()
        .map_err(|e| anyhow!("observation subscriber: {e:?}"))?;
    let world_wake_service = iox::open_event(&node, service::WORLD_WAKE)?;
    let world_wake = world_wake_service
        .notifier_builder()
        .default_event_id(EventId::new(args.index))
        .create()
        .map_err(|e| anyhow!("world wake notifier: {e:?}"))?;
    // Created last: the world takes this publisher as the sign that the agent is ready.
    let command_service = iox::open_command(&node, args.id)?;
    let commands = command_service.publisher_builder().create().map_err(|e| {
        anyhow!(
            "command publisher (is another process publishing as robot {}?): {e:?}",
            args.id
        )
    })?;
    let waitset = WaitSetBuilder::new()
        .create::<ipc::Service>()
        .map_err(|e| anyhow!("waitset: {e:?}"))?;
    let _guard = waitset
        .attach_notification(&wake)
        .map_err(|e| anyhow!("attach wake: {e:?}"))?;
    tracing::debug!(id = args.id, "connected");
    loop {
        // Serve until a drain finds no notification and no observation is waiting: only then
        // is a later notification sure to wake the WaitSet (see iox::drain_notifications).
        loop {
            let notified = iox::drain_notifications(&wake, |_| {})?;
            let mut served = 0;
            while let Some(sample) = observations
                .receive()
                .map_err(|e| anyhow!("receive: {e:?}"))?
            {
                let received = swarm::clock::now_ns();
                let header = sample.user_header();
                let velocity = controller.velocity(header, sample.payload());
                commands
                    .send_copy(Command {
                        tick: header.tick,
                        velocity: [velocity.x, velocity.y],
                        observation_received_ns: received,
                        sent_ns: swarm::clock::now_ns(),
                    })
                    .map_err(|e| anyhow!("send command: {e:?}"))?;
                world_wake
                    .notify()
                    .map_err(|e| anyhow!("wake world: {e:?}"))?;
                if let Some(log) = recorder.as_mut() {
                    log.write(args.id, header, sample.payload())?;
                }
                served += 1;
            }
            if notified == 0 && served == 0 {
                break;
            }
        }
        let result = waitset
            .wait_and_process_once(|_| CallbackProgression::Continue)
            .map_err(|e| anyhow!("wait: {e:?}"))?;
        if result == WaitSetRunResult::TerminationRequest {
            tracing::debug!(id = args.id, "stopping");
            break;
        }
    }
    if let Some(log) = recorder {
        log.finish()?;
    }
    Ok(())
}
