//! The messages of the shared-memory transport and of the world's state stream.
//!
//! Every type is `#[repr(C)]` with plain `f64` arrays and a stable `type_name`, so the three
//! binaries agree on the layout without sharing a build. nalgebra appears only at the edges.

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;
use nalgebra::{Point2, Vector2};

/// Entry flag: the robot is in the communication set N_i (a formation neighbour).
pub const FLAG_COMMUNICATION: u32 = 1;
/// Entry flag: the robot or obstacle is inside the sensing threshold (β < d).
pub const FLAG_SENSED: u32 = 2;
/// Entry flag: the entry is an obstacle, not a robot.
pub const FLAG_OBSTACLE: u32 = 4;
/// Entry flag: the entry is the robot itself, with its own motion state (a unicycle or a
/// double integrator; never in a single-integrator run). Always the last entry.
pub const FLAG_SELF: u32 = 8;
/// Entry flag: the robot is a unicycle, and `offset` is its heading as a unit vector
/// (cos θ, sin θ). With [`FLAG_SELF`] the robot itself (`radius` the point offset ℓ its
/// controller steers; the command's `velocity` means (v, ω)); without it a sensed robot's
/// motion entry (`radius` its body radius), after the robot and obstacle entries.
pub const FLAG_UNICYCLE: u32 = 16;
/// Entry flag: the robot is a double integrator, and `offset` is its velocity q̇. With
/// [`FLAG_SELF`] the robot itself (`radius` 0; the command's `velocity` means an
/// acceleration); without it a sensed robot's motion entry (`radius` its body radius).
pub const FLAG_DOUBLE_INTEGRATOR: u32 = 32;

/// Header of agent i's observation for one tick: what the robot knows of itself.
#[derive(Debug, Default, Clone, Copy, PartialEq, ZeroCopySend, Pod, Zeroable)]
#[type_name("swarm::ObservationHeader")]
#[repr(C)]
pub struct ObservationHeader {
    /// The tick this observation belongs to; the command must echo it.
    pub tick: u64,
    /// The robot's own position.
    pub position: [f64; 2],
    /// The navigation goal (meaningful only when `has_goal` is 1).
    pub goal: [f64; 2],
    /// 1 for a navigation robot, 0 for a formation robot.
    pub has_goal: u32,
    /// Number of this tick's entries: the first `entries` of the payload. On the futex path
    /// the world's sample has room for the run's longest observation (it is loaned before
    /// the entries are known), so the payload can be longer: read only these.
    pub entries: u32,
    /// When the world sent it ([`crate::sys::clock::now_ns`]); for latency measurement only.
    pub sent_ns: u64,
}

/// One thing robot i may know about: a robot of N_i ∪ M_i or a sensed obstacle.
#[derive(Debug, Default, Clone, Copy, PartialEq, ZeroCopySend, Pod, Zeroable)]
#[type_name("swarm::Neighbour")]
#[repr(C)]
pub struct Neighbour {
    /// Robot id (as in the config), or the obstacle's index from 0.
    pub id: u32,
    /// `FLAG_*` bits saying why the entry is here.
    pub flags: u32,
    /// Position of the robot, or centre of the obstacle.
    pub position: [f64; 2],
    /// Obstacle radius; robot body radius for robots.
    pub radius: f64,
    /// Desired `q_i − q_j` (c_ij) when the entry is a communication neighbour, else zero.
    pub offset: [f64; 2],
}

impl Neighbour {
    /// Whether every bit of `flag` is set.
    pub(crate) fn has(&self, flag: u32) -> bool {
        self.flags & flag == flag
    }

    /// The robot's position, or the obstacle's centre.
    pub fn point(&self) -> Point2<f64> {
        point(self.position)
    }

    /// The desired q_i − q_j (c_ij) for a communication neighbour, else zero.
    pub fn desired_offset(&self) -> Vector2<f64> {
        vector(self.offset)
    }

    /// Whether the entry is a robot of the communication set N_i.
    pub fn is_communication(&self) -> bool {
        self.flags & FLAG_COMMUNICATION != 0
    }

    /// Whether the entry is inside the sensing threshold (β < d).
    pub fn is_sensed(&self) -> bool {
        self.flags & FLAG_SENSED != 0
    }

    /// Whether the entry is an obstacle (else a robot).
    pub fn is_obstacle(&self) -> bool {
        self.flags & FLAG_OBSTACLE != 0
    }

    /// Whether the entry is the robot's own motion state ([`FLAG_SELF`]).
    pub fn is_self(&self) -> bool {
        self.flags & FLAG_SELF != 0
    }

