//! `supervisor sweep --impairment NAME=a:b:n`: the robustness study. The config's scene from
//! its configured start, at each value of one impairment (`[impairments]` of the config with
//! that field replaced), with `--starts` seeds of the impairments' draws each (1, 2, …): the
//! measured fraction that converges and the final error against the impairment's value.

use std::path::Path;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use serde::Serialize;
use swarm::analysis::sweep::{self, Class, GainSummary, SweepRun};
use swarm::config::model::world::{ImpairmentParameter, Impairments, DEFAULT_SEED};
use swarm::config::model::Scenario;
use swarm::plot::sweep::{write_fraction_svg, FractionPlot, GainPoint};
use swarm::run::report::write_json;

/// Parses `NAME=a:b:n` (n values from a to b, evenly spaced; a ≥ 0) with NAME one of
/// `noise` (position_noise_std), `dropout` and `command-loss`.
pub fn parse(text: &str) -> Result<(ImpairmentParameter, Vec<f64>)> {
    let Some((name, range)) = text.split_once('=') else {
        bail!("--impairment {text:?}: expected NAME=a:b:n, e.g. dropout=0:0.5:6");
    };
    let parameter = match name {
        "noise" => ImpairmentParameter::NoiseStd,
        "dropout" => ImpairmentParameter::Dropout,
        "command-loss" => ImpairmentParameter::CommandLoss,
        _ => bail!("--impairment {text:?}: NAME must be noise, dropout or command-loss"),
    };
    let parts: Vec<&str> = range.split(':').collect();
    let [a, b, n] = parts.as_slice() else {
        bail!("--impairment {text:?}: expected NAME=a:b:n, e.g. dropout=0:0.5:6");
    };
    let (a, b): (f64, f64) = (
        a.parse().context("--impairment start")?,
        b.parse().context("--impairment end")?,
    );
    let n: usize = n.parse().context("--impairment count")?;
    let probability = parameter != ImpairmentParameter::NoiseStd;
    if !(a.is_finite() && b.is_finite() && a >= 0.0 && b >= a && n >= 1) || (probability && b > 1.0)
    {
        bail!("--impairment {text:?}: need 0 ≤ a ≤ b (≤ 1 for a probability) and n ≥ 1");
    }
    let at = |k: usize| {
        if n == 1 {
            a
        } else {
            a + (b - a) * k as f64 / (n - 1) as f64
        }
    };
    Ok((parameter, (0..n).map(at).collect()))
}

fn name(p: ImpairmentParameter) -> &'static str {
    match p {
        ImpairmentParameter::NoiseStd => "position_noise_std",
        ImpairmentParameter::Dropout => "dropout",
        ImpairmentParameter::CommandLoss => "command_loss",
    }
}

/// One value of the study.
#[derive(Serialize)]
struct ValueSummary<'a> {
    /// Converged fraction and the other classes (its `gain` is the impairment's value).
    #[serde(flatten)]
    runs: &'a GainSummary,
    /// Median of the runs' final errors.
    median_final_error: f64,
    /// Largest of the runs' final errors.
    max_final_error: f64,
}

/// `sweep.json` of an impairment study.
#[derive(Serialize)]
struct StudyReport<'a> {
    config: String,
    impairment: &'static str,
    seeds_per_value: usize,
    max_ticks: u64,
    wall_time_s: f64,
    values: Vec<ValueSummary<'a>>,
}

