//! What `supervisor sweep` leaves: `sweep.json` and `sweep.csv`, the table and the statement
//! it prints, and the multi-process replay of some starts that checks the in-process runs.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Result;
use nalgebra::Point2;
use serde::Serialize;
use swarm::analysis::critical::{CriticalPoint, Kind};
use swarm::analysis::sweep::{Class, GainSummary, SweepRun};
use swarm::config::load::parse;
use swarm::config::model::Scenario;
use swarm::math::bounds::GainBound;
use swarm::transport::namespace::Namespace;

use crate::sweep::{SweepOptions, TrapPoint};

/// `sweep.json`.
#[derive(Serialize)]
pub struct SweepReport<'a> {
    /// The scenario's name.
    pub config: String,
    /// Starts run at every gain.
    pub starts_per_gain: usize,
    /// Seed of the start sampler.
    pub seed: u64,
    /// Worker threads.
    pub threads: usize,
    /// Wall time of all the in-process runs.
    pub wall_time_s: f64,
    /// In-process runs per second of wall time.
    pub runs_per_second: f64,
    /// How the starts were sampled.
    pub how_starts_were_drawn: &'static str,
    /// The paper's bound on the gain for this scene.
    pub bound: GainBound,
    /// The gain at which critical points, basins, the basin map and the replay are given.
    pub focus_gain: f64,
    /// Ticks allowed per run: the config's max_ticks, scaled by configured/gain below the
    /// configured gain (time constants grow as 1/gain).
    pub max_ticks_rule: &'static str,
    /// Outcome counts and fraction converged per gain.
    pub gains: &'a [GainSummary],
    /// Where trapped runs came to rest, per gain.
    pub trap_points: Vec<TrapPoint>,
    /// Critical points of the field at the focus gain, with their basins.
    pub critical_points: Vec<CriticalPoint>,
    /// The multi-process replay, if one was asked for.
    pub replay: Option<Replay>,
    /// The verdict in words.
    pub statement: String,
}

/// The multi-process replay of some starts.
#[derive(Serialize)]
pub struct Replay {
    /// The gain replayed (the focus gain).
    pub gain: f64,
    /// Indices of the starts replayed.
    pub starts: Vec<usize>,
    /// Replays that matched their in-process run to the last bit.
    pub agree: usize,
    /// What each disagreeing replay did against its in-process run.
    pub disagree: Vec<String>,
}

/// Replays the first `processes` starts at the focus gain through the processes.
pub fn replay(
    opts: &SweepOptions,
    starts: &[Vec<Point2<f64>>],
    runs: &[SweepRun],
    focus: usize,
) -> Result<Replay> {
    let text = swarm::config::load::read(&opts.config)?;
    let raw = parse(&opts.config, &text)?;
    let gain = opts.gains[focus];
    let k = opts.processes.min(starts.len());
    let dir = opts.out.join("replay");
    std::fs::create_dir_all(&dir)?;
    let mut agree = 0;
    let mut disagree = Vec::new();
    for (s, start) in starts.iter().enumerate().take(k) {
        eprintln!(
            "  replaying start {s} through the processes ({}/{k})",
            s + 1
        );
        let wire: Vec<[f64; 2]> = start.iter().map(|p| [p.x, p.y]).collect();
        let config = dir.join(format!("start-{s}.toml"));
        std::fs::write(
            &config,
            toml::to_string(&raw.with_starts_and_gain(&wire, gain))?,
        )?;
        let replay_scn = Scenario::load(&config)?;
        let run_opts = crate::run::RunOptions {
            config: config.clone(),
            out: dir.join(format!("start-{s}")),
            namespace: match &opts.namespace {
                Some(base) => Namespace {
                    prefix: format!("{}r{s}_", base.prefix),
                    root: PathBuf::from(format!("{}-r{s}", base.root.display())),
                },
                None => Namespace::unique(),
            },
            record_observations: false,
            transport: swarm::transport::link::Transport::Iceoryx2,
            wait: swarm::transport::link::WaitMode::Event,
            measure: None,
            pin: false,
            realtime: None,
            agent_delays: Vec::new(),
            bad_agents: Vec::new(),
            record: true,
            live: None,
            pace: None,
            world_priority: None,
            stall: crate::run::world_stall::StallLimits::defaults(
                replay_scn.deadline,
                std::time::Duration::ZERO,
            ),
        };
        let report = crate::run::launch::run(&replay_scn, &run_opts)?;
        let expected = runs
            .iter()
            .find(|r| r.start == s && r.gain == gain)
            .expect("run of this start");
        let got_class = Class::of(&report.outcome);
        let got_final: Vec<[f64; 2]> = report.agents.iter().map(|a| a.final_position).collect();
        if got_class == expected.class
            && got_final == expected.final_positions
            && report.ticks == expected.ticks
        {
            agree += 1;
        } else {
            disagree.push(format!(
                "start {s}: processes {} after {} ticks at {got_final:?}, in-process {} after {} ticks at {:?}",
                got_class.name(),
                report.ticks,
                expected.class.name(),
                expected.ticks,
                expected.final_positions
            ));
        }
    }
    Ok(Replay {
        gain,
        starts: (0..k).collect(),
        agree,
        disagree,
    })
}

