//! How many states the supervisor takes in one pass before it looks at its agents again
//! (hang checks, restarts, dead-node clean-ups). A pass is bounded in states and in time: a
//! world that publishes as fast as the supervisor reads (robots absent, nothing to wait
//! for), or states that take long to record (a large swarm), would otherwise keep one pass
//! busy for the rest of the run, and no restart or hang check would ever run (seen under
//! load, and in every 1,024-robot run before the scene was written as text).

use std::time::{Duration, Instant};

/// Most states taken in one pass.
pub const STATE_BATCH: usize = 256;

/// The bound of one pass: started at a time, counting the states taken.
#[derive(Debug, Clone, Copy)]
pub struct StateBatch {
    until: Instant,
    taken: usize,
}

impl StateBatch {
    /// A pass started `now` that may last `period` (the health check's).
    pub fn start(now: Instant, period: Duration) -> Self {
        Self {
            until: now + period,
            taken: 0,
        }
    }

    /// Whether the pass may take another state at `now`: always the first one, then while
    /// fewer than [`STATE_BATCH`] were taken and the period has not passed.
    pub fn more(&self, now: Instant) -> bool {
        self.taken == 0 || (self.taken < STATE_BATCH && now < self.until)
    }

    /// Counts one state taken.
    pub fn took(&mut self) {
        self.taken += 1;
    }

    /// States taken so far.
    pub fn taken(&self) -> usize {
        self.taken
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PERIOD: Duration = Duration::from_millis(5);

    #[test]
    fn a_pass_takes_the_first_state_even_after_its_period() {
        let t0 = Instant::now();
        let batch = StateBatch::start(t0, PERIOD);
        assert!(
            batch.more(t0 + PERIOD * 100),
            "a slow pass still takes one state"
        );
    }

    #[test]
    fn a_pass_ends_when_its_period_has_passed() {
        let t0 = Instant::now();
        let mut batch = StateBatch::start(t0, PERIOD);
        batch.took();
        assert!(batch.more(t0 + PERIOD / 2));
        assert!(
            !batch.more(t0 + PERIOD),
            "slow states end the pass after the period"
        );
        assert_eq!(batch.taken(), 1);
    }

    #[test]
    fn a_pass_ends_after_the_batch_of_states_however_fast() {
        let t0 = Instant::now();
        let mut batch = StateBatch::start(t0, PERIOD);
        for _ in 0..STATE_BATCH {
            assert!(batch.more(t0));
            batch.took();
        }
        assert!(
            !batch.more(t0),
            "fast states end the pass after {STATE_BATCH}"
        );
    }
}
