//! The paper's maths on plain parameters (no config types): the potentials and their
//! C² join, the gain bounds, the control laws, the explicit Euler step, the sensing rule and
//! the keyed random draws of the world's impairments.
//! docs/MATH.md states each as implemented.

pub mod bounds;
pub mod control;
pub mod dynamics;
pub mod keyed_random;
pub mod potential;
pub mod sensing;
pub mod sensing_grid;