/// The sweep's verdict in words: what the bound requires and what the runs measured.
pub fn statement(bound: &GainBound, summaries: &[GainSummary], points: &[CriticalPoint]) -> String {
    let above: Vec<&GainSummary> = summaries
        .iter()
        .filter(|s| s.gain > bound.required)
        .collect();
    let worst_above = above
        .iter()
        .min_by(|a, b| a.fraction.total_cmp(&b.fraction));
    let spurious = points
        .iter()
        .filter(|p| p.kind == Kind::SpuriousMinimum)
        .count();
    let mut words = format!(
        "bound {} (the paper's sufficient condition for a positive Laplacian) requires gain > {:.6}.",
        bound.equation, bound.required
    );
    match worst_above {
        Some(s) if s.fraction < 1.0 => words.push_str(&format!(
            " Above it, the measured fraction converged is as low as {:.2} % (gain {:.4}, 95 % CI {:.2}–{:.2} %): the bound does not guarantee convergence.",
            100.0 * s.fraction,
            s.gain,
            100.0 * s.interval[0],
            100.0 * s.interval[1]
        )),
        Some(s) => words.push_str(&format!(
            " Every run above it converged (lowest gain above: {:.4}); this is a measurement over the sampled starts, not a proof.",
            s.gain
        )),
        None => words.push_str(" No swept gain is above it."),
    }
    if spurious > 0 {
        words.push_str(&format!(
            " At the focus gain {spurious} spurious minimum(s) exist in W."
        ));
    }
    let collided: usize = summaries.iter().map(|s| s.collision).sum();
    if collided > 0 {
        words.push_str(&format!(
            " {collided} runs collided; at high gains the dynamics are stiffer, and the config's dt may be too large for explicit Euler there."
        ));
    }
    words
}

/// `sweep.csv`: a row per run and robot.
pub fn write_csv(path: &Path, starts: &[Vec<Point2<f64>>], runs: &[SweepRun]) -> Result<()> {
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(
        out,
        "gain,start,robot,start_x,start_y,outcome,ticks,final_x,final_y"
    )?;
    for r in runs {
        for (i, (s, f)) in starts[r.start].iter().zip(&r.final_positions).enumerate() {
            writeln!(
                out,
                "{:?},{},{i},{:?},{:?},{},{},{:?},{:?}",
                r.gain,
                r.start,
                s.x,
                s.y,
                r.class.name(),
                r.ticks,
                f[0],
                f[1]
            )?;
        }
    }
    out.flush()?;
    Ok(())
}

/// Prints the table of gains, the spurious minima, the replay and the statement.
pub fn print_table(report: &SweepReport) {
    println!();
    println!(
        "{}: {} starts per gain, seed {}, {:.2} s ({:.0} runs/s)",
        report.config,
        report.starts_per_gain,
        report.seed,
        report.wall_time_s,
        report.runs_per_second
    );
    println!(
        "  {:>12} {:>10} {:>17} {:>9} {:>9} {:>9}",
        "gain", "converged", "95 % CI", "trapped", "collided", "timeout"
    );
    for g in report.gains {
        let marker = if g.gain > report.bound.required {
            " "
        } else {
            "*"
        };
        println!(
            "  {:>11.5}{marker} {:>9.1}% {:>7.1}–{:>5.1} % {:>9} {:>9} {:>9}",
            g.gain,
            100.0 * g.fraction,
            100.0 * g.interval[0],
            100.0 * g.interval[1],
            g.trapped,
            g.collision,
            g.timeout
        );
    }
    println!("  * at or below the bound {:.6}", report.bound.required);
    for p in report
        .critical_points
        .iter()
        .filter(|p| p.kind == Kind::SpuriousMinimum)
    {
        println!(
            "  spurious minimum at ({:.6}, {:.6}), eigenvalues {:.4e}, {:.4e}; basin {:.1} % of starts at gain {}",
            p.at[0],
            p.at[1],
            p.eigenvalues[0],
            p.eigenvalues[1],
            100.0 * p.basin_fraction.unwrap_or(0.0),
            report.focus_gain
        );
    }
    if let Some(r) = &report.replay {
        println!(
            "  multi-process replay at gain {}: {}/{} starts agree to the last bit",
            r.gain,
            r.agree,
            r.starts.len()
        );
        for d in &r.disagree {
            println!("    DISAGREE {d}");
        }
    }
    println!("  {}", report.statement);
}
