//! Sweeps: many in-process runs of one scene over starts and gains, in parallel.
//!
//! Every run is `sim::simulate` of the scenario with its start and gain replaced, so it uses
//! the world's stepper and the agents' control law; a test replays some of them through the
//! real processes and checks they agree.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use nalgebra::Point2;
use serde::Serialize;

use super::field::{Field2, NavigationField};
use super::region::Region;
use super::stats::{wilson95, SplitMix64};
use crate::config::model::{Scenario, Task};
use crate::math::potential::beta_pair;
use crate::run::sim::simulate;
use crate::run::verdict::Outcome;

/// How one sweep run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Class {
    /// Reached the goal or formed the formation.
    Converged,
    /// Came to rest elsewhere.
    Trapped,
    /// Bodies overlapped.
    Collision,
    /// Ran out of ticks.
    Timeout,
}

impl Class {
    /// The class of an in-process outcome.
    pub fn of(outcome: &Outcome) -> Self {
        match outcome {
            Outcome::Converged => Self::Converged,
            Outcome::Trapped => Self::Trapped,
            Outcome::Collision { .. } => Self::Collision,
            Outcome::Timeout
            | Outcome::Completed
            | Outcome::Failed { .. }
            | Outcome::Interrupted
            | Outcome::Incomplete { .. } => Self::Timeout,
        }
    }

    /// Lower-case name.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Converged => "converged",
            Self::Trapped => "trapped",
            Self::Collision => "collision",
            Self::Timeout => "timeout",
        }
    }
}

/// One run of a sweep.
#[derive(Debug, Clone, Serialize)]
pub struct SweepRun {
    /// Index into the sweep's starts.
    pub start: usize,
    /// The gain of this run (in an impairment sweep: the impairment's value).
    pub gain: f64,
    /// How it ended.
    pub class: Class,
    /// Ticks it took.
    pub ticks: u64,
    /// The task's error at its last tick (distance to goal, largest formation error).
    pub final_error: f64,
    /// Final position of each robot.
    pub final_positions: Vec<[f64; 2]>,
}

/// The measured convergence at one gain.
#[derive(Debug, Clone, Serialize)]
pub struct GainSummary {
    /// The gain.
    pub gain: f64,
    /// Runs at this gain.
    pub runs: usize,
    /// Runs per class.
    converged: usize,
    /// Runs that ended trapped.
    pub trapped: usize,
    /// Runs that ended in a collision.
    pub collision: usize,
    /// Runs that timed out.
    pub timeout: usize,
    /// converged / runs.
    pub fraction: f64,
    /// 95 % Wilson interval of the fraction.
    pub interval: [f64; 2],
}

/// Why fewer start configurations than asked for could be drawn in W (a sweep or a
/// certificate needs every one of them).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SampleError {
    /// Sampling a navigation scene's W found too few points: W is (nearly) empty.
    #[error("not enough valid starts (found {found} of {wanted}): W is too small to sample")]
    Navigation {
        /// Starts found.
        found: usize,
        /// Starts asked for.
        wanted: usize,
    },
    /// Rejection sampling of formation starts gave up before it found enough: W is too small
    /// a part of the box the draws come from (its share shrinks with every robot, the more
    /// so the farther the configured start lies from the targets).
    #[error(
        "not enough valid starts (found {found} of {wanted} in {attempts} draws): W, the \
         formation's configurations without overlap and with φ̃ below the configured start's, \
         is too small a part of the box around starts and targets to draw from uniformly"
    )]
    Formation {
        /// Starts found.
        found: usize,
        /// Starts asked for.
        wanted: usize,
        /// Draws made.
        attempts: usize,
    },
}

impl SampleError {
    /// How many starts were found, and how many were asked for.
    pub fn counts(&self) -> (usize, usize) {
        match *self {
            Self::Navigation { found, wanted } | Self::Formation { found, wanted, .. } => {
                (found, wanted)
            }
        }
    }
}

