//! The futex path's observations on iceoryx2's blackboard: each robot has a board of its own
//! (`swarm/agent/I/obs-board`, one cell, the world its one writer), and the world writes a
//! robot's observation into that cell **only while the robot's agent holds a reader of the
//! board**; otherwise the observation goes through the robot's queue (`swarm/agent/I/obs`),
//! as it does for every robot on the event path. So a program that never opens the board
//! (written against an earlier library, or to docs/PROTOCOL.md without it) is served
//! through the queue, and an agent that opens it reads the cell.
//!
//! A write is a copy into a lock-free cell and a read a copy out of it; the queue costs a
//! loan, a send and a reclaim per observation in the world and a receive and a release in
//! the agent (the A/B is in docs/guides/benchmark.md, "The floor gap").
//!
//! **Long observations.** A cell holds up to [`BOARD_ENTRIES`] entries. A longer observation
//! goes through the queue: the world sends the sample first and then writes the cell with
//! the header alone and `in_queue = 1`, so an agent that finds the mark finds the sample.
//!
//! **Which tick.** The cell's `header.tick` is the tick it holds (2⁶⁴−1 before the first
//! write). The world writes the cell before it bumps the tick-sync file's `generation`; an
//! agent reads `generation`, then the cell, and answers a tick it has not answered before.
//! An agent that opens the board takes the tick the cell holds then as seen (a restarted
//! agent does not answer its predecessor's observation), and when the cell holds nothing new
//! it looks at its queue too, so it is served whichever way the world sends.

use iceoryx2::port::reader::{EntryHandle, Reader};
use iceoryx2::port::writer::{EntryHandleMut, Writer};
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::blackboard;

use std::cell::Cell;

use crate::transport::services::ServiceError;
use crate::wire::messages::{Neighbour, ObservationHeader};
use crate::wire::names::service;

/// Entries a board cell holds; a longer observation goes through the queue.
pub const BOARD_ENTRIES: usize = 8;

/// The environment variable that turns the board off: `queue` sends every observation
/// through the queue (the world creates no boards; the built-in agent opens none), `board`
/// or unset uses the boards on the futex path. The supervisor's environment reaches the
/// world and every agent, so `SWARM_OBSERVATIONS=queue supervisor bench …` measures the
/// queue path.
pub const ENV_OBSERVATIONS: &str = "SWARM_OBSERVATIONS";

/// The key of the board's one cell.
const CELL: u64 = 0;

/// A robot's board cell: its latest observation.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend, bytemuck::Pod, bytemuck::Zeroable)]
#[type_name("swarm::BoardObservation")]
#[repr(C)]
pub struct BoardObservation {
    /// The observation's header; `tick` is 2⁶⁴−1 before the world's first write.
    pub header: ObservationHeader,
    /// 1: the entries are in the robot's observation queue, not here.
    pub in_queue: u32,
    /// Zero.
    pub reserved: u32,
    /// The first `header.entries` are the observation's; the rest are zero.
    pub entries: [Neighbour; BOARD_ENTRIES],
}

/// A cell's value before the world's first write.
fn empty() -> BoardObservation {
    let mut value: BoardObservation = bytemuck::Zeroable::zeroed();
    value.header.tick = u64::MAX;
    value
}

/// Whether the boards are on, from [`ENV_OBSERVATIONS`] as `get` gives it; `Err` holds a
/// value that is neither `board` nor `queue`.
pub fn boards_on(get: impl Fn(&str) -> Option<String>) -> Result<bool, String> {
    match get(ENV_OBSERVATIONS).as_deref() {
        None | Some("board") => Ok(true),
        Some("queue") => Ok(false),
        Some(other) => Err(other.to_string()),
    }
}

/// The port factory of a robot's observation board.
pub type ObservationBoard = blackboard::PortFactory<ipc::Service, u64>;

/// Why a board could not be set up: iceoryx2's reason, with the service named.
pub type BoardSetupError = Box<dyn std::error::Error + Send + Sync>;

fn service_name(id: u32) -> Result<(String, ServiceName), ServiceError> {
    let n = service::observation_board(id);
    let name = ServiceName::new(&n).map_err(|source| ServiceError::Name {
        service: n.clone(),
        source,
    })?;
    Ok((n, name))
}

/// The world's end of robot `id`'s board: its writer and the cell.
pub struct ObservationWriter {
    // Dropped in this order: the entry before the writer before the service.
    cell: EntryHandleMut<ipc::Service, u64, BoardObservation>,
    _writer: Writer<ipc::Service, u64>,
    service: ObservationBoard,
    /// Whether the last observation went to the cell (for the log when that changes).
    on_board: Cell<Option<bool>>,
}

