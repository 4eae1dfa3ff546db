//! The TOML schema of `[expect]`: what a run of the config must show for `supervisor test`
//! to pass it. Parsed as strictly as the rest of the config (unknown keys are errors);
//! meaning is checked in [`crate::config::validate::expect`].
//!
//! ```toml
//! [expect]
//! verdict = "converged"             # or a list: ["converged", "trapped"]
//! max_ticks = 1500                  # the verdict within this many ticks
//! min_separation_above = 0.01       # smallest robot distance (obstacle clearance) over the run
//! final_error_below = 1e-4          # final goal distance or largest formation error
//! no_collision = true
//! deadline_misses_at_most = 0       # summed over the robots
//! faults_recovered = true           # every injected fault recovered
//! bound_holds = true                # bound (6)/(11) holds (or false: it must not)
//! [[expect.final_positions]]
//! robot = 1
//! position = [0.001, 0.013]
//! tolerance = 1e-4
//! ```

use serde::{Deserialize, Serialize};

/// `[expect]`: the expectations of a run; every key is optional, but not all at once.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ExpectSection {
    /// The verdict, or the verdicts any of which passes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) verdict: Option<OneOrMany>,
    /// The run's verdict within this many ticks (`report.json` `ticks`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) max_ticks: Option<u64>,
    /// The minimum separation over the run must be above this.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) min_separation_above: Option<f64>,
    /// The final error (goal distance or largest formation error) must be below this.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) final_error_below: Option<f64>,
    /// `true`: the run must not end in a collision.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) no_collision: Option<bool>,
    /// Deadline misses summed over the robots must be at most this.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) deadline_misses_at_most: Option<u64>,
    /// `true`: every injected fault must be recovered.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) faults_recovered: Option<bool>,
    /// Whether bound (6)/(11) must hold (`true`) or must not (`false`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) bound_holds: Option<bool>,
    /// Robots that must end within a tolerance of a position.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(crate) final_positions: Vec<FinalPositionSection>,
}

/// A string or a list of strings (`verdict = "converged"` or `verdict = ["a", "b"]`).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub(crate) enum OneOrMany {
    /// One value.
    One(String),
    /// Several.
    Many(Vec<String>),
}

impl OneOrMany {
    /// The values, in the order written.
    pub(crate) fn values(&self) -> Vec<String> {
        match self {
            Self::One(v) => vec![v.clone()],
            Self::Many(v) => v.clone(),
        }
    }
}

/// `[[expect.final_positions]]`: robot `robot` ends within `tolerance` of `position`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FinalPositionSection {
    /// The robot's id.
    pub(crate) robot: u32,
    /// Where it must end.
    pub(crate) position: [f64; 2],
    /// Largest distance from `position` that passes.
    pub(crate) tolerance: f64,
}
