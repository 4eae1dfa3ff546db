//! The TOML schema of a swarm config, parsed strictly.
//!
//! Every table denies unknown fields: a mistyped key is a hard error naming the key, never a
//! silent fallback to a default. Meaning (ranges, graph, geometry) is checked apart, in
//! [`crate::config::model`].

use serde::{Deserialize, Serialize};

use recovery::{FaultSection, RandomFaultsSection, RestartSection};

pub mod agent;
pub mod expect;
pub mod hosts;
pub mod recovery;
pub mod task;
pub mod world;

/// The only config format version this build reads.
pub(crate) const CONFIG_VERSION: u32 = 1;

/// A whole config file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ConfigFile {
    /// Format version; must be [`CONFIG_VERSION`].
    pub(crate) version: u32,
    /// One line saying what the run shows.
    #[serde(default)]
    pub(crate) description: String,
    /// Integration and run limits.
    pub(crate) run: RunSection,
    /// What the run must achieve and how its verdict is decided (default: the paper's task
    /// of `[formation]` or `[navigation]`, with `[convergence]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) task: Option<task::TaskSection>,
    /// The repulsive function r(β) (required by the paper's tasks; otherwise, when given, it
    /// sets the world's sensing threshold d and the `SWARM_K_R`, `SWARM_C`, `SWARM_D` agents
    /// get).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) repulsive: Option<RepulsiveSection>,
    /// When the run counts as converged or trapped (the paper's tasks without `[task]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) convergence: Option<ConvergenceSection>,
    /// A single robot navigating to a goal (exclusive with `formation`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) navigation: Option<NavigationSection>,
    /// Circular obstacles (in a formation only when its robots run programs of their own).
    #[serde(default)]
    pub(crate) obstacles: Vec<ObstacleSection>,
    /// N robots stabilising a formation (exclusive with `navigation` and `swarm`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) formation: Option<FormationSection>,
    /// Robots and graph of a user's task (`rendezvous`, `polygon`, `consensus`, `none`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) swarm: Option<task::SwarmSection>,
    /// What the supervisor does when an agent dies or hangs (default: end the run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub restart: Option<RestartSection>,
    /// Faults to inject at given ticks (tests and demonstrations).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub faults: Vec<FaultSection>,
    /// Faults to inject at random, from a seed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub random_faults: Option<RandomFaultsSection>,
    /// A program of the user's own as the robots' agent (default: the built-in agent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) agent: Option<crate::config::schema::agent::AgentSection>,
    /// Placement of the robots on machines (default: one machine, no Zenoh); see
    /// [`crate::config::model::placement`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hosts: Option<crate::config::schema::hosts::HostsSection>,
    /// How the robots move (default: single integrators, the paper's model); see
    /// [`world::WorldSection`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) world: Option<world::WorldSection>,
    /// Seeded sensing and communication impairments (default: none, the paper's perfect
    /// world); see [`world::ImpairmentsSection`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) impairments: Option<world::ImpairmentsSection>,
    /// What a run must show for `supervisor test` to pass it (see [`expect`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub expect: Option<crate::config::schema::expect::ExpectSection>,
}

/// `[run]`: how the world integrates and how long a run may last.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RunSection {
    /// Euler step in seconds of simulated time.
    pub(crate) dt: f64,
    /// The run ends `timeout` after this many ticks.
    pub(crate) max_ticks: u64,
    /// Lockstep deadline for each tick's commands, in milliseconds (default: 2000).
    #[serde(default = "default_deadline_ms")]
    pub(crate) deadline_ms: u64,
    /// Seconds the world waits for every agent to connect before the run fails (default 30).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) connect_timeout_s: Option<f64>,
    /// Speeds above this are saturated by the world (default: no limit).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) speed_limit: Option<f64>,
}

fn default_deadline_ms() -> u64 {
    2000
}

/// `[repulsive]`: r(β) = k_r/β on (0,c), a quintic on [c,d), 0 beyond.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RepulsiveSection {
    /// Repulsive gain k_r.
    pub(crate) k_r: f64,
    /// Sensing threshold on β (squared-distance units): r = 0 for β ≥ d.
    pub(crate) d: f64,
    /// Join point, d/6 < c < d (default: d/3).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) c: Option<f64>,
}

