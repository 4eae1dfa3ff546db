//! Meaning checks of a parsed config: ranges, the formation graph, start geometry.
//!
//! Parsing ([`crate::config`]) guarantees shape and types; this module guarantees that the
//! run can be simulated at all, and names the field and value when it cannot.

use std::collections::HashMap;
use std::path::Path;
use std::time::Duration;

use nalgebra::{Point2, Vector2};

use crate::config::{ConfigFile, FormationSection, NavigationSection, ObstacleSection};
use crate::potential::{Repulsive, RepulsiveError};
use crate::scenario::{ConfigError, Edge, Obstacle, Robot, Scenario, Task, Tolerances};

/// Most robots one run may hold: every agent is a process with ~43 file descriptors.
pub const MAX_ROBOTS: usize = 512;

/// Builds the refusals of one config file (shared with [`crate::recovery`]).
pub(crate) struct Checker<'a> {
    pub(crate) file: &'a Path,
}

impl Checker<'_> {
    pub(crate) fn fail(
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

    pub(crate) fn positive(&self, field: &str, value: f64) -> Result<f64, ConfigError> {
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
    let (recovery, faults) = crate::recovery::resolve(&ck, &cfg, &robots, cfg.run.max_ticks)?;
    let hosts =
        crate::hosts::placement(file, cfg.hosts.as_ref(), &robots, cfg!(feature = "zenoh"))?;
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
        recovery,
        faults,
        hosts,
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
///
/// Edges are taken in file order with a weighted union-find (each robot's offset from its
/// set's root); the edge reported is the first one that closes an inconsistent cycle.
fn shape(
    ck: &Checker,
    robots: &[Robot],
    edges: &[Edge],
    f: &FormationSection,
) -> Result<Vec<Vector2<f64>>, ConfigError> {
    let n = robots.len();
    let mut sets = OffsetSets::new(n);
    let scale = edges
        .iter()
        .map(|e| e.offset.norm())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    for (k, e) in edges.iter().enumerate() {
        if let Some(residual) = sets.join(e.i, e.j, e.offset) {
            if residual > 1e-9 * scale {
                return Err(ck.fail(
                    format!("formation.edges[{k}].offset"),
                    f.edges[k].offset,
                    format!(
                        "the offsets cannot all hold at once: this edge closes a cycle whose offsets miss by {residual:.3e} (they must sum to zero around every cycle)"
                    ),
                ));
            }
        }
    }
    let (root, _) = sets.find(0);
    if let Some(k) = (0..n).find(|&k| sets.find(k).0 != root) {
        return Err(ck.fail(
            "formation.edges",
            f.edges.len(),
            format!(
                "the graph is disconnected: robot {} cannot be reached from robot {}",
                robots[k].id, robots[0].id
            ),
        ));
    }
    let placed: Vec<Vector2<f64>> = (0..n).map(|k| sets.find(k).1).collect();
    let centroid = placed.iter().sum::<Vector2<f64>>() / n as f64;
    Ok(placed.into_iter().map(|p| p - centroid).collect())
}

/// Disjoint sets of robots, each robot knowing its position relative to its set's root.
struct OffsetSets {
    parent: Vec<usize>,
    /// q_k − q_parent(k).
    to_parent: Vec<Vector2<f64>>,
}

impl OffsetSets {
    fn new(n: usize) -> Self {
        Self {
            parent: (0..n).collect(),
            to_parent: vec![Vector2::zeros(); n],
        }
    }

    /// The root of `k`'s set and q_k − q_root.
    fn find(&mut self, k: usize) -> (usize, Vector2<f64>) {
        let p = self.parent[k];
        if p == k {
            return (k, Vector2::zeros());
        }
        let (root, p_to_root) = self.find(p);
        self.parent[k] = root;
        self.to_parent[k] += p_to_root;
        (root, self.to_parent[k])
    }

    /// Records q_i − q_j = offset; when i and j were already joined, returns how far the
    /// existing placement misses the offset.
    fn join(&mut self, i: usize, j: usize, offset: Vector2<f64>) -> Option<f64> {
        let (ri, pi) = self.find(i);
        let (rj, pj) = self.find(j);
        if ri == rj {
            return Some((pi - pj - offset).norm());
        }
        // q_rj − q_ri = (q_j − q_i) + pi − pj = −offset + pi − pj.
        self.parent[rj] = ri;
        self.to_parent[rj] = pi - pj - offset;
        None
    }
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
