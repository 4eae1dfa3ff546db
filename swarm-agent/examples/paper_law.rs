//! The paper's law as a program of the user's own: the smallest agent there is. It reads its
//! robot and gains from the `SWARM_*` environment and runs [`PaperLaw`] through the agent
//! API, so a swarm that mixes it with the built-in agent moves exactly as one without it.

use swarm_agent::agent::{AgentError, AgentOptions};
use swarm_agent::math::control::PaperLaw;

fn main() -> Result<(), AgentError> {
    let options = AgentOptions::from_env()?;
    swarm_agent::agent::run(&options, &mut PaperLaw::from_env()?)
}
