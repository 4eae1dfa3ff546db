//! Which real-time cases the bench skips: those whose rate the transport cannot come near
//! even in lockstep.
//!
//! A real-time case runs the bench's tick count on an absolute schedule. When the same
//! transport at the same agent count reached only a fraction of that rate in lockstep, with
//! no schedule to keep, every real-time tick overruns: the row can only say "about 100 %
//! missed", and an overloaded case can take far longer than its lockstep twin (UDS with
//! 1,024 agents at 1 kHz once ran at 2 ticks/s, over 15 minutes for 2,000 ticks, where its
//! lockstep case took 40 s). Such a case is skipped, and says so.

use crate::bench::hosts::BenchTransport;
use crate::bench::BenchRow;
use swarm::transport::link::WaitMode;

/// A real-time case is skipped when its transport's lockstep case reached less than this
/// share of the rate.
const SHARE_OF_THE_RATE: f64 = 0.25;

/// The lockstep ticks/s that rules out a real-time case at `rate_hz`, if the newest
/// lockstep row of `transport` with event waits at `agents` agents in `rows` is below
/// [`SHARE_OF_THE_RATE`] of it; `None` (run the case) otherwise, or without such a row.
pub(crate) fn too_slow_for(
    rows: &[BenchRow],
    transport: BenchTransport,
    agents: usize,
    rate_hz: f64,
) -> Option<f64> {
    let lockstep = rows.iter().rev().find(|r| {
        r.transport == transport
            && r.agents == agents
            && r.wait == WaitMode::Event
            && r.rate_hz == 0.0
            && r.payload_entries == 0
            && !r.recorded
            && r.agent == "built-in"
    })?;
    (lockstep.ticks_per_second < SHARE_OF_THE_RATE * rate_hz).then_some(lockstep.ticks_per_second)
}
