//! Which transport a run's control loop takes: the one asked for on the command line, or
//! iceoryx2 by default, within what the config's agent programs speak, and on the event path
//! when the run is split over machines (the bridges speak it).

use swarm::agent::enum_name;
use swarm::config::model::Scenario;
use swarm::transport::link::Transport;

/// The run's transport; an error (exit 2) names the config's transports and the one asked.
pub fn choose(scn: &Scenario, asked: Option<Transport>) -> Result<Transport, String> {
    let speaks = |t: Transport| {
        scn.agent_transports
            .as_ref()
            .is_none_or(|list| list.contains(&enum_name(t)))
    };
    let split = scn.hosts.is_some();
    let transport = match asked {
        // A split run's world side and bridges wake each other with events.
        Some(Transport::Iceoryx2) if split => Transport::Iceoryx2Events,
        Some(t) => t,
        None => [
            if split {
                Transport::Iceoryx2Events
            } else {
                Transport::Iceoryx2
            },
            Transport::Iceoryx2Events,
            Transport::Uds,
        ]
        .into_iter()
        .find(|&t| speaks(t))
        .unwrap_or(Transport::Iceoryx2),
    };
    let missing = match transport.is_dora() {
        true => crate::run::dora_flow::missing(),
        false => transport.missing(),
    };
    if let Some(missing) = missing {
        return Err(format!("--transport {}: {missing}", enum_name(transport)));
    }
    if speaks(transport) {
        Ok(transport)
    } else {
        Err(format!(
            "config {:?}: its agent programs speak {:?} (agent.transports), not {}{}",
            scn.name,
            scn.agent_transports.as_deref().unwrap_or_default(),
            enum_name(transport),
            if split {
                " (a run split over hosts takes iceoryx2-events)"
            } else {
                ""
            }
        ))
    }
}
