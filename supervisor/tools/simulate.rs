//! `supervisor simulate`: the same run in one process, writing the same files as `run`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Result;
use swarm::config::model::Scenario;
use swarm::run::recorder::{Recorder, RunFacts};
use swarm::run::report::Report;
use swarm::run::sim::InProcess;

/// Simulates `scn` in-process into `out` (with `run.mcap` when `record`).
pub fn simulate(
    scn: &Scenario,
    config: &Path,
    out: &Path,
    record: bool,
) -> Result<(Report, PathBuf)> {
    let started = Instant::now();
    let mut recorder = Recorder::create(scn, config, out)?;
    if record {
        recorder = recorder.with_mcap()?;
    }
    let mut swarm = InProcess::new(scn);
    let outcome = loop {
        let (tick, record) = swarm.step();
        if let Some(outcome) = recorder.tick(tick, record)? {
            break outcome;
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
    Ok((report, out.to_path_buf()))
}
