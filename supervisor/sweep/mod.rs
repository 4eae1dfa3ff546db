//! `supervisor sweep`: many in-process runs over starts and gains, a multi-process replay
//! of the worst case, and the files and pictures that report them.

pub mod impairment;
pub mod output;
pub mod plots;
pub mod search;

use std::path::PathBuf;

use serde::Serialize;
use swarm::analysis::critical::Kind;
use swarm::transport::namespace::Namespace;

/// What the user asked for.
pub struct SweepOptions {
    /// The config file.
    pub config: PathBuf,
    /// Starts per gain.
    pub starts: usize,
    /// Gains to run.
    pub gains: Vec<f64>,
    /// Seed of the start sampler.
    pub seed: u64,
    /// Worker threads.
    pub threads: usize,
    /// Starts to replay through the processes.
    pub processes: usize,
    /// Base namespace of the replays (each replay derives its own from it).
    pub namespace: Option<Namespace>,
    /// Output directory.
    pub out: PathBuf,
}

/// A place where trapped runs came to rest.
#[derive(Serialize)]
pub struct TrapPoint {
    gain: f64,
    at: [f64; 2],
    runs: usize,
    /// The critical point it matches, if one was found there.
    kind: Option<Kind>,
}
