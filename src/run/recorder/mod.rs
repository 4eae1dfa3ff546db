//! Records a run as it happens and writes its results: the same code for a multi-process run
//! and an in-process simulation, so their files can be compared byte for byte. Each tick goes
//! to `trajectory.csv` ([`crate::run::trajectory_csv`]), to `run.mcap` when recorded
//! ([`crate::run::mcap`]) and to the judge; at the end the report is assembled
//! (`report_of.rs`) and the pictures drawn from the record (`drawn.rs`).

mod drawn;
mod facts;
mod report_of;

use std::path::{Path, PathBuf};

pub use facts::{RecordError, RunFacts};

use crate::config::model::Scenario;
use crate::run::mcap::McapLog;
use crate::run::report::{write_json, Report};
use crate::run::trajectory_csv::TrajectoryWriter;
use crate::run::verdict::{Judge, Outcome};
use crate::wire::messages::{
    split_state, RobotState, STATUS_ABSENT, STATUS_MISSED, STATUS_REJECTED, STATUS_SATURATED,
    STATUS_STALE,
};

/// A run in progress: the judge, the trajectory file and what the picture needs.
pub struct Recorder {
    scn: Scenario,
    config_path: PathBuf,
    out_dir: PathBuf,
    judge: Judge,
    writer: TrajectoryWriter,
    paths: Vec<Vec<[f64; 2]>>,
    misses: Vec<u64>,
    absent: Vec<u64>,
    rejected: Vec<u64>,
    saturated: Vec<u64>,
    last: Vec<RobotState>,
    /// The last tick's motion entries (empty for single integrators).
    last_motion: Vec<RobotState>,
    ticks: u64,
    mcap: Option<McapLog>,
}

impl Recorder {
    /// Starts recording into `out_dir` (created if missing).
    pub fn create(scn: &Scenario, config_path: &Path, out_dir: &Path) -> Result<Self, RecordError> {
        std::fs::create_dir_all(out_dir).map_err(|source| RecordError::CreateDir {
            path: out_dir.to_path_buf(),
            source,
        })?;
        let n = scn.robots.len();
        Ok(Self {
            scn: scn.clone(),
            config_path: config_path.to_path_buf(),
            out_dir: out_dir.to_path_buf(),
            judge: Judge::new(scn),
            writer: TrajectoryWriter::create(&out_dir.join("trajectory.csv"), scn)?,
            paths: vec![Vec::new(); n],
            misses: vec![0; n],
            absent: vec![0; n],
            rejected: vec![0; n],
            saturated: vec![0; n],
            last: Vec::new(),
            last_motion: Vec::new(),
            ticks: 0,
            mcap: None,
        })
    }

    /// Also records the run into `run.mcap` in the output directory (see
    /// [`crate::run::mcap`]), with the config file's text.
    pub fn with_mcap(self) -> Result<Self, RecordError> {
        let text = crate::config::bounded_read::read_text(
            &self.config_path,
            crate::config::bounded_read::CONFIG_CAP,
        )
        .map_err(|source| RecordError::ReadConfig {
            path: self.config_path.clone(),
            source,
        })?;
        self.with_mcap_text(&text)
    }

    /// Feeds the live view `live` with what `run.mcap` records (call after
    /// [`Self::with_mcap`]; without a recording there is nothing to feed).
    pub fn with_live(mut self, live: std::sync::Arc<crate::run::live::LiveServer>) -> Self {
        self.mcap = self.mcap.take().map(|m| m.with_live(live));
        self
    }

    /// [`Self::with_mcap`] with the config's text given (a replay has it from the recording).
    pub fn with_mcap_text(mut self, config_text: &str) -> Result<Self, RecordError> {
        let path = self.out_dir.join("run.mcap");
        self.mcap = Some(McapLog::create(&path, &self.scn, config_text)?);
        Ok(self)
    }

    /// Ticks recorded so far (the last recorded tick + 1).
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// Records tick `tick` (a state sample: the robots' states, then their motion entries
    /// for unicycles and double integrators) and returns the outcome once the run has ended.
    pub fn tick(
        &mut self,
        tick: u64,
        sample: &[RobotState],
    ) -> Result<Option<Outcome>, RecordError> {
        let (robots, motion) = split_state(sample, self.scn.robots.len());
        self.writer.write_tick(tick, robots, motion)?;
        if let Some(mcap) = self.mcap.as_mut() {
            mcap.tick(tick, robots, motion)?;
        }
        for (i, r) in robots.iter().enumerate() {
            self.paths[i].push(r.position);
            self.misses[i] += u64::from(r.status == STATUS_MISSED || r.status == STATUS_STALE);
            self.absent[i] += u64::from(r.status == STATUS_ABSENT);
            self.rejected[i] += u64::from(r.status == STATUS_REJECTED);
            self.saturated[i] += u64::from(r.status == STATUS_SATURATED);
        }
        self.last.clear();
        self.last.extend_from_slice(robots);
        self.last_motion.clear();
        self.last_motion.extend_from_slice(motion);
        self.ticks = tick + 1;
        let outcome = self.judge.observe(tick, robots);
        if let Some(mcap) = self.mcap.as_mut() {
            mcap.measure(tick, self.judge.measures())?;
        }
        Ok(outcome)
    }

    /// Completes the primary record first, `run.mcap`, then `report.json` and
    /// `trajectory.csv` (each is attempted even when one before it failed), and only then
    /// draws `trajectory.svg` and `report.html` from it, so that a failure on a drawn file
    /// (a full disk) leaves a recording that `supervisor replay` reads whole
    /// ([`RecordError::Derived`]). Returns the report.
    pub fn finish(mut self, outcome: Outcome, facts: RunFacts) -> Result<Report, RecordError> {
        let intact = if self.mcap.is_some() {
            "run.mcap, report.json and trajectory.csv"
        } else {
            "report.json and trajectory.csv"
        };
        let report = self.report(outcome, &facts);
        let recorded = self.finish_mcap(&report, &facts);
        let json = write_json(&self.out_dir.join("report.json"), &report);
        let csv = self.writer.finish();
        recorded?;
        json?;
        csv?;
        let derived =
            |file: &str, source: Box<dyn std::error::Error + Send + Sync>| RecordError::Derived {
                path: self.out_dir.join(file),
                intact: intact.to_string(),
                verdict: report.outcome.name(),
                source,
            };
        let svg = self.write_svg(&report);
        let html = self.write_html(&report);
        svg.map_err(|e| derived("trajectory.svg", e.into()))?;
        html.map_err(|e| derived("report.html", e.into()))?;
        Ok(report)
    }

    /// Closes `run.mcap`, if the run is recorded: the last state drawn, the log, the outcome.
    fn finish_mcap(&mut self, report: &Report, facts: &RunFacts) -> Result<(), RecordError> {
        let Some(mcap) = self.mcap.take() else {
            return Ok(());
        };
        let last = self
            .ticks
            .checked_sub(1)
            .map(|t| (t, self.last.as_slice(), self.last_motion.as_slice()));
        let observations = self.out_dir.join("observations");
        let observations = observations.is_dir().then_some(observations.as_path());
        mcap.finish(
            last,
            &report.outcome,
            &report.summary,
            &facts.recovery,
            observations,
        )?;
        Ok(())
    }
}
