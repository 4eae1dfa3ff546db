//! What the world measures of its control loop, for `supervisor bench`: latency histograms
//! from the shared monotonic clock, written as JSON when the world stops.

use std::path::Path;

use anyhow::Result;
use hdrhistogram::Histogram;
use serde::Serialize;

/// Quantiles of one latency, in microseconds.
#[derive(Debug, Serialize)]
pub struct Quantiles {
    samples: u64,
    min: f64,
    p50: f64,
    p90: f64,
    p99: f64,
    p999: f64,
    max: f64,
}

/// Histograms of the tick, the two hops and the agents' compute time, plus counters.
pub struct Measurements {
    tick: Histogram<u64>,
    to_agent: Histogram<u64>,
    compute: Histogram<u64>,
    to_world: Histogram<u64>,
    jitter: Histogram<u64>,
    /// Ticks run.
    pub ticks: u64,
    /// Commands that missed their deadline or were stale.
    pub misses: u64,
    /// Commands received.
    pub commands: u64,
    /// Real-time ticks that started more than a period late.
    pub overruns: u64,
    /// Robots of the run (for the miss fraction).
    pub robots: u64,
    /// Nanoseconds from process start to every agent connected.
    pub connect_ns: u64,
    /// `clock::now_ns` when every agent was connected.
    pub connected_at_ns: u64,
    /// Nanoseconds from the first tick to the last.
    pub run_ns: u64,
    /// Per robot index: how long its controller took, by the agent's own stamps.
    answers: Vec<AnswerTime>,
}

/// One robot's controller time: from the observation received to the command sent, as its
/// agent stamped them on the shared monotonic clock ([`swarm::ops::clock::now_ns`]). The
/// world's own receive times cannot tell robots apart: on the countdown wake it takes every
/// command of a tick at once, after the last. An agent that stamps nothing counts as 0.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct AnswerTime {
    /// Commands taken.
    pub answers: u64,
    /// Nanoseconds from observation received to command sent, summed.
    pub total_ns: u64,
}

fn histogram() -> Histogram<u64> {
    Histogram::new_with_bounds(1, 60_000_000_000, 3).expect("valid histogram bounds")
}

impl Default for Measurements {
    fn default() -> Self {
        Self {
            tick: histogram(),
            to_agent: histogram(),
            compute: histogram(),
            to_world: histogram(),
            jitter: histogram(),
            ticks: 0,
            misses: 0,
            commands: 0,
            overruns: 0,
            robots: 0,
            connect_ns: 0,
            connected_at_ns: 0,
            run_ns: 0,
            answers: Vec::new(),
        }
    }
}

fn quantiles(h: &Histogram<u64>) -> Quantiles {
    let us = |v: u64| v as f64 / 1000.0;
    Quantiles {
        samples: h.len(),
        min: us(h.min()),
        p50: us(h.value_at_quantile(0.5)),
        p90: us(h.value_at_quantile(0.9)),
        p99: us(h.value_at_quantile(0.99)),
        p999: us(h.value_at_quantile(0.999)),
        max: us(h.max()),
    }
}

/// The distribution at 200 quantiles, denser in the tail.
fn cdf(h: &Histogram<u64>) -> Vec<(f64, f64)> {
    if h.is_empty() {
        return Vec::new();
    }
    (0..200)
        .map(|k| {
            let q = 1.0 - 10f64.powf(-4.0 * k as f64 / 199.0);
            (h.value_at_quantile(q) as f64 / 1000.0, q)
        })
        .collect()
}

impl Measurements {
    /// Records how late a real-time tick started against its schedule.
    pub fn jitter(&mut self, ns: u64) {
        let _ = self.jitter.record(ns.max(1));
    }

    /// Records one tick's duration.
    pub fn tick(&mut self, ns: u64) {
        self.ticks += 1;
        let _ = self.tick.record(ns.max(1));
    }

    /// Records one command's path: observation sent, received by the agent, command sent,
    /// command received by the world.
    pub fn command(
        &mut self,
        robot: usize,
        observation_sent: u64,
        observation_received: u64,
        command_sent: u64,
        command_received: u64,
    ) {
        self.commands += 1;
        if self.answers.len() <= robot {
            self.answers.resize(robot + 1, AnswerTime::default());
        }
        let answer = &mut self.answers[robot];
        answer.answers += 1;
        answer.total_ns += command_sent.saturating_sub(observation_received);
        let _ = self
            .to_agent
            .record(observation_received.saturating_sub(observation_sent).max(1));
        let _ = self
            .compute
            .record(command_sent.saturating_sub(observation_received).max(1));
        let _ = self
            .to_world
            .record(command_received.saturating_sub(command_sent).max(1));
    }

    /// Writes each robot's [`AnswerTime`], in robot order, as a JSON array (the supervisor
    /// names a robot whose controller answers far slower than the others').
    pub fn write_answer_times(&self, path: &Path, robots: usize) -> Result<()> {
        let mut answers = self.answers.clone();
        answers.resize(robots.max(answers.len()), AnswerTime::default());
        let text = serde_json::to_string(&answers)?;
        std::fs::write(path, text).map_err(|e| anyhow::anyhow!("write {}: {e}", path.display()))
    }

    /// Writes the JSON summary.
    pub fn write(&self, path: &Path) -> Result<()> {
        #[derive(Serialize)]
        struct Out {
            ticks: u64,
            commands: u64,
            misses: u64,
            connect_ms: f64,
            connected_at_ns: u64,
            run_s: f64,
            ticks_per_second: f64,
            tick_us: Quantiles,
            to_agent_us: Quantiles,
            compute_us: Quantiles,
            to_world_us: Quantiles,
            /// Real-time mode: how late ticks started (empty in lockstep).
            jitter_us: Quantiles,
            /// Real-time ticks that started more than a period late.
            overruns: u64,
            /// Commands missed or stale (a late tick counts for every robot), over expected.
            miss_fraction: f64,
            /// (latency µs, fraction of ticks at or below it), for a CDF plot.
            tick_cdf: Vec<(f64, f64)>,
        }
        let run_s = self.run_ns as f64 / 1e9;
        let out = Out {
            ticks: self.ticks,
            commands: self.commands,
            misses: self.misses,
            connect_ms: self.connect_ns as f64 / 1e6,
            connected_at_ns: self.connected_at_ns,
            run_s,
            ticks_per_second: if run_s > 0.0 {
                self.ticks as f64 / run_s
            } else {
                0.0
            },
            tick_us: quantiles(&self.tick),
            to_agent_us: quantiles(&self.to_agent),
            compute_us: quantiles(&self.compute),
            to_world_us: quantiles(&self.to_world),
            jitter_us: quantiles(&self.jitter),
            overruns: self.overruns,
            miss_fraction: self.misses as f64 / (self.ticks * self.robots).max(1) as f64,
            tick_cdf: cdf(&self.tick),
        };
        swarm::run::report::write_json(path, &out)?;
        Ok(())
    }
}
