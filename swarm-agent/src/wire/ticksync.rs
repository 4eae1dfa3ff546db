//! The tick-sync file's layout: three 32-bit words, each on a cache line of its own, in a
//! file of the run that the world creates and every agent maps (docs/PROTOCOL.md §3,
//! "Tick-sync file", checked against these constants by tests/protocol_doc.rs). What the
//! words mean and how they are waited on is [`crate::transport::ticksync`].

/// Bytes of the file.
pub const LEN: usize = 256;
/// Offset of `generation`: bumped by the world once all observations of a tick are
/// published.
pub const GENERATION: usize = 0;
/// Offset of `countdown`: the tick's low 16 bits over the answers still expected.
pub const COUNTDOWN: usize = 64;
/// Offset of `created`: robots whose services the world has created, in index order.
pub const CREATED: usize = 128;

/// Most agents the countdown can count (its low 16 bits).
pub const MAX_AGENTS: usize = 0xffff;

/// The file's name in the run's root: the run's prefix, then `ticksync`.
pub fn file_name(prefix: &str) -> String {
    format!("{prefix}ticksync")
}

/// The countdown word that expects `answers` answers to tick `tick`.
pub fn countdown_word(tick: u64, answers: usize) -> u32 {
    ((tick as u32 & 0xffff) << 16) | answers.min(MAX_AGENTS) as u32
}

/// The tick's low 16 bits in a countdown word.
pub fn tick_tag(word: u32) -> u32 {
    word >> 16
}

/// Answers still expected in a countdown word.
pub fn remaining(word: u32) -> usize {
    (word & 0xffff) as usize
}
