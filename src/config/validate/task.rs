//! `[task]` and `[swarm]`: which goal the run is judged by, with its tolerances, and whether
//! the robots and graph meet its needs (a `polygon` needs a directed ring, `formation` its
//! offsets); the robots of `[swarm]` and the graph `[swarm] graph` generates.

use crate::config::error::{Checker, ConfigError};
use crate::config::model::task::TaskKind;
use crate::config::model::{Edge, Robot, Task, Tolerances};
use crate::config::schema::task::{GraphName, KindName, SwarmSection};
use crate::config::schema::{ConfigFile, EdgeSection, RobotSection};

/// The kind the config asks for: `[task] kind`, else the paper's task its sections describe.
pub(super) fn kind_name(cfg: &ConfigFile) -> KindName {
    match (&cfg.task, &cfg.navigation) {
        (Some(t), _) => t.kind,
        (None, Some(_)) => KindName::Navigation,
        (None, None) => KindName::Formation,
    }
}

/// The verdict's tolerances: from `[task]`, or, without it, from `[convergence]`.
pub(super) fn tolerances(ck: &Checker, cfg: &ConfigFile) -> Result<Tolerances, ConfigError> {
    let Some(task) = &cfg.task else {
        let Some(c) = &cfg.convergence else {
            return Err(ck.fail(
                "convergence",
                "none",
                "give [task] (kind, tolerance, hold_time) or, for the paper's tasks, [convergence]",
            ));
        };
        return Ok(Tolerances {
            tolerance: ck.positive("convergence.tolerance", c.tolerance)?,
            speed: ck.positive("convergence.speed_tolerance", c.speed_tolerance)?,
            hold_time: ck.non_negative("convergence.hold_time", c.hold_time)?,
        });
    };
    if cfg.convergence.is_some() {
        return Err(ck.fail(
            "convergence",
            "given",
            "with [task] the tolerances are [task]'s: give tolerance, hold_time there",
        ));
    }
    let paper = matches!(task.kind, KindName::Formation | KindName::Navigation);
    let tolerance = match (task.tolerance, task.kind) {
        (Some(t), _) => ck.positive("task.tolerance", t)?,
        (None, KindName::None) => f64::INFINITY,
        (None, _) => {
            return Err(ck.fail(
                "task.tolerance",
                "none",
                "the verdict needs a tolerance on the task's measure",
            ))
        }
    };
    let speed = match (task.speed_tolerance, paper) {
        (Some(v), true) => ck.positive("task.speed_tolerance", v)?,
        (None, true) => {
            return Err(ck.fail(
                "task.speed_tolerance",
                "none",
                "the paper's tasks also ask every robot to be still: give speed_tolerance",
            ))
        }
        (Some(v), false) => {
            return Err(ck.fail(
                "task.speed_tolerance",
                v,
                "only kind = \"formation\" or \"navigation\" asks the robots to be still",
            ))
        }
        (None, false) => f64::INFINITY,
    };
    if let (Some(v), false) = (task.min_separation, task.kind == KindName::Consensus) {
        return Err(ck.fail(
            "task.min_separation",
            v,
            "only kind = \"consensus\" has a min_separation",
        ));
    }
    Ok(Tolerances {
        tolerance,
        speed,
        hold_time: ck.non_negative("task.hold_time", task.hold_time.unwrap_or(0.0))?,
    })
}

/// The model of the kind, once the robots and graph are known: a polygon's ring order, a
/// consensus's minimum separation.
pub(super) fn kind(
    ck: &Checker,
    cfg: &ConfigFile,
    name: KindName,
    robots: &[Robot],
    task: &Task,
) -> Result<TaskKind, ConfigError> {
    let Task::Formation {
        edges,
        robot_radius,
        ..
    } = task
    else {
        return Ok(TaskKind::Navigation);
    };
    Ok(match name {
        KindName::Formation => TaskKind::Formation,
        KindName::Navigation => TaskKind::Navigation,
        KindName::Rendezvous => TaskKind::Rendezvous,
        KindName::None => TaskKind::None,
        KindName::Polygon => TaskKind::Polygon {
            ring: directed_ring(robots.len(), edges).ok_or_else(|| {
                ck.fail(
                    "swarm.edges",
                    format!("{} edges", edges.len()),
                    "kind = \"polygon\" needs a directed ring through every robot (each robot hears exactly one other, every edge directed, one cycle): graph = \"directed-ring\"",
                )
            })?,
        },
        KindName::Consensus => {
            let floor = 2.0 * robot_radius;
            let given = cfg.task.as_ref().and_then(|t| t.min_separation);
            let min_separation = match given {
                Some(v) => ck.non_negative("task.min_separation", v)?.max(floor),
                None => floor,
            };
            TaskKind::Consensus { min_separation }
        }
    })
}

