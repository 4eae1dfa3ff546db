//! The one error a config can be refused with, and the one `Checker` every section's
//! validation builds it with, so that each refusal names the file, the field and the value
//! in the same words.

use std::path::{Path, PathBuf};

use nalgebra::Point2;

/// Why a config file was refused.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("{}: cannot read: {source}", file.display())]
    Read {
        /// The config file.
        file: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// The file is not valid TOML for the schema (syntax, unknown key, wrong type, missing key).
    #[error("{}: {}", file.display(), message.trim_end())]
    Parse {
        /// The config file.
        file: PathBuf,
        /// toml's message, which names the line, column and key.
        message: String,
    },
    /// A field parsed but its value makes no sense.
    #[error("{}: field `{field}` = {value}: {reason}", file.display())]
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

/// Builds the refusals of one config file: every validator of every section uses it.
pub(crate) struct Checker<'a> {
    /// The config file the refusals name.
    pub(crate) file: &'a Path,
    /// Whether agent programs must be found now (not when replaying a recording, which
    /// starts no agent).
    pub(crate) find_programs: bool,
}

impl Checker<'_> {
    /// Refuses `field`, showing `value` as Rust writes it (strings quoted, lists bracketed).
    pub(crate) fn fail(
        &self,
        field: impl Into<String>,
        value: impl std::fmt::Debug,
        reason: impl Into<String>,
    ) -> ConfigError {
        self.fail_shown(field, format!("{value:?}"), reason)
    }

    /// Refuses `field`, showing `value` exactly as given (for values that are already a
    /// description, such as "2 hosts with world = true").
    pub(crate) fn fail_shown(
        &self,
        field: impl Into<String>,
        value: impl std::fmt::Display,
        reason: impl Into<String>,
    ) -> ConfigError {
        ConfigError::Invalid {
            file: self.file.to_path_buf(),
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    /// `value` if it is positive and finite.
    pub(crate) fn positive(&self, field: &str, value: f64) -> Result<f64, ConfigError> {
        if value.is_finite() && value > 0.0 {
            Ok(value)
        } else {
            Err(self.fail(field, value, "must be a positive finite number"))
        }
    }

    /// `value` if it is finite and not negative.
    pub(crate) fn non_negative(&self, field: &str, value: f64) -> Result<f64, ConfigError> {
        if value.is_finite() && value >= 0.0 {
            Ok(value)
        } else {
            Err(self.fail(field, value, "must be a finite number ≥ 0"))
        }
    }

    /// `value` as a point if both coordinates are finite.
    pub(crate) fn point(&self, field: &str, value: [f64; 2]) -> Result<Point2<f64>, ConfigError> {
        if value.iter().all(|v| v.is_finite()) {
            Ok(Point2::new(value[0], value[1]))
        } else {
            Err(self.fail(field, value, "both coordinates must be finite"))
        }
    }
}
