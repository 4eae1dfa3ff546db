//! `run.mcap`: every run recorded in the MCAP format, for Foxglove and for `supervisor
//! replay`. LZ4-compressed chunks; message log times are simulated time (tick · dt).
//!
//! Channels:
//! - `/swarm/state` (`swarm.State`, JSON): every tick, exactly as the world published it:
//!   the tick and each robot's id, status, position and velocity as columns in index order
//!   (`state_text.rs`). Shortest round-trip numbers, so a replay rebuilds `trajectory.csv`
//!   byte for byte, and Foxglove plots `/swarm/state.x[0]`.
//! - `/swarm/motion` (`swarm.Motion`, JSON), only in a run with unicycles or double
//!   integrators: every tick, each robot's heading and applied (v, ω), or its applied
//!   acceleration, as columns (`motion_text.rs`), so a replay rebuilds `trajectory.csv`'s
//!   motion columns too.
//! - `/scene/static` (`foxglove.SceneUpdate`, JSON): the scenario (obstacles with their
//!   sensing bands, goals, formation targets), at the start and again as the first message
//!   of every chunk, so a player that seeks anywhere finds it in the chunk it reads.
//! - `/scene` (`foxglove.SceneUpdate`, JSON): the robots (bodies, sensing discs, velocity
//!   arrows, ids, communication edges) at most 50 times per simulated second and at the
//!   last tick.
//! - `/poses` (`foxglove.PosesInFrame`, JSON): every robot's pose, at the scene's ticks (a
//!   unicycle's along its heading, and its body in `/scene` turned to it; the others'
//!   along their velocity).
//! - `/swarm/measure` (`swarm.Measure`, JSON): the task's measure (what the verdict compares
//!   with the tolerance), the speed and the separation, at the scene's ticks (`measure.rs`).
//! - `/log` (`foxglove.Log`, JSON): faults, restarts and the verdict.
//!
//! Every channel has a JSON schema; Foxglove's are the official ones
//! ([`FOXGLOVE_SCHEMAS_VERSION`]).
//! - `/swarm/agent/<id>/observation` (`swarm.Observation`, JSON), with
//!   `--record-observations`: what each agent received, one message per observation.
//! - `/swarm/config` and `/swarm/outcome` (`swarm.Text`, JSON): the config file's text and
//!   the outcome as report.json writes it, for the replay.
//!
//! The first chunk holds the channels, the config and the scenario alone, closed as soon as
//! they are written; every later chunk closes at [`CHUNK_BYTES`] of messages (more for a
//! scenario larger than a sixteenth of that, [`SCENARIO_SHARE`]). A run that dies mid-way
//! (SIGKILL, a full disk) leaves every closed chunk readable ([`read_recording`] stops at the
//! first that is not whole).

mod chunked;
mod columns;
pub(crate) mod log_lines;
mod measure;
mod motion_text;
mod observations;
mod read;
pub(crate) mod scene;
mod scene_text;
pub(crate) mod schemas;
mod state_text;

use std::path::{Path, PathBuf};

use serde_json::json;

use chunked::{nanos, ChunkedWriter};
pub use chunked::{CHUNK_BYTES, SCENARIO_SHARE};
pub use read::{read_recording, Recording, ReplayError};
pub use schemas::FOXGLOVE_SCHEMAS_VERSION;

/// Where the recording also sends its scene, poses and log lines as it writes them: the live
/// view (`run::live::LiveServer` implements it). A trait of the recording's own, so that the
/// recording does not depend on the live view, which uses the recording's schemas and log
/// lines (tests/layering.rs holds the two one way round).
pub trait LiveTee: Send + Sync {
    /// Sends `data` (one JSON message) on `topic` at `log_time`, in nanoseconds.
    fn publish(&self, topic: &str, log_time: u64, data: &[u8]);
}

use crate::config::model::Scenario;
use crate::run::recovery_log::RecoveryLog;
use crate::run::verdict::Outcome;
use crate::wire::messages::RobotState;

/// Why the recording could not be written.
#[derive(Debug, thiserror::Error)]
pub enum McapLogError {
    /// The file could not be created.
    #[error("create {}", path.display())]
    Create {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        #[source]
        source: std::io::Error,
    },
    /// The MCAP writer failed.
    #[error("write {}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// What the MCAP library said.
        #[source]
        source: mcap::McapError,
    },
}

/// The channel ids of one recording.
struct Channels {
    state: u16,
    scene_static: u16,
    scene: u16,
    poses: u16,
    measure: u16,
    log: u16,
    config: u16,
    outcome: u16,
    /// `/swarm/motion`, in a run with unicycles or double integrators.
    motion: Option<u16>,
}

