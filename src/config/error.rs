//! The one error a config can be refused with, and the one `Checker` every section's
//! validation builds it with, so that each refusal names the file, the field and the value
//! in the same words.

use std::path::{Path, PathBuf};

use nalgebra::Point2;

use crate::config::model::agent::PYTHON_SETUP;

/// Why a config file was refused.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read: missing, unreadable, not a regular file, or larger than
    /// [`crate::config::bounded_read::CONFIG_CAP`].
    #[error("{}: cannot read: {source}", file.display())]
    Read {
        /// The config file.
        file: PathBuf,
        /// Why.
        source: crate::config::bounded_read::ReadError,
    },
    /// The file is not valid TOML for the schema (syntax, unknown key, wrong type, missing key).
    #[error("{}: {}", file.display(), cut_long_words(message.trim_end()))]
    Parse {
        /// The config file.
        file: PathBuf,
        /// toml's message, which names the line, column and key.
        message: String,
    },
    /// A field parsed but its value makes no sense.
    #[error("{}: field `{field}` = {}: {}", file.display(), cut_long_words(value), cut_long_words(reason))]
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
    /// An agent program is the repository's Python venv
    /// ([`PYTHON_VENV`](crate::config::model::agent::PYTHON_VENV)), which does not
    /// exist: the Python set-up has not been made. `supervisor run` and `check` refuse the
    /// config like any other; `supervisor test` skips it, saying the command that makes it.
    #[error("{}: field `{field}` = {value:?}: {} does not exist: the Python agents are not set up (from the repository root: {PYTHON_SETUP})", file.display(), program.display())]
    NotSetUp {
        /// The config file.
        file: PathBuf,
        /// Dotted path of the field naming the program.
        field: String,
        /// The program as written.
        value: String,
        /// Where it was looked for.
        program: PathBuf,
    },
}

/// Longest run of non-blank characters a refusal quotes whole; a longer one (a 10,000
/// character value, toml's copy of its line and the `^^^` under it) is cut to this many and
/// says how long it was, so that a refusal stays a few lines.
pub const QUOTED_MAX: usize = 120;

/// `text` with every run of more than [`QUOTED_MAX`] non-blank characters cut to its first
/// [`QUOTED_MAX`], followed by "… (N characters)". Every [`ConfigError`] is shown through it.
pub fn cut_long_words(text: &str) -> String {
    let mut out = String::with_capacity(text.len().min(4096));
    let mut rest = text;
    while let Some(start) = rest.find(|c: char| !c.is_whitespace()) {
        out.push_str(&rest[..start]);
        rest = &rest[start..];
        let end = rest.find(char::is_whitespace).unwrap_or(rest.len());
        let word = &rest[..end];
        let chars = word.chars().count();
        if chars > QUOTED_MAX {
            out.extend(word.chars().take(QUOTED_MAX));
            out.push_str(&format!("… ({chars} characters)"));
        } else {
            out.push_str(word);
        }
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_value_is_cut_and_says_how_long_it_was() {
        let long = format!("\"{}\"", "a".repeat(10_000));
        let err = ConfigError::Invalid {
            file: "x.toml".into(),
            field: "agent.command".into(),
            value: long.clone(),
            reason: format!("looked for /d/{long}"),
        };
        let text = err.to_string();
        assert!(text.len() < 400, "{text}");
        assert_eq!(text.matches("… (10002 characters)").count(), 1, "{text}");
        assert!(text.contains("… (10005 characters)"), "{text}");
        assert!(
            text.starts_with("x.toml: field `agent.command` = \"aaa"),
            "{text}"
        );
    }

    #[test]
    fn short_words_and_the_spaces_between_them_are_kept() {
        let text = "line 3\n  |\n3 | dt = x\n  |      ^";
        assert_eq!(cut_long_words(text), text);
    }
}
