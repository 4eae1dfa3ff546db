//! `run.mcap`: every run recorded in the MCAP format, for Foxglove and for `supervisor
//! replay`. LZ4-compressed chunks; message log times are simulated time (tick · dt).
//!
//! Channels:
//! - `/swarm/state` (`swarm.State`, JSON): every tick, exactly as the world published it:
//!   the tick and each robot's id, status, position and velocity as columns in index order
//!   (`state_text.rs`). Shortest round-trip numbers, so a replay rebuilds `trajectory.csv`
//!   byte for byte, and Foxglove plots `/swarm/state.x[0]`.
//! - `/scene/static` (`foxglove.SceneUpdate`, JSON): the scenario (obstacles with their
//!   sensing bands, goals, formation targets), at the start and again as the first message
//!   of every chunk, so a player that seeks anywhere finds it in the chunk it reads.
//! - `/scene` (`foxglove.SceneUpdate`, JSON): the robots (bodies, sensing discs, velocity
//!   arrows, ids, communication edges) at most 50 times per simulated second and at the
//!   last tick.
//! - `/poses` (`foxglove.PosesInFrame`, JSON): every robot's pose, at the scene's ticks.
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

pub(crate) mod log_lines;
mod measure;
mod observations;
mod read;
pub(crate) mod scene;
mod scene_text;
pub(crate) mod schemas;
mod state_text;

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use serde_json::json;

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

/// Messages (data and record headers) a chunk holds before the next message starts a new
/// one, which begins with the scenario again; more for a large scenario (see
/// [`SCENARIO_SHARE`]).
pub const CHUNK_BYTES: usize = 1024 * 1024;

/// A chunk holds at least this many times the scenario's message, so that repeating it
/// costs at most about 1/16 of the recording (1,024 formation targets are some 200 kB).
pub const SCENARIO_SHARE: usize = 16;

/// The bytes of a message record besides its data (opcode, length, channel, sequence, log
/// and publish time), counted toward [`CHUNK_BYTES`].
const MESSAGE_RECORD: usize = 1 + 8 + 2 + 4 + 8 + 8;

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
}

