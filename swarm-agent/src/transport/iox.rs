//! iceoryx2 nodes of a run: creating one inside the run's namespace, and removing what dead
//! ones leave behind (a run's own files at its end, a crashed agent's ports before its
//! restart).

use std::os::unix::fs::PermissionsExt;
use std::path::PathBuf;
use std::time::Duration;

use iceoryx2::node::NodeCreationFailure;
use iceoryx2::prelude::*;

use crate::transport::namespace::{Namespace, NamespaceError};

/// Why a process could not get its iceoryx2 node (see [`node`]): without one it can reach no
/// service of the run.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    /// The run's namespace gives no iceoryx2 config.
    #[error(transparent)]
    Namespace(#[from] NamespaceError),
    /// The namespace could not be made private to this user (see
    /// [`make_private`](crate::transport::owner_only::make_private)).
    #[error(transparent)]
    Private(#[from] crate::transport::owner_only::PrivateError),
    /// iceoryx2 refused the node name.
    #[error("node name {name:?}")]
    Name {
        /// The node name asked for.
        name: String,
        /// Why iceoryx2 refused it.
        #[source]
        source: SemanticStringError,
    },
    /// iceoryx2 could not create the node.
    #[error("cannot create iceoryx2 node {name:?} in {prefix}")]
    Create {
        /// The node name.
        name: String,
        /// The namespace's file prefix.
        prefix: String,
        /// What iceoryx2 said.
        #[source]
        source: NodeCreationFailure,
    },
}

/// Why removing what dead nodes left behind failed (defined with the removal it bounds).
pub use crate::transport::dead_nodes::CleanupError;

/// Lets only iceoryx2's errors through (its log goes to `tracing`): a normal run prints nothing.
pub fn quiet_iceoryx2_log() {
    set_log_level(LogLevel::Error);
}

/// A node named `name` inside `ns`, which it first makes private to this user
/// ([`make_private`](crate::transport::owner_only::make_private)): the run's first node would
/// otherwise create iceoryx2's files where another user can open them.
pub fn node(ns: &Namespace, name: &str) -> Result<Node<ipc::Service>, NodeError> {
    let cfg = ns.config()?;
    crate::transport::owner_only::make_private(ns)?;
    let node_name = NodeName::new(name).map_err(|source| NodeError::Name {
        name: name.to_string(),
        source,
    })?;
    let node = NodeBuilder::new()
        .name(&node_name)
        .config(&cfg)
        .create::<ipc::Service>()
        .map_err(|source| NodeError::Create {
            name: name.to_string(),
            prefix: ns.prefix.clone(),
            source,
        })?;
    // iceoryx2 installs its SIGINT/SIGTERM handlers on the first wait: do it now, so that a
    // signal during setup is a termination request and not the default kill. Then put the
    // cheap flag in front of them (crate::sys::signals::chain). A request that came before
    // the wait, or between it and the chain, is in iceoryx2's record: latch it.
    if node.wait(Duration::ZERO).is_err() {
        STOP_REQUESTED.store(true, std::sync::atomic::Ordering::Relaxed);
    }
    crate::sys::signals::chain();
    ask_iceoryx2();
    Ok(node)
}

/// How long iceoryx2's clean-up of a dead namespace may go without finishing a dead node
/// before it is given up (see [`remove_dead_nodes`](crate::transport::dead_nodes::remove_dead_nodes)); one node takes milliseconds.
pub const DEAD_NODE_STALL: Duration = Duration::from_secs(10);

/// Removes the leftovers of this namespace's dead nodes, then every file of the namespace
/// (call only when no process of the run is alive). Bounded: see [`remove_dead_nodes`](crate::transport::dead_nodes::remove_dead_nodes).
pub fn remove_namespace(ns: &Namespace) -> Result<(), CleanupError> {
    remove_half_created(&ns.shm_files());
    crate::transport::dead_nodes::remove_dead_nodes(ns, DEAD_NODE_STALL)?;
    for file in ns.shm_files() {
        std::fs::remove_file(&file)
            .map_err(|source| CleanupError::Remove { path: file, source })?;
    }
    let kept = ns.remove_root().map_err(|source| CleanupError::Remove {
        path: ns.root.clone(),
        source,
    })?;
    if let Some(file) = kept.first() {
        tracing::warn!(
            root = %ns.root.display(),
            files = kept.len(),
            example = %file.display(),
            "the run's root holds files that are not the run's: they and the root are left"
        );
    }
    Ok(())
}

/// Removes the files among `files` (regular files of a namespace none of whose processes is
/// alive) that iceoryx2 began to create and never finished, and returns them.
///
/// iceoryx2 creates each of its files write-only (mode 0200) and makes it readable once it
/// is initialised, so a file still without its owner's read bit belongs to a process that
/// died while creating it (a run SIGKILLed while its agents were starting leaves some). For
/// root, iceoryx2 0.10 reopens such a shared-memory file that is still empty (its size not
/// yet set) every millisecond without end: removing them first keeps [`remove_dead_nodes`](crate::transport::dead_nodes::remove_dead_nodes)
/// from hanging on them. Files that are gone or cannot be removed are skipped (the removal
/// of the whole namespace afterwards reports those).
pub fn remove_half_created(files: &[PathBuf]) -> Vec<PathBuf> {
    files
        .iter()
        .filter(|f| {
            std::fs::symlink_metadata(f)
                .is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o400 == 0)
        })
        .filter(|f| std::fs::remove_file(f).is_ok())
        .cloned()
        .collect()
}

static STOP_REQUESTED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Whether this process was asked to stop (SIGINT or SIGTERM). Once [`node`] has put the
/// flag of [`crate::sys::signals::chain`] in front of iceoryx2's handlers, three atomic
/// loads: cheap enough for every tick. Before that (no node yet), iceoryx2's own record,
/// behind its global signal mutex; iceoryx2 hands a caught signal out once, so a latch keeps
/// the answer for every later caller.
pub fn stop_requested() -> bool {
    use std::sync::atomic::Ordering;
    if STOP_REQUESTED.load(Ordering::Relaxed) || crate::sys::signals::stop_requested() {
        return true;
    }
    !crate::sys::signals::chained() && ask_iceoryx2()
}

/// iceoryx2's record of a termination request, latched.
fn ask_iceoryx2() -> bool {
    let asked = iceoryx2_bb_posix::signal::SignalHandler::termination_requested();
    if asked {
        STOP_REQUESTED.store(true, std::sync::atomic::Ordering::Relaxed);
    }
    asked
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_write_only_files_count_as_half_created() {
        let dir = std::env::temp_dir().join(format!("iox-half-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        let mut files = Vec::new();
        for (name, mode, bytes) in [
            ("empty-0200", 0o200, 0),
            ("full-0200", 0o200, 8),
            ("empty-0600", 0o600, 0),
            ("tag-0400", 0o400, 0),
        ] {
            let path = dir.join(name);
            std::fs::write(&path, vec![0u8; bytes]).unwrap();
            std::fs::set_permissions(&path, std::fs::Permissions::from_mode(mode)).unwrap();
            files.push(path);
        }
        files.push(dir.join("sub"));
        files.push(dir.join("missing"));
        let removed = remove_half_created(&files);
        let left: Vec<bool> = files.iter().map(|f| f.exists()).collect();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(removed, files[..2]);
        assert_eq!(left, [false, false, true, true, true, false]);
    }
}
