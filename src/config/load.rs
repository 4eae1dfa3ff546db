//! File → [`ConfigFile`] (strict parse, version) → [`Scenario`] (meaning), with the
//! command-line edits in between.

use std::path::Path;

use crate::config::bounded_read;
use crate::config::error::ConfigError;
use crate::config::model::Scenario;
use crate::config::schema::{ConfigFile, CONFIG_VERSION};
use crate::config::validate;

/// The text of config file `path`: a regular file of at most
/// [`bounded_read::CONFIG_CAP`] bytes.
pub fn read(path: &Path) -> Result<String, ConfigError> {
    bounded_read::read_text(path, bounded_read::CONFIG_CAP).map_err(|source| ConfigError::Read {
        file: path.to_path_buf(),
        source,
    })
}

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

impl Scenario {
    /// Reads, parses and validates a config file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let text = read(path)?;
        Self::from_toml(path, &text)
    }

    /// Reads and parses a config file, lets `edit` change it (command-line overrides),
    /// then validates it.
    pub fn load_edited(
        path: &Path,
        edit: impl FnOnce(&mut ConfigFile),
    ) -> Result<Self, ConfigError> {
        let text = read(path)?;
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
        validate::scenario(path, name, file, true)
    }

    /// Parses and validates the config text of a run's recording (`path` names it in
    /// errors): as [`Self::from_toml`], but agent programs are taken as written and not
    /// looked for, since a replay starts none.
    pub fn from_recording(path: &Path, text: &str) -> Result<Self, ConfigError> {
        let file = parse(path, text)?;
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "run".into());
        validate::scenario(path, name, file, false)
    }
}
