//! The futex path's commands: each agent writes its latest [`Command`] into a blackboard of
//! its own (`swarm/agent/i/cmd-board`, one writer, one reader), and the world, woken by the
//! countdown once every expected agent has answered, reads each board once and hands on a
//! command it has not taken before, whatever its tick (the real-time world may still apply
//! a late answer). A write is a
//! store into a lock-free cell and a read a load of it; the command queue it replaces cost a
//! loan, a send and a reclaim per command in the agent and a receive and a release in the
//! world (the A/B is in BENCHMARKS.md, "Ideas tried", commit 3e2e624).
//!
//! **Ordering.** The agent writes its board (a release store) before it counts itself off
//! the countdown (an acquire-release compare-and-swap), and the world reads the countdown
//! (acquire) before it reads the boards, so a world that sees an agent counted off sees
//! that agent's command.
//!
//! **Restarts.** A board's cell admits one writing handle at a time, marked by a flag in
//! shared memory that only the handle's drop clears. An agent killed with SIGKILL leaves it
//! set, so a board has [`COMMAND_CELLS`] cells: an agent writes the first cell no
//! predecessor holds, and the world, when the cell it reads holds nothing for the tick it
//! waits for, moves on to the last cell that has been written (a successor's). Only an agent
//! whose every cell is held by killed predecessors, or a program built against a library
//! without boards, sends its commands through the command queue (`swarm/agent/i/cmd`),
//! which the world reads for every robot whose board holds nothing for the tick it waits
//! for.

use iceoryx2::port::reader::{EntryHandle, EntryHandleError, Reader, ReaderCreateError};
use iceoryx2::port::writer::{EntryHandleMut, EntryHandleMutError, Writer, WriterCreateError};
use iceoryx2::prelude::*;

use std::cell::Cell;

use crate::transport::services::{self, CommandBoard, ServiceError, COMMAND_CELLS, NO_COMMAND_YET};
use crate::wire::messages::Command;

/// Why the world could not set up a robot's command board.
#[derive(Debug, thiserror::Error)]
pub enum BoardError {
    /// The blackboard service could not be created or opened.
    #[error(transparent)]
    Service(#[from] ServiceError),
    /// The board's reader could not be created.
    #[error("reader of {service}")]
    Reader {
        /// The service name.
        service: String,
        /// iceoryx2's reason.
        #[source]
        source: ReaderCreateError,
    },
    /// The reader's handle on one of the board's cells could not be created.
    #[error("reader of {service}: a cell's handle")]
    ReaderEntry {
        /// The service name.
        service: String,
        /// iceoryx2's reason.
        #[source]
        source: EntryHandleError,
    },
    /// Another process already holds the board's one writer: it writes as this robot.
    #[error("writer of robot {robot}'s command board (is another process writing as this robot?)")]
    Writer {
        /// The robot id.
        robot: u32,
        /// What iceoryx2 said.
        #[source]
        source: WriterCreateError,
    },
}

/// The world's end of one robot's board: the latest command its agent wrote.
pub struct BoardReader {
    // Dropped in this order: the entries before the reader before the service.
    /// One per cell, in key order.
    cells: Vec<EntryHandle<ipc::Service, u64, Command>>,
    /// The cell of the robot's current agent, as far as the world has seen.
    current: Cell<usize>,
    _reader: Reader<ipc::Service, u64>,
    _service: CommandBoard,
}

impl BoardReader {
    /// Creates robot `id`'s board (world, before any agent starts) and its one reader.
    pub fn create(node: &Node<ipc::Service>, id: u32) -> Result<Self, BoardError> {
        let service = services::create_command_board(node, id)?;
        let name = || crate::wire::names::service::command_board(id);
        let reader = service
            .reader_builder()
            .create()
            .map_err(|source| BoardError::Reader {
                service: name(),
                source,
            })?;
        let cells = (0..COMMAND_CELLS)
            .map(|cell| reader.entry::<Command>(&cell))
            .collect::<Result<_, _>>()
            .map_err(|source| BoardError::ReaderEntry {
                service: name(),
                source,
            })?;
        Ok(Self {
            cells,
            current: Cell::new(0),
            _reader: reader,
            _service: service,
        })
    }