/// Draws `n` start configurations uniformly over W of the configured start (a single robot:
/// exactly; a formation: uniform in a box around the configured starts and targets, kept when
/// no bodies overlap and φ̃ < φ̃(configured start)).
pub fn draw_starts(
    scn: &Scenario,
    n: usize,
    seed: u64,
) -> Result<Vec<Vec<Point2<f64>>>, SampleError> {
    let mut rng = SplitMix64::new(seed);
    match &scn.task {
        Task::Navigation { .. } => {
            let field = NavigationField::of(scn).expect("navigation");
            let region = navigation_region(scn, &field);
            let points = region.sample(n, &mut rng);
            if points.len() < n {
                return Err(SampleError::Navigation {
                    found: points.len(),
                    wanted: n,
                });
            }
            Ok(points.into_iter().map(|p| vec![p]).collect())
        }
        Task::Formation { robot_radius, .. } => formation_starts(scn, *robot_radius, n, &mut rng),
    }
}

/// W of a navigation scenario's configured start.
pub fn navigation_region<'a>(
    scn: &Scenario,
    field: &'a NavigationField,
) -> Region<'a, NavigationField> {
    let phi0 = field.value(scn.robots[0].start);
    Region::new(field, phi0, (phi0 / field.k_a).sqrt())
}

/// φ̃ of a formation (docs/MATH.md §6): Σ_edges (k̄/2)‖q_i − q_j − c_ij‖² + Σ_{i<j} r(β_ij), k̄ the mean gain.
pub(crate) fn formation_potential(scn: &Scenario, q: &[Point2<f64>]) -> f64 {
    let Task::Formation { robot_radius, .. } = &scn.task else {
        return 0.0;
    };
    let attraction = formation_attraction(scn, q);
    let mut repulsion = 0.0;
    for j in 0..q.len() {
        for i in 0..j {
            repulsion += scn
                .paper_repulsive()
                .value(beta_pair(q[i], q[j], *robot_radius));
        }
    }
    attraction + repulsion
}

/// The edges' part of [`formation_potential`], Σ_edges (k̄/2)‖q_i − q_j − c_ij‖²: O(edges),
/// and a lower bound of φ̃ (r ≥ 0), so a draw at or above φ̃₀ by it alone is out of W.
fn formation_attraction(scn: &Scenario, q: &[Point2<f64>]) -> f64 {
    let Task::Formation { edges, .. } = &scn.task else {
        return 0.0;
    };
    let k = scn.robots.iter().map(|r| r.gain).sum::<f64>() / scn.robots.len() as f64;
    edges
        .iter()
        .map(|e| 0.5 * k * (q[e.i] - q[e.j] - e.offset).norm_squared())
        .sum()
}

fn formation_starts(
    scn: &Scenario,
    r0: f64,
    n: usize,
    rng: &mut SplitMix64,
) -> Result<Vec<Vec<Point2<f64>>>, SampleError> {
    let mut points: Vec<Point2<f64>> = scn.starts();
    points.extend(scn.formation_targets().unwrap_or_default());
    let (mut lo, mut hi) = (points[0], points[0]);
    for p in &points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let pad = (hi - lo) * 0.25;
    let (lo, hi) = (lo - pad, hi + pad);
    let phi0 = formation_potential(scn, &scn.starts());
    let mut out = Vec::with_capacity(n);
    let mut attempts = 0usize;
    while out.len() < n && attempts < 10_000 * n.max(1) {
        attempts += 1;
        let q: Vec<Point2<f64>> = scn
            .robots
            .iter()
            .map(|_| Point2::new(rng.uniform(lo.x, hi.x), rng.uniform(lo.y, hi.y)))
            .collect();
        if formation_attraction(scn, &q) >= phi0 {
            continue; // the usual case far from the targets: out of W, known in O(edges)
        }
        let apart = (0..q.len()).all(|j| (0..j).all(|i| (q[i] - q[j]).norm() > 2.0 * r0));
        if apart && formation_potential(scn, &q) < phi0 {
            out.push(q);
        }
    }
    if out.len() < n {
        return Err(SampleError::Formation {
            found: out.len(),
            wanted: n,
            attempts,
        });
    }
    Ok(out)
}

