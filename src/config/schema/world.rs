//! The TOML schema of the world the robots meet: `[impairments]`, the seeded faults of
//! sensing and communication. Without the table the world senses exactly and delivers every
//! message, as the paper assumes. Meaning is checked in [`crate::config::validate::world`].

use serde::{Deserialize, Serialize};

/// `[impairments]`: what goes wrong between the world and each robot, drawn from `seed`.
///
/// Every draw is keyed by (tick, robot, entry), so two lockstep runs of one config with one
/// seed are byte-identical, and a different seed gives different impairments.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ImpairmentsSection {
    /// Seed of every draw (default: `1`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) seed: Option<u64>,
    /// Standard deviation of the Gaussian noise added to each coordinate of every position a
    /// robot is told (its own, every robot's and every obstacle centre's), in length units
    /// (default: `0`, exact positions).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) position_noise_std: Option<f64>,
    /// Growth of that deviation with range: an entry at distance ρ from the robot gets
    /// `position_noise_std + position_noise_growth·ρ` (default: `0`, the same at every range).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) position_noise_growth: Option<f64>,
    /// Probability in [0, 1] that an entry (a robot of the communication or sensing set, or a
    /// sensed obstacle) is left out of an observation, each entry and tick drawn apart
    /// (default: `0`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) dropout: Option<f64>,
    /// The agents see the world as it was this many ticks ago (the first ticks: as it was at
    /// tick 0); the observation still carries the current tick, which the command echoes
    /// (default: `0`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) delay_ticks: Option<u64>,
    /// Probability in [0, 1] that a robot's command for a tick is lost on its way to the
    /// world, which then applies the last velocity it applied for that robot (zero before
    /// any), counted and marked `lost` (default: `0`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) command_loss: Option<f64>,
}

/// `[world]`: how the robots move. Without the table every robot is a single integrator
/// (`q += dt·u`, the paper's model) limited only by `run.speed_limit`.
///
/// ```toml
/// [world]
/// dynamics = "unicycle"   # or "single-integrator" (default), "double-integrator"
/// max_speed = 0.02        # |v| (unicycle) or |q̇| (double-integrator) at most this
/// max_turn_rate = 4.0     # |ω| at most this, rad/s (unicycle only)
/// point_offset = 0.004    # ℓ: the point ahead of the axle a controller steers (unicycle only)
/// ```
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct WorldSection {
    /// `"single-integrator"` (default), `"unicycle"` or `"double-integrator"`, for every robot.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) dynamics: Option<String>,
    /// The speed limit: |u| (single-integrator), |v| (unicycle) or |q̇| (double-integrator)
    /// at most this (default: `run.speed_limit`, else no limit; not both).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) max_speed: Option<f64>,
    /// Unicycle only: |ω| at most this many rad/s (default: no limit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) max_turn_rate: Option<f64>,
    /// Unicycle only: the distance ℓ > 0 ahead of the axle of the point a controller steers,
    /// told to every agent in its self entry (default: the robots' body radius; required
    /// when they have none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) point_offset: Option<f64>,
    /// Double-integrator only: |a| at most this (default: no limit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) max_accel: Option<f64>,
    /// Every robot's heading at tick 0, in radians from the x axis (default: `0`; unicycle
    /// only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) initial_heading: Option<f64>,
}
