//! A run's private iceoryx2 namespace (its own file prefix in `/dev/shm` and its own root
//! directory) and the iceoryx2 config that puts every node of the run inside it.

use std::path::{Path as StdPath, PathBuf};

use iceoryx2::prelude::*;

/// Where iceoryx2 keeps its shared-memory files (POSIX shared memory on Linux): flat, one
/// directory for every user, so a namespace's files there are told apart by their prefix.
pub const SHM_DIR: &str = "/dev/shm";

/// Longest root + prefix: a listener's socket path adds ~35 bytes and must stay under 108.
pub const MAX_NAMESPACE_LEN: usize = 60;

/// How many connections of departed publishers a subscriber keeps until it has read what
/// they left (iceoryx2's default is 128). Every service of a run has one publisher at a time
/// (a restarted agent's comes after its predecessor's was removed), so a few suffice. Each
/// slot is set up when the subscriber is created: at 128 that was a quarter of the world's
/// CPU while it created 1,024 robots' ports (BENCHMARKS.md, "Ideas tried", commit 2a5a0a6).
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
#[derive(Debug, Clone, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct Namespace {
    /// iceoryx2 file prefix of the run (letters, digits, `_`).
    #[cfg_attr(feature = "clap", arg(long = "iox-prefix"))]
    pub prefix: String,
    /// iceoryx2 root directory of the run.
    #[cfg_attr(feature = "clap", arg(long = "iox-root"))]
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
        files_with_prefix(StdPath::new(SHM_DIR), &self.prefix)
    }

    /// Whether a run may take this namespace's root as its own: only if it does not exist
    /// yet. The run creates the root and removes it at its end, so a directory that exists
    /// (the user's, or another run's) is refused, naming what is in it, rather than removed.
    pub fn root_is_free(&self) -> Result<(), RootTaken> {
        let taken = |what: String| RootTaken {
            root: self.root.clone(),
            what,
        };
        let meta = match std::fs::symlink_metadata(&self.root) {
            Ok(meta) => meta,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
            Err(e) => return Err(taken(format!("cannot be read ({e})"))),
        };
        if !meta.is_dir() {
            return Err(taken("exists and is not a directory".into()));
        }
        let first = std::fs::read_dir(&self.root)
            .map_err(|e| taken(format!("cannot be read ({e})")))?
            .flatten()
            .next();
        Err(taken(match first {
            None => "exists (empty)".into(),
            Some(entry) => format!("exists and holds {}", entry.path().display()),
        }))
    }

    /// Files under the root that are neither iceoryx2's (name starting with the prefix) nor
    /// the run's Unix datagram sockets (in [`uds_dir`](crate::wire::names::uds_dir));
    /// directories do not count, symbolic links are not followed.
    pub fn foreign_files(&self) -> Vec<PathBuf> {
        let sockets = crate::wire::names::uds_dir(&self.root);
        let mut found = Vec::new();
        let mut stack = vec![self.root.clone()];
        while let Some(dir) = stack.pop() {
            let Ok(entries) = std::fs::read_dir(&dir) else {
                continue;
            };
            for e in entries.filter_map(|e| e.ok()) {
                let is_dir = e.file_type().is_ok_and(|t| t.is_dir());
                if is_dir {
                    stack.push(e.path());
                } else if dir != sockets
                    && !e.file_name().to_string_lossy().starts_with(&self.prefix)
                {
                    found.push(e.path());
                }
            }
        }
        found
    }

    /// Removes the root and what the namespace has in it. A root that also holds files that
    /// are not the namespace's ([`Namespace::foreign_files`]) is not removed: only the
    /// namespace's own files go, and the directories they leave empty; the foreign files are
    /// returned, left as they were.
    pub fn remove_root(&self) -> std::io::Result<Vec<PathBuf>> {
        if !self.root.exists() {
            return Ok(Vec::new());
        }
        let foreign = self.foreign_files();
        if foreign.is_empty() {
            std::fs::remove_dir_all(&self.root)?;
            return Ok(foreign);
        }
        remove_own_files(&self.root, &foreign);
        Ok(foreign)
    }
}

/// Removes every file under `dir` but those in `keep`, then each directory left empty (`dir`
/// too, if it is); errors are skipped: what cannot be removed stays.
fn remove_own_files(dir: &StdPath, keep: &[PathBuf]) {
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let path = e.path();
        if e.file_type().is_ok_and(|t| t.is_dir()) {
            remove_own_files(&path, keep);
        } else if !keep.contains(&path) {
            let _ = std::fs::remove_file(&path);
        }
    }
    let _ = std::fs::remove_dir(dir); // fails, as it should, where something is left
}

/// Why a run cannot take a namespace's root ([`Namespace::root_is_free`]).
#[derive(Debug, thiserror::Error)]
#[error(
    "--iox-root {}: {what}; a run creates its root and removes it at its end, so name a \
     directory that does not exist yet",
    root.display()
)]
pub struct RootTaken {
    /// The root directory.
    pub root: PathBuf,
    /// What is there.
    pub what: String,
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

#[cfg(test)]
mod tests {
    use super::Namespace;

    fn scratch(tag: &str) -> Namespace {
        let root = std::env::temp_dir().join(format!("ns-unit-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        Namespace {
            prefix: "P_".into(),
            root,
        }
    }

    #[test]
    fn a_root_with_other_files_keeps_them_and_loses_only_the_namespaces() {
        let ns = scratch("keep");
        for dir in ["nodes/123", "services", "uds", "sub"] {
            std::fs::create_dir_all(ns.root.join(dir)).unwrap();
        }
        for file in [
            "P_1.event",
            "nodes/P_2.node_monitor",
            "nodes/123/P_node.details",
            "uds/world",
            "uds/a0",
        ] {
            std::fs::write(ns.root.join(file), b"").unwrap();
        }
        assert!(ns.foreign_files().is_empty());
        std::fs::write(ns.root.join("precious.txt"), b"mine").unwrap();
        std::fs::write(ns.root.join("nodes/notes.txt"), b"").unwrap();
        let mut left = ns.remove_root().unwrap();
        left.sort();
        let mut remaining: Vec<_> = walk(&ns.root);
        remaining.sort();
        std::fs::remove_dir_all(&ns.root).unwrap();
        assert_eq!(
            left,
            [
                ns.root.join("nodes/notes.txt"),
                ns.root.join("precious.txt")
            ]
        );
        assert_eq!(
            remaining,
            [
                ns.root.join("nodes"),
                ns.root.join("nodes/notes.txt"),
                ns.root.join("precious.txt")
            ]
        );
    }

    #[test]
    fn only_a_missing_root_is_free() {
        let ns = scratch("free");
        assert!(ns.root_is_free().is_ok());
        std::fs::create_dir_all(&ns.root).unwrap();
        let empty = ns.root_is_free().unwrap_err().to_string();
        assert!(empty.contains("exists (empty)"), "{empty}");
        std::fs::create_dir(ns.root.join("sub")).unwrap();
        let taken = ns.root_is_free().unwrap_err().to_string();
        std::fs::remove_dir_all(&ns.root).unwrap();
        assert!(taken.contains("holds") && taken.contains("sub"), "{taken}");
        std::fs::write(&ns.root, b"a file").unwrap();
        let taken = ns.root_is_free().unwrap_err().to_string();
        std::fs::remove_file(&ns.root).unwrap();
        assert!(taken.contains("not a directory"), "{taken}");
    }

    fn walk(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
        let mut all = Vec::new();
        for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
            all.push(e.path());
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                all.extend(walk(&e.path()));
            }
        }
        all
    }
}
