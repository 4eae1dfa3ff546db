//! The world's true state and its one-tick update.
//!
//! The world process and the in-process simulation both drive a [`Stepper`]; only the way the
//! commands arrive differs (shared memory or a direct call), so their trajectories are equal
//! to the last bit.

use std::cell::RefCell;

use nalgebra::{Point2, Vector2};

use crate::config::model::Scenario;
use crate::math::dynamics::{admissible, integrate, Admission};
use crate::math::sensing::Sensing;
use crate::math::sensing_grid::{SensingGrid, GRID_FROM};
use crate::run::impair::{Impair, ImpairmentCounts};
use crate::wire::messages::{
    Neighbour, ObservationHeader, RobotState, STATUS_ABSENT, STATUS_APPLIED, STATUS_LOST,
    STATUS_MISSED, STATUS_REJECTED, STATUS_SATURATED, STATUS_STALE,
};

/// What the world has for one robot when a tick ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Input {
    /// The agent's velocity command for this tick.
    Command(Vector2<f64>),
    /// The agent is connected but its command did not come in time: the robot holds still.
    Missed,
    /// No agent is connected (dead or restarting): the robot holds still.
    Absent,
    /// Real-time mode: commands came, all too old; the robot holds still.
    Stale,
}

/// The state of every robot and the rules to move it.
#[derive(Debug, Clone)]
pub struct Stepper {
    sensing: Sensing,
    /// Built for large swarms only (see [`GRID_FROM`]), over the current positions.
    grid: Option<SensingGrid>,
    scratch: RefCell<Vec<usize>>,
    /// The config's `[impairments]`, if any.
    impair: Option<Impair>,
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
        let sensing = Sensing::new(scn);
        let positions = scn.starts();
        let grid = (positions.len() >= GRID_FROM).then(|| {
            let mut grid = SensingGrid::new(sensing.reach());
            grid.rebuild(&positions);
            grid
        });
        Self {
            sensing,
            grid,
            scratch: RefCell::new(Vec::new()),
            impair: scn
                .impairments
                .map(|params| Impair::new(params, &positions)),
            ids: scn.robots.iter().map(|r| r.id).collect(),
            positions,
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

    /// What the config's `[impairments]` did so far (`None` without the table).
    pub fn impairment_counts(&self) -> Option<ImpairmentCounts> {
        self.impair.as_ref().map(Impair::counts)
    }

    /// Robot index `i`'s observation for the current tick (entries into `out`), impaired
    /// as the config's `[impairments]` say.
    pub fn observe(&self, i: usize, out: &mut Vec<Neighbour>) -> ObservationHeader {
        let Some(impair) = &self.impair else {
            return self.observe_exactly(i, &self.positions, out);
        };
        let (shown, delayed) = impair.shown(self.tick, &self.positions);
        let mut header = if delayed {
            // The grid holds the current positions: the full scan senses the old ones.
            self.sensing.observe(self.tick, shown, i, out)
        } else {
            self.observe_exactly(i, shown, out)
        };
        impair.observation(self.tick, i, delayed, &mut header, out);
        header
    }

    /// Robot index `i`'s exact observation of the robots at `positions` (the current ones).
    fn observe_exactly(
        &self,
        i: usize,
        positions: &[Point2<f64>],
        out: &mut Vec<Neighbour>,
    ) -> ObservationHeader {
        match &self.grid {
            Some(grid) => self.sensing.observe_near(
                self.tick,
                positions,
                grid,
                i,
                &mut self.scratch.borrow_mut(),
                out,
            ),
            None => self.sensing.observe(self.tick, positions, i, out),
        }
    }

    /// Applies one tick's inputs (a robot without a command holds still), writes the tick's
    /// record into `record` and advances to tick k+1.
    pub fn advance(&mut self, inputs: &[Input], record: &mut Vec<RobotState>) {
        record.clear();
        for (i, input) in inputs.iter().enumerate() {
            let lost = match (input, &self.impair) {
                (Input::Command(_), Some(impair)) => impair.lost_command(self.tick, i),
                _ => None,
            };
            let (velocity, status) = match input {
                Input::Command(_) if lost.is_some() => {
                    (lost.unwrap_or_else(Vector2::zeros), STATUS_LOST)
                }
                Input::Command(u) => match admissible(*u, self.speed_limit) {
                    (v, Admission::Accepted) => (v, STATUS_APPLIED),
                    (v, Admission::Saturated) => {
                        self.saturated += 1;
                        (v, STATUS_SATURATED)
                    }
                    (v, Admission::Rejected) => {
                        self.rejected += 1;
                        (v, STATUS_REJECTED)
                    }
                },
                Input::Missed => {
                    self.deadline_misses += 1;
                    (Vector2::zeros(), STATUS_MISSED)
                }
                Input::Absent => (Vector2::zeros(), STATUS_ABSENT),
                Input::Stale => {
                    self.deadline_misses += 1;
                    (Vector2::zeros(), STATUS_STALE)
                }
            };
            if let (Some(impair), Input::Command(_)) = (&mut self.impair, input) {
                impair.applied(i, velocity);
            }
            let q = self.positions[i];
            record.push(RobotState {
                id: self.ids[i],
                status,
                position: [q.x, q.y],
                velocity: [velocity.x, velocity.y],
            });
            self.positions[i] = integrate(q, velocity, self.dt);
        }
        if let Some(grid) = &mut self.grid {
            grid.rebuild(&self.positions);
        }
        if let Some(impair) = &mut self.impair {
            impair.advanced(&self.positions);
        }
        self.tick += 1;
    }
}
