//! The world the robots meet once `[impairments]` is checked: the seeded impairments of
//! sensing and communication (applied by [`crate::run::impair`]).

/// Most ticks an observation may be delayed: the world keeps that many past states.
pub const MAX_DELAY_TICKS: u64 = 1000;

/// The seed of a config's `[impairments]` without one.
pub const DEFAULT_SEED: u64 = 1;

/// Sensing and communication impairments, every draw from `seed`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Impairments {
    /// Seed of every draw.
    pub seed: u64,
    /// Standard deviation of the noise on each coordinate of a position, at range 0.
    pub position_noise_std: f64,
    /// Added to that deviation per unit of range from the robot to the entry.
    pub position_noise_growth: f64,
    /// Probability that an entry is left out of an observation.
    pub dropout: f64,
    /// Ticks the observations lag behind the world.
    pub delay_ticks: u64,
    /// Probability that a command is lost (the last applied velocity is held).
    pub command_loss: f64,
}

/// The impairment parameter a sweep varies (see `supervisor sweep --impairment`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImpairmentParameter {
    /// `position_noise_std`.
    NoiseStd,
    /// `dropout`.
    Dropout,
    /// `command_loss`.
    CommandLoss,
}

impl Impairments {
    /// No impairment at all, drawn from `seed`: what a config without one of the fields
    /// starts from.
    pub fn none(seed: u64) -> Self {
        Self {
            seed,
            position_noise_std: 0.0,
            position_noise_growth: 0.0,
            dropout: 0.0,
            delay_ticks: 0,
            command_loss: 0.0,
        }
    }

    /// Whether positions are noisy.
    pub(crate) fn noisy(&self) -> bool {
        self.position_noise_std > 0.0 || self.position_noise_growth > 0.0
    }

    /// The same impairments with `parameter` set to `value`.
    pub fn with(&self, parameter: ImpairmentParameter, value: f64) -> Self {
        let mut out = *self;
        match parameter {
            ImpairmentParameter::NoiseStd => out.position_noise_std = value,
            ImpairmentParameter::Dropout => out.dropout = value,
            ImpairmentParameter::CommandLoss => out.command_loss = value,
        }
        out
    }
}

/// How every robot moves, once `[world]` is checked (the speed limit is the scenario's
/// `speed_limit`, whatever the dynamics).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Dynamics {
    /// `q += dt·u`: the command is a velocity (the paper's model).
    #[default]
    SingleIntegrator,
    /// State (x, y, θ), command (v, ω), integrated exactly over the tick.
    Unicycle {
        /// |ω| at most this (infinite when unlimited).
        max_turn_rate: f64,
        /// ℓ: the point ahead of the axle that controllers are told to steer.
        point_offset: f64,
        /// Every robot's heading at tick 0.
        initial_heading: f64,
    },
    /// State (q, q̇), command an acceleration, semi-implicit Euler.
    DoubleIntegrator {
        /// |a| at most this (infinite when unlimited).
        max_accel: f64,
    },
}

impl Dynamics {
    /// The config's name of the dynamics.
    pub fn name(&self) -> &'static str {
        match self {
            Self::SingleIntegrator => "single-integrator",
            Self::Unicycle { .. } => "unicycle",
            Self::DoubleIntegrator { .. } => "double-integrator",
        }
    }

    /// Whether the robots are the paper's single integrators (no self entry, no extra
    /// trajectory columns, the state stream as it always was).
    pub fn is_single_integrator(&self) -> bool {
        matches!(self, Self::SingleIntegrator)
    }
}
