//! What a config's `[expect]` means once checked: the expectations `supervisor test` judges
//! a finished run against (see [`crate::run::expect`]).

use nalgebra::Point2;

/// The verdict names a report uses that a scenario may expect (`interrupted` is no outcome
/// a scenario can be written for: it only happens when the supervisor is asked to stop).
pub const VERDICTS: [&str; 6] = [
    "converged",
    "trapped",
    "collision",
    "timeout",
    "completed",
    "failed",
];

/// A run's expectations; `None`/`false`/empty: not checked.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Expectations {
    /// Verdicts any of which passes (names from [`VERDICTS`]); empty: any verdict.
    pub verdicts: Vec<String>,
    /// The verdict within this many ticks.
    pub max_ticks: Option<u64>,
    /// The minimum separation over the run must be above this.
    pub min_separation_above: Option<f64>,
    /// The final error must be below this.
    pub final_error_below: Option<f64>,
    /// The run must not end in a collision.
    pub no_collision: bool,
    /// Deadline misses summed over the robots must be at most this.
    pub deadline_misses_at_most: Option<u64>,
    /// Every injected fault must be recovered.
    pub faults_recovered: bool,
    /// Whether bound (6)/(11) must hold.
    pub bound_holds: Option<bool>,
    /// Robots that must end near a position.
    pub final_positions: Vec<FinalPosition>,
}

/// One robot's expected final position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FinalPosition {
    /// The robot's id.
    pub robot: u32,
    /// Where it must end.
    pub position: Point2<f64>,
    /// Largest distance from `position` that passes.
    pub tolerance: f64,
}
