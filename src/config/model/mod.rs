//! A validated run: what a config means once every field has been checked.
//!
//! Built by [`crate::config::validate`] from a parsed [`crate::config::schema::ConfigFile`];
//! loaded from a file by [`crate::config::load`].

use std::time::Duration;

use nalgebra::{Point2, Vector2};

use crate::math::potential::Repulsive;

pub mod agent;
pub mod expect;
pub mod placement;
pub mod recovery;
pub mod task;
pub mod world;

/// A circular obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obstacle {
    /// Centre q_o.
    pub center: Point2<f64>,
    /// Radius r_o.
    pub radius: f64,
}

/// One robot of the run.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// Id as written in the config (1 for the navigation robot).
    pub id: u32,
    /// Start position.
    pub start: Point2<f64>,
    /// Attractive gain: k_a for navigation, k_i for formation; 0 for the robots of a user's
    /// task (`[swarm]`), which have none.
    pub gain: f64,
    /// Its goal: the navigation goal, or a formation leader's (sent in its observations).
    pub goal: Option<Point2<f64>>,
    /// The program its agent runs.
    pub agent: crate::config::model::agent::AgentProgram,
    /// Its parameters: `[agent] params` with the robot's own `params` over them.
    pub params: toml::Table,
    /// How it moves: `[world]`'s dynamics and limits, with the robot entry's own over them.
    pub dynamics: crate::config::model::world::Dynamics,
    /// Its speed limit (infinite when unlimited): the robot entry's `max_speed`, else
    /// `[world] max_speed` or `run.speed_limit`.
    pub(crate) speed_limit: f64,
}

/// A communication edge between robot indices (into [`Scenario::robots`]): `i < j` when
/// undirected; when directed, robot `i` hears robot `j` and not the reverse.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    /// Index of the first robot (the one that hears, when directed).
    pub i: usize,
    /// Index of the second robot.
    pub j: usize,
    /// Desired `q_i − q_j` (zero when the config gives none).
    pub offset: Vector2<f64>,
    /// Whether only `i` hears `j`.
    pub directed: bool,
}

/// What the robots are asked to do.
#[derive(Debug, Clone, PartialEq)]
pub enum Task {
    /// One robot to a goal among obstacles (Sec. V).
    Navigation {
        /// The goal q*.
        goal: Point2<f64>,
        /// The obstacles.
        obstacles: Vec<Obstacle>,
    },
    /// N robots with bodies and a communication graph: a formation under law (8) (Sec. VI),
    /// or the swarm of a user's task.
    Formation {
        /// Body radius r0 of every robot.
        robot_radius: f64,
        /// The communication graph (a formation's: undirected, connected).
        edges: Vec<Edge>,
        /// A position per robot realising every offset, centroid at the origin (a
        /// formation's; empty for a user's task).
        shape: Vec<Vector2<f64>>,
        /// Obstacles (only when every robot runs a program of its own: law (8) has no
        /// obstacle term).
        obstacles: Vec<Obstacle>,
    },
}

/// When a run counts as converged or trapped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// The task's measure (goal distance, largest formation error, …) that counts as reached.
    pub tolerance: f64,
    /// Speed below which a robot counts as still (the paper's tasks; infinite otherwise).
    pub(crate) speed: f64,
    /// Simulated seconds the condition must hold.
    pub(crate) hold_time: f64,
}

/// A validated run.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The config file's stem, e.g. `paper-fig1-trapped`.
    pub name: String,
    /// The config's description line.
    pub description: String,
    /// Euler step.
    pub dt: f64,
    /// Tick limit.
    pub max_ticks: u64,
    /// Lockstep deadline per tick.
    pub deadline: Duration,
    /// How long the world waits for every agent to connect.
    pub connect_timeout: Duration,
    /// The swarm-wide speed limit (infinite when unlimited); each robot's own is
    /// [`Robot::speed_limit`].
    pub(crate) speed_limit: f64,
    /// r(β): always given for the paper's tasks and for a built-in agent; `None` when a
    /// user's task has no `[repulsive]`.
    pub repulsive: Option<Repulsive>,
    /// The world's sensing threshold on β (robot i senses j when β_ij < it).
    pub sensing_threshold: f64,
    /// What the run must achieve (`[task] kind`).
    pub kind: crate::config::model::task::TaskKind,
    /// Verdict tolerances.
    pub tolerances: Tolerances,
    /// The robots, in config order; their index is the world's order everywhere.
    pub robots: Vec<Robot>,
    /// Navigation or formation.
    pub task: Task,
    /// Restart policies and the hang threshold.
    pub recovery: crate::config::model::recovery::Recovery,
    /// Faults to inject, by tick.
    pub faults: Vec<crate::config::model::recovery::Fault>,
    /// The transports the config's user agent programs speak (`None`: any; see
    /// [`crate::config::schema::agent::AgentSection::transports`]).
    pub agent_transports: Option<Vec<String>>,
    /// The most bytes each agent's log keeps (see
    /// [`crate::config::schema::agent::AgentSection::log_cap_bytes`]).
    pub agent_log_cap: u64,
    /// Which robots run on which machine; `None` for one machine (see [`crate::config::model::placement`]).
    pub hosts: Option<crate::config::model::placement::Placement>,
    /// How the robots move by default (`[world]`); each robot's own is [`Robot::dynamics`].
    pub dynamics: crate::config::model::world::Dynamics,
    /// Seeded impairments of sensing and communication (`[impairments]`); `None`: the
    /// paper's perfect world.
    pub impairments: Option<crate::config::model::world::Impairments>,
    /// What a run must show (`[expect]`), for `supervisor test`; `None` without one.
    pub expect: Option<crate::config::model::expect::Expectations>,
}

