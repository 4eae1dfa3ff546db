//! Configs for the tests: shipped ones by name, and copies edited for one test (each in a
//! directory of its own, removed when the copy is dropped).

use std::path::{Path, PathBuf};

use super::unique;

/// Path of a shipped config.
pub fn config(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("configs")
        .join(name)
}

/// `text` with every `from` replaced by `to`; fails the test, naming `from`, when `text` has
/// none (an edit that silently does nothing tests the unedited config).
#[track_caller]
pub fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "the text to edit has no {from:?}");
    text.replace(from, to)
}

/// A config written for one test, in a directory of its own under the file name it was made
/// from (a run's name, and so its Zenoh keys, come from it); removed on drop.
pub struct ConfigCopy(PathBuf);

impl ConfigCopy {
    /// Shipped config `name` with every `(from, to)` [`edit`] applied in turn.
    #[track_caller]
    pub fn edited(name: &str, edits: &[(&str, &str)]) -> Self {
        let mut text = std::fs::read_to_string(config(name)).expect("shipped config");
        for (from, to) in edits {
            text = edit(&text, from, to);
        }
        Self::write(name, &text)
    }

    /// `text` as config file `name`.
    pub fn write(name: &str, text: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("swarm-config-{}", unique()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).expect("write config");
        Self(path)
    }

    pub fn path(&self) -> &Path {
        &self.0
    }

    pub fn arg(&self) -> &str {
        self.0.to_str().unwrap()
    }
}

impl Drop for ConfigCopy {
    fn drop(&mut self) {
        if let Some(dir) = self.0.parent() {
            let _ = std::fs::remove_dir_all(dir);
        }
    }
}