impl ObservationWriter {
    /// Creates robot `id`'s board (world, before the robot's observation service, so an
    /// agent that finds that service finds the board) and its one writer. Up to two
    /// readers: an agent and a successor started before the supervisor removed a killed
    /// one's ports.
    pub fn create(node: &Node<ipc::Service>, id: u32) -> Result<Self, BoardSetupError> {
        let (n, name) = service_name(id)?;
        let service = node
            .service_builder(&name)
            .blackboard_creator::<u64>()
            .max_readers(2)
            .max_nodes(4)
            .add::<BoardObservation>(CELL, empty())
            .create()
            .map_err(|source| ServiceError::CreateBlackboard { service: n, source })?;
        let writer = service.writer_builder().create()?;
        let cell = writer.entry::<BoardObservation>(&CELL)?;
        Ok(Self {
            cell,
            _writer: writer,
            service,
            on_board: Cell::new(None),
        })
    }

    /// Whether the robot's agent reads the board (holds a reader of it): only then does
    /// its observation go to the cell. One load of a counter in shared memory.
    pub fn read_by_agent(&self) -> bool {
        self.service.dynamic_config().number_of_readers() > 0
    }

    /// Sends robot `id`'s observation: into the cell when the agent reads the board and it
    /// fits, else through `queue` (the robot's queue), then, if the agent reads the board,
    /// marks the cell. Logs the robot's way when it changes.
    pub fn send<E>(
        &self,
        id: u32,
        header: &ObservationHeader,
        entries: &[Neighbour],
        queue: impl FnOnce() -> Result<(), E>,
    ) -> Result<(), E> {
        let read = self.read_by_agent();
        if self.on_board.replace(Some(read)) != Some(read) {
            let way = if read { "its board" } else { "its queue" };
            tracing::info!(robot = id, "observations go through {way}");
        }
        if read && entries.len() <= BOARD_ENTRIES {
            self.write(header, entries);
            return Ok(());
        }
        queue()?;
        if read {
            self.mark_queued(header);
        }
        Ok(())
    }

    /// Writes the observation into the cell; `entries` has at most [`BOARD_ENTRIES`].
    fn write(&self, header: &ObservationHeader, entries: &[Neighbour]) {
        let mut value = empty();
        value.header = *header;
        value.entries[..entries.len()].copy_from_slice(entries);
        self.cell.update_with_copy(value);
    }

    /// Marks the cell: the observation `header` was sent through the queue (after the send).
    fn mark_queued(&self, header: &ObservationHeader) {
        let mut value = empty();
        value.header = *header;
        value.in_queue = 1;
        self.cell.update_with_copy(value);
    }
}

/// An agent's end of its robot's board: the cell, and the tick last taken from it.
pub struct ObservationCell {
    // Dropped in this order: the entry before the reader before the service.
    cell: EntryHandle<ipc::Service, u64, BoardObservation>,
    _reader: Reader<ipc::Service, u64>,
    _service: ObservationBoard,
    taken: Cell<u64>,
}

/// What a look at the cell found.
// Returned by value once a tick and matched at once: a box would allocate every tick.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Found {
    /// Nothing since the last look: look at the queue (the world may send there).
    Nothing,
    /// A new observation, whole in the cell.
    Observation(BoardObservation),
    /// A new observation, in the queue.
    InQueue,
}

impl ObservationCell {
    /// Opens robot `id`'s board and its cell. `Ok(None)`: the run has none (the world runs
    /// the event path, has the boards off, or was built without them), and every
    /// observation comes through the queue. `Err`: the board is there but this process
    /// cannot read it (both readers taken: a killed predecessor's are still there).
    pub fn open(node: &Node<ipc::Service>, id: u32) -> Result<Option<Self>, BoardSetupError> {
        let (n, name) = service_name(id)?;
        let service = match node
            .service_builder(&name)
            .blackboard_opener::<u64>()
            .open()
        {
            Ok(service) => service,
            Err(source) => {
                let e = ServiceError::OpenBlackboard { service: n, source };
                if e.is_missing() {
                    return Ok(None);
                }
                return Err(e.into());
            }
        };
        let reader = service.reader_builder().create()?;
        let cell = reader.entry::<BoardObservation>(&CELL)?;
        let taken = Cell::new(cell.get().header.tick);
        Ok(Some(Self {
            cell,
            _reader: reader,
            _service: service,
            taken,
        }))
    }

    /// Looks at the cell once.
    pub fn look(&self) -> Found {
        let value = *self.cell.get();
        if value.header.tick == u64::MAX || value.header.tick == self.taken.get() {
            return Found::Nothing;
        }
        self.taken.set(value.header.tick);
        if value.in_queue != 0 {
            Found::InQueue
        } else {
            Found::Observation(value)
        }
    }
}

impl BoardObservation {
    /// The observation's entries.
    pub fn entries(&self) -> &[Neighbour] {
        &self.entries[..(self.header.entries as usize).min(BOARD_ENTRIES)]
    }
}

#[cfg(test)]
#[path = "observation_board_tests.rs"]
mod tests;
