//! docs/PROTOCOL.md cannot drift from the code: every layout table it has is read here and
//! checked, offset by offset and size by size, against the Rust types that are sent.

use std::collections::BTreeMap;
use std::mem::{align_of, offset_of, size_of};

use swarm::transport::observation_board::{BoardObservation, BOARD_ENTRIES, ENV_OBSERVATIONS};
use swarm::transport::protocol::PROTOCOL_VERSION;
use swarm::wire::bridge::{HostBeat, Stop, WorldBeat, HEADER_LEN, VERSION};
use swarm::wire::messages::{Command, Neighbour, ObservationHeader, RobotState, StateHeader};
use swarm::wire::uds::{COMMAND, HELLO};

/// One documented layout: its size and alignment from the heading, field → offset from rows.
#[derive(Debug, Default)]
struct Documented {
    size: usize,
    align: Option<usize>,
    fields: Vec<(String, usize)>,
}

/// Reads every `### Name (S bytes[, alignment A])` section and its `| offset | field |` rows.
fn documented() -> BTreeMap<String, Documented> {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/PROTOCOL.md"))
        .expect("docs/PROTOCOL.md is readable");
    let mut out = BTreeMap::new();
    let mut current: Option<String> = None;
    for line in text.lines() {
        if let Some(rest) = line.strip_prefix("### ") {
            current = None;
            let Some((title, paren)) = rest.split_once(" (") else {
                continue;
            };
            let name = title.trim_matches('`');
            let mut words = paren.trim_end_matches(')').split([' ', ',']);
            let size = words.next().and_then(|w| w.parse().ok());
            let align = paren
                .split("alignment ")
                .nth(1)
                .and_then(|a| a.trim_end_matches(')').parse().ok());
            if let Some(size) = size {
                out.insert(
                    name.to_string(),
                    Documented {
                        size,
                        align,
                        fields: Vec::new(),
                    },
                );
                current = Some(name.to_string());
            }
        } else if let Some(name) = &current {
            let cells: Vec<&str> = line.split('|').map(str::trim).collect();
            if cells.len() > 3 {
                if let Ok(offset) = cells[1].parse::<usize>() {
                    let field = cells[2].trim_matches('`').to_string();
                    out.get_mut(name)
                        .expect("section")
                        .fields
                        .push((field, offset));
                }
            }
        }
    }
    out
}

