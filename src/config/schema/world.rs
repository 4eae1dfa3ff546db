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
