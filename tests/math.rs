//! The paper's maths, checked: C² joins, monotonicity, gradients against finite differences,
//! pairwise symmetry, centroid invariance and the known answers of docs/MATH.md §9.

use nalgebra::{Point2, Vector2};
use proptest::prelude::*;
use swarm::math::bounds::{m1, m2, maximize};
use swarm::math::control::{Law, PaperLaw};
use swarm::math::potential::{attractive, beta_obstacle, Repulsive};
use swarm::wire::messages::{
    Neighbour, ObservationHeader, FLAG_COMMUNICATION, FLAG_OBSTACLE, FLAG_SENSED,
};

fn paper_r() -> Repulsive {
    Repulsive::new(0.02, 1.0, 3.0).unwrap()
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-300)
}

#[test]
fn quintic_has_the_known_monomial_coefficients() {
    let expected = [0.10125, -0.2025, 0.2025, -0.105, 0.02625, -0.0025];
    for (got, want) in paper_r().monomial_coefficients().iter().zip(expected) {
        assert!((got - want).abs() < 1e-12, "{got} vs {want}");
    }
}

#[test]
fn join_point_outside_its_range_is_refused() {
    assert!(
        Repulsive::new(0.02, 0.5, 3.0).is_err(),
        "c = d/6 gives t = 5"
    );
    assert!(Repulsive::new(0.02, 3.0, 3.0).is_err());
    assert!(Repulsive::new(0.02, 0.51, 3.0).is_ok());
    assert!(Repulsive::new(-1.0, 1.0, 3.0).is_err());
    assert!(Repulsive::new(0.02, 1.0, f64::NAN).is_err());
}

#[test]
fn r_and_its_derivatives_are_continuous_at_c_and_d() {
    for (k_r, c, d) in [
        (0.02, 1.0, 3.0),
        (1e-9, 1e-4, 3e-4),
        (1e-9, 2e-5, 6e-5),
        (1.0, 0.6, 3.0),
        (2.0, 2.9, 3.0),
    ] {
        let r = Repulsive::new(k_r, c, d).unwrap();
        let h = c * 1e-9;
        for (k, f) in [Repulsive::value, Repulsive::d1, Repulsive::d2]
            .iter()
            .enumerate()
        {
            assert!(
                close(f(&r, c - h), f(&r, c), 1e-6),
                "derivative {k} jumps at c for {k_r},{c},{d}"
            );
            // A zero of order 3 − k at d: halving the distance to d shrinks the value 2^(3−k)-fold.
            let g = (d - c) * 1e-5;
            let (near, far) = (f(&r, d - g).abs(), f(&r, d - 2.0 * g).abs());
            let order = (far / near).log2();
            assert!(
                (order - (3 - k) as f64).abs() < 0.01,
                "derivative {k}: zero of order {order} at d"
            );
            assert_eq!(f(&r, d), 0.0);
        }
    }
}

#[test]
fn r_is_strictly_decreasing_on_the_band() {
    for t in [0.2, 1.0, 2.0, 3.5, 4.9] {
        let d = 3.0;
        let r = Repulsive::new(0.02, d / (1.0 + t), d).unwrap();
        let n = 20_000;
        for k in 1..n {
            let beta = d * k as f64 / n as f64;
            assert!(r.d1(beta) < 0.0, "r' ≥ 0 at β = {beta} for t = {t}");
        }
    }
}

#[test]
fn m1_and_m2_match_the_known_answers() {
    let m = m1(&paper_r(), [1.0]);
    assert!((m.value - 0.016839).abs() < 5e-7, "m1 = {}", m.value);
    assert!((m.argmax - 1.650).abs() < 5e-3, "argmax = {}", m.argmax);
    assert!((3.0 * m.value - 0.050517).abs() < 2e-6);
    for (d, want) in [(3e-4, 0.081464), (6e-5, 2.5231)] {
        let r = Repulsive::new(1e-9, d / 3.0, d).unwrap();
        let got = m2(&r, 0.004).value;
        assert!(close(got, want, 1e-4), "m2(d = {d}) = {got}, want {want}");
    }
}

#[test]
fn maximize_finds_a_narrow_peak_between_samples() {
    let peak = 0.123456789;
    let m = maximize(|x| (-((x - peak) / 1e-5).powi(2)).exp(), 0.0, 1.0);
    assert!((m.argmax - peak).abs() < 1e-7, "{}", m.argmax);
}

fn navigation_potential(
    k_a: f64,
    r: &Repulsive,
    q: Point2<f64>,
    goal: Point2<f64>,
    obstacles: &[(Point2<f64>, f64)],
) -> f64 {
    attractive(k_a, q, goal)
        + obstacles
            .iter()
            .map(|&(c, ro)| r.value(beta_obstacle(q, c, ro)))
            .sum::<f64>()
}

fn obstacle_entry(k: u32, c: Point2<f64>, radius: f64) -> Neighbour {
    Neighbour {
        id: k,
        flags: FLAG_OBSTACLE | FLAG_SENSED,
        position: [c.x, c.y],
        radius,
        offset: [0.0; 2],
    }
}

