//! `supervisor bench --agent python`: the paper's law as a Python agent
//! (`python/examples/formation.py`) beside the built-in Rust agent, at 1 and 16 agents, on
//! the one transport both speak with shared memory (`iceoryx2-events`), in the same run.

use std::path::Path;

use anyhow::{bail, Result};
use swarm::config::model::Scenario;
use swarm::transport::link::WaitMode;

use crate::bench::case::{case, derived};
use crate::bench::hosts::BenchTransport;
use crate::bench::workload::workload;
use crate::bench::{BenchOptions, BenchRow, Machine};

/// The agent counts of the Python rows.
pub const PYTHON_AGENTS: [usize; 2] = [1, 16];

/// Adds a built-in and a Python row at each of [`PYTHON_AGENTS`] (the built-in one only if
/// the run has none for that case yet), when `opts.python` is set.
pub fn cases(opts: &BenchOptions, machine: &Machine, rows: &mut Vec<BenchRow>) -> Result<()> {
    let Some(dir) = &opts.python else {
        return Ok(());
    };
    let (python, script) = programs(dir)?;
    let transport = BenchTransport::Iceoryx2Events;
    for n in PYTHON_AGENTS {
        let configs = opts.out.join("configs");
        let rust = configs.join(format!("ring-{n}-events.toml"));
        std::fs::write(&rust, workload(n, opts.ticks))?;
        let agent = format!(
            "[agent]\ncommand = [{:?}, {:?}]\ntransports = [\"iceoryx2-events\", \"uds\"]\n",
            python.display().to_string(),
            script.display().to_string()
        );
        let py = configs.join(format!("ring-{n}-python.toml"));
        std::fs::write(&py, workload(n, opts.ticks) + &agent)?;
        let has_rust_row = rows.iter().any(|r| {
            r.transport == transport
                && r.wait == WaitMode::Event
                && r.agents == n
                && r.rate_hz == 0.0
                && r.payload_entries == 0
        });
        for (config, label) in [(&rust, "built-in"), (&py, "python")] {
            if label == "built-in" && has_rust_row {
                continue;
            }
            eprintln!(
                "  iceoryx2-events-event, {label} agents, {n} agents, {} ticks…",
                opts.ticks
            );
            let scn = Scenario::load(config)?;
            let namespace = derived(opts, rows.len());
            let mut row = case(
                &scn,
                config,
                n,
                (transport, WaitMode::Event, None, false),
                namespace,
                opts,
                machine,
            )?;
            row.agent = if label == "python" {
                "python"
            } else {
                "built-in"
            };
            rows.push(row);
        }
    }
    Ok(())
}

/// The venv's Python and the formation script under `dir` (the repository's `python/`).
fn programs(dir: &Path) -> Result<(std::path::PathBuf, std::path::PathBuf)> {
    let dir = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf());
    let python = dir.join(".venv/bin/python");
    let script = dir.join("examples/formation.py");
    if !python.exists() || !script.exists() {
        bail!(
            "--agent python needs {} and {} (from the repository root: python3 -m venv python/.venv && python/.venv/bin/pip install ./python; or give --python-dir)",
            python.display(),
            script.display()
        );
    }
    Ok((python, script))
}
