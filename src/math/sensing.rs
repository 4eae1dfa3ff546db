//! The sensing rule: what robot i is allowed to know at a tick (docs/MATH.md §6).
//!
//! Robot i learns exactly its communication set N_i (at any range, with the offsets c_ij),
//! the robots j with β_ij < d, and the obstacles with β_o < d. This is the only place in the
//! product where that rule is applied; the world process and the in-process simulation both
//! call it, so what an agent sees cannot differ between them.

use nalgebra::{Point2, Vector2};

use crate::math::potential::{beta_obstacle, beta_pair};
use crate::math::sensing_grid::SensingGrid;
use crate::wire::messages::{
    Neighbour, ObservationHeader, FLAG_COMMUNICATION, FLAG_OBSTACLE, FLAG_SENSED,
};

/// The per-run sensing tables, built once from a scenario.
#[derive(Debug, Clone)]
pub(crate) struct Sensing {
    pub(crate) ids: Vec<u32>,
    /// `offsets[i]` lists (j, c_ij) for j ∈ N_i, sorted by j.
    pub(crate) offsets: Vec<Vec<(usize, Vector2<f64>)>>,
    pub(crate) d: f64,
    pub(crate) robot_radius: f64,
    /// Each robot's goal, if it has one (sent in its header).
    pub(crate) goals: Vec<Option<Point2<f64>>>,
    pub(crate) obstacles: Vec<(Point2<f64>, f64)>,
}

impl Sensing {
    /// Fills `out` with robot `i`'s entries for the given positions and returns the header.
    ///
    /// Entries come in a fixed order (obstacles by index, then robots by index), so that the
    /// control law's sums are bit-identical wherever they are computed.
    pub(crate) fn observe(
        &self,
        tick: u64,
        positions: &[Point2<f64>],
        i: usize,
        out: &mut Vec<Neighbour>,
    ) -> ObservationHeader {
        self.observe_among(tick, positions, i, 0..positions.len(), out)
    }

    /// The same observation as [`Self::observe`], entry for entry, looking only at the
    /// robots `grid` (built over `positions`) puts near robot `i` and at its communication
    /// set; `scratch` holds the candidates.
    pub(crate) fn observe_near(
        &self,
        tick: u64,
        positions: &[Point2<f64>],
        grid: &SensingGrid,
        i: usize,
        scratch: &mut Vec<usize>,
        out: &mut Vec<Neighbour>,
    ) -> ObservationHeader {
        scratch.clear();
        grid.candidates(positions[i], scratch);
        scratch.extend(self.offsets[i].iter().map(|(j, _)| *j));
        scratch.sort_unstable();
        scratch.dedup();
        self.observe_among(tick, positions, i, scratch.iter().copied(), out)
    }

    /// The largest distance between two robots' centres at which they sense each other.
    pub(crate) fn reach(&self) -> f64 {
        (self.d + 4.0 * self.robot_radius * self.robot_radius).sqrt()
    }

    /// Robot `i`'s observation among the robots `candidates` (increasing indices, every
    /// robot that may be sensed and every communication neighbour among them).
    fn observe_among(
        &self,
        tick: u64,
        positions: &[Point2<f64>],
        i: usize,
        candidates: impl Iterator<Item = usize>,
        out: &mut Vec<Neighbour>,
    ) -> ObservationHeader {
        out.clear();
        let q = positions[i];
        for (k, &(center, radius)) in self.obstacles.iter().enumerate() {
            if beta_obstacle(q, center, radius) < self.d {
                out.push(Neighbour {
                    id: k as u32,
                    flags: FLAG_OBSTACLE | FLAG_SENSED,
                    position: [center.x, center.y],
                    radius,
                    offset: [0.0, 0.0],
                });
            }
        }
        let mut comm = self.offsets[i].iter().peekable();
        for j in candidates {
            if j == i {
                continue;
            }
            let qj = positions[j];
            let offset = match comm.peek() {
                Some(&&(cj, c)) if cj == j => {
                    comm.next();
                    Some(c)
                }
                _ => None,
            };
            let sensed = beta_pair(q, qj, self.robot_radius) < self.d;
            if offset.is_none() && !sensed {
                continue;
            }
            let mut flags = 0;
            if offset.is_some() {
                flags |= FLAG_COMMUNICATION;
            }
            if sensed {
                flags |= FLAG_SENSED;
            }
            let c = offset.unwrap_or_else(Vector2::zeros);
            out.push(Neighbour {
                id: self.ids[j],
                flags,
                position: [qj.x, qj.y],
                radius: self.robot_radius,
                offset: [c.x, c.y],
            });
        }
        let goal = self.goals[i].unwrap_or_else(Point2::origin);
        ObservationHeader {
            tick,
            position: [q.x, q.y],
            goal: [goal.x, goal.y],
            has_goal: u32::from(self.goals[i].is_some()),
            entries: out.len() as u32,
            sent_ns: 0,
        }
    }
}
