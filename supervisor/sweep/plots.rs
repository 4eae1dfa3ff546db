//! The sweep's pictures: fraction converged vs gain with the bound drawn, and for a single
//! robot the start plane coloured by outcome.

use std::path::Path;

use anyhow::Result;
use nalgebra::Point2;
use swarm::analysis::critical::{CriticalPoint, Kind};
use swarm::analysis::sweep::{Class, GainSummary, SweepRun};
use swarm::config::model::{Scenario, Task};
use swarm::math::bounds::GainBound;
use swarm::plot::sweep::{
    write_basin_svg, write_fraction_svg, BasinPlot, BasinStart, FractionPlot, GainPoint, SweepClass,
};
use swarm::plot::trajectory::DrawnObstacle;

fn class(c: Class) -> SweepClass {
    match c {
        Class::Converged => SweepClass::Converged,
        Class::Trapped => SweepClass::Trapped,
        Class::Collision => SweepClass::Collision,
        Class::Timeout => SweepClass::Timeout,
    }
}

/// Writes `fraction.svg`, and `basins.svg` for a single robot at gain index `focus`.
#[allow(clippy::too_many_arguments)]
pub fn write(
    scn: &Scenario,
    out: &Path,
    bound: &GainBound,
    summaries: &[GainSummary],
    starts: &[Vec<Point2<f64>>],
    runs: &[SweepRun],
    focus: usize,
    critical: &[CriticalPoint],
) -> Result<()> {
    let points: Vec<GainPoint> = summaries
        .iter()
        .map(|s| GainPoint {
            gain: s.gain,
            fraction: s.fraction,
            low: s.interval[0],
            high: s.interval[1],
            runs: s.runs,
        })
        .collect();
    let gain_label = if bound.equation == "(6)" {
        "k_a"
    } else {
        "k_i"
    };
    let bound_label = format!(
        "bound {}: {gain_label} > {:.4} (positive Laplacian only)",
        bound.equation, bound.required
    );
    let title = format!("{}: fraction of starts converged", scn.name);
    let subtitle = format!("{} starts per gain, 95 % Wilson intervals", starts.len());
    let spread =
        summaries.last().map_or(1.0, |l| l.gain) / summaries.first().map_or(1.0, |f| f.gain);
    write_fraction_svg(
        &out.join("fraction.svg"),
        &FractionPlot {
            title: &title,
            subtitle: &subtitle,
            gain_label,
            points: &points,
            bound: bound.required,
            bound_label: &bound_label,
            log_x: spread > 20.0,
        },
    )?;
    let Task::Navigation { goal, obstacles } = &scn.task else {
        return Ok(());
    };
    let gain = summaries[focus].gain;
    let basin: Vec<BasinStart> = runs
        .iter()
        .filter(|r| r.gain == gain)
        .map(|r| BasinStart {
            start: [starts[r.start][0].x, starts[r.start][0].y],
            class: class(r.class),
        })
        .collect();
    let drawn: Vec<DrawnObstacle> = obstacles
        .iter()
        .map(|o| DrawnObstacle {
            center: [o.center.x, o.center.y],
            radius: o.radius,
            band_radius: (scn.sensing_threshold + o.radius * o.radius).sqrt(),
        })
        .collect();
    let traps: Vec<([f64; 2], String)> = critical
        .iter()
        .filter(|p| p.kind == Kind::SpuriousMinimum)
        .map(|p| {
            (
                p.at,
                format!("spurious min ({:.3}, {:.3})", p.at[0], p.at[1]),
            )
        })
        .collect();
    let saddles: Vec<[f64; 2]> = critical
        .iter()
        .filter(|p| p.kind == Kind::Saddle)
        .map(|p| p.at)
        .collect();
    let title = format!("{}: outcome by start, k_a = {gain:.4}", scn.name);
    let subtitle = format!(
        "{} starts over W; {:.1} % converged; bound (6) {}",
        basin.len(),
        100.0 * summaries[focus].fraction,
        if gain > bound.required {
            "holds"
        } else {
            "fails"
        }
    );
    write_basin_svg(
        &out.join("basins.svg"),
        &BasinPlot {
            title: &title,
            subtitle: &subtitle,
            starts: &basin,
            obstacles: &drawn,
            goal: [goal.x, goal.y],
            traps: &traps,
            saddles: &saddles,
        },
    )?;
    Ok(())
}
