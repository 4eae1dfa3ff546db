//! The process's clock and signals: the leaf every other module may use, which uses none of
//! them.

pub mod clock;
pub mod signals;
