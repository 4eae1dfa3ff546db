//! `[formation]`: the robots, the communication graph (its edges and offsets c_ij, which
//! must agree with one shape), and the start geometry (no two bodies overlapping).

use std::collections::HashMap;

use nalgebra::Vector2;

use super::MAX_ROBOTS;
use crate::config::error::{Checker, ConfigError};
use crate::config::model::agent::AgentProgram;
use crate::config::model::{Edge, Obstacle, Robot, Task};
use crate::config::schema::agent::AgentSection;
use crate::config::schema::FormationSection;

pub(super) fn formation_task(
    ck: &Checker,
    f: &FormationSection,
    obstacles: Vec<Obstacle>,
    agent_section: Option<&AgentSection>,
) -> Result<(Vec<Robot>, Task), ConfigError> {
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
        let field = format!("formation.robots[{k}].agent");
        let goal = match r.goal {
            Some(g) => Some(ck.point(&format!("formation.robots[{k}].goal"), g)?),
            None => None,
        };
        robots.push(Robot {
            id: r.id,
            start,
            gain,
            goal,
            agent: super::agent::program(ck, agent_section, r.agent.as_ref(), &field, r.id)?,
        });
    }
    goals_and_obstacles(ck, f, &robots, &obstacles, robot_radius)?;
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
            obstacles,
        },
    ))
}

/// Goals and obstacles in a formation: only for robots that run programs of their own (law
/// (8) has neither term), no body touching an obstacle at start, no goal inside one.
fn goals_and_obstacles(
    ck: &Checker,
    f: &FormationSection,
    robots: &[Robot],
    obstacles: &[Obstacle],
    robot_radius: f64,
) -> Result<(), ConfigError> {
    for (k, r) in robots.iter().enumerate() {
        let built_in = r.agent == AgentProgram::BuiltIn;
        if built_in && r.goal.is_some() {
            return Err(ck.fail(
                format!("formation.robots[{k}].goal"),
                f.robots[k].goal,
                "law (8) has no goal term: a robot with a goal must run a program of the config's ([agent] or agent = [...])",
            ));
        }
        if built_in && !obstacles.is_empty() {
            return Err(ck.fail(
                "obstacles",
                obstacles.len(),
                format!("law (8) has no obstacle term: robot {} runs the built-in agent; obstacles in a formation need every robot to run a program of the config's", r.id),
            ));
        }
        for (m, o) in obstacles.iter().enumerate() {
            if (r.start - o.center).norm() <= o.radius + robot_radius {
                return Err(ck.fail(
                    format!("formation.robots[{k}].start"),
                    f.robots[k].start,
                    format!("robot {}'s body touches obstacles[{m}]", r.id),
                ));
            }
            if r.goal
                .is_some_and(|g| (g - o.center).norm() <= o.radius + robot_radius)
            {
                return Err(ck.fail(
                    format!("formation.robots[{k}].goal"),
                    f.robots[k].goal,
                    format!(
                        "robot {}'s body at its goal would touch obstacles[{m}]",
                        r.id
                    ),
                ));
            }
        }
    }
    Ok(())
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
