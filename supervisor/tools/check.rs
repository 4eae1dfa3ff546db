//! `supervisor check`: what a config describes, the paper's gain bound, and the certificate
//! (Laplacian over W, critical points, basins), before a run.

use swarm::analysis::certificate::{certify, Certificate};
use swarm::analysis::sweep::default_threads;
use swarm::config::model::agent::AgentProgram;
use swarm::config::model::{Scenario, Task};
use swarm::math::bounds::GainBound;
use swarm::run::report::NO_BOUND;

/// Starts simulated by `check` to estimate the basins of spurious minima.
pub const BASIN_STARTS: usize = 400;

/// Prints the scenario and bound (6) or (11) with m₁/m₂, configured vs required gain. A
/// number of the config is printed in its shortest round-trip form (`{:?}`: `1e-300`, not
/// `{}`'s 300-digit decimal).
pub fn print(scn: &Scenario) {
    let what = match &scn.task {
        Task::Navigation { obstacles, .. } => {
            format!("navigation, 1 robot, {} obstacles", obstacles.len())
        }
        Task::Formation { edges, .. } => {
            let directed = edges.iter().filter(|e| e.directed).count();
            format!(
                "{}, {} robots, {} edges{}",
                scn.kind.name(),
                scn.robots.len(),
                edges.len(),
                if directed > 0 {
                    format!(" ({directed} directed: the first robot hears the second)")
                } else {
                    String::new()
                }
            )
        }
    };
    println!("{}: {what}", scn.name);
    if !scn.description.is_empty() {
        println!("  {}", scn.description);
    }
    if let Some(r) = &scn.repulsive {
        println!("  r(β): k_r = {:?}, c = {:.6e}, d = {:?} (C² quintic join; the paper's quartic does not exist)", r.k_r(), r.c(), r.d());
    }
    println!(
        "  sensing: a robot senses another when β = ‖q_i − q_j‖² − 4r0² < {:?} (r0 = {:?}); it hears its communication neighbours at any range",
        scn.sensing_threshold,
        scn.robot_radius()
    );
    if let Some((a, b, dist)) = closest_starts(scn) {
        println!("  starts: closest robots {a} and {b}, {dist:.6} apart");
    }
    println!(
        "  dt = {:?}, at most {} ticks ({:?} s simulated)",
        scn.dt,
        scn.max_ticks,
        scn.max_ticks as f64 * scn.dt
    );
    if !scn.bound_applies() {
        println!("  {NO_BOUND}");
        print_agents(scn);
        print_placement(scn);
        print_recovery(scn);
        return;
    }
    let b = GainBound::of(scn);
    println!(
        "  bound {}: {} = {:.6} at β = {:.4}; required gain > {:.6}, configured {:?} ({}; margin {:.2}×)",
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
    print_agents(scn);
    print_placement(scn);
    print_recovery(scn);
}

/// The two robots closest at start, and their distance (none for a single robot).
fn closest_starts(scn: &Scenario) -> Option<(u32, u32, f64)> {
    let mut best: Option<(u32, u32, f64)> = None;
    for (j, b) in scn.robots.iter().enumerate() {
        for a in &scn.robots[..j] {
            let dist = (a.start - b.start).norm();
            if best.is_none_or(|(_, _, d)| dist < d) {
                best = Some((a.id, b.id, dist));
            }
        }
    }
    best
}

/// The robots that run a program of the config's instead of the built-in agent.
fn print_agents(scn: &Scenario) {
    for r in &scn.robots {
        if let AgentProgram::Command(user) = &r.agent {
            println!(
                "  robot {} runs {} {} (in {}){}",
                r.id,
                user.program.display(),
                user.args.join(" "),
                user.dir.display(),
                if scn.bound_applies() {
                    "; the bound above concerns the paper's law, not this program's"
                } else {
                    ""
                }
            );
        }
    }
}

/// Which robots run on which host, when the run is split.
fn print_placement(scn: &Scenario) {
    let Some(placement) = &scn.hosts else {
        return;
    };
    for (k, h) in placement.hosts.iter().enumerate() {
        let role = if k == placement.world {
            "world and supervisor, "
        } else {
            ""
        };
        let links = match &h.security {
            swarm::config::model::placement::Security::Tls(f) => {
                format!("TLS, mutual authentication against {}", f.ca.display())
            }
            swarm::config::model::placement::Security::Insecure => {
                "insecure: no authentication, no encryption".into()
            }
        };
        println!(
            "  host {} ({role}{}): robots {:?}, silent for {:?} s = failed; links {links}",
            h.name,
            h.endpoint,
            h.robots,
            h.silence_timeout.as_secs_f64()
        );
    }
}

/// The restart policy and the faults to inject, when there are any.
fn print_recovery(scn: &Scenario) {
    let policies = &scn.recovery.policies;
    let Some(first) = policies.first() else {
        return;
    };
    let uniform = policies.iter().all(|p| p == first);
    if first.mode != swarm::config::schema::recovery::RestartMode::Never || !uniform {
        println!(
            "  restart {}{}: at most {} per {:?} s window, backoff {:.0} ms ×{:?} up to {:.0} ms; hung after {} missed deadlines of {} ms",
            first.mode.name(),
            if uniform { "" } else { " (some robots differ)" },
            first.max_restarts,
            first.reset_after.as_secs_f64(),
            first.backoff.initial.as_secs_f64() * 1e3,
            first.backoff.factor,
            first.backoff.cap.as_secs_f64() * 1e3,
            scn.recovery.hang_ticks,
            scn.deadline.as_millis()
        );
    }
    if !scn.faults.is_empty() {
        let labels: Vec<String> = scn.faults.iter().map(|f| f.label(&scn.robots)).collect();
        println!("  faults to inject: {}", labels.join(", "));
    }
}

/// Computes and prints the certificate; returns it for callers that save it. A part of the
/// analysis left out for want of starts over W is said in its place.
pub fn print_certificate(scn: &Scenario) -> Certificate {
    eprintln!(
        "computing the certificate (Laplacian over W, critical points, {BASIN_STARTS} basin runs)…"
    );
    let cert = certify(scn, BASIN_STARTS, default_threads());
    let name = match scn.task {
        Task::Navigation { .. } => "Δφ",
        Task::Formation { .. } => "trace (10)",
    };
    match &cert.laplacian {
        Some(lap) => {
            println!(
                "  smallest {name} over W: {:.6e} at ({:.6}, {:.6}) — {}; the bound guarantees ≥ {:.6e}",
                lap.value,
                lap.at[0],
                lap.at[1],
                if lap.positive {
                    "positive"
                } else {
                    "NOT positive"
                },
                lap.guaranteed
            );
            println!("    searched {} points: {}", lap.samples, lap.resolution);
        }
        None => println!("  {name} over W: not analysed: {}", scarce_text(&cert)),
    }
    if cert.laplacian.is_some() && cert.scarce.is_some() {
        println!("  basins: not estimated: {}", scarce_text(&cert));
    }
    if !cert.critical_points.is_empty() {
        println!("  critical points in W:");
        println!(
            "    {:<17} {:>12} {:>12} {:>12} {:>12} {:>12}  basin",
            "type", "x", "y", "φ", "λ₁", "λ₂"
        );
        for p in &cert.critical_points {
            let basin = p
                .basin_fraction
                .map_or(String::new(), |f| format!("{:.1} % of starts", 100.0 * f));
            println!(
                "    {:<17} {:>12.6} {:>12.6} {:>12.5e} {:>12.5e} {:>12.5e}  {basin}",
                p.kind.name(),
                p.at[0],
                p.at[1],
                p.phi,
                p.eigenvalues[0],
                p.eigenvalues[1]
            );
        }
    }
    println!("  {}", cert.statement);
    cert
}

/// Why the sampling of W fell short ([`Certificate::scarce`]).
fn scarce_text(cert: &Certificate) -> &str {
    cert.scarce.as_ref().map_or("", |s| &s.why)
}
