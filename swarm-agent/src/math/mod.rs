//! The paper's control laws on plain parameters: the potentials and their C² join
//! ([`potential`]), the laws themselves ([`control`]) and the map from a law's velocity to a
//! unicycle's or double integrator's command ([`drive`]), the same code in the agent
//! process, the in-process simulation and the tests. docs/MATH.md states each as
//! implemented. The rest of the maths (bounds, dynamics, sensing) is the runtime's.

pub mod control;
pub mod drive;
pub mod potential;
