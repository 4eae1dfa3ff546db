//! Deciding how a run ended, from the states the world publishes.
//!
//! The `Judge` sees one tick at a time, exactly as the supervisor receives them, and is also
//! what the in-process simulation uses, so both reach the same verdict at the same tick.

use nalgebra::Point2;
use serde::Serialize;

use crate::config::model::task::TaskKind;
use crate::config::model::{Scenario, Task};
use crate::run::separation::Separation;
use crate::run::task_measure;
use crate::wire::messages::{point, vector, RobotState, STATUS_ABSENT};

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case", tag = "verdict")]
pub enum Outcome {
    /// Goal reached, or formation formed, and every robot still, for the hold time.
    Converged,
    /// Every robot at rest (below `rest_speed`) for the hold time, target not reached.
    Trapped,
    /// Two bodies, or a robot and an obstacle, overlapped.
    Collision {
        /// What touched what, e.g. "robots 1 and 2" or "robot 1 and obstacle 0".
        between: String,
    },
    /// The tick limit came first.
    Timeout,
    /// A task without a goal (`kind = "none"`) ran to its tick limit without a collision.
    Completed,
    /// A process of the run died or the run could not proceed.
    Failed {
        /// What went wrong.
        reason: String,
    },
    /// The supervisor was asked to stop (SIGINT/SIGTERM) before a verdict; the run was
    /// stopped and cleaned up in order.
    Interrupted,
    /// `supervisor replay` of a recording cut short (its run killed, its disk full): the
    /// states it holds end before a verdict.
    Incomplete {
        /// Where and why the recording ends.
        reason: String,
    },
}

impl Outcome {
    /// The short name users see: converged, trapped, collision, timeout, completed, failed,
    /// interrupted, incomplete.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Converged => "converged",
            Self::Trapped => "trapped",
            Self::Collision { .. } => "collision",
            Self::Timeout => "timeout",
            Self::Completed => "completed",
            Self::Failed { .. } => "failed",
            Self::Interrupted => "interrupted",
            Self::Incomplete { .. } => "incomplete",
        }
    }

    /// The supervisor's exit code: 0 converged (or completed, for a task without a goal),
    /// 1 not converged, 3 runtime failure, interrupted or incomplete (no verdict).
    pub fn exit_code(&self) -> i32 {
        match self {
            Self::Converged | Self::Completed => 0,
            Self::Trapped | Self::Collision { .. } | Self::Timeout => 1,
            Self::Failed { .. } | Self::Interrupted | Self::Incomplete { .. } => 3,
        }
    }
}

/// The speed below which a robot that has not reached its target counts as at rest (trapped):
/// `min(speed_tolerance, 0.1·k_min·tolerance)`.
///
/// A robot `tolerance` from its goal still moves at about `2·k_a·tolerance` (a formation's
/// slowest mode at a fraction of `k·tolerance`), so a fixed speed tolerance could call a slow
/// but sure approach "trapped"; a tenth of `k·tolerance` cannot be mistaken for it.
fn rest_speed(scn: &Scenario) -> f64 {
    let k_min = scn
        .robots
        .iter()
        .map(|r| r.gain)
        .fold(f64::INFINITY, f64::min);
    scn.tolerances
        .speed
        .min(0.1 * k_min * scn.tolerances.tolerance)
}

/// Running measurements of a run, kept for the report.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Measures {
    /// Smallest distance between two robot centres over the run (formation), or from the
    /// robot to an obstacle boundary (navigation).
    pub min_separation: f64,
    /// The task's measure at the last judged tick: distance to goal, largest formation
    /// error, largest distance to the centroid, a polygon's largest relative side error,
    /// largest velocity error (0 for a task without a goal).
    pub(crate) final_error: f64,
    /// A polygon's largest turn error at the last judged tick (radians from 2π/n).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) final_turn_error: Option<f64>,
    /// Largest robot speed at the last judged tick.
    pub(crate) final_max_speed: f64,
}

/// Watches the states of a run and says when and how it ended.
#[derive(Debug, Clone)]
pub(crate) struct Judge {
    task: Task,
    kind: TaskKind,
    tolerance: f64,
    speed_tolerance: f64,
    rest_speed: f64,
    hold_ticks: u64,
    max_ticks: u64,
    ids: Vec<u32>,
    /// Each robot's goal, if it has one.
    goals: Vec<Option<Point2<f64>>>,
    reached_for: u64,
    still_for: u64,
    measures: Measures,
    positions: Vec<Point2<f64>>,
    velocities: Vec<nalgebra::Vector2<f64>>,
    /// The closest approach's buffers.
    separation: Separation,
}

