//! What an agent process is told when it starts: its robot, the run's namespace and the
//! transport, as environment variables that every agent process gets (the built-in agent and
//! any program a config names), so that a program in any language can read them.

use std::path::PathBuf;
use std::str::FromStr;
use std::time::Duration;

use crate::agent::error::AgentError;
use crate::transport::link::{Transport, WaitMode};
use crate::transport::namespace::Namespace;
use crate::wire::names::Named;

/// The robot's id as written in the config.
pub const ENV_ROBOT_ID: &str = "SWARM_ROBOT_ID";
/// The robot's index in the config's order, from 0 (its event id towards the world).
pub const ENV_ROBOT_INDEX: &str = "SWARM_ROBOT_INDEX";
/// The number of robots in the run.
pub const ENV_ROBOTS: &str = "SWARM_ROBOTS";
/// The robot's parameters (`[agent] params` with the robot's own `params` over them), as
/// one JSON object.
pub const ENV_PARAMS: &str = "SWARM_PARAMS";
/// The run's iceoryx2 file prefix.
pub const ENV_IOX_PREFIX: &str = "SWARM_IOX_PREFIX";
/// The run's iceoryx2 root directory.
pub const ENV_IOX_ROOT: &str = "SWARM_IOX_ROOT";
/// The control loop's transport: `iceoryx2`, `iceoryx2-events`, `uds`, or (built with the
/// `zenoh` feature) `zenoh-pubsub` or `zenoh-pubsub-express`.
pub const ENV_TRANSPORT: &str = "SWARM_TRANSPORT";
/// How to wait for observations: `event`, `spin` or `adaptive`.
pub const ENV_WAIT: &str = "SWARM_WAIT";
/// Seconds of simulated time per tick.
pub const ENV_DT: &str = "SWARM_DT";
/// Seconds an agent waits for the world's services to appear (iceoryx2 transports): the
/// supervisor starts agents while the world is still creating them. Absent: no wait.
pub const ENV_AWAIT_WORLD_S: &str = "SWARM_AWAIT_WORLD_S";
/// Absolute path of the run's config file (for programs that read their own parameters).
pub const ENV_CONFIG: &str = "SWARM_CONFIG";

/// The paper's law for this robot: `navigation` or `formation`.
pub const ENV_LAW: &str = "SWARM_LAW";
/// The robot's attractive gain (k_a or k_i).
pub const ENV_GAIN: &str = "SWARM_GAIN";
/// The repulsive gain k_r.
pub const ENV_K_R: &str = "SWARM_K_R";
/// The join point c of r(β).
pub const ENV_C: &str = "SWARM_C";
/// The sensing threshold d of r(β).
pub const ENV_D: &str = "SWARM_D";
/// Every robot's body radius r0 (0 for the navigation robot).
pub const ENV_ROBOT_RADIUS: &str = "SWARM_ROBOT_RADIUS";

/// Where and how one agent joins its run.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentOptions {
    /// The run's iceoryx2 namespace.
    pub namespace: Namespace,
    /// The robot's id, as in the config.
    pub id: u32,
    /// The robot's index in the world's order.
    pub index: usize,
    /// The number of robots in the run (the swarm's size n).
    pub robots: usize,
    /// The robot's parameters: the config's `[agent] params` with the robot's own `params`
    /// over them, key by key (numbers, strings, booleans, arrays, tables; empty when the
    /// config gives none). Read one with [`Self::param_f64`] or as a [`toml::Value`].
    pub params: toml::Table,
    /// The control loop's transport (must be the world's).
    pub transport: Transport,
    /// How to wait for observations.
    pub wait: WaitMode,
    /// Seconds of simulated time per tick (gives [`crate::agent::Observation::time`]).
    pub dt: f64,
    /// How long to wait for the world's services to appear before failing (zero: fail at
    /// once, as a program started by hand without a world should).
    pub await_world: Duration,
}

impl AgentOptions {
    /// Reads the options from the `SWARM_*` environment variables the supervisor sets for
    /// every agent process.
    pub fn from_env() -> Result<Self, AgentError> {
        Self::from_lookup(|name| std::env::var(name).ok())
    }

    /// Reads the options through `get` (an environment, or a map in tests).
    pub fn from_lookup(get: impl Fn(&str) -> Option<String>) -> Result<Self, AgentError> {
        let text = |name: &'static str| get(name).ok_or(AgentError::MissingEnv { name });
        Ok(Self {
            namespace: Namespace {
                prefix: text(ENV_IOX_PREFIX)?,
                root: PathBuf::from(text(ENV_IOX_ROOT)?),
            },
            id: parse(ENV_ROBOT_ID, &text(ENV_ROBOT_ID)?)?,
            index: parse(ENV_ROBOT_INDEX, &text(ENV_ROBOT_INDEX)?)?,
            robots: parse(ENV_ROBOTS, &text(ENV_ROBOTS)?)?,
            params: match get(ENV_PARAMS) {
                Some(json) => serde_json::from_str(&json).map_err(|_| AgentError::BadEnv {
                    name: ENV_PARAMS,
                    value: json.clone(),
                })?,
                None => toml::Table::new(),
            },
            transport: parse_enum(ENV_TRANSPORT, &text(ENV_TRANSPORT)?)?,
            wait: match get(ENV_WAIT) {
                Some(w) => parse_enum(ENV_WAIT, &w)?,
                None => WaitMode::Event,
            },
            dt: parse(ENV_DT, &text(ENV_DT)?)?,
            await_world: match get(ENV_AWAIT_WORLD_S) {
                Some(s) => seconds(ENV_AWAIT_WORLD_S, &s)?,
                None => Duration::ZERO,
            },
        })
    }

