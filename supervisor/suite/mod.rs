//! `supervisor test`: every scenario with an `[expect]` among the paths given, run and
//! judged against its expectations, with a line per scenario and a JUnit file.

pub mod collect;
pub mod command;
pub mod output;
