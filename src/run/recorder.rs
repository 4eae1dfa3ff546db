//! Records a run as it happens and writes its results: the same code for a multi-process run
//! and an in-process simulation, so their files can be compared byte for byte.

use std::path::{Path, PathBuf};
use std::time::Duration;

use crate::config::model::Scenario;
use crate::math::bounds::GainBound;
use crate::plot::trajectory::{write_trajectory_svg, DrawnObstacle, TrajectoryPlot};
use crate::plot::PlotError;
use crate::run::html_report;
use crate::run::mcap::{McapLog, McapLogError};
use crate::run::report::{
    bound_statement, write_json, AgentReport, BoundReport, Report, TrajectoryWriter, WriteError,
    NO_BOUND,
};
use crate::run::summary;
use crate::run::verdict::{Judge, Outcome};
use crate::wire::messages::{
    split_state, RobotState, STATUS_ABSENT, STATUS_MISSED, STATUS_REJECTED, STATUS_STALE,
};

/// What the runner knows of a run besides its states.
#[derive(Debug, Clone, Default)]
pub struct RunFacts {
    /// "run" (processes) or "simulate" (in-process).
    pub mode: &'static str,
    /// The control loop's transport and wait mode, as the report states it (`None`
    /// in-process).
    pub transport: Option<String>,
    /// Wall time from the first spawn (or the first tick) to the verdict.
    pub wall: Duration,
    /// Commands the world scaled down to the speed limit.
    pub saturated: u64,
    /// Non-finite commands the world replaced by zero velocity.
    pub rejected: u64,
    /// Restarts per robot, in robot order.
    pub restarts: Vec<u32>,
    /// How each agent process ended, in robot order (`None` in-process).
    pub agent_exits: Vec<Option<String>>,
    /// How the world process ended (`None` in-process).
    pub world_exit: Option<String>,
    /// Restarts and injected faults (empty in-process).
    pub recovery: crate::run::recovery_log::RecoveryLog,
    /// What the bridge wrote of the remote hosts (`hosts.json`), for a split run.
    pub hosts: Option<serde_json::Value>,
    /// What the world refused from other processes (malformed datagrams), if it counted.
    pub refused_input: Option<crate::wire::refusals::Refusals>,
    /// The world's stalls the supervisor saw.
    pub world_stalls: Vec<crate::run::report::WorldStall>,
    /// Robots whose controllers answered far slower than the others'.
    pub slow_agents: Vec<crate::run::report::SlowAgent>,
    /// What the config's `[impairments]` did up to the last judged tick (`None` without).
    pub impairments: Option<crate::run::impair::ImpairmentCounts>,
}