    /// Whether the entry is a sensed robot's motion entry: [`FLAG_UNICYCLE`] or
    /// [`FLAG_DOUBLE_INTEGRATOR`] without [`FLAG_SELF`].
    pub fn is_motion(&self) -> bool {
        self.flags & (FLAG_UNICYCLE | FLAG_DOUBLE_INTEGRATOR) != 0 && !self.is_self()
    }
}

/// An agent's velocity command for one tick.
#[derive(Debug, Default, Clone, Copy, PartialEq, ZeroCopySend, Pod, Zeroable)]
#[type_name("swarm::Command")]
#[repr(C)]
pub struct Command {
    /// The tick of the observation this answers.
    pub tick: u64,
    /// The commanded velocity.
    pub velocity: [f64; 2],
    /// When the agent received the observation ([`crate::sys::clock::now_ns`]).
    pub observation_received_ns: u64,
    /// When the agent sent this command.
    pub sent_ns: u64,
}

/// Robot status: its command was applied as sent.
pub const STATUS_APPLIED: u32 = 0;
/// Robot status: its agent is connected but no command for this tick came before the
/// deadline (lockstep), or no command at all came during the tick (real-time); the robot held
/// still.
pub const STATUS_MISSED: u32 = 1;
/// Robot status: no agent held the robot's command service (dead, or being restarted); the
/// world did not wait for it and the robot held still.
pub const STATUS_ABSENT: u32 = 2;
/// Robot status: the command was NaN or infinite and was replaced by zero velocity.
pub const STATUS_REJECTED: u32 = 3;
/// Robot status: the command was faster than the speed limit and was scaled down to it.
pub const STATUS_SATURATED: u32 = 4;
/// Robot status (real-time mode): commands came, but none answered an observation younger
/// than the age limit; the robot held still.
pub const STATUS_STALE: u32 = 5;
/// Robot status (`[impairments] command_loss`): the command was lost on its way to the world,
/// which applied the robot's last applied velocity again.
pub const STATUS_LOST: u32 = 6;

/// Not a robot's status: marks a motion entry. A unicycle or double-integrator run's state
/// sample holds 2N entries: the N robots' states, then one motion entry per robot in the same
/// order, whose `position` is (θ, 0) for a unicycle (its heading at tick k) and (0, 0) for a
/// double integrator, and whose `velocity` is the command as applied: (v, ω) or the
/// acceleration.
pub const STATUS_MOTION: u32 = 7;

/// The robots' states and their motion entries (empty in a single-integrator run) of one
/// state sample of `robots` robots.
pub fn split_state(sample: &[RobotState], robots: usize) -> (&[RobotState], &[RobotState]) {
    sample.split_at(robots.min(sample.len()))
}

/// Header of the world's state sample: one per tick, for the supervisor and tools.
#[derive(Debug, Default, Clone, Copy, PartialEq, ZeroCopySend, Pod, Zeroable)]
#[type_name("swarm::StateHeader")]
#[repr(C)]
pub struct StateHeader {
    /// Tick k: positions are q(k), velocities the ones applied from k to k+1.
    pub tick: u64,
    /// Simulated time k·dt.
    pub time: f64,
    /// Commands that missed their deadline so far, all robots together.
    pub deadline_misses: u64,
    /// Commands scaled down to the speed limit so far, all robots together.
    pub saturated: u64,
    /// Non-finite commands replaced by zero velocity so far, all robots together.
    pub rejected: u64,
}

/// One robot's entry in the world state.
#[derive(Debug, Default, Clone, Copy, PartialEq, ZeroCopySend, Pod, Zeroable)]
#[type_name("swarm::RobotState")]
#[repr(C)]
pub struct RobotState {
    /// Robot id as in the config.
    pub id: u32,
    /// What the world did with this robot's command for the tick: one of the `STATUS_*`
    /// values (applied, missed, absent, rejected, saturated, stale, lost).
    pub status: u32,
    /// Position q_i(k).
    pub position: [f64; 2],
    /// Velocity applied from tick k to k+1 (after saturation).
    pub velocity: [f64; 2],
}

/// Converts a wire position to a nalgebra point.
pub fn point(p: [f64; 2]) -> Point2<f64> {
    Point2::new(p[0], p[1])
}

/// Converts a wire vector to a nalgebra vector.
pub fn vector(v: [f64; 2]) -> Vector2<f64> {
    Vector2::new(v[0], v[1])
}
