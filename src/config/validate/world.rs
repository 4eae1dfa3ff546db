//! `[impairments]`: every probability in [0, 1], every deviation finite and ≥ 0, the delay
//! bounded; `[world]` and a robot entry's own dynamics: a known dynamics with only its own
//! limits, each positive. A refusal names the field and its value.

use crate::config::error::{Checker, ConfigError};
use crate::config::model::world::{Dynamics, Impairments, DEFAULT_SEED, MAX_DELAY_TICKS};
use crate::config::model::Robot;
use crate::config::schema::world::{ImpairmentsSection, WorldSection};
use crate::config::schema::RobotSection;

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
    let dynamics = resolve(ck, "world.", "this config's", s, robot_radius)?;
    Ok((dynamics, speed_limit))
}

/// Sets each robot's dynamics and speed limit: `[world]`'s (`swarm`, `speed_limit`), with
/// its entry's own `world` table over them (`sections[k]` is robot k's entry in `table`). A robot
/// that names another dynamics than `[world]`'s takes none of `[world]`'s limits but the
/// speed limit, which every dynamics has.
pub(crate) fn robot_dynamics(
    ck: &Checker,
    world: Option<&WorldSection>,
    (swarm, speed_limit): (Dynamics, Option<f64>),
    (table, sections): (&str, &[RobotSection]),
    robot_radius: f64,
    robots: &mut [Robot],
) -> Result<(), ConfigError> {
    let world = world.cloned().unwrap_or_default();
    for (k, robot) in robots.iter_mut().enumerate() {
        let own = sections
            .get(k)
            .and_then(|r| r.world.clone())
            .unwrap_or_default();
        let prefix = format!("{table}.robots[{k}].world.");
        robot.speed_limit = match own.max_speed {
            Some(v) => ck.positive(&format!("{prefix}max_speed"), v)?,
            None => speed_limit.unwrap_or(f64::INFINITY),
        };
        let overrides = own.dynamics.is_some()
            || own.max_turn_rate.is_some()
            || own.point_offset.is_some()
            || own.max_accel.is_some()
            || own.initial_heading.is_some();
        if !overrides {
            robot.dynamics = swarm;
            continue;
        }
        let same = own.dynamics.is_none() || own.dynamics == world.dynamics;
        let inherit = |mine: Option<f64>, swarm: Option<f64>| mine.or(swarm.filter(|_| same));
        let merged = WorldSection {
            dynamics: own.dynamics.clone().or_else(|| world.dynamics.clone()),
            max_speed: None,
            max_turn_rate: inherit(own.max_turn_rate, world.max_turn_rate),
            point_offset: inherit(own.point_offset, world.point_offset),
            max_accel: inherit(own.max_accel, world.max_accel),
            initial_heading: inherit(own.initial_heading, world.initial_heading),
        };
        robot.dynamics = resolve(ck, &prefix, "this robot's", &merged, robot_radius)?;
    }
    Ok(())
}

/// The dynamics `s` names with its limits, each field named `{prefix}{field}` in a refusal
/// and `whose` the dynamics is ("this config's", "this robot's").
fn resolve(
    ck: &Checker,
    prefix: &str,
    whose: &str,
    s: &WorldSection,
    robot_radius: f64,
) -> Result<Dynamics, ConfigError> {
    let name = s.dynamics.as_deref().unwrap_or("single-integrator");
    let field = |f: &str| format!("{prefix}{f}");
    let only = |f: &str, value: Option<f64>, of: &str| match value {
        Some(v) if name != of => Err(ck.fail(
            field(f),
            v,
            format!("applies to dynamics = \"{of}\" only ({whose} is \"{name}\")"),
        )),
        _ => Ok(()),
    };
    only("max_turn_rate", s.max_turn_rate, "unicycle")?;
    only("point_offset", s.point_offset, "unicycle")?;
    only("initial_heading", s.initial_heading, "unicycle")?;
    only("max_accel", s.max_accel, "double-integrator")?;
    let limit = |f: &str, value: Option<f64>| match value {
        Some(v) => ck.positive(&field(f), v),
        None => Ok(f64::INFINITY),
    };
    Ok(match name {
        "single-integrator" => Dynamics::SingleIntegrator,
        "unicycle" => Dynamics::Unicycle {
            max_turn_rate: limit("max_turn_rate", s.max_turn_rate)?,
            point_offset: match s.point_offset {
                Some(v) => ck.positive(&field("point_offset"), v)?,
                None if robot_radius > 0.0 => robot_radius,
                None => {
                    return Err(ck.fail(
                        field("point_offset"),
                        "none",
                        "must be given for unicycles without a body radius (the point ahead of the axle that controllers steer)",
                    ))
                }
            },
            initial_heading: match s.initial_heading {
                Some(v) if v.is_finite() => v,
                Some(v) => return Err(ck.fail(field("initial_heading"), v, "must be finite")),
                None => 0.0,
            },
        },
        "double-integrator" => Dynamics::DoubleIntegrator {
            max_accel: limit("max_accel", s.max_accel)?,
        },
        other => {
            return Err(ck.fail(
                field("dynamics"),
                format!("{other:?}"),
                "must be \"single-integrator\", \"unicycle\" or \"double-integrator\"",
            ))
        }
    })
}