/// A type's layout as Rust has it: size, alignment, field → offset.
type Layout = (usize, Option<usize>, Vec<(&'static str, usize)>);

/// Every sent type's layout, by name.
fn actual() -> BTreeMap<&'static str, Layout> {
    macro_rules! layout {
        ($t:ty: $($f:ident),+) => {
            (size_of::<$t>(), Some(align_of::<$t>()), vec![$((stringify!($f), offset_of!($t, $f))),+])
        };
    }
    let mut m = BTreeMap::new();
    m.insert(
        "ObservationHeader",
        layout!(ObservationHeader: tick, position, goal, has_goal, entries, sent_ns),
    );
    m.insert(
        "Neighbour",
        layout!(Neighbour: id, flags, position, radius, offset),
    );
    m.insert(
        "Command",
        layout!(Command: tick, velocity, observation_received_ns, sent_ns),
    );
    m.insert(
        "StateHeader",
        layout!(StateHeader: tick, time, deadline_misses, saturated, rejected),
    );
    m.insert(
        "RobotState",
        layout!(RobotState: id, status, position, velocity),
    );
    m.insert(
        "BoardObservation",
        layout!(BoardObservation: header, in_queue, reserved, entries),
    );
    m.insert("WorldBeat", layout!(WorldBeat: run, config));
    m.insert(
        "HostBeat",
        layout!(HostBeat: run, config, ready, agents_lost),
    );
    m.insert("Stop", layout!(Stop: run));
    m
}

#[test]
fn every_documented_message_layout_matches_the_rust_type() {
    let doc = documented();
    for (name, (size, align, fields)) in actual() {
        let d = doc
            .get(name)
            .unwrap_or_else(|| panic!("docs/PROTOCOL.md has no `### `{name}` (…)` section"));
        assert_eq!(d.size, size, "size of {name}");
        assert_eq!(d.align, align, "alignment of {name}");
        let documented: Vec<(&str, usize)> =
            d.fields.iter().map(|(f, o)| (f.as_str(), *o)).collect();
        assert_eq!(documented, fields, "fields and offsets of {name}");
    }
}

#[test]
fn framing_tables_match_the_encoders() {
    let doc = documented();
    let frame = &doc["Bridge frame header"];
    assert_eq!(frame.size, HEADER_LEN);
    let offsets: Vec<usize> = frame.fields.iter().map(|(_, o)| *o).collect();
    assert_eq!(offsets, [0, 4, 6, 8, 12]);
    // The encoder writes exactly that: magic, version, kind 2, robot 7, length.
    let mut buf = Vec::new();
    swarm::wire::bridge::encode_command(&mut buf, 7, &Command::default());
    assert_eq!(&buf[0..4], b"SWZB");
    assert_eq!(u16::from_le_bytes([buf[4], buf[5]]), VERSION);
    assert_eq!(u16::from_le_bytes([buf[6], buf[7]]), 2);
    assert_eq!(u32::from_le_bytes(buf[8..12].try_into().unwrap()), 7);
    assert_eq!(buf.len(), HEADER_LEN + size_of::<Command>());

    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/PROTOCOL.md")).unwrap();
    assert!(
        text.contains(&format!("0x{HELLO:08X}")),
        "HELLO tag documented"
    );
    assert!(
        text.contains(&format!("0x{COMMAND:08X}")),
        "COMMAND tag documented"
    );
    assert!(text.contains(&format!("Protocol version: **{PROTOCOL_VERSION}**")));
    let mut dgram = Vec::new();
    swarm::wire::uds::encode_command(&mut dgram, 3, &Command::default());
    assert_eq!(dgram.len(), 8 + size_of::<Command>());
    assert_eq!(&dgram[0..4], &COMMAND.to_ne_bytes());
    assert_eq!(swarm::wire::uds::encode_hello(3).len(), 8);
}

#[test]
fn the_socket_section_gives_the_tags_bytes_sizes_and_paths_the_code_uses() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/PROTOCOL.md")).unwrap();
    // The tags as the bytes on the wire (native order, little-endian here).
    let hello = swarm::wire::uds::encode_hello(3);
    let mut command = Vec::new();
    swarm::wire::uds::encode_command(&mut command, 3, &Command::default());
    for (datagram, name) in [(&hello[..], "HELO"), (&command[..], "CMND")] {
        let reversed: String = name.chars().rev().collect();
        assert_eq!(&datagram[..4], reversed.as_bytes(), "{name} on the wire");
        let hex: Vec<String> = datagram[..4].iter().map(|b| format!("{b:02X}")).collect();
        let written = format!("`{}` (`{reversed}`)", hex.join(" "));
        assert!(text.contains(&written), "PROTOCOL.md §7 says {written}");
    }
    assert!(text.contains(&format!("A hello is exactly {} bytes", hello.len())));
    assert!(text.contains(&format!("a command exactly {}", command.len())));
    // The largest observation, in the sizes of §3.
    let (h, e) = (size_of::<ObservationHeader>(), size_of::<Neighbour>());
    assert!(text.contains(&format!("`{h} + {e}·(N − 1 + O)` bytes")));
    assert!(text.contains(&format!("`{h} + {e}·(2N − 1 + O)` bytes")));
    assert!(text.contains(&format!("`{h} + {e}·entries`")));
    let buffer = swarm::wire::uds::MAX_OBSERVATION_DATAGRAM;
    assert!(text.contains(&format!(
        "{} KiB (`1 << {}`",
        buffer >> 10,
        buffer.trailing_zeros()
    )));
    assert!(
        buffer >= h + e * (2 * 5000 - 1),
        "the agent's buffer holds 5,000 robots and obstacles with motion entries"
    );
    // The socket paths.
    let root = std::path::Path::new("/r");
    assert_eq!(swarm::wire::names::uds_world(root), root.join("uds/world"));
    assert_eq!(swarm::wire::names::uds_agent(root, 7), root.join("uds/a7"));
    assert!(text.contains("`<root>/uds/world`") && text.contains("`<root>/uds/aK`"));
}

/// §3's tick-sync table is the file's layout: its size, each word's offset, and the name of
/// the file in the run's root.
#[test]
fn the_tick_sync_table_matches_the_layout() {
    use swarm::wire::ticksync::{file_name, COUNTDOWN, CREATED, GENERATION, LEN};
    let doc = documented();
    let table = doc
        .get("Tick-sync file")
        .expect("docs/PROTOCOL.md has a `### Tick-sync file (…)` section");
    assert_eq!(table.size, LEN, "size of the tick-sync file");
    let fields: Vec<(&str, usize)> = table.fields.iter().map(|(f, o)| (f.as_str(), *o)).collect();
    assert_eq!(
        fields,
        [
            ("generation", GENERATION),
            ("countdown", COUNTDOWN),
            ("created", CREATED)
        ]
    );
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/PROTOCOL.md")).unwrap();
    let path = format!("`<root>/{}`", file_name("<prefix>"));
    assert!(text.contains(&path), "PROTOCOL.md names the file {path}");
}

/// §2 and §5 name the observation board, its cell's type and size limit, and the switch
/// that turns it off, as the code spells them.
#[test]
fn the_observation_board_is_documented_as_the_code_names_it() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/PROTOCOL.md")).unwrap();
    assert!(text.contains("| `swarm/agent/I/obs-board` | blackboard"));
    assert!(text.contains("`swarm::BoardObservation`"));
    assert!(text.contains(&format!("[`Neighbour`; {BOARD_ENTRIES}]")));
    assert!(text.contains(&format!("at most {BOARD_ENTRIES} entries")));
    assert!(text.contains(&format!("`{ENV_OBSERVATIONS}=queue`")));
}
