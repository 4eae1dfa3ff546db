//! `supervisor sweep`: many in-process runs over starts and gains, a multi-process replay
//! of the worst case, and the files and pictures that report them.

pub mod output;
pub mod plots;
pub mod search;
