//! Where a command's files go and what it prints when it ends: the output directory, its
//! lock, and the verdict.

pub mod out_lock;
pub mod outdir;
pub mod verdict;
