//! Scalar potentials on the plane with their derivatives: the single robot's φ and any other
//! field the analysis should handle (e.g. docs/MATH.md §8.1's counterexample in the tests).

use nalgebra::{Matrix2, Point2, Vector2};

use crate::config::model::{Scenario, Task};
use crate::math::potential::{beta_obstacle, Repulsive};

/// A C² potential φ on (part of) the plane, whose gradient flow q̇ = −∇φ is the closed loop.
pub trait Field2: Sync {
    /// φ(q).
    fn value(&self, q: Point2<f64>) -> f64;
    /// ∇φ(q).
    fn gradient(&self, q: Point2<f64>) -> Vector2<f64>;
    /// ∇²φ(q).
    fn hessian(&self, q: Point2<f64>) -> Matrix2<f64>;
    /// Whether q is in the free space (outside every obstacle).
    fn is_free(&self, q: Point2<f64>) -> bool;
    /// The goal q* (the intended minimum).
    fn goal(&self) -> Point2<f64>;
    /// Δφ(q) = trace ∇²φ(q).
    fn laplacian(&self, q: Point2<f64>) -> f64 {
        self.hessian(q).trace()
    }
}

/// The single robot's φ = k_a‖q − q*‖² + Σ_o r(β_o) (Sec. V).
#[derive(Debug, Clone, PartialEq)]
pub struct NavigationField {
    /// Attractive gain k_a.
    pub k_a: f64,
    /// The goal q*.
    pub goal: Point2<f64>,
    /// (centre, radius) of each obstacle.
    pub obstacles: Vec<(Point2<f64>, f64)>,
    /// r(β).
    pub repulsive: Repulsive,
}

impl NavigationField {
    /// The field of a navigation scenario, or `None` for a formation.
    pub fn of(scn: &Scenario) -> Option<Self> {
        let Task::Navigation { goal, obstacles } = &scn.task else {
            return None;
        };
        Some(Self {
            k_a: scn.robots[0].gain,
            goal: *goal,
            obstacles: obstacles.iter().map(|o| (o.center, o.radius)).collect(),
            repulsive: *scn.paper_repulsive(),
        })
    }

    /// The same scene with another gain.
    pub fn with_gain(&self, k_a: f64) -> Self {
        Self {
            k_a,
            ..self.clone()
        }
    }
}

impl Field2 for NavigationField {
    fn value(&self, q: Point2<f64>) -> f64 {
        let repulsion: f64 = self
            .obstacles
            .iter()
            .map(|&(c, r)| self.repulsive.value(beta_obstacle(q, c, r)))
            .sum();
        self.k_a * (q - self.goal).norm_squared() + repulsion
    }

    fn gradient(&self, q: Point2<f64>) -> Vector2<f64> {
        self.obstacles
            .iter()
            .fold(2.0 * self.k_a * (q - self.goal), |g, &(c, r)| {
                g + 2.0 * self.repulsive.d1(beta_obstacle(q, c, r)) * (q - c)
            })
    }

    fn hessian(&self, q: Point2<f64>) -> Matrix2<f64> {
        self.obstacles
            .iter()
            .fold(Matrix2::identity() * (2.0 * self.k_a), |h, &(c, r)| {
                let beta = beta_obstacle(q, c, r);
                let v = q - c;
                h + Matrix2::identity() * (2.0 * self.repulsive.d1(beta))
                    + v * v.transpose() * (4.0 * self.repulsive.d2(beta))
            })
    }

    fn is_free(&self, q: Point2<f64>) -> bool {
        self.obstacles
            .iter()
            .all(|&(c, r)| beta_obstacle(q, c, r) > 0.0)
    }

    fn goal(&self) -> Point2<f64> {
        self.goal
    }
}

/// Eigenvalues of a symmetric 2×2 matrix, smallest first.
pub(crate) fn eigenvalues(h: &Matrix2<f64>) -> [f64; 2] {
    let mean = 0.5 * (h[(0, 0)] + h[(1, 1)]);
    let half_diff = 0.5 * (h[(0, 0)] - h[(1, 1)]);
    let radius = (half_diff * half_diff + h[(0, 1)] * h[(1, 0)])
        .max(0.0)
        .sqrt();
    [mean - radius, mean + radius]
}
