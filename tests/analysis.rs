//! The analysis against known answers: docs/MATH.md §8.1's counterexample (positive Laplacian,
//! spurious minimum), a single obstacle (only saddles besides the goal), and the shipped
//! scenes.

use nalgebra::{Matrix2, Point2, Vector2};
use swarm::analysis::critical::{self, Kind};
use swarm::analysis::field::{Field2, NavigationField};
use swarm::analysis::laplacian::minimum_over_w;
use swarm::analysis::region::Region;
use swarm::config::model::Scenario;
use swarm::math::bounds::m1;
use swarm::math::potential::Repulsive;

/// φ = (x² − 1)² + 10y² + 0.1(x − 1)², goal (1, 0): Δφ ≥ 16.2 everywhere, yet a strict local
/// minimum sits at x ≈ −0.9472.
struct Counterexample;

impl Field2 for Counterexample {
    fn value(&self, q: Point2<f64>) -> f64 {
        (q.x * q.x - 1.0).powi(2) + 10.0 * q.y * q.y + 0.1 * (q.x - 1.0).powi(2)
    }
    fn gradient(&self, q: Point2<f64>) -> Vector2<f64> {
        Vector2::new(
            4.0 * q.x * (q.x * q.x - 1.0) + 0.2 * (q.x - 1.0),
            20.0 * q.y,
        )
    }
    fn hessian(&self, q: Point2<f64>) -> Matrix2<f64> {
        Matrix2::new(12.0 * q.x * q.x - 4.0 + 0.2, 0.0, 0.0, 20.0)
    }
    fn is_free(&self, _: Point2<f64>) -> bool {
        true
    }
    fn goal(&self) -> Point2<f64> {
        Point2::new(1.0, 0.0)
    }
}

#[test]
fn counterexample_has_a_classified_spurious_minimum_despite_a_positive_laplacian() {
    let field = Counterexample;
    let region = Region::new(&field, 2.0, 2.6);
    let grid = region.grid(0.01);
    assert!(grid.iter().all(|&q| field.laplacian(q) >= 16.2 - 1e-9));
    let points = critical::find(&field, &region, &[]);
    let kinds: Vec<(Kind, f64)> = points.iter().map(|p| (p.kind, p.at[0])).collect();
    assert_eq!(points.len(), 3, "{kinds:?}");
    let spurious = points
        .iter()
        .find(|p| p.kind == Kind::SpuriousMinimum)
        .expect("spurious minimum");
    assert!(
        (spurious.at[0] + 0.94721).abs() < 1e-4 && spurious.at[1].abs() < 1e-9,
        "{:?}",
        spurious.at
    );
    assert!(
        (spurious.eigenvalues[0] - 6.97).abs() < 0.01
            && (spurious.eigenvalues[1] - 20.0).abs() < 1e-9
    );
    let saddle = points
        .iter()
        .find(|p| p.kind == Kind::Saddle)
        .expect("saddle");
    assert!((saddle.at[0] + 0.05279).abs() < 1e-4);
    assert!(points.iter().any(|p| p.kind == Kind::Goal));
}

#[test]
fn a_single_obstacle_has_only_saddles_besides_the_goal() {
    let repulsive = Repulsive::new(0.02, 1.0, 3.0).unwrap();
    for k_a in [0.001, 0.005, 0.02, 0.05, 0.2, 1.0] {
        let field = NavigationField {
            k_a,
            goal: Point2::new(0.0, 4.0),
            obstacles: vec![(Point2::new(0.3, 0.0), 1.0)],
            repulsive,
        };
        let start = Point2::new(0.0, -4.0);
        let phi0 = field.value(start);
        let region = Region::new(&field, phi0, (phi0 / k_a).sqrt());
        let points = critical::find(
            &field,
            &region,
            &critical::ring_seeds(&field.obstacles, 3.0),
        );
        assert!(
            points.iter().any(|p| p.kind == Kind::Goal),
            "k_a = {k_a}: goal not found"
        );
        for p in points.iter().filter(|p| p.kind != Kind::Goal) {
            assert_eq!(p.kind, Kind::Saddle, "k_a = {k_a}: {p:?}");
        }
    }
}

fn scene(name: &str) -> (Scenario, NavigationField) {
    let scn = Scenario::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("configs")
            .join(name),
    )
    .unwrap();
    let field = NavigationField::of(&scn).unwrap();
    (scn, field)
}

