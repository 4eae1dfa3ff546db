//! How the world turns commands into motion: saturation and the explicit Euler step of a
//! single integrator, the exact step of a unicycle and the semi-implicit Euler step of a
//! double integrator (docs/MATH.md §12).

use nalgebra::{Point2, Vector2};

/// What the world did to a command before integrating it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Admission {
    /// Used as sent.
    Accepted,
    /// Faster than the speed limit: scaled down to it.
    Saturated,
    /// NaN or infinite: replaced by zero velocity, never integrated.
    Rejected,
}

/// Caps a command's speed at `limit`, and replaces a non-finite command by zero velocity, so
/// the world's state never holds a non-finite number.
pub(crate) fn admissible(command: Vector2<f64>, limit: f64) -> (Vector2<f64>, Admission) {
    if !(command.x.is_finite() && command.y.is_finite()) {
        return (Vector2::zeros(), Admission::Rejected);
    }
    let speed = command.norm();
    if speed > limit {
        (command * (limit / speed), Admission::Saturated)
    } else {
        (command, Admission::Accepted)
    }
}

/// One explicit Euler step `q + dt·u`.
pub(crate) fn integrate(q: Point2<f64>, u: Vector2<f64>, dt: f64) -> Point2<f64> {
    q + u * dt
}

/// A unicycle's pose: its axle's position and its heading θ in (−π, π].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pose {
    /// The axle's position.
    pub(crate) q: Point2<f64>,
    /// θ, radians from the x axis.
    pub(crate) heading: f64,
}

/// Clamps a unicycle's command (v, ω) to |v| ≤ `max_speed`, |ω| ≤ `max_turn_rate`, and
/// replaces a non-finite one by (0, 0).
pub(crate) fn admissible_turn(
    command: Vector2<f64>,
    max_speed: f64,
    max_turn_rate: f64,
) -> (Vector2<f64>, Admission) {
    if !(command.x.is_finite() && command.y.is_finite()) {
        return (Vector2::zeros(), Admission::Rejected);
    }
    let v = command.x.clamp(-max_speed, max_speed);
    let w = command.y.clamp(-max_turn_rate, max_turn_rate);
    if (v, w) == (command.x, command.y) {
        (command, Admission::Accepted)
    } else {
        (Vector2::new(v, w), Admission::Saturated)
    }
}

/// One exact step of a unicycle at constant (v, ω) for `dt`: the axle moves along the arc's
/// chord, of length v·dt·sinc(ω·dt/2), in the direction θ + ω·dt/2, and θ turns by ω·dt
/// (wrapped into (−π, π]). The chord is never longer than |v|·dt.
pub(crate) fn turn(pose: Pose, command: Vector2<f64>, dt: f64) -> Pose {
    let (v, w) = (command.x, command.y);
    let half = 0.5 * w * dt;
    let sinc = if half.abs() < 1e-6 {
        1.0 - half * half / 6.0
    } else {
        half.sin() / half
    };
    let along = pose.heading + half;
    let chord = v * dt * sinc;
    Pose {
        q: pose.q + chord * Vector2::new(along.cos(), along.sin()),
        heading: wrap_angle(pose.heading + 2.0 * half),
    }
}

/// `angle` in (−π, π].
pub(crate) fn wrap_angle(angle: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let wrapped = angle - tau * (angle / tau).round();
    if wrapped <= -std::f64::consts::PI {
        wrapped + tau
    } else {
        wrapped
    }
}

/// One semi-implicit Euler step of a double integrator at position `q`, velocity `v`:
/// q̇ ← cap(q̇ + dt·a, `max_speed`), then q ← q + dt·q̇. Returns the new position and velocity
/// and whether the speed cap acted. The velocity changes by at most dt·|a| (capping to a
/// ball that holds the old velocity never lengthens the step).
pub(crate) fn accelerate(
    q: Point2<f64>,
    v: Vector2<f64>,
    a: Vector2<f64>,
    dt: f64,
    max_speed: f64,
) -> (Point2<f64>, Vector2<f64>, bool) {
    let (v, capped) = match admissible(v + a * dt, max_speed) {
        (v, Admission::Saturated) => (v, true),
        (v, _) => (v, false),
    };
    (integrate(q, v, dt), v, capped)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_unicycle_turns_on_its_arc_within_its_limits() {
        let start = Pose {
            q: Point2::new(1.0, 2.0),
            heading: 0.3,
        };
        let (v, w, dt) = (0.5, 2.0, 0.1);
        let end = turn(start, Vector2::new(v, w), dt);
        // The exact arc: centre at q + (v/ω)h⊥.
        let centre = start.q + (v / w) * Vector2::new(-(0.3f64).sin(), (0.3f64).cos());
        assert!(((end.q - centre).norm() - v / w).abs() < 1e-12);
        assert!((end.heading - (0.3 + w * dt)).abs() < 1e-12);
        assert!((end.q - start.q).norm() <= v * dt);
        let straight = turn(start, Vector2::new(v, 0.0), dt);
        assert!(((straight.q - start.q).norm() - v * dt).abs() < 1e-15);
        assert!((wrap_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        assert!((wrap_angle(-3.5) - (-3.5 + std::f64::consts::TAU)).abs() < 1e-12);
        let (c, what) = admissible_turn(Vector2::new(-3.0, 9.0), 1.0, 2.0);
        assert_eq!((c, what), (Vector2::new(-1.0, 2.0), Admission::Saturated));
        assert_eq!(
            admissible_turn(Vector2::new(f64::NAN, 0.0), 1.0, 2.0).1,
            Admission::Rejected
        );
    }

    #[test]
    fn a_double_integrator_changes_speed_at_most_by_its_acceleration() {
        let (q, v) = (Point2::new(0.0, 0.0), Vector2::new(0.9, 0.0));
        let (q1, v1, capped) = accelerate(q, v, Vector2::new(5.0, 5.0), 0.1, 1.0);
        assert!(capped && (v1.norm() - 1.0).abs() < 1e-12);
        assert!((v1 - v).norm() <= 0.1 * Vector2::new(5.0, 5.0).norm());
        assert_eq!(q1, q + v1 * 0.1);
    }

    #[test]
    fn bad_commands_are_contained() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (v, what) = admissible(Vector2::new(bad, 1.0), 2.0);
            assert_eq!((v, what), (Vector2::zeros(), Admission::Rejected));
        }
        let (v, what) = admissible(Vector2::new(30.0, 40.0), 2.0);
        assert_eq!(what, Admission::Saturated);
        assert!((v.norm() - 2.0).abs() < 1e-12 && (v.x / v.y - 0.75).abs() < 1e-12);
        assert_eq!(
            admissible(Vector2::new(1.0, 1.0), 2.0).1,
            Admission::Accepted
        );
        assert_eq!(
            admissible(Vector2::new(1e300, 1e300), f64::INFINITY).1,
            Admission::Accepted
        );
    }
}
