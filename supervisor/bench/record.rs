//! What recording costs: the lockstep iceoryx2 case run again with run.mcap written, beside
//! the row without (same run), so the table shows the recording's share. At 64 agents, and
//! at the run's largest agent count above that: drawing every robot's scene grows with the
//! swarm, and a cost that is small at 64 robots was most of the supervisor's time at 1,024
//! (BENCHMARKS.md, "Recording cost"; commit 93df4b8), which no row showed.

use anyhow::Result;
use swarm::config::model::Scenario;
use swarm::transport::link::WaitMode;

use crate::bench::case::{case, derived};
use crate::bench::hosts::BenchTransport;
use crate::bench::{BenchOptions, BenchRow, Machine};

/// The recording's cost at each of [`recorded_counts`], the lockstep iceoryx2 case again
/// with run.mcap written, next to the row without.
pub fn recording_cost(
    opts: &BenchOptions,
    machine: &Machine,
    rows: &mut Vec<BenchRow>,
) -> Result<()> {
    if !opts.transports.contains(&BenchTransport::Iceoryx2) {
        return Ok(());
    }
    for n in recorded_counts(&opts.agents) {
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
    }
    Ok(())
}

/// The agent counts of `agents` whose recording cost is measured: 64 if the run has it, and
/// the largest count if it is above 64.
pub fn recorded_counts(agents: &[usize]) -> Vec<usize> {
    let mut counts = Vec::new();
    if agents.contains(&RECORDING_COST_AGENTS) {
        counts.push(RECORDING_COST_AGENTS);
    }
    match agents.iter().max() {
        Some(&most) if most > RECORDING_COST_AGENTS => counts.push(most),
        _ => {}
    }
    counts
}

/// The agent count at which the recording's cost is always measured (when the run has it).
pub const RECORDING_COST_AGENTS: usize = 64;

#[cfg(test)]
mod tests {
    use super::recorded_counts;

    #[test]
    fn the_recording_is_measured_at_64_and_at_the_largest_count_above() {
        assert_eq!(recorded_counts(&[1, 4, 16, 64, 256]), [64, 256]);
        assert_eq!(recorded_counts(&[1024]), [1024]);
        assert_eq!(recorded_counts(&[64]), [64]);
        assert_eq!(recorded_counts(&[4, 16]), Vec::<usize>::new());
        assert_eq!(recorded_counts(&[]), Vec::<usize>::new());
    }
}
