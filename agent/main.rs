//! `agent`: one robot's controller as its own process. It knows its id, its control law's
//! parameters and what arrives in its observations; it answers each observation with a
//! velocity. Started by the supervisor.

#![deny(clippy::undocumented_unsafe_blocks)]

mod recording;

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::Parser;
use swarm::agent::{AgentOptions, Observation};
use swarm::math::control::{Law, PaperLaw};
use swarm::math::drive;
use swarm::math::potential::Repulsive;
use swarm::transport::link::{Transport, WaitMode};
use swarm::transport::namespace::Namespace;

// Built as `dora-agent` (dora/), the dora transports are served by dora's link.
#[cfg(not(swarm_dora))]
use swarm::agent::serve;
#[cfg(swarm_dora)]
use swarm_dora::serve;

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
    /// Number of robots in the run.
    #[arg(long)]
    robots: usize,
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
    /// Seconds of simulated time per tick (only for the observations' time).
    #[arg(long, default_value_t = 0.0)]
    dt: f64,
    /// Transport of the control loop (must match the world's).
    #[arg(long, value_enum, default_value_t = Transport::Iceoryx2)]
    transport: Transport,
    /// How to wait for observations.
    #[arg(long, value_enum, default_value_t = WaitMode::Event)]
    wait: WaitMode,
    /// Seconds to wait for the world's services to appear (the supervisor starts agents
    /// while the world is still creating them); 0 fails at once when they are missing.
    #[arg(long, default_value = "0", value_parser = seconds)]
    await_world_s: std::time::Duration,
    /// Wait this many microseconds before answering each observation: a deliberately slow
    /// agent, for tests and demonstrations of the real-time mode.
    #[arg(long, default_value_t = 0)]
    delay_us: u64,
    /// Fault injection: send bad commands instead of the control law's, `KIND` for the whole
    /// run or `KIND@TICK+TICKS` for a window (kinds: `nan`, `inf`, or `fast`: the right
    /// direction at a million times the speed). Repeatable.
    #[arg(long, value_parser = parse_bad_window)]
    bad_commands: Vec<BadWindow>,
    /// Write every observation received to this CSV file (for audits and tests).
    #[arg(long)]
    record: Option<PathBuf>,
}

/// Kinds of deliberately bad commands, for fault-injection tests.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum BadCommand {
    /// x is NaN.
    Nan,
    /// y is +∞.
    Inf,
    /// A million times too fast.
    Fast,
}

/// Ticks `[from, from + ticks)` during which the agent sends `kind` commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct BadWindow {
    kind: BadCommand,
    from: u64,
    ticks: u64,
}

impl BadWindow {
    fn covers(&self, tick: u64) -> bool {
        tick >= self.from && tick - self.from < self.ticks
    }
}

fn parse_bad_window(s: &str) -> Result<BadWindow, String> {
    let usage = || format!("{s:?}: expected KIND or KIND@TICK+TICKS with KIND nan, inf or fast");
    let (kind, window) = match s.split_once('@') {
        Some((kind, window)) => (kind, Some(window)),
        None => (s, None),
    };
    let kind = match kind {
        "nan" => BadCommand::Nan,
        "inf" => BadCommand::Inf,
        "fast" => BadCommand::Fast,
        _ => return Err(usage()),
    };
    let (from, ticks) = match window {
        None => (0, u64::MAX),
        Some(w) => {
            let (from, ticks) = w.split_once('+').ok_or_else(usage)?;
            (
                from.parse().map_err(|_| usage())?,
                ticks.parse().map_err(|_| usage())?,
            )
        }
    };
    Ok(BadWindow { kind, from, ticks })
}

fn main() -> ExitCode {
    if let Err(e) = swarm::ops::parent_death::die_with_parent() {
        eprintln!("agent: {e}");
        return ExitCode::from(3);
    }
    swarm::ops::logging::init("info");
    let mut args = Args::parse();
    args.namespace = match args.namespace.checked() {
        Ok(ns) => ns,
        Err(code) => return code,
    };
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            tracing::error!(id = args.id, cause = %format!("{e:#}"), "agent failed");
            ExitCode::from(3)
        }
    }
}

fn run(args: &Args) -> Result<()> {
    let law = PaperLaw {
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
    let options = AgentOptions {
        namespace: args.namespace.clone(),
        id: args.id,
        index: args.index,
        robots: args.robots,
        params: toml::Table::new(),
        transport: args.transport,
        wait: args.wait,
        dt: args.dt,
        await_world: args.await_world_s,
    };
    serve(&options, &mut |obs: &Observation<'_>| {
        if args.delay_us > 0 {
            std::thread::sleep(std::time::Duration::from_micros(args.delay_us));
        }
        let mut velocity = drive::command(
            law.velocity(obs.header(), obs.entries()),
            obs.own_motion(),
            obs.dt(),
        );
        match args.bad_commands.iter().find(|w| w.covers(obs.tick())) {
            Some(w) if w.kind == BadCommand::Nan => velocity.x = f64::NAN,
            Some(w) if w.kind == BadCommand::Inf => velocity.y = f64::INFINITY,
            Some(_) => velocity *= 1e6,
            None => {}
        }
        if let Some(log) = recorder.as_mut() {
            log.write(args.id, obs.header(), obs.entries())?;
        }
        Ok(velocity)
    })?;
    if let Some(log) = recorder {
        log.finish()?;
    }
    Ok(())
}

/// Parses a number of seconds from 0 up, as `SWARM_AWAIT_WORLD_S` is read.
fn seconds(text: &str) -> Result<std::time::Duration, String> {
    text.parse::<f64>()
        .ok()
        .and_then(|s| std::time::Duration::try_from_secs_f64(s).ok())
        .ok_or_else(|| format!("{text:?} is not a number of seconds from 0 up"))
}
