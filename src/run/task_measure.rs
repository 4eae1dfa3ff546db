//! The measures of a user's task, as pure functions of one tick's positions or velocities:
//! what the verdict compares with `[task] tolerance` (see [`crate::run::verdict`]).

use std::f64::consts::TAU;

use nalgebra::{Point2, Vector2};

/// Rendezvous: the largest distance from a robot to the robots' centroid.
pub(crate) fn rendezvous(positions: &[Point2<f64>]) -> f64 {
    let centroid = mean(positions.iter().map(|p| p.coords));
    positions
        .iter()
        .map(|p| (p.coords - centroid).norm())
        .fold(0.0, f64::max)
}

/// Polygon: how far the robots, visited in `ring` order, are from a regular polygon of any
/// size and rotation, as (largest |side − mean side| / mean side, largest |turn − 2π/n|)
/// where a turn is the signed angle from one side to the next and 2π/n takes the sign of
/// the polygon's orientation (the better of the two). A polygon collapsed to a point is
/// infinitely far.
pub(crate) fn polygon(positions: &[Point2<f64>], ring: &[usize]) -> (f64, f64) {
    let n = ring.len();
    let side = |k: usize| positions[ring[(k + 1) % n]] - positions[ring[k]];
    let sides: Vec<Vector2<f64>> = (0..n).map(side).collect();
    let mean_side = sides.iter().map(|s| s.norm()).sum::<f64>() / n as f64;
    if !(mean_side > 0.0 && mean_side.is_finite()) {
        return (f64::INFINITY, f64::INFINITY);
    }
    let side_error = sides
        .iter()
        .map(|s| (s.norm() - mean_side).abs() / mean_side)
        .fold(0.0, f64::max);
    let turns: Vec<f64> = (0..n)
        .map(|k| {
            let (a, b) = (sides[k], sides[(k + 1) % n]);
            a.perp(&b).atan2(a.dot(&b))
        })
        .collect();
    let regular = TAU / n as f64;
    let turn_error = [regular, -regular]
        .into_iter()
        .map(|want| turns.iter().map(|t| (t - want).abs()).fold(0.0, f64::max))
        .fold(f64::INFINITY, f64::min);
    (side_error, turn_error)
}

/// Consensus: the largest distance from a robot's velocity to the mean velocity.
pub(crate) fn consensus(velocities: &[Vector2<f64>]) -> f64 {
    let v_mean = mean(velocities.iter().copied());
    velocities
        .iter()
        .map(|v| (v - v_mean).norm())
        .fold(0.0, f64::max)
}

fn mean(items: impl ExactSizeIterator<Item = Vector2<f64>>) -> Vector2<f64> {
    let n = items.len().max(1) as f64;
    items.fold(Vector2::zeros(), |acc, v| acc + v) / n
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hexagon(radius: f64, rotation: f64, clockwise: bool) -> Vec<Point2<f64>> {
        let sign = if clockwise { -1.0 } else { 1.0 };
        (0..6)
            .map(|k| {
                let a = rotation + sign * k as f64 * TAU / 6.0;
                Point2::new(1.0 + radius * a.cos(), -2.0 + radius * a.sin())
            })
            .collect()
    }

    /// A regular hexagon, of any size, rotation and orientation, is one; moving one vertex
    /// or visiting the vertices out of order is not.
    #[test]
    fn a_regular_hexagon_passes_and_a_non_regular_one_fails() {
        let ring: Vec<usize> = (0..6).collect();
        for (radius, rotation, clockwise) in [(1.0, 0.0, false), (0.3, 1.1, true)] {
            let (sides, turns) = polygon(&hexagon(radius, rotation, clockwise), &ring);
            assert!(sides < 1e-12 && turns < 1e-12, "{sides} {turns}");
        }
        let mut bent = hexagon(1.0, 0.0, false);
        bent[2].x += 0.05;
        let (sides, turns) = polygon(&bent, &ring);
        assert!(sides > 1e-2 && turns > 1e-2, "{sides} {turns}");
        // The same points visited as a star: equal sides, wrong turns.
        let (_, turns) = polygon(&hexagon(1.0, 0.0, false), &[0, 2, 4, 1, 3, 5]);
        assert!(turns > 0.5, "{turns}");
        // Collapsed to a point: no polygon at all.
        let point = vec![Point2::new(1.0, 1.0); 6];
        assert_eq!(polygon(&point, &ring), (f64::INFINITY, f64::INFINITY));
    }

    /// Rendezvous measures the farthest robot from the centroid.
    #[test]
    fn rendezvous_is_the_largest_distance_to_the_centroid() {
        let q = [
            Point2::new(0.0, 0.0),
            Point2::new(2.0, 0.0),
            Point2::new(1.0, 3.0),
        ];
        // Centroid (1, 1): distances √2, √2, 2.
        assert!((rendezvous(&q) - 2.0).abs() < 1e-15);
        assert_eq!(rendezvous(&[Point2::new(4.0, 4.0); 3]), 0.0);
    }

    /// Consensus measures the farthest velocity from the mean velocity.
    #[test]
    fn consensus_is_the_largest_distance_to_the_mean_velocity() {
        let v = [Vector2::new(1.0, 0.5); 16];
        assert_eq!(consensus(&v), 0.0);
        let mut spread = v;
        spread[3] = Vector2::new(1.0, 2.1);
        // Mean moves by 1.6/16 = 0.1 in y: the outlier is 1.5 from it.
        assert!((consensus(&spread) - 1.5).abs() < 1e-12);
    }
}
