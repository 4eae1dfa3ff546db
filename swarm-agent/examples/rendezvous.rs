//! A user's controller as a swarm agent: rendezvous. Each robot moves towards the mean of
//! its communicating neighbours' positions, each shifted by the desired offset c_ij, so that
//! robots with bodies gather in a tight cluster (all offsets zero: the classic rendezvous on
//! one point). No repulsion: the config's start positions keep the paths apart, and the
//! supervisor checks that no bodies touched.
//!
//! Started by `supervisor run configs/rendezvous.toml` (which names it in `[agent] command`)
//! after `cargo build --release --examples`.

use clap::Parser;
use swarm_agent::agent::{AgentOptions, Controller, Observation};
use swarm_agent::nalgebra::Vector2;

/// Rendezvous agent.
#[derive(Parser)]
struct Args {
    /// How fast the robot closes the gap to its neighbours' mean (1/s).
    #[arg(long, default_value_t = 1.0)]
    gain: f64,
}

/// u_i = gain · (mean over N_i of (q_j + c_ij) − q_i).
struct Rendezvous {
    gain: f64,
}

impl Controller for Rendezvous {
    fn velocity(&mut self, obs: &Observation<'_>) -> Vector2<f64> {
        let q = obs.position();
        let (mut sum, mut n) = (Vector2::zeros(), 0.0);
        for robot in obs.neighbours() {
            sum += robot.point() + robot.desired_offset() - q;
            n += 1.0;
        }
        if n == 0.0 {
            Vector2::zeros()
        } else {
            sum * (self.gain / n)
        }
    }
}

fn main() -> std::process::ExitCode {
    let args = Args::parse();
    let result = AgentOptions::from_env()
        .and_then(|options| swarm_agent::agent::run(&options, &mut Rendezvous { gain: args.gain }));
    swarm_agent::agent::exit_code(result)
}
