//! `supervisor`: the command a user runs. It validates a config, launches the world and one
//! agent per robot in the run's own iceoryx2 namespace, follows the state, decides the
//! verdict, stops everything, cleans up, and writes the report.
//!
//! Exit codes: 0 converged, 1 not converged (trapped, collision, timeout), 2 bad config or
//! usage (an output directory another command holds included), 3 runtime failure (a process
//! died, the run was interrupted, a replayed recording was cut short before its verdict).

mod agents;
mod bench;
mod bench_floor;
mod bench_hosts;
mod bench_machine;
mod bench_medians;
mod bench_output;
mod bench_overload;
mod bench_payload;
mod bench_python;
mod bench_record;
mod bench_stop;
mod bench_workload;
mod bridge;
#[cfg(feature = "zenoh")]
mod certs;
mod check;
mod children;
mod clean;
mod cli;
mod flag_values;
mod live_view;
mod out_lock;
mod outdir;
mod progress;
mod replay;
mod run;
mod run_options;
mod simulate;
mod slow_agents;
mod state_batch;
mod supervision;
mod sweep;
mod sweep_output;
mod sweep_plots;
mod test_collect;
mod test_output;
mod test_suite;
mod transport_choice;
mod verdict;
mod world_args;
mod world_progress;
mod world_stall;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use clap::Parser;
use cli::{BenchArgs, CheckArgs, Cli, Cmd, RunArgs, SimulateArgs, SweepArgs};
use swarm::config::model::Scenario;
use swarm::run::report::Report;
use swarm::transport::namespace::Namespace;

fn main() -> ExitCode {
    swarm::ops::logging::init("warn");
    // Every file of a run, and of its children, owner-only.
    swarm::ops::owner_only::set_umask();
    match Cli::parse().command {
        Cmd::Run(args) => with_scenario(&args.config.clone(), |scn| run_command(scn, args)),
        Cmd::Simulate(args) => {
            with_scenario(&args.config.clone(), |scn| simulate_command(scn, args))
        }
        Cmd::Sweep(args) => with_scenario(&args.config.clone(), |scn| sweep_command(scn, args)),
        Cmd::Check(args) => with_scenario(&args.config.clone(), |scn| check_command(scn, args)),
        Cmd::Bench(args) => bench_command(args),
        Cmd::Replay(args) => replay::command(args),
        Cmd::Clean(args) => clean::clean(&args),
        Cmd::Test(args) => test_suite::test(args),
        #[cfg(feature = "zenoh")]
        Cmd::Certs(args) => with_scenario(&args.config.clone(), |scn| certs_command(&scn, &args)),
    }
}

#[cfg(feature = "zenoh")]
fn certs_command(scn: &Scenario, args: &cli::CertsArgs) -> ExitCode {
    let opts = certs::CertsOptions {
        days: args.days,
        force: args.force,
    };
    match certs::make(scn, &opts) {
        Ok(files) => {
            for f in files {
                println!("wrote {}", f.display());
            }
            println!(
                "each host needs the CA and its own certificate and key; the CA's key was not kept"
            );
            ExitCode::SUCCESS
        }
        Err(e) => failure(e),
    }
}

/// Refuses (exit 2) a split config whose world host's TLS files are missing, unreadable
/// or not PEM (this machine runs the world; each other host's `bridge serve` checks its own).
fn world_credentials(scn: &Scenario, config: &Path) -> Result<(), ExitCode> {
    let Some(placement) = &scn.hosts else {
        return Ok(());
    };
    swarm::config::validate::host_security::credentials(config, placement.world_host()).map_err(
        |e| {
            eprintln!("error: {e}");
            ExitCode::from(2)
        },
    )
}