/// A recording in progress.
pub struct McapLog {
    out: ChunkedWriter,
    channels: Channels,
    scn: Scenario,
    style: scene::SceneStyle,
    /// The robots are drawn every this many ticks.
    every: u64,
    last_drawn: Option<u64>,
    /// The text of the tick's state message, reused.
    state_text: String,
    /// The motion columns of a run with unicycles or double integrators.
    motion: Option<motion_text::MotionColumns>,
    /// The drawn tick's headings (a unicycle's; `None` for the others), reused.
    headings: Vec<Option<f64>>,
    /// What the task's measure is ([`measure::name`]).
    measure_name: &'static str,
    /// The live view, fed the same scene, poses and log messages.
    live: Option<std::sync::Arc<dyn LiveTee>>,
    /// The static scenario entity, sent to the live view with every drawn tick (a client
    /// may join at any time).
    scenario: String,
    /// The text of the drawn tick's messages, reused.
    text: String,
    /// The live view's scene of the drawn tick (the scenario, then the robots), reused.
    live_text: String,
}

/// The radius of the sensing disc drawn around each robot (the scene's and report.html's):
/// where two robots' centres sense each other.
pub fn sensing_radius(scn: &Scenario) -> f64 {
    scene::SceneStyle::new(scn).sensing
}

impl McapLog {
    /// Creates `path` and writes the config's text (`config_text`) and the static scene.
    pub fn create(path: &Path, scn: &Scenario, config_text: &str) -> Result<Self, McapLogError> {
        let mut out = ChunkedWriter::create(path)?;
        let scene_update = schemas::scene_update();
        let text = schemas::text();
        let channels = Channels {
            state: out.json_channel("/swarm/state", "swarm.State", &state_text::schema())?,
            scene_static: out.json_channel(
                "/scene/static",
                "foxglove.SceneUpdate",
                &scene_update,
            )?,
            scene: out.json_channel("/scene", "foxglove.SceneUpdate", &scene_update)?,
            poses: out.json_channel(
                "/poses",
                "foxglove.PosesInFrame",
                &schemas::poses_in_frame(),
            )?,
            measure: out.json_channel("/swarm/measure", "swarm.Measure", &measure::schema())?,
            log: out.json_channel("/log", "foxglove.Log", &schemas::log())?,
            config: out.json_channel("/swarm/config", "swarm.Text", &text)?,
            outcome: out.json_channel("/swarm/outcome", "swarm.Text", &text)?,
            // After every other channel, so a run of single integrators is recorded as it
            // was before motion was.
            motion: match motion_text::MotionColumns::of(scn) {
                Some(_) => Some(out.json_channel(
                    "/swarm/motion",
                    "swarm.Motion",
                    &motion_text::schema(),
                )?),
                None => None,
            },
        };
        let style = scene::SceneStyle::new(scn);
        let entity = scene::static_entity(scn, &style);
        let static_update = json!({"deletions": [], "entities": [entity]}).to_string();
        out.lead_with(channels.scene_static, static_update, &[channels.config]);
        let mut me = Self {
            out,
            channels,
            scn: scn.clone(),
            style,
            every: ((1.0 / 50.0) / scn.dt).ceil().max(1.0) as u64,
            last_drawn: None,
            state_text: String::new(),
            motion: motion_text::MotionColumns::of(scn),
            headings: Vec::new(),
            measure_name: measure::name(scn),
            live: None,
            scenario: entity.to_string(),
            text: String::new(),
            live_text: String::new(),
        };
        me.json(
            me.channels.config,
            0.0,
            &json!({"text": config_text, "name": scn.name}),
        )?;
        // The channels and the config end the first chunk at once: a recording cut short
        // later (a killed run) keeps them, and with them every chunk completed after.
        me.out.close_first_chunk()?;
        Ok(me)
    }

    /// Also feeds the live view `live` with the scene, poses and log.
    pub fn with_live(mut self, live: std::sync::Arc<dyn LiveTee>) -> Self {
        self.live = Some(live);
        self
    }

    /// Hands a message to the live view, if there is one.
    fn to_live(&self, topic: &str, seconds: f64, value: &serde_json::Value) {
        if let Some(live) = &self.live {
            live.publish(topic, nanos(seconds), value.to_string().as_bytes());
        }
    }

    fn json(
        &mut self,
        channel: u16,
        seconds: f64,
        value: &serde_json::Value,
    ) -> Result<(), McapLogError> {
        let text = value.to_string();
        self.out.write(channel, seconds, text.as_bytes())
    }

    /// Records tick `tick`: its state (the robots' states, and their motion entries in a run
    /// with unicycles or double integrators) always, the robots' scene and poses at the scene
    /// rate.
    pub fn tick(
        &mut self,
        tick: u64,
        robots: &[RobotState],
        motion: &[RobotState],
    ) -> Result<(), McapLogError> {
        let seconds = tick as f64 * self.scn.dt;
        let mut text = std::mem::take(&mut self.state_text);
        state_text::write(&mut text, tick, robots);
        let mut written = self
            .out
            .write(self.channels.state, seconds, text.as_bytes());
        if let (Some(columns), Some(channel), Ok(())) =
            (&self.motion, self.channels.motion, &written)
        {
            columns.write(&mut text, tick, motion);
            written = self.out.write(channel, seconds, text.as_bytes());
        }
        self.state_text = text;
        written?;
        if tick.is_multiple_of(self.every) {
            self.draw(tick, robots, motion)?;
        }
        Ok(())
    }

