//! The robots' closest approach, tick by tick, without looking at every pair: the verdict
//! needs the smallest distance between two robots so far and the first pair that touches,
//! which an all-pairs scan gives at O(N²) per tick (7 % of all CPU at 1,024 robots, in the
//! supervisor, on two cores the world and the agents need).
//!
//! Only pairs closer than `reach` = max(smallest distance so far, touching distance) can
//! change either answer, and every such pair lies in neighbouring cells of a grid whose
//! cells are at least `reach` wide ([`SensingGrid`]). The distances are computed with the
//! same expression in the same (i < j) order as the full scan, and the first touching pair
//! is the first in the full scan's order, so both answers are bit-identical to it. The full
//! scan still runs where the grid could not be trusted: few robots, no finite `reach` yet
//! (the first tick), positions that are not finite, or a `reach` so small against the
//! coordinates that rounding in the cell computation could matter.

use nalgebra::Point2;

use crate::math::sensing_grid::{SensingGrid, GRID_FROM};

/// The grid is used only while coordinates are at most this many `reach` from the origin:
/// the cell index then has far more precision than its 1e-6 margin needs.
const MAX_CELLS_OUT: f64 = 1e6;

/// Reused buffers for [`Separation::scan`].
#[derive(Debug, Clone, Default)]
pub(crate) struct Separation {
    grid: SensingGrid,
    candidates: Vec<usize>,
}

impl Separation {
    /// Lowers `min` to the smallest distance between two of `positions` if that is below it,
    /// and returns the first pair `(i, j)`, i < j, ordered by j then i, whose distance is at
    /// most `touch`: exactly what scanning every pair in that order gives.
    pub(crate) fn scan(
        &mut self,
        positions: &[Point2<f64>],
        min: &mut f64,
        touch: f64,
    ) -> Option<(usize, usize)> {
        let reach = min.max(touch);
        let extent = positions
            .iter()
            .map(|p| p.x.abs().max(p.y.abs()))
            .fold(0.0, f64::max);
        let trusted = positions.len() >= GRID_FROM
            && reach.is_finite()
            && reach > 0.0
            && positions.iter().all(|p| p.x.is_finite() && p.y.is_finite())
            && extent <= MAX_CELLS_OUT * reach;
        if !trusted {
            return all_pairs(positions, min, touch);
        }
        self.grid.set_reach(reach);
        self.grid.rebuild(positions);
        let mut hit = None;
        for (j, &q) in positions.iter().enumerate() {
            self.candidates.clear();
            self.grid.candidates(q, &mut self.candidates);
            let mut first_here = None;
            for &i in self.candidates.iter().filter(|&&i| i < j) {
                let dist: f64 = (positions[i] - q).norm();
                *min = min.min(dist);
                if dist <= touch && first_here.is_none_or(|f| i < f) {
                    first_here = Some(i);
                }
            }
            if hit.is_none() {
                hit = first_here.map(|i| (i, j));
            }
        }
        hit
    }
}

/// Every pair, in the order j, then i < j.
fn all_pairs(positions: &[Point2<f64>], min: &mut f64, touch: f64) -> Option<(usize, usize)> {
    let mut hit = None;
    for j in 0..positions.len() {
        for i in 0..j {
            let dist: f64 = (positions[i] - positions[j]).norm();
            *min = min.min(dist);
            if dist <= touch && hit.is_none() {
                hit = Some((i, j));
            }
        }
    }
    hit
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (no dependency for a test).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Robots on a jittered lattice of `spacing`, some pushed close together.
    fn swarm(rng: &mut Lcg, n: usize, spacing: f64, offset: f64) -> Vec<Point2<f64>> {
        let side = (n as f64).sqrt().ceil() as usize;
        let mut p: Vec<Point2<f64>> = (0..n)
            .map(|k| {
                let (x, y) = ((k % side) as f64, (k / side) as f64);
                Point2::new(
                    offset + spacing * (x + 0.3 * rng.next()),
                    offset + spacing * (y + 0.3 * rng.next()),
                )
            })
            .collect();
        let any = |rng: &mut Lcg| (rng.next() * n as f64) as usize;
        for _ in 0..3 {
            let (a, b) = (any(rng), any(rng));
            p[b] = p[a] + nalgebra::Vector2::new(spacing * 0.01 * rng.next(), 0.0);
        }
        // A cluster around one robot, across cell borders: a robot then touches several
        // others that its candidates list out of index order.
        let a = any(rng);
        for (dx, dy) in [(-0.2, -0.2), (0.2, 0.2), (0.2, -0.2), (-0.2, 0.2)] {
            let b = any(rng);
            p[b] = p[a] + nalgebra::Vector2::new(spacing * dx, spacing * dy);
        }
        p
    }

    #[test]
    fn the_grid_gives_exactly_what_every_pair_gives() {
        let mut rng = Lcg(7);
        let mut separation = Separation::default();
        let mut touched = 0;
        for case in 0..300 {
            let n = GRID_FROM + (rng.next() * 300.0) as usize;
            let spacing = 0.05 + 3.0 * rng.next();
            let offset = if case % 3 == 0 {
                -1e3 * rng.next()
            } else {
                0.0
            };
            let positions = swarm(&mut rng, n, spacing, offset);
            // The running minimum from an earlier tick: above, at or below this tick's.
            let start = [f64::INFINITY, spacing, spacing * 0.3, 0.0][case % 4];
            let touch = [0.0, spacing * 0.005, spacing * 0.5][case % 3];
            let (mut a, mut b) = (start, start);
            let fast = separation.scan(&positions, &mut a, touch);
            let full = all_pairs(&positions, &mut b, touch);
            assert_eq!(a.to_bits(), b.to_bits(), "case {case}: min {a} vs {b}");
            assert_eq!(fast, full, "case {case}");
            touched += usize::from(full.is_some());
        }
        assert!(
            touched > 20,
            "the cases must include touching pairs: {touched}"
        );
    }

    #[test]
    fn untrusted_inputs_take_the_full_scan() {
        let mut rng = Lcg(3);
        let mut positions = swarm(&mut rng, 100, 1.0, 0.0);
        positions[40] = Point2::new(f64::NAN, 0.0);
        positions[41] = Point2::new(f64::INFINITY, 1.0);
        let (mut a, mut b) = (1.0, 1.0);
        let mut separation = Separation::default();
        assert_eq!(
            separation.scan(&positions, &mut a, 0.5),
            all_pairs(&positions, &mut b, 0.5)
        );
        assert_eq!(a.to_bits(), b.to_bits());
    }
}
