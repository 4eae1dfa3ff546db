//! The certificate `supervisor check` prints: the bound with where m₁/m₂ peak, the smallest
//! Laplacian (or trace (10)) over W, the critical points with their types and basins, and
//! one plain sentence that never reads the bound as a convergence guarantee.

use serde::Serialize;

use super::critical::{self, CriticalPoint, Kind};
use super::field::NavigationField;
use super::laplacian::{formation_minimum, minimum_over_w, LaplacianMinimum};
use super::sweep::{self, navigation_region, Class, SampleError};
use crate::config::model::{Scenario, Task};
use crate::math::bounds::GainBound;

/// Everything known about a scene before running it.
#[derive(Debug, Clone, Serialize)]
pub struct Certificate {
    /// Bound (6) or (11).
    bound: GainBound,
    /// The smallest Δφ (single robot) or trace (10) (formation) found over W; `None` for a
    /// formation whose W gave too few starts to search (see `scarce`).
    pub laplacian: Option<LaplacianMinimum>,
    /// Critical points in W (single robot only; empty for formations).
    pub critical_points: Vec<CriticalPoint>,
    /// Starts simulated to estimate the basins of spurious minima (single robot).
    pub basin_starts: usize,
    /// Fraction of those starts that converged at the configured gain.
    converged_fraction: Option<f64>,
    /// Too few starts could be drawn over W for part of the analysis (the basin runs of a
    /// single robot, the trace search of a formation), which was left out.
    pub scarce: Option<ScarceStarts>,
    /// The reading, in words.
    pub statement: String,
}

/// Starts over W asked for and found, when too few were found (see [`SampleError`]).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ScarceStarts {
    /// Starts found.
    pub found: usize,
    /// Starts asked for.
    pub wanted: usize,
    /// What the sampling said.
    pub why: String,
}

impl ScarceStarts {
    fn of(err: &SampleError) -> Self {
        let (found, wanted) = err.counts();
        Self {
            found,
            wanted,
            why: err.to_string(),
        }
    }

    /// `not enough valid starts (found K of N)`.
    pub fn summary(&self) -> String {
        format!(
            "not enough valid starts (found {} of {})",
            self.found, self.wanted
        )
    }
}

/// Configurations drawn over a formation's W to search the trace (10).
const FORMATION_SAMPLES: usize = 2000;

/// Certifies `scn`; `basin_starts` runs (on `threads` threads) estimate the basins.
///
/// When W gives too few starts (a formation far from its targets, a nearly empty W), the
/// part of the analysis that needs them is left out and [`Certificate::scarce`] says so;
/// the rest is computed all the same.
pub fn certify(scn: &Scenario, basin_starts: usize, threads: usize) -> Certificate {
    let bound = GainBound::of(scn);
    match &scn.task {
        Task::Navigation { obstacles, .. } => {
            let field = NavigationField::of(scn).expect("navigation");
            let region = navigation_region(scn, &field);
            let laplacian = minimum_over_w(&field, &region, bound.m.value);
            let seeds = critical::ring_seeds(&field.obstacles, scn.paper_repulsive().d());
            let mut points = critical::find(&field, &region, &seeds);
            let (runs, scarce) = match sweep::draw_starts(scn, basin_starts, 1) {
                Ok(starts) => (
                    sweep::run(scn, &starts, &[scn.robots[0].gain], threads, &|_, _| {}),
                    None,
                ),
                Err(err) => (Vec::new(), Some(ScarceStarts::of(&err))),
            };
            let converged = runs.iter().filter(|r| r.class == Class::Converged).count();
            let same = 1e-3 * region.radius;
            let all: Vec<&sweep::SweepRun> = runs.iter().collect();
            sweep::assign_basins(&mut points, &all, same);
            let fraction = (!runs.is_empty()).then(|| converged as f64 / runs.len() as f64);
            let measured = match (&scarce, fraction) {
                (Some(s), _) => format!("Not measured: {} to estimate the basins.", s.summary()),
                (None, Some(f)) => format!(
                    "Measured: {:.1} % of {} starts drawn over W converged at the configured gain.",
                    100.0 * f,
                    runs.len()
                ),
                (None, None) => "Not measured: no basin runs were asked for.".to_string(),
            };
            let statement =
                navigation_statement(&bound, &laplacian, &points, obstacles.len(), &measured);
            Certificate {
                bound,
                laplacian: Some(laplacian),
                critical_points: points,
                basin_starts: runs.len(),
                converged_fraction: fraction,
                scarce,
                statement,
            }
        }
        Task::Formation { .. } => {
            let holds = if bound.holds {
                "holds"
            } else {
                "does not hold"
            };
            let searched = sweep::draw_starts(scn, FORMATION_SAMPLES, 1)
                .map(|samples| formation_minimum(scn, &samples, bound.m.value));
            let (laplacian, scarce, trace) = match searched {
                Ok(Ok(lap)) => {
                    let trace = format!(
                        "the smallest trace found over W is {:.4e} ({})",
                        lap.value,
                        if lap.positive {
                            "positive"
                        } else {
                            "not positive"
                        }
                    );
                    (Some(lap), None, trace)
                }
                Ok(Err(err)) => (
                    None,
                    None,
                    format!("the trace over W was not searched: {err}"),
                ),
                Err(err) => {
                    let scarce = ScarceStarts::of(&err);
                    let trace = format!("the trace over W was not searched: {}", scarce.summary());
                    (None, Some(scarce), trace)
                }
            };
            let statement = format!(
                "bound (11), the paper's sufficient condition for a positive trace (10), {holds}; {trace}. \
                 A positive trace rules out local maxima of φ̃ only; whether the formation converges is measured by `supervisor sweep`, not implied."
            );
            Certificate {
                bound,
                laplacian,
                critical_points: Vec::new(),
                basin_starts: 0,
                converged_fraction: None,
                scarce,
                statement,
            }
        }
    }
}

fn navigation_statement(
    bound: &GainBound,
    lap: &LaplacianMinimum,
    points: &[CriticalPoint],
    obstacles: usize,
    measured: &str,
) -> String {
    let spurious = points
        .iter()
        .filter(|p| p.kind == Kind::SpuriousMinimum)
        .count();
    let status = if bound.holds {
        "holds"
    } else {
        "does not hold"
    };
    let lap_words = if lap.positive {
        "Δφ > 0 over W at this resolution, so no critical point is a local maximum"
    } else {
        "Δφ is not positive everywhere in W"
    };
    let traps = match spurious {
        0 => format!("no spurious minimum was found in W (Newton from a grid and rings around the {obstacles} obstacles; not a proof)"),
        1 => "1 spurious minimum was found: a trap, so convergence is not guaranteed".to_string(),
        k => format!("{k} spurious minima were found: traps, so convergence is not guaranteed"),
    };
    format!(
        "bound (6), the paper's sufficient condition for a positive Laplacian, {status}; {lap_words}; {traps}. {measured}"
    )
}
