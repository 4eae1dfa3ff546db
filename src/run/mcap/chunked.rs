//! The recording's chunking: every chunk begins with the scenario, so that a player that
//! seeks anywhere finds it in the chunk it reads, and closes at [`CHUNK_BYTES`] of messages.
//! The first chunk holds the channels, the config and the scenario alone and is closed at
//! once ([`ChunkedWriter::close_first_chunk`]), so that a recording cut short keeps them.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use super::McapLogError;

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

/// Simulated time in nanoseconds, as MCAP log times.
pub(super) fn nanos(seconds: f64) -> u64 {
    (seconds.max(0.0) * 1e9).round() as u64
}

/// An MCAP file whose chunks each begin with the scenario's message.
pub(super) struct ChunkedWriter {
    writer: mcap::Writer<BufWriter<File>>,
    path: PathBuf,
    sequence: u32,
    /// Message bytes in the open chunk (see [`CHUNK_BYTES`]); `None` before the first.
    chunk: Option<usize>,
    /// The channel every chunk begins with, and its message (the scenario's text).
    lead_channel: u16,
    lead: String,
    /// Channels whose messages go into the first chunk without a lead (the config).
    unled: Vec<u16>,
    /// Message bytes a chunk holds: [`CHUNK_BYTES`], or more for a large scenario.
    chunk_limit: usize,
}

impl ChunkedWriter {
    /// Creates `path` as an LZ4-compressed MCAP file whose chunks this writer closes.
    pub fn create(path: &Path) -> Result<Self, McapLogError> {
        let file = File::create(path).map_err(|source| McapLogError::Create {
            path: path.to_path_buf(),
            source,
        })?;
        let options = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Lz4))
            .profile("")
            // Chunks are closed here, at CHUNK_BYTES, so each can begin with the scenario.
            .chunk_size(None)
            .library(concat!("swarm ", env!("CARGO_PKG_VERSION")));
        let created = options.create(BufWriter::new(file));
        let writer = created.map_err(|source| McapLogError::Write {
            path: path.to_path_buf(),
            source,
        })?;
        Ok(Self {
            writer,
            path: path.to_path_buf(),
            sequence: 0,
            chunk: None,
            lead_channel: 0,
            lead: String::new(),
            unled: Vec::new(),
            chunk_limit: CHUNK_BYTES,
        })
    }

    /// The error of a failed write to this file.
    pub fn fail(&self) -> impl FnOnce(mcap::McapError) -> McapLogError + '_ {
        move |source| McapLogError::Write {
            path: self.path.clone(),
            source,
        }
    }

    /// Adds a channel on `topic` with a JSON schema `name`/`text` and JSON messages.
    pub fn json_channel(
        &mut self,
        topic: &str,
        name: &str,
        text: &str,
    ) -> Result<u16, McapLogError> {
        let none = BTreeMap::new();
        let added = self
            .writer
            .add_schema(name, "jsonschema", text.as_bytes())
            .and_then(|schema| self.writer.add_channel(schema, topic, "json", &none));
        added.map_err(self.fail())
    }

    /// Says that every chunk begins with `message` on `channel`, and which channels may be
    /// written into the first chunk before it (`unled`).
    pub fn lead_with(&mut self, channel: u16, message: String, unled: &[u16]) {
        self.chunk_limit = CHUNK_BYTES.max(SCENARIO_SHARE * message.len());
        self.lead_channel = channel;
        self.lead = message;
        self.unled = unled.to_vec();
    }

    /// Writes the lead message and closes the first chunk.
    pub fn close_first_chunk(&mut self) -> Result<(), McapLogError> {
        let lead = std::mem::take(&mut self.lead);
        let written = self.write(self.lead_channel, 0.0, lead.as_bytes());
        self.lead = lead;
        written?;
        let flushed = self.writer.flush();
        flushed.map_err(self.fail())?;
        self.chunk = None;
        Ok(())
    }

    /// Writes one message; one that would take the open chunk past [`CHUNK_BYTES`] closes it
    /// and starts the next with the lead message.
    pub fn write(&mut self, channel: u16, seconds: f64, data: &[u8]) -> Result<(), McapLogError> {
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
                if channel != self.lead_channel && !self.unled.contains(&channel) {
                    self.begin_chunk(seconds)?;
                }
                self.chunk = Some(self.chunk.unwrap_or(0) + size);
            }
        }
        self.message(channel, seconds, data)
    }

    /// Starts a chunk with the lead message, at `seconds`.
    fn begin_chunk(&mut self, seconds: f64) -> Result<(), McapLogError> {
        let text = std::mem::take(&mut self.lead);
        let written = self.message(self.lead_channel, seconds, text.as_bytes());
        self.chunk = Some(MESSAGE_RECORD + text.len());
        self.lead = text;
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

    /// Writes the summary and closes the file.
    pub fn finish(mut self) -> Result<(), McapLogError> {
        let result = self.writer.finish();
        result.map(|_| ()).map_err(|source| McapLogError::Write {
            path: self.path.clone(),
            source,
        })
    }
}
