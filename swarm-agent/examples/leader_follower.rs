//! A user's controller as a swarm agent: leader-follower. The robot the config gives a goal
//! is the leader: it goes to its goal, pushed off the obstacles it senses. Every other robot
//! follows: it moves to the leader's position plus its desired offset, pushed off the
//! obstacles it senses the same way. The push is the paper's repulsion r(β) with the
//! obstacle grown by the robot's body radius, so the body, not only the centre, keeps clear.
//!
//! Started by `supervisor run configs/leader-follower.toml` (which names it in
//! `[agent] command`) after `cargo build --release --examples`.

use clap::Parser;
use swarm_agent::agent::{AgentError, AgentOptions, Controller, Observation};
use swarm_agent::math::control::PaperLaw;
use swarm_agent::math::potential::Repulsive;
use swarm_agent::nalgebra::Vector2;

/// Leader-follower agent.
#[derive(Parser)]
struct Args {
    /// The leader's attractive gain towards its goal.
    #[arg(long, default_value_t = 0.5)]
    leader_gain: f64,
    /// How fast a follower closes the gap to its place behind the leader (1/s).
    #[arg(long, default_value_t = 2.0)]
    follower_gain: f64,
}

/// The leader's and the followers' law, with the config's r(β) and body radius.
struct LeaderFollower {
    args: Args,
    repulsive: Repulsive,
    robot_radius: f64,
}

impl LeaderFollower {
    /// −Σ 2 r'(β_o)(q − q_o) over the sensed obstacles, β_o measured from the grown disc.
    fn push_off_obstacles(&self, obs: &Observation<'_>) -> Vector2<f64> {
        let q = obs.position();
        let mut u = Vector2::zeros();
        for o in obs.obstacles() {
            let grown = o.radius + self.robot_radius;
            let beta = (q - o.point()).norm_squared() - grown * grown;
            u -= 2.0 * self.repulsive.d1(beta.max(1e-12)) * (q - o.point());
        }
        u
    }
}

impl Controller for LeaderFollower {
    fn velocity(&mut self, obs: &Observation<'_>) -> Vector2<f64> {
        let q = obs.position();
        let attraction = match obs.goal() {
            Some(goal) => -2.0 * self.args.leader_gain * (q - goal),
            // Follow the first communicating robot (the leader, in the shipped config).
            None => match obs.neighbours().next() {
                Some(leader) => {
                    self.args.follower_gain * (leader.point() + leader.desired_offset() - q)
                }
                None => Vector2::zeros(),
            },
        };
        attraction + self.push_off_obstacles(obs)
    }
}

fn run(args: Args) -> Result<(), AgentError> {
    let options = AgentOptions::from_env()?;
    // The paper's parameters of this robot, for r(β) and the body radius.
    let paper = PaperLaw::from_env()?;
    let mut controller = LeaderFollower {
        args,
        repulsive: paper.repulsive,
        robot_radius: paper.robot_radius,
    };
    swarm_agent::agent::run(&options, &mut controller)
}

fn main() -> std::process::ExitCode {
    swarm_agent::agent::exit_code(run(Args::parse()))
}