/// The robot indices around the directed ring the edges form, starting at robot 0, or
/// `None` when they form none.
fn directed_ring(n: usize, edges: &[Edge]) -> Option<Vec<usize>> {
    if edges.len() != n || edges.iter().any(|e| !e.directed) {
        return None;
    }
    let mut next = vec![None; n];
    for e in edges {
        if next[e.i].replace(e.j).is_some() {
            return None;
        }
    }
    let mut ring = Vec::with_capacity(n);
    let mut at = 0;
    for _ in 0..n {
        ring.push(at);
        at = next[at]?;
    }
    let mut seen = ring.clone();
    seen.sort_unstable();
    seen.dedup();
    (at == 0 && seen.len() == n).then_some(ring)
}

/// `[swarm]`'s robots as robot entries (no gain: a user's task has none) and its edges,
/// written or generated.
pub(super) fn swarm_members(
    ck: &Checker,
    s: &SwarmSection,
) -> Result<(Vec<RobotSection>, Vec<EdgeSection>), ConfigError> {
    if let Some(k) = s.robots.iter().position(|r| r.gain.is_some()) {
        return Err(ck.fail(
            format!("swarm.robots[{k}].gain"),
            s.robots[k].gain,
            "a user's task has no gain: give the controller's parameters in params",
        ));
    }
    let robots = s.robots.clone();
    let Some(graph) = s.graph else {
        return Ok((robots, s.edges.clone()));
    };
    if !s.edges.is_empty() {
        return Err(ck.fail(
            "swarm.graph",
            graph_name(graph),
            "give graph or [[swarm.edges]], not both",
        ));
    }
    let mut ids: Vec<u32> = robots.iter().map(|r| r.id).collect();
    ids.sort_unstable();
    Ok((robots, generated(graph, &ids)))
}

fn graph_name(graph: GraphName) -> &'static str {
    match graph {
        GraphName::Ring => "ring",
        GraphName::DirectedRing => "directed-ring",
        GraphName::Complete => "complete",
        GraphName::Grid => "grid",
    }
}

/// The edges of `graph` over robots `ids` (in increasing order).
fn generated(graph: GraphName, ids: &[u32]) -> Vec<EdgeSection> {
    let n = ids.len();
    let edge = |a: usize, b: usize, directed: bool| EdgeSection {
        robots: [ids[a], ids[b]],
        offset: None,
        directed: directed.then_some(true),
    };
    match graph {
        GraphName::Ring if n == 2 => vec![edge(0, 1, false)],
        GraphName::Ring => (0..n).map(|k| edge(k, (k + 1) % n, false)).collect(),
        GraphName::DirectedRing => (0..n).map(|k| edge(k, (k + 1) % n, true)).collect(),
        GraphName::Complete => (0..n)
            .flat_map(|a| (a + 1..n).map(move |b| (a, b)))
            .map(|(a, b)| edge(a, b, false))
            .collect(),
        GraphName::Grid => {
            let columns = (1..=n).find(|c| c * c >= n).unwrap_or(1);
            let mut out = Vec::new();
            for k in 0..n {
                if (k + 1) % columns != 0 && k + 1 < n {
                    out.push(edge(k, k + 1, false));
                }
                if k + columns < n {
                    out.push(edge(k, k + columns, false));
                }
            }
            out
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    fn directed(i: usize, j: usize) -> Edge {
        Edge {
            i,
            j,
            offset: Vector2::zeros(),
            directed: true,
        }
    }

    /// A directed ring is found in its hearing order; a ring with a chord, a broken ring,
    /// two cycles or an undirected edge is none.
    #[test]
    fn a_directed_ring_is_found_and_nothing_else_is_one() {
        let ring: Vec<Edge> = (0..4).map(|k| directed(k, (k + 1) % 4)).collect();
        assert_eq!(directed_ring(4, &ring), Some(vec![0, 1, 2, 3]));
        let backwards: Vec<Edge> = (0..4).map(|k| directed((k + 1) % 4, k)).collect();
        assert_eq!(directed_ring(4, &backwards), Some(vec![0, 3, 2, 1]));
        let two_cycles = [
            directed(0, 1),
            directed(1, 0),
            directed(2, 3),
            directed(3, 2),
        ];
        assert_eq!(directed_ring(4, &two_cycles), None);
        let mut undirected = ring.clone();
        undirected[2].directed = false;
        assert_eq!(directed_ring(4, &undirected), None);
        assert_eq!(directed_ring(4, &ring[..3]), None);
    }

    /// The generated graphs have the edges their names say, over the ids in order.
    #[test]
    fn generated_graphs_have_their_edges() {
        let ids = [3, 5, 8, 9];
        let pairs = |g| -> Vec<([u32; 2], bool)> {
            generated(g, &ids)
                .iter()
                .map(|e| (e.robots, e.directed == Some(true)))
                .collect()
        };
        assert_eq!(
            pairs(GraphName::DirectedRing),
            [
                ([3, 5], true),
                ([5, 8], true),
                ([8, 9], true),
                ([9, 3], true)
            ]
        );
        assert_eq!(pairs(GraphName::Ring).len(), 4);
        assert_eq!(pairs(GraphName::Complete).len(), 6);
        assert_eq!(
            pairs(GraphName::Grid),
            [
                ([3, 5], false),
                ([3, 8], false),
                ([5, 9], false),
                ([8, 9], false)
            ]
        );
    }
}
