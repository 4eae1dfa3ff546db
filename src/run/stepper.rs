//! The world's true state and its one-tick update.
//!
//! The world process and the in-process simulation both drive a [`Stepper`]; only the way the
//! commands arrive differs (shared memory or a direct call), so their trajectories are equal
//! to the last bit.

use std::cell::RefCell;

use nalgebra::{Point2, Vector2};

use crate::config::model::world::Dynamics;
use crate::config::model::Scenario;
use crate::math::dynamics::{
    accelerate, admissible, admissible_turn, integrate, turn, wrap_angle, Admission, Pose,
};
use crate::math::sensing::Sensing;
use crate::math::sensing_grid::{SensingGrid, GRID_FROM};
use crate::run::impair::{Impair, ImpairmentCounts};
use crate::run::motion_entries::{motion_state, MotionEntries};
use crate::wire::messages::{
    Neighbour, ObservationHeader, RobotState, FLAG_DOUBLE_INTEGRATOR, FLAG_SELF, FLAG_UNICYCLE,
    STATUS_ABSENT, STATUS_APPLIED, STATUS_LOST, STATUS_MISSED, STATUS_MOTION, STATUS_REJECTED,
    STATUS_SATURATED, STATUS_STALE,
};

/// What the world has for one robot when a tick ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Input {
    /// The agent's command for this tick: a velocity, or (v, ω) for a unicycle, or an
    /// acceleration for a double integrator.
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
    /// How each robot moves.
    dynamics: Vec<Dynamics>,
    /// Whether any robot is not a single integrator (the records then hold motion entries).
    has_motion: bool,
    /// Each robot's heading θ (unicycles; else unused).
    headings: Vec<f64>,
    /// Each robot's velocity q̇ (double integrators; else unused).
    velocities: Vec<Vector2<f64>>,
    /// Each robot's motion state as motion entries carry it (empty for single integrators).
    motion: Vec<[f64; 2]>,
    /// How observations get their motion entries (`None` for single integrators).
    motion_entries: Option<MotionEntries>,
    dt: f64,
    /// Each robot's speed limit.
    speed_limits: Vec<f64>,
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
        let dynamics: Vec<Dynamics> = scn.robots.iter().map(|r| r.dynamics).collect();
        let headings: Vec<f64> = dynamics
            .iter()
            .map(|d| match *d {
                Dynamics::Unicycle {
                    initial_heading, ..
                } => wrap_angle(initial_heading),
                _ => 0.0,
            })
            .collect();
        let has_motion = scn.has_motion();
        // A single integrator's slot in a mixed swarm stays zero: it has no motion entry.
        let motion: Vec<[f64; 2]> = if has_motion {
            (dynamics.iter().zip(&headings))
                .map(|(d, h)| motion_state(*d, *h, Vector2::zeros()).unwrap_or_default())
                .collect()
        } else {
            Vec::new()
        };
        let ids: Vec<u32> = scn.robots.iter().map(|r| r.id).collect();
        Self {
            sensing,
            grid,
            scratch: RefCell::new(Vec::new()),
            impair: scn
                .impairments
                .map(|params| Impair::new(params, &positions, &motion)),
            motion_entries: MotionEntries::new(&dynamics, &ids),
            ids,
            dynamics,
            has_motion,
            headings,
            velocities: vec![Vector2::zeros(); positions.len()],
            motion,
            positions,
            dt: scn.dt,
            speed_limits: scn.robots.iter().map(|r| r.speed_limit).collect(),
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
    /// as the config's `[impairments]` say; for unicycles and double integrators followed by
    /// the motion entries of the robots it senses and its self entry (docs/PROTOCOL.md §3).
    pub fn observe(&self, i: usize, out: &mut Vec<Neighbour>) -> ObservationHeader {
        let mut header = self.observe_impaired(i, out);
        if let Some(entries) = &self.motion_entries {
            let shown = match &self.impair {
                Some(impair) => impair.shown_motion(self.tick, &self.motion),
                None => &self.motion,
            };
            entries.append(shown, out);
        }
        if let Some(own) = self.own_entry(i) {
            out.push(own);
        }
        header.entries = out.len() as u32;
        header
    }

    /// Robot index `i`'s self entry (unicycles and double integrators only): its own
    /// motion state, exact and current whatever the impairments (docs/PROTOCOL.md §3).
    fn own_entry(&self, i: usize) -> Option<Neighbour> {
        let (flags, radius) = match self.dynamics[i] {
            Dynamics::SingleIntegrator => return None,
            Dynamics::Unicycle { point_offset, .. } => (FLAG_UNICYCLE, point_offset),
            Dynamics::DoubleIntegrator { .. } => (FLAG_DOUBLE_INTEGRATOR, 0.0),
        };
        let offset = self.motion[i];
        let q = self.positions[i];
        Some(Neighbour {
            id: self.ids[i],
            flags: FLAG_SELF | flags,
            position: [q.x, q.y],
            radius,
            offset,
        })
    }

    /// Robot index `i`'s observation of the others, impaired as `[impairments]` says.
    fn observe_impaired(&self, i: usize, out: &mut Vec<Neighbour>) -> ObservationHeader {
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

    /// Robot `i`'s command as its dynamics admit it: saturated to the limits, or rejected.
    fn admit(&self, i: usize, u: Vector2<f64>) -> (Vector2<f64>, Admission) {
        match self.dynamics[i] {
            Dynamics::SingleIntegrator => admissible(u, self.speed_limits[i]),
            Dynamics::Unicycle { max_turn_rate, .. } => {
                admissible_turn(u, self.speed_limits[i], max_turn_rate)
            }
            Dynamics::DoubleIntegrator { max_accel } => admissible(u, max_accel),
        }
    }

    /// The command of a robot without one: stand still (zero velocity, zero (v, ω)); a double
    /// integrator brakes towards rest as hard as `max_accel` allows.
    fn hold(&self, i: usize) -> Vector2<f64> {
        match self.dynamics[i] {
            Dynamics::DoubleIntegrator { max_accel } => {
                admissible(-self.velocities[i] / self.dt, max_accel).0
            }
            _ => Vector2::zeros(),
        }
    }

    /// Moves robot `i` for one tick under the admitted command `u`; returns the velocity
    /// applied from k to k+1 (for a unicycle the chord's, Δq/dt) and whether a speed cap
    /// acted on it.
    fn move_robot(&mut self, i: usize, u: Vector2<f64>) -> (Vector2<f64>, bool) {
        let (q, dt) = (self.positions[i], self.dt);
        match self.dynamics[i] {
            Dynamics::SingleIntegrator => {
                self.positions[i] = integrate(q, u, dt);
                (u, false)
            }
            Dynamics::Unicycle { .. } => {
                let pose = Pose {
                    q,
                    heading: self.headings[i],
                };
                let next = turn(pose, u, dt);
                (self.positions[i], self.headings[i]) = (next.q, next.heading);
                ((next.q - q) / dt, false)
            }
            Dynamics::DoubleIntegrator { .. } => {
                let (next, v, capped) =
                    accelerate(q, self.velocities[i], u, dt, self.speed_limits[i]);
                (self.positions[i], self.velocities[i]) = (next, v);
                (v, capped)
            }
        }
    }

    /// Applies one tick's inputs (a robot without a command holds still; a double integrator
    /// brakes towards rest within its acceleration limit), writes the tick's record into `record` (the robots'
    /// states, then, when any robot is a unicycle or a double integrator, one motion entry
    /// per robot, [`STATUS_MOTION`]: heading and command, zero heading for the others) and
    /// advances to tick k+1.
    pub fn advance(&mut self, inputs: &[Input], record: &mut Vec<RobotState>) {
        record.clear();
        let mut motion = Vec::new();
        for (i, input) in inputs.iter().enumerate() {
            let lost = match (input, &self.impair) {
                (Input::Command(_), Some(impair)) => impair.lost_command(self.tick, i),
                _ => None,
            };
            let (command, mut status) = match input {
                Input::Command(_) if lost.is_some() => {
                    (lost.unwrap_or_else(Vector2::zeros), STATUS_LOST)
                }
                Input::Command(u) => match self.admit(i, *u) {
                    (v, Admission::Accepted) => (v, STATUS_APPLIED),
                    (v, Admission::Saturated) => (v, STATUS_SATURATED),
                    (v, Admission::Rejected) => (v, STATUS_REJECTED),
                },
                Input::Missed | Input::Stale => (self.hold(i), STATUS_MISSED),
                Input::Absent => (self.hold(i), STATUS_ABSENT),
            };
            if matches!(input, Input::Stale) {
                status = STATUS_STALE;
            }
            if let (Some(impair), Input::Command(_)) = (&mut self.impair, input) {
                impair.applied(i, command);
            }
            let q = self.positions[i];
            let heading = self.headings[i];
            let (velocity, capped) = self.move_robot(i, command);
            if capped && status == STATUS_APPLIED {
                status = STATUS_SATURATED;
            }
            match status {
                STATUS_SATURATED => self.saturated += 1,
                STATUS_REJECTED => self.rejected += 1,
                STATUS_MISSED | STATUS_STALE => self.deadline_misses += 1,
                _ => {}
            }
            record.push(RobotState {
                id: self.ids[i],
                status,
                position: [q.x, q.y],
                velocity: [velocity.x, velocity.y],
            });
            if self.has_motion {
                let shown = match self.dynamics[i] {
                    Dynamics::Unicycle { .. } => heading,
                    _ => 0.0,
                };
                motion.push(RobotState {
                    id: self.ids[i],
                    status: STATUS_MOTION,
                    position: [shown, 0.0],
                    velocity: [command.x, command.y],
                });
            }
        }
        record.extend_from_slice(&motion);
        for (i, state) in self.motion.iter_mut().enumerate() {
            if let Some(now) = motion_state(self.dynamics[i], self.headings[i], self.velocities[i])
            {
                *state = now;
            }
        }
        if let Some(grid) = &mut self.grid {
            grid.rebuild(&self.positions);
        }
        if let Some(impair) = &mut self.impair {
            impair.advanced(&self.positions, &self.motion);
        }
        self.tick += 1;
    }
}