/// A recording in progress.
pub struct McapLog {
    writer: mcap::Writer<BufWriter<File>>,
    path: PathBuf,
    channels: Channels,
    scn: Scenario,
    style: scene::SceneStyle,
    /// The robots are drawn every this many ticks.
    every: u64,
    sequence: u32,
    last_drawn: Option<u64>,
    /// Message bytes in the open chunk (see [`CHUNK_BYTES`]); `None` before the first.
    chunk: Option<usize>,
    /// The scenario's `SceneUpdate` text, written first in every chunk.
    static_update: String,
    /// Message bytes a chunk holds: [`CHUNK_BYTES`], or more for a large scenario.
    chunk_limit: usize,
    /// The text of the tick's state message, reused.
    state_text: String,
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

/// Simulated time in nanoseconds, as MCAP log times.
fn nanos(seconds: f64) -> u64 {
    (seconds.max(0.0) * 1e9).round() as u64
}

impl McapLog {
    /// Creates `path` and writes the config's text (`config_text`) and the static scene.
    pub fn create(path: &Path, scn: &Scenario, config_text: &str) -> Result<Self, McapLogError> {
        let file = File::create(path).map_err(|source| McapLogError::Create {
            path: path.to_path_buf(),
            source,
        })?;
        let fail = |source| McapLogError::Write {
            path: path.to_path_buf(),
            source,
        };
        let options = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Lz4))
            .profile("")
            // Chunks are closed here, at CHUNK_BYTES, so each can begin with the scenario.
            .chunk_size(None)
            .library(concat!("swarm ", env!("CARGO_PKG_VERSION")));
        let mut writer = options.create(BufWriter::new(file)).map_err(fail)?;
        let none = BTreeMap::new();
        let mut channel = |topic: &str, schema: Option<(&str, String)>, encoding: &str| {
            let schema_id = match &schema {
                Some((name, text)) => writer.add_schema(name, "jsonschema", text.as_bytes())?,
                None => 0,
            };
            writer.add_channel(schema_id, topic, encoding, &none)
        };
        let channels = (|| -> Result<Channels, mcap::McapError> {
            Ok(Channels {
                state: channel(
                    "/swarm/state",
                    Some(("swarm.State", state_text::schema())),
                    "json",
                )?,
                scene_static: channel(
                    "/scene/static",
                    Some(("foxglove.SceneUpdate", schemas::scene_update())),
                    "json",
                )?,
                scene: channel(
                    "/scene",
                    Some(("foxglove.SceneUpdate", schemas::scene_update())),
                    "json",
                )?,
                poses: channel(
                    "/poses",
                    Some(("foxglove.PosesInFrame", schemas::poses_in_frame())),
                    "json",
                )?,
                measure: channel(
                    "/swarm/measure",
                    Some(("swarm.Measure", measure::schema())),
                    "json",
                )?,
                log: channel("/log", Some(("foxglove.Log", schemas::log())), "json")?,
                config: channel(
                    "/swarm/config",
                    Some(("swarm.Text", schemas::text())),
                    "json",
                )?,
                outcome: channel(
                    "/swarm/outcome",
                    Some(("swarm.Text", schemas::text())),
                    "json",
                )?,
            })
        })()
        .map_err(fail)?;
        let style = scene::SceneStyle::new(scn);
        let mut me = Self {
            writer,
            path: path.to_path_buf(),
            channels,
            scn: scn.clone(),
            style,
            every: ((1.0 / 50.0) / scn.dt).ceil().max(1.0) as u64,
            sequence: 0,
            last_drawn: None,
            chunk: None,
            static_update: String::new(),
            chunk_limit: CHUNK_BYTES,
            state_text: String::new(),
            measure_name: measure::name(scn),
            live: None,
            scenario: String::new(),
            text: String::new(),
            live_text: String::new(),
        };
        me.json(
            me.channels.config,
            0.0,
            &json!({"text": config_text, "name": scn.name}),
        )?;
        let entity = scene::static_entity(scn, &me.style);
        me.scenario = entity.to_string();
        me.static_update = json!({"deletions": [], "entities": [entity]}).to_string();
        me.chunk_limit = CHUNK_BYTES.max(SCENARIO_SHARE * me.static_update.len());
        let first = me.static_update.clone();
        me.write(me.channels.scene_static, 0.0, first.as_bytes())?;
        // The channels and the config end the first chunk at once: a recording cut short
        // later (a killed run) keeps them, and with them every chunk completed after.
        let flushed = me.writer.flush();
        flushed.map_err(me.fail())?;
        me.chunk = None;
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

