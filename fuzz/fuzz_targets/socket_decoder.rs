//! Fuzzes the Unix-socket transport's decoders: any datagram, from an agent or from the
//! world, is decoded or refused with a reason, never a panic; an accepted observation holds
//! exactly the entries its header counts.

#![no_main]

use libfuzzer_sys::fuzz_target;
use swarm::wire::uds::{decode_from_agent, decode_observation, FromAgent};

fuzz_target!(|data: &[u8]| {
    match decode_from_agent(data) {
        Ok(FromAgent::Hello(_)) => assert_eq!(data.len(), 8),
        Ok(FromAgent::Command(..)) => assert_eq!(data.len(), 48),
        Err(e) => assert!(!e.kind().is_empty()),
    }
    let mut entries = Vec::new();
    if let Ok(header) = decode_observation(data, &mut entries) {
        assert_eq!(header.entries as usize, entries.len());
    }
});
