//! A run's private iceoryx2 namespace (its own file prefix in `/dev/shm` and its own root
//! directory) and the iceoryx2 config that puts every node of the run inside it.

use std::path::{Path as StdPath, PathBuf};

use iceoryx2::prelude::*;

/// Longest root + prefix: a listener's socket path adds ~35 bytes and must stay under 108.
pub const MAX_NAMESPACE_LEN: usize = 60;

/// How many connections of departed publishers a subscriber keeps until it has read what
/// they left (iceoryx2's default is 128). Every service of a run has one publisher at a time
/// (a restarted agent's comes after its predecessor's was removed), so a few suffice. Each
/// slot is set up when the subscriber is created: at 128 that was a quarter of the world's
/// CPU while it created 1,024 robots' ports (BENCHMARKS.md, 2026-12-21, fifth session).
pub const EXPIRED_CONNECTIONS: usize = 8;

/// Why a [`Namespace`] cannot be turned into an iceoryx2 config: every process of the run
/// needs that config, so this is the first thing a bad `--iox-prefix`/`--iox-root` fails on.
#[derive(Debug, thiserror::Error)]
pub enum NamespaceError {
    /// Root and prefix together would make a listener's socket path too long.
    #[error(
        "iceoryx2 root {root:?} plus prefix {prefix:?} is {len} bytes; at most {MAX_NAMESPACE_LEN} fit in a Unix socket path"
    )]
    TooLong {
        /// The namespace's root directory.
        root: PathBuf,
        /// The namespace's file prefix.
        prefix: String,
        /// Bytes the two take together (with the separating `/`).
        len: usize,
    },
    /// The prefix is empty or has characters other than letters, digits and `_`.
    #[error("iceoryx2 prefix {0:?} must be non-empty letters, digits and `_`")]
    BadPrefix(String),
    /// iceoryx2 refused the prefix as a file name.
    #[error("iceoryx2 prefix {prefix:?}")]
    Prefix {
        /// The namespace's file prefix.
        prefix: String,
        /// Why iceoryx2 refused it.
        #[source]
        source: SemanticStringError,
    },
    /// iceoryx2 refused the root as a path.
    #[error("iceoryx2 root {root:?}")]
    Root {
        /// The root directory as handed to iceoryx2 (with a trailing `/`).
        root: String,
        /// Why iceoryx2 refused it.
        #[source]
        source: SemanticStringError,
    },
}

/// A run's private iceoryx2 namespace: its own file prefix in `/dev/shm` and its own root
/// directory, so that concurrent runs and tests never see each other.
#[derive(Debug, Clone, PartialEq, Eq, clap::Args)]
pub struct Namespace {
    /// iceoryx2 file prefix of the run (letters, digits, `_`).
    #[arg(long = "iox-prefix")]
    pub prefix: String,
    /// iceoryx2 root directory of the run.
    #[arg(long = "iox-root")]
    pub root: PathBuf,
}

impl Namespace {
    /// A namespace no other run on this machine uses: pid and time in the name.
    ///
    /// Kept short on purpose: each event listener is a Unix socket under the root named with
    /// the prefix, and socket paths are limited to 108 bytes (see [`MAX_NAMESPACE_LEN`]).
    pub fn unique() -> Self {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos() as u64)
            .unwrap_or_default();
        let id = format!("{:x}{:x}", std::process::id(), nanos & 0x00ff_ffff_ffff);
        Self {
            prefix: format!("sw_{id}_"),
            root: runtime_dir().join(format!("sw_{id}")),
        }
    }

    /// The iceoryx2 config for this namespace, built in code (no config file is read).
    pub fn config(&self) -> Result<Config, NamespaceError> {
        let len = self.prefix.len() + self.root.as_os_str().len() + 1;
        if len > MAX_NAMESPACE_LEN {
            return Err(NamespaceError::TooLong {
                root: self.root.clone(),
                prefix: self.prefix.clone(),
                len,
            });
        }
        if self.prefix.is_empty()
            || !self
                .prefix
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_')
        {
            return Err(NamespaceError::BadPrefix(self.prefix.clone()));
        }
        let mut cfg = Config::default();
        cfg.global.prefix =
            FileName::new(self.prefix.as_bytes()).map_err(|source| NamespaceError::Prefix {
                prefix: self.prefix.clone(),
                source,
            })?;
        let mut root = self.root.to_string_lossy().into_owned();
        if !root.ends_with('/') {
            root.push('/');
        }
        let path =
            Path::new(root.as_bytes()).map_err(|source| NamespaceError::Root { root, source })?;
        cfg.global.set_root_path(&path);
        // Every node creation, destruction and service open would otherwise scan all nodes
        // of the namespace for dead ones: O(N) each, O(N²) for a swarm starting up (12.6 s to
        // connect 256 agents, measured). The supervisor cleans up dead nodes itself.
        cfg.global.node.cleanup_dead_nodes_on_creation = false;
        cfg.global.node.cleanup_dead_nodes_on_destruction = false;
        cfg.global.service.cleanup_dead_nodes_on_open = false;
        cfg.defaults
            .publish_subscribe
            .subscriber_expired_connection_buffer = EXPIRED_CONNECTIONS;
        Ok(cfg)
    }

    /// This namespace if iceoryx2 can use it; else the reason on stderr and exit code 2,
    /// which is what every binary answers a bad `--iox-prefix`/`--iox-root` with (a usage
    /// error, found before anything is started).
    pub fn checked(self) -> Result<Self, std::process::ExitCode> {
        match self.config() {
            Ok(_) => Ok(self),
            Err(e) => {
                eprintln!("error: {e}");
                Err(std::process::ExitCode::from(2))
            }
        }
    }

    /// The command-line arguments that hand this namespace to a child process.
    pub fn to_args(&self) -> Vec<String> {
        vec![
            "--iox-prefix".into(),
            self.prefix.clone(),
            "--iox-root".into(),
            self.root.display().to_string(),
        ]
    }

    /// Files of this namespace in `/dev/shm`.
    pub fn shm_files(&self) -> Vec<PathBuf> {
        files_with_prefix(StdPath::new("/dev/shm"), &self.prefix)
    }
}

/// Where run roots go: `/dev/shm` (tmpfs) when it exists, else the temp dir.
///
/// iceoryx2 fsyncs every static service file it writes under the root; on a disk-backed
/// `/tmp` that made creating a 256-agent run's ~770 services take seconds (303 fsyncs for
/// 16 agents, measured with strace). On tmpfs an fsync is free.
pub fn runtime_dir() -> PathBuf {
    let shm = PathBuf::from("/dev/shm");
    if shm.is_dir() {
        shm
    } else {
        std::env::temp_dir()
    }
}

/// Entries of `dir` whose name starts with `prefix`.
fn files_with_prefix(dir: &StdPath, prefix: &str) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    entries
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with(prefix))
        .map(|e| e.path())
        .collect()
}
