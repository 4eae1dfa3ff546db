//! `report.json`'s contents from what a [`Recorder`] saw: the verdict, the measures, each
//! robot's counts and the run's facts.

use crate::math::bounds::GainBound;
use crate::run::recorder::{Recorder, RunFacts};
use crate::run::report::{bound_statement, AgentReport, BoundReport, Report};
use crate::run::summary;
use crate::run::verdict::Outcome;

impl Recorder {
    /// The report of the run as recorded so far, ended by `outcome`.
    pub(super) fn report(&self, outcome: Outcome, facts: &RunFacts) -> Report {
        let bound = self.scn.bound_applies().then(|| GainBound::of(&self.scn));
        let targets = self.scn.formation_targets();
        let agents = self
            .scn
            .robots
            .iter()
            .enumerate()
            .map(|(i, r)| AgentReport {
                id: r.id,
                final_position: self
                    .last
                    .get(i)
                    .map_or([r.start.x, r.start.y], |s| s.position),
                target: targets.as_ref().map(|t| [t[i].x, t[i].y]),
                deadline_misses: self.misses[i],
                absent_ticks: self.absent[i],
                rejected_commands: self.rejected[i],
                saturated_commands: self.saturated[i],
                restarts: facts.restarts.get(i).copied().unwrap_or(0),
                exit: facts.agent_exits.get(i).cloned().flatten(),
            })
            .collect();
        let measures = self.judge.measures().clone();
        let summary = summary::sentence(&self.scn, &outcome, self.ticks, &measures)
            + &summary::rejections(&self.scn, &self.rejected)
            + &summary::refusals(facts.refused_input.as_ref())
            + &summary::impairments(facts.impairments.as_ref());
        Report {
            config: self.scn.name.clone(),
            config_path: self.config_path.display().to_string(),
            description: self.scn.description.clone(),
            mode: facts.mode.to_string(),
            transport: facts.transport.clone(),
            outcome: outcome.clone(),
            summary,
            ticks: self.ticks,
            simulated_time: self.ticks as f64 * self.scn.dt,
            wall_time_s: facts.wall.as_secs_f64(),
            dt: self.scn.dt,
            measures,
            tolerance: self.scn.tolerances.tolerance,
            bound: bound.map(|bound| BoundReport {
                margin: bound.margin(),
                statement: bound_statement(&bound, &outcome),
                bound,
            }),
            dynamics: crate::run::motion_report::DynamicsReport::of(&self.scn),
            saturated_commands: facts.saturated,
            rejected_commands: facts.rejected,
            world_exit: facts.world_exit.clone(),
            agents,
            restarts: facts.recovery.restarts.clone(),
            faults: facts.recovery.faults.clone(),
            hosts: facts.hosts.clone(),
            refused_input: facts.refused_input.clone(),
            world_stalls: facts.world_stalls.clone(),
            slow_agents: facts.slow_agents.clone(),
            impairments: facts.impairments,
        }
    }
}
