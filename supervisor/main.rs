//! `supervisor`: the command a user runs. It validates a config, launches the world and one
//! agent per robot in the run's own iceoryx2 namespace, follows the state, decides the
//! verdict, stops everything, cleans up, and writes the report.
//!
//! Exit codes: 0 converged, 1 not converged (trapped, collision, timeout), 2 bad config or
//! usage, 3 runtime failure (a process died, the run was interrupted).

mod bench;
mod check;
mod children;
mod clean;
mod outdir;
mod progress;
mod run;
mod simulate;
mod sweep;
mod sweep_plots;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use swarm::iox::Namespace;
use swarm::link::{Transport, WaitMode};
use swarm::report::Report;
use swarm::scenario::Scenario;

/// Launch and judge robot swarms as real processes over iceoryx2 shared memory.
#[derive(Debug, Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Debug, Subcommand)]
enum Cmd {
    /// Run a config as processes (world + one agent per robot) and report the verdict.
    Run {
        /// The config file (see configs/).
        config: PathBuf,
        /// Run directory (default: runs/<config>-<UTC time>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// iceoryx2 prefix of the run (default: a unique one).
        #[arg(long, requires = "iox_root")]
        iox_prefix: Option<String>,
        /// iceoryx2 root directory of the run (default: a unique one under the temp dir).
        #[arg(long, requires = "iox_prefix")]
        iox_root: Option<PathBuf>,
        /// Make every agent log each observation it receives (out/observations/agent-<id>.csv).
        #[arg(long)]
        record_observations: bool,
        /// Transport of the control loop.
        #[arg(long, value_enum, default_value_t = Transport::Iceoryx2)]
        transport: Transport,
        /// How the world and agents wait for messages (spin burns a core per process).
        #[arg(long, value_enum, default_value_t = WaitMode::Event)]
        wait: WaitMode,
        /// Real-time mode: the world ticks on the wall clock at this rate (Hz) and the agents
        /// run free; not deterministic. Without it: lockstep.
        #[arg(long)]
        rate: Option<f64>,
        /// Real-time mode: a command answering an observation older than this many µs is
        /// stale and its robot holds still (default: one period).
        #[arg(long, requires = "rate")]
        max_age_us: Option<f64>,
        /// Make robot ID's agent wait US microseconds before each answer: `ID:US`
        /// (repeatable; for tests and demonstrations).
        #[arg(long, value_parser = parse_delay)]
        agent_delay: Vec<(u32, u64)>,
    },
    /// Run a config in-process (no processes, same maths) and write the same files.
    Simulate {
        /// The config file.
        config: PathBuf,
        /// Run directory (default: runs/<config>-sim-<UTC time>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Many in-process runs over starts drawn from W and a range of gains: the measured
    /// fraction that converges, the traps, and pictures.
    Sweep {
        /// The config file.
        config: PathBuf,
        /// Starts per gain.
        #[arg(long, default_value_t = 1000)]
        starts: usize,
        /// Gains as a:b:n (n values from a to b; default: nine spanning the bound and the
        /// configured gain, ×4 beyond each, geometric).
        #[arg(long)]
        gains: Option<String>,
        /// Space the --gains values geometrically.
        #[arg(long)]
        log_gains: bool,
        /// Seed of the start sampler.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Worker threads (default: the machine's cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Replay this many starts (at the gain nearest the configured one) through the
        /// real processes and check they agree with the in-process runs.
        #[arg(long, default_value_t = 0)]
        processes: usize,
        /// iceoryx2 prefix base for the replays (each adds `r<k>_`; default: unique ones).
        #[arg(long, requires = "iox_root")]
        iox_prefix: Option<String>,
        /// iceoryx2 root base for the replays (each adds `-r<k>`).
        #[arg(long, requires = "iox_prefix")]
        iox_root: Option<PathBuf>,
        /// Output directory (default: runs/<config>-sweep-<UTC time>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Benchmark the control loop through real processes: iceoryx2 against Unix datagram
    /// sockets, from 1 to 256 agents (about a minute with the defaults).
    Bench {
        /// Agent counts, comma-separated.
        #[arg(long, value_delimiter = ',', default_values_t = vec![1usize, 4, 16, 64, 256])]
        agents: Vec<usize>,
        /// Lockstep ticks per case.
        #[arg(long, default_value_t = 2000)]
        ticks: u64,
        /// Transports, comma-separated.
        #[arg(long, value_enum, value_delimiter = ',', default_values_t = vec![Transport::Iceoryx2, Transport::Uds])]
        transport: Vec<Transport>,
        /// Wait modes, comma-separated (spin runs only where every process has a core).
        #[arg(long, value_enum, value_delimiter = ',', default_values_t = vec![WaitMode::Event, WaitMode::Adaptive, WaitMode::Spin])]
        wait: Vec<WaitMode>,
        /// Output directory (default: runs/bench-<UTC time>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Real-time rates (Hz), comma-separated, run besides lockstep (event waits): stale
        /// fraction and tick jitter per rate and N.
        #[arg(long, value_delimiter = ',', default_values_t = vec![1000.0, 5000.0])]
        rate: Vec<f64>,
        /// Payload sweep: entries per observation (48 bytes each), comma-separated; 85 entries
        /// are ~4 KB, 1365 ~64 KB. Empty to skip.
        #[arg(long, value_delimiter = ',', default_values_t = vec![1usize, 16, 85, 256, 1365])]
        payload: Vec<usize>,
        /// iceoryx2 prefix base for the cases (each adds `b<k>_`; default: unique ones).
        #[arg(long, requires = "iox_root")]
        iox_prefix: Option<String>,
        /// iceoryx2 root base for the cases (each adds `-b<k>`).
        #[arg(long, requires = "iox_prefix")]
        iox_root: Option<PathBuf>,
    },
    /// Remove the iceoryx2 files of dead runs (a SIGKILLed supervisor, a lost machine); live
    /// runs are left alone. Prints what it removed and what it left, and why.
    Clean {
        /// Only say what would be removed.
        #[arg(long)]
        dry_run: bool,
    },
    /// Validate a config; print the paper's gain bound and the certificate (Laplacian over W,
    /// critical points with types and basins) without running.
    Check {
        /// The config file.
        config: PathBuf,
    },
}

fn main() -> ExitCode {
    swarm::logging::init("warn");
    let cli = Cli::parse();
    if let Cmd::Bench {
        agents,
        ticks,
        transport,
        wait,
        out,
        rate,
        payload,
        iox_prefix,
        iox_root,
    } = cli.command
    {
        let opts = bench::BenchOptions {
            agents,
            ticks,
            transports: transport,
            waits: wait,
            out: out.unwrap_or_else(|| outdir::default_for("bench", "run")),
            namespace: iox_prefix
                .zip(iox_root)
                .map(|(prefix, root)| Namespace { prefix, root }),
            rates: rate,
            payloads: payload,
        };
        if let Err(e) = swarm::limits::raise_open_files(
            8 * opts.agents.iter().max().copied().unwrap_or(1) as u64 + 256,
        ) {
            eprintln!("warning: {e:#}");
        }
        return match bench::bench(&opts) {
            Ok(_) => {
                println!("results: {}/bench.json, bench.csv, tick-latency-vs-agents.svg, tick-latency-cdf.svg", opts.out.display());
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e:#}");
                ExitCode::from(3)
            }
        };
    }
    let config = match &cli.command {
        Cmd::Clean { dry_run } => return clean::clean(*dry_run),
        Cmd::Run { config, .. }
        | Cmd::Simulate { config, .. }
        | Cmd::Sweep { config, .. }
        | Cmd::Check { config } => config.clone(),
        Cmd::Bench { .. } => unreachable!("bench returned above"),
    };
    let scn = match Scenario::load(&config) {
        Ok(scn) => scn,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let outcome = match cli.command {
        Cmd::Clean { .. } => unreachable!("handled before a config is read"),
        Cmd::Bench { .. } => unreachable!("bench returned above"),
        Cmd::Check { .. } => {
            check::print(&scn);
            return match check::print_certificate(&scn) {
                Ok(_) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::from(3)
                }
            };
        }
        Cmd::Sweep {
            starts,
            gains,
            log_gains,
            seed,
            threads,
            processes,
            iox_prefix,
            iox_root,
            out,
            ..
        } => {
            let gains = match gains {
                Some(text) => match sweep::parse_gains(&text, log_gains) {
                    Ok(g) => g,
                    Err(e) => {
                        eprintln!("error: {e:#}");
                        return ExitCode::from(2);
                    }
                },
                None => sweep::default_gains(&scn),
            };
            check::print(&scn);
            let opts = sweep::SweepOptions {
                config: config.clone(),
                starts,
                gains,
                seed,
                threads: threads.unwrap_or_else(swarm::analysis::sweep::default_threads),
                processes,
                namespace: iox_prefix
                    .zip(iox_root)
                    .map(|(prefix, root)| Namespace { prefix, root }),
                out: out.unwrap_or_else(|| outdir::default_for(&scn.name, "sweep")),
            };
            return match sweep::sweep(&scn, &opts) {
                Ok(true) => ExitCode::SUCCESS,
                Ok(false) => {
                    eprintln!("error: the multi-process replay disagreed with the in-process runs");
                    ExitCode::from(3)
                }
                Err(e) => {
                    eprintln!("error: {e:#}");
                    ExitCode::from(3)
                }
            };
        }
        Cmd::Simulate { out, .. } => {
            let out = out.unwrap_or_else(|| outdir::default_for(&scn.name, "sim"));
            check::print(&scn);
            simulate::simulate(&scn, &config, &out)
        }
        Cmd::Run {
            out,
            iox_prefix,
            iox_root,
            record_observations,
            transport,
            wait,
            rate,
            max_age_us,
            agent_delay: agent_delays,
            ..
        } => {
            let realtime = rate.map(|r| (r, max_age_us));
            let out = out.unwrap_or_else(|| outdir::default_for(&scn.name, "run"));
            let namespace = match (iox_prefix, iox_root) {
                (Some(prefix), Some(root)) => Namespace { prefix, root },
                _ => Namespace::unique(),
            };
            // Leftovers of dead runs (a SIGKILLed supervisor) go before this run starts.
            swarm::cleanup::clean_dead_runs(false).log();
            check::print(&scn);
            let opts = run::RunOptions {
                config: config.clone(),
                out,
                namespace,
                record_observations,
                transport,
                wait,
                measure: None,
                pin: false,
                realtime,
                agent_delays,
            };
            run::run(&scn, &opts).map(|r| (r, opts.out))
        }
    };
    match outcome {
        Ok((report, out)) => {
            print_verdict(&report, &out);
            ExitCode::from(report.outcome.exit_code() as u8)
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(3)
        }
    }
}

/// Parses `ID:US` for `--agent-delay`.
fn parse_delay(text: &str) -> Result<(u32, u64), String> {
    let (id, us) = text
        .split_once(':')
        .ok_or_else(|| format!("{text:?}: expected ID:US, e.g. 1:20000"))?;
    Ok((
        id.parse().map_err(|e| format!("robot id {id:?}: {e}"))?,
        us.parse().map_err(|e| format!("delay {us:?}: {e}"))?,
    ))
}

fn print_verdict(report: &Report, out: &std::path::Path) {
    println!();
    println!("verdict: {}", report.outcome.name());
    println!("  {}", report.summary);
    println!(
        "  min separation {:.6}, wall time {:.2} s",
        report.measures.min_separation, report.wall_time_s
    );
    println!("  {}", report.bound.statement);
    println!(
        "  results: {}/report.json, trajectory.csv, trajectory.svg",
        out.display()
    );
}
