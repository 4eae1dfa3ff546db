//! `[impairments]`: every probability in [0, 1], every deviation finite and ≥ 0, the delay
//! bounded; `[world]`: a known dynamics with only its own limits, each positive. A refusal
//! names the field and its value.

use crate::config::error::{Checker, ConfigError};
use crate::config::model::world::{Dynamics, Impairments, DEFAULT_SEED, MAX_DELAY_TICKS};
use crate::config::schema::world::{ImpairmentsSection, WorldSection};

/// The impairments `section` describes (`None` without the table: a perfect world).
pub(crate) fn impairments(
    ck: &Checker,
    section: Option<&ImpairmentsSection>,
) -> Result<Option<Impairments>, ConfigError> {
    let Some(s) = section else {
        return Ok(None);
    };
    let probability = |name: &str, value: Option<f64>| match value {
        None => Ok(0.0),
        Some(p) if (0.0..=1.0).contains(&p) => Ok(p),
        Some(p) => Err(ck.fail(
            format!("impairments.{name}"),
            p,
            "must be a probability in [0, 1]",
        )),
    };
    let deviation = |name: &str, value: Option<f64>| match value {
        None => Ok(0.0),
        Some(v) => ck.non_negative(&format!("impairments.{name}"), v),
    };
    let delay_ticks = s.delay_ticks.unwrap_or(0);
    if delay_ticks > MAX_DELAY_TICKS {
        return Err(ck.fail(
            "impairments.delay_ticks",
            delay_ticks,
            format!("must be at most {MAX_DELAY_TICKS} (the world keeps that many past states)"),
        ));
    }
    Ok(Some(Impairments {
        seed: s.seed.unwrap_or(DEFAULT_SEED),
        position_noise_std: deviation("position_noise_std", s.position_noise_std)?,
        position_noise_growth: deviation("position_noise_growth", s.position_noise_growth)?,
        dropout: probability("dropout", s.dropout)?,
        delay_ticks,
        command_loss: probability("command_loss", s.command_loss)?,
    }))
}

/// The dynamics `section` describes and the speed limit that goes with it: `world.max_speed`,
/// else `run_speed_limit` (infinite when neither is given; both is refused, as is a limit of
/// another dynamics).
pub(crate) fn dynamics(
    ck: &Checker,
    section: Option<&WorldSection>,
    run_speed_limit: Option<f64>,
    robot_radius: f64,
) -> Result<(Dynamics, Option<f64>), ConfigError> {
    let Some(s) = section else {
        return Ok((Dynamics::SingleIntegrator, run_speed_limit));
    };
    let name = s.dynamics.as_deref().unwrap_or("single-integrator");
    let only = |field: &str, value: Option<f64>, of: &str| match value {
        Some(v) if name != of => Err(ck.fail(
            format!("world.{field}"),
            v,
            format!("applies to dynamics = \"{of}\" only (this config's is \"{name}\")"),
        )),
        _ => Ok(()),
    };
    only("max_turn_rate", s.max_turn_rate, "unicycle")?;
    only("point_offset", s.point_offset, "unicycle")?;
    only("initial_heading", s.initial_heading, "unicycle")?;
    only("max_accel", s.max_accel, "double-integrator")?;
    let speed_limit = match (s.max_speed, run_speed_limit) {
        (Some(v), Some(_)) => {
            return Err(ck.fail(
                "world.max_speed",
                v,
                "is the speed limit, and run.speed_limit is given too: keep one",
            ))
        }
        (Some(v), None) => Some(ck.positive("world.max_speed", v)?),
        (None, limit) => limit,
    };
    let limit = |field: &str, value: Option<f64>| match value {
        Some(v) => ck.positive(&format!("world.{field}"), v),
        None => Ok(f64::INFINITY),
    };
    let dynamics = match name {
        "single-integrator" => Dynamics::SingleIntegrator,
        "unicycle" => Dynamics::Unicycle {
            max_turn_rate: limit("max_turn_rate", s.max_turn_rate)?,
            point_offset: match s.point_offset {
                Some(v) => ck.positive("world.point_offset", v)?,
                None if robot_radius > 0.0 => robot_radius,
                None => {
                    return Err(ck.fail(
                        "world.point_offset",
                        "none",
                        "must be given for unicycles without a body radius (the point ahead of the axle that controllers steer)",
                    ))
                }
            },
            initial_heading: match s.initial_heading {
                Some(v) if v.is_finite() => v,
                Some(v) => return Err(ck.fail("world.initial_heading", v, "must be finite")),
                None => 0.0,
            },
        },
        "double-integrator" => Dynamics::DoubleIntegrator {
            max_accel: limit("max_accel", s.max_accel)?,
        },
        other => {
            return Err(ck.fail(
                "world.dynamics",
                format!("{other:?}"),
                "must be \"single-integrator\", \"unicycle\" or \"double-integrator\"",
            ))
        }
    };
    Ok((dynamics, speed_limit))
}
