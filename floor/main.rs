//! `floor`: the lockstep wake cost this machine allows one process per robot, with nothing
//! else. `floor lead --agents N --ticks T --file F` creates the tick-sync file F, starts N
//! `floor follow` processes, and runs T ticks: one futex broadcast wakes every follower,
//! each answers by decrementing the shared countdown, and the last one wakes the leader. No
//! payload, no sensing, no pinning, no spinning: the same futex words the iceoryx2 runtime
//! wakes through (`swarm::transport::ticksync`). It prints one JSON line with ticks/s and
//! the tick time's median and 99th percentile, for `supervisor bench`'s `limit` rows.

#![deny(clippy::undocumented_unsafe_blocks)]

use std::path::PathBuf;
use std::process::{Child, Command, ExitCode};
use std::time::{Duration, Instant};

use clap::{Parser, Subcommand};
use swarm::transport::ticksync::{self, remaining, TickSync};

/// Command line of the floor benchmark.
#[derive(Debug, Parser)]
#[command(
    version,
    about = "The machine's floor for a lockstep tick (started by the bench)"
)]
struct Args {
    #[command(subcommand)]
    role: Role,
}

#[derive(Debug, Subcommand)]
enum Role {
    /// Start the followers and run the ticks.
    Lead {
        /// Follower processes.
        #[arg(long)]
        agents: usize,
        /// Ticks to run.
        #[arg(long)]
        ticks: u64,
        /// The tick-sync file to create (removed afterwards). The bench names it as a file of
        /// the case's iceoryx2 namespace, so that `supervisor clean` removes it if the
        /// leader is killed.
        #[arg(long)]
        file: PathBuf,
    },
    /// Answer every tick of the tick-sync file `file` (started by the leader).
    Follow {
        /// The leader's tick-sync file.
        #[arg(long)]
        file: PathBuf,
    },
}

/// The tick tag followers answer once when they start, so the leader knows they all are.
const JOIN_TAG: u64 = 0xffff;

fn main() -> ExitCode {
    match Args::parse().role {
        Role::Lead {
            agents,
            ticks,
            file,
        } => match lead(agents, ticks, &file) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("floor: {e:#}");
                ExitCode::from(3)
            }
        },
        Role::Follow { file } => match TickSync::open(&file) {
            Ok(sync) => follow(&sync),
            Err(e) => {
                eprintln!("floor follow: {e}");
                ExitCode::from(3)
            }
        },
    }
}

fn follow(sync: &TickSync) -> ExitCode {
    // SAFETY: prctl(PR_SET_PDEATHSIG) only sets this process's parent-death signal.
    unsafe {
        libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL);
    }
    // Read the generation before joining: the leader publishes tick 0 once all have joined.
    let mut seen = sync.generation();
    sync.answered(JOIN_TAG);
    loop {
        let now = sync.generation();
        if now != seen {
            seen = now;
            // Generation g is published for tick g − 1.
            sync.answered(u64::from(now.wrapping_sub(1)));
            continue;
        }
        // The leader kills the followers when it is done (SIGTERM ends a futex wait).
        sync.wait_generation(seen, Duration::from_secs(1));
    }
}

/// Kills and reaps the followers however the leader ends.
struct Followers(Vec<Child>);

impl Drop for Followers {
    fn drop(&mut self) {
        for c in &mut self.0 {
            let _ = c.kill();
        }
        for c in &mut self.0 {
            let _ = c.wait();
        }
    }
}

fn lead(agents: usize, ticks: u64, file: &std::path::Path) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..ticksync::MAX_AGENTS).contains(&agents),
        "--agents must be 1 to {}",
        ticksync::MAX_AGENTS - 1
    );
    let _ = std::fs::remove_file(file);
    let sync = TickSync::create(file)?;
    let result = run_ticks(&sync, file, agents, ticks);
    let _ = std::fs::remove_file(file);
    let (elapsed, mut ticks_ns) = result?;
    ticks_ns.sort_unstable();
    let q = |p: f64| ticks_ns[((ticks_ns.len() - 1) as f64 * p).round() as usize];
    println!(
        "{}",
        serde_json::json!({
            "agents": agents,
            "ticks": ticks,
            "ticks_per_s": ticks as f64 / elapsed.as_secs_f64(),
            "tick_p50_ns": q(0.5),
            "tick_p99_ns": q(0.99),
        })
    );
    Ok(())
}

fn run_ticks(
    sync: &TickSync,
    file: &std::path::Path,
    agents: usize,
    ticks: u64,
) -> anyhow::Result<(Duration, Vec<u64>)> {
    let me = std::env::current_exe()?;
    sync.expect(JOIN_TAG, agents);
    let mut followers = Followers(Vec::with_capacity(agents));
    for _ in 0..agents {
        followers.0.push(
            Command::new(&me)
                .arg("follow")
                .arg("--file")
                .arg(file)
                .spawn()?,
        );
    }
    await_zero(sync, Duration::from_secs(60))?;
    let mut ticks_ns = Vec::with_capacity(ticks as usize);
    let start = Instant::now();
    for tick in 0..ticks {
        let t0 = Instant::now();
        sync.expect(tick, agents);
        sync.publish();
        await_zero(sync, Duration::from_secs(10))?;
        ticks_ns.push(t0.elapsed().as_nanos() as u64);
    }
    Ok((start.elapsed(), ticks_ns))
}

/// Waits until the countdown reaches zero, at most `limit`.
fn await_zero(sync: &TickSync, limit: Duration) -> anyhow::Result<()> {
    let end = Instant::now() + limit;
    loop {
        let word = sync.countdown();
        if remaining(word) == 0 {
            return Ok(());
        }
        let left = end.saturating_duration_since(Instant::now());
        anyhow::ensure!(
            !left.is_zero(),
            "{} followers did not answer within {limit:?}",
            remaining(word)
        );
        sync.wait_countdown(word, left);
    }
}
