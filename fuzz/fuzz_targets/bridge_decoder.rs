//! Fuzzes the Zenoh bridge's frame decoder: any frame is decoded or refused with a reason,
//! never a panic, and every entry of an accepted observation can be read.

#![no_main]

use libfuzzer_sys::fuzz_target;
use swarm::wire::bridge::{decode, Message};

fuzz_target!(|data: &[u8]| {
    if let Ok(Message::Observation { entries, .. }) = decode(data) {
        for k in 0..entries.len() {
            let _ = entries.get(k);
        }
    }
});
