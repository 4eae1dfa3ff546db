//! The control laws, as pure functions of an observation: the same code runs in the agent
//! process, in the in-process simulation and in the tests.

use nalgebra::Vector2;

use crate::math::potential::{beta_obstacle, beta_pair, Repulsive};
use crate::wire::messages::{
    point, vector, Neighbour, ObservationHeader, FLAG_COMMUNICATION, FLAG_OBSTACLE, FLAG_SENSED,
};
use crate::wire::names::Named;

/// Which of the paper's laws a robot runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Law {
    /// Sec. V: u = −∇(k_a‖q−q*‖² + Σ_o r(β_o)) over the sensed obstacles.
    Navigation,
    /// Sec. VI, law (8): u_i = −k_i Σ_{N_i}(q_i−q_j−c_ij) − Σ_{M_i} 2 r'(β_ij)(q_i−q_j).
    Formation,
}

impl Named for Law {
    const ALL: &'static [Self] = &[Self::Navigation, Self::Formation];
    fn name(self) -> &'static str {
        match self {
            Self::Navigation => "navigation",
            Self::Formation => "formation",
        }
    }
}

/// Everything one robot's controller knows besides its observations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperLaw {
    /// The law.
    pub law: Law,
    /// k_a (navigation) or k_i (formation).
    pub gain: f64,
    /// r(β).
    pub repulsive: Repulsive,
    /// Body radius r0 of every robot (formation).
    pub robot_radius: f64,
}

impl PaperLaw {
    /// The velocity command for one observation.
    pub fn velocity(&self, header: &ObservationHeader, entries: &[Neighbour]) -> Vector2<f64> {
        match self.law {
            Law::Navigation => self.navigation(header, entries),
            Law::Formation => self.formation(header, entries),
        }
    }

    fn navigation(&self, header: &ObservationHeader, entries: &[Neighbour]) -> Vector2<f64> {
        let q = point(header.position);
        let mut u = -2.0 * self.gain * (q - point(header.goal));
        for e in entries
            .iter()
            .filter(|e| e.has(FLAG_OBSTACLE | FLAG_SENSED))
        {
            let center = point(e.position);
            let beta = beta_obstacle(q, center, e.radius);
            u -= 2.0 * self.repulsive.d1(beta) * (q - center);
        }
        u
    }

    fn formation(&self, header: &ObservationHeader, entries: &[Neighbour]) -> Vector2<f64> {
        let q = point(header.position);
        let mut attraction = Vector2::zeros();
        let mut repulsion = Vector2::zeros();
        for e in entries.iter().filter(|e| !e.has(FLAG_OBSTACLE)) {
            let qj = point(e.position);
            if e.has(FLAG_COMMUNICATION) {
                attraction += (q - qj) - vector(e.offset);
            }
            if e.has(FLAG_SENSED) {
                let beta = beta_pair(q, qj, self.robot_radius);
                repulsion += 2.0 * self.repulsive.d1(beta) * (q - qj);
            }
        }
        -self.gain * attraction - repulsion
    }
}
