//! The files drawn from a finished run's record: `trajectory.svg` and `report.html`.

use crate::math::bounds::GainBound;
use crate::plot::trajectory::{write_trajectory_svg, DrawnObstacle, TrajectoryPlot};
use crate::plot::PlotError;
use crate::run::html_report;
use crate::run::recorder::Recorder;
use crate::run::report::{Report, WriteError, NO_BOUND};
use crate::run::verdict::Outcome;

impl Recorder {
    /// Obstacles with their sensing band, the goal and the formation targets, as drawn.
    fn drawn_scene(&self) -> (Vec<DrawnObstacle>, Option<[f64; 2]>, Vec<[f64; 2]>) {
        let d = self.scn.sensing_threshold;
        let obstacles = self
            .scn
            .obstacles()
            .iter()
            .map(|o| DrawnObstacle {
                center: [o.center.x, o.center.y],
                radius: o.radius,
                band_radius: (d + o.radius * o.radius).sqrt(),
            })
            .collect();
        let goal = self
            .scn
            .robots
            .iter()
            .find_map(|r| r.goal.map(|g| [g.x, g.y]));
        let targets = self
            .scn
            .formation_targets()
            .unwrap_or_default()
            .iter()
            .map(|p| [p.x, p.y])
            .collect();
        (obstacles, goal, targets)
    }

    /// `report.html`: the report as a page, with the trajectory and a time slider.
    pub(super) fn write_html(&self, report: &Report) -> Result<(), WriteError> {
        let (obstacles, goal, targets) = self.drawn_scene();
        let ids: Vec<u32> = self.scn.robots.iter().map(|r| r.id).collect();
        let edges: Vec<[usize; 2]> = match &self.scn.task {
            crate::config::model::Task::Formation { edges, .. } => {
                edges.iter().map(|e| [e.i, e.j]).collect()
            }
            _ => Vec::new(),
        };
        let scene = html_report::Scene {
            paths: &self.paths,
            ids: &ids,
            obstacles: &obstacles,
            goal,
            targets: &targets,
            robot_radius: self.scn.robot_radius(),
            sensing: crate::run::mcap::sensing_radius(&self.scn),
            edges: &edges,
            dt: self.scn.dt,
        };
        html_report::write_report_html(&self.out_dir.join("report.html"), report, &scene)
    }

    /// `trajectory.svg`: the paths, the scene and, for a run that did not end converged,
    /// where each robot ended.
    pub(super) fn write_svg(&self, report: &Report) -> Result<(), PlotError> {
        let (obstacles, goal, targets) = self.drawn_scene();
        let labels: Vec<String> = self.scn.robots.iter().map(|r| r.id.to_string()).collect();
        let mut marks = Vec::new();
        if !matches!(report.outcome, Outcome::Converged) {
            for r in &self.last {
                marks.push((r.position, report.outcome.name().to_string()));
            }
        }
        let title = format!("{} — {}", self.scn.name, report.outcome.name());
        let subtitle = format!(
            "{} ticks, dt = {}; {}",
            report.ticks,
            self.scn.dt,
            report
                .bound
                .as_ref()
                .map_or(NO_BOUND.to_string(), |b| bound_line(&b.bound))
        );
        let plot = TrajectoryPlot {
            title: &title,
            subtitle: &subtitle,
            paths: &self.paths,
            labels: &labels,
            obstacles: &obstacles,
            goal,
            robot_radius: self.scn.robot_radius(),
            targets: &targets,
            marks: &marks,
        };
        write_trajectory_svg(&self.out_dir.join("trajectory.svg"), &plot)
    }
}

fn bound_line(b: &GainBound) -> String {
    let holds = if b.holds { "holds" } else { "fails" };
    format!(
        "bound {} {holds}: gain {} vs {:.4}",
        b.equation, b.configured, b.required
    )
}