    /// The latest command of the robot's current agent ([`NO_COMMAND_YET`] before the
    /// first), read while the world waits for the answers to tick `awaited`. One cell is
    /// read when it holds that answer; otherwise the later cells are looked at, and the last
    /// one written (a restarted agent's) becomes the current cell.
    pub fn latest(&self, awaited: u64) -> Command {
        let current = self.current.get();
        let command = *self.cells[current].get();
        if command.tick == awaited {
            return command;
        }
        for later in (current + 1..self.cells.len()).rev() {
            let successor = *self.cells[later].get();
            if successor.tick != NO_COMMAND_YET.tick {
                self.current.set(later);
                return successor;
            }
        }
        command
    }
}

/// An agent's end of its board.
pub struct BoardWriter {
    // Dropped in this order: the entry (clearing the writing flag) before the writer.
    entry: EntryHandleMut<ipc::Service, u64, Command>,
    _writer: Writer<ipc::Service, u64>,
    _service: CommandBoard,
}

impl BoardWriter {
    /// Opens robot `id`'s board for writing, in the first cell no killed predecessor still
    /// holds. `Ok(None)` when the agent must use the command queue instead: the run has no
    /// board (an event-path world or an older one) or every cell is held. Fails when another
    /// live process holds the writer.
    pub fn open(node: &Node<ipc::Service>, id: u32) -> Result<Option<Self>, BoardError> {
        let service = match services::open_command_board(node, id) {
            Ok(service) => service,
            Err(e) => {
                tracing::info!(robot = id, error = %e, "no command board; commands go through the queue");
                return Ok(None);
            }
        };
        let writer = service
            .writer_builder()
            .create()
            .map_err(|source| BoardError::Writer { robot: id, source })?;
        match first_free_cell(&writer) {
            Some((cell, entry)) => {
                if cell > 0 {
                    tracing::info!(
                        robot = id,
                        cell,
                        "command board: the cells before this one are still held by killed predecessors"
                    );
                }
                Ok(Some(Self {
                    entry,
                    _writer: writer,
                    _service: service,
                }))
            }
            None => {
                tracing::info!(
                    robot = id,
                    "every cell of the command board is held by a killed predecessor; commands go through the queue"
                );
                Ok(None)
            }
        }
    }