/// `[convergence]`: tolerances of the verdict.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ConvergenceSection {
    /// Distance to goal, or largest formation error ‖q_i − q_j − c_ij‖, that counts as reached.
    pub(crate) tolerance: f64,
    /// Every robot's speed must be below this to count as still.
    pub(crate) speed_tolerance: f64,
    /// Simulated seconds the condition must hold before the verdict is given.
    pub(crate) hold_time: f64,
}

/// `[navigation]`: one robot driven by u = −∇(k_a‖q−q*‖² + Σ r(β_o)).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct NavigationSection {
    /// Attractive gain k_a.
    pub(crate) k_a: f64,
    /// Start position.
    pub(crate) start: [f64; 2],
    /// Goal q*.
    pub(crate) goal: [f64; 2],
}

/// `[[obstacles]]`: a static disc.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ObstacleSection {
    /// Centre q_o.
    pub(crate) center: [f64; 2],
    /// Radius r_o.
    pub(crate) radius: f64,
}

/// `[formation]`: N robots under law (8).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FormationSection {
    /// Body radius r0 of every robot.
    pub(crate) robot_radius: f64,
    /// Attractive gain k_i of every robot without its own `gain`.
    pub(crate) gain: f64,
    /// The robots, in any id order.
    pub(crate) robots: Vec<RobotSection>,
    /// The communication graph with desired offsets.
    pub(crate) edges: Vec<EdgeSection>,
}

/// `[[formation.robots]]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RobotSection {
    /// Unique id, ≥ 1.
    pub(crate) id: u32,
    /// Start position.
    pub(crate) start: [f64; 2],
    /// This robot's gain k_i (default: `formation.gain`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) gain: Option<f64>,
    /// A goal for this robot (a leader), besides its offsets; only for a robot that runs a
    /// program of the config's (law (8) has no goal term).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) goal: Option<[f64; 2]>,
    /// This robot's agent program and arguments (default: `[agent] command`, else the
    /// built-in agent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) agent: Option<Vec<String>>,
    /// This robot's parameters, merged over `[agent] params` (default: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) params: Option<toml::Table>,
    /// This robot's own `[world]`: how it moves, where not as the swarm-wide `[world]`
    /// says (the same keys; a key left out is `[world]`'s, except that a robot of other
    /// dynamics than `[world]`'s takes only its speed limit), e.g.
    /// `world = { dynamics = "unicycle", max_turn_rate = 4.0 }` (default: `[world]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) world: Option<crate::config::schema::world::WorldSection>,
}

/// `[[formation.edges]]` and `[[swarm.edges]]`: robots i and j communicate (and, with an
/// offset, want `q_i − q_j = offset`).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct EdgeSection {
    /// The ids `[i, j]`.
    pub(crate) robots: [u32; 2],
    /// Desired `q_i − q_j` (c_ij; c_ji = −c_ij is implied). Required in `[formation]`
    /// (law (8)); in `[swarm]` optional (default: `[0, 0]`), sent in the observations.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) offset: Option<[f64; 2]>,
    /// `true`: robot i hears robot j, not the reverse (default: `false`, both hear each
    /// other). Only in `[swarm]`: law (8)'s graph is undirected.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) directed: Option<bool>,
}

impl ConfigFile {
    /// The same config from other start positions (robot order, as in the file) with every
    /// robot's attractive gain set to `gain`: what a sweep replays through the processes.
    pub fn with_starts_and_gain(&self, starts: &[[f64; 2]], gain: f64) -> Self {
        let mut out = self.clone();
        if let Some(nav) = out.navigation.as_mut() {
            nav.start = starts[0];
            nav.k_a = gain;
        }
        if let Some(formation) = out.formation.as_mut() {
            formation.gain = gain;
            for (robot, start) in formation.robots.iter_mut().zip(starts) {
                robot.start = *start;
                robot.gain = None;
            }
        }
        out
    }
}
