//! From a desired velocity to the command a robot's dynamics takes: the point-offset map for
//! unicycles and a velocity-tracking acceleration for double integrators (docs/MATH.md §12).
//!
//! The paper's laws give every robot a velocity. A single integrator takes it as it is; a
//! unicycle or a double integrator is told so by the self entry of its observation
//! ([`crate::wire::messages::FLAG_SELF`]), and [`command`] turns the velocity into what it
//! takes. The agent and the in-process simulation call the same function, so their
//! trajectories stay equal to the last bit.

use nalgebra::Vector2;

use crate::wire::messages::{vector, Neighbour, FLAG_DOUBLE_INTEGRATOR, FLAG_UNICYCLE};

/// The robot's own motion state, as its observation's self entry gives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OwnMotion {
    /// A single integrator (no self entry): the command is the velocity.
    SingleIntegrator,
    /// A unicycle heading along `heading` (a unit vector), steering the point `point_offset`
    /// ahead of its axle.
    Unicycle {
        /// (cos θ, sin θ).
        heading: Vector2<f64>,
        /// ℓ > 0.
        point_offset: f64,
    },
    /// A double integrator moving at `velocity`.
    DoubleIntegrator {
        /// q̇.
        velocity: Vector2<f64>,
    },
}

impl OwnMotion {
    /// The motion state the entries' self entry describes (single integrator without one).
    pub fn of(entries: &[Neighbour]) -> Self {
        let Some(own) = entries.iter().rev().find(|e| e.is_self()) else {
            return Self::SingleIntegrator;
        };
        if own.flags & FLAG_UNICYCLE != 0 {
            Self::Unicycle {
                heading: vector(own.offset),
                point_offset: own.radius,
            }
        } else if own.flags & FLAG_DOUBLE_INTEGRATOR != 0 {
            Self::DoubleIntegrator {
                velocity: vector(own.offset),
            }
        } else {
            Self::SingleIntegrator
        }
    }
}

/// Another robot's motion state as robot i senses it: its motion entry
/// ([`Neighbour::is_motion`], docs/PROTOCOL.md §3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SensedMotion {
    /// A unicycle heading along this unit vector (cos θ, sin θ).
    Heading(Vector2<f64>),
    /// A double integrator moving at this velocity q̇.
    Velocity(Vector2<f64>),
}

impl SensedMotion {
    /// The motion state a motion entry gives (`None` for any other entry).
    pub fn of(entry: &Neighbour) -> Option<Self> {
        if !entry.is_motion() {
            None
        } else if entry.flags & FLAG_UNICYCLE != 0 {
            Some(Self::Heading(vector(entry.offset)))
        } else {
            Some(Self::Velocity(vector(entry.offset)))
        }
    }

    /// The unicycle's heading as a unit vector (`None` for a double integrator).
    pub fn heading(&self) -> Option<Vector2<f64>> {
        match self {
            Self::Heading(h) => Some(*h),
            Self::Velocity(_) => None,
        }
    }

    /// The double integrator's velocity (`None` for a unicycle).
    pub fn velocity(&self) -> Option<Vector2<f64>> {
        match self {
            Self::Velocity(v) => Some(*v),
            Self::Heading(_) => None,
        }
    }
}

/// The command that makes a robot of motion `own` follow the desired velocity `u`, with a
/// step of `dt` seconds:
/// - single integrator: `u` itself;
/// - unicycle: (v, ω) = (h·u, h⊥·u / ℓ), which gives the point p = q + ℓh the velocity `u`
///   exactly (h = (cos θ, sin θ), h⊥ = (−sin θ, cos θ));
/// - double integrator: a = (u − q̇)/dt, which reaches `u` in one tick when the world's
///   acceleration limit allows.
pub fn command(u: Vector2<f64>, own: OwnMotion, dt: f64) -> Vector2<f64> {
    match own {
        OwnMotion::SingleIntegrator => u,
        OwnMotion::Unicycle {
            heading,
            point_offset,
        } => {
            let normal = Vector2::new(-heading.y, heading.x);
            Vector2::new(heading.dot(&u), normal.dot(&u) / point_offset)
        }
        OwnMotion::DoubleIntegrator { velocity } => (u - velocity) / dt,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire::messages::{FLAG_SELF, FLAG_SENSED};

    #[test]
    fn only_motion_entries_give_a_sensed_motion() {
        let entry = |flags| Neighbour {
            id: 2,
            flags,
            offset: [0.6, 0.8],
            ..Neighbour::default()
        };
        let h = Vector2::new(0.6, 0.8);
        let heading = SensedMotion::of(&entry(FLAG_UNICYCLE)).unwrap();
        assert_eq!((heading.heading(), heading.velocity()), (Some(h), None));
        let velocity = SensedMotion::of(&entry(FLAG_DOUBLE_INTEGRATOR)).unwrap();
        assert_eq!((velocity.heading(), velocity.velocity()), (None, Some(h)));
        for flags in [
            FLAG_SELF | FLAG_UNICYCLE,
            FLAG_SELF | FLAG_DOUBLE_INTEGRATOR,
            FLAG_SENSED,
        ] {
            assert_eq!(SensedMotion::of(&entry(flags)), None, "flags {flags}");
        }
    }

    #[test]
    fn the_point_ahead_moves_as_asked() {
        let theta: f64 = 0.7;
        let (h, l) = (Vector2::new(theta.cos(), theta.sin()), 0.25);
        let u = Vector2::new(-0.3, 0.8);
        let vw = command(
            u,
            OwnMotion::Unicycle {
                heading: h,
                point_offset: l,
            },
            0.01,
        );
        // ṗ = v·h + ℓ·ω·h⊥.
        let p_dot = vw.x * h + l * vw.y * Vector2::new(-h.y, h.x);
        assert!((p_dot - u).norm() < 1e-12);
        let a = command(
            u,
            OwnMotion::DoubleIntegrator {
                velocity: Vector2::new(0.1, 0.0),
            },
            0.5,
        );
        assert!((Vector2::new(0.1, 0.0) + 0.5 * a - u).norm() < 1e-12);
        assert_eq!(command(u, OwnMotion::SingleIntegrator, 0.5), u);
    }
}
