//! A validated run: what a config means once every field has been checked.
//!
//! Loading goes file → [`crate::config::ConfigFile`] (strict parse) → [`Scenario`] (meaning).
//! Each refusal names the file, the field and the value, so a user can fix it in one go.

use std::fmt;
use std::path::{Path, PathBuf};
use std::time::Duration;

use nalgebra::{Point2, Vector2};

use crate::config::{ConfigFile, CONFIG_VERSION};
use crate::potential::Repulsive;
use crate::validate;

/// Why a config file was refused.
#[derive(Debug)]
pub enum ConfigError {
    /// The file could not be read.
    Read {
        /// The config file.
        file: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// The file is not valid TOML for the schema (syntax, unknown key, wrong type, missing key).
    Parse {
        /// The config file.
        file: PathBuf,
        /// toml's message, which names the line, column and key.
        message: String,
    },
    /// A field parsed but its value makes no sense.
    Invalid {
        /// The config file.
        file: PathBuf,
        /// Dotted path of the field, e.g. `formation.robots[2].start`.
        field: String,
        /// The offending value as written.
        value: String,
        /// What is wrong with it.
        reason: String,
    },
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Read { file, source } => write!(f, "{}: cannot read: {source}", file.display()),
            Self::Parse { file, message } => {
                write!(f, "{}: {}", file.display(), message.trim_end())
            }
            Self::Invalid {
                file,
                field,
                value,
                reason,
            } => write!(f, "{}: field `{field}` = {value}: {reason}", file.display()),
        }
    }
}

impl std::error::Error for ConfigError {}

/// Parses config text strictly (shape, types, version), without checking meaning.
pub fn parse(path: &Path, text: &str) -> Result<ConfigFile, ConfigError> {
    let file: ConfigFile = toml::from_str(text).map_err(|e| ConfigError::Parse {
        file: path.to_path_buf(),
        message: e.to_string(),
    })?;
    if file.version != CONFIG_VERSION {
        return Err(ConfigError::Invalid {
            file: path.to_path_buf(),
            field: "version".into(),
            value: file.version.to_string(),
            reason: format!("this build reads version {CONFIG_VERSION}"),
        });
    }
    Ok(file)
}

/// A circular obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obstacle {
    /// Centre q_o.
    pub center: Point2<f64>,
    /// Radius r_o.
    pub radius: f64,
}

/// One robot of the run.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// Id as written in the config (1 for the navigation robot).
    pub id: u32,
    /// Start position.
    pub start: Point2<f64>,
    /// Attractive gain: k_a for navigation, k_i for formation.
    pub gain: f64,
}

/// A formation edge between robot indices `i < j` (indices into [`Scenario::robots`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    /// Index of the first robot.
    pub i: usize,
    /// Index of the second robot.
    pub j: usize,
    /// Desired `q_i − q_j`.
    pub offset: Vector2<f64>,
}

/// What the robots are asked to do.
#[derive(Debug, Clone, PartialEq)]
pub enum Task {
    /// One robot to a goal among obstacles (Sec. V).
    Navigation {
        /// The goal q*.
        goal: Point2<f64>,
        /// The obstacles.
        obstacles: Vec<Obstacle>,
    },
    /// N robots to a formation under law (8) (Sec. VI).
    Formation {
        /// Body radius r0 of every robot.
        robot_radius: f64,
        /// The communication graph (undirected, connected).
        edges: Vec<Edge>,
        /// A position per robot realising every offset, centroid at the origin.
        shape: Vec<Vector2<f64>>,
    },
}

/// When a run counts as converged or trapped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Goal distance or largest formation error that counts as reached.
    pub tolerance: f64,
    /// Speed below which a robot counts as still.
    pub speed: f64,
    /// Simulated seconds the condition must hold.
    pub hold_time: f64,
}

