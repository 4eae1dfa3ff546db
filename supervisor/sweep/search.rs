//! `supervisor sweep`: many in-process runs over starts drawn from W and a range of gains;
//! the measured fraction that converges, the traps, and pictures. `--processes K` replays K
//! of the starts through the real multi-process runtime and checks they agree. Here the
//! gains, the runs and the traps; what they leave is written by [`crate::sweep::output`] and
//! [`crate::sweep::plots`].

use std::io::{IsTerminal, Write};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use swarm::analysis::critical::{self, CriticalPoint};
use swarm::analysis::field::NavigationField;
use swarm::analysis::sweep::{self, navigation_region, SweepRun};
use swarm::config::model::Scenario;
use swarm::math::bounds::GainBound;
use swarm::run::report::write_json;

use crate::sweep::output::{self, SweepReport};
use crate::sweep::plots;
use crate::sweep::{SweepOptions, TrapPoint};

/// Parses `a:b:n` (n values from a to b); geometric when `log` is set.
pub fn parse_gains(text: &str, log: bool) -> Result<Vec<f64>> {
    let parts: Vec<&str> = text.split(':').collect();
    let [a, b, n] = parts.as_slice() else {
        bail!("--gains {text:?}: expected a:b:n, e.g. 0.01:1:9");
    };
    let (a, b): (f64, f64) = (
        a.parse().context("--gains start")?,
        b.parse().context("--gains end")?,
    );
    let n: usize = n.parse().context("--gains count")?;
    if !(a.is_finite() && b.is_finite() && a > 0.0 && b >= a && n >= 1) {
        bail!("--gains {text:?}: need 0 < a ≤ b and n ≥ 1");
    }
    Ok((0..n)
        .map(|k| {
            let t = if n == 1 {
                0.0
            } else {
                k as f64 / (n - 1) as f64
            };
            if log {
                a * (b / a).powf(t)
            } else {
                a + (b - a) * t
            }
        })
        .collect())
}

/// Nine geometric gains spanning the bound and the configured gain, a factor 4 beyond each,
/// plus the configured gain itself.
pub fn default_gains(scn: &Scenario) -> Vec<f64> {
    let b = GainBound::of(scn);
    let lo = b.required.min(b.configured) / 4.0;
    let hi = b.required.max(b.configured) * 4.0;
    let mut gains: Vec<f64> = (0..9)
        .map(|k| lo * (hi / lo).powf(k as f64 / 8.0))
        .collect();
    gains.push(b.configured);
    gains.sort_by(f64::total_cmp);
    gains.dedup_by(|a, b| (*a / *b - 1.0).abs() < 1e-9);
    gains
}

