//! The world's true state and its one-tick update.
//!
//! The world process and the in-process simulation both drive a [`Stepper`]; only the way the
//! commands arrive differs (shared memory or a direct call), so their trajectories are equal
//! to the last bit.

use nalgebra::{Point2, Vector2};

use crate::dynamics::{admissible, integrate, Admission};
use crate::scenario::Scenario;
use crate::sensing::Sensing;
use crate::wire::{Neighbour, ObservationHeader, RobotState};

/// The state of every robot and the rules to move it.
#[derive(Debug, Clone)]
pub struct Stepper {
    sensing: Sensing,
    ids: Vec<u32>,
    positions: Vec<Point2<f64>>,
    dt: f64,
    speed_limit: f64,
    tick: u64,
    deadline_misses: u64,
    saturated: u64,
    rejected: u64,
}

impl Stepper {
    /// The state at tick 0: every robot at its start.
    pub fn new(scn: &Scenario) -> Self {
        Self {
            sensing: Sensing::new(scn),
            ids: scn.robots.iter().map(|r| r.id).collect(),
            positions: scn.starts(),
            dt: scn.dt,
            speed_limit: scn.speed_limit,
            tick: 0,
            deadline_misses: 0,
            saturated: 0,
            rejected: 0,
        }
    }

    /// The current tick k.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// Positions q(k), in robot order.
    pub fn positions(&self) -> &[Point2<f64>] {
        &self.positions
    }

    /// Commands that missed their deadline so far.
    pub fn deadline_misses(&self) -> u64 {
        self.deadline_misses
    }

    /// Commands scaled down to the speed limit so far.
    pub fn saturated(&self) -> u64 {
        self.saturated
    }

    /// Non-finite commands replaced by zero velocity so far.
    pub fn rejected(&self) -> u64 {
        self.rejected
    }

    /// Robot index `i`'s observation for the current tick (entries into `out`).
    pub fn observe(&self, i: usize, out: &mut Vec<Neighbour>) -> ObservationHeader {
        self.sensing.observe(self.tick, &self.positions, i, out)
    }

    /// Applies one tick's commands (`None`: missed the deadline, the robot holds still),
    /// writes the tick's record into `record` and advances to tick k+1.
    pub fn advance(&mut self, commands: &[Option<Vector2<f64>>], record: &mut Vec<RobotState>) {
        record.clear();
        for (i, command) in commands.iter().enumerate() {
            let (velocity, missed) = match command {
                Some(u) => {
                    let (v, admission) = admissible(*u, self.speed_limit);
                    self.saturated += u64::from(admission == Admission::Saturated);
                    self.rejected += u64::from(admission == Admission::Rejected);
                    (v, false)
                }
                None => {
                    self.deadline_misses += 1;
                    (Vector2::zeros(), true)
                }
            };
            let q = self.positions[i];
            record.push(RobotState {
                id: self.ids[i],
                missed: u32::from(missed),
                position: [q.x, q.y],
                velocity: [velocity.x, velocity.y],
            });
            self.positions[i] = integrate(q, velocity, self.dt);
        }
        self.tick += 1;
    }
}
