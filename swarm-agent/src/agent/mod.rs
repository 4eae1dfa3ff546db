//! The agent API: what a robot's controller is given each tick, what it answers, and the one
//! function that joins it to a run. The built-in `agent` binary is a thin user of it (it runs
//! [`crate::math::control::PaperLaw`]); the examples in this crate's `examples/` are others.
//!
//! A controller turns an [`Observation`] into a velocity:
//!
//! ```
//! use swarm_agent::nalgebra::Vector2;
//! use swarm_agent::agent::{Controller, Observation};
//! use swarm_agent::wire::messages::{Neighbour, ObservationHeader, FLAG_COMMUNICATION};
//!
//! /// Each robot moves towards the mean of its communicating neighbours.
//! struct Rendezvous {
//!     gain: f64,
//! }
//!
//! impl Controller for Rendezvous {
//!     fn velocity(&mut self, obs: &Observation<'_>) -> Vector2<f64> {
//!         let (mut sum, mut n) = (Vector2::zeros(), 0.0);
//!         for robot in obs.neighbours() {
//!             sum += robot.point() - obs.position();
//!             n += 1.0;
//!         }
//!         if n == 0.0 { Vector2::zeros() } else { sum * (self.gain / n) }
//!     }
//! }
//!
//! // One observation as the world would send it: robot 1 at the origin, robot 2 at (2, 0).
//! let header = ObservationHeader { tick: 3, position: [0.0, 0.0], entries: 1, ..Default::default() };
//! let entries = [Neighbour { id: 2, flags: FLAG_COMMUNICATION, position: [2.0, 0.0], ..Default::default() }];
//! let obs = Observation::new(1, 0.01, &header, &entries);
//! assert_eq!(Rendezvous { gain: 0.5 }.velocity(&obs), Vector2::new(1.0, 0.0));
//! assert!((obs.time() - 0.03).abs() < 1e-12);
//! ```
//!
//! and a program runs it as robot `SWARM_ROBOT_ID` of the run the supervisor started it in:
//!
//! ```no_run
//! # use swarm_agent::nalgebra::Vector2;
//! # use swarm_agent::agent::{Controller, Observation};
//! # struct Still;
//! # impl Controller for Still {
//! #     fn velocity(&mut self, _: &Observation<'_>) -> Vector2<f64> { Vector2::zeros() }
//! # }
//! fn main() -> Result<(), swarm_agent::agent::AgentError> {
//!     let options = swarm_agent::agent::AgentOptions::from_env()?;
//!     swarm_agent::agent::run(&options, &mut Still)
//! }
//! ```

mod await_world;
#[cfg(feature = "dds")]
mod dds;
mod error;
mod message_reply;
mod observation;
mod options;
mod paper;
mod serve;
mod shm;
mod uds;
#[cfg(feature = "zenoh")]
mod zenoh_pubsub;

use nalgebra::Vector2;

pub use error::{AgentError, BoxError};
pub use observation::Observation;
pub use options::{
    enum_name, AgentOptions, ENV_C, ENV_CONFIG, ENV_D, ENV_DT, ENV_GAIN, ENV_IOX_PREFIX,
    ENV_IOX_ROOT, ENV_K_R, ENV_LAW, ENV_PARAMS, ENV_ROBOTS, ENV_ROBOT_ID, ENV_ROBOT_INDEX,
    ENV_ROBOT_RADIUS, ENV_TRANSPORT, ENV_WAIT,
};
pub use serve::{exit_code, run, serve, serve_link};

/// A robot's control law: one velocity for each observation. The world applies it for one
/// step (saturated to the run's speed limit, if it has one; a non-finite velocity is
/// replaced by zero and counted).
pub trait Controller {
    /// The velocity command u_i for this observation.
    fn velocity(&mut self, obs: &Observation<'_>) -> Vector2<f64>;
}