    fn fail(&self) -> impl FnOnce(mcap::McapError) -> McapLogError + '_ {
        move |source| McapLogError::Write {
            path: self.path.clone(),
            source,
        }
    }

    /// Writes one message; one that would take the open chunk past [`CHUNK_BYTES`] closes it
    /// and starts the next with the scenario.
    fn write(&mut self, channel: u16, seconds: f64, data: &[u8]) -> Result<(), McapLogError> {
        let size = MESSAGE_RECORD + data.len();
        match self.chunk {
            Some(held) if held + size <= self.chunk_limit => self.chunk = Some(held + size),
            Some(_) => {
                let flushed = self.writer.flush();
                flushed.map_err(self.fail())?;
                self.begin_chunk(seconds)?;
                self.chunk = self.chunk.map(|held| held + size);
            }
            None => {
                if channel != self.channels.scene_static && channel != self.channels.config {
                    self.begin_chunk(seconds)?;
                }
                self.chunk = Some(self.chunk.unwrap_or(0) + size);
            }
        }
        self.message(channel, seconds, data)
    }

    /// Starts a chunk with the scenario, at `seconds`.
    fn begin_chunk(&mut self, seconds: f64) -> Result<(), McapLogError> {
        let text = std::mem::take(&mut self.static_update);
        let written = self.message(self.channels.scene_static, seconds, text.as_bytes());
        self.chunk = Some(MESSAGE_RECORD + text.len());
        self.static_update = text;
        written
    }

    /// Writes one message into the open chunk.
    fn message(&mut self, channel: u16, seconds: f64, data: &[u8]) -> Result<(), McapLogError> {
        self.sequence += 1;
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: self.sequence,
            log_time: nanos(seconds),
            publish_time: nanos(seconds),
        };
        let result = self.writer.write_to_known_channel(&header, data);
        result.map_err(self.fail())
    }

    fn json(
        &mut self,
        channel: u16,
        seconds: f64,
        value: &serde_json::Value,
    ) -> Result<(), McapLogError> {
        let text = value.to_string();
        self.write(channel, seconds, text.as_bytes())
    }

    /// Records tick `tick`: its state always, the robots' scene and poses at the scene rate.
    pub fn tick(&mut self, tick: u64, robots: &[RobotState]) -> Result<(), McapLogError> {
        let seconds = tick as f64 * self.scn.dt;
        let mut text = std::mem::take(&mut self.state_text);
        state_text::write(&mut text, tick, robots);
        let written = self.write(self.channels.state, seconds, text.as_bytes());
        self.state_text = text;
        written?;
        if tick.is_multiple_of(self.every) {
            self.draw(tick, robots)?;
        }
        Ok(())
    }

    fn draw(&mut self, tick: u64, robots: &[RobotState]) -> Result<(), McapLogError> {
        let seconds = tick as f64 * self.scn.dt;
        let mut text = std::mem::take(&mut self.text);
        text.clear();
        scene_text::robots_update(&mut text, &self.scn, &self.style, seconds, robots);
        if let Some(live) = &self.live {
            let mut both = std::mem::take(&mut self.live_text);
            scene_text::with_first_entity(&mut both, &self.scenario, &text);
            live.publish("/scene", nanos(seconds), both.as_bytes());
            self.live_text = both;
        }
        let written = self.write(self.channels.scene, seconds, text.as_bytes());
        text.clear();
        scene_text::poses(&mut text, seconds, robots);
        if let Some(live) = &self.live {
            live.publish("/poses", nanos(seconds), text.as_bytes());
        }
        let written =
            written.and_then(|()| self.write(self.channels.poses, seconds, text.as_bytes()));
        self.text = text;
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
        let written = self.write(self.channels.measure, seconds, text.as_bytes());
        self.text = text;
        written
    }

    /// Adds the agents' observation logs in `dir`, one channel per robot.
    fn write_observations(&mut self, dir: &Path) -> Result<(), McapLogError> {
        let messages = observations::read_dir(dir, self.scn.dt);
        let schema = schemas::observation();
        let mut ids = BTreeMap::new();
        for m in messages {
            let channel = match ids.get(&m.topic) {
                Some(&c) => c,
                None => {
                    let none = BTreeMap::new();
                    let added = self
                        .writer
                        .add_schema("swarm.Observation", "jsonschema", schema.as_bytes())
                        .and_then(|s| self.writer.add_channel(s, &m.topic, "json", &none));
                    let c = added.map_err(self.fail())?;
                    ids.insert(m.topic.clone(), c);
                    c
                }
            };
            self.json(channel, m.seconds, &m.value)?;
        }
        Ok(())
    }

    /// Draws the last state (if not drawn yet), logs every fault and restart and the
    /// verdict, writes the outcome and closes the file.
    pub fn finish(
        mut self,
        last: Option<(u64, &[RobotState])>,
        outcome: &Outcome,
        summary: &str,
        recovery: &RecoveryLog,
        observations: Option<&Path>,
    ) -> Result<(), McapLogError> {
        let end = match last {
            Some((tick, robots)) => {
                if self.last_drawn != Some(tick) {
                    self.draw(tick, robots)?;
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
        let result = self.writer.finish();
        result.map(|_| ()).map_err(|source| McapLogError::Write {
            path: self.path.clone(),
            source,
        })
    }
}
