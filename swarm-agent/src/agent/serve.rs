//! Joining a run and serving it: connect over the run's transport, answer every observation
//! with the controller's velocity, return when the world stops or the process is asked to.

use nalgebra::Vector2;

use crate::agent::error::{AgentError, BoxError};
use crate::agent::options::AgentOptions;
use crate::agent::{shm::ShmAgent, uds::UdsAgent, Controller, Observation};
use crate::sys::clock::now_ns;
use crate::transport::link::{AgentLink, Transport};
use crate::wire::messages::Command;

/// The exit code of an agent program that ran `result`: 0 when the world stopped it, else
/// 3 after printing the error and its causes to stderr (the supervisor shows the end of the
/// agent's log in the report).
pub fn exit_code(result: Result<(), AgentError>) -> std::process::ExitCode {
    let Err(e) = result else {
        return std::process::ExitCode::SUCCESS;
    };
    eprintln!("agent failed: {e}");
    let mut source = std::error::Error::source(&e);
    while let Some(cause) = source {
        eprintln!("  caused by: {cause}");
        source = cause.source();
    }
    std::process::ExitCode::from(3)
}

/// Connects robot `opts.id` to its run and answers every observation with `controller`'s
/// velocity until the world stops (or SIGINT/SIGTERM arrives); see [`serve`] for the errors.
pub fn run(opts: &AgentOptions, controller: &mut impl Controller) -> Result<(), AgentError> {
    serve(opts, &mut |obs: &Observation<'_>| -> Result<_, BoxError> {
        Ok(controller.velocity(obs))
    })
}

/// [`run`] with a fallible answer: `respond` may fail (a recording that cannot be written,
/// a policy that cannot be evaluated), and its first error ends the serving as
/// [`AgentError::Controller`] naming the robot and the tick.
///
/// Errors: the run's services are missing or of another type or size (the world is not
/// running, or speaks another protocol version), another process already publishes as this
/// robot, the transport fails, or `respond` fails. A world that stops is not an error.
pub fn serve(
    opts: &AgentOptions,
    respond: &mut dyn FnMut(&Observation<'_>) -> Result<Vector2<f64>, BoxError>,
) -> Result<(), AgentError> {
    let robot = opts.id;
    let mut link: Box<dyn AgentLink<Error = AgentError>> = match opts.transport {
        Transport::Iceoryx2 | Transport::Iceoryx2Events => match ShmAgent::open(
            &opts.namespace,
            robot,
            opts.index,
            opts.transport == Transport::Iceoryx2Events,
            opts.wait,
            opts.await_world,
        )? {
            Some(agent) => Box::new(agent),
            None => return Ok(()), // asked to stop while waiting for the world
        },
        Transport::Uds => Box::new(UdsAgent::open(
            &opts.namespace.root,
            robot,
            opts.index,
            opts.wait,
        )?),
        #[cfg(feature = "zenoh")]
        Transport::ZenohPubsub | Transport::ZenohPubsubExpress | Transport::ZenohPubsubShm => {
            match crate::agent::zenoh_pubsub::ZenohAgent::open(
                &opts.namespace,
                robot,
                opts.index,
                crate::transport::zenoh_pubsub::Setting::of(opts.transport),
                opts.await_world,
            )? {
                Some(agent) => Box::new(agent),
                None => return Ok(()), // asked to stop while waiting for the world
            }
        }
        #[cfg(not(feature = "zenoh"))]
        other @ (Transport::ZenohPubsub
        | Transport::ZenohPubsubExpress
        | Transport::ZenohPubsubShm) => {
            return Err(AgentError::Port {
                robot,
                what: "transport",
                source: other.missing().unwrap_or_default().into(),
            })
        }
        #[cfg(feature = "dds")]
        Transport::Dds | Transport::DdsLowlatency => {
            let setting = match opts.transport {
                Transport::DdsLowlatency => crate::transport::dds::Setting::LowLatency,
                _ => crate::transport::dds::Setting::Defaults,
            };
            match crate::agent::dds::DdsAgent::open(
                &opts.namespace,
                robot,
                opts.index,
                setting,
                opts.await_world,
            )? {
                Some(agent) => Box::new(agent),
                None => return Ok(()), // asked to stop while waiting for the world
            }
        }
        #[cfg(not(feature = "dds"))]
        other @ (Transport::Dds | Transport::DdsLowlatency) => {
            return Err(AgentError::Port {
                robot,
                what: "transport",
                source: other.missing().unwrap_or_default().into(),
            });
        }
        other @ (Transport::Dora | Transport::DoraShm) => {
            return Err(AgentError::Port {
                robot,
                what: "transport",
                source: format!(
                    "--transport {}: dora's agents are dora nodes, the `dora-agent` binary under `dora run` (build it with `cargo build --release -p swarm-dora`)",
                    crate::wire::names::Named::name(other)
                )
                .into(),
            })
        }
    };
    tracing::debug!(robot, "connected");
    serve_link(opts, link.as_mut(), respond)
}

/// Serves an open `link` as [`serve`] does: each observation becomes an [`Observation`],
/// `respond`'s velocity a [`Command`] stamped with when the observation was taken and when
/// the answer left. For a transport whose link is opened outside this crate (dora's nodes).
pub fn serve_link(
    opts: &AgentOptions,
    link: &mut dyn AgentLink<Error = AgentError>,
    respond: &mut dyn FnMut(&Observation<'_>) -> Result<Vector2<f64>, BoxError>,
) -> Result<(), AgentError> {
    let robot = opts.id;
    link.serve(&mut |header, entries| {
        let received = now_ns();
        let obs = Observation::new(robot, opts.dt, header, entries);
        let velocity = respond(&obs).map_err(|source| AgentError::Controller {
            robot,
            tick: header.tick,
            source,
        })?;
        Ok(Command {
            tick: header.tick,
            velocity: [velocity.x, velocity.y],
            observation_received_ns: received,
            sent_ns: now_ns(),
        })
    })
}