/// Runs the sweep, writes its files, prints the table; returns false if the replay disagreed.
pub fn sweep(scn: &Scenario, opts: &SweepOptions) -> Result<bool> {
    std::fs::create_dir_all(&opts.out).with_context(|| format!("create {}", opts.out.display()))?;
    let starts = sweep::draw_starts(scn, opts.starts, opts.seed).map_err(anyhow::Error::msg)?;
    let total = starts.len() * opts.gains.len();
    eprintln!(
        "sweep: {} starts × {} gains = {total} runs on {} threads",
        starts.len(),
        opts.gains.len(),
        opts.threads
    );
    let started = Instant::now();
    let last_print = Mutex::new(Instant::now());
    let terminal = std::io::stderr().is_terminal();
    let progress = |done: usize, total: usize| {
        let mut last = last_print.lock().expect("progress lock");
        if last.elapsed() >= Duration::from_secs(1) || done == total {
            *last = Instant::now();
            let rate = done as f64 / started.elapsed().as_secs_f64();
            let line = format!(
                "  {done}/{total} runs ({:.0} %), {rate:.0} runs/s",
                100.0 * done as f64 / total as f64
            );
            if terminal {
                eprint!("\r{line}\x1b[K");
            } else {
                eprintln!("{line}");
            }
            let _ = std::io::stderr().flush();
        }
    };
    let runs = sweep::run(scn, &starts, &opts.gains, opts.threads, &progress);
    eprintln!();
    let wall = started.elapsed();
    let summaries = sweep::summarise(&runs, &opts.gains);
    let bound = GainBound::of(scn);
    let focus = closest(&opts.gains, bound.configured);
    let (critical_points, trap_points) = traps(scn, &runs, &opts.gains, opts.gains[focus]);
    let replay = if opts.processes > 0 {
        Some(output::replay(opts, &starts, &runs, focus)?)
    } else {
        None
    };
    let statement = output::statement(&bound, &summaries, &critical_points);
    output::write_csv(&opts.out.join("sweep.csv"), &starts, &runs)?;
    plots::write(
        scn,
        &opts.out,
        &bound,
        &summaries,
        &starts,
        &runs,
        focus,
        &critical_points,
    )?;
    let report = SweepReport {
        config: scn.name.clone(),
        starts_per_gain: starts.len(),
        seed: opts.seed,
        threads: opts.threads,
        wall_time_s: wall.as_secs_f64(),
        runs_per_second: total as f64 / wall.as_secs_f64(),
        how_starts_were_drawn: how_drawn(scn),
        bound,
        focus_gain: opts.gains[focus],
        max_ticks_rule: "run.max_ticks × max(1, configured gain / gain)",
        gains: &summaries,
        trap_points,
        critical_points,
        replay,
        statement,
    };
    write_json(&opts.out.join("sweep.json"), &report)?;
    output::print_table(&report);
    println!(
        "  results: {}/sweep.json, sweep.csv, fraction.svg{}",
        opts.out.display(),
        if scn.obstacles().is_empty() {
            ""
        } else {
            ", basins.svg"
        }
    );
    Ok(report.replay.as_ref().is_none_or(|r| r.disagree.is_empty()))
}

fn how_drawn(scn: &Scenario) -> &'static str {
    if scn.obstacles().is_empty() && scn.robots.len() > 1 {
        "formation: every robot uniform in a box around the configured starts and targets (padded 25 %), kept when no bodies overlap and φ̃ < φ̃(configured start); the same starts for every gain"
    } else {
        "single robot: uniform over W = {free space, φ < φ(configured start)} at the configured gain; the same starts for every gain"
    }
}

/// Index of the gain closest to `target` (on a log scale).
fn closest(gains: &[f64], target: f64) -> usize {
    (0..gains.len())
        .min_by(|&a, &b| {
            (gains[a] / target)
                .ln()
                .abs()
                .total_cmp(&(gains[b] / target).ln().abs())
        })
        .unwrap_or(0)
}

/// Critical points at the focus gain (single robot) with their basins there, and trap
/// clusters at every gain.
fn traps(
    scn: &Scenario,
    runs: &[SweepRun],
    gains: &[f64],
    focus: f64,
) -> (Vec<CriticalPoint>, Vec<TrapPoint>) {
    let Some(field) = NavigationField::of(scn) else {
        return (Vec::new(), Vec::new());
    };
    let field = field.with_gain(focus);
    let region = navigation_region(&scn.with_gain(focus), &field);
    let mut points = critical::find(
        &field,
        &region,
        &critical::ring_seeds(&field.obstacles, scn.paper_repulsive().d()),
    );
    let same = 1e-3 * region.radius;
    let configured = focus;
    let mut traps = Vec::new();
    for &gain in gains {
        let at: Vec<SweepRun> = runs.iter().filter(|r| r.gain == gain).cloned().collect();
        for (p, count) in sweep::trap_points(&at, same) {
            let kind = (gain == configured)
                .then(|| {
                    points
                        .iter()
                        .find(|c| {
                            ((c.at[0] - p[0]).powi(2) + (c.at[1] - p[1]).powi(2)).sqrt() < same
                        })
                        .map(|c| c.kind)
                })
                .flatten();
            traps.push(TrapPoint {
                gain,
                at: p,
                runs: count,
                kind,
            });
        }
    }
    let at_configured: Vec<&SweepRun> = runs.iter().filter(|r| r.gain == configured).collect();
    if !at_configured.is_empty() {
        sweep::assign_basins(&mut points, &at_configured, same);
    }
    (points, traps)
}
