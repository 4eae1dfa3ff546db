//! `supervisor bench`: the bench's flags made into [`BenchOptions`], then the bench and
//! where it wrote its results.

use std::process::ExitCode;

use crate::bench::{peers, plan, BenchOptions};
use crate::cli::{self, BenchArgs};
use crate::output::{failure, namespace, outdir, take_out};
use crate::run::world_args;

/// Runs the bench the flags ask for.
pub fn command(args: BenchArgs) -> ExitCode {
    if let Err(code) = world_args::priority_allowed(args.world_priority) {
        return code;
    }
    let peers = args.transport.iter().any(|&t| peers::is_peer(t));
    let (transports, unavailable) = peers::available(&args.transport);
    for note in &unavailable {
        eprintln!("not measured: {note}");
    }
    if transports.is_empty() {
        eprintln!("error: none of the transports asked for can be measured by this build");
        return ExitCode::from(2);
    }
    let opts = BenchOptions {
        agents: args.agents,
        ticks: args.ticks,
        transports,
        unavailable,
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
        repeat: args
            .repeat
            .unwrap_or(if peers { peers::PEER_ROUNDS } else { 1 }),
    };
    let _out = match take_out(&opts.out) {
        Ok(lock) => lock,
        Err(code) => return code,
    };
    let most = opts.agents.iter().max().copied().unwrap_or(1) as u64;
    if let Err(e) = swarm::ops::rlimit::raise_open_files(8 * most + 256, 8 * most + 256) {
        eprintln!("warning: {:#}", anyhow::Error::from(e));
    }
    match plan::bench(&opts) {
        Ok(_) => {
            println!("results: {}/bench.json, bench.csv, tick-latency-vs-agents.svg, tick-latency-cdf.svg", opts.out.display());
            ExitCode::SUCCESS
        }
        Err(e) => failure(e),
    }
}
