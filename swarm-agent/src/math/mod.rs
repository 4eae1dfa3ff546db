//! The paper's control laws on plain parameters: the potentials and their C² join
//! ([`potential`]) and the laws themselves ([`control`]), the same code in the agent
//! process, the in-process simulation and the tests. docs/MATH.md states each as
//! implemented. The rest of the maths (bounds, dynamics, sensing) is the runtime's.

pub mod control;
pub mod potential;
