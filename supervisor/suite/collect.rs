//! `supervisor test`'s scenarios: the configs among the files and folders given, each
//! parsed (no `[expect]`: skipped), validated (refused: a bad config; the repository's
//! Python venv missing: skipped, with the set-up command) and given its run directory.

use std::path::{Path, PathBuf};

use swarm::config::error::ConfigError;
use swarm::config::model::agent::PYTHON_SETUP;
use swarm::config::model::Scenario;

/// A config found among the paths, and what becomes of it.
pub enum Found {
    /// It has an `[expect]`: run it into `dir`.
    Scenario {
        /// The config file.
        path: PathBuf,
        /// Its stem, made unique among the scenarios.
        name: String,
        /// Its run directory (with `--repeat`, the runs' parent).
        dir: PathBuf,
        /// The validated config.
        scn: Box<Scenario>,
    },
    /// Not run: no `[expect]` (not a scenario), or its agents need a set-up not made.
    Skipped {
        /// The config file.
        path: PathBuf,
        /// What it needs before it can run, or `None` for a config without `[expect]`.
        needs: Option<String>,
    },
    /// It could not be read, parsed or validated.
    Bad {
        /// The config file.
        path: PathBuf,
        /// Why, naming the file (and the field).
        error: String,
    },
}

/// The configs among `paths` (a folder: its `*.toml` files, sorted), each given its run
/// directory under `root`; a path that does not exist is an error.
pub fn collect(paths: &[PathBuf], root: &Path, repeat: u32) -> Result<Vec<Found>, String> {
    if repeat == 0 {
        return Err("--repeat must be at least 1".into());
    }
    let mut files = Vec::new();
    for path in paths {
        if path.is_dir() {
            let entries =
                std::fs::read_dir(path).map_err(|e| format!("{}: {e}", path.display()))?;
            let mut tomls: Vec<PathBuf> = entries
                .flatten()
                .map(|e| e.path())
                .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "toml"))
                .collect();
            tomls.sort();
            files.extend(tomls);
        } else if path.exists() {
            files.push(path.clone());
        } else {
            return Err(format!("{}: no such file or folder", path.display()));
        }
    }
    let mut names: Vec<String> = Vec::new();
    let mut found = Vec::new();
    for path in files {
        let loaded = swarm::config::load::read(&path)
            .and_then(|text| swarm::config::load::parse(&path, &text))
            .map_err(|e| e.to_string());
        let item = match loaded {
            Err(error) => Found::Bad { path, error },
            Ok(cfg) if cfg.expect.is_none() => Found::Skipped { path, needs: None },
            Ok(_) => match Scenario::load(&path) {
                Err(ConfigError::NotSetUp { program, .. }) => Found::Skipped {
                    needs: Some(format!(
                        "needs the Python set-up ({} is missing): {PYTHON_SETUP}",
                        program.display()
                    )),
                    path,
                },
                Err(e) => Found::Bad {
                    path,
                    error: e.to_string(),
                },
                Ok(scn) => {
                    // Two configs of the same stem (from two folders) get two directories.
                    let mut name = scn.name.clone();
                    let mut k = 2;
                    while names.contains(&name) {
                        name = format!("{}-{k}", scn.name);
                        k += 1;
                    }
                    names.push(name.clone());
                    Found::Scenario {
                        dir: root.join(&name),
                        path,
                        name,
                        scn: Box::new(scn),
                    }
                }
            },
        };
        found.push(item);
    }
    Ok(found)
}