#[test]
fn trapped_despite_bound_has_a_positive_laplacian_and_a_spurious_minimum() {
    let (scn, field) = scene("trapped-despite-bound.toml");
    let phi0 = field.value(scn.robots[0].start);
    let region = Region::new(&field, phi0, (phi0 / field.k_a).sqrt());
    let m = m1(&field.repulsive, field.obstacles.iter().map(|o| o.1)).value;
    let lap = minimum_over_w(&field, &region, m);
    assert!(lap.positive, "{lap:?}");
    assert!(
        lap.value >= lap.guaranteed - 1e-9,
        "sampled {} below the guarantee {}",
        lap.value,
        lap.guaranteed
    );
    let points = critical::find(
        &field,
        &region,
        &critical::ring_seeds(&field.obstacles, 3.0),
    );
    let spurious: Vec<_> = points
        .iter()
        .filter(|p| p.kind == Kind::SpuriousMinimum)
        .collect();
    assert!(
        spurious
            .iter()
            .any(|p| (p.at[0] - 1.013286).abs() < 1e-4 && (p.at[1] + 0.227240).abs() < 1e-4),
        "{points:#?}"
    );
    assert!(points.iter().all(|p| p.kind != Kind::Maximum));
}

#[test]
fn the_laplacian_minimum_respects_the_bound_guarantee_when_6_fails() {
    let (scn, field) = scene("paper-fig1-trapped.toml");
    let phi0 = field.value(scn.robots[0].start);
    let region = Region::new(&field, phi0, (phi0 / field.k_a).sqrt());
    let m = m1(&field.repulsive, field.obstacles.iter().map(|o| o.1)).value;
    let lap = minimum_over_w(&field, &region, m);
    assert!(lap.guaranteed < 0.0);
    assert!(lap.value >= lap.guaranteed - 1e-9);
    assert!(
        !lap.positive,
        "with k_a = 0.02 the band makes Δφ negative somewhere: {lap:?}"
    );
}

#[test]
fn counterexample_basin_is_about_half_of_w() {
    use swarm::analysis::stats::SplitMix64;
    let field = Counterexample;
    let region = Region::new(&field, 2.0, 2.6);
    let starts = region.sample(2000, &mut SplitMix64::new(3));
    assert_eq!(starts.len(), 2000);
    let spurious = Point2::new(-0.947214, 0.0);
    let trapped = starts
        .iter()
        .filter(|&&s| (critical::settle(&field, s, 1e-3, 1e-9, 200_000) - spurious).norm() < 1e-3)
        .count();
    let fraction = trapped as f64 / starts.len() as f64;
    // docs/MATH.md §8.1 counted 1298 of 2861 (45 %): the left half-plane is its basin.
    assert!(
        (0.38..0.55).contains(&fraction),
        "basin fraction {fraction}"
    );
}

#[test]
fn trace_10_is_minus_the_divergence_of_law_8() {
    use swarm::analysis::laplacian::formation_trace;
    use swarm::run::stepper::Stepper;
    let mut scn = Scenario::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper-fig2-d-large.toml"),
    )
    .unwrap();
    // Unequal gains, and robots close enough that every pair is in the band.
    for (k, robot) in scn.robots.iter_mut().enumerate() {
        robot.gain = [1.0, 2.0, 1.5, 1.0][k];
    }
    let q = [
        Point2::new(0.0, 0.0),
        Point2::new(0.0105, 0.001),
        Point2::new(0.0102, 0.0115),
        Point2::new(-0.0005, 0.0098),
    ];
    let velocity = |positions: &[Point2<f64>], i: usize| {
        let stepper = Stepper::new(&scn.with_starts(positions));
        let mut entries = Vec::new();
        let header = stepper.observe(i, &mut entries);
        swarm::config::parameters::paper_law(&scn, i).velocity(&header, &entries)
    };
    let h = 1e-9;
    let mut divergence = 0.0;
    for i in 0..4 {
        for axis in 0..2 {
            let mut plus = q;
            let mut minus = q;
            plus[i][axis] += h;
            minus[i][axis] -= h;
            divergence += (velocity(&plus, i)[axis] - velocity(&minus, i)[axis]) / (2.0 * h);
        }
    }
    let trace = formation_trace(&scn, &q).expect("fig. 2 is a formation");
    assert!(
        ((trace + divergence) / trace).abs() < 1e-5,
        "trace {trace} vs −div f {}",
        -divergence
    );
    assert!(
        (trace - 2.0 * (1.0 + 2.0 + 1.5 + 1.0) * 2.0).abs() > 1.0,
        "the repulsion must contribute"
    );
}