impl Judge {
    /// A judge for `scn`'s tolerances and limits.
    pub(crate) fn new(scn: &Scenario) -> Self {
        Self {
            task: scn.task.clone(),
            kind: scn.kind.clone(),
            tolerance: scn.tolerances.tolerance,
            speed_tolerance: scn.tolerances.speed,
            rest_speed: rest_speed(scn),
            hold_ticks: scn.hold_ticks(),
            max_ticks: scn.max_ticks,
            ids: scn.robots.iter().map(|r| r.id).collect(),
            goals: scn.robots.iter().map(|r| r.goal).collect(),
            reached_for: 0,
            still_for: 0,
            measures: Measures {
                min_separation: f64::INFINITY,
                ..Measures::default()
            },
            positions: Vec::with_capacity(scn.robots.len()),
            velocities: Vec::with_capacity(scn.robots.len()),
            separation: Separation::default(),
        }
    }

    /// The measurements so far.
    pub(crate) fn measures(&self) -> &Measures {
        &self.measures
    }

    /// Judges tick `tick`'s state; returns the outcome once the run has ended.
    pub(crate) fn observe(&mut self, tick: u64, robots: &[RobotState]) -> Option<Outcome> {
        self.positions.clear();
        self.positions
            .extend(robots.iter().map(|r| point(r.position)));
        let max_speed = robots
            .iter()
            .map(|r| vector(r.velocity).norm())
            .fold(0.0, f64::max);
        if let Some(between) = self.collision() {
            return Some(Outcome::Collision { between });
        }
        self.velocities.clear();
        self.velocities
            .extend(robots.iter().map(|r| vector(r.velocity)));
        let (error, turn_error) = self.error();
        self.measures.final_error = error;
        self.measures.final_turn_error = turn_error;
        self.measures.final_max_speed = max_speed;
        // A robot without an agent is still because it is held, not because the law settled
        // it: no verdict of rest is counted while one is absent.
        let all_driven = robots.iter().all(|r| r.status != STATUS_ABSENT);
        let reached = self.kind != TaskKind::None
            && error < self.tolerance
            && turn_error.is_none_or(|t| t < self.tolerance);
        let settled = all_driven && reached && max_speed < self.speed_tolerance;
        // Only the paper's laws are known to come to rest short of their goal (a trap); a
        // user's swarm may be still on its way.
        let at_rest = self.kind.is_paper() && all_driven && !reached && max_speed < self.rest_speed;
        self.reached_for = if settled { self.reached_for + 1 } else { 0 };
        self.still_for = if at_rest { self.still_for + 1 } else { 0 };
        if self.reached_for >= self.hold_ticks {
            Some(Outcome::Converged)
        } else if self.still_for >= self.hold_ticks {
            Some(Outcome::Trapped)
        } else if tick + 1 >= self.max_ticks && self.kind == TaskKind::None {
            Some(Outcome::Completed)
        } else if tick + 1 >= self.max_ticks {
            Some(Outcome::Timeout)
        } else {
            None
        }
    }

    /// The task's measure at this tick, and a polygon's turn error.
    fn error(&self) -> (f64, Option<f64>) {
        match &self.kind {
            TaskKind::Formation | TaskKind::Navigation => (self.paper_error(), None),
            TaskKind::Rendezvous => (task_measure::rendezvous(&self.positions), None),
            TaskKind::Polygon { ring } => {
                let (sides, turns) = task_measure::polygon(&self.positions, ring);
                (sides, Some(turns))
            }
            TaskKind::Consensus { .. } => (task_measure::consensus(&self.velocities), None),
            TaskKind::None => (0.0, None),
        }
    }

    /// Distance to goal, or the largest formation error ‖q_i − q_j − c_ij‖ (and a leader's
    /// distance to its goal, when a formation robot has one).
    fn paper_error(&self) -> f64 {
        match &self.task {
            Task::Navigation { goal, .. } => (self.positions[0] - goal).norm(),
            Task::Formation { edges, .. } => {
                let formation = edges
                    .iter()
                    .map(|e| (self.positions[e.i] - self.positions[e.j] - e.offset).norm())
                    .fold(0.0, f64::max);
                self.goals
                    .iter()
                    .zip(&self.positions)
                    .filter_map(|(goal, q)| goal.map(|g| (q - g).norm()))
                    .fold(formation, f64::max)
            }
        }
    }