    fn draw(
        &mut self,
        tick: u64,
        robots: &[RobotState],
        motion: &[RobotState],
    ) -> Result<(), McapLogError> {
        let seconds = tick as f64 * self.scn.dt;
        let mut headings = std::mem::take(&mut self.headings);
        headings.clear();
        if let Some(columns) = &self.motion {
            headings.extend((0..robots.len()).map(|k| columns.heading(k, motion)));
        }
        let drawn = (robots, headings.as_slice());
        let mut text = std::mem::take(&mut self.text);
        text.clear();
        scene_text::robots_update(&mut text, &self.scn, &self.style, seconds, drawn);
        if let Some(live) = &self.live {
            let mut both = std::mem::take(&mut self.live_text);
            scene_text::with_first_entity(&mut both, &self.scenario, &text);
            live.publish("/scene", nanos(seconds), both.as_bytes());
            self.live_text = both;
        }
        let written = self
            .out
            .write(self.channels.scene, seconds, text.as_bytes());
        text.clear();
        scene_text::poses(&mut text, seconds, drawn);
        if let Some(live) = &self.live {
            live.publish("/poses", nanos(seconds), text.as_bytes());
        }
        let written = written.and_then(|()| {
            self.out
                .write(self.channels.poses, seconds, text.as_bytes())
        });
        self.text = text;
        self.headings = headings;
        written?;
        self.last_drawn = Some(tick);
        Ok(())
    }

    /// Records the task's measure `measures` after tick `tick` was judged, if the tick was
    /// drawn.
    pub fn measure(
        &mut self,
        tick: u64,
        measures: &crate::run::verdict::Measures,
    ) -> Result<(), McapLogError> {
        if self.last_drawn != Some(tick) {
            return Ok(());
        }
        let mut text = std::mem::take(&mut self.text);
        measure::write(&mut text, self.measure_name, tick, measures);
        let seconds = tick as f64 * self.scn.dt;
        let written = self
            .out
            .write(self.channels.measure, seconds, text.as_bytes());
        self.text = text;
        written
    }

    /// Adds the agents' observation logs in `dir`, one channel per robot.
    fn write_observations(&mut self, dir: &Path) -> Result<(), McapLogError> {
        let messages = observations::read_dir(dir, self.scn.dt);
        let schema = schemas::observation();
        let mut ids = std::collections::BTreeMap::new();
        for m in messages {
            let channel = match ids.get(&m.topic) {
                Some(&c) => c,
                None => {
                    let c = self
                        .out
                        .json_channel(&m.topic, "swarm.Observation", &schema)?;
                    ids.insert(m.topic.clone(), c);
                    c
                }
            };
            self.json(channel, m.seconds, &m.value)?;
        }
        Ok(())
    }

    /// Draws the last state (robots and motion entries, if not drawn yet), logs every fault
    /// and restart and the verdict, writes the outcome and closes the file.
    pub fn finish(
        mut self,
        last: Option<(u64, &[RobotState], &[RobotState])>,
        outcome: &Outcome,
        summary: &str,
        recovery: &RecoveryLog,
        observations: Option<&Path>,
    ) -> Result<(), McapLogError> {
        let end = match last {
            Some((tick, robots, motion)) => {
                if self.last_drawn != Some(tick) {
                    self.draw(tick, robots, motion)?;
                }
                tick as f64 * self.scn.dt
            }
            None => 0.0,
        };
        let dt = self.scn.dt;
        let mut logs: Vec<(f64, u8, String)> = Vec::new();
        logs.extend(recovery.faults.iter().map(|f| log_lines::fault(f, dt, end)));
        logs.extend(recovery.restarts.iter().map(|r| log_lines::restart(r, dt)));
        logs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let verdict = log_lines::verdict(outcome, summary, end);
        // The live view had the faults and restarts as they happened; the verdict is new.
        self.to_live("/log", end, &log_lines::entry(end, verdict.1, &verdict.2));
        logs.push(verdict);
        for (at, level, message) in logs {
            let log = log_lines::entry(at, level, &message);
            self.json(self.channels.log, at, &log)?;
        }
        if let Some(dir) = observations {
            self.write_observations(dir)?;
        }
        let outcome_text = serde_json::to_string(outcome).unwrap_or_default();
        self.json(self.channels.outcome, end, &json!({"text": outcome_text}))?;
        self.out.finish()
    }
}