/// Runs every (gain, start) pair on `threads` threads; results come gain-major, start-minor,
/// whatever the threads did. `progress(done, total)` is called as runs finish.
pub fn run(
    scn: &Scenario,
    starts: &[Vec<Point2<f64>>],
    gains: &[f64],
    threads: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Vec<SweepRun> {
    let configured = scn
        .robots
        .iter()
        .map(|r| r.gain)
        .fold(f64::INFINITY, f64::min);
    let scenes: Vec<Scenario> = gains
        .iter()
        .map(|&g| {
            // Time constants grow as 1/gain: give slower runs proportionally more ticks.
            let mut s = scn.with_gain(g);
            s.max_ticks = (scn.max_ticks as f64 * (configured / g).max(1.0)).ceil() as u64;
            s
        })
        .collect();
    let prepare = |scene: &Scenario, s: usize| scene.with_starts(&starts[s]);
    run_scenes(&scenes, gains, starts.len(), &prepare, threads, progress)
}

/// Runs `per_value` runs of each of `scenes` (one per swept value, `values[g]` for
/// `scenes[g]`), run `s` of a scene being `prepare(scene, s)`, on `threads` threads; results
/// come value-major, run-minor, whatever the threads did.
pub fn run_scenes(
    scenes: &[Scenario],
    values: &[f64],
    per_value: usize,
    prepare: &(dyn Fn(&Scenario, usize) -> Scenario + Sync),
    threads: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Vec<SweepRun> {
    let total = per_value * scenes.len();
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<SweepRun>>> = Mutex::new(vec![None; total]);
    std::thread::scope(|scope| {
        for _ in 0..threads.max(1) {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                if k >= total {
                    break;
                }
                let (g, s) = (k / per_value, k % per_value);
                let result = simulate(&prepare(&scenes[g], s));
                let run = SweepRun {
                    start: s,
                    gain: values[g],
                    class: Class::of(&result.outcome),
                    ticks: result.ticks,
                    final_error: result.measures.final_error,
                    final_positions: result.last.iter().map(|r| r.position).collect(),
                };
                results.lock().expect("no thread panicked")[k] = Some(run);
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            });
        }
    });
    results
        .into_inner()
        .expect("no thread panicked")
        .into_iter()
        .map(|r| r.expect("every run done"))
        .collect()
}

/// Per-gain summaries of a sweep's runs.
pub fn summarise(runs: &[SweepRun], gains: &[f64]) -> Vec<GainSummary> {
    gains
        .iter()
        .map(|&gain| {
            let at: Vec<&SweepRun> = runs.iter().filter(|r| r.gain == gain).collect();
            let count = |c: Class| at.iter().filter(|r| r.class == c).count();
            let converged = count(Class::Converged);
            let (lo, hi) = wilson95(converged, at.len());
            GainSummary {
                gain,
                runs: at.len(),
                converged,
                trapped: count(Class::Trapped),
                collision: count(Class::Collision),
                timeout: count(Class::Timeout),
                fraction: if at.is_empty() {
                    0.0
                } else {
                    converged as f64 / at.len() as f64
                },
                interval: [lo, hi],
            }
        })
        .collect()
}

/// Where trapped single-robot runs came to rest, clustered within `tolerance`: (point, runs).
pub fn trap_points(runs: &[SweepRun], tolerance: f64) -> Vec<([f64; 2], usize)> {
    let mut clusters: Vec<([f64; 2], usize)> = Vec::new();
    for r in runs.iter().filter(|r| r.class == Class::Trapped) {
        let p = r.final_positions[0];
        match clusters
            .iter_mut()
            .find(|(c, _)| ((c[0] - p[0]).powi(2) + (c[1] - p[1]).powi(2)).sqrt() < tolerance)
        {
            Some(cluster) => cluster.1 += 1,
            None => clusters.push((p, 1)),
        }
    }
    clusters.sort_by_key(|c| std::cmp::Reverse(c.1));
    clusters
}

/// The number of worker threads to use: the machine's parallelism.
pub fn default_threads() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// Fills in each spurious minimum's basin: the fraction of `runs` (all at one gain) that came
/// to rest trapped within `tolerance` of it.
pub fn assign_basins(
    points: &mut [super::critical::CriticalPoint],
    runs: &[&SweepRun],
    tolerance: f64,
) {
    for p in points
        .iter_mut()
        .filter(|p| p.kind == super::critical::Kind::SpuriousMinimum)
    {
        let here = runs
            .iter()
            .filter(|r| r.class == Class::Trapped)
            .filter(|r| {
                ((r.final_positions[0][0] - p.at[0]).powi(2)
                    + (r.final_positions[0][1] - p.at[1]).powi(2))
                .sqrt()
                    < tolerance
            })
            .count();
        p.basin_fraction = Some(here as f64 / runs.len().max(1) as f64);
    }
}
