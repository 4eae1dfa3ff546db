//! `supervisor bench`: the real world → agent → world control loop through real processes,
//! over iceoryx2 and over Unix datagram sockets in the same run, from 1 to 256 agents.

use std::path::Path;

use anyhow::Result;
use swarm::config::model::Scenario;
use swarm::run::report::write_json;
use swarm::transport::link::WaitMode;

use crate::bench::case::{case, derived};
use crate::bench::hosts::{self, BenchTransport};
use crate::bench::output;
use crate::bench::workload::workload;
use crate::bench::{name, BenchOptions, BenchRow, Machine};

/// Runs every case, writes bench.json, bench.csv and the plots, prints the table.
///
/// A peer runtime's case that fails (a peer that cannot connect its processes at some size)
/// is named in [`FAILED_CASES`] and in the peer table, and the bench goes on; it ends with
/// an error naming them once every row is written. Any other
/// failure, or SIGINT or SIGTERM, ends the bench after the running case (which is not
/// counted): the rows measured before it are written all the same, and the error says so.
pub fn bench(opts: &BenchOptions) -> Result<Vec<BenchRow>> {
    crate::bench::stop::watch();
    let machine = Machine::read();
    std::fs::create_dir_all(opts.out.join("configs"))?;
    let mut rows = Vec::new();
    let mut failed = Vec::new();
    let mut not_run = Vec::new();
    let measured = measure(opts, &machine, &mut rows, &mut failed, &mut not_run);
    let failures = opts.out.join(FAILED_CASES);
    if failed.is_empty() {
        let _ = std::fs::remove_file(&failures);
    } else {
        std::fs::write(&failures, failed.join("\n") + "\n")?;
    }
    let notes: Vec<String> = opts
        .unavailable
        .iter()
        .chain(&not_run)
        .chain(&failed)
        .cloned()
        .collect();
    if let Err(e) = measured {
        if rows.is_empty() {
            return Err(e.context("no case finished"));
        }
        publish(opts, &machine, &mut rows, &notes)?;
        let done = format!(
            "{} case{} measured, written to {}",
            rows.len(),
            if rows.len() == 1 { "" } else { "s" },
            opts.out.join("bench.json").display()
        );
        return Err(e.context(done));
    }
    publish(opts, &machine, &mut rows, &notes)?;
    if !failed.is_empty() {
        anyhow::bail!(
            "{} peer case{} failed (named in {}); the {} measured rows are written to {}",
            failed.len(),
            if failed.len() == 1 { "" } else { "s" },
            failures.display(),
            rows.len(),
            opts.out.join("bench.json").display()
        );
    }
    Ok(rows)
}

/// The file in the bench's directory that names each peer case that failed, with why (one
/// line each); absent when none did.
pub const FAILED_CASES: &str = "failed-cases.txt";

/// Every case the options ask for, in order, appended to `rows`; a peer case that failed is
/// named in `failed`, one the bench does not run at its size in `not_run` (once).
fn measure(
    opts: &BenchOptions,
    machine: &Machine,
    rows: &mut Vec<BenchRow>,
    failed: &mut Vec<String>,
    not_run: &mut Vec<String>,
) -> Result<()> {
    let rounds = opts.repeat.max(1);
    for round in 0..rounds {
        if rounds > 1 {
            eprintln!("round {} of {rounds}", round + 1);
        }
        // Each round's cases get a directory of their own.
        let mut this = opts.clone();
        if rounds > 1 {
            this.out = opts.out.join(format!("round{}", round + 1));
        }
        let first = rows.len();
        let configs = opts.out.join("configs");
        let done = scaling_round(&this, &configs, machine, rows, (failed, not_run));
        // Numbered before the error goes up: an interrupted round's finished cases are
        // written too, under their own round.
        rows[first..].iter_mut().for_each(|r| r.repeat = round);
        done?;
    }
    crate::bench::payload::payload_sweep(opts, machine, rows)?;
    crate::bench::python::cases(opts, machine, rows)?;
    crate::bench::record::recording_cost(opts, machine, rows)
}

