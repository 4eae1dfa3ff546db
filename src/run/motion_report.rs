//! What `report.json` and `report.html` say of how the robots moved: the dynamics and their
//! limits, swarm-wide and for each robot whose own differ, so that a reader of a report
//! knows what kind of robots ran.

use serde::Serialize;

use crate::config::model::world::Dynamics;
use crate::config::model::{Robot, Scenario};

/// A dynamics and its limits, as the config names them (`null`: no limit).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MotionReport {
    /// `"single-integrator"`, `"unicycle"` or `"double-integrator"`.
    pub dynamics: &'static str,
    /// The speed limit: |u|, |v| or |q̇| at most this (`null`: none).
    pub max_speed: Option<f64>,
    /// A unicycle's |ω| limit in rad/s (`null`: none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_turn_rate: Option<Option<f64>>,
    /// A unicycle's ℓ, the point ahead of its axle that its controller steers.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub point_offset: Option<f64>,
    /// A unicycle's heading at tick 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub initial_heading: Option<f64>,
    /// A double integrator's |a| limit (`null`: none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_accel: Option<Option<f64>>,
}

/// One robot whose dynamics or limits are its own.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobotMotionReport {
    /// Robot id.
    pub id: u32,
    /// Its dynamics and limits.
    #[serde(flatten)]
    pub motion: MotionReport,
}

/// `report.json`'s `dynamics`: the swarm-wide `[world]` and the robots that differ.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DynamicsReport {
    /// `[world]`'s dynamics and limits, every robot's unless listed in `robots`.
    pub swarm: MotionReport,
    /// The robots whose own `world` table gives other dynamics or limits (absent when none).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub robots: Vec<RobotMotionReport>,
}

/// A limit as the report writes it: `None` (`null`) for none.
fn finite(limit: f64) -> Option<f64> {
    limit.is_finite().then_some(limit)
}

impl MotionReport {
    /// `dynamics` with the speed limit `speed_limit` (infinite: none).
    fn of(dynamics: Dynamics, speed_limit: f64) -> Self {
        let mut out = Self {
            dynamics: dynamics.name(),
            max_speed: finite(speed_limit),
            max_turn_rate: None,
            point_offset: None,
            initial_heading: None,
            max_accel: None,
        };
        match dynamics {
            Dynamics::SingleIntegrator => {}
            Dynamics::Unicycle {
                max_turn_rate,
                point_offset,
                initial_heading,
            } => {
                out.max_turn_rate = Some(finite(max_turn_rate));
                out.point_offset = Some(point_offset);
                out.initial_heading = Some(initial_heading);
            }
            Dynamics::DoubleIntegrator { max_accel } => out.max_accel = Some(finite(max_accel)),
        }
        out
    }

    /// The dynamics and limits in a few words: `unicycle (|v| ≤ 0.05, |ω| ≤ 20, ℓ = 0.001)`.
    pub fn words(&self) -> String {
        let mut limits = Vec::new();
        let speed = match self.dynamics {
            "unicycle" => "|v|",
            "double-integrator" => "|q̇|",
            _ => "|u|",
        };
        let mut limit = |name: &str, value: Option<f64>| {
            limits.push(match value {
                Some(v) => format!("{name} ≤ {v}"),
                None => format!("{name} unlimited"),
            })
        };
        limit(speed, self.max_speed);
        if let Some(w) = self.max_turn_rate {
            limit("|ω|", w);
        }
        if let Some(a) = self.max_accel {
            limit("|a|", a);
        }
        if let Some(l) = self.point_offset {
            limits.push(format!("ℓ = {l}"));
        }
        format!("{} ({})", self.dynamics, limits.join(", "))
    }
}

impl DynamicsReport {
    /// How `scn`'s robots move.
    pub(crate) fn of(scn: &Scenario) -> Self {
        let swarm = MotionReport::of(scn.dynamics, scn.speed_limit);
        let robots = scn
            .robots
            .iter()
            .map(|r: &Robot| RobotMotionReport {
                id: r.id,
                motion: MotionReport::of(r.dynamics, r.speed_limit),
            })
            .filter(|r| r.motion != swarm)
            .collect();
        Self { swarm, robots }
    }

    /// The report's line of it: the swarm's dynamics, then each robot of its own.
    pub fn words(&self) -> String {
        let mut out = self.swarm.words();
        for r in &self.robots {
            out.push_str(&format!("; robot {}: {}", r.id, r.motion.words()));
        }
        out
    }
}
