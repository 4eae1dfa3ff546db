//! The world's command line for a run: its config, namespace, transport and the run's
//! options, and where it writes what it refused.

use swarm::agent::enum_name;

use crate::run::RunOptions;

/// The world's tally of refused input, in the run directory (read into the report).
pub const REFUSED_INPUT: &str = "refused-input.json";
/// How long each robot's answers took, as the world timed them, in the run directory (read
/// to name slow controllers: [`crate::run::slow_agents`]).
pub const ANSWER_TIMES: &str = "answer-times.json";
/// What the config's `[impairments]` did, counted after each tick by the world, in the run
/// directory (read into the report at its last judged tick).
pub const IMPAIRMENTS: &str = "impairments.csv";

/// Refuses a `--world-priority` this machine would not grant, before anything starts (the
/// world would otherwise fail only once every agent has connected): exit code 2.
pub fn priority_allowed(priority: Option<u8>) -> Result<(), std::process::ExitCode> {
    match priority.map(swarm::ops::fifo_priority::probe) {
        Some(Err(e)) => {
            eprintln!("error: --world-priority: {e}");
            Err(std::process::ExitCode::from(2))
        }
        _ => Ok(()),
    }
}

/// The world's command line.
pub fn world_args(opts: &RunOptions) -> Vec<String> {
    let config = std::fs::canonicalize(&opts.config).unwrap_or_else(|_| opts.config.clone());
    let mut args = vec!["--config".to_string(), config.display().to_string()];
    args.extend(opts.namespace.to_args());
    args.extend([
        "--transport".into(),
        enum_name(opts.transport),
        "--wait".into(),
        enum_name(opts.wait),
    ]);
    if let Some(path) = &opts.measure {
        args.push("--measure".into());
        args.push(path.display().to_string());
    }
    if let Some(pace) = opts.pace {
        args.extend(["--pace".into(), format!("{pace:?}")]);
    }
    if let Some(priority) = opts.world_priority {
        args.extend(["--fifo-priority".into(), priority.to_string()]);
    }
    args.push("--answer-times".into());
    args.push(opts.out.join(ANSWER_TIMES).display().to_string());
    args.push("--impairments".into());
    args.push(opts.out.join(IMPAIRMENTS).display().to_string());
    args.push("--refused-input".into());
    args.push(opts.out.join(REFUSED_INPUT).display().to_string());
    if let Some((rate, max_age)) = opts.realtime {
        args.extend(["--rate".into(), format!("{rate:?}")]);
        if let Some(us) = max_age {
            args.extend(["--max-age-us".into(), format!("{us:?}")]);
        }
    }
    args
}
