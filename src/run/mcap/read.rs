//! Reading a run back from its `run.mcap`: the config's text, every tick's state as the
//! world published it, and the recorded outcome (what `supervisor replay` rebuilds from).

use std::path::{Path, PathBuf};

use crate::config::bounded_read::{self, ReadError, RECORDING_CAP};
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
    /// The recording has no config (it was not written by `swarm`, or was cut short).
    #[error("{} holds no /swarm/config message: not a swarm run recording", path.display())]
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
    /// Every tick's state, in order: the tick and one entry per robot in index order.
    pub states: Vec<(u64, Vec<RobotState>)>,
    /// The outcome the run reported, if the recording was finished.
    pub outcome: Option<Outcome>,
}

/// Reads `path` (a regular file of at most [`RECORDING_CAP`] bytes).
pub fn read_recording(path: &Path) -> Result<Recording, ReplayError> {
    let bytes = bounded_read::read(path, RECORDING_CAP).map_err(|source| ReplayError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let mcap_error = |source| ReplayError::Mcap {
        path: path.to_path_buf(),
        source,
    };
    let mut config_text = None;
    let mut name = None;
    let mut outcome = None;
    let mut states = Vec::new();
    for message in mcap::MessageStream::new(&bytes).map_err(mcap_error)? {
        let message = message.map_err(mcap_error)?;
        let malformed = |what: String| ReplayError::Malformed {
            path: path.to_path_buf(),
            topic: message.channel.topic.clone(),
            sequence: message.sequence,
            what,
        };
        match message.channel.topic.as_str() {
            "/swarm/state" => states.push(state(&message.data).map_err(malformed)?),
            "/swarm/config" => {
                config_text = Some(text(&message.data).map_err(malformed)?);
                name = serde_json::from_slice::<serde_json::Value>(&message.data)
                    .ok()
                    .and_then(|v| v["name"].as_str().map(str::to_string));
            }
            "/swarm/outcome" => {
                let json = text(&message.data).map_err(malformed)?;
                outcome = Some(serde_json::from_str(&json).map_err(|e| malformed(e.to_string()))?);
            }
            _ => {}
        }
    }
    let config_text = config_text.ok_or_else(|| ReplayError::NoConfig {
        path: path.to_path_buf(),
    })?;
    Ok(Recording {
        config_text,
        name: name.unwrap_or_else(|| "run".into()),
        states,
        outcome,
    })
}

/// A `/swarm/state` message: the tick, then whole `RobotState`s.
fn state(data: &[u8]) -> Result<(u64, Vec<RobotState>), String> {
    let size = std::mem::size_of::<RobotState>();
    if data.len() < 8 || !(data.len() - 8).is_multiple_of(size) {
        return Err(format!(
            "{} bytes is not a tick and whole robot states",
            data.len()
        ));
    }
    let tick = u64::from_ne_bytes(data[..8].try_into().unwrap_or_default());
    let robots = data[8..]
        .chunks_exact(size)
        .map(bytemuck::pod_read_unaligned::<RobotState>)
        .collect();
    Ok((tick, robots))
}

/// The `text` of a `swarm.Text` JSON message.
fn text(data: &[u8]) -> Result<String, String> {
    let value: serde_json::Value = serde_json::from_slice(data).map_err(|e| e.to_string())?;
    value["text"]
        .as_str()
        .map(str::to_string)
        .ok_or_else(|| "no text field".to_string())
}