impl Scenario {
    /// The index of the robot with config id `id`.
    pub fn index_of(&self, id: u32) -> Option<usize> {
        self.robots.iter().position(|r| r.id == id)
    }

    /// Start positions in robot order.
    pub(crate) fn starts(&self) -> Vec<Point2<f64>> {
        self.robots.iter().map(|r| r.start).collect()
    }

    /// Number of ticks the verdict condition must hold (at least one).
    pub(crate) fn hold_ticks(&self) -> u64 {
        ((self.tolerances.hold_time / self.dt).ceil() as u64).max(1)
    }

    /// The formation's target positions: start centroid plus shape (exact for equal gains
    /// under law (8)), or, when a robot has a goal (a leader), the shape placed on it.
    pub(crate) fn formation_targets(&self) -> Option<Vec<Point2<f64>>> {
        let Task::Formation { shape, .. } = &self.task else {
            return None;
        };
        if self.kind != crate::config::model::task::TaskKind::Formation {
            return None;
        }
        if let Some((k, goal)) = self
            .robots
            .iter()
            .enumerate()
            .find_map(|(k, r)| r.goal.map(|g| (k, g)))
        {
            return Some(shape.iter().map(|s| goal + (s - shape[k])).collect());
        }
        let n = self.robots.len() as f64;
        let centroid = self
            .robots
            .iter()
            .fold(Vector2::zeros(), |acc, r| acc + r.start.coords)
            / n;
        Some(shape.iter().map(|s| Point2::from(centroid + s)).collect())
    }

    /// The same run from other start positions (robot order).
    pub fn with_starts(&self, starts: &[Point2<f64>]) -> Self {
        let mut out = self.clone();
        for (robot, start) in out.robots.iter_mut().zip(starts) {
            robot.start = *start;
        }
        out
    }

    /// The same run with every robot's attractive gain set to `gain`.
    pub fn with_gain(&self, gain: f64) -> Self {
        let mut out = self.clone();
        for robot in &mut out.robots {
            robot.gain = gain;
        }
        out
    }

    /// Body radius of a robot (0 for the navigation point robot).
    pub fn robot_radius(&self) -> f64 {
        match &self.task {
            Task::Navigation { .. } => 0.0,
            Task::Formation { robot_radius, .. } => *robot_radius,
        }
    }

    /// Whether any robot runs a user's program as its agent (the in-process simulation
    /// cannot run those: it runs the paper's law).
    pub fn has_user_agents(&self) -> bool {
        self.robots
            .iter()
            .any(|r| r.agent != crate::config::model::agent::AgentProgram::BuiltIn)
    }

    /// r(β) of a run of the paper's law (in-process simulation, sweeps, the certificate).
    ///
    /// # Panics
    /// When the config has no `[repulsive]`; validation requires one for every config whose
    /// robots run the built-in agent, the only configs those paths accept.
    pub fn paper_repulsive(&self) -> &Repulsive {
        self.repulsive
            .as_ref()
            .expect("validated: a config of the paper's law has [repulsive]")
    }

    /// Whether bounds (6) and (11) apply: the paper's task, with r(β) and gains given.
    pub fn bound_applies(&self) -> bool {
        self.kind.is_paper() && self.repulsive.is_some()
    }

    /// Whether any robot is not a single integrator: the state samples then hold a motion
    /// entry per robot, and `trajectory.csv` and `run.mcap` its motion columns.
    pub fn has_motion(&self) -> bool {
        self.robots
            .iter()
            .any(|r| !r.dynamics.is_single_integrator())
    }

    /// Whether the robots move by more than one kind of dynamics.
    pub fn mixed_dynamics(&self) -> bool {
        self.robots
            .windows(2)
            .any(|w| w[0].dynamics.name() != w[1].dynamics.name())
    }

    /// Whether some robot is a unicycle (`heading,v,omega` columns).
    pub(crate) fn has_unicycles(&self) -> bool {
        self.robots.iter().any(|r| {
            matches!(
                r.dynamics,
                crate::config::model::world::Dynamics::Unicycle { .. }
            )
        })
    }

    /// Whether some robot is a double integrator (`ax,ay` columns).
    pub(crate) fn has_double_integrators(&self) -> bool {
        self.robots.iter().any(|r| {
            matches!(
                r.dynamics,
                crate::config::model::world::Dynamics::DoubleIntegrator { .. }
            )
        })
    }

    /// The obstacles.
    pub fn obstacles(&self) -> &[Obstacle] {
        match &self.task {
            Task::Navigation { obstacles, .. } | Task::Formation { obstacles, .. } => obstacles,
        }
    }
}
