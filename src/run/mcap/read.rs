//! Reading a run back from its `run.mcap`: the config's text, every tick's state as the
//! world published it, and the recorded outcome (what `supervisor replay` rebuilds from).
//! A recording cut short is read record by record up to its last complete chunk.

use std::path::{Path, PathBuf};

use mcap::records::Record;

use crate::config::bounded_read::{self, ReadError, RECORDING_CAP};
use crate::run::mcap::{motion_text, state_text};
use crate::run::verdict::Outcome;
use crate::wire::messages::RobotState;

/// Why a recording could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The file could not be read: missing, unreadable, not a regular file, or larger than
    /// [`RECORDING_CAP`].
    #[error("read {}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why not.
        #[source]
        source: ReadError,
    },
    /// The file is not a readable MCAP file.
    #[error("{} is not a readable MCAP recording", path.display())]
    Mcap {
        /// The file.
        path: PathBuf,
        /// What the MCAP library said.
        #[source]
        source: mcap::McapError,
    },
    /// A message of one of the run's channels is malformed.
    #[error("{}: message {sequence} on {topic}: {what}", path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// The channel.
        topic: String,
        /// The message's sequence number.
        sequence: u32,
        /// What is wrong with it.
        what: String,
    },
    /// The recording has no config (it was not written by `swarm`, or was cut short before
    /// its first chunk was complete).
    #[error(
        "{} holds no /swarm/config message: not a swarm run recording, or cut short before \
         its first chunk was complete",
        path.display()
    )]
    NoConfig {
        /// The file.
        path: PathBuf,
    },
}

/// What a run's recording holds.
#[derive(Debug, Clone)]
pub struct Recording {
    /// The config file's text, as the run read it.
    pub config_text: String,
    /// The run's name (its config file's stem).
    pub name: String,
    /// Every tick's state sample, in order: the tick and one entry per robot in index
    /// order, then, in a run with unicycles or double integrators, one motion entry per
    /// robot (`/swarm/motion`), as the world published them.
    pub states: Vec<(u64, Vec<RobotState>)>,
    /// The outcome the run reported, if the recording was finished.
    pub outcome: Option<Outcome>,
    /// Why the file ends before its end (a run killed mid-way, a full disk, a damaged tail):
    /// what the MCAP reader said. The other fields then hold what its complete chunks held.
    pub cut_short: Option<String>,
}

/// Reads `path` (a regular file of at most [`RECORDING_CAP`] bytes). A recording cut short
/// (its writer killed, its disk full) is read up to its last complete chunk, each chunk whole
/// or not at all, and says so in [`Recording::cut_short`]; it is refused only when not even
/// its first chunk, which holds the config, is complete.
pub fn read_recording(path: &Path) -> Result<Recording, ReplayError> {
    let bytes = bounded_read::read(path, RECORDING_CAP).map_err(|source| ReplayError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let mut contents = Contents::new(path);
    let mut channels = mcap::read::ChannelAccumulator::default();
    let mut cut_short = None;
    let mut ended = false;
    for record in mcap::read::LinearReader::new(&bytes).map_err(|e| contents.unreadable(e))? {
        let read = record.and_then(|record| match record {
            Record::Chunk { header, data } => {
                // Taken whole or not at all: a chunk that does not read to its end is the
                // cut, and none of its messages count.
                let mut messages = Vec::new();
                for inner in mcap::read::ChunkReader::new(header, &data)? {
                    if let Some(message) = contents.record(inner?, &mut channels)? {
                        messages.push(message);
                    }
                }
                Ok(messages)
            }
            Record::DataEnd(_) => {
                ended = true;
                Ok(Vec::new())
            }
            other => Ok(contents.record(other, &mut channels)?.into_iter().collect()),
        });
        match read {
            Ok(messages) => {
                for (topic, sequence, data) in messages {
                    contents.take(&topic, sequence, &data)?;
                }
            }
            Err(e) if contents.config_text.is_some() => {
                cut_short = Some(e.to_string());
                break;
            }
            Err(e) => return Err(contents.unreadable(e)),
        }
        if ended {
            break;
        }
    }
    if !ended && cut_short.is_none() {
        cut_short = Some("the file ends after its last chunk, without its summary".into());
    }
    contents.finish(cut_short)
}

/// A message as read: its channel's topic, its sequence number and its data.
type RawMessage = (String, u32, Vec<u8>);

/// What the messages read so far give.
struct Contents<'a> {
    path: &'a Path,
    config_text: Option<String>,
    name: Option<String>,
    outcome: Option<Outcome>,
    states: Vec<(u64, Vec<RobotState>)>,
}

