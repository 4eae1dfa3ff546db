//! What recording costs: at 64 agents, the lockstep iceoryx2 case run again with run.mcap
//! written, beside the row without (same run), so the table shows the recording's share.

use anyhow::Result;
use swarm::config::model::Scenario;
use swarm::transport::link::WaitMode;

use crate::bench::{case, derived, BenchOptions, BenchRow, Machine};
use crate::bench_hosts::BenchTransport;

/// The recording's cost: at 64 agents (when the run has them), the lockstep iceoryx2 case
/// again with run.mcap written, next to the row without.
pub fn recording_cost(
    opts: &BenchOptions,
    machine: &Machine,
    rows: &mut Vec<BenchRow>,
) -> Result<()> {
    if !opts.agents.contains(&RECORDING_COST_AGENTS)
        || !opts.transports.contains(&BenchTransport::Iceoryx2)
    {
        return Ok(());
    }
    let n = RECORDING_COST_AGENTS;
    let config = opts.out.join("configs").join(format!("ring-{n}.toml"));
    let scn = Scenario::load(&config)?;
    eprintln!(
        "  iceoryx2-event with {n} agents and run.mcap recorded, {} ticks…",
        opts.ticks
    );
    let namespace = derived(opts, rows.len());
    let row = case(
        &scn,
        &config,
        n,
        (BenchTransport::Iceoryx2, WaitMode::Event, None, true),
        namespace,
        opts,
        machine,
    )?;
    rows.push(row);
    Ok(())
}

/// The agent count at which the recording's cost is measured.
pub const RECORDING_COST_AGENTS: usize = 64;
