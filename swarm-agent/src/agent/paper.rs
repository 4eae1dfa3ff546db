//! The paper's laws as a [`Controller`]: what the built-in `agent` runs, and what a user's
//! program can start from (its parameters arrive in the `SWARM_*` environment).

use nalgebra::Vector2;

use crate::agent::error::AgentError;
use crate::agent::options::{
    env_value, ENV_C, ENV_D, ENV_GAIN, ENV_K_R, ENV_LAW, ENV_ROBOT_RADIUS,
};
use crate::agent::{Controller, Observation};
use crate::math::control::{Law, PaperLaw};
use crate::math::drive::{self, OwnMotion};
use crate::math::potential::Repulsive;
use crate::wire::names::Named;

impl Controller for PaperLaw {
    /// The paper's velocity, turned into the command the robot's dynamics takes
    /// ([`crate::math::drive::command`]).
    fn velocity(&mut self, obs: &Observation<'_>) -> Vector2<f64> {
        let u = PaperLaw::velocity(self, obs.header(), obs.entries());
        drive::command(u, OwnMotion::of(obs.entries()), obs.dt())
    }
}

impl PaperLaw {
    /// The paper's law for this robot, with the gains the config gives it, from the
    /// `SWARM_LAW`, `SWARM_GAIN`, `SWARM_K_R`, `SWARM_C`, `SWARM_D` and
    /// `SWARM_ROBOT_RADIUS` variables the supervisor sets for every agent.
    pub fn from_env() -> Result<Self, AgentError> {
        let law: String = env_value(ENV_LAW)?;
        let law = Law::from_name(&law).ok_or(AgentError::BadEnv {
            name: ENV_LAW,
            value: law,
        })?;
        let (k_r, c, d) = (env_value(ENV_K_R)?, env_value(ENV_C)?, env_value(ENV_D)?);
        let repulsive = Repulsive::new(k_r, c, d).map_err(|e| AgentError::BadEnv {
            name: ENV_K_R,
            value: format!("k_r = {k_r}, c = {c}, d = {d}: {e}"),
        })?;
        Ok(Self {
            law,
            gain: env_value(ENV_GAIN)?,
            repulsive,
            robot_radius: env_value(ENV_ROBOT_RADIUS)?,
        })
    }
}