/// A validated run.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The config file's stem, e.g. `paper-fig1-trapped`.
    pub name: String,
    /// The config's description line.
    pub description: String,
    /// Euler step.
    pub dt: f64,
    /// Tick limit.
    pub max_ticks: u64,
    /// Lockstep deadline per tick.
    pub deadline: Duration,
    /// Saturation speed (infinite when unlimited).
    pub speed_limit: f64,
    /// r(β).
    pub repulsive: Repulsive,
    /// Verdict tolerances.
    pub tolerances: Tolerances,
    /// The robots, in config order; their index is the world's order everywhere.
    pub robots: Vec<Robot>,
    /// Navigation or formation.
    pub task: Task,
    /// Restart policies and the hang threshold.
    pub recovery: crate::recovery::Recovery,
    /// Faults to inject, by tick.
    pub faults: Vec<crate::recovery::Fault>,
    /// Which robots run on which machine; `None` for one machine (see [`crate::hosts`]).
    pub hosts: Option<crate::hosts::Placement>,
}

impl Scenario {
    /// Reads, parses and validates a config file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            file: path.to_path_buf(),
            source,
        })?;
        Self::from_toml(path, &text)
    }

    /// Reads and parses a config file, lets `edit` change it (command-line overrides),
    /// then validates it.
    pub fn load_edited(
        path: &Path,
        edit: impl FnOnce(&mut ConfigFile),
    ) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            file: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_edited(path, &text, edit)
    }

    /// Parses and validates config text; `path` names the source in errors and gives the name.
    pub fn from_toml(path: &Path, text: &str) -> Result<Self, ConfigError> {
        Self::from_toml_edited(path, text, |_| {})
    }

    fn from_toml_edited(
        path: &Path,
        text: &str,
        edit: impl FnOnce(&mut ConfigFile),
    ) -> Result<Self, ConfigError> {
        let mut file = parse(path, text)?;
        edit(&mut file);
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "run".into());
        validate::scenario(path, name, file)
    }

    /// The index of the robot with config id `id`.
    pub fn index_of(&self, id: u32) -> Option<usize> {
        self.robots.iter().position(|r| r.id == id)
    }

    /// Start positions in robot order.
    pub fn starts(&self) -> Vec<Point2<f64>> {
        self.robots.iter().map(|r| r.start).collect()
    }

    /// Number of ticks the verdict condition must hold (at least one).
    pub fn hold_ticks(&self) -> u64 {
        ((self.tolerances.hold_time / self.dt).ceil() as u64).max(1)
    }

    /// The formation's target positions: start centroid plus shape (exact for equal gains).
    pub fn formation_targets(&self) -> Option<Vec<Point2<f64>>> {
        let Task::Formation { shape, .. } = &self.task else {
            return None;
        };
        let n = self.robots.len() as f64;
        let centroid = self
            .robots
            .iter()
            .fold(Vector2::zeros(), |acc, r| acc + r.start.coords)
            / n;
        Some(shape.iter().map(|s| Point2::from(centroid + s)).collect())
    }

    /// The same run from other start positions (robot order).
    pub fn with_starts(&self, starts: &[Point2<f64>]) -> Self {
        let mut out = self.clone();
        for (robot, start) in out.robots.iter_mut().zip(starts) {
            robot.start = *start;
        }
        out
    }

    /// The same run with every robot's attractive gain set to `gain`.
    pub fn with_gain(&self, gain: f64) -> Self {
        let mut out = self.clone();
        for robot in &mut out.robots {
            robot.gain = gain;
        }
        out
    }

    /// Body radius of a robot (0 for the navigation point robot).
    pub fn robot_radius(&self) -> f64 {
        match &self.task {
            Task::Navigation { .. } => 0.0,
            Task::Formation { robot_radius, .. } => *robot_radius,
        }
    }

    /// The obstacles (empty for formations).
    pub fn obstacles(&self) -> &[Obstacle] {
        match &self.task {
            Task::Navigation { obstacles, .. } => obstacles,
            Task::Formation { .. } => &[],
        }
    }
}