/// Why recording a run failed: its output directory, one of its files, or its picture.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The output directory could not be created.
    #[error("create {}", path.display())]
    CreateDir {
        /// The output directory.
        path: PathBuf,
        /// What the OS said.
        #[source]
        source: std::io::Error,
    },
    /// `trajectory.csv` or `report.json` could not be written.
    #[error(transparent)]
    Write(#[from] WriteError),
    /// `trajectory.svg` could not be drawn or written.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// `run.mcap` could not be written.
    #[error(transparent)]
    Mcap(#[from] McapLogError),
    /// A file drawn from the record (`trajectory.svg`, `report.html`) could not be written;
    /// the primary record (`run.mcap`, `report.json`, `trajectory.csv`) was complete before
    /// it was begun.
    #[error(
        "{} could not be written; the recording is intact: {intact} were complete before it \
         (verdict {verdict})",
        path.display()
    )]
    Derived {
        /// The derived file.
        path: PathBuf,
        /// The primary files, complete, as a list for people ("run.mcap, report.json and
        /// trajectory.csv").
        intact: String,
        /// The run's verdict, as the report names it.
        verdict: &'static str,
        /// Why it could not be written.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// The config file could not be read again for the recording.
    #[error("read {} for run.mcap", path.display())]
    ReadConfig {
        /// The config file.
        path: PathBuf,
        /// Why not.
        #[source]
        source: crate::config::bounded_read::ReadError,
    },
}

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
    last: Vec<RobotState>,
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
            last: Vec::new(),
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
            mcap.tick(tick, robots)?;
        }
        for (i, r) in robots.iter().enumerate() {
            self.paths[i].push(r.position);
            self.misses[i] += u64::from(r.status == STATUS_MISSED || r.status == STATUS_STALE);
            self.absent[i] += u64::from(r.status == STATUS_ABSENT);
            self.rejected[i] += u64::from(r.status == STATUS_REJECTED);
        }
        self.last.clear();
        self.last.extend_from_slice(robots);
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
        let last = self.ticks.checked_sub(1).map(|t| (t, self.last.as_slice()));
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

    /// The report of the run as recorded so far, ended by `outcome`.
    fn report(&self, outcome: Outcome, facts: &RunFacts) -> Report {
        let bound = self.scn.bound_applies().then(|| GainBound::of(&self.scn));
        let targets = self.scn.formation_targets();
        let agents = self
            .scn
            .robots
            .iter()
            .enumerate()
            .map(|(i, r)| AgentReport {
                id: r.id,
                final_position: self
                    .last
                    .get(i)
                    .map_or([r.start.x, r.start.y], |s| s.position),
                target: targets.as_ref().map(|t| [t[i].x, t[i].y]),
                deadline_misses: self.misses[i],
                absent_ticks: self.absent[i],
                rejected_commands: self.rejected[i],
                restarts: facts.restarts.get(i).copied().unwrap_or(0),
                exit: facts.agent_exits.get(i).cloned().flatten(),
            })
            .collect();
        let measures = self.judge.measures().clone();
        let summary = summary::sentence(&self.scn, &outcome, self.ticks, &measures)
            + &summary::rejections(&self.scn, &self.rejected)
            + &summary::refusals(facts.refused_input.as_ref())
            + &summary::impairments(facts.impairments.as_ref());
        Report {
            config: self.scn.name.clone(),
            config_path: self.config_path.display().to_string(),
            description: self.scn.description.clone(),
            mode: facts.mode.to_string(),
            transport: facts.transport.clone(),
            outcome: outcome.clone(),
            summary,
            ticks: self.ticks,
            simulated_time: self.ticks as f64 * self.scn.dt,
            wall_time_s: facts.wall.as_secs_f64(),
            dt: self.scn.dt,
            measures,
            tolerance: self.scn.tolerances.tolerance,
            bound: bound.map(|bound| BoundReport {
                margin: bound.margin(),
                statement: bound_statement(&bound, &outcome),
                bound,
            }),
            saturated_commands: facts.saturated,
            rejected_commands: facts.rejected,
            world_exit: facts.world_exit.clone(),
            agents,
            restarts: facts.recovery.restarts.clone(),
            faults: facts.recovery.faults.clone(),
            hosts: facts.hosts.clone(),
            refused_input: facts.refused_input.clone(),
            world_stalls: facts.world_stalls.clone(),
            slow_agents: facts.slow_agents.clone(),
            impairments: facts.impairments,
        }
    }

    /// Obstacles with their sensing band, the goal and the formation targets, as drawn.
    fn drawn_scene(&self) -> (Vec<DrawnObstacle>, Option<[f64; 2]>, Vec<[f64; 2]>) {
        let d = self.scn.sensing_threshold;
        let obstacles = self
            .scn
            .obstacles()
            .iter()
            .map(|o| DrawnObstacle {
                center: [o.center.x, o.center.y],
                radius: o.radius,
                band_radius: (d + o.radius * o.radius).sqrt(),
            })
            .collect();
        let goal = self
            .scn
            .robots
            .iter()
            .find_map(|r| r.goal.map(|g| [g.x, g.y]));
        let targets = self
            .scn
            .formation_targets()
            .unwrap_or_default()
            .iter()
            .map(|p| [p.x, p.y])
            .collect();
        (obstacles, goal, targets)
    }

    /// `report.html`: the report as a page, with the trajectory and a time slider.
    fn write_html(&self, report: &Report) -> Result<(), WriteError> {
        let (obstacles, goal, targets) = self.drawn_scene();
        let ids: Vec<u32> = self.scn.robots.iter().map(|r| r.id).collect();
        let edges: Vec<[usize; 2]> = match &self.scn.task {
            crate::config::model::Task::Formation { edges, .. } => {
                edges.iter().map(|e| [e.i, e.j]).collect()
            }
            _ => Vec::new(),
        };
        let scene = html_report::Scene {
            paths: &self.paths,
            ids: &ids,
            obstacles: &obstacles,
            goal,
            targets: &targets,
            robot_radius: self.scn.robot_radius(),
            sensing: crate::run::mcap::sensing_radius(&self.scn),
            edges: &edges,
            dt: self.scn.dt,
        };
        html_report::write_report_html(&self.out_dir.join("report.html"), report, &scene)
    }

    fn write_svg(&self, report: &Report) -> Result<(), PlotError> {
        let (obstacles, goal, targets) = self.drawn_scene();
        let labels: Vec<String> = self.scn.robots.iter().map(|r| r.id.to_string()).collect();
        let mut marks = Vec::new();
        if !matches!(report.outcome, Outcome::Converged) {
            for r in &self.last {
                marks.push((r.position, report.outcome.name().to_string()));
            }
        }
        let title = format!("{} — {}", self.scn.name, report.outcome.name());
        let subtitle = format!(
            "{} ticks, dt = {}; {}",
            report.ticks,
            self.scn.dt,
            report
                .bound
                .as_ref()
                .map_or(NO_BOUND.to_string(), |b| bound_line(&b.bound))
        );
        let plot = TrajectoryPlot {
            title: &title,
            subtitle: &subtitle,
            paths: &self.paths,
            labels: &labels,
            obstacles: &obstacles,
            goal,
            robot_radius: self.scn.robot_radius(),
            targets: &targets,
            marks: &marks,
        };
        write_trajectory_svg(&self.out_dir.join("trajectory.svg"), &plot)
    }
}

fn bound_line(b: &GainBound) -> String {
    let holds = if b.holds { "holds" } else { "fails" };
    format!(
        "bound {} {holds}: gain {} vs {:.4}",
        b.equation, b.configured, b.required
    )
}
