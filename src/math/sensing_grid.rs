//! A uniform grid over the robots' positions, so the sensing rule looks at the robots of
//! the 3×3 cells around robot i instead of at every robot: O(N) work per tick for a swarm
//! of bounded density instead of O(N²).
//!
//! The cell side is the largest distance at which two robots can sense each other
//! (`√(d + 4r₀²)`, β < d), slightly enlarged so that floating-point rounding can never put
//! a sensed robot outside the 3×3 block. The grid only proposes candidates: the sensing
//! rule itself is applied to each, in robot order, exactly as without the grid, so the
//! entries (and so every trajectory) are bit-identical.

use nalgebra::Point2;

/// Below this many robots the plain scan is as fast; the grid is not built.
pub(crate) const GRID_FROM: usize = 64;

/// Robots binned by cell, rebuilt once per tick.
#[derive(Debug, Clone, Default)]
pub(crate) struct SensingGrid {
    cell: f64,
    /// (cell key, robot index), sorted: the robots of a cell are one run, in index order.
    keyed: Vec<((i64, i64), usize)>,
}

impl SensingGrid {
    /// An empty grid whose cells are `reach` wide (the sensing distance).
    pub(crate) fn new(reach: f64) -> Self {
        Self {
            cell: reach * (1.0 + 1e-6) + f64::EPSILON,
            keyed: Vec::new(),
        }
    }

    /// Makes the cells `reach` wide, as [`Self::new`] does, keeping the buffer.
    pub(crate) fn set_reach(&mut self, reach: f64) {
        self.cell = Self::new(reach).cell;
    }

    fn key(&self, p: Point2<f64>) -> (i64, i64) {
        // `as` saturates: far-away robots share the outermost cells, which only adds
        // candidates.
        (
            (p.x / self.cell).floor() as i64,
            (p.y / self.cell).floor() as i64,
        )
    }

    /// Bins `positions`.
    pub(crate) fn rebuild(&mut self, positions: &[Point2<f64>]) {
        let mut keyed = std::mem::take(&mut self.keyed);
        keyed.clear();
        keyed.extend(positions.iter().enumerate().map(|(i, &p)| (self.key(p), i)));
        keyed.sort_unstable();
        self.keyed = keyed;
    }

    /// Appends to `out` the indices of the robots in the 3×3 cells around `p` (unsorted).
    pub(crate) fn candidates(&self, p: Point2<f64>, out: &mut Vec<usize>) {
        let (cx, cy) = self.key(p);
        for x in [cx.saturating_sub(1), cx, cx.saturating_add(1)] {
            let lo = (x, cy.saturating_sub(1));
            let hi = (x, cy.saturating_add(1));
            let start = self.keyed.partition_point(|(k, _)| *k < lo);
            out.extend(
                self.keyed[start..]
                    .iter()
                    .take_while(|(k, _)| *k <= hi)
                    .map(|(_, i)| *i),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_robot_within_reach_is_a_candidate() {
        let positions: Vec<Point2<f64>> = (0..400)
            .map(|k| {
                let t = k as f64 * 0.7137;
                Point2::new(10.0 * (t * 1.3).sin(), 10.0 * (t * 0.9).cos())
            })
            .collect();
        let reach = 1.25;
        let mut grid = SensingGrid::new(reach);
        grid.rebuild(&positions);
        let mut c = Vec::new();
        for (i, &p) in positions.iter().enumerate() {
            c.clear();
            grid.candidates(p, &mut c);
            assert!(c.contains(&i));
            for (j, &q) in positions.iter().enumerate() {
                if (p - q).norm() <= reach {
                    assert!(c.contains(&j), "{j} is {} from {i}", (p - q).norm());
                }
            }
        }
    }

    #[test]
    fn observations_through_the_grid_equal_the_full_scan() {
        use crate::math::sensing::Sensing;
        use nalgebra::Vector2;
        let n = 300;
        let positions: Vec<Point2<f64>> = (0..n)
            .map(|k| {
                let t = k as f64 * 1.618;
                Point2::new(6.0 * (t * 0.37).sin(), 6.0 * (t * 0.53).cos())
            })
            .collect();
        // A ring of communication edges at any range, as a formation has.
        let mut offsets = vec![Vec::new(); n];
        for i in 0..n {
            let j = (i + 7) % n;
            offsets[i].push((j, Vector2::new(0.5, -0.25)));
            offsets[j].push((i, Vector2::new(-0.5, 0.25)));
        }
        for list in &mut offsets {
            list.sort_by_key(|(j, _)| *j);
        }
        let sensing = Sensing {
            ids: (1..=n as u32).collect(),
            offsets,
            d: 0.3,
            robot_radius: 0.05,
            goals: vec![None; n],
            obstacles: Vec::new(),
        };
        let mut grid = SensingGrid::new(sensing.reach());
        grid.rebuild(&positions);
        let (mut a, mut b, mut scratch) = (Vec::new(), Vec::new(), Vec::new());
        let mut sensed = 0;
        for i in 0..n {
            let ha = sensing.observe(3, &positions, i, &mut a);
            let hb = sensing.observe_near(3, &positions, &grid, i, &mut scratch, &mut b);
            assert_eq!(ha, hb);
            assert_eq!(a, b, "robot {i}");
            sensed += a.len();
        }
        assert!(
            sensed > 2 * n,
            "the case must sense robots beyond the ring: {sensed}"
        );
    }
}
