//! The futex path's observations on iceoryx2's blackboard: one service
//! (`swarm/observation-board`), the world its one writer, one cell per robot (key: the
//! robot's index), each holding that robot's latest observation when it has at most
//! [`BOARD_ENTRIES`] entries. A longer observation goes through the robot's observation
//! queue as before, and its cell then holds only its header, marked `in_queue`: the world
//! sends the sample before it writes the cell, and the agent, finding the mark, receives it.
//!
//! A write is a copy into a lock-free cell and a read a copy out of it; the queue costs a
//! loan, a send and a reclaim per observation in the world and a receive and a release in
//! the agent.

use iceoryx2::port::reader::{EntryHandle, Reader};
use iceoryx2::port::writer::{EntryHandleMut, Writer};
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::blackboard;

use crate::transport::services::ServiceError;
use crate::wire::messages::{Neighbour, ObservationHeader};

/// Entries a board cell holds; a longer observation goes through the queue.
pub const BOARD_ENTRIES: usize = 8;

/// The service's name.
pub const OBSERVATION_BOARD: &str = "swarm/observation-board";

/// One robot's cell: its latest observation.
#[derive(Debug, Default, Clone, Copy, ZeroCopySend)]
#[type_name("swarm::BoardObservation")]
#[repr(C)]
pub struct BoardObservation {
    /// The observation's header (`tick` is `u64::MAX` before the first).
    pub header: ObservationHeader,
    /// 1: the entries are in the robot's observation queue, not here.
    pub in_queue: u32,
    _pad: u32,
    /// The first `header.entries` are the observation's.
    pub entries: [Neighbour; BOARD_ENTRIES],
}

/// A cell's value before the world's first write.
const EMPTY: BoardObservation = BoardObservation {
    header: ObservationHeader {
        tick: u64::MAX,
        position: [0.0; 2],
        goal: [0.0; 2],
        has_goal: 0,
        entries: 0,
        sent_ns: 0,
    },
    in_queue: 0,
    _pad: 0,
    entries: [Neighbour {
        id: 0,
        flags: 0,
        position: [0.0; 2],
        radius: 0.0,
        offset: [0.0; 2],
    }; BOARD_ENTRIES],
};

/// Why the board could not be set up.
pub type BoxError = Box<dyn std::error::Error + Send + Sync>;

/// The board's port factory.
pub type ObservationBoard = blackboard::PortFactory<ipc::Service, u64>;

fn service_name() -> Result<ServiceName, ServiceError> {
    ServiceName::new(OBSERVATION_BOARD).map_err(|source| ServiceError::Name {
        service: OBSERVATION_BOARD.to_string(),
        source,
    })
}

/// The world's end: the writer and each robot's cell.
pub struct ObservationWriter {
    cells: Vec<EntryHandleMut<ipc::Service, u64, BoardObservation>>,
    _writer: Writer<ipc::Service, u64>,
    _service: ObservationBoard,
}

impl ObservationWriter {
    /// Creates the board for `robots` robots (world, before any robot's observation
    /// service) and its writer.
    pub fn create(node: &Node<ipc::Service>, robots: usize) -> Result<Self, BoxError> {
        let mut creator = node
            .service_builder(&service_name()?)
            .blackboard_creator::<u64>()
            .max_readers(2 * robots + 2)
            .max_nodes(2 * robots + 4);
        for i in 0..robots {
            creator = creator.add::<BoardObservation>(i as u64, EMPTY);
        }
        let service = creator
            .create()
            .map_err(|source| ServiceError::CreateBlackboard {
                service: OBSERVATION_BOARD.to_string(),
                source,
            })?;
        let writer = service.writer_builder().create()?;
        let cells = (0..robots)
            .map(|i| writer.entry::<BoardObservation>(&(i as u64)))
            .collect::<Result<_, _>>()?;
        Ok(Self {
            cells,
            _writer: writer,
            _service: service,
        })
    }

    /// Writes robot `i`'s observation into its cell if it fits; false when it does not
    /// (the caller sends it through the queue, then calls [`Self::mark_queued`]).
    pub fn write(&self, i: usize, header: &ObservationHeader, entries: &[Neighbour]) -> bool {
        if entries.len() > BOARD_ENTRIES {
            return false;
        }
        let mut value = BoardObservation {
            header: *header,
            ..EMPTY
        };
        value.entries[..entries.len()].copy_from_slice(entries);
        self.cells[i].update_with_copy(value);
        true
    }

    /// Marks robot `i`'s cell: its observation `header` is in the queue.
    pub fn mark_queued(&self, i: usize, header: &ObservationHeader) {
        self.cells[i].update_with_copy(BoardObservation {
            header: *header,
            in_queue: 1,
            ..EMPTY
        });
    }
}

/// An agent's end: its robot's cell.
pub struct ObservationCell {
    cell: EntryHandle<ipc::Service, u64, BoardObservation>,
    _reader: Reader<ipc::Service, u64>,
    _service: ObservationBoard,
}

impl ObservationCell {
    /// Opens robot index `index`'s cell; `None` when the run has no board (an event-path
    /// world) or no reader can be had.
    pub fn open(node: &Node<ipc::Service>, index: usize) -> Option<Self> {
        let service = node
            .service_builder(&service_name().ok()?)
            .blackboard_opener::<u64>()
            .open()
            .ok()?;
        let reader = service.reader_builder().create().ok()?;
        let cell = reader.entry::<BoardObservation>(&(index as u64)).ok()?;
        Some(Self {
            cell,
            _reader: reader,
            _service: service,
        })
    }

    /// The cell's latest observation.
    pub fn latest(&self) -> BoardObservation {
        *self.cell.get()
    }
}
