//! The smallest Laplacian Δφ over the reachable set W of a single robot, found by adaptive
//! sampling: a uniform grid, a polar grid in β-coordinates around every obstacle (so thin
//! bands are resolved however thin they are), and a local refinement of the best points.

use nalgebra::{Point2, Vector2};
use serde::Serialize;

use super::field::{Field2, NavigationField};
use super::region::Region;

/// Where Δφ is smallest over W, and how finely W was searched.
#[derive(Debug, Clone, Serialize)]
pub struct LaplacianMinimum {
    /// The smallest Δφ found.
    pub value: f64,
    /// Where.
    pub at: [f64; 2],
    /// Whether it is positive (then no critical point in W is a local maximum).
    pub positive: bool,
    /// What the bound guarantees: Δφ ≥ 4(k_a − M·m₁) (negative when (6) fails).
    pub guaranteed: f64,
    /// Points evaluated.
    pub samples: usize,
    /// The search's resolution, in words.
    pub resolution: String,
}

/// Points at which Δφ is evaluated: W's grid plus β-polar grids around each obstacle.
fn candidates(
    field: &NavigationField,
    region: &Region<NavigationField>,
    grid_steps: usize,
) -> (Vec<Point2<f64>>, String) {
    let h = 2.0 * region.radius / grid_steps as f64;
    let mut points = region.grid(h);
    let (c, d) = (field.repulsive.c(), field.repulsive.d());
    const BETAS: usize = 400;
    const ANGLES: usize = 720;
    for &(center, radius) in &field.obstacles {
        for kb in 0..=BETAS {
            // Geometric towards contact on (0, c), linear across the band [c, d].
            let beta = if kb < BETAS / 4 {
                c * 10f64.powf(-6.0 * (1.0 - kb as f64 / (BETAS / 4) as f64))
            } else {
                c + (d - c) * (kb - BETAS / 4) as f64 / (BETAS - BETAS / 4) as f64
            };
            let rho = (beta + radius * radius).sqrt();
            for ka in 0..ANGLES {
                let theta = std::f64::consts::TAU * ka as f64 / ANGLES as f64;
                let q = center + Vector2::new(theta.cos(), theta.sin()) * rho;
                if region.contains(q) {
                    points.push(q);
                }
            }
        }
    }
    let words = format!(
        "grid h = {h:.3e} over W; around each obstacle {BETAS} β-levels (geometric on (1e-6·c, c), linear on [c, d]) × {ANGLES} angles; best 8 points refined by compass search to {:.1e}",
        region.radius * 1e-9
    );
    (points, words)
}

/// The smallest Δφ over W, with the bound's guarantee beside it.
pub fn minimum_over_w(
    field: &NavigationField,
    region: &Region<NavigationField>,
    m1: f64,
) -> LaplacianMinimum {
    let (points, resolution) = candidates(field, region, 400);
    let mut scored: Vec<(f64, Point2<f64>)> =
        points.iter().map(|&q| (field.laplacian(q), q)).collect();
    scored.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best = scored
        .first()
        .copied()
        .unwrap_or((f64::INFINITY, field.goal));
    for &(value, q) in scored.iter().take(8) {
        let refined = compass_search(
            |p| field.laplacian(p),
            |p| region.contains(p),
            q,
            value,
            region.radius / 400.0,
        );
        if refined.0 < best.0 {
            best = refined;
        }
    }
    LaplacianMinimum {
        value: best.0,
        at: [best.1.x, best.1.y],
        positive: best.0 > 0.0,
        guaranteed: 4.0 * (field.k_a - field.obstacles.len() as f64 * m1),
        samples: points.len(),
        resolution,
    }
}

/// Minimises `f` from `start` by compass search, staying where `allowed` holds.
fn compass_search(
    f: impl Fn(Point2<f64>) -> f64,
    allowed: impl Fn(Point2<f64>) -> bool,
    start: Point2<f64>,
    value: f64,
    step: f64,
) -> (f64, Point2<f64>) {
    let (mut best, mut q, mut h) = (value, start, step);
    let floor = step * 1e-7;
    let dirs = [
        Vector2::new(1.0, 0.0),
        Vector2::new(-1.0, 0.0),
        Vector2::new(0.0, 1.0),
        Vector2::new(0.0, -1.0),
    ];
    while h > floor {
        let improved = dirs
            .iter()
            .map(|d| q + d * h)
            .filter(|&p| allowed(p))
            .map(|p| (f(p), p))
            .filter(|(v, _)| *v < best)
            .min_by(|a, b| a.0.total_cmp(&b.0));
        match improved {
            Some((v, p)) => {
                best = v;
                q = p;
            }
            None => h *= 0.5,
        }
    }
    (best, q)
}

