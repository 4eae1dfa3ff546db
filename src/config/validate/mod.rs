//! Meaning checks of a parsed config, one module per section: this one checks `[run]`,
//! `[repulsive]`, `[convergence]` and `[navigation]` and assembles the [`Scenario`];
//! [`formation`] checks the formation graph and its start geometry, [`recovery`] the restart
//! policy and the faults, [`hosts`] the placement on machines and [`host_security`] how
//! their links are secured.
//!
//! Parsing ([`crate::config::schema`]) guarantees shape and types; validation guarantees that
//! the run can be simulated at all, and names the field and value when it cannot.

use std::path::Path;
use std::time::Duration;

use crate::config::error::{Checker, ConfigError};
use crate::config::model::{Obstacle, Robot, Scenario, Task, Tolerances};
use crate::config::schema::agent::AgentSection;
use crate::config::schema::{ConfigFile, NavigationSection, ObstacleSection};
use crate::math::potential::{Repulsive, RepulsiveError};

pub mod agent;
pub mod expect;
pub mod formation;
pub mod host_security;
pub mod hosts;
mod program;
pub mod recovery;

/// Most robots one run may hold: every agent is a process of its own (about 6 MB of memory
/// and a few dozen file descriptors each), and the world holds a few descriptors per agent.
pub const MAX_ROBOTS: usize = 1024;

/// Checks a parsed config and builds the [`Scenario`] it describes.
pub(crate) fn scenario(
    file: &Path,
    name: String,
    cfg: ConfigFile,
    find_programs: bool,
) -> Result<Scenario, ConfigError> {
    let ck = Checker {
        file,
        find_programs,
    };
    let dt = ck.positive("run.dt", cfg.run.dt)?;
    if cfg.run.max_ticks == 0 {
        return Err(ck.fail("run.max_ticks", 0, "must be at least 1"));
    }
    if cfg.run.deadline_ms == 0 {
        return Err(ck.fail("run.deadline_ms", 0, "must be at least 1"));
    }
    let speed_limit = match cfg.run.speed_limit {
        Some(v) => ck.positive("run.speed_limit", v)?,
        None => f64::INFINITY,
    };
    let repulsive = repulsive(&ck, &cfg)?;
    let tolerances = Tolerances {
        tolerance: ck.positive("convergence.tolerance", cfg.convergence.tolerance)?,
        speed: ck.positive(
            "convergence.speed_tolerance",
            cfg.convergence.speed_tolerance,
        )?,
        hold_time: ck.non_negative("convergence.hold_time", cfg.convergence.hold_time)?,
    };
    let (robots, task) = match (&cfg.navigation, &cfg.formation) {
        (Some(nav), None) => navigation(&ck, nav, &cfg.obstacles, cfg.agent.as_ref())?,
        (None, Some(formation)) => {
            let obstacles = obstacles(&ck, &cfg.obstacles)?;
            formation::formation_task(&ck, formation, obstacles, cfg.agent.as_ref())?
        }
        (Some(_), Some(_)) => {
            return Err(ck.fail(
                "navigation/formation",
                "both",
                "give exactly one of [navigation] and [formation]",
            ))
        }
        (None, None) => {
            return Err(ck.fail(
                "navigation/formation",
                "neither",
                "give exactly one of [navigation] and [formation]",
            ))
        }
    };
    let agent_transports = agent::transports(&ck, cfg.agent.as_ref())?;
    let agent_log_cap = agent::log_cap(&ck, cfg.agent.as_ref())?;
    let (recovery, faults) =
        crate::config::validate::recovery::resolve(&ck, &cfg, &robots, cfg.run.max_ticks)?;
    let hosts = crate::config::validate::hosts::placement(
        file,
        cfg.hosts.as_ref(),
        &robots,
        cfg!(feature = "zenoh"),
    )?;
    let expect =
        crate::config::validate::expect::expectations(&ck, cfg.expect.as_ref(), &robots, &faults)?;
    Ok(Scenario {
        name,
        description: cfg.description,
        dt,
        max_ticks: cfg.run.max_ticks,
        deadline: Duration::from_millis(cfg.run.deadline_ms),
        connect_timeout: Duration::from_secs_f64(match cfg.run.connect_timeout_s {
            Some(s) => ck.positive("run.connect_timeout_s", s)?.min(3600.0),
            None => 30.0,
        }),
        speed_limit,
        repulsive,
        tolerances,
        robots,
        task,
        recovery,
        faults,
        agent_transports,
        agent_log_cap,
        hosts,
        expect,
    })
}

fn repulsive(ck: &Checker, cfg: &ConfigFile) -> Result<Repulsive, ConfigError> {
    let section = &cfg.repulsive;
    let c = section
        .c
        .unwrap_or_else(|| Repulsive::default_join(section.d));
    Repulsive::new(section.k_r, c, section.d).map_err(|e| match e {
        RepulsiveError::Gain(v) => ck.fail("repulsive.k_r", v, e.to_string()),
        RepulsiveError::Threshold(v) => ck.fail("repulsive.d", v, e.to_string()),
        RepulsiveError::Join { c, .. } => ck.fail("repulsive.c", c, e.to_string()),
    })
}

fn navigation(
    ck: &Checker,
    nav: &NavigationSection,
    raw_obstacles: &[ObstacleSection],
    agent_section: Option<&AgentSection>,
) -> Result<(Vec<Robot>, Task), ConfigError> {
    let gain = ck.positive("navigation.k_a", nav.k_a)?;
    let start = ck.point("navigation.start", nav.start)?;
    let goal = ck.point("navigation.goal", nav.goal)?;
    let obstacles = obstacles(ck, raw_obstacles)?;
    for (field, p) in [("navigation.start", start), ("navigation.goal", goal)] {
        if let Some(k) = obstacles
            .iter()
            .position(|o| (p - o.center).norm() <= o.radius)
        {
            return Err(ck.fail(
                field,
                [p.x, p.y],
                format!("lies inside or on obstacles[{k}]"),
            ));
        }
    }
    let robot = Robot {
        id: 1,
        start,
        gain,
        goal: Some(goal),
        agent: agent::program(ck, agent_section, None, "agent.command", 1)?,
    };
    Ok((vec![robot], Task::Navigation { goal, obstacles }))
}

/// `[[obstacles]]`: discs, strictly disjoint.
fn obstacles(
    ck: &Checker,
    raw_obstacles: &[ObstacleSection],
) -> Result<Vec<Obstacle>, ConfigError> {
    let mut obstacles = Vec::with_capacity(raw_obstacles.len());
    for (k, o) in raw_obstacles.iter().enumerate() {
        let center = ck.point(&format!("obstacles[{k}].center"), o.center)?;
        let radius = ck.positive(&format!("obstacles[{k}].radius"), o.radius)?;
        for (m, other) in obstacles.iter().enumerate() {
            let other: &Obstacle = other;
            if (center - other.center).norm() <= radius + other.radius {
                return Err(ck.fail(
                    format!("obstacles[{k}].center"),
                    o.center,
                    format!("touches or overlaps obstacles[{m}]; the paper's obstacles are strictly disjoint"),
                ));
            }
        }
        obstacles.push(Obstacle { center, radius });
    }
    Ok(obstacles)
}
