//! The payload sweep of `supervisor bench`: one agent, observations of growing size, over
//! each local transport, to show what the size of a message costs.

use anyhow::Result;
use swarm::config::model::Scenario;
use swarm::transport::link::WaitMode;

use crate::bench::case::{case, derived};
use crate::bench::hosts::BenchTransport;
use crate::bench::workload::payload_workload;
use crate::bench::{name, BenchOptions, BenchRow, Machine};

/// Lockstep with one agent and observations of each payload size, both transports, spinning
/// (pinned) where two cores are free, else blocking.
pub(crate) fn payload_sweep(
    opts: &BenchOptions,
    machine: &Machine,
    rows: &mut Vec<BenchRow>,
) -> Result<()> {
    let wait = if machine.cores >= 2 {
        WaitMode::Spin
    } else {
        WaitMode::Event
    };
    for &k in &opts.payloads {
        let config = opts.out.join("configs").join(format!("payload-{k}.toml"));
        std::fs::write(&config, payload_workload(k, opts.ticks))?;
        let scn = Scenario::load(&config)?;
        for &transport in opts
            .transports
            .iter()
            .filter(|&&t| !matches!(t, BenchTransport::Zenoh | BenchTransport::Limit))
        {
            eprintln!(
                "  {} payload {k} entries, {} ticks…",
                name(transport, wait),
                opts.ticks
            );
            let namespace = derived(opts, rows.len());
            let mut row = case(
                &scn,
                &config,
                1,
                (transport, wait, None, false),
                namespace,
                opts,
                machine,
            )?;
            row.payload_entries = k;
            row.payload_bytes = std::mem::size_of::<swarm::wire::messages::ObservationHeader>()
                + k * std::mem::size_of::<swarm::wire::messages::Neighbour>();
            rows.push(row);
        }
    }
    Ok(())
}
