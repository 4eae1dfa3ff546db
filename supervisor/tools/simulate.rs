//! `supervisor simulate`: the same run in one process, writing the same files as `run`,
//! optionally paced to real time and served live.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::Result;
use swarm::config::model::Scenario;
use swarm::run::live::LiveOptions;
use swarm::run::recorder::{Recorder, RunFacts};
use swarm::run::report::Report;
use swarm::run::sim::InProcess;

/// How a simulation is recorded and shown.
pub struct Simulation<'a> {
    /// Write `run.mcap`.
    pub record: bool,
    /// Serve the live view (needs the recording).
    pub live: Option<&'a LiveOptions>,
    /// Start tick k no earlier than k periods after the first (`--pace`).
    pub period: Option<Duration>,
}

/// Simulates `scn` in-process into `out`.
pub fn simulate(
    scn: &Scenario,
    config: &Path,
    out: &Path,
    how: &Simulation,
) -> Result<(Report, PathBuf)> {
    let started = Instant::now();
    let mut recorder = Recorder::create(scn, config, out)?;
    if how.record {
        recorder = recorder.with_mcap()?;
    }
    let mut live = None;
    if let Some(opts) = how.live {
        let (with_live, server) = crate::run::live_view::start(opts, recorder)?;
        recorder = with_live;
        live = Some(server);
    }
    let mut swarm = InProcess::new(scn);
    let outcome = loop {
        let (tick, record) = swarm.step();
        if let Some(outcome) = recorder.tick(tick, record)? {
            break outcome;
        }
        if let Some(period) = how.period {
            let due = started + period.saturating_mul(u32::try_from(tick + 1).unwrap_or(u32::MAX));
            std::thread::sleep(due.saturating_duration_since(Instant::now()));
        }
    };
    let facts = RunFacts {
        mode: "simulate",
        wall: started.elapsed(),
        saturated: swarm.saturated(),
        rejected: swarm.rejected(),
        impairments: swarm.impairment_counts(),
        restarts: vec![0; scn.robots.len()],
        ..RunFacts::default()
    };
    let report = recorder.finish(outcome, facts)?;
    if let Some(opts) = how.live {
        crate::run::live_view::close(live, opts, &report.outcome);
    }
    Ok((report, out.to_path_buf()))
}