fn header(q: Point2<f64>, goal: Point2<f64>, n: usize) -> ObservationHeader {
    ObservationHeader {
        tick: 0,
        position: [q.x, q.y],
        goal: [goal.x, goal.y],
        has_goal: 1,
        entries: n as u32,
        sent_ns: 0,
    }
}

proptest! {
    #[test]
    fn navigation_law_is_minus_the_gradient(x in -4.0f64..4.0, y in -4.0f64..4.0, k_a in 0.01f64..1.0) {
        let r = paper_r();
        let obstacles = [(Point2::new(1.5, 0.0), 1.0), (Point2::new(-2.0, 1.0), 0.5)];
        let q = Point2::new(x, y);
        prop_assume!(obstacles.iter().all(|&(c, ro)| beta_obstacle(q, c, ro) > 0.05));
        let goal = Point2::new(0.0, 5.0);
        let entries: Vec<_> = obstacles.iter().enumerate().map(|(k, &(c, ro))| obstacle_entry(k as u32, c, ro)).collect();
        let ctl = PaperLaw { law: Law::Navigation, gain: k_a, repulsive: r, robot_radius: 0.0 };
        let u = ctl.velocity(&header(q, goal, entries.len()), &entries);
        let h = 1e-6;
        let phi = |p: Point2<f64>| navigation_potential(k_a, &r, p, goal, &obstacles);
        let gx = (phi(q + Vector2::new(h, 0.0)) - phi(q - Vector2::new(h, 0.0))) / (2.0 * h);
        let gy = (phi(q + Vector2::new(0.0, h)) - phi(q - Vector2::new(0.0, h))) / (2.0 * h);
        let scale = u.norm().max(1e-3);
        prop_assert!((u.x + gx).abs() < 1e-5 * scale + 1e-8, "{} vs {}", u.x, -gx);
        prop_assert!((u.y + gy).abs() < 1e-5 * scale + 1e-8, "{} vs {}", u.y, -gy);
    }

    #[test]
    fn pairwise_repulsion_is_equal_and_opposite(dx in -0.02f64..0.02, dy in -0.02f64..0.02) {
        let r = Repulsive::new(1e-9, 1e-4, 3e-4).unwrap();
        let r0 = 0.004;
        let qi = Point2::new(0.1, 0.2);
        let qj = qi + Vector2::new(dx, dy);
        prop_assume!((qi - qj).norm() > 2.0 * r0 + 1e-4);
        let ctl = PaperLaw { law: Law::Formation, gain: 1.0, repulsive: r, robot_radius: r0 };
        let entry = |p: Point2<f64>| Neighbour { id: 0, flags: FLAG_SENSED, position: [p.x, p.y], radius: r0, offset: [0.0; 2] };
        let hdr = |p: Point2<f64>| ObservationHeader { tick: 0, position: [p.x, p.y], goal: [0.0; 2], has_goal: 0, entries: 1, sent_ns: 0 };
        let ui = ctl.velocity(&hdr(qi), &[entry(qj)]);
        let uj = ctl.velocity(&hdr(qj), &[entry(qi)]);
        prop_assert!((ui + uj).norm() <= 1e-12 * ui.norm().max(1e-300));
    }
}

#[test]
fn equal_gain_formation_commands_sum_to_zero() {
    // Law (8) with equal gains on a 4-cycle: the commands sum to zero, so the centroid is fixed.
    let r = Repulsive::new(1e-9, 1e-4, 3e-4).unwrap();
    let q = [
        Point2::new(0.0, 0.0),
        Point2::new(0.011, 0.002),
        Point2::new(0.018, -0.01),
        Point2::new(0.003, -0.013),
    ];
    let c = |i: usize, j: usize| -> Vector2<f64> {
        let shape = [
            Vector2::new(0.0, 0.02),
            Vector2::new(0.02, 0.02),
            Vector2::new(0.02, 0.0),
            Vector2::new(0.0, 0.0),
        ];
        shape[i] - shape[j]
    };
    let neighbours = [[1, 3], [0, 2], [1, 3], [0, 2]];
    let ctl = PaperLaw {
        law: Law::Formation,
        gain: 0.7,
        repulsive: r,
        robot_radius: 0.004,
    };
    let mut total = Vector2::zeros();
    for i in 0..4 {
        let entries: Vec<Neighbour> = (0..4)
            .filter(|&j| j != i)
            .map(|j| {
                let comm = neighbours[i].contains(&j);
                let flags = if comm {
                    FLAG_COMMUNICATION | FLAG_SENSED
                } else {
                    FLAG_SENSED
                };
                let off = if comm { c(i, j) } else { Vector2::zeros() };
                Neighbour {
                    id: j as u32 + 1,
                    flags,
                    position: [q[j].x, q[j].y],
                    radius: 0.004,
                    offset: [off.x, off.y],
                }
            })
            .collect();
        let hdr = ObservationHeader {
            tick: 0,
            position: [q[i].x, q[i].y],
            goal: [0.0; 2],
            has_goal: 0,
            entries: 3,
            sent_ns: 0,
        };
        total += ctl.velocity(&hdr, &entries);
    }
    assert!(total.norm() < 1e-15, "{total}");
}