/// Trace (10) of a formation at positions `q`: −∇·f for law (8) (docs/MATH.md §6), i.e.
/// 2Σ_i k_i|N_i| + Σ_i Σ_{j∈M_i} [4r'(β_ij) + (4β_ij + 16r0²) r''(β_ij)].
/// A scenario that is not a formation has no such trace: [`NotAFormation`].
pub fn formation_trace(
    scn: &crate::config::model::Scenario,
    q: &[Point2<f64>],
) -> Result<f64, NotAFormation> {
    let crate::config::model::Task::Formation {
        robot_radius,
        edges,
        ..
    } = &scn.task
    else {
        return Err(NotAFormation);
    };
    let r = scn.paper_repulsive();
    let mut degree = vec![0usize; q.len()];
    for e in edges {
        degree[e.i] += 1;
        degree[e.j] += 1;
    }
    let attraction: f64 = scn
        .robots
        .iter()
        .zip(&degree)
        .map(|(robot, &n)| 2.0 * robot.gain * n as f64)
        .sum();
    let mut repulsion = 0.0;
    for j in 0..q.len() {
        for i in 0..j {
            let beta = crate::math::potential::beta_pair(q[i], q[j], *robot_radius);
            if beta < r.d() {
                // Both ordered pairs (i, j) and (j, i) contribute the same amount.
                repulsion += 2.0
                    * (4.0 * r.d1(beta)
                        + (4.0 * beta + 16.0 * robot_radius * robot_radius) * r.d2(beta));
            }
        }
    }
    Ok(attraction + repulsion)
}

/// Why [`formation_trace`] (and the crate's search for the smallest trace) has no answer:
/// the trace (10) is a formation's, and the scenario's task is another.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the trace (10) is defined for a formation, and this scenario's task is not one")]
pub struct NotAFormation;

/// The smallest trace (10) over sampled formation configurations in W, refined coordinate-wise.
pub(crate) fn formation_minimum(
    scn: &crate::config::model::Scenario,
    samples: &[Vec<Point2<f64>>],
    m2: f64,
) -> Result<LaplacianMinimum, NotAFormation> {
    let n = scn.robots.len() as f64;
    let crate::config::model::Task::Formation {
        edges,
        robot_radius,
        ..
    } = &scn.task
    else {
        return Err(NotAFormation);
    };
    let min_gain = scn
        .robots
        .iter()
        .map(|r| r.gain)
        .fold(f64::INFINITY, f64::min);
    let guaranteed = 4.0 * min_gain * edges.len() as f64 - 4.0 * m2 * n * (n - 1.0);
    let mut best = (f64::INFINITY, Vec::new());
    for q in samples {
        let v = formation_trace(scn, q)?;
        if v < best.0 {
            best = (v, q.clone());
        }
    }
    // Pairs deep in the band lower the trace: pull robot pairs together, one coordinate at a time.
    let phi0 = super::sweep::formation_potential(scn, &scn.starts());
    let allowed = |q: &[Point2<f64>]| {
        (0..q.len()).all(|j| (0..j).all(|i| (q[i] - q[j]).norm() > 2.0 * robot_radius))
            && super::sweep::formation_potential(scn, q) < phi0
    };
    let mut h = scn.paper_repulsive().d().sqrt();
    let floor = h * 1e-6;
    let mut q = best.1.clone();
    while h > floor && !q.is_empty() {
        let mut improved = false;
        for k in 0..q.len() {
            for dir in [
                Vector2::new(h, 0.0),
                Vector2::new(-h, 0.0),
                Vector2::new(0.0, h),
                Vector2::new(0.0, -h),
            ] {
                let mut trial = q.clone();
                trial[k] += dir;
                if allowed(&trial) {
                    let v = formation_trace(scn, &trial)?;
                    if v < best.0 {
                        best.0 = v;
                        q = trial;
                        improved = true;
                    }
                }
            }
        }
        if !improved {
            h *= 0.5;
        }
    }
    let at = q.first().map_or([f64::NAN; 2], |p| [p.x, p.y]);
    Ok(LaplacianMinimum {
        value: best.0,
        at,
        positive: best.0 > 0.0,
        guaranteed,
        samples: samples.len(),
        resolution: format!(
            "{} configurations drawn over W (uniform in a box around starts and targets, no overlap, φ̃ < φ̃₀), best refined by coordinate search to {floor:.1e}",
            samples.len()
        ),
    })
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use crate::config::model::Scenario;

    fn shipped(name: &str) -> Scenario {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("configs")
            .join(name);
        Scenario::load(&path).unwrap()
    }

    #[test]
    fn the_formation_minimum_of_a_goal_task_is_an_error_not_a_panic() {
        let scn = shipped("paper-fig1-trapped.toml");
        let found = std::panic::catch_unwind(|| {
            super::formation_minimum(&scn, &[scn.starts()], 0.0).map(|_| ())
        });
        let found = found.expect("formation_minimum panicked on a goal task");
        assert_eq!(found, Err(super::NotAFormation));
    }

    #[test]
    fn the_trace_of_a_goal_task_is_an_error_not_a_number() {
        let scn = shipped("paper-fig1-trapped.toml");
        assert_eq!(
            super::formation_trace(&scn, &scn.starts()),
            Err(super::NotAFormation)
        );
    }
}
