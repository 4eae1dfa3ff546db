//! `supervisor run CONFIG`: the flags of a run (faults, restarts, transport, real time,
//! stall limits) checked and made into [`RunOptions`], then the run and its verdict.

use std::process::ExitCode;
use std::time::Duration;

use swarm::config::model::Scenario;
use swarm::transport::namespace::Namespace;

use crate::cli::RunArgs;
use crate::commands::world_credentials;
use crate::output::{finished, namespace, outdir, take_out};
use crate::run::{self, transport_choice, world_args, world_stall, RunOptions};
use crate::tools::check;

/// Runs `scn` as the flags ask and turns its verdict into the exit code.
pub fn command(scn: Scenario, args: RunArgs) -> ExitCode {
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
    let timing = args
        .control
        .rate
        .map(|_| out.join(run::launch::REALTIME_TIMING));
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
    let opts = RunOptions {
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
        live: crate::run::live_view::options(args.live.live, args.live.live_linger),
        pace: args.pace,
        world_priority: args.control.world_priority,
        stall,
    };
    finished(run::launch::run(&scn, &opts), &opts.out)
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
