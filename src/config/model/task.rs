//! What a run must achieve once `[task]` is checked: the kind of goal the verdict measures
//! (see [`crate::run::verdict`]).

/// The goal of a run: the paper's two tasks or one of a user's.
#[derive(Debug, Clone, PartialEq)]
pub enum TaskKind {
    /// The formation's offsets hold and every robot is still (law (8)'s goal).
    Formation,
    /// The robot is at its goal and still.
    Navigation,
    /// Every robot within the tolerance of the robots' centroid.
    Rendezvous,
    /// The robots, in the order of the directed ring, form a regular polygon.
    Polygon {
        /// Robot indices around the ring: each hears the next, the last hears the first.
        ring: Vec<usize>,
    },
    /// Every robot's velocity within the tolerance of the mean velocity.
    Consensus {
        /// No two robot centres may come closer than this.
        min_separation: f64,
    },
    /// No goal: the run lasts its tick limit and ends `completed`.
    None,
}

impl TaskKind {
    /// The name written in `[task] kind`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Formation => "formation",
            Self::Navigation => "navigation",
            Self::Rendezvous => "rendezvous",
            Self::Polygon { .. } => "polygon",
            Self::Consensus { .. } => "consensus",
            Self::None => "none",
        }
    }

    /// Whether this is one of the paper's tasks, whose law (8) or navigation law the
    /// built-in agent runs and whose bounds (6) and (11) are stated.
    pub fn is_paper(&self) -> bool {
        matches!(self, Self::Formation | Self::Navigation)
    }
}
