//! Naming a slow controller: a robot whose controller took far longer on average than the
//! rest of the swarm's, from observation received to command sent as its agent stamped
//! them (the world's `answer-times.json`). A slow
//! controller still answers, so hang detection never names it; it shows as deadline misses
//! or, in real time, stale commands, and this says which robot to look at.

use std::path::Path;

use serde::Deserialize;
use swarm::config::model::Scenario;
use swarm::run::report::SlowAgent;

/// A robot is slow when its mean answer time is at least this many times the median of the
/// robots' means...
pub const FACTOR: f64 = 10.0;
/// ...and at least this long (µs): below a millisecond a controller keeps up with any
/// deadline this runtime uses, however it compares with the others.
pub const FLOOR_US: f64 = 1000.0;

/// One robot's answers as the world wrote them ([`crate::run::world_args::ANSWER_TIMES`]).
#[derive(Debug, Clone, Copy, Deserialize)]
struct AnswerTime {
    answers: u64,
    total_ns: u64,
}

/// The slow robots of the run whose world wrote `path`; none if it wrote nothing.
pub fn read(scn: &Scenario, path: &Path) -> Vec<SlowAgent> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Vec::new();
    };
    let Ok(times) = serde_json::from_str::<Vec<AnswerTime>>(&text) else {
        return Vec::new();
    };
    let means: Vec<Option<f64>> = times
        .iter()
        .map(|t| (t.answers > 0).then(|| t.total_ns as f64 / t.answers as f64 / 1e3))
        .collect();
    slow(scn, &means)
}

/// The robots (in robot order) whose mean answer time in `means_us` (`None`: never
/// answered) is slow against the median of the others'.
fn slow(scn: &Scenario, means_us: &[Option<f64>]) -> Vec<SlowAgent> {
    let mut known: Vec<f64> = means_us.iter().flatten().copied().collect();
    if known.len() < 2 {
        return Vec::new();
    }
    known.sort_by(f64::total_cmp);
    let median = known[known.len() / 2];
    scn.robots
        .iter()
        .zip(means_us)
        .filter_map(|(robot, mean)| {
            let mean = (*mean)?;
            (mean >= FLOOR_US && mean >= FACTOR * median).then_some(SlowAgent {
                id: robot.id,
                mean_answer_us: mean,
                swarm_median_us: median,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fig2() -> Scenario {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper-fig2-d-large.toml");
        Scenario::load(&path).unwrap()
    }

    #[test]
    fn a_robot_ten_times_slower_than_the_median_and_over_a_millisecond_is_named() {
        let scn = fig2();
        let slow_ones = slow(&scn, &[Some(20_000.0), Some(80.0), Some(95.0), Some(70.0)]);
        assert_eq!(slow_ones.len(), 1);
        assert_eq!(slow_ones[0].id, 1);
        assert_eq!(slow_ones[0].swarm_median_us, 95.0);
        // Slower than the rest but quick in absolute terms: not named.
        assert!(slow(&scn, &[Some(900.0), Some(8.0), Some(9.0), Some(7.0)]).is_empty());
        // All alike: none.
        assert!(slow(&scn, &[Some(5e3), Some(5e3), Some(6e3), None]).is_empty());
    }
}
