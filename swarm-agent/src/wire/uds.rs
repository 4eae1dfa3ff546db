//! The Unix-socket transport's datagrams: an observation is its header's and entries'
//! `repr(C)` bytes; an agent's datagram is a tag, its robot index and, for a command, the
//! command's bytes. Native endianness (both ends are on one machine).

use crate::wire::messages::{Command, Neighbour, ObservationHeader};

/// Why a datagram was refused: its size or tag does not fit any frame of this transport.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DecodeError {
    /// An observation datagram is shorter than a header, or its entries are not whole.
    #[error("observation datagram of {0} bytes is malformed")]
    MalformedObservation(usize),
    /// An observation's header counts a different number of entries than it carries.
    #[error("observation datagram says {said} entries but holds {held}")]
    EntryCount {
        /// Entries the header says.
        said: u32,
        /// Entries the datagram holds.
        held: usize,
    },
    /// An agent's datagram is shorter than a tag and a robot index.
    #[error("agent datagram of {0} bytes is too short")]
    ShortAgentDatagram(usize),
    /// An agent's datagram has an unknown tag, or a size that does not fit its tag.
    #[error("agent datagram with tag {tag:#x} and {len} bytes is not understood")]
    UnknownAgentDatagram {
        /// The datagram's tag.
        tag: u32,
        /// The datagram's size.
        len: usize,
    },
}

/// The receive buffer an agent needs for any observation datagram of a run of up to 5,000
/// robots and obstacles, with a unicycle's or double integrator's motion entries and self
/// entry (512 KiB; docs/PROTOCOL.md §7).
pub const MAX_OBSERVATION_DATAGRAM: usize = 1 << 19;

/// Frame tag of an agent's hello (it is listening).
pub const HELLO: u32 = 0x4845_4c4f;
/// Frame tag of a command.
pub const COMMAND: u32 = 0x434d_4e44;

/// Encodes an observation datagram: header, then the entries, as their `repr(C)` bytes.
pub fn encode_observation(buf: &mut Vec<u8>, header: &ObservationHeader, entries: &[Neighbour]) {
    buf.clear();
    buf.extend_from_slice(bytemuck::bytes_of(header));
    buf.extend_from_slice(bytemuck::cast_slice(entries));
}

/// Decodes an observation datagram, refusing one of the wrong size.
pub fn decode_observation(
    bytes: &[u8],
    entries: &mut Vec<Neighbour>,
) -> Result<ObservationHeader, DecodeError> {
    let h = std::mem::size_of::<ObservationHeader>();
    let e = std::mem::size_of::<Neighbour>();
    if bytes.len() < h || !(bytes.len() - h).is_multiple_of(e) {
        return Err(DecodeError::MalformedObservation(bytes.len()));
    }
    let header: ObservationHeader = bytemuck::pod_read_unaligned(&bytes[..h]);
    if header.entries as usize != (bytes.len() - h) / e {
        return Err(DecodeError::EntryCount {
            said: header.entries,
            held: (bytes.len() - h) / e,
        });
    }
    entries.clear();
    entries.extend(
        bytes[h..]
            .chunks_exact(e)
            .map(bytemuck::pod_read_unaligned::<Neighbour>),
    );
    Ok(header)
}

/// Encodes a command datagram: tag, robot index, command.
pub fn encode_command(buf: &mut Vec<u8>, index: u32, command: &Command) {
    buf.clear();
    buf.extend_from_slice(&COMMAND.to_ne_bytes());
    buf.extend_from_slice(&index.to_ne_bytes());
    buf.extend_from_slice(bytemuck::bytes_of(command));
}

/// A datagram an agent sends the world.
pub enum FromAgent {
    /// The agent with this index is listening.
    Hello(usize),
    /// A command from the agent with this index.
    Command(usize, Command),
}

impl DecodeError {
    /// The kind of defect, as a short fixed phrase (the key of a refusal tally).
    pub fn kind(&self) -> &'static str {
        match self {
            Self::MalformedObservation(_) => "malformed observation datagram",
            Self::EntryCount { .. } => "observation entry count mismatch",
            Self::ShortAgentDatagram(_) => "agent datagram too short",
            Self::UnknownAgentDatagram { .. } => "agent datagram not understood",
        }
    }
}

/// Decodes a datagram sent by an agent.
pub fn decode_from_agent(bytes: &[u8]) -> Result<FromAgent, DecodeError> {
    if bytes.len() < 8 {
        return Err(DecodeError::ShortAgentDatagram(bytes.len()));
    }
    let tag = u32::from_ne_bytes(bytes[0..4].try_into().expect("4 bytes"));
    let index = u32::from_ne_bytes(bytes[4..8].try_into().expect("4 bytes")) as usize;
    match tag {
        HELLO if bytes.len() == 8 => Ok(FromAgent::Hello(index)),
        COMMAND if bytes.len() == 8 + std::mem::size_of::<Command>() => Ok(FromAgent::Command(
            index,
            bytemuck::pod_read_unaligned(&bytes[8..]),
        )),
        _ => Err(DecodeError::UnknownAgentDatagram {
            tag,
            len: bytes.len(),
        }),
    }
}

/// Encodes an agent's hello.
pub fn encode_hello(index: u32) -> [u8; 8] {
    let mut out = [0u8; 8];
    out[..4].copy_from_slice(&HELLO.to_ne_bytes());
    out[4..].copy_from_slice(&index.to_ne_bytes());
    out
}
