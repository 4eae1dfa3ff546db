//! Meaning checks of a parsed config: ranges, the formation graph, start geometry.
//!
//! Parsing ([`crate::config`]) guarantees shape and types; this module guarantees that the
//! run can be simulated at all, and names the field and value when it cannot.

use std::collections::{HashMap, VecDeque};
use std::path::Path;
use std::time::Duration;

use nalgebra::{Point2, Vector2};

use crate::config::{ConfigFile, FormationSection, NavigationSection, ObstacleSection};
use crate::potential::{Repulsive, RepulsiveError};
use crate::scenario::{ConfigError, Edge, Obstacle, Robot, Scenario, Task, Tolerances};

/// Most robots one run may hold: every agent is a process with ~43 file descriptors.
pub const MAX_ROBOTS: usize = 512;

struct Checker<'a> {
    file: &'a Path,
}

impl Checker<'_> {
    fn fail(
        &self,
        field: impl Into<String>,
        value: impl std::fmt::Debug,
        reason: impl Into<String>,
    ) -> ConfigError {
        ConfigError::Invalid {
            file: self.file.to_path_buf(),
            field: field.into(),
            value: format!("{value:?}"),
            reason: reason.into(),
        }
    }

    fn positive(&self, field: &str, value: f64) -> Result<f64, ConfigError> {
        if value.is_finite() && value > 0.0 {
            Ok(value)
        } else {
            Err(self.fail(field, value, "must be a positive finite number"))
        }
    }

    fn non_negative(&self, field: &str, value: f64) -> Result<f64, ConfigError> {
        if value.is_finite() && value >= 0.0 {
            Ok(value)
        } else {
            Err(self.fail(field, value, "must be a finite number ≥ 0"))
        }
    }

    fn point(&self, field: &str, value: [f64; 2]) -> Result<Point2<f64>, ConfigError> {
        if value.iter().all(|v| v.is_finite()) {
            Ok(Point2::new(value[0], value[1]))
        } else {
            Err(self.fail(field, value, "both coordinates must be finite"))
        }
    }
}

