//! The supervisor's part in a run split over machines (`[hosts]`): it starts the local
//! bridge beside the world, which starts the other hosts' agents through their `bridge
//! serve` daemons.

use std::path::Path;

use anyhow::Result;
use swarm::config::model::Scenario;

use crate::run::RunOptions;
use swarm::ops::children::{sibling_binary, RunChild};

/// Starts `bridge world` in the run's namespace when the config places robots on other
/// hosts; does nothing for a one-machine run.
pub fn spawn(
    scn: &Scenario,
    opts: &RunOptions,
    logs: &Path,
    children: &mut Vec<RunChild>,
) -> Result<()> {
    if scn.hosts.is_none() {
        return Ok(());
    }
    let config = std::fs::canonicalize(&opts.config).unwrap_or_else(|_| opts.config.clone());
    let mut args = vec![
        "world".to_string(),
        "--config".into(),
        config.display().to_string(),
        "--out".into(),
        opts.out.display().to_string(),
    ];
    args.extend(opts.namespace.to_args());
    children.push(RunChild::spawn(
        "bridge".into(),
        &sibling_binary("bridge")?,
        &args,
        logs.join("bridge.log"),
        None,
    )?);
    Ok(())
}
