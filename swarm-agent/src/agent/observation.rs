//! What a controller is given each tick: a read-only view of the robot's observation in the
//! world's own layout (no copy), with the geometry as nalgebra types.

use nalgebra::Point2;

use crate::wire::messages::{
    point, Neighbour, ObservationHeader, FLAG_COMMUNICATION, FLAG_OBSTACLE, FLAG_SENSED,
};

/// Everything robot i may know at one tick: its own state and the robots and obstacles of
/// its communication set and sensing radius (the world has filtered out everything else).
#[derive(Debug, Clone, Copy)]
pub struct Observation<'a> {
    robot: u32,
    dt: f64,
    header: &'a ObservationHeader,
    entries: &'a [Neighbour],
}

impl<'a> Observation<'a> {
    /// Robot `robot`'s observation, from the world's header and entries; `dt` is the run's
    /// step (for [`Self::time`]).
    pub fn new(
        robot: u32,
        dt: f64,
        header: &'a ObservationHeader,
        entries: &'a [Neighbour],
    ) -> Self {
        Self {
            robot,
            dt,
            header,
            entries,
        }
    }

    /// The robot's id, as in the config.
    pub fn robot(&self) -> u32 {
        self.robot
    }

    /// The tick k this observation belongs to.
    pub fn tick(&self) -> u64 {
        self.header.tick
    }

    /// Simulated time k·dt.
    pub fn time(&self) -> f64 {
        self.header.tick as f64 * self.dt
    }

    /// The robot's own position q_i(k).
    pub fn position(&self) -> Point2<f64> {
        point(self.header.position)
    }

    /// The robot's goal, if the config gives it one.
    pub fn goal(&self) -> Option<Point2<f64>> {
        (self.header.has_goal == 1).then(|| point(self.header.goal))
    }

    /// Every entry, in the world's order (obstacles by index, then robots by index).
    pub fn entries(&self) -> &'a [Neighbour] {
        self.entries
    }

    /// The robots of the communication set N_i, with their desired offsets.
    pub fn neighbours(&self) -> impl Iterator<Item = &'a Neighbour> {
        self.entries
            .iter()
            .filter(|e| e.flags & (FLAG_COMMUNICATION | FLAG_OBSTACLE) == FLAG_COMMUNICATION)
    }

    /// The robots inside the sensing radius (β < d).
    pub fn sensed_robots(&self) -> impl Iterator<Item = &'a Neighbour> {
        self.entries
            .iter()
            .filter(|e| e.flags & (FLAG_SENSED | FLAG_OBSTACLE) == FLAG_SENSED)
    }

    /// The obstacles inside the sensing radius.
    pub fn obstacles(&self) -> impl Iterator<Item = &'a Neighbour> {
        self.entries
            .iter()
            .filter(|e| e.flags & FLAG_OBSTACLE == FLAG_OBSTACLE)
    }

    /// Seconds of simulated time per tick.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The robot's own motion state: a unicycle's heading or a double integrator's velocity
    /// (from the self entry), or a single integrator's nothing.
    pub fn own_motion(&self) -> crate::math::drive::OwnMotion {
        crate::math::drive::OwnMotion::of(self.entries)
    }

    /// The motion state of every robot it senses, in the world's order (robots by index),
    /// with the robot's motion entry (its `id`, and its `position` as the robot's entry has
    /// it): unicycles' headings or double integrators' velocities, as of the tick the
    /// observation shows (older under `[impairments] delay_ticks`). None in a
    /// single-integrator run, and none for a robot the observation left out.
    pub fn sensed_motions(
        &self,
    ) -> impl Iterator<Item = (&'a Neighbour, crate::math::drive::SensedMotion)> {
        self.entries
            .iter()
            .filter_map(|e| crate::math::drive::SensedMotion::of(e).map(|m| (e, m)))
    }

    /// The motion state of the sensed robot `id` (`None` when it is not sensed this tick, or
    /// in a single-integrator run).
    pub fn motion_of(&self, id: u32) -> Option<crate::math::drive::SensedMotion> {
        self.sensed_motions()
            .find(|(e, _)| e.id == id)
            .map(|(_, m)| m)
    }

    /// The raw header, as the world wrote it.
    pub fn header(&self) -> &'a ObservationHeader {
        self.header
    }
}
