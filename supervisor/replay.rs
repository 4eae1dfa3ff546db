//! `supervisor replay RUN.mcap`: a run rebuilt from its recording. The states go through
//! the same recorder and judge as in the run, so `trajectory.csv` comes out byte-identical,
//! `trajectory.svg`, `report.json` and `report.html` are drawn again, and the verdict is judged again from
//! the states and compared with the one the run recorded.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use swarm::config::model::Scenario;
use swarm::run::mcap::read_recording;
use swarm::run::recorder::{Recorder, RunFacts};
use swarm::run::report::Report;
use swarm::run::verdict::Outcome;
use swarm::wire::messages::{STATUS_REJECTED, STATUS_SATURATED};

/// What a replay found.
pub struct Replayed {
    /// The rebuilt report (verdict judged again, where the states decide it).
    pub report: Report,
    /// The verdict the run recorded.
    pub recorded: Option<Outcome>,
    /// Whether the verdict came from the states (else: the recorded one, for a run that
    /// ended for a reason the states do not show, such as a dead process).
    pub judged: bool,
}

/// Rebuilds `recording`'s run into `out`.
pub fn replay(recording: &Path, out: &Path) -> Result<Replayed> {
    let rec = read_recording(recording)?;
    std::fs::create_dir_all(out).with_context(|| format!("create {}", out.display()))?;
    let config = out.join(format!("{}.toml", rec.name));
    std::fs::write(&config, &rec.config_text)
        .with_context(|| format!("write {}", config.display()))?;
    let scn = Scenario::from_recording(&config, &rec.config_text)?;
    let mut recorder = Recorder::create(&scn, &config, out)?;
    let (mut saturated, mut rejected) = (0, 0);
    let mut judged = None;
    for (tick, robots) in &rec.states {
        saturated += robots
            .iter()
            .filter(|r| r.status == STATUS_SATURATED)
            .count() as u64;
        rejected += robots
            .iter()
            .filter(|r| r.status == STATUS_REJECTED)
            .count() as u64;
        if let Some(outcome) = recorder.tick(*tick, robots)? {
            judged = Some(outcome);
            break;
        }
    }
    let outcome = match (judged.clone(), &rec.outcome) {
        (Some(outcome), _) => outcome,
        (None, Some(recorded)) => recorded.clone(),
        (None, None) => bail!(
            "{}: the states give no verdict and the recording has none (was it cut short?)",
            recording.display()
        ),
    };
    let facts = RunFacts {
        mode: "replay",
        saturated,
        rejected,
        restarts: vec![0; scn.robots.len()],
        ..RunFacts::default()
    };
    let report = recorder.finish(outcome, facts)?;
    Ok(Replayed {
        report,
        recorded: rec.outcome,
        judged: judged.is_some(),
    })
}

/// Where a replay of `recording` goes by default: `replay/` beside it.
pub fn default_out(recording: &Path) -> PathBuf {
    recording.parent().unwrap_or(Path::new(".")).join("replay")
}
