//! The paper's laws as a [`Controller`]: what the built-in `agent` runs.

use nalgebra::Vector2;

use crate::agent::{Controller, Observation};
use crate::math::control::PaperLaw;

impl Controller for PaperLaw {
    fn velocity(&mut self, obs: &Observation<'_>) -> Vector2<f64> {
        PaperLaw::velocity(self, obs.header(), obs.entries())
    }
}
