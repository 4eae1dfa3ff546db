//! The decoder fuzz targets' properties on the stable toolchain, in every CI run (like
//! tests/config_mutations.rs for the config parser): valid socket datagrams and bridge
//! frames, mutated (bytes replaced, inserted, deleted, cut short or extended), and random
//! bytes, are decoded or refused with a reason, never a panic; and valid ones round-trip.

use proptest::prelude::*;
use swarm::wire::bridge::{self, Message};
use swarm::wire::messages::{Command, Neighbour, ObservationHeader};
use swarm::wire::uds::{self, FromAgent};

/// One edit of a byte string.
#[derive(Debug, Clone)]
enum Edit {
    Replace(usize, u8),
    Insert(usize, u8),
    Delete(usize),
    Truncate(usize),
    Extend(Vec<u8>),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Edit::Replace(i, b)),
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Edit::Insert(i, b)),
        any::<usize>().prop_map(Edit::Delete),
        any::<usize>().prop_map(Edit::Truncate),
        proptest::collection::vec(any::<u8>(), 1..64).prop_map(Edit::Extend),
    ]
}

fn apply(mut bytes: Vec<u8>, edits: &[Edit]) -> Vec<u8> {
    for e in edits {
        let n = bytes.len().max(1);
        match e {
            Edit::Replace(i, b) if !bytes.is_empty() => bytes[i % n] = *b,
            Edit::Insert(i, b) => bytes.insert(i % (bytes.len() + 1), *b),
            Edit::Delete(i) if !bytes.is_empty() => {
                bytes.remove(i % n);
            }
            Edit::Truncate(i) => bytes.truncate(i % (bytes.len() + 1)),
            Edit::Extend(more) => bytes.extend_from_slice(more),
            _ => {}
        }
    }
    bytes
}

fn observation(k: usize) -> (ObservationHeader, Vec<Neighbour>) {
    let entries: Vec<Neighbour> = (0..k)
        .map(|i| Neighbour {
            id: i as u32 + 1,
            flags: 3,
            position: [i as f64, -(i as f64)],
            radius: 0.1,
            offset: [0.5, 0.25],
        })
        .collect();
    let header = ObservationHeader {
        tick: 42,
        position: [1.0, 2.0],
        entries: k as u32,
        ..Default::default()
    };
    (header, entries)
}

fn command() -> Command {
    Command {
        tick: 7,
        velocity: [0.5, -1.5],
        observation_received_ns: 11,
        sent_ns: 12,
    }
}

/// The socket decoders on `bytes`: a result or a refusal with a reason, and what is
/// accepted is consistent.
fn socket_decoders(bytes: &[u8]) {
    match uds::decode_from_agent(bytes) {
        Ok(FromAgent::Hello(_)) => assert_eq!(bytes.len(), 8),
        Ok(FromAgent::Command(..)) => assert_eq!(bytes.len(), 48),
        Err(e) => assert!(!e.kind().is_empty() && !e.to_string().is_empty()),
    }
    let mut entries = Vec::new();
    match uds::decode_observation(bytes, &mut entries) {
        Ok(header) => assert_eq!(header.entries as usize, entries.len()),
        Err(e) => assert!(!e.to_string().is_empty()),
    }
}

/// The bridge decoder on `bytes`: a message whose entries all read, or a refusal.
fn bridge_decoder(bytes: &[u8]) {
    match bridge::decode(bytes) {
        Ok(Message::Observation { entries, .. }) => {
            for k in 0..entries.len() {
                let _ = entries.get(k);
            }
        }
        Ok(_) => {}
        Err(e) => assert!(!e.to_string().is_empty()),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn mutated_socket_datagrams_never_panic(k in 0usize..6, edits in proptest::collection::vec(edit(), 1..6)) {
        let (header, entries) = observation(k);
        let mut obs = Vec::new();
        uds::encode_observation(&mut obs, &header, &entries);
        let mut cmd = Vec::new();
        uds::encode_command(&mut cmd, 3, &command());
        for valid in [obs, cmd, uds::encode_hello(2).to_vec()] {
            socket_decoders(&apply(valid, &edits));
        }
    }

    #[test]
    fn mutated_bridge_frames_never_panic(k in 0usize..6, edits in proptest::collection::vec(edit(), 1..6)) {
        let (header, entries) = observation(k);
        let mut obs = Vec::new();
        bridge::encode_observation(&mut obs, 5, &header, &entries);
        let mut cmd = Vec::new();
        bridge::encode_command(&mut cmd, 5, &command());
        for valid in [obs, cmd] {
            bridge_decoder(&apply(valid, &edits));
        }
    }

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        socket_decoders(&bytes);
        bridge_decoder(&bytes);
    }

    #[test]
    fn valid_frames_round_trip(k in 0usize..6) {
        let (header, entries) = observation(k);
        let mut obs = Vec::new();
        uds::encode_observation(&mut obs, &header, &entries);
        let mut got = Vec::new();
        prop_assert_eq!(uds::decode_observation(&obs, &mut got).unwrap(), header);
        prop_assert_eq!(&got, &entries);
        let mut frame = Vec::new();
        bridge::encode_observation(&mut frame, 9, &header, &entries);
        match bridge::decode(&frame).unwrap() {
            Message::Observation { robot, header: h, entries: e } => {
                prop_assert_eq!(robot, 9);
                prop_assert_eq!(h, header);
                let back: Vec<Neighbour> = (0..e.len()).map(|i| e.get(i)).collect();
                prop_assert_eq!(back, entries);
            }
            other => prop_assert!(false, "decoded as {:?}", other),
        }
    }
}
