//! The TOML schema of `[task]` (what a run must achieve and how its verdict is decided) and
//! of `[swarm]` (robots and graph apart from the task). Meaning is checked in
//! [`crate::config::validate::task`] and [`crate::config::validate::formation`].
//!
//! ```toml
//! [task]
//! kind = "polygon"        # formation | navigation | rendezvous | polygon | consensus | none
//! tolerance = 1e-3
//! hold_time = 0.5
//!
//! [swarm]
//! graph = "directed-ring" # or ring | complete | grid, or [[swarm.edges]]
//! robot_radius = 0.05
//! [[swarm.robots]]
//! id = 1
//! start = [2.0, 0.0]
//! params = { phase = 0.0 }
//! ```

use serde::{Deserialize, Serialize};

use crate::config::schema::{EdgeSection, RobotSection};

/// `[task] kind`: what the run must achieve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum KindName {
    /// The offsets c_ij on the edges hold (law (8)'s goal; needs `[formation]`).
    Formation,
    /// One robot reaches its goal among obstacles (needs `[navigation]`).
    Navigation,
    /// Every robot within `tolerance` of the robots' centroid.
    Rendezvous,
    /// The robots, in the cyclic order of a directed ring, form a regular polygon.
    Polygon,
    /// Every robot's velocity within `tolerance` of the mean velocity.
    Consensus,
    /// No goal: the run lasts `run.max_ticks` and is judged by `[expect]` alone.
    None,
}

/// `[task]`: the goal and the verdict's tolerances (without it: `[formation]` or
/// `[navigation]` with `[convergence]`, as the paper's tasks).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TaskSection {
    /// What the run must achieve.
    pub(crate) kind: KindName,
    /// The measure that counts as reached (formation: largest ‖q_i − q_j − c_ij‖; navigation:
    /// distance to goal; rendezvous: largest distance to the centroid; polygon: every side's
    /// relative distance from the mean side and every turn's from 2π/n; consensus: largest
    /// ‖v_i − v̄‖). Required, except for `none`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) tolerance: Option<f64>,
    /// Simulated seconds the measure must stay below `tolerance` (default: 0, one tick).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) hold_time: Option<f64>,
    /// Formation and navigation only: every robot's speed below this counts as still
    /// (required there; those verdicts also ask the robots to be still).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) speed_tolerance: Option<f64>,
    /// Consensus only: no two robot centres closer than this while the run lasts (default:
    /// 2·robot_radius, bodies not touching); a closer approach ends the run as a collision.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) min_separation: Option<f64>,
}

/// `[swarm] graph`: an edge list generated over the robots in id order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum GraphName {
    /// Each robot with the next and the previous (undirected).
    Ring,
    /// Each robot hears the next one, the last hears the first (cyclic pursuit).
    DirectedRing,
    /// Every pair (undirected).
    Complete,
    /// Rows of ⌈√n⌉ robots; each with its right and lower neighbour (undirected).
    Grid,
}

/// `[swarm]`: the robots and their communication graph, for the tasks that are not the
/// paper's (`rendezvous`, `polygon`, `consensus`, `none`).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SwarmSection {
    /// Body radius r0 of every robot (default: 0, point robots).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) robot_radius: Option<f64>,
    /// The world's sensing threshold on β = ‖q_i − q_j‖² − 4r0²: robot i senses robot j
    /// when β < this (default: `repulsive.d` with `[repulsive]`, else 0: a robot observes
    /// only the robots it hears).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) sensing_threshold: Option<f64>,
    /// A generated graph, instead of `edges`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) graph: Option<GraphName>,
    /// The robots, in any id order.
    /// The robots, in any id order (`[[swarm.robots]]`: id, start, and optionally goal,
    /// agent and params, as in `[[formation.robots]]`; no gain).
    pub(crate) robots: Vec<RobotSection>,
    /// The communication graph (default: none, or `graph`'s).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(crate) edges: Vec<EdgeSection>,
}
