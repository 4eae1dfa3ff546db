//! The words of a run's verdict: the one sentence a person reads first (in the task's own
//! terms), and what it adds when the world rejected or refused a robot's commands, since a
//! robot held still by its own bad input would otherwise read as merely trapped, or when the
//! world impaired what the robots saw and sent.

use crate::config::model::task::TaskKind;
use crate::config::model::{Scenario, Task};
use crate::run::verdict::{Measures, Outcome};

/// What the summary adds when the world rejected commands: which robots', how many and why,
/// since a robot that held still for them can read as trapped or timed out. Empty if none.
pub(crate) fn rejections(scn: &Scenario, rejected: &[u64]) -> String {
    let robots: Vec<String> = scn
        .robots
        .iter()
        .zip(rejected)
        .filter(|(_, &n)| n > 0)
        .map(|(r, n)| format!("robot {} {n}", r.id))
        .collect();
    if robots.is_empty() {
        return String::new();
    }
    format!(
        "; commands rejected as not finite (NaN or infinite velocity; the robot held still \
         for those ticks): {}",
        robots.join(", ")
    )
}

/// What the summary adds when the world refused input it could tie to robots (commands for
/// ticks not yet observed, datagrams from the wrong socket): which robots, how many, why.
pub(crate) fn refusals(refused: Option<&crate::wire::refusals::Refusals>) -> String {
    let Some(refused) = refused.filter(|r| !r.robots.is_empty()) else {
        return String::new();
    };
    let robots: Vec<String> = refused
        .robots
        .iter()
        .map(|(id, n)| format!("robot {id} {n}"))
        .collect();
    let reasons: Vec<&str> = refused.reasons.keys().map(String::as_str).collect();
    format!(
        "; the world refused input from {} ({}; see refused_input)",
        robots.join(", "),
        reasons.join(", ")
    )
}

/// What the summary adds for an impaired run: what the impairments did, so that a run that
/// failed under them does not read as the controller's fault alone. Empty without.
pub(crate) fn impairments(counts: Option<&crate::run::impair::ImpairmentCounts>) -> String {
    counts.map_or_else(String::new, |c| {
        format!(
            "; impairments: {} entries dropped, {} observations delayed, {} commands lost",
            c.dropped_entries, c.delayed_observations, c.lost_commands
        )
    })
}

/// One sentence a person reads first.
pub(crate) fn sentence(
    scn: &Scenario,
    outcome: &Outcome,
    ticks: u64,
    measures: &Measures,
) -> String {
    let what = measure_words(scn, measures);
    let time = ticks as f64 * scn.dt;
    match outcome {
        Outcome::Converged => {
            format!("converged after {ticks} ticks ({time:.3} s simulated): {what}")
        }
        Outcome::Trapped => format!(
            "trapped: every robot still after {ticks} ticks with {what}, tolerance {:?}",
            scn.tolerances.tolerance
        ),
        Outcome::Collision { between } => {
            format!("collision of {between} at tick {}", ticks.saturating_sub(1))
        }
        Outcome::Timeout => format!("timeout after {ticks} ticks: {what}"),
        Outcome::Completed => format!(
            "completed {ticks} ticks ({time:.3} s simulated) without a collision; min separation {:.6}",
            measures.min_separation
        ),
        Outcome::Failed { reason } => format!("failed: {reason}"),
        Outcome::Interrupted => {
            format!("interrupted by a signal after {ticks} ticks, before a verdict")
        }
        Outcome::Incomplete { reason } => {
            format!("incomplete: {ticks} ticks recovered, before a verdict; {reason}")
        }
    }
}

/// The task's measure at the last judged tick, in the task's own terms.
pub(crate) fn measure_words(scn: &Scenario, m: &Measures) -> String {
    let e = m.final_error;
    match (&scn.kind, &scn.task) {
        (TaskKind::Navigation, _) | (_, Task::Navigation { .. }) => {
            format!("distance to goal {e:.3e}")
        }
        (TaskKind::Formation, _) => format!("largest formation error {e:.3e}"),
        (TaskKind::Rendezvous, _) => {
            format!("every robot within {e:.3e} of the robots' centroid")
        }
        (TaskKind::Polygon { .. }, _) => format!(
            "polygon sides within {e:.3e} of their mean, turns within {:.3e} rad of 2π/n",
            m.final_turn_error.unwrap_or(f64::INFINITY)
        ),
        (TaskKind::Consensus { .. }, _) => format!(
            "every velocity within {e:.3e} of the mean velocity, min separation {:.6}",
            m.min_separation
        ),
        (TaskKind::None, _) => "no goal".to_string(),
    }
}
