//! How the world and its agents exchange observations and commands: the interface both
//! transports implement (iceoryx2 shared memory, the default, and Unix datagram sockets, the
//! baseline the benchmark compares it with), and the datagram framing of the latter.
//!
//! The world's state stream to the supervisor always goes over iceoryx2; only the control
//! loop (observation out, command back) changes with the transport, so a benchmark compares
//! transports and nothing else.

use std::time::Instant;

use crate::wire::messages::{Command, Neighbour, ObservationHeader};
use crate::wire::names::Named;

/// Which transport carries the control loop.
///
/// A variant's first paragraph is its `--help` text, which clap prints as written: links go
/// in a later paragraph, which only rustdoc shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Transport {
    /// iceoryx2 zero-copy shared memory, woken through the run's futex words: one wake for
    /// all agents per tick, one back (default).
    ///
    /// The futex words are those of [`crate::transport::ticksync`].
    Iceoryx2,
    /// iceoryx2 zero-copy shared memory woken by one iceoryx2 event per agent and per
    /// command: the earlier wake path, kept for comparison and for runs split over machines
    /// (the bridges speak it).
    #[cfg_attr(feature = "clap", value(name = "iceoryx2-events"))]
    #[serde(rename = "iceoryx2-events")]
    Iceoryx2Events,
    /// Unix domain datagram sockets: one copy into the kernel and one out, per message.
    Uds,
    /// Zenoh pub/sub between the world and each agent (a peer runtime the benchmark
    /// compares with): one peer session per process over loopback TCP, Zenoh's defaults
    /// (needs the `zenoh` feature).
    ///
    /// See [`crate::transport::zenoh_pubsub`].
    #[cfg_attr(feature = "clap", value(name = "zenoh-pubsub"))]
    #[serde(rename = "zenoh-pubsub")]
    ZenohPubsub,
    /// Zenoh pub/sub as `zenoh-pubsub`, every message sent express (not batched): Zenoh's
    /// documented low-latency setting (needs the `zenoh` feature).
    #[cfg_attr(feature = "clap", value(name = "zenoh-pubsub-express"))]
    #[serde(rename = "zenoh-pubsub-express")]
    ZenohPubsubExpress,
    /// Zenoh pub/sub as `zenoh-pubsub`, every message written into a Zenoh shared-memory
    /// buffer (needs the `zenoh-shm` feature).
    #[cfg_attr(feature = "clap", value(name = "zenoh-pubsub-shm"))]
    #[serde(rename = "zenoh-pubsub-shm")]
    ZenohPubsubShm,
    /// Cyclone DDS between the world and each agent (a peer runtime the benchmark compares
    /// with): reliable, keyed topics, Cyclone's default configuration (needs the `dds`
    /// feature).
    ///
    /// See [`crate::transport::dds`].
    Dds,
    /// Cyclone DDS as `dds`, with Cyclone's loopback-only unicast configuration: its
    /// documented setting for one machine (needs the `dds` feature).
    #[cfg_attr(feature = "clap", value(name = "dds-lowlatency"))]
    #[serde(rename = "dds-lowlatency")]
    DdsLowlatency,
    /// dora-rs nodes under `dora run` (a peer runtime the benchmark compares with): the
    /// world and each agent a dora node, one output per robot each way, dora's defaults
    /// (the `dora-world` and `dora-agent` binaries of `cargo build --release -p swarm-dora`).
    ///
    /// See `docs/guides/benchmark-peers.md`.
    Dora,
    /// dora-rs as `dora`, with dora's shared-memory threshold at 0 bytes
    /// (`DORA_ZERO_COPY_THRESHOLD=0`): every message, however small, through shared memory.
    #[cfg_attr(feature = "clap", value(name = "dora-shm"))]
    #[serde(rename = "dora-shm")]
    DoraShm,
}

impl Transport {
    /// The cargo feature this transport is built behind, and whether this build has it.
    pub fn feature(self) -> Option<(&'static str, bool)> {
        match self {
            Self::ZenohPubsub | Self::ZenohPubsubExpress => {
                Some(("zenoh", cfg!(feature = "zenoh")))
            }
            Self::ZenohPubsubShm => Some(("zenoh-shm", cfg!(feature = "zenoh-shm"))),
            Self::Dds | Self::DdsLowlatency => Some(("dds", cfg!(feature = "dds"))),
            Self::Iceoryx2 | Self::Iceoryx2Events | Self::Uds | Self::Dora | Self::DoraShm => None,
        }
    }

    /// Whether the processes of this transport are dora nodes, started by `dora run` (the
    /// `dora-world` and `dora-agent` binaries) rather than by the supervisor.
    pub fn is_dora(self) -> bool {
        matches!(self, Self::Dora | Self::DoraShm)
    }

    /// Why this build cannot run this transport (a feature it was built without), if so:
    /// the words name the feature and the build command that brings it.
    pub fn missing(self) -> Option<String> {
        match self.feature() {
            Some((feature, false)) => Some(format!(
                "this build has no `{feature}` feature (build with `cargo build --release --features {feature}`{})",
                if feature == "dds" {
                    ", which needs the system's Cyclone DDS 0.10: `sudo apt-get install cyclonedds-dev cyclonedds-tools`"
                } else {
                    ""
                }
            )),
            _ => None,
        }
    }
}

