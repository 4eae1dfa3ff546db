//! The robots and the communication graph of `[formation]` and `[swarm]`: ids, starts, the
//! edges (for law (8) with offsets c_ij, which must agree with one shape) and the start
//! geometry (no two bodies overlapping).

use std::collections::HashMap;

use nalgebra::Vector2;

use super::MAX_ROBOTS;
use crate::config::error::{Checker, ConfigError};
use crate::config::model::agent::AgentProgram;
use crate::config::model::{Edge, Obstacle, Robot, Task};
use crate::config::schema::agent::AgentSection;
use crate::config::schema::{EdgeSection, FormationSection, RobotSection};

/// The robots and graph of `[formation]` or `[swarm]`, as one check reads them.
pub(super) struct Members<'a> {
    /// `formation` or `swarm`: the table the fields are named in.
    pub(super) table: &'static str,
    /// Body radius r0 (checked).
    pub(super) robot_radius: f64,
    /// The gain of a robot without its own (`[formation] gain`; 0 in `[swarm]`).
    pub(super) gain: f64,
    /// The robots as written.
    pub(super) robots: &'a [RobotSection],
    /// The edges as written, or generated from `[swarm] graph`.
    pub(super) edges: &'a [EdgeSection],
    /// Law (8)'s graph: every edge has an offset, none is directed, the offsets agree with
    /// one shape and the graph is connected.
    pub(super) law8: bool,
}

/// `[formation]`: law (8)'s robots, graph and shape.
pub(super) fn formation_task(
    ck: &Checker,
    f: &FormationSection,
    obstacles: Vec<Obstacle>,
    agent_section: Option<&AgentSection>,
) -> Result<(Vec<Robot>, Task), ConfigError> {
    let members = Members {
        table: "formation",
        robot_radius: ck.positive("formation.robot_radius", f.robot_radius)?,
        gain: ck.positive("formation.gain", f.gain)?,
        robots: &f.robots,
        edges: &f.edges,
        law8: true,
    };
    members_task(ck, &members, obstacles, agent_section)
}

/// The robots and graph of `m`, with their start geometry (and, for law (8), the shape).
pub(super) fn members_task(
    ck: &Checker,
    m: &Members<'_>,
    obstacles: Vec<Obstacle>,
    agent_section: Option<&AgentSection>,
) -> Result<(Vec<Robot>, Task), ConfigError> {
    let table = m.table;
    let robot_radius = m.robot_radius;
    if m.robots.len() < 2 {
        return Err(ck.fail(
            format!("{table}.robots"),
            m.robots.len(),
            "a swarm needs at least 2 robots",
        ));
    }
    if m.robots.len() > MAX_ROBOTS {
        return Err(ck.fail(
            format!("{table}.robots"),
            m.robots.len(),
            format!("at most {MAX_ROBOTS} robots per run"),
        ));
    }
    let mut robots: Vec<Robot> = Vec::with_capacity(m.robots.len());
    let mut index = HashMap::new();
    for (k, r) in m.robots.iter().enumerate() {
        if r.id == 0 {
            return Err(ck.fail(format!("{table}.robots[{k}].id"), 0, "ids start at 1"));
        }
        if index.insert(r.id, k).is_some() {
            return Err(ck.fail(
                format!("{table}.robots[{k}].id"),
                r.id,
                "duplicate robot id",
            ));
        }
        let start = ck.point(&format!("{table}.robots[{k}].start"), r.start)?;
        let gain = match r.gain {
            Some(g) => ck.positive(&format!("{table}.robots[{k}].gain"), g)?,
            None => m.gain,
        };
        let field = format!("{table}.robots[{k}].agent");
        let goal = match r.goal {
            Some(g) => Some(ck.point(&format!("{table}.robots[{k}].goal"), g)?),
            None => None,
        };
        robots.push(Robot {
            id: r.id,
            start,
            gain,
            goal,
            agent: super::agent::program(ck, agent_section, r.agent.as_ref(), &field, r.id)?,
            params: super::agent::params(
                ck,
                agent_section,
                r.params.as_ref(),
                &format!("{table}.robots[{k}].params"),
            )?,
            // Set once `[world]` is checked ([`super::world::robot_dynamics`]).
            dynamics: Default::default(),
            speed_limit: f64::INFINITY,
        });
    }
    goals_and_obstacles(ck, m, &robots, &obstacles)?;
    let edges = edges(ck, m, &index)?;
    let shape = if m.law8 {
        shape(ck, &robots, &edges, m)?
    } else {
        Vec::new()
    };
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
                format!("{table}.robots[{j}].start"),
                m.robots[j].start,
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
    m: &Members<'_>,
    robots: &[Robot],
    obstacles: &[Obstacle],
) -> Result<(), ConfigError> {
    let (table, robot_radius) = (m.table, m.robot_radius);
    for (k, r) in robots.iter().enumerate() {
        let built_in = r.agent == AgentProgram::BuiltIn;
        if built_in && r.goal.is_some() {
            return Err(ck.fail(
                format!("{table}.robots[{k}].goal"),
                m.robots[k].goal,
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
        for (o_k, o) in obstacles.iter().enumerate() {
            if (r.start - o.center).norm() <= o.radius + robot_radius {
                return Err(ck.fail(
                    format!("{table}.robots[{k}].start"),
                    m.robots[k].start,
                    format!("robot {}'s body touches obstacles[{o_k}]", r.id),
                ));
            }
            if r.goal
                .is_some_and(|g| (g - o.center).norm() <= o.radius + robot_radius)
            {
                return Err(ck.fail(
                    format!("{table}.robots[{k}].goal"),
                    m.robots[k].goal,
                    format!(
                        "robot {}'s body at its goal would touch obstacles[{o_k}]",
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
    m: &Members<'_>,
    index: &HashMap<u32, usize>,
) -> Result<Vec<Edge>, ConfigError> {
    let table = m.table;
    let mut edges: Vec<Edge> = Vec::with_capacity(m.edges.len());
    for (k, e) in m.edges.iter().enumerate() {
        let field = format!("{table}.edges[{k}].robots");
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
        let directed = e.directed.unwrap_or(false);
        if directed && m.law8 {
            return Err(ck.fail(
                format!("{table}.edges[{k}].directed"),
                true,
                "law (8)'s graph is undirected: directed edges are for a user's task ([swarm])",
            ));
        }
        let offset = match e.offset {
            Some(o) => ck.point(&format!("{table}.edges[{k}].offset"), o)?.coords,
            None if m.law8 => {
                return Err(ck.fail(
                    format!("{table}.edges[{k}].offset"),
                    "none",
                    "kind = \"formation\" needs an offset c_ij on every edge",
                ))
            }
            None => Vector2::zeros(),
        };
        // An undirected edge is stored with i < j, so that it has one canonical direction; a
        // directed one as written (i hears j).
        let (i, j, offset) = if directed || ia < ib {
            (ia, ib, offset)
        } else {
            (ib, ia, -offset)
        };
        let same =
            |x: &Edge| (x.i == i && x.j == j) || ((x.directed != directed) && x.i == j && x.j == i);
        if edges.iter().any(same) {
            return Err(ck.fail(&field, e.robots, "duplicate edge"));
        }
        edges.push(Edge {
            i,
            j,
            offset,
            directed,
        });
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
    m: &Members<'_>,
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
                    m.edges[k].offset,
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
            m.edges.len(),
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
