//! The motion entries of an observation: the heading (unicycles) or velocity (double
//! integrators) of every robot an agent senses (docs/PROTOCOL.md §3).
//!
//! A controller for unicycles or double integrators may want to know where the robots it
//! sees are going, not only where they are. The world appends, after an observation's robot
//! and obstacle entries and before its self entry, one entry per robot whose robot entry has
//! the sensed bit, with that robot's motion state. Robots known only through the
//! communication set get none: a heading or a velocity is what a robot's sensors see of
//! another within the sensing threshold, while the communication set carries the positions
//! and offsets the paper's laws use. The entries are built from the robot entries the
//! impairments left, so a robot left out by `dropout` has no motion entry, and no random
//! number is drawn for them.

use std::collections::HashMap;

use nalgebra::Vector2;

use crate::config::model::world::Dynamics;
use crate::config::model::Scenario;
use crate::wire::messages::{
    Neighbour, FLAG_DOUBLE_INTEGRATOR, FLAG_OBSTACLE, FLAG_SENSED, FLAG_UNICYCLE,
};

/// The entries an observation of the run `scn` can hold at most: every other robot and every
/// obstacle, and where any robot is a unicycle or a double integrator a motion entry for every
/// other robot and the self entry. Shared-memory samples are sized for it (they are loaned
/// before the tick's entries are known).
pub fn max_entries(scn: &Scenario) -> usize {
    let others = scn.robots.len().saturating_sub(1);
    let motion = if scn.has_motion() { others + 1 } else { 0 };
    others + scn.obstacles().len() + motion
}

/// What a motion entry's (and the self entry's) `offset` carries for robot index `i`: a
/// unicycle's heading as (cos θ, sin θ), a double integrator's velocity q̇; nothing for a
/// single integrator.
pub(crate) fn motion_state(
    dynamics: Dynamics,
    heading: f64,
    velocity: Vector2<f64>,
) -> Option<[f64; 2]> {
    match dynamics {
        Dynamics::SingleIntegrator => None,
        Dynamics::Unicycle { .. } => Some([heading.cos(), heading.sin()]),
        Dynamics::DoubleIntegrator { .. } => Some([velocity.x, velocity.y]),
    }
}

/// How a run's motion entries are made: each robot's flag (that of its dynamics; 0 for a
/// single integrator, which has none) and where each robot id's motion state is.
#[derive(Debug, Clone)]
pub(crate) struct MotionEntries {
    flags: Vec<u32>,
    index_of: HashMap<u32, usize>,
}

impl MotionEntries {
    /// The motion entries of a run whose robots `ids` (in index order) move by `dynamics`;
    /// `None` when every robot is a single integrator: their observations have none.
    pub(crate) fn new(dynamics: &[Dynamics], ids: &[u32]) -> Option<Self> {
        let flags: Vec<u32> = dynamics
            .iter()
            .map(|d| match d {
                Dynamics::SingleIntegrator => 0,
                Dynamics::Unicycle { .. } => FLAG_UNICYCLE,
                Dynamics::DoubleIntegrator { .. } => FLAG_DOUBLE_INTEGRATOR,
            })
            .collect();
        if flags.iter().all(|&f| f == 0) {
            return None;
        }
        Some(Self {
            flags,
            index_of: ids.iter().enumerate().map(|(i, &id)| (id, i)).collect(),
        })
    }

    /// Appends to `out` one motion entry per sensed robot among its entries that is not a
    /// single integrator, in their order:
    /// the robot's id, position and radius as its robot entry has them, and its motion state
    /// from `shown` (robot index order: the states the observation shows).
    pub(crate) fn append(&self, shown: &[[f64; 2]], out: &mut Vec<Neighbour>) {
        for k in 0..out.len() {
            let e = out[k];
            if e.flags & (FLAG_SENSED | FLAG_OBSTACLE) != FLAG_SENSED {
                continue;
            }
            let j = self.index_of[&e.id];
            if self.flags[j] == 0 {
                continue;
            }
            out.push(Neighbour {
                id: e.id,
                flags: self.flags[j],
                position: e.position,
                radius: e.radius,
                offset: shown[j],
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire::messages::FLAG_COMMUNICATION;

    fn robot(id: u32, flags: u32) -> Neighbour {
        Neighbour {
            id,
            flags,
            position: [f64::from(id), 0.0],
            radius: 0.5,
            offset: [0.0; 2],
        }
    }

    #[test]
    fn only_sensed_robots_get_a_motion_entry_in_their_order() {
        let dynamics = [Dynamics::DoubleIntegrator { max_accel: 1.0 }; 3];
        let entries = MotionEntries::new(&dynamics, &[7, 3, 5]).unwrap();
        let mut out = vec![
            robot(0, FLAG_OBSTACLE | FLAG_SENSED),
            robot(7, FLAG_COMMUNICATION),
            robot(3, FLAG_COMMUNICATION | FLAG_SENSED),
            robot(5, FLAG_SENSED),
        ];
        entries.append(&[[1.0, 1.5], [3.0, 3.5], [5.0, 5.5]], &mut out);
        let motion: Vec<_> = out[4..]
            .iter()
            .map(|e| (e.id, e.flags, e.position, e.offset))
            .collect();
        assert_eq!(
            motion,
            [
                (3, FLAG_DOUBLE_INTEGRATOR, [3.0, 0.0], [3.0, 3.5]),
                (5, FLAG_DOUBLE_INTEGRATOR, [5.0, 0.0], [5.0, 5.5]),
            ]
        );
        assert!(MotionEntries::new(&[Dynamics::SingleIntegrator], &[1]).is_none());
    }

    #[test]
    fn in_a_mixed_swarm_each_motion_entry_has_its_robots_flag_and_single_integrators_none() {
        let unicycle = Dynamics::Unicycle {
            max_turn_rate: 1.0,
            point_offset: 0.1,
            initial_heading: 0.0,
        };
        let dynamics = [
            unicycle,
            Dynamics::SingleIntegrator,
            Dynamics::DoubleIntegrator { max_accel: 1.0 },
        ];
        let entries = MotionEntries::new(&dynamics, &[1, 2, 3]).unwrap();
        let mut out = vec![
            robot(1, FLAG_SENSED),
            robot(2, FLAG_SENSED),
            robot(3, FLAG_SENSED),
        ];
        entries.append(&[[1.0, 0.0], [0.0, 0.0], [0.5, 0.5]], &mut out);
        let motion: Vec<_> = out[3..].iter().map(|e| (e.id, e.flags)).collect();
        assert_eq!(motion, [(1, FLAG_UNICYCLE), (3, FLAG_DOUBLE_INTEGRATOR)]);
    }
}