/// Writes bench.json, bench.csv and the plots of `rows` and prints their table, with `notes`
/// (peers this build lacks, peer cases that failed) under the peer table.
fn publish(
    opts: &BenchOptions,
    machine: &Machine,
    rows: &mut [BenchRow],
    notes: &[String],
) -> Result<()> {
    crate::bench::floor::fractions(rows);
    write_json(&opts.out.join("bench.json"), &rows)?;
    output::write_csv(&opts.out.join("bench.csv"), rows)?;
    output::plots(&opts.out, rows)?;
    output::print_table(rows, machine);
    crate::bench::medians::print(rows);
    crate::bench::peers::print(rows, notes);
    Ok(())
}

/// One round of the scaling cases (every agent count, transport and wait mode, lockstep
/// and the real-time rates), appended to `rows`; a failed peer case is added to `failed`
/// instead, and a peer at a size it cannot run ([`crate::bench::sizes`]) to `not_run`.
/// Their configs go to `configs`, the same for every round: the cases after the rounds
/// (the recording's cost) read them there.
fn scaling_round(
    opts: &BenchOptions,
    configs: &Path,
    machine: &Machine,
    rows: &mut Vec<BenchRow>,
    (failed, not_run): (&mut Vec<String>, &mut Vec<String>),
) -> Result<()> {
    for &n in &opts.agents {
        let config = configs.join(format!("ring-{n}.toml"));
        std::fs::write(&config, workload(n, opts.ticks))?;
        let local = Scenario::load(&config)?;
        for &transport in &opts.transports {
            if transport == BenchTransport::Limit {
                eprintln!("  limit (the floor) with {n} agents, {} ticks…", opts.ticks);
                let namespace = derived(opts, rows.len());
                rows.push(crate::bench::floor::case(
                    n, opts.ticks, &namespace, machine,
                )?);
                continue;
            }
            if let Some(why) = crate::bench::sizes::cannot_run(transport, n, machine.cores) {
                let note = format!("{} with {n} agents: {why}", transport.label());
                eprintln!("  skip {note}");
                if !not_run.contains(&note) {
                    not_run.push(note);
                }
                continue;
            }
            let (scn, config) = match transport {
                BenchTransport::Zenoh => hosts::split(&config, &local)?,
                _ => (local.clone(), config.clone()),
            };
            for &wait in &opts.waits {
                if wait != WaitMode::Event
                    && (transport == BenchTransport::Zenoh
                        || crate::bench::peers::is_peer(transport))
                {
                    // The far host's agents block; the peers are measured as their users
                    // run them, blocking in their own receive.
                    continue;
                }
                if wait != WaitMode::Event && n + 1 > machine.cores {
                    eprintln!(
                        "  skip {} with {n} agents: spinning needs a core per process ({} cores)",
                        name(transport, wait),
                        machine.cores
                    );
                    continue;
                }
                eprintln!(
                    "  {} with {n} agents, {} ticks…",
                    name(transport, wait),
                    opts.ticks
                );
                let namespace = derived(opts, rows.len());
                let measured = case(
                    &scn,
                    &config,
                    n,
                    (transport, wait, None, false),
                    namespace,
                    opts,
                    machine,
                );
                match measured {
                    Ok(row) => rows.push(row),
                    Err(e)
                        if crate::bench::peers::is_peer(transport)
                            && !e.is::<crate::bench::stop::Interrupted>() =>
                    {
                        // One line per case: the error's own lines (a log's tail) joined.
                        let error: Vec<String> =
                            format!("{e:#}").lines().map(str::to_string).collect();
                        let why = format!(
                            "{} with {n} agents failed ({}): {}",
                            transport.label(),
                            opts.out.display(),
                            error.join(" / ")
                        );
                        eprintln!("  {why}");
                        failed.push(why);
                    }
                    Err(e) => return Err(e),
                }
            }
            for &rate in &opts.rates {
                if crate::bench::peers::is_peer(transport) {
                    continue; // the peer table compares lockstep
                }
                let label = name(transport, WaitMode::Event);
                if let Some(reached) =
                    crate::bench::overload::too_slow_for(rows, transport, n, rate)
                {
                    eprintln!("  skip {label} real-time at {rate} Hz with {n} agents: lockstep reached {reached:.0} ticks/s, every tick would overrun");
                    continue;
                }
                eprintln!(
                    "  {label} real-time at {rate} Hz with {n} agents, {} ticks…",
                    opts.ticks
                );
                let namespace = derived(opts, rows.len());
                rows.push(case(
                    &scn,
                    &config,
                    n,
                    (transport, WaitMode::Event, Some(rate), false),
                    namespace,
                    opts,
                    machine,
                )?);
            }
        }
    }
    Ok(())
}
