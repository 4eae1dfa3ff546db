//! The observation board's two ends in one process: the world writes a robot's cell only
//! while an agent reads it, and an agent answers each tick the cell holds once.

use super::*;
use crate::transport::command_board::tests::{node, Scratch};

fn header(tick: u64, entries: usize) -> ObservationHeader {
    ObservationHeader {
        tick,
        position: [tick as f64, 1.0],
        entries: entries as u32,
        ..Default::default()
    }
}

/// Sends robot 4's observation through `writer`; true if it went through the queue.
fn queued(writer: &ObservationWriter, tick: u64, entries: &[Neighbour]) -> bool {
    let mut used = false;
    writer
        .send(4, &header(tick, entries.len()), entries, || {
            used = true;
            Ok::<(), ()>(())
        })
        .unwrap();
    used
}

fn neighbours(n: usize) -> Vec<Neighbour> {
    (0..n)
        .map(|k| Neighbour {
            id: k as u32 + 1,
            position: [k as f64, -1.0],
            ..Default::default()
        })
        .collect()
}

#[test]
fn the_world_writes_a_cell_only_while_an_agent_reads_it() {
    let scratch = Scratch::new("obsboard");
    let ns = &scratch.0;
    let world = node(ns, "world");
    let agent = node(ns, "agent-4");
    let writer = ObservationWriter::create(&world, 4).unwrap();
    let entries = neighbours(3);
    assert!(
        queued(&writer, 0, &entries),
        "no reader: the observation goes through the queue"
    );
    let cell = ObservationCell::open(&agent, 4)
        .unwrap()
        .expect("the world created the board");
    assert_eq!(cell.look(), Found::Nothing, "nothing new since it opened");
    assert!(!queued(&writer, 1, &entries), "the agent reads the board");
    let Found::Observation(value) = cell.look() else {
        panic!("tick 1 not found in the cell");
    };
    assert_eq!(value.header, header(1, 3));
    assert_eq!(value.entries(), &entries[..]);
    assert_eq!(cell.look(), Found::Nothing, "tick 1 is answered once");
    // Too long for the cell: the queue carries it, the cell says so.
    assert!(queued(&writer, 2, &neighbours(BOARD_ENTRIES + 1)));
    assert_eq!(cell.look(), Found::InQueue);
    assert_eq!(cell.look(), Found::Nothing);
    // The agent went away: back to the queue.
    drop(cell);
    assert!(queued(&writer, 3, &entries));
}

#[test]
fn an_agent_that_opens_late_skips_what_the_cell_held_and_a_run_without_boards_has_none() {
    let scratch = Scratch::new("obslate");
    let ns = &scratch.0;
    let world = node(ns, "world");
    let agent = node(ns, "agent-5");
    let writer = ObservationWriter::create(&world, 5).unwrap();
    let first = ObservationCell::open(&agent, 5).unwrap().unwrap();
    let send = |tick| writer.send(5, &header(tick, 0), &[], || Err(()));
    send(7).expect("to the board");
    drop(first);
    let cell = ObservationCell::open(&agent, 5).unwrap().unwrap();
    assert_eq!(cell.look(), Found::Nothing, "a predecessor's tick 7");
    send(8).expect("to the board");
    assert!(matches!(cell.look(), Found::Observation(v) if v.header.tick == 8));
    assert!(
        ObservationCell::open(&agent, 6).unwrap().is_none(),
        "robot 6 has no board: its observations come through the queue"
    );
}

#[test]
fn the_switch_reads_board_queue_or_nothing_and_names_anything_else() {
    let env = |v: Option<&'static str>| move |_: &str| v.map(String::from);
    assert_eq!(boards_on(env(None)), Ok(true));
    assert_eq!(boards_on(env(Some("board"))), Ok(true));
    assert_eq!(boards_on(env(Some("queue"))), Ok(false));
    assert_eq!(boards_on(env(Some("Queue"))), Err("Queue".to_string()));
}
