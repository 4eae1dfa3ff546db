//! `swarm-agent`: write the controller of one robot of a `swarm` run.
//!
//! A run of `swarm` is a world process and one agent process per robot, joined by iceoryx2
//! shared memory (or Unix datagram sockets). An agent is any program; this crate is what a
//! Rust one needs and nothing of the runtime (no recorder, plots, bridge or command-line
//! parser). Implement [`Controller`] — one velocity for each [`Observation`] — and hand it
//! to [`run`] in `main`:
//!
//! ```no_run
//! use swarm_agent::nalgebra::Vector2;
//! use swarm_agent::{AgentOptions, Controller, Observation};
//!
//! /// Each robot moves towards the mean of the neighbours it hears.
//! struct Rendezvous;
//!
//! impl Controller for Rendezvous {
//!     fn velocity(&mut self, obs: &Observation<'_>) -> Vector2<f64> {
//!         let mut sum = Vector2::zeros();
//!         let mut n = 0.0;
//!         for robot in obs.neighbours() {
//!             sum += robot.point() - obs.position();
//!             n += 1.0;
//!         }
//!         if n == 0.0 { sum } else { sum / n }
//!     }
//! }
//!
//! fn main() -> std::process::ExitCode {
//!     let result = AgentOptions::from_env().and_then(|o| swarm_agent::run(&o, &mut Rendezvous));
//!     swarm_agent::exit_code(result)
//! }
//! ```
//!
//! A config names the built binary as the robots' agent
//! (`[agent] command = ["target/release/my-controller"]`); `supervisor run` starts one
//! process per robot with its robot, namespace and transport in `SWARM_*` variables
//! ([`AgentOptions::from_env`] reads them). [`math::control::PaperLaw`] is the paper's law as
//! a controller (what the built-in `agent` binary runs); `examples/` holds more.
//!
//! The crate's major version is the wire protocol's (`PROTOCOL_VERSION`, docs/PROTOCOL.md
//! §9): an agent built on 1.x works with every world of protocol 1.
//!
//! The modules are layers; each uses only those above it in this list (tests/layering.rs in
//! the repository checks it):
//!
//! - [`sys`]: the process's monotonic clock and SIGINT/SIGTERM flag.
//! - [`wire`]: every byte layout and name that crosses a process boundary between world and
//!   agent: shared-memory messages, socket framing, service names and socket paths.
//! - [`math`]: the paper's potentials and control laws.
//! - [`transport`]: iceoryx2 namespaces, nodes and services, the tick-sync futex words, the
//!   command board, the one waiter, and the lockstep tick protocol both sides follow.
//! - [`agent`]: the agent API: [`Controller`], [`Observation`], [`AgentOptions`], [`run`].
//!
//! The `swarm` runtime depends on this crate and re-exports its modules under the same
//! paths (`swarm::agent`, `swarm::wire`, …).

#![warn(missing_docs)]

pub mod agent;
pub mod math;
pub mod sys;
pub mod transport;
pub mod wire;

pub use agent::{exit_code, run, serve, AgentError, AgentOptions, Controller, Observation};
/// The linear algebra of [`Controller::velocity`] (`Vector2`, `Point2`), re-exported so that
/// a controller needs no dependency but this crate.
pub use nalgebra;

#[cfg(test)]
mod tests {
    use crate::transport::protocol::PROTOCOL_VERSION;

    /// The crate is versioned as the protocol is: a layout change that takes a new
    /// `PROTOCOL_VERSION` takes a new major version of the crate, and the reverse.
    #[test]
    fn the_major_version_is_the_protocol_version() {
        assert_eq!(
            env!("CARGO_PKG_VERSION_MAJOR"),
            PROTOCOL_VERSION.to_string()
        );
    }

    /// clap's names of the choices (with the `clap` feature, as the runtime builds them) are
    /// the names of the environment contract.
    #[cfg(feature = "clap")]
    #[test]
    fn clap_names_are_the_contract_names() {
        use crate::math::control::Law;
        use crate::transport::link::{Transport, WaitMode};
        use crate::wire::names::Named;
        use clap::ValueEnum;

        fn same<T: Named + ValueEnum>() {
            let clap: Vec<String> = T::value_variants()
                .iter()
                .map(|v| v.to_possible_value().unwrap().get_name().to_string())
                .collect();
            let ours: Vec<String> = T::ALL.iter().map(|v| v.name().to_string()).collect();
            assert_eq!(clap, ours);
        }
        same::<Transport>();
        same::<WaitMode>();
        same::<Law>();
    }
}