/// Loads and validates the config (exit 2 with the reason if it is bad), then runs `f`.
fn with_scenario(config: &Path, f: impl FnOnce(Scenario) -> ExitCode) -> ExitCode {
    match Scenario::load(config) {
        Ok(scn) => f(scn),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

/// A base namespace from `--iox-prefix`/`--iox-root`, when both are given; exit code 2 when
/// iceoryx2 cannot use it.
fn namespace(prefix: Option<String>, root: Option<PathBuf>) -> Result<Option<Namespace>, ExitCode> {
    prefix
        .zip(root)
        .map(|(prefix, root)| Namespace { prefix, root }.checked())
        .transpose()
}

/// Takes output directory `dir` for the command's life (see [`out_lock`]); exit 2, naming
/// it (and the holder's pid), when another command holds it or it cannot be created.
fn take_out(dir: &Path) -> Result<out_lock::OutLock, ExitCode> {
    out_lock::lock(dir).map_err(|e| {
        eprintln!("error: {:#}", anyhow::Error::from(e));
        ExitCode::from(2)
    })
}

/// Exit code 3 with the error's chain of causes.
fn failure(e: anyhow::Error) -> ExitCode {
    eprintln!("error: {e:#}");
    ExitCode::from(3)
}

/// Prints the verdict of a finished run and turns it into the exit code.
fn finished(result: anyhow::Result<Report>, out: &Path) -> ExitCode {
    match result {
        Ok(report) => {
            verdict::print(&report, out);
            ExitCode::from(report.outcome.exit_code() as u8)
        }
        Err(e) => failure(e),
    }
}

fn run_command(scn: Scenario, args: RunArgs) -> ExitCode {
    let scn = match with_fault_flags(scn, &args) {
        Ok(scn) => scn,
        Err(e) => {
            eprintln!("error: {e} (with the --fault, --random-faults and --restart flags applied)");
            return ExitCode::from(2);
        }
    };
    if let Err(code) = world_credentials(&scn, &args.config) {
        return code;
    }
    if let Err(code) = world_args::priority_allowed(args.control.world_priority) {
        return code;
    }
    let transport = match transport_choice::choose(&scn, args.control.transport) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let out = args
        .out
        .unwrap_or_else(|| outdir::default_for(&scn.name, "run"));
    let _out = match take_out(&out) {
        Ok(lock) => lock,
        Err(code) => return code,
    };
    let namespace = match namespace(args.iox_prefix, args.iox_root) {
        Ok(given) => given.unwrap_or_else(Namespace::unique),
        Err(code) => return code,
    };
    if let Err(e) = namespace.root_is_free() {
        eprintln!("error: {e}");
        return ExitCode::from(2);
    }
    // Leftovers of dead runs (a SIGKILLed supervisor) go before this run starts.
    swarm::ops::cleanup::clean_dead_runs(false, swarm::transport::iox::DEAD_NODE_STALL).log();
    check::print(&scn);
    // Real time: the world's own count beside the report (overruns, tick-start jitter).
    let timing = args.control.rate.map(|_| out.join(run::REALTIME_TIMING));
    let tick_period = match (args.control.rate, args.pace) {
        (Some(rate), _) => Duration::from_secs_f64(1.0 / rate),
        (None, Some(pace)) => Duration::from_secs_f64(scn.dt / pace),
        (None, None) => Duration::ZERO,
    };
    let mut stall = world_stall::StallLimits::defaults(scn.deadline, tick_period);
    if let Some(warn) = args.world_stall_warn {
        stall.warn = warn;
        stall.fail = stall.fail.max(warn);
    }
    if let Some(fail) = args.world_stall_limit {
        stall.fail = fail;
        stall.warn = stall.warn.min(fail);
    }
    let opts = run::RunOptions {
        config: args.config,
        out,
        namespace,
        record_observations: args.record_observations,
        transport,
        wait: args.control.wait,
        measure: timing,
        pin: false,
        realtime: args.control.rate.map(|r| (r, args.control.max_age_us)),
        agent_delays: args.agent_delay,
        bad_agents: args.bad_agent,
        record: !args.no_record,
        live: live_view::options(args.live, args.live_linger),
        pace: args.pace,
        world_priority: args.control.world_priority,
        stall,
    };
    finished(run::run(&scn, &opts), &opts.out)
}

/// The scenario with `run`'s fault-injection and restart flags applied (validated again).
fn with_fault_flags(
    scn: Scenario,
    args: &RunArgs,
) -> Result<Scenario, swarm::config::error::ConfigError> {
    if args.fault.is_empty() && args.random_faults.is_none() && args.restart.is_none() {
        return Ok(scn);
    }
    Scenario::load_edited(&args.config, |cfg| {
        cfg.faults.extend(args.fault.iter().cloned());
        if let Some(random) = &args.random_faults {
            cfg.random_faults = Some(random.clone());
        }
        if let Some(mode) = args.restart {
            let restart = cfg.restart.get_or_insert_with(Default::default);
            restart.policy = mode;
            for robot in &mut restart.robots {
                robot.policy = None;
            }
        }
    })
}

/// Refuses (exit 2) a command that runs the paper's law in-process on a config whose
/// robots run programs of their own.
fn in_process_only(scn: &Scenario, command: &str) -> Result<(), ExitCode> {
    if scn.has_user_agents() {
        eprintln!(
            "error: config {:?} runs agent programs of its own ([agent] or a robot's agent); \
             `{command}` runs the paper's law in-process and cannot run them: use `supervisor run`",
            scn.name
        );
        return Err(ExitCode::from(2));
    }
    Ok(())
}

fn simulate_command(scn: Scenario, args: SimulateArgs) -> ExitCode {
    if let Err(code) = in_process_only(&scn, "simulate") {
        return code;
    }
    let out = args
        .out
        .unwrap_or_else(|| outdir::default_for(&scn.name, "sim"));
    let _out = match take_out(&out) {
        Ok(lock) => lock,
        Err(code) => return code,
    };
    let period = match args.pace {
        Some(pace) => match std::time::Duration::try_from_secs_f64(scn.dt / pace) {
            Ok(period) if pace > 0.0 => Some(period),
            _ => {
                eprintln!("error: --pace {pace}: expected a number above 0");
                return ExitCode::from(2);
            }
        },
        None => None,
    };
    check::print(&scn);
    let live = live_view::options(args.live, args.live_linger);
    let how = simulate::Simulation {
        record: !args.no_record,
        live: live.as_ref(),
        period,
    };
    finished(
        simulate::simulate(&scn, &args.config, &out, &how).map(|(report, _)| report),
        &out,
    )
}

fn check_command(scn: Scenario, args: CheckArgs) -> ExitCode {
    if let Err(code) = world_credentials(&scn, &args.config) {
        return code;
    }
    check::print(&scn);
    if scn.has_user_agents() {
        println!("  no certificate: it concerns the paper's law, and this config's robots run their own programs");
        return ExitCode::SUCCESS;
    }
    check::print_certificate(&scn);
    ExitCode::SUCCESS
}

fn sweep_command(scn: Scenario, args: SweepArgs) -> ExitCode {
    if let Err(code) = in_process_only(&scn, "sweep") {
        return code;
    }
    let gains = match args.gains {
        Some(text) => match sweep::parse_gains(&text, args.log_gains) {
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
        config: args.config,
        starts: args.starts,
        gains,
        seed: args.seed,
        threads: args
            .threads
            .unwrap_or_else(swarm::analysis::sweep::default_threads),
        processes: args.processes,
        namespace: match namespace(args.iox_prefix, args.iox_root) {
            Ok(given) => given,
            Err(code) => return code,
        },
        out: args
            .out
            .unwrap_or_else(|| outdir::default_for(&scn.name, "sweep")),
    };
    let _out = match take_out(&opts.out) {
        Ok(lock) => lock,
        Err(code) => return code,
    };
    match sweep::sweep(&scn, &opts) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => {
            eprintln!("error: the multi-process replay disagreed with the in-process runs");
            ExitCode::from(3)
        }
        Err(e) => failure(e),
    }
}

fn bench_command(args: BenchArgs) -> ExitCode {
    if let Err(code) = world_args::priority_allowed(args.world_priority) {
        return code;
    }
    let opts = bench::BenchOptions {
        agents: args.agents,
        ticks: args.ticks,
        transports: args.transport,
        waits: args.wait,
        out: args
            .out
            .unwrap_or_else(|| outdir::default_for("bench", "run")),
        namespace: match namespace(args.iox_prefix, args.iox_root) {
            Ok(given) => given,
            Err(code) => return code,
        },
        rates: if args.no_realtime {
            Vec::new()
        } else {
            args.rate
        },
        payloads: if args.no_payload {
            Vec::new()
        } else {
            args.payload
        },
        python: args
            .agent
            .contains(&cli::BenchAgent::Python)
            .then_some(args.python_dir),
        world_priority: args.world_priority,
        repeat: args.repeat,
    };
    let _out = match take_out(&opts.out) {
        Ok(lock) => lock,
        Err(code) => return code,
    };
    let most = opts.agents.iter().max().copied().unwrap_or(1) as u64;
    if let Err(e) = swarm::ops::rlimit::raise_open_files(8 * most + 256) {
        eprintln!("warning: {:#}", anyhow::Error::from(e));
    }
    match bench::bench(&opts) {
        Ok(_) => {
            println!("results: {}/bench.json, bench.csv, tick-latency-vs-agents.svg, tick-latency-cdf.svg", opts.out.display());
            ExitCode::SUCCESS
        }
        Err(e) => failure(e),
    }
}