    /// Updates the minimum separation and names the first overlap, if any.
    fn collision(&mut self) -> Option<String> {
        match &self.task {
            Task::Navigation { obstacles, .. } => {
                let q = self.positions[0];
                for (k, o) in obstacles.iter().enumerate() {
                    let clearance = (q - o.center).norm() - o.radius;
                    self.measures.min_separation = self.measures.min_separation.min(clearance);
                    if clearance <= 0.0 {
                        return Some(format!("robot {} and obstacle {k}", self.ids[0]));
                    }
                }
                None
            }
            Task::Formation {
                robot_radius,
                obstacles,
                ..
            } => {
                let mut hit = None;
                for (i, q) in self.positions.iter().enumerate() {
                    for (k, o) in obstacles.iter().enumerate() {
                        // A body touching an obstacle (min_separation stays the robots'
                        // centre distance, as for every formation).
                        let clearance = (q - o.center).norm() - o.radius - robot_radius;
                        if clearance <= 0.0 && hit.is_none() {
                            hit = Some(format!("robot {} and obstacle {k}", self.ids[i]));
                        }
                    }
                }
                // A consensus keeps its robots min_separation apart (at least the bodies'
                // 2·r0): closer counts as a collision.
                let (touch, closer) = match self.kind {
                    TaskKind::Consensus { min_separation } => (
                        min_separation,
                        format!(" (closer than min_separation = {min_separation})"),
                    ),
                    _ => (2.0 * robot_radius, String::new()),
                };
                let touching =
                    self.separation
                        .scan(&self.positions, &mut self.measures.min_separation, touch);
                if let (None, Some((i, j))) = (&hit, touching) {
                    hit = Some(format!(
                        "robots {} and {}{closer}",
                        self.ids[i], self.ids[j]
                    ));
                }
                hit
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario(task: &str) -> Scenario {
        let text = format!(
            "version = 1\n[run]\ndt = 0.1\nmax_ticks = 5\n[task]\n{task}\n\
             [agent]\ncommand = [\"./user\"]\n[swarm]\nrobot_radius = 0.1\ngraph = \"directed-ring\"\n\
             [[swarm.robots]]\nid = 1\nstart = [0.0, 0.0]\n[[swarm.robots]]\nid = 2\nstart = [1.0, 0.0]\n\
             [[swarm.robots]]\nid = 3\nstart = [0.5, 0.8660254037844386]\n"
        );
        Scenario::from_recording(std::path::Path::new("t.toml"), &text).unwrap()
    }

    fn states(q: [[f64; 2]; 3], v: [f64; 2]) -> Vec<RobotState> {
        q.iter()
            .enumerate()
            .map(|(k, p)| RobotState {
                id: k as u32 + 1,
                position: *p,
                velocity: v,
                ..RobotState::default()
            })
            .collect()
    }

    const TRIANGLE: [[f64; 2]; 3] = [[0.0, 0.0], [1.0, 0.0], [0.5, 0.8660254037844386]];

    /// A task without a goal runs to its tick limit and ends `completed` (exit 0), or in a
    /// collision.
    #[test]
    fn a_task_without_a_goal_completes_or_collides() {
        let scn = scenario("kind = \"none\"");
        let mut judge = Judge::new(&scn);
        for tick in 0..4 {
            assert_eq!(judge.observe(tick, &states(TRIANGLE, [1.0, 0.0])), None);
        }
        let end = judge.observe(4, &states(TRIANGLE, [1.0, 0.0]));
        assert_eq!(end, Some(Outcome::Completed));
        assert_eq!(Outcome::Completed.exit_code(), 0);
        let mut judge = Judge::new(&scn);
        let close = [[0.0, 0.0], [0.15, 0.0], [0.5, 0.8660254037844386]];
        assert!(matches!(
            judge.observe(0, &states(close, [0.0, 0.0])),
            Some(Outcome::Collision { .. })
        ));
    }

    /// A polygon task converges once the ring is regular for the hold time, moving or not;
    /// a consensus task once the velocities agree, and a breach of its min_separation is a
    /// collision.
    #[test]
    fn polygon_and_consensus_converge_on_their_own_measure() {
        let scn = scenario("kind = \"polygon\"\ntolerance = 1e-6\nhold_time = 0.2");
        let mut judge = Judge::new(&scn);
        assert_eq!(judge.observe(0, &states(TRIANGLE, [3.0, 1.0])), None);
        assert_eq!(
            judge.observe(1, &states(TRIANGLE, [3.0, 1.0])),
            Some(Outcome::Converged)
        );
        assert!(judge.measures().final_turn_error.unwrap() < 1e-12);
        let consensus = scenario("kind = \"consensus\"\ntolerance = 1e-6\nmin_separation = 0.9");
        let mut judge = Judge::new(&consensus);
        assert_eq!(
            judge.observe(0, &states(TRIANGLE, [0.5, 0.5])),
            Some(Outcome::Converged)
        );
        let consensus = scenario("kind = \"consensus\"\ntolerance = 1e-6\nmin_separation = 1.5");
        assert!(matches!(
            Judge::new(&consensus).observe(0, &states(TRIANGLE, [0.5, 0.5])),
            Some(Outcome::Collision { between }) if between.contains("min_separation")
        ));
    }
}