/// How a process waits for its next message.
///
/// A variant's first paragraph is its `--help` text, which clap prints as written: links go
/// in a later paragraph, which only rustdoc shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum WaitMode {
    /// Block in the kernel until woken (WaitSet or blocking receive): no CPU while idle.
    Event,
    /// Busy-poll: lowest latency, one core burnt per waiting process (few agents only).
    Spin,
    /// Busy-poll for up to 50 µs, then block: the latency of spinning when the answer comes
    /// fast, without burning a core while idle (where a core is free per process).
    ///
    /// The 50 µs are [`SPIN_BUDGET`].
    Adaptive,
}

impl Named for Transport {
    const ALL: &'static [Self] = &[
        Self::Iceoryx2,
        Self::Iceoryx2Events,
        Self::Uds,
        Self::ZenohPubsub,
        Self::ZenohPubsubExpress,
        Self::ZenohPubsubShm,
        Self::Dds,
        Self::DdsLowlatency,
        Self::Dora,
        Self::DoraShm,
    ];
    fn name(self) -> &'static str {
        match self {
            Self::Iceoryx2 => "iceoryx2",
            Self::Iceoryx2Events => "iceoryx2-events",
            Self::Uds => "uds",
            Self::ZenohPubsub => "zenoh-pubsub",
            Self::ZenohPubsubExpress => "zenoh-pubsub-express",
            Self::ZenohPubsubShm => "zenoh-pubsub-shm",
            Self::Dds => "dds",
            Self::DdsLowlatency => "dds-lowlatency",
            Self::Dora => "dora",
            Self::DoraShm => "dora-shm",
        }
    }
}

impl Named for WaitMode {
    const ALL: &'static [Self] = &[Self::Event, Self::Spin, Self::Adaptive];
    fn name(self) -> &'static str {
        match self {
            Self::Event => "event",
            Self::Spin => "spin",
            Self::Adaptive => "adaptive",
        }
    }
}

/// How long [`WaitMode::Adaptive`] polls before it blocks (its `--help` text says 50 µs:
/// change both together).
pub const SPIN_BUDGET: std::time::Duration = std::time::Duration::from_micros(50);

/// What a wait for commands ended with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flow {
    /// The caller has what it asked for.
    Done,
    /// The time limit came first.
    TimedOut,
    /// The process was asked to stop (SIGINT/SIGTERM).
    Terminate,
}

/// The world's end of the control loop.
pub trait WorldLink {
    /// What this transport's operations fail with. Each transport picks its own (those in
    /// the binaries use their catch-all error type), so the library does not fix one error
    /// type for every transport's failures.
    type Error;
    /// Waits until every agent is connected; false if asked to stop first.
    fn wait_for_agents(
        &mut self,
        timeout: std::time::Duration,
        stop: &dyn Fn() -> bool,
    ) -> Result<bool, Self::Error>;
    /// Whether robot index `i` has an agent connected now; the world waits only for those,
    /// so a dead or restarting agent's robot holds still without costing a deadline per
    /// tick. Transports that cannot tell answer true (a missing agent then costs the deadline).
    fn present(&self, _i: usize) -> bool {
        true
    }
    /// Inputs from other processes this link refused (counted and dropped), if it can
    /// receive malformed bytes at all (iceoryx2's typed samples cannot be).
    fn refused(&self) -> Option<&crate::wire::refusals::Refusals> {
        None
    }
    /// Sends robot index `i` its observation (and, on the event path, wakes its agent). The
    /// caller has stamped `header.sent_ns` (`clock::now_ns`, just before this call).
    fn send_observation(
        &mut self,
        i: usize,
        header: &ObservationHeader,
        entries: &[Neighbour],
    ) -> Result<(), Self::Error>;
    /// Called before the tick's observations go out: `expected` agents will answer tick
    /// `tick` (the futex path arms its countdown with it).
    fn expect(&mut self, _tick: u64, _expected: usize) {}
    /// Called once every observation of the tick is out (the futex path wakes all agents).
    fn observations_sent(&mut self) {}
    /// `k` of the agents expected for `tick` vanished: stop counting on them.
    fn forget(&mut self, _tick: u64, _k: usize) {}
    /// Hands each command that arrives to `on_command(robot index, command, taken_ns)`
    /// until that returns true (the world has what it needs) or `until` passes; `stop()`
    /// tells whether the process was asked to terminate.
    fn receive_commands(
        &mut self,
        until: Instant,
        stop: &dyn Fn() -> bool,
        on_command: &mut OnCommand<'_>,
    ) -> Result<Flow, Self::Error>;
}

/// What a world's link hands each command it takes to: the robot's index, the command, and
/// when the link took it (`clock::now_ns`, read once for every command taken in one pass over
/// the agents, not once per command: at 64 agents those reads were a measurable part of the
/// world's tick).
pub type OnCommand<'a> = dyn FnMut(usize, &Command, u64) -> bool + 'a;

/// What an agent answers each observation with: its command, or an error `E` that ends the
/// serving (see [`AgentLink::serve`]).
pub(crate) type Respond<'a, E> =
    dyn FnMut(&ObservationHeader, &[Neighbour]) -> Result<Command, E> + 'a;

/// An agent's end of the control loop.
pub trait AgentLink {
    /// What this transport's operations, and the `respond` it is served with, fail with (see
    /// [`WorldLink::Error`]).
    type Error;
    /// Answers observations with `respond` until asked to stop; an error of `respond` ends
    /// the serving with that error.
    fn serve<'r>(&mut self, respond: &'r mut Respond<'r, Self::Error>) -> Result<(), Self::Error>;
}