    /// Parameter `name` as a number (an integer reads as its float), or `None` when the
    /// robot has no such parameter or it is not a number.
    pub fn param_f64(&self, name: &str) -> Option<f64> {
        match self.params.get(name)? {
            toml::Value::Float(v) => Some(*v),
            toml::Value::Integer(v) => Some(*v as f64),
            _ => None,
        }
    }

    /// The environment variables that hand these options to a child process (plus
    /// [`ENV_CONFIG`], which the supervisor adds).
    pub fn to_env(&self) -> Vec<(&'static str, String)> {
        vec![
            (ENV_ROBOT_ID, self.id.to_string()),
            (ENV_ROBOT_INDEX, self.index.to_string()),
            (ENV_ROBOTS, self.robots.to_string()),
            (
                ENV_PARAMS,
                serde_json::to_string(&self.params).unwrap_or_else(|_| "{}".into()),
            ),
            (ENV_IOX_PREFIX, self.namespace.prefix.clone()),
            (ENV_IOX_ROOT, self.namespace.root.display().to_string()),
            (ENV_TRANSPORT, enum_name(self.transport)),
            (ENV_WAIT, enum_name(self.wait)),
            (ENV_DT, format!("{:?}", self.dt)),
            (
                ENV_AWAIT_WORLD_S,
                format!("{:?}", self.await_world.as_secs_f64()),
            ),
        ]
    }
}

/// Reads environment variable `name` as a `T`.
pub(crate) fn env_value<T: FromStr>(name: &'static str) -> Result<T, AgentError> {
    let value = std::env::var(name).map_err(|_| AgentError::MissingEnv { name })?;
    parse(name, &value)
}

fn parse<T: FromStr>(name: &'static str, value: &str) -> Result<T, AgentError> {
    value.parse().map_err(|_| AgentError::BadEnv {
        name,
        value: value.to_string(),
    })
}

/// A non-negative, finite number of seconds.
fn seconds(name: &'static str, value: &str) -> Result<Duration, AgentError> {
    let bad = || AgentError::BadEnv {
        name,
        value: value.to_string(),
    };
    let s: f64 = value.parse().map_err(|_| bad())?;
    Duration::try_from_secs_f64(s).map_err(|_| bad())
}

fn parse_enum<T: Named>(name: &'static str, value: &str) -> Result<T, AgentError> {
    T::from_name(value).ok_or_else(|| AgentError::BadEnv {
        name,
        value: value.to_string(),
    })
}

/// The command-line and environment name of a choice (`iceoryx2-events`, `adaptive`, …).
pub fn enum_name<T: Named>(value: T) -> String {
    value.name().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn options() -> AgentOptions {
        AgentOptions {
            namespace: Namespace {
                prefix: "swt_".into(),
                root: PathBuf::from("/dev/shm/swt"),
            },
            id: 7,
            index: 3,
            robots: 12,
            params: toml::from_str(
                "k = 1.5\ntheta = 0.5235987755982988\nname = \"x\"\nn = 3\non = true\nv = [1.0, -2.0]\nt = { a = 1 }",
            )
            .unwrap(),
            transport: Transport::Iceoryx2,
            wait: WaitMode::Event,
            dt: 0.002,
            await_world: Duration::from_millis(2500),
        }
    }

    /// The environment the supervisor writes reads back to the same options; the wait for
    /// the world is optional and must be a number of seconds from 0 up.
    #[test]
    fn the_environment_reads_back_and_a_bad_wait_is_refused() {
        let mut env: HashMap<&str, String> = options().to_env().into_iter().collect();
        let read = |env: &HashMap<&str, String>| AgentOptions::from_lookup(|n| env.get(n).cloned());
        assert_eq!(read(&env).unwrap(), options());
        assert_eq!(
            read(&env).unwrap().param_f64("theta"),
            Some(0.5235987755982988)
        );
        assert_eq!(read(&env).unwrap().param_f64("n"), Some(3.0));
        assert_eq!(read(&env).unwrap().param_f64("name"), None);
        env.remove(ENV_AWAIT_WORLD_S);
        assert_eq!(read(&env).unwrap().await_world, Duration::ZERO);
        for bad in ["-1", "NaN", "inf", "soon"] {
            env.insert(ENV_AWAIT_WORLD_S, bad.into());
            assert!(
                matches!(
                    read(&env),
                    Err(AgentError::BadEnv {
                        name: ENV_AWAIT_WORLD_S,
                        ..
                    })
                ),
                "{bad}"
            );
        }
    }
}