/// Checks a parsed config and builds the [`Scenario`] it describes.
pub fn scenario(file: &Path, name: String, cfg: ConfigFile) -> Result<Scenario, ConfigError> {
    let ck = Checker { file };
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
        (Some(nav), None) => navigation(&ck, nav, &cfg.obstacles)?,
        (None, Some(formation)) => {
            if !cfg.obstacles.is_empty() {
                return Err(ck.fail(
                    "obstacles",
                    cfg.obstacles.len(),
                    "obstacles are supported for navigation only; law (8) has no obstacle term",
                ));
            }
            formation_task(&ck, formation)?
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
    Ok(Scenario {
        name,
        description: cfg.description,
        dt,
        max_ticks: cfg.run.max_ticks,
        deadline: Duration::from_millis(cfg.run.deadline_ms),
        speed_limit,
        repulsive,
        tolerances,
        robots,
        task,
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
) -> Result<(Vec<Robot>, Task), ConfigError> {
    let gain = ck.positive("navigation.k_a", nav.k_a)?;
    let start = ck.point("navigation.start", nav.start)?;
    let goal = ck.point("navigation.goal", nav.goal)?;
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
    let robot = Robot { id: 1, start, gain };
    Ok((vec![robot], Task::Navigation { goal, obstacles }))
}

fn formation_task(ck: &Checker, f: &FormationSection) -> Result<(Vec<Robot>, Task), ConfigError> {
    let robot_radius = ck.positive("formation.robot_radius", f.robot_radius)?;
    let default_gain = ck.positive("formation.gain", f.gain)?;
    if f.robots.len() < 2 {
        return Err(ck.fail(
            "formation.robots",
            f.robots.len(),
            "a formation needs at least 2 robots",
        ));
    }
    if f.robots.len() > MAX_ROBOTS {
        return Err(ck.fail(
            "formation.robots",
            f.robots.len(),
            format!("at most {MAX_ROBOTS} robots per run"),
        ));
    }
    let mut robots: Vec<Robot> = Vec::with_capacity(f.robots.len());
    let mut index = HashMap::new();
    for (k, r) in f.robots.iter().enumerate() {
        if r.id == 0 {
            return Err(ck.fail(format!("formation.robots[{k}].id"), 0, "ids start at 1"));
        }
        if index.insert(r.id, k).is_some() {
            return Err(ck.fail(
                format!("formation.robots[{k}].id"),
                r.id,
                "duplicate robot id",
            ));
        }
        let start = ck.point(&format!("formation.robots[{k}].start"), r.start)?;
        let gain = match r.gain {
            Some(g) => ck.positive(&format!("formation.robots[{k}].gain"), g)?,
            None => default_gain,
        };
        robots.push(Robot {
            id: r.id,
            start,
            gain,
        });
    }
    let edges = edges(ck, f, &index)?;
    let shape = shape(ck, &robots, &edges, f)?;
    for (field, positions) in [
        (
            "start",
            robots.iter().map(|r| r.start.coords).collect::<Vec<_>>(),
        ),
        ("shape", shape.clone()),
    ] {
        if let Some((i, j, dist)) = first_overlap(&positions, 2.0 * robot_radius) {
            let what = if field == "start" {
                "robots overlap at start"
            } else {
                "the formation's offsets place these robots overlapping"
            };
            return Err(ck.fail(
                format!("formation.robots[{j}].start"),
                f.robots[j].start,
                format!(
                    "{what}: robots {} and {} are {dist:.6} apart, bodies need > 2·robot_radius = {}",
                    robots[i].id,
                    robots[j].id,
                    2.0 * robot_radius
                ),
            ));
        }
    }
    Ok((
        robots,
        Task::Formation {
            robot_radius,
            edges,
            shape,
        },
    ))
}

fn edges(
    ck: &Checker,
    f: &FormationSection,
    index: &HashMap<u32, usize>,
) -> Result<Vec<Edge>, ConfigError> {
    let mut edges: Vec<Edge> = Vec::with_capacity(f.edges.len());
    for (k, e) in f.edges.iter().enumerate() {
        let field = format!("formation.edges[{k}].robots");
        let [a, b] = e.robots;
        let ia = *index
            .get(&a)
            .ok_or_else(|| ck.fail(&field, e.robots, format!("no robot has id {a}")))?;
        let ib = *index
            .get(&b)
            .ok_or_else(|| ck.fail(&field, e.robots, format!("no robot has id {b}")))?;
        if ia == ib {
            return Err(ck.fail(&field, e.robots, "an edge joins two different robots"));
        }
        let offset = ck
            .point(&format!("formation.edges[{k}].offset"), e.offset)?
            .coords;
        // Store with i < j so that every edge has one canonical direction.
        let (i, j, offset) = if ia < ib {
            (ia, ib, offset)
        } else {
            (ib, ia, -offset)
        };
        if edges.iter().any(|x| x.i == i && x.j == j) {
            return Err(ck.fail(&field, e.robots, "duplicate edge"));
        }
        edges.push(Edge { i, j, offset });
    }
    Ok(edges)
}

/// Places every robot so that each edge's offset holds, or names the edge that cannot hold.
fn shape(
    ck: &Checker,
    robots: &[Robot],
    edges: &[Edge],
    f: &FormationSection,
) -> Result<Vec<Vector2<f64>>, ConfigError> {
    let n = robots.len();
    let mut adjacency: Vec<Vec<(usize, Vector2<f64>)>> = vec![Vec::new(); n];
    for e in edges {
        adjacency[e.i].push((e.j, -e.offset));
        adjacency[e.j].push((e.i, e.offset));
    }
    let mut placed: Vec<Option<Vector2<f64>>> = vec![None; n];
    placed[0] = Some(Vector2::zeros());
    let mut queue = VecDeque::from([0usize]);
    while let Some(i) = queue.pop_front() {
        let pi = placed[i].expect("queued robots are placed");
        for &(j, rel) in &adjacency[i] {
            if placed[j].is_none() {
                placed[j] = Some(pi + rel);
                queue.push_back(j);
            }
        }
    }
    if let Some(k) = placed.iter().position(Option::is_none) {
        return Err(ck.fail(
            "formation.edges",
            f.edges.len(),
            format!(
                "the graph is disconnected: robot {} cannot be reached from robot {}",
                robots[k].id, robots[0].id
            ),
        ));
    }
    let placed: Vec<Vector2<f64>> = placed.into_iter().flatten().collect();
    let scale = edges
        .iter()
        .map(|e| e.offset.norm())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    for (k, raw) in f.edges.iter().enumerate() {
        let e = edges.iter().find(|e| {
            let ids = [robots[e.i].id, robots[e.j].id];
            ids == raw.robots || ids == [raw.robots[1], raw.robots[0]]
        });
        let e = e.expect("every raw edge was converted");
        let residual = (placed[e.i] - placed[e.j] - e.offset).norm();
        if residual > 1e-9 * scale {
            return Err(ck.fail(
                format!("formation.edges[{k}].offset"),
                raw.offset,
                format!(
                    "the offsets cannot all hold at once: around a cycle through this edge they miss by {residual:.3e} (offsets must sum to zero around every cycle)"
                ),
            ));
        }
    }
    let centroid = placed.iter().sum::<Vector2<f64>>() / n as f64;
    Ok(placed.into_iter().map(|p| p - centroid).collect())
}

fn first_overlap(positions: &[Vector2<f64>], min_distance: f64) -> Option<(usize, usize, f64)> {
    for j in 0..positions.len() {
        for i in 0..j {
            let dist = (positions[i] - positions[j]).norm();
            if dist <= min_distance {
                return Some((i, j, dist));
            }
        }
    }
    None
}
