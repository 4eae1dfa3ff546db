//! How the world turns commands into motion: saturation and the explicit Euler step.

use nalgebra::{Point2, Vector2};

/// Caps a command's speed at `limit`, and replaces a non-finite command by zero velocity.
///
/// Returns the velocity to integrate and whether the command was altered.
pub fn admissible(command: Vector2<f64>, limit: f64) -> (Vector2<f64>, bool) {
    if !(command.x.is_finite() && command.y.is_finite()) {
        return (Vector2::zeros(), true);
    }
    let speed = command.norm();
    if speed > limit {
        (command * (limit / speed), true)
    } else {
        (command, false)
    }
}

/// One explicit Euler step `q + dt·u`.
pub fn integrate(q: Point2<f64>, u: Vector2<f64>, dt: f64) -> Point2<f64> {
    q + u * dt
}
