//! How the world and its agents exchange observations and commands: the interface both
//! transports implement (iceoryx2 shared memory, the default, and Unix datagram sockets, the
//! baseline the benchmark compares it with), and the datagram framing of the latter.
//!
//! The world's state stream to the supervisor always goes over iceoryx2; only the control
//! loop (observation out, command back) changes with the transport, so a benchmark compares
//! transports and nothing else.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Result};

use crate::wire::{Command, Neighbour, ObservationHeader};

/// Which transport carries the control loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Transport {
    /// iceoryx2 zero-copy shared memory with event notifications (default).
    Iceoryx2,
    /// Unix domain datagram sockets: one copy into the kernel and one out, per message.
    Uds,
}

/// How a process waits for its next message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum WaitMode {
    /// Block in the kernel until woken (WaitSet or blocking receive): no CPU while idle.
    Event,
    /// Busy-poll: lowest latency, one core burnt per waiting process (few agents only).
    Spin,
    /// Busy-poll for up to [`SPIN_BUDGET`], then block: the latency of spinning when the
    /// answer comes fast, without burning a core while idle (where a core is free per process).
    Adaptive,
}

/// How long [`WaitMode::Adaptive`] polls before it blocks.
pub const SPIN_BUDGET: std::time::Duration = std::time::Duration::from_micros(50);

/// Whether a receive error only means "nothing yet" (no data, a timeout, or a signal).
pub fn is_idle(err: &std::io::Error) -> bool {
    matches!(
        err.kind(),
        std::io::ErrorKind::WouldBlock
            | std::io::ErrorKind::TimedOut
            | std::io::ErrorKind::Interrupted
    )
}

/// Receives one datagram without blocking (MSG_DONTWAIT), whatever the socket's mode.
pub fn try_recv(
    socket: &std::os::unix::net::UnixDatagram,
    buf: &mut [u8],
) -> std::io::Result<Option<usize>> {
    use std::os::fd::AsRawFd;
    // SAFETY: recv writes at most buf.len() bytes into buf, which we own.
    let n = unsafe {
        libc::recv(
            socket.as_raw_fd(),
            buf.as_mut_ptr().cast(),
            buf.len(),
            libc::MSG_DONTWAIT,
        )
    };
    if n >= 0 {
        return Ok(Some(n as usize));
    }
    let err = std::io::Error::last_os_error();
    if matches!(
        err.kind(),
        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::Interrupted
    ) {
        Ok(None)
    } else {
        Err(err)
    }
}

/// What a wait for commands ended with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flow {
    /// The caller has what it asked for.
    Done,
    /// The time limit came first.
    TimedOut,
    /// The process was asked to stop (SIGINT/SIGTERM).
    Terminate,
}

/// The world's end of the control loop.
pub trait WorldLink {
    /// Waits until every agent is connected; false if asked to stop first.
    fn wait_for_agents(
        &mut self,
        timeout: std::time::Duration,
        stop: &dyn Fn() -> bool,
    ) -> Result<bool>;
    /// Whether robot index `i` has an agent connected now; the world waits only for those,
    /// so a dead or restarting agent's robot holds still without costing a deadline per
    /// tick. Transports that cannot tell answer true (a missing agent then costs the deadline).
    fn present(&self, _i: usize) -> bool {
        true
    }
    /// Sends robot index `i` its observation and wakes its agent.
    fn send_observation(
        &mut self,
        i: usize,
        header: &ObservationHeader,
        entries: &[Neighbour],
    ) -> Result<()>;
    /// Hands each command that arrives to `on_command(robot index, command)` until that
    /// returns true (the world has what it needs) or `until` passes; `stop()` tells whether
    /// the process was asked to terminate.
    fn receive_commands(
        &mut self,
        until: Instant,
        stop: &dyn Fn() -> bool,
        on_command: &mut dyn FnMut(usize, &Command) -> bool,
    ) -> Result<Flow>;
}

/// An agent's end of the control loop.
pub trait AgentLink {
    /// Answers observations with `respond` until asked to stop.
    fn serve(
        &mut self,
        respond: &mut dyn FnMut(&ObservationHeader, &[Neighbour]) -> Result<Command>,
    ) -> Result<()>;
}

/// Socket directory of a run using Unix datagram sockets (inside the run's iceoryx2 root, so
/// the supervisor's clean-up removes it too).
pub fn uds_dir(root: &Path) -> PathBuf {
    root.join("uds")
}

/// The world's socket.
pub fn uds_world(root: &Path) -> PathBuf {
    uds_dir(root).join("world")
}

/// Agent `index`'s socket.
pub fn uds_agent(root: &Path, index: usize) -> PathBuf {
    uds_dir(root).join(format!("a{index}"))
}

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
pub fn decode_observation(bytes: &[u8], entries: &mut Vec<Neighbour>) -> Result<ObservationHeader> {
    let h = std::mem::size_of::<ObservationHeader>();
    let e = std::mem::size_of::<Neighbour>();
    if bytes.len() < h || !(bytes.len() - h).is_multiple_of(e) {
        bail!("observation datagram of {} bytes is malformed", bytes.len());
    }
    let header: ObservationHeader = bytemuck::pod_read_unaligned(&bytes[..h]);
    if header.entries as usize != (bytes.len() - h) / e {
        bail!(
            "observation datagram says {} entries but holds {}",
            header.entries,
            (bytes.len() - h) / e
        );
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

/// Decodes a datagram sent by an agent.
pub fn decode_from_agent(bytes: &[u8]) -> Result<FromAgent> {
    if bytes.len() < 8 {
        bail!("agent datagram of {} bytes is too short", bytes.len());
    }
    let tag = u32::from_ne_bytes(bytes[0..4].try_into().expect("4 bytes"));
    let index = u32::from_ne_bytes(bytes[4..8].try_into().expect("4 bytes")) as usize;
    match tag {
        HELLO if bytes.len() == 8 => Ok(FromAgent::Hello(index)),
        COMMAND if bytes.len() == 8 + std::mem::size_of::<Command>() => Ok(FromAgent::Command(
            index,
            bytemuck::pod_read_unaligned(&bytes[8..]),
        )),
        _ => bail!(
            "agent datagram with tag {tag:#x} and {} bytes is not understood",
            bytes.len()
        ),
    }
}

/// Encodes an agent's hello.
pub fn encode_hello(index: u32) -> [u8; 8] {
    let mut out = [0u8; 8];
    out[..4].copy_from_slice(&HELLO.to_ne_bytes());
    out[4..].copy_from_slice(&index.to_ne_bytes());
    out
}
