//! `supervisor check`: what a config describes and the paper's gain bound, before a run.

use swarm::bounds::GainBound;
use swarm::scenario::{Scenario, Task};

/// Prints the scenario and bound (6) or (11) with m₁/m₂, configured vs required gain.
pub fn print(scn: &Scenario) {
    let what = match &scn.task {
        Task::Navigation { obstacles, .. } => {
            format!("navigation, 1 robot, {} obstacles", obstacles.len())
        }
        Task::Formation { edges, .. } => format!(
            "formation, {} robots, {} edges",
            scn.robots.len(),
            edges.len()
        ),
    };
    println!("{}: {what}", scn.name);
    if !scn.description.is_empty() {
        println!("  {}", scn.description);
    }
    let r = &scn.repulsive;
    println!(
        "  r(β): k_r = {}, c = {}, d = {} (quintic join; the paper's quartic does not exist)",
        r.k_r(),
        r.c(),
        r.d()
    );
    println!(
        "  dt = {}, at most {} ticks ({} s simulated)",
        scn.dt,
        scn.max_ticks,
        scn.max_ticks as f64 * scn.dt
    );
    let b = GainBound::of(scn);
    println!(
        "  bound {}: {} = {:.6} at β = {:.4}; required gain > {:.6}, configured {} ({}; margin {:.2}×)",
        b.equation,
        b.m_name,
        b.m.value,
        b.m.argmax,
        b.required,
        b.configured,
        if b.holds { "holds" } else { "does not hold" },
        b.margin()
    );
    println!("  this is the paper's sufficient condition for a positive Laplacian: it excludes local maxima, not traps");
}
