//! A user's controller as a swarm agent: flocking by velocity consensus. Each robot keeps
//! its own velocity v_i, starting from its `velocity` param, and each tick moves it towards
//! the velocities of the robots it hears, which it estimates from how far they moved since
//! the last tick: v_i ← v_i + gain·dt·Σ_{j∈N_i}(v̂_j − v_i), v̂_j = (q_j(k) − q_j(k−1))/dt.
//!
//! Started by `supervisor run configs/flocking.toml` (which names it in `[agent] command` and
//! gives `gain` in `[agent] params` and each robot's `velocity`) after
//! `cargo build --release --examples`.

use std::collections::HashMap;

use swarm_agent::agent::{AgentError, AgentOptions, Controller, Observation};
use swarm_agent::nalgebra::{Point2, Vector2};

/// Velocity consensus over the robots this one hears.
struct Flocking {
    gain: f64,
    dt: f64,
    velocity: Vector2<f64>,
    /// Where each heard robot was at the last tick.
    last: HashMap<u32, Point2<f64>>,
}

impl Controller for Flocking {
    fn velocity(&mut self, obs: &Observation<'_>) -> Vector2<f64> {
        let mut pull = Vector2::zeros();
        for robot in obs.neighbours() {
            if let Some(before) = self.last.insert(robot.id, robot.point()) {
                pull += (robot.point() - before) / self.dt - self.velocity;
            }
        }
        self.velocity += pull * (self.gain * self.dt);
        self.velocity
    }
}

fn main() -> std::process::ExitCode {
    let result = AgentOptions::from_env().and_then(|options| {
        let bad = |name: &'static str| AgentError::BadEnv {
            name: "SWARM_PARAMS",
            value: format!("{name} missing or not a number"),
        };
        let gain = options.param_f64("gain").ok_or_else(|| bad("gain"))?;
        let v = |k: usize| {
            options
                .params
                .get("velocity")
                .and_then(|v| v.get(k))
                .and_then(toml::Value::as_float)
        };
        let velocity = Vector2::new(
            v(0).ok_or_else(|| bad("velocity"))?,
            v(1).ok_or_else(|| bad("velocity"))?,
        );
        let mut flocking = Flocking {
            gain,
            dt: options.dt,
            velocity,
            last: HashMap::new(),
        };
        swarm_agent::agent::run(&options, &mut flocking)
    });
    swarm_agent::agent::exit_code(result)
}
