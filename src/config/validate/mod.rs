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
use crate::config::model::agent::AgentProgram;
use crate::config::model::{Obstacle, Robot, Scenario, Task};
use crate::config::schema::agent::AgentSection;
use crate::config::schema::task::KindName;
use crate::config::schema::{ConfigFile, NavigationSection, ObstacleSection, RepulsiveSection};
use crate::math::potential::{Repulsive, RepulsiveError};

pub mod agent;
pub mod expect;
pub mod formation;
pub mod host_security;
pub mod hosts;
mod program;
pub mod recovery;
pub mod task;
pub mod world;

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
    if let Some(v) = cfg.run.speed_limit {
        ck.positive("run.speed_limit", v)?;
    }
    let repulsive = match &cfg.repulsive {
        Some(section) => Some(repulsive(&ck, section)?),
        None => None,
    };
    let tolerances = task::tolerances(&ck, &cfg)?;
    let kind_name = task::kind_name(&cfg);
    let (mut robots, geometry) = robots_and_graph(&ck, &cfg, kind_name, repulsive.is_some())?;
    let robot_radius = match &geometry {
        Task::Formation { robot_radius, .. } => *robot_radius,
        Task::Navigation { .. } => 0.0,
    };
    let (dynamics, speed_limit) =
        world::dynamics(&ck, cfg.world.as_ref(), cfg.run.speed_limit, robot_radius)?;
    let entries = match (&cfg.formation, &cfg.swarm) {
        (Some(f), _) => ("formation", f.robots.as_slice()),
        (None, Some(s)) => ("swarm", s.robots.as_slice()),
        (None, None) => ("navigation", &[][..]),
    };
    world::robot_dynamics(
        &ck,
        cfg.world.as_ref(),
        (dynamics, speed_limit),
        entries,
        robot_radius,
        &mut robots,
    )?;
    let speed_limit = speed_limit.unwrap_or(f64::INFINITY);
    let kind = task::kind(&ck, &cfg, kind_name, &robots, &geometry)?;
    if let Some(r) = robots.iter().find(|r| r.agent == AgentProgram::BuiltIn) {
        if !kind.is_paper() {
            return Err(ck.fail(
                "agent.command",
                "none",
                format!(
                    "robot {} would run the built-in agent, which runs the paper's law; kind = {:?} needs a program of the config's",
                    r.id,
                    kind.name()
                ),
            ));
        }
    }
    let sensing_threshold = match cfg.swarm.as_ref().and_then(|s| s.sensing_threshold) {
        Some(v) => ck.non_negative("swarm.sensing_threshold", v)?,
        None => repulsive.as_ref().map_or(0.0, Repulsive::d),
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
    if let (Some(holds), false) = (expect.as_ref().and_then(|e| e.bound_holds), kind.is_paper()) {
        return Err(ck.fail(
            "expect.bound_holds",
            holds,
            format!(
                "no bound applies to kind = {:?}: bounds (6) and (11) concern the paper's tasks",
                kind.name()
            ),
        ));
    }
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
        sensing_threshold,
        kind,
        tolerances,
        robots,
        task: geometry,
        recovery,
        faults,
        agent_transports,
        agent_log_cap,
        hosts,
        dynamics,
        impairments: world::impairments(&ck, cfg.impairments.as_ref())?,
        expect,
    })
}

/// The robots and the geometry of the kind `name`: `[navigation]` or `[formation]` for the
/// paper's tasks (which also need `[repulsive]`), `[swarm]` for a user's.
fn robots_and_graph(
    ck: &Checker,
    cfg: &ConfigFile,
    name: KindName,
    has_repulsive: bool,
) -> Result<(Vec<Robot>, Task), ConfigError> {
    let agent = cfg.agent.as_ref();
    let written = |nav: bool, formation: bool, swarm: bool| {
        [
            ("navigation", nav),
            ("formation", formation),
            ("swarm", swarm),
        ]
        .into_iter()
        .filter(|(_, given)| *given)
        .map(|(table, _)| format!("[{table}]"))
        .collect::<Vec<_>>()
        .join(" and ")
    };
    let tables = (
        cfg.navigation.is_some(),
        cfg.formation.is_some(),
        cfg.swarm.is_some(),
    );
    let paper = matches!(name, KindName::Formation | KindName::Navigation);
    if paper && !has_repulsive {
        return Err(ck.fail(
            "repulsive",
            "none",
            "the paper's tasks (kind = \"formation\" or \"navigation\") need [repulsive]: law (8) and the navigation law use r(β)",
        ));
    }
    let kind = |n: &str| format!("kind = {n:?}");
    match (name, &cfg.navigation, &cfg.formation, &cfg.swarm) {
        (KindName::Navigation, Some(nav), None, None) => {
            navigation(ck, nav, &cfg.obstacles, agent)
        }
        (KindName::Formation, None, Some(formation), None) => {
            let obstacles = obstacles(ck, &cfg.obstacles)?;
            formation::formation_task(ck, formation, obstacles, agent)
        }
        (KindName::Formation, None, None, Some(_)) => Err(ck.fail(
            "swarm",
            "given",
            "kind = \"formation\" is law (8)'s goal: give [formation] (robot_radius, gain, robots and an offset c_ij on every edge)",
        )),
        (KindName::Navigation | KindName::Formation, ..) => Err(ck.fail(
            "navigation/formation",
            match tables {
                (false, false, false) => "neither".to_string(),
                (true, true, _) => "both".to_string(),
                _ => written(tables.0, tables.1, tables.2),
            },
            format!(
                "give exactly one of [navigation] and [formation] ({} is the paper's task)",
                kind(kind_name_text(name))
            ),
        )),
        (_, None, None, Some(swarm)) => {
            let (robots, edges) = task::swarm_members(ck, swarm)?;
            let members = formation::Members {
                table: "swarm",
                robot_radius: match swarm.robot_radius {
                    Some(r) => ck.non_negative("swarm.robot_radius", r)?,
                    None => 0.0,
                },
                gain: 0.0,
                robots: &robots,
                edges: &edges,
                law8: false,
            };
            let obstacles = obstacles(ck, &cfg.obstacles)?;
            formation::members_task(ck, &members, obstacles, agent)
        }
        _ => Err(ck.fail(
            "swarm",
            written(tables.0, tables.1, tables.2),
            format!(
                "{} is a user's task: give its robots in [swarm] (and no [navigation] or [formation])",
                kind(kind_name_text(name))
            ),
        )),
    }
}

/// The name of a kind as written in `[task] kind`.
fn kind_name_text(name: KindName) -> &'static str {
    match name {
        KindName::Formation => "formation",
        KindName::Navigation => "navigation",
        KindName::Rendezvous => "rendezvous",
        KindName::Polygon => "polygon",
        KindName::Consensus => "consensus",
        KindName::None => "none",
    }
}

fn repulsive(ck: &Checker, section: &RepulsiveSection) -> Result<Repulsive, ConfigError> {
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
        params: agent::params(ck, agent_section, None, "agent.params")?,
        // Set once `[world]` is checked ([`world::robot_dynamics`]).
        dynamics: Default::default(),
        speed_limit: f64::INFINITY,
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

#[cfg(test)]
#[path = "task_tests.rs"]
mod task_tests;
