//! The maths' plain parameters drawn from a validated scenario: a robot's controller, the
//! sensing tables and the gain bound. They live here, with the scenario, so that
//! [`crate::math`] knows nothing of configs.

use crate::config::model::{Scenario, Task};
use crate::math::bounds::{m1, m2, GainBound};
use crate::math::control::{Law, PaperLaw};
use crate::math::sensing::Sensing;

/// The controller of robot index `i` of `scn`, a config of the paper's task (which has
/// `[repulsive]`: see [`Scenario::paper_repulsive`]).
pub fn paper_law(scn: &Scenario, i: usize) -> PaperLaw {
    let law = match scn.task {
        Task::Navigation { .. } => Law::Navigation,
        Task::Formation { .. } => Law::Formation,
    };
    PaperLaw {
        law,
        gain: scn.robots[i].gain,
        repulsive: *scn.paper_repulsive(),
        robot_radius: scn.robot_radius(),
    }
}

impl GainBound {
    /// Bound (6) or (11) for `scn`.
    pub fn of(scn: &Scenario) -> Self {
        let configured = scn
            .robots
            .iter()
            .map(|r| r.gain)
            .fold(f64::INFINITY, f64::min);
        let (equation, m_name, m, required) = match &scn.task {
            Task::Navigation { obstacles, .. } => {
                let m = m1(scn.paper_repulsive(), obstacles.iter().map(|o| o.radius));
                ("(6)", "m1", m, obstacles.len() as f64 * m.value)
            }
            Task::Formation {
                robot_radius,
                edges,
                ..
            } => {
                let m = m2(scn.paper_repulsive(), *robot_radius);
                let n = scn.robots.len() as f64;
                let degree_sum = 2.0 * edges.len() as f64;
                ("(11)", "m2", m, 2.0 * m.value * n * (n - 1.0) / degree_sum)
            }
        };
        Self {
            equation,
            m,
            m_name,
            required,
            configured,
            holds: configured > required,
        }
    }
}

impl Sensing {
    /// Builds the communication sets and the sensing threshold of `scn`.
    pub(crate) fn new(scn: &Scenario) -> Self {
        let n = scn.robots.len();
        let mut offsets = vec![Vec::new(); n];
        if let Task::Formation { edges, .. } = &scn.task {
            for e in edges {
                offsets[e.i].push((e.j, e.offset));
                // A directed edge: only robot i hears robot j.
                if !e.directed {
                    offsets[e.j].push((e.i, -e.offset));
                }
            }
            for list in &mut offsets {
                list.sort_by_key(|(j, _)| *j);
            }
        }
        Self {
            ids: scn.robots.iter().map(|r| r.id).collect(),
            offsets,
            d: scn.sensing_threshold,
            robot_radius: scn.robot_radius(),
            goals: scn.robots.iter().map(|r| r.goal).collect(),
            obstacles: scn
                .obstacles()
                .iter()
                .map(|o| (o.center, o.radius))
                .collect(),
        }
    }
}
