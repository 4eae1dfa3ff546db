//! A config file from text to meaning: [`schema`] parses TOML strictly (unknown keys are
//! errors), [`validate`] checks meaning section by section and builds the [`model`], and
//! every refusal is one [`error::ConfigError`] naming file, field and value.
//!
//! Order of dependence inside: `bounded_read` (the one way a file a user names is read),
//! `error` and `schema` at the bottom, then `model`, then
//! `validate`, then `load` (file → scenario) and `flags` (command-line overrides).

pub mod bounded_read;
pub mod error;
pub mod flags;
pub mod load;
pub mod model;
pub mod parameters;
pub mod schema;
pub mod validate;