impl<'a> Contents<'a> {
    fn new(path: &'a Path) -> Self {
        Self {
            path,
            config_text: None,
            name: None,
            outcome: None,
            states: Vec::new(),
        }
    }

    fn unreadable(&self, source: mcap::McapError) -> ReplayError {
        ReplayError::Mcap {
            path: self.path.to_path_buf(),
            source,
        }
    }

    /// Notes a schema or channel; a message comes back with its channel's topic.
    fn record(
        &self,
        record: Record<'_>,
        channels: &mut mcap::read::ChannelAccumulator<'static>,
    ) -> Result<Option<RawMessage>, mcap::McapError> {
        match record {
            Record::Schema { header, data } => {
                channels.add_schema(header, std::borrow::Cow::Owned(data.into_owned()))?;
            }
            Record::Channel(channel) => channels.add_channel(channel)?,
            Record::Message { header, data } => {
                let channel =
                    channels
                        .get(header.channel_id)
                        .ok_or(mcap::McapError::UnknownChannel(
                            header.sequence,
                            header.channel_id,
                        ))?;
                return Ok(Some((
                    channel.topic.clone(),
                    header.sequence,
                    data.into_owned(),
                )));
            }
            _ => {}
        }
        Ok(None)
    }

    /// Takes one message of the run's channels.
    fn take(&mut self, topic: &str, sequence: u32, data: &[u8]) -> Result<(), ReplayError> {
        let malformed = |what: String| ReplayError::Malformed {
            path: self.path.to_path_buf(),
            topic: topic.to_string(),
            sequence,
            what,
        };
        match topic {
            "/swarm/state" => self
                .states
                .push(state_text::parse(data).map_err(malformed)?),
            "/swarm/motion" => {
                let (tick, motion) = motion_text::parse(data).map_err(&malformed)?;
                match self.states.last_mut() {
                    Some((at, robots)) if *at == tick && robots.len() == motion.len() => {
                        robots.extend(motion);
                    }
                    _ => {
                        return Err(malformed(format!(
                            "motion of tick {tick} without that tick's state before it"
                        )))
                    }
                }
            }
            "/swarm/config" => {
                self.config_text = Some(text(data).map_err(malformed)?);
                self.name = serde_json::from_slice::<serde_json::Value>(data)
                    .ok()
                    .and_then(|v| v["name"].as_str().map(str::to_string));
            }
            "/swarm/outcome" => {
                let json = text(data).map_err(malformed)?;
                let outcome = serde_json::from_str(&json).map_err(|e| malformed(e.to_string()))?;
                self.outcome = Some(outcome);
            }
            _ => {}
        }
        Ok(())
    }

    fn finish(self, cut_short: Option<String>) -> Result<Recording, ReplayError> {
        let config_text = self.config_text.ok_or_else(|| ReplayError::NoConfig {
            path: self.path.to_path_buf(),
        })?;
        Ok(Recording {
            config_text,
            name: self.name.unwrap_or_else(|| "run".into()),
            states: self.states,
            outcome: self.outcome,
            cut_short,
        })
    }
}

/// The `text` of a `swarm.Text` JSON message.
fn text(data: &[u8]) -> Result<String, String> {
    let value: serde_json::Value = serde_json::from_slice(data).map_err(|e| e.to_string())?;
    value["text"]
        .as_str()
        .map(str::to_string)
        .ok_or_else(|| "no text field".to_string())
}

#[cfg(test)]
#[path = "read_tests.rs"]
mod tests;