    /// Makes `command` the board's latest.
    pub fn write(&self, command: Command) {
        self.entry.update_with_copy(command);
    }
}

/// The first cell of `writer`'s board that no handle holds, with its handle.
fn first_free_cell(
    writer: &Writer<ipc::Service, u64>,
) -> Option<(u64, EntryHandleMut<ipc::Service, u64, Command>)> {
    for cell in 0..COMMAND_CELLS {
        match writer.entry::<Command>(&cell) {
            Ok(entry) => return Some((cell, entry)),
            Err(EntryHandleMutError::HandleAlreadyExists) => {}
            // A board of fewer cells (an older world's).
            Err(EntryHandleMutError::EntryDoesNotExist) => break,
        }
    }
    None
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::transport::namespace::Namespace;

    /// A node of its own namespace (no signal handlers: the test process keeps Ctrl-C).
    pub(crate) fn node(ns: &Namespace, name: &str) -> Node<ipc::Service> {
        NodeBuilder::new()
            .name(&NodeName::new(name).unwrap())
            .config(&ns.config().unwrap())
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<ipc::Service>()
            .unwrap()
    }

    /// A namespace of this test's own, removed when dropped, even by a failing assertion.
    pub(crate) struct Scratch(pub(crate) Namespace);

    impl Scratch {
        /// The namespace `swt_<tag><pid>_` (prefix) under the temporary directory (root).
        pub(crate) fn new(tag: &str) -> Self {
            let id = std::process::id();
            Self(Namespace {
                prefix: format!("swt_{tag}{id}_"),
                root: std::env::temp_dir().join(format!("swt_{tag}{id}")),
            })
        }
    }

    impl Drop for Scratch {
        fn drop(&mut self) {
            for f in self.0.shm_files() {
                let _ = std::fs::remove_file(f);
            }
            let _ = std::fs::remove_dir_all(&self.0.root);
        }
    }

    fn command(tick: u64) -> Command {
        Command {
            tick,
            velocity: [tick as f64, -1.0],
            observation_received_ns: 0,
            sent_ns: 0,
        }
    }

    #[test]
    fn the_world_reads_what_the_one_writer_wrote_and_a_second_writer_is_refused() {
        let scratch = Scratch::new("board");
        let ns = &scratch.0;
        {
            let world = node(ns, "world");
            let agent = node(ns, "agent-7");
            let reader = BoardReader::create(&world, 7).unwrap();
            assert_eq!(
                reader.latest(0).tick,
                u64::MAX,
                "before the first write: no answer to any tick, tick 0 included"
            );
            let writer = BoardWriter::open(&agent, 7)
                .unwrap()
                .expect("the board is free");
            writer.write(command(41));
            writer.write(command(42));
            assert_eq!(reader.latest(42), command(42));

            let impostor = node(ns, "impostor");
            assert!(
                matches!(
                    BoardWriter::open(&impostor, 7),
                    Err(BoardError::Writer {
                        robot: 7,
                        source: WriterCreateError::ExceedsMaxSupportedWriters
                    })
                ),
                "a second writer was allowed"
            );
            // A writer that went away cleanly frees the board for its successor.
            drop(writer);
            let successor = BoardWriter::open(&agent, 7)
                .unwrap()
                .expect("freed on drop");
            successor.write(command(43));
            assert_eq!(reader.latest(43), command(43));
            // A run without boards (the event path) sends commands through the queue.
            assert!(BoardWriter::open(&agent, 8).unwrap().is_none());
        }
        // Every service file went with its last handle; iceoryx2 keeps the prefix's global
        // management file until the namespace is removed (as the supervisor does at the end).
        let left: Vec<_> = ns
            .shm_files()
            .into_iter()
            .filter(|f| !f.to_string_lossy().ends_with(".global_mgmt"))
            .collect();
        assert!(left.is_empty(), "left in /dev/shm: {left:?}");
    }

    #[test]
    fn a_successor_writes_the_first_free_cell_and_the_world_follows_it() {
        let scratch = Scratch::new("cells");
        let ns = &scratch.0;
        let world = node(ns, "world");
        let agent = node(ns, "agent-3");
        let reader = BoardReader::create(&world, 3).unwrap();
        let board = services::open_command_board(&agent, 3).unwrap();
        let writer = board.writer_builder().create().unwrap();
        // Each handle kept stands for a killed agent's cell: its mark is never cleared.
        let mut held = Vec::new();
        for cell in 0..COMMAND_CELLS {
            let (free, entry) = first_free_cell(&writer).expect("a free cell");
            assert_eq!(free, cell);
            let tick = 100 * cell;
            if cell > 0 {
                // Opened, nothing written yet: the world still reads the killed agent's
                // last command and does not take the empty cell for an answer.
                assert_eq!(reader.latest(tick), command(tick - 99));
            }
            entry.update_with_copy(command(tick));
            assert_eq!(reader.latest(tick), command(tick), "cell {cell}");
            entry.update_with_copy(command(tick + 1));
            assert_eq!(reader.latest(tick + 2), command(tick + 1), "cell {cell}");
            held.push(entry);
        }
        assert!(first_free_cell(&writer).is_none(), "every cell is held");
        // The world stays with the last cell written, even if an earlier one changes.
        held[0].update_with_copy(command(7));
        assert_eq!(reader.latest(500), command(301));
    }
}