/// Runs the study: `seeds` runs at each of `values` of `parameter`, into `out`.
pub fn sweep(
    scn: &Scenario,
    parameter: ImpairmentParameter,
    values: &[f64],
    seeds: usize,
    threads: usize,
    out: &Path,
) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("create {}", out.display()))?;
    let base = scn.impairments.unwrap_or(Impairments::none(DEFAULT_SEED));
    eprintln!(
        "sweep: {} = {values:?}, {seeds} seeds each: {} runs on {threads} threads",
        name(parameter),
        seeds * values.len()
    );
    let scenes: Vec<Scenario> = values
        .iter()
        .map(|&v| {
            let mut s = scn.clone();
            s.impairments = Some(base.with(parameter, v));
            s
        })
        .collect();
    let prepare = |scene: &Scenario, k: usize| {
        let mut s = scene.clone();
        s.impairments = s.impairments.map(|i| Impairments {
            seed: k as u64 + 1,
            ..i
        });
        s
    };
    let started = Instant::now();
    let runs = sweep::run_scenes(&scenes, values, seeds, &prepare, threads, &|_, _| {});
    let wall = started.elapsed().as_secs_f64();
    let summaries = sweep::summarise(&runs, values);
    let report = StudyReport {
        config: scn.name.clone(),
        impairment: name(parameter),
        seeds_per_value: seeds,
        max_ticks: scn.max_ticks,
        wall_time_s: wall,
        values: summaries
            .iter()
            .map(|s| {
                let mut errors: Vec<f64> = runs
                    .iter()
                    .filter(|r| r.gain == s.gain)
                    .map(|r| r.final_error)
                    .collect();
                errors.sort_by(f64::total_cmp);
                ValueSummary {
                    runs: s,
                    median_final_error: errors.get(errors.len() / 2).copied().unwrap_or(f64::NAN),
                    max_final_error: errors.last().copied().unwrap_or(f64::NAN),
                }
            })
            .collect(),
    };
    write_json(&out.join("sweep.json"), &report)?;
    write_csv(&out.join("sweep.csv"), parameter, &runs)?;
    let points: Vec<GainPoint> = report
        .values
        .iter()
        .map(|v| GainPoint {
            gain: v.runs.gain,
            fraction: v.runs.fraction,
            low: v.runs.interval[0],
            high: v.runs.interval[1],
            runs: v.runs.runs,
        })
        .collect();
    let title = format!(
        "{}: fraction converged against {}",
        scn.name,
        name(parameter)
    );
    let subtitle = format!(
        "from the configured start, {seeds} seeds of [impairments] per value, at most {} ticks, 95 % Wilson intervals",
        scn.max_ticks
    );
    write_fraction_svg(
        &out.join("fraction.svg"),
        &FractionPlot {
            title: &title,
            subtitle: &subtitle,
            gain_label: name(parameter),
            points: &points,
            bound: f64::NAN,
            bound_label: "",
            log_x: false,
        },
    )?;
    println!("\n{}: {} seeds per value, {wall:.2} s", scn.name, seeds);
    println!(
        "  {:>12} {:>10} {:>9} {:>9} {:>14} {:>14}",
        name(parameter),
        "converged",
        "trapped",
        "timeout",
        "median error",
        "max error"
    );
    for v in &report.values {
        println!(
            "  {:>12.4e} {:>10} {:>9} {:>9} {:>14.3e} {:>14.3e}",
            v.runs.gain,
            format!(
                "{}/{}",
                (v.runs.fraction * v.runs.runs as f64).round(),
                v.runs.runs
            ),
            v.runs.trapped,
            v.runs.timeout,
            v.median_final_error,
            v.max_final_error
        );
    }
    println!(
        "  results: {}/sweep.json, sweep.csv, fraction.svg",
        out.display()
    );
    Ok(())
}

fn write_csv(path: &Path, parameter: ImpairmentParameter, runs: &[SweepRun]) -> Result<()> {
    let mut text = format!("{},seed,outcome,ticks,final_error\n", name(parameter));
    for r in runs {
        let class: Class = r.class;
        text.push_str(&format!(
            "{:?},{},{},{},{:?}\n",
            r.gain,
            r.start + 1,
            class.name(),
            r.ticks,
            r.final_error
        ));
    }
    std::fs::write(path, text).with_context(|| format!("write {}", path.display()))
}
